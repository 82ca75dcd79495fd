//! The certified rightmost root of dense systems with several incommensurate delays
//! (`spectral::testing::planted_dense_system`), against the Lambert W values of the planted
//! spectrum: random problems whose answer is known by construction.

use spectral::roots::{rightmost, RightmostOptions};
use spectral::testing::{planted_dense_system, PLANTED_DENSE_MARGIN};
use spectral::Problem;

/// Every root with `Re s >= c` lies in the box that the numerical ranges give.
#[test]
fn numerical_range_box_holds_every_planted_root() {
    for seed in 0..6 {
        let p = planted_dense_system(12 + 2 * seed as usize, &[1.0, 1.7, 2.9], seed);
        let problem = Problem::from_system_determinant(p.system.clone());
        for c in [-1.0, -0.5, p.rightmost.re - 0.05] {
            let (x, y) = problem.root_box(c).expect("a system");
            for s in p.roots_in(c, -40.0, 40.0) {
                assert!(
                    s.re <= x && s.im.abs() <= y,
                    "seed {seed}: {s} outside ({x}, {y})"
                );
            }
        }
    }
}

/// Certified, the planted root to 1e-9, the error bound honest, the verdict right: on random
/// dense systems of 18 to 40 states with two to four delays (LU determinant, no expansion).
#[test]
fn certified_rightmost_root_is_the_planted_one() {
    let delay_sets: [&[f64]; 3] = [&[1.0, 2.0], &[1.0, 1.7, 2.9], &[0.5, 1.0, 1.3, 2.1]];
    for seed in 0..6u64 {
        let n = 18 + 4 * seed as usize;
        let delays = delay_sets[seed as usize % 3];
        let p = planted_dense_system(n, delays, seed);
        let problem = Problem::from_system_determinant(p.system.clone());
        let r = rightmost(&problem, &RightmostOptions::default()).unwrap();
        assert!(r.certified, "seed {seed}, n = {n}: {:?}", r.notes);
        let top = r.rightmost.expect("a root");
        assert!(
            (top.value - p.rightmost).norm() <= 1e-9,
            "seed {seed}: {} vs planted {}",
            top.value,
            p.rightmost
        );
        assert!((r.abscissa - p.rightmost.re).abs() <= r.abscissa_error.max(1e-12));
        assert!(r.abscissa_error < 1e-6);
        // Stable by more than the margin: the planted root has Re s < -0.01.
        assert_eq!(r.stable, Some(p.rightmost.re < 0.0));
        // Every root the certificate found right of its line is a planted one.
        let planted = p.roots_in(r.certification_region.re_min - 1e-9, 0.0, 200.0);
        for root in &r.roots {
            assert!(
                planted.iter().any(|s| (s - root.value).norm() <= 1e-8),
                "seed {seed}: {} is not planted",
                root.value
            );
        }
        assert!(r.certification_region.re_min < p.rightmost.re);
        // The construction's promise: no other root within the margin of the planted pair.
        let near = p.roots_in(p.rightmost.re - PLANTED_DENSE_MARGIN + 1e-9, -200.0, 200.0);
        assert_eq!(near.len(), 2, "seed {seed}: {near:?}");
    }
}

/// The LU determinant and the exact expansion of `det M(s)` (two independent evaluations)
/// certify the same planted root of a 10-state dense system.
#[test]
fn lu_and_expansion_agree_on_a_dense_system() {
    // 10 states: the expansion is within its own budget (not within the root problems' choice,
    // which takes LU from about 8 states on), so it is asked for explicitly.
    let p = planted_dense_system(10, &[1.0, 1.7], 11);
    let lu = rightmost(
        &Problem::from_system_determinant(p.system.clone()),
        &RightmostOptions::default(),
    )
    .unwrap();
    let expansion = p.system.try_characteristic_quasi_polynomial().unwrap();
    let expanded_problem = Problem::from_system_with_expansion(p.system.clone(), expansion);
    assert!(expanded_problem.quasi_polynomial().is_some());
    let expanded = rightmost(&expanded_problem, &RightmostOptions::default()).unwrap();
    assert!(lu.certified && expanded.certified);
    let (a, b) = (
        lu.rightmost.unwrap().value,
        expanded.rightmost.unwrap().value,
    );
    assert!(
        (a - b).norm() <= 1e-9 && (a - p.rightmost).norm() <= 1e-9,
        "{a} {b}"
    );
}

/// `auto` prices an evaluation of the LU determinant by measuring it (tens of microseconds at
/// 24 states, against the tens of nanoseconds of a quasi-polynomial the constants assume), so it
/// takes the collocation on a region of a dense system, certifies every planted root there, and
/// does not fall back to QPmR's grid (which priced as a quasi-polynomial looked cheaper).
#[test]
fn auto_prices_the_lu_determinant_and_takes_the_collocation() {
    use spectral::roots::auto::CostEstimate;
    use spectral::roots::{finder_by_name, Region};
    let p = planted_dense_system(24, &[1.0, 2.0], 3);
    let problem = Problem::from_system_determinant(p.system.clone());
    let region = Region::new(-1.0, 1.0, 0.0, 6.0).unwrap();
    let estimate = CostEstimate::new(&problem, &region);
    assert!(estimate.evaluation_s > 0.0);
    assert!(
        estimate.qpmr_s > estimate.spectral_s.unwrap(),
        "{}",
        estimate.describe()
    );
    let r = finder_by_name("auto")
        .unwrap()
        .find(&problem, &region)
        .unwrap();
    assert!(r.notes[0].starts_with("auto: spectral ("), "{:?}", r.notes);
    assert!(r.certified, "{:?}", r.notes);
    let planted = p.roots_in(-1.0, 0.0, 6.0);
    let inside: Vec<_> = planted
        .iter()
        .filter(|s| s.re <= 1.0 && s.im >= 0.0 && s.im <= 6.0)
        .collect();
    assert_eq!(r.roots.len(), inside.len(), "{:?}", r.notes);
    for s in inside {
        assert!(
            r.roots.iter().any(|x| (x.value - s).norm() < 1e-7),
            "planted root {s} not listed"
        );
    }
    // A quasi-polynomial keeps the measured constants: no timing enters its choice.
    let q =
        spectral::QuasiPolynomial::new(vec![0.0, 1.0], vec![vec![0.0, 1.0], vec![1.0]]).unwrap();
    let qp = Problem::from_quasi_polynomial(q);
    assert_eq!(CostEstimate::new(&qp, &region).evaluation_s, 0.0);
}

/// The root problem's choice: the exact expansion while it is cheap to build (6 states with two
/// delays: 1e4 products), the LU determinant once the build would cost more than about 10 ms
/// (12 states: 6e6 products, about 0.7 s), whatever the expansion's own budget allows.
#[test]
fn root_problems_expand_only_when_the_build_is_cheap() {
    use spectral::budget::ROOT_PROBLEM_EXPANSION_WORK;
    let small = planted_dense_system(6, &[1.0, 2.0], 2).system;
    assert!(small.expansion_cost().0 <= ROOT_PROBLEM_EXPANSION_WORK);
    assert!(Problem::from_system(small).quasi_polynomial().is_some());
    let large = planted_dense_system(12, &[1.0, 2.0], 2).system;
    assert!(large.expansion_cost().0 > ROOT_PROBLEM_EXPANSION_WORK);
    assert!(Problem::from_system(large.clone())
        .quasi_polynomial()
        .is_none());
    assert!(Problem::try_from_system(large)
        .unwrap()
        .quasi_polynomial()
        .is_none());
}
