//! Writes a problem file of the sparse modal system (`spectral::testing::modal_system`): many
//! moderately damped modes, each with delayed feedback, of any size.
//!
//! ```text
//! cargo run --release --example modal_problem -- --modes M [--seed S] [--tau T] [--coupling EPS] [--out FILE]
//! ```
//!
//! - `--modes M` (default 512): the system has `2 M` states `[q_1, q_1', ..., q_M, q_M']`.
//! - `--seed S` (default 1): the seed of the damping ratios, gains and frequency jitter.
//! - `--tau T` (default 0.5): the common delay of the feedback.
//! - `--coupling EPS` (default 0): springs `EPS w_j w_{j+1}` between neighbouring modes.
//! - `--out FILE` (default `modal_mM.toml`): the problem file, the matrices inline as
//!   `a0 = { rows = N, cols = N, entries = [[i, j, v], ...] }` (0-based). `FILE` with the
//!   extension `.json` instead records the parameters and, when uncoupled, the planted rightmost
//!   root (each mode's own rightmost root certified by the scalar finder; the largest).

use std::fmt::Write as _;
use std::path::PathBuf;

use spectral::testing::{modal_system, ModalParameters};
use spectral::SparseMatrix;

#[derive(Debug)]
struct Args {
    parameters: ModalParameters,
    out: Option<PathBuf>,
}

fn parse_args(args: impl IntoIterator<Item = String>) -> Result<Args, String> {
    let mut p = ModalParameters::uncoupled(512, 1);
    let mut out = None;
    let mut it = args.into_iter();
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or_else(|| format!("{flag} needs a value"));
        match flag.as_str() {
            "--modes" => {
                p.modes = value()?.parse().map_err(|e| format!("--modes: {e}"))?;
                if p.modes == 0 {
                    return Err("--modes must be at least 1".into());
                }
            }
            "--seed" => p.seed = value()?.parse().map_err(|e| format!("--seed: {e}"))?,
            "--tau" => {
                p.tau = value()?.parse().map_err(|e| format!("--tau: {e}"))?;
                if !(p.tau.is_finite() && p.tau >= 0.0) {
                    return Err("--tau must be finite and >= 0".into());
                }
            }
            "--coupling" => {
                p.coupling = value()?.parse().map_err(|e| format!("--coupling: {e}"))?;
                if !(p.coupling.is_finite() && p.coupling >= 0.0) {
                    return Err("--coupling must be finite and >= 0".into());
                }
            }
            "--out" => out = Some(PathBuf::from(value()?)),
            "-h" | "--help" => {
                return Err("usage: modal_problem [--modes M] [--seed S] [--tau T] \
                            [--coupling EPS] [--out FILE]"
                    .into())
            }
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    Ok(Args { parameters: p, out })
}

/// A float as TOML reads it: always with a `.` or an exponent.
fn float(v: f64) -> String {
    format!("{v:?}")
}

fn inline_triplets(a: &SparseMatrix) -> String {
    let mut s = format!("{{ rows = {}, cols = {}, entries = [\n", a.rows(), a.cols());
    for (i, j, v) in a.triplets() {
        let _ = writeln!(s, "  [{i}, {j}, {}],", float(v));
    }
    s.push_str("] }");
    s
}

/// The problem file's text.
fn problem_text(p: &ModalParameters) -> String {
    let m = modal_system(p);
    let sys = &m.system;
    let mut toml = format!(
        "# The sparse modal system (spectral::testing::modal_system), written by\n\
         # `cargo run --release --example modal_problem`: {} modes, seed {}, tau = {}, \
         coupling = {}.\n# {} states [q_1, q_1', ..., q_M, q_M'].\n",
        p.modes,
        p.seed,
        p.tau,
        p.coupling,
        sys.dim()
    );
    let _ = writeln!(toml, "[linear_system]\na0 = {}", inline_triplets(sys.a0()));
    for term in sys.delayed() {
        let _ = writeln!(
            toml,
            "\n[[linear_system.delayed]]\ntau = {}\na = {}",
            float(term.tau),
            inline_triplets(&term.matrix)
        );
    }
    toml
}

/// The parameters and the planted rightmost root, as JSON.
fn planted_json(p: &ModalParameters) -> serde_json::Value {
    let m = modal_system(p);
    let planted = m.planted_rightmost();
    serde_json::json!({
        "modes": p.modes,
        "seed": p.seed,
        "tau": p.tau,
        "coupling": p.coupling,
        "dim": m.system.dim(),
        "zeta": m.zeta,
        "omega": m.omega,
        "gain": m.gain,
        "planted_rightmost": planted.map(|(s, e)| serde_json::json!({
            "re": s.re, "im": s.im, "error": e,
        })),
    })
}

fn main() {
    let args = match parse_args(std::env::args().skip(1)) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("modal_problem: {e}");
            std::process::exit(2);
        }
    };
    let p = args.parameters;
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from(format!("modal_m{}.toml", p.modes)));
    let text = if out.extension().is_some_and(|e| e == "json") {
        serde_json::to_string_pretty(&planted_json(&p)).expect("plain JSON")
    } else {
        problem_text(&p)
    };
    if let Err(e) = std::fs::write(&out, text) {
        eprintln!("modal_problem: {}: {e}", out.display());
        std::process::exit(1);
    }
    println!("{}", out.display());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_file_is_valid_toml_and_exact() {
        let p = ModalParameters {
            coupling: 0.01,
            ..ModalParameters::uncoupled(4, 3)
        };
        let toml: toml::Value = toml::from_str(&problem_text(&p)).unwrap();
        let ls = &toml["linear_system"];
        let read = |v: &toml::Value| {
            let e: Vec<(usize, usize, f64)> = v["entries"]
                .as_array()
                .unwrap()
                .iter()
                .map(|t| {
                    let t = t.as_array().unwrap();
                    (
                        t[0].as_integer().unwrap() as usize,
                        t[1].as_integer().unwrap() as usize,
                        t[2].as_float().unwrap(),
                    )
                })
                .collect();
            SparseMatrix::from_triplets("m", 8, 8, &e).unwrap()
        };
        let m = modal_system(&p);
        assert_eq!(read(&ls["a0"]), *m.system.a0());
        assert_eq!(read(&ls["delayed"][0]["a"]), m.system.delayed()[0].matrix);
        assert_eq!(ls["delayed"][0]["tau"].as_float(), Some(0.5));
    }

    #[test]
    fn arguments() {
        let a = parse_args(["--modes", "7", "--seed", "2", "--coupling", "0.1"].map(String::from))
            .unwrap();
        assert_eq!((a.parameters.modes, a.parameters.seed), (7, 2));
        assert!(parse_args(["--modes", "0"].map(String::from)).is_err());
        assert!(parse_args(["--tau", "-1"].map(String::from)).is_err());
        assert!(parse_args(["--bogus"].map(String::from)).is_err());
    }
}
