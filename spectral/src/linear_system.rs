//! Linear delay systems `x'(t) = A0 x(t) + sum_k A_k x(t - tau_k)`.
//!
//! Substituting `x = v e^{s t}` gives the characteristic matrix
//! `M(s) = s I - A0 - sum_k A_k e^{-s tau_k}`; the roots of the characteristic quasi-polynomial
//! `det M(s)` are the eigenvalues of the system (Hale & Verduyn Lunel, *Introduction to
//! Functional Differential Equations*, Springer 1993, ch. 7).
//!
//! # Exact expansion of `det M(s)`
//! Every entry of `M` is affine in the variables `(s, z_1, ..., z_K)`, `z_k = e^{-s tau_k}`, so
//! `det M` is a polynomial of total degree `n` in them. [`LinearDelaySystem::characteristic_quasi_polynomial`]
//! computes it exactly, without interpolation: the Leibniz sum is evaluated by dynamic programming
//! over the set of columns already used (`O(2^n n)` products of multivariate polynomials), which
//! involves no division. Each monomial `s^a z_1^{m_1} ... z_K^{m_K}` is a term
//! `s^a e^{-s (m_1 tau_1 + ... + m_K tau_K)}`; monomials with the same total delay are merged.
//! Alongside each coefficient the sum of the magnitudes of its contributions is carried, and a
//! coefficient below `(n + 2) * 4 eps` of that sum is cancellation noise and set to zero.

use std::collections::BTreeMap;

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::error::{check_finite, SpectralError};
use crate::quasi_polynomial::{exp_neg, QuasiPolynomial, DELAY_MERGE_TOLERANCE};

pub use crate::budget::{EXPANSION_TERM_BUDGET, EXPANSION_WORK_BUDGET, MAX_EXPANSION_DIM};

/// One delayed term `A_k x(t - tau_k)`.
#[derive(Debug, Clone, PartialEq)]
pub struct DelayedTerm {
    /// The delay `tau_k >= 0`.
    pub tau: f64,
    /// The matrix `A_k`.
    pub matrix: DMatrix<f64>,
}

/// `x'(t) = A0 x(t) + sum_k A_k x(t - tau_k)`, validated: square matrices of one size, finite
/// entries, non-negative delays.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearDelaySystem {
    a0: DMatrix<f64>,
    delayed: Vec<DelayedTerm>,
}

impl LinearDelaySystem {
    /// Builds and validates the system.
    ///
    /// # Errors
    /// A non-square or empty `A0`, an `A_k` of another size, a non-finite entry or delay, or a
    /// negative delay.
    pub fn new(a0: DMatrix<f64>, delayed: Vec<DelayedTerm>) -> Result<Self, SpectralError> {
        let n = a0.nrows();
        if n == 0 || a0.ncols() != n {
            return Err(SpectralError::NotSquare {
                what: "A0".into(),
                rows: a0.nrows(),
                cols: a0.ncols(),
            });
        }

        for (idx, &v) in a0.iter().enumerate() {
            check_finite(|| format!("A0[{}][{}]", idx % n, idx / n), v)?;
        }
        for (k, term) in delayed.iter().enumerate() {
            crate::error::check_delayed_term(
                k,
                term.tau,
                term.matrix.nrows(),
                term.matrix.ncols(),
                n,
            )?;
            for (idx, &v) in term.matrix.iter().enumerate() {
                check_finite(|| format!("A_{}[{}][{}]", k + 1, idx % n, idx / n), v)?;
            }
        }
        Ok(Self { a0, delayed })
    }

    /// The state dimension `n`.
    pub fn dim(&self) -> usize {
        self.a0.nrows()
    }

    /// `A0`.
    pub fn a0(&self) -> &DMatrix<f64> {
        &self.a0
    }

    /// The delayed terms.
    pub fn delayed(&self) -> &[DelayedTerm] {
        &self.delayed
    }

