//! `dde show`: validate a problem file and describe it.

use std::path::PathBuf;

use clap::Args;
use serde_json::json;

use super::{json, CliError};
use crate::problem::{Problem, ProblemKind};

/// Arguments of `dde show`.
#[derive(Debug, Args)]
pub struct ShowArgs {
    /// The problem file (TOML).
    file: PathBuf,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

pub(crate) fn run(args: &ShowArgs) -> Result<String, CliError> {
    let start = std::time::Instant::now();
    let problem = Problem::from_file(&args.file)?;
    problem.check_dense_conversion("`dde show` (it prints the expansion of det M(s))")?;
    // A nonlinear system without an equilibrium is a numerical failure (exit 1).
    if let ProblemKind::Nonlinear(nl) = &problem.kind {
        nl.linearise()
            .map_err(|e| CliError::in_context(problem.path.display(), &e))?;
    }
    let qp = problem.quasi_polynomial()?;
    let delays: Vec<f64> = match &problem.kind {
        ProblemKind::QuasiPolynomial(q) => {
            q.delays().iter().copied().filter(|&t| t > 0.0).collect()
        }
        _ => problem
            .linear_system()
            .map(|s| s.delays())
            .unwrap_or_default(),
    };
    let delay_type = qp.delay_type();
    let tuning = match &problem.kind {
        ProblemKind::Resonator(cs) => Some(cs.tuning),
        _ => None,
    };
    if args.json {
        let mut v = json!({
            "file": problem.path.display().to_string(),
            "kind": problem.kind_name(),
            "dim": problem.dim(),
            "delays": delays,
            "neutral": qp.is_neutral(),
            "delay_type": delay_type.to_string(),
            "degree": qp.degree(),
            "quasi_polynomial": {
                "delays": qp.delays(),
                "coefficients": qp.coefficients(),
            },
        });
        if let Some(t) = tuning {
            v["tuning"] = serde_json::to_value(t).map_err(CliError::failure)?;
        }
        if let ProblemKind::Nonlinear(nl) = &problem.kind {
            let eq = nl.equilibrium()?;
            v["states"] = json!(nl.system.states());
            v["equilibrium"] = json!(eq.state);
        }
        v["stats"] = json::stats(start.elapsed().as_secs_f64(), json!({}));
        return Ok(json::document("show", json::SHOW_UNITS, v).to_string());
    }
    let mut out = vec![
        format!("file      {}", problem.path.display()),
        format!("kind      {}", problem.kind_name()),
        format!("dim       {}", problem.dim()),
        format!(
            "delays    [{}]",
            delays
                .iter()
                .map(|d| super::fmt_num(*d))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        format!("type      {delay_type}"),
    ];
    if let Some(t) = tuning {
        out.push(format!(
            "tuning    {} DR at {} Hz: g_p = {}, g_v = {}, tau = {} s, branch {}",
            t.variant,
            super::fmt_num(t.freq_hz()),
            super::fmt_num(t.g_p),
            super::fmt_num(t.g_v),
            super::fmt_num(t.tau),
            t.branch
        ));
    }
    if let ProblemKind::Nonlinear(nl) = &problem.kind {
        let eq = nl.equilibrium()?;
        out.push(format!("states    [{}]", nl.system.states().join(", ")));
        out.push(format!(
            "x*        [{}] (Newton; the spectrum below is the linearisation's there)",
            eq.state
                .iter()
                .map(|v| format!("{v:.10e}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    out.push("characteristic quasi-polynomial h(s) = sum_j p_j(s) e^{-s tau_j}:".into());
    out.push(format!(
        "  {:>12}  coefficients of p_j, ascending powers of s",
        "tau_j"
    ));
    for (tau, row) in qp.delays().iter().zip(qp.coefficients()) {
        out.push(format!(
            "  {:>12}  [{}]",
            super::fmt_num(*tau),
            row.iter()
                .map(|c| format!("{c:.10e}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Ok(out.join("\n"))
}
