//! Bifurcation diagrams of three nonlinear DDEs (`torsional_dr::bifurcation`): the equilibrium
//! branch with its certified stability, the periodic orbits born at its first Hopf point (their
//! maximum and minimum over a period, stability from the Floquet multipliers), and the special
//! points. Wright's equation (supercritical Hopf at `alpha = pi/2`), Mackey-Glass (Hopf at
//! `tau = 0.4971`, the first period doubling at `tau = 1.3597`) and DDE-BIFTOOL's neuron demo
//! (Hopf at `a21 = 0.80712`, fold of periodic orbits at `a21 = 2.3506`).

use torsional_dr::bifurcation::orbit::{
    continue_orbits, ContinuationOptions as OrbitContinuation, OrbitSpecialKind, PeriodicOrbit,
};
use torsional_dr::bifurcation::{continue_equilibria, ContinuationOptions, SpecialKind};
use torsional_dr::expr::{Definition, Parameters};
use torsional_dr::nonlinear::NonlinearSystem;

use crate::plot::{Figure, LegendPos, Panel, Series};
use crate::FigureError;

fn err(e: impl std::fmt::Display) -> FigureError {
    FigureError::Compute {
        figure: "bifurcation".into(),
        message: e.to_string(),
    }
}

/// One system of the figure.
struct Case {
    title: &'static str,
    states: &'static [&'static str],
    equations: &'static [&'static str],
    parameters: &'static [(&'static str, f64)],
    vary: &'static str,
    x_label: &'static str,
    range: (f64, f64),
    guess: &'static [f64],
    max_orbits: usize,
    y_label: &'static str,
}

const CASES: [Case; 3] = [
    Case {
        title: "Wright: y' = -alpha y(t-1) (1 + y)",
        states: &["y"],
        equations: &["-alpha * y(t - 1) * (1 + y)"],
        parameters: &[("alpha", 1.0)],
        vary: "alpha",
        x_label: "alpha  [1/s]",
        range: (1.0, 2.5),
        guess: &[0.0],
        max_orbits: 200,
        y_label: "y  (equilibrium; max and min of the orbits)",
    },
    Case {
        title: "Mackey-Glass: x' = 2 x(t-tau) / (1 + x(t-tau)^9.65) - x",
        states: &["x"],
        equations: &["beta * x(t - tau) / (1 + x(t - tau)^p) - gamma * x"],
        parameters: &[("beta", 2.0), ("gamma", 1.0), ("p", 9.65), ("tau", 0.3)],
        vary: "tau",
        x_label: "tau  [s]",
        range: (0.3, 1.6),
        guess: &[1.2],
        max_orbits: 200,
        y_label: "x  (equilibrium; max and min of the orbits)",
    },
    Case {
        title: "neuron (DDE-BIFTOOL demo 1): the orbits from the Hopf point turn at a fold",
        states: &["x1", "x2"],
        equations: &[
            "-kappa * x1 + beta * tanh(x1(t - tau_s)) + a12 * tanh(x2(t - tau2))",
            "-kappa * x2 + beta * tanh(x2(t - tau_s)) + a21 * tanh(x1(t - tau1))",
        ],
        parameters: &[
            ("kappa", 0.5),
            ("beta", -1.0),
            ("a12", 1.0),
            ("a21", 0.5),
            ("tau1", 0.2),
            ("tau2", 0.2),
            ("tau_s", 1.5),
        ],
        vary: "a21",
        x_label: "a21  [1/s]",
        range: (0.5, 2.4),
        guess: &[0.01, 0.02],
        max_orbits: 125,
        y_label: "x1  (equilibrium; max and min of the orbits)",
    },
];

/// A polyline.
type Polyline = Vec<(f64, f64)>;

/// `points` split by verdict into a stable and an unstable polyline (NaN gaps), each run
/// extended to the first point of the next so the curve has no holes.
fn by_verdict(points: &[(f64, f64)], stable: &[Option<bool>]) -> (Polyline, Polyline) {
    let mut s = Vec::new();
    let mut u = Vec::new();
    for i in 0..points.len() {
        let here = stable[i];
        let next_differs = i + 1 < points.len() && stable[i + 1] != here;
        let (own, other) = if here == Some(true) {
            (&mut s, &mut u)
        } else {
            (&mut u, &mut s)
        };
        own.push(points[i]);
        other.push((points[i].0, f64::NAN));
        if next_differs {
            own.push(points[i + 1]);
            own.push((points[i + 1].0, f64::NAN));
        }
    }
    (s, u)
}

