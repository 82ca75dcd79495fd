//! The two crates against each other: the decay rate and frequency of a simulated free transient
//! of the coupled system (`integrators`) equal the certified rightmost root (`spectral`).
//!
//! After the faster modes have died out, samples `y_k = x(t_0 + k d)` of one state satisfy the
//! two-term recurrence `y_{k+2} = p y_{k+1} + q y_k` with `q = -|z|^2`, `p = 2 Re z`,
//! `z = e^{lambda d}` (Prony's method); the least-squares `(p, q)` give
//! `Re lambda = ln(-q) / (2 d)` and `Im lambda = acos(p / (2 |z|)) / d`, with no use of the
//! characteristic equation.

use std::f64::consts::PI;

use integrators::{integrator_by_name, History, IntegratorOptions, Output};
use spectral::roots::Problem;
use torsional_dr::coupled::{CoupledSystem, THETA_A};
use torsional_dr::simulation::{default_step, LinearDde};
use torsional_dr::stability::{abscissa, AbscissaMethod};
use torsional_dr::tuning::{tune, Variant};
use torsional_dr::Parameters;

fn prony(samples: &[f64], d: f64) -> (f64, f64) {
    let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for w in samples.windows(3) {
        let (y0, y1, y2) = (w[0], w[1], w[2]);
        a11 += y1 * y1;
        a12 += y1 * y0;
        a22 += y0 * y0;
        b1 += y2 * y1;
        b2 += y2 * y0;
    }
    let det = a11 * a22 - a12 * a12;
    let p = (b1 * a22 - b2 * a12) / det;
    let q = (a11 * b2 - a12 * b1) / det;
    let modulus = (-q).sqrt();
    ((-q).ln() / (2.0 * d), (p / (2.0 * modulus)).acos() / d)
}

#[test]
fn free_transient_decays_at_the_certified_abscissa() {
    let p = Parameters::TABLE_1;
    let cases = [
        (Variant::Extended, 15.0),
        (Variant::Extended, 30.0),
        (Variant::Extended, 80.0),
        (Variant::Classical, 30.0),
    ];
    for (variant, hz) in cases {
        let t = tune(&p, variant, 2.0 * PI * hz, 1.0, 2).unwrap();
        let cs = CoupledSystem::new(p, t);
        let sys = cs.linear_system();
        let a = abscissa(&Problem::from_system(sys.clone()), AbscissaMethod::Spectral).unwrap();
        assert!(a.certified && a.stable == Some(true));
        let lambda = a
            .rightmost
            .expect("a retarded problem has a rightmost root")
            .value;
        // Free motion from a displaced absorber; sample well after the fast modes (Re < -20).
        let d = 2.0 * PI / lambda.im / 16.0;
        let t0 = 1.0;
        let times: Vec<f64> = (0..400).map(|k| t0 + k as f64 * d).collect();
        let t_end = *times.last().unwrap();
        let options = IntegratorOptions {
            dt: default_step(&sys),
            output: Output::Times(times),
            ..IntegratorOptions::default()
        };
        let traj = integrator_by_name("rk4-hermite")
            .unwrap()
            .integrate(
                &LinearDde::new(&sys, None).unwrap(),
                &History::constant(vec![1e-3, 0.0, 0.0, 0.0]),
                0.0,
                t_end,
                &options,
            )
            .unwrap();
        let y = traj.component(THETA_A);
        let (re, im) = prony(&y, d);
        println!(
            "{variant} {hz} Hz: simulated {re:.10} {im:.8}i, certified rightmost {:.10} {:.8}i",
            lambda.re, lambda.im
        );
        assert!(
            (re - lambda.re).abs() < 1e-3 * lambda.re.abs(),
            "{variant} {hz} Hz: simulated decay rate {re} vs certified abscissa {}",
            lambda.re
        );
        assert!(
            (im - lambda.im).abs() < 1e-6 * lambda.im,
            "{variant} {hz} Hz: simulated frequency {im} vs {}",
            lambda.im
        );
    }
}
