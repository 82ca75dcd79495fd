//! Figs. 7-8: the driveline's output-shaft speed (rpm) under the 40 Hz firing-order ripple,
//! with the extended DR switched on at `t_on` and, for comparison, never switched on
//! (`torsional_dr::driveline`, `docs/driveline.md`).

use spectral::roots::Problem;
use torsional_dr::driveline::{Driveline, RAD_S_TO_RPM, W_1};
use torsional_dr::stability::{abscissa, AbscissaMethod};

use crate::plot::{Figure, Panel, Series};
use crate::FigureError;

/// Simulated time [s].
const T_END: f64 = 4.0;
/// The DR is switched on at this time [s].
const T_ON: f64 = 1.5;
/// The zoom window of fig8 [s].
const ZOOM: f64 = 0.1;
/// RK4 steps per delay `tau = 25 ms`.
const STEPS_PER_DELAY: f64 = 100.0;

fn err(figure: &str) -> impl Fn(String) -> FigureError + '_ {
    move |message| FigureError::Compute {
        figure: figure.into(),
        message,
    }
}

/// The two runs: `(t, rpm)` of the output shaft with the DR switched on at [`T_ON`], and never.
struct Runs {
    switched: Vec<(f64, f64)>,
    passive: Vec<(f64, f64)>,
    driveline: Driveline,
}

fn runs(figure: &str) -> Result<Runs, FigureError> {
    let e = err(figure);
    let switched = Driveline::paper_case(Some(T_ON)).map_err(|x| e(x.to_string()))?;
    let passive = Driveline::paper_case(None).map_err(|x| e(x.to_string()))?;
    let tau = switched.tuning().map_or(0.025, |t| t.tau);
    let dt = tau / STEPS_PER_DELAY;
    let speed = |d: &Driveline| -> Result<Vec<(f64, f64)>, FigureError> {
        let run = d.simulate(T_END, dt).map_err(|x| e(x.to_string()))?;
        let tr = run.trajectory;
        Ok((0..tr.len())
            .map(|i| (tr.times()[i], tr.state(i)[W_1] * RAD_S_TO_RPM))
            .collect())
    };
    Ok(Runs {
        switched: speed(&switched)?,
        passive: speed(&passive)?,
        driveline: switched,
    })
}

/// `min, max` of the `y` of `points` with `t0 <= t <= t1`.
fn range_in(points: &[(f64, f64)], t0: f64, t1: f64) -> (f64, f64) {
    points
        .iter()
        .filter(|p| p.0 >= t0 && p.0 <= t1)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.1), hi.max(p.1))
        })
}

/// The certified abscissa of the linearised loop (DR on or off) by both methods, as a note.
fn abscissa_note(d: &Driveline, dr_on: bool, figure: &str) -> Result<String, FigureError> {
    let e = err(figure);
    let problem = Problem::from_system(d.linear_system(dr_on));
    let s = abscissa(&problem, AbscissaMethod::Spectral).map_err(|x| e(x.to_string()))?;
    let q = abscissa(&problem, AbscissaMethod::Qpmr).map_err(|x| e(x.to_string()))?;
    let verdict = match (s.certified && q.certified, s.stable) {
        (true, Some(true)) => "certified stable",
        (true, Some(false)) => "certified UNSTABLE",
        _ => "not certified",
    };
    // The slowest oscillatory root among those the spectral method located: the decay of the
    // 40 Hz transient.
    let osc = s
        .located
        .iter()
        .filter(|r| r.value.im > 1.0)
        .max_by(|a, b| a.value.re.total_cmp(&b.value.re))
        .map_or(String::new(), |r| {
            format!(
                "; slowest oscillatory root {:.3} + {:.1}j",
                r.value.re, r.value.im
            )
        });
    Ok(format!(
        "DR {}: abscissa {:.6e} 1/s (spectral), {:.6e} (QPmR), {verdict}{osc}",
        if dr_on { "on " } else { "off" },
        s.abscissa,
        q.abscissa
    ))
}

fn decimate(points: &[(f64, f64)], every: usize) -> Vec<(f64, f64)> {
    points.iter().step_by(every).copied().collect()
}

