//! [`Characteristic`] for a quasi-polynomial `h(s) = sum_j p_j(s) e^{-s tau_j}`: derivatives
//! of any order, grid rows, the rounding floor, the Cauchy bound on root moduli.

use num_complex::Complex64;

use super::{neutral, Characteristic, RowEvaluator, MAX_DERIVATIVE_ORDER};
use crate::quasi_polynomial::{exp_neg, DelayType, QuasiPolynomial};

impl Characteristic for QuasiPolynomial {
    fn degree(&self) -> usize {
        QuasiPolynomial::degree(self)
    }

    fn delay_span(&self) -> f64 {
        self.max_delay() - self.delays()[0]
    }

    fn max_delay(&self) -> f64 {
        QuasiPolynomial::max_delay(self)
    }

    fn delay_type(&self) -> DelayType {
        QuasiPolynomial::delay_type(self)
    }

    fn derivatives(&self, s: Complex64, order: usize, out: &mut [Complex64]) {
        debug_assert!(order <= MAX_DERIVATIVE_ORDER);
        derivatives(self, s, order, out);
    }

    fn eval(&self, s: Complex64) -> Complex64 {
        QuasiPolynomial::eval(self, s)
    }

    fn eval_with_derivative(&self, s: Complex64) -> (Complex64, Complex64) {
        QuasiPolynomial::eval_with_derivative(self, s)
    }

    fn scale(&self, s: Complex64) -> f64 {
        self.eval_scale(s)
    }

    fn rounding_floor(&self, s: Complex64) -> f64 {
        expansion_rounding_floor(self, s)
    }

    fn modulus_bound(&self, c: f64) -> f64 {
        cauchy_bound(self, c, 0.0)
    }

    fn chain_bound(&self) -> Option<(f64, bool)> {
        neutral::chain_bound(self)
    }

    fn as_quasi_polynomial(&self) -> Option<&QuasiPolynomial> {
        Some(self)
    }

    fn row_evaluator<'a>(&'a self, xs: &[f64]) -> Box<dyn RowEvaluator + 'a> {
        Box::new(GridEvaluator::new(self, xs.to_vec()))
    }
}

/// The rounding floor of a quasi-polynomial (the root verification's module docs,
/// [`crate::roots::verify`]).
fn expansion_rounding_floor(q: &QuasiPolynomial, s: Complex64) -> f64 {
    let k = 4.0 * (q.degree() + q.num_terms()) as f64;
    // Each term's size, weighted by 1 + |s| tau_j: the product s tau_j is rounded, so the
    // phase of e^{-s tau_j} is off by up to eps |s| tau_j (large far up the imaginary axis).
    let r = s.norm();
    let weighted: f64 = q
        .delays()
        .iter()
        .zip(q.coefficients())
        .map(|(&tau, row)| {
            let p = row.iter().rev().fold(0.0, |acc, c| acc * r + c.abs());
            p * (-s.re * tau).exp() * (1.0 + r * tau)
        })
        .sum();
    let evaluation = k * f64::EPSILON * weighted;
    match q.error_model() {
        Some(m) => evaluation.max(m.bound(s)),
        None => evaluation,
    }
}

