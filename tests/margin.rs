//! `dde margin` against closed forms: Hayes' equation `x' = a x + b x(t - 1)` (the stability
//! region's boundary `b = -a` and `a = w cot w, b = -w / sin w`; Hayes, *J. London Math. Soc.*
//! 25 (1950) 226-232) and the delayed-feedback oscillator `x'' + 2 zeta x' + x = -k x(t - tau)`
//! (the crossing delays of `|1 - w^2 + 2 i zeta w| = k`); and its bad-input statuses.

mod run_dde;
use run_dde::{assert_input_errors, dde, json};

/// `w cot w = a` on `(0, pi)` by bisection (`w cot w` decreases from 1 to `-inf` there).
fn hayes_frequency(a: f64) -> f64 {
    let (mut lo, mut hi) = (1e-9, std::f64::consts::PI - 1e-12);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid / mid.tan() > a {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn hayes_gain_margin_is_the_closed_form() {
    let v = json(&[
        "margin",
        "docs/examples/hayes.toml",
        "--vary",
        "b=-3,3",
        "--json",
    ]);
    let a = -1.0f64;
    let w = hayes_frequency(a);
    let b_lo = -w / w.sin();
    let interval = v["interval"].as_array().unwrap();
    let (lo, hi) = (interval[0].as_f64().unwrap(), interval[1].as_f64().unwrap());
    assert!((lo - b_lo).abs() < 1e-9, "{lo} vs {b_lo}");
    assert!((hi + a).abs() < 1e-9, "{hi}");
    let crossings = v["crossings"].as_array().unwrap();
    assert_eq!(crossings.len(), 2, "{v}");
    assert!((crossings[0]["omega"].as_f64().unwrap() - w).abs() < 1e-6);
    assert_eq!(crossings[0]["direction"], -1, "{v}");
    assert_eq!(crossings[1]["omega"].as_f64().unwrap(), 0.0);
    assert_eq!(crossings[1]["direction"], 1);
    assert_eq!(v["ends"]["lo"]["confirmed"], true);
    assert_eq!(v["ends"]["hi"]["confirmed"], true);
}

/// The crossing delays of `s^2 + 2 zeta s + 1 + k e^{-s tau}` at `s = i w`: `w^2` solves
/// `(1 - w^2)^2 + 4 zeta^2 w^2 = k^2`, and `e^{-i w tau} = -(1 - w^2 + 2 i zeta w) / k`.
fn crossing_delays(zeta: f64, k: f64, tau_max: f64) -> Vec<(f64, f64)> {
    // u = w^2: u^2 + (4 zeta^2 - 2) u + 1 - k^2 = 0.
    let (bq, cq) = (4.0 * zeta * zeta - 2.0, 1.0 - k * k);
    let disc = (bq * bq - 4.0 * cq).sqrt();
    let mut out = Vec::new();
    for u in [(-bq + disc) / 2.0, (-bq - disc) / 2.0] {
        if u <= 0.0 {
            continue;
        }
        let w = u.sqrt();
        let (re, im) = (-(1.0 - u) / k, -2.0 * zeta * w / k);
        // -w tau = arg(re + i im) + 2 pi m.
        let phase = im.atan2(re);
        for m in -20..=20 {
            let tau = -(phase + 2.0 * std::f64::consts::PI * m as f64) / w;
            if tau > 0.0 && tau < tau_max {
                out.push((tau, w));
            }
        }
    }
    out
}

#[test]
fn delay_margin_of_the_delayed_feedback_oscillator_is_the_closed_form() {
    let v = json(&[
        "margin",
        "docs/examples/delayed_feedback.toml",
        "--vary",
        "tau=0.01,20",
        "--json",
    ]);
    let closed = crossing_delays(0.05, 0.5, 20.0);
    let interval = v["interval"].as_array().unwrap();
    let (lo, hi) = (interval[0].as_f64().unwrap(), interval[1].as_f64().unwrap());
    assert!(lo < 5.0 && hi > 5.0);
    // Each end is a crossing delay, and none lies strictly between them.
    for (end, c) in [(lo, &v["crossings"][0]), (hi, &v["crossings"][1])] {
        let (tau, w) = closed
            .iter()
            .copied()
            .min_by(|a, b| (a.0 - end).abs().total_cmp(&(b.0 - end).abs()))
            .unwrap();
        assert!((end - tau).abs() < 1e-9, "{end} vs {tau}");
        assert!(
            (c["omega"].as_f64().unwrap() - w).abs() < 1e-6,
            "{c} vs {w}"
        );
    }
    assert!(closed
        .iter()
        .all(|&(tau, _)| tau <= lo + 1e-9 || tau >= hi - 1e-9));
}

#[test]
fn margin_bad_input_exits_2() {
    // b = 2 makes Hayes' equation unstable (a + b > 0: a real root right of 0).
    let dir = std::env::temp_dir().join(format!("dde-margin-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let unstable = dir.join("unstable.toml");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/examples/hayes.toml"
    ))
    .unwrap()
    .replace("b = 0.5", "b = 2.0");
    std::fs::write(&unstable, text).unwrap();
    let out = dde(&["margin", unstable.to_str().unwrap(), "--vary", "b=-3,3"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unstable at b = 2"));
    std::fs::remove_dir_all(&dir).ok();
    let cases: &[(&[&str], &str)] = &[
        (
            &["margin", "docs/examples/hayes.toml", "--vary", "b=1,3"],
            "not in the range",
        ),
        (
            &["margin", "docs/examples/hayes.toml", "--vary", "c=0,1"],
            "unknown parameter",
        ),
        (
            &["margin", "docs/examples/hayes.toml", "--vary", "b=1,-1"],
            "MIN < MAX",
        ),
        (
            &[
                "margin",
                "docs/examples/hayes.toml",
                "--vary",
                "b=-1,1",
                "--points",
                "2",
            ],
            "--points",
        ),
    ];
    assert_input_errors(cases);
}
