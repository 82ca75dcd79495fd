//! Stability sweeps: stable-interval ends confirmed independently by both root finders, the
//! sweep's abscissa against direct QPmR calls, missing branches, warm against cold starts.

use std::process::Command;

use spectral::roots::{Problem, Qpmr, Region, RootFinder};
use torsional_dr::coupled::CoupledSystem;
use torsional_dr::stability::{abscissa, AbscissaMethod};
use torsional_dr::sweep::{sweep, sweep_with_options, EndKind, SweepOptions};
use torsional_dr::tuning::{tune, Variant};
use torsional_dr::{Error, ModelError, Parameters};

const P: Parameters = Parameters::TABLE_1;

fn problem(variant: Variant, alpha: f64, branch: u32, wbar: f64) -> Problem {
    let t = tune(&P, variant, wbar * P.natural_frequency(), alpha, branch).unwrap();
    Problem::from_system(CoupledSystem::new(P, t).linear_system())
}

/// Independently of the sweep: both methods, certified, opposite signs across `end`.
fn assert_confirmed_end(variant: Variant, alpha: f64, branch: u32, end: f64, stable_side: f64) {
    let d = 1e-6;
    for method in [AbscissaMethod::Spectral, AbscissaMethod::Qpmr] {
        let inside = abscissa(
            &problem(variant, alpha, branch, end + stable_side * d),
            method,
        )
        .unwrap();
        let outside = abscissa(
            &problem(variant, alpha, branch, end - stable_side * d),
            method,
        )
        .unwrap();
        assert!(
            inside.certified && outside.certified,
            "{variant} {method:?} at {end}"
        );
        assert!(
            inside.abscissa < 0.0 && outside.abscissa > 0.0,
            "{variant} {method:?} at {end}: inside {} outside {}",
            inside.abscissa,
            outside.abscissa
        );
    }
}

/// QPmR on a small box around the crossing root holds a root on the imaginary axis there.
fn assert_crossing_root_is_a_qpmr_root(
    variant: Variant,
    alpha: f64,
    branch: u32,
    end: f64,
    im: f64,
) {
    let region = Region::new(-0.5, 0.5, im - 2.0, im + 2.0).unwrap();
    let r = Qpmr::default()
        .find(&problem(variant, alpha, branch, end), &region)
        .unwrap();
    assert!(r.certified);
    assert!(
        r.roots
            .iter()
            .any(|z| z.value.re.abs() < 1e-5 && (z.value.im - im).abs() < 1e-5),
        "{:?}",
        r.roots
    );
}

#[test]
fn classical_branch_2_interval_ends_are_confirmed_by_both_methods() {
    let s = sweep(&P, Variant::Classical, 1.0, 2, 0.3, 3.0, 271).unwrap();
    assert_eq!(s.stable_intervals.len(), 1, "{:?}", s.stable_intervals);
    let iv = &s.stable_intervals[0];
    for (end, stable_side) in [(&iv.lo, 1.0), (&iv.hi, -1.0)] {
        assert_eq!(end.kind, EndKind::Crossing);
        assert!(end.confirmed && end.jump.is_none(), "{end:?}");
        // Refined: within the grid cell, not on a grid point.
        let (a, b) = end.bracket;
        assert!(end.wbar > a.min(b) && end.wbar < a.max(b));
        assert_confirmed_end(Variant::Classical, 1.0, 2, end.wbar, stable_side);
        let root = end.crossing_root.unwrap();
        assert_crossing_root_is_a_qpmr_root(Variant::Classical, 1.0, 2, end.wbar, root.im);
    }
    // The paper's claim is 0.8 - 1.74; the computed ends must be near it (loose: a claim).
    assert!((iv.lo.wbar - 0.8).abs() < 0.1 && (iv.hi.wbar - 1.74).abs() < 0.05);
}

#[test]
fn extended_alpha_1_is_stable_over_the_range_and_crossings_elsewhere_are_confirmed() {
    let s = sweep(&P, Variant::Extended, 1.0, 2, 0.3, 3.0, 136).unwrap();
    assert!(s.points.iter().all(|p| p.certified));
    assert_eq!(s.stable_intervals.len(), 1);
    let iv = &s.stable_intervals[0];
    assert_eq!(
        (iv.lo.kind, iv.hi.kind),
        (EndKind::RangeEnd, EndKind::RangeEnd)
    );
    assert_eq!(iv.bounds(), [0.3, 3.0]);
    // QPmR agrees that both range ends and the middle are stable.
    for wbar in [0.3, 1.0, 1.65, 3.0] {
        let q = abscissa(
            &problem(Variant::Extended, 1.0, 2, wbar),
            AbscissaMethod::Qpmr,
        )
        .unwrap();
        assert_eq!(q.stable, Some(true), "wbar {wbar}");
    }
    // alpha = 1.3 loses stability at low wbar: that crossing is confirmed the same way.
    let s = sweep(&P, Variant::Extended, 1.3, 2, 0.3, 3.0, 136).unwrap();
    let lo = &s.stable_intervals[0].lo;
    assert_eq!(lo.kind, EndKind::Crossing);
    assert!(lo.confirmed);
    assert_confirmed_end(Variant::Extended, 1.3, 2, lo.wbar, 1.0);
}

