//! Errors, outputs, histories and exports of every integrator.

mod common;

use common::{gallery, max_error, neg_delay_exact, neg_delay_pieces, NegDelay, Rational};
use integrators::method_of_steps::breakpoints;
use integrators::{
    integrator_by_name, DdeSystem, History, IntegratorError, IntegratorOptions, Output, Trajectory,
    INTEGRATOR_NAMES,
};

struct Delays(Vec<f64>);
impl DdeSystem for Delays {
    fn dim(&self) -> usize {
        1
    }
    fn delays(&self) -> &[f64] {
        &self.0
    }
    fn rhs(&self, _t: f64, _x: &[f64], d: &[&[f64]], dx: &mut [f64]) {
        dx[0] = -d.iter().map(|v| v[0]).sum::<f64>();
    }
}

/// `x' = x(t - 0.5)^2`, `x = 1` before 0: blows up in finite time.
struct BlowUp;
impl DdeSystem for BlowUp {
    fn dim(&self) -> usize {
        1
    }
    fn delays(&self) -> &[f64] {
        &[0.5]
    }
    fn rhs(&self, _t: f64, x: &[f64], _d: &[&[f64]], dx: &mut [f64]) {
        dx[0] = x[0] * x[0];
    }
}

/// An ODE (no delays): `x' = -x`.
struct Ode;
impl DdeSystem for Ode {
    fn dim(&self) -> usize {
        1
    }
    fn delays(&self) -> &[f64] {
        &[]
    }
    fn rhs(&self, _t: f64, x: &[f64], _d: &[&[f64]], dx: &mut [f64]) {
        dx[0] = -x[0];
    }
}

fn opts() -> IntegratorOptions {
    IntegratorOptions {
        dt: 0.01,
        rtol: 1e-10,
        atol: 1e-12,
        ..Default::default()
    }
}

#[test]
fn closed_form_oracle_is_right() {
    let p = neg_delay_pieces(5);
    // By hand: p_1 = 1 - u, p_2 = -u + u^2/2, p_3 = -1/2 + u^2/2 - u^3/6: x(1) = 0, x(2) = -1/2, x(3) = -1/6.
    let at_end = |k: usize| p[k - 1].iter().fold(Rational::int(0), |a, &c| a.add(c));
    assert_eq!(at_end(1), Rational::int(0));
    assert_eq!(at_end(2), Rational::new(-1, 2));
    assert_eq!(at_end(3), Rational::new(-1, 6));
    // Each piece satisfies x'(t) = -x(t - 1) at interior points (finite-difference check).
    for t in [0.3, 1.7, 2.2, 3.9, 4.5] {
        let d = (neg_delay_exact(&p, t + 1e-6) - neg_delay_exact(&p, t - 1e-6)) / 2e-6;
        assert!((d + neg_delay_exact(&p, t - 1.0)).abs() < 1e-8, "t = {t}");
    }
}

#[test]
fn unknown_name_is_an_error() {
    assert!(matches!(
        integrator_by_name("euler"),
        Err(IntegratorError::UnknownIntegrator { .. })
    ));
}

