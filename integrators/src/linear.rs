//! The linear delay system `x'(t) = A0 x(t) + sum_k A_k x(t - tau_k) + b sin(omega t)` as a
//! [`DdeSystem`] (the forcing optional), from row-major slices or, with the `nalgebra` feature,
//! from `nalgebra` matrices.
//!
//! The matrices are copied once into dense row-major arrays; the right-hand side allocates
//! nothing and costs `n^2 (K + 1)` multiply-adds (and one `sin` with a forcing). This is the same
//! system whose characteristic function `det(s I - A0 - sum_k A_k e^{-s tau_k})` the `spectral`
//! crate studies; the two crates do not depend on each other, so the matrices are passed as
//! plain slices.

use crate::{DdeSystem, IntegratorError};

/// `x'(t) = A0 x(t) + sum_k A_k x(t - tau_k) (+ b sin(omega t))`; see the
/// [module documentation](self).
///
/// ```
/// use integrators::{History, LinearDde, Rk4Hermite, Rk4Options};
/// // x' = -x(t - 1) as a 1 x 1 system: x(2) = -1/2.
/// let sys = LinearDde::new(1, &[0.0], &[(1.0, &[-1.0][..])])?;
/// let tr = Rk4Hermite.solve(&sys, &History::constant(vec![1.0]), 0.0, 2.0, &Rk4Options::with_step(0.01))?;
/// assert!((tr.final_state()[0] + 0.5).abs() < 1e-9);
/// # Ok::<(), integrators::IntegratorError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LinearDde {
    n: usize,
    /// `A0`, row-major.
    a0: Vec<f64>,
    delays: Vec<f64>,
    /// `A_1 .. A_K`, each row-major, concatenated.
    ak: Vec<f64>,
    /// `b` (empty without forcing).
    b: Vec<f64>,
    omega: f64,
}

fn check_matrix(what: String, m: &[f64], n: usize) -> Result<(), IntegratorError> {
    if m.len() != n * n {
        return Err(IntegratorError::InvalidSystem {
            reason: format!(
                "{what} has {} entries, a {n} x {n} matrix needs {}",
                m.len(),
                n * n
            ),
        });
    }
    if let Some(v) = m.iter().find(|v| !v.is_finite()) {
        return Err(IntegratorError::InvalidSystem {
            reason: format!("{what} has the non-finite entry {v}"),
        });
    }
    Ok(())
}

impl LinearDde {
    /// The system of dimension `n` with `A0` = `a0` and the delayed terms `(tau_k, A_k)`, the
    /// matrices row-major with `n * n` entries. The delays are checked by the integrators.
    ///
    /// # Errors
    /// [`IntegratorError::InvalidSystem`] for a matrix of the wrong size or with a non-finite
    /// entry, and for `n = 0`.
    pub fn new(n: usize, a0: &[f64], delayed: &[(f64, &[f64])]) -> Result<Self, IntegratorError> {
        if n == 0 {
            return Err(IntegratorError::InvalidSystem {
                reason: "the dimension is 0".into(),
            });
        }
        check_matrix("A0".into(), a0, n)?;
        let mut delays = Vec::with_capacity(delayed.len());
        let mut ak = Vec::with_capacity(delayed.len() * n * n);
        for (k, (tau, m)) in delayed.iter().enumerate() {
            check_matrix(format!("A_{} (tau = {tau})", k + 1), m, n)?;
            delays.push(*tau);
            ak.extend_from_slice(m);
        }
        Ok(Self {
            n,
            a0: a0.to_vec(),
            delays,
            ak,
            b: Vec::new(),
            omega: 0.0,
        })
    }

