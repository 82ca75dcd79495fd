//! The sparse path against the dense one, an independent computation (dense LU determinant,
//! dense collocation eigenvalues, dense argument principle).

use num_complex::Complex64;

use super::*;
use crate::roots::{rightmost, Problem, RightmostOptions};

/// A grounded chain of `m` inertias (states `[th_1, dth_1, ..., th_m, dth_m]`), shafts `k`,
/// stiffness-proportional dampers `beta k`, with a delayed velocity feedback `-g dth_m(t - tau)`
/// on the last inertia, and absolute dampers `alpha` (per unit inertia) to the ground.
pub(crate) fn chain(m: usize, k: f64, beta: f64, g: f64, tau: f64) -> SparseDelaySystem {
    damped_chain(m, k, 0.0, beta, g, tau)
}

pub(crate) fn damped_chain(
    m: usize,
    k: f64,
    alpha: f64,
    beta: f64,
    g: f64,
    tau: f64,
) -> SparseDelaySystem {
    let n = 2 * m;
    let mut a0 = Vec::new();
    for i in 0..m {
        let (th, om) = (2 * i, 2 * i + 1);
        a0.push((th, om, 1.0));
        if alpha != 0.0 {
            a0.push((om, om, -alpha));
        }
        // Shaft below (to the base for i = 0) and above (none for the last inertia).
        let mut add = |j: Option<usize>, sign: f64| {
            a0.push((om, th, -k * sign));
            a0.push((om, om, -beta * k * sign));
            if let Some(j) = j {
                a0.push((om, 2 * j, k * sign));
                a0.push((om, 2 * j + 1, beta * k * sign));
            }
        };
        add(if i == 0 { None } else { Some(i - 1) }, 1.0);
        if i + 1 < m {
            add(Some(i + 1), 1.0);
        }
    }
    let a0 = SparseMatrix::from_triplets("a0", n, n, &a0).unwrap();
    let a1 = SparseMatrix::from_triplets("a1", n, n, &[(n - 1, n - 1, -g)]).unwrap();
    SparseDelaySystem::new(a0, vec![SparseDelayedTerm { tau, matrix: a1 }]).unwrap()
}

#[test]
fn sparse_rightmost_matches_the_dense_one() {
    for (m, g) in [(3usize, 0.3), (8, 0.5), (20, 0.2)] {
        let sys = chain(m, 100.0, 0.002, g, 0.05);
        let dense = rightmost(
            &Problem::from_system_determinant(sys.to_dense()),
            &RightmostOptions::default(),
        )
        .unwrap();
        let sparse = rightmost(
            &Problem::from_sparse_system(sys).unwrap(),
            &RightmostOptions::default(),
        )
        .unwrap();
        assert!(dense.certified, "dense m = {m}: {:?}", dense.notes);
        assert!(sparse.certified, "sparse m = {m}: {:?}", sparse.notes);
        assert!(sparse.stats.krylov_shifts > 0);
        let (a, b) = (
            dense.rightmost.unwrap().value,
            sparse.rightmost.unwrap().value,
        );
        assert!(
            (a - b).norm() < 1e-9 * (1.0 + a.norm()),
            "m = {m}: {a} vs {b}"
        );
        assert_eq!(dense.count, sparse.count, "m = {m}");
        assert_eq!(dense.stable, sparse.stable);
    }
}

