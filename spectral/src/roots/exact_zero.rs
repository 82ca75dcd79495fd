//! Exact roots at zero.
//!
//! A root at `s = 0` is decided exactly where the data allow it: for a quasi-polynomial,
//! `h(0) = sum_j p_j(0)` summed without rounding is zero; for a linear system, `M(0) =
//! -(A0 + sum_k A_k)` (formed without rounding) has a null vector with dyadic entries (the rigid
//! modes of mechanical systems, `x' = 0`, `x' = -x + x(t - 1)`) for which `M(0) v = 0` holds
//! exactly ([`exact_zero_root`]). A system with such a root is not asymptotically stable,
//! whatever rounding does to the computed abscissa.

use nalgebra::DMatrix;

use crate::linear_system::LinearDelaySystem;
use crate::quasi_polynomial::QuasiPolynomial;

/// Why `s = 0` is an exact root of the problem, when it provably is (module docs).
///
/// `q` is the quasi-polynomial as given by the user (not an expansion with rounding);
/// `system` the linear system as given. Either may be absent.
pub fn exact_zero_root(
    q: Option<&QuasiPolynomial>,
    system: Option<&LinearDelaySystem>,
) -> Option<String> {
    if let Some(q) = q {
        let constants: Vec<f64> = q
            .coefficients()
            .iter()
            .map(|row| row.first().copied().unwrap_or(0.0))
            .collect();
        if exact_sum_is_zero(&constants) {
            return Some(
                "s = 0 is an exact root: the constant terms of h sum to exactly 0".to_string(),
            );
        }
    }
    if let Some(sys) = system {
        if let Some(v) = exact_null_vector(sys) {
            return Some(format!(
                "s = 0 is an exact root: M(0) = -(A0 + sum A_k) has the exact null vector {v:?}"
            ));
        }
    }
    None
}

/// `-(A0 + sum_k A_k)` when every sum is exact in floating point, else `None`.
fn exact_m0(sys: &LinearDelaySystem) -> Option<DMatrix<f64>> {
    let n = sys.dim();
    let mut m = sys.a0().clone();
    for t in sys.delayed() {
        for i in 0..n {
            for j in 0..n {
                let (s, e) = two_sum(m[(i, j)], t.matrix[(i, j)]);
                if e != 0.0 || !s.is_finite() {
                    return None;
                }
                m[(i, j)] = s;
            }
        }
    }
    Some(-m)
}

/// A dyadic null vector `v` with `M(0) v = 0` exactly (module docs), found by rounding the
/// smallest right singular vector and checking the products without rounding.
fn exact_null_vector(sys: &LinearDelaySystem) -> Option<Vec<f64>> {
    let m0 = exact_m0(sys)?;
    let n = m0.nrows();
    if n > 64 {
        return None;
    }
    if m0.iter().all(|&x| x == 0.0) {
        let mut v = vec![0.0; n];
        v[0] = 1.0;
        return Some(v);
    }
    let svd = m0.clone().svd(false, true);
    let vt = svd.v_t?;
    let (k, smallest) = svd
        .singular_values
        .iter()
        .copied()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    let largest = svd.singular_values.iter().copied().fold(0.0, f64::max);
    if smallest > 1e-8 * largest {
        return None;
    }
    let raw: Vec<f64> = (0..n).map(|j| vt[(k, j)]).collect();
    let big = raw
        .iter()
        .copied()
        .fold(0.0f64, |a, x| if x.abs() > a.abs() { x } else { a });
    if big == 0.0 {
        return None;
    }
    for bits in [0, 1, 2, 3, 4, 6, 8, 10, 12] {
        let scale = (1u64 << bits) as f64;
        let v: Vec<f64> = raw
            .iter()
            .map(|x| (x / big * scale).round() / scale)
            .collect();
        if v.iter().all(|&x| x == 0.0) {
            continue;
        }
        let exact = (0..n).all(|i| {
            let mut terms = Vec::with_capacity(2 * n);
            for (j, &vj) in v.iter().enumerate() {
                let (p, e) = two_product(m0[(i, j)], vj);
                terms.push(p);
                terms.push(e);
            }
            exact_sum_is_zero(&terms)
        });
        if exact {
            return Some(v);
        }
    }
    None
}

/// `a + b = s + e` exactly (Knuth's TwoSum).
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    let e = (a - (s - bb)) + (b - bb);
    (s, e)
}

/// `a b = p + e` exactly (with a fused multiply-add), barring underflow.
fn two_product(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

/// Whether the exact sum of `terms` is zero: Shewchuk's error-free expansion sum (Shewchuk,
/// "Adaptive precision floating-point arithmetic", *Discrete Comput. Geom.* 18 (1997) 305-363).
fn exact_sum_is_zero(terms: &[f64]) -> bool {
    if terms.iter().any(|t| !t.is_finite()) {
        return false;
    }
    let mut partials: Vec<f64> = Vec::new();
    for &x in terms {
        let mut x = x;
        let mut kept = 0;
        for i in 0..partials.len() {
            let y = partials[i];
            let (hi, lo) = if x.abs() < y.abs() {
                two_sum(y, x)
            } else {
                two_sum(x, y)
            };
            if lo != 0.0 {
                partials[kept] = lo;
                kept += 1;
            }
            x = hi;
            if !x.is_finite() {
                return false;
            }
        }
        partials.truncate(kept);
        partials.push(x);
    }
    partials.iter().all(|&p| p == 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_sums() {
        assert!(exact_sum_is_zero(&[1.0, -1.0]));
        assert!(exact_sum_is_zero(&[0.1, 0.2, -0.1, -0.2]));
        assert!(!exact_sum_is_zero(&[0.1, 0.2, -0.3]));
        assert!(!exact_sum_is_zero(&[1e16, 1.0, -1e16]));
        assert!(exact_sum_is_zero(&[]));
    }
}
