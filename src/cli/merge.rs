//! `dde merge`: joins the parts of a sharded `dde sweep --shard` or `dde chart --shard` into the
//! JSON of the unsharded run, bit for bit (`crate::study::shard`).

use std::collections::BTreeMap;
use std::path::PathBuf;

use clap::Args;
use serde_json::Value;

use super::chart::chart_of;
use super::study::{chart_json, member, parse_axis, sweep_json};
use super::CliError;
use crate::problem::Problem;
use crate::study::chart::Row;
use crate::study::shard::{point_from_part, ShardError};
use crate::study::sweep::{self as engine, Point, SweepOptions};

/// Arguments of `dde merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The parts (the outputs of `--shard K/N` for K = 1..N), in any order.
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// Accepted like every subcommand's `--json`: `merge` prints JSON either way (the bytes of
    /// the unsharded run with `--json`).
    #[arg(long)]
    json: bool,
}

fn not_a_part(file: &std::path::Path, message: &str) -> CliError {
    CliError::from(ShardError::NotAPart {
        file: file.display().to_string(),
        message: message.into(),
    })
}

fn mismatch(message: String) -> CliError {
    CliError::from(ShardError::Mismatch(message))
}

pub(crate) fn run(args: &MergeArgs) -> Result<String, CliError> {
    let mut parts: Vec<(PathBuf, Value)> = Vec::with_capacity(args.parts.len());
    for path in &args.parts {
        let text = std::fs::read_to_string(path)
            .map_err(|e| not_a_part(path, &format!("cannot read: {e}")))?;
        let v: Value =
            serde_json::from_str(&text).map_err(|e| not_a_part(path, &format!("not JSON: {e}")))?;
        if !v["dde_part"].is_string() {
            return Err(not_a_part(path, "no `dde_part` field"));
        }
        parts.push((path.clone(), v));
    }
    let first = &parts[0].1;
    for (path, v) in &parts {
        for key in ["dde_part", "file", "problem", "args"] {
            if v[key] != first[key] {
                return Err(mismatch(format!(
                    "{} differs from {} in `{key}`",
                    path.display(),
                    parts[0].0.display()
                )));
            }
        }
        if v["shard"][1] != first["shard"][1] {
            return Err(mismatch(format!(
                "{} is of another number of parts",
                path.display()
            )));
        }
    }
    let n = first["shard"][1]
        .as_u64()
        .ok_or_else(|| not_a_part(&parts[0].0, "no shard count"))? as usize;
    let mut ks: Vec<u64> = parts
        .iter()
        .filter_map(|(_, v)| v["shard"][0].as_u64())
        .collect();
    ks.sort_unstable();
    if ks != (1..=n as u64).collect::<Vec<_>>() {
        return Err(mismatch(format!(
            "expected each of the parts 1..{n} once, found {ks:?}"
        )));
    }
    let file = first["file"].as_str().unwrap_or_default().to_string();
    let text = first["problem"]
        .as_str()
        .ok_or_else(|| not_a_part(&parts[0].0, "no problem text"))?;
    let problem = Problem::from_toml(text, &file)?;
    let a = &first["args"];
    let chunk = a["chunk"].as_u64().unwrap_or(0) as usize;
    match first["dde_part"].as_str() {
        Some("sweep") => {
            let axis = parse_axis("--vary", a["vary"].as_str().unwrap_or_default())?;
            let mut points: BTreeMap<usize, Point> = BTreeMap::new();
            for (path, v) in &parts {
                for p in v["points"].as_array().into_iter().flatten() {
                    let (i, point) =
                        point_from_part(p).ok_or_else(|| not_a_part(path, "a malformed point"))?;
                    if points.insert(i, point).is_some() {
                        return Err(mismatch(format!("point {i} is in two parts")));
                    }
                }
            }
            if points.len() != axis.points || points.keys().next_back() != Some(&(axis.points - 1))
            {
                return Err(mismatch(format!(
                    "{} of the {} points present",
                    points.len(),
                    axis.points
                )));
            }
            let options = SweepOptions {
                chunk_size: chunk.max(1),
                warm_start: !a["cold"].as_bool().unwrap_or(false),
                ..SweepOptions::default()
            };
            let family = |v: f64| member(&problem, &[(axis.name.as_str(), v)]);
            let s = engine::finish(&family, points.into_values().collect(), &options)?;
            Ok(sweep_json(&file, &axis, &s).to_string())
        }
        Some("chart") => {
            let x = parse_axis("--x", a["x"].as_str().unwrap_or_default())?;
            let y = parse_axis("--y", a["y"].as_str().unwrap_or_default())?;
            let mut rows: BTreeMap<usize, Row> = BTreeMap::new();
            for (path, v) in &parts {
                for r in v["rows"].as_array().into_iter().flatten() {
                    let index = r["index"]
                        .as_u64()
                        .ok_or_else(|| not_a_part(path, "a row without index"))?
                        as usize;
                    let pts: Option<Vec<Point>> = r["points"]
                        .as_array()
                        .map(|a| {
                            a.iter()
                                .map(|p| point_from_part(p).map(|(_, q)| q))
                                .collect()
                        })
                        .unwrap_or(None);
                    let pts = pts.ok_or_else(|| not_a_part(path, "a malformed row"))?;
                    if pts.len() != x.points {
                        return Err(mismatch(format!("row {index} has {} points", pts.len())));
                    }
                    if rows.insert(index, Row { index, points: pts }).is_some() {
                        return Err(mismatch(format!("row {index} is in two parts")));
                    }
                }
            }
            if rows.len() != y.points || rows.keys().next_back() != Some(&(y.points - 1)) {
                return Err(mismatch(format!(
                    "{} of the {} rows present",
                    rows.len(),
                    y.points
                )));
            }
            let c = chart_of(&problem, x, y, rows.into_values().collect())?;
            Ok(chart_json(&file, &c).to_string())
        }
        _ => Err(not_a_part(
            &parts[0].0,
            "`dde_part` is neither sweep nor chart",
        )),
    }
}