    /// The delays `tau_k` in the order given.
    pub fn delays(&self) -> Vec<f64> {
        self.delayed.iter().map(|t| t.tau).collect()
    }

    /// The largest delay (0 for an ODE).
    pub fn max_delay(&self) -> f64 {
        self.delayed.iter().map(|t| t.tau).fold(0.0, f64::max)
    }

    /// `M(s) = s I - A0 - sum_k A_k e^{-s tau_k}`.
    pub fn characteristic_matrix(&self, s: Complex64) -> DMatrix<Complex64> {
        let n = self.dim();
        let mut m = DMatrix::from_fn(n, n, |i, j| Complex64::from(-self.a0[(i, j)]));
        for i in 0..n {
            m[(i, i)] += s;
        }
        for term in &self.delayed {
            let e = exp_neg(s, term.tau);
            for (dst, &a) in m.iter_mut().zip(term.matrix.iter()) {
                if a != 0.0 {
                    *dst -= e * a;
                }
            }
        }
        m
    }

    /// `M'(s) = I + sum_k tau_k A_k e^{-s tau_k}`.
    pub fn characteristic_matrix_derivative(&self, s: Complex64) -> DMatrix<Complex64> {
        let n = self.dim();
        let mut m = DMatrix::from_fn(n, n, |i, j| {
            Complex64::new(if i == j { 1.0 } else { 0.0 }, 0.0)
        });
        for term in &self.delayed {
            let e = exp_neg(s, term.tau) * term.tau;
            for (dst, &a) in m.iter_mut().zip(term.matrix.iter()) {
                if a != 0.0 {
                    *dst += e * a;
                }
            }
        }
        m
    }

    /// `det M(s)` by LU decomposition (partial pivoting).
    pub fn characteristic_determinant(&self, s: Complex64) -> Complex64 {
        self.characteristic_matrix(s).lu().determinant()
    }

    /// The induced infinity norms `(||A0||, [||A_k||])`, used to bound where roots can lie.
    pub fn matrix_norms(&self) -> (f64, Vec<f64>) {
        (
            inf_norm(&self.a0),
            self.delayed.iter().map(|t| inf_norm(&t.matrix)).collect(),
        )
    }

    /// The exact expansion of `det M(s)` as a quasi-polynomial (see the module docs).
    ///
    /// # Panics
    /// When [`LinearDelaySystem::try_characteristic_quasi_polynomial`] fails: a dimension above
    /// [`MAX_EXPANSION_DIM`], an expansion over its budget, or an overflowing coefficient.
    /// Callers taking user input call the `try_` form first.
    pub fn characteristic_quasi_polynomial(&self) -> QuasiPolynomial {
        match self.try_characteristic_quasi_polynomial() {
            Ok(q) => q,
            Err(e) => panic!("det M(s) expansion: {e}"),
        }
    }