    /// The same system from `nalgebra` matrices.
    ///
    /// # Errors
    /// Those of [`LinearDde::new`]; a matrix that is not square or not of the size of `A0`.
    #[cfg(feature = "nalgebra")]
    pub fn from_matrices(
        a0: &nalgebra::DMatrix<f64>,
        delayed: &[(f64, nalgebra::DMatrix<f64>)],
    ) -> Result<Self, IntegratorError> {
        let n = a0.nrows();
        for (what, m) in std::iter::once(("A0".to_string(), a0)).chain(
            delayed
                .iter()
                .enumerate()
                .map(|(k, (_, m))| (format!("A_{}", k + 1), m)),
        ) {
            if m.nrows() != n || m.ncols() != n {
                return Err(IntegratorError::InvalidSystem {
                    reason: format!(
                        "{what} is {} x {}, expected {n} x {n}",
                        m.nrows(),
                        m.ncols()
                    ),
                });
            }
        }
        let row_major = |m: &nalgebra::DMatrix<f64>| -> Vec<f64> {
            (0..n)
                .flat_map(|i| (0..n).map(move |j| m[(i, j)]))
                .collect()
        };
        let a0v = row_major(a0);
        let akv: Vec<(f64, Vec<f64>)> = delayed.iter().map(|(t, m)| (*t, row_major(m))).collect();
        let refs: Vec<(f64, &[f64])> = akv.iter().map(|(t, m)| (*t, m.as_slice())).collect();
        Self::new(n, &a0v, &refs)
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

    /// `A0`, row-major.
    pub fn a0(&self) -> &[f64] {
        &self.a0
    }

    /// `A_k` (`k` from 0), row-major.
    pub fn delayed_matrix(&self, k: usize) -> &[f64] {
        let nn = self.n * self.n;
        &self.ak[k * nn..(k + 1) * nn]
    }
}

impl DdeSystem for LinearDde {
    fn dim(&self) -> usize {
        self.n
    }

    fn delays(&self) -> &[f64] {
        &self.delays
    }

    #[inline]
    fn rhs(&self, t: f64, x: &[f64], delayed: &[&[f64]], dx: &mut [f64]) {
        let n = self.n;
        for (i, d) in dx.iter_mut().enumerate().take(n) {
            let row = &self.a0[i * n..(i + 1) * n];
            *d = row.iter().zip(x).map(|(a, v)| a * v).sum();
        }
        for (k, xd) in delayed.iter().enumerate() {
            let m = &self.ak[k * n * n..(k + 1) * n * n];
            for (i, d) in dx.iter_mut().enumerate().take(n) {
                let row = &m[i * n..(i + 1) * n];
                *d += row.iter().zip(xd.iter()).map(|(a, v)| a * v).sum::<f64>();
            }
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

    #[test]
    fn rhs_is_the_matrix_products_and_the_forcing() {
        // A0 = [[1, 2], [3, 4]], A1 = [[0, 1], [1, 0]], b = [1, -1], omega = pi/2 at t = 1.
        let sys = LinearDde::new(
            2,
            &[1.0, 2.0, 3.0, 4.0],
            &[(0.5, &[0.0, 1.0, 1.0, 0.0][..])],
        )
        .unwrap()
        .with_forcing(vec![1.0, -1.0], std::f64::consts::FRAC_PI_2)
        .unwrap();
        let mut dx = [0.0; 2];
        sys.rhs(1.0, &[1.0, 1.0], &[&[2.0, 5.0]], &mut dx);
        assert_eq!(dx, [1.0 + 2.0 + 5.0 + 1.0, 3.0 + 4.0 + 2.0 - 1.0]);
        assert_eq!(sys.delays(), &[0.5]);
    }

    #[test]
    fn bad_matrices_are_typed_errors() {
        let e = LinearDde::new(2, &[1.0; 3], &[]).unwrap_err();
        assert!(e.to_string().contains("A0 has 3 entries"), "{e}");
        let e = LinearDde::new(1, &[0.0], &[(1.0, &[f64::NAN][..])]).unwrap_err();
        assert!(e.to_string().contains("A_1"), "{e}");
        let e = LinearDde::new(1, &[0.0], &[])
            .unwrap()
            .with_forcing(vec![1.0, 2.0], 1.0);
        assert!(e.is_err());
        assert!(LinearDde::new(0, &[], &[]).is_err());
    }

    #[cfg(feature = "nalgebra")]
    #[test]
    fn from_matrices_is_row_major() {
        let a0 = nalgebra::DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]);
        let a1 = nalgebra::DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 1.0, 0.0]);
        let sys = LinearDde::from_matrices(&a0, &[(0.5, a1)]).unwrap();
        assert_eq!(sys.a0(), &[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(sys.delayed_matrix(0), &[0.0, 1.0, 1.0, 0.0]);
        let wrong = nalgebra::DMatrix::<f64>::zeros(3, 3);
        let e = LinearDde::from_matrices(&a0, &[(0.5, wrong)]).unwrap_err();
        assert!(
            e.to_string().contains("A_1 is 3 x 3, expected 2 x 2"),
            "{e}"
        );
    }
}
