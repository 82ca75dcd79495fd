//! `dde orbits FILE --vary NAME=FROM,TO [--at V1,V2,...]`: the branch of periodic orbits born at
//! the first Hopf point of the equilibrium branch between `FROM` and `TO`, by orthogonal
//! collocation, continued towards `TO`, with each orbit's period, extrema, Floquet multipliers
//! and stability, and the folds of cycles, period doublings and torus bifurcations on the way
//! ([`crate::bifurcation::orbit`]).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use serde_json::{json, Value};

use super::branch::{nonlinear, parse_range, state_index};
use super::diagram::{Curve, Diagram, Marker};
use super::CliError;
use crate::bifurcation::orbit::{
    continue_orbits, ContinuationOptions as OrbitContinuation, OrbitBranch, OrbitSpecialKind,
    PeriodicOrbit,
};
use crate::bifurcation::{continue_equilibria, ContinuationOptions, SpecialKind};
use crate::problem::Problem;

/// Arguments of `dde orbits`.
#[derive(Debug, Args)]
pub struct OrbitsArgs {
    /// The problem file (TOML) with a [nonlinear_system] and an [equilibrium] guess.
    file: PathBuf,
    /// NAME=FROM,TO: the parameter to vary; the orbits start at the first Hopf point of the
    /// equilibrium branch from FROM towards TO and are continued towards TO.
    #[arg(long)]
    vary: String,
    /// Parameter values at which to report the orbits exactly (comma-separated).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    at: Vec<f64>,
    /// Collocation intervals.
    #[arg(long, default_value_t = 40)]
    intervals: usize,
    /// Degree of the collocation polynomials (3 to 5).
    #[arg(long, default_value_t = 4)]
    degree: usize,
    /// Most orbits on the branch.
    #[arg(long, default_value_t = 200)]
    max_points: usize,
    /// The state drawn by --plot (default the first).
    #[arg(long)]
    state: Option<String>,
    /// Write the branch as CSV (one row per orbit: parameter, period, max and min of each
    /// state, the dominant nontrivial multiplier's modulus, stable) to this file.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
    /// Draw the bifurcation diagram (equilibria, and the orbits' max and min) into this PNG or
    /// SVG file.
    #[arg(long)]
    plot: Option<PathBuf>,
}

fn kind_name(k: OrbitSpecialKind) -> &'static str {
    match k {
        OrbitSpecialKind::Fold => "fold",
        OrbitSpecialKind::PeriodDoubling => "period_doubling",
        OrbitSpecialKind::Torus => "torus",
    }
}

fn kind_label(k: OrbitSpecialKind) -> &'static str {
    match k {
        OrbitSpecialKind::Fold => "LPC",
        OrbitSpecialKind::PeriodDoubling => "PD",
        OrbitSpecialKind::Torus => "NS",
    }
}

/// The amplitude of the first orbit: small against the equilibrium's scale, large against the
/// collapse threshold of the corrector.
fn start_amplitude(equilibrium: &[f64]) -> f64 {
    let scale = equilibrium.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    1e-2 * scale
}

fn requested(at: &[f64], p: f64) -> bool {
    at.contains(&p)
}