/// The bound `R(c)` of [`crate::roots::rightmost()`]'s module docs from the coefficients.
///
/// `d_floor` is a lower bound on `|D(s) e^{s tau_0} / a_0|` over `Re s >= c` known otherwise
/// (for commensurate delays, [`super::CommensurateDifference::min_modulus`]); the larger of it
/// and the triangle inequality's `1 - sum_{j>=1} |a_j / a_0| e^{-c r_j}` is used.
pub(crate) fn cauchy_bound(q: &QuasiPolynomial, c: f64, d_floor: f64) -> f64 {
    let n = q.degree();
    let lead = q.coefficients()[0].get(n).copied().unwrap_or(0.0).abs();
    if lead == 0.0 {
        return f64::INFINITY;
    }
    let tau0 = q.delays()[0];
    let mut b = vec![0.0; n];
    let mut d = 1.0;
    for (j, (&tau, row)) in q.delays().iter().zip(q.coefficients()).enumerate() {
        let w = (-c * (tau - tau0)).exp();
        for (i, &ci) in row.iter().enumerate().take(n) {
            b[i] += ci.abs() / lead * w;
        }
        if j > 0 && row.len() > n {
            d -= row[n].abs() / lead * w;
        }
    }
    let d = if d.is_nan() { d_floor } else { d.max(d_floor) };
    if d.is_nan() || d <= 0.0 || b.iter().any(|x| !x.is_finite()) {
        return f64::INFINITY;
    }
    for bi in b.iter_mut() {
        *bi /= d;
    }
    let f = |r: f64| {
        let mut acc = 1.0;
        for &bi in b.iter().rev() {
            acc = acc * r - bi;
        }
        // acc = r^n - sum b_i r^i
        acc
    };
    let mut hi = 1.0 + b.iter().cloned().fold(0.0, f64::max);
    let sum: f64 = b.iter().sum();
    hi = hi.min(sum.max(1.0));
    if f(hi) < 0.0 {
        hi = 1.0 + b.iter().cloned().fold(0.0, f64::max);
    }
    let mut lo = 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) >= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// `h(s), h'(s), ..., h^{(order)}(s)` into `out[0..=order]`.
///
/// `d^k/ds^k [p(s) e^{-s tau}] = e^{-s tau} sum_{i<=k} C(k, i) p^{(i)}(s) (-tau)^{k-i}`, with the
/// `p^{(i)}(s) = i! t_i` from the Taylor coefficients `t_i` of `p` at `s` (repeated synthetic
/// division).
fn derivatives(q: &QuasiPolynomial, s: Complex64, order: usize, out: &mut [Complex64]) {
    debug_assert!(out.len() > order);
    for o in out.iter_mut().take(order + 1) {
        *o = Complex64::new(0.0, 0.0);
    }
    let mut taylor: Vec<Complex64> = Vec::new();
    for (&tau, row) in q.delays().iter().zip(q.coefficients()) {
        // Taylor coefficients of p at s up to `order`.
        taylor.clear();
        taylor.extend(row.iter().map(|&c| Complex64::new(c, 0.0)));
        let deg = taylor.len() - 1;
        let mut pd = [Complex64::new(0.0, 0.0); 16];
        let needed = order.min(deg);
        for (i, slot) in pd.iter_mut().enumerate().take(needed + 1) {
            // Synthetic division by (x - s) over taylor[i..]; the remainder is t_i.
            let mut acc = Complex64::new(0.0, 0.0);
            for j in (i..=deg).rev() {
                acc = acc * s + taylor[j];
                taylor[j] = acc;
            }
            // taylor[i] now holds t_i; taylor[i+1..] the quotient.
            *slot = taylor[i] * factorial(i);
        }
        let e = exp_neg(s, tau);
        for (k, o) in out.iter_mut().enumerate().take(order + 1) {
            let mut acc = Complex64::new(0.0, 0.0);
            for (i, &p) in pd.iter().enumerate().take(k.min(needed) + 1) {
                acc += p * (binomial(k, i) * (-tau).powi((k - i) as i32));
            }
            *o += acc * e;
        }
    }
}

fn factorial(n: usize) -> f64 {
    (1..=n).map(|k| k as f64).product()
}

fn binomial(n: usize, k: usize) -> f64 {
    let mut r = 1.0;
    for i in 0..k {
        r = r * (n - i) as f64 / (i + 1) as f64;
    }
    r
}

