//! The example integrator written outside the crate (`examples/custom_integrator.rs`, Heun's
//! method with a Hermite history) passes the public harness.

#[path = "../examples/custom_integrator.rs"]
mod example;

#[test]
fn heun_from_outside_passes_the_harness() {
    example::main();
}

#[test]
fn heun_observes_order_two() {
    use integrators::testing::{evaluate_integrator, CheckSettings};
    let settings = CheckSettings {
        step_scale: 0.1,
        tolerance_scale: 1e4,
        short_delays: false,
    };
    let report = evaluate_integrator(&example::HeunHermite, &settings);
    for row in &report.rows {
        for q in &row.observed_orders {
            assert!((q - 2.0).abs() < 0.2, "{}: order {q}", row.problem);
        }
    }
    assert_eq!(report.rows.len(), 5);
}
