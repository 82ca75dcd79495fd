//! One generic harness: every integrator of `INTEGRATOR_NAMES` on every gallery problem.

mod common;

use common::{gallery, max_error, Problem};
use integrators::{integrator_by_name, DdeIntegrator, IntegratorOptions, INTEGRATOR_NAMES};

fn options_for(integ: &dyn DdeIntegrator, p: &Problem, h: f64, rtol: f64) -> IntegratorOptions {
    IntegratorOptions {
        dt: h,
        rtol,
        atol: rtol * 1e-2,
        iterate_short_delays: p.iterate_short_delays,
        first_step: if integ.is_adaptive() { None } else { Some(h) },
        ..Default::default()
    }
}

fn run(integ: &dyn DdeIntegrator, p: &Problem, h: f64, rtol: f64) -> (f64, u64) {
    let tr = integ
        .integrate(
            p.system.as_ref(),
            &(p.history)(),
            p.t0,
            p.t_end,
            &options_for(integ, p, h, rtol),
        )
        .unwrap_or_else(|e| panic!("{} on {}: {e}", integ.name(), p.name));
    assert!(
        (tr.end() - p.t_end).abs() < 1e-12,
        "{} on {}: ends at {}",
        integ.name(),
        p.name,
        tr.end()
    );
    (max_error(&tr, p.exact.as_ref()), tr.counts().steps)
}

#[test]
fn every_integrator_is_accurate_on_every_problem() {
    for name in INTEGRATOR_NAMES {
        let integ = integrator_by_name(name).unwrap();
        assert_eq!(integ.name(), *name);
        for p in gallery() {
            let (err, steps) = run(integ.as_ref(), &p, p.h_accurate, p.rtol_accurate);
            println!(
                "{name:>16} | {:<58} | error {err:.2e} | steps {steps}",
                p.name
            );
            assert!(
                err <= p.tol,
                "{name} on {}: error {err:e} > {:e}",
                p.name,
                p.tol
            );
        }
    }
}

#[test]
fn observed_order_matches_declared_order() {
    for name in INTEGRATOR_NAMES {
        let integ = integrator_by_name(name).unwrap();
        let order = integ.order() as f64;
        for p in gallery() {
            if integ.is_adaptive() {
                // Error must fall with rtol, and the error-vs-steps slope must reflect the order (the
                // step is capped by the smallest delay, so loose tolerances may not change it).
                let rtols = [1e-6, 1e-8, 1e-10, 1e-12];
                let runs: Vec<(f64, u64)> = rtols
                    .iter()
                    .map(|&r| run(integ.as_ref(), &p, 0.0, r))
                    .collect();
                println!(
                    "{name:>16} | {:<58} | (error, steps) per rtol {rtols:?}: {runs:?}",
                    p.name
                );
                if runs[0].0 < 1e-13 {
                    // The method is exact on this problem (e.g. polynomial pieces of degree <= 5
                    // for Dormand-Prince): nothing to measure, but it must stay exact.
                    assert!(
                        runs.iter().all(|r| r.0 < 1e-13),
                        "{name} on {}: {runs:?}",
                        p.name
                    );
                    continue;
                }
                for w in runs.windows(2) {
                    assert!(
                        w[1].0 < w[0].0,
                        "{name} on {}: error does not decrease with rtol: {runs:?}",
                        p.name
                    );
                }
                assert!(
                    runs[3].0 < 1e-3 * runs[0].0,
                    "{name} on {}: error falls too little over rtol 1e-6..1e-12: {runs:?}",
                    p.name
                );
                let (e1, n1) = runs[0];
                let (e3, n3) = runs[3];
                let slope = (e1 / e3).ln() / (n3 as f64 / n1 as f64).ln();
                println!("{name:>16} | {:<58} | error ~ steps^-{slope:.2}", p.name);
                assert!(
                    slope > order - 1.0,
                    "{name} on {}: observed order {slope} vs declared {order}",
                    p.name
                );
            } else {
                let hs = [p.h_order, p.h_order / 2.0, p.h_order / 4.0];
                let errs: Vec<f64> = hs
                    .iter()
                    .map(|&h| run(integ.as_ref(), &p, h, 0.0).0)
                    .collect();
                let p1 = (errs[0] / errs[1]).log2();
                let p2 = (errs[1] / errs[2]).log2();
                println!(
                    "{name:>16} | {:<58} | errors {errs:?} | orders {p1:.3} {p2:.3}",
                    p.name
                );
                for q in [p1, p2] {
                    assert!(
                        (order - 0.2..=order + 0.2).contains(&q),
                        "{name} on {}: observed order {q} vs declared {order} (errors {errs:?})",
                        p.name
                    );
                }
            }
        }
    }
}

#[test]
fn both_methods_reach_1e_10_on_negative_unit_delay() {
    let p = &gallery()[0];
    let rk4 = integrator_by_name("rk4-hermite").unwrap();
    let (e_rk4, _) = run(rk4.as_ref(), p, 0.01, 0.0);
    let mos = integrator_by_name("method-of-steps").unwrap();
    let (e_mos, _) = run(mos.as_ref(), p, 0.0, 1e-12);
    println!(
        "x' = -x(t-1): rk4 h=0.01 error {e_rk4:e}, method of steps rtol=1e-12 error {e_mos:e}"
    );
    assert!(e_rk4 < 1e-10 && e_mos < 1e-10);
}
