//! `dde tune`: the tuning laws at one frequency.

use std::f64::consts::PI;

use clap::Args;
use serde_json::json;

use super::{json, CliError};
use crate::params::Parameters;
use crate::tuning::{self, Variant};

/// Arguments of `dde tune`.
#[derive(Debug, Args)]
pub struct TuneArgs {
    /// The feedback law.
    #[arg(long, value_parser = super::values::variant())]
    variant: Variant,
    /// Tuned frequency [Hz].
    #[arg(long, required_unless_present = "wbar", conflicts_with = "wbar")]
    freq_hz: Option<f64>,
    /// Tuned frequency normalised by the absorber's natural frequency sqrt(k_a/J_a).
    #[arg(long)]
    wbar: Option<f64>,
    /// Tuning parameter alpha of the extended DR.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    alpha: f64,
    /// Delay branch l = 1, 2, ...
    #[arg(long, default_value_t = 2)]
    branch: u32,
    /// Override a Table 1 parameter, e.g. `--param k_a=300` (k_a, b_a, j_a, k_1, b_1, j_1).
    #[arg(long = "param", value_name = "NAME=VALUE")]
    params: Vec<String>,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// A model error naming the command-line argument behind it (`--freq-hz` or `--wbar` for the
/// frequency, `--alpha`, `--branch`, `--param NAME`); its status from the one map (bad input).
pub(crate) fn model_arg_error(e: &crate::ModelError) -> CliError {
    use crate::ModelError as M;
    let arg = match e {
        M::NonFinite { field, .. } | M::NotPositive { field, .. } | M::Overflow { field, .. } => {
            match field.as_str() {
                "omega" => "--freq-hz/--wbar".to_string(),
                "alpha" => "--alpha".to_string(),
                "g_p" | "g_v" | "tau" => "--freq-hz/--wbar and --alpha".to_string(),
                other => format!("--param {other}"),
            }
        }
        M::BranchZero(_) | M::NegativeDelayBranch { .. } => "--branch".to_string(),
        M::FrequencyChoice => "--freq-hz/--wbar".to_string(),
        M::InvalidRange { .. } | M::PointCount { .. } => "--wbar".to_string(),
    };
    CliError::in_context(arg, e)
}

/// Applies `NAME=VALUE` overrides to Table 1.
pub(crate) fn parameters_with_overrides(overrides: &[String]) -> Result<Parameters, CliError> {
    let mut p = Parameters::TABLE_1;
    for item in overrides {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| CliError::input(format!("--param `{item}`: expected NAME=VALUE")))?;
        let value: f64 = value
            .trim()
            .parse()
            .map_err(|_| CliError::input(format!("--param {name}: `{value}` is not a number")))?;
        let slot = match name.trim() {
            "k_a" => &mut p.k_a,
            "b_a" => &mut p.b_a,
            "j_a" => &mut p.j_a,
            "k_1" => &mut p.k_1,
            "b_1" => &mut p.b_1,
            "j_1" => &mut p.j_1,
            other => {
                return Err(CliError::input(format!(
                    "--param: unknown parameter `{other}` (k_a, b_a, j_a, k_1, b_1, j_1)"
                )))
            }
        };
        *slot = value;
    }
    p.validate().map_err(|e| model_arg_error(&e))?;
    Ok(p)
}

pub(crate) fn run(args: &TuneArgs) -> Result<String, CliError> {
    let start = std::time::Instant::now();
    let params = parameters_with_overrides(&args.params)?;
    let omega = match (args.freq_hz, args.wbar) {
        (Some(f), _) => 2.0 * PI * f,
        (None, Some(w)) => w * params.natural_frequency(),
        (None, None) => unreachable!("clap requires one of --freq-hz and --wbar"),
    };
    let t = tuning::tune(&params, args.variant, omega, args.alpha, args.branch)
        .map_err(|e| model_arg_error(&e))?;
    let wbar = omega / params.natural_frequency();
    // Echo the frequency as given rather than as recomputed from omega (no 14.999999999999998).
    let freq_hz = args.freq_hz.unwrap_or_else(|| t.freq_hz());
    if args.json {
        let mut v = json!({
            "variant": t.variant.to_string(),
            "freq_hz": freq_hz,
            "omega": t.omega,
            "wbar": wbar,
            "g_v": t.g_v,
            "g_p": t.g_p,
            "tau": t.tau,
            "branch": t.branch,
            "stats": json::stats(start.elapsed().as_secs_f64(), json!({})),
        });
        if t.variant == Variant::Extended {
            v["alpha"] = json!(t.alpha);
        }
        return Ok(json::document("tune", json::TUNE_UNITS, v).to_string());
    }
    let fmt = super::fmt_num;
    let mut rows = vec![
        ("variant", t.variant.to_string(), ""),
        ("freq_hz", fmt(freq_hz), "Hz"),
        ("omega", fmt(t.omega), "rad/s"),
        ("wbar", fmt(wbar), "-"),
    ];
    if t.variant == Variant::Extended {
        rows.push(("alpha", fmt(t.alpha), "-"));
    }
    rows.extend([
        ("g_p", fmt(t.g_p), "N m/rad"),
        ("g_v", fmt(t.g_v), "N m s/rad"),
        ("tau", fmt(t.tau), "s"),
        ("branch", t.branch.to_string(), ""),
    ]);
    Ok(rows
        .iter()
        .map(|(k, v, u)| format!("{k:<8} {v:>14} {u}").trim_end().to_string())
        .collect::<Vec<_>>()
        .join("\n"))
}
