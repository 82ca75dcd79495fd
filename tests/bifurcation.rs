//! `dde continue` against published and closed-form numbers: the Hopf point of DDE-BIFTOOL's
//! neuron demo (Shayer & Campbell 2000: a21 = 0.80712, omega = 0.78197), Mackey-Glass's Hopf
//! delay in closed form, Wright's Hopf point and the sign of its Lyapunov coefficient; and the
//! command's bad-input statuses.

mod run_dde;
use run_dde::{assert_input_errors, dde, json};

use serde_json::Value;

fn hopf_points(v: &Value) -> Vec<&Value> {
    v["special_points"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["kind"] == "hopf")
        .collect()
}

#[test]
fn neuron_hopf_point_is_the_published_one() {
    let v = json(&[
        "continue",
        "docs/examples/neuron.toml",
        "--vary",
        "a21=0.5,1.2",
        "--json",
    ]);
    let h = hopf_points(&v);
    assert_eq!(h.len(), 1, "{v}");
    let a21 = h[0]["parameter"].as_f64().unwrap();
    let omega = h[0]["omega"].as_f64().unwrap();
    assert!((a21 - 0.80712).abs() < 5e-6, "{a21}");
    assert!((omega - 0.78197).abs() < 5e-6, "{omega}");
    let branch = v["branch"].as_array().unwrap();
    assert_eq!(branch[0]["stable"], true);
    assert_eq!(branch.last().unwrap()["stable"], false);
    assert_eq!(branch.last().unwrap()["unstable_count"], 2);
}

/// Mackey-Glass at `x* = 1`: `y' = -gamma y + b y(t - tau)` with
/// `b = beta (1 - (p - 1)) / 4 = beta (2 - p) / 4`; the Hopf point is at
/// `omega = sqrt(b^2 - gamma^2)`, `tau = acos(gamma / b) / omega` (with `gamma / b < 0`).
#[test]
fn mackey_glass_hopf_delay_is_the_closed_form() {
    let v = json(&[
        "continue",
        "docs/examples/mackey_glass.toml",
        "--vary",
        "tau=0.2,1",
        "--json",
    ]);
    let (beta, gamma, p) = (2.0f64, 1.0f64, 9.65f64);
    let b = beta * (2.0 - p) / 4.0;
    let omega = (b * b - gamma * gamma).sqrt();
    let tau = (gamma / b).acos() / omega;
    let h = hopf_points(&v);
    assert_eq!(h.len(), 1, "{v}");
    assert!(
        (h[0]["parameter"].as_f64().unwrap() - tau).abs() < 1e-10,
        "{} vs {tau}",
        h[0]["parameter"]
    );
    assert!((h[0]["omega"].as_f64().unwrap() - omega).abs() < 1e-10);
    assert!((h[0]["state"][0].as_f64().unwrap() - 1.0).abs() < 1e-12);
    // Every point is the equilibrium x* = 1 (it does not depend on tau).
    for point in v["branch"].as_array().unwrap() {
        assert!((point["state"][0].as_f64().unwrap() - 1.0).abs() < 1e-12);
    }
}

#[test]
fn wright_hopf_point_is_supercritical_at_pi_over_2() {
    let v = json(&[
        "continue",
        "docs/examples/wright.toml",
        "--vary",
        "alpha=1,2.5",
        "--json",
    ]);
    let h = hopf_points(&v);
    assert_eq!(h.len(), 1, "{v}");
    let half_pi = std::f64::consts::FRAC_PI_2;
    assert!((h[0]["parameter"].as_f64().unwrap() - half_pi).abs() < 1e-10);
    assert!((h[0]["omega"].as_f64().unwrap() - half_pi).abs() < 1e-10);
    assert_eq!(h[0]["criticality"], "supercritical");
    // The closed form of docs/nonlinear.md: Re[alpha (0.4 - 1.2 i) / (2 (1 + i pi/2))] / omega.
    let (a, w) = (half_pi, half_pi);
    let re_c1 = a * (0.4 - 1.2 * w) / (2.0 * (1.0 + w * w));
    assert!((h[0]["lyapunov"].as_f64().unwrap() - re_c1 / w).abs() < 1e-10);
}

