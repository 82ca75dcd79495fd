//! The linear delay system `x'(t) = A0 x(t) + sum_k A_k x(t - tau_k) + b sin(omega t)` with
//! sparse matrices, as a [`DdeSystem`] whose right-hand side costs `O(nnz)`.
//!
//! [`crate::LinearDde`] stores dense `n x n` arrays and costs `n^2 (K + 1)` multiply-adds per
//! evaluation: at 4098 states that is 134 MB per matrix and 17 million multiply-adds per
//! evaluation. [`SparseLinearDde`] stores each matrix in compressed-row form ([`CsrMatrix`]),
//! so a system with thousands of states and a few non-zeros per row (a torsional chain, a
//! discretised PDE) costs what it has. The crate stays independent of `spectral`: the matrices
//! come in as `(row, col, value)` triplets.

use crate::{DdeSystem, IntegratorError};

/// A matrix as `(row, col, value)` triplets, 0-based.
pub type Triplets<'a> = &'a [(usize, usize, f64)];

/// A real `rows x cols` matrix in compressed-row form: the entries of row `i` are
/// `values[row_ptr[i]..row_ptr[i + 1]]` in the columns `col_idx[..]` (strictly increasing
/// within a row; duplicates summed at construction).
#[derive(Debug, Clone, PartialEq)]
pub struct CsrMatrix {
    rows: usize,
    cols: usize,
    row_ptr: Vec<usize>,
    col_idx: Vec<usize>,
    values: Vec<f64>,
}

impl CsrMatrix {
    /// The matrix of `(row, col, value)` triplets (0-based; duplicates summed). `what` names
    /// the matrix in errors.
    ///
    /// # Errors
    /// [`IntegratorError::InvalidSystem`] for an index out of range or a non-finite value,
    /// naming the matrix and the position of the triplet.
    pub fn from_triplets(
        what: &str,
        rows: usize,
        cols: usize,
        entries: &[(usize, usize, f64)],
    ) -> Result<Self, IntegratorError> {
        for (k, &(i, j, v)) in entries.iter().enumerate() {
            if i >= rows || j >= cols {
                return Err(IntegratorError::InvalidSystem {
                    reason: format!(
                        "{what} entry {k} at ({i}, {j}) is outside the {rows} x {cols} matrix"
                    ),
                });
            }
            if !v.is_finite() {
                return Err(IntegratorError::InvalidSystem {
                    reason: format!("{what} entry {k} at ({i}, {j}) is not finite ({v})"),
                });
            }
        }
        let mut order: Vec<usize> = (0..entries.len()).collect();
        order.sort_unstable_by_key(|&k| (entries[k].0, entries[k].1));
        let mut row_ptr = vec![0usize; rows + 1];
        let mut col_idx = Vec::with_capacity(entries.len());
        let mut values: Vec<f64> = Vec::with_capacity(entries.len());
        let mut last = None;
        for k in order {
            let (i, j, v) = entries[k];
            match values.last_mut() {
                Some(prev) if last == Some((i, j)) => *prev += v,
                _ => {
                    col_idx.push(j);
                    values.push(v);
                    row_ptr[i + 1] += 1;
                    last = Some((i, j));
                }
            }
        }
        for i in 0..rows {
            row_ptr[i + 1] += row_ptr[i];
        }
        Ok(Self {
            rows,
            cols,
            row_ptr,
            col_idx,
            values,
        })
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.values.len()
    }

    /// The stored entries as `(row, col, value)`, row by row.
    pub fn triplets(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        (0..self.rows).flat_map(move |i| {
            (self.row_ptr[i]..self.row_ptr[i + 1])
                .map(move |p| (i, self.col_idx[p], self.values[p]))
        })
    }

    /// `y += A x`, one dot product per row.
    #[inline]
    pub fn mul_add(&self, x: &[f64], y: &mut [f64]) {
        for (i, yi) in y.iter_mut().enumerate().take(self.rows) {
            let (lo, hi) = (self.row_ptr[i], self.row_ptr[i + 1]);
            let mut s = 0.0;
            for (&j, &v) in self.col_idx[lo..hi].iter().zip(&self.values[lo..hi]) {
                s += v * x[j];
            }
            *yi += s;
        }
    }

