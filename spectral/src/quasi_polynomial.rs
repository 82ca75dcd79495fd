//! Quasi-polynomials `h(s) = sum_j p_j(s) e^{-s tau_j}`.
//!
//! A quasi-polynomial is the characteristic function of a linear delay system with constant
//! delays (Michiels & Niculescu, *Stability and Stabilization of Time-Delay Systems*, SIAM 2007,
//! ch. 1). Each `p_j` is a real polynomial stored by its coefficients in ascending powers of `s`.
//!
//! With `n = max_j deg p_j` and the term of smallest delay called principal, the quasi-polynomial
//! is
//! - *retarded* when only the principal term reaches degree `n`: every right half-plane
//!   `Re s >= c` holds finitely many roots;
//! - *neutral* when another term also reaches degree `n`: roots form chains along the vertical
//!   asymptotes given by the associated difference equation `sum_j a_j e^{-s tau_j} = 0`,
//!   `a_j` the coefficient of `s^n` in `p_j`;
//! - *advanced* when the principal term has degree below `n`: infinitely many roots lie in every
//!   right half-plane, and no method here applies.

use std::fmt;

use num_complex::Complex64;

use crate::error::{check_finite, SpectralError};

/// Two delays closer than this (relative to `max(1, |tau|)`) are the same delay.
pub const DELAY_MERGE_TOLERANCE: f64 = 1e-12;

/// Whether the highest derivative is delayed (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DelayType {
    /// Only the principal (least delayed) term has the highest power of `s`.
    Retarded,
    /// A delayed term shares the highest power of `s` with the principal term.
    Neutral,
    /// A delayed term has a higher power of `s` than the principal term.
    Advanced,
}

impl fmt::Display for DelayType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            DelayType::Retarded => "retarded",
            DelayType::Neutral => "neutral",
            DelayType::Advanced => "advanced",
        })
    }
}

/// `h(s) = sum_j p_j(s) e^{-s tau_j}` with real polynomials `p_j`.
///
/// Invariants kept by [`QuasiPolynomial::new`]: delays are finite, non-negative, strictly
/// increasing (equal delays are merged); no polynomial is zero and none has trailing zero
/// coefficients; at least one term.
#[derive(Debug, Clone, PartialEq)]
pub struct QuasiPolynomial {
    delays: Vec<f64>,
    coefficients: Vec<Vec<f64>>,
    /// For a quasi-polynomial computed in floating point (an expansion of `det M(s)`), a bound
    /// on the error of its coefficients; `None` for the user's exact data.
    error_model: Option<std::sync::Arc<ErrorModel>>,
}

/// A bound on the error of a quasi-polynomial whose coefficients were computed in floating
/// point from a matrix `M(s) = s I - A_0 - sum_k A_k e^{-s tau_k}` (the exact expansion of its
/// determinant, [`crate::LinearDelaySystem::characteristic_quasi_polynomial`]).
///
/// Each coefficient is a sum of signed products of matrix entries (the Leibniz terms), so its
/// rounding error is at most `gamma` times the sum of the products' moduli; summed with the
/// weights `|s|^i |e^{-s tau_j}|`, those moduli make the permanent of `|M|(s)` (entries
/// `|s| delta_ij + |A_0|_ij + sum_k |A_k|_ij e^{-Re(s) tau_k}`). So the computed expansion
/// differs from `det M(s)` by at most `gamma perm |M|(s)`, `gamma = 4 n eps`
/// ([`ErrorModel::bound`]). Cancellation that leaves a coefficient at exactly zero is covered:
/// the bound does not depend on the computed values. The permanent is kept expanded, as terms
/// `c |s|^p e^{-Re(s) d}` with `c >= 0` ([`ErrorModel::Permanent`]); for large systems the
/// product of the row sums of `|M|(s)`, a larger bound, stands in ([`ErrorModel::RowSums`]).
#[derive(Debug, Clone, PartialEq)]
pub enum ErrorModel {
    /// The expanded permanent: for each total delay `d`, the coefficients `c_p >= 0` (ascending
    /// in `p`) of its terms `c_p |s|^p e^{-Re(s) d}`.
    Permanent {
        /// `(d, coefficients)` per total delay.
        terms: Vec<(f64, Vec<f64>)>,
        /// The dimension `n`.
        dim: usize,
    },
    /// `prod_i (|s| + sum_k row_sums[i][k] e^{-Re(s) delays[k]})`.
    RowSums {
        /// `row_sums[i][k]`: the `i`-th row sum of `|A_k|` (`k = 0` for `A_0`).
        row_sums: Vec<Vec<f64>>,
        /// The delays `tau_k` of the matrices (`tau_0 = 0`).
        delays: Vec<f64>,
    },
}

