//! A bound on the moduli of the roots right of a line, from the Perron root.
//!
//! A root `s` with `Re s >= c` has `s v = (A0 + sum_k A_k e^{-s tau_k}) v` for some `v != 0`,
//! so `|s| |v| <= B(c) |v|` entrywise with the non-negative matrix
//! `B(c) = |A0| + sum_k |A_k| e^{-c tau_k}`. By the subinvariance theorem of Perron-Frobenius
//! theory (Horn & Johnson, *Matrix Analysis*, 2nd ed., CUP 2013, thm. 8.1.26, 8.3.2)
//! `|s| <= rho(B(c))`, and for every positive vector `x` the Collatz-Wielandt bound
//! `rho(B) <= max_i (B x)_i / x_i` holds. So any positive `x` gives a rigorous bound; power
//! iterations on `B + I` (primitive, so they converge) make it tight. This is much smaller than
//! an induced norm of `B` for a mechanical system, whose rows mix stiffnesses (`k/J`) and
//! ones: for a chain the bound is near the top natural frequency, not its square.

use super::SparseDelaySystem;

/// `max_i (B(c) x)_i / x_i` after power iterations (module docs): an upper bound on `|s|` over
/// the roots with `Re s >= c` (`+inf` if `B(c)` is not finite).
pub fn modulus_bound(system: &SparseDelaySystem, c: f64) -> f64 {
    let n = system.dim();
    let weights: Vec<f64> = system
        .delayed()
        .iter()
        .map(|t| (-c * t.tau).exp())
        .collect();
    if weights.iter().any(|w| !w.is_finite()) {
        return f64::INFINITY;
    }
    let apply = |x: &[f64], y: &mut [f64]| {
        y.iter_mut().for_each(|v| *v = 0.0);
        for (i, j, v) in system.a0().triplets() {
            y[i] += v.abs() * x[j];
        }
        for (t, w) in system.delayed().iter().zip(&weights) {
            for (i, j, v) in t.matrix.triplets() {
                y[i] += v.abs() * w * x[j];
            }
        }
    };
    let mut x = vec![1.0; n];
    let mut y = vec![0.0; n];
    let mut best = f64::INFINITY;
    for _ in 0..200 {
        apply(&x, &mut y);
        let bound = y.iter().zip(&x).map(|(b, a)| b / a).fold(0.0, f64::max);
        best = best.min(bound);
        // Power step on B + I (keeps x positive, and converges for reducible B too).
        let mut norm = 0.0f64;
        for (a, b) in x.iter_mut().zip(&y) {
            *a += b;
            norm = norm.max(*a);
        }
        if norm == 0.0 || !norm.is_finite() {
            break;
        }
        x.iter_mut().for_each(|a| *a = (*a / norm).max(1e-300));
    }
    best
}