    /// `y = |A| x` (the entries' magnitudes), for bounds on the spectral radius.
    pub fn abs_mul(&self, x: &[f64], y: &mut [f64]) {
        for (i, yi) in y.iter_mut().enumerate().take(self.rows) {
            let (lo, hi) = (self.row_ptr[i], self.row_ptr[i + 1]);
            *yi = self.col_idx[lo..hi]
                .iter()
                .zip(&self.values[lo..hi])
                .map(|(&j, v)| v.abs() * x[j])
                .sum();
        }
    }

    /// An upper bound on the spectral radius of a square matrix: `rho(A) <= rho(|A|) <=
    /// ||(|A|^k) 1||_inf^(1/k)` for every `k >= 1` (Perron-Frobenius; the infinity norm of a
    /// non-negative matrix is its largest row sum), minimised over `k = 1 ..= steps`. It tends
    /// to `rho(|A|)` as `k` grows; for a mechanical system `[0 I; -K -C]` it is close to the
    /// fastest frequency where the row-sum bound (`k = 1`) is off by the square of it. `O(nnz)`
    /// per `k`.
    pub fn spectral_radius_bound(&self, steps: usize) -> f64 {
        let n = self.rows.min(self.cols);
        let mut v = vec![1.0; n];
        let mut w = vec![0.0; n];
        let mut best = f64::INFINITY;
        // log of the accumulated scale: v is renormalised to max 1 after each product.
        let mut log_scale = 0.0f64;
        for k in 1..=steps.max(1) {
            self.abs_mul(&v, &mut w);
            let m = w.iter().copied().fold(0.0, f64::max);
            if m == 0.0 {
                return 0.0; // |A|^k 1 = 0: A is nilpotent in magnitude, rho = 0
            }
            if !m.is_finite() {
                break;
            }
            log_scale += m.ln();
            best = best.min((log_scale / k as f64).exp());
            for (vi, wi) in v.iter_mut().zip(&w) {
                *vi = wi / m;
            }
        }
        best
    }
}

/// `x'(t) = A0 x(t) + sum_k A_k x(t - tau_k) (+ b sin(omega t))` with the matrices in
/// compressed-row form; see the [module documentation](self).
///
/// ```
/// use integrators::{History, Rk4Hermite, Rk4Options, SparseLinearDde};
/// // x' = -x(t - 1) as a 1 x 1 system: x(2) = -1/2.
/// let sys = SparseLinearDde::from_triplets(1, &[], &[(1.0, &[(0, 0, -1.0)][..])])?;
/// let tr = Rk4Hermite.solve(&sys, &History::constant(vec![1.0]), 0.0, 2.0, &Rk4Options::with_step(0.01))?;
/// assert!((tr.final_state()[0] + 0.5).abs() < 1e-9);
/// # Ok::<(), integrators::IntegratorError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SparseLinearDde {
    n: usize,
    a0: CsrMatrix,
    delays: Vec<f64>,
    ak: Vec<CsrMatrix>,
    /// `b` (empty without forcing).
    b: Vec<f64>,
    omega: f64,
}

impl SparseLinearDde {
    /// The system of dimension `n` from its matrices; the delays are checked by the
    /// integrators.
    ///
    /// # Errors
    /// [`IntegratorError::InvalidSystem`] for `n = 0` or a matrix that is not `n x n`.
    pub fn new(
        n: usize,
        a0: CsrMatrix,
        delayed: Vec<(f64, CsrMatrix)>,
    ) -> Result<Self, IntegratorError> {
        if n == 0 {
            return Err(IntegratorError::InvalidSystem {
                reason: "the dimension is 0".into(),
            });
        }
        for (what, m) in std::iter::once(("A0".to_string(), &a0)).chain(
            delayed
                .iter()
                .enumerate()
                .map(|(k, (_, m))| (format!("A_{}", k + 1), m)),
        ) {
            if m.rows() != n || m.cols() != n {
                return Err(IntegratorError::InvalidSystem {
                    reason: format!("{what} is {} x {}, expected {n} x {n}", m.rows(), m.cols()),
                });
            }
        }
        let (delays, ak) = delayed.into_iter().unzip();
        Ok(Self {
            n,
            a0,
            delays,
            ak,
            b: Vec::new(),
            omega: 0.0,
        })
    }