#[test]
fn sweep_abscissa_equals_an_independent_qpmr_abscissa() {
    for variant in [Variant::Classical, Variant::Extended] {
        let s = sweep(&P, variant, 1.0, 2, 0.3, 3.0, 28).unwrap();
        for p in s.points.iter().step_by(5) {
            let q = abscissa(&problem(variant, 1.0, 2, p.wbar), AbscissaMethod::Qpmr).unwrap();
            assert!(q.certified);
            let a = p.abscissa.unwrap();
            assert!(
                (a - q.abscissa).abs() < 1e-7 * (1.0 + a.abs()),
                "{variant} wbar {}: sweep {a}, qpmr {}",
                p.wbar,
                q.abscissa
            );
        }
    }
}

#[test]
fn a_missing_branch_is_reported_per_point_not_as_an_error() {
    // Classical branch 1 has tau < 0 above wbar = 1.
    let s = sweep(&P, Variant::Classical, 1.0, 1, 0.6, 1.4, 9).unwrap();
    for p in &s.points {
        assert_eq!(p.branch_exists(), p.wbar <= 1.0, "wbar {}", p.wbar);
        if !p.branch_exists() {
            assert!(p.tau < 0.0 && p.stable.is_none() && p.abscissa.is_none());
        }
    }
    let hi = &s.stable_intervals.last().unwrap().hi;
    assert_eq!(hi.kind, EndKind::BranchEnd);
    assert!((hi.wbar - 1.0).abs() < 1e-9);
}

#[test]
fn warm_and_cold_starts_give_the_same_abscissae() {
    let warm = sweep(&P, Variant::Classical, 1.0, 2, 0.3, 3.0, 55).unwrap();
    let cold = sweep_with_options(
        &P,
        Variant::Classical,
        1.0,
        2,
        0.3,
        3.0,
        55,
        &SweepOptions {
            warm_start: false,
            refine: false,
            ..SweepOptions::default()
        },
    )
    .unwrap();
    assert!(warm.stats.warm_starts > 0 && cold.stats.warm_starts == 0);
    for (w, c) in warm.points.iter().zip(&cold.points) {
        let (a, b) = (w.abscissa.unwrap(), c.abscissa.unwrap());
        assert!((a - b).abs() < 1e-9 * (1.0 + a.abs()), "wbar {}", w.wbar);
        assert_eq!(w.stable, c.stable);
    }
}

#[test]
fn bad_ranges_are_model_errors() {
    let bad = [
        sweep(&P, Variant::Classical, 1.0, 2, 2.0, 1.0, 10),
        sweep(&P, Variant::Classical, 1.0, 2, 1.0, 2.0, 1),
        sweep(&P, Variant::Classical, 1.0, 2, f64::NAN, 2.0, 10),
        sweep(&P, Variant::Classical, 1.0, 0, 1.0, 2.0, 10),
    ];
    for r in bad {
        assert!(matches!(r, Err(Error::Model(_))), "{r:?}");
    }
    assert!(matches!(
        sweep(&P, Variant::Classical, 1.0, 0, 1.0, 2.0, 10),
        Err(Error::Model(ModelError::BranchZero(0)))
    ));
}

fn dde(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dde"))
        .args(args)
        .output()
        .expect("dde runs")
}

#[test]
fn cli_sweep_json_and_bad_input() {
    let out = dde(&[
        "sweep",
        "--variant",
        "classical",
        "--wbar",
        "0.3,3,55",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 55);
    for key in ["wbar", "abscissa", "stable", "certified"] {
        assert!(points[0].get(key).is_some(), "{key}");
    }
    let iv = v["stable_intervals"].as_array().unwrap();
    assert_eq!(iv.len(), 1);
    let (lo, hi) = (iv[0][0].as_f64().unwrap(), iv[0][1].as_f64().unwrap());
    // Refined ends, not grid points (grid step 0.05).
    assert!(((lo - 0.3) / 0.05 - ((lo - 0.3) / 0.05).round()).abs() > 1e-3);
    assert_confirmed_end(Variant::Classical, 1.0, 2, lo, 1.0);
    assert_confirmed_end(Variant::Classical, 1.0, 2, hi, -1.0);
    assert!(v["stats"]["points_wall_time_s"].as_f64().is_some());
    let table = dde(&["sweep", "--variant", "classical", "--wbar", "0.3,3,10"]);
    assert!(table.status.success());
    assert!(String::from_utf8_lossy(&table.stdout).contains("stable interval"));
    for bad in [
        vec!["--wbar", "2,1,10"],
        vec!["--wbar", "1,2,1"],
        vec!["--wbar", "NaN,2,10"],
        vec!["--wbar", "1,2"],
        vec!["--wbar", "1,2,10", "--branch", "0"],
    ] {
        let mut args = vec!["sweep", "--variant", "extended"];
        args.extend(bad.iter().copied());
        let out = dde(&args);
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
        assert!(!out.stderr.is_empty());
    }
}
