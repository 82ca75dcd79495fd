//! One generic harness: every integrator of the registry through `integrators::testing` on every
//! gallery problem.

mod common;

use common::{gallery, max_error, Problem};
use integrators::testing::{check_integrator, evaluate_integrator, CheckSettings};
use integrators::{integrator_by_name, registry, DdeIntegrator, IntegratorOptions};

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

/// Every integrator of the registry passes the public harness (accuracy on every gallery
/// problem and the observed order against the declared one; `integrators::testing`).
#[test]
fn every_integrator_passes_the_public_harness() {
    for entry in registry() {
        let integ = (entry.build)();
        assert_eq!(integ.name(), entry.name);
        let report = check_integrator(integ.as_ref(), &CheckSettings::default());
        println!("{report}");
        assert_eq!(report.rows.len(), gallery().len());
    }
}

/// An integrator that declares an order it does not have.
struct Overclaimed(Box<dyn DdeIntegrator>, u32);
impl DdeIntegrator for Overclaimed {
    fn name(&self) -> &'static str {
        self.0.name()
    }
    fn order(&self) -> u32 {
        self.1
    }
    fn is_adaptive(&self) -> bool {
        self.0.is_adaptive()
    }
    fn integrate_into(
        &self,
        system: &dyn integrators::DdeSystem,
        history: &integrators::History,
        t0: f64,
        t_end: f64,
        options: &IntegratorOptions,
        sink: &mut dyn integrators::SampleSink,
    ) -> Result<integrators::Counts, integrators::IntegratorError> {
        self.0
            .integrate_into(system, history, t0, t_end, options, sink)
    }
}

/// The harness can fail: RK4 declared of order 5 and the 5th-order method of steps declared of
/// order 8 are caught by the order checks.
#[test]
fn the_harness_rejects_a_wrong_declared_order() {
    for (name, claimed, true_order) in [("rk4-hermite", 5, 4), ("method-of-steps", 8, 5)] {
        let wrong = Overclaimed(integrator_by_name(name).unwrap(), claimed);
        let report = evaluate_integrator(&wrong, &CheckSettings::default());
        let failures = report.failures();
        println!("{name} declared {claimed}: {failures:#?}");
        assert!(!report.passed(), "{name} declared {claimed} passed");
        assert!(failures.iter().any(|f| f.contains("order")), "{failures:?}");
        let right = Overclaimed(integrator_by_name(name).unwrap(), true_order);
        assert!(evaluate_integrator(&right, &CheckSettings::default()).passed());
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