#[test]
fn scaled_samples_have_the_phase_of_the_dense_determinant() {
    let sys = chain(5, 100.0, 0.002, 0.5, 0.05);
    let dense = crate::Determinant::new(sys.to_dense());
    let sparse = SparseDeterminant::new(sys).unwrap();
    use crate::Characteristic;
    for s in [Complex64::new(0.1, 3.0), Complex64::new(-2.0, 17.0)] {
        let a = dense.sample(s, true);
        let b = sparse.sample(s, true);
        assert!((a.h / a.h.norm() - b.h / b.h.norm()).norm() < 1e-10);
        assert!((a.dh / a.h - b.dh / b.h).norm() < 1e-5 * (a.dh / a.h).norm());
        assert!(((a.h.norm() / a.scale) / b.h.norm() - 1.0).abs() < 2.0);
        let mut d = [Complex64::new(0.0, 0.0); 3];
        let mut e = [Complex64::new(0.0, 0.0); 3];
        dense.derivatives(s, 2, &mut d);
        sparse.derivatives(s, 2, &mut e);
        for k in 1..3 {
            assert!(
                (d[k] / d[0] - e[k] / e[0]).norm() < 1e-6 * (d[k] / d[0]).norm(),
                "k = {k}"
            );
        }
    }
    // The Perron bound holds for every root right of the line and is far below the norm.
    let b = sparse.modulus_bound(-1.0);
    assert!(b < 0.5 * sparse.system().a0().norm_inf());
}

/// Timing of the large chains (`cargo test --release -p dde-spectral --lib sparse::tests::large -- --ignored --nocapture`).
#[test]
#[ignore]
fn large_chains() {
    for m in [8usize, 32, 128, 512, 2048] {
        let sys = damped_chain(m, 100.0, 0.2, 0.002, 0.5, 0.05);
        let t = std::time::Instant::now();
        let r = rightmost(
            &Problem::from_sparse_system(sys).unwrap(),
            &RightmostOptions::default(),
        )
        .unwrap();
        println!(
            "m = {m} (n = {}): {:.3} s, certified {}, abscissa {:e} +- {:.1e}, count {:?}, shifts {}, evals {}, notes {:?}",
            2 * m,
            t.elapsed().as_secs_f64(),
            r.certified,
            r.abscissa,
            r.abscissa_error,
            r.count,
            r.stats.krylov_shifts,
            r.stats.evaluations,
            r.notes
        );
    }
}

/// Cost of one factorisation, one solve and one sample
/// (`cargo test --release -p dde-spectral --lib sparse::tests::costs -- --ignored --nocapture`).
#[test]
#[ignore]
fn costs() {
    use crate::sparse::lu::SparseLuSymbolic;
    use crate::Characteristic;
    for m in [512usize, 2048] {
        let sys = chain(m, 100.0, 0.002, 0.5, 0.05);
        let det = SparseDeterminant::new(sys.clone()).unwrap();
        let s = Complex64::new(-0.01, 3.0);
        let reps = 200;
        let mut values = vec![Complex64::new(0.0, 0.0); sys.pattern().nnz()];
        sys.characteristic_values(s, &mut values);
        for (name, symbolic) in [
            ("auto", SparseLuSymbolic::new(sys.pattern()).unwrap()),
            ("general", SparseLuSymbolic::general(sys.pattern()).unwrap()),
        ] {
            let t = std::time::Instant::now();
            let mut f = None;
            for _ in 0..reps {
                f = Some(symbolic.factor(&values).unwrap());
            }
            let lu = t.elapsed().as_secs_f64() / reps as f64;
            let f = f.unwrap();
            let mut x = vec![Complex64::new(1.0, 0.0); sys.dim()];
            let t = std::time::Instant::now();
            for _ in 0..reps {
                f.solve_in_place(&mut x);
            }
            let solve = t.elapsed().as_secs_f64() / reps as f64;
            let t = std::time::Instant::now();
            for _ in 0..reps {
                std::hint::black_box(f.inverse_norm_1_estimate_with(1));
            }
            let est = t.elapsed().as_secs_f64() / reps as f64;
            println!(
                "m = {m} ({name}, band {:?}): n = {}, nnz(LU) = {}, LU {:.3} ms, solve {:.3} ms, \
                 norm estimate {:.3} ms",
                symbolic.bandwidths(),
                sys.dim(),
                f.nnz(),
                lu * 1e3,
                solve * 1e3,
                est * 1e3,
            );
        }
        let t = std::time::Instant::now();
        for _ in 0..reps {
            std::hint::black_box(det.sample(s, false));
        }
        let sample = t.elapsed().as_secs_f64() / reps as f64;
        println!("m = {m}: sample {:.3} ms", sample * 1e3);
    }
}

