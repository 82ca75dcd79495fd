//! `dde sweep`: the certified spectral abscissa along one parameter of a problem file
//! (`FILE --vary NAME=MIN,MAX,POINTS`) or along the resonator's tuned frequency (`--variant`),
//! the stable intervals with refined ends confirmed by both methods, and the crossings.

use std::path::{Path, PathBuf};

use clap::Args;
use serde_json::{json, Value};

use super::study::{
    check_names, crossing_line, crossings_json, end_json, member, parse_axis, read_problem,
    sweep_json, Progress,
};
use super::tune::parameters_with_overrides;
use super::{fmt_num, json, CliError};
use crate::error::Error;
use crate::study::shard::{point_to_part, Shard};
use crate::study::sweep as engine;
use crate::sweep::{sweep_with_options, EndKind, IntervalEnd, SweepOptions};
use crate::tuning::Variant;

/// Arguments of `dde sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The problem file (with --vary).
    file: Option<PathBuf>,
    /// NAME=MIN,MAX,POINTS: the parameter of FILE to vary, and its grid.
    #[arg(long, allow_hyphen_values = true)]
    vary: Option<String>,
    /// K/N: compute only the K-th of N interleaved parts (1-based); join them with `dde merge`.
    #[arg(long)]
    shard: Option<String>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// The resonator's feedback law (its shorthand, without FILE).
    #[arg(long, value_parser = super::values::variant())]
    variant: Option<Variant>,
    /// MIN,MAX,POINTS of the normalised frequency wbar = w / sqrt(k_a/J_a) (with --variant).
    #[arg(long, value_delimiter = ',', value_name = "MIN,MAX,POINTS")]
    wbar: Option<Vec<f64>>,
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

fn kind_name(k: EndKind) -> &'static str {
    match k {
        EndKind::Crossing => "crossing",
        EndKind::RangeEnd => "range_end",
        EndKind::BranchEnd => "branch_end",
        EndKind::Uncertified => "uncertified_neighbour",
    }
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
    match (&args.file, &args.vary, args.variant, &args.wbar) {
        (Some(file), Some(vary), None, None) => run_vary(args, file, vary),
        (None, None, Some(variant), Some(wbar)) => run_variant(args, variant, wbar),
        (Some(_), None, _, _) => Err(CliError::input("FILE needs --vary NAME=MIN,MAX,POINTS")),
        (None, Some(_), _, _) => Err(CliError::input("--vary needs a problem FILE")),
        (None, None, Some(_), None) => Err(CliError::input("--variant needs --wbar MIN,MAX,POINTS")),
        (None, None, None, _) => Err(CliError::input(
            "give a problem FILE with --vary NAME=MIN,MAX,POINTS, or --variant V --wbar MIN,MAX,POINTS",
        )),
        _ => Err(CliError::input(
            "FILE --vary and --variant --wbar are two forms of sweep: give one",
        )),
    }
}

fn options(args: &SweepArgs) -> SweepOptions {
    SweepOptions {
        chunk_size: args.chunk.max(1),
        warm_start: !args.cold,
        ..SweepOptions::default()
    }
}

/// The part of a sharded sweep: its points and what `merge` needs to finish the study.
pub(crate) fn sweep_part(
    shard: Shard,
    file: &Path,
    text: &str,
    vary: &str,
    options: &SweepOptions,
    points: &[(usize, engine::Point)],
) -> Value {
    json!({
        "dde_part": "sweep",
        "shard": [shard.k, shard.n],
        "file": file.display().to_string(),
        "problem": text,
        "args": {"vary": vary, "chunk": options.chunk_size, "cold": !options.warm_start},
        "points": points.iter().map(|(i, p)| point_to_part(*i, p)).collect::<Vec<_>>(),
    })
}

fn run_vary(args: &SweepArgs, file: &Path, vary: &str) -> Result<String, CliError> {
    if !args.params.is_empty() {
        return Err(CliError::input(
            "--param belongs to --variant; a FILE sets its own parameters",
        ));
    }
    let (text, problem) = read_problem(file)?;
    let axis = parse_axis("--vary", vary)?;
    check_names(&problem, &[axis.name.as_str()])?;
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?;
    let options = options(args);
    let family = |v: f64| member(&problem, &[(axis.name.as_str(), v)]);
    let indices: Vec<usize> = (0..axis.points)
        .filter(|i| shard.is_none_or(|s| s.owns(i / options.chunk_size)))
        .collect();
    let progress = Progress::new(indices.len() as u64, args.quiet, "sweep");
    let points = engine::points(
        &family,
        axis.min,
        axis.max,
        axis.points,
        &indices,
        &options,
        &|n| progress.inc(n),
    )?;
    drop(progress);
    if let Some(shard) = shard {
        let indexed: Vec<(usize, engine::Point)> = indices.into_iter().zip(points).collect();
        return Ok(sweep_part(shard, file, &text, vary, &options, &indexed).to_string());
    }
    let s = engine::finish(&family, points, &options)?;
    if args.json {
        return Ok(sweep_json(&file.display().to_string(), &axis, &s).to_string());
    }
    let mut out = vec![format!(
        "{}: {} points in {} [{}, {}]",
        file.display(),
        axis.points,
        axis.name,
        fmt_num(axis.min),
        fmt_num(axis.max)
    )];
    out.push(format!(
        "{:>14} {:>14} {:>9} {:>9}",
        axis.name, "abscissa", "stable", "certified"
    ));
    for p in &s.points {
        let a = p
            .abscissa
            .map_or("no member".to_string(), |a| format!("{a:.6}"));
        let st = p.stable.map_or("?", |b| if b { "yes" } else { "no" });
        out.push(format!(
            "{:>14.6} {a:>14} {st:>9} {:>9}",
            p.value, p.certified
        ));
    }
    out.push(String::new());
    if s.stable_intervals.is_empty() {
        out.push("no stable interval".into());
    }
    for (k, i) in s.stable_intervals.iter().enumerate() {
        out.push(format!(
            "stable interval {}: [{:.9}, {:.9}] ({} .. {})",
            k + 1,
            i.lo.value,
            i.hi.value,
            kind_name(i.lo.kind).replace('_', " "),
            kind_name(i.hi.kind).replace('_', " ")
        ));
    }
    for c in &s.crossings {
        out.push(crossing_line(&axis.name, c, 9));
    }
    Ok(out.join("\n"))
}

fn run_variant(args: &SweepArgs, variant: Variant, wbar: &[f64]) -> Result<String, CliError> {
    if args.shard.is_some() {
        return Err(CliError::input(
            "--shard applies to FILE --vary (and chart), not to --variant",
        ));
    }
    let params = parameters_with_overrides(&args.params)?;
    let (min, max, points) = parse_range(wbar)?;
    if args.branch == 0 {
        return Err(CliError::input("--branch must be at least 1"));
    }
    if !args.alpha.is_finite() {
        return Err(CliError::input("--alpha must be finite"));
    }
    let options = options(args);
    let s = sweep_with_options(
        &params,
        variant,
        args.alpha,
        args.branch,
        min,
        max,
        points,
        &options,
    )
    .map_err(|e| match e {
        Error::Model(m) => super::tune::model_arg_error(&m),
        other => CliError::from(other),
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
                .map(|i| json!({"lo": end_json(&i.lo.to_end(), "wbar"), "hi": end_json(&i.hi.to_end(), "wbar")}))
                .collect::<Vec<_>>(),
            "crossings": crossings_json(&s.crossings),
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