#[test]
fn invalid_inputs_are_named() {
    let h1 = History::constant(vec![1.0]);
    for name in INTEGRATOR_NAMES {
        let integ = integrator_by_name(name).unwrap();
        let run = |sys: &dyn DdeSystem, h: &History, t0: f64, t1: f64, o: &IntegratorOptions| {
            integ.integrate(sys, h, t0, t1, o)
        };
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(
                matches!(
                    run(&Delays(vec![1.0, bad]), &h1, 0.0, 1.0, &opts()),
                    Err(IntegratorError::InvalidDelay { index: 1, .. })
                ),
                "{name} delay {bad}"
            );
        }
        assert!(matches!(
            run(&NegDelay, &h1, 0.0, -1.0, &opts()),
            Err(IntegratorError::InvalidInterval { .. })
        ));
        assert!(matches!(
            run(&NegDelay, &h1, 0.0, f64::NAN, &opts()),
            Err(IntegratorError::InvalidInterval { .. })
        ));
        assert!(matches!(
            run(&NegDelay, &h1, f64::NAN, 1.0, &opts()),
            Err(IntegratorError::InvalidInterval { .. })
        ));
        assert!(matches!(
            run(
                &NegDelay,
                &History::constant(vec![1.0, 2.0]),
                0.0,
                1.0,
                &opts()
            ),
            Err(IntegratorError::HistoryDimension {
                expected: 1,
                found: 2
            })
        ));
        let o = IntegratorOptions {
            output: Output::Every(0),
            ..opts()
        };
        assert!(matches!(
            run(&NegDelay, &h1, 0.0, 1.0, &o),
            Err(IntegratorError::InvalidOutput { .. })
        ));
        let o = IntegratorOptions {
            output: Output::Times(vec![0.5, 2.0]),
            ..opts()
        };
        assert!(matches!(
            run(&NegDelay, &h1, 0.0, 1.0, &o),
            Err(IntegratorError::InvalidOutput { .. })
        ));
        // A trajectory history too short for the delay.
        let short = run(&NegDelay, &h1, 0.0, 0.5, &opts()).unwrap();
        assert!(matches!(
            run(
                &NegDelay,
                &History::from_trajectory(short),
                0.5,
                1.0,
                &opts()
            ),
            Err(IntegratorError::HistoryTooShort { .. })
        ));
        // Blow-up is reported, never returned as numbers.
        let e = run(&BlowUp, &h1, 0.0, 3.0, &opts()).unwrap_err();
        assert!(
            matches!(
                e,
                IntegratorError::NonFiniteState { .. } | IntegratorError::StepSizeTooSmall { .. }
            ),
            "{name}: {e}"
        );
        // Every method needs at least five steps: [0, 5] holds the breakpoints 1, 2, 3, 4.
        let o = IntegratorOptions {
            max_steps: 3,
            ..opts()
        };
        assert!(
            matches!(
                run(&NegDelay, &h1, 0.0, 5.0, &o),
                Err(IntegratorError::TooManySteps { .. })
            ),
            "{name}"
        );
    }
    let rk4 = integrator_by_name("rk4-hermite").unwrap();
    for bad in [0.0, -0.1, f64::NAN] {
        let o = IntegratorOptions { dt: bad, ..opts() };
        assert!(matches!(
            rk4.integrate(&NegDelay, &h1, 0.0, 1.0, &o),
            Err(IntegratorError::InvalidStep { what: "dt", .. })
        ));
    }
    let o = IntegratorOptions { dt: 0.3, ..opts() };
    assert!(matches!(
        rk4.integrate(&Delays(vec![1.0, 0.2]), &h1, 0.0, 1.0, &o),
        Err(IntegratorError::DelayShorterThanStep { index: 1, .. })
    ));
    let mos = integrator_by_name("method-of-steps").unwrap();
    for (o, what) in [
        (
            IntegratorOptions {
                rtol: 0.0,
                ..opts()
            },
            "rtol",
        ),
        (
            IntegratorOptions {
                atol: f64::NAN,
                ..opts()
            },
            "atol",
        ),
    ] {
        assert!(
            matches!(mos.integrate(&NegDelay, &h1, 0.0, 1.0, &o), Err(IntegratorError::InvalidTolerance { what: w, .. }) if w == what)
        );
    }
    let o = IntegratorOptions {
        max_step: Some(-1.0),
        ..opts()
    };
    assert!(matches!(
        mos.integrate(&NegDelay, &h1, 0.0, 1.0, &o),
        Err(IntegratorError::InvalidStep {
            what: "max_step",
            ..
        })
    ));
}

#[test]
fn odes_without_delays_are_accepted() {
    for name in INTEGRATOR_NAMES {
        let integ = integrator_by_name(name).unwrap();
        let tr = integ
            .integrate(&Ode, &History::constant(vec![1.0]), 0.0, 2.0, &opts())
            .unwrap();
        assert!(
            (tr.final_state()[0] - (-2.0_f64).exp()).abs() < 1e-10,
            "{name}"
        );
    }
}

