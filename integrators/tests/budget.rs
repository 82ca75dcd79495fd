//! History budgets (no allocation sized by an unchecked delay) and streaming output.

use integrators::{
    integrator_by_name, DdeSystem, History, IntegratorError, IntegratorOptions, SampleSink,
    INTEGRATOR_NAMES,
};

struct Decay(Vec<f64>);
impl DdeSystem for Decay {
    fn dim(&self) -> usize {
        1
    }
    fn delays(&self) -> &[f64] {
        &self.0
    }
    fn rhs(&self, _t: f64, x: &[f64], d: &[&[f64]], dx: &mut [f64]) {
        dx[0] = -x[0] + d.iter().map(|v| 0.1 * v[0]).sum::<f64>();
    }
}

#[test]
fn rk4_refuses_a_ring_buffer_over_the_budget_before_allocating() {
    // tau = 1e6 s at dt = 1e-6 s: 1e12 samples, 16 TB (it used to abort on the allocation).
    let rk4 = integrator_by_name("rk4-hermite").unwrap();
    let opts = IntegratorOptions {
        dt: 1e-6,
        ..Default::default()
    };
    let e = rk4
        .integrate(
            &Decay(vec![1e6]),
            &History::constant(vec![1.0]),
            0.0,
            1.0,
            &opts,
        )
        .unwrap_err();
    assert!(matches!(e, IntegratorError::HistoryTooLarge { .. }), "{e}");
    assert!(e.to_string().contains("tau_max = 1000000"), "{e}");
    // A delay of 4e18 steps: the ring size does not even fit a usize.
    let opts = IntegratorOptions {
        dt: 1e-9,
        ..Default::default()
    };
    let e = rk4
        .integrate(
            &Decay(vec![4e9]),
            &History::constant(vec![1.0]),
            0.0,
            1e-8,
            &opts,
        )
        .unwrap_err();
    assert!(matches!(e, IntegratorError::HistoryTooLarge { .. }), "{e}");
}

#[test]
fn method_of_steps_refuses_too_many_breakpoints() {
    // 40 incommensurate delays, much shorter than the interval: C(44, 5) ~ 1e6 sums of order 5.
    let delays: Vec<f64> = (0..40).map(|k| 0.01 * (2.0 + k as f64).sqrt()).collect();
    let mos = integrator_by_name("method-of-steps").unwrap();
    let e = mos
        .integrate(
            &Decay(delays),
            &History::constant(vec![1.0]),
            0.0,
            100.0,
            &IntegratorOptions::default(),
        )
        .unwrap_err();
    assert!(
        matches!(e, IntegratorError::TooManyBreakpoints { .. }),
        "{e}"
    );
}

struct Last {
    n: usize,
    t: f64,
    x: f64,
}
impl SampleSink for Last {
    fn sample(&mut self, t: f64, x: &[f64], _dx: &[f64]) -> Result<(), IntegratorError> {
        self.n += 1;
        self.t = t;
        self.x = x[0];
        Ok(())
    }
}

#[test]
fn streaming_gives_the_samples_of_the_trajectory() {
    for name in INTEGRATOR_NAMES {
        let m = integrator_by_name(name).unwrap();
        let opts = IntegratorOptions {
            dt: 0.01,
            output: integrators::Output::Every(7),
            ..Default::default()
        };
        let sys = Decay(vec![0.5, 1.3]);
        let h = History::constant(vec![1.0]);
        let tr = m.integrate(&sys, &h, 0.0, 3.0, &opts).unwrap();
        let mut last = Last {
            n: 0,
            t: 0.0,
            x: 0.0,
        };
        let counts = m
            .integrate_into(&sys, &h, 0.0, 3.0, &opts, &mut last)
            .unwrap();
        assert_eq!(last.n, tr.len(), "{name}");
        assert_eq!(last.t, tr.end(), "{name}");
        assert_eq!(last.x.to_bits(), tr.final_state()[0].to_bits(), "{name}");
        assert_eq!(counts, tr.counts(), "{name}");
    }
}

struct Refuse;
impl SampleSink for Refuse {
    fn sample(&mut self, t: f64, _x: &[f64], _dx: &[f64]) -> Result<(), IntegratorError> {
        if t > 1.0 {
            Err(IntegratorError::OutputStopped {
                reason: "full".into(),
            })
        } else {
            Ok(())
        }
    }
}

#[test]
fn a_sink_error_stops_the_integration() {
    for name in INTEGRATOR_NAMES {
        let m = integrator_by_name(name).unwrap();
        let e = m
            .integrate_into(
                &Decay(vec![0.5]),
                &History::constant(vec![1.0]),
                0.0,
                3.0,
                &IntegratorOptions::default(),
                &mut Refuse,
            )
            .unwrap_err();
        assert!(
            matches!(e, IntegratorError::OutputStopped { .. }),
            "{name}: {e}"
        );
    }
}
