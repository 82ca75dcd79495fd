//! The one copy of the JiTCDDE problem's reference final state (`docs/data/jitcdde_reference.csv`)
//! against two integrators of different families: RK4 with Hermite history at a fixed small step
//! and the adaptive DOP853 method of steps at a tight tolerance.

use integrators::{History, IntegratorOptions, Output};
use torsional_dr::coupled::CoupledSystem;
use torsional_dr::reference::ReferenceState;
use torsional_dr::simulation::{simulate, Forcing, LinearDde};
use torsional_dr::tuning::extended;
use torsional_dr::Parameters;

fn jitcdde_problem() -> (LinearDde, f64) {
    let p = Parameters::TABLE_1;
    let w = p.natural_frequency();
    let tuning = extended(&p, w, 1.0, 2).unwrap();
    let coupled = CoupledSystem::new(p, tuning);
    let forcing = Forcing {
        b: coupled.forcing_vector(),
        amplitude: 1.0,
        omega: w,
    };
    (
        LinearDde::new(&coupled.linear_system(), Some(forcing)).unwrap(),
        tuning.tau,
    )
}

#[test]
fn reference_file_parses_with_the_resonator_state_names() {
    let r = ReferenceState::jitcdde().unwrap();
    assert_eq!(r.names, torsional_dr::coupled::STATE_NAMES);
    assert_eq!(r.state.len(), 4);
    assert_eq!(r.error(&r.state), 0.0);
    assert!(r.error(&r.state[..3]).is_infinite());
}

#[test]
fn reference_state_holds_for_two_integrators() {
    let r = ReferenceState::jitcdde().unwrap();
    let (dde, tau) = jitcdde_problem();
    let history = History::constant(vec![0.0; 4]);
    let last = Output::Every(usize::MAX);
    let rk4 = IntegratorOptions {
        dt: tau / 1600.0,
        output: last.clone(),
        ..Default::default()
    };
    let tr = simulate(&dde, "rk4-hermite", &history, 2.0, &rk4).unwrap();
    let e = r.error(tr.final_state());
    assert!(e < 1e-9, "rk4-hermite: {e:e}");
    let dop = IntegratorOptions {
        rtol: 1e-11,
        atol: 1e-13,
        output: last,
        ..Default::default()
    };
    let tr = simulate(&dde, "method-of-steps-dop853", &history, 2.0, &dop).unwrap();
    // 10 significant digits in the file: about 1e-10 of each scale.
    let e = r.error(tr.final_state());
    assert!(e < 3e-10, "method-of-steps-dop853: {e:e}");
}

#[test]
fn damaged_reference_is_a_typed_error_naming_the_line() {
    for (text, needle) in [
        ("component,state,scale\nth_a,1.0\n", "line 2"),
        ("# c\ncomponent,state,scale\nth_a,x,1\n", "line 3"),
        ("component,state,scale\nth_a,1,0\n", "positive"),
        ("component,state,scale\nth_a,nan,1\n", "finite"),
        ("component,state,scale\n", "no rows"),
    ] {
        let e = ReferenceState::parse("test.csv", text)
            .unwrap_err()
            .to_string();
        assert!(e.contains("test.csv") && e.contains(needle), "{e}");
    }
}
