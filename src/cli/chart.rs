//! `dde chart`: a stability chart in two parameters of a problem file: the certified abscissa
//! on a grid and the boundary curves traced by continuation (`crate::study::chart`).

use std::path::{Path, PathBuf};

use clap::Args;
use serde_json::{json, Value};

use super::study::{chart_json, check_names, parse_axis, read_problem, Progress};
use super::CliError;
use crate::study::boundary::TraceOptions;
use crate::study::chart::{self, Axis, Chart};
use crate::study::file::FileFamily;
use crate::study::shard::{point_to_part, Shard};
use crate::study::sweep::SweepOptions;

/// Arguments of `dde chart`.
#[derive(Debug, Args)]
pub struct ChartArgs {
    /// The problem file (TOML).
    file: PathBuf,
    /// NAME=MIN,MAX,N: the horizontal parameter and its grid.
    #[arg(long, allow_hyphen_values = true)]
    x: String,
    /// NAME=MIN,MAX,N: the vertical parameter and its grid.
    #[arg(long, allow_hyphen_values = true)]
    y: String,
    /// Draw the chart into OUT.png or OUT.svg.
    #[arg(long, value_name = "OUT")]
    plot: Option<PathBuf>,
    /// K/N: compute only the K-th of N interleaved parts (rows); join them with `dde merge`.
    #[arg(long)]
    shard: Option<String>,
    /// Points per chunk of a row (each warm-started from the previous point); default the whole
    /// row (rows are the parallel unit of a chart).
    #[arg(long)]
    chunk: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// The chart of a file from its grid rows: the boundaries traced on the file's family.
pub(crate) fn chart_of(
    problem: &crate::problem::Problem,
    x: Axis,
    y: Axis,
    rows: Vec<chart::Row>,
) -> Result<Chart, CliError> {
    let (xn, yn) = (x.name.clone(), y.name.clone());
    let family = FileFamily::new(problem, &xn, &yn);
    Ok(chart::finish(
        &family,
        x,
        y,
        rows,
        &TraceOptions::default(),
    )?)
}

pub(crate) fn options(chunk: usize) -> SweepOptions {
    SweepOptions {
        chunk_size: chunk.max(1),
        refine: false,
        ..SweepOptions::default()
    }
}

/// The part of a sharded chart.
fn chart_part(
    shard: Shard,
    file: &Path,
    text: &str,
    args: &ChartArgs,
    rows: &[chart::Row],
) -> Value {
    json!({
        "dde_part": "chart",
        "shard": [shard.k, shard.n],
        "file": file.display().to_string(),
        "problem": text,
        "args": {"x": args.x, "y": args.y, "chunk": args.chunk},
        "rows": rows.iter().map(|r| json!({
            "index": r.index,
            "points": r.points.iter().enumerate().map(|(i, p)| point_to_part(i, p)).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    })
}

pub(crate) fn run(args: &ChartArgs) -> Result<String, CliError> {
    let (text, problem) = read_problem(&args.file)?;
    let x = parse_axis("--x", &args.x)?;
    let y = parse_axis("--y", &args.y)?;
    if x.name == y.name {
        return Err(CliError::input(format!(
            "--x and --y both name `{}`: a chart needs two parameters",
            x.name
        )));
    }
    check_names(&problem, &[x.name.as_str(), y.name.as_str()])?;
    if let Some(out) = &args.plot {
        super::plot::check_extension(out)?;
    }
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?;
    if shard.is_some() && args.plot.is_some() {
        return Err(CliError::input(
            "--plot draws a whole chart: plot the output of `dde merge`",
        ));
    }
    let rows: Vec<usize> = (0..y.points)
        .filter(|&j| shard.is_none_or(|s| s.owns(j)))
        .collect();
    let family = FileFamily::new(&problem, &x.name, &y.name);
    let progress = Progress::new((rows.len() * x.points) as u64, args.quiet, "chart");
    let grid = chart::grid_rows(
        &family,
        &x,
        &y,
        &rows,
        &options(args.chunk.unwrap_or(x.points)),
        &|n| progress.inc(n),
    )?;
    drop(progress);
    if let Some(shard) = shard {
        return Ok(chart_part(shard, &args.file, &text, args, &grid).to_string());
    }
    let c = chart_of(&problem, x, y, grid)?;
    if let Some(out) = &args.plot {
        super::plot::draw(&c, out)?;
    }
    let file = args.file.display().to_string();
    if args.json {
        return Ok(chart_json(&file, &c).to_string());
    }
    let total = c.x.points * c.y.points;
    let stable = c
        .rows
        .iter()
        .flat_map(|r| &r.points)
        .filter(|p| p.stable == Some(true))
        .count();
    let uncertified = c
        .rows
        .iter()
        .flat_map(|r| &r.points)
        .filter(|p| !p.certified)
        .count();
    let mut out = vec![format!(
        "{file}: {} x {} chart over {} in [{}, {}] and {} in [{}, {}]",
        c.x.points, c.y.points, c.x.name, c.x.min, c.x.max, c.y.name, c.y.min, c.y.max
    )];
    out.push(format!(
        "{stable} of {total} points stable, {uncertified} uncertified; {} boundary curves",
        c.boundaries.len()
    ));
    for (k, b) in c.boundaries.iter().enumerate() {
        let unconfirmed = b.confirmed.iter().filter(|&&ok| !ok).count();
        out.push(format!(
            "  curve {}: {:?}, {} points{}, {}",
            k + 1,
            b.kind,
            b.points.len(),
            if b.closed { ", closed" } else { "" },
            if unconfirmed == 0 {
                "every point confirmed by a root count".to_string()
            } else {
                format!("{unconfirmed} points NOT confirmed")
            }
        ));
    }
    Ok(out.join("\n"))
}
