//! The known answers of design.md section 6.
mod common;

use common::{neutral_example, s_plus_exp};
use nalgebra::DMatrix;
use spectral::lambert_w::lambert_w;
use spectral::roots::{count_roots, ArgumentOptions, NewtonFinder, Qpmr, SpectralFinder};
use spectral::{
    finder_by_name, Complex64, DelayedTerm, LinearDelaySystem, Problem, QuasiPolynomial, Region,
    RootFinder, SpectralError,
};

#[test]
fn s_plus_exp_counts_by_qpmr_and_argument_principle() {
    let q = s_plus_exp();
    let problem = Problem::from_quasi_polynomial(q.clone());
    for &(region, expected) in &[
        ((-10.0, 2.0, 0.0, 30.0), 5usize),
        ((-10.0, 2.0, 0.0, 100.0), 16),
        ((-20.0, 2.0, 0.0, 200.0), 32),
        ((-40.0, 2.0, 0.0, 1000.0), 159),
    ] {
        let r = Region::new(region.0, region.1, region.2, region.3).unwrap();
        let c = count_roots(&q, &r, &ArgumentOptions::default()).unwrap();
        assert_eq!(c.count, expected, "argument principle on {r}");
        let res = Qpmr::default().find(&problem, &r).unwrap();
        assert!(res.certified, "{:?}", res.notes);
        assert_eq!(res.roots.len(), expected, "qpmr on {r}");
        // Each root is a Lambert W_k(-1) (the roots of s + e^{-s} are W_k(-1)).
        for root in &res.roots {
            let best = (-200..=200)
                .map(|k| (lambert_w(k, Complex64::new(-1.0, 0.0)) - root.value).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(best < 1e-12 * (1.0 + root.value.norm()), "{}", root.value);
        }
    }
}

#[test]
fn s_plus_exp_rightmost_is_w0_of_minus_one() {
    let problem = Problem::from_quasi_polynomial(s_plus_exp());
    let rm = spectral::roots::rightmost(&problem, &Default::default()).unwrap();
    assert!(rm.certified, "{:?}", rm.notes);
    assert_eq!(rm.stable, Some(true));
    let w = Complex64::new(-0.3181315052047641, 1.3372357014306895);
    assert!((rm.rightmost.expect("rightmost root").value - w).norm() < 1e-14);
}

/// Winding number by plain uniform sampling of the boundary (no adaptivity, no edge moves): an
/// oracle independent of `count_roots`, valid when no root is near the boundary.
fn dense_winding(q: &QuasiPolynomial, r: &Region, samples_per_edge: usize) -> f64 {
    let c = [
        Complex64::new(r.re_min, r.im_min),
        Complex64::new(r.re_max, r.im_min),
        Complex64::new(r.re_max, r.im_max),
        Complex64::new(r.re_min, r.im_max),
    ];
    let mut total = 0.0;
    for e in 0..4 {
        let (a, b) = (c[e], c[(e + 1) % 4]);
        let mut prev = q.eval(a);
        for k in 1..=samples_per_edge {
            let h = q.eval(a + (b - a) * (k as f64 / samples_per_edge as f64));
            total += (h / prev).arg();
            prev = h;
        }
    }
    total / (2.0 * std::f64::consts::PI)
}

#[test]
fn neutral_example_counts_and_chain_bound() {
    // design.md section 6 states 10 roots in (-2,7,0,9) and 101 in (-10,7,0,100) for this
    // quasi-polynomial. A plain dense winding count (below) gives 8 and 71 for the
    // quasi-polynomial as printed, and QPmR finds exactly those roots, each with a relative
    // residual near 1e-16; the test therefore checks against the dense oracle. The bottom edge
    // is put at -1e-3 so that the oracle's edge does not pass through the two real roots.
    let q = neutral_example();
    let problem = Problem::from_quasi_polynomial(q.clone());
    for &(a, b, c, d) in &[(-2.0, 7.0, 0.0, 9.0), (-10.0, 7.0, 0.0, 100.0)] {
        let region = Region::new(a, b, c, d).unwrap();
        let oracle = dense_winding(&q, &Region::new(a, b, -1e-3, d).unwrap(), 200_000);
        let expected = oracle.round() as usize;
        assert!((oracle - expected as f64).abs() < 1e-6);
        let res = Qpmr::default().find(&problem, &region).unwrap();
        assert!(res.certified, "{:?}", res.notes);
        assert_eq!(res.count, Some(expected));
        assert_eq!(res.multiplicity_sum(), expected);
        let c_d = res.chain_bound.unwrap();
        assert!((c_d + 1.5f64.ln() / 1.3).abs() < 1e-14, "c_D = {c_d}");
        for r in &res.roots {
            assert!(r.residual < 1e-12, "{r:?}");
        }
    }
    assert!(matches!(
        SpectralFinder::default().find(&problem, &Region::new(-2.0, 7.0, 0.0, 9.0).unwrap()),
        Err(SpectralError::NotApplicable { .. })
    ));
    // auto falls back to QPmR for neutral problems.
    let auto = finder_by_name("auto").unwrap();
    let res = auto
        .find(&problem, &Region::new(-2.0, 7.0, 0.0, 9.0).unwrap())
        .unwrap();
    assert!(res.certified && res.roots.len() == res.count.unwrap());
}

#[test]
fn chain_bound_with_several_delayed_leading_terms() {
    // s (1 + 0.5 e^{-s} + 0.25 e^{-2 s}): difference equation 1 + 0.5 z + 0.25 z^2, z = e^{-s};
    // z = -1 +- i sqrt(3), |z| = 2, so every chain sits at Re s = -ln 2.
    let q = QuasiPolynomial::new(
        vec![0.0, 1.0, 2.0],
        vec![vec![1.0, 1.0], vec![0.0, 0.5], vec![0.0, 0.25]],
    )
    .unwrap();
    let (c, exact) = spectral::roots::chain_bound(&q).unwrap();
    // Commensurate delays: the polynomial's roots give c_D exactly (up to a 1e-9 margin).
    assert!(exact);
    assert!(c >= -(2f64.ln()) && c + 2f64.ln() < 1e-8, "c_D = {c}");
}

#[test]
fn double_root_at_zero_has_multiplicity_two() {
    // lambda - 1 + e^{-lambda}
    let q = QuasiPolynomial::new(vec![0.0, 1.0], vec![vec![-1.0, 1.0], vec![1.0]]).unwrap();
    let problem = Problem::from_quasi_polynomial(q);
    let region = Region::new(-3.0, 1.0, -1.0, 20.0).unwrap();
    for name in ["qpmr", "spectral", "newton", "auto"] {
        let res = finder_by_name(name)
            .unwrap()
            .find(&problem, &region)
            .unwrap();
        assert!(res.certified, "{name}: {:?}", res.notes);
        let zero: Vec<_> = res.roots.iter().filter(|r| r.value.norm() < 1e-6).collect();
        assert_eq!(zero.len(), 1, "{name}: {:?}", res.roots);
        assert_eq!(zero[0].multiplicity, 2, "{name}");
        assert!(zero[0].value.norm() < 1e-12, "{name}: {}", zero[0].value);
    }
    // From a single guess near zero.
    let res = NewtonFinder::from_guesses(vec![Complex64::new(0.3, 0.2)])
        .find(&problem, &Region::new(-0.5, 0.5, -0.5, 0.5).unwrap())
        .unwrap();
    assert!(res.certified);
    assert_eq!(res.roots.len(), 1);
    assert_eq!(res.roots[0].multiplicity, 2);
    assert_eq!(res.count, Some(2));
}

#[test]
fn no_spurious_roots_for_the_triangular_system() {
    for &tau in &[5.0, 20.0] {
        let a0 = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -1.0]);
        let a1 = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let sys = LinearDelaySystem::new(a0, vec![DelayedTerm { tau, matrix: a1 }]).unwrap();
        let problem = Problem::from_system(sys);
        let region = Region::new(-3.0, 1.0, -5.0, 5.0).unwrap();
        for name in ["spectral", "qpmr", "newton", "auto"] {
            let res = finder_by_name(name)
                .unwrap()
                .find(&problem, &region)
                .unwrap();
            assert!(res.certified, "{name} tau={tau}: {:?}", res.notes);
            assert_eq!(res.roots.len(), 1, "{name} tau={tau}: {:?}", res.roots);
            assert!((res.roots[0].value + 1.0).norm() < 1e-12);
            assert_eq!(res.roots[0].multiplicity, 2);
        }
        // The raw collocation does have eigenvalues other than -1 (what the finder must drop).
        let eig =
            spectral::collocation::generator_eigenvalues(problem.system().unwrap(), 10).unwrap();
        assert!(eig
            .iter()
            .any(|e| (e + 1.0).norm() > 1e-3 && region.contains(*e)));
    }
}
