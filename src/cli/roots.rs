//! `dde roots` and `dde abscissa`.

use std::path::PathBuf;

use clap::Args;
use num_complex::Complex64;
use serde_json::{json, Value};
use spectral::roots::{finder_by_name, NewtonFinder, Problem as RootProblem, Region, RootFinder};

use super::{fmt_num, json, values, CliError};
use crate::problem::{spectral_problem_of, Problem, ProblemKind};
use crate::sensitivity::{RootSensitivity, Sensitivity};
use crate::stability::{abscissa, AbscissaMethod};

/// Arguments of `dde roots`.
#[derive(Debug, Args)]
pub struct RootsArgs {
    /// The problem file (TOML).
    pub(crate) file: PathBuf,
    /// The rectangle of the complex plane to search.
    #[arg(
        long,
        allow_hyphen_values = true,
        value_delimiter = ',',
        value_name = "RE_MIN,RE_MAX,IM_MIN,IM_MAX",
        required = true
    )]
    region: Vec<f64>,
    /// The root finder (`auto`: spectral where it applies, else QPmR).
    #[arg(long, default_value = "auto", value_parser = values::finder(), ignore_case = true)]
    pub(crate) method: String,
    /// Starting guesses for `--method newton`: RE,IM pairs (repeatable, or several pairs in
    /// one list).
    #[arg(
        long,
        allow_hyphen_values = true,
        value_delimiter = ',',
        value_name = "RE,IM"
    )]
    guess: Vec<f64>,
    /// Also give each simple root's derivative `ds/dp` with respect to every `[parameters]`
    /// entry (quasi-polynomial and linear-system files).
    #[arg(long)]
    sensitivity: bool,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// Arguments of `dde abscissa`.