/// Fig. 7: output-shaft speed over `0 .. 4 s`, the DR switched on at 1.5 s, and the driveline
/// whose DR is never switched on; the certified abscissa of both linearised loops in the notes.
pub fn build_fig7() -> Result<Figure, FigureError> {
    let r = runs("fig7")?;
    let op = r.driveline.operating_point();
    let (lo, hi) = range_in(&r.passive, 0.0, T_END);
    let span = hi - lo;
    let notes = vec![
        format!(
            "4th gear, {:.0} rpm, {:.1} km/h, T_mean = {:.2} N m",
            op.output_speed * RAD_S_TO_RPM,
            op.vehicle_speed * 3.6,
            op.t_mean
        ),
        format!(
            "ripple {:.0} N m at {:.0} Hz on the engine; extended DR alpha = 1, l = 2, tau = {:.1} ms; \
             both runs identical before t_on",
            r.driveline.ripple().0,
            r.driveline.ripple().1 / (2.0 * std::f64::consts::PI),
            r.driveline.tuning().map_or(0.0, |t| t.tau * 1e3)
        ),
        abscissa_note(&r.driveline, false, "fig7")?,
        abscissa_note(&r.driveline, true, "fig7")?,
        "linearised loops; the abscissa is the real vehicle-speed mode (aero drag / total inertia)"
            .into(),
    ];
    // RK4 samples every 0.25 ms; every 4th (1 ms, 25 per ripple period) is drawn.
    let panel = Panel {
        title: "Output-shaft speed, 40 Hz torque ripple".into(),
        x_label: "time t  [s]".into(),
        y_label: "output-shaft speed  [rpm]".into(),
        x_range: Some((0.0, T_END)),
        y_range: Some((lo - 0.1 * span, hi + 1.1 * span)),
        series: vec![
            Series::line(
                "DR never switched on (passive absorber)",
                decimate(&r.passive, 4),
                1,
            ),
            Series::line(
                "extended DR switched on at t_on",
                decimate(&r.switched, 4),
                0,
            ),
        ],
        vlines: vec![(T_ON, format!(" t_on = {T_ON} s: DR on"))],
        notes,
        ..Panel::default()
    };
    Ok(Figure {
        name: "fig7".into(),
        title: "Fig. 7: driveline output-shaft speed without and with the extended DR (40 Hz)"
            .into(),
        grid: (1, 1),
        panels: vec![panel],
        size: (1400, 800),
    })
}

/// Fig. 8: the zoom, the last 0.1 s of both runs overlaid (a), and the DR run alone on its own
/// scale (b); peak-to-peak fluctuations in the notes.
pub fn build_fig8() -> Result<Figure, FigureError> {
    let r = runs("fig8")?;
    let t0 = T_END - ZOOM;
    let window = |pts: &[(f64, f64)]| -> Vec<(f64, f64)> {
        pts.iter().filter(|p| p.0 >= t0 - 1e-12).copied().collect()
    };
    let (passive, switched) = (window(&r.passive), window(&r.switched));
    let (plo, phi) = range_in(&passive, t0, T_END);
    let (slo, shi) = range_in(&switched, t0, T_END);
    let (before_lo, before_hi) = range_in(&r.switched, T_ON - ZOOM, T_ON);
    let p2p_off = phi - plo;
    let p2p_on = shi - slo;
    let lo = plo.min(slo);
    let span = phi.max(shi) - lo;
    let overlay = Panel {
        title: format!("(a) last {ZOOM} s: without and with the DR"),
        x_label: "time t  [s]".into(),
        y_label: "output-shaft speed  [rpm]".into(),
        x_range: Some((t0, T_END)),
        y_range: Some((lo - 0.1 * span, lo + 1.9 * span)),
        series: vec![
            Series::line("DR never switched on", passive, 1),
            Series::line("extended DR (on since 1.5 s)", switched.clone(), 0),
        ],
        notes: vec![
            format!("peak-to-peak without the DR: {p2p_off:.4} rpm"),
            format!("peak-to-peak with the DR:    {p2p_on:.2e} rpm"),
            format!(
                "reduction: factor {:.0}; before t_on (last {ZOOM} s): {:.4} rpm",
                p2p_off / p2p_on,
                before_hi - before_lo
            ),
        ],
        ..Panel::default()
    };
    let mean = switched.iter().map(|p| p.1).sum::<f64>() / switched.len() as f64;
    let dev: Vec<(f64, f64)> = switched
        .iter()
        .map(|&(t, y)| (t, (y - mean) * 1e3))
        .collect();
    let (dlo, dhi) = range_in(&dev, t0, T_END);
    let dspan = (dhi - dlo).max(1e-12);
    let residual = Panel {
        title: "(b) with the DR, enlarged: deviation from the window's mean".into(),
        x_label: "time t  [s]".into(),
        y_label: "speed - mean  [10^-3 rpm]".into(),
        x_range: Some((t0, T_END)),
        y_range: Some((dlo - 0.1 * dspan, dhi + 0.8 * dspan)),
        hline: Some(0.0),
        series: vec![Series::line("extended DR", dev, 0)],
        notes: vec![
            format!("window mean {mean:.4} rpm; what is left is the decaying switch-on transient"),
            "(slowest oscillatory root of the DR-on loop, fig7) and the drift of the vehicle mode"
                .into(),
        ],
        ..Panel::default()
    };
    Ok(Figure {
        name: "fig8".into(),
        title: "Fig. 8: zoom on the output-shaft speed (40 Hz ripple)".into(),
        grid: (1, 2),
        panels: vec![overlay, residual],
        size: (1600, 700),
    })
}
