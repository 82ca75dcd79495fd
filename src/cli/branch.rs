//! `dde continue FILE --vary NAME=FROM,TO`: the branch of equilibria of a `[nonlinear_system]`
//! in one parameter, the certified stability of every point, its Hopf points (with `omega` and
//! the first Lyapunov coefficient) and folds ([`crate::bifurcation`]); a table, `--json`, a
//! tidy `--csv` and a bifurcation diagram (`--plot`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use serde_json::{json, Value};

use super::diagram::{Curve, Diagram, Marker};
use super::CliError;
use crate::bifurcation::{
    continue_equilibria, follow_curve, ContinuationOptions, EquilibriumBranch, Plane, SpecialCurve,
    SpecialKind,
};
use crate::problem::{Problem, ProblemKind};

/// Arguments of `dde continue`.
#[derive(Debug, Args)]
pub struct ContinueArgs {
    /// The problem file (TOML) with a [nonlinear_system] and an [equilibrium] guess.
    file: PathBuf,
    /// NAME=FROM,TO: the parameter of FILE to vary, from the equilibrium at FROM towards TO.
    #[arg(long)]
    vary: String,
    /// The first step in arclength of (state, parameter); default a fiftieth of the range.
    #[arg(long)]
    step: Option<f64>,
    /// Most points on the branch.
    #[arg(long, default_value_t = 2000)]
    max_points: usize,
    /// The state drawn by --plot (default the first).
    #[arg(long)]
    state: Option<String>,
    /// NAME2=MIN,MAX: continue each Hopf point and fold in the plane of the varied parameter
    /// (within its range) and NAME2 (within MIN..MAX): the stability boundary in two parameters.
    #[arg(long)]
    follow: Option<String>,
    /// Draw the two-parameter curves of --follow into this PNG or SVG file.
    #[arg(long)]
    plot_curves: Option<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
    /// Write the branch as CSV (one row per point) to this file.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Draw the bifurcation diagram into this PNG or SVG file.
    #[arg(long)]
    plot: Option<PathBuf>,
}

/// `NAME=FROM,TO`.
pub(crate) fn parse_range(flag: &str, text: &str) -> Result<(String, f64, f64), CliError> {
    let bad = |why: &str| CliError::input(format!("{flag} `{text}`: {why}"));
    let (name, rest) = text
        .split_once('=')
        .ok_or_else(|| bad("expected NAME=FROM,TO"))?;
    let parts: Vec<&str> = rest.split(',').map(str::trim).collect();
    if parts.len() != 2 || name.trim().is_empty() {
        return Err(bad("expected NAME=FROM,TO"));
    }
    let from: f64 = parts[0].parse().map_err(|_| bad("FROM is not a number"))?;
    let to: f64 = parts[1].parse().map_err(|_| bad("TO is not a number"))?;
    if !from.is_finite() || !to.is_finite() {
        return Err(bad("FROM and TO must be finite"));
    }
    if from == to {
        return Err(bad("FROM and TO are equal: the range is empty"));
    }
    Ok((name.trim().to_string(), from, to))
}

/// The nonlinear problem of a file, or exit 2 saying why not.
pub(crate) fn nonlinear(
    problem: &Problem,
    what: &str,
) -> Result<crate::nonlinear::NonlinearProblem, CliError> {
    match &problem.kind {
        ProblemKind::Nonlinear(nl) => Ok((**nl).clone()),
        _ => Err(CliError::input(format!(
            "{}: [{}] has no {what}; give a [nonlinear_system]",
            problem.path.display(),
            problem.kind_name()
        ))),
    }
}

fn opt(v: Option<f64>) -> Value {
    v.filter(|x| x.is_finite()).map_or(Value::Null, Value::from)
}

fn criticality(lyapunov: Option<f64>) -> Value {
    match lyapunov {
        Some(l) if l < 0.0 => json!("supercritical"),
        Some(l) if l > 0.0 => json!("subcritical"),
        _ => Value::Null,
    }
}

fn curves_json(follow: &str, curves: &[SpecialCurve], branch: &EquilibriumBranch) -> Value {
    let list: Vec<Value> = curves
        .iter()
        .map(|c| {
            json!({
                "kind": c.kind.name(),
                "points": c.points.iter().map(|q| json!({
                    "x": q.x,
                    "y": q.y,
                    "omega": opt(q.omega),
                    "state": q.state,
                })).collect::<Vec<_>>(),
                "notes": c.notes,
            })
        })
        .collect();
    json!({"x": branch.parameter, "y": follow, "curves": list})
}

