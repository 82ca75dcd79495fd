//! Problem files: valid ones parse to what they say; every kind of bad input is a typed error
//! naming the file and the field, and `dde` exits with status 2 without panicking.

use std::path::{Path, PathBuf};
use std::process::Command;

use torsional_dr::problem::{Problem, ProblemKind};
use torsional_dr::ProblemError;

fn write_temp(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dde-problem-files-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn dde(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dde"))
        .args(args)
        .output()
        .expect("dde runs")
}

/// The file is rejected by the library with an error naming `field`, and by `dde show` with
/// status 2 and the file and field on stderr.
fn assert_rejected(name: &str, text: &str, field: &str) {
    let path = write_temp(name, text);
    let err = Problem::from_file(&path).expect_err(name);
    let message = err.to_string();
    assert!(
        message.contains(name),
        "{name}: `{message}` does not name the file"
    );
    assert!(
        message.contains(field),
        "{name}: `{message}` does not name `{field}`"
    );
    let out = dde(&["show", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{name}: exit status");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains(field), "{name}: stderr `{stderr}`");
    assert!(!stderr.contains("panicked"), "{name}: panicked");
}

#[test]
fn example_files_parse() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/examples");
    let r = Problem::from_file(root.join("resonator.toml")).unwrap();
    match r.kind {
        ProblemKind::Resonator(cs) => {
            assert!((cs.tuning.omega - 2.0 * std::f64::consts::PI * 15.0).abs() < 1e-12);
            assert_eq!(cs.tuning.branch, 2);
        }
        other => panic!("{other:?}"),
    }
    let n = Problem::from_file(root.join("neutral.toml")).unwrap();
    assert!(n.quasi_polynomial().unwrap().is_neutral());
    let o = Problem::from_file(root.join("oscillator.toml")).unwrap();
    assert_eq!(o.dim(), 2);
    assert_eq!(o.simulation.history, Some(vec![1.0, 0.0]));
    let s = Problem::from_file(root.join("retarded_scalar.toml")).unwrap();
    assert!(!s.quasi_polynomial().unwrap().is_neutral());
}

#[test]
fn wbar_is_normalised_by_the_absorber_frequency() {
    let p = Problem::from_toml(
        "[resonator]\nvariant = \"classical\"\nwbar = 1.0\n",
        "wbar.toml",
    )
    .unwrap();
    match p.kind {
        ProblemKind::Resonator(cs) => {
            assert!((cs.tuning.omega - (320.0f64 / 0.009).sqrt()).abs() < 1e-9)
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn unknown_field() {
    assert_rejected(
        "unknown.toml",
        "[resonator]\nvariant = \"extended\"\nfreq_hz = 15.0\nbrnach = 2\n",
        "brnach",
    );
    assert_rejected(
        "unknown_param.toml",
        "[resonator]\nvariant = \"extended\"\nfreq_hz = 15.0\nparams = { k_x = 1.0 }\n",
        "k_x",
    );
}

#[test]
fn wrong_type() {
    assert_rejected(
        "wrong_type.toml",
        "[resonator]\nvariant = \"extended\"\nfreq_hz = \"fifteen\"\n",
        "freq_hz",
    );
    assert_rejected(
        "wrong_variant.toml",
        "[resonator]\nvariant = \"magic\"\nfreq_hz = 15.0\n",
        "variant",
    );
}

#[test]
fn not_a_number() {
    assert_rejected(
        "nan_coefficient.toml",
        "[quasi_polynomial]\ndelays = [0.0, 1.0]\ncoefficients = [[0.0, 1.0], [nan]]\n",
        "quasi_polynomial.coefficients[1][0]",
    );
    assert_rejected(
        "nan_matrix.toml",
        "[linear_system]\na0 = [[0.0, inf], [1.0, 0.0]]\n",
        "linear_system.a0[0][1]",
    );
    assert_rejected(
        "nan_freq.toml",
        "[resonator]\nvariant = \"classical\"\nfreq_hz = nan\n",
        "resonator.freq_hz",
    );
}

#[test]
fn negative_inertia() {
    assert_rejected(
        "negative_inertia.toml",
        "[resonator]\nvariant = \"extended\"\nfreq_hz = 15.0\nparams = { j_1 = -0.045 }\n",
        "resonator.params.j_1",
    );
    assert_rejected(
        "zero_inertia.toml",
        "[resonator]\nvariant = \"extended\"\nfreq_hz = 15.0\nparams = { j_a = 0.0 }\n",
        "resonator.params.j_a",
    );
}

#[test]
fn negative_delay() {
    assert_rejected(
        "negative_delay_qp.toml",
        "[quasi_polynomial]\ndelays = [0.0, -1.0]\ncoefficients = [[0.0, 1.0], [1.0]]\n",
        "quasi_polynomial.delays[1]",
    );
    assert_rejected(
        "negative_delay_ls.toml",
        "[linear_system]\na0 = [[-1.0]]\n[[linear_system.delayed]]\ntau = -0.5\na = [[1.0]]\n",
        "linear_system.delayed[0].tau",
    );
    assert_rejected(
        "negative_branch_delay.toml",
        "[resonator]\nvariant = \"classical\"\nfreq_hz = 80.0\nbranch = 1\n",
        "resonator.branch",
    );
}

#[test]
fn mismatched_sizes() {
    assert_rejected(
        "mismatch_delayed.toml",
        "[linear_system]\na0 = [[0.0, 1.0], [-1.0, 0.0]]\n[[linear_system.delayed]]\ntau = 1.0\na = [[1.0]]\n",
        "linear_system.delayed[0].a",
    );
    assert_rejected(
        "not_square.toml",
        "[linear_system]\na0 = [[0.0, 1.0], [-1.0]]\n",
        "linear_system.a0[1]",
    );
    assert_rejected(
        "rows_delays.toml",
        "[quasi_polynomial]\ndelays = [0.0, 1.0]\ncoefficients = [[0.0, 1.0]]\n",
        "quasi_polynomial.coefficients",
    );
    assert_rejected(
        "history.toml",
        "[linear_system]\na0 = [[-1.0]]\n[simulation]\nhistory = [1.0, 2.0]\n",
        "simulation.history",
    );
}

#[test]
fn zero_quasi_polynomial_and_missing_sections() {
    assert_rejected(
        "zero.toml",
        "[quasi_polynomial]\ndelays = [0.0]\ncoefficients = [[0.0, 0.0]]\n",
        "quasi_polynomial",
    );
    let path = write_temp("empty.toml", "# nothing\n");
    assert!(matches!(
        Problem::from_file(&path),
        Err(ProblemError::Sections { .. })
    ));
    assert_eq!(
        dde(&["show", path.to_str().unwrap()]).status.code(),
        Some(2)
    );
    let both = write_temp(
        "both.toml",
        "[quasi_polynomial]\ndelays = [0.0]\ncoefficients = [[1.0, 1.0]]\n[linear_system]\na0 = [[1.0]]\n",
    );
    assert!(matches!(
        Problem::from_file(&both),
        Err(ProblemError::Sections { .. })
    ));
}

#[test]
fn missing_file_is_bad_input() {
    let out = dde(&["show", "/nonexistent/problem.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/problem.toml"));
}
