//! The one map from library errors to exit statuses.
//!
//! The rule (docs/cli.md, "Exit statuses"): an error decided by the input alone is
//! [`INPUT`] (2): a malformed or unreadable file, an invalid value, a parameter not in the file,
//! a NaN, a negative inertia, an empty region, a step longer than a delay, an unknown method, a
//! problem too large for the method asked for. A computation that was attempted and did not
//! succeed is [`FAILURE`] (1): no convergence, a budget exhausted on the way, a singular system.
//!
//! Every error type a subcommand can meet implements [`ExitStatus`] here, so a subcommand writes
//! `?` (through `From<E: ExitStatus> for CliError`) or
//! `.map_err(|e| CliError::in_context(path, &e))`; no subcommand classifies an error itself.
//! The crate's own enums are matched exhaustively, so a new variant does not compile until it is
//! classified; the enums of `spectral` and `integrators` are `#[non_exhaustive]` across the crate
//! boundary and need a default arm. [`spectral::SpectralError`] keeps its classification in its
//! own crate ([`spectral::SpectralError::is_bad_input`], which the crate's composite finders use
//! too), and the map here reads it. The library's `is_input_error` methods
//! ([`crate::nonlinear::NonlinearError::is_input_error`] and the bifurcation ones) read this map.

use crate::study::margin::MarginError;
use std::fmt::Display;

use crate::bifurcation::orbit::OrbitError;
use crate::bifurcation::BifurcationError;
use crate::error::{Error, ModelError, ProblemError};
use crate::expr::ExprError;
use crate::nonlinear::NonlinearError;
use crate::sensitivity::SensitivityError;
use crate::simulation::SimulationError;
use crate::study::shard::ShardError;
use integrators::IntegratorError;
use spectral::roots::CountError;
use spectral::SpectralError;

/// Exit status of an error decided by the input alone.
pub const INPUT: u8 = 2;
/// Exit status of a computation that failed (no convergence, a budget exhausted, a singular
/// system), and of an output that cannot be written.
pub const FAILURE: u8 = 1;

/// The exit status of an error: [`INPUT`] or [`FAILURE`] (module docs).
pub trait ExitStatus: Display {
    /// [`INPUT`] (2) or [`FAILURE`] (1).
    fn exit_status(&self) -> u8;
}

impl ExitStatus for ModelError {
    fn exit_status(&self) -> u8 {
        match self {
            ModelError::NonFinite { .. }
            | ModelError::NotPositive { .. }
            | ModelError::Overflow { .. }
            | ModelError::BranchZero(_)
            | ModelError::NegativeDelayBranch { .. }
            | ModelError::FrequencyChoice
            | ModelError::InvalidRange { .. }
            | ModelError::PointCount { .. } => INPUT,
        }
    }
}

impl ExitStatus for ProblemError {
    fn exit_status(&self) -> u8 {
        match self {
            ProblemError::Io { .. }
            | ProblemError::Syntax { .. }
            | ProblemError::Invalid { .. }
            | ProblemError::NoDelayBranch { .. }
            | ProblemError::UnknownParameter { .. }
            | ProblemError::TooLargeForDense { .. }
            | ProblemError::Sections { .. } => INPUT,
        }
    }
}

impl ExitStatus for Error {
    fn exit_status(&self) -> u8 {
        match self {
            Error::Model(e) => e.exit_status(),
            Error::Problem(e) => e.exit_status(),
            Error::Spectral(e) => e.exit_status(),
            // A one-dimensional solver that did not converge.
            Error::Solver { .. } => FAILURE,
        }
    }
}

impl ExitStatus for SpectralError {
    /// [`SpectralError::is_bad_input`]: invalid data, regions, options or methods, a method
    /// that does not apply, a request over a size budget checked before computing; else a
    /// numerical failure (QR or sparse LU failed, a count that failed, a method giving up).
    fn exit_status(&self) -> u8 {
        if self.is_bad_input() {
            INPUT
        } else {
            FAILURE
        }
    }
}

