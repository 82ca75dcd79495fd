//! The sparse modal family (`spectral::testing::modal_system`): the certified abscissa of the
//! large sparse path against answers known by construction.
//!
//! - Uncoupled, the system's roots are its modes' (block diagonal): the planted rightmost root
//!   is the rightmost of the modes' rightmost roots, each certified on the mode's own scalar
//!   quasi-polynomial with candidates from QPmR (not from a collocation, not from a sparse
//!   method).
//! - Coupled (springs between neighbouring modes: one connected system), against the dense path
//!   (`det M(s)` by dense LU, candidates from the dense collocation) at 20 modes.
//! - Uncoupled, split into components and solved as a whole: the same root.

use num_complex::Complex64;
use spectral::roots::rightmost::CandidateSource;
use spectral::roots::{rightmost, Problem, RightmostOptions};
use spectral::testing::{modal_system, ModalParameters, ModalSystem};

/// The rightmost of the modes' rightmost roots, each certified with QPmR candidates.
fn planted(m: &ModalSystem) -> (Complex64, f64) {
    let options = RightmostOptions {
        source: CandidateSource::Qpmr,
        ..RightmostOptions::default()
    };
    let mut best: Option<(Complex64, f64)> = None;
    for j in 0..m.zeta.len() {
        let problem = Problem::from_quasi_polynomial(m.mode_quasi_polynomial(j));
        let r = rightmost(&problem, &options).unwrap();
        assert!(r.certified, "mode {j}: {:?}", r.notes);
        let s = r.rightmost.unwrap().value;
        if best.is_none_or(|(b, _)| s.re > b.re) {
            best = Some((s, r.abscissa_error));
        }
    }
    best.unwrap()
}

#[test]
fn uncoupled_abscissa_is_the_planted_one() {
    for (modes, seed) in [(16, 1), (64, 2), (300, 3), (1024, 4)] {
        let m = modal_system(&ModalParameters::uncoupled(modes, seed));
        let (star, star_error) = planted(&m);
        assert!(star_error < 1e-10);
        // The scalar finder with collocation candidates agrees.
        let (other, _) = m.planted_rightmost().unwrap();
        assert!((other - star).norm() <= 1e-10, "{other} {star}");
        let problem = Problem::from_sparse_system(m.system.clone()).unwrap();
        let r = rightmost(&problem, &RightmostOptions::default()).unwrap();
        assert!(r.certified, "{modes} modes: {:?}", r.notes);
        assert_eq!(r.stable, Some(true), "{}", r.verdict);
        let s = r.rightmost.unwrap().value;
        assert!(
            (s - star).norm() <= 1e-9 && (r.abscissa - star.re).abs() <= 1e-9,
            "{modes} modes, seed {seed}: {s} against the planted {star}"
        );
        assert!(r.abscissa_error <= 1e-9);
        // The abscissa's error interval holds the planted abscissa.
        assert!((r.abscissa - star.re).abs() <= r.abscissa_error + star_error);
        // Every root of the system right of the counted line is listed: the planted modes'
        // roots right of it, with conjugates.
        assert!(r
            .roots
            .iter()
            .all(|x| x.value.re >= r.certification_region.re_min));
        assert_eq!(
            r.count,
            Some(2 * r.roots.len()),
            "all the roots right of the line are complex pairs"
        );
    }
}

#[test]
fn split_and_whole_agree() {
    let m = modal_system(&ModalParameters::uncoupled(40, 7));
    let problem = Problem::from_sparse_system(m.system.clone()).unwrap();
    let split = rightmost(&problem, &RightmostOptions::default()).unwrap();
    let whole = rightmost(
        &problem,
        &RightmostOptions {
            split_components: false,
            ..RightmostOptions::default()
        },
    )
    .unwrap();
    assert!(split.certified && whole.certified, "{:?}", whole.notes);
    assert!(split.notes[0].starts_with("reducible: 40 connected components"));
    assert!(!whole.notes.iter().any(|n| n.starts_with("reducible")));
    let (a, b) = (
        split.rightmost.unwrap().value,
        whole.rightmost.unwrap().value,
    );
    assert!((a - b).norm() <= 1e-9, "{a} {b}");
    assert_eq!(split.stable, whole.stable);
}

#[test]
fn coupled_abscissa_is_the_dense_paths() {
    for seed in [1, 2] {
        let m = modal_system(&ModalParameters {
            coupling: 0.01,
            ..ModalParameters::uncoupled(20, seed)
        });
        let sparse = Problem::from_sparse_system(m.system.clone()).unwrap();
        let r = rightmost(&sparse, &RightmostOptions::default()).unwrap();
        assert!(r.certified, "{:?}", r.notes);
        assert!(!r.notes.iter().any(|n| n.starts_with("reducible")));
        let dense = Problem::from_system(m.system.to_dense());
        assert!(dense.sparse_determinant().is_none());
        let d = rightmost(&dense, &RightmostOptions::default()).unwrap();
        assert!(d.certified, "{:?}", d.notes);
        let (a, b) = (r.rightmost.unwrap().value, d.rightmost.unwrap().value);
        assert!((a - b).norm() <= 1e-9, "seed {seed}: sparse {a}, dense {b}");
        assert_eq!(r.stable, Some(true));
        assert_eq!(d.stable, Some(true));
        // The coupling moved the rightmost root off every mode's own.
        let (alone, _) = modal_system(&ModalParameters::uncoupled(20, seed))
            .planted_rightmost()
            .unwrap();
        assert!((a - alone).norm() > 1e-6, "{a} {alone}");
    }
}

