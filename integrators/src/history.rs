//! Initial histories `x(t) = phi(t)` for `t <= t0`.

use std::fmt;

use crate::{IntegratorError, Trajectory};

/// Signature of a history function: writes `phi(t)` into the slice.
pub type HistoryFn = dyn Fn(f64, &mut [f64]) + Send + Sync;

/// The initial history `phi(t)`, `t <= t0`; the initial state is `x(t0) = phi(t0)`.
pub enum History {
    /// A constant history.
    Constant(Vec<f64>),
    /// A function of `t`, writing `phi(t)` into its second argument.
    Function {
        /// The dimension of `phi`.
        dim: usize,
        /// The function.
        f: Box<HistoryFn>,
    },
    /// A previous trajectory, interpolated (cubic Hermite); it must cover `[t0 - tau_max, t0]`.
    Trajectory(Trajectory),
}

impl fmt::Debug for History {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Constant(x) => f.debug_tuple("Constant").field(x).finish(),
            Self::Function { dim, .. } => f
                .debug_struct("Function")
                .field("dim", dim)
                .finish_non_exhaustive(),
            Self::Trajectory(t) => f.debug_tuple("Trajectory").field(t).finish(),
        }
    }
}

impl History {
    /// A constant history.
    pub fn constant(x: Vec<f64>) -> Self {
        Self::Constant(x)
    }

    /// A history given by a function `f(t, out)` writing `phi(t)` into `out` (of length `dim`).
    pub fn function(dim: usize, f: impl Fn(f64, &mut [f64]) + Send + Sync + 'static) -> Self {
        Self::Function {
            dim,
            f: Box::new(f),
        }
    }

    /// A history given by a previous trajectory.
    pub fn from_trajectory(trajectory: Trajectory) -> Self {
        Self::Trajectory(trajectory)
    }

    /// The dimension of `phi`.
    pub fn dim(&self) -> usize {
        match self {
            Self::Constant(x) => x.len(),
            Self::Function { dim, .. } => *dim,
            Self::Trajectory(t) => t.dim(),
        }
    }

    /// Writes `phi(t)` into `out` (a trajectory is clamped to its range).
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        match self {
            Self::Constant(x) => out.copy_from_slice(x),
            Self::Function { f, .. } => f(t, out),
            Self::Trajectory(tr) => tr.eval_clamped(t, out),
        }
    }

    /// Checks the dimension and, for a trajectory, the covered range.
    pub(crate) fn validate(
        &self,
        dim: usize,
        t0: f64,
        tau_max: f64,
    ) -> Result<(), IntegratorError> {
        if self.dim() != dim {
            return Err(IntegratorError::HistoryDimension {
                expected: dim,
                found: self.dim(),
            });
        }
        if let Self::Trajectory(tr) = self {
            let needed_start = t0 - tau_max;
            let tol = 1e-12 * (1.0 + t0.abs() + tau_max);
            if tr.start() > needed_start + tol || tr.end() < t0 - tol {
                return Err(IntegratorError::HistoryTooShort {
                    start: tr.start(),
                    end: tr.end(),
                    needed_start,
                    needed_end: t0,
                });
            }
        }
        Ok(())
    }
}
