//! The tuning laws against the normalised frequency `wbar` in `[0.3, 3]`.

use torsional_dr::tuning::{classical, extended};
use torsional_dr::Parameters;

use crate::plot::{Figure, Panel, Series};
use crate::FigureError;

const POINTS: usize = 541;

/// Classical `g` and `tau` (branches 1-3), extended `g_p`, `g_v` and `tau` (`alpha = 1`).
pub fn build() -> Result<Figure, FigureError> {
    let p = Parameters::TABLE_1;
    let wn = p.natural_frequency();
    let wbars: Vec<f64> = (0..POINTS)
        .map(|i| 0.3 + 2.7 * i as f64 / (POINTS - 1) as f64)
        .collect();
    let err = |e: torsional_dr::ModelError| FigureError::Compute {
        figure: "tuning".into(),
        message: e.to_string(),
    };
    let mut g_classical = Vec::new();
    let mut g_extended = Vec::new();
    let mut gp_extended = Vec::new();
    let mut tau_classical: [Vec<(f64, f64)>; 3] = Default::default();
    let mut tau_extended: [Vec<(f64, f64)>; 3] = Default::default();
    for &wbar in &wbars {
        let w = wbar * wn;
        let c = classical(&p, w, 2).map_err(err)?;
        let e = extended(&p, w, 1.0, 2).map_err(err)?;
        g_classical.push((wbar, c.g_v));
        g_extended.push((wbar, e.g_v));
        gp_extended.push((wbar, e.g_p));
        for l in 1..=3u32 {
            // Branch 1 of the classical DR does not exist above wbar = 1 (tau < 0): a gap.
            let tc = classical(&p, w, l).map_or(f64::NAN, |t| t.tau * 1e3);
            tau_classical[(l - 1) as usize].push((wbar, tc));
            let te = extended(&p, w, 1.0, l).map_err(err)?.tau * 1e3;
            tau_extended[(l - 1) as usize].push((wbar, te));
        }
    }
    let wbar_label = "normalised frequency wbar = w / sqrt(k_a/J_a)  [-]";
    let gains = Panel {
        title: "(a) velocity gains".into(),
        x_label: wbar_label.into(),
        y_label: "gain  [N m s/rad]".into(),
        x_range: Some((0.3, 3.0)),
        y_log: true,
        series: vec![
            Series::line("classical g (eq. 4)", g_classical, 0),
            Series::dashed("extended g_v (eq. 9, alpha = 1)", g_extended, 1),
        ],
        ..Panel::default()
    };
    let position = Panel {
        title: "(b) extended DR position gain (eq. 11, alpha = 1)".into(),
        x_label: wbar_label.into(),
        y_label: "g_p  [N m/rad]".into(),
        x_range: Some((0.3, 3.0)),
        hline: Some(0.0),
        series: vec![Series::line("g_p = k_a - J_a w^2", gp_extended, 1)],
        ..Panel::default()
    };
    let tau_panel = |title: &str, taus: [Vec<(f64, f64)>; 3], notes: Vec<String>| Panel {
        title: title.into(),
        x_label: wbar_label.into(),
        y_label: "delay tau  [ms]".into(),
        x_range: Some((0.3, 3.0)),
        y_range: Some((0.0, 260.0)),
        series: taus
            .into_iter()
            .enumerate()
            .map(|(i, pts)| Series::line(format!("branch l = {}", i + 1), pts, i + 2))
            .collect(),
        notes,
        ..Panel::default()
    };
    Ok(Figure {
        name: "tuning".into(),
        title: "Tuning laws of the torsional DR (Table 1 parameters)".into(),
        grid: (2, 2),
        panels: vec![
            gains,
            position,
            tau_panel(
                "(c) classical DR delay (eq. 5 with 2 pi)",
                tau_classical,
                vec!["branch 1 has tau < 0 above wbar = 1: it does not exist".into()],
            ),
            tau_panel(
                "(d) extended DR delay (eq. 10, alpha = 1)",
                tau_extended,
                vec!["tau = 2 pi (l - 1) / w; branch 1 has no delay".into()],
            ),
        ],
        size: (1400, 1000),
    })
}
