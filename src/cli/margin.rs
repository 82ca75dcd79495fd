//! `dde margin FILE --vary NAME=MIN,MAX`: the largest interval of a parameter around its value in
//! the file on which the problem stays stable, within `[MIN, MAX]`
//! ([`crate::study::margin`]): ends refined to 1e-10 and confirmed from both sides by both
//! methods, the crossing frequency and direction at each crossing end.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use serde_json::{json, Value};

use super::branch::parse_range;
use super::study::{
    check_names, crossing_line, crossings_json, end_json, kind_name, member, read_problem,
};
use super::{fmt_num, CliError};
use crate::study::margin::{margin, Margin};
use crate::study::sweep::SweepOptions;

/// Arguments of `dde margin`.
#[derive(Debug, Args)]
pub struct MarginArgs {
    /// The problem file (TOML).
    file: PathBuf,
    /// NAME=MIN,MAX: a `[parameters]` entry and the range searched around its value.
    #[arg(long)]
    vary: String,
    /// Grid points over the whole range (the resolution: an unstable window narrower than the
    /// spacing between two stable grid points is not seen).
    #[arg(long, default_value_t = 41)]
    points: usize,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

fn to_json(file: &str, name: &str, m: &Margin, range: (f64, f64), wall: f64) -> Value {
    let interval = m.interval().unwrap_or([f64::NAN; 2]);
    let body = json!({
        "file": file,
        "parameter": name,
        "value": m.value,
        "range": {"min": range.0, "max": range.1},
        "abscissa": m.abscissa,
        "interval": interval,
        "ends": {
            "lo": m.lo.as_ref().map(|e| end_json(e, "value")),
            "hi": m.hi.as_ref().map(|e| end_json(e, "value")),
        },
        "crossings": crossings_json(&m.crossings),
        "grid_spacing": m.spacing,
        "stats": super::json::stats(wall, json!({})),
    });
    super::json::document("margin", super::json::MARGIN_UNITS, body)
}

pub(crate) fn run(args: &MarginArgs) -> Result<String, CliError> {
    let start = Instant::now();
    let (name, min, max) = parse_range("--vary", &args.vary)?;
    if min > max {
        return Err(CliError::input(format!(
            "--vary `{}`: expected MIN < MAX",
            args.vary
        )));
    }
    if !(3..=100_000).contains(&args.points) {
        return Err(CliError::input(format!(
            "--points {}: between 3 and 100000",
            args.points
        )));
    }
    let (_, problem) = read_problem(&args.file)?;
    check_names(&problem, &[name.as_str()])?;
    let Some(value) = problem.parameters.get(&name) else {
        return Err(CliError::input(format!(
            "{}: `{name}` has no value in [parameters] to take the margin around",
            problem.path.display()
        )));
    };
    let family = |v: f64| member(&problem, &[(name.as_str(), v)]);
    let m = margin(
        &family,
        value,
        (min, max),
        args.points,
        &SweepOptions::default(),
    )
    .map_err(|e| CliError::in_context(format!("{}: --vary", problem.path.display()), &e))?;
    match m.stable {
        Some(true) => {}
        Some(false) => {
            return Err(CliError::input(format!(
                "{}: unstable at {name} = {value} (certified abscissa {}): no stability margin around it",
                problem.path.display(),
                m.abscissa.map_or("unknown".into(), fmt_num)
            )))
        }
        None => {
            return Err(CliError::failure(format!(
                "{}: the stability at {name} = {value} is undecided (abscissa {}): no margin can be certified",
                problem.path.display(),
                m.abscissa.map_or("unknown".into(), fmt_num)
            )))
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let file = problem.path.display().to_string();
    if args.json {
        return Ok(to_json(&file, &name, &m, (min, max), wall).to_string());
    }
    let (lo, hi) = (m.lo.as_ref(), m.hi.as_ref());
    let mut out = vec![format!(
        "{file}: {name} = {} is stable (certified abscissa {})",
        fmt_num(value),
        m.abscissa.map_or("unknown".into(), fmt_num)
    )];
    if let (Some(lo), Some(hi)) = (lo, hi) {
        out.push(format!(
            "stable for {name} in [{:.12}, {:.12}] ({} .. {}), grid spacing {}",
            lo.value,
            hi.value,
            kind_name(lo.kind).replace('_', " "),
            kind_name(hi.kind).replace('_', " "),
            fmt_num(m.spacing)
        ));
    }
    for c in &m.crossings {
        out.push(crossing_line(&name, c, 12));
    }
    Ok(out.join("\n"))
}
