//! Errors of the `spectral` crate.

use thiserror::Error;

/// Everything that can go wrong when building a delay system or computing its spectrum.
///
/// Each variant names what is wrong, so that a command line can report it as bad input.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SpectralError {
    /// A coefficient, matrix entry or delay is NaN or infinite.
    #[error("{what} is not finite ({value})")]
    NonFinite {
        /// Which quantity.
        what: String,
        /// The offending value.
        value: f64,
    },
    /// A delay is negative.
    #[error("delay {index} is negative ({value})")]
    NegativeDelay {
        /// Position of the delay in its list.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// Two lists that must have the same length do not.
    #[error("{what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which quantity.
        what: String,
        /// The length that was expected.
        expected: usize,
        /// The length that was found.
        found: usize,
    },
    /// The quasi-polynomial is identically zero, so every complex number is a root.
    #[error("the quasi-polynomial is identically zero")]
    ZeroQuasiPolynomial,
    /// A matrix is not square or is empty.
    #[error("{what} must be a non-empty square matrix, found {rows} x {cols}")]
    NotSquare {
        /// Which matrix.
        what: String,
        /// Its number of rows.
        rows: usize,
        /// Its number of columns.
        cols: usize,
    },
    /// A search region is empty, inverted or not finite.
    #[error("invalid region [{re_min}, {re_max}] x [{im_min}, {im_max}]: {reason}")]
    InvalidRegion {
        /// Lower bound of the real part.
        re_min: f64,
        /// Upper bound of the real part.
        re_max: f64,
        /// Lower bound of the imaginary part.
        im_min: f64,
        /// Upper bound of the imaginary part.
        im_max: f64,
        /// Why it is rejected.
        reason: String,
    },
    /// The method does not apply to this problem (for example a neutral system given to a
    /// method for retarded ones).
    #[error("{method} does not apply: {reason}")]
    NotApplicable {
        /// The method's name.
        method: String,
        /// Why.
        reason: String,
    },
    /// A computation would need more memory than its budget allows.
    #[error("{what} needs {needed} bytes, more than the budget of {budget} bytes")]
    MemoryBudget {
        /// What would be allocated.
        what: String,
        /// Bytes needed.
        needed: u64,
        /// Bytes allowed.
        budget: u64,
    },
    /// The work a method would need for this request exceeds the budget it was given (for
    /// example the collocation size that a tall region or a long delay needs, see
    /// [`crate::roots::SpectralOptions::max_eigenproblem_size`]). Another method may handle
    /// the request (`auto` chooses by cost).
    #[error("{method} gives up: {what} would be {needed:.3e}, above the budget of {budget:.3e} ({reason})")]
    Budget {
        /// The method's name.
        method: String,
        /// The quantity that exceeds the budget.
        what: String,
        /// How much of it the request needs.
        needed: f64,
        /// How much is allowed.
        budget: f64,
        /// Why that much is needed, and what to do instead.
        reason: String,
    },
    /// The exact expansion of `det M(s)` would exceed its work or memory budget
    /// ([`crate::budget::EXPANSION_WORK_BUDGET`],
    /// [`crate::budget::EXPANSION_TERM_BUDGET`]) or the largest dimension.
    #[error(
        "the exact expansion of det M(s) of a {dim} x {dim} system with {delays} delays is too large \
         to compute: about {products:.1e} products and {terms:.1e} monomials at once \
         (budgets {wb:.1e} and {tb:.1e}, dimension at most {md})",
        wb = crate::budget::EXPANSION_WORK_BUDGET,
        tb = crate::budget::EXPANSION_TERM_BUDGET,
        md = crate::budget::MAX_EXPANSION_DIM
    )]
    ExpansionTooLarge {
        /// The state dimension.
        dim: usize,
        /// The number of delayed terms.
        delays: usize,
        /// Estimated products of monomials.
        products: f64,
        /// Estimated monomials held at once.
        terms: f64,
    },
    /// A coefficient of the expansion of `det M(s)` overflows (the matrix entries are too
    /// large for its products).
    #[error("det M(s) overflows: the coefficient of s^{power} e^(-s {delay}) is {value} (matrix entries too large)")]
    ExpansionOverflow {
        /// The power of `s`.
        power: usize,
        /// The total delay of the term.
        delay: f64,
        /// The non-finite value.
        value: f64,
    },
    /// A sparse matrix entry outside the matrix.
    #[error(
        "{what}: index ({row}, {col}) outside the {rows} x {cols} matrix (indices are 0-based)"
    )]
    IndexOutOfRange {
        /// Which entry.
        what: String,
        /// Its row.
        row: usize,
        /// Its column.
        col: usize,
        /// The matrix's rows.
        rows: usize,
        /// The matrix's columns.
        cols: usize,
    },
    /// A sparse LU factorisation failed (the matrix is structurally singular).
    #[error("sparse LU of {what} failed: {reason}")]
    SparseLu {
        /// Which matrix.
        what: String,
        /// Why.
        reason: String,
    },
    /// An unknown method name.
    #[error("unknown method `{0}`")]
    UnknownMethod(String),
    /// The dense eigensolver (QR iteration) did not converge: a numerical failure, not a
    /// problem the method does not apply to.
    #[error("the QR iteration did not converge for {what} ({size} x {size})")]
    EigenSolver {
        /// Which matrix.
        what: String,
        /// Its dimension.
        size: usize,
    },
    /// The argument principle could not count the roots in a region.
    #[error("argument principle: {0}")]
    Count(#[from] crate::roots::CountError),
    /// An option has a value outside its domain.
    #[error("invalid option {name}: {reason}")]
    InvalidOption {
        /// The option.
        name: String,
        /// Why it is rejected.
        reason: String,
    },
}

