//! What `dde sweep FILE --vary`, `dde chart` and `dde merge` share: ranges `NAME=MIN,MAX,N`,
//! the families of a problem file, the JSON of their results, progress bars and exit statuses.

use std::io::IsTerminal;
use std::path::Path;

use super::CliError;
use crate::error::ProblemError;
use crate::problem::Problem;
use crate::study::boundary::CurveKind;
use crate::study::chart::{Axis, Chart};
pub(crate) use crate::study::file::member;
use crate::study::sweep::{Crossing, End, EndKind, FamilySweep, Side, MAX_POINTS};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::{json, Value};

/// `NAME=MIN,MAX,N` of `flag`.
pub(crate) fn parse_axis(flag: &str, text: &str) -> Result<Axis, CliError> {
    let bad = |why: &str| CliError::input(format!("{flag} `{text}`: {why}"));
    let (name, rest) = text
        .split_once('=')
        .ok_or_else(|| bad("expected NAME=MIN,MAX,POINTS"))?;
    let parts: Vec<&str> = rest.split(',').map(str::trim).collect();
    if parts.len() != 3 || name.trim().is_empty() {
        return Err(bad("expected NAME=MIN,MAX,POINTS"));
    }
    let min: f64 = parts[0].parse().map_err(|_| bad("MIN is not a number"))?;
    let max: f64 = parts[1].parse().map_err(|_| bad("MAX is not a number"))?;
    let points: usize = parts[2]
        .parse()
        .map_err(|_| bad("POINTS is not a whole number"))?;
    if !min.is_finite() || !max.is_finite() {
        return Err(bad("MIN and MAX must be finite"));
    }
    if min >= max {
        return Err(bad("expected MIN < MAX"));
    }
    if !(2..=MAX_POINTS).contains(&points) {
        return Err(bad(&format!("POINTS must be between 2 and {MAX_POINTS}")));
    }
    Ok(Axis {
        name: name.trim().to_string(),
        min,
        max,
        points,
    })
}

/// Checks that every name is a parameter of the file (exit 2 naming it otherwise).
pub(crate) fn check_names(problem: &Problem, names: &[&str]) -> Result<(), CliError> {
    for name in names {
        if !problem.parameter_names().iter().any(|n| n == name) {
            return Err(ProblemError::UnknownParameter {
                file: problem.path.clone(),
                name: (*name).to_string(),
                known: problem.parameter_names().join(", "),
            }
            .into());
        }
    }
    Ok(())
}

/// Reads a problem file's text (kept for the parts of a sharded run) and parses it.
pub(crate) fn read_problem(path: &Path) -> Result<(String, Problem), CliError> {
    let text = std::fs::read_to_string(path).map_err(|source| {
        CliError::from(ProblemError::Io {
            file: path.to_path_buf(),
            source,
        })
    })?;
    let problem = Problem::from_toml(&text, path)?;
    problem.check_dense_conversion("`dde sweep --vary` and `dde chart`")?;
    Ok((text, problem))
}

/// A progress bar on stderr when it is a terminal and not `quiet`; nothing otherwise.
pub(crate) struct Progress(Option<ProgressBar>);

impl Progress {
    pub(crate) fn new(total: u64, quiet: bool, what: &str) -> Self {
        if quiet || !std::io::stderr().is_terminal() {
            return Progress(None);
        }
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
        if let Ok(style) =
            ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} points ({eta} left)")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(what.to_string());
        Progress(Some(bar))
    }

    /// Removes the bar (also done on drop).
    pub(crate) fn finish(&self) {
        if let Some(b) = &self.0 {
            b.finish_and_clear();
        }
    }

    pub(crate) fn set_position(&self, pos: u64) {
        if let Some(b) = &self.0 {
            b.set_position(pos);
        }
    }

    pub(crate) fn inc(&self, n: u64) {
        if let Some(b) = &self.0 {
            b.inc(n);
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(b) = &self.0 {
            b.finish_and_clear();
        }
    }
}

pub(crate) fn kind_name(k: EndKind) -> &'static str {
    match k {
        EndKind::Crossing => "crossing",
        EndKind::RangeEnd => "range_end",
        EndKind::BranchEnd => "branch_end",
        EndKind::Uncertified => "uncertified_neighbour",
    }
}

