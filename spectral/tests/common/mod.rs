//! Shared test problems (oracles come from closed forms, never from the code under test).
#![allow(dead_code)]

use nalgebra::DMatrix;
use spectral::{Complex64, DelayedTerm, LinearDelaySystem, QuasiPolynomial};

pub const KA: f64 = 320.0;
pub const BA: f64 = 0.01;
pub const JA: f64 = 0.009;
pub const K1: f64 = 6420.0;
pub const B1: f64 = 90.0;
pub const J1: f64 = 0.045;

/// `(g_p, g_v, tau)` of the classical DR (branch 2) or the extended DR (alpha = 1, branch 2).
pub fn tuning(wbar: f64, extended: bool) -> (f64, f64, f64) {
    let w = wbar * (KA / JA).sqrt();
    let two_pi = 2.0 * std::f64::consts::PI;
    if extended {
        (KA - JA * w * w, BA, two_pi / w)
    } else {
        let gv = ((BA * w).powi(2) + (KA - JA * w * w).powi(2)).sqrt() / w;
        let tau = ((KA - JA * w * w).atan2(BA * w) + two_pi) / w;
        (0.0, gv, tau)
    }
}

/// The coupled system of design.md section 2.
pub fn coupled_system(wbar: f64, extended: bool) -> LinearDelaySystem {
    let (gp, gv, tau) = tuning(wbar, extended);
    let a0 = DMatrix::from_row_slice(
        4,
        4,
        &[
            0.0,
            1.0,
            0.0,
            0.0,
            -(KA - gp) / JA,
            -BA / JA,
            KA / JA,
            BA / JA,
            0.0,
            0.0,
            0.0,
            1.0,
            (KA - gp) / J1,
            BA / J1,
            -(KA + K1) / J1,
            -(BA + B1) / J1,
        ],
    );
    let mut a1 = DMatrix::zeros(4, 4);
    a1[(1, 1)] = gv / JA;
    a1[(3, 1)] = -gv / J1;
    LinearDelaySystem::new(a0, vec![DelayedTerm { tau, matrix: a1 }]).unwrap()
}

/// The paper's quasi-polynomial written out by hand (an oracle for the expansion).
pub fn coupled_quasi_polynomial(wbar: f64, extended: bool) -> QuasiPolynomial {
    let (gp, gv, tau) = tuning(wbar, extended);
    let p0 = vec![
        K1 * (KA - gp) / (JA * J1),
        (B1 * (KA - gp) + BA * K1) / (JA * J1),
        (KA - gp) / JA + (KA + K1) / J1 + BA * B1 / (JA * J1),
        BA / JA + (BA + B1) / J1,
        1.0,
    ];
    let p1 = vec![0.0, -gv * K1 / (JA * J1), -gv * B1 / (JA * J1), -gv / JA];
    QuasiPolynomial::new(vec![0.0, tau], vec![p0, p1]).unwrap()
}

/// `s + e^{-s}`.
pub fn s_plus_exp() -> QuasiPolynomial {
    QuasiPolynomial::new(vec![0.0, 1.0], vec![vec![0.0, 1.0], vec![1.0]]).unwrap()
}

/// The neutral example of design.md section 6.
pub fn neutral_example() -> QuasiPolynomial {
    QuasiPolynomial::new(
        vec![0.0, 1.3, 3.5, 4.3],
        vec![
            vec![20.1, 0.0, 0.2, 1.5],
            vec![0.0, -2.1, 0.0, 1.0],
            vec![0.0, 3.2],
            vec![1.4],
        ],
    )
    .unwrap()
}

/// Scalar `x' = a x + b x(t - tau)`: `s - a - b e^{-s tau}`.
pub fn scalar(a: f64, b: f64, tau: f64) -> QuasiPolynomial {
    QuasiPolynomial::new(vec![0.0, tau], vec![vec![-a, 1.0], vec![-b]]).unwrap()
}

/// Every root of the scalar equation with `Im` in `[im_min, im_max]`, by Lambert W.
pub fn scalar_roots_lambert(a: f64, b: f64, tau: f64, im_min: f64, im_max: f64) -> Vec<Complex64> {
    let z = Complex64::new(b * tau * (-a * tau).exp(), 0.0);
    let kmax = ((im_max.abs().max(im_min.abs()) * tau) / (2.0 * std::f64::consts::PI)) as i64 + 3;
    let mut out: Vec<Complex64> = Vec::new();
    for k in -kmax..=kmax {
        let w = spectral::lambert_w::lambert_w(k, z);
        let s = a + w / tau;
        if s.re.is_finite() && !out.iter().any(|o| (o - s).norm() < 1e-9 * (1.0 + s.norm())) {
            out.push(s);
        }
    }
    out
}

/// Largest distance from each expected root to the nearest found one, relative to `1 + |s|`.
pub fn max_rel_distance(expected: &[Complex64], found: &[Complex64]) -> f64 {
    expected
        .iter()
        .map(|e| {
            found
                .iter()
                .map(|f| (f - e).norm() / (1.0 + e.norm()))
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}
