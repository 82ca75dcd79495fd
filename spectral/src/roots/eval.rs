//! Fast evaluation of quasi-polynomials: derivatives of any order, and whole grid rows.

use num_complex::Complex64;

use crate::quasi_polynomial::{exp_neg, QuasiPolynomial};

/// `h(s), h'(s), ..., h^{(order)}(s)` into `out[0..=order]`.
///
/// `d^k/ds^k [p(s) e^{-s tau}] = e^{-s tau} sum_{i<=k} C(k, i) p^{(i)}(s) (-tau)^{k-i}`, with the
/// `p^{(i)}(s) = i! t_i` from the Taylor coefficients `t_i` of `p` at `s` (repeated synthetic
/// division).
pub(crate) fn derivatives(q: &QuasiPolynomial, s: Complex64, order: usize, out: &mut [Complex64]) {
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
pub(crate) struct GridEvaluator<'a> {
    q: &'a QuasiPolynomial,
    xs: Vec<f64>,
    /// `exp_x[j * nx + i] = e^{-x_i tau_j}`.
    exp_x: Vec<f64>,
}

impl<'a> GridEvaluator<'a> {
    pub(crate) fn new(q: &'a QuasiPolynomial, xs: Vec<f64>) -> Self {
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
    pub(crate) fn real_row(&self, y: f64, out: &mut [f64]) {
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