/// An interval end as JSON, its position under `key` (`value`, or `wbar` for `--variant`).
pub(crate) fn end_json(e: &End, key: &str) -> Value {
    let mut v = json!({
        "kind": kind_name(e.kind),
        "bracket": [e.bracket.0, e.bracket.1],
        "crossing_root": e.crossing_root.map(|r| json!({"re": r.re, "im": r.im})),
        "confirmed": e.confirmed,
        "jump": e.jump.map(|(a, b)| json!({"inside": a, "outside": b})),
        "brent_evaluations": e.brent_evaluations,
        "checks": e.checks.iter().map(|c| json!({
            "method": match c.method {
                crate::stability::AbscissaMethod::Spectral => "spectral",
                crate::stability::AbscissaMethod::Qpmr => "qpmr",
            },
            "side": match c.side { Side::Inside => "inside", Side::Outside => "outside" },
            key: c.value,
            "abscissa": c.abscissa,
            "certified": c.certified,
        })).collect::<Vec<_>>(),
    });
    v[key] = json!(e.value);
    v
}

/// A crossing as a line of a table, the parameter `name` to `digits` decimals.
pub(crate) fn crossing_line(name: &str, c: &Crossing, digits: usize) -> String {
    format!(
        "crossing at {name} = {:.digits$}: omega = {} ({}), {}{}",
        c.value,
        super::fmt_num(c.omega),
        if c.omega > 0.0 {
            "a Hopf pair"
        } else {
            "a real root"
        },
        if c.direction > 0 {
            "destabilising"
        } else {
            "stabilising"
        },
        if c.confirmed {
            ""
        } else {
            ", NOT confirmed by both methods"
        }
    )
}

/// Crossings as JSON.
pub(crate) fn crossings_json(c: &[Crossing]) -> Value {
    c.iter()
        .map(|c| {
            json!({
                "value": c.value,
                "omega": c.omega,
                "direction": c.direction,
                "speed": c.speed,
                "confirmed": c.confirmed,
            })
        })
        .collect()
}

/// The JSON of `dde sweep FILE --vary` (no wall times: a merged run prints the same bytes).
pub(crate) fn sweep_json(file: &str, axis: &Axis, s: &FamilySweep) -> Value {
    let body = json!({
        "file": file,
        "parameter": axis.name,
        "range": {"min": axis.min, "max": axis.max, "points": axis.points},
        "points": s.points.iter().map(|p| json!({
            "value": p.value,
            "abscissa": p.abscissa,
            "abscissa_error": p.abscissa_error,
            "stable": p.stable,
            "certified": p.certified,
            "exists": p.exists(),
            "rightmost": p.rightmost.map(|r| json!({"re": r.re, "im": r.im})),
        })).collect::<Vec<_>>(),
        "stable_intervals": s.stable_intervals.iter().map(|i| i.bounds()).collect::<Vec<_>>(),
        "interval_ends": s.stable_intervals.iter()
            .map(|i| json!({"lo": end_json(&i.lo, "value"), "hi": end_json(&i.hi, "value")}))
            .collect::<Vec<_>>(),
        "crossings": crossings_json(&s.crossings),
    });
    super::json::document("sweep", super::json::STUDY_SWEEP_UNITS, body)
}

fn axis_json(a: &Axis) -> Value {
    json!({"name": a.name, "min": a.min, "max": a.max, "points": a.points})
}

/// The JSON of `dde chart` (no wall times: a merged run prints the same bytes).
pub(crate) fn chart_json(file: &str, c: &Chart) -> Value {
    let grid = |f: &dyn Fn(&crate::study::sweep::Point) -> Value| -> Value {
        c.rows
            .iter()
            .map(|r| r.points.iter().map(f).collect::<Vec<_>>())
            .collect()
    };
    let body = json!({
        "file": file,
        "x": axis_json(&c.x),
        "y": axis_json(&c.y),
        "abscissa": grid(&|p| json!(p.abscissa)),
        "certified": grid(&|p| json!(p.certified)),
        "stable": grid(&|p| json!(p.stable)),
        "boundaries": c.boundaries.iter().map(|b| json!({
            "kind": match b.kind { CurveKind::Hopf => "hopf", CurveKind::Real => "real" },
            "points": b.points,
            "closed": b.closed,
            "confirmed": b.confirmed.iter().all(|&ok| ok),
            "unconfirmed_points": b.confirmed.iter().filter(|&&ok| !ok).count(),
        })).collect::<Vec<_>>(),
    });
    super::json::document("chart", super::json::CHART_UNITS, body)
}
