//! The paper's coupled system: expansion, QPmR against spectral + Newton, certified rightmost.
mod common;

use common::{coupled_quasi_polynomial, coupled_system};
use spectral::roots::{rightmost, rightmost_with_guesses, NewtonFinder, Qpmr, SpectralFinder};
use spectral::{Complex64, Problem, Region, RootFinder};

const WBARS: [f64; 3] = [0.5, 1.0, 2.67];

#[test]
fn expansion_matches_the_hand_derived_quasi_polynomial() {
    for &wbar in &WBARS {
        for extended in [false, true] {
            let q = coupled_system(wbar, extended).characteristic_quasi_polynomial();
            let oracle = coupled_quasi_polynomial(wbar, extended);
            for &s in &[Complex64::new(-3.0, 50.0), Complex64::new(1.0, 400.0)] {
                let (a, b) = (q.eval(s), oracle.eval(s));
                assert!((a - b).norm() <= 1e-12 * oracle.eval_scale(s));
            }
        }
    }
}

#[test]
fn qpmr_and_spectral_newton_agree_and_certify() {
    let region = Region::new(-200.0, 20.0, 0.0, 3000.0).unwrap();
    for &wbar in &WBARS {
        for extended in [false, true] {
            let problem = Problem::from_system(coupled_system(wbar, extended));
            let a = Qpmr::default().find(&problem, &region).unwrap();
            let b = NewtonFinder::refining(Box::new(SpectralFinder::default()))
                .find(&problem, &region)
                .unwrap();
            let tag = format!("wbar={wbar} extended={extended}");
            assert!(a.certified, "qpmr {tag}: {:?}", a.notes);
            assert!(b.certified, "spectral+newton {tag}: {:?}", b.notes);
            assert_eq!(a.roots.len(), b.roots.len(), "{tag}");
            for (x, y) in a.roots.iter().zip(&b.roots) {
                assert!(
                    (x.value - y.value).norm() <= 1e-9 * (1.0 + x.value.norm()),
                    "{tag}: {} vs {}",
                    x.value,
                    y.value
                );
            }
            // Each root is a root of the hand-derived quasi-polynomial.
            let oracle = coupled_quasi_polynomial(wbar, extended);
            for r in &a.roots {
                assert!(oracle.eval(r.value).norm() <= 1e-10 * oracle.eval_scale(r.value));
            }
        }
    }
}

#[test]
fn rightmost_is_certified_and_matches_qpmr() {
    for &wbar in &WBARS {
        for extended in [false, true] {
            let problem = Problem::from_system(coupled_system(wbar, extended));
            let rm = rightmost(&problem, &Default::default()).unwrap();
            let tag = format!("wbar={wbar} extended={extended}");
            assert!(rm.certified, "{tag}: {:?}", rm.notes);
            // Independent check: QPmR over a wide region right of the abscissa minus 50.
            let region = Region::new(rm.abscissa - 50.0, rm.abscissa + 50.0, 0.0, 3000.0).unwrap();
            let q = Qpmr::default().find(&problem, &region).unwrap();
            assert!(q.certified);
            let top = q.roots[0];
            assert!(
                (top.value.re - rm.abscissa).abs() <= 1e-12 * (1.0 + rm.abscissa.abs()),
                "{tag}: {} vs {}",
                top.value,
                rm.rightmost.expect("rightmost root").value
            );
            assert_eq!(rm.stable, Some(rm.abscissa < 0.0));
            // Restarting from the roots located certifies without a collocation.
            let guesses: Vec<Complex64> = rm.located.iter().map(|r| r.value).collect();
            let again = rightmost_with_guesses(&problem, &guesses, &Default::default()).unwrap();
            assert!(again.certified);
            assert_eq!(again.stats.eigenproblem_size, 0, "{tag}: {:?}", again.notes);
            assert!((again.abscissa - rm.abscissa).abs() <= 1e-12 * (1.0 + rm.abscissa.abs()));
        }
    }
}