/// The neuron's Hopf curve in `(a21, tau_s)`: at every point the certified abscissa of the
/// linearisation (an independent computation: collocation, Newton and the argument principle)
/// is zero to 1e-7, with the crossing pair at the curve's `omega`.
#[test]
fn neuron_hopf_curve_is_on_the_stability_boundary() {
    let v = json(&[
        "continue",
        "docs/examples/neuron.toml",
        "--vary",
        "a21=0.5,1.2",
        "--follow",
        "tau_s=1,2",
        "--json",
    ]);
    let curves = v["two_parameter"]["curves"].as_array().unwrap();
    assert_eq!(curves.len(), 1, "{v}");
    let points = curves[0]["points"].as_array().unwrap();
    assert!(points.len() >= 5, "{v}");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/examples/neuron.toml"
    ))
    .unwrap();
    let problem = torsional_dr::problem::Problem::from_toml(&text, "neuron.toml").unwrap();
    for q in points {
        let (a21, tau_s) = (q["x"].as_f64().unwrap(), q["y"].as_f64().unwrap());
        let p = problem
            .with_parameters(&[("a21", a21), ("tau_s", tau_s)])
            .unwrap();
        let rp = p.root_problem().unwrap();
        let a = torsional_dr::stability::abscissa(
            &rp,
            torsional_dr::stability::AbscissaMethod::Spectral,
        )
        .unwrap();
        assert!(a.certified);
        assert!(
            a.abscissa.abs() < 1e-7,
            "({a21}, {tau_s}): abscissa {}",
            a.abscissa
        );
        let root = a.rightmost.unwrap().value;
        assert!(
            (root.im - q["omega"].as_f64().unwrap()).abs() < 1e-6,
            "{root} vs {q}"
        );
    }
}

#[test]
fn csv_and_plot_are_written() {
    let dir = std::env::temp_dir().join(format!("dde-continue-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("branch.csv");
    let png = dir.join("branch.png");
    let out = dde(&[
        "continue",
        "docs/examples/wright.toml",
        "--vary",
        "alpha=1,2",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "alpha,y,abscissa,abscissa_error,certified,stable,unstable_count"
    );
    assert!(lines.count() >= 10);
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_exits_2_naming_the_problem() {
    let cases: &[(&[&str], &str)] = &[
        (
            &[
                "continue",
                "docs/examples/resonator.toml",
                "--vary",
                "a=0,1",
            ],
            "nonlinear_system",
        ),
        (
            &[
                "continue",
                "docs/examples/wright.toml",
                "--vary",
                "beta=0,1",
            ],
            "alpha",
        ),
        (
            &[
                "continue",
                "docs/examples/wright.toml",
                "--vary",
                "alpha=1,1",
            ],
            "empty",
        ),
        (
            &["continue", "docs/examples/wright.toml", "--vary", "alpha=1"],
            "NAME=FROM,TO",
        ),
        (
            &[
                "continue",
                "docs/examples/wright.toml",
                "--vary",
                "alpha=1,nan",
            ],
            "finite",
        ),
        (
            &[
                "continue",
                "docs/examples/wright.toml",
                "--vary",
                "alpha=1,2",
                "--state",
                "z",
            ],
            "not a state",
        ),
        (
            &[
                "continue",
                "docs/examples/wright.toml",
                "--vary",
                "alpha=1,2",
                "--step=-1",
            ],
            "--step",
        ),
        (
            &[
                "continue",
                "docs/examples/wright.toml",
                "--vary",
                "alpha=1,2",
                "--plot",
                "x.jpg",
            ],
            ".png",
        ),
    ];
    assert_input_errors(cases);
}
