//! Errors of the expression language: parse errors with their column, evaluation errors, and
//! errors of the `[parameters]` table; [`ExprError::InField`] names the problem-file field.

use thiserror::Error;

/// An expression that does not parse, cannot be evaluated, or a `[parameters]` table that is
/// invalid.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ExprError {
    /// The text is not an expression of the language.
    #[error("cannot parse \"{input}\" at column {column}: {message}")]
    Parse {
        /// The text given.
        input: String,
        /// The 1-based column (in characters) where the problem was found.
        column: usize,
        /// What was expected or found.
        message: String,
    },
    /// A name that is neither a parameter nor a state (nor `pi`).
    #[error("unknown name \"{name}\"")]
    UnknownName {
        /// The name.
        name: String,
    },
    /// `NAME(t)` or `NAME(t - DELAY)` where no state values are available (a parameter, a delay,
    /// a history value) or `NAME` is not a state.
    #[error("\"{name}\" is not a state here: state values are not available")]
    NotAState {
        /// The name.
        name: String,
    },
    /// A divisor that evaluates to exactly zero.
    #[error("division by zero in \"{expr}\"")]
    DivisionByZero {
        /// The division, printed.
        expr: String,
    },
    /// A sub-expression whose value is NaN or infinite (`ln(0)`, `sqrt(-1)`, an overflow).
    #[error("\"{expr}\" is not finite ({value})")]
    NonFinite {
        /// The sub-expression, printed.
        expr: String,
        /// Its value.
        value: f64,
    },
    /// Parameters defined in terms of each other in a cycle.
    #[error("parameters depend on each other in a cycle: {}", cycle.join(" -> "))]
    Cycle {
        /// The names on the cycle, the first repeated at the end.
        cycle: Vec<String>,
    },
    /// A reserved name (`t`, `pi`, a function) used as a parameter or a state.
    #[error("\"{name}\" is reserved and cannot name a parameter or a state")]
    Reserved {
        /// The name.
        name: String,
    },
    /// A TOML value that is neither a number nor a string expression.
    #[error("expected a number or an expression string, found {found}")]
    WrongType {
        /// The TOML type found.
        found: String,
    },
    /// An error located in a problem-file field, e.g.
    /// `linear_system.a0[1][0]: unknown name "kk"`.
    #[error("{field}: {source}")]
    InField {
        /// The field's path.
        field: String,
        /// What is wrong with it.
        source: Box<ExprError>,
    },
}

impl ExprError {
    /// Locates the error in `field` (an error already located keeps its innermost field).
    pub fn in_field(self, field: impl Into<String>) -> ExprError {
        match self {
            located @ ExprError::InField { .. } => located,
            other => ExprError::InField {
                field: field.into(),
                source: Box::new(other),
            },
        }
    }

    /// The field an error is located in, if any.
    pub fn field(&self) -> Option<&str> {
        match self {
            ExprError::InField { field, .. } => Some(field),
            _ => None,
        }
    }

    /// The error without its location.
    pub fn cause(&self) -> &ExprError {
        match self {
            ExprError::InField { source, .. } => source.cause(),
            other => other,
        }
    }
}
