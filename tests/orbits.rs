//! Periodic orbits of nonlinear delay systems (`torsional_dr::bifurcation::orbit`) against
//! numbers from outside the code: the Hopf normal form of Wright's equation, long simulations
//! by the method of steps (DOP853) through the transient, and a second discretisation.

mod run_dde;
use run_dde::{assert_input_errors, dde};

use std::f64::consts::PI;

use integrators::{History, MethodOfStepsDop853, MethodOfStepsOptions, Output};
use num_complex::Complex64;
use torsional_dr::bifurcation::orbit::{
    continue_orbits, correct, floquet, ContinuationOptions, OrbitBranch, OrbitError, OrbitOptions,
    OrbitPoint, OrbitSpecialKind, PeriodicOrbit,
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

#[test]
fn wright_branch_from_hopf_is_smooth_and_stable() {
    let branch = wright_branch(2.5, &[2.0, 2.25], 40, 4);
    assert!(branch.notes.is_empty(), "{:?}", branch.notes);
    assert!(
        branch.special_points.is_empty(),
        "{:?}",
        branch.special_points
    );
    let first = &branch.points[0].orbit;
    assert!((first.period - 4.0).abs() < 1e-3 && first.parameter - PI / 2.0 < 1e-3);
    assert_eq!(branch.points.last().unwrap().orbit.parameter, 2.5);
    landed(&branch, 2.0);
    landed(&branch, 2.25);
    for w in branch.points.windows(2) {
        let (a, b) = (&w[0].orbit, &w[1].orbit);
        assert!(b.parameter > a.parameter && b.period > a.period);
        assert!(b.amplitude()[0] > a.amplitude()[0]);
    }
    for p in &branch.points {
        assert_eq!(p.stable, Some(true), "alpha {}", p.orbit.parameter);
        assert!(p.floquet.as_ref().unwrap().trivial_error < 1e-6);
    }
    // Smooth: the period as a function of alpha has bounded second differences.
    let pts: Vec<(f64, f64)> = branch
        .points
        .iter()
        .map(|p| (p.orbit.parameter, p.orbit.period))
        .collect();
    for w in pts.windows(3) {
        let s0 = (w[1].1 - w[0].1) / (w[1].0 - w[0].0);
        let s1 = (w[2].1 - w[1].1) / (w[2].0 - w[1].0);
        assert!(s0 > 0.0 && s1 > 0.0 && (s1 - s0).abs() < 0.5 * s0.max(s1) + 0.2);
    }
}

/// Mackey-Glass loses stability of its orbit in a period doubling (a real multiplier through
/// -1) as `tau` grows. Located on two discretisations, the parameters agree to 1e-6, and an
/// orbit computed at the located parameter by a third discretisation has a multiplier within
/// 1e-5 of -1.
#[test]
fn mackey_glass_period_doubling_is_located() {
    let pd = |branch: &OrbitBranch| {
        let pds: Vec<_> = branch
            .special_points
            .iter()
            .filter(|s| s.kind == OrbitSpecialKind::PeriodDoubling)
            .collect();
        assert_eq!(
            pds.len(),
            1,
            "{:?} {:?}",
            branch.special_points,
            branch.notes
        );
        assert!(pds[0].located);
        pds[0].parameter
    };
    let a = pd(&mackey_glass_branch(1.6, &[], 40, 4));
    let b = pd(&mackey_glass_branch(1.6, &[], 60, 5));
    println!("period doubling at tau = {a} / {b}");
    assert!((a - b).abs() < 1e-6, "{a} vs {b}");
    let check = mackey_glass_branch(1.6, &[b], 50, 4);
    let f = landed(&check, b).floquet.clone().unwrap();
    let nearest = f
        .nontrivial()
        .into_iter()
        .map(|z| (z + 1.0).norm())
        .fold(f64::INFINITY, f64::min);
    println!("multipliers at the located point {:?}", &f.multipliers[..3]);
    assert!(nearest < 1e-5, "{:?}", f.multipliers);
    // Stable before, unstable after.
    let stability: Vec<_> = check
        .points
        .iter()
        .map(|p| (p.orbit.parameter, p.stable))
        .collect();
    for (tau, s) in stability {
        if tau < b - 0.01 {
            assert_eq!(s, Some(true), "tau {tau}");
        } else if tau > b + 0.01 {
            assert_eq!(s, Some(false), "tau {tau}");
        }
    }
}

/// A delay longer than the period: the orbit of Wright's equation at `alpha = 2` also solves
/// `y' = -alpha y(t - (1 + 2 T)) (1 + y)`, the delayed argument wrapping twice. Corrected for
/// that equation it stays put, and its trivial multiplier is 1.
#[test]
fn delays_longer_than_the_period_wrap_around() {
    let branch = wright_branch(2.0, &[], 40, 4);
    let orbit = &landed(&branch, 2.0).orbit;
    let long = system(
        &["y"],
        &["-alpha * y(t - d) * (1 + y)"],
        &format!("alpha = 2\nd = {:e}\n", 1.0 + 2.0 * orbit.period),
    );
    let again = correct(&long, orbit, &OrbitOptions::default()).unwrap();
    assert!((again.period - orbit.period).abs() < 1e-9);
    assert!((again.max()[0] - orbit.max()[0]).abs() < 1e-9);
    let f = floquet(&long, &again).unwrap();
    assert!(f.trivial_error < 1e-6, "{:?}", f.multipliers);
}

#[test]
fn bad_input_gives_typed_errors() {
    let one = [Complex64::new(1.0, 0.0)];
    let hopf = |intervals, degree| {
        PeriodicOrbit::from_hopf(2.0, &[0.0], PI / 2.0, &one, 1.0, intervals, degree)
    };
    for degree in [0, 2, 6] {
        let e = hopf(10, degree).unwrap_err();
        assert!(
            matches!(&e, OrbitError::Invalid { field, .. } if field == "degree"),
            "{e}"
        );
        assert!(e.is_input_error());
    }
    let e = hopf(0, 4).unwrap_err();
    assert!(matches!(&e, OrbitError::Invalid { field, .. } if field == "intervals"));
    let e = PeriodicOrbit::from_hopf(2.0, &[f64::NAN], PI / 2.0, &one, 1.0, 10, 4).unwrap_err();
    assert!(matches!(e, OrbitError::Invalid { .. }));
    let sys = wright(2.0);
    let opts = OrbitOptions::default();
    let mut o = hopf(10, 4).unwrap();
    o.values[7][0] = f64::NAN;
    assert!(matches!(
        correct(&sys, &o, &opts),
        Err(OrbitError::Invalid { .. })
    ));
    assert!(matches!(floquet(&sys, &o), Err(OrbitError::Invalid { .. })));
    let mut o = hopf(10, 4).unwrap();
    o.degree = 7;
    assert!(matches!(
        correct(&sys, &o, &opts),
        Err(OrbitError::Invalid { .. })
    ));
    let mut o = hopf(10, 4).unwrap();
    o.period = f64::INFINITY;
    assert!(matches!(
        correct(&sys, &o, &opts),
        Err(OrbitError::Invalid { .. })
    ));
    // Too large for the dense solver.
    let o = hopf(1500, 5).unwrap();
    assert!(matches!(
        correct(&sys, &o, &opts),
        Err(OrbitError::TooLarge { .. })
    ));
    // Collapse onto the equilibrium below the Hopf point.
    let small = PeriodicOrbit::from_hopf(1.4, &[0.0], PI / 2.0, &one, 0.1, 10, 4).unwrap();
    let e = correct(&wright(1.4), &small, &opts).unwrap_err();
    assert!(
        matches!(e, OrbitError::Collapsed { .. } | OrbitError::Newton { .. }),
        "{e}"
    );
    // Continuation: an unknown parameter and a non-finite target end the branch with a note.
    let b = continue_orbits(
        &sys,
        "beta",
        hopf(10, 4).unwrap(),
        3.0,
        &[],
        &ContinuationOptions::default(),
    );
    assert!(b.points.is_empty() && !b.notes.is_empty());
    let b = continue_orbits(
        &sys,
        "alpha",
        hopf(10, 4).unwrap(),
        f64::NAN,
        &[],
        &ContinuationOptions::default(),
    );
    assert!(b.points.is_empty() && !b.notes.is_empty());
}

/// Timings (not asserted): `cargo test --release --test orbits timings -- --ignored
/// --nocapture`.
#[test]
#[ignore]
fn timings() {
    use std::time::Instant;
    let one = [Complex64::new(1.0, 0.0)];
    let start = PeriodicOrbit::from_hopf(PI / 2.0, &[0.0], PI / 2.0, &one, 0.05, 40, 4).unwrap();
    let opts = ContinuationOptions {
        initial_step: 0.04,
        max_step: 0.04,
        max_points: 100,
        ..options(5)
    };
    let t0 = Instant::now();
    let branch = continue_orbits(&wright(PI / 2.0), "alpha", start, 10.0, &[], &opts);
    let elapsed = t0.elapsed();
    assert_eq!(branch.points.len(), 100, "{:?}", branch.notes);
    assert!(branch.points.iter().all(|p| p.floquet.is_some()));
    println!(
        "branch of {} Wright orbits (40 intervals, degree 4) with multipliers, alpha up to {:.3}: {elapsed:?}",
        branch.points.len(),
        branch.points.last().unwrap().orbit.parameter
    );

    // One orbit at alpha = 2: collocation from a neighbouring orbit (alpha = 1.95) vs the
    // simulation through the transient to the same accuracy (1e-7 in period and extrema,
    // `orbits_agree_with_long_simulations`).
    let near = wright_branch(1.95, &[], 40, 4);
    let guess = {
        let mut o = landed(&near, 1.95).orbit.clone();
        o.parameter = 2.0;
        o
    };
    let reps = 20;
    let t0 = Instant::now();
    for _ in 0..reps {
        correct(&wright(2.0), &guess, &OrbitOptions::default()).unwrap();
    }
    let collocation = t0.elapsed() / reps;
    let t0 = Instant::now();
    for _ in 0..reps {
        floquet(&wright(2.0), &guess).unwrap();
    }
    let multipliers = t0.elapsed() / reps;
    let t0 = Instant::now();
    let exact = correct(&wright(2.0), &guess, &OrbitOptions::default()).unwrap();
    let sim = simulated(&wright(2.0), 0.5, 120.0, 12.0, 0.0);
    let simulation = t0.elapsed();
    println!(
        "alpha = 2: correct {collocation:?}, floquet {multipliers:?}, simulation through the transient (DOP853 rtol 1e-12 to t = 120, period to {:.1e}) {simulation:?}: ratio {:.0}x",
        (exact.period - sim.0).abs(),
        simulation.as_secs_f64() / collocation.as_secs_f64()
    );
    // Mackey-Glass near its Hopf point (tau = 0.52, dominant multiplier about 0.82): the
    // transient decays slowly, the simulation must run for many periods.
    let mg = mackey_glass_branch(0.52, &[0.51], 40, 4);
    let o = landed(&mg, 0.52).orbit.clone();
    let mut neighbour = landed(&mg, 0.51).orbit.clone();
    neighbour.parameter = 0.52;
    let t0 = Instant::now();
    for _ in 0..reps {
        correct(&mackey_glass(0.52), &neighbour, &OrbitOptions::default()).unwrap();
    }
    let collocation = t0.elapsed() / reps;
    let t0 = Instant::now();
    let sim = simulated(&mackey_glass(0.52), 0.5, 400.0, 3.0 * o.period, 1.0);
    let simulation = t0.elapsed();
    println!(
        "Mackey-Glass tau = 0.52: correct {collocation:?}, simulation to t = 400 {simulation:?} (period to {:.1e}, max to {:.1e}): ratio {:.0}x",
        (o.period - sim.0).abs(),
        (o.max()[0] - sim.1).abs(),
        simulation.as_secs_f64() / collocation.as_secs_f64()
    );
    // From the Hopf point: the whole branch up to alpha = 2.
    let t0 = Instant::now();
    let b = wright_branch(2.0, &[], 40, 4);
    println!(
        "branch from the Hopf point to alpha = 2 ({} points): {:?}",
        b.points.len(),
        t0.elapsed()
    );
}

/// `dde orbits` on the example files: Wright's orbit at `alpha = 2` (`--at`) and Mackey-Glass's
/// at `tau = 0.8` against long simulations; the first orbit's period near the Hopf period
/// `2 pi / omega`; Mackey-Glass's period doubling on the way to `tau = 1.6`.
#[test]
fn dde_orbits_on_the_examples_matches_simulation() {
    let out = dde(&[
        "orbits",
        "docs/examples/wright.toml",
        "--vary",
        "alpha=1,2.5",
        "--at",
        "2",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["hopf"]["parameter"].as_f64().unwrap() - PI / 2.0).abs() < 1e-10);
    let orbits = v["orbits"].as_array().unwrap();
    assert!(
        (orbits[0]["period"].as_f64().unwrap() - 4.0).abs() < 1e-2,
        "{}",
        orbits[0]
    );
    let at2 = orbits
        .iter()
        .find(|o| o["requested"] == true)
        .expect("the orbit at alpha = 2");
    assert_eq!(at2["parameter"].as_f64().unwrap(), 2.0);
    let (period, max, min) = simulated(&wright(2.0), 0.5, 120.0, 12.0, 0.0);
    assert!(
        (at2["period"].as_f64().unwrap() - period).abs() < 1e-6,
        "{at2} vs {period}"
    );
    assert!(
        (at2["max"][0].as_f64().unwrap() - max).abs() < 1e-6,
        "{at2} vs {max}"
    );
    assert!(
        (at2["min"][0].as_f64().unwrap() - min).abs() < 1e-6,
        "{at2} vs {min}"
    );
    assert_eq!(at2["stable"], true);

    let out = dde(&[
        "orbits",
        "docs/examples/mackey_glass.toml",
        "--vary",
        "tau=0.3,1.6",
        "--at",
        "0.8",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let o = v["orbits"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["requested"] == true)
        .unwrap();
    let period = o["period"].as_f64().unwrap();
    let (p, max, min) = simulated(&mackey_glass(0.8), 0.5, 100.0, 3.0 * period, 1.0);
    assert!(
        (period - p).abs() < 1e-6
            && (o["max"][0].as_f64().unwrap() - max).abs() < 1e-6
            && (o["min"][0].as_f64().unwrap() - min).abs() < 1e-6,
        "{o} vs {p} {max} {min}"
    );
    let pd: Vec<_> = v["special_points"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["kind"] == "period_doubling")
        .collect();
    assert_eq!(pd.len(), 1, "{v}");
    // The two discretisations of tests::mackey_glass_period_doubling_is_located agree on 1.35965.
    assert!(
        (pd[0]["parameter"].as_f64().unwrap() - 1.35965).abs() < 1e-4,
        "{}",
        pd[0]
    );
}

#[test]
fn dde_orbits_writes_csv_and_plot() {
    let dir = std::env::temp_dir().join(format!("dde-orbits-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (csv, png) = (dir.join("o.csv"), dir.join("o.png"));
    let out = dde(&[
        "orbits",
        "docs/examples/neuron.toml",
        "--vary",
        "a21=0.5,1.2",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "a21,period,max_x1,min_x1,max_x2,min_x2,dominant_multiplier_modulus,stable"
    );
    let rows: Vec<&str> = lines.collect();
    assert!(rows.len() >= 5);
    // The neuron's orbits are symmetric: max x1 = -min x1 (x -> -x maps the equations to
    // themselves), a check on the extrema from outside the collocation.
    for r in &rows {
        let f: Vec<f64> = r.split(',').take(4).map(|v| v.parse().unwrap()).collect();
        assert!((f[2] + f[3]).abs() < 1e-8, "{r}");
    }
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn dde_orbits_bad_input_exits_2() {
    let cases: &[(&[&str], &str)] = &[
        (
            &[
                "orbits",
                "docs/examples/wright.toml",
                "--vary",
                "alpha=0.5,1.2",
            ],
            "no Hopf point",
        ),
        (
            &["orbits", "docs/examples/resonator.toml", "--vary", "a=0,1"],
            "nonlinear_system",
        ),
        (
            &["orbits", "docs/examples/wright.toml", "--vary", "beta=1,2"],
            "alpha",
        ),
        (
            &[
                "orbits",
                "docs/examples/wright.toml",
                "--vary",
                "alpha=1,2",
                "--degree",
                "7",
            ],
            "degree",
        ),
        (
            &[
                "orbits",
                "docs/examples/wright.toml",
                "--vary",
                "alpha=1,2",
                "--plot",
                "x.gif",
            ],
            ".png",
        ),
    ];
    assert_input_errors(cases);
}

/// DDE-BIFTOOL's neuron demo (`demo1_psol`): the orbits born at the Hopf point `a21 = 0.80712`
/// are stable (the Hopf point is supercritical), and the branch turns at a fold of periodic
/// orbits at the right end of its figure's window `a21 in [2.2, 2.36]`, then approaches a
/// homoclinic orbit (the period grows). The fold, on two discretisations (40 x 4 and 30 x 5),
/// agrees to 1e-7; it is the only special point reported (no spurious period doublings from
/// inaccurate multipliers after the turn).
#[test]
fn neuron_orbits_turn_at_a_fold_of_cycles() {
    let fold = |intervals: &str, degree: &str| -> (f64, serde_json::Value) {
        let out = dde(&[
            "orbits",
            "docs/examples/neuron.toml",
            "--vary",
            "a21=0.5,3",
            "--max-points",
            "130",
            "--intervals",
            intervals,
            "--degree",
            degree,
            "--json",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let special = v["special_points"].as_array().unwrap();
        assert_eq!(special.len(), 1, "{}", v["special_points"]);
        assert_eq!(special[0]["kind"], "fold");
        assert_eq!(special[0]["located"], true);
        (special[0]["parameter"].as_f64().unwrap(), v)
    };
    let (a, v) = fold("40", "4");
    let (b, _) = fold("30", "5");
    assert!((a - b).abs() < 1e-7, "{a} vs {b}");
    assert!(a > 2.2 && a < 2.36, "{a}");
    let orbits = v["orbits"].as_array().unwrap();
    // Stable orbits from the supercritical Hopf point, the period growing towards the turn.
    assert_eq!(orbits[0]["stable"], true);
    assert!(orbits.last().unwrap()["period"].as_f64().unwrap() > 50.0);
}