#[test]
fn outputs_every_k_and_requested_times() {
    let pieces = neg_delay_pieces(5);
    let exact = |t: f64| vec![neg_delay_exact(&pieces, t)];
    for name in INTEGRATOR_NAMES {
        let integ = integrator_by_name(name).unwrap();
        let h1 = History::constant(vec![1.0]);
        // Every 7th step, t_end not on the grid: first and last always there.
        let o = IntegratorOptions {
            output: Output::Every(7),
            ..opts()
        };
        let tr = integ.integrate(&NegDelay, &h1, 0.0, 4.333, &o).unwrap();
        assert_eq!(tr.start(), 0.0);
        assert_eq!(tr.end(), 4.333);
        assert!(tr.times().windows(2).all(|w| w[1] > w[0]));
        assert!(
            max_error(&tr, &exact) < 1e-9,
            "{name}: {}",
            max_error(&tr, &exact)
        );
        if name == &"rk4-hermite" {
            assert_eq!(tr.len(), 433 / 7 + 2);
            assert!((tr.times()[1] - 0.07).abs() < 1e-14);
        }
        // Requested times, interpolated inside steps.
        let ts = vec![0.0, 0.123, 1.0, 2.5, 3.3, 4.333];
        let o = IntegratorOptions {
            output: Output::Times(ts.clone()),
            ..opts()
        };
        let tr = integ.integrate(&NegDelay, &h1, 0.0, 4.333, &o).unwrap();
        assert_eq!(tr.times(), ts.as_slice());
        assert!(
            max_error(&tr, &exact) < 1e-9,
            "{name}: {}",
            max_error(&tr, &exact)
        );
        // Interpolation of a trajectory (every step stored) at arbitrary times; the steps are
        // capped at 0.2 (DOP853 would take unit steps, exact but too long for a cubic Hermite).
        let o = IntegratorOptions {
            max_step: Some(0.2),
            ..opts()
        };
        let tr = integ.integrate(&NegDelay, &h1, 0.0, 5.0, &o).unwrap();
        for t in [0.0, 0.0101, 1.5, 2.777, 4.99, 5.0] {
            let x = tr.interpolate(t).unwrap();
            let tol = if name == &"rk4-hermite" { 1e-9 } else { 1e-6 };
            assert!(
                (x[0] - exact(t)[0]).abs() < tol,
                "{name} t = {t}: {}",
                (x[0] - exact(t)[0]).abs()
            );
        }
        assert!(matches!(
            tr.interpolate(5.1),
            Err(IntegratorError::OutOfRange { .. })
        ));
        assert!(tr.counts().rhs_evaluations > 0 && tr.counts().steps > 0);
    }
}

#[test]
fn rk4_costs_four_evaluations_per_step() {
    let rk4 = integrator_by_name("rk4-hermite").unwrap();
    let tr = rk4
        .integrate(&NegDelay, &History::constant(vec![1.0]), 0.0, 5.0, &opts())
        .unwrap();
    assert_eq!(tr.counts().steps, 500);
    assert_eq!(tr.counts().rhs_evaluations, 4 * 500 + 1);
}

#[test]
fn rk4_uses_stored_values_exactly_when_delay_is_multiple_of_step() {
    // With tau = 1 = 100 h and a constant history, the first piece x = 1 - t is integrated
    // exactly by RK4: no interpolation error may enter.
    let rk4 = integrator_by_name("rk4-hermite").unwrap();
    let tr = rk4
        .integrate(&NegDelay, &History::constant(vec![1.0]), 0.0, 2.0, &opts())
        .unwrap();
    for (i, &t) in tr.times().iter().enumerate() {
        if t <= 1.0 {
            assert!((tr.state(i)[0] - (1.0 - t)).abs() < 1e-14);
        }
    }
}

#[test]
fn short_delay_needs_iteration_and_then_converges() {
    let p = &gallery()[2];
    let rk4 = integrator_by_name("rk4-hermite").unwrap();
    let o = IntegratorOptions {
        dt: 0.1,
        ..Default::default()
    };
    assert!(matches!(
        rk4.integrate(p.system.as_ref(), &(p.history)(), 0.0, 1.0, &o),
        Err(IntegratorError::DelayShorterThanStep { .. })
    ));
    let o = IntegratorOptions {
        dt: 0.1,
        iterate_short_delays: true,
        ..Default::default()
    };
    let tr = rk4
        .integrate(p.system.as_ref(), &(p.history)(), 0.0, 3.0, &o)
        .unwrap();
    let c = tr.counts();
    assert!(c.fixed_point_iterations >= 2 * c.steps, "{c:?}");
    assert!(max_error(&tr, p.exact.as_ref()) < 1e-5);
}

