//! Writes a problem file of the torsional chain carrying the extended delayed resonator
//! (`spectral::testing::torsional_chain` with `ChainParameters::example()`), of any size: a
//! large sparse test problem.
//!
//! ```text
//! cargo run --release --example chain_problem -- --m 2048 [--format triplets|mtx] [--out DIR] [--passive]
//! ```
//!
//! - `--m M`: the number of inertias (default 2048); the system has `2 M + 2` states
//!   `[th_a, th_a', th_1, th_1', ..., th_M, th_M']` (absorber first, inertia 1 the free end),
//!   `2 M` with `--passive` (the chain alone, no delay; its roots are
//!   `spectral::testing::passive_chain_roots`).
//! - `--format triplets` (default): `DIR/chain_mM.toml` holds the matrices inline as
//!   `a0 = { rows = N, cols = N, entries = [[i, j, v], ...] }` (0-based).
//!   `--format mtx`: `DIR/chain_mM.toml` refers to `a0 = { file = "chain_mM_a0.mtx" }` and
//!   `chain_mM_a1.mtx`, Matrix Market coordinate real general files (1-based) next to it.
//! - `--out DIR` (default `.`): created if missing. `DIR/chain_mM.json` records the parameters
//!   and the state order (`benches/peers/peer_sparse_rightmost.py --check DIR` compares its own
//!   chain with the `.mtx` files).
//!
//! The sparse `[linear_system]` syntax is read by `dde` once the problem-file support for it is
//! merged; until then these files are for other tools and for that work.

use std::fmt::Write as _;
use std::path::PathBuf;

use spectral::testing::{passive_chain, torsional_chain, ChainParameters};
use spectral::{SparseDelaySystem, SparseMatrix};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Triplets,
    Mtx,
}

#[derive(Debug)]
struct Args {
    m: usize,
    format: Format,
    out: PathBuf,
    passive: bool,
}

