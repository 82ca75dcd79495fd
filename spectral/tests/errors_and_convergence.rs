mod common;

use common::{coupled_system, s_plus_exp};
use spectral::roots::{newton::newton, NewtonOptions, Qpmr, QpmrOptions, SpectralFinder};
use spectral::{
    finder_by_name, Complex64, Problem, QuasiPolynomial, Region, RootFinder, SpectralError,
};

#[test]
fn bad_regions_are_typed_errors() {
    for (a, b, c, d) in [
        (1.0, -1.0, 0.0, 1.0),
        (0.0, 1.0, 2.0, 1.0),
        (0.0, 0.0, 0.0, 1.0),
        (0.0, 1.0, 1.0, 1.0),
        (f64::NAN, 1.0, 0.0, 1.0),
        (0.0, f64::INFINITY, 0.0, 1.0),
    ] {
        assert!(matches!(
            Region::new(a, b, c, d),
            Err(SpectralError::InvalidRegion { .. })
        ));
        // The fields are public: every finder validates again.
        let r = Region {
            re_min: a,
            re_max: b,
            im_min: c,
            im_max: d,
        };
        let p = Problem::from_quasi_polynomial(s_plus_exp());
        for name in ["qpmr", "spectral", "newton", "auto"] {
            let e = finder_by_name(name).unwrap().find(&p, &r);
            assert!(
                matches!(e, Err(SpectralError::InvalidRegion { .. })),
                "{name}"
            );
        }
    }
    let msg = Region::new(1.0, -1.0, 0.0, 1.0).unwrap_err().to_string();
    assert!(msg.contains("re_min"), "{msg}");
}

#[test]
fn bad_problems_and_names_are_typed_errors() {
    assert!(matches!(
        QuasiPolynomial::new(vec![0.0, 1.0], vec![vec![0.0, f64::NAN], vec![1.0]]),
        Err(SpectralError::NonFinite { .. })
    ));
    assert!(matches!(
        QuasiPolynomial::new(vec![0.0, 1.0], vec![vec![0.0, 0.0], vec![]]),
        Err(SpectralError::ZeroQuasiPolynomial)
    ));
    assert!(matches!(
        finder_by_name("bisection"),
        Err(SpectralError::UnknownMethod(_))
    ));
    // Advanced type: no finder applies.
    let adv = QuasiPolynomial::new(vec![0.0, 1.0], vec![vec![1.0], vec![0.0, 1.0]]).unwrap();
    let r = Region::new(-1.0, 1.0, 0.0, 1.0).unwrap();
    for name in ["qpmr", "spectral", "newton", "auto"] {
        let e = finder_by_name(name)
            .unwrap()
            .find(&Problem::from_quasi_polynomial(adv.clone()), &r);
        assert!(
            matches!(e, Err(SpectralError::NotApplicable { .. })),
            "{name}: {e:?}"
        );
    }
    let e = Qpmr {
        options: QpmrOptions {
            grid_step: Some(-1.0),
            ..Default::default()
        },
    }
    .find(&Problem::from_quasi_polynomial(s_plus_exp()), &r);
    assert!(matches!(e, Err(SpectralError::InvalidOption { .. })));
}

#[test]
fn grid_over_budget_is_a_memory_error_and_a_split_grid_still_works() {
    let p = Problem::from_quasi_polynomial(s_plus_exp());
    let huge = Region::new(-10.0, 2.0, 0.0, 1e7).unwrap();
    let e = Qpmr::default().find(&p, &huge);
    assert!(
        matches!(e, Err(SpectralError::MemoryBudget { .. })),
        "{e:?}"
    );
    // A small budget forces tiling; the answer is unchanged.
    let region = Region::new(-10.0, 2.0, 0.0, 100.0).unwrap();
    let tiled = Qpmr {
        options: QpmrOptions {
            max_grid_points: 2_000,
            max_tiles: 1_000,
            ..Default::default()
        },
    }
    .find(&p, &region)
    .unwrap();
    let whole = Qpmr::default().find(&p, &region).unwrap();
    assert!(tiled.certified && whole.certified);
    assert_eq!(tiled.roots.len(), whole.roots.len());
    for (a, b) in tiled.roots.iter().zip(&whole.roots) {
        assert!((a.value - b.value).norm() < 1e-12);
    }
}

