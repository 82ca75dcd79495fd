//! `dde roots` and `dde abscissa`.

use std::path::PathBuf;

use clap::Args;
use num_complex::Complex64;
use serde_json::{json, Value};
use spectral::roots::{finder_by_name, NewtonFinder, Problem as RootProblem, Region, RootFinder};
use spectral::SpectralError;

use super::{fmt_num, CliError};
use crate::problem::Problem;
use crate::stability::{abscissa, AbscissaMethod};

/// Arguments of `dde roots`.
#[derive(Debug, Args)]
pub struct RootsArgs {
    /// The problem file (TOML).
    pub(crate) file: PathBuf,
    /// RE_MIN,RE_MAX,IM_MIN,IM_MAX
    #[arg(long, allow_hyphen_values = true)]
    region: String,
    /// qpmr, spectral, newton or auto.
    #[arg(long, default_value = "auto")]
    pub(crate) method: String,
    /// Starting guess RE,IM for `--method newton` (repeatable).
    #[arg(long, allow_hyphen_values = true)]
    guess: Vec<String>,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// Arguments of `dde abscissa`.
#[derive(Debug, Args)]
pub struct AbscissaArgs {
    /// The problem file (TOML).
    pub(crate) file: PathBuf,
    /// auto (= spectral), spectral or qpmr.
    #[arg(long, default_value = "auto")]
    pub(crate) method: String,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// The root finders' problem for a problem file. The checked expansion of `det M(s)` runs
/// first, so that one over its budget or overflowing is an error naming the section instead of
/// a panic in `RootProblem::from_system`.
pub(crate) fn root_problem(problem: &Problem) -> Result<RootProblem, CliError> {
    let qp = problem.quasi_polynomial()?;
    Ok(match problem.linear_system() {
        Some(system) => RootProblem::from_system(system),
        None => RootProblem::from_quasi_polynomial(qp),
    })
}

/// Invalid requests and inapplicable methods are bad input; anything else is a failure.
pub(crate) fn spectral_error(e: SpectralError) -> CliError {
    match e {
        SpectralError::NonFinite { .. }
        | SpectralError::NegativeDelay { .. }
        | SpectralError::DimensionMismatch { .. }
        | SpectralError::ZeroQuasiPolynomial
        | SpectralError::NotSquare { .. }
        | SpectralError::InvalidRegion { .. }
        | SpectralError::NotApplicable { .. }
        | SpectralError::MemoryBudget { .. }
        | SpectralError::ExpansionTooLarge { .. }
        | SpectralError::ExpansionOverflow { .. }
        | SpectralError::UnknownMethod(_)
        | SpectralError::InvalidOption { .. } => CliError::input(e),
        _ => CliError::failure(e),
    }
}

fn parse_numbers(text: &str, n: usize, what: &str) -> Result<Vec<f64>, CliError> {
    let values: Vec<f64> = text
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            CliError::input(format!(
                "{what} `{text}`: expected {n} comma-separated numbers"
            ))
        })?;
    if values.len() != n {
        return Err(CliError::input(format!(
            "{what} `{text}`: expected {n} comma-separated numbers, found {}",
            values.len()
        )));
    }
    Ok(values)
}

fn parse_region(text: &str) -> Result<Region, CliError> {
    let v = parse_numbers(text, 4, "--region")?;
    Region::new(v[0], v[1], v[2], v[3]).map_err(CliError::input)
}

fn stats_json(s: &spectral::roots::Stats) -> Value {
    json!({
        "wall_time_s": s.wall_time_s,
        "evaluations": s.evaluations,
        "newton_iterations": s.newton_iterations,
        "eigenproblem_size": s.eigenproblem_size,
        "grid_points": s.grid_points,
    })
}

