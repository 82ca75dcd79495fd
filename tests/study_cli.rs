//! `dde sweep FILE --vary`, `dde chart`, `--shard` and `dde merge` through the command line:
//! closed-form crossings, bit-for-bit merges of 4 shards, bad input with exit status 2.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use num_complex::Complex64;
use serde_json::Value;

fn dde(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dde"))
        .args(args)
        .output()
        .expect("dde runs")
}

fn example(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("docs/examples")
        .join(name)
        .display()
        .to_string()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dde-study-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn ok(out: &Output) -> &[u8] {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // No progress bar when stderr is not a terminal.
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    &out.stdout
}

#[test]
fn sweep_vary_finds_the_oscillator_crossings_of_the_closed_form() {
    let out = dde(&[
        "sweep",
        &example("delayed_feedback.toml"),
        "--vary",
        "tau=0.01,40,400",
        "--json",
    ]);
    let v: Value = serde_json::from_slice(ok(&out)).unwrap();
    assert_eq!(v["parameter"], "tau");
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 400);
    for key in ["value", "abscissa", "stable", "certified"] {
        assert!(pts[7].get(key).is_some(), "{key}");
    }
    // zeta = 0.05, k = 0.5: omega^2 = c +- sqrt(c^2 - (1 - k^2)), c = 1 - 2 zeta^2.
    let (zeta, k) = (0.05_f64, 0.5_f64);
    let c = 1.0 - 2.0 * zeta * zeta;
    let d = (c * c - (1.0 - k * k)).sqrt();
    let (wp, wm) = ((c + d).sqrt(), (c - d).sqrt());
    let phase =
        |w: f64| (-(-Complex64::new(1.0 - w * w, 2.0 * zeta * w)).arg()).rem_euclid(2.0 * PI);
    let crossings = v["crossings"].as_array().unwrap();
    assert!(crossings.len() >= 3);
    for cr in crossings {
        let (tau, omega, dir) = (
            cr["value"].as_f64().unwrap(),
            cr["omega"].as_f64().unwrap(),
            cr["direction"].as_i64().unwrap(),
        );
        let (w, expected_dir) = if (omega - wp).abs() < 1e-8 {
            (wp, 1)
        } else {
            (wm, -1)
        };
        assert!((omega - w).abs() < 1e-8, "{cr}");
        assert_eq!(dir, expected_dir, "{cr}");
        let n = ((tau * w - phase(w)) / (2.0 * PI)).round();
        assert!((tau - (phase(w) + 2.0 * PI * n) / w).abs() < 1e-8, "{cr}");
    }
    // The first window: [0.01, first omega_+ delay].
    let iv = &v["stable_intervals"][0];
    assert_eq!(iv[0].as_f64(), Some(0.01));
    assert!((iv[1].as_f64().unwrap() - phase(wp) / wp).abs() < 1e-8);
    // The same problem as a first-order linear system gives the same crossings.
    let out = dde(&[
        "sweep",
        &example("delayed_feedback_system.toml"),
        "--vary",
        "tau=0.01,40,400",
        "--json",
    ]);
    let s: Value = serde_json::from_slice(ok(&out)).unwrap();
    let a = v["stable_intervals"].as_array().unwrap();
    let b = s["stable_intervals"].as_array().unwrap();
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        for e in 0..2 {
            assert!((x[e].as_f64().unwrap() - y[e].as_f64().unwrap()).abs() < 1e-8);
        }
    }
}

fn shards_merge_bit_for_bit(args: &[&str], name: &str) {
    let mut full_args = args.to_vec();
    full_args.push("--json");
    let full = dde(&full_args);
    let full = ok(&full).to_vec();
    let mut parts = Vec::new();
    for k in 1..=4 {
        let shard = format!("{k}/4");
        let mut a = args.to_vec();
        a.extend(["--shard", shard.as_str()]);
        let out = dde(&a);
        let path = tmp(&format!("{name}-{k}.json"));
        std::fs::write(&path, ok(&out)).unwrap();
        parts.push(path.display().to_string());
    }
    // Any order of the parts.
    parts.reverse();
    let mut merge = vec!["merge"];
    merge.extend(parts.iter().map(String::as_str));
    let merged = dde(&merge);
    assert_eq!(
        ok(&merged),
        &full[..],
        "{name}: merged output differs from the unsharded run"
    );
    // `--json` is accepted, as by every subcommand, and changes nothing.
    let mut with_json = merge.clone();
    with_json.push("--json");
    assert_eq!(ok(&dde(&with_json)), &full[..], "{name}: merge --json");
    // A missing part is bad input.
    let out = dde(&merge[..4]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("parts"));
}

