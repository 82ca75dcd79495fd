//! Convergence of the methods: (a) the Chebyshev collocation's error in the rightmost root of
//! the coupled system against the number of collocation intervals `N` (spectral: geometric in
//! `N`); (b) RK4-Hermite's error against the step on `u'(t) = -e^{-0.2} u(t - 0.2)`, history
//! `e^{-t}`, whose exact solution is `e^{-t}` (fourth order: 16 times smaller per halving).

use integrators::{integrator_by_name, History, IntegratorOptions, Output};
use spectral::collocation::generator_eigenvalues;
use spectral::roots::{rightmost, Problem, RightmostOptions};
use torsional_dr::coupled::CoupledSystem;
use torsional_dr::tuning::{tune, Variant};
use torsional_dr::Parameters;

use crate::plot::{Figure, Panel, Series};
use crate::FigureError;

fn err(e: impl std::fmt::Display) -> FigureError {
    FigureError::Compute {
        figure: "convergence".into(),
        message: e.to_string(),
    }
}

/// A small `DdeSystem`: `u'(t) = -e^{-0.2} u(t - 0.2)`.
struct ExpDecay {
    delays: [f64; 1],
}

impl integrators::DdeSystem for ExpDecay {
    fn dim(&self) -> usize {
        1
    }
    fn delays(&self) -> &[f64] {
        &self.delays
    }
    fn rhs(&self, _t: f64, _x: &[f64], delayed: &[&[f64]], dx: &mut [f64]) {
        dx[0] = -(-0.2f64).exp() * delayed[0][0];
    }
}

/// Builds the figure.
///
/// # Errors
/// A failed tuning, eigenvalue problem or integration.
pub fn build() -> Result<Figure, FigureError> {
    let p = Parameters::TABLE_1;
    let mut collocation = Vec::new();
    for (k, (variant, wbar)) in [
        (Variant::Extended, 1.0),
        (Variant::Extended, 2.67),
        (Variant::Classical, 1.2),
    ]
    .into_iter()
    .enumerate()
    {
        let t = tune(&p, variant, wbar * p.natural_frequency(), 1.0, 2).map_err(err)?;
        let sys = CoupledSystem::new(p, t).linear_system();
        // Reference: the certified rightmost root, Newton-polished to rounding.
        let reference = rightmost(
            &Problem::from_system(sys.clone()),
            &RightmostOptions::default(),
        )
        .map_err(err)?
        .rightmost
        .ok_or_else(|| err("a retarded problem has a rightmost root"))?
        .value;
        let points: Vec<(f64, f64)> = (2..=24)
            .step_by(2)
            .map(|n| {
                let eig = generator_eigenvalues(&sys, n).map_err(err)?;
                let nearest = eig
                    .iter()
                    .map(|l| (l - reference).norm())
                    .fold(f64::INFINITY, f64::min);
                Ok((n as f64, (nearest / reference.norm()).max(1e-17)))
            })
            .collect::<Result<_, FigureError>>()?;
        collocation.push(Series::line(
            format!("{variant} DR, wbar = {wbar}"),
            points,
            k,
        ));
    }
    let system = ExpDecay { delays: [0.2] };
    let history = History::function(1, |t, out| out[0] = (-t).exp());
    let rk4 = integrator_by_name("rk4-hermite").map_err(err)?;
    let t_end = 5.0;
    let mut rk4_points = Vec::new();
    let mut slope_points = Vec::new();
    for k in 0..8 {
        let h = 0.1 / f64::from(1u32 << k);
        let options = IntegratorOptions {
            dt: h,
            output: Output::Times(vec![t_end]),
            ..IntegratorOptions::default()
        };
        let traj = rk4
            .integrate(&system, &history, 0.0, t_end, &options)
            .map_err(err)?;
        let e = (traj.final_state()[0] - (-t_end).exp()).abs() / (-t_end).exp();
        rk4_points.push((f64::from(k), e.max(1e-17)));
        slope_points.push((f64::from(k), rk4_points[0].1 / 16f64.powi(k)));
    }
    Ok(Figure {
        name: "convergence".into(),
        title: "Convergence of the spectral discretisation and of RK4-Hermite".into(),
        grid: (1, 2),
        panels: vec![
            Panel {
                title: "(a) collocation: error of the rightmost root".into(),
                x_label: "collocation intervals N  [-]".into(),
                y_label: "relative error |lambda_N - lambda| / |lambda|  [-]".into(),
                y_log: true,
                series: collocation,
                notes: vec![
                    "reference: certified rightmost root, Newton-polished".into(),
                    "geometric decrease until rounding of the eigenproblem".into(),
                ],
                ..Panel::default()
            },
            Panel {
                title: "(b) RK4-Hermite on u' = -e^{-0.2} u(t - 0.2), u = e^{-t}".into(),
                x_label: "step halvings k  (h = 0.1 / 2^k s)  [-]".into(),
                y_label: "relative error at t = 5 s  [-]".into(),
                y_log: true,
                series: vec![
                    Series::points("RK4-Hermite", rk4_points, 0),
                    Series::dashed("order 4: error / 16 per halving", slope_points, 6),
                ],
                ..Panel::default()
            },
        ],
        size: (1500, 650),
    })
}