    /// The estimated cost of [`LinearDelaySystem::try_characteristic_quasi_polynomial`]:
    /// `(products, peak_terms)`, the number of products of a monomial by an entry term and the
    /// largest number of monomials held at once. Both are upper bounds computed from the
    /// sparsity pattern in `O(2^n n)` operations, without expanding: the number of monomials of
    /// a partial product over `r` rows is bounded by the sum over its predecessors and by the
    /// number of monomials of degree at most `r` in the variables present (`s` and each `z_k`
    /// whose matrix is not zero).
    pub fn expansion_cost(&self) -> (f64, f64) {
        let n = self.dim();
        if n > MAX_EXPANSION_DIM {
            return (f64::INFINITY, f64::INFINITY);
        }
        let vars = 1 + self
            .delayed
            .iter()
            .filter(|t| t.matrix.iter().any(|&a| a != 0.0))
            .count();
        let counts: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| self.entry_terms(i, j).len() as f64)
                    .collect()
            })
            .collect();
        let mut size = vec![0.0_f64; 1 << n];
        size[0] = 1.0;
        let mut products = 0.0;
        let mut peak = 1.0_f64;
        let mut current: Vec<u32> = vec![0];
        for (r, row) in counts.iter().enumerate() {
            // Monomials of total degree <= r + 1 in `vars` variables: C(r + 1 + vars, vars).
            let cap = binomial(r + 1 + vars, vars);
            let mut next: Vec<u32> = Vec::new();
            let mut next_size = vec![0.0_f64; 1 << n];
            for &mask in &current {
                let here = size[mask as usize];
                for (col, &t) in row.iter().enumerate() {
                    if mask & (1 << col) != 0 || t == 0.0 {
                        continue;
                    }
                    let target = (mask | (1 << col)) as usize;
                    if next_size[target] == 0.0 {
                        next.push(target as u32);
                    }
                    products += here * t;
                    next_size[target] = (next_size[target] + here * t).min(cap);
                }
            }
            let layer_terms: f64 = next.iter().map(|&m| next_size[m as usize]).sum();
            peak = peak.max(layer_terms);
            size = next_size;
            current = next;
        }
        (products, peak)
    }

    /// The exact expansion of `det M(s)` as a quasi-polynomial (see the module docs), within
    /// the budgets [`EXPANSION_WORK_BUDGET`] (products) and [`EXPANSION_TERM_BUDGET`]
    /// (monomials held at once), checked by [`LinearDelaySystem::expansion_cost`] before
    /// starting. The result is deterministic: every sum is accumulated in the order of sorted
    /// keys, so the same system gives the same bits on every run.
    ///
    /// # Errors
    /// [`SpectralError::ExpansionTooLarge`] for a dimension above [`MAX_EXPANSION_DIM`] or a
    /// cost over a budget; [`SpectralError::ExpansionOverflow`] when a coefficient (or the sum
    /// of the magnitudes of its contributions) is not finite.
    pub fn try_characteristic_quasi_polynomial(&self) -> Result<QuasiPolynomial, SpectralError> {
        let n = self.dim();
        let k = self.delayed.len();
        let (products, peak) = self.expansion_cost();
        if n > MAX_EXPANSION_DIM || products > EXPANSION_WORK_BUDGET || peak > EXPANSION_TERM_BUDGET
        {
            return Err(SpectralError::ExpansionTooLarge {
                dim: n,
                delays: k,
                products,
                terms: peak,
            });
        }
        let entries: Vec<Vec<EntryTerms>> = (0..n)
            .map(|i| (0..n).map(|j| self.entry_terms(i, j)).collect())
            .collect();

        // layer[mask] = signed sum over partial permutations using the columns in `mask` for
        // the first popcount(mask) rows; each coefficient carries (value, sum of magnitudes).
        // Ordered maps: the order of the floating-point sums is fixed.
        type Poly = BTreeMap<Vec<u8>, (f64, f64)>;
        let mut layer: BTreeMap<u32, Poly> = BTreeMap::new();
        layer.insert(0, BTreeMap::from([(vec![0u8; k + 1], (1.0, 1.0))]));
        for row in entries.iter() {
            let mut next: BTreeMap<u32, Poly> = BTreeMap::new();
            for (&mask, poly) in &layer {
                for (col, terms) in row.iter().enumerate() {
                    if mask & (1 << col) != 0 || terms.is_empty() {
                        continue;
                    }
                    let inversions = (mask >> (col + 1)).count_ones();
                    let sign = if inversions % 2 == 0 { 1.0 } else { -1.0 };
                    let target = next.entry(mask | (1 << col)).or_default();
                    for (mono, &(value, magnitude)) in poly {
                        for (emono, c) in terms {
                            let product: Vec<u8> =
                                mono.iter().zip(emono).map(|(a, b)| a + b).collect();
                            let slot = target.entry(product).or_insert((0.0, 0.0));
                            slot.0 += sign * value * c;
                            slot.1 += magnitude * c.abs();
                        }
                    }
                }
            }
            layer = next;
        }
        let full = (1u32 << n) - 1;
        let det = layer.remove(&full).unwrap_or_default();

        // Collect monomials by total delay.
        let mut terms: Vec<(f64, usize, f64, f64)> = det
            .into_iter()
            .map(|(mono, (value, magnitude))| {
                let delay: f64 = mono[1..]
                    .iter()
                    .zip(&self.delayed)
                    .map(|(&m, t)| f64::from(m) * t.tau)
                    .sum();
                // `+ 0.0` turns the -0 of an empty sum into 0.
                (delay + 0.0, usize::from(mono[0]), value, magnitude)
            })
            .collect();
        terms.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut delays: Vec<f64> = Vec::new();
        let mut rows: Vec<Vec<(f64, f64)>> = Vec::new();
        for (delay, power, value, magnitude) in terms {
            let same = delays.last().is_some_and(|&d: &f64| {
                (d - delay).abs() <= DELAY_MERGE_TOLERANCE * d.abs().max(delay.abs()).max(1.0)
            });
            if !same || rows.is_empty() {
                delays.push(delay);
                rows.push(vec![(0.0, 0.0); n + 1]);
            }
            if let Some(slot) = rows.last_mut().and_then(|r| r.get_mut(power)) {
                slot.0 += value;
                slot.1 += magnitude;
            }
        }
        let noise = 4.0 * f64::EPSILON * (n as f64 + 2.0);
        let mut coefficients: Vec<Vec<f64>> = Vec::with_capacity(rows.len());
        for (row, &delay) in rows.into_iter().zip(&delays) {
            let mut out = Vec::with_capacity(row.len());
            for (power, (v, m)) in row.into_iter().enumerate() {
                // A non-finite value or magnitude is an overflow, never noise.
                if !v.is_finite() || !m.is_finite() {
                    return Err(SpectralError::ExpansionOverflow {
                        power,
                        delay,
                        value: v,
                    });
                }
                out.push(if v.abs() <= noise * m { 0.0 } else { v });
            }
            coefficients.push(out);
        }
        QuasiPolynomial::new(delays, coefficients)
    }

    /// Entry `(i, j)` of `M` as a list of `(monomial, coefficient)`; a monomial is the exponent
    /// of `s` followed by the exponents of `z_1..z_K`.
    fn entry_terms(&self, i: usize, j: usize) -> EntryTerms {
        let k = self.delayed.len();
        let mut terms = Vec::with_capacity(k + 2);
        if i == j {
            let mut mono = vec![0u8; k + 1];
            mono[0] = 1;
            terms.push((mono, 1.0));
        }
        if self.a0[(i, j)] != 0.0 {
            terms.push((vec![0u8; k + 1], -self.a0[(i, j)]));
        }
        for (kk, term) in self.delayed.iter().enumerate() {
            let a = term.matrix[(i, j)];
            if a != 0.0 {
                let mut mono = vec![0u8; k + 1];
                mono[kk + 1] = 1;
                terms.push((mono, -a));
            }
        }
        terms
    }
}