#[test]
fn continuing_from_a_trajectory_matches_one_run() {
    let pieces = neg_delay_pieces(5);
    for name in INTEGRATOR_NAMES {
        let integ = integrator_by_name(name).unwrap();
        let h1 = History::constant(vec![1.0]);
        let first = integ.integrate(&NegDelay, &h1, 0.0, 2.5, &opts()).unwrap();
        // The first trajectory must reach back to 1.5: it starts at 0, so it does.
        let second = integ
            .integrate(
                &NegDelay,
                &History::from_trajectory(first),
                2.5,
                5.0,
                &opts(),
            )
            .unwrap();
        let err = (second.final_state()[0] - neg_delay_exact(&pieces, 5.0)).abs();
        let tol = if name == &"rk4-hermite" { 1e-10 } else { 1e-6 };
        assert!(err < tol, "{name}: {err}");
    }
    // A trajectory built from samples works as a history too.
    let ts: Vec<f64> = (0..=100).map(|i| -1.0 + i as f64 * 0.01).collect();
    let xs = vec![1.0; ts.len()];
    let ds = vec![0.0; ts.len()];
    let hist = History::from_trajectory(Trajectory::from_samples(1, ts, xs, ds).unwrap());
    let tr = integrator_by_name("rk4-hermite")
        .unwrap()
        .integrate(&NegDelay, &hist, 0.0, 2.0, &opts())
        .unwrap();
    assert!((tr.final_state()[0] + 0.5).abs() < 1e-10);
    assert!(Trajectory::from_samples(1, vec![0.0, 0.0], vec![1.0, 1.0], vec![0.0, 0.0]).is_err());
}

#[test]
fn csv_export_round_trips() {
    let integ = integrator_by_name("rk4-hermite").unwrap();
    let p = &gallery()[4];
    let o = IntegratorOptions {
        dt: 0.1,
        output: Output::Every(5),
        ..Default::default()
    };
    let tr = integ
        .integrate(p.system.as_ref(), &(p.history)(), 0.0, 1.0, &o)
        .unwrap();
    let csv = tr.to_csv_string();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,x0,x1"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), tr.len());
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[0], tr.times()[i]);
        assert_eq!(&r[1..], tr.state(i));
    }
}

#[test]
fn breakpoints_are_merged_and_end_at_t_end() {
    let b = breakpoints(0.0, 5.0, &[1.0], 5);
    assert_eq!(b, vec![1.0, 2.0, 3.0, 4.0, 5.0]);
    let b = breakpoints(1.0, 2.0, &[0.3, 0.2], 5);
    // sums m1 0.3 + m2 0.2 <= 1 with m1 + m2 <= 5: 0.2 0.3 0.4 0.5 0.6 0.7 0.8 0.9 1.0(end)
    let expect = [1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0];
    assert_eq!(b.len(), expect.len(), "{b:?}");
    for (x, y) in b.iter().zip(expect) {
        assert!((x - y).abs() < 1e-12);
    }
    assert_eq!(breakpoints(0.0, 3.0, &[], 5), vec![3.0]);
}

#[test]
fn dop853_is_exact_on_polynomial_pieces_up_to_degree_8() {
    // x' = -x(t - 1), x = 1 before 0: on [k - 1, k] the solution is a polynomial of degree k.
    // An order-8 method whose steps end on the breakpoints integrates degree <= 8 exactly, so
    // with steps of up to the delay (one per piece, plus the controller's first steps) the error
    // is rounding only; degree 9 on [8, 9] is not integrated exactly.
    let pieces = neg_delay_pieces(9);
    let exact = |t: f64| vec![neg_delay_exact(&pieces, t)];
    let integ = integrator_by_name("method-of-steps-dop853").unwrap();
    assert_eq!(integ.order(), 8);
    let o = IntegratorOptions {
        rtol: 1e-6,
        atol: 1e-8,
        ..Default::default()
    };
    let tr = integ
        .integrate(&NegDelay, &History::constant(vec![1.0]), 0.0, 8.0, &o)
        .unwrap();
    let e = max_error(&tr, &exact);
    assert!(e < 1e-13, "error {e:e}");
    assert!(tr.counts().steps <= 16, "{:?}", tr.counts());
    // The continuous extension is of degree 7 in theta: exact on the pieces of degree <= 7.
    let ts: Vec<f64> = (1..70).map(|i| 0.1 * i as f64 + 0.0123).collect();
    let o = IntegratorOptions {
        output: Output::Times(ts),
        ..o
    };
    let tr = integ
        .integrate(&NegDelay, &History::constant(vec![1.0]), 0.0, 7.0, &o)
        .unwrap();
    let e = max_error(&tr, &exact);
    assert!(e < 1e-13, "dense output error {e:e}");
}

