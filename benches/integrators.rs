//! Integrators on the JiTCDDE problem of `benches/peers/README.md`: the paper's coupled system at
//! `wbar = 1`, extended DR (`alpha = 1`, `l = 2`), `F = 1 Nm` at `w = w_n`, zero history, `[0, 2]` s.
//!
//! Before timing, each method's cheapest setting reaching an error `<= 1e-9` (per component,
//! relative to the component's maximum over `[0, 2]`) against the reference final state is
//! selected from a fixed ladder and printed with its error and counts. Then: same-run medians of
//! interleaved repetitions of every method at its setting (ms per run, ns per step, ratio to four
//! right-hand side evaluations), and criterion on the method of steps (DP5 and DOP853) at its
//! `rtol`, RK4-Hermite at its `h`, and four right-hand side evaluations.
//!
//! Run: `cargo bench --bench integrators`.

use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Instant;

use criterion::{criterion_group, criterion_main, Criterion};
use integrators::{DdeSystem, History, IntegratorOptions, Output};
use nalgebra::DMatrix;
use spectral::{DelayedTerm, LinearDelaySystem};
use torsional_dr::reference::ReferenceState;
use torsional_dr::simulation::{simulate, Forcing, LinearDde};

const KA: f64 = 320.0;
const BA: f64 = 0.01;
const JA: f64 = 0.009;
const K1: f64 = 6420.0;
const B1: f64 = 90.0;
const J1: f64 = 0.045;
const TARGET: f64 = 1e-9;

fn problem() -> (LinearDde, f64) {
    let w = (KA / JA).sqrt();
    let (gp, gv, tau) = (KA - JA * w * w, BA, 2.0 * PI / w);
    #[rustfmt::skip]
    let a0 = DMatrix::from_row_slice(4, 4, &[
        0.0, 1.0, 0.0, 0.0,
        -(KA - gp) / JA, -BA / JA, KA / JA, BA / JA,
        0.0, 0.0, 0.0, 1.0,
        (KA - gp) / J1, BA / J1, -(KA + K1) / J1, -(BA + B1) / J1,
    ]);
    let mut a1 = DMatrix::zeros(4, 4);
    a1[(1, 1)] = gv / JA;
    a1[(3, 1)] = -gv / J1;
    let sys = LinearDelaySystem::new(a0, vec![DelayedTerm { tau, matrix: a1 }]).unwrap();
    let forcing = Forcing {
        b: vec![0.0, 0.0, 0.0, 1.0 / J1],
        amplitude: 1.0,
        omega: w,
    };
    (LinearDde::new(&sys, Some(forcing)).unwrap(), tau)
}

/// The error against the reference final state of `docs/data/jitcdde_reference.csv`.
fn error(x: &[f64]) -> f64 {
    ReferenceState::jitcdde()
        .expect("docs/data/jitcdde_reference.csv is shipped intact")
        .error(x)
}

fn final_only() -> Output {
    Output::Every(usize::MAX)
}

fn mos_options(rtol: f64) -> IntegratorOptions {
    IntegratorOptions {
        rtol,
        atol: rtol * 1e-2,
        output: final_only(),
        ..Default::default()
    }
}

