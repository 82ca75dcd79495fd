//! Certificates that never lie: each input of the certificates issue (files in `tests/data/`)
//! through `dde abscissa` and `dde roots`, against closed forms and Lambert W.
//!
//! The promise checked: a certified result is complete and within its stated error; a verdict
//! is `null` (undecided) whenever the abscissa lies within its error bound of 0, `false` when
//! `s = 0` is provably a root, and the same for both abscissa methods.

use std::process::Command;

use num_complex::Complex64;
use serde_json::Value;
use spectral::lambert_w::lambert_w;

fn dde_json(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_dde"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .arg("--json")
        .output()
        .expect("dde runs");
    assert!(
        out.status.success(),
        "{args:?}: status {:?}, {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

fn abscissa(file: &str, method: &str) -> Value {
    dde_json(&[
        "abscissa",
        &format!("tests/data/{file}"),
        "--method",
        method,
    ])
}

fn roots(file: &str, region: &str, method: &str) -> Value {
    dde_json(&[
        "roots",
        &format!("tests/data/{file}"),
        "--region",
        region,
        "--method",
        method,
    ])
}

fn f(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is a number in {v}"))
}

fn root_values(v: &Value) -> Vec<(Complex64, f64, u64)> {
    v["roots"]
        .as_array()
        .expect("roots")
        .iter()
        .map(|r| {
            (
                Complex64::new(f(r, "re"), f(r, "im")),
                f(r, "error"),
                r["multiplicity"].as_u64().expect("multiplicity"),
            )
        })
        .collect()
}

const ABSCISSA_METHODS: [&str; 2] = ["spectral", "qpmr"];
const ROOT_METHODS: [&str; 4] = ["qpmr", "spectral", "newton", "auto"];

#[test]
fn exact_zero_root_is_not_stable_for_both_methods_and_both_forms() {
    for file in [
        "zero_root_system.toml",
        "zero_root_quasi_polynomial.toml",
        "rigid_scalar.toml",
        "rigid_resonator.toml",
    ] {
        for method in ABSCISSA_METHODS {
            let a = abscissa(file, method);
            assert_eq!(a["stable"], Value::Bool(false), "{file} {method}: {a}");
            assert!(
                a["verdict"].as_str().unwrap().contains("exact root"),
                "{file} {method}: {a}"
            );
            assert_eq!(a["certified"], Value::Bool(true), "{file} {method}: {a}");
            // The abscissa is 0 within its error bound.
            assert!(
                f(&a, "abscissa").abs() <= f(&a, "abscissa_error") + 1e-300,
                "{file} {method}: {a}"
            );
        }
    }
}

#[test]
fn zero_roots_are_found_reported_and_counted() {
    // x' = 0: the only root is s = 0.
    for method in ROOT_METHODS {
        let r = roots("rigid_scalar.toml", "-1,1,-1,1", method);
        assert_eq!(r["certified"], Value::Bool(true), "{method}: {r}");
        assert_eq!(r["count"], 1, "{method}: {r}");
        let v = root_values(&r);
        assert_eq!(v.len(), 1, "{method}: {r}");
        assert!(v[0].0.norm() <= v[0].1 + 1e-300, "{method}: {r}");
    }
    // The coupled system with k_1 = 0 has a root at 0 among its others.
    let r = roots("rigid_resonator.toml", "-1,1,-1,1", "auto");
    assert_eq!(r["certified"], Value::Bool(true), "{r}");
    assert!(
        root_values(&r)
            .iter()
            .any(|(s, e, _)| s.norm() <= e + 1e-12),
        "{r}"
    );
}

#[test]
fn a_pair_on_the_imaginary_axis_is_undecided_by_both_methods() {
    for method in ABSCISSA_METHODS {
        let a = abscissa("hopf_point.toml", method);
        assert_eq!(a["stable"], Value::Null, "{method}: {a}");
        assert_eq!(a["certified"], Value::Bool(true), "{method}: {a}");
        let x = f(&a, "abscissa");
        let err = f(&a, "abscissa_error");
        assert!(x.abs() <= err, "{method}: {a}");
        assert!(err < 1e-12, "{method}: the bound is at rounding level: {a}");
        // Closed form: the rightmost roots are +-i.
        let im = f(&a["rightmost"], "im");
        assert!((im - 1.0).abs() < 1e-12, "{method}: {a}");
    }
}

#[test]
fn close_roots_are_returned_separately_at_rounding_level() {
    // s^2 + s + 0.25001 = 0: -0.5 +- i sqrt(1e-5).
    let exact = [
        Complex64::new(-0.5, -(1e-5f64).sqrt()),
        Complex64::new(-0.5, (1e-5f64).sqrt()),
    ];
    // (s + 0.50839)^2 + 5.05e-8 e^{-0.821 s} = 0: s = -0.50839 +- i sqrt(5.05e-8 e^{-0.821 s}),
    // solved here by fixed-point iteration (a contraction: the right side varies by 1e-4 per
    // unit change of s).
    let delayed = |sign: f64| {
        let mut s = Complex64::new(-0.50839, 0.0);
        for _ in 0..50 {
            s = Complex64::new(-0.50839, 0.0)
                + Complex64::new(0.0, sign) * (5.05e-8 * (-0.821 * s).exp()).sqrt();
        }
        s
    };
    let cases = [
        ("close_pair.toml", exact),
        ("close_pair_delay.toml", [delayed(-1.0), delayed(1.0)]),
    ];
    for (file, oracle) in cases {
        for method in ROOT_METHODS {
            let r = roots(file, "-1,0,-1,1", method);
            assert_eq!(r["certified"], Value::Bool(true), "{file} {method}: {r}");
            let v = root_values(&r);
            assert_eq!(
                v.len(),
                2,
                "{file} {method}: two roots, not one double: {r}"
            );
            for (s, err, m) in &v {
                assert_eq!(*m, 1, "{file} {method}: {r}");
                let nearest = oracle
                    .iter()
                    .map(|o| (o - s).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(nearest <= err + 1e-15, "{file} {method}: {s} vs {oracle:?}");
                assert!(*err < 1e-10, "{file} {method}: {r}");
            }
            for root in r["roots"].as_array().unwrap() {
                assert!(f(root, "residual") < 1e-14, "{file} {method}: {r}");
                assert_eq!(root["cluster_radius"], Value::Null);
            }
        }
        for method in ABSCISSA_METHODS {
            let a = abscissa(file, method);
            assert_eq!(a["stable"], Value::Bool(true), "{file} {method}: {a}");
            assert!((f(&a, "abscissa") - oracle[1].re).abs() <= f(&a, "abscissa_error") + 1e-15);
        }
    }
}

#[test]
fn a_five_fold_cluster_gives_the_right_certified_abscissa() {
    // Each root of s + a + b e^{-s tau} is a 5-fold cluster; with u = s + a,
    // u tau e^{u tau} = -b tau e^{a tau}, so s = -a + W_k(-b tau e^{a tau}) / tau; the principal
    // branch gives the rightmost pair.
    let (a, b, tau): (f64, f64, f64) = (0.45454505348280705, 0.08887654295835046, 2.109);
    let w = lambert_w(0, Complex64::new(-b * tau * (a * tau).exp(), 0.0));
    let oracle = -a + w / tau;
    assert!((oracle.re + 0.83825).abs() < 1e-5 && (oracle.im.abs() - 0.35195).abs() < 1e-5);
    for method in ABSCISSA_METHODS {
        let r = abscissa("cluster5.toml", method);
        assert_eq!(r["certified"], Value::Bool(true), "{method}: {r}");
        let x = f(&r, "abscissa");
        let err = f(&r, "abscissa_error");
        assert!(
            (x - oracle.re).abs() <= err,
            "{method}: {x} +- {err} vs {oracle}"
        );
        let top = &r["rightmost"];
        assert_eq!(top["multiplicity"], 5, "{method}: {r}");
        let radius = f(top, "cluster_radius");
        let centre = Complex64::new(f(top, "re"), f(top, "im"));
        assert!(
            (centre - oracle.conj())
                .norm()
                .min((centre - oracle).norm())
                <= radius
        );
        assert_eq!(r["stable"], Value::Bool(true), "{method}: {r}");
    }
}

#[test]
fn the_neutral_chain_bound_is_rigorous_and_neutral_problems_get_an_abscissa() {
    // A root far up a chain (found by QPmR in a small window) lies left of the chain bound.
    let r = roots("neutral_incommensurate.toml", "1.3,1.6,2790,2820", "qpmr");
    assert_eq!(r["certified"], Value::Bool(true), "{r}");
    let far: Vec<_> = root_values(&r);
    assert_eq!(far.len(), 1, "{r}");
    assert!((far[0].0.re - 1.43706).abs() < 1e-5, "{r}");
    let c_d = f(&r, "chain_bound");
    assert_eq!(r["chain_bound_exact"], Value::Bool(false));
    assert!(
        c_d >= far[0].0.re,
        "c_D {c_d} below a root's real part {}",
        far[0].0.re
    );
    for method in ABSCISSA_METHODS {
        let a = abscissa("neutral_incommensurate.toml", method);
        // The nominal abscissa's interval holds the root far up the chain; the strong one is
        // at least the strong chain bound (here the torus bound c_D).
        assert!(
            f(&a, "abscissa") + f(&a, "abscissa_error") >= far[0].0.re,
            "{method}: {a}"
        );
        assert!(f(&a, "strong_abscissa") >= c_d - 1e-12, "{method}: {a}");
        // Verified roots with Re s = 1.33 > 0 (certificates issue): unstable, and not strongly
        // stable.
        assert_eq!(a["stable"], Value::Bool(false), "{method}: {a}");
        assert_eq!(a["strongly_stable"], Value::Bool(false), "{method}: {a}");
    }
    // The example of Vyhlidal & Zitek: one delayed leading term, c_D exact.
    for method in ABSCISSA_METHODS {
        let a = dde_json(&["abscissa", "docs/examples/neutral.toml", "--method", method]);
        assert_eq!(a["chain_bound_exact"], Value::Bool(true));
        let exact = (1.0f64 / 1.5).ln() / 1.3;
        assert!((f(&a, "chain_bound") - exact).abs() < 1e-15, "{a}");
        assert_eq!(a["certified"], Value::Bool(true), "{method}: {a}");
        // The rightmost root, cross-checked by QPmR's region count below.
        let x = f(&a, "abscissa");
        let all = dde_json(&[
            "roots",
            "docs/examples/neutral.toml",
            "--region",
            "-0.2,3,0,12",
            "--method",
            "qpmr",
        ]);
        assert_eq!(all["certified"], Value::Bool(true));
        let best = root_values(&all)
            .iter()
            .map(|r| r.0.re)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            (best - x).abs() <= f(&a, "abscissa_error") + 1e-12,
            "{x} vs {best}"
        );
        assert_eq!(a["stable"], Value::Bool(x < 0.0), "{method}: {a}");
    }
}

#[test]
fn both_methods_agree_on_every_verdict() {
    for file in [
        "zero_root_system.toml",
        "zero_root_quasi_polynomial.toml",
        "hopf_point.toml",
        "close_pair.toml",
        "close_pair_delay.toml",
        "cluster5.toml",
        "rigid_scalar.toml",
        "rigid_resonator.toml",
        "neutral_incommensurate.toml",
    ] {
        let s = abscissa(file, "spectral");
        let q = abscissa(file, "qpmr");
        assert_eq!(s["stable"], q["stable"], "{file}: {s} vs {q}");
        if s["certified"] == Value::Bool(true) && q["certified"] == Value::Bool(true) {
            let d = (f(&s, "abscissa") - f(&q, "abscissa")).abs();
            assert!(
                d <= f(&s, "abscissa_error") + f(&q, "abscissa_error") + 1e-15,
                "{file}: {s} vs {q}"
            );
        }
    }
}

#[test]
fn a_high_degree_quasi_polynomial_allocates_no_companion_matrices() {
    // Degree 20000: its companion system would be 20000 x 20000 dense (3.2 GB per matrix).
    let dir = std::env::temp_dir().join(format!("dde-certificates-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("degree20000.toml");
    let ones = vec!["1.0"; 20001].join(",");
    std::fs::write(
        &path,
        format!("[quasi_polynomial]\ndelays = [0.0, 1.0]\ncoefficients = [[{ones}], [1.0]]\n"),
    )
    .unwrap();
    for method in ["qpmr", "auto"] {
        let start = std::time::Instant::now();
        let out = Command::new(env!("CARGO_BIN_EXE_dde"))
            .args(["roots", path.to_str().unwrap(), "--region", "-1,1,0,1"])
            .args(["--method", method, "--json"])
            .output()
            .expect("dde runs");
        assert!(
            out.status.code().is_some_and(|c| c <= 2),
            "{method}: {out:?}"
        );
        assert!(start.elapsed().as_secs_f64() < 20.0, "{method}");
    }
    let out = Command::new(env!("CARGO_BIN_EXE_dde"))
        .args(["roots", path.to_str().unwrap(), "--region", "-1,1,0,1"])
        .args(["--method", "spectral"])
        .output()
        .expect("dde runs");
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The largest real part among the roots `dde roots` lists in `region` (QPmR, certified).
fn rightmost_listed(file: &str, region: &str) -> f64 {
    let r = roots(file, region, "qpmr");
    assert_eq!(r["certified"], Value::Bool(true), "{r}");
    root_values(&r)
        .iter()
        .map(|x| x.0.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// A root right of the nominal chain bound, by less than the first counted line's margin: the
/// abscissa is that root, never the chain bound with "none right of it" (the
/// certificates-and-speed issue); the chain bound of the commensurate delays 1 and 2.3 to
/// rounding (the independent value -0.201859101117395).
#[test]
fn a_neutral_root_just_right_of_the_chain_bound_is_the_abscissa() {
    let listed = rightmost_listed("neutral_two_delays.toml", "-3,1,0,60");
    assert!((listed + 0.19990011138).abs() < 1e-10, "{listed}");
    for method in ABSCISSA_METHODS {
        let a = abscissa("neutral_two_delays.toml", method);
        assert_eq!(a["certified"], Value::Bool(true), "{method}: {a}");
        assert_eq!(a["chain_bound_exact"], Value::Bool(true), "{a}");
        assert!(
            (f(&a, "chain_bound") + 0.201859101117395).abs() < 1e-12,
            "{a}"
        );
        assert!(
            (f(&a, "abscissa") - listed).abs() <= f(&a, "abscissa_error") + 1e-12,
            "{method}: {a}"
        );
        assert!(f(&a, "abscissa_error") < 1e-9, "{method}: {a}");
        let top = &a["rightmost"];
        assert!(
            (top["im"].as_f64().unwrap() - 21.9016483).abs() < 1e-6,
            "{a}"
        );
        assert_eq!(a["stable"], Value::Bool(true));
        // The strong chain bound (the torus bound) lies left of the root too.
        assert!(f(&a, "strong_chain_bound") < listed);
        assert_eq!(a["strongly_stable"], Value::Bool(true), "{a}");
    }
}

/// Appeltans (2023) Example 2.6, `tau_2 = 2`: the difference equation `1 - 3/4 z + 1/2 z^2`
/// (`z = e^{-s}`) has `|z| = sqrt 2` twice, so `c_N = -ln sqrt 2` exactly; the rightmost root
/// `-0.1701 + 0.8238i` lies right of it (stable for the delays given). The strong chain bound is
/// the root of `3/4 u + 1/2 u^2 = 1`, `u = e^{-c}`: `c_S = -ln(sqrt(2.5625) - 0.75) > 0`, so
/// arbitrarily small delay changes destabilise it (not strongly stable).
#[test]
fn appeltans_example_2_6_is_stable_but_not_strongly_stable() {
    let listed = rightmost_listed("appeltans_2_6.toml", "-0.3,1,0,20");
    let c_s = -(2.5625f64.sqrt() - 0.75).ln();
    for method in ABSCISSA_METHODS {
        let a = abscissa("appeltans_2_6.toml", method);
        assert!(
            (f(&a, "chain_bound") + 0.5f64.ln().abs() / 2.0).abs() < 1e-12,
            "{a}"
        );
        assert_eq!(a["certified"], Value::Bool(true), "{method}: {a}");
        assert!((f(&a, "abscissa") - listed).abs() <= f(&a, "abscissa_error") + 1e-12);
        assert!((f(&a, "abscissa") + 0.1701).abs() < 1e-4, "{a}");
        assert!(
            (a["rightmost"]["im"].as_f64().unwrap() - 0.8238).abs() < 1e-4,
            "{a}"
        );
        assert_eq!(a["stable"], Value::Bool(true), "{method}: {a}");
        assert!((f(&a, "strong_chain_bound") - c_s).abs() < 1e-12, "{a}");
        assert!((f(&a, "strong_abscissa") - c_s).abs() < 1e-12, "{a}");
        assert_eq!(a["strongly_stable"], Value::Bool(false), "{method}: {a}");
    }
}

/// Rationally dependent delays given as floating-point numbers: the nominal chain bound is
/// `-ln 2 / 1.4140625` (every root has `Re s <= -0.49`), the torus bound `+0.156` is the strong
/// one only: stable, not strongly stable, and the JSON says which is which.
#[test]
fn rationally_dependent_float_delays_get_the_nominal_chain_bound() {
    let c_n = -(2f64.ln()) / 1.4140625;
    // The torus bound: 0.5 u + 0.5 u^1.4140625 + 0.25 u^2.4140625 = 1, u = e^{-c}, by bisection.
    let g = |c: f64| {
        0.5 * (-c).exp() + 0.5 * (-1.4140625 * c).exp() + 0.25 * (-2.4140625 * c).exp() - 1.0
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    for method in ABSCISSA_METHODS {
        let a = abscissa("neutral_rational_delays.toml", method);
        assert_eq!(a["chain_bound_exact"], Value::Bool(true), "{a}");
        assert!((f(&a, "chain_bound") - c_n).abs() < 1e-12, "{a}");
        assert_eq!(a["certified"], Value::Bool(true), "{method}: {a}");
        assert!(
            (f(&a, "abscissa") - c_n).abs() <= f(&a, "abscissa_error"),
            "{a}"
        );
        assert_eq!(a["stable"], Value::Bool(true), "{method}: {a}");
        assert!((f(&a, "strong_chain_bound") - hi).abs() < 1e-12, "{a}");
        assert_eq!(a["strongly_stable"], Value::Bool(false), "{method}: {a}");
    }
}
