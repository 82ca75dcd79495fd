//! Newton on the characteristic matrix (Jacobi's formula) against roots known in closed form
//! (Lambert W) and against Newton on the exact expansion of `det M(s)`, for systems with several
//! delays; and its quadratic convergence.

use nalgebra::DMatrix;
use num_complex::Complex64;
use spectral::lambert_w::lambert_w;
use spectral::roots::newton::newton;
use spectral::roots::{newton_on_matrix, NewtonOptions};
use spectral::{DelayedTerm, LinearDelaySystem};

#[test]
fn scalar_roots_are_lambert_w_values() {
    // x' = a x + b x(t - tau): roots a + W_k(b tau e^{-a tau}) / tau.
    for &(a, b, tau) in &[(-1.0, 0.5, 1.0), (0.3, -2.0, 0.7), (-0.2, -1.5, 2.5)] {
        let sys = LinearDelaySystem::new(
            DMatrix::from_element(1, 1, a),
            vec![DelayedTerm {
                tau,
                matrix: DMatrix::from_element(1, 1, b),
            }],
        )
        .unwrap();
        for k in 0..4 {
            let exact = a + lambert_w(k, Complex64::new(b * tau * (-a * tau).exp(), 0.0)) / tau;
            let guess = exact * (1.0 + 1e-3) + Complex64::new(1e-3, -1e-3);
            let out = newton_on_matrix(&sys, guess, &NewtonOptions::default());
            let root = out.root().expect("converges");
            assert!(
                (root.value - exact).norm() <= 1e-12 * (1.0 + exact.norm()),
                "({a}, {b}, {tau}) k = {k}: {} vs {exact}",
                root.value
            );
            assert!(root.residual < 1e-13);
        }
    }
}

#[test]
fn agrees_with_newton_on_the_expansion_for_systems_with_three_delays() {
    // A 3 x 3 system with three delays; roots from the expansion's Newton, refined independently.
    let m = |v: [f64; 9]| DMatrix::from_row_slice(3, 3, &v);
    let sys = LinearDelaySystem::new(
        m([-1.0, 0.5, 0.0, 0.2, -2.0, 0.3, 0.0, 0.4, -0.5]),
        vec![
            DelayedTerm {
                tau: 0.4,
                matrix: m([0.3, 0.0, 0.1, 0.0, -0.6, 0.0, 0.2, 0.0, 0.1]),
            },
            DelayedTerm {
                tau: 1.1,
                matrix: m([0.0, 0.2, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, -0.7]),
            },
            DelayedTerm {
                tau: 2.3,
                matrix: m([0.1, 0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.3, 0.0]),
            },
        ],
    )
    .unwrap();
    let q = sys.characteristic_quasi_polynomial();
    let opts = NewtonOptions::default();
    let mut checked = 0;
    for re in [-1.0, -0.5, 0.0] {
        for im in [0.0, 2.0, 5.0, 9.0] {
            let guess = Complex64::new(re, im);
            let Some(a) = newton(&q, guess, &opts).root() else {
                continue;
            };
            if a.multiplicity != 1 {
                continue;
            }
            let b = newton_on_matrix(&sys, a.value + Complex64::new(1e-4, 1e-4), &opts)
                .root()
                .expect("converges from near a simple root");
            assert!(
                (a.value - b.value).norm() <= 1e-11 * (1.0 + a.value.norm()),
                "{} vs {}",
                a.value,
                b.value
            );
            checked += 1;
        }
    }
    assert!(checked >= 6, "only {checked} roots compared");
}

#[test]
fn converges_quadratically() {
    // s + e^{-s} as x' = -x(t - 1): from 1e-2 away, a handful of steps reach rounding.
    let sys = LinearDelaySystem::new(
        DMatrix::zeros(1, 1),
        vec![DelayedTerm {
            tau: 1.0,
            matrix: DMatrix::from_element(1, 1, -1.0),
        }],
    )
    .unwrap();
    let exact = lambert_w(0, Complex64::new(-1.0, 0.0));
    let out = newton_on_matrix(
        &sys,
        exact + Complex64::new(1e-2, 1e-2),
        &NewtonOptions::default(),
    );
    assert!(out.root().is_some());
    assert!(out.iterations <= 7, "{} iterations", out.iterations);
}
