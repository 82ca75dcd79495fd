//! `x'(t) = A0 x(t) + sum_k A_k x(t - tau_k)` with sparse matrices.

use num_complex::Complex64;

use super::SparseMatrix;
use crate::error::SpectralError;
use crate::linear_system::{DelayedTerm, LinearDelaySystem};
use crate::quasi_polynomial::exp_neg;

/// One delayed term `A_k x(t - tau_k)` with a sparse `A_k`.
#[derive(Debug, Clone, PartialEq)]
pub struct SparseDelayedTerm {
    /// The delay `tau_k >= 0`.
    pub tau: f64,
    /// The matrix `A_k`.
    pub matrix: SparseMatrix,
}

/// `x'(t) = A0 x(t) + sum_k A_k x(t - tau_k)` with sparse `A0, A_k`, validated like
/// [`LinearDelaySystem`]; with the pattern of `M(s)` (the union of the diagonal and every
/// matrix's pattern) fixed once.
#[derive(Debug, Clone, PartialEq)]
pub struct SparseDelaySystem {
    a0: SparseMatrix,
    delayed: Vec<SparseDelayedTerm>,
    /// Pattern of `M(s)`, compressed by columns, rows sorted within a column.
    pattern: SparseMatrix,
    /// For each matrix (`A0`, then each `A_k`), the position in `pattern` of each of its
    /// stored entries, in its own storage order.
    slots: Vec<Vec<usize>>,
    /// The position in `pattern` of each diagonal entry.
    diagonal: Vec<usize>,
}

impl SparseDelaySystem {
    /// Builds and validates the system.
    ///
    /// # Errors
    /// A non-square or empty `A0`, an `A_k` of another size, a non-finite or negative delay.
    pub fn new(a0: SparseMatrix, delayed: Vec<SparseDelayedTerm>) -> Result<Self, SpectralError> {
        let n = a0.rows();
        if n == 0 || a0.cols() != n {
            return Err(SpectralError::NotSquare {
                what: "A0".into(),
                rows: a0.rows(),
                cols: a0.cols(),
            });
        }
        for (k, term) in delayed.iter().enumerate() {
            crate::error::check_delayed_term(
                k,
                term.tau,
                term.matrix.rows(),
                term.matrix.cols(),
                n,
            )?;
        }
        let mut union: Vec<(usize, usize, f64)> = (0..n).map(|i| (i, i, 1.0)).collect();
        union.extend(a0.triplets().map(|(i, j, _)| (i, j, 1.0)));
        for t in &delayed {
            union.extend(t.matrix.triplets().map(|(i, j, _)| (i, j, 1.0)));
        }
        let pattern = SparseMatrix::from_triplets("pattern of M(s)", n, n, &union)?;
        let locate = |i: usize, j: usize| -> usize {
            let lo = pattern.col_ptr()[j];
            let hi = pattern.col_ptr()[j + 1];
            lo + pattern.row_idx()[lo..hi]
                .binary_search(&i)
                .expect("every entry is in the union pattern")
        };
        let mut slots = vec![a0
            .triplets()
            .map(|(i, j, _)| locate(i, j))
            .collect::<Vec<_>>()];
        for t in &delayed {
            slots.push(t.matrix.triplets().map(|(i, j, _)| locate(i, j)).collect());
        }
        let diagonal = (0..n).map(|i| locate(i, i)).collect();
        Ok(Self {
            a0,
            delayed,
            pattern,
            slots,
            diagonal,
        })
    }

    /// The sparse form of a dense system.
    pub fn from_dense(system: &LinearDelaySystem) -> Self {
        let n = system.dim();
        let a0 = SparseMatrix::from_dense_column_major(n, n, system.a0().as_slice());
        let delayed = system
            .delayed()
            .iter()
            .map(|t| SparseDelayedTerm {
                tau: t.tau,
                matrix: SparseMatrix::from_dense_column_major(n, n, t.matrix.as_slice()),
            })
            .collect();
        Self::new(a0, delayed).expect("a validated dense system is a valid sparse one")
    }

    /// The dense form (`n^2` entries per matrix: for small systems and tests).
    pub fn to_dense(&self) -> LinearDelaySystem {
        let n = self.dim();
        let dense = |m: &SparseMatrix| {
            nalgebra::DMatrix::from_column_slice(n, n, &m.to_dense_column_major())
        };
        LinearDelaySystem::new(
            dense(&self.a0),
            self.delayed
                .iter()
                .map(|t| DelayedTerm {
                    tau: t.tau,
                    matrix: dense(&t.matrix),
                })
                .collect(),
        )
        .expect("a validated sparse system is a valid dense one")
    }

    /// The state dimension `n`.
    pub fn dim(&self) -> usize {
        self.a0.rows()
    }

    /// `A0`.
    pub fn a0(&self) -> &SparseMatrix {
        &self.a0
    }

