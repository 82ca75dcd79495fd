//! Large systems: the torsional chain carrying the extended delayed resonator
//! (`spectral::testing::torsional_chain`, `ChainParameters::example()`), `m = 2 .. 2048`
//! inertias, `n = 2 m + 2` states, the family that `benches/peers/peer_sparse_rightmost.py`
//! times with scipy.
//!
//! - `dense_rightmost/m<m>`: the certified rightmost root through the dense path,
//!   `Problem::from_system(sys.to_dense())`, for the `m` with `n <= 64`.
//! - `sparse_rightmost/m<m>`: the certified rightmost root through the sparse path
//!   (`sparse_rightmost_case`: timed once for every `m`, sampled by criterion for small ones).
//! - `simulate_dense/m<m>`: 2 s of the method of steps (DP5, `rtol = 1e-6`, `atol = 1e-8`) from
//!   rest, forced by `sin(20 t)` N m on the free-end inertia, with the dense right-hand side
//!   (`n^2` multiply-adds per evaluation), for `n <= 258`; the sparse right-hand side is for
//!   the integrators' sparse variant.
//!
//! Before timing, each size's dimension, number of stored entries and (where the dense path
//! runs) certified rightmost root are printed. Criterion runs 10 samples per case.
//!
//! Run: `cargo bench --bench large`.

use std::hint::black_box;
use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion};
use integrators::{History, IntegratorOptions, Output};
use spectral::roots::Problem;
use spectral::testing::{torsional_chain, ChainParameters};
use spectral::SparseDelaySystem;
use torsional_dr::simulation::{simulate, Forcing, LinearDde};

const SIZES: [usize; 6] = [2, 8, 32, 128, 512, 2048];
/// The sparse certified rightmost runs (once, printed) up to this `m`; criterion samples it up to
/// the next.
const SPARSE_ROOTS_MAX_M: usize = 2048;
const SPARSE_ROOTS_SAMPLED_MAX_M: usize = 32;
/// The dense certified rightmost runs for `n = 2 m + 2` up to this.
const DENSE_ROOTS_MAX_DIM: usize = 64;
/// The dense simulation runs for `n` up to this (`m = 128`).
const DENSE_SIMULATION_MAX_DIM: usize = 258;
const T_END: f64 = 2.0;

fn chain(m: usize) -> SparseDelaySystem {
    torsional_chain(m, &ChainParameters::example())
}

fn simulation_options() -> IntegratorOptions {
    IntegratorOptions {
        rtol: 1e-6,
        atol: 1e-8,
        output: Output::Every(usize::MAX),
        ..Default::default()
    }
}

fn forced(sys: &SparseDelaySystem) -> LinearDde {
    let p = ChainParameters::example();
    let mut b = vec![0.0; sys.dim()];
    b[3] = 1.0 / p.j; // th_1', the free-end inertia
    LinearDde::new(
        &sys.to_dense(),
        Some(Forcing {
            b,
            amplitude: 1.0,
            omega: ChainParameters::EXAMPLE_OMEGA,
        }),
    )
    .expect("a valid forcing")
}

/// The certified rightmost root through the sparse path (`Problem::from_sparse_system`): one
/// timed run printed for every `m` up to `SPARSE_ROOTS_MAX_M`, criterion samples for small `m`.
fn sparse_rightmost_case(g: &mut BenchmarkGroup<'_, WallTime>, m: usize, sys: &SparseDelaySystem) {
    if m > SPARSE_ROOTS_MAX_M {
        return;
    }
    let problem = Problem::from_sparse_system(sys.clone()).expect("a sparse problem");
    let start = std::time::Instant::now();
    let r = spectral::rightmost_root(&problem).expect("the sparse rightmost");
    println!(
        "  sparse rightmost {:?} +- {:.1e}, certified {}, stable {:?}, {} evaluations, {} shifts, \
         {:.3} s (one run)",
        r.rightmost.as_ref().map(|x| x.value),
        r.abscissa_error,
        r.certified,
        r.stable,
        r.stats.evaluations,
        r.stats.krylov_shifts,
        start.elapsed().as_secs_f64()
    );
    if m <= SPARSE_ROOTS_SAMPLED_MAX_M {
        g.bench_function(format!("sparse_rightmost/m{m}"), |b| {
            b.iter(|| spectral::rightmost_root(black_box(&problem)).unwrap())
        });
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("large");
    g.sample_size(10);
    g.warm_up_time(Duration::from_millis(500));
    g.measurement_time(Duration::from_secs(3));
    for m in SIZES {
        let sys = chain(m);
        let n = sys.dim();
        println!("m = {m}: n = {n}, {} stored entries", sys.nnz());

        if n <= DENSE_ROOTS_MAX_DIM {
            let problem = Problem::from_system(sys.to_dense());
            let r = spectral::rightmost_root(&problem).expect("the dense rightmost");
            println!(
                "  dense rightmost {:?}, certified {}, stable {:?}",
                r.rightmost.as_ref().map(|x| x.value),
                r.certified,
                r.stable
            );
            g.bench_function(format!("dense_rightmost/m{m}"), |b| {
                b.iter(|| spectral::rightmost_root(black_box(&problem)).unwrap())
            });
        }

        sparse_rightmost_case(&mut g, m, &sys);

        if n <= DENSE_SIMULATION_MAX_DIM {
            let dde = forced(&sys);
            let history = History::Constant(vec![0.0; n]);
            let o = simulation_options();
            let tr = simulate(&dde, "method-of-steps", &history, T_END, &o).expect("simulates");
            let x = tr.final_state();
            println!(
                "  simulate {T_END} s: {} steps, th_1(T) = {:.6e}",
                tr.counts().steps,
                x[2]
            );
            g.bench_function(format!("simulate_dense/m{m}"), |b| {
                b.iter(|| {
                    simulate(black_box(&dde), "method-of-steps", &history, T_END, &o).unwrap()
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