fn panel(case: &Case) -> Result<Panel, FigureError> {
    let params = Parameters::from_definitions(
        case.parameters
            .iter()
            .map(|&(n, v)| (n.to_string(), Definition::Number(v)))
            .collect(),
    )
    .map_err(err)?;
    let system = NonlinearSystem::new(
        case.states.iter().map(|s| s.to_string()).collect(),
        case.equations.iter().map(|s| s.to_string()).collect(),
        params,
    )
    .map_err(err)?;
    let (from, to) = case.range;
    let eq = continue_equilibria(
        &system,
        case.vary,
        case.guess,
        from,
        to,
        &ContinuationOptions::default(),
    )
    .map_err(err)?;
    let hopf = eq
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::Hopf)
        .ok_or_else(|| err(format!("{}: no Hopf point in {from}..{to}", case.title)))?;
    let scale = hopf.state.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let start = PeriodicOrbit::from_hopf(
        hopf.parameter,
        &hopf.state,
        hopf.omega.unwrap_or(f64::NAN),
        &hopf.eigenvector,
        1e-2 * scale,
        40,
        4,
    )
    .map_err(err)?;
    let orbits = continue_orbits(
        &system,
        case.vary,
        start,
        to,
        &[],
        &OrbitContinuation {
            max_points: case.max_orbits,
            ..OrbitContinuation::default()
        },
    );
    if orbits.points.is_empty() {
        return Err(err(format!(
            "{}: no orbits: {:?}",
            case.title, orbits.notes
        )));
    }
    let eq_points: Vec<(f64, f64)> = eq
        .points
        .iter()
        .map(|p| (p.point.parameter, p.point.state[0]))
        .collect();
    let eq_stable: Vec<Option<bool>> = eq.points.iter().map(|p| p.stable).collect();
    let (eq_s, eq_u) = by_verdict(&eq_points, &eq_stable);
    let orbit_stable: Vec<Option<bool>> = orbits.points.iter().map(|p| p.stable).collect();
    let max: Vec<(f64, f64)> = orbits
        .points
        .iter()
        .map(|p| (p.orbit.parameter, p.orbit.max()[0]))
        .collect();
    let min: Vec<(f64, f64)> = orbits
        .points
        .iter()
        .map(|p| (p.orbit.parameter, p.orbit.min()[0]))
        .collect();
    let (max_s, max_u) = by_verdict(&max, &orbit_stable);
    let (min_s, min_u) = by_verdict(&min, &orbit_stable);
    let mut vlines = vec![(hopf.parameter, format!("Hopf {:.4}", hopf.parameter))];
    for s in orbits.special_points.iter().filter(|s| s.located) {
        let name = match s.kind {
            OrbitSpecialKind::Fold => "fold of cycles",
            OrbitSpecialKind::PeriodDoubling => "period doubling",
            OrbitSpecialKind::Torus => "torus",
        };
        vlines.push((s.parameter, format!("{name} {:.4}", s.parameter)));
    }
    let mut notes = vec![match hopf.lyapunov {
        Some(l) => format!(
            "first Lyapunov coefficient {l:.4} ({})",
            if l < 0.0 {
                "supercritical"
            } else {
                "subcritical"
            }
        ),
        None => "first Lyapunov coefficient not computed".into(),
    }];
    notes.push(format!(
        "{} equilibria, {} orbits (collocation 40 x 4)",
        eq.points.len(),
        orbits.points.len()
    ));
    Ok(Panel {
        title: case.title.into(),
        x_label: case.x_label.into(),
        y_label: case.y_label.into(),
        series: vec![
            Series::line("stable equilibria", eq_s, 0),
            Series::dashed("unstable equilibria", eq_u, 1),
            Series::line("stable orbits (max, min)", max_s, 2),
            Series::line("", min_s, 2),
            Series::dashed("unstable orbits (max, min)", max_u, 3),
            Series::dashed("", min_u, 3),
        ],
        vlines,
        notes,
        legend: LegendPos::UpperLeft,
        ..Panel::default()
    })
}

/// Three panels, one per case.
pub fn build() -> Result<Figure, FigureError> {
    let panels = CASES.iter().map(panel).collect::<Result<Vec<_>, _>>()?;
    Ok(Figure {
        name: "bifurcation".into(),
        title: "Bifurcation diagrams: certified stability of the equilibria, periodic orbits by collocation with Floquet stability (solid stable, dashed unstable)".into(),
        grid: (1, 3),
        panels,
        size: (2100, 700),
    })
}