impl ErrorModel {
    /// The bound on `|computed h(s) - det M(s)|` of the type docs.
    pub fn bound(&self, s: Complex64) -> f64 {
        let r = s.norm();
        match self {
            ErrorModel::Permanent { terms, dim } => {
                let sum: f64 = terms
                    .iter()
                    .map(|(d, coefficients)| {
                        let w = if *d == 0.0 { 1.0 } else { (-s.re * d).exp() };
                        coefficients.iter().rev().fold(0.0, |acc, c| acc * r + c) * w
                    })
                    .sum();
                4.0 * *dim as f64 * f64::EPSILON * sum
            }
            ErrorModel::RowSums { row_sums, delays } => {
                let weights: Vec<f64> = delays
                    .iter()
                    .map(|&t| if t == 0.0 { 1.0 } else { (-s.re * t).exp() })
                    .collect();
                let product: f64 = row_sums
                    .iter()
                    .map(|row| r + row.iter().zip(&weights).map(|(a, w)| a * w).sum::<f64>())
                    .product();
                4.0 * row_sums.len() as f64 * f64::EPSILON * product
            }
        }
    }
}

impl QuasiPolynomial {
    /// Builds `sum_j p_j(s) e^{-s tau_j}` from `delays[j] = tau_j` and `coefficients[j]`, the
    /// coefficients of `p_j` in ascending powers of `s`.
    ///
    /// Terms with equal delays are added, zero terms dropped and the rest sorted by delay.
    ///
    /// # Errors
    /// Mismatched lengths, a non-finite value, a negative delay, or a result that is
    /// identically zero.
    pub fn new(delays: Vec<f64>, coefficients: Vec<Vec<f64>>) -> Result<Self, SpectralError> {
        if delays.len() != coefficients.len() {
            return Err(SpectralError::DimensionMismatch {
                what: "number of coefficient rows against number of delays".into(),
                expected: delays.len(),
                found: coefficients.len(),
            });
        }
        for (j, &tau) in delays.iter().enumerate() {
            check_finite(|| format!("delay {j}"), tau)?;
            if tau < 0.0 {
                return Err(SpectralError::NegativeDelay {
                    index: j,
                    value: tau,
                });
            }
        }
        for (j, row) in coefficients.iter().enumerate() {
            for (i, &c) in row.iter().enumerate() {
                check_finite(|| format!("coefficient of s^{i} in term {j}"), c)?;
            }
        }
        let mut order: Vec<usize> = (0..delays.len()).collect();
        order.sort_by(|&a, &b| delays[a].total_cmp(&delays[b]));
        let mut merged_delays: Vec<f64> = Vec::new();
        let mut merged_coefficients: Vec<Vec<f64>> = Vec::new();
        for j in order {
            let tau = delays[j];
            match merged_delays.last() {
                Some(&last) if same_delay(last, tau) => {
                    let row = merged_coefficients.last_mut().expect("rows follow delays");
                    add_into(row, &coefficients[j]);
                }
                _ => {
                    merged_delays.push(tau);
                    merged_coefficients.push(coefficients[j].clone());
                }
            }
        }
        let mut kept_delays = Vec::new();
        let mut kept_coefficients = Vec::new();
        for (tau, mut row) in merged_delays.into_iter().zip(merged_coefficients) {
            while row.last() == Some(&0.0) {
                row.pop();
            }
            if !row.is_empty() {
                kept_delays.push(tau);
                kept_coefficients.push(row);
            }
        }
        if kept_delays.is_empty() {
            return Err(SpectralError::ZeroQuasiPolynomial);
        }
        Ok(Self {
            delays: kept_delays,
            coefficients: kept_coefficients,
            error_model: None,
        })
    }

