//! `dde sweep`: the certified spectral abscissa over a range of tuned frequencies, and the stable
//! intervals with refined ends confirmed by both methods.

use clap::Args;
use serde_json::{json, Value};

use super::tune::parameters_with_overrides;
use super::{fmt_num, json, CliError};
use crate::error::Error;
use crate::stability::AbscissaMethod;
use crate::sweep::{sweep_with_options, EndKind, IntervalEnd, Side, SweepOptions};
use crate::tuning::Variant;

/// Arguments of `dde sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The feedback law.
    #[arg(long, value_parser = super::values::variant())]
    variant: Variant,
    /// The range of the normalised frequency wbar = w / sqrt(k_a/J_a).
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "MIN,MAX,POINTS",
        required = true
    )]
    wbar: Vec<f64>,
    /// Tuning parameter alpha of the extended DR.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    alpha: f64,
    /// Delay branch l = 1, 2, ...
    #[arg(long, default_value_t = 2)]
    branch: u32,
    /// Points per chunk of the parallel sweep (each warm-started from the previous point).
    #[arg(long, default_value_t = SweepOptions::default().chunk_size)]
    chunk: usize,
    /// Start every point from collocation (no warm starts).
    #[arg(long)]
    cold: bool,
    /// Override a Table 1 parameter, e.g. `--param k_a=300` (k_a, b_a, j_a, k_1, b_1, j_1).
    #[arg(long = "param", value_name = "NAME=VALUE")]
    params: Vec<String>,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

fn parse_range(values: &[f64]) -> Result<(f64, f64, usize), CliError> {
    let v = super::values::exactly(values, 3, "--wbar", "MIN,MAX,POINTS")?;
    let text = v.iter().map(f64::to_string).collect::<Vec<_>>().join(",");
    let (min, max) = (v[0], v[1]);
    if !(v[2].fract() == 0.0 && v[2] >= 0.0 && v[2] <= u32::MAX as f64) {
        return Err(CliError::input(format!(
            "--wbar `{text}`: POINTS must be a whole number"
        )));
    }
    let points = v[2] as usize;
    if !min.is_finite() || !max.is_finite() {
        return Err(CliError::input(format!(
            "--wbar `{text}`: MIN and MAX must be finite"
        )));
    }
    if min <= 0.0 || min >= max {
        return Err(CliError::input(format!(
            "--wbar `{text}`: expected 0 < MIN < MAX"
        )));
    }
    if points < 2 {
        return Err(CliError::input(format!(
            "--wbar `{text}`: POINTS must be at least 2"
        )));
    }
    Ok((min, max, points))
}

fn method_name(m: AbscissaMethod) -> &'static str {
    match m {
        AbscissaMethod::Spectral => "spectral",
        AbscissaMethod::Qpmr => "qpmr",
    }
}

fn kind_name(k: EndKind) -> &'static str {
    match k {
        EndKind::Crossing => "crossing",
        EndKind::RangeEnd => "range_end",
        EndKind::BranchEnd => "branch_end",
        EndKind::Uncertified => "uncertified_neighbour",
    }
}

fn end_json(e: &IntervalEnd) -> Value {
    json!({
        "wbar": e.wbar,
        "kind": kind_name(e.kind),
        "bracket": [e.bracket.0, e.bracket.1],
        "crossing_root": e.crossing_root.map(|r| json!({"re": r.re, "im": r.im})),
        "confirmed": e.confirmed,
        "jump": e.jump.map(|(a, b)| json!({"inside": a, "outside": b})),
        "brent_evaluations": e.brent_evaluations,
        "checks": e.checks.iter().map(|c| json!({
            "method": method_name(c.method),
            "side": match c.side { Side::Inside => "inside", Side::Outside => "outside" },
            "wbar": c.wbar,
            "abscissa": c.abscissa,
            "certified": c.certified,
        })).collect::<Vec<_>>(),
    })
}