/// `C(n, k)` as a float (exact below 2^53, and only an upper bound is needed).
fn binomial(n: usize, k: usize) -> f64 {
    let k = k.min(n.saturating_sub(k));
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// The terms `(monomial, coefficient)` of one entry of `M`; a monomial is the exponent of `s`
/// followed by the exponents of `z_1..z_K`.
type EntryTerms = Vec<(Vec<u8>, f64)>;

/// Upper bounds on the numerical ranges of a system's matrices, which bound where its roots
/// can lie ([`NumericalRange::root_box`]).
///
/// With `S` and `K` the symmetric and skew parts of `A0`: `mu >= lambda_max(S)` (the
/// logarithmic 2-norm of `A0`), `skew >= ||K||_2`, and `norms[k] >= ||A_k||_2`. Each is the
/// computed eigenvalue or singular value plus `64 n eps ||.||_F`, more than the backward error
/// of the symmetric eigensolver and the SVD (Golub & Van Loan, *Matrix Computations*, 4th ed.,
/// sec. 8.3 and 8.6), so the bounds hold for the exact matrices.
#[derive(Debug, Clone, PartialEq)]
pub struct NumericalRange {
    /// `>= lambda_max((A0 + A0^T) / 2)`.
    pub mu: f64,
    /// `>= ||(A0 - A0^T) / 2||_2`.
    pub skew: f64,
    /// `>= ||A_k||_2`, one per delayed term.
    pub norms: Vec<f64>,
}

impl NumericalRange {
    /// The bounds of `system` (cubic in its dimension).
    pub fn of(system: &LinearDelaySystem) -> Self {
        let n = system.dim();
        let margin = |m: &DMatrix<f64>| 64.0 * n as f64 * f64::EPSILON * m.norm();
        let a0 = system.a0();
        let sym = (a0 + a0.transpose()) * 0.5;
        let skw = (a0 - a0.transpose()) * 0.5;
        let mu = sym
            .clone()
            .symmetric_eigen()
            .eigenvalues
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
            + margin(&sym);
        let two_norm =
            |m: &DMatrix<f64>| m.singular_values().iter().copied().fold(0.0, f64::max) + margin(m);
        Self {
            mu,
            skew: two_norm(&skw),
            norms: system
                .delayed()
                .iter()
                .map(|t| two_norm(&t.matrix))
                .collect(),
        }
    }

    /// `(x, y)` such that every root `s` with `Re s >= c` has `Re s <= x` and `|Im s| <= y`.
    ///
    /// A root has `M(s) v = 0` for a unit `v`, so `s = v* A0 v + sum_k e^{-s tau_k} v* A_k v`:
    /// `Re v* A0 v <= mu`, `|Im v* A0 v| <= ||K||_2`, `|v* A_k v| <= ||A_k||_2` and
    /// `|e^{-s tau_k}| <= e^{-c tau_k}` (the numerical range: Horn & Johnson, *Topics in Matrix
    /// Analysis*, 1991, ch. 1). Infinite when an exponential overflows.
    pub fn root_box(&self, system: &LinearDelaySystem, c: f64) -> (f64, f64) {
        let delayed: f64 = self
            .norms
            .iter()
            .zip(system.delayed())
            .map(|(n, t)| {
                if *n == 0.0 {
                    0.0
                } else {
                    n * (-c * t.tau).exp()
                }
            })
            .sum();
        let x = self.mu + delayed;
        let y = self.skew + delayed;
        let up = |v: f64| v + 4.0 * f64::EPSILON * v.abs();
        (up(x), up(y))
    }
}

fn inf_norm(m: &DMatrix<f64>) -> f64 {
    m.row_iter()
        .map(|r| r.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_system_expands_to_s_minus_a_minus_b_e() {
        let sys = LinearDelaySystem::new(
            DMatrix::from_element(1, 1, -2.0),
            vec![DelayedTerm {
                tau: 0.5,
                matrix: DMatrix::from_element(1, 1, 3.0),
            }],
        )
        .unwrap();
        let q = sys.characteristic_quasi_polynomial();
        assert_eq!(q.delays(), &[0.0, 0.5]);
        assert_eq!(q.coefficients(), &[vec![2.0, 1.0], vec![-3.0]]);
    }

    #[test]
    fn rejects_mismatched_sizes() {
        let r = LinearDelaySystem::new(
            DMatrix::zeros(2, 2),
            vec![DelayedTerm {
                tau: 1.0,
                matrix: DMatrix::zeros(3, 3),
            }],
        );
        assert!(matches!(r, Err(SpectralError::DimensionMismatch { .. })));
        let r = LinearDelaySystem::new(DMatrix::zeros(2, 3), vec![]);
        assert!(matches!(r, Err(SpectralError::NotSquare { .. })));
    }
}