/// The promise on problems whose answers are known by construction: random sparse systems with
/// a planted rightmost pair (Lambert W blocks under an exact sparse similarity,
/// `crate::testing::planted_sparse_system`), through the sparse path.
#[cfg(feature = "testing")]
#[test]
fn planted_pairs_are_found_and_certified_on_the_sparse_path() {
    // Up to about a thousand states: the certificate counts the detrended determinant
    // (roots::kernels::detrend), whose cost grows about linearly with the size.
    for (blocks, seed) in [(12usize, 1u64), (20, 2), (30, 3), (150, 4), (600, 5)] {
        let (sys, planted) = crate::testing::planted_sparse_system(blocks, seed);
        let problem = Problem::from_sparse_system(sys).unwrap();
        // The whole system through the sparse path (a reducible one would otherwise be split
        // into its components, roots::composite::components, and never reach it).
        let r = rightmost(
            &problem,
            &RightmostOptions {
                split_components: false,
                ..RightmostOptions::default()
            },
        )
        .unwrap();
        assert!(r.certified, "{blocks} blocks, seed {seed}: {:?}", r.notes);
        assert!(r.stats.krylov_shifts > 0);
        // The default path (split when reducible) agrees within the two error bounds.
        let split = rightmost(&problem, &RightmostOptions::default()).unwrap();
        assert!(
            split.certified,
            "{blocks} blocks, seed {seed}: {:?}",
            split.notes
        );
        assert!(
            (split.abscissa - r.abscissa).abs() <= split.abscissa_error + r.abscissa_error + 1e-12,
            "{blocks} blocks, seed {seed}: split {} vs whole {}",
            split.abscissa,
            r.abscissa
        );
        let top = r.rightmost.unwrap();
        let p = planted
            .iter()
            .copied()
            .max_by(|a, b| a.re.total_cmp(&b.re))
            .unwrap();
        assert!(
            (top.value - p).norm() <= top.error.max(1e-9),
            "{blocks} blocks, seed {seed}: {} vs planted {p}",
            top.value
        );
        assert_eq!(r.stable, Some(p.re < 0.0));
    }
}

/// A path `0 - 1 - ... - 9` (a tridiagonal pattern) numbered by a scramble: the band as given
/// is that of the scramble, reverse Cuthill-McKee recovers the path's band `(1, 1)`; an upper
/// triangle keeps no sub-diagonal.
#[test]
fn bandwidths_before_and_after_reverse_cuthill_mckee() {
    let n = 10;
    let label = |k: usize| (k * 7) % n; // 7 is prime to 10: a permutation
    let mut t = Vec::new();
    for k in 0..n {
        t.push((label(k), label(k), 2.0));
        if k + 1 < n {
            t.push((label(k), label(k + 1), -1.0));
            t.push((label(k + 1), label(k), -1.0));
        }
    }
    let m = SparseMatrix::from_triplets("path", n, n, &t).unwrap();
    let given = m.bandwidths();
    // Neighbours k, k + 1 are labelled 7k, 7k + 7 mod 10: 3 or 7 apart, and 7 occurs.
    assert_eq!((given.lower, given.upper), (7, 7));
    let r = m.reordered_bandwidths();
    assert_eq!((r.lower, r.upper), (1, 1));
    let u = SparseMatrix::from_triplets("u", 3, 3, &[(0, 2, 1.0), (1, 1, 1.0)]).unwrap();
    assert_eq!(
        u.bandwidths(),
        crate::sparse::Bandwidths { lower: 0, upper: 2 }
    );
}
