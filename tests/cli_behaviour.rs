//! `dde` as a Unix tool: enumerated values listed by `--help`, lists split by clap, defaults
//! printed as written, the split step options, runnable examples in every subcommand's help,
//! shell completions, a closed pipe, state names in the CSV header and plain notes.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

fn dde(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dde"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("dde runs")
}

fn stdout(args: &[&str]) -> String {
    let out = dde(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_str(&stdout(args)).expect("one JSON object")
}

const SUBCOMMANDS: [&str; 9] = [
    "tune",
    "show",
    "roots",
    "abscissa",
    "simulate",
    "sweep",
    "chart",
    "equilibrium",
    "completions",
];

#[test]
fn help_lists_the_names_each_crate_registers() {
    let roots = stdout(&["roots", "--help"]);
    for name in spectral::roots::finder_names() {
        assert!(roots.contains(name), "roots --help misses {name}");
    }
    // Each registry row is listed with its one-line description.
    for f in spectral::roots::registry() {
        assert!(
            roots.contains(&format!("- {}:", f.name)) && roots.contains(f.about),
            "{roots}"
        );
    }
    let simulate = stdout(&["simulate", "--help"]);
    for e in integrators::registry() {
        assert!(
            simulate.contains(&format!("- {}:", e.name)) && simulate.contains(e.about),
            "{simulate}"
        );
    }
    assert!(simulate.contains("[default: 1e-8]"), "{simulate}");
    assert!(simulate.contains("[default: 1e-10]"));
    assert!(!simulate.contains("0.00000001"));
    for sub in ["tune", "sweep"] {
        let h = stdout(&[sub, "--help"]);
        assert!(
            h.contains("[possible values: classical, extended, passive]"),
            "{sub}: {h}"
        );
    }
    assert!(stdout(&["abscissa", "--help"]).contains("[possible values: auto, spectral, qpmr]"));
}

#[test]
fn an_unlisted_name_is_refused_with_status_2_and_the_list() {
    for args in [
        &["tune", "--variant", "bogus", "--freq-hz", "15"][..],
        &[
            "simulate",
            "docs/examples/oscillator.toml",
            "--t-end",
            "1",
            "--method",
            "euler",
        ],
        &[
            "abscissa",
            "docs/examples/oscillator.toml",
            "--method",
            "newton",
        ],
    ] {
        let out = dde(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("possible values"), "{args:?}: {err}");
    }
}

/// The examples at the end of each subcommand's help run as printed (from the repository root)
/// and succeed.
#[test]
fn every_help_ends_with_examples_that_run() {
    for sub in SUBCOMMANDS {
        let help = stdout(&[sub, "--help"]);
        let (_, examples) = help
            .split_once("Examples:\n")
            .unwrap_or_else(|| panic!("{sub} --help has no examples"));
        let lines: Vec<&str> = examples.lines().filter(|l| !l.trim().is_empty()).collect();
        assert!(!lines.is_empty(), "{sub}");
        for line in lines {
            let words: Vec<&str> = line.split_whitespace().collect();
            assert_eq!(words[0], "dde", "{line}");
            assert_eq!(words[1], sub, "{line}");
            // A redirection is the shell's business.
            let end = words.iter().position(|w| *w == ">").unwrap_or(words.len());
            let out = dde(&words[1..end]);
            assert!(
                out.status.success(),
                "`{line}`: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            assert!(!out.stdout.is_empty(), "`{line}` printed nothing");
        }
    }
}

#[test]
fn completions_name_every_subcommand() {
    let bash = stdout(&["completions", "bash"]);
    assert!(bash.contains("complete -F _dde"), "{bash}");
    for sub in SUBCOMMANDS {
        assert!(bash.contains(sub), "bash completion misses {sub}");
    }
    // The enumerated values are completed too.
    assert!(bash.contains("method-of-steps-dop853"));
    for shell in ["zsh", "fish", "elvish", "powershell"] {
        assert!(!stdout(&["completions", shell]).is_empty(), "{shell}");
    }
    assert_eq!(dde(&["completions", "tcsh"]).status.code(), Some(2));
}

/// `dde ... | head -1`: the reader closes the pipe after one line; dde stops with status 0 and
/// prints nothing on stderr (clap_complete alone would panic on the failed write).
#[test]
fn closed_pipe_after_one_line_is_quiet() {
    for args in [
        &["completions", "bash"][..],
        &[
            "roots",
            "docs/examples/resonator.toml",
            "--region",
            "-200,20,0,3000",
            "--method",
            "qpmr",
        ],
        &[
            "simulate",
            "docs/examples/oscillator.toml",
            "--t-end",
            "50",
            "--csv",
        ],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_dde"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        assert!(!line.is_empty());
        let out = child.wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(0), "{args:?}");
        assert!(
            out.stderr.is_empty(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn lists_are_split_by_clap_and_checked_for_length() {
    // --region with the = form and spaces-free list, --guess as two pairs in one list: the roots
    // of s + e^{-s} nearest the guesses are the Lambert W values W_0(-1), W_1(-1) (negated).
    let v = json(&[
        "roots",
        "docs/examples/retarded_scalar.toml",
        "--region=-3,1,0,10",
        "--method",
        "newton",
        "--guess",
        "-0.3,1.3,-2,7.5",
        "--json",
    ]);
    let roots = v["roots"].as_array().unwrap();
    assert_eq!(roots.len(), 2, "{v}");
    for (args, needle) in [
        (
            &[
                "roots",
                "docs/examples/retarded_scalar.toml",
                "--region",
                "-1,0,0",
            ][..],
            "--region",
        ),
        (
            &[
                "roots",
                "docs/examples/retarded_scalar.toml",
                "--region",
                "-1,0,x,2",
            ],
            "--region",
        ),
        (
            &[
                "roots",
                "docs/examples/retarded_scalar.toml",
                "--region",
                "-1,0,0,2",
                "--method",
                "newton",
                "--guess",
                "-0.3,1.3,4",
            ],
            "--guess",
        ),
        (
            &["sweep", "--variant", "classical", "--wbar", "0.5,1"],
            "--wbar",
        ),
        (
            &["sweep", "--variant", "classical", "--wbar", "0.5,1,2.5"],
            "--wbar",
        ),
    ] {
        let out = dde(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"));
    }
}

#[test]
fn roots_of_s_plus_exp_from_two_guesses_are_lambert_w_values() {
    let v = json(&[
        "roots",
        "docs/examples/retarded_scalar.toml",
        "--region",
        "-3,1,0,10",
        "--method",
        "newton",
        "--guess",
        "-0.3,1.3",
        "--guess",
        "-2,7.5",
        "--json",
    ]);
    // s + e^{-s} = 0 has s = W_k(-1): W_0(-1) = -0.318131505204764 + 1.337235701430689i,
    // W_1(-1) = -2.062277729598284 + 7.588631178472513i.
    let mut got: Vec<(f64, f64)> = v["roots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| (r["re"].as_f64().unwrap(), r["im"].as_f64().unwrap()))
        .collect();
    got.sort_by(|a, b| a.1.total_cmp(&b.1));
    let want = [
        (-0.318131505204764, 1.337235701430689),
        (-2.062277729598284, 7.588631178472513),
    ];
    assert_eq!(got.len(), 2);
    for (g, w) in got.iter().zip(want) {
        assert!(
            (g.0 - w.0).abs() < 1e-12 && (g.1 - w.1).abs() < 1e-12,
            "{g:?}"
        );
    }
}

/// RK4 takes `t_end / step` steps; the method of steps never exceeds `--max-step`, so it takes
/// at least `t_end / max_step` steps; `--dt` sets both.
#[test]
fn step_options_do_what_they_say() {
    let steps = |args: &[&str]| -> u64 {
        let mut a = vec![
            "simulate",
            "docs/examples/oscillator.toml",
            "--t-end",
            "2.6",
        ];
        a.extend_from_slice(args);
        a.push("--json");
        json(&a)["stats"]["steps"].as_u64().unwrap()
    };
    assert_eq!(steps(&["--step", "0.01"]), 260);
    assert_eq!(steps(&["--dt", "0.01"]), 260);
    let free = steps(&["--method", "method-of-steps"]);
    let bounded = steps(&["--method", "method-of-steps", "--max-step", "0.01"]);
    assert!(free < 260, "{free}");
    assert!(bounded >= 260, "{bounded}");
    assert!(steps(&["--method", "method-of-steps", "--dt", "0.01"]) >= 260);
    for (args, needle) in [
        (
            &["--method", "method-of-steps", "--step", "0.01"][..],
            "--step",
        ),
        (&["--max-step", "0.01"], "--max-step"),
        (&["--dt", "0.01", "--step", "0.01"], "--dt"),
    ] {
        let mut a = vec!["simulate", "docs/examples/oscillator.toml", "--t-end", "1"];
        a.extend_from_slice(args);
        let out = dde(&a);
        assert_eq!(out.status.code(), Some(2), "{a:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains(needle));
    }
}

#[test]
fn simulate_csv_header_names_the_resonator_states() {
    let text = stdout(&[
        "simulate",
        "docs/examples/resonator.toml",
        "--t-end",
        "0.01",
        "--csv",
    ]);
    assert_eq!(text.lines().next(), Some("t,th_a,dth_a,th_1,dth_1"));
    let text = stdout(&[
        "simulate",
        "docs/examples/oscillator.toml",
        "--t-end",
        "0.1",
        "--csv",
    ]);
    assert_eq!(text.lines().next(), Some("t,x0,x1"));
}

/// A note that reports an argument-principle count prints the number, not Rust's `Some(..)`,
/// and the number is the `count` of the same output.
#[test]
fn notes_hold_no_debug_text() {
    let v = json(&[
        "roots",
        "tests/data/vyhlidal_zitek_2009_retarded.toml",
        "--region",
        "-5,1,0,30",
        "--method",
        "spectral",
        "--json",
    ]);
    let notes: Vec<&str> = v["notes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    let count = v["count"].as_u64().expect("a count");
    let with_count = notes
        .iter()
        .find(|n| n.contains("counts"))
        .expect("a note on the count");
    assert!(with_count.contains(&format!("counts {count}")), "{notes:?}");
    for n in &notes {
        assert!(!n.contains("Some(") && !n.contains("None"), "{n}");
    }
}

/// Brent's evaluations are counted: at least both ends and one interior point, at most the
/// worst case of Brent's method, `(log2(width / tol) + 1)^2` (Brent 1973, ch. 4).
#[test]
fn brent_evaluations_count_the_refinement() {
    let v = json(&[
        "sweep",
        "--variant",
        "classical",
        "--wbar",
        "0.7,0.9,5",
        "--json",
    ]);
    let ends = v["interval_ends"].as_array().unwrap();
    let crossing = ends
        .iter()
        .flat_map(|e| [&e["lo"], &e["hi"]])
        .find(|e| e["kind"] == "crossing")
        .expect("the lower end 0.8407 is a crossing");
    let n = crossing["brent_evaluations"].as_u64().unwrap();
    let b = crossing["bracket"].as_array().unwrap();
    let width = (b[0].as_f64().unwrap() - b[1].as_f64().unwrap()).abs();
    // SweepOptions::default().end_tolerance
    let worst = ((width / 1e-10).log2() + 1.0).powi(2);
    assert!(
        n >= 3 && (n as f64) <= worst,
        "{n} evaluations, worst {worst}"
    );
}