/// Precomputed data to evaluate `h` on the points `x_i + i y` of one grid row cheaply:
/// `e^{-(x + i y) tau} = e^{-x tau} e^{-i y tau}` factorises, so a row costs one complex
/// exponential per delay plus one real exponential per column and delay (shared by all rows).
struct GridEvaluator<'a> {
    q: &'a QuasiPolynomial,
    xs: Vec<f64>,
    /// `exp_x[j * nx + i] = e^{-x_i tau_j}`.
    exp_x: Vec<f64>,
}

impl<'a> GridEvaluator<'a> {
    fn new(q: &'a QuasiPolynomial, xs: Vec<f64>) -> Self {
        let nx = xs.len();
        let mut exp_x = vec![0.0; q.num_terms() * nx];
        for (j, &tau) in q.delays().iter().enumerate() {
            for (i, &x) in xs.iter().enumerate() {
                exp_x[j * nx + i] = if tau == 0.0 { 1.0 } else { (-x * tau).exp() };
            }
        }
        Self { q, xs, exp_x }
    }

    /// `Re h(x_i + i y)` for every column `i`, into `out`.
    fn real_row(&self, y: f64, out: &mut [f64]) {
        let nx = self.xs.len();
        let phases: Vec<Complex64> = self
            .q
            .delays()
            .iter()
            .map(|&tau| Complex64::from_polar(1.0, -y * tau))
            .collect();
        for (i, o) in out.iter_mut().enumerate().take(nx) {
            let s = Complex64::new(self.xs[i], y);
            let mut h = Complex64::new(0.0, 0.0);
            for (j, row) in self.q.coefficients().iter().enumerate() {
                let p = row
                    .iter()
                    .rev()
                    .fold(Complex64::new(0.0, 0.0), |acc, &c| acc * s + c);
                h += p * phases[j] * self.exp_x[j * nx + i];
            }
            *o = h.re;
        }
    }
}

impl RowEvaluator for GridEvaluator<'_> {
    fn real_row(&self, y: f64, out: &mut [f64]) {
        GridEvaluator::real_row(self, y, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_match_eval_with_derivative_and_differences() {
        let q = QuasiPolynomial::new(
            vec![0.0, 1.3, 3.5],
            vec![
                vec![20.1, 0.0, 0.2, 1.5],
                vec![0.0, -2.1, 0.0, 1.0],
                vec![0.0, 3.2],
            ],
        )
        .unwrap();
        let s = Complex64::new(0.3, 2.0);
        let mut d = [Complex64::new(0.0, 0.0); 4];
        derivatives(&q, s, 3, &mut d);
        let (h, dh) = q.eval_with_derivative(s);
        assert!((d[0] - h).norm() < 1e-12 * h.norm());
        assert!((d[1] - dh).norm() < 1e-12 * dh.norm());
        let e = 1e-4;
        let mut dp = [Complex64::new(0.0, 0.0); 4];
        let mut dm = [Complex64::new(0.0, 0.0); 4];
        derivatives(&q, s + e, 3, &mut dp);
        derivatives(&q, s - e, 3, &mut dm);
        let fd2 = (dp[1] - dm[1]) / (2.0 * e);
        let fd3 = (dp[2] - dm[2]) / (2.0 * e);
        assert!((fd2 - d[2]).norm() < 1e-6 * d[2].norm());
        assert!((fd3 - d[3]).norm() < 1e-6 * d[3].norm());
    }

    #[test]
    fn grid_row_matches_eval() {
        let q = QuasiPolynomial::new(vec![0.0, 1.0], vec![vec![0.0, 1.0], vec![1.0]]).unwrap();
        let xs = vec![-1.0, 0.0, 0.5];
        let g = GridEvaluator::new(&q, xs.clone());
        let mut out = vec![0.0; 3];
        g.real_row(2.0, &mut out);
        for (i, &x) in xs.iter().enumerate() {
            let h = q.eval(Complex64::new(x, 2.0));
            assert!((h.re - out[i]).abs() < 1e-13 * (1.0 + h.norm()));
        }
    }
}