    /// The delayed terms.
    pub fn delayed(&self) -> &[SparseDelayedTerm] {
        &self.delayed
    }

    /// The delays in the order given.
    pub fn delays(&self) -> Vec<f64> {
        self.delayed.iter().map(|t| t.tau).collect()
    }

    /// The largest delay (0 for an ODE).
    pub fn max_delay(&self) -> f64 {
        self.delayed.iter().map(|t| t.tau).fold(0.0, f64::max)
    }

    /// Stored entries of all matrices.
    pub fn nnz(&self) -> usize {
        self.a0.nnz() + self.delayed.iter().map(|t| t.matrix.nnz()).sum::<usize>()
    }

    /// The pattern of `M(s)` (its values are meaningless): columns, row indices.
    pub fn pattern(&self) -> &SparseMatrix {
        &self.pattern
    }

    /// The values of `c_s I - c_0 A0 - sum_k c_k A_k` on [`Self::pattern`], into `out`
    /// (`out.len()` = the pattern's number of entries). `M(s)` is `c_s = s`, `c_0 = 1`,
    /// `c_k = e^{-s tau_k}`; `M'(s)` is `c_s = 1`, `c_0 = 0`, `c_k = -tau_k e^{-s tau_k}`.
    pub fn combine_into(
        &self,
        c_s: Complex64,
        c_0: Complex64,
        c_k: &[Complex64],
        out: &mut [Complex64],
    ) {
        out.iter_mut().for_each(|v| *v = Complex64::new(0.0, 0.0));
        for &p in &self.diagonal {
            out[p] += c_s;
        }
        if c_0 != Complex64::new(0.0, 0.0) {
            for (&p, &v) in self.slots[0].iter().zip(self.a0.values()) {
                out[p] -= c_0 * v;
            }
        }
        for (k, t) in self.delayed.iter().enumerate() {
            let c = c_k[k];
            if c == Complex64::new(0.0, 0.0) {
                continue;
            }
            for (&p, &v) in self.slots[k + 1].iter().zip(t.matrix.values()) {
                out[p] -= c * v;
            }
        }
    }

    /// The values of `M(s)` on [`Self::pattern`].
    pub fn characteristic_values(&self, s: Complex64, out: &mut [Complex64]) {
        let e: Vec<Complex64> = self.delayed.iter().map(|t| exp_neg(s, t.tau)).collect();
        self.combine_into(s, Complex64::new(1.0, 0.0), &e, out);
    }

    /// The values of `M'(s) = I + sum_k tau_k A_k e^{-s tau_k}` on [`Self::pattern`].
    pub fn characteristic_derivative_values(&self, s: Complex64, out: &mut [Complex64]) {
        let e: Vec<Complex64> = self
            .delayed
            .iter()
            .map(|t| -exp_neg(s, t.tau) * t.tau)
            .collect();
        self.combine_into(Complex64::new(1.0, 0.0), Complex64::new(0.0, 0.0), &e, out);
    }

    /// `y = (A0 + sum_k A_k e^{-s tau_k}) x` for real `s`-independent weights: `y = A0 x_0 +
    /// sum_k A_k x_k` with `x_k` the state at `t - tau_k` (the right-hand side of the DDE).
    pub fn rhs(&self, x_now: &[f64], x_delayed: &[&[f64]], out: &mut [f64]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        self.a0.mul_add(1.0, x_now, out);
        for (t, x) in self.delayed.iter().zip(x_delayed) {
            t.matrix.mul_add(1.0, x, out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn characteristic_matrix_matches_the_dense_one() {
        let dense = LinearDelaySystem::new(
            DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -4.0, -0.2, 0.5, 0.3, 0.0, -1.0]),
            vec![DelayedTerm {
                tau: 1.3,
                matrix: DMatrix::from_row_slice(
                    3,
                    3,
                    &[0.0, 0.0, 0.0, 0.1, 0.3, 0.0, 0.0, -0.7, 0.2],
                ),
            }],
        )
        .unwrap();
        let sparse = SparseDelaySystem::from_dense(&dense);
        assert_eq!(sparse.to_dense(), dense);
        let s = Complex64::new(0.3, 2.0);
        let mut v = vec![Complex64::new(0.0, 0.0); sparse.pattern().nnz()];
        sparse.characteristic_values(s, &mut v);
        let m = dense.characteristic_matrix(s);
        let mut dv = vec![Complex64::new(0.0, 0.0); sparse.pattern().nnz()];
        sparse.characteristic_derivative_values(s, &mut dv);
        let md = dense.characteristic_matrix_derivative(s);
        for ((i, j, _), (a, b)) in sparse.pattern().triplets().zip(v.iter().zip(&dv)) {
            assert!((m[(i, j)] - a).norm() < 1e-15, "M[{i}][{j}]");
            assert!((md[(i, j)] - b).norm() < 1e-15, "M'[{i}][{j}]");
        }
    }
}
