//! Dense systems with several incommensurate delays (`spectral::testing::planted_dense_system`,
//! roots known by Lambert W), the family that `benches/peers/peer_dense_rightmost.py` times with
//! numpy's collocation (docs/performance.md, "Dense systems with several delays"):
//!
//! - `dense_planted/rightmost/n<n>_k<k>`: the certified rightmost root by `det M(s)` by LU
//!   (`Problem::from_system_determinant`), `n = 16, 32` states, `k = 2, 3` delays
//!   (`1, 2` and `1, 1.7, 2.9`), seed 1 (the files of `examples/planted_dense_problem.rs`);
//! - `dense_planted/region/n32_k2`: every root of `[-2, 1] x [0, 20]` (57 roots), `auto`, with
//!   the couplings scaled by 0.25 (`planted_dense_system_coupled`: with the default ones the
//!   region does not certify, docs/performance.md).
//!
//! Before timing, each case's certified abscissa is checked against the planted value.
//! Criterion runs 10 samples per case. Run: `cargo bench --bench dense`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use spectral::roots::{finder_by_name, rightmost, Problem, Region, RightmostOptions};
use spectral::testing::{planted_dense_system, planted_dense_system_coupled};

const CASES: [(usize, &[f64]); 4] = [
    (16, &[1.0, 2.0]),
    (32, &[1.0, 2.0]),
    (16, &[1.0, 1.7, 2.9]),
    (32, &[1.0, 1.7, 2.9]),
];

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("dense_planted");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    for (n, delays) in CASES {
        let p = planted_dense_system(n, delays, 1);
        let problem = Problem::from_system_determinant(p.system.clone());
        let r = rightmost(&problem, &RightmostOptions::default()).expect("a rightmost root");
        assert!(r.certified && (r.abscissa - p.rightmost.re).abs() <= r.abscissa_error + 1e-12);
        println!(
            "n = {n}, delays {delays:?}: abscissa {} (planted {}), {} evaluations",
            r.abscissa, p.rightmost.re, r.stats.evaluations
        );
        group.bench_function(format!("rightmost/n{n}_k{}", delays.len()), |b| {
            b.iter(|| rightmost(black_box(&problem), &RightmostOptions::default()).unwrap())
        });
    }
    let p = planted_dense_system_coupled(32, &[1.0, 2.0], 1, 0.25);
    let problem = Problem::from_system_determinant(p.system.clone());
    let region = Region::new(-2.0, 1.0, 0.0, 20.0).expect("a region");
    let auto = finder_by_name("auto").expect("auto");
    let r = auto.find(&problem, &region).expect("roots");
    assert!(r.certified, "{:?}", r.notes);
    println!(
        "n = 32, [-2, 1] x [0, 20]: {} roots, certified",
        r.roots.len()
    );
    group.bench_function("region/n32_k2", |b| {
        b.iter(|| auto.find(black_box(&problem), &region).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
