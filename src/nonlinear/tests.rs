//! Unit tests of the nonlinear model: the compiled right-hand side against the interpreted
//! expressions, the grouping of delays by value, and the Jacobians against hand derivatives.

use integrators::DdeSystem;

use super::*;
use crate::expr::{parse, Bindings, Parameters};

fn params(text: &str) -> Parameters {
    Parameters::from_toml(&toml::from_str(text).unwrap()).unwrap()
}

fn system(states: &[&str], equations: &[&str], p: &str) -> NonlinearSystem {
    NonlinearSystem::new(
        states.iter().map(|s| s.to_string()).collect(),
        equations.iter().map(|s| s.to_string()).collect(),
        params(p),
    )
    .unwrap()
}

#[test]
fn compiled_rhs_equals_the_interpreted_expressions() {
    let eqs = [
        "a * x(t - tau) / (1 + x(t - tau)^3) - y^2 + sin(x)",
        "-y(t - 2 * tau) * exp(-x) + x(t - tau - 1)^-2 + abs(y) ^ 1.5",
    ];
    let sys = system(&["x", "y"], &eqs, "a = 1.7\ntau = 0.4\n");
    assert_eq!(sys.delay_values(), &[0.4, 0.8, 1.4]);
    let (x, y) = (-0.6, 1.3);
    let lag = [[0.9, -0.2], [0.3, -1.1], [-0.7, 0.5]];
    let mut dx = [0.0; 2];
    let lag_refs: Vec<&[f64]> = lag.iter().map(|l| l.as_slice()).collect();
    sys.rhs(0.0, &[x, y], &lag_refs, &mut dx);
    let env = Bindings::new()
        .with("a", 1.7)
        .with("tau", 0.4)
        .with_current("x", x)
        .with_current("y", y)
        .with_delayed("x", 0.4, lag[0][0])
        .with_delayed("y", 0.8, lag[1][1])
        .with_delayed("x", 1.4, lag[2][0]);
    for (i, e) in eqs.iter().enumerate() {
        let interpreted = parse(e).unwrap().eval(&env).unwrap();
        assert!(
            (dx[i] - interpreted).abs() < 1e-14,
            "{e}: {} vs {interpreted}",
            dx[i]
        );
    }
    // By hand: f0 = 1.7 * 0.9 / (1 + 0.729) - 1.69 + sin(-0.6).
    let by_hand = 1.7 * 0.9 / 1.729 - 1.69 + (-0.6f64).sin();
    assert!((dx[0] - by_hand).abs() < 1e-14);
}

#[test]
fn delays_of_equal_value_share_one_jacobian_and_zero_delays_join_a0() {
    // tau1 = tau2 numerically: one delay; x(t - z) with z = 0 is the current value.
    let sys = system(
        &["x"],
        &["2 * x(t - tau1) + 3 * x(t - tau2) - 5 * x(t - z) + x(t - 1)^2"],
        "tau1 = 0.5\ntau2 = \"1 / 2\"\nz = 0\n",
    );
    assert_eq!(sys.delay_values(), &[0.5, 1.0]);
    let (a0, ak) = sys.jacobians(&[0.7]);
    assert_eq!(a0[(0, 0)], -5.0);
    assert_eq!(ak[0][(0, 0)], 5.0);
    assert!((ak[1][(0, 0)] - 1.4).abs() < 1e-15);
    // (2 + 3 - 5) x + x^2 at x = 0.7.
    assert!((sys.residual(&[0.7])[0] - 0.49).abs() < 1e-15);
    let lin = linearise(&sys, &[0.0]).unwrap();
    // At x = 0 the x(t - 1)^2 term has a zero Jacobian and is left out.
    assert_eq!(lin.delays(), vec![0.5]);
    // Setting tau1 to 0 moves its term into A0.
    let moved = sys.with_parameter("tau1", 0.0).unwrap();
    let (a0, ak) = moved.jacobians(&[0.7]);
    assert_eq!(moved.delay_values(), &[0.5, 1.0]);
    assert_eq!(a0[(0, 0)], -3.0);
    assert_eq!(ak[0][(0, 0)], 3.0);
}

#[test]
fn newton_on_a_two_state_system() {
    // x' = y(t - 1) - x^2, y' = 2 - x - y: x* solves x^2 + x - 2 = 0, so 1 or -2.
    let sys = system(&["x", "y"], &["y(t - 1) - x^2", "2 - x - y"], "");
    let eq = equilibrium(&sys, &[0.8, 0.8], &NewtonOptions::default()).unwrap();
    assert!((eq.state[0] - 1.0).abs() < 1e-15 && (eq.state[1] - 1.0).abs() < 1e-15);
    let eq = equilibrium(&sys, &[-3.0, 4.0], &NewtonOptions::default()).unwrap();
    assert!((eq.state[0] + 2.0).abs() < 1e-15 && (eq.state[1] - 4.0).abs() < 1e-14);
    // A singular Jacobian at the guess (x = -1/2: 2x + 1 = 0) is a numerical failure.
    let err = equilibrium(&sys, &[-0.5, 2.5], &NewtonOptions::default()).unwrap_err();
    assert!(matches!(err, NonlinearError::Newton { .. }), "{err}");
    assert!(!err.is_input_error());
}

/// A ring of 300 units `x_i' = -x_i + 0.5 tanh(x_{i-1}(t - 1))`: the equilibrium 0, `A0 = -I`
/// and `A_1 = 0.5` on the cyclic subdiagonal, `0.5 sech^2` at a non-zero state.
#[test]
fn a_large_ring_has_sparse_exact_jacobians() {
    let n = 300;
    let states: Vec<String> = (0..n).map(|i| format!("u{i}")).collect();
    let equations: Vec<String> = (0..n)
        .map(|i| format!("-u{i} + 0.5 * tanh(u{}(t - 1))", (i + n - 1) % n))
        .collect();
    let sys = NonlinearSystem::new(states, equations, Parameters::new()).unwrap();
    let eq = equilibrium(&sys, &vec![0.05; n], &NewtonOptions::default()).unwrap();
    assert!(eq.state.iter().all(|v| v.abs() < 1e-15));
    let x: Vec<f64> = (0..n).map(|i| 0.01 * i as f64).collect();
    let (a0, ak) = sys.jacobians(&x);
    assert_eq!(ak.len(), 1);
    for i in 0..n {
        let prev = (i + n - 1) % n;
        assert_eq!(a0[(i, i)], -1.0);
        let sech2 = 1.0 - x[prev].tanh().powi(2);
        assert!((ak[0][(i, prev)] - 0.5 * sech2).abs() < 1e-15);
    }
    assert_eq!(a0.iter().filter(|v| **v != 0.0).count(), n);
    assert_eq!(ak[0].iter().filter(|v| **v != 0.0).count(), n);
}
