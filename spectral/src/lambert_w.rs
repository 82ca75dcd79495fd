//! The complex Lambert W function, every branch.
//!
//! `W_k(z)` solves `w e^w = z`; branch `k` is the one of Corless, Gonnet, Hare, Jeffrey and
//! Knuth, "On the Lambert W function", *Adv. Comput. Math.* 5 (1996) 329-359: the branch cuts
//! follow the counter-clockwise continuity convention, so on a cut the value is the limit from
//! above (`Im z -> 0+`). In particular `W_0` is real on `[-1/e, inf)`, `W_{-1}` is real on
//! `[-1/e, 0)`, and the imaginary parts lie in
//! - `(-pi, pi)` for `k = 0`,
//! - `((2k - 2) pi, (2k + 1) pi)` for `k >= 1`,
//! - `((2k - 1) pi, (2k + 2) pi)` for `k <= -1`.
//!
//! The roots of the scalar delay equation `x'(t) = a x(t) + b x(t - tau)` are
//! `a + W_k(b tau e^{-a tau}) / tau`, `k` in `Z` (Asl & Ulsoy, *J. Dyn. Sys. Meas. Control* 125
//! (2003) 215-223), which makes W an independent oracle for the root finders.
//!
//! # Method
//! An initial guess per branch — the branch-point series `-1 +- p - p^2/3 +- 11 p^3/72`,
//! `p = sqrt(2 (e z + 1))`, near `z = -1/e` (taking `+` for `W_0`, and `-` for `W_{-1}` when
//! `Im z >= 0` and for `W_1` when `Im z < 0`); the Taylor series `z - z^2 + 3 z^3 / 2` near 0
//! for `W_0`; otherwise the asymptotic expansion `L1 - L2 + L2 / L1` with
//! `L1 = ln z + 2 pi i k`, `L2 = ln L1` — followed by Halley's iteration
//! `w <- w - f / (e^w (w + 1) - (w + 2) f / (2 w + 2))`, `f = w e^w - z`, which converges
//! cubically.

use num_complex::Complex64;

const MAX_ITERATIONS: usize = 100;

/// `W_k(z)`, the branch `k` of the Lambert W function (see the module docs).
///
/// `W_0(0) = 0`; for `k != 0`, `W_k(0)` is `-inf` (returned as `-inf + 0 i`). Non-finite `z`
/// gives NaN.
///
/// ```
/// use spectral::lambert_w::lambert_w;
/// use spectral::Complex64;
/// let w = lambert_w(0, Complex64::new(1.0, 0.0));
/// assert!((w.re - 0.5671432904097838).abs() < 1e-15);
/// ```
pub fn lambert_w(k: i64, z: Complex64) -> Complex64 {
    if !(z.re.is_finite() && z.im.is_finite()) {
        return Complex64::new(f64::NAN, f64::NAN);
    }
    if z == Complex64::new(0.0, 0.0) {
        return if k == 0 {
            z
        } else {
            Complex64::new(f64::NEG_INFINITY, 0.0)
        };
    }
    let mut w = initial_guess(k, z);
    for _ in 0..MAX_ITERATIONS {
        let ew = w.exp();
        let f = w * ew - z;
        let wp1 = w + 1.0;
        let denom = ew * wp1 - (w + 2.0) * f / (2.0 * wp1);
        if denom == Complex64::new(0.0, 0.0) || !denom.is_finite() {
            break;
        }
        let step = f / denom;
        w -= step;
        if step.norm() <= 4.0 * f64::EPSILON * (1.0 + w.norm()) {
            break;
        }
    }
    w
}

fn initial_guess(k: i64, z: Complex64) -> Complex64 {
    let e = std::f64::consts::E;
    let near_branch_point = (z + 1.0 / e).norm() < 0.3;
    let p = (2.0 * (e * z + 1.0)).sqrt();
    let branch_series = |sign: f64| -1.0 + sign * p - p * p / 3.0 + sign * 11.0 / 72.0 * p * p * p;
    match k {
        0 if near_branch_point => branch_series(1.0),
        0 if z.norm() < 0.5 => z - z * z + 1.5 * z * z * z,
        0 if z.norm() < 3.0 && (z + 1.0).norm() > 0.5 => {
            // Winitzki's approximation, good for moderate |z| away from z = -1.
            let l = (z + 1.0).ln();
            l * (1.0 - (l + 1.0).ln() / (l + 2.0))
        }
        -1 if near_branch_point && z.im >= 0.0 => branch_series(-1.0),
        1 if near_branch_point && z.im < 0.0 => branch_series(-1.0),
        _ => {
            let l1 = z.ln() + Complex64::new(0.0, 2.0 * std::f64::consts::PI * k as f64);
            let l2 = l1.ln();
            l1 - l2 + l2 / l1
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_on_a_few_points() {
        for &z in &[
            Complex64::new(1.0, 0.0),
            Complex64::new(-0.2, 0.0),
            Complex64::new(-0.36, 0.01),
            Complex64::new(10.0, -3.0),
        ] {
            for k in -3..=3 {
                let w = lambert_w(k, z);
                assert!(
                    (w * w.exp() - z).norm() < 1e-13 * (1.0 + z.norm()),
                    "k={k} z={z}"
                );
            }
        }
    }
}