    /// The system from `(row, col, value)` triplets of `A0` and of each `(tau_k, A_k)`.
    ///
    /// # Errors
    /// Those of [`CsrMatrix::from_triplets`] and [`SparseLinearDde::new`].
    pub fn from_triplets(
        n: usize,
        a0: Triplets<'_>,
        delayed: &[(f64, Triplets<'_>)],
    ) -> Result<Self, IntegratorError> {
        let a0 = CsrMatrix::from_triplets("A0", n, n, a0)?;
        let ak = delayed
            .iter()
            .enumerate()
            .map(|(k, (tau, m))| {
                Ok((
                    *tau,
                    CsrMatrix::from_triplets(&format!("A_{} (tau = {tau})", k + 1), n, n, m)?,
                ))
            })
            .collect::<Result<Vec<_>, IntegratorError>>()?;
        Self::new(n, a0, ak)
    }

    /// Adds the forcing `b sin(omega t)`.
    ///
    /// # Errors
    /// [`IntegratorError::InvalidSystem`] for `b` of another length than the state or a
    /// non-finite `b` or `omega`.
    pub fn with_forcing(mut self, b: Vec<f64>, omega: f64) -> Result<Self, IntegratorError> {
        if b.len() != self.n {
            return Err(IntegratorError::InvalidSystem {
                reason: format!(
                    "the forcing vector has length {}, the state dimension is {}",
                    b.len(),
                    self.n
                ),
            });
        }
        if let Some(v) = b.iter().chain([&omega]).find(|v| !v.is_finite()) {
            return Err(IntegratorError::InvalidSystem {
                reason: format!("the forcing has the non-finite parameter {v}"),
            });
        }
        self.b = b;
        self.omega = omega;
        Ok(self)
    }

    /// `A0`.
    pub fn a0(&self) -> &CsrMatrix {
        &self.a0
    }

    /// `A_k` (`k` from 0).
    pub fn delayed_matrix(&self, k: usize) -> &CsrMatrix {
        &self.ak[k]
    }

    /// Stored entries of all matrices.
    pub fn nnz(&self) -> usize {
        self.a0.nnz() + self.ak.iter().map(CsrMatrix::nnz).sum::<usize>()
    }
}

impl DdeSystem for SparseLinearDde {
    fn dim(&self) -> usize {
        self.n
    }

    fn delays(&self) -> &[f64] {
        &self.delays
    }

    #[inline]
    fn rhs(&self, t: f64, x: &[f64], delayed: &[&[f64]], dx: &mut [f64]) {
        dx.iter_mut().for_each(|d| *d = 0.0);
        self.a0.mul_add(x, dx);
        for (m, xd) in self.ak.iter().zip(delayed) {
            m.mul_add(xd, dx);
        }
        if !self.b.is_empty() {
            let s = (self.omega * t).sin();
            for (d, b) in dx.iter_mut().zip(&self.b) {
                *d += b * s;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::LinearDde;

    #[test]
    fn rhs_matches_the_dense_system() {
        // A0 = [[1, 2], [3, 4]] given with a duplicate, A1 = [[0, 1], [1, 0]], forced.
        let sparse = SparseLinearDde::from_triplets(
            2,
            &[
                (0, 0, 1.0),
                (1, 1, 4.0),
                (0, 1, 2.0),
                (1, 0, 1.0),
                (1, 0, 2.0),
            ],
            &[(0.5, &[(0, 1, 1.0), (1, 0, 1.0)][..])],
        )
        .unwrap()
        .with_forcing(vec![1.0, -1.0], std::f64::consts::FRAC_PI_2)
        .unwrap();
        let dense = LinearDde::new(
            2,
            &[1.0, 2.0, 3.0, 4.0],
            &[(0.5, &[0.0, 1.0, 1.0, 0.0][..])],
        )
        .unwrap()
        .with_forcing(vec![1.0, -1.0], std::f64::consts::FRAC_PI_2)
        .unwrap();
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        sparse.rhs(1.0, &[1.0, 1.0], &[&[2.0, 5.0]], &mut a);
        dense.rhs(1.0, &[1.0, 1.0], &[&[2.0, 5.0]], &mut b);
        assert_eq!(a, b);
        assert_eq!(sparse.nnz(), 6);
        assert_eq!(sparse.delays(), &[0.5]);
    }

    #[test]
    fn bad_entries_are_typed_errors() {
        let e = SparseLinearDde::from_triplets(2, &[(0, 2, 1.0)], &[]).unwrap_err();
        assert!(e.to_string().contains("A0 entry 0 at (0, 2)"), "{e}");
        let e =
            SparseLinearDde::from_triplets(1, &[], &[(1.0, &[(0, 0, f64::NAN)][..])]).unwrap_err();
        assert!(e.to_string().contains("A_1"), "{e}");
        assert!(SparseLinearDde::from_triplets(0, &[], &[]).is_err());
        let a = CsrMatrix::from_triplets("A", 3, 3, &[]).unwrap();
        assert!(SparseLinearDde::new(2, a, vec![]).is_err());
    }

    /// The history held by the method of steps is bounded by the delay at any dimension: at
    /// 1000 states a step of Dormand-Prince 5(4) stores 40 kB of dense output, and the dropped
    /// steps are released in batches of 1 MiB (26 steps), not of 1024 steps (41 MB).
    #[test]
    fn history_of_a_large_system_stays_bounded_by_the_delay() {
        let n = 1000;
        let a: Vec<(usize, usize, f64)> = (0..n).map(|i| (i, i, -(-0.2f64).exp())).collect();
        let sys = SparseLinearDde::from_triplets(n, &[], &[(0.2, &a[..])]).unwrap();
        let history = crate::History::function(n, |t, out| out.fill((-t).exp()));
        let run = |name: &str, t_end: f64| {
            let options = crate::IntegratorOptions {
                dt: 0.01,
                rtol: 1e-9,
                atol: 1e-12,
                output: crate::Output::Times(vec![t_end]),
                ..Default::default()
            };
            let tr = crate::integrator_by_name(name)
                .unwrap()
                .integrate(&sys, &history, 0.0, t_end, &options)
                .unwrap();
            let x = tr.final_state()[n - 1];
            assert!((x - (-t_end).exp()).abs() < 1e-8, "{name}: {x}");
            tr.counts()
        };
        for name in ["method-of-steps", "method-of-steps-dop853"] {
            let long = run(name, 200.0);
            let window = run(name, 4.0).steps / 20 + 2; // steps per delay, roughly
            assert!(
                long.steps > 10 * (2 * window + 32),
                "{name}: {} steps",
                long.steps
            );
            assert!(
                long.peak_history_steps <= 2 * window + 32,
                "{name}: {} steps held, {} per delay",
                long.peak_history_steps,
                window
            );
        }
        // RK4: the ring of ceil(tau / h) + 3 samples.
        let options = crate::IntegratorOptions {
            dt: 0.01,
            output: crate::Output::Times(vec![40.0]),
            ..Default::default()
        };
        let tr = crate::integrator_by_name("rk4-hermite")
            .unwrap()
            .integrate(&sys, &history, 0.0, 40.0, &options)
            .unwrap();
        assert_eq!(tr.counts().peak_history_steps, 23);
    }

    #[test]
    fn spectral_radius_bound_is_an_upper_bound_close_to_rho() {
        // [0 1; -k -c] with k = 1e4, c = 1: rho = sqrt(k) = 100 (to 0.5 %), the row sum 1e4.
        let a = CsrMatrix::from_triplets("A", 2, 2, &[(0, 1, 1.0), (1, 0, -1e4), (1, 1, -1.0)])
            .unwrap();
        let b = a.spectral_radius_bound(32);
        assert!((100.0..110.0).contains(&b), "{b}");
        let zero = CsrMatrix::from_triplets("A", 2, 2, &[(0, 1, 1.0)]).unwrap();
        assert_eq!(zero.spectral_radius_bound(8), 0.0);
    }
}