    /// The same quasi-polynomial, marked as computed in floating point with the error `model`.
    pub fn with_error_model(mut self, model: ErrorModel) -> Self {
        self.error_model = Some(std::sync::Arc::new(model));
        self
    }

    /// The error model, for a quasi-polynomial computed in floating point.
    pub fn error_model(&self) -> Option<&ErrorModel> {
        self.error_model.as_deref()
    }

    /// The delays `tau_j`, strictly increasing.
    pub fn delays(&self) -> &[f64] {
        &self.delays
    }

    /// The coefficients of each `p_j`, ascending in `s`, one row per delay.
    pub fn coefficients(&self) -> &[Vec<f64>] {
        &self.coefficients
    }

    /// The number of terms (distinct delays).
    pub fn num_terms(&self) -> usize {
        self.delays.len()
    }

    /// The largest delay.
    pub fn max_delay(&self) -> f64 {
        *self.delays.last().expect("at least one term")
    }

    /// The degree `n = max_j deg p_j`.
    pub fn degree(&self) -> usize {
        self.coefficients
            .iter()
            .map(|row| row.len() - 1)
            .max()
            .expect("at least one term")
    }

    /// Retarded, neutral or advanced (see the module docs).
    pub fn delay_type(&self) -> DelayType {
        let n = self.degree();
        let principal_degree = self.coefficients[0].len() - 1;
        if principal_degree < n {
            DelayType::Advanced
        } else if self.coefficients[1..].iter().any(|row| row.len() - 1 == n) {
            DelayType::Neutral
        } else {
            DelayType::Retarded
        }
    }

    /// True for a neutral quasi-polynomial.
    pub fn is_neutral(&self) -> bool {
        self.delay_type() == DelayType::Neutral
    }

    /// The associated difference equation of a neutral quasi-polynomial,
    /// `sum_j a_j e^{-s tau_j}` with `a_j` the coefficient of `s^n` in `p_j`, as a
    /// quasi-polynomial of degree zero. `None` unless neutral.
    pub fn associated_difference_equation(&self) -> Option<QuasiPolynomial> {
        if !self.is_neutral() {
            return None;
        }
        let n = self.degree();
        let (delays, coefficients): (Vec<f64>, Vec<Vec<f64>>) = self
            .delays
            .iter()
            .zip(&self.coefficients)
            .filter(|(_, row)| row.len() - 1 == n)
            .map(|(&tau, row)| (tau, vec![row[n]]))
            .unzip();
        QuasiPolynomial::new(delays, coefficients).ok()
    }

    /// `h(s)`.
    pub fn eval(&self, s: Complex64) -> Complex64 {
        self.delays
            .iter()
            .zip(&self.coefficients)
            .map(|(&tau, row)| horner(row, s) * exp_neg(s, tau))
            .sum()
    }

    /// `(h(s), h'(s))`.
    pub fn eval_with_derivative(&self, s: Complex64) -> (Complex64, Complex64) {
        let mut h = Complex64::new(0.0, 0.0);
        let mut dh = Complex64::new(0.0, 0.0);
        for (&tau, row) in self.delays.iter().zip(&self.coefficients) {
            let (p, dp) = horner_with_derivative(row, s);
            let e = exp_neg(s, tau);
            h += p * e;
            dh += (dp - tau * p) * e;
        }
        (h, dh)
    }

    /// `sum_j |p_j(s)| |e^{-s tau_j}|`: the size of the terms that cancel in `h(s)`, the scale
    /// against which a residual `|h(s)|` is judged.
    pub fn eval_scale(&self, s: Complex64) -> f64 {
        self.delays
            .iter()
            .zip(&self.coefficients)
            .map(|(&tau, row)| {
                let mut acc = 0.0;
                let r = s.norm();
                for &c in row.iter().rev() {
                    acc = acc * r + c.abs();
                }
                acc * (-s.re * tau).exp()
            })
            .sum()
    }
}

