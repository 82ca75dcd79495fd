//! The `dde` command line against its contract (the subcommands and JSON fields of the README).

use std::process::Command;

fn dde(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dde"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("dde runs")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = dde(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

#[test]
fn tune_prints_the_table_2_row() {
    let v = json(&[
        "tune",
        "--variant",
        "extended",
        "--freq-hz",
        "80",
        "--branch",
        "2",
        "--json",
    ]);
    assert_eq!(v["variant"], "extended");
    assert_eq!(v["branch"], 2);
    assert_eq!(format!("{:.0}", v["g_p"].as_f64().unwrap()), "-1954");
    assert_eq!(format!("{:.2}", v["g_v"].as_f64().unwrap()), "0.01");
    assert_eq!(format!("{:.4}", v["tau"].as_f64().unwrap()), "0.0125");
    assert_eq!(format!("{:.2}", v["wbar"].as_f64().unwrap()), "2.67");
    assert!((v["omega"].as_f64().unwrap() - 2.0 * std::f64::consts::PI * 80.0).abs() < 1e-9);
    assert_eq!(v["freq_hz"].as_f64().unwrap(), 80.0);
}

#[test]
fn tune_classical_reports_g_as_g_v() {
    let v = json(&[
        "tune",
        "--variant",
        "classical",
        "--freq-hz",
        "30",
        "--json",
    ]);
    assert_eq!(v["g_p"].as_f64().unwrap(), 0.0);
    assert_eq!(format!("{:.4}", v["g_v"].as_f64().unwrap()), "0.0101");
    assert_eq!(format!("{:.3}", v["tau"].as_f64().unwrap()), "0.034");
}

#[test]
fn tune_table_output_is_readable() {
    let out = dde(&["tune", "--variant", "extended", "--freq-hz", "15"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("g_p") && text.contains("240.056"));
}

#[test]
fn tune_rejects_bad_input_with_status_2() {
    for args in [
        &[
            "tune",
            "--variant",
            "classical",
            "--freq-hz",
            "80",
            "--branch",
            "1",
        ][..],
        &["tune", "--variant", "classical", "--freq-hz", "-3"],
        &["tune", "--variant", "classical", "--freq-hz", "NaN"],
        &["tune", "--variant", "bogus", "--freq-hz", "30"],
        &[
            "tune",
            "--variant",
            "extended",
            "--freq-hz",
            "30",
            "--param",
            "j_a=-1",
        ],
        &[
            "tune",
            "--variant",
            "extended",
            "--freq-hz",
            "30",
            "--param",
            "x=1",
        ],
        &["tune", "--variant", "extended"],
    ] {
        let out = dde(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
    }
}

#[test]
fn show_resonator_prints_corrected_eq_17() {
    let v = json(&["show", "docs/examples/resonator.toml", "--json"]);
    assert_eq!(v["kind"], "resonator");
    assert_eq!(v["dim"], 4);
    assert_eq!(v["neutral"], false);
    let (ka, ba, ja, k1, b1, j1) = (320.0, 0.01, 0.009, 6420.0, 90.0, 0.045);
    let w = 2.0 * std::f64::consts::PI * 15.0;
    let gp = ka - ja * w * w;
    let c = &v["quasi_polynomial"]["coefficients"];
    let c0 = c[0][0].as_f64().unwrap();
    let expected = k1 * (ka - gp) / (ja * j1);
    assert!((c0 - expected).abs() < 1e-12 * expected);
    let c1 = c[1][1].as_f64().unwrap();
    assert!((c1 + ba * k1 / (ja * j1)).abs() < 1e-9, "g_v = b_a: {c1}");
    let _ = b1;
    let delays = v["delays"].as_array().unwrap();
    assert_eq!(delays.len(), 1);
    assert!((delays[0].as_f64().unwrap() - 2.0 * std::f64::consts::PI / w).abs() < 1e-12);
}

#[test]
fn show_neutral_quasi_polynomial() {
    let v = json(&["show", "docs/examples/neutral.toml", "--json"]);
    assert_eq!(v["kind"], "quasi_polynomial");
    assert_eq!(v["neutral"], true);
    assert_eq!(v["quasi_polynomial"]["delays"].as_array().unwrap().len(), 4);
}

#[test]
fn unknown_subcommand_is_status_2() {
    assert_eq!(dde(&["frobnicate"]).status.code(), Some(2));
}

#[test]
fn roots_of_s_plus_exp_are_lambert_w_values() {
    for method in ["qpmr", "spectral", "newton", "auto"] {
        let v = json(&[
            "roots",
            "docs/examples/retarded_scalar.toml",
            "--region",
            "-10,2,0,30",
            "--method",
            method,
            "--json",
        ]);
        assert_eq!(v["count"], 5, "{method}");
        assert_eq!(v["certified"], true, "{method}");
        let roots = v["roots"].as_array().unwrap();
        assert_eq!(roots.len(), 5, "{method}");
        for k in 0..5i64 {
            // Roots of s + e^{-s}: s = W_k(-1), upper half-plane for k >= 0.
            let w = spectral::lambert_w::lambert_w(k, num_complex::Complex64::new(-1.0, 0.0));
            let hit = roots.iter().any(|r| {
                let (re, im) = (r["re"].as_f64().unwrap(), r["im"].as_f64().unwrap());
                ((re - w.re).powi(2) + (im - w.im).powi(2)).sqrt() < 1e-12 * w.norm()
            });
            assert!(hit, "{method}: W_{k}(-1) = {w} missing");
        }
        assert!(v["stats"]["wall_time_s"].as_f64().unwrap() >= 0.0);
    }
}

#[test]
fn newton_from_a_guess() {
    let v = json(&[
        "roots",
        "docs/examples/retarded_scalar.toml",
        "--region",
        "-1,0,0,2",
        "--method",
        "newton",
        "--guess",
        "-0.3,1.3",
        "--json",
    ]);
    let r = &v["roots"][0];
    assert!((r["re"].as_f64().unwrap() + 0.3181315052047641).abs() < 1e-14);
    assert!((r["im"].as_f64().unwrap() - 1.3372357014306895).abs() < 1e-14);
    assert_eq!(v["certified"], true);
}

#[test]
fn abscissa_by_two_methods_agrees_and_is_certified() {
    let s = json(&["abscissa", "docs/examples/resonator.toml", "--json"]);
    let q = json(&[
        "abscissa",
        "docs/examples/resonator.toml",
        "--method",
        "qpmr",
        "--json",
    ]);
    for v in [&s, &q] {
        assert_eq!(v["certified"], true);
        assert_eq!(v["stable"], true);
    }
    let (a, b) = (
        s["abscissa"].as_f64().unwrap(),
        q["abscissa"].as_f64().unwrap(),
    );
    assert!((a - b).abs() < 1e-10 * a.abs(), "{a} vs {b}");
    let scalar = json(&["abscissa", "docs/examples/retarded_scalar.toml", "--json"]);
    assert!((scalar["abscissa"].as_f64().unwrap() + 0.3181315052047641).abs() < 1e-13);
}

#[test]
fn roots_and_abscissa_reject_bad_input_with_status_2() {
    for args in [
        &[
            "roots",
            "docs/examples/retarded_scalar.toml",
            "--region",
            "2,-10,0,30",
        ][..],
        &[
            "roots",
            "docs/examples/retarded_scalar.toml",
            "--region",
            "0,0,0,30",
        ],
        &[
            "roots",
            "docs/examples/retarded_scalar.toml",
            "--region",
            "0,1,NaN,30",
        ],
        &[
            "roots",
            "docs/examples/retarded_scalar.toml",
            "--region",
            "0,1,2",
        ],
        &[
            "roots",
            "docs/examples/retarded_scalar.toml",
            "--region",
            "-1,1,0,1",
            "--method",
            "magic",
        ],
        &[
            "roots",
            "docs/examples/retarded_scalar.toml",
            "--region",
            "-1e9,1e9,0,1e9",
            "--method",
            "qpmr",
        ],
        &[
            "abscissa",
            "docs/examples/resonator.toml",
            "--method",
            "magic",
        ],
    ] {
        let out = dde(args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            !String::from_utf8_lossy(&out.stderr).contains("panicked"),
            "{args:?}"
        );
    }
}

#[test]
fn simulate_csv_has_header_first_and_last_times() {
    let out = dde(&[
        "simulate",
        "docs/examples/oscillator.toml",
        "--t-end",
        "1.0",
        "--dt",
        "0.01",
        "--every",
        "7",
        "--csv",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,x0,x1"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows[0], vec![0.0, 1.0, 0.0], "the history's value at t = 0");
    assert!(
        (rows.last().unwrap()[0] - 1.0).abs() < 1e-12,
        "the last time is t_end"
    );
    // 100 steps, every 7th: 0, 7, ..., 98, and the last (100).
    assert_eq!(rows.len(), 15 + 1);
    // Before the delay acts (t < 1.3) the oscillator is x'' + 0.2 x' + 4 x = 0, x(0) = 1:
    // x(t) = e^{-0.1 t} (cos(w t) + 0.1/w sin(w t)), w = sqrt(4 - 0.01).
    let w = (4.0f64 - 0.01).sqrt();
    for r in &rows {
        let t = r[0];
        let exact = (-0.1 * t).exp() * ((w * t).cos() + 0.1 / w * (w * t).sin());
        assert!((r[1] - exact).abs() < 1e-8, "t = {t}: {} vs {exact}", r[1]);
    }
}

#[test]
fn simulate_methods_agree_on_the_resonator() {
    let a = json(&[
        "simulate",
        "docs/examples/resonator.toml",
        "--t-end",
        "1",
        "--json",
    ]);
    let b = json(&[
        "simulate",
        "docs/examples/resonator.toml",
        "--t-end",
        "1",
        "--method",
        "method-of-steps",
        "--rtol",
        "1e-11",
        "--atol",
        "1e-13",
        "--json",
    ]);
    let (xa, xb) = (
        a["final_state"].as_array().unwrap(),
        b["final_state"].as_array().unwrap(),
    );
    for (u, v) in xa.iter().zip(xb) {
        let (u, v) = (u.as_f64().unwrap(), v.as_f64().unwrap());
        assert!((u - v).abs() < 1e-6 * v.abs().max(1e-6), "{u} vs {v}");
    }
    assert!(b["stats"]["steps"].as_u64().unwrap() > 0);
}

#[test]
fn simulate_rejects_bad_input_with_status_2() {
    let dir = std::env::temp_dir().join(format!("dde-cli-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad_history = dir.join("bad_history.toml");
    std::fs::write(
        &bad_history,
        "[linear_system]\na0 = [[-1.0]]\n[[linear_system.delayed]]\ntau = 1.0\na = [[0.5]]\n[simulation]\nhistory = [1.0, 2.0]\n",
    )
    .unwrap();
    let bad = bad_history.to_str().unwrap();
    for args in [
        &[
            "simulate",
            "docs/examples/resonator.toml",
            "--t-end",
            "1",
            "--dt",
            "0",
        ][..],
        &[
            "simulate",
            "docs/examples/resonator.toml",
            "--t-end",
            "1",
            "--dt",
            "-1e-3",
        ],
        &[
            "simulate",
            "docs/examples/resonator.toml",
            "--t-end",
            "1",
            "--dt",
            "NaN",
        ],
        &["simulate", "docs/examples/resonator.toml", "--t-end", "-1"],
        &["simulate", "docs/examples/resonator.toml", "--t-end", "NaN"],
        &[
            "simulate",
            "docs/examples/resonator.toml",
            "--t-end",
            "1",
            "--dt",
            "0.5",
        ],
        &[
            "simulate",
            "docs/examples/resonator.toml",
            "--t-end",
            "1",
            "--method",
            "euler",
        ],
        &[
            "simulate",
            "docs/examples/resonator.toml",
            "--t-end",
            "1",
            "--every",
            "0",
        ],
        &[
            "simulate",
            "docs/examples/retarded_scalar.toml",
            "--t-end",
            "1",
        ],
        &["simulate", bad, "--t-end", "1"],
    ] {
        let out = dde(args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            !String::from_utf8_lossy(&out.stderr).contains("panicked"),
            "{args:?}"
        );
    }
}

/// Inputs found in review to panic, hang or exhaust memory: each now ends with a typed error
/// (status 2) or an honest uncertified answer, and never a panic.
#[test]
fn extreme_inputs_end_in_typed_errors_not_panics() {
    let dir = std::env::temp_dir().join(format!("dde-cli-extreme-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let huge_coefficients = file(
        "huge.toml",
        "[quasi_polynomial]\ndelays = [0.0, 1.0]\ncoefficients = [[1e308, 1.0], [1e308]]\n",
    );
    let huge_delay = file(
        "huge_delay.toml",
        "[quasi_polynomial]\ndelays = [0.0, 1e300]\ncoefficients = [[0.0, 1.0], [1.0]]\n",
    );
    let huge_alpha = file(
        "alpha.toml",
        "[resonator]\nvariant = \"extended\"\nfreq_hz = 30.0\nalpha = 1e308\n",
    );
    let rows: Vec<String> = (0..32)
        .map(|i| {
            let row: Vec<String> = (0..32)
                .map(|j| if i == j { "-1.0".into() } else { "0.0".into() })
                .collect();
            format!("[{}]", row.join(", "))
        })
        .collect();
    let big = file(
        "big.toml",
        &format!("[linear_system]\na0 = [{}]\n", rows.join(", ")),
    );
    let scalar = "docs/examples/retarded_scalar.toml";
    let cases: Vec<Vec<&str>> = vec![
        vec![
            "roots",
            scalar,
            "--region",
            "-1e308,1e308,0,1",
            "--method",
            "qpmr",
        ],
        vec![
            "roots",
            scalar,
            "--region",
            "0,5e-324,0,1",
            "--method",
            "qpmr",
        ],
        vec!["roots", scalar, "--region", "-1,1,0,5e6"],
        vec!["abscissa", &huge_coefficients],
        vec!["abscissa", &huge_coefficients, "--method", "qpmr"],
        vec!["abscissa", &huge_delay, "--method", "qpmr"],
        vec!["show", &huge_alpha],
        vec![
            "tune",
            "--variant",
            "extended",
            "--freq-hz",
            "30",
            "--alpha",
            "1e308",
        ],
        vec!["show", &big],
        vec![
            "sweep",
            "--variant",
            "extended",
            "--wbar",
            "0.5,1.5,18446744073709551615",
        ],
    ];
    for args in &cases {
        let out = dde(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    }
    // Regions whose argument-principle sampling would not fit the budget: an uncertified answer.
    for region in ["0,5e-324,0,1", "-1,1,0,1e308"] {
        let v = json(&[
            "roots", scalar, "--region", region, "--method", "spectral", "--json",
        ]);
        assert_eq!(v["certified"], false, "{region}");
    }
}
