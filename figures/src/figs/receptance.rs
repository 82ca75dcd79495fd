//! Steady-state receptance `|Theta_1 / F (j w)|` of the primary with the DR tuned at 15, 30 and
//! 80 Hz, against the passive absorber.

use std::f64::consts::PI;

use torsional_dr::coupled::CoupledSystem;
use torsional_dr::stability::AbscissaMethod;
use torsional_dr::sweep::abscissa_at;
use torsional_dr::tuning::{passive, tune};
use torsional_dr::{Parameters, Variant};

use crate::plot::{Figure, LegendPos, Panel, Series};
use crate::FigureError;

const F_MIN: f64 = 5.0;
const F_MAX: f64 = 120.0;
const POINTS: usize = 1151;

fn err(e: impl std::fmt::Display) -> FigureError {
    FigureError::Compute {
        figure: "receptance".into(),
        message: e.to_string(),
    }
}

fn curve(sys: &CoupledSystem) -> Vec<(f64, f64)> {
    (0..POINTS)
        .map(|i| {
            let f = F_MIN + (F_MAX - F_MIN) * i as f64 / (POINTS - 1) as f64;
            (f, sys.receptance(2.0 * PI * f))
        })
        .collect()
}

/// Row 1: the extended DR (alpha = 1, l = 2); row 2: the classical DR (l = 2); one panel per
/// tuned frequency, each against the passive absorber. Unstable tunings are dashed and say so.
pub fn build() -> Result<Figure, FigureError> {
    let p = Parameters::TABLE_1;
    let passive_sys = CoupledSystem::new(p, passive(&p, 2.0 * PI * 30.0).map_err(err)?);
    let passive_curve = curve(&passive_sys);
    let mut panels = Vec::new();
    for (variant, name) in [
        (Variant::Extended, "extended DR (alpha = 1, l = 2)"),
        (Variant::Classical, "classical DR (l = 2)"),
    ] {
        for (k, f) in [15.0, 30.0, 80.0].into_iter().enumerate() {
            let omega = 2.0 * PI * f;
            let t = tune(&p, variant, omega, 1.0, 2).map_err(err)?;
            let wbar = omega / p.natural_frequency();
            let a = abscissa_at(&p, variant, 1.0, 2, wbar, AbscissaMethod::Spectral, &[])
                .map_err(err)?
                .map_err(|tau| err(format!("branch 2 missing at {f} Hz (tau = {tau})")))?;
            let sys = CoupledSystem::new(p, t);
            let pts = curve(&sys);
            let tuned = match a.stable {
                Some(true) => Series::line(
                    format!("tuned at {f} Hz: stable (abscissa {:.2} 1/s)", a.abscissa),
                    pts,
                    k,
                ),
                _ => Series::dashed(
                    format!("tuned at {f} Hz: UNSTABLE (abscissa {:.1} 1/s)", a.abscissa),
                    pts,
                    k,
                ),
            };
            let mut notes = Vec::new();
            if a.stable != Some(true) {
                notes.push("unstable: no steady state, the receptance is meaningless".into());
            }
            panels.push(Panel {
                title: format!("{name} tuned at {f} Hz"),
                x_label: "forcing frequency  [Hz]".into(),
                y_label: "|Theta_1 / F|  [rad/(N m)]".into(),
                x_range: Some((F_MIN, F_MAX)),
                y_range: Some((1e-9, 1e-2)),
                y_log: true,
                series: vec![
                    Series::line("passive absorber (k_a, b_a, J_a)", passive_curve.clone(), 6),
                    tuned,
                ],
                vlines: vec![(f, format!("{f} Hz"))],
                notes,
                legend: LegendPos::LowerRight,
                ..Panel::default()
            });
        }
    }
    Ok(Figure {
        name: "receptance".into(),
        title: "Steady-state receptance of the primary (Table 1); y clipped below 1e-9 (a DR's receptance at its tuned frequency is ~0)".into(),
        grid: (2, 3),
        panels,
        size: (1800, 1000),
    })
}
