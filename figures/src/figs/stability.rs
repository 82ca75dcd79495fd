//! Stability figures: Fig. 3 (spectral abscissa against `wbar`), the delay branches, the
//! `(wbar, alpha)` stability chart and the abscissa-minimising `alpha`.

use rayon::prelude::*;
use torsional_dr::study::boundary::TraceOptions;
use torsional_dr::study::chart::{chart, Axis};
use torsional_dr::sweep::{grid, problem_at, sweep, sweep_with_options, Sweep, SweepOptions};
use torsional_dr::{Parameters, Variant};

use crate::plot::{Band, Figure, HeatMap, LegendPos, Panel, Series};
use crate::FigureError;

/// The horizontal axis of every `wbar` plot.
pub const WBAR_LABEL: &str = "normalised frequency wbar = w / sqrt(k_a/J_a)  [-]";
/// The vertical axis of abscissa plots.
pub const ABSCISSA_LABEL: &str = "spectral abscissa max Re s  [1/s]";

const WBAR_MIN: f64 = 0.3;
const WBAR_MAX: f64 = 3.0;

fn compute_error(figure: &str, e: impl std::fmt::Display) -> FigureError {
    FigureError::Compute {
        figure: figure.into(),
        message: e.to_string(),
    }
}

fn curve(s: &Sweep) -> Vec<(f64, f64)> {
    s.points
        .iter()
        .map(|p| (p.wbar, p.abscissa.unwrap_or(f64::NAN)))
        .collect()
}

fn max_abscissa(s: &Sweep) -> f64 {
    s.points
        .iter()
        .filter_map(|p| p.abscissa)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Fig. 3: classical (l = 2) and extended (alpha = 1, l = 2), 541 points in `[0.3, 3]`.
pub fn fig3() -> Result<Figure, FigureError> {
    let p = Parameters::TABLE_1;
    let err = |e| compute_error("fig3", e);
    let classical = sweep(&p, Variant::Classical, 1.0, 2, WBAR_MIN, WBAR_MAX, 541).map_err(err)?;
    let extended = sweep(&p, Variant::Extended, 1.0, 2, WBAR_MIN, WBAR_MAX, 541).map_err(err)?;
    let (y0, y1) = (-3.0, 3.0);
    let mut notes = vec![
        format!(
            "y clipped to [{y0}, {y1}] 1/s: the classical abscissa reaches {:.1} 1/s at wbar = 3",
            max_abscissa(&classical)
        ),
        "strips at the bottom: stable intervals (series colours)".to_string(),
    ];
    let mut bands = Vec::new();
    for (s, color, name) in [(&classical, 0, "classical"), (&extended, 1, "extended")] {
        for iv in &s.stable_intervals {
            bands.push(Band {
                x0: iv.lo.wbar,
                x1: iv.hi.wbar,
                color,
            });
            notes.push(format!(
                "{name} stable for wbar in [{:.4}, {:.4}]{}",
                iv.lo.wbar,
                iv.hi.wbar,
                if iv.lo.confirmed && iv.hi.confirmed {
                    " (ends confirmed by spectral + QPmR)"
                } else {
                    " (range ends)"
                }
            ));
        }
    }
    let panel = Panel {
        title: "Spectral abscissa of the coupled system (strips at the bottom: stable intervals)"
            .into(),
        x_label: WBAR_LABEL.into(),
        y_label: ABSCISSA_LABEL.into(),
        x_range: Some((WBAR_MIN, WBAR_MAX)),
        y_range: Some((y0, y1)),
        series: vec![
            Series::line("classical DR, l = 2", curve(&classical), 0),
            Series::line("extended DR, alpha = 1, l = 2", curve(&extended), 1),
        ],
        bands,
        vlines: vec![(0.8, "paper: 0.8".into()), (1.74, "paper: 1.74".into())],
        hline: Some(0.0),
        notes,
        legend: LegendPos::UpperRight,
        band_strips: true,
        ..Panel::default()
    };
    Ok(Figure {
        name: "fig3".into(),
        title: "Fig. 3: spectral abscissa vs normalised frequency (Table 1)".into(),
        grid: (1, 1),
        panels: vec![panel],
        size: (1200, 750),
    })
}

/// Branches 1-3 of both variants.
pub fn branches() -> Result<Figure, FigureError> {
    let p = Parameters::TABLE_1;
    let options = SweepOptions {
        refine: false,
        ..SweepOptions::default()
    };
    let mut panels = Vec::new();
    for (variant, title) in [
        (Variant::Classical, "(a) classical DR"),
        (Variant::Extended, "(b) extended DR, alpha = 1"),
    ] {
        let mut series = Vec::new();
        let mut top = f64::NEG_INFINITY;
        for l in 1..=3u32 {
            let s = sweep_with_options(&p, variant, 1.0, l, WBAR_MIN, WBAR_MAX, 271, &options)
                .map_err(|e| compute_error("branches", e))?;
            top = top.max(max_abscissa(&s));
            series.push(Series::line(
                format!("branch l = {l}"),
                curve(&s),
                l as usize + 1,
            ));
        }
        let mut notes = vec![format!(
            "y clipped to [-3, 5] 1/s (largest abscissa {top:.1} 1/s)"
        )];
        if variant == Variant::Classical {
            notes.push("branch 1 has tau < 0 above wbar = 1: it does not exist there".into());
        } else {
            notes.push("branch 1: tau = 0 (no delay)".into());
        }
        panels.push(Panel {
            title: title.into(),
            x_label: WBAR_LABEL.into(),
            y_label: ABSCISSA_LABEL.into(),
            x_range: Some((WBAR_MIN, WBAR_MAX)),
            y_range: Some((-3.0, 5.0)),
            series,
            hline: Some(0.0),
            notes,
            legend: LegendPos::LowerRight,
            ..Panel::default()
        });
    }
    Ok(Figure {
        name: "branches".into(),
        title: "Spectral abscissa on delay branches 1-3".into(),
        grid: (1, 2),
        panels,
        size: (1500, 650),
    })
}

/// Cell edges of `n` cells on `[a, b]`.
fn edges(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|i| a + (b - a) * i as f64 / n as f64).collect()
}

