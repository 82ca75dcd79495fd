//! `dde equilibrium`: the equilibrium of a `[nonlinear_system]` by damped Newton from
//! `[equilibrium] guess` (`crate::nonlinear::equilibrium`).

use std::path::PathBuf;

use clap::Args;
use serde_json::json;

use super::CliError;
use crate::problem::{Problem, ProblemKind};

/// Arguments of `dde equilibrium`.
#[derive(Debug, Args)]
pub struct EquilibriumArgs {
    /// The problem file (TOML) with a [nonlinear_system].
    file: PathBuf,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

pub(crate) fn run(args: &EquilibriumArgs) -> Result<String, CliError> {
    let problem = Problem::from_file(&args.file)?;
    let ProblemKind::Nonlinear(nl) = &problem.kind else {
        return Err(CliError::input(format!(
            "{}: [{}] has no equilibrium to find; give a [nonlinear_system]",
            problem.path.display(),
            problem.kind_name()
        )));
    };
    let eq = nl
        .equilibrium()
        .map_err(|e| CliError::in_context(problem.path.display(), &e))?;
    if args.json {
        let v = json!({
            "file": problem.path.display().to_string(),
            "states": nl.system.states(),
            "state": eq.state,
            "residual": eq.residual,
            "iterations": eq.iterations,
            "guess": nl.guess,
        });
        return Ok(
            super::json::document("equilibrium", super::json::EQUILIBRIUM_UNITS, v).to_string(),
        );
    }
    let mut out = vec![format!("{:>12}  {:>24}", "state", "value")];
    for (name, v) in nl.system.states().iter().zip(&eq.state) {
        out.push(format!("{name:>12}  {v:>24.16e}"));
    }
    out.push(format!(
        "residual  max |f(x*, ..., x*)| = {:.3e}",
        eq.residual
    ));
    out.push(format!(
        "iterations {} (Newton from {:?})",
        eq.iterations, nl.guess
    ));
    Ok(out.join("\n"))
}
