//! Simulation of the paper's coupled system (design.md §2): RK4-Hermite against the method of
//! steps, the passive absorber against its receptance, and the JiTCDDE reference of
//! `benches/peers/README.md`.

use std::f64::consts::PI;

use integrators::{History, IntegratorError, IntegratorOptions, Output};
use nalgebra::DMatrix;
use num_complex::Complex64;
use spectral::{DelayedTerm, LinearDelaySystem};
use torsional_dr::harmonic::Trend;
use torsional_dr::simulation::{simulate, Forcing, LinearDde, SimulationError};

const KA: f64 = 320.0;
const BA: f64 = 0.01;
const JA: f64 = 0.009;
const K1: f64 = 6420.0;
const B1: f64 = 90.0;
const J1: f64 = 0.045;

fn wn() -> f64 {
    (KA / JA).sqrt()
}

/// `(g_p, g_v, tau)` of the extended DR with `alpha = 1`, branch `l = 2`.
fn tune_extended(w: f64) -> (f64, f64, f64) {
    (KA - JA * w * w, BA, 2.0 * PI / w)
}

/// `(0, g, tau)` of the classical DR, branch `l = 2`.
fn tune_classical(w: f64) -> (f64, f64, f64) {
    let k = KA - JA * w * w;
    (
        0.0,
        ((BA * w).powi(2) + k * k).sqrt() / w,
        (k.atan2(BA * w) + 2.0 * PI) / w,
    )
}

/// The coupled system of design.md §2; no delayed term when `g_v = 0` (passive absorber).
fn coupled(gp: f64, gv: f64, tau: f64) -> LinearDelaySystem {
    let a0 = DMatrix::from_row_slice(
        4,
        4,
        &[
            0.0,
            1.0,
            0.0,
            0.0,
            -(KA - gp) / JA,
            -BA / JA,
            KA / JA,
            BA / JA,
            0.0,
            0.0,
            0.0,
            1.0,
            (KA - gp) / J1,
            BA / J1,
            -(KA + K1) / J1,
            -(BA + B1) / J1,
        ],
    );
    let mut delayed = Vec::new();
    if gv != 0.0 {
        let mut a1 = DMatrix::zeros(4, 4);
        a1[(1, 1)] = gv / JA;
        a1[(3, 1)] = -gv / J1;
        delayed.push(DelayedTerm { tau, matrix: a1 });
    }
    LinearDelaySystem::new(a0, delayed).unwrap()
}

fn forced(sys: &LinearDelaySystem, w: f64) -> LinearDde {
    LinearDde::new(
        sys,
        Some(Forcing {
            b: vec![0.0, 0.0, 0.0, 1.0 / J1],
            amplitude: 1.0,
            omega: w,
        }),
    )
    .unwrap()
}

fn zero_history() -> History {
    History::constant(vec![0.0; 4])
}

/// RK4 options with a step dividing the delay.
fn rk4_options(tau: f64, approx_h: f64, output: Output) -> IntegratorOptions {
    let m = (tau / approx_h).ceil();
    IntegratorOptions {
        dt: tau / m,
        output,
        ..Default::default()
    }
}

fn mos_options(rtol: f64, output: Output) -> IntegratorOptions {
    IntegratorOptions {
        rtol,
        atol: rtol * 1e-2,
        output,
        ..Default::default()
    }
}

/// Largest difference per component relative to the component's largest magnitude.
fn relative_difference(a: &integrators::Trajectory, b: &integrators::Trajectory) -> f64 {
    assert_eq!(a.times(), b.times());
    let mut worst = 0.0_f64;
    for j in 0..4 {
        let (ca, cb) = (a.component(j), b.component(j));
        let scale = ca.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let diff = ca
            .iter()
            .zip(&cb)
            .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
        worst = worst.max(diff / scale);
    }
    worst
}