/// The extended DR over `(wbar, alpha)` in `[0.3, 3] x [0, 2]`, 60 x 40 cells: one call of
/// [`chart`] (what `dde chart` computes) at the cell centres, its traced boundaries drawn.
pub fn stability_chart() -> Result<Figure, FigureError> {
    let p = Parameters::TABLE_1;
    let (nx, ny) = (60, 40);
    let x_edges = edges(WBAR_MIN, WBAR_MAX, nx);
    let y_edges = edges(0.0, 2.0, ny);
    let centres = |e: &[f64], name: &str| Axis {
        name: name.into(),
        min: 0.5 * (e[0] + e[1]),
        max: 0.5 * (e[e.len() - 2] + e[e.len() - 1]),
        points: e.len() - 1,
    };
    let family =
        |wbar: f64, alpha: f64| Ok(problem_at(&p, Variant::Extended, alpha, 2, wbar)?.ok());
    let c = chart(
        &family,
        centres(&x_edges, "wbar"),
        centres(&y_edges, "alpha"),
        &SweepOptions {
            refine: false,
            ..SweepOptions::default()
        },
        &TraceOptions::default(),
        &|_| {},
    )
    .map_err(|e: torsional_dr::Error| compute_error("stability_chart", e))?;
    let rows: Vec<Vec<f64>> = c
        .rows
        .iter()
        .map(|r| {
            r.points
                .iter()
                .map(|q| {
                    if q.certified {
                        q.abscissa.unwrap_or(f64::NAN)
                    } else {
                        f64::NAN
                    }
                })
                .collect()
        })
        .collect();
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    // Every traced curve in one series, separated by NaN (a break in the line).
    let mut boundary: Vec<(f64, f64)> = Vec::new();
    for b in &c.boundaries {
        boundary.extend(b.points.iter().map(|q| (q[0], q[1])));
        boundary.push((f64::NAN, f64::NAN));
    }
    let (lo, hi) = (-2.0, 2.0);
    let amax = flat.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let amin = flat.iter().copied().fold(f64::INFINITY, f64::min);
    let uncertified = flat.iter().filter(|v| v.is_nan()).count();
    let alpha1: Vec<(f64, f64)> = vec![(WBAR_MIN, 1.0), (WBAR_MAX, 1.0)];
    let panel = Panel {
        title: "Extended DR (l = 2): spectral abscissa; red = unstable, blue = stable".into(),
        x_label: WBAR_LABEL.into(),
        y_label: "tuning parameter alpha  [-]".into(),
        x_range: Some((WBAR_MIN, WBAR_MAX)),
        y_range: Some((0.0, 2.0)),
        series: vec![
            Series::line("boundaries: a root on the axis (traced)", boundary, 6),
            Series::dashed("alpha = 1 (the paper's choice)", alpha1, 4),
        ],
        notes: vec![format!(
            "colour clipped to [{lo}, {hi}] 1/s (data {amin:.2} .. {amax:.1}); {uncertified} uncertified cells (grey)"
        )],
        legend: LegendPos::LowerRight,
        heatmap: Some(HeatMap {
            x_edges,
            y_edges,
            values: rows,
            label: "spectral abscissa [1/s]".into(),
            y_name: "alpha".into(),
            range: (lo, hi),
        }),
        ..Panel::default()
    };
    Ok(Figure {
        name: "stability_chart".into(),
        title: "Stability chart of the extended DR over (wbar, alpha), 60 x 40 cells".into(),
        grid: (1, 1),
        panels: vec![panel],
        size: (1200, 800),
    })
}

