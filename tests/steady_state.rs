//! The delayed resonator's defining property: at its tuned frequency the primary does not move.
//! Checked against a 2 x 2 frequency response written out by hand here (not the code's
//! characteristic matrix), and by simulation after the transient.

use std::f64::consts::PI;

mod common;

use common::fitted_amplitude;
use integrators::{integrator_by_name, History, IntegratorOptions, Output};
use num_complex::Complex64;
use torsional_dr::coupled::{CoupledSystem, THETA_1};
use torsional_dr::simulation::{default_step, forced_coupled_system};
use torsional_dr::tuning::{extended, passive};
use torsional_dr::{Parameters, Tuning};

/// `|Theta_1 / F|` at `s = j w` from eqs. 12-13 in the Laplace domain:
/// `[CE_a(s), -(b_a s + k_a)] [Th_a] = [0]`,
/// `[-(b_a s + k_a - g_v s e^{-s tau} - g_p), J_1 s^2 + (b_a + b_1) s + k_a + k_1] [Th_1] = [F]`,
/// with `CE_a(s) = J_a s^2 + b_a s + k_a - g_v s e^{-s tau} - g_p` (eq. 8).
fn receptance_by_hand(p: &Parameters, t: &Tuning, w: f64) -> f64 {
    let s = Complex64::new(0.0, w);
    let e = (-s * t.tau).exp();
    let ce_a = p.j_a * s * s + p.b_a * s + p.k_a - t.g_v * s * e - t.g_p;
    let a12 = -(p.b_a * s + p.k_a);
    let a21 = -(p.b_a * s + p.k_a - t.g_v * s * e - t.g_p);
    let a22 = p.j_1 * s * s + (p.b_a + p.b_1) * s + p.k_a + p.k_1;
    (ce_a / (ce_a * a22 - a12 * a21)).norm()
}

#[test]
fn extended_dr_cancels_the_primary_at_its_tuned_frequency() {
    let p = Parameters::TABLE_1;
    for hz in [15.0, 30.0, 80.0] {
        let w = 2.0 * PI * hz;
        let dr = extended(&p, w, 1.0, 2).unwrap();
        let pa = passive(&p, w).unwrap();
        let passive_amp = receptance_by_hand(&p, &pa, w);
        let by_hand = receptance_by_hand(&p, &dr, w);
        let by_code = CoupledSystem::new(p, dr).receptance(w);
        assert!(
            by_hand < 1e-6 * passive_amp,
            "{hz} Hz: {by_hand} vs {passive_amp}"
        );
        assert!(
            by_code < 1e-6 * passive_amp,
            "{hz} Hz: {by_code} vs {passive_amp}"
        );
        // Off the tuned frequency both agree to rounding.
        for f in [0.7 * w, 1.3 * w] {
            let a = receptance_by_hand(&p, &dr, f);
            let b = CoupledSystem::new(p, dr).receptance(f);
            assert!((a - b).abs() < 1e-10 * a, "{hz} Hz at {f}: {a} vs {b}");
        }
        let pc = CoupledSystem::new(p, pa).receptance(w);
        assert!((pc - passive_amp).abs() < 1e-12 * passive_amp);
    }
}

#[test]
fn simulation_after_the_transient_agrees() {
    let p = Parameters::TABLE_1;
    let hz = 30.0;
    let w = 2.0 * PI * hz;
    let period = 1.0 / hz;
    let t_end = 12.0;
    let amplitude = |t: Tuning| {
        let cs = CoupledSystem::new(p, t);
        let dde = forced_coupled_system(&cs, 1.0).unwrap();
        let opts = IntegratorOptions {
            dt: default_step(&cs.linear_system()),
            output: Output::Times(
                (0..400)
                    .map(|i| t_end - 10.0 * period * (1.0 - i as f64 / 399.0))
                    .collect(),
            ),
            ..IntegratorOptions::default()
        };
        let traj = integrator_by_name("rk4-hermite")
            .unwrap()
            .integrate(&dde, &History::constant(vec![0.0; 4]), 0.0, t_end, &opts)
            .unwrap();
        let samples: Vec<(f64, f64)> = traj
            .times()
            .iter()
            .enumerate()
            .map(|(i, &t)| (t, traj.state(i)[THETA_1]))
            .collect();
        fitted_amplitude(&samples, w)
    };
    let passive_amp = amplitude(passive(&p, w).unwrap());
    let oracle = receptance_by_hand(&p, &passive(&p, w).unwrap(), w);
    assert!(
        (passive_amp - oracle).abs() < 1e-5 * oracle,
        "{passive_amp} vs {oracle}"
    );
    let dr_amp = amplitude(extended(&p, w, 1.0, 2).unwrap());
    assert!(dr_amp < 1e-6 * passive_amp, "{dr_amp} vs {passive_amp}");
}
