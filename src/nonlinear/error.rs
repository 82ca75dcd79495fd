//! Errors of nonlinear systems: invalid definitions (bad input) and numerical failures
//! (Newton's method, the linearisation).

use thiserror::Error;

use crate::expr::ExprError;

/// A nonlinear system that is invalid, or an equilibrium that cannot be found.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum NonlinearError {
    /// An expression or parameter error, located in its field.
    #[error(transparent)]
    Expr(#[from] ExprError),
    /// A field with an invalid value (sizes, names, delays).
    #[error("{field}: {message}")]
    Invalid {
        /// The field's path, e.g. `nonlinear_system.equations[1]`.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// Newton's method for the equilibrium failed (a numerical failure).
    #[error("equilibrium: Newton's method from {guess:?} failed after {iterations} iterations: {reason} (residual max |f| = {residual:e})")]
    Newton {
        /// The starting guess.
        guess: Vec<f64>,
        /// Iterations done.
        iterations: usize,
        /// The residual at the last iterate.
        residual: f64,
        /// Why it stopped.
        reason: String,
    },
    /// The linearisation at the equilibrium is not a valid linear delay system (a non-finite
    /// Jacobian entry, say).
    #[error("linearisation at the equilibrium {state:?}: {message}")]
    Linearisation {
        /// The equilibrium.
        state: Vec<f64>,
        /// What is wrong.
        message: String,
    },
}

impl NonlinearError {
    /// Whether the error is decided by the input alone (exit status 2) rather than a numerical
    /// failure (exit status 1). The command line's exit-status map (`cli::status`) reads this:
    /// the classification lives here, beside the variants.
    pub fn is_input_error(&self) -> bool {
        match self {
            // Every expression error is decided by the file (parse, names, a division by zero
            // at the given parameters).
            NonlinearError::Expr(_) | NonlinearError::Invalid { .. } => true,
            // Newton's method for the equilibrium failed; the linearisation there is not a
            // valid system (a non-finite Jacobian entry at the computed point).
            NonlinearError::Newton { .. } | NonlinearError::Linearisation { .. } => false,
        }
    }
}