/// The minimiser of the abscissa over `alpha in [0, 2]` at `wbar`:
/// [`torsional_dr::alpha_opt::optimal_alpha`] (a 21-point scan, then Brent). Returns
/// `(alpha*, abscissa(alpha*))`.
pub fn optimal_alpha(params: &Parameters, wbar: f64) -> Result<(f64, f64), FigureError> {
    torsional_dr::alpha_opt::optimal_alpha(params, wbar).map_err(|e| compute_error("alpha_opt", e))
}

/// `alpha*` minimising the extended DR's abscissa at each `wbar`, and the abscissa it gives
/// against `alpha = 1`.
pub fn alpha_opt() -> Result<Figure, FigureError> {
    let p = Parameters::TABLE_1;
    let wbars = grid(WBAR_MIN, WBAR_MAX, 91);
    let opt: Vec<(f64, f64)> = wbars
        .par_iter()
        .map(|&w| optimal_alpha(&p, w))
        .collect::<Result<_, _>>()?;
    let at_one = sweep_with_options(
        &p,
        Variant::Extended,
        1.0,
        2,
        WBAR_MIN,
        WBAR_MAX,
        91,
        &SweepOptions {
            refine: false,
            ..SweepOptions::default()
        },
    )
    .map_err(|e| compute_error("alpha_opt", e))?;
    let alpha_curve: Vec<(f64, f64)> = wbars.iter().zip(&opt).map(|(&w, o)| (w, o.0)).collect();
    let opt_curve: Vec<(f64, f64)> = wbars.iter().zip(&opt).map(|(&w, o)| (w, o.1)).collect();
    let better = opt
        .iter()
        .zip(&at_one.points)
        .filter(|(o, q)| q.abscissa.is_some_and(|a| o.1 < a - 1e-9))
        .count();
    Ok(Figure {
        name: "alpha_opt".into(),
        title: "Extended DR (l = 2): the alpha in [0, 2] minimising the spectral abscissa".into(),
        grid: (1, 2),
        panels: vec![
            Panel {
                title: "(a) optimal alpha (21-point scan + Brent)".into(),
                x_label: WBAR_LABEL.into(),
                y_label: "alpha*  [-]".into(),
                x_range: Some((WBAR_MIN, WBAR_MAX)),
                y_range: Some((0.0, 2.0)),
                series: vec![Series::line(
                    "alpha* (argmin of the abscissa)",
                    alpha_curve,
                    2,
                )],
                hline: Some(1.0),
                legend: LegendPos::LowerRight,
                ..Panel::default()
            },
            Panel {
                title: "(b) spectral abscissa at alpha* and at alpha = 1".into(),
                x_label: WBAR_LABEL.into(),
                y_label: ABSCISSA_LABEL.into(),
                x_range: Some((WBAR_MIN, WBAR_MAX)),
                series: vec![
                    Series::line("alpha = alpha*", opt_curve, 2),
                    Series::dashed("alpha = 1", curve(&at_one), 1),
                ],
                notes: vec![format!(
                    "alpha* lowers the abscissa at {better} of {} points",
                    wbars.len()
                )],
                legend: LegendPos::LowerLeft,
                ..Panel::default()
            },
        ],
        size: (1500, 650),
    })
}
