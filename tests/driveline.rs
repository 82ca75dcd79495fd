//! The driveline of Figs. 7-8 (`src/driveline/`): every check against an oracle computed here
//! (the road-load formula, the frequency response `M(j w)^{-1} B`, a finite-difference
//! Jacobian, two independent certified abscissa methods).

use std::f64::consts::PI;

use integrators::DdeSystem;
use nalgebra::DVector;
use num_complex::Complex64;
use spectral::roots::Problem;
use torsional_dr::driveline::{
    harmonic_fit, Control, Driveline, DrivelineParams, DIM, OUTPUT_RPM, RIPPLE_HZ, TH_R, W_1, W_E,
    W_L,
};
use torsional_dr::stability::{abscissa, AbscissaMethod};
use torsional_dr::tuning;

/// RK4 step: the delay 2 pi / w = 25 ms over 100.
const DT: f64 = 0.025 / 100.0;

fn omega() -> f64 {
    2.0 * PI * RIPPLE_HZ
}

fn paper(control: Control) -> Driveline {
    Driveline::paper_case(None)
        .unwrap()
        .with_control(control)
        .unwrap()
}

fn dr_tuning() -> tuning::Tuning {
    tuning::extended(&DrivelineParams::default().table_1, omega(), 1.0, 2).unwrap()
}

/// Road-load torque referred to the engine, from the textbook formula
/// `F = C_rr m g + rho C_d A v^2 / 2` at `v = r_w w_1 / i_f` (Gillespie ch. 4).
fn road_load_engine_torque(p: &DrivelineParams, w_1: f64) -> f64 {
    let v = p.r_w * w_1 / p.i_f;
    let force = p.c_rr * p.mass * p.gravity + 0.5 * p.rho * p.c_d * p.area * v * v;
    force * p.r_w / (p.i_f * p.i_t)
}

#[test]
fn mean_torque_balances_the_road_load_and_the_speed_holds() {
    let d = paper(Control::Off).with_ripple(0.0).unwrap();
    let p = *d.params();
    let op = *d.operating_point();
    let w_1 = OUTPUT_RPM * 2.0 * PI / 60.0;
    assert!((op.output_speed - w_1).abs() < 1e-12 * w_1);
    let oracle = road_load_engine_torque(&p, w_1);
    assert!(
        (op.t_mean - oracle).abs() < 1e-12 * oracle,
        "T_mean {} vs road load {oracle}",
        op.t_mean
    );
    // 4th gear at 1170 rpm: about 33 km/h, engine at 1203 rpm.
    assert!((op.vehicle_speed * 3.6 - 33.3).abs() < 0.1);
    let run = d.simulate(3.0, DT).unwrap();
    let tr = &run.trajectory;
    for i in 0..tr.len() {
        let x = tr.state(i);
        assert!(
            (x[W_1] - w_1).abs() < 1e-9 * w_1,
            "w_1 drifts at t = {}",
            tr.times()[i]
        );
        assert!((x[W_L] - w_1).abs() < 1e-9 * w_1);
        assert!((x[W_E] - p.i_t * w_1).abs() < 1e-9 * w_1);
    }
    // A mean torque 1 % off the road load does not hold the speed: the check above is not empty.
    let mut dx = [0.0; DIM];
    let mut x = op.state;
    x[0] *= 1.01; // clutch twist 1 % up: 1 % more torque into the gearbox
    d.rhs(0.0, &x, &[], &mut dx);
    assert!(dx[W_1] > 1.0);
}

/// The complex amplitude of the state at the ripple, `M(j w)^{-1} B T_ripple`, from the
/// characteristic matrix of the linearisation.
fn linear_response(d: &Driveline, dr_on: bool) -> Vec<Complex64> {
    let (amp, w) = d.ripple();
    let m = d
        .linear_system(dr_on)
        .characteristic_matrix(Complex64::new(0.0, w));
    let mut b = DVector::from_element(DIM, Complex64::new(0.0, 0.0));
    b[W_E] = Complex64::new(amp / d.params().j_e, 0.0);
    m.lu().solve(&b).unwrap().iter().copied().collect()
}

/// Steady-state amplitude of component `j` at the ripple over the last 2 s of a 10 s run.
fn simulated_amplitude(d: &Driveline, j: usize) -> f64 {
    let run = d.simulate(10.0, DT).unwrap();
    let tr = &run.trajectory;
    let idx: Vec<usize> = (0..tr.len()).filter(|&i| tr.times()[i] >= 8.0).collect();
    let ts: Vec<f64> = idx.iter().map(|&i| tr.times()[i]).collect();
    let ys: Vec<f64> = idx.iter().map(|&i| tr.state(i)[j]).collect();
    let (a, b) = harmonic_fit(&ts, &ys, omega());
    a.hypot(b)
}