/// Checks that `value` is finite, naming it otherwise.
pub(crate) fn check_finite(what: impl FnOnce() -> String, value: f64) -> Result<(), SpectralError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(SpectralError::NonFinite {
            what: what(),
            value,
        })
    }
}

/// Checks delayed term `k`: a finite, non-negative delay and an `n x n` matrix of
/// `rows x cols` (shared by the dense and the sparse systems).
pub(crate) fn check_delayed_term(
    k: usize,
    tau: f64,
    rows: usize,
    cols: usize,
    n: usize,
) -> Result<(), SpectralError> {
    check_finite(|| format!("tau of delayed term {k}"), tau)?;
    if tau < 0.0 {
        return Err(SpectralError::NegativeDelay {
            index: k,
            value: tau,
        });
    }
    if rows != n || cols != n {
        return Err(SpectralError::DimensionMismatch {
            what: format!(
                "size of A_{} (rows and columns must equal those of A0)",
                k + 1
            ),
            expected: n,
            found: if rows != n { rows } else { cols },
        });
    }
    Ok(())
}

impl SpectralError {
    /// True when the error is decided by the input alone (invalid data, regions, options or
    /// methods, a problem the method does not apply to, a budget the request exceeds): a
    /// command line reports it with exit status 2. False for numerical failures (a solver that
    /// did not converge, a count that failed), exit status 1.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            SpectralError::NonFinite { .. }
                | SpectralError::NegativeDelay { .. }
                | SpectralError::DimensionMismatch { .. }
                | SpectralError::IndexOutOfRange { .. }
                | SpectralError::ZeroQuasiPolynomial
                | SpectralError::NotSquare { .. }
                | SpectralError::InvalidRegion { .. }
                | SpectralError::NotApplicable { .. }
                | SpectralError::MemoryBudget { .. }
                | SpectralError::ExpansionTooLarge { .. }
                | SpectralError::ExpansionOverflow { .. }
                | SpectralError::UnknownMethod(_)
                | SpectralError::InvalidOption { .. }
        )
    }
}
