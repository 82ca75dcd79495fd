//! Every root of `x' = a x + b x(t - tau)` in a region, against Lambert W, by every finder.
mod common;

use common::{max_rel_distance, scalar, scalar_roots_lambert};
use spectral::roots::{NewtonFinder, Qpmr, SpectralFinder};
use spectral::{Complex64, Problem, Region, RootFinder};

const CASES: [(f64, f64, f64); 8] = [
    (0.0, -1.0, 1.0),
    (-1.0, 0.5, 2.0),
    (0.5, -2.0, 0.7),
    (-2.0, -3.0, 0.3),
    (1.0, 1.0, 1.0),
    (0.0, -0.2, 5.0),
    (-0.5, 2.0, 1.5),
    (0.3, -1.0 / std::f64::consts::E, 1.0),
];

fn check(finder: &dyn RootFinder, a: f64, b: f64, tau: f64) {
    let q = scalar(a, b, tau);
    let region = Region::new(-6.0, 3.0, 0.0, 40.0).unwrap();
    let expected: Vec<Complex64> = scalar_roots_lambert(a, b, tau, -1.0, 41.0)
        .into_iter()
        .filter(|s| s.re >= -6.0 && s.re <= 3.0 && s.im >= -1e-12 && s.im <= 40.0)
        .filter(|s| s.re > -5.9 && s.re < 2.9 && s.im < 39.9)
        .collect();
    let result = finder
        .find(&Problem::from_quasi_polynomial(q), &region)
        .unwrap();
    assert!(
        result.certified,
        "{} on ({a}, {b}, {tau}): {:?}",
        finder.name(),
        result.notes
    );
    let found: Vec<Complex64> = result.roots.iter().map(|r| r.value).collect();
    let err = max_rel_distance(&expected, &found);
    assert!(
        err < 1e-12,
        "{} on ({a}, {b}, {tau}): error {err}",
        finder.name()
    );
    // Nothing spurious: every root found is a Lambert root.
    let all = scalar_roots_lambert(a, b, tau, -1.0, 45.0);
    assert!(max_rel_distance(&found, &all) < 1e-12);
    assert!(result.count.unwrap() >= expected.len());
}

#[test]
fn qpmr_finds_every_lambert_root() {
    for &(a, b, tau) in &CASES {
        check(&Qpmr::default(), a, b, tau);
    }
}

#[test]
fn spectral_finds_every_lambert_root() {
    for &(a, b, tau) in &CASES {
        check(&SpectralFinder::default(), a, b, tau);
    }
}

#[test]
fn newton_from_perturbed_guesses() {
    for &(a, b, tau) in &CASES {
        let exact = scalar_roots_lambert(a, b, tau, -1.0, 41.0);
        let guesses: Vec<Complex64> = exact
            .iter()
            .enumerate()
            .map(|(i, s)| s + Complex64::from_polar(0.02 * (1.0 + s.norm()).min(3.0), i as f64))
            .collect();
        check(&NewtonFinder::from_guesses(guesses), a, b, tau);
    }
}
