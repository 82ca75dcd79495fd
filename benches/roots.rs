//! Root finders on the paper's coupled system, the cases that `benches/peers/peer_qpmr.py` and
//! `peer_sweep.py` time: classical and extended DR (`alpha = 1`, `l = 2`) at
//! `wbar = 0.5, 1, 2.67`.
//!
//! - `qpmr/<case>`: every root in `[-200, 20] x [0, 3000]`, certified by the argument principle.
//! - `rightmost/<case>`: the certified rightmost root (accurate to ~1e-15), cold start.
//! - `rightmost_warm/<case>`: the same from the previous sweep point's roots (a sweep's cost).
//! - `collocation_n40/<case>`: the eigenvalues of the N = 40 collocation alone (164 x 164), the
//!   work that the numpy peer does per point, for the same-language comparison.
//!
//! Before timing, each case's QPmR roots are printed with their count and certificate. With
//! `PEER_QPMR_JSON=FILE` (the output of `peer_qpmr.py`), the largest distance between the peer's
//! roots and ours is printed too.
//!
//! Run: `cargo bench --bench roots`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use num_complex::Complex64;
use spectral::collocation::generator_eigenvalues;
use spectral::roots::{
    rightmost, rightmost_with_guesses, Problem, Qpmr, Region, RightmostOptions, RootFinder,
};
use torsional_dr::coupled::CoupledSystem;
use torsional_dr::tuning::{tune, Variant};
use torsional_dr::Parameters;

fn cases() -> Vec<(String, Problem)> {
    let p = Parameters::TABLE_1;
    let mut out = Vec::new();
    for variant in [Variant::Classical, Variant::Extended] {
        for wbar in [0.5, 1.0, 2.67] {
            let t = tune(&p, variant, wbar * p.natural_frequency(), 1.0, 2).unwrap();
            let sys = CoupledSystem::new(p, t).linear_system();
            // Named as peer_qpmr.py names its cases (Python prints 1.0, not 1).
            out.push((format!("{variant}:{wbar:?}"), Problem::from_system(sys)));
        }
    }
    out
}

fn peer_roots() -> Option<serde_json::Value> {
    let path = std::env::var("PEER_QPMR_JSON").ok()?;
    let text = std::fs::read_to_string(path).ok()?;
    serde_json::from_str(&text).ok()
}

fn bench(c: &mut Criterion) {
    let region = Region::new(-200.0, 20.0, 0.0, 3000.0).unwrap();
    let finder = Qpmr::default();
    let peers = peer_roots();
    for (name, problem) in cases() {
        let r = finder.find(&problem, &region).unwrap();
        let mut line = format!(
            "{name}: {} roots, count {:?}, certified {}, {} evaluations ({} grid points, {} Newton iterations)",
            r.roots.len(),
            r.count,
            r.certified,
            r.stats.evaluations,
            r.stats.grid_points,
            r.stats.newton_iterations
        );
        if let Some(peer) = peers.as_ref().and_then(|v| v.get(&name)) {
            let theirs: Vec<Complex64> = peer[1]
                .as_array()
                .unwrap()
                .iter()
                .map(|z| Complex64::new(z[0].as_f64().unwrap(), z[1].as_f64().unwrap()))
                .collect();
            let worst = theirs
                .iter()
                .map(|z| {
                    r.roots
                        .iter()
                        .map(|o| (o.value - z).norm() / z.norm().max(1.0))
                        .fold(f64::INFINITY, f64::min)
                })
                .fold(0.0, f64::max);
            line += &format!(
                "; peer: {} roots in {:.3} ms, largest relative distance to ours {worst:.1e}",
                theirs.len(),
                peer[0].as_f64().unwrap() * 1e3
            );
        }
        println!("{line}");
    }
    // The unit of work every method pays: one evaluation of h(s) = det M(s) (with h'(s)).
    let mut g = c.benchmark_group("evaluation");
    let (_, problem) = &cases()[0];
    let q = problem
        .quasi_polynomial()
        .expect("the expansion of a 4-state system")
        .clone();
    let s0 = Complex64::new(-1.0, 95.0);
    g.bench_function("h", |b| b.iter(|| q.eval(black_box(s0))));
    g.bench_function("h_and_derivative", |b| {
        b.iter(|| q.eval_with_derivative(black_box(s0)))
    });
    g.finish();
    let mut g = c.benchmark_group("qpmr");
    for (name, problem) in cases() {
        g.bench_function(&name, |b| {
            b.iter(|| finder.find(black_box(&problem), &region).unwrap())
        });
    }
    g.finish();
    let options = RightmostOptions::default();
    let mut g = c.benchmark_group("rightmost");
    for (name, problem) in cases() {
        let r = rightmost(&problem, &options).unwrap();
        assert!(r.certified, "{name}");
        g.bench_function(&name, |b| {
            b.iter(|| rightmost(black_box(&problem), &options).unwrap())
        });
    }
    g.finish();
    let mut g = c.benchmark_group("rightmost_warm");
    let p = Parameters::TABLE_1;
    for variant in [Variant::Classical, Variant::Extended] {
        for wbar in [0.5, 1.0, 2.67] {
            // The previous point of a 541-point sweep over [0.3, 3] is 0.005 to the left.
            let at = |w: f64| {
                let t = tune(&p, variant, w * p.natural_frequency(), 1.0, 2).unwrap();
                Problem::from_system(CoupledSystem::new(p, t).linear_system())
            };
            let previous = rightmost(&at(wbar - 0.005), &options).unwrap();
            let guesses: Vec<Complex64> = previous.located.iter().map(|r| r.value).collect();
            let problem = at(wbar);
            let r = rightmost_with_guesses(&problem, &guesses, &options).unwrap();
            assert!(r.certified);
            g.bench_function(format!("{variant}:{wbar:?}"), |b| {
                b.iter(|| rightmost_with_guesses(black_box(&problem), &guesses, &options).unwrap())
            });
        }
    }
    g.finish();
    let mut g = c.benchmark_group("collocation_n40");
    for (name, problem) in cases() {
        let sys = problem.system().unwrap().clone();
        g.bench_function(&name, |b| {
            b.iter(|| generator_eigenvalues(black_box(&sys), 40).unwrap())
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = bench
}
criterion_main!(benches);