#[derive(Debug, Args)]
pub struct AbscissaArgs {
    /// The problem file (TOML).
    pub(crate) file: PathBuf,
    /// The method proposing candidates (`auto` = `spectral`); both certify by counting.
    #[arg(long, default_value = "auto", value_parser = values::abscissa_method())]
    pub(crate) method: String,
    /// Also give the rightmost root's derivative `ds/dp` with respect to every `[parameters]`
    /// entry (quasi-polynomial and linear-system files).
    #[arg(long)]
    sensitivity: bool,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// The root finders' problem for a problem file ([`Problem::root_problem`], the one owner of
/// that choice); a nonlinear system whose equilibrium cannot be found is a numerical failure
/// (exit 1).
pub(crate) fn root_problem(problem: &Problem) -> Result<RootProblem, CliError> {
    if let ProblemKind::Nonlinear(nl) = &problem.kind {
        nl.linearise()
            .map_err(|e| CliError::in_context(problem.path.display(), &e))?;
    }
    Ok(problem.root_problem()?)
}

fn parse_region(values: &[f64]) -> Result<Region, CliError> {
    let v = values::exactly(values, 4, "--region", "RE_MIN,RE_MAX,IM_MIN,IM_MAX")?;
    Ok(Region::new(v[0], v[1], v[2], v[3])?)
}

/// One root: value, residual, multiplicity, error bound, and for a cluster its radius.
fn root_json(r: &spectral::Root) -> Value {
    json!({
        "re": r.value.re,
        "im": r.value.im,
        "residual": r.residual,
        "multiplicity": r.multiplicity,
        "error": r.error,
        "cluster_radius": (r.multiplicity > 1).then_some(r.error),
    })
}

/// One root's JSON, with its `sensitivity` object when sensitivities were asked for.
fn root_json_with(r: &spectral::Root, sens: Option<&RootSensitivity>) -> Value {
    let mut v = root_json(r);
    if let (Some(sens), Value::Object(map)) = (sens, &mut v) {
        let entries: serde_json::Map<String, Value> = sens
            .derivatives
            .iter()
            .map(|(name, d)| {
                (
                    name.clone(),
                    d.map_or(Value::Null, |z| json!({"re": z.re, "im": z.im})),
                )
            })
            .collect();
        map.insert("sensitivity".into(), Value::Object(entries));
    }
    v
}

/// The table lines of one root's sensitivities.
fn sensitivity_lines(r: &spectral::Root, sens: &RootSensitivity) -> Vec<String> {
    let mut out = vec![format!(
        "ds/dp at s = {:.15e} {} {:.15e}i{}",
        r.value.re,
        if r.value.im < 0.0 { '-' } else { '+' },
        r.value.im.abs(),
        sens.reason
            .as_ref()
            .map_or_else(String::new, |why| format!(": none ({why})"))
    )];
    if sens.reason.is_none() {
        for (name, d) in &sens.derivatives {
            out.push(match d {
                Some(z) => format!(
                    "  {name:<12} {:>24.15e} {} {:.15e}i",
                    z.re,
                    if z.im < 0.0 { '-' } else { '+' },
                    z.im.abs()
                ),
                None => format!("  {name:<12} not defined"),
            });
        }
    }
    out
}

/// The notes of sensitivities: parameters without derivatives, roots that are not simple.
fn sensitivity_notes(
    sens: &Sensitivity,
    roots: &[(&spectral::Root, RootSensitivity)],
) -> Vec<String> {
    let mut notes = sens.notes();
    for (r, rs) in roots {
        if let Some(why) = &rs.reason {
            notes.push(format!(
                "no sensitivity for the root at {}: {why}",
                fmt_complex(r.value)
            ));
        }
    }
    notes
}

fn fmt_complex(z: Complex64) -> String {
    format!(
        "{} {} {}i",
        fmt_num(z.re),
        if z.im < 0.0 { '-' } else { '+' },
        fmt_num(z.im.abs())
    )
}

fn stats_json(s: &spectral::roots::Stats) -> Value {
    json::stats(
        s.wall_time_s,
        json!({
            "evaluations": s.evaluations,
            "newton_iterations": s.newton_iterations,
            "eigenproblem_size": s.eigenproblem_size,
            "krylov_shifts": s.krylov_shifts,
            "grid_points": s.grid_points,
        }),
    )
}

pub(crate) fn run_roots(args: &RootsArgs) -> Result<String, CliError> {
    let problem = Problem::from_file(&args.file)?;
    problem.check_dense_conversion("`dde roots`")?;
    let sensitivity = args
        .sensitivity
        .then(|| Sensitivity::of(&problem))
        .transpose()?;
    let region = parse_region(&args.region)?;
    let finder: Box<dyn RootFinder> = if args.guess.is_empty() {
        finder_by_name(&args.method)?
    } else {
        if args.method != "newton" {
            return Err(CliError::input("--guess needs --method newton"));
        }
        if !args.guess.len().is_multiple_of(2) {
            return Err(CliError::input(format!(
                "--guess: expected RE,IM pairs, found {} numbers",
                args.guess.len()
            )));
        }
        let guesses: Vec<Complex64> = args
            .guess
            .chunks_exact(2)
            .map(|p| Complex64::new(p[0], p[1]))
            .collect();
        Box::new(NewtonFinder::from_guesses(guesses))
    };
    let rp = root_problem(&problem)?;
    let result = finder.find(&rp, &region)?;
    let sensitivities: Vec<(&spectral::Root, RootSensitivity)> = match &sensitivity {
        Some(sens) => result.roots.iter().map(|r| (r, sens.of_root(r))).collect(),
        None => Vec::new(),
    };
    let mut notes = json::notes(&result.notes);
    if let Some(sens) = &sensitivity {
        notes.extend(sensitivity_notes(sens, &sensitivities));
    }
    if args.json {
        let roots: Vec<Value> = result
            .roots
            .iter()
            .enumerate()
            .map(|(i, r)| root_json_with(r, sensitivities.get(i).map(|x| &x.1)))
            .collect();
        let v = json!({
            "file": problem.path.display().to_string(),
            "method": result.method,
            "region": json::region(&region),
            "counted_region": json::region(&result.counted_region),
            "roots": roots,
            "count": result.count,
            "certified": result.certified,
            "stop_reason": result.stop_reason.to_string(),
            "chain_bound": result.chain_bound,
            "chain_bound_exact": rp.chain_bound().map(|c| c.1),
            "notes": notes,
            "stats": stats_json(&result.stats),
        });
        return Ok(json::document("roots", json::ROOTS_UNITS, v).to_string());
    }
    let mut out = vec![
        format!("method     {}", result.method),
        format!("region     {region}"),
        format!(
            "count      {} (argument principle){}",
            result
                .count
                .map_or_else(|| "unknown".to_string(), |c| c.to_string()),
            if result.certified {
                ", certified: every root in the region is listed"
            } else {
                ", NOT certified"
            }
        ),
        format!("stopped    {}", result.stop_reason),
    ];
    if let Some((c, exact)) = rp.chain_bound() {
        out.push(format!(
            "c_D        {} ({}: every neutral root chain has Re s <= c_D)",
            fmt_num(c),
            if exact {
                "exact"
            } else {
                "rigorous upper bound"
            }
        ));
    }
    out.push(format!(
        "time       {} s, {} evaluations",
        fmt_num(result.stats.wall_time_s),
        result.stats.evaluations
    ));
    for n in &notes {
        out.push(format!("note       {n}"));
    }
    out.push(format!(
        "{:>24} {:>24} {:>10} {:>4} {:>10}",
        "re", "im", "residual", "mult", "error"
    ));
    for r in &result.roots {
        out.push(format!(
            "{:>24.15e} {:>24.15e} {:>10.1e} {:>4} {:>10.1e}",
            r.value.re, r.value.im, r.residual, r.multiplicity, r.error
        ));
    }
    for (r, rs) in &sensitivities {
        out.extend(sensitivity_lines(r, rs));
    }
    Ok(out.join("\n"))
}

pub(crate) fn run_abscissa(args: &AbscissaArgs) -> Result<String, CliError> {
    let problem = Problem::from_file(&args.file)?;
    let method: AbscissaMethod = args.method.parse().map_err(CliError::input)?;
    let sensitivity = args
        .sensitivity
        .then(|| Sensitivity::of(&problem))
        .transpose()?;
    // A sparse system: dense up to its limit, the sparse characteristic function above.
    let rp = match &problem.kind {
        ProblemKind::SparseSystem(sys) => spectral_problem_of(sys, &problem.path)?,
        _ => root_problem(&problem)?,
    };
    let a = abscissa(&rp, method)?;
    let rightmost: Option<(&spectral::Root, RootSensitivity)> = match (&sensitivity, &a.rightmost) {
        (Some(sens), Some(r)) => Some((r, sens.of_root(r))),
        _ => None,
    };
    let mut notes = json::notes(&a.notes);
    if let Some(sens) = &sensitivity {
        notes.extend(sensitivity_notes(sens, rightmost.as_slice()));
    }
    if args.json {
        let v = json!({
            "file": problem.path.display().to_string(),
            "method": args.method,
            "abscissa": a.abscissa,
            "abscissa_error": a.abscissa_error,
            "rightmost": a
                .rightmost
                .as_ref()
                .map(|r| root_json_with(r, rightmost.as_ref().map(|x| &x.1))),
            "certified": a.certified,
            "stable": a.stable,
            "verdict": a.verdict,
            "certification_region": json::region(&a.certification_region),
            "count": a.count,
            "chain_bound": a.chain_bound.map(|c| c.0),
            "chain_bound_exact": a.chain_bound.map(|c| c.1),
            "strong_chain_bound": a.strong.as_ref().map(|t| t.chain_bound),
            "strong_abscissa": a.strong.as_ref().map(|t| t.abscissa),
            "strong_abscissa_error": a.strong.as_ref().map(|t| t.abscissa_error),
            "strongly_stable": a.strong.as_ref().map(|t| t.stable),
            "notes": notes,
            "stats": json::stats(
                a.wall_time_s,
                json!({"evaluations": a.evaluations, "krylov_shifts": a.krylov_shifts}),
            ),
        });
        return Ok(json::document("abscissa", json::ROOTS_UNITS, v).to_string());
    }
    let stable = match a.stable {
        Some(true) => "stable",
        Some(false) => "not stable",
        None => "undecided",
    };
    let mut out = vec![format!(
        "abscissa   {:.15e} +- {:.1e}",
        a.abscissa, a.abscissa_error
    )];
    match &a.rightmost {
        Some(r) => out.push(format!(
            "rightmost  {:.15e} {} {:.15e}i (multiplicity {}, error {:.1e})",
            r.value.re,
            if r.value.im < 0.0 { '-' } else { '+' },
            r.value.im.abs(),
            r.multiplicity,
            r.error
        )),
        None => out.push(format!(
            "rightmost  none right of Re s = {} (the counted line)",
            fmt_num(a.certification_region.re_min)
        )),
    }
    if let Some((c, exact)) = a.chain_bound {
        out.push(format!(
            "c_D        {} ({})",
            fmt_num(c),
            if exact {
                "exact"
            } else {
                "rigorous upper bound"
            }
        ));
    }
    out.push(format!("certified  {}", a.certified));
    out.push(format!("stability  {stable} ({})", a.verdict));
    if let Some(t) = &a.strong {
        out.push(format!(
            "strong     abscissa {:.15e} +- {:.1e}, c_S {} ({})",
            t.abscissa,
            t.abscissa_error,
            fmt_num(t.chain_bound),
            t.verdict
        ));
    }
    out.push(format!("time       {} s", fmt_num(a.wall_time_s)));
    for n in &notes {
        out.push(format!("note       {n}"));
    }
    if let Some((r, rs)) = &rightmost {
        out.extend(sensitivity_lines(r, rs));
    }
    Ok(out.join("\n"))
}