pub(crate) fn run(args: &OrbitsArgs) -> Result<String, CliError> {
    let start = Instant::now();
    let (name, from, to) = parse_range("--vary", &args.vary)?;
    if let Some(out) = &args.plot {
        super::plot::check_extension(out)?;
    }
    if let Some(a) = args.at.iter().find(|a| !a.is_finite()) {
        return Err(CliError::input(format!("--at {a}: not a finite number")));
    }
    let problem = Problem::from_file(&args.file)?;
    let nl = nonlinear(&problem, "periodic orbits to compute")?;
    let states = nl.system.states().to_vec();
    let state = state_index(&states, args.state.as_deref())?;
    let equilibria = continue_equilibria(
        &nl.system,
        &name,
        &nl.guess,
        from,
        to,
        &ContinuationOptions::default(),
    )
    .map_err(|e| CliError::in_context(problem.path.display(), &e))?;
    let Some(hopf) = equilibria
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::Hopf)
    else {
        return Err(CliError::input(format!(
            "{}: the equilibrium branch from {name} = {from} to {to} has no Hopf point, so no periodic orbits are born on it{}",
            problem.path.display(),
            if equilibria.notes.is_empty() {
                String::new()
            } else {
                format!(" ({})", equilibria.notes.join("; "))
            }
        )));
    };
    let omega = hopf.omega.unwrap_or(f64::NAN);
    let guess = PeriodicOrbit::from_hopf(
        hopf.parameter,
        &hopf.state,
        omega,
        &hopf.eigenvector,
        start_amplitude(&hopf.state),
        args.intervals,
        args.degree,
    )
    .map_err(|e| CliError::in_context(problem.path.display(), &e))?;
    let options = OrbitContinuation {
        max_points: args.max_points,
        ..OrbitContinuation::default()
    };
    let branch = continue_orbits(&nl.system, &name, guess, to, &args.at, &options);
    if branch.points.is_empty() {
        return Err(CliError::failure(format!(
            "{}: no periodic orbit was computed from the Hopf point at {name} = {}: {}",
            problem.path.display(),
            hopf.parameter,
            branch.notes.join("; ")
        )));
    }
    if let Some(out) = &args.plot {
        super::diagram::draw(&diagram(&states, state, &name, &equilibria, &branch), out)?;
    }
    if let Some(out) = &args.csv {
        write_csv(&states, &name, &branch, out)?;
    }
    let wall = start.elapsed().as_secs_f64();
    if args.json {
        return Ok(to_json(&problem, &states, &name, hopf, &branch, &args.at, wall).to_string());
    }
    Ok(table(
        &states,
        &name,
        hopf.parameter,
        omega,
        &branch,
        &args.at,
    ))
}

fn write_csv(
    states: &[String],
    name: &str,
    b: &OrbitBranch,
    out: &std::path::Path,
) -> Result<(), CliError> {
    // Names are identifiers and values numbers or booleans: no field needs quoting.
    let mut text = String::new();
    let mut header = vec![name.to_string(), "period".into()];
    for s in states {
        header.push(format!("max_{s}"));
        header.push(format!("min_{s}"));
    }
    header.extend(["dominant_multiplier_modulus".into(), "stable".to_string()]);
    let _ = writeln!(text, "{}", header.join(","));
    for p in &b.points {
        let o = &p.orbit;
        let mut row = vec![o.parameter.to_string(), o.period.to_string()];
        for (hi, lo) in o.max().iter().zip(o.min()) {
            row.push(hi.to_string());
            row.push(lo.to_string());
        }
        row.push(
            p.floquet
                .as_ref()
                .and_then(|f| f.dominant())
                .map_or(String::new(), |m| m.norm().to_string()),
        );
        row.push(p.stable.map_or(String::new(), |s| s.to_string()));
        let _ = writeln!(text, "{}", row.join(","));
    }
    std::fs::write(out, text)
        .map_err(|e| CliError::failure(format!("--csv {}: {e}", out.display())))
}

fn to_json(
    problem: &Problem,
    states: &[String],
    name: &str,
    hopf: &crate::bifurcation::SpecialPoint,
    b: &OrbitBranch,
    at: &[f64],
    wall: f64,
) -> Value {
    let orbits: Vec<Value> = b
        .points
        .iter()
        .map(|p| {
            let o = &p.orbit;
            json!({
                "parameter": o.parameter,
                "period": o.period,
                "max": o.max(),
                "min": o.min(),
                "multipliers": p.floquet.as_ref().map_or(Vec::new(), |f| f
                    .multipliers
                    .iter()
                    .map(|m| json!({"re": m.re, "im": m.im}))
                    .collect()),
                "trivial_multiplier_error": p.floquet.as_ref().map(|f| f.trivial_error),
                "stable": p.stable,
                "requested": requested(at, o.parameter),
            })
        })
        .collect();
    let special: Vec<Value> = b
        .special_points
        .iter()
        .map(|s| {
            json!({
                "kind": kind_name(s.kind),
                "parameter": s.parameter,
                "period": s.period,
                "located": s.located,
            })
        })
        .collect();
    let body = json!({
        "file": problem.path.display().to_string(),
        "parameter": name,
        "states": states,
        "hopf": {
            "parameter": hopf.parameter,
            "state": hopf.state,
            "omega": hopf.omega,
            "lyapunov": hopf.lyapunov,
        },
        "orbits": orbits,
        "special_points": special,
        "notes": super::json::notes(&b.notes),
        "stats": super::json::stats(wall, json!({"orbits": b.points.len()})),
    });
    super::json::document("orbits", super::json::ORBITS_UNITS, body)
}