#[test]
fn four_shards_of_a_sweep_merge_into_the_unsharded_output() {
    shards_merge_bit_for_bit(
        &[
            "sweep",
            &example("delayed_feedback.toml"),
            "--vary",
            "tau=0.01,30,150",
            "--chunk",
            "8",
        ],
        "sweep",
    );
}

#[test]
fn four_shards_of_a_chart_merge_into_the_unsharded_output() {
    shards_merge_bit_for_bit(
        &[
            "chart",
            &example("hayes.toml"),
            "--x",
            "a=-2,0.9,25",
            "--y",
            "b=-3,1.5,22",
        ],
        "chart",
    );
}

#[test]
fn chart_json_has_the_contract_fields_and_the_hayes_boundaries() {
    let out = dde(&[
        "chart",
        &example("hayes.toml"),
        "--x",
        "a=-2,0.9,30",
        "--y",
        "b=-3,1.5,20",
        "--json",
    ]);
    let v: Value = serde_json::from_slice(ok(&out)).unwrap();
    assert_eq!(v["x"]["name"], "a");
    assert_eq!(v["y"]["points"], 20);
    let rows = v["abscissa"].as_array().unwrap();
    assert_eq!(rows.len(), 20);
    assert_eq!(rows[0].as_array().unwrap().len(), 30);
    assert_eq!(v["certified"].as_array().unwrap().len(), 20);
    let bs = v["boundaries"].as_array().unwrap();
    assert_eq!(bs.len(), 2);
    for b in bs {
        assert_eq!(b["closed"], false);
        assert_eq!(b["confirmed"], true);
        for p in b["points"].as_array().unwrap() {
            let (a, bb, w) = (
                p[0].as_f64().unwrap(),
                p[1].as_f64().unwrap(),
                p[2].as_f64().unwrap(),
            );
            if b["kind"] == "real" {
                assert!((a + bb).abs() < 1e-8);
            } else {
                assert!((a - w / w.tan()).abs() < 1e-8 && (bb + w / w.sin()).abs() < 1e-8);
            }
        }
    }
}

#[test]
fn chart_plots_png_and_svg_and_a_resonator_chart_runs() {
    for ext in ["png", "svg"] {
        let path = tmp(&format!("hayes.{ext}"));
        let p = path.display().to_string();
        let out = dde(&[
            "chart",
            &example("hayes.toml"),
            "--x",
            "a=-2,0.9,12",
            "--y",
            "b=-3,1.5,12",
            "--plot",
            &p,
        ]);
        ok(&out);
        let bytes = std::fs::read(&path).unwrap();
        if ext == "png" {
            assert_eq!(&bytes[..4], b"\x89PNG");
        } else {
            let text: String = String::from_utf8_lossy(&bytes).split_whitespace().collect();
            // The axes are labelled with the parameter names.
            assert!(
                text.contains("<svg") && text.contains(">a</text>") && text.contains(">b</text>")
            );
        }
    }
    // The resonator's own fields are parameters: the extended DR is stable at alpha = 1.
    let out = dde(&[
        "chart",
        &example("resonator.toml"),
        "--x",
        "wbar=0.5,2.5,8",
        "--y",
        "alpha=0.9,1.1,3",
        "--json",
    ]);
    let v: Value = serde_json::from_slice(ok(&out)).unwrap();
    for row in v["stable"].as_array().unwrap() {
        assert!(row.as_array().unwrap().iter().all(|s| s == true), "{row}");
    }
}

