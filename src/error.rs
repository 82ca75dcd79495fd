//! Errors of the root package.

use std::path::PathBuf;

use thiserror::Error;

/// Invalid model parameters or tuning requests.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A parameter is NaN or infinite.
    #[error("{field} is not finite ({value})")]
    NonFinite {
        /// The parameter's name.
        field: String,
        /// Its value.
        value: f64,
    },
    /// A parameter that must be positive (or non-negative) is not.
    #[error("{field} must be {} (found {value})", if *strictly { "positive" } else { "non-negative" })]
    NotPositive {
        /// The parameter's name.
        field: String,
        /// Its value.
        value: f64,
        /// Whether zero is excluded too.
        strictly: bool,
    },
    /// A quantity computed from finite parameters overflows (for example an entry of the
    /// coupled system's matrices with `b_1 = 1e308`); `field` is the most extreme parameter it
    /// depends on.
    #[error("{field} = {value:e} is too large or too small: {quantity} is not finite")]
    Overflow {
        /// The parameter blamed (the most extreme one the quantity depends on).
        field: String,
        /// Its value.
        value: f64,
        /// The quantity that overflows, with its formula.
        quantity: String,
    },
    /// Delay branches are numbered from 1.
    #[error("delay branch must be at least 1 (found {0})")]
    BranchZero(u32),
    /// The requested delay branch gives a negative delay, so it does not exist at this
    /// frequency.
    #[error(
        "delay branch {branch} does not exist at w = {omega} rad/s: it gives tau = {tau} s < 0"
    )]
    NegativeDelayBranch {
        /// The branch.
        branch: u32,
        /// The frequency [rad/s].
        omega: f64,
        /// The (negative) delay it would give (s).
        tau: f64,
    },
    /// Both or neither of `freq_hz` and `wbar` were given.
    #[error("give exactly one of freq_hz and wbar")]
    FrequencyChoice,
    /// A range whose lower end is not below its upper end (or not positive).
    #[error("{field}: expected 0 < min < max (found min = {min}, max = {max})")]
    InvalidRange {
        /// The range's name.
        field: String,
        /// Its lower end.
        min: f64,
        /// Its upper end.
        max: f64,
    },
    /// A sweep needs at least two points, and at most a bounded number.
    #[error("{field}: between 2 and {max} points are needed (found {found})")]
    PointCount {
        /// The count's name.
        field: String,
        /// The count given.
        found: usize,
        /// The largest count accepted.
        max: usize,
    },
}

/// A problem file that cannot be read or is invalid; names the file and, where known, the field.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ProblemError {
    /// The file cannot be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not valid TOML or does not match the format (unknown field, wrong type).
    #[error("{file}: {message}")]
    Syntax {
        /// The file.
        file: PathBuf,
        /// The parser's message, which names the field and the line.
        message: String,
    },
    /// A field has an invalid value.
    #[error("{file}: field `{field}`: {message}")]
    Invalid {
        /// The file.
        file: PathBuf,
        /// The field's path (e.g. `resonator.params.j_a`).
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A resonator's delay branch does not exist at the frequency asked for (a sweep reports
    /// such a value as a point without a member, not as an error).
    #[error("{file}: field `resonator.branch`: {message}")]
    NoDelayBranch {
        /// The file.
        file: PathBuf,
        /// Which branch, where, and the negative delay it would give.
        message: String,
    },
    /// `--vary`, `--x` or `--y` names no parameter of the file.
    #[error("{file}: unknown parameter `{name}` (the file's parameters: {known})")]
    UnknownParameter {
        /// The file.
        file: PathBuf,
        /// The name asked for.
        name: String,
        /// The names the file has.
        known: String,
    },
    /// A sparse `[linear_system]` too large for a computation that needs its dense matrices
    /// (`dde roots`, `sweep`, `chart`, the characteristic quasi-polynomial): bad input, exit
    /// status 2. (`dde show` describes such a system without dense matrices.)
    #[error("{file}: field `linear_system`: a sparse system of {dim} states is too large for {what}, which converts it to dense matrices (at most {limit} states); `dde simulate` takes it as it is")]
    TooLargeForDense {
        /// The file.
        file: PathBuf,
        /// The subcommand or computation that needs dense matrices.
        what: String,
        /// The system's dimension.
        dim: usize,
        /// The largest dimension converted ([`crate::problem::MAX_DENSE_FROM_SPARSE`]).
        limit: usize,
    },
    /// The file holds no problem section, or more than one.
    #[error("{file}: expected exactly one of [quasi_polynomial], [linear_system], [resonator], [nonlinear_system]; found {found}")]
    Sections {
        /// The file.
        file: PathBuf,
        /// What was found.
        found: String,
    },
}

/// Any error of the root package.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// Bad model parameters or tuning.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A bad problem file.
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// An error of the spectral crate.
    #[error(transparent)]
    Spectral(#[from] spectral::SpectralError),
    /// A one-dimensional solver (argmin) failed.
    #[error("{context}: {message}")]
    Solver {
        /// What was being solved.
        context: String,
        /// The solver's message.
        message: String,
    },
}
