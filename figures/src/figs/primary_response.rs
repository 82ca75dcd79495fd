//! Figs. 4-6 of the paper: the primary's angle `th_1(t)` under `f = 1 N m sin(w t)` from rest,
//! with the passive absorber, the classical DR (`l = 2`) and the extended DR (`alpha = 1`,
//! `l = 2`), each tuned at `w`. Figure 4 is 30 Hz, 5 is 15 Hz, 6 is 80 Hz (the captions' order).
//!
//! Each configuration's certified spectral abscissa is computed first and written on its panel;
//! an unstable response is clipped where it leaves the common axis range, and labelled so.

use std::f64::consts::PI;

use integrators::{integrator_by_name, History, IntegratorOptions, Output};
use spectral::roots::Problem;
use torsional_dr::coupled::{CoupledSystem, THETA_1};
use torsional_dr::simulation::{default_step, forced_coupled_system};
use torsional_dr::stability::{abscissa, AbscissaMethod};
use torsional_dr::tuning::{tune, Variant};
use torsional_dr::Parameters;

use crate::plot::{Figure, Panel, Series};
use crate::FigureError;

/// Simulated time (s).
pub const T_END: f64 = 3.0;
/// Forcing amplitude (N m).
pub const FORCE: f64 = 1.0;
/// Samples per forcing period (at least 3000 per curve).
const SAMPLES_PER_PERIOD: f64 = 25.0;

fn compute_error(name: &str, e: impl std::fmt::Display) -> FigureError {
    FigureError::Compute {
        figure: name.into(),
        message: e.to_string(),
    }
}

/// One configuration's response: `(t, th_1)` samples and its certified stability.
pub struct Response {
    /// The feedback law.
    pub variant: Variant,
    /// `(t [s], th_1 [rad])`.
    pub samples: Vec<(f64, f64)>,
    /// Certified spectral abscissa (1/s).
    pub abscissa: f64,
    /// Certified stable, certified unstable, or unknown.
    pub stable: Option<bool>,
}

/// Simulates the three configurations tuned at `freq_hz`.
///
/// # Errors
/// A failed tuning, root finder or integration.
pub fn responses(name: &str, freq_hz: f64) -> Result<Vec<Response>, FigureError> {
    let p = Parameters::TABLE_1;
    let w = 2.0 * PI * freq_hz;
    let mut out = Vec::new();
    for variant in [Variant::Passive, Variant::Classical, Variant::Extended] {
        let tuning = tune(&p, variant, w, 1.0, 2).map_err(|e| compute_error(name, e))?;
        let cs = CoupledSystem::new(p, tuning);
        let system = cs.linear_system();
        let a = abscissa(
            &Problem::from_system(system.clone()),
            AbscissaMethod::Spectral,
        )
        .map_err(|e| compute_error(name, e))?;
        let dde = forced_coupled_system(&cs, FORCE).map_err(|e| compute_error(name, e))?;
        let dt = default_step(&system);
        let steps = (T_END / dt).ceil() as usize;
        let samples = ((SAMPLES_PER_PERIOD * freq_hz * T_END) as usize).max(3000);
        let options = IntegratorOptions {
            dt,
            output: Output::Every((steps / samples).max(1)),
            ..IntegratorOptions::default()
        };
        let traj = integrator_by_name("rk4-hermite")
            .map_err(|e| compute_error(name, e))?
            .integrate(&dde, &History::constant(vec![0.0; 4]), 0.0, T_END, &options)
            .map_err(|e| compute_error(name, e))?;
        let samples = traj
            .times()
            .iter()
            .enumerate()
            .map(|(i, &t)| (t, traj.state(i)[THETA_1]))
            .collect();
        out.push(Response {
            variant,
            samples,
            abscissa: a.abscissa,
            stable: a.stable,
        });
    }
    Ok(out)
}

fn label(v: Variant) -> &'static str {
    match v {
        Variant::Passive => "passive absorber (no feedback)",
        Variant::Classical => "classical DR (eqs. 4-5, l = 2)",
        Variant::Extended => "extended DR (eqs. 9-11, alpha = 1, l = 2)",
    }
}

/// Builds `figN` for `freq_hz`.
///
/// # Errors
/// As [`responses`].
pub fn build_for(name: &str, figure_number: u32, freq_hz: f64) -> Result<Figure, FigureError> {
    let rs = responses(name, freq_hz)?;
    const MICRO: f64 = 1e6;
    // One vertical range for all panels: the largest excursion of the stable responses.
    let limit = rs
        .iter()
        .filter(|r| r.stable == Some(true))
        .flat_map(|r| r.samples.iter().map(|s| s.1.abs()))
        .fold(0.0, f64::max)
        * MICRO
        * 1.15;
    let limit = if limit > 0.0 { limit } else { 1.0 };
    let panels = rs
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let mut points: Vec<(f64, f64)> =
                r.samples.iter().map(|&(t, y)| (t, y * MICRO)).collect();
            let mut notes = vec![match r.stable {
                Some(true) => format!("stable: certified spectral abscissa {:.4} 1/s", r.abscissa),
                Some(false) => format!(
                    "UNSTABLE: certified spectral abscissa +{:.4} 1/s",
                    r.abscissa
                ),
                None => format!("stability not certified (abscissa {:.4} 1/s)", r.abscissa),
            }];
            if let Some(k) = points.iter().position(|p| p.1.abs() > limit) {
                notes.push(format!(
                    "grows without bound: clipped at t = {:.3} s, where |th_1| leaves the axis",
                    points[k].0
                ));
                points.truncate(k);
            }
            Panel {
                title: format!("({}) {}", (b'a' + i as u8) as char, label(r.variant)),
                x_label: "time t  [s]".into(),
                y_label: "th_1  [µrad]".into(),
                x_range: Some((0.0, T_END)),
                y_range: Some((-limit, limit)),
                series: vec![Series::line("th_1(t)", points, i)],
                hline: Some(0.0),
                notes,
                ..Panel::default()
            }
        })
        .collect();
    Ok(Figure {
        name: name.into(),
        title: format!(
            "Fig. {figure_number}: primary shaft angle, f = {FORCE} N m sin(w t) at {freq_hz} Hz (wbar = {:.3}), from rest",
            2.0 * PI * freq_hz / Parameters::TABLE_1.natural_frequency()
        ),
        grid: (3, 1),
        panels,
        size: (1400, 1300),
    })
}

/// Fig. 4: 30 Hz.
pub fn fig4() -> Result<Figure, FigureError> {
    build_for("fig4", 4, 30.0)
}

/// Fig. 5: 15 Hz.
pub fn fig5() -> Result<Figure, FigureError> {
    build_for("fig5", 5, 15.0)
}

/// Fig. 6: 80 Hz.
pub fn fig6() -> Result<Figure, FigureError> {
    build_for("fig6", 6, 80.0)
}
