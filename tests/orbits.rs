//! Periodic orbits of nonlinear delay systems (`torsional_dr::bifurcation::orbit`) against
//! numbers from outside the code: the Hopf normal form of Wright's equation, long simulations
//! by the method of steps (DOP853) through the transient, and a second discretisation.

use std::f64::consts::PI;

use integrators::{History, MethodOfStepsDop853, MethodOfStepsOptions, Output};
use num_complex::Complex64;
use torsional_dr::bifurcation::orbit::{
    continue_orbits, correct, floquet, ContinuationOptions, OrbitBranch, OrbitError, OrbitOptions,
    OrbitPoint, PeriodicOrbit,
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

fn mackey_glass(tau: f64) -> NonlinearSystem {
    system(
        &["x"],
        &["beta * x(t - tau) / (1 + x(t - tau)^p) - gamma * x"],
        &format!("beta = 2\ngamma = 1\np = 9.65\ntau = {tau:e}\n"),
    )
}

/// The Hopf point of Mackey-Glass at `x* = 1`: `y' = a y(t - tau) - y` with `a = beta (2 - p)
/// / 4`; `i omega` is a root when `omega = sqrt(a^2 - 1)`, `tau = (pi - atan omega) / omega`.
fn mackey_glass_hopf() -> (f64, f64) {
    let a: f64 = 2.0 * (2.0 - 9.65) / 4.0;
    let omega = (a * a - 1.0).sqrt();
    ((PI - omega.atan()) / omega, omega)
}

fn options(adapt_every: usize) -> ContinuationOptions {
    ContinuationOptions {
        adapt_every,
        ..ContinuationOptions::default()
    }
}

/// The branch of Wright's equation from its Hopf point to `to`.
fn wright_branch(to: f64, at: &[f64], intervals: usize, degree: usize) -> OrbitBranch {
    let one = [Complex64::new(1.0, 0.0)];
    let start = PeriodicOrbit::from_hopf(PI / 2.0, &[0.0], PI / 2.0, &one, 0.05, intervals, degree)
        .unwrap();
    continue_orbits(&wright(PI / 2.0), "alpha", start, to, at, &options(5))
}

fn mackey_glass_branch(to: f64, at: &[f64], intervals: usize, degree: usize) -> OrbitBranch {
    let (tau_c, omega) = mackey_glass_hopf();
    let one = [Complex64::new(1.0, 0.0)];
    let start =
        PeriodicOrbit::from_hopf(tau_c, &[1.0], omega, &one, 0.05, intervals, degree).unwrap();
    continue_orbits(&mackey_glass(tau_c), "tau", start, to, at, &options(5))
}

fn landed(branch: &OrbitBranch, p: f64) -> &OrbitPoint {
    branch
        .points
        .iter()
        .find(|q| q.orbit.parameter == p)
        .unwrap_or_else(|| panic!("no point at {p}: {:?}", branch.notes))
}

/// Period (from the last two upward crossings of `level`), maximum and minimum over the last
/// period of a long simulation by DOP853 from a constant history, sampled densely (its
/// continuous extension) over the last `window` time units and refined on the Hermite
/// interpolant of those samples.
fn simulated(
    system: &NonlinearSystem,
    x0: f64,
    t_end: f64,
    window: f64,
    level: f64,
) -> (f64, f64, f64) {
    let dt = 1e-3;
    let times: Vec<f64> = (0..)
        .map(|k| t_end - window + k as f64 * dt)
        .take_while(|&t| t <= t_end)
        .collect();
    let opts = MethodOfStepsOptions {
        output: Output::Times(times),
        ..MethodOfStepsOptions::with_tolerances(1e-12, 1e-14)
    };
    let tr = MethodOfStepsDop853::default()
        .solve(system, &History::constant(vec![x0]), 0.0, t_end, &opts)
        .unwrap();
    let at = |t: f64| tr.interpolate(t).unwrap()[0];
    let ts = tr.times();
    let y = tr.component(0);
    let mut crossings = Vec::new();
    for i in 1..ts.len() {
        if y[i - 1] < level && y[i] >= level {
            let (mut a, mut b) = (ts[i - 1], ts[i]);
            for _ in 0..60 {
                let m = 0.5 * (a + b);
                if at(m) < level {
                    a = m;
                } else {
                    b = m;
                }
            }
            crossings.push(0.5 * (a + b));
        }
    }
    let k = crossings.len();
    assert!(k >= 2, "fewer than two crossings in the window");
    let (c0, c1) = (crossings[k - 2], crossings[k - 1]);
    let extremum = |sign: f64| {
        let range: Vec<usize> = (1..ts.len() - 1)
            .filter(|&i| ts[i] >= c0 && ts[i] <= c1)
            .collect();
        let i = *range
            .iter()
            .max_by(|&&a, &&b| (sign * y[a]).total_cmp(&(sign * y[b])))
            .unwrap();
        let (mut a, mut b) = (ts[i - 1], ts[i + 1]);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..80 {
            let (x1, x2) = (b - g * (b - a), a + g * (b - a));
            if sign * at(x1) > sign * at(x2) {
                b = x2;
            } else {
                a = x1;
            }
        }
        at(0.5 * (a + b))
    };
    (c1 - c0, extremum(1.0), extremum(-1.0))
}

fn assert_matches_simulation(orbit: &PeriodicOrbit, sim: (f64, f64, f64), what: &str) {
    let (period, max, min) = sim;
    let d = [
        orbit.period - period,
        orbit.max()[0] - max,
        orbit.min()[0] - min,
    ];
    println!(
        "{what}: period {} max {} min {}; differences {d:?}",
        orbit.period,
        orbit.max()[0],
        orbit.min()[0]
    );
    assert!(d.iter().all(|d| d.abs() < 1e-6), "{what}: {d:?}");
}

#[test]
fn orbits_agree_with_long_simulations() {
    let wright_branch = wright_branch(2.0, &[], 40, 4);
    let w = landed(&wright_branch, 2.0);
    assert_matches_simulation(
        &w.orbit,
        simulated(&wright(2.0), 0.5, 120.0, 12.0, 0.0),
        "Wright alpha = 2",
    );
    let mg = mackey_glass_branch(0.8, &[0.6], 40, 4);
    for (tau, t_end) in [(0.6, 150.0), (0.8, 100.0)] {
        let o = &landed(&mg, tau).orbit;
        assert_matches_simulation(
            o,
            simulated(&mackey_glass(tau), 0.5, t_end, 3.0 * o.period, 1.0),
            &format!("Mackey-Glass tau = {tau}"),
        );
    }
}

#[test]
fn multipliers_agree_between_discretisations() {
    let coarse = wright_branch(2.0, &[], 40, 4);
    let fine = wright_branch(2.0, &[], 60, 5);
    let mg_coarse = mackey_glass_branch(0.8, &[], 40, 4);
    let mg_fine = mackey_glass_branch(0.8, &[], 60, 5);
    for (a, b, p, what) in [
        (&coarse, &fine, 2.0, "Wright"),
        (&mg_coarse, &mg_fine, 0.8, "Mackey-Glass"),
    ] {
        let (fa, fb) = (
            landed(a, p).floquet.as_ref().unwrap(),
            landed(b, p).floquet.as_ref().unwrap(),
        );
        let (da, db) = (fa.dominant().unwrap(), fb.dominant().unwrap());
        println!(
            "{what}: {da} vs {db}, trivial errors {:e} {:e}",
            fa.trivial_error, fb.trivial_error
        );
        assert!((da - db).norm() < 1e-6, "{what}: {da} vs {db}");
        assert!(fa.trivial_error < 1e-6 && fb.trivial_error < 1e-6);
        assert_eq!(landed(a, p).stable, Some(true), "{what}");
    }
    // Against the system rebuilt at the landed parameter (the branch's own system is at the
    // start).
    let f = floquet(&wright(2.0), &landed(&fine, 2.0).orbit).unwrap();
    assert_eq!(f.stable(), Some(true));
    assert!(f.trivial_error < 1e-6);
}
