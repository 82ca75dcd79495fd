//! Bifurcation analysis (`torsional_dr::bifurcation`) on Wright's equation
//! `y' = -alpha y(t - 1) (1 + y)`:
//!
//! - `bifurcation/equilibria/wright`: the equilibrium branch for `alpha` in `[1, 2.5]` with the
//!   certified stability of every point, its Hopf point and the first Lyapunov coefficient;
//! - `bifurcation/orbits/wright_100`: a branch of 100 periodic orbits from the Hopf point
//!   (40 intervals of degree 4) with their Floquet multipliers (the target: under 5 s);
//! - `bifurcation/orbit/correct` against `bifurcation/orbit/simulate`: one orbit at
//!   `alpha = 2` by collocation from its neighbour at `alpha = 1.95`, and the same orbit's period
//!   by simulating through the transient with DOP853 (rtol 1e-12, to `t = 120`, where the
//!   period is accurate to 1e-8).
//!
//! Before timing, the Hopf point is checked against `pi/2`. Run: `cargo bench --bench
//! bifurcation`.

use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use integrators::{History, MethodOfStepsDop853, MethodOfStepsOptions};
use torsional_dr::bifurcation::orbit::{
    continue_orbits, correct, ContinuationOptions as OrbitContinuation, OrbitOptions, PeriodicOrbit,
};
use torsional_dr::bifurcation::{continue_equilibria, ContinuationOptions, SpecialKind};
use torsional_dr::expr::{Definition, Parameters};
use torsional_dr::nonlinear::NonlinearSystem;

fn wright(alpha: f64) -> NonlinearSystem {
    NonlinearSystem::new(
        vec!["y".into()],
        vec!["-alpha * y(t - 1) * (1 + y)".into()],
        Parameters::from_definitions(vec![("alpha".into(), Definition::Number(alpha))])
            .expect("parameters"),
    )
    .expect("Wright's equation")
}

fn bench(c: &mut Criterion) {
    let system = wright(1.0);
    let options = ContinuationOptions::default();
    let eq = continue_equilibria(&system, "alpha", &[0.0], 1.0, 2.5, &options).expect("branch");
    let hopf = eq
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::Hopf)
        .expect("a Hopf point")
        .clone();
    assert!((hopf.parameter - PI / 2.0).abs() < 1e-10);
    let start = PeriodicOrbit::from_hopf(
        hopf.parameter,
        &hopf.state,
        hopf.omega.unwrap(),
        &hopf.eigenvector,
        1e-2,
        40,
        4,
    )
    .expect("a start orbit");
    let hundred = OrbitContinuation {
        max_points: 100,
        ..OrbitContinuation::default()
    };
    let branch = continue_orbits(&system, "alpha", start.clone(), 10.0, &[], &hundred);
    assert_eq!(branch.points.len(), 100, "{:?}", branch.notes);
    let at = |p: f64| {
        continue_orbits(
            &system,
            "alpha",
            start.clone(),
            p,
            &[],
            &OrbitContinuation::default(),
        )
        .points
        .last()
        .expect("an orbit")
        .orbit
        .clone()
    };
    let (near, target) = (at(1.95), wright(2.0));
    let mut guess = near.clone();
    guess.parameter = 2.0;

    let mut group = c.benchmark_group("bifurcation");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    group.bench_function("equilibria/wright", |b| {
        b.iter(|| continue_equilibria(black_box(&system), "alpha", &[0.0], 1.0, 2.5, &options))
    });
    group.bench_function("orbits/wright_100", |b| {
        b.iter(|| {
            continue_orbits(
                &system,
                "alpha",
                black_box(start.clone()),
                10.0,
                &[],
                &hundred,
            )
        })
    });
    group.bench_function("orbit/correct", |b| {
        b.iter(|| correct(&target, black_box(&guess), &OrbitOptions::default()))
    });
    let sim_options = MethodOfStepsOptions::with_tolerances(1e-12, 1e-14);
    group.bench_function("orbit/simulate", |b| {
        b.iter(|| {
            MethodOfStepsDop853::default()
                .solve(
                    &target,
                    &History::constant(vec![0.5]),
                    0.0,
                    120.0,
                    black_box(&sim_options),
                )
                .expect("a trajectory")
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
