//! Work-precision of the crate's integrators on the JiTCDDE problem, beside JiTCDDE.
//!
//! The problem of `benches/peers/README.md`: the paper's coupled system at `wbar = 1`, extended DR
//! (`alpha = 1`, branch 2), `F = 1 N m` at `w = w_n`, zero history, `[0, 2]` s. The error is the
//! largest component error of `x(2)` relative to that component's maximum over `[0, 2]`, against
//! the reference final state of `docs/data/jitcdde_reference.csv`. Each setting of each integrator is timed live when
//! the figure is built (the median of [`REPS`] interleaved repetitions, release build
//! recommended); JiTCDDE's curve is read from `docs/data/jitcdde_work_precision.csv`, measured by
//! `benches/peers/jitcdde_work_precision.py` (compile time excluded).

use std::time::Instant;

use integrators::{History, IntegratorOptions, Output, INTEGRATOR_NAMES};
use torsional_dr::coupled::CoupledSystem;
use torsional_dr::reference::ReferenceState;
use torsional_dr::simulation::{simulate, Forcing, LinearDde};
use torsional_dr::tuning::extended;
use torsional_dr::Parameters;

use crate::plot::{Figure, Panel, Series};
use crate::FigureError;

/// Repetitions per setting; the median is drawn.
pub const REPS: usize = 5;
/// JiTCDDE's measured work-precision (comment lines, then `tol,seconds,error`).
pub const JITCDDE_CSV: &str = torsional_dr::reference::JITCDDE_WORK_PRECISION_CSV;

/// RK4-Hermite steps `h = tau / m`.
const RK4_M: [usize; 9] = [100, 141, 200, 283, 400, 566, 800, 1131, 1600];
/// Relative tolerances of the adaptive methods (`atol = rtol / 100`).
const RTOLS: [f64; 13] = [
    1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 3e-9, 1e-9, 3e-10, 1e-10, 3e-11, 1e-11,
];

/// The reference final state and its scales (`docs/data/jitcdde_reference.csv`).
pub fn reference() -> Result<ReferenceState, FigureError> {
    ReferenceState::jitcdde().map_err(|e| FigureError::Compute {
        figure: "work_precision".into(),
        message: e.to_string(),
    })
}

/// The error of a final state: `max_j |x_j - ref_j| / scale_j` against [`reference()`]
/// (infinite if the reference cannot be read).
pub fn error(x: &[f64]) -> f64 {
    reference().map_or(f64::INFINITY, |r| r.error(x))
}

/// The JiTCDDE problem and its delay.
pub fn problem() -> Result<(LinearDde, f64), FigureError> {
    let err = |m: String| FigureError::Compute {
        figure: "work_precision".into(),
        message: m,
    };
    let p = Parameters::TABLE_1;
    let w = p.natural_frequency();
    let tuning = extended(&p, w, 1.0, 2).map_err(|e| err(e.to_string()))?;
    let coupled = CoupledSystem::new(p, tuning);
    let forcing = Forcing {
        b: coupled.forcing_vector(),
        amplitude: 1.0,
        omega: w,
    };
    let dde =
        LinearDde::new(&coupled.linear_system(), Some(forcing)).map_err(|e| err(e.to_string()))?;
    Ok((dde, tuning.tau))
}

/// `(tol, seconds, error)` rows of [`JITCDDE_CSV`].
pub fn jitcdde_rows() -> Result<Vec<(f64, f64, f64)>, FigureError> {
    let mut rows = Vec::new();
    for line in JITCDDE_CSV.lines() {
        if line.starts_with('#') || line.starts_with("tol") || line.trim().is_empty() {
            continue;
        }
        let v: Vec<f64> = line
            .split(',')
            .map(|c| c.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| FigureError::Compute {
                figure: "work_precision".into(),
                message: format!("jitcdde_work_precision.csv: `{line}`: {e}"),
            })?;
        if v.len() != 3 {
            return Err(FigureError::Compute {
                figure: "work_precision".into(),
                message: format!("jitcdde_work_precision.csv: `{line}`: 3 columns expected"),
            });
        }
        rows.push((v[0], v[1], v[2]));
    }
    Ok(rows)
}

