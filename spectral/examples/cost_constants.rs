//! Measures the per-unit costs of `auto`'s estimate (`spectral/src/roots/auto.rs`): dense real
//! and complex (shifted) collocation eigenvalues per `size^3`, and a whole QPmR run per point of
//! its first grid; then times spectral, QPmR and auto on the 8-delay benchmark of Vyhlidal &
//! Zitek (2009) over `[-4.5, 2.5] x [0, 50]`. Medians of `RUNS` (default 5) runs.
//!
//! `cargo run --release -p dde-spectral --example cost_constants`
use std::time::Instant;

use spectral::collocation::shifted_generator_eigenvalues;
use spectral::roots::auto::{CostEstimate, EIG_COMPLEX_NS, EIG_REAL_NS, QPMR_NS_PER_POINT};
use spectral::roots::{AutoFinder, Qpmr, SpectralFinder};
use spectral::{Complex64, Problem, QuasiPolynomial, Region, RootFinder};

fn benchmark() -> QuasiPolynomial {
    QuasiPolynomial::new(
        vec![0.0, 4.61, 8.52, 10.33, 13.32, 18.52, 19.9, 23.35, 24.99],
        vec![
            vec![0.0, -1.8, 0.001, 0.0, 0.0, -12.8, 0.0, 1.7, 0.2],
            vec![29.1],
            vec![0.0, 6.7, 0.0, 0.0, 0.0, -1.1, 0.0, 1.0],
            vec![0.0, 19.3, 2.1, 0.0, -8.7],
            vec![7.2, -1.4, 0.0, 0.0, 0.1, 0.0, 0.8],
            vec![0.0, 25.2, 0.0, -0.9, 0.2, 0.15],
            vec![0.0, 0.0, 0.0, 0.5],
            vec![1.5, -0.1, 0.04, 0.03],
            vec![51.7],
        ],
    )
    .unwrap()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut last = None;
    let times = (0..runs)
        .map(|_| {
            let t = Instant::now();
            last = Some(std::hint::black_box(f()));
            t.elapsed().as_secs_f64()
        })
        .collect();
    (median(times), last.unwrap())
}

fn main() {
    let runs: usize = std::env::var("RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5);
    let problem = Problem::from_quasi_polynomial(benchmark());
    let system = problem.system().unwrap().clone();
    let n = system.dim();
    for nodes in [25, 50, 75, 100] {
        let size = (n * (nodes + 1)) as f64;
        let (real, _) = time(runs, || {
            shifted_generator_eigenvalues(&system, nodes, Complex64::new(0.0, 0.0)).unwrap()
        });
        let (cplx, _) = time(runs, || {
            shifted_generator_eigenvalues(&system, nodes, Complex64::new(-1.0, 20.0)).unwrap()
        });
        println!(
            "size {size:4}: real {:8.2} ms = {:.3} ns/size^3, complex {:8.2} ms = {:.3} ns/size^3",
            real * 1e3,
            real / size.powi(3) * 1e9,
            cplx * 1e3,
            cplx / size.powi(3) * 1e9
        );
    }
    println!("(auto uses real {EIG_REAL_NS} and complex {EIG_COMPLEX_NS} ns/size^3)");

    let s_plus_exp = Problem::from_quasi_polynomial(
        QuasiPolynomial::new(vec![0.0, 1.0], vec![vec![0.0, 1.0], vec![1.0]]).unwrap(),
    );
    let cases = [
        (
            "benchmark",
            &problem,
            Region::new(-4.5, 2.5, 0.0, 50.0).unwrap(),
        ),
        (
            "s + e^-s",
            &s_plus_exp,
            Region::new(-10.0, 2.0, 0.0, 300.0).unwrap(),
        ),
    ];
    for (name, p, region) in &cases {
        let (t, r) = time(runs, || Qpmr::default().find(p, region).unwrap());
        println!(
            "qpmr {name} {region}: {:.3} s, {} roots (certified {}), {} grid points in all, \
             first grid {:.0} points: {:.0} ns per first-grid point (auto uses {QPMR_NS_PER_POINT})",
            t,
            r.roots.len(),
            r.certified,
            r.stats.grid_points,
            CostEstimate::new(p, region).qpmr_points,
            t / CostEstimate::new(p, region).qpmr_points * 1e9
        );
    }
    let tall = Region::new(-10.0, 2.0, 0.0, 3000.0).unwrap();
    let (t, r) = time(runs, || {
        SpectralFinder::default().find(&s_plus_exp, &tall).unwrap()
    });
    println!(
        "spectral s + e^-s {tall}: {:.4} s, {} roots, certified {}, notes {:?}",
        t,
        r.roots.len(),
        r.certified,
        r.notes
    );
    let region = cases[0].2;
    let est = CostEstimate::new(&problem, &region);
    println!("estimate: {}", est.describe());
    let mut windows = SpectralFinder::default();
    windows.options.max_work = f64::INFINITY;
    for (name, finder) in [
        ("default", SpectralFinder::default()),
        ("max_work = inf", windows),
    ] {
        let (t, r) = time(runs, || finder.find(&problem, &region));
        match r {
            Ok(r) => println!(
                "spectral ({name}) benchmark: {t:.3} s, {} roots, count {:?}, certified {}, notes {:?}",
                r.roots.len(),
                r.count,
                r.certified,
                r.notes
            ),
            Err(e) => println!("spectral ({name}) benchmark: {t:.3} s, error {e}"),
        }
    }
    let (t, r) = time(runs, || AutoFinder.find(&problem, &region).unwrap());
    println!(
        "auto benchmark: {t:.3} s, {} roots, count {:?}, certified {}, notes[0] {}",
        r.roots.len(),
        r.count,
        r.certified,
        r.notes[0]
    );
}
