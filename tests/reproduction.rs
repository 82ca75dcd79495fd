//! The numbers of `docs/reproduction.md` that are not from the stability sweep: steady-state
//! amplitudes of `th_1` at 15, 30 and 80 Hz for the passive absorber, the classical DR and the
//! extended DR, from simulation and from the receptance, and how long the transient takes to fall
//! to 1 %. Each is asserted against an independent computation; run with
//! `cargo test --release --test reproduction -- --nocapture` to print the table.

use std::f64::consts::PI;

mod common;

use common::fitted_amplitude;
use integrators::{integrator_by_name, History, IntegratorOptions, Output};
use spectral::roots::Problem;
use torsional_dr::coupled::{CoupledSystem, THETA_1};
use torsional_dr::simulation::{default_step, forced_coupled_system};
use torsional_dr::stability::{abscissa, AbscissaMethod};
use torsional_dr::tuning::{tune, Variant};
use torsional_dr::Parameters;

struct Case {
    hz: f64,
    variant: Variant,
    abscissa: f64,
    stable: bool,
    receptance: f64,
    simulated: Option<f64>,
    to_one_percent: Option<f64>,
}

fn run_case(hz: f64, variant: Variant) -> Case {
    let p = Parameters::TABLE_1;
    let w = 2.0 * PI * hz;
    let t = tune(&p, variant, w, 1.0, 2).unwrap();
    let cs = CoupledSystem::new(p, t);
    let sys = cs.linear_system();
    let a = abscissa(&Problem::from_system(sys.clone()), AbscissaMethod::Spectral).unwrap();
    let stable = a.stable.expect("certified");
    let receptance = cs.receptance(w);
    if !stable {
        return Case {
            hz,
            variant,
            abscissa: a.abscissa,
            stable,
            receptance,
            simulated: None,
            to_one_percent: None,
        };
    }
    // Long enough for the slowest mode to fall by e^{-20}.
    let t_end = (20.0 / a.abscissa.abs()).max(2.0);
    let dt = default_step(&sys);
    let opts = IntegratorOptions {
        dt,
        output: Output::Every(4),
        ..IntegratorOptions::default()
    };
    let traj = integrator_by_name("rk4-hermite")
        .unwrap()
        .integrate(
            &forced_coupled_system(&cs, 1.0).unwrap(),
            &History::constant(vec![0.0; 4]),
            0.0,
            t_end,
            &opts,
        )
        .unwrap();
    let samples: Vec<(f64, f64)> = traj
        .times()
        .iter()
        .enumerate()
        .map(|(i, &t)| (t, traj.state(i)[THETA_1]))
        .collect();
    let period = 1.0 / hz;
    let tail: Vec<(f64, f64)> = samples
        .iter()
        .copied()
        .filter(|s| s.0 >= t_end - 20.0 * period)
        .collect();
    let simulated = fitted_amplitude(&tail, w);
    // The transient: th_1 minus its steady state X sin(w t + phi) (from the frequency response).
    let x = cs.frequency_response(w).unwrap()[THETA_1];
    let transient: Vec<(f64, f64)> = samples
        .iter()
        .map(|&(t, y)| {
            (
                t,
                (y - (x * num_complex::Complex64::new(0.0, w * t).exp()).im).abs(),
            )
        })
        .collect();
    let peak = transient.iter().map(|s| s.1).fold(0.0, f64::max);
    // The last time the transient exceeds 1 % of its peak.
    let to_one_percent = transient
        .iter()
        .rev()
        .find(|s| s.1 > 0.01 * peak)
        .map(|s| s.0);
    Case {
        hz,
        variant,
        abscissa: a.abscissa,
        stable,
        receptance,
        simulated: Some(simulated),
        to_one_percent,
    }
}

#[test]
fn steady_state_amplitudes_and_transients() {
    println!("| f (Hz) | configuration | certified abscissa (1/s) | receptance amplitude (rad) | simulated amplitude (rad) | transient to 1 % (s) | ln(100)/abscissa (s) |");
    println!("|---|---|---|---|---|---|---|");
    for hz in [15.0, 30.0, 80.0] {
        let passive = run_case(hz, Variant::Passive);
        for variant in [Variant::Passive, Variant::Classical, Variant::Extended] {
            let c = run_case(hz, variant);
            let fmt = |v: Option<f64>, d: &str| v.map_or(d.to_string(), |x| format!("{x:.3e}"));
            println!(
                "| {} | {} | {:+.4} | {} | {} | {} | {} |",
                c.hz,
                c.variant,
                c.abscissa,
                if c.stable {
                    format!("{:.3e}", c.receptance)
                } else {
                    "(unstable: none)".into()
                },
                fmt(c.simulated, "grows without bound"),
                c.to_one_percent.map_or("-".into(), |t| format!("{t:.2}")),
                if c.stable {
                    format!("{:.2}", 100f64.ln() / c.abscissa.abs())
                } else {
                    "-".into()
                },
            );
            if let Some(sim) = c.simulated {
                // Simulation after the transient against the receptance (1 N m forcing).
                let scale = passive.receptance;
                assert!(
                    (sim - c.receptance).abs() < 1e-5 * scale,
                    "{hz} Hz {variant}: simulated {sim} vs receptance {}",
                    c.receptance
                );
                // The slowest mode bounds how long the transient lasts (it may be excited so
                // little that the transient is over much sooner).
                let predicted = 100f64.ln() / c.abscissa.abs();
                let measured = c.to_one_percent.unwrap();
                assert!(
                    measured < 1.5 * predicted,
                    "{hz} Hz {variant}: 1 % after {measured} s, predicted {predicted} s"
                );
            }
            if variant == Variant::Extended {
                assert!(c.stable, "the extended DR is stable at {hz} Hz");
                assert!(c.receptance < 1e-6 * passive.receptance);
            }
        }
    }
}