/// One measured setting.
#[derive(Debug, Clone)]
pub struct Point {
    /// The integrator.
    pub method: &'static str,
    /// `h / tau` for RK4, `rtol` for the adaptive methods.
    pub setting: f64,
    /// Median wall time of one integration (s).
    pub seconds: f64,
    /// The error at `t = 2`.
    pub error: f64,
    /// Accepted plus rejected steps.
    pub steps: u64,
}

/// Every setting of every integrator, timed `reps` times interleaved; the medians.
pub fn measure(reps: usize) -> Result<Vec<Point>, FigureError> {
    let (dde, tau) = problem()?;
    let history = History::constant(vec![0.0; 4]);
    let mut settings: Vec<(&'static str, f64, IntegratorOptions)> = Vec::new();
    for &name in INTEGRATOR_NAMES {
        if name == "rk4-hermite" {
            for m in RK4_M {
                let o = IntegratorOptions {
                    dt: tau / m as f64,
                    output: Output::Every(usize::MAX),
                    ..Default::default()
                };
                settings.push((name, 1.0 / m as f64, o));
            }
        } else {
            for r in RTOLS {
                let o = IntegratorOptions {
                    rtol: r,
                    atol: r * 1e-2,
                    output: Output::Every(usize::MAX),
                    ..Default::default()
                };
                settings.push((name, r, o));
            }
        }
    }
    let mut times = vec![Vec::with_capacity(reps); settings.len()];
    let mut last = vec![(0.0, 0u64); settings.len()];
    for _ in 0..reps.max(1) {
        for (i, (name, _, o)) in settings.iter().enumerate() {
            let start = Instant::now();
            let tr = simulate(&dde, name, &history, 2.0, o).map_err(|e| FigureError::Compute {
                figure: "work_precision".into(),
                message: format!("{name}: {e}"),
            })?;
            times[i].push(start.elapsed().as_secs_f64());
            let c = tr.counts();
            last[i] = (error(tr.final_state()), c.steps + c.rejected_steps);
        }
    }
    Ok(settings
        .iter()
        .zip(times.iter_mut())
        .zip(&last)
        .map(|(((method, setting, _), t), &(error, steps))| {
            t.sort_by(f64::total_cmp);
            Point {
                method,
                setting: *setting,
                seconds: t[t.len() / 2],
                error,
                steps,
            }
        })
        .collect())
}

/// Error at `t = 2` against wall time, log-log, for every integrator and JiTCDDE.
pub fn build() -> Result<Figure, FigureError> {
    let points = measure(REPS)?;
    let mut series = Vec::new();
    for (c, &name) in INTEGRATOR_NAMES.iter().enumerate() {
        let pts: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.method == name)
            .map(|p| (p.seconds, p.error))
            .collect();
        let label = match name {
            "rk4-hermite" => "rk4-hermite (h = tau/100 .. tau/1600)".to_string(),
            _ => format!("{name} (rtol 1e-5 .. 1e-11, atol = rtol/100)"),
        };
        series.push(Series::line(label, pts, c));
    }
    let jit: Vec<(f64, f64)> = jitcdde_rows()?.iter().map(|&(_, s, e)| (s, e)).collect();
    series.push(Series::dashed(
        "JiTCDDE 1.8.3 (rtol = atol 1e-6 .. 1e-12, CSV)",
        jit,
        6,
    ));
    let panel = Panel {
        title: "JiTCDDE problem: wbar = 1, extended DR, F = 1 N m, zero history, [0, 2] s".into(),
        x_label: "wall time per integration  [s]  (median)".into(),
        y_label: "error at t = 2  [relative to component max]".into(),
        x_log: true,
        y_log: true,
        hline: Some(1e-9),
        series,
        notes: vec![
            format!("crate: measured live, median of {REPS} interleaved runs"),
            "JiTCDDE: docs/data/jitcdde_work_precision.csv, compile time excluded".into(),
            "horizontal line: error 1e-9".into(),
            "floor near 5e-11: the reference x(2) has 10 significant digits".into(),
        ],
        ..Panel::default()
    };
    Ok(Figure {
        name: "work_precision".into(),
        title: "Work-precision: integrators of this crate against JiTCDDE".into(),
        grid: (1, 1),
        panels: vec![panel],
        size: (1200, 850),
    })
}
