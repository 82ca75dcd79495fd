//! Writes a problem file of a dense delay system with several incommensurate delays and a
//! planted spectrum (`spectral::testing::planted_dense_system`): a benchmark family the crate's
//! methods were not designed for.
//!
//! ```text
//! cargo run --release --example planted_dense_problem -- --n 32 --delays 1,2 [--seed 1] [--coupling 1] [--out DIR]
//! ```
//!
//! `DIR/dense_nN_kK.toml` (`K` the number of delays) holds the matrices as dense `[[...]]`
//! arrays, every entry printed so that it reads back to the bit; `DIR/dense_nN_kK.json` the
//! rightmost root and every root with `Re s >= -4` and `0 <= Im s <= 10`, known by the Lambert W
//! function (`benches/peers/peer_dense_rightmost.py` reads both).

use std::fmt::Write as _;
use std::path::PathBuf;

use spectral::testing::planted_dense_system_coupled;
use spectral::DMatrix;

/// The region whose roots the JSON file lists.
const LISTED: (f64, f64, f64) = (-4.0, 0.0, 10.0);

#[derive(Debug, PartialEq)]
struct Args {
    n: usize,
    delays: Vec<f64>,
    seed: u64,
    /// The couplings' scale (`planted_dense_system_coupled`).
    coupling: f64,
    out: PathBuf,
}

fn parse_args(args: impl IntoIterator<Item = String>) -> Result<Args, String> {
    let mut a = Args {
        n: 32,
        delays: vec![1.0, 2.0],
        seed: 1,
        coupling: 1.0,
        out: PathBuf::from("."),
    };
    let mut it = args.into_iter();
    while let Some(flag) = it.next() {
        let value = it.next().ok_or_else(|| format!("{flag} needs a value"))?;
        match flag.as_str() {
            "--n" => {
                a.n = value.parse().map_err(|e| format!("--n: {e}"))?;
                if a.n < 2 {
                    return Err("--n must be at least 2".into());
                }
            }
            "--delays" => {
                a.delays = value
                    .split(',')
                    .map(|t| {
                        t.trim()
                            .parse::<f64>()
                            .map_err(|e| format!("--delays: {e}"))
                    })
                    .collect::<Result<_, _>>()?;
                if a.delays.is_empty() || a.delays.iter().any(|t| !(t.is_finite() && *t > 0.0)) {
                    return Err("--delays must be positive numbers".into());
                }
            }
            "--seed" => a.seed = value.parse().map_err(|e| format!("--seed: {e}"))?,
            "--coupling" => {
                a.coupling = value.parse().map_err(|e| format!("--coupling: {e}"))?;
                if !a.coupling.is_finite() {
                    return Err("--coupling must be finite".into());
                }
            }
            "--out" => a.out = PathBuf::from(value),
            other => return Err(format!("unknown flag {other}")),
        }
    }
    Ok(a)
}

fn matrix(m: &DMatrix<f64>) -> String {
    let rows: Vec<String> = (0..m.nrows())
        .map(|i| {
            let row: Vec<String> = (0..m.ncols()).map(|j| format!("{:e}", m[(i, j)])).collect();
            format!("  [{}]", row.join(", "))
        })
        .collect();
    format!("[\n{},\n]", rows.join(",\n"))
}

fn write_problem(args: &Args) -> std::io::Result<(PathBuf, PathBuf)> {
    let p = planted_dense_system_coupled(args.n, &args.delays, args.seed, args.coupling);
    std::fs::create_dir_all(&args.out)?;
    let stem = format!("dense_n{}_k{}", args.n, args.delays.len());
    let mut toml = String::new();
    let _ = writeln!(
        toml,
        "# spectral::testing::planted_dense_system_coupled(n = {}, delays = {:?}, seed = {}, coupling = {}):\n# rightmost root {:e} +- {:e}i (Lambert W)",
        args.n, args.delays, args.seed, args.coupling, p.rightmost.re, p.rightmost.im
    );
    let _ = writeln!(toml, "[linear_system]\na0 = {}\n", matrix(p.system.a0()));
    for t in p.system.delayed() {
        let _ = writeln!(
            toml,
            "[[linear_system.delayed]]\ntau = {:e}\na = {}\n",
            t.tau,
            matrix(&t.matrix)
        );
    }
    let (re_min, im_min, im_max) = LISTED;
    let roots: Vec<[f64; 2]> = p
        .roots_in(re_min, im_min, im_max)
        .iter()
        .map(|s| [s.re, s.im])
        .collect();
    let json = format!(
        "{{\"n\": {}, \"delays\": {:?}, \"seed\": {}, \"rightmost\": [{:e}, {:e}], \"region\": [{re_min}, 1.0, {im_min}, {im_max}], \"roots\": {:?}}}\n",
        args.n, args.delays, args.seed, p.rightmost.re, p.rightmost.im, roots
    );
    let toml_path = args.out.join(format!("{stem}.toml"));
    let json_path = args.out.join(format!("{stem}.json"));
    std::fs::write(&toml_path, toml)?;
    std::fs::write(&json_path, json)?;
    Ok((toml_path, json_path))
}

fn main() {
    let args = match parse_args(std::env::args().skip(1)) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("planted_dense_problem: {e}");
            std::process::exit(2);
        }
    };
    match write_problem(&args) {
        Ok((t, j)) => println!("{}\n{}", t.display(), j.display()),
        Err(e) => {
            eprintln!("planted_dense_problem: {e}");
            std::process::exit(1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use spectral::testing::planted_dense_system;

    /// The file is read back by the `dde` parser into the same matrices, to the bit.
    #[test]
    fn written_file_reads_back_exactly() {
        let out = std::env::temp_dir().join(format!("planted_dense_{}", std::process::id()));
        let args = Args {
            n: 6,
            delays: vec![1.0, 1.7],
            seed: 4,
            coupling: 0.5,
            out: out.clone(),
        };
        let (toml_path, _) = write_problem(&args).unwrap();
        let text = std::fs::read_to_string(&toml_path).unwrap();
        let problem = torsional_dr::problem::Problem::from_toml(&text, &toml_path).unwrap();
        let read = problem.linear_system().unwrap();
        assert_eq!(
            read,
            planted_dense_system_coupled(6, &[1.0, 1.7], 4, 0.5).system
        );
        // The default coupling is planted_dense_system's.
        assert_eq!(
            planted_dense_system_coupled(6, &[1.0, 1.7], 4, 1.0).system,
            planted_dense_system(6, &[1.0, 1.7], 4).system
        );
        std::fs::remove_dir_all(out).ok();
    }

    #[test]
    fn arguments() {
        let a =
            parse_args(["--n", "8", "--delays", "1,2.5", "--seed", "3"].map(String::from)).unwrap();
        assert_eq!((a.n, a.delays, a.seed), (8, vec![1.0, 2.5], 3));
        assert_eq!(a.coupling, 1.0);
        let b = parse_args(["--coupling", "0.25"].map(String::from)).unwrap();
        assert_eq!(b.coupling, 0.25);
        assert!(parse_args(["--coupling", "inf"].map(String::from)).is_err());
        assert!(parse_args(["--n", "1"].map(String::from)).is_err());
        assert!(parse_args(["--delays", "1,-2"].map(String::from)).is_err());
        assert!(parse_args(["--bogus", "1"].map(String::from)).is_err());
    }
}
