//! Nonlinear systems from their equations (`[nonlinear_system]`) against published and
//! closed-form numbers: the Hopf point of DDE-BIFTOOL's neuron demo (Shayer & Campbell 2000),
//! Mackey-Glass's equilibrium and the Hopf condition of its linearisation, simulations by every
//! integrator, and the command line's bad-input and failure statuses.

use std::path::PathBuf;
use std::process::Command;

use integrators::{integrator_by_name, History, IntegratorOptions, Output, INTEGRATOR_NAMES};
use torsional_dr::nonlinear::NonlinearProblem;
use torsional_dr::problem::{Problem, ProblemKind};
use torsional_dr::stability::{abscissa, Abscissa, AbscissaMethod};

fn nonlinear(text: &str) -> NonlinearProblem {
    match Problem::from_toml(text, "test.toml")
        .expect("valid file")
        .kind
    {
        ProblemKind::Nonlinear(nl) => *nl,
        other => panic!("not nonlinear: {other:?}"),
    }
}

fn certified_abscissa(nl: &NonlinearProblem, method: AbscissaMethod) -> Abscissa {
    let lin = nl.linearise().expect("equilibrium and linearisation");
    let rp = spectral::roots::Problem::from_system(lin.system);
    let a = abscissa(&rp, method).expect("abscissa");
    assert!(a.certified, "not certified: {}", a.verdict);
    a
}

const NEURON: &str = r#"
[parameters]
kappa = 0.5
beta = -1.0
a12 = 1.0
a21 = 0.5
tau1 = 0.2
tau2 = 0.2
tau_s = 1.5
[nonlinear_system]
states = ["x1", "x2"]
equations = [
    "-kappa * x1 + beta * tanh(x1(t - tau_s)) + a12 * tanh(x2(t - tau2))",
    "-kappa * x2 + beta * tanh(x2(t - tau_s)) + a21 * tanh(x1(t - tau1))",
]
[equilibrium]
guess = [0.05, -0.03]
"#;

/// DDE-BIFTOOL's demo 1 (Sieber, Engelborghs, Luzyanina, Samaey, Roose, the DDE-BIFTOOL manual,
/// arXiv:1406.7144, demos/neuron): the trivial equilibrium's first Hopf point as a21 grows is
/// a21 = 0.80712 with omega = 0.78197.
#[test]
fn neuron_first_hopf_point_is_the_published_one() {
    let base = nonlinear(NEURON);
    let eq = base.equilibrium().unwrap();
    assert!(eq.state.iter().all(|v| v.abs() < 1e-14), "{:?}", eq.state);
    let at = |a21: f64, method| {
        let nl = base.with_parameter("a21", a21, None).unwrap();
        certified_abscissa(&nl, method)
    };
    for method in [AbscissaMethod::Spectral, AbscissaMethod::Qpmr] {
        let below = at(0.8071, method);
        let above = at(0.8072, method);
        assert_eq!(below.stable, Some(true), "{method:?} {}", below.verdict);
        assert_eq!(above.stable, Some(false), "{method:?} {}", above.verdict);
        for a in [&below, &above] {
            let im = a.rightmost.as_ref().unwrap().value.im.abs();
            assert!((im - 0.78197).abs() < 1e-4, "omega {im}");
        }
    }
    // The crossing, by bisection on the certified abscissa: a21 = 0.80712 to the published digits.
    let (mut lo, mut hi) = (0.8071, 0.8072);
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if at(mid, AbscissaMethod::Spectral).abscissa < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    assert!((lo - 0.80712).abs() < 5e-6, "crossing at a21 = {lo}");
    let omega = at(hi, AbscissaMethod::Spectral)
        .rightmost
        .unwrap()
        .value
        .im
        .abs();
    assert!((omega - 0.78197).abs() < 5e-6, "omega = {omega}");
}

/// The neuron's Jacobians at a non-zero state against `d tanh(u)/du = 1 - tanh(u)^2`.
#[test]
fn neuron_jacobians_are_the_analytic_ones() {
    let nl = nonlinear(NEURON);
    let x = [0.3, -0.7];
    let (a0, ak) = nl.system.jacobians(&x);
    let sech2 = |u: f64| 1.0 - u.tanh().powi(2);
    assert_eq!(nl.system.delay_values(), &[1.5, 0.2]);
    assert_eq!(a0[(0, 0)], -0.5);
    assert_eq!(a0[(1, 1)], -0.5);
    assert_eq!(a0[(0, 1)], 0.0);
    // tau_s = 1.5: beta sech^2 on the diagonal.
    assert!((ak[0][(0, 0)] + sech2(0.3)).abs() < 1e-15);
    assert!((ak[0][(1, 1)] + sech2(-0.7)).abs() < 1e-15);
    assert_eq!(ak[0][(0, 1)], 0.0);
    // tau1 = tau2 = 0.2: one term, a12 sech^2(x2) and a21 sech^2(x1) off the diagonal.
    assert!((ak[1][(0, 1)] - sech2(-0.7)).abs() < 1e-15);
    assert!((ak[1][(1, 0)] - 0.5 * sech2(0.3)).abs() < 1e-15);
    assert_eq!(ak[1][(0, 0)], 0.0);
}