#[test]
fn rk4_and_method_of_steps_agree_on_the_coupled_system() {
    let times: Vec<f64> = (0..=2000).map(|i| i as f64 * 1e-3).collect();
    let mut cases: Vec<(String, f64, (f64, f64, f64))> = Vec::new();
    for f in [15.0, 30.0, 80.0] {
        let w = 2.0 * PI * f;
        cases.push((format!("extended {f} Hz"), w, tune_extended(w)));
    }
    cases.push(("classical wbar = 1".into(), wn(), tune_classical(wn())));
    for (label, w, (gp, gv, tau)) in cases {
        let dde = forced(&coupled(gp, gv, tau), w);
        let rk4 = simulate(
            &dde,
            "rk4-hermite",
            &zero_history(),
            2.0,
            &rk4_options(tau, 1e-5, Output::Times(times.clone())),
        )
        .unwrap();
        let mos = simulate(
            &dde,
            "method-of-steps",
            &zero_history(),
            2.0,
            &mos_options(1e-12, Output::Times(times.clone())),
        )
        .unwrap();
        let d = relative_difference(&rk4, &mos);
        println!("{label}: tau = {tau:.6}, rk4 {} steps, mos {} steps ({} rejected), relative difference {d:.2e}", rk4.counts().steps, mos.counts().steps, mos.counts().rejected_steps);
        assert!(d < 1e-8, "{label}: {d:e}");
    }
}

/// Least-squares fit `a sin(w t) + b cos(w t)` of component `j` over `t >= t_from`; amplitude
/// (the library's one harmonic fit, without a trend).
fn fitted_amplitude(tr: &integrators::Trajectory, j: usize, w: f64, t_from: f64) -> f64 {
    let (ts, ys): (Vec<f64>, Vec<f64>) = tr
        .times()
        .iter()
        .enumerate()
        .filter(|(_, &t)| t >= t_from)
        .map(|(i, &t)| (t, tr.state(i)[j]))
        .unzip();
    let (a, b) = torsional_dr::harmonic::harmonic_fit_with(&ts, &ys, w, Trend::None)
        .expect("samples span more than one period");
    a.hypot(b)
}

/// `|Theta_1 / F (j w)|` of the passive absorber from the 2x2 frequency response of
/// `J_a th_a'' + b_a (th_a' - th_1') + k_a (th_a - th_1) = 0`,
/// `J_1 th_1'' + b_1 th_1' + k_1 th_1 - b_a (th_a' - th_1') - k_a (th_a - th_1) = f`.
fn receptance(w: f64) -> f64 {
    let jw = Complex64::new(0.0, w);
    let m11 = -JA * w * w + jw * BA + KA;
    let m12 = -(jw * BA + KA);
    let m22 = -J1 * w * w + jw * (BA + B1) + KA + K1;
    let det = m11 * m22 - m12 * m12;
    (m11 / det).norm()
}

#[test]
fn passive_absorber_steady_state_equals_receptance() {
    let sys = coupled(0.0, 0.0, 0.0);
    for (label, w) in [
        ("15 Hz", 2.0 * PI * 15.0),
        ("30 Hz", 2.0 * PI * 30.0),
        ("80 Hz", 2.0 * PI * 80.0),
        ("wbar = 1", wn()),
    ] {
        let dde = forced(&sys, w);
        let period = 2.0 * PI / w;
        let t_end = 60.0;
        let t_from = t_end - 20.0 * period;
        let exact = receptance(w);
        for method in ["rk4-hermite", "method-of-steps"] {
            let opts = if method == "rk4-hermite" {
                IntegratorOptions {
                    dt: period / 400.0,
                    ..Default::default()
                }
            } else {
                let mut o = mos_options(1e-11, Output::Every(1));
                o.max_step = Some(period / 20.0);
                o
            };
            let tr = simulate(&dde, method, &zero_history(), t_end, &opts).unwrap();
            let amp = fitted_amplitude(&tr, 2, w, t_from);
            let rel = (amp - exact).abs() / exact;
            println!("passive {label} {method}: amplitude {amp:.10e}, receptance {exact:.10e}, relative {rel:.2e}");
            assert!(rel < 1e-6, "{label} {method}: {rel:e}");
        }
    }
}

