//! Stability charts with traced boundaries (`dde chart`'s computation), against the numpy/scipy
//! peer `benches/peers/peer_chart.py` (Chebyshev collocation N = 40 and the rightmost
//! eigenvalue per grid point, uncertified, no boundaries):
//! - `chart/oscillator`: `x'' + 0.1 x' + x = -k x(t - tau)` over `(tau, k)` in
//!   `[0.1, 20] x [0.01, 1]`;
//! - `chart/extended_dr`: the extended DR (l = 2) over `(wbar, alpha)` in `[0.3, 3] x [0, 2]`.
//!
//! The grid is `CHART_N x CHART_N` (default 200). Run: `cargo bench --bench chart`, then
//! `.venv/bin/python benches/peers/peer_chart.py N` (set-up: benches/peers/README.md).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use spectral::roots::Problem;
use spectral::QuasiPolynomial;
use torsional_dr::study::boundary::TraceOptions;
use torsional_dr::study::chart::{chart, Axis};
use torsional_dr::study::sweep::SweepOptions;
use torsional_dr::sweep::problem_at;
use torsional_dr::{Error, Parameters, Variant};

fn n() -> usize {
    std::env::var("CHART_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200)
}

fn axis(name: &str, min: f64, max: f64) -> Axis {
    Axis {
        name: name.into(),
        min,
        max,
        points: n(),
    }
}

/// As `dde chart`: each row warm-started along itself.
fn options() -> SweepOptions {
    SweepOptions {
        chunk_size: n(),
        refine: false,
        ..SweepOptions::default()
    }
}

fn oscillator(tau: f64, k: f64) -> Result<Option<Problem>, Error> {
    let q = QuasiPolynomial::new(vec![0.0, tau], vec![vec![1.0, 0.1, 1.0], vec![k]])?;
    Ok(Some(Problem::from_quasi_polynomial(q)))
}

fn extended(wbar: f64, alpha: f64) -> Result<Option<Problem>, Error> {
    Ok(problem_at(&Parameters::TABLE_1, Variant::Extended, alpha, 2, wbar)?.ok())
}

fn run(f: &(dyn Fn(f64, f64) -> Result<Option<Problem>, Error> + Sync), x: Axis, y: Axis) -> usize {
    let c = chart(&f, x, y, &options(), &TraceOptions::default(), &|_| {}).unwrap();
    assert!(!c.boundaries.is_empty());
    c.boundaries.iter().map(|b| b.points.len()).sum()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("chart");
    g.sample_size(10);
    g.bench_function("oscillator", |b| {
        b.iter(|| {
            black_box(run(
                &oscillator,
                axis("tau", 0.1, 20.0),
                axis("k", 0.01, 1.0),
            ))
        })
    });
    g.bench_function("extended_dr", |b| {
        b.iter(|| {
            black_box(run(
                &extended,
                axis("wbar", 0.3, 3.0),
                axis("alpha", 0.0, 2.0),
            ))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