fn parse_args(args: impl IntoIterator<Item = String>) -> Result<Args, String> {
    let mut a = Args {
        m: 2048,
        format: Format::Triplets,
        out: PathBuf::from("."),
        passive: false,
    };
    let mut it = args.into_iter();
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or_else(|| format!("{flag} needs a value"));
        match flag.as_str() {
            "--m" => {
                a.m = value()?
                    .parse()
                    .map_err(|e| format!("--m: {e}"))
                    .and_then(|m: usize| {
                        if m == 0 {
                            Err("--m must be at least 1".to_string())
                        } else {
                            Ok(m)
                        }
                    })?;
            }
            "--format" => {
                a.format = match value()?.as_str() {
                    "triplets" => Format::Triplets,
                    "mtx" => Format::Mtx,
                    other => return Err(format!("--format {other}: expected triplets or mtx")),
                }
            }
            "--out" => a.out = PathBuf::from(value()?),
            "--passive" => a.passive = true,
            "-h" | "--help" => {
                return Err(
                    "usage: chain_problem [--m M] [--format triplets|mtx] [--out DIR] [--passive]"
                        .into(),
                )
            }
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    Ok(a)
}

/// A float as TOML and Matrix Market read it: Rust's shortest round-trip form, always with a
/// `.` or an exponent (`{:?}`), so that it is never taken for an integer.
fn float(v: f64) -> String {
    format!("{v:?}")
}

/// The inline form `{ rows = N, cols = N, entries = [[i, j, v], ...] }` (0-based).
fn inline_triplets(a: &SparseMatrix) -> String {
    let mut s = format!("{{ rows = {}, cols = {}, entries = [\n", a.rows(), a.cols());
    for (i, j, v) in a.triplets() {
        let _ = writeln!(s, "  [{i}, {j}, {}],", float(v));
    }
    s.push_str("] }");
    s
}

/// Matrix Market coordinate real general (1-based).
fn matrix_market(a: &SparseMatrix, comment: &str) -> String {
    let mut s = String::from("%%MatrixMarket matrix coordinate real general\n");
    for line in comment.lines() {
        let _ = writeln!(s, "% {line}");
    }
    let _ = writeln!(s, "{} {} {}", a.rows(), a.cols(), a.nnz());
    for (i, j, v) in a.triplets() {
        let _ = writeln!(s, "{} {} {}", i + 1, j + 1, float(v));
    }
    s
}

fn state_names(m: usize, passive: bool) -> Vec<String> {
    let mut v = Vec::new();
    if !passive {
        v.extend(["th_a".to_string(), "dth_a".to_string()]);
    }
    for i in 1..=m {
        v.push(format!("th_{i}"));
        v.push(format!("dth_{i}"));
    }
    v
}

/// Writes the files; returns their paths.
fn write_problem(args: &Args) -> std::io::Result<Vec<PathBuf>> {
    let p = ChainParameters::example();
    let m = args.m;
    let stem = if args.passive {
        format!("passive_chain_m{m}")
    } else {
        format!("chain_m{m}")
    };
    let sys: SparseDelaySystem = if args.passive {
        passive_chain(m, p.j, p.k, p.beta)
    } else {
        torsional_chain(m, &p)
    };
    std::fs::create_dir_all(&args.out)?;
    let mut written = Vec::new();
    let what = if args.passive {
        format!("the passive fixed-free chain of {m} inertias (spectral::testing::passive_chain)")
    } else {
        format!(
            "the chain of {m} inertias with the extended delayed resonator \
             (spectral::testing::torsional_chain, ChainParameters::example())"
        )
    };
    let params = format!(
        "J = {}, k = {}, beta = {}, J_a = {}, k_a = {}, b_a = {}, g_v = {}, g_p = {}, tau = {}",
        p.j, p.k, p.beta, p.j_a, p.k_a, p.b_a, p.g_v, p.g_p, p.tau
    );
    let order = if args.passive {
        "[th_1, dth_1, ..., th_m, dth_m], inertia 1 the free end"
    } else {
        "[th_a, dth_a, th_1, dth_1, ..., th_m, dth_m], absorber first, inertia 1 the free end"
    };
    let mut toml = format!(
        "# {what}, written by `cargo run --release --example chain_problem`.\n\
         # {params}\n\
         # {} states {order}.\n",
        sys.dim()
    );
    let mut matrix = |name: &str, a: &SparseMatrix| -> std::io::Result<String> {
        Ok(match args.format {
            Format::Triplets => inline_triplets(a),
            Format::Mtx => {
                let file = format!("{stem}_{name}.mtx");
                let path = args.out.join(&file);
                std::fs::write(
                    &path,
                    matrix_market(a, &format!("{name} of {what}\n{params}\nstates {order}")),
                )?;
                written.push(path);
                format!("{{ file = \"{file}\" }}")
            }
        })
    };
    let _ = writeln!(toml, "[linear_system]\na0 = {}", matrix("a0", sys.a0())?);
    for (k, term) in sys.delayed().iter().enumerate() {
        let a = matrix(&format!("a{}", k + 1), &term.matrix)?;
        let _ = writeln!(
            toml,
            "\n[[linear_system.delayed]]\ntau = {}\na = {a}",
            float(term.tau)
        );
    }
    let toml_path = args.out.join(format!("{stem}.toml"));
    std::fs::write(&toml_path, toml)?;
    written.push(toml_path);

    let json = serde_json::json!({
        "m": m,
        "passive": args.passive,
        "dim": sys.dim(),
        "states": state_names(m, args.passive),
        "parameters": {
            "j": p.j, "k": p.k, "beta": p.beta, "j_a": p.j_a, "k_a": p.k_a, "b_a": p.b_a,
            "g_v": p.g_v, "g_p": p.g_p, "tau": p.tau,
            "tuned_omega": ChainParameters::EXAMPLE_OMEGA,
        },
        "nnz": sys.nnz(),
    });
    let json_path = args.out.join(format!("{stem}.json"));
    std::fs::write(
        &json_path,
        serde_json::to_string_pretty(&json).expect("plain JSON"),
    )?;
    written.push(json_path);
    Ok(written)
}

fn main() {
    let args = match parse_args(std::env::args().skip(1)) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("chain_problem: {e}");
            std::process::exit(2);
        }
    };
    match write_problem(&args) {
        Ok(paths) => {
            for p in paths {
                println!("{}", p.display());
            }
        }
        Err(e) => {
            eprintln!("chain_problem: {}: {e}", args.out.display());
            std::process::exit(1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// Reads a Matrix Market coordinate real general file back into triplets (0-based).
    fn read_matrix_market(path: &Path) -> (usize, usize, Vec<(usize, usize, f64)>) {
        let text = std::fs::read_to_string(path).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next(),
            Some("%%MatrixMarket matrix coordinate real general")
        );
        let mut lines = lines.filter(|l| !l.starts_with('%'));
        let size: Vec<usize> = lines
            .next()
            .unwrap()
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect();
        let entries: Vec<(usize, usize, f64)> = lines
            .map(|l| {
                let f: Vec<&str> = l.split_whitespace().collect();
                assert_eq!(f.len(), 3, "{l}");
                let i: usize = f[0].parse().unwrap();
                let j: usize = f[1].parse().unwrap();
                assert!(i >= 1 && j >= 1 && i <= size[0] && j <= size[1], "{l}");
                (i - 1, j - 1, f[2].parse().unwrap())
            })
            .collect();
        assert_eq!(entries.len(), size[2]);
        (size[0], size[1], entries)
    }

    fn temp_dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("chain_problem_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    fn args(m: usize, format: Format, out: &Path, passive: bool) -> Args {
        Args {
            m,
            format,
            out: out.to_path_buf(),
            passive,
        }
    }

    #[test]
    fn matrix_market_files_read_back_exactly() {
        let out = temp_dir("mtx");
        write_problem(&args(5, Format::Mtx, &out, false)).unwrap();
        let sys = torsional_chain(5, &ChainParameters::example());
        let (r, c, e) = read_matrix_market(&out.join("chain_m5_a0.mtx"));
        assert_eq!(
            SparseMatrix::from_triplets("a0", r, c, &e).unwrap(),
            *sys.a0()
        );
        let (r, c, e) = read_matrix_market(&out.join("chain_m5_a1.mtx"));
        assert_eq!(
            SparseMatrix::from_triplets("a1", r, c, &e).unwrap(),
            sys.delayed()[0].matrix
        );
        let toml: toml::Value =
            toml::from_str(&std::fs::read_to_string(out.join("chain_m5.toml")).unwrap()).unwrap();
        let ls = &toml["linear_system"];
        assert_eq!(ls["a0"]["file"].as_str(), Some("chain_m5_a0.mtx"));
        assert_eq!(
            ls["delayed"][0]["a"]["file"].as_str(),
            Some("chain_m5_a1.mtx")
        );
        assert_eq!(
            ls["delayed"][0]["tau"].as_float(),
            Some(ChainParameters::example().tau)
        );
        std::fs::remove_dir_all(&out).unwrap();
    }

    #[test]
    fn inline_triplets_are_valid_toml_and_exact() {
        let out = temp_dir("triplets");
        for passive in [false, true] {
            write_problem(&args(3, Format::Triplets, &out, passive)).unwrap();
            let p = ChainParameters::example();
            let (stem, sys) = if passive {
                ("passive_chain_m3", passive_chain(3, p.j, p.k, p.beta))
            } else {
                ("chain_m3", torsional_chain(3, &p))
            };
            let text = std::fs::read_to_string(out.join(format!("{stem}.toml"))).unwrap();
            let toml: toml::Value = toml::from_str(&text).unwrap();
            let read = |v: &toml::Value| {
                let rows = v["rows"].as_integer().unwrap() as usize;
                let cols = v["cols"].as_integer().unwrap() as usize;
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
                SparseMatrix::from_triplets("m", rows, cols, &e).unwrap()
            };
            let ls = &toml["linear_system"];
            assert_eq!(read(&ls["a0"]), *sys.a0());
            match ls.get("delayed") {
                Some(d) => {
                    assert!(!passive);
                    assert_eq!(read(&d[0]["a"]), sys.delayed()[0].matrix);
                }
                None => assert!(passive),
            }
            let json: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(out.join(format!("{stem}.json"))).unwrap(),
            )
            .unwrap();
            assert_eq!(json["dim"], sys.dim());
            assert_eq!(json["states"].as_array().unwrap().len(), sys.dim());
        }
        std::fs::remove_dir_all(&out).unwrap();
    }

    #[test]
    fn arguments() {
        let a =
            parse_args(["--m", "7", "--format", "mtx", "--out", "x"].map(String::from)).unwrap();
        assert_eq!(
            (a.m, a.format, a.out, a.passive),
            (7, Format::Mtx, PathBuf::from("x"), false)
        );
        assert!(parse_args(["--m", "0"].map(String::from)).is_err());
        assert!(parse_args(["--format", "csv"].map(String::from)).is_err());
        assert!(parse_args(["--bogus"].map(String::from)).is_err());
    }
}
