//! Errors of periodic orbits: bad input (decided by the input alone) and numerical failures
//! (Newton's method, the eigenvalues of the monodromy matrix).

use thiserror::Error;

use crate::nonlinear::NonlinearError;

/// A periodic-orbit computation that cannot be done or did not succeed.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum OrbitError {
    /// An input with an invalid value (degree, mesh, sizes, non-finite numbers).
    #[error("{field}: {message}")]
    Invalid {
        /// The offending input, e.g. `degree` or `values[3]`.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// The discretisation would need more unknowns than the dense linear algebra allows.
    #[error("{what} needs {size} unknowns, more than the limit {limit}")]
    TooLarge {
        /// Which matrix.
        what: String,
        /// Its size.
        size: usize,
        /// The limit.
        limit: usize,
    },
    /// Newton's method on the collocation system did not converge.
    #[error("Newton's method on the collocation system failed after {iterations} iterations: {reason} (residual {residual:e})")]
    Newton {
        /// Iterations done.
        iterations: usize,
        /// Max-norm of the residual at the last iterate.
        residual: f64,
        /// Why it stopped.
        reason: String,
    },
    /// Newton converged onto (or near) the equilibrium: no oscillation is left.
    #[error("the corrected orbit collapsed onto an equilibrium (peak-to-peak amplitude {amplitude:e} below {threshold:e})")]
    Collapsed {
        /// The largest peak-to-peak amplitude over the states.
        amplitude: f64,
        /// The threshold ([`super::OrbitOptions::min_amplitude`]).
        threshold: f64,
    },
    /// The eigenvalues of the monodromy matrix could not be computed.
    #[error("Floquet multipliers: {message}")]
    Floquet {
        /// What failed.
        message: String,
    },
    /// The system with a changed parameter is invalid (continuation).
    #[error(transparent)]
    System(#[from] NonlinearError),
}

impl OrbitError {
    /// Whether the error is decided by the input alone (exit status 2) rather than a numerical
    /// failure (exit status 1). The command line's exit-status map (`cli::status`) reads this.
    pub fn is_input_error(&self) -> bool {
        match self {
            // A discretisation too large for the dense linear algebra is known from the
            // degree, the mesh and the dimension before computing.
            OrbitError::Invalid { .. } | OrbitError::TooLarge { .. } => true,
            OrbitError::Newton { .. }
            | OrbitError::Collapsed { .. }
            | OrbitError::Floquet { .. } => false,
            OrbitError::System(e) => e.is_input_error(),
        }
    }
}

pub(crate) fn invalid(field: impl Into<String>, message: impl Into<String>) -> OrbitError {
    OrbitError::Invalid {
        field: field.into(),
        message: message.into(),
    }
}
