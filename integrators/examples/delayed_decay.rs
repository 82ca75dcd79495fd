//! `x'(t) = -x(t - 1)`, `x = 1` for `t <= 0`, by every integrator of the crate, against the exact
//! solution from the method of steps: `x = 1 - t` on `[0, 1]`, `x = 1 - t + (t - 1)^2 / 2` on
//! `[1, 2]`, so `x(2) = -1/2`.
//!
//! `cargo run -p dde-integrators --example delayed_decay`

use integrators::{integrator_by_name, DdeSystem, History, IntegratorOptions, INTEGRATOR_NAMES};

struct DelayedDecay;

impl DdeSystem for DelayedDecay {
    fn dim(&self) -> usize {
        1
    }
    fn delays(&self) -> &[f64] {
        &[1.0]
    }
    fn rhs(&self, _t: f64, _x: &[f64], delayed: &[&[f64]], dx: &mut [f64]) {
        dx[0] = -delayed[0][0];
    }
}

fn main() -> Result<(), integrators::IntegratorError> {
    let exact = -0.5;
    let options = IntegratorOptions {
        dt: 0.01,
        rtol: 1e-10,
        atol: 1e-12,
        ..Default::default()
    };
    println!(
        "{:<24} {:>22} {:>10} {:>8}",
        "method", "x(2)", "error", "steps"
    );
    for name in INTEGRATOR_NAMES {
        let method = integrator_by_name(name)?;
        let tr = method.integrate(
            &DelayedDecay,
            &History::constant(vec![1.0]),
            0.0,
            2.0,
            &options,
        )?;
        let x = tr.final_state()[0];
        println!(
            "{name:<24} {x:>22.16} {:>10.1e} {:>8}",
            (x - exact).abs(),
            tr.counts().steps
        );
        assert!((x - exact).abs() < 1e-9, "{name}: {x}");
    }
    Ok(())
}