fn table(
    states: &[String],
    name: &str,
    hopf: f64,
    omega: f64,
    b: &OrbitBranch,
    at: &[f64],
) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "periodic orbits from the Hopf point {name} = {hopf:.10} (omega = {omega:.10}, period {:.10})",
        2.0 * std::f64::consts::PI / omega
    );
    let _ = write!(out, "{name:>14}  {:>14}", "period");
    for s in states {
        let _ = write!(
            out,
            "  {:>12}  {:>12}",
            format!("max {s}"),
            format!("min {s}")
        );
    }
    let _ = writeln!(out, "  {:>14}  {:>9}", "|mu| dominant", "verdict");
    for p in &b.points {
        let o = &p.orbit;
        let mark = if requested(at, o.parameter) { "*" } else { " " };
        let _ = write!(out, "{:>13.8}{mark}  {:>14.10}", o.parameter, o.period);
        for (hi, lo) in o.max().iter().zip(o.min()) {
            let _ = write!(out, "  {hi:>12.8}  {lo:>12.8}");
        }
        let dominant = p
            .floquet
            .as_ref()
            .and_then(|f| f.dominant())
            .map_or("-".to_string(), |m| format!("{:.8}", m.norm()));
        let verdict = match p.stable {
            Some(true) => "stable",
            Some(false) => "unstable",
            None => "undecided",
        };
        let _ = writeln!(out, "  {dominant:>14}  {verdict:>9}");
    }
    for s in &b.special_points {
        let _ = writeln!(
            out,
            "{}  {name} = {:.10}  period = {:.10}{}",
            kind_name(s.kind),
            s.parameter,
            s.period,
            if s.located { "" } else { " (not located)" }
        );
    }
    if at
        .iter()
        .any(|&a| b.points.iter().any(|p| p.orbit.parameter == a))
    {
        let _ = writeln!(out, "* an orbit at a value of --at");
    }
    for n in super::json::notes(&b.notes) {
        let _ = writeln!(out, "note: {n}");
    }
    out.trim_end().to_string()
}

fn diagram(
    states: &[String],
    state: usize,
    name: &str,
    equilibria: &crate::bifurcation::EquilibriumBranch,
    b: &OrbitBranch,
) -> Diagram {
    let stable: Vec<Option<bool>> = b.points.iter().map(|p| p.stable).collect();
    let extreme = |f: fn(&PeriodicOrbit) -> Vec<f64>| -> Vec<(f64, f64)> {
        b.points
            .iter()
            .map(|p| (p.orbit.parameter, f(&p.orbit)[state]))
            .collect()
    };
    let mut markers = super::branch::equilibrium_markers(equilibria, state);
    for s in &b.special_points {
        // The orbit nearest the special point gives its place on the max curve.
        if let Some(p) = b.points.iter().min_by(|a, c| {
            (a.orbit.parameter - s.parameter)
                .abs()
                .total_cmp(&(c.orbit.parameter - s.parameter).abs())
        }) {
            markers.push(Marker {
                at: (s.parameter, p.orbit.max()[state]),
                label: format!(" {} ({:.4})", kind_label(s.kind), s.parameter),
            });
        }
    }
    Diagram {
        title: format!(
            "bifurcation diagram of {} along {name}: equilibria and max/min of the periodic orbits",
            states[state]
        ),
        x_label: name.into(),
        y_label: format!("{} (equilibrium; max and min over a period)", states[state]),
        curves: vec![
            Curve {
                label: "equilibria".into(),
                points: equilibria
                    .points
                    .iter()
                    .map(|p| (p.point.parameter, p.point.state[state]))
                    .collect(),
                stable: equilibria.points.iter().map(|p| p.stable).collect(),
                solid: None,
            },
            Curve {
                label: "orbits (max, min)".into(),
                points: extreme(PeriodicOrbit::max),
                stable: stable.clone(),
                solid: None,
            },
            Curve {
                label: "orbits (max, min)".into(),
                points: extreme(PeriodicOrbit::min),
                stable,
                solid: None,
            },
        ],
        markers,
    }
}