fn end_text(e: &IntervalEnd) -> String {
    let root = e.crossing_root.map_or("-".to_string(), |r| {
        format!("{} + {}i", fmt_num(r.re), fmt_num(r.im))
    });
    let status = match e.kind {
        EndKind::Crossing if e.confirmed => "crossing, confirmed by spectral and qpmr".into(),
        EndKind::Crossing => "crossing, NOT confirmed by both methods".into(),
        k => kind_name(k).replace('_', " "),
    };
    let jump = e.jump.map_or(String::new(), |(a, b)| {
        format!("; abscissa jumps from {} to {}", fmt_num(a), fmt_num(b))
    });
    format!("{:.9}  ({status}; rightmost root {root}{jump})", e.wbar)
}

pub(crate) fn run(args: &SweepArgs) -> Result<String, CliError> {
    let params = parameters_with_overrides(&args.params)?;
    let (min, max, points) = parse_range(&args.wbar)?;
    if args.branch == 0 {
        return Err(CliError::input("--branch must be at least 1"));
    }
    if !args.alpha.is_finite() {
        return Err(CliError::input("--alpha must be finite"));
    }
    let options = SweepOptions {
        chunk_size: args.chunk.max(1),
        warm_start: !args.cold,
        ..SweepOptions::default()
    };
    let s = sweep_with_options(
        &params,
        args.variant,
        args.alpha,
        args.branch,
        min,
        max,
        points,
        &options,
    )
    .map_err(|e| match e {
        Error::Model(m) => super::tune::model_arg_error(m),
        Error::Spectral(e) => super::roots::spectral_error(e),
        other => CliError::failure(other),
    })?;
    if args.json {
        let pts: Vec<Value> = s
            .points
            .iter()
            .map(|p| {
                json!({
                    "wbar": p.wbar,
                    "abscissa": p.abscissa,
                    "stable": p.stable,
                    "certified": p.certified,
                    "branch_exists": p.branch_exists(),
                    "tau": p.tau,
                    "rightmost": p.rightmost.map(|r| json!({"re": r.re, "im": r.im})),
                })
            })
            .collect();
        let v = json!({
            "variant": s.variant.to_string(),
            "alpha": s.alpha,
            "branch": s.branch,
            "wbar": json::range(min, max, points),
            "points": pts,
            "stable_intervals": s.stable_intervals.iter().map(|i| i.bounds()).collect::<Vec<_>>(),
            "interval_ends": s.stable_intervals.iter()
                .map(|i| json!({"lo": end_json(&i.lo), "hi": end_json(&i.hi)}))
                .collect::<Vec<_>>(),
            "stats": json::stats(s.stats.points_s + s.stats.refine_s, json!({
                "points_wall_time_s": s.stats.points_s,
                "refine_wall_time_s": s.stats.refine_s,
                "evaluations": s.stats.evaluations,
                "warm_starts": s.stats.warm_starts,
                "cold_starts": s.stats.cold_starts,
                "chunk": options.chunk_size,
            })),
        });
        return Ok(json::document("sweep", json::SWEEP_UNITS, v).to_string());
    }
    let mut out = vec![format!(
        "{} DR, alpha = {}, branch {}: {} points in wbar [{}, {}]",
        s.variant,
        fmt_num(s.alpha),
        s.branch,
        points,
        fmt_num(min),
        fmt_num(max)
    )];
    out.push(format!(
        "{:>10} {:>14} {:>9} {:>9}",
        "wbar", "abscissa", "stable", "certified"
    ));
    for p in &s.points {
        let a = p
            .abscissa
            .map_or("no branch".to_string(), |a| format!("{a:.6}"));
        let st = p.stable.map_or("?", |b| if b { "yes" } else { "no" });
        out.push(format!(
            "{:>10.6} {a:>14} {st:>9} {:>9}",
            p.wbar, p.certified
        ));
    }
    out.push(String::new());
    if s.stable_intervals.is_empty() {
        out.push("no stable interval".into());
    }
    for (k, i) in s.stable_intervals.iter().enumerate() {
        out.push(format!("stable interval {}:", k + 1));
        out.push(format!("  from {}", end_text(&i.lo)));
        out.push(format!("  to   {}", end_text(&i.hi)));
    }
    out.push(format!(
        "time: points {:.3} s ({} warm, {} cold starts), ends {:.3} s",
        s.stats.points_s, s.stats.warm_starts, s.stats.cold_starts, s.stats.refine_s
    ));
    Ok(out.join("\n"))
}