impl ExitStatus for CountError {
    /// The argument principle did not produce a count: a numerical failure.
    fn exit_status(&self) -> u8 {
        FAILURE
    }
}

impl ExitStatus for IntegratorError {
    fn exit_status(&self) -> u8 {
        match self {
            IntegratorError::ZeroDimension
            | IntegratorError::InvalidStep { .. }
            | IntegratorError::InvalidInterval { .. }
            | IntegratorError::HistoryDimension { .. }
            | IntegratorError::HistoryTooShort { .. }
            | IntegratorError::InvalidDelay { .. }
            | IntegratorError::DelayShorterThanStep { .. }
            | IntegratorError::InvalidTolerance { .. }
            | IntegratorError::InvalidOutput { .. }
            | IntegratorError::OutOfRange { .. }
            | IntegratorError::InvalidSamples { .. }
            | IntegratorError::InvalidSystem { .. }
            | IntegratorError::UnknownIntegrator { .. }
            // Sizes known from the horizon, the delays and the step before integrating.
            | IntegratorError::TooManySteps { .. }
            | IntegratorError::HistoryTooLarge { .. }
            | IntegratorError::TooManyBreakpoints { .. } => INPUT,
            IntegratorError::NonFiniteState { .. }
            | IntegratorError::StepSizeTooSmall { .. }
            | IntegratorError::IterationDidNotConverge { .. }
            // The output refused a sample: an output that cannot be written.
            | IntegratorError::OutputStopped { .. } => FAILURE,
            // A variant added to `integrators` after this map: a failure until classified.
            _ => FAILURE,
        }
    }
}

impl ExitStatus for SimulationError {
    fn exit_status(&self) -> u8 {
        match self {
            SimulationError::ForcingDimension { .. } | SimulationError::NonFiniteForcing { .. } => {
                INPUT
            }
            SimulationError::Integrator(e) => e.exit_status(),
        }
    }
}

impl ExitStatus for ExprError {
    fn exit_status(&self) -> u8 {
        match self {
            ExprError::Parse { .. }
            | ExprError::UnknownName { .. }
            | ExprError::NotAState { .. }
            | ExprError::DivisionByZero { .. }
            | ExprError::NonFinite { .. }
            | ExprError::Cycle { .. }
            | ExprError::Reserved { .. }
            | ExprError::WrongType { .. }
            | ExprError::InField { .. } => INPUT,
        }
    }
}

/// The nonlinear, bifurcation and orbit errors classify themselves (`is_input_error`, beside
/// their variants, an exhaustive match): the library crates' modules must not depend on the
/// command line.
fn by_input(input: bool) -> u8 {
    if input {
        INPUT
    } else {
        FAILURE
    }
}

impl ExitStatus for NonlinearError {
    fn exit_status(&self) -> u8 {
        by_input(self.is_input_error())
    }
}

impl ExitStatus for BifurcationError {
    fn exit_status(&self) -> u8 {
        by_input(self.is_input_error())
    }
}

impl ExitStatus for MarginError {
    fn exit_status(&self) -> u8 {
        match self {
            MarginError::Range { .. } | MarginError::ValueOutside { .. } => INPUT,
            MarginError::Study(e) => e.exit_status(),
        }
    }
}

impl ExitStatus for SensitivityError {
    fn exit_status(&self) -> u8 {
        match self {
            SensitivityError::Unsupported { .. } => INPUT,
            SensitivityError::Problem(e) => e.exit_status(),
        }
    }
}

impl ExitStatus for OrbitError {
    fn exit_status(&self) -> u8 {
        by_input(self.is_input_error())
    }
}

impl ExitStatus for ShardError {
    fn exit_status(&self) -> u8 {
        match self {
            ShardError::Syntax(_) | ShardError::NotAPart { .. } | ShardError::Mismatch(_) => INPUT,
        }
    }
}

#[cfg(test)]
mod tests;