#[test]
fn jitcdde_reference_is_reached() {
    // benches/peers/README.md: wbar = 1, extended DR, F = 1 Nm, zero history, [0, 2] s; computed
    // there by the method of steps with DOP853 at rtol 1e-12.
    let reference = [
        -5.062190348e-04,
        -5.682253989e-01,
        -1.935371062e-06,
        -2.217507492e-04,
    ];
    let scale = [0.00305, 0.576, 7.42e-05, 0.0111];
    let w = wn();
    let (gp, gv, tau) = tune_extended(w);
    let dde = forced(&coupled(gp, gv, tau), w);
    let runs = [
        ("rk4-hermite", rk4_options(tau, 4e-5, Output::Every(1))),
        ("method-of-steps", mos_options(1e-11, Output::Every(1))),
    ];
    for (method, opts) in runs {
        let tr = simulate(&dde, method, &zero_history(), 2.0, &opts).unwrap();
        let x = tr.final_state();
        let err = (0..4)
            .map(|j| (x[j] - reference[j]).abs() / scale[j])
            .fold(0.0, f64::max);
        // The scales quoted with the reference are the components' maxima over [0, 2].
        for (j, &s) in scale.iter().enumerate() {
            let m = tr.component(j).iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            assert!(
                (m - s).abs() < 0.01 * s,
                "{method}: max |x{j}| = {m}, quoted {s}"
            );
        }
        println!(
            "JiTCDDE problem, {method}: error {err:.2e}, {:?}",
            tr.counts()
        );
        assert!(err < 1e-8, "{method}: {err:e}");
    }
}

#[test]
fn zero_delay_is_rejected_when_simulated() {
    let mut a1 = DMatrix::zeros(4, 4);
    a1[(1, 1)] = 1.0;
    let sys = LinearDelaySystem::new(
        coupled(0.0, 0.0, 0.0).a0().clone(),
        vec![DelayedTerm {
            tau: 0.0,
            matrix: a1,
        }],
    )
    .unwrap();
    let dde = LinearDde::new(&sys, None).unwrap();
    for method in integrators::INTEGRATOR_NAMES {
        let e = simulate(
            &dde,
            method,
            &zero_history(),
            1.0,
            &IntegratorOptions::default(),
        )
        .unwrap_err();
        assert!(
            matches!(
                e,
                SimulationError::Integrator(IntegratorError::InvalidDelay { index: 0, .. })
            ),
            "{method}: {e}"
        );
    }
    let bad = LinearDde::new(
        &sys,
        Some(Forcing {
            b: vec![1.0],
            amplitude: 1.0,
            omega: 1.0,
        }),
    );
    assert!(matches!(
        bad,
        Err(SimulationError::ForcingDimension {
            expected: 4,
            found: 1
        })
    ));
    assert!(matches!(
        simulate(
            &dde,
            "euler",
            &zero_history(),
            1.0,
            &IntegratorOptions::default()
        ),
        Err(SimulationError::Integrator(
            IntegratorError::UnknownIntegrator { .. }
        ))
    ));
}

#[test]
fn rhs_matches_the_matrices() {
    use integrators::DdeSystem;
    let (gp, gv, tau) = tune_classical(2.0 * PI * 30.0);
    let sys = coupled(gp, gv, tau);
    let dde = forced(&sys, 3.0);
    let x = [0.1, -0.2, 0.3, 0.4];
    let xd = [-0.5, 0.6, 0.7, -0.8];
    let mut dx = [0.0; 4];
    dde.rhs(0.7, &x, &[&xd], &mut dx);
    let xv = nalgebra::DVector::from_row_slice(&x);
    let xdv = nalgebra::DVector::from_row_slice(&xd);
    let expect = sys.a0() * &xv + &sys.delayed()[0].matrix * &xdv;
    for i in 0..4 {
        let f = if i == 3 {
            (3.0_f64 * 0.7).sin() / J1
        } else {
            0.0
        };
        assert!((dx[i] - expect[i] - f).abs() < 1e-12 * (1.0 + expect[i].abs()));
    }
}
