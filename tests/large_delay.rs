//! The 8-delay retarded benchmark of Vyhlidal & Zitek (2009) as a problem file
//! (`tests/data/vyhlidal_zitek_2009_retarded.toml`): `auto` certifies the published 202 roots in
//! `[-4.5, 2.5] x [0, 50]` and says why it used QPmR; `spectral` gives up at once (uncertified, with
//! the count) instead of computing an unresolved collocation for a minute.

use std::process::Command;
use std::time::Instant;

const FILE: &str = "tests/data/vyhlidal_zitek_2009_retarded.toml";
const REGION: &str = "--region=-4.5,2.5,0,50";

fn dde(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dde"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("dde runs")
}

#[test]
fn auto_certifies_the_published_202_roots_and_explains_its_choice() {
    let out = dde(&["roots", FILE, REGION, "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["count"], 202);
    assert_eq!(v["certified"], true);
    assert_eq!(v["roots"].as_array().unwrap().len(), 202);
    let why = v["notes"][0].as_str().unwrap();
    assert!(why.starts_with("auto: qpmr ("), "{why}");
    assert!(why.contains("over the spectral budget"), "{why}");
}

#[test]
fn spectral_gives_up_within_a_second() {
    let t = Instant::now();
    let out = dde(&["roots", FILE, REGION, "--method", "spectral", "--json"]);
    let elapsed = t.elapsed().as_secs_f64();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["certified"], false);
    assert_eq!(v["count"], 202);
    assert_eq!(v["roots"].as_array().unwrap().len(), 0);
    let why = v["notes"][0].as_str().unwrap();
    assert!(why.contains("spectral gives up"), "{why}");
    assert!(why.contains("N = 668"), "{why}");
    // Parsing, planning and the argument-principle count take milliseconds; the margin is for a
    // busy machine.
    assert!(elapsed < 5.0, "took {elapsed} s");
}