fn to_json(
    file: &Path,
    states: &[String],
    b: &EquilibriumBranch,
    (from, to): (f64, f64),
    curves: Option<Value>,
    wall: f64,
) -> Value {
    let branch: Vec<Value> = b
        .points
        .iter()
        .map(|p| {
            json!({
                "parameter": p.point.parameter,
                "state": p.point.state,
                "residual": p.point.residual,
                "abscissa": opt(p.abscissa),
                "abscissa_error": opt(p.abscissa_error),
                "certified": p.certified,
                "stable": p.stable,
                "unstable_count": p.unstable_count,
            })
        })
        .collect();
    let special: Vec<Value> = b
        .special_points
        .iter()
        .map(|s| {
            json!({
                "kind": s.kind.name(),
                "parameter": s.parameter,
                "state": s.state,
                "omega": opt(s.omega),
                "lyapunov": opt(s.lyapunov),
                "criticality": criticality(s.lyapunov),
                "residual": s.residual,
                "notes": s.notes,
            })
        })
        .collect();
    let mut body = json!({
        "file": file.display().to_string(),
        "parameter": b.parameter,
        "range": {"from": from, "to": to},
        "states": states,
        "branch": branch,
        "special_points": special,
        "notes": super::json::notes(&b.notes),
        "stats": super::json::stats(wall, json!({"points": b.points.len()})),
    });
    if let (Some(c), Value::Object(map)) = (curves, &mut body) {
        map.insert("two_parameter".into(), c);
    }
    super::json::document("continue", super::json::CONTINUE_UNITS, body)
}

fn verdict(stable: Option<bool>) -> &'static str {
    match stable {
        Some(true) => "stable",
        Some(false) => "unstable",
        None => "undecided",
    }
}

fn table(states: &[String], b: &EquilibriumBranch) -> String {
    let mut out = String::new();
    let _ = write!(out, "{:>14}", b.parameter);
    for s in states {
        let _ = write!(out, "  {s:>14}");
    }
    let _ = writeln!(
        out,
        "  {:>12}  {:>9}  {:>8}",
        "abscissa", "verdict", "unstable"
    );
    for p in &b.points {
        let _ = write!(out, "{:>14.8}", p.point.parameter);
        for v in &p.point.state {
            let _ = write!(out, "  {v:>14.8}");
        }
        let count = p.unstable_count.map_or("?".to_string(), |c| c.to_string());
        let a = p.abscissa.map_or("-".to_string(), |a| format!("{a:.6}"));
        let _ = writeln!(out, "  {a:>12}  {:>9}  {count:>8}", verdict(p.stable));
    }
    if b.special_points.is_empty() {
        let _ = writeln!(out, "no special points");
    }
    for s in &b.special_points {
        match s.kind {
            SpecialKind::Hopf => {
                let l = s
                    .lyapunov
                    .map_or("not computed".to_string(), |l| format!("{l:.6e}"));
                let c = criticality(s.lyapunov);
                let _ = writeln!(
                    out,
                    "hopf  {} = {:.12}  omega = {:.12}  state = {:?}  first Lyapunov coefficient {l} ({})",
                    b.parameter,
                    s.parameter,
                    s.omega.unwrap_or(f64::NAN),
                    s.state,
                    c.as_str().unwrap_or("undecided")
                );
            }
            SpecialKind::Fold => {
                let _ = writeln!(
                    out,
                    "fold  {} = {:.12}  state = {:?}",
                    b.parameter, s.parameter, s.state
                );
            }
        }
    }
    for n in super::json::notes(&b.notes) {
        let _ = writeln!(out, "note: {n}");
    }
    out.trim_end().to_string()
}

fn write_csv(states: &[String], b: &EquilibriumBranch, out: &Path) -> Result<(), CliError> {
    // Names are identifiers and values numbers or booleans: no field needs quoting.
    let mut text = String::new();
    let mut header = vec![b.parameter.clone()];
    header.extend(states.iter().cloned());
    header.extend(
        [
            "abscissa",
            "abscissa_error",
            "certified",
            "stable",
            "unstable_count",
        ]
        .map(String::from),
    );
    let _ = writeln!(text, "{}", header.join(","));
    for p in &b.points {
        let mut row = vec![p.point.parameter.to_string()];
        row.extend(p.point.state.iter().map(f64::to_string));
        row.push(p.abscissa.map_or(String::new(), |a| a.to_string()));
        row.push(p.abscissa_error.map_or(String::new(), |a| a.to_string()));
        row.push(p.certified.to_string());
        row.push(p.stable.map_or(String::new(), |s| s.to_string()));
        row.push(p.unstable_count.map_or(String::new(), |c| c.to_string()));
        let _ = writeln!(text, "{}", row.join(","));
    }
    std::fs::write(out, text)
        .map_err(|e| CliError::failure(format!("--csv {}: {e}", out.display())))
}

fn diagram(states: &[String], state: usize, b: &EquilibriumBranch) -> Diagram {
    let curve = Curve {
        label: "equilibria".into(),
        points: b
            .points
            .iter()
            .map(|p| (p.point.parameter, p.point.state[state]))
            .collect(),
        stable: b.points.iter().map(|p| p.stable).collect(),
        solid: None,
    };
    let markers = equilibrium_markers(b, state);
    Diagram {
        title: format!("equilibria of {} along {}", states[state], b.parameter),
        x_label: b.parameter.clone(),
        y_label: states[state].clone(),
        curves: vec![curve],
        markers,
    }
}

