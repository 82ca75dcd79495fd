//! The Fig. 3 sweep: 541 points in `wbar in [0.3, 3]` for the classical (l = 2) and the extended
//! (alpha = 1, l = 2) DR, i.e. 1082 certified rightmost roots, against the numpy/scipy peer
//! `benches/peers/peer_sweep.py` (Chebyshev collocation N = 40, LAPACK eigenvalues, uncertified).
//!
//! Benchmarks:
//! - `sweep/points_warm`: the 1082 certified abscissae, chunks warm-started (the default);
//! - `sweep/points_cold`: the same with every point started from collocation;
//! - `sweep/full`: points plus the stable-interval ends (Brent to 1e-10, both methods on both
//!   sides of every end).
//!
//! Run: `cargo bench --bench sweep`, then `.venv/bin/python benches/peers/peer_sweep.py` (set-up: benches/peers/README.md).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use torsional_dr::sweep::{sweep_with_options, SweepOptions};
use torsional_dr::{Parameters, Variant};

fn both(options: &SweepOptions) -> usize {
    let p = Parameters::TABLE_1;
    [Variant::Classical, Variant::Extended]
        .into_iter()
        .map(|v| {
            let s = sweep_with_options(&p, v, 1.0, 2, 0.3, 3.0, 541, options).unwrap();
            assert!(s.points.iter().all(|q| q.certified));
            s.points.len()
        })
        .sum()
}

fn bench(c: &mut Criterion) {
    let points_only = SweepOptions {
        refine: false,
        ..SweepOptions::default()
    };
    assert_eq!(both(&points_only), 1082);
    let mut g = c.benchmark_group("sweep");
    g.sample_size(30);
    g.bench_function("points_warm", |b| b.iter(|| black_box(both(&points_only))));
    g.bench_function("points_cold", |b| {
        b.iter(|| {
            black_box(both(&SweepOptions {
                warm_start: false,
                ..points_only
            }))
        })
    });
    g.bench_function("full", |b| {
        b.iter(|| black_box(both(&SweepOptions::default())))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