/// The certified sparse result and the dense path's (`det M(s)` by dense LU, candidates from
/// the dense collocation: no block, no Krylov run) on a coupled system.
fn sparse_and_dense(m: &ModalSystem) -> (spectral::roots::Rightmost, spectral::roots::Rightmost) {
    let sparse = Problem::from_sparse_system(m.system.clone()).unwrap();
    let r = rightmost(&sparse, &RightmostOptions::default()).unwrap();
    let dense = Problem::from_system(m.system.to_dense());
    assert!(dense.sparse_determinant().is_none());
    let d = rightmost(&dense, &RightmostOptions::default()).unwrap();
    (r, d)
}

/// Coupled systems up to 80 states (the dense path grows fast beyond: 15 s at 80 states in
/// the test profile), several seeds and couplings: the certified root is the dense path's,
/// whether the shift at 0 sufficed or the weakly coupled blocks supplied the candidates (the
/// modes' roots polished on the full system; at least one of these sizes).
#[test]
fn coupled_abscissa_from_blocks_is_the_dense_paths() {
    let mut from_blocks = 0;
    for (modes, seed, coupling) in [(20, 3, 0.01), (30, 4, 0.01), (40, 5, 0.005), (40, 6, 0.02)] {
        let m = modal_system(&ModalParameters {
            coupling,
            ..ModalParameters::uncoupled(modes, seed)
        });
        let t = std::time::Instant::now();
        let (r, d) = sparse_and_dense(&m);
        eprintln!("{modes} modes: {:.1} s", t.elapsed().as_secs_f64());
        assert!(r.certified, "{modes} modes: {:?}", r.notes);
        assert!(d.certified, "{modes} modes, dense: {:?}", d.notes);
        // (When the shift at 0 certifies alone, no further candidates are sought.)
        if r.notes
            .iter()
            .any(|n| n.starts_with(&format!("weakly coupled blocks: {modes} blocks")))
        {
            from_blocks += 1;
        }
        let (a, b) = (r.rightmost.unwrap().value, d.rightmost.unwrap().value);
        assert!(
            (a - b).norm() <= 1e-9,
            "{modes} modes, seed {seed}: sparse {a}, dense {b}"
        );
        assert!((r.abscissa - d.abscissa).abs() <= r.abscissa_error + d.abscissa_error);
        assert_eq!(r.stable, Some(true), "{}", r.verdict);
        assert_eq!(d.stable, Some(true), "{}", d.verdict);
    }
    eprintln!("{from_blocks} of 4 from the blocks");
    assert!(from_blocks >= 1, "{from_blocks} of 4 from the blocks");
}

/// Strong springs (no weak couplings: one block): no block candidates, the sweeps as before,
/// the dense path's root.
#[test]
fn strongly_coupled_has_no_blocks_and_still_certifies() {
    let m = modal_system(&ModalParameters {
        coupling: 0.3,
        ..ModalParameters::uncoupled(20, 8)
    });
    let (r, d) = sparse_and_dense(&m);
    assert!(r.certified && d.certified, "{:?} {:?}", r.notes, d.notes);
    assert!(!r.notes.iter().any(|n| n.starts_with("weakly coupled")));
    let (a, b) = (r.rightmost.unwrap().value, d.rightmost.unwrap().value);
    assert!((a - b).norm() <= 1e-9, "sparse {a}, dense {b}");
    assert_eq!(r.stable, d.stable);
}

/// Beyond the dense path's reach (2 048 states): the certificate's own consistency. Certified
/// in one count from the blocks (the Krylov sweeps not needed), the count equal to the verified
/// roots right of the line with conjugates, each root's disc small and its residual at the
/// rounding level, the abscissa the rightmost of them; and the same root without the block
/// candidates (the sweeps), at 512 states, where that path is affordable.
#[test]
fn coupled_large_certificate_is_consistent() {
    let m = modal_system(&ModalParameters {
        coupling: 0.01,
        ..ModalParameters::uncoupled(1024, 9)
    });
    let problem = Problem::from_sparse_system(m.system.clone()).unwrap();
    let r = rightmost(&problem, &RightmostOptions::default()).unwrap();
    assert!(r.certified, "{:?}", r.notes);
    assert_eq!(r.stable, Some(true), "{}", r.verdict);
    assert!(r
        .notes
        .iter()
        .any(|n| n.starts_with("weakly coupled blocks: 1024 blocks")));
    assert!(r.stats.krylov_shifts <= 1, "{:?}", r.notes);
    assert!(!r.roots.is_empty());
    assert!(r
        .roots
        .iter()
        .all(|x| x.value.re - x.error >= r.certification_region.re_min
            && x.error <= 1e-8
            && x.residual <= 1e-12));
    assert_eq!(r.count, Some(2 * r.roots.len()));
    let top = r.rightmost.unwrap();
    assert!(r.roots.iter().all(|x| x.value.re <= top.value.re));
    assert_eq!(r.abscissa, top.value.re);
    assert!(r.abscissa_error <= 1e-8);

    let m = modal_system(&ModalParameters {
        coupling: 0.01,
        ..ModalParameters::uncoupled(256, 10)
    });
    let problem = Problem::from_sparse_system(m.system.clone()).unwrap();
    let with = rightmost(&problem, &RightmostOptions::default()).unwrap();
    let without = rightmost(
        &problem,
        &RightmostOptions {
            block_candidates: false,
            ..RightmostOptions::default()
        },
    )
    .unwrap();
    assert!(with.certified && without.certified, "{:?}", without.notes);
    assert!(!without
        .notes
        .iter()
        .any(|n| n.starts_with("weakly coupled")));
    let (a, b) = (
        with.rightmost.unwrap().value,
        without.rightmost.unwrap().value,
    );
    assert!((a - b).norm() <= 1e-9, "{a} {b}");
}