#[test]
fn dense_output_of_adaptive_methods_matches_exact_solution() {
    // The damped rotation e^{sigma t} R(omega t) [1, 0], sampled between steps.
    let p = &gallery()[4];
    let ts: Vec<f64> = (0..=397).map(|i| 0.01 * i as f64 + 0.003).collect();
    for name in ["method-of-steps", "method-of-steps-dop853"] {
        let integ = integrator_by_name(name).unwrap();
        let o = IntegratorOptions {
            rtol: 1e-10,
            atol: 1e-12,
            output: Output::Times(ts.clone()),
            ..Default::default()
        };
        let tr = integ
            .integrate(p.system.as_ref(), &(p.history)(), 0.0, 4.0, &o)
            .unwrap();
        assert_eq!(tr.len(), ts.len());
        // Derivatives returned with the samples are the extension's derivative.
        let e = max_error(&tr, p.exact.as_ref());
        assert!(e < 1e-9, "{name}: error {e:e}");
        for (i, &t) in tr.times().iter().enumerate() {
            let d = (p.exact)(t + 1e-6)
                .iter()
                .zip((p.exact)(t - 1e-6))
                .map(|(a, b)| (a - b) / 2e-6)
                .collect::<Vec<_>>();
            for (a, b) in tr.derivative(i).iter().zip(&d) {
                assert!((a - b).abs() < 1e-6, "{name} t = {t}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn long_runs_with_many_stored_steps_stay_accurate() {
    // u' = -e^{-tau} u(t - tau), u = e^{-t}, tau = 0.002: the step is capped by the delay, so a
    // run over [0, 6] takes 3000 steps and the store of past steps is compacted repeatedly; the
    // delayed values must still come from the right steps.
    let p = &gallery()[2];
    for name in ["method-of-steps", "method-of-steps-dop853"] {
        let integ = integrator_by_name(name).unwrap();
        let o = IntegratorOptions {
            rtol: 1e-10,
            atol: 1e-14,
            ..Default::default()
        };
        let tr = integ
            .integrate(p.system.as_ref(), &(p.history)(), 0.0, 6.0, &o)
            .unwrap();
        assert!(tr.counts().steps >= 3000, "{name}: {:?}", tr.counts());
        let rel = (tr.final_state()[0] / (-6.0_f64).exp() - 1.0).abs();
        assert!(rel < 1e-9, "{name}: relative error {rel:e}");
    }
}

#[test]
fn history_memory_is_bounded_by_the_delay_not_the_length_of_the_run() {
    // u' = -e^{-0.2} u(t - 0.2), history e^{-t}; only the final state is output, so the only
    // memory that could grow with t_end is the history the integrator keeps.
    struct Decay([f64; 1]);
    impl integrators::DdeSystem for Decay {
        fn dim(&self) -> usize {
            1
        }
        fn delays(&self) -> &[f64] {
            &self.0
        }
        fn rhs(&self, _t: f64, _x: &[f64], d: &[&[f64]], dx: &mut [f64]) {
            dx[0] = -(-0.2f64).exp() * d[0][0];
        }
    }
    let system = Decay([0.2]);
    let history = integrators::History::function(1, |t, out| out[0] = (-t).exp());
    let run = |name: &str, t_end: f64| {
        let options = integrators::IntegratorOptions {
            dt: 0.01,
            rtol: 1e-9,
            atol: 1e-12,
            output: integrators::Output::Times(vec![t_end]),
            ..Default::default()
        };
        integrators::integrator_by_name(name)
            .unwrap()
            .integrate(&system, &history, 0.0, t_end, &options)
            .unwrap()
            .counts()
    };
    // RK4: a ring of ceil(tau / h) + 3 = 23 samples, for 10 s as for 5000 s (500 000 steps).
    let short = run("rk4-hermite", 10.0);
    let long = run("rk4-hermite", 5000.0);
    assert_eq!(long.steps, 500_000);
    assert_eq!(short.peak_history_steps, 23);
    assert_eq!(long.peak_history_steps, 23);
    // Method of steps: the stored dense output stays at most the live window plus one batch of
    // 1024 pruned steps, far below the number of steps taken.
    for name in ["method-of-steps", "method-of-steps-dop853"] {
        let long = run(name, 5000.0);
        let window = run(name, 0.2 * 20.0).steps / 20 + 2; // steps per delay, roughly
        assert!(
            long.steps > 10 * (1024 + 2 * window),
            "{name}: {} steps",
            long.steps
        );
        assert!(
            long.peak_history_steps <= 1024 + 2 * window + 16,
            "{name}: {} steps held, {} per delay",
            long.peak_history_steps,
            window
        );
    }
}