fn curve_diagram(x: &str, y: &str, curves: &[SpecialCurve]) -> Diagram {
    let colour = |k: SpecialKind| match k {
        SpecialKind::Hopf => plotters::style::RGBColor(178, 24, 43),
        SpecialKind::Fold => plotters::style::RGBColor(33, 102, 172),
    };
    Diagram {
        title: format!("Hopf and fold curves in ({x}, {y})"),
        x_label: x.into(),
        y_label: y.into(),
        curves: curves
            .iter()
            .map(|c| Curve {
                label: format!("{} curve", c.kind.name()),
                points: c.points.iter().map(|q| (q.x, q.y)).collect(),
                stable: vec![None; c.points.len()],
                solid: Some(colour(c.kind)),
            })
            .collect(),
        markers: Vec::new(),
    }
}

/// The Hopf points (`H`) and folds (`LP`) of a branch as labelled markers on state `state`.
pub(crate) fn equilibrium_markers(b: &EquilibriumBranch, state: usize) -> Vec<Marker> {
    b.special_points
        .iter()
        .map(|s| Marker {
            at: (s.parameter, s.state[state]),
            label: match s.kind {
                SpecialKind::Hopf => format!(" H ({:.4})", s.parameter),
                SpecialKind::Fold => format!(" LP ({:.4})", s.parameter),
            },
        })
        .collect()
}

/// The index of `--state` (default the first), exit 2 for an unknown name.
pub(crate) fn state_index(states: &[String], state: Option<&str>) -> Result<usize, CliError> {
    match state {
        None => Ok(0),
        Some(name) => states.iter().position(|s| s == name).ok_or_else(|| {
            CliError::input(format!(
                "--state {name}: not a state (the states are {})",
                states.join(", ")
            ))
        }),
    }
}

pub(crate) fn run(args: &ContinueArgs) -> Result<String, CliError> {
    let start = Instant::now();
    let (name, from, to) = parse_range("--vary", &args.vary)?;
    for out in [&args.plot, &args.plot_curves].into_iter().flatten() {
        super::plot::check_extension(out)?;
    }
    let follow = args
        .follow
        .as_deref()
        .map(|f| parse_range("--follow", f))
        .transpose()?;
    if args.plot_curves.is_some() && follow.is_none() {
        return Err(CliError::input(
            "--plot-curves needs --follow NAME2=MIN,MAX",
        ));
    }
    if let Some(h) = args.step {
        if !(h.is_finite() && h > 0.0) {
            return Err(CliError::input(format!(
                "--step {h}: expected a positive number"
            )));
        }
    }
    let problem = Problem::from_file(&args.file)?;
    let nl = nonlinear(&problem, "equilibria to continue")?;
    let states = nl.system.states().to_vec();
    let state = state_index(&states, args.state.as_deref())?;
    let options = ContinuationOptions {
        step: args.step,
        max_points: args.max_points,
        ..ContinuationOptions::default()
    };
    let branch = continue_equilibria(&nl.system, &name, &nl.guess, from, to, &options)
        .map_err(|e| CliError::in_context(problem.path.display(), &e))?;
    let mut curves = Vec::new();
    let mut notes = Vec::new();
    if let Some((name2, lo, hi)) = &follow {
        if !nl.system.parameters().contains(name2) {
            let known: Vec<&str> = nl.system.parameters().names().collect();
            return Err(CliError::input(format!(
                "--follow: \"{name2}\" is not in [parameters] (known: {})",
                known.join(", ")
            )));
        }
        if name2 == &name {
            return Err(CliError::input(
                "--follow names the parameter of --vary: give another",
            ));
        }
        let plane = Plane {
            system: &nl.system,
            x: (&name, from.min(to), from.max(to)),
            y: (name2, lo.min(*hi), lo.max(*hi)),
        };
        let step = args
            .step
            .unwrap_or(((to - from).abs() + (hi - lo).abs()) / 100.0);
        for s in &branch.special_points {
            match follow_curve(&plane, s, step) {
                Ok(c) => curves.push(c),
                Err(e) => notes.push(format!(
                    "the {} point at {name} = {} was not continued: {e}",
                    s.kind.name(),
                    s.parameter
                )),
            }
        }
    }
    let mut branch = branch;
    branch.notes.extend(notes);
    if let Some(out) = &args.csv {
        write_csv(&states, &branch, out)?;
    }
    if let (Some(out), Some((name2, _, _))) = (&args.plot_curves, &follow) {
        super::diagram::draw(&curve_diagram(&name, name2, &curves), out)?;
    }
    if let Some(out) = &args.plot {
        super::diagram::draw(&diagram(&states, state, &branch), out)?;
    }
    let wall = start.elapsed().as_secs_f64();
    if args.json {
        let two = follow
            .as_ref()
            .map(|(name2, _, _)| curves_json(name2, &curves, &branch));
        return Ok(to_json(&problem.path, &states, &branch, (from, to), two, wall).to_string());
    }
    Ok(table(&states, &branch))
}
