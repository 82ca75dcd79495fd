//! The `[nonlinear_system]` problem file (design document §8):
//!
//! ```toml
//! [parameters]
//! beta = 2.0
//! gamma = 1.0
//! p = 9.65
//! tau = 2.0
//! [nonlinear_system]
//! states = ["x"]
//! equations = ["beta * x(t - tau) / (1 + x(t - tau)^p) - gamma * x"]   # Mackey-Glass
//! [simulation]
//! history = [0.5]              # constant initial history (numbers or expressions), default zeros
//! [equilibrium]
//! guess = [1.0]                # Newton's starting point; default the history, else zeros
//! ```
//! Unknown fields and sections, and any other problem section next to `[nonlinear_system]`, are
//! errors naming the file and the field.

use std::path::Path;

use serde::Deserialize;

use super::equilibrium::{equilibrium, Equilibrium, NewtonOptions};
use super::error::NonlinearError;
use super::linearise::{linearise, Linearisation};
use super::model::NonlinearSystem;
use crate::error::ProblemError;
use crate::expr::{ExprError, NumberOrExpr, Parameters};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    parameters: Option<toml::Table>,
    nonlinear_system: RawSystem,
    simulation: Option<RawSimulation>,
    equilibrium: Option<RawEquilibrium>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSystem {
    states: Vec<String>,
    equations: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSimulation {
    history: Option<Vec<NumberOrExpr>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEquilibrium {
    guess: Vec<NumberOrExpr>,
}

/// A nonlinear system from a problem file, with its simulation history and Newton guess.
#[derive(Debug, Clone)]
pub struct NonlinearProblem {
    /// The system.
    pub system: NonlinearSystem,
    /// The constant initial history of `[simulation]`, if given.
    pub history: Option<Vec<f64>>,
    /// Newton's starting point: `[equilibrium] guess`, else the history, else zeros.
    pub guess: Vec<f64>,
}

impl NonlinearProblem {
    /// The equilibrium reached by Newton's method from [`NonlinearProblem::guess`].
    ///
    /// # Errors
    /// [`NonlinearError::Newton`] when Newton's method fails.
    pub fn equilibrium(&self) -> Result<Equilibrium, NonlinearError> {
        equilibrium(&self.system, &self.guess, &NewtonOptions::default())
    }

    /// The equilibrium and the linearisation there.
    ///
    /// # Errors
    /// As [`NonlinearProblem::equilibrium`] and [`linearise`].
    pub fn linearise(&self) -> Result<Linearisation, NonlinearError> {
        let equilibrium = self.equilibrium()?;
        let system = linearise(&self.system, &equilibrium.state)?;
        Ok(Linearisation {
            equilibrium,
            system,
        })
    }

    /// The problem with parameter `name` set to `value`, Newton starting from `guess` (the
    /// previous equilibrium of a sweep, say) or from this problem's guess.
    ///
    /// # Errors
    /// As [`NonlinearSystem::with_parameter`].
    pub fn with_parameter(
        &self,
        name: &str,
        value: f64,
        guess: Option<&[f64]>,
    ) -> Result<Self, NonlinearError> {
        self.with_parameters(&[(name, value)], guess)
    }

    /// As [`NonlinearProblem::with_parameter`], several parameters at once.
    ///
    /// # Errors
    /// An unknown parameter, or as [`NonlinearSystem::with_parameters`].
    pub fn with_parameters(
        &self,
        values: &[(&str, f64)],
        guess: Option<&[f64]>,
    ) -> Result<Self, NonlinearError> {
        let mut parameters = self.system.parameters().clone();
        for &(name, value) in values {
            parameters
                .set(name, value)
                .map_err(|e| e.in_field(format!("parameters.{name}")))?;
        }
        Ok(NonlinearProblem {
            system: self.system.with_parameters(parameters)?,
            history: self.history.clone(),
            guess: guess.map_or_else(|| self.guess.clone(), <[f64]>::to_vec),
        })
    }
}

/// The problem error for an expression error: its field and its cause.
fn expr_error(file: &Path, e: &ExprError) -> ProblemError {
    ProblemError::Invalid {
        file: file.to_path_buf(),
        field: e.field().unwrap_or("").to_string(),
        message: e.cause().to_string(),
    }
}

/// The problem error for a nonlinear-system error.
pub fn problem_error(file: &Path, e: &NonlinearError) -> ProblemError {
    match e {
        NonlinearError::Expr(x) => expr_error(file, x),
        NonlinearError::Invalid { field, message } => ProblemError::Invalid {
            file: file.to_path_buf(),
            field: field.clone(),
            message: message.clone(),
        },
        other => ProblemError::Invalid {
            file: file.to_path_buf(),
            field: "nonlinear_system".into(),
            message: other.to_string(),
        },
    }
}

fn values(
    raw: &[NumberOrExpr],
    field: &str,
    n: usize,
    parameters: &Parameters,
    file: &Path,
) -> Result<Vec<f64>, ProblemError> {
    if raw.len() != n {
        return Err(ProblemError::Invalid {
            file: file.to_path_buf(),
            field: field.into(),
            message: format!("{} values for {n} states", raw.len()),
        });
    }
    raw.iter()
        .enumerate()
        .map(|(i, v)| {
            v.evaluate(&format!("{field}[{i}]"), parameters)
                .map_err(|e| expr_error(file, &e))
        })
        .collect()
}

/// Reads a `[nonlinear_system]` problem file's text; `file` names it in errors.
///
/// # Errors
/// A [`ProblemError`] naming the file and the field.
pub fn from_toml(text: &str, file: &Path) -> Result<NonlinearProblem, ProblemError> {
    let raw: RawFile = toml::from_str(text).map_err(|e| ProblemError::Syntax {
        file: file.to_path_buf(),
        message: e.to_string().trim_end().to_string(),
    })?;
    let parameters = match &raw.parameters {
        Some(t) => Parameters::from_toml(t).map_err(|e| expr_error(file, &e))?,
        None => Parameters::new(),
    };
    let system = NonlinearSystem::new(
        raw.nonlinear_system.states,
        raw.nonlinear_system.equations,
        parameters,
    )
    .map_err(|e| problem_error(file, &e))?;
    let n = system.dim();
    let history = match raw.simulation.and_then(|s| s.history) {
        Some(h) => Some(values(
            &h,
            "simulation.history",
            n,
            system.parameters(),
            file,
        )?),
        None => None,
    };
    let guess = match raw.equilibrium {
        Some(e) => values(&e.guess, "equilibrium.guess", n, system.parameters(), file)?,
        None => history.clone().unwrap_or_else(|| vec![0.0; n]),
    };
    Ok(NonlinearProblem {
        system,
        history,
        guess,
    })
}
