//! Tests of the bifurcation module against closed forms: Wright's equation (Hopf at
//! `alpha = pi/2`, `omega = pi/2`, its first Lyapunov coefficient and the amplitude law of its
//! orbits, Hassard, Kazarinoff & Wan 1981, sec. 4.2), a cubic delayed feedback (a Lyapunov
//! coefficient by hand), and `x' = p - x(t - 1)^2` (a fold at `p = 0`, a Hopf point at
//! `p = pi^2 / 16`).

use std::f64::consts::PI;

use super::*;
use crate::expr::Parameters;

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

fn wright() -> NonlinearSystem {
    system(&["y"], &["-alpha * y(t - 1) * (1 + y)"], "alpha = 1.0")
}

/// Wright's `c1` by hand (module docs of `normal_form`, `v = 1`): `h11 = 0`,
/// `h20 = 2 alpha i / Delta(2 i omega)`, `c1 = alpha (0.4 - 1.2 i) / (2 (1 + i pi / 2))`.
#[test]
fn wright_lyapunov_coefficient_equals_the_closed_form() {
    let s = wright().with_parameter("alpha", PI / 2.0).unwrap();
    let nf = hopf_normal_form(&s, &[0.0], PI / 2.0).unwrap();
    let alpha = PI / 2.0;
    let c1 = Complex64::new(0.4, -1.2) * alpha / (2.0 * Complex64::new(1.0, PI / 2.0));
    assert!((nf.c1 - c1).norm() < 1e-12, "{} vs {c1}", nf.c1);
    assert!((nf.lyapunov - c1.re / (PI / 2.0)).abs() < 1e-12);
    assert!(nf.lyapunov < 0.0, "Wright's Hopf point is supercritical");
    // The amplitude law: alpha - pi/2 = (3 pi - 2) / 40 eps^2 for the amplitude eps of y
    // (y = 2 |z| cos), |z|^2 = -mu Re lambda' / Re c1 with lambda' = (pi/2 + i) / (1 + pi^2/4).
    let re_lambda_prime = (PI / 2.0) / (1.0 + PI * PI / 4.0);
    let mu_over_eps2 = -nf.c1.re / (4.0 * re_lambda_prime);
    assert!((mu_over_eps2 - (3.0 * PI - 2.0) / 40.0).abs() < 1e-12);
}

/// `y' = -alpha y(t - 1) + beta y(t - 1)^3` at `alpha = pi/2`: `B = 0`, `C = 6 beta`, so
/// `c1 = 1/2 (6 beta e^{-i omega}) / (1 + i pi / 2) = -3 beta i / (1 + i pi / 2)`.
#[test]
fn cubic_feedback_lyapunov_coefficient_equals_the_closed_form() {
    for beta in [-0.7, 0.3] {
        let s = system(
            &["y"],
            &["-alpha * y(t - 1) + beta * y(t - 1)^3"],
            &format!("alpha = {}\nbeta = {beta}", PI / 2.0),
        );
        let nf = hopf_normal_form(&s, &[0.0], PI / 2.0).unwrap();
        let c1 = Complex64::new(0.0, -3.0 * beta) / Complex64::new(1.0, PI / 2.0);
        assert!((nf.c1 - c1).norm() < 1e-12, "{} vs {c1}", nf.c1);
        // Re c1 = -3 beta (pi/2) / (1 + pi^2/4): supercritical for beta > 0.
        assert_eq!(nf.lyapunov < 0.0, beta > 0.0);
    }
}

/// A planar ODE in Hopf normal form `z' = (mu + i) z - z |z|^2`, `z = x + i y` (Kuznetsov,
/// sec. 3.4), written with a delayed term `x(t - 1) - x(t - 1)` so that it is formally a DDE.
/// With the unit eigenvector `q = (1, -i)/sqrt 2`, `x + i y = sqrt 2 w` for the coordinate `w`
/// along `q`, so `w' = i w - 2 w |w|^2`: `c1 = -2`.
#[test]
fn normal_form_ode_gives_c1_minus_two() {
    let s = system(
        &["x", "y"],
        &[
            "mu * x - y - x * (x^2 + y^2) + x(t - 1) - x(t - 1)",
            "x + mu * y - y * (x^2 + y^2)",
        ],
        "mu = 0.0",
    );
    let nf = hopf_normal_form(&s, &[0.0, 0.0], 1.0).unwrap();
    assert!((nf.c1.re + 2.0).abs() < 1e-12, "{}", nf.c1);
    assert!((nf.lyapunov + 2.0).abs() < 1e-12);
}

#[test]
fn wright_branch_has_its_hopf_point_at_pi_over_2() {
    let b = continue_equilibria(
        &wright(),
        "alpha",
        &[0.0],
        1.0,
        2.5,
        &ContinuationOptions::default(),
    )
    .unwrap();
    let first = b.points.first().unwrap();
    let last = b.points.last().unwrap();
    assert_eq!(first.point.parameter, 1.0);
    assert_eq!(last.point.parameter, 2.5);
    assert_eq!(first.stable, Some(true));
    assert_eq!(last.stable, Some(false));
    assert_eq!(last.unstable_count, Some(2));
    let hopf: Vec<_> = b
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::Hopf)
        .collect();
    assert_eq!(hopf.len(), 1, "{:?} {:?}", b.special_points, b.notes);
    let h = hopf[0];
    assert!((h.parameter - PI / 2.0).abs() < 1e-10, "{}", h.parameter);
    assert!((h.omega.unwrap() - PI / 2.0).abs() < 1e-10);
    assert!(h.state[0].abs() < 1e-10);
    assert!(h.lyapunov.unwrap() < 0.0);
}

