//! Errors of bifurcation analysis: bad input (a parameter that is not in `[parameters]`, an
//! empty range) and numerical failures (a start that has no equilibrium, a singular defining
//! system).

use thiserror::Error;

use crate::nonlinear::NonlinearError;

/// Why a continuation or the location of a special point failed.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum BifurcationError {
    /// An argument with an invalid value (exit status 2).
    #[error("{field}: {message}")]
    Invalid {
        /// The argument or field, e.g. `--vary`.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// The nonlinear system refused a parameter value, or Newton failed on it.
    #[error(transparent)]
    Nonlinear(#[from] NonlinearError),
    /// A numerical failure: a singular or non-converging defining system.
    #[error("{0}")]
    Numerical(String),
}

impl BifurcationError {
    /// Whether the error is decided by the input alone (exit status 2) rather than a numerical
    /// failure (exit status 1). The command line's exit-status map (`cli::status`) reads this.
    pub fn is_input_error(&self) -> bool {
        match self {
            BifurcationError::Invalid { .. } => true,
            BifurcationError::Nonlinear(e) => e.is_input_error(),
            BifurcationError::Numerical(_) => false,
        }
    }
}