#[test]
fn bad_parameters_and_arguments_exit_2_naming_what_is_wrong() {
    let write = |name: &str, text: &str| {
        let p = tmp(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let cases = [
        (
            write("unknown.toml", "[quasi_polynomial]\ndelays = [0.0, 1.0]\ncoefficients = [[\"kk\", 1.0], [1.0]]\n"),
            vec!["show"],
            "quasi_polynomial.coefficients[0][0]",
        ),
        (
            write("divzero.toml", "[parameters]\nk = 0.5\n[quasi_polynomial]\ndelays = [0.0, 1.0]\ncoefficients = [[\"1 / (k - 0.5)\", 1.0], [1.0]]\n"),
            vec!["show"],
            "division by zero",
        ),
        (
            write("negdelay.toml", "[parameters]\ntau = 1.0\n[quasi_polynomial]\ndelays = [0.0, \"-tau\"]\ncoefficients = [[1.0, 1.0], [1.0]]\n"),
            vec!["show"],
            "quasi_polynomial.delays[1]",
        ),
        (
            write("negsys.toml", "[parameters]\ntau = 1.0\n[linear_system]\na0 = [[-1.0]]\n[[linear_system.delayed]]\ntau = \"tau - 2\"\na = [[0.5]]\n"),
            vec!["show"],
            "linear_system.delayed[0].tau",
        ),
    ];
    for (file, cmd, expected) in &cases {
        let mut args = cmd.clone();
        args.push(file);
        let out = dde(&args);
        assert_eq!(out.status.code(), Some(2), "{file}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(expected), "{file}: {err}");
    }
    let osc = example("delayed_feedback.toml");
    for (args, expected) in [
        (
            vec!["sweep", osc.as_str(), "--vary", "kk=0,1,10"],
            "unknown parameter `kk`",
        ),
        (
            vec!["sweep", osc.as_str(), "--vary", "k=1,0,10"],
            "MIN < MAX",
        ),
        (vec!["sweep", osc.as_str(), "--vary", "k=0,1,1"], "POINTS"),
        (
            vec!["sweep", osc.as_str(), "--vary", "k=NaN,1,10"],
            "finite",
        ),
        (
            vec!["sweep", osc.as_str(), "--vary", "k=0,1"],
            "NAME=MIN,MAX,POINTS",
        ),
        (
            vec!["sweep", osc.as_str(), "--vary", "tau=-1,1,10"],
            "quasi_polynomial.delays[1]",
        ),
        (
            vec![
                "sweep",
                osc.as_str(),
                "--vary",
                "k=0,1,10",
                "--shard",
                "5/4",
            ],
            "--shard",
        ),
        (
            vec![
                "sweep",
                osc.as_str(),
                "--vary",
                "k=0,1,10",
                "--shard",
                "0/4",
            ],
            "--shard",
        ),
        (vec!["sweep", osc.as_str()], "--vary"),
        (
            vec!["chart", osc.as_str(), "--x", "k=0,1,5", "--y", "k=0,1,5"],
            "two parameters",
        ),
        (
            vec![
                "chart",
                osc.as_str(),
                "--x",
                "k=0,1,5",
                "--y",
                "tau=1,2,5",
                "--plot",
                "out.gif",
            ],
            ".png or .svg",
        ),
        (vec!["merge", osc.as_str()], "not a part"),
    ] {
        let out = dde(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(expected), "{args:?}: {err}");
    }
}

#[test]
fn a_resonator_file_swept_in_wbar_equals_the_variant_shorthand() {
    let file = tmp("classical.toml");
    std::fs::write(&file, "[resonator]\nvariant = \"classical\"\nwbar = 1.0\n").unwrap();
    let f = file.display().to_string();
    let out = dde(&["sweep", &f, "--vary", "wbar=0.3,3,55", "--json"]);
    let v: Value = serde_json::from_slice(ok(&out)).unwrap();
    let out = dde(&[
        "sweep",
        "--variant",
        "classical",
        "--wbar",
        "0.3,3,55",
        "--json",
    ]);
    let w: Value = serde_json::from_slice(ok(&out)).unwrap();
    // The same family, so the same numbers to the bit.
    assert_eq!(v["stable_intervals"], w["stable_intervals"]);
    for (p, q) in v["points"]
        .as_array()
        .unwrap()
        .iter()
        .zip(w["points"].as_array().unwrap())
    {
        assert_eq!(p["abscissa"], q["abscissa"]);
        assert_eq!(p["value"], q["wbar"]);
    }
    // The paper's classical interval is about 0.8 - 1.74: a stabilising crossing at its lower
    // end, a destabilising one at its upper end, both Hopf pairs.
    let c = v["crossings"].as_array().unwrap();
    assert_eq!(c.len(), 2);
    assert_eq!(
        (c[0]["direction"].as_i64(), c[1]["direction"].as_i64()),
        (Some(-1), Some(1))
    );
    assert!(c
        .iter()
        .all(|x| x["omega"].as_f64().unwrap() > 0.0 && x["confirmed"] == true));
}

#[test]
fn a_nonlinear_file_is_swept_at_its_equilibrium_to_the_published_hopf_point() {
    // DDE-BIFTOOL's neuron demo (Shayer & Campbell 2000): the first Hopf point of the trivial
    // equilibrium at a21 = 0.80712, omega = 0.78197 (five digits published).
    let out = dde(&[
        "sweep",
        &example("neuron.toml"),
        "--vary",
        "a21=0.7,0.9,21",
        "--json",
    ]);
    let v: Value = serde_json::from_slice(ok(&out)).unwrap();
    let c = &v["crossings"][0];
    assert!((c["value"].as_f64().unwrap() - 0.80712).abs() < 5e-6, "{c}");
    assert!((c["omega"].as_f64().unwrap() - 0.78197).abs() < 5e-6, "{c}");
    assert_eq!(c["direction"], 1);
    assert_eq!(c["confirmed"], true);
}

/// A 20-state system (above the exact expansion's 16 states: `det M(s)` by LU) with the
/// parameters `g` (a shift of every mode) and `b` (the delayed gain of the first): upper
/// triangular, so `det M(s)` is the product of the diagonal's
/// `s - (alpha_i + g) - b_i e^{-s tau_i}`. The first factor has a real root through 0 exactly
/// where `-1 + g + b = 0`; every other factor has `|b_i| < -(alpha_i + g)` on the ranges
/// swept, so it is stable for every delay (Hayes 1950).
fn twenty_state_file() -> PathBuf {
    const N: usize = 20;
    let mut rows = Vec::new();
    let mut delayed = [Vec::new(), Vec::new()];
    for i in 0..N {
        let mut a0 = Vec::new();
        let mut ak = [Vec::new(), Vec::new()];
        for j in 0..N {
            let entry = if i == j {
                if i == 0 {
                    "\"-1 + g\"".to_string()
                } else {
                    format!("\"{} + g\"", -3.0 - 0.1 * i as f64)
                }
            } else if j > i {
                "0.1".to_string()
            } else {
                "0.0".to_string()
            };
            a0.push(entry);
            for (k, m) in ak.iter_mut().enumerate() {
                let value = if i == j && i % 2 == k {
                    if i == 0 {
                        "\"b\"".to_string()
                    } else {
                        format!("{}", if i % 3 == 0 { 0.5 } else { -0.5 })
                    }
                } else if j > i {
                    "0.05".to_string()
                } else {
                    "0.0".to_string()
                };
                m.push(value);
            }
        }
        rows.push(format!("[{}]", a0.join(", ")));
        for k in 0..2 {
            delayed[k].push(format!("[{}]", ak[k].join(", ")));
        }
    }
    let text = format!(
        "[parameters]\ng = 0.0\nb = 0.5\n\n[linear_system]\na0 = [{}]\n\n\
         [[linear_system.delayed]]\ntau = 1.0\na = [{}]\n\n\
         [[linear_system.delayed]]\ntau = 0.7\na = [{}]\n",
        rows.join(",\n  "),
        delayed[0].join(",\n  "),
        delayed[1].join(",\n  ")
    );
    let path = tmp("twenty_states.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn sweep_and_chart_take_systems_above_the_expansion_limit() {
    let file = twenty_state_file();
    let f = file.display().to_string();
    // Ten points: no grid value lands on the crossing at g = 0.5.
    let out = dde(&["sweep", &f, "--vary", "g=0,1,10", "--json"]);
    let v: Value = serde_json::from_slice(ok(&out)).unwrap();
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 10);
    assert!(pts.iter().all(|p| p["certified"] == true), "{v}");
    let crossings = v["crossings"].as_array().unwrap();
    assert_eq!(crossings.len(), 1, "{v}");
    let c = &crossings[0];
    assert!((c["value"].as_f64().unwrap() - 0.5).abs() < 1e-8, "{c}");
    assert!(c["omega"].as_f64().unwrap().abs() < 1e-8, "{c}");
    assert_eq!(c["direction"].as_i64(), Some(1), "{c}");

    let out = dde(&[
        "chart",
        &f,
        "--x",
        "g=0,1,8",
        "--y",
        "b=0.3,0.7,6",
        "--json",
    ]);
    let v: Value = serde_json::from_slice(ok(&out)).unwrap();
    let bs = v["boundaries"].as_array().unwrap();
    assert!(!bs.is_empty(), "{v}");
    for b in bs {
        assert_eq!(b["kind"], "real", "{b}");
        for p in b["points"].as_array().unwrap() {
            let (g, bb) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
            assert!((g + bb - 1.0).abs() < 1e-8, "{p}");
        }
    }
}

/// A sweep of a neutral file carries each point's error bar, and its abscissa is the root right
/// of the chain bound that `dde abscissa` certifies (the point at `a = 0.3` is the file
/// `tests/data/neutral_two_delays.toml`: the root -0.19990011138 + 21.9016483i), not the chain
/// bound 2e-3 below it.
#[test]
fn a_neutral_sweep_carries_error_bars_and_finds_the_root_right_of_the_chains() {
    let out = dde(&[
        "sweep",
        "tests/data/neutral_two_delays_swept.toml",
        "--vary",
        "a=0.2,0.4,5",
        "--json",
    ]);
    let v: Value = serde_json::from_slice(ok(&out)).unwrap();
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 5);
    for p in pts {
        let e = p["abscissa_error"].as_f64().expect("an error bar");
        assert!((0.0..1e-6).contains(&e), "{p}");
        assert_eq!(p["certified"], true, "{p}");
    }
    let mid = &pts[2];
    assert!(
        (mid["abscissa"].as_f64().unwrap() + 0.19990011138).abs() < 1e-10,
        "{mid}"
    );
    assert!(
        (mid["rightmost"]["im"].as_f64().unwrap() - 21.9016483).abs() < 1e-6,
        "{mid}"
    );
}