/// `x' = p - x(t - 1)^2`: equilibria `x = +-sqrt p`; on the upper branch the linearisation
/// `y' = -2 sqrt(p) y(t - 1)` has its Hopf point at `2 sqrt p = pi/2`; the branch turns at the
/// fold `p = 0, x = 0`, and the lower branch has one real unstable root.
#[test]
fn quadratic_branch_has_a_hopf_point_and_a_fold() {
    let s = system(&["x"], &["p - x(t - 1)^2"], "p = 1.0");
    let b =
        continue_equilibria(&s, "p", &[1.0], 1.0, -1.0, &ContinuationOptions::default()).unwrap();
    let kinds: Vec<_> = b.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(
        kinds,
        [SpecialKind::Hopf, SpecialKind::Fold],
        "{:?}",
        b.notes
    );
    let h = &b.special_points[0];
    assert!(
        (h.parameter - PI * PI / 16.0).abs() < 1e-10,
        "{}",
        h.parameter
    );
    assert!((h.state[0] - PI / 4.0).abs() < 1e-10);
    assert!((h.omega.unwrap() - PI / 2.0).abs() < 1e-10);
    let f = &b.special_points[1];
    assert!(f.parameter.abs() < 1e-10, "{}", f.parameter);
    assert!(f.state[0].abs() < 1e-5, "{}", f.state[0]);
    // Past the fold, on the lower branch, one real root is unstable.
    let last = b.points.last().unwrap();
    assert!(last.point.state[0] < 0.0);
    assert_eq!(last.unstable_count, Some(1));
    // Each point is an equilibrium of its own parameter.
    for p in &b.points {
        let x = p.point.state[0];
        assert!((p.point.parameter - x * x).abs() < 1e-10);
    }
}

#[test]
fn bad_input_is_an_input_error() {
    let e = continue_equilibria(
        &wright(),
        "beta",
        &[0.0],
        1.0,
        2.0,
        &ContinuationOptions::default(),
    )
    .unwrap_err();
    assert!(e.is_input_error(), "{e}");
    assert!(e.to_string().contains("alpha"), "{e}");
    let e = continue_equilibria(
        &wright(),
        "alpha",
        &[0.0],
        1.0,
        1.0,
        &ContinuationOptions::default(),
    )
    .unwrap_err();
    assert!(e.is_input_error(), "{e}");
}

/// Mackey-Glass's Hopf point continued in `(tau, p)`: at `x* = 1` the linearisation is
/// `y' = -gamma y + b y(t - tau)` with `b = gamma (1 - p (1 - gamma / beta))`, so the curve is
/// `tau = acos(gamma / b) / sqrt(b^2 - gamma^2)` with `omega = sqrt(b^2 - gamma^2)`.
#[test]
fn mackey_glass_hopf_curve_is_the_closed_form() {
    let s = system(
        &["x"],
        &["beta * x(t - tau) / (1 + x(t - tau)^p) - gamma * x"],
        "beta = 2.0\ngamma = 1.0\np = 9.65\ntau = 0.2",
    );
    let b =
        continue_equilibria(&s, "tau", &[1.0], 0.2, 1.0, &ContinuationOptions::default()).unwrap();
    let hopf = &b.special_points[0];
    let plane = Plane {
        system: &s,
        x: ("tau", 0.05, 2.0),
        y: ("p", 6.0, 14.0),
    };
    let curve = follow_curve(&plane, hopf, 0.05).unwrap();
    assert!(curve.points.len() > 20, "{:?}", curve.notes);
    let (lo, hi) = curve
        .points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
            (a.min(q.y), b.max(q.y))
        });
    assert!(
        lo < 6.5 && hi > 13.5,
        "p from {lo} to {hi}: {:?}",
        curve.notes
    );
    for q in &curve.points {
        let bb = 1.0 - q.y * (1.0 - 0.5);
        let omega = (bb * bb - 1.0).sqrt();
        let tau = (1.0 / bb).acos() / omega;
        assert!(
            (q.x - tau).abs() < 1e-8,
            "p = {}: tau {} vs {tau}",
            q.y,
            q.x
        );
        assert!((q.omega.unwrap() - omega).abs() < 1e-8);
    }
}

/// The fold of `x' = p - q x(t - 1)^2` continued in `(p, q)`: `F = p - q x^2`, `F_x = -2 q x`,
/// so the fold curve is `p = 0` (at `x = 0`) for every `q > 0`.
#[test]
fn fold_curve_of_the_quadratic_family_is_p_equal_zero() {
    let s = system(&["x"], &["p - q * x(t - 1)^2"], "p = 1.0\nq = 1.0");
    let b =
        continue_equilibria(&s, "p", &[1.0], 1.0, -1.0, &ContinuationOptions::default()).unwrap();
    let fold = b
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::Fold)
        .unwrap();
    let plane = Plane {
        system: &s,
        x: ("p", -1.0, 1.0),
        y: ("q", 0.5, 2.0),
    };
    let curve = follow_curve(&plane, fold, 0.05).unwrap();
    assert!(curve.points.len() > 10, "{:?}", curve.notes);
    for q in &curve.points {
        assert!(q.x.abs() < 1e-8 && q.state[0].abs() < 1e-4, "{q:?}");
    }
}
