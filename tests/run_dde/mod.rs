//! Running the `dde` binary from the integration tests of the newer subcommands: its output,
//! its JSON, and the bad-input statuses. Each test binary uses a part of it.
#![allow(dead_code)]

use std::process::{Command, Output};

use serde_json::Value;

/// `dde ARGS` from the repository root.
pub fn dde(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dde"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("dde runs")
}

/// The JSON printed by a successful `dde ARGS`.
pub fn json(args: &[&str]) -> Value {
    let out = dde(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

/// Each `(args, needle)`: `dde ARGS` exits 2 with `needle` in its message.
pub fn assert_input_errors(cases: &[(&[&str], &str)]) {
    for (args, needle) in cases {
        let out = dde(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
