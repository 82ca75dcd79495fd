//! Two-parameter stability charts: the certified spectral abscissa on a grid
//! `(x_i, y_j)` of a family `(x, y) -> problem(x, y)`, and the stability boundary curves traced
//! by continuation ([`crate::study::boundary`]).
//!
//! # Grid
//! Each row `y = y_j` is a one-parameter sweep in `x` ([`crate::study::sweep::points`]: chunks
//! of consecutive `x` indices warm-started along themselves, in parallel; `dde chart` takes the
//! whole row as one chunk), rows in parallel too.
//! A point's numbers depend only on its row and its chunk, so a shard of rows
//! ([`crate::study::shard`]) computes exactly the numbers of the whole chart.
//!
//! # Boundaries
//! The boundary of the stability region is part of the D-subdivision curves (Neimark 1949; see
//! Michiels & Niculescu, *Stability and Stabilization of Time-Delay Systems*, 2007, ch. 4):
//! the points of the plane where `h(i omega; x, y) = 0` for some `omega >= 0`. They are not read
//! off the grid: between two neighbours of a row whose verdicts differ (certified stable and
//! certified unstable) a seed is solved for on the curve and the curve is traced through it in
//! both directions ([`crate::study::boundary::trace_all`]).

use num_complex::Complex64;
use rayon::prelude::*;

use crate::error::Error;
pub use crate::study::plane::{Axis, Family2, Seed};

use crate::study::boundary::{self, Boundary, TraceOptions};
use crate::study::sweep::{self as sweep1, Point, SweepOptions};

/// One grid row `y = y_j`.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Its index `j`.
    pub index: usize,
    /// The points along `x`.
    pub points: Vec<Point>,
}

/// A chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// The `x` axis.
    pub x: Axis,
    /// The `y` axis.
    pub y: Axis,
    /// The rows, `y` increasing.
    pub rows: Vec<Row>,
    /// The traced boundary curves.
    pub boundaries: Vec<Boundary>,
}

/// The rows with indices `rows` of the chart's grid.
///
/// # Errors
/// As [`sweep1::abscissa_at`].
pub fn grid_rows(
    family: &dyn Family2,
    x: &Axis,
    y: &Axis,
    rows: &[usize],
    options: &SweepOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<Row>, Error> {
    let all: Vec<usize> = (0..x.points).collect();
    rows.par_iter()
        .map(|&j| {
            let yv = y.value(j);
            let row_family = |xv: f64| family.at(xv, yv);
            Ok(Row {
                index: j,
                points: sweep1::points(
                    &row_family,
                    x.min,
                    x.max,
                    x.points,
                    &all,
                    options,
                    progress,
                )?,
            })
        })
        .collect()
}

fn seed_between(a: &Point, b: &Point, pa: f64, pb: f64) -> Option<(f64, [f64; 2])> {
    let (sa, sb) = (a.stable?, b.stable?);
    if sa == sb {
        return None;
    }
    let (aa, ab) = (a.abscissa?, b.abscissa?);
    let t = (aa / (aa - ab)).clamp(0.0, 1.0);
    let (unstable, stable) = if sa { (b, a) } else { (a, b) };
    let omega = |p: &Point| p.rightmost.map_or(0.0, |r: Complex64| r.im.abs());
    Some((pa + t * (pb - pa), [omega(unstable), omega(stable)]))
}

/// The seeds of the boundary tracing: each pair of grid neighbours (along a row, then along a
/// column) with opposite certified verdicts; rows must be complete and in order.
pub fn seeds(x: &Axis, y: &Axis, rows: &[Row]) -> Vec<Seed> {
    let mut out = Vec::new();
    for row in rows {
        let yv = y.value(row.index);
        for w in row.points.windows(2) {
            if let Some((xv, omegas)) = seed_between(&w[0], &w[1], w[0].value, w[1].value) {
                out.push(Seed {
                    x: xv,
                    y: yv,
                    omegas,
                    along: 0,
                });
            }
        }
    }
    for pair in rows.windows(2) {
        let (y0, y1) = (y.value(pair[0].index), y.value(pair[1].index));
        for (i, (a, b)) in pair[0].points.iter().zip(&pair[1].points).enumerate() {
            if let Some((yv, omegas)) = seed_between(a, b, y0, y1) {
                out.push(Seed {
                    x: x.value(i),
                    y: yv,
                    omegas,
                    along: 1,
                });
            }
        }
    }
    out
}

/// The whole chart: grid, seeds and traced boundaries.
///
/// # Errors
/// As [`grid_rows`].
pub fn chart(
    family: &dyn Family2,
    x: Axis,
    y: Axis,
    options: &SweepOptions,
    trace: &TraceOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Chart, Error> {
    let all: Vec<usize> = (0..y.points).collect();
    let rows = grid_rows(family, &x, &y, &all, options, progress)?;
    finish(family, x, y, rows, trace)
}

/// The boundaries of a complete grid (rows in order).
///
/// # Errors
/// None today beyond what building members can fail with.
pub fn finish(
    family: &dyn Family2,
    x: Axis,
    y: Axis,
    rows: Vec<Row>,
    trace: &TraceOptions,
) -> Result<Chart, Error> {
    let seeds = seeds(&x, &y, &rows);
    let boundaries = boundary::trace_all(family, &x, &y, &seeds, trace);
    Ok(Chart {
        x,
        y,
        rows,
        boundaries,
    })
}