#[test]
fn dr_cancels_the_ripple_at_the_output_shaft_and_both_match_the_frequency_response() {
    let off = paper(Control::Off);
    let on = paper(Control::On(dr_tuning()));
    let off_w1 = simulated_amplitude(&off, W_1);
    let lin_off = linear_response(&off, false);
    let rel = (off_w1 - lin_off[W_1].norm()).abs() / lin_off[W_1].norm();
    assert!(
        rel < 1e-4,
        "DR off: sim {off_w1} vs linear {} (rel {rel:e})",
        lin_off[W_1].norm()
    );

    let on_w1 = simulated_amplitude(&on, W_1);
    let lin_on = linear_response(&on, true);
    // The pure-resonator property: the linear response of w_1 at the tuned frequency is zero
    // (to round-off), and the simulation's is far below the passive absorber's.
    assert!(lin_on[W_1].norm() < 1e-12 * lin_off[W_1].norm());
    assert!(
        on_w1 < 1e-3 * off_w1,
        "DR on: w_1 amplitude {on_w1:e} vs DR off {off_w1:e}"
    );
    assert!((on_w1 - lin_on[W_1].norm()).abs() < 1e-4 * off_w1);
    // The absorber carries the motion instead: its relative angle matches M^{-1} B.
    let on_thr = simulated_amplitude(&on, TH_R);
    let rel_thr = (on_thr - lin_on[TH_R].norm()).abs() / lin_on[TH_R].norm();
    eprintln!(
        "w_1 at 40 Hz: DR off sim {off_w1:e} linear {:e} (rel {rel:e}); DR on sim {on_w1:e} \
         linear {:e}; th_r DR on sim {on_thr:e} (rel {rel_thr:e})",
        lin_off[W_1].norm(),
        lin_on[W_1].norm()
    );
    let rel = rel_thr;
    assert!(
        rel < 1e-4,
        "DR on: th_r sim {on_thr} vs linear {} (rel {rel:e})",
        lin_on[TH_R].norm()
    );
}

#[test]
fn linearisation_matches_a_finite_difference_jacobian() {
    let d = paper(Control::On(dr_tuning()));
    let x0 = d.operating_point().state;
    let (a0, a1) = d.matrices(true);
    let f = |x: &[f64; DIM], xd: &[f64; DIM]| {
        let mut dx = [0.0; DIM];
        d.rhs(0.0, x, &[xd], &mut dx);
        dx
    };
    let f0 = f(&x0, &x0);
    assert!(
        f0.iter().all(|v| v.abs() < 1e-9),
        "the operating point is not an equilibrium: {f0:?}"
    );
    for j in 0..DIM {
        let h = 1e-6 * x0[j].abs().max(1.0);
        let (mut xp, mut xm) = (x0, x0);
        xp[j] += h;
        xm[j] -= h;
        let (fp, fm) = (f(&xp, &x0), f(&xm, &x0));
        let (gp, gm) = (f(&x0, &xp), f(&x0, &xm));
        for i in 0..DIM {
            let jac = (fp[i] - fm[i]) / (2.0 * h);
            let jac_d = (gp[i] - gm[i]) / (2.0 * h);
            let tol = 1e-7 * a0[(i, j)].abs().max(1.0);
            assert!(
                (jac - a0[(i, j)]).abs() < tol,
                "A0[{i}][{j}] = {} vs FD {jac}",
                a0[(i, j)]
            );
            assert!(
                (jac_d - a1[(i, j)]).abs() < tol,
                "A1[{i}][{j}] = {} vs FD {jac_d}",
                a1[(i, j)]
            );
        }
    }
    // The linearised aero drag on its own, against the derivative of the road-load formula.
    let p = *d.params();
    let w = d.operating_point().output_speed;
    let h = 1e-4;
    let c_fd = (road_load_engine_torque(&p, w + h) - road_load_engine_torque(&p, w - h))
        / (2.0 * h)
        * p.i_t;
    assert!((d.operating_point().road_damping - c_fd).abs() < 1e-8 * c_fd);
}

#[test]
fn linearised_loops_are_certified_stable_by_both_methods() {
    let d = paper(Control::On(dr_tuning()));
    for dr_on in [true, false] {
        let problem = Problem::from_system(d.linear_system(dr_on));
        let s = abscissa(&problem, AbscissaMethod::Spectral).unwrap();
        let q = abscissa(&problem, AbscissaMethod::Qpmr).unwrap();
        assert!(s.certified && q.certified, "dr_on = {dr_on}: not certified");
        assert_eq!(s.stable, Some(true), "dr_on = {dr_on}");
        assert_eq!(q.stable, Some(true), "dr_on = {dr_on}");
        assert!(
            (s.abscissa - q.abscissa).abs() < 1e-9,
            "dr_on = {dr_on}: spectral {} vs qpmr {}",
            s.abscissa,
            q.abscissa
        );
    }
}

#[test]
fn switched_run_joins_the_passive_and_the_dr_segments() {
    let t_on = 1.5;
    let d = Driveline::paper_case(Some(t_on)).unwrap();
    let passive = paper(Control::Off);
    let a = d.simulate(2.0, DT).unwrap().trajectory;
    let b = passive.simulate(2.0, DT).unwrap().trajectory;
    assert_eq!(a.len(), b.len());
    for i in 0..a.len() {
        let t = a.times()[i];
        assert!((t - b.times()[i]).abs() < 1e-12);
        let diff = (a.state(i)[W_1] - b.state(i)[W_1]).abs();
        if t <= t_on {
            assert!(diff < 1e-12, "before t_on the runs differ at t = {t}");
        }
    }
    assert!((a.state(a.len() - 1)[TH_R] - b.state(b.len() - 1)[TH_R]).abs() > 1e-6);
}
