//! A Runge-Kutta pair from outside the crate is one `impl EmbeddedPair`: the Bogacki-Shampine
//! 3(2) pair (Bogacki & Shampine, *Appl. Math. Lett.* 2, 1989; MATLAB's `ode23`), FSAL, whose
//! four dense coefficients `r_1 .. r_4` of the engine are the cubic Hermite interpolant on the
//! step (order 3, so the global order stays 3). `MethodOfSteps(Bs23)` then passes the public
//! harness with its declared order 3 and the built-in accuracy bounds.

use integrators::method_of_steps::alternating_horner;
use integrators::testing::{check_integrator, CheckSettings};
use integrators::{DdeIntegrator, EmbeddedPair, MethodOfSteps};

struct Bs23;

impl EmbeddedPair for Bs23 {
    const INTEGRATOR_NAME: &'static str = "method-of-steps-bs23";
    const ORDER: u32 = 3;
    const EMBEDDED_ORDER: u32 = 2;
    const STAGES: usize = 4;
    const EXTRA: usize = 0;
    const NCOEF: usize = 4;
    const C: &'static [f64] = &[0.0, 0.5, 0.75, 1.0];
    const A: &'static [&'static [f64]] = &[
        &[],
        &[0.5],
        &[0.0, 0.75],
        &[2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0],
    ];
    const D: &'static [&'static [f64]] = &[];
    const EXPO1: f64 = 1.0 / 3.0;
    const BETA: f64 = 0.0;
    const SAFE: f64 = 0.9;
    const FAC_MIN: f64 = 0.2;
    const FAC_MAX: f64 = 5.0;
    const MIN_BREAKPOINT_ORDER: usize = 0;

    fn error_norm(k: &[f64], dim: usize, h: f64, scale: &[f64]) -> f64 {
        // b - b_hat, b_hat = (7/24, 1/4, 1/3, 1/8).
        const E: [f64; 4] = [2.0 / 9.0 - 7.0 / 24.0, 1.0 / 12.0, 1.0 / 9.0, -1.0 / 8.0];
        let mut sum = 0.0;
        for (i, s) in scale.iter().enumerate().take(dim) {
            let acc: f64 = E.iter().enumerate().map(|(j, e)| e * k[j * dim + i]).sum();
            sum += (h * acc / s).powi(2);
        }
        (sum / dim as f64).sqrt()
    }

    fn dense_eval(r: &[f64], dim: usize, theta: f64, out: &mut [f64]) {
        alternating_horner::<4>(r, dim, theta, out);
    }
}

#[test]
fn an_outside_pair_passes_the_harness_with_its_order() {
    let method = MethodOfSteps(Bs23);
    assert_eq!(method.name(), "method-of-steps-bs23");
    assert_eq!(method.order(), 3);
    // The built-in accuracy bounds. Without the problem with the delay 0.002: there the step is
    // capped at the delay, so the error at rtol = 1e-6 is already 1e-11 and cannot fall by the
    // 1e3 the order check asks of it over rtol 1e-6..1e-12 (it falls by 220).
    let settings = CheckSettings {
        short_delays: false,
        ..CheckSettings::default()
    };
    let report = check_integrator(&method, &settings);
    print!("{report}");
    for row in &report.rows {
        for q in &row.observed_orders {
            assert!(*q > 2.0 && *q < 4.5, "{}: slope {q}", row.problem);
        }
    }
}
