//! Tall regions and long delays: the 8-delay retarded benchmark of Vyhlidal & Zitek (2009),
//! `auto`'s choice by cost, the spectral budget and shifted windows.
//!
//! The expected counts come from outside the code under test: 202 roots in
//! `[-4.5, 2.5] x [0, 50]` is the count of the benchmark's source (Vyhlidal & Zitek, IEEE TAC 54
//! (2009) 171-177, reproduced by the Python `qpmr` package's example), confirmed by a dense
//! winding count of `h` along the boundary (200 with the bottom edge at `Im = 1e-3`, 202 at
//! `-1e-3`: two real roots; 4000 samples per unit length, largest phase step 0.25 rad), and the
//! Lambert W values for `s + e^{-s}`.
mod common;

use std::time::Instant;

use common::{coupled_system, max_rel_distance, s_plus_exp, scalar_roots_lambert};
use spectral::roots::spectral::plan;
use spectral::roots::{AutoFinder, SpectralFinder, SpectralOptions, StopReason};
use spectral::{Complex64, Problem, QuasiPolynomial, Region, RootFinder, SpectralError};

/// The benchmark, as in `tests/data/vyhlidal_zitek_2009_retarded.toml` of the root package.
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

/// The published count (and the dense winding count) in `[-4.5, 2.5] x [0, 50]`.
const BENCHMARK_ROOTS: usize = 202;

fn benchmark_region() -> Region {
    Region::new(-4.5, 2.5, 0.0, 50.0).unwrap()
}

#[test]
fn auto_certifies_the_benchmark_with_qpmr_and_says_why() {
    let problem = Problem::from_quasi_polynomial(benchmark());
    let t = Instant::now();
    let r = AutoFinder.find(&problem, &benchmark_region()).unwrap();
    let elapsed = t.elapsed().as_secs_f64();
    assert!(r.certified, "{:?}", r.notes);
    assert_eq!(r.count, Some(BENCHMARK_ROOTS));
    assert_eq!(r.roots.len(), BENCHMARK_ROOTS);
    let q = benchmark();
    for root in &r.roots {
        assert!(q.eval(root.value).norm() <= 1e-9 * q.eval_scale(root.value));
    }
    let why = &r.notes[0];
    assert!(why.starts_with("auto: qpmr ("), "{why}");
    assert!(why.contains("N = 668"), "{why}");
    assert!(why.contains("over the spectral budget"), "{why}");
    assert!(why.contains("QPmR: grid of"), "{why}");
    // QPmR takes 0.2-0.3 s in release; the test profile and a busy machine get a wide margin.
    assert!(elapsed < 10.0, "auto took {elapsed} s");
}

#[test]
fn spectral_gives_up_on_the_benchmark_at_once() {
    let problem = Problem::from_quasi_polynomial(benchmark());
    let system = problem.system().unwrap();
    match plan(system, &benchmark_region(), &SpectralOptions::default()) {
        Err(SpectralError::Budget {
            method,
            needed,
            budget,
            reason,
            ..
        }) => {
            assert_eq!(method, "spectral");
            assert!(needed > budget);
            assert!(reason.contains("N = 668"), "{reason}");
        }
        other => panic!("expected a budget error, got {other:?}"),
    }
    let t = Instant::now();
    let r = SpectralFinder::default()
        .find(&problem, &benchmark_region())
        .unwrap();
    let elapsed = t.elapsed().as_secs_f64();
    assert!(!r.certified);
    assert_eq!(r.stop_reason, StopReason::BudgetExhausted);
    assert_eq!(r.count, Some(BENCHMARK_ROOTS));
    assert!(r.roots.is_empty());
    assert_eq!(r.stats.eigenproblem_size, 0);
    assert!(r.notes[0].contains("spectral gives up"), "{:?}", r.notes);
    // Only the argument-principle count is computed (milliseconds in release).
    assert!(elapsed < 5.0, "giving up took {elapsed} s");
    // A fixed N beyond the eigenproblem budget gives up too, without building the matrix.
    let fixed = SpectralFinder {
        options: SpectralOptions {
            nodes: Some(200),
            ..Default::default()
        },
    };
    let r = fixed.find(&problem, &benchmark_region()).unwrap();
    assert_eq!(r.stop_reason, StopReason::BudgetExhausted);
    assert_eq!(r.stats.eigenproblem_size, 0);
}