pub(crate) fn run_roots(args: &RootsArgs) -> Result<String, CliError> {
    let problem = Problem::from_file(&args.file)?;
    let region = parse_region(&args.region)?;
    let finder: Box<dyn RootFinder> = if args.guess.is_empty() {
        finder_by_name(&args.method).map_err(spectral_error)?
    } else {
        if args.method != "newton" {
            return Err(CliError::input("--guess needs --method newton"));
        }
        let guesses = args
            .guess
            .iter()
            .map(|g| parse_numbers(g, 2, "--guess").map(|v| Complex64::new(v[0], v[1])))
            .collect::<Result<Vec<_>, _>>()?;
        Box::new(NewtonFinder::from_guesses(guesses))
    };
    let rp = root_problem(&problem)?;
    let result = finder.find(&rp, &region).map_err(spectral_error)?;
    if args.json {
        let roots: Vec<Value> = result
            .roots
            .iter()
            .map(|r| {
                json!({
                    "re": r.value.re,
                    "im": r.value.im,
                    "residual": r.residual,
                    "multiplicity": r.multiplicity,
                })
            })
            .collect();
        let v = json!({
            "file": problem.path.display().to_string(),
            "method": result.method,
            "region": [region.re_min, region.re_max, region.im_min, region.im_max],
            "counted_region": [
                result.counted_region.re_min,
                result.counted_region.re_max,
                result.counted_region.im_min,
                result.counted_region.im_max
            ],
            "roots": roots,
            "count": result.count,
            "certified": result.certified,
            "stop_reason": result.stop_reason.to_string(),
            "chain_bound": result.chain_bound,
            "notes": result.notes,
            "stats": stats_json(&result.stats),
        });
        return Ok(v.to_string());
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
    if let Some(c) = result.chain_bound {
        out.push(format!(
            "c_D        {} (neutral root chains approach Re s = c_D)",
            fmt_num(c)
        ));
    }
    out.push(format!(
        "time       {} s, {} evaluations",
        fmt_num(result.stats.wall_time_s),
        result.stats.evaluations
    ));
    for n in &result.notes {
        out.push(format!("note       {n}"));
    }
    out.push(format!(
        "{:>24} {:>24} {:>10} {:>4}",
        "re", "im", "residual", "mult"
    ));
    for r in &result.roots {
        out.push(format!(
            "{:>24.15e} {:>24.15e} {:>10.1e} {:>4}",
            r.value.re, r.value.im, r.residual, r.multiplicity
        ));
    }
    Ok(out.join("\n"))
}

pub(crate) fn run_abscissa(args: &AbscissaArgs) -> Result<String, CliError> {
    let problem = Problem::from_file(&args.file)?;
    let method: AbscissaMethod = args.method.parse().map_err(CliError::input)?;
    let rp = root_problem(&problem)?;
    let a = abscissa(&rp, method).map_err(spectral_error)?;
    if args.json {
        let v = json!({
            "file": problem.path.display().to_string(),
            "method": args.method,
            "abscissa": a.abscissa,
            "rightmost": {"re": a.rightmost.value.re, "im": a.rightmost.value.im,
                          "residual": a.rightmost.residual, "multiplicity": a.rightmost.multiplicity},
            "certified": a.certified,
            "stable": a.stable,
            "notes": a.notes,
            "stats": {"wall_time_s": a.wall_time_s, "evaluations": a.evaluations},
        });
        return Ok(v.to_string());
    }
    let stable = match a.stable {
        Some(true) => "stable",
        Some(false) => "unstable",
        None => "unknown (not certified)",
    };
    let mut out = vec![
        format!("abscissa   {:.15e}", a.abscissa),
        format!(
            "rightmost  {:.15e} {} {:.15e}i",
            a.rightmost.value.re,
            if a.rightmost.value.im < 0.0 { '-' } else { '+' },
            a.rightmost.value.im.abs()
        ),
        format!("certified  {}", a.certified),
        format!("stability  {stable}"),
        format!("time       {} s", fmt_num(a.wall_time_s)),
    ];
    for n in &a.notes {
        out.push(format!("note       {n}"));
    }
    Ok(out.join("\n"))
}