impl fmt::Display for QuasiPolynomial {
    /// Writes e.g. `(s) + (1) e^{-1 s}`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (j, (&tau, row)) in self.delays.iter().zip(&self.coefficients).enumerate() {
            if j > 0 {
                f.write_str(" + ")?;
            }
            f.write_str("(")?;
            let mut first = true;
            for (i, &c) in row.iter().enumerate().rev() {
                if c == 0.0 {
                    continue;
                }
                let sign = if c < 0.0 { "-" } else { "+" };
                if first {
                    if c < 0.0 {
                        f.write_str("-")?;
                    }
                } else {
                    write!(f, " {sign} ")?;
                }
                first = false;
                let a = c.abs();
                match i {
                    0 => write!(f, "{a}")?,
                    1 if a == 1.0 => f.write_str("s")?,
                    1 => write!(f, "{a} s")?,
                    _ if a == 1.0 => write!(f, "s^{i}")?,
                    _ => write!(f, "{a} s^{i}")?,
                }
            }
            f.write_str(")")?;
            if tau != 0.0 {
                write!(f, " e^(-{tau} s)")?;
            }
        }
        Ok(())
    }
}

fn same_delay(a: f64, b: f64) -> bool {
    (a - b).abs() <= DELAY_MERGE_TOLERANCE * a.abs().max(b.abs()).max(1.0)
}

fn add_into(row: &mut Vec<f64>, other: &[f64]) {
    if row.len() < other.len() {
        row.resize(other.len(), 0.0);
    }
    for (r, &o) in row.iter_mut().zip(other) {
        *r += o;
    }
}

/// `e^{-s tau}`.
#[inline]
pub fn exp_neg(s: Complex64, tau: f64) -> Complex64 {
    if tau == 0.0 {
        Complex64::new(1.0, 0.0)
    } else {
        (-s * tau).exp()
    }
}

/// `p(s)` by Horner's rule, coefficients ascending.
#[inline]
pub fn horner(coefficients: &[f64], s: Complex64) -> Complex64 {
    coefficients
        .iter()
        .rev()
        .fold(Complex64::new(0.0, 0.0), |acc, &c| acc * s + c)
}

/// `(p(s), p'(s))` by Horner's rule, coefficients ascending.
#[inline]
pub fn horner_with_derivative(coefficients: &[f64], s: Complex64) -> (Complex64, Complex64) {
    let mut p = Complex64::new(0.0, 0.0);
    let mut dp = Complex64::new(0.0, 0.0);
    for &c in coefficients.iter().rev() {
        dp = dp * s + p;
        p = p * s + c;
    }
    (p, dp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merges_sorts_and_trims() {
        let q = QuasiPolynomial::new(
            vec![1.0, 0.0, 1.0, 2.0],
            vec![vec![1.0, 0.0], vec![0.0, 1.0], vec![1.0], vec![0.0, 0.0]],
        )
        .unwrap();
        assert_eq!(q.delays(), &[0.0, 1.0]);
        assert_eq!(q.coefficients(), &[vec![0.0, 1.0], vec![2.0]]);
        assert_eq!(q.delay_type(), DelayType::Retarded);
    }

    #[test]
    fn derivative_matches_central_difference() {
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
        let d = 1e-6;
        let fd = (q.eval(s + d) - q.eval(s - d)) / (2.0 * d);
        let (_, dh) = q.eval_with_derivative(s);
        assert!((fd - dh).norm() < 1e-6 * dh.norm());
        assert_eq!(q.delay_type(), DelayType::Neutral);
    }

    #[test]
    fn rejects_bad_input() {
        assert!(matches!(
            QuasiPolynomial::new(vec![0.0], vec![vec![0.0, 0.0]]),
            Err(SpectralError::ZeroQuasiPolynomial)
        ));
        assert!(matches!(
            QuasiPolynomial::new(vec![-1.0], vec![vec![1.0]]),
            Err(SpectralError::NegativeDelay { .. })
        ));
        assert!(matches!(
            QuasiPolynomial::new(vec![0.0], vec![vec![f64::NAN]]),
            Err(SpectralError::NonFinite { .. })
        ));
        assert!(matches!(
            QuasiPolynomial::new(vec![0.0, 1.0], vec![vec![1.0]]),
            Err(SpectralError::DimensionMismatch { .. })
        ));
    }
}