fn rk4_options(tau: f64, m: usize) -> IntegratorOptions {
    IntegratorOptions {
        dt: tau / m as f64,
        output: final_only(),
        ..Default::default()
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Interleaved repetitions of every setting and of a batch of four right-hand side evaluations,
/// so that the medians share the machine's state; prints ms per run, ns per accepted step and the
/// ratio of an RK4 step to four evaluations.
fn same_run_medians(
    dde: &LinearDde,
    history: &History,
    tau: f64,
    runs: &[(&str, IntegratorOptions)],
) {
    const REPS: usize = 41;
    const BATCH: usize = 20_000;
    let mut times = vec![Vec::with_capacity(REPS); runs.len()];
    let mut four_rhs = Vec::with_capacity(REPS);
    let mut counts = vec![None; runs.len()];
    let x = [0.1, -0.2, 0.3, 0.4];
    let xd = [-0.5, 0.6, 0.7, -0.8];
    let mut dx = [0.0; 4];
    for _ in 0..REPS {
        for (i, (method, o)) in runs.iter().enumerate() {
            let start = Instant::now();
            let tr = simulate(black_box(dde), method, history, 2.0, o).unwrap();
            times[i].push(start.elapsed().as_secs_f64());
            counts[i] = Some((tr.counts(), error(tr.final_state())));
        }
        // Four evaluations at times spread over [0, 2] s, as in a run (the sine's argument
        // reduction depends on it).
        let start = Instant::now();
        for b in 0..BATCH {
            let t0 = 2.0 * b as f64 / BATCH as f64;
            for s in 0..4 {
                let t = t0 + 0.25 * tau * s as f64 / 1200.0;
                dde.rhs(black_box(t), black_box(&x), &[black_box(&xd[..])], &mut dx);
                black_box(&dx);
            }
        }
        four_rhs.push(start.elapsed().as_secs_f64() / BATCH as f64);
    }
    let rhs4 = median(&mut four_rhs);
    println!("same-run medians over {REPS} interleaved repetitions:");
    println!("  four rhs evaluations: {:.1} ns", rhs4 * 1e9);
    for (i, (method, _)) in runs.iter().enumerate() {
        let t = median(&mut times[i]);
        let (c, e) = counts[i].unwrap();
        let per_step = t / (c.steps + c.rejected_steps) as f64;
        println!(
            "  {method}: {:.3} ms, error {e:.3e}, {} steps (+{} rejected), {} rhs, {:.0} ns/step = {:.2} x four rhs, {:.1} ns/rhs-evaluation incl. overhead",
            t * 1e3,
            c.steps,
            c.rejected_steps,
            c.rhs_evaluations,
            per_step * 1e9,
            per_step / rhs4,
            t / c.rhs_evaluations as f64 * 1e9,
        );
    }
}

fn bench(c: &mut Criterion) {
    let (dde, tau) = problem();
    let history = History::constant(vec![0.0; 4]);

    let ladder = [
        1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 3e-9, 1e-9, 3e-10, 1e-10, 3e-11, 1e-11, 3e-12,
    ];
    let pick = |method: &str| {
        ladder
            .into_iter()
            .find(|&r| {
                let tr = simulate(&dde, method, &history, 2.0, &mos_options(r)).unwrap();
                let e = error(tr.final_state());
                println!(
                    "{method} rtol {r:e} (atol rtol/100): error {e:.3e}, {:?}",
                    tr.counts()
                );
                e <= TARGET
            })
            .expect("no rtol of the ladder reaches the target")
    };
    let rtol = pick("method-of-steps");
    let rtol853 = pick("method-of-steps-dop853");
    let m = [200usize, 300, 400, 500, 600, 700, 800, 1000, 1200, 1500]
        .into_iter()
        .find(|&m| {
            let tr = simulate(&dde, "rk4-hermite", &history, 2.0, &rk4_options(tau, m)).unwrap();
            let e = error(tr.final_state());
            println!(
                "rk4-hermite h = tau/{m} = {:.4e}: error {e:.3e}, {:?}",
                tau / m as f64,
                tr.counts()
            );
            e <= TARGET
        })
        .expect("no step of the ladder reaches the target");

    same_run_medians(
        &dde,
        &history,
        tau,
        &[
            ("method-of-steps", mos_options(rtol)),
            ("method-of-steps-dop853", mos_options(rtol853)),
            ("rk4-hermite", rk4_options(tau, m)),
        ],
    );

    let mut g = c.benchmark_group("jitcdde-problem");
    g.sample_size(20);
    g.bench_function(format!("method-of-steps rtol={rtol:e}"), |b| {
        let o = mos_options(rtol);
        b.iter(|| simulate(black_box(&dde), "method-of-steps", &history, 2.0, &o).unwrap())
    });
    g.bench_function(format!("method-of-steps-dop853 rtol={rtol853:e}"), |b| {
        let o = mos_options(rtol853);
        b.iter(|| simulate(black_box(&dde), "method-of-steps-dop853", &history, 2.0, &o).unwrap())
    });
    g.bench_function(format!("rk4-hermite h=tau/{m}"), |b| {
        let o = rk4_options(tau, m);
        b.iter(|| simulate(black_box(&dde), "rk4-hermite", &history, 2.0, &o).unwrap())
    });
    g.finish();

    // Per-step cost of RK4-Hermite against four rhs evaluations (steps = 2 s / h).
    let steps = (2.0 / (tau / m as f64)).ceil();
    println!("rk4-hermite steps per run: {steps}");
    let mut g = c.benchmark_group("rk4-step-cost");
    g.bench_function("four rhs evaluations", |b| {
        let x = [0.1, -0.2, 0.3, 0.4];
        let xd = [-0.5, 0.6, 0.7, -0.8];
        let mut dx = [0.0; 4];
        let mut t = 0.0;
        b.iter(|| {
            for _ in 0..4 {
                t += 1e-5;
                dde.rhs(black_box(t), black_box(&x), &[black_box(&xd[..])], &mut dx);
                black_box(&dx);
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