fn mackey_glass(beta: f64, gamma: f64, p: f64, tau: f64, guess: f64) -> NonlinearProblem {
    nonlinear(&format!(
        r#"
[parameters]
beta = {beta:?}
gamma = {gamma:?}
p = {p:?}
tau = {tau:?}
[nonlinear_system]
states = ["x"]
equations = ["beta * x(t - tau) / (1 + x(t - tau)^p) - gamma * x"]
[simulation]
history = [0.5]
[equilibrium]
guess = [{guess:?}]
"#
    ))
}

/// `x* = (beta/gamma - 1)^(1/p)` and the linearisation `s = -gamma + b e^{-s tau}` with
/// `b = gamma (1 - p (1 - gamma/beta))`.
#[test]
fn mackey_glass_equilibrium_and_jacobians_in_closed_form() {
    for (beta, gamma, p, guess) in [
        (2.0, 1.0, 9.65, 1.3),
        (0.2, 0.1, 10.0, 0.8),
        (3.0, 1.0, 4.0, 1.0),
        (1.5, 0.7, 7.3, 1.5),
    ] {
        let nl = mackey_glass(beta, gamma, p, 2.0, guess);
        let eq = nl.equilibrium().unwrap();
        let exact = f64::powf(beta / gamma - 1.0, 1.0 / p);
        assert!(
            (eq.state[0] - exact).abs() < 1e-12,
            "{} vs {exact}",
            eq.state[0]
        );
        assert!(eq.residual < 1e-13, "residual {}", eq.residual);
        let lin = nl.linearise().unwrap();
        let b = gamma * (1.0 - p * (1.0 - gamma / beta));
        assert!((lin.system.a0()[(0, 0)] + gamma).abs() < 1e-15);
        let terms = lin.system.delayed();
        assert_eq!(terms.len(), 1);
        assert_eq!(terms[0].tau, 2.0);
        assert!((terms[0].matrix[(0, 0)] - b).abs() < 1e-12 * b.abs().max(1.0));
    }
}

/// Where `b < -gamma`, a pair `s = +-i omega` with `omega = sqrt(b^2 - gamma^2)` crosses at
/// `tau_c = acos(gamma/b) / omega` (`i omega + gamma = b e^{-i omega tau}`: the real part gives
/// `cos(omega tau) = gamma/b`, the imaginary part `sin(omega tau) = -omega/b > 0`): the certified
/// abscissa changes sign there, and nowhere below (checked at tau_c / 2).
#[test]
fn mackey_glass_loses_stability_at_the_closed_form_hopf_delay() {
    for (beta, gamma, p) in [(2.0f64, 1.0f64, 9.65f64), (0.2, 0.1, 10.0)] {
        let b = gamma * (1.0 - p * (1.0 - gamma / beta));
        assert!(b < -gamma);
        let omega = (b * b - gamma * gamma).sqrt();
        let tau_c = (gamma / b).acos() / omega;
        for method in [AbscissaMethod::Spectral, AbscissaMethod::Qpmr] {
            let half = certified_abscissa(&mackey_glass(beta, gamma, p, 0.5 * tau_c, 1.1), method);
            assert_eq!(half.stable, Some(true), "tau_c / 2: {}", half.verdict);
            let below = certified_abscissa(
                &mackey_glass(beta, gamma, p, tau_c * (1.0 - 1e-6), 1.1),
                method,
            );
            let above = certified_abscissa(
                &mackey_glass(beta, gamma, p, tau_c * (1.0 + 1e-6), 1.1),
                method,
            );
            assert_eq!(
                below.stable,
                Some(true),
                "tau_c = {tau_c}: {}",
                below.verdict
            );
            assert_eq!(
                above.stable,
                Some(false),
                "tau_c = {tau_c}: {}",
                above.verdict
            );
            for a in [below, above] {
                let r = a.rightmost.unwrap().value;
                assert!(r.re.abs() < 1e-5, "{r}");
                assert!(
                    (r.im.abs() - omega).abs() < 1e-5,
                    "omega {} vs {omega}",
                    r.im
                );
            }
        }
    }
}

