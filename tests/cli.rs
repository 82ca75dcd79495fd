//! The `dde` command line against the contract of `../shared/design.md` §4.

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
