//! Regression tests of the defects of the "certificates that never lie" issue, items 7 and 8:
//! each asserts the exit status and the message.

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn dde(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_dde"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("dde runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dde-robustness-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn overflowing_determinant_is_an_error_not_a_panic() {
    let p = file(
        "ovf.toml",
        "[linear_system]\na0 = [[1e300, 1e300], [1e300, 1e300]]\n\
         [[linear_system.delayed]]\ntau = 1.0\na = [[1e300, 1e300], [1e300, 1e300]]\n",
    );
    for cmd in ["show", "abscissa"] {
        let (code, _, err) = dde(&[cmd, p.to_str().unwrap()]);
        assert_eq!(code, 2, "{cmd}: {err}");
        assert!(
            err.contains("field `linear_system`") && err.contains("overflows"),
            "{err}"
        );
    }
    let (code, _, err) = dde(&["roots", p.to_str().unwrap(), "--region", "-1,1,0,1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("overflows"), "{err}");
}

#[test]
fn overflowing_constant_is_not_silently_zeroed() {
    // det(sI - A0) = s^2 - 1e400 used to be shown as s^2.
    let p = file(
        "s2.toml",
        "[linear_system]\na0 = [[0.0, 1e200], [1e200, 0.0]]\n",
    );
    let (code, out, err) = dde(&["show", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{out}");
    assert!(
        err.contains("coefficient of s^0") && err.contains("overflows"),
        "{err}"
    );
}

#[test]
fn huge_resonator_damping_names_the_field() {
    let p = file(
        "b1.toml",
        "[resonator]\nvariant = \"extended\"\nfreq_hz = 15.0\nparams = { b_1 = 1e308 }\n",
    );
    let (code, _, err) = dde(&["show", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("field `resonator.params.b_1`"), "{err}");
    let (code, _, err) = dde(&[
        "sweep",
        "--variant",
        "extended",
        "--wbar",
        "0.5,1,3",
        "--param",
        "b_1=1e308",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--param b_1"), "{err}");
}

#[test]
fn long_delay_history_is_refused_before_allocating() {
    let p = file(
        "delay.toml",
        "[linear_system]\na0 = [[-1.0]]\n[[linear_system.delayed]]\ntau = 1e6\na = [[0.5]]\n",
    );
    let (code, _, err) = dde(&[
        "simulate",
        p.to_str().unwrap(),
        "--t-end",
        "1",
        "--dt",
        "1e-6",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("field `linear_system.delayed[0].tau` with --dt")
            && err.contains("more than the budget"),
        "{err}"
    );
    let p = file(
        "branch.toml",
        "[resonator]\nvariant = \"extended\"\nfreq_hz = 15.0\nbranch = 4294967295\n",
    );
    let (code, _, err) = dde(&["simulate", p.to_str().unwrap(), "--t-end", "0.1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("resonator.branch"), "{err}");
}

#[test]
fn dense_16_state_expansion_is_refused_within_a_second() {
    let mut text = String::from("[linear_system]\n");
    let m = |seed: usize| -> String {
        let rows: Vec<String> = (0..16)
            .map(|i| {
                let row: Vec<String> = (0..16)
                    .map(|j| {
                        format!(
                            "{:.3}",
                            (((i * 31 + j * 17 + seed * 7) % 19) as f64 - 9.0) / 10.0
                        )
                    })
                    .collect();
                format!("[{}]", row.join(", "))
            })
            .collect();
        format!("[{}]", rows.join(", "))
    };
    text.push_str(&format!("a0 = {}\n", m(0)));
    for (k, tau) in [0.5, 1.1, 1.7].iter().enumerate() {
        text.push_str(&format!(
            "[[linear_system.delayed]]\ntau = {tau}\na = {}\n",
            m(k + 1)
        ));
    }
    let p = file("dense16.toml", &text);
    let start = Instant::now();
    let (code, _, err) = dde(&["show", p.to_str().unwrap()]);
    assert!(
        start.elapsed() < Duration::from_secs(2),
        "took {:?}",
        start.elapsed()
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("too large to compute"), "{err}");
}

#[test]
fn abscissa_is_bitwise_reproducible_across_runs_and_thread_counts() {
    let run = |threads: Option<&str>| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_dde"));
        c.current_dir(env!("CARGO_MANIFEST_DIR")).args([
            "abscissa",
            "docs/examples/resonator.toml",
            "--json",
        ]);
        if let Some(t) = threads {
            c.env("RAYON_NUM_THREADS", t);
        }
        let out = c.output().unwrap();
        assert!(out.status.success());
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        (
            v["abscissa"].as_f64().unwrap().to_bits(),
            v["rightmost"]["im"].as_f64().unwrap().to_bits(),
        )
    };
    let first = run(None);
    for _ in 0..5 {
        assert_eq!(run(None), first);
    }
    assert_eq!(run(Some("1")), first);
}

#[test]
fn closed_pipe_ends_quietly_with_status_0() {
    for args in [
        vec![
            "simulate",
            "docs/examples/resonator.toml",
            "--t-end",
            "20",
            "--csv",
        ],
        vec![
            "roots",
            "docs/examples/resonator.toml",
            "--region",
            "-50,5,0,300",
        ],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_dde"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        assert!(!line.is_empty());
        // The reader is dropped here: the pipe is closed.
        let out = child.wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(0), "{args:?}");
        assert!(
            out.stderr.is_empty(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
#[cfg(target_os = "linux")]
fn full_disk_reports_writing_output_and_exits_1() {
    for args in [
        vec!["show", "docs/examples/resonator.toml"],
        vec![
            "simulate",
            "docs/examples/resonator.toml",
            "--t-end",
            "1",
            "--csv",
        ],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_dde"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(&args)
            .stdout(
                std::fs::OpenOptions::new()
                    .write(true)
                    .open("/dev/full")
                    .unwrap(),
            )
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("error: writing output: "), "{err}");
    }
}

#[test]
#[cfg(target_os = "linux")]
fn simulate_memory_does_not_grow_with_the_horizon() {
    // 20 s of the resonator is 770,000 RK4 steps: kept, they took about 55 MB.
    let mut child = Command::new(env!("CARGO_BIN_EXE_dde"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["simulate", "docs/examples/resonator.toml", "--t-end", "20"])
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let status = format!("/proc/{}/status", child.id());
    let mut peak_kb = 0u64;
    loop {
        if let Ok(text) = std::fs::read_to_string(&status) {
            if let Some(kb) = text
                .lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l[6..].trim().trim_end_matches("kB").trim().parse().ok())
            {
                peak_kb = peak_kb.max(kb);
            }
        }
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(peak_kb > 0);
    assert!(peak_kb < 30_000, "peak RSS {peak_kb} kB");
}

#[test]
fn sweep_is_bitwise_reproducible_across_runs_and_thread_counts() {
    let run = |threads: &str| {
        let out = Command::new(env!("CARGO_BIN_EXE_dde"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args([
                "sweep",
                "--variant",
                "extended",
                "--wbar",
                "0.5,1.5,12",
                "--json",
            ])
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(out.status.success());
        let mut v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v.as_object_mut().unwrap().remove("stats"); // wall times
        v.to_string()
    };
    let first = run("2");
    assert_eq!(run("2"), first);
    assert_eq!(run("1"), first);
}