/// Every integrator agrees on a Mackey-Glass transient and converges to `x* = 1` below `tau_c`.
#[test]
fn mackey_glass_simulations_agree_and_converge() {
    let nl = mackey_glass(2.0, 1.0, 9.65, 0.3, 1.0);
    let history = History::constant(vec![0.5]);
    let mut at_5 = Vec::new();
    for name in INTEGRATOR_NAMES {
        let integrator = integrator_by_name(name).unwrap();
        let options = IntegratorOptions {
            dt: 1e-3,
            rtol: 1e-10,
            atol: 1e-12,
            output: Output::Times(vec![5.0, 60.0]),
            ..IntegratorOptions::default()
        };
        let tr = integrator
            .integrate(&nl.system, &history, 0.0, 60.0, &options)
            .unwrap();
        let at = |t: f64| {
            let i = tr.times().iter().position(|&s| s == t).expect("sampled");
            tr.state(i)[0]
        };
        let (x5, x60) = (at(5.0), at(60.0));
        assert!((x60 - 1.0).abs() < 1e-9, "{name}: x(60) = {x60}");
        at_5.push((name, x5));
    }
    let (_, reference) = at_5[0];
    // Not yet at the equilibrium at t = 5, so the agreement compares transients.
    assert!((reference - 1.0).abs() > 1e-4, "x(5) = {reference}");
    for (name, x5) in &at_5 {
        assert!((x5 - reference).abs() < 1e-8, "{name}: {x5} vs {reference}");
    }
}

fn dde(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dde"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("dde runs")
}

fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dde-nonlinear-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn cli_equilibrium_simulate_and_abscissa() {
    let out = dde(&["equilibrium", "docs/examples/mackey_glass.toml", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["state"][0].as_f64().unwrap() - 1.0).abs() < 1e-12);
    assert!(v["residual"].as_f64().unwrap() < 1e-13);
    assert!(v["iterations"].as_u64().unwrap() >= 1);
    for method in INTEGRATOR_NAMES {
        let out = dde(&[
            "simulate",
            "docs/examples/neuron.toml",
            "--t-end",
            "3",
            "--csv",
            "--every",
            "100",
            "--method",
            method,
        ]);
        assert!(
            out.status.success(),
            "{method}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        assert_eq!(text.lines().next(), Some("t,x1,x2"), "{method}");
    }
    // The tau = 2 file is past tau_c = 0.3538: unstable, with the closed-form b = -3.825.
    let out = dde(&["abscissa", "docs/examples/mackey_glass.toml", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["stable"], false);
    assert_eq!(v["certified"], true);
    let (re, im) = (
        v["rightmost"]["re"].as_f64().unwrap(),
        v["rightmost"]["im"].as_f64().unwrap(),
    );
    // s = -1 - 3.825 e^{-2 s}, checked independently of the solver.
    let s = num_complex::Complex64::new(re, im);
    let residual = s + 1.0 + 3.825 * (-2.0 * s).exp();
    assert!(residual.norm() < 1e-10, "{residual}");
    let out = dde(&[
        "roots",
        "docs/examples/neuron.toml",
        "--region",
        "-0.5,0.5,-2,2",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["certified"], true);
    // show: the states, the equilibrium and the linearisation's quasi-polynomial
    // (s + 1 + 3.825 e^{-2 s} for the Mackey-Glass file).
    let out = dde(&["show", "docs/examples/mackey_glass.toml", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["kind"], "nonlinear_system");
    assert_eq!(v["states"][0], "x");
    assert!((v["equilibrium"][0].as_f64().unwrap() - 1.0).abs() < 1e-12);
    let c = &v["quasi_polynomial"]["coefficients"];
    assert!((c[1][0].as_f64().unwrap() - 3.825).abs() < 1e-12, "{c}");
}

const MG_SYSTEM: &str = "[nonlinear_system]\nstates = [\"x\"]\n";

#[test]
fn bad_input_exits_2_naming_the_field() {
    let cases: [(&str, String, &[&str]); 11] = [
        (
            "unknown_state.toml",
            format!("{MG_SYSTEM}equations = [\"-y(t - 1)\"]\n"),
            &["nonlinear_system.equations[0]", "\"y\" is not a state"],
        ),
        (
            "unknown_name.toml",
            format!("{MG_SYSTEM}equations = [\"-kk * x\"]\n"),
            &["nonlinear_system.equations[0]", "unknown name \"kk\""],
        ),
        (
            "state_delay.toml",
            format!("{MG_SYSTEM}equations = [\"-x(t - x)\"]\n"),
            &[
                "nonlinear_system.equations[0]",
                "depends on the state \"x\"",
            ],
        ),
        (
            "negative_delay.toml",
            format!("[parameters]\ntau = 2\n{MG_SYSTEM}equations = [\"-x(t - (tau - 3))\"]\n"),
            &["nonlinear_system.equations[0]", "negative"],
        ),
        (
            "equation_count.toml",
            format!("{MG_SYSTEM}equations = [\"-x\", \"x\"]\n"),
            &["nonlinear_system.equations", "2 equations for 1 states"],
        ),
        (
            "history.toml",
            format!("{MG_SYSTEM}equations = [\"-x\"]\n[simulation]\nhistory = [1.0, 2.0]\n"),
            &["simulation.history", "2 values for 1 states"],
        ),
        (
            "guess.toml",
            format!("{MG_SYSTEM}equations = [\"-x\"]\n[equilibrium]\nguess = [\"k\"]\n"),
            &["equilibrium.guess[0]", "unknown name \"k\""],
        ),
        (
            "parse.toml",
            format!("{MG_SYSTEM}equations = [\"-x * (1 + x\"]\n"),
            &["nonlinear_system.equations[0]", "column 12"],
        ),
        (
            "cycle.toml",
            format!("[parameters]\na = \"b\"\nb = \"a\"\n{MG_SYSTEM}equations = [\"-a * x\"]\n"),
            &["parameters.a", "cycle"],
        ),
        (
            "two_sections.toml",
            format!("{MG_SYSTEM}equations = [\"-x\"]\n[linear_system]\na0 = [[1.0]]\n"),
            &["[nonlinear_system], [linear_system]"],
        ),
        (
            "unknown_field.toml",
            format!("{MG_SYSTEM}equations = [\"-x\"]\ndelays = [1.0]\n"),
            &["unknown field `delays`"],
        ),
    ];
    for (name, text, expected) in cases {
        let path = temp_file(name, &text);
        let file = path.to_str().unwrap();
        for args in [
            vec!["equilibrium", file],
            vec!["abscissa", file],
            vec!["simulate", file, "--t-end", "1"],
        ] {
            let out = dde(&args);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{name} {args:?}: {err}");
            for e in expected {
                assert!(err.contains(e), "{name} {args:?}: `{e}` not in {err}");
            }
            assert!(!err.contains("panicked"), "{err}");
        }
    }
    // equilibrium of a linear system: bad input too.
    let out = dde(&["equilibrium", "docs/examples/oscillator.toml"]);
    assert_eq!(out.status.code(), Some(2));
}

/// `x' = x^2 + 1` has no equilibrium: Newton fails, a numerical failure (exit 1).
#[test]
fn newton_failure_exits_1() {
    let path = temp_file(
        "no_equilibrium.toml",
        &format!("{MG_SYSTEM}equations = [\"x(t - 1)^2 + 1\"]\n[equilibrium]\nguess = [0.5]\n"),
    );
    let file = path.to_str().unwrap();
    for args in [
        vec!["equilibrium", file],
        vec!["abscissa", file],
        vec!["show", file],
    ] {
        let out = dde(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains("Newton"), "{err}");
    }
    // Simulation does not need the equilibrium: x' = x(t-1)^2 + 1 from 0 over [0, 0.5] is t.
    let out = dde(&["simulate", file, "--t-end", "0.5", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["final_state"][0].as_f64().unwrap() - 0.5).abs() < 1e-12);
}

/// Following Mackey-Glass's equilibrium along beta gives the closed form at every point, with
/// fewer Newton iterations than restarting each point from the file's guess.
#[test]
fn following_the_equilibrium_along_a_parameter() {
    let nl = mackey_glass(2.0, 1.0, 9.65, 0.3, 1.05);
    let betas: Vec<f64> = (0..16).map(|i| 1.5 + 0.1 * i as f64).collect();
    let followed = torsional_dr::nonlinear::follow(&nl, "beta", &betas);
    let mut iterations_followed = 0;
    let mut iterations_restarted = 0;
    for (beta, r) in betas.iter().zip(&followed) {
        let lin = r.as_ref().expect("followed");
        let exact = f64::powf(beta / 1.0 - 1.0, 1.0 / 9.65);
        assert!(
            (lin.equilibrium.state[0] - exact).abs() < 1e-12,
            "beta {beta}"
        );
        let b = 1.0 - 9.65 * (1.0 - 1.0 / beta);
        assert!((lin.system.delayed()[0].matrix[(0, 0)] - b).abs() < 1e-11);
        iterations_followed += lin.equilibrium.iterations;
        let restarted = nl.with_parameter("beta", *beta, None).unwrap();
        iterations_restarted += restarted.equilibrium().unwrap().iterations;
    }
    assert!(
        iterations_followed < iterations_restarted,
        "{iterations_followed} vs {iterations_restarted}"
    );
    // Two at once: beta = 3, gamma = 1.5 is the same equilibrium as beta = 2, gamma = 1.
    let both = nl
        .with_parameters(&[("beta", 3.0), ("gamma", 1.5)], None)
        .unwrap();
    assert!((both.equilibrium().unwrap().state[0] - 1.0).abs() < 1e-12);
    assert!(nl.with_parameter("zeta", 1.0, None).is_err());
}
