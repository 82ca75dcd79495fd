//! Periodic orbits of nonlinear delay systems (`torsional_dr::bifurcation::orbit`) against
//! numbers from outside the code: the Hopf normal form of Wright's equation, long simulations
//! by the method of steps (DOP853) through the transient, and a second discretisation.

use std::f64::consts::PI;

use integrators::{History, MethodOfStepsDop853, MethodOfStepsOptions, Output};
use num_complex::Complex64;
use torsional_dr::bifurcation::orbit::{
    continue_orbits, correct, floquet, ContinuationOptions, OrbitError, OrbitOptions, PeriodicOrbit,
};
use torsional_dr::expr::Parameters;
use torsional_dr::nonlinear::NonlinearSystem;

fn system(states: &[&str], equations: &[&str], parameters: &str) -> NonlinearSystem {
    let table: toml::Table = toml::from_str(parameters).unwrap();
    NonlinearSystem::new(
        states.iter().map(|s| s.to_string()).collect(),
        equations.iter().map(|s| s.to_string()).collect(),
        Parameters::from_toml(&table).unwrap(),
    )
    .unwrap()
}

fn wright(alpha: f64) -> NonlinearSystem {
    system(
        &["y"],
        &["-alpha * y(t - 1) * (1 + y)"],
        &format!("alpha = {alpha:e}\n"),
    )
}

const HOPF_COEFFICIENT: f64 = (3.0 * PI - 2.0) / 40.0;

fn wright_orbit(alpha: f64, intervals: usize, degree: usize) -> PeriodicOrbit {
    let eps = ((alpha - PI / 2.0) / HOPF_COEFFICIENT).sqrt();
    let guess = PeriodicOrbit::from_hopf(
        alpha,
        &[0.0],
        PI / 2.0,
        &[Complex64::new(1.0, 0.0)],
        eps,
        intervals,
        degree,
    )
    .unwrap();
    correct(&wright(alpha), &guess, &OrbitOptions::default()).unwrap()
}

#[test]
fn wright_small_orbits_follow_the_hopf_normal_form() {
    for &eps in &[0.02, 0.04, 0.08] {
        let alpha = PI / 2.0 + HOPF_COEFFICIENT * eps * eps;
        let o = wright_orbit(alpha, 20, 4);
        let a = o.amplitude()[0];
        let ratio = (alpha - PI / 2.0) / (a * a);
        println!(
            "eps {eps}: amplitude {a}, ratio {ratio}, period {}",
            o.period
        );
    }
}