#[test]
fn shifted_windows_cover_a_tall_region_of_s_plus_exp() {
    // One collocation would need N = 1553 for |s| up to 3000; 61 windows along Im s need
    // N = 25 each (15 ms). The roots are the Lambert W values, found independently.
    let problem = Problem::from_quasi_polynomial(s_plus_exp());
    let region = Region::new(-10.0, 2.0, 0.0, 3000.0).unwrap();
    let t = Instant::now();
    let r = SpectralFinder::default().find(&problem, &region).unwrap();
    let elapsed = t.elapsed().as_secs_f64();
    assert!(r.certified, "{:?}", r.notes);
    assert!(r.notes[0].contains("windows"), "{:?}", r.notes);
    let expected: Vec<Complex64> = scalar_roots_lambert(0.0, -1.0, 1.0, 0.0, 3000.0)
        .into_iter()
        .filter(|s| region.contains(*s))
        .collect();
    assert_eq!(r.roots.len(), expected.len());
    let found: Vec<Complex64> = r.roots.iter().map(|x| x.value).collect();
    assert!(max_rel_distance(&expected, &found) < 1e-12);
    assert!(elapsed < 5.0, "windows took {elapsed} s");
}

#[test]
fn windows_respect_the_budget_and_report_uncertified_honestly() {
    // With the work limit lifted, the benchmark is split into shifted windows; whatever they
    // find is a root, the count is the published one, and the doubling retry stays within
    // max_eigenproblem_size.
    let problem = Problem::from_quasi_polynomial(benchmark());
    let finder = SpectralFinder {
        options: SpectralOptions {
            max_work: f64::INFINITY,
            ..Default::default()
        },
    };
    let t = Instant::now();
    let r = finder.find(&problem, &benchmark_region()).unwrap();
    let elapsed = t.elapsed().as_secs_f64();
    assert_eq!(r.count, Some(BENCHMARK_ROOTS));
    assert!(r.stats.eigenproblem_size <= finder.options.max_eigenproblem_size);
    assert!(
        r.certified == (r.roots.len() == BENCHMARK_ROOTS),
        "{:?}",
        r.notes
    );
    assert!(
        r.roots.len() >= 190,
        "{} roots: {:?}",
        r.roots.len(),
        r.notes
    );
    let q = benchmark();
    for root in &r.roots {
        assert!(q.eval(root.value).norm() <= 1e-9 * q.eval_scale(root.value));
    }
    // 8 complex eigenproblems of dimension 632: 3.5-4 s in release, 33 s in the test profile
    // on a slow day of the 2-core machine with the binary's other tests beside it (2026-12-18).
    // The bound catches a blow-up (the doubling retry running away), not a few seconds.
    let budget = if cfg!(debug_assertions) { 90.0 } else { 30.0 };
    assert!(elapsed < budget, "windows took {elapsed} s");
}

#[test]
fn auto_keeps_spectral_where_it_is_cheap() {
    for (problem, region) in [
        (
            Problem::from_system(coupled_system(0.5, false)),
            Region::new(-50.0, 5.0, 0.0, 300.0).unwrap(),
        ),
        (
            Problem::from_system(coupled_system(2.67, true)),
            Region::new(-20.0, 5.0, 0.0, 100.0).unwrap(),
        ),
        (
            Problem::from_quasi_polynomial(s_plus_exp()),
            Region::new(-10.0, 2.0, 0.0, 30.0).unwrap(),
        ),
    ] {
        let auto = AutoFinder.find(&problem, &region).unwrap();
        let spectral = SpectralFinder::default().find(&problem, &region).unwrap();
        assert!(
            auto.notes[0].starts_with("auto: spectral ("),
            "{}",
            auto.notes[0]
        );
        assert!(auto.certified && spectral.certified, "{:?}", auto.notes);
        assert_eq!(auto.roots, spectral.roots);
    }
}