#[test]
fn spectral_error_decreases_geometrically_in_n() {
    // Reference: Newton-polished rightmost root (Newton on the exact quasi-polynomial, started
    // from a fine collocation), independent of the coarse eigenvalues measured.
    let sys = coupled_system(1.0, true);
    let q = sys.characteristic_quasi_polynomial();
    let fine = spectral::collocation::generator_eigenvalues(&sys, 40).unwrap();
    let start = fine
        .iter()
        .copied()
        .filter(|e| e.im > 0.0)
        .max_by(|a, b| a.re.total_cmp(&b.re))
        .unwrap();
    let reference = newton(&q, start, &NewtonOptions::default())
        .root()
        .unwrap()
        .value;
    assert!(q.eval(reference).norm() < 1e-12 * q.eval_scale(reference));
    let errors: Vec<f64> = [4usize, 6, 8, 10, 12]
        .iter()
        .map(|&n| {
            spectral::collocation::generator_eigenvalues(&sys, n)
                .unwrap()
                .iter()
                .map(|e| (e - reference).norm())
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    // Geometric decrease: each step of 2 in N divides the error by at least 10, down to 1e-9.
    for w in errors.windows(2) {
        if w[0] > 1e-9 {
            assert!(w[1] < w[0] / 10.0, "errors {errors:?}");
        }
    }
    assert!(
        errors[errors.len() - 1] < 1e-6 * reference.norm(),
        "errors {errors:?}"
    );
}

#[test]
fn spectral_finder_node_override_is_reported() {
    let p = Problem::from_system(coupled_system(1.0, true));
    let r = Region::new(-20.0, 5.0, 0.0, 400.0).unwrap();
    let mut f = SpectralFinder::default();
    f.options.nodes = Some(16);
    let res = f.find(&p, &r).unwrap();
    assert!(res.certified, "{:?}", res.notes);
    assert!(res.stats.eigenproblem_size >= 4 * 17);
    assert!(res.stats.newton_iterations > 0 && res.stats.evaluations > 0);
    assert!(res.notes.iter().any(|n| n.contains("N = 16")));
    let _ = Complex64::new(0.0, 0.0);
}

#[test]
fn qpmr_splits_the_region_when_refining_alone_does_not_certify() {
    // s + e^{-s} on (-20, 2, 0, 200) has 32 roots W_k(-1), k = 0..31 (design.md §6). A grid of
    // step 9 misses most of them; with no refinement allowed, only splitting (which halves the
    // step in each half) can recover them.
    let p = Problem::from_quasi_polynomial(s_plus_exp());
    let region = Region::new(-20.0, 2.0, 0.0, 200.0).unwrap();
    let coarse = |max_splits| Qpmr {
        options: QpmrOptions {
            grid_step: Some(9.0),
            max_refinements: 0,
            max_splits,
            ..Default::default()
        },
    };
    let unsplit = coarse(0).find(&p, &region).unwrap();
    assert!(!unsplit.certified, "a step of 9 should miss roots");
    assert_eq!(unsplit.count, Some(32));
    let split = coarse(6).find(&p, &region).unwrap();
    assert!(split.certified, "{:?}", split.notes);
    assert_eq!(split.roots.len(), 32);
    for k in 0..32 {
        let w = spectral::lambert_w::lambert_w(k, num_complex::Complex64::new(-1.0, 0.0));
        assert!(
            split
                .roots
                .iter()
                .any(|r| (r.value - w).norm() < 1e-12 * (1.0 + w.norm())),
            "W_{k}(-1) = {w} missing"
        );
    }
}
