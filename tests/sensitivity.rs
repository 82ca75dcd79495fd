//! Root sensitivities `ds/dp` (`dde roots --sensitivity`, `dde abscissa --sensitivity`) against
//! numbers from outside the code under test: central differences of certified roots of the
//! file at `p +- h` (each root found again by the argument-principle-certified finder in a small
//! box), and for `x' = a x + b x(t - tau)` the closed form from `s - a - b e^{-s tau} = 0`:
//! `ds/da = 1/D`, `ds/db = e^{-s tau}/D`, `ds/dtau = -b s e^{-s tau}/D`, `D = 1 + b tau e^{-s tau}`.

mod run_dde;
use run_dde::{dde, json};

use num_complex::Complex64;
use serde_json::Value;
use spectral::roots::{finder_by_name, Region};
use torsional_dr::problem::Problem;

fn file(name: &str) -> String {
    format!("{}/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn complex(v: &Value) -> Complex64 {
    Complex64::new(v["re"].as_f64().unwrap(), v["im"].as_f64().unwrap())
}

/// The one root of `problem` within 0.02 of `near`, certified by the argument principle.
fn certified_root(problem: &Problem, near: Complex64) -> Complex64 {
    let r = 0.02;
    let region = Region::new(near.re - r, near.re + r, near.im - r, near.im + r).unwrap();
    let rp = problem.root_problem().unwrap();
    let result = finder_by_name("auto").unwrap().find(&rp, &region).unwrap();
    assert!(result.certified, "not certified near {near}");
    assert_eq!(
        result.roots.len(),
        1,
        "roots near {near}: {:?}",
        result.roots
    );
    assert_eq!(result.roots[0].multiplicity, 1);
    result.roots[0].value
}

/// `(s(p + h) - s(p - h)) / 2h` for the root near `s`.
fn central_difference(problem: &Problem, name: &str, s: Complex64) -> Complex64 {
    let p = problem.parameters.get(name).unwrap();
    let h = 1e-5 * p.abs().max(1.0);
    let plus = certified_root(&problem.with_parameter(name, p + h).unwrap(), s);
    let minus = certified_root(&problem.with_parameter(name, p - h).unwrap(), s);
    (plus - minus) / (2.0 * h)
}

fn assert_close(what: &str, got: Complex64, want: Complex64, rel: f64) {
    let tol = rel * want.norm().max(1e-2);
    assert!(
        (got - want).norm() <= tol,
        "{what}: {got} vs {want} (difference {:.1e}, tolerance {tol:.1e})",
        (got - want).norm()
    );
}

/// Every root of `dde roots --sensitivity --json` in `region`, each sensitivity against the
/// central difference; returns the roots with their sensitivities.
fn check_roots(path: &str, region: &str, min_roots: usize) -> Vec<Value> {
    let v = json(&["roots", path, "--region", region, "--sensitivity", "--json"]);
    assert_eq!(v["certified"], true);
    let problem = Problem::from_file(path).unwrap();
    let roots = v["roots"].as_array().unwrap().clone();
    assert!(roots.len() >= min_roots, "{roots:?}");
    for r in &roots {
        let s = complex(r);
        let sens = r["sensitivity"].as_object().unwrap();
        assert_eq!(sens.len(), problem.parameters.len());
        for (name, d) in sens {
            let fd = central_difference(&problem, name, s);
            assert_close(&format!("{path} ds/d{name} at {s}"), complex(d), fd, 1e-6);
        }
    }
    roots
}

#[test]
fn scalar_dde_matches_closed_form_and_differences() {
    let roots = check_roots(
        &file("tests/data/sensitivity_scalar.toml"),
        "-3,1,-0.1,12",
        2,
    );
    let (b, tau) = (-2.0, 1.0);
    for r in &roots {
        let s = complex(r);
        let e = (-s * tau).exp();
        let d = 1.0 + b * tau * e;
        let sens = &r["sensitivity"];
        assert_close("ds/da", complex(&sens["a"]), 1.0 / d, 1e-10);
        assert_close("ds/db", complex(&sens["b"]), e / d, 1e-10);
        assert_close("ds/dtau", complex(&sens["tau"]), -b * s * e / d, 1e-10);
    }
}

#[test]
fn system_with_derived_parameters_matches_differences() {
    // Entries and the delay are expressions; kk = k^2/2 and tau = 1.2 + 0.5 g are defined from
    // other parameters (and are parameters themselves).
    let roots = check_roots(
        &file("tests/data/sensitivity_system.toml"),
        "-3,1,-0.1,12",
        3,
    );
    // The chain rule through kk: ds/dk includes (ds/dkk) (dkk/dk) = k ds/dkk; through tau:
    // ds/dg includes 0.5 ds/dtau. Neither is zero here.
    assert!(complex(&roots[0]["sensitivity"]["kk"]).norm() > 1e-2);
    assert!(complex(&roots[0]["sensitivity"]["tau"]).norm() > 1e-2);
}

#[test]
fn abscissa_gives_the_rightmost_roots_sensitivity() {
    let path = file("tests/data/sensitivity_system.toml");
    let v = json(&["abscissa", &path, "--sensitivity", "--json"]);
    let r = &v["rightmost"];
    let s = complex(r);
    let problem = Problem::from_file(&path).unwrap();
    for name in ["k", "c", "g", "kk", "tau"] {
        let fd = central_difference(&problem, name, s);
        assert_close(name, complex(&r["sensitivity"][name]), fd, 1e-6);
    }
    // The abscissa's derivative is the real part.
    assert!(r["sensitivity"]["c"]["re"].as_f64().unwrap() < 0.0);
}

#[test]
fn quasi_polynomial_files_match_differences() {
    check_roots(
        &file("docs/examples/delayed_feedback.toml"),
        "-1,0.5,0,4",
        2,
    );
    check_roots(&file("docs/examples/hayes.toml"), "-3,1,-0.1,20", 2);
}

#[test]
fn multiple_root_has_null_sensitivity() {
    let path = file("tests/data/sensitivity_double.toml");
    let v = json(&[
        "roots",
        &path,
        "--region",
        "-3,1,-1,1",
        "--sensitivity",
        "--json",
    ]);
    let r = &v["roots"][0];
    assert_eq!(r["multiplicity"], 2);
    assert_eq!(r["sensitivity"]["c"], Value::Null);
    let notes = v["notes"].as_array().unwrap();
    assert!(
        notes
            .iter()
            .any(|n| n.as_str().unwrap().contains("not a simple root")),
        "{notes:?}"
    );
}

#[test]
fn table_output_lists_sensitivities() {
    let out = dde(&[
        "roots",
        "docs/examples/hayes.toml",
        "--region",
        "-3,1,-0.1,5",
        "--sensitivity",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("ds/dp at s ="), "{text}");
    assert!(
        text.lines().any(|l| l.trim_start().starts_with("b ")),
        "{text}"
    );
    // Without the flag, no sensitivity.
    let v = json(&[
        "roots",
        "docs/examples/hayes.toml",
        "--region",
        "-3,1,-0.1,5",
        "--json",
    ]);
    assert!(v["roots"][0].get("sensitivity").is_none());
}

#[test]
fn unsupported_kinds_are_bad_input() {
    for (args, reason) in [
        (
            vec!["abscissa", "docs/examples/resonator.toml", "--sensitivity"],
            "tuning laws",
        ),
        (
            vec![
                "roots",
                "docs/examples/mackey_glass.toml",
                "--region",
                "-3,1,0,5",
                "--sensitivity",
            ],
            "equilibrium",
        ),
    ] {
        let out = dde(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("sensitivities are not computed") && err.contains(reason),
            "{err}"
        );
    }
}
