//! Sparse matrices in problem files (`docs/cli.md`, "Sparse matrices"): triplets
//! `{ rows, cols, entries }` and Matrix Market files `{ file = "a0.mtx" }` give the same system
//! as dense rows; duplicates are summed; every bad input is status 2 naming the field, the
//! entry or the `.mtx` line; a 4098-state torsional chain runs through `dde simulate` as
//! triplets and as `.mtx` files, and an 8-inertia chain gives the same trajectory from all
//! three forms.
//!
//! Self-contained (no `mod common`), so that it moves into one test binary as it is.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;
use torsional_dr::problem::{Problem, ProblemKind};

/// A fresh directory for one test's files.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dde-sparse-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn dde(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dde"))
        .args(args)
        .output()
        .expect("dde runs")
}

fn ok_stdout(args: &[&str]) -> String {
    let out = dde(args);
    assert!(
        out.status.success(),
        "dde {args:?}: status {:?}, stderr {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn json(args: &[&str]) -> Value {
    serde_json::from_str(&ok_stdout(args)).unwrap()
}

/// `dde show FILE` exits with status 2, and stderr names each of `needles`, without a panic.
fn assert_bad(path: &Path, needles: &[&str]) {
    let out = dde(&["show", path.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}: stderr {stderr}",
        path.display()
    );
    for n in needles {
        assert!(
            stderr.contains(n),
            "{}: `{stderr}` does not name `{n}`",
            path.display()
        );
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// CSV rows of `dde simulate --csv` as numbers.
fn csv_rows(text: &str) -> (String, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn assert_close_rows(a: &[Vec<f64>], b: &[Vec<f64>], tol: f64) {
    assert_eq!(a.len(), b.len());
    for (ra, rb) in a.iter().zip(b) {
        assert_eq!(ra.len(), rb.len());
        for (x, y) in ra.iter().zip(rb) {
            assert!(
                (x - y).abs() <= tol * (1.0 + x.abs().max(y.abs())),
                "{x} vs {y} (row at t = {})",
                ra[0]
            );
        }
    }
}

// A 2-state oscillator with delayed velocity feedback, three ways.
const DENSE: &str = "[linear_system]
a0 = [[0.0, 1.0], [-4.0, -0.2]]
[[linear_system.delayed]]
tau = 1.3
a = [[0.0, 0.0], [0.1, 0.3]]
[simulation]
history = [1.0, 0.0]
";

// -4 = -3 + -1 and 0.3 = 0.25 + 0.05 given as duplicates.
const TRIPLETS: &str = "[linear_system]
a0 = { rows = 2, cols = 2, entries = [[0, 1, 1.0], [1, 0, -3.0], [1, 1, -0.2], [1, 0, -1]] }
[[linear_system.delayed]]
tau = 1.3
a = { rows = 2, cols = 2, entries = [[1, 1, 0.25], [1, 0, 0.1], [1, 1, 0.05]] }
[simulation]
history = [1.0, 0.0]
";

const MTX_FILE: &str = "[linear_system]
a0 = { file = \"a0.mtx\" }
[[linear_system.delayed]]
tau = 1.3
a = { file = \"sub/a1.mtx\" }
[simulation]
history = [1.0, 0.0]
";

const A0_MTX: &str = "%%MatrixMarket matrix coordinate real general
% A0 of the oscillator, 1-based
2 2 4
1 2 1.0
2 1 -3
2 2 -0.2
2 1 -1e0
";

const A1_MTX: &str = "%%MatrixMarket matrix coordinate real general
2 2 2
2 2 0.3
2 1 0.1
";

fn three_files(dir: &Path) -> [PathBuf; 3] {
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    write(dir, "a0.mtx", A0_MTX);
    write(dir, "sub/a1.mtx", A1_MTX);
    [
        write(dir, "dense.toml", DENSE),
        write(dir, "triplets.toml", TRIPLETS),
        write(dir, "mtx.toml", MTX_FILE),
    ]
}

#[test]
fn triplets_and_matrix_market_give_the_dense_system() {
    let dir = temp_dir("three");
    let files = three_files(&dir);
    let dense = match Problem::from_file(&files[0]).unwrap().kind {
        ProblemKind::LinearSystem(s) => s,
        other => panic!("{other:?}"),
    };
    for f in &files[1..] {
        match Problem::from_file(f).unwrap().kind {
            ProblemKind::SparseSystem(s) => {
                assert_eq!(s.to_dense(), dense, "{}", f.display());
                assert_eq!(s.a0().nnz(), 3, "duplicates summed into one entry");
            }
            other => panic!("{other:?}"),
        }
    }
    let paths: Vec<&str> = files.iter().map(|p| p.to_str().unwrap()).collect();
    // The same spectrum: abscissa and the characteristic quasi-polynomial.
    let a: Vec<Value> = paths
        .iter()
        .map(|p| json(&["abscissa", p, "--json"]))
        .collect();
    for other in &a[1..] {
        assert_eq!(other["abscissa"], a[0]["abscissa"]);
        assert_eq!(other["certified"], a[0]["certified"]);
    }
    let s: Vec<Value> = paths.iter().map(|p| json(&["show", p, "--json"])).collect();
    for other in &s[1..] {
        assert_eq!(other["quasi_polynomial"], s[0]["quasi_polynomial"]);
        assert_eq!(other["kind"], "linear_system");
    }
    // The same trajectory (the sparse right-hand side sums in another order).
    let sim: Vec<(String, Vec<Vec<f64>>)> = paths
        .iter()
        .map(|p| {
            csv_rows(&ok_stdout(&[
                "simulate", p, "--t-end", "5", "--csv", "--every", "50",
            ]))
        })
        .collect();
    for other in &sim[1..] {
        assert_eq!(other.0, sim[0].0);
        assert_close_rows(&other.1, &sim[0].1, 1e-12);
    }
    for method in ["method-of-steps", "method-of-steps-dop853"] {
        let d = json(&[
            "simulate", paths[0], "--t-end", "3", "--method", method, "--json",
        ]);
        let m = json(&[
            "simulate", paths[2], "--t-end", "3", "--method", method, "--json",
        ]);
        let (d, m) = (&d["final_state"], &m["final_state"]);
        for k in 0..2 {
            let (x, y) = (d[k].as_f64().unwrap(), m[k].as_f64().unwrap());
            assert!((x - y).abs() < 1e-12, "{method}: {x} vs {y}");
        }
    }
}

#[test]
fn duplicates_are_summed_and_values_may_be_expressions() {
    let dir = temp_dir("dup");
    let p = write(
        &dir,
        "dup.toml",
        "[parameters]\nk = 2.0\n[linear_system]\n\
         a0 = { rows = 1, cols = 1, entries = [[0, 0, 1.0], [0, 0, 2.5], [0, 0, \"-k\"]] }\n",
    );
    let problem = Problem::from_file(&p).unwrap();
    let ProblemKind::SparseSystem(s) = &problem.kind else {
        panic!("{:?}", problem.kind)
    };
    assert_eq!(s.a0().values(), &[1.5]);
    let again = problem.with_parameter("k", 4.0).unwrap();
    let ProblemKind::SparseSystem(s) = &again.kind else {
        panic!()
    };
    assert_eq!(s.a0().values(), &[-0.5]);
    // A symmetric Matrix Market file mirrors its off-diagonal entries; integers are read.
    write(
        &dir,
        "sym.mtx",
        "%%MatrixMarket matrix coordinate integer symmetric\n3 3 4\n1 1 -2\n2 1 1\n3 2 1\n2 1 1\n",
    );
    let p = write(
        &dir,
        "sym.toml",
        "[linear_system]\na0 = { file = \"sym.mtx\" }\n",
    );
    let ProblemKind::SparseSystem(s) = Problem::from_file(&p).unwrap().kind else {
        panic!()
    };
    let d = s.to_dense();
    let a0 = d.a0();
    assert_eq!(a0[(0, 0)], -2.0);
    assert_eq!(
        (a0[(1, 0)], a0[(0, 1)]),
        (2.0, 2.0),
        "duplicate and mirror summed"
    );
    assert_eq!((a0[(2, 1)], a0[(1, 2)]), (1.0, 1.0));
    assert_eq!(a0[(2, 2)], 0.0);
    // A dense a0 with a sparse delayed matrix is a sparse system.
    let p = write(
        &dir,
        "mixed.toml",
        "[linear_system]\na0 = [[-1.0, 0.0], [0.0, -2.0]]\n[[linear_system.delayed]]\ntau = 1.0\n\
         a = { rows = 2, cols = 2, entries = [[0, 1, 0.5]] }\n",
    );
    let ProblemKind::SparseSystem(s) = Problem::from_file(&p).unwrap().kind else {
        panic!()
    };
    assert_eq!(s.a0().nnz(), 2);
    assert_eq!(s.delayed()[0].matrix.nnz(), 1);
}

#[test]
fn bad_sparse_input_is_status_2_naming_the_field_entry_or_line() {
    let dir = temp_dir("bad");
    let toml = |name: &str, a0: &str| write(&dir, name, &format!("[linear_system]\na0 = {a0}\n"));
    let sparse = |entries: &str| format!("{{ rows = 2, cols = 2, entries = [{entries}] }}");
    // Triplets.
    let p = toml("range.toml", &sparse("[0, 0, 1.0], [2, 0, 1.0]"));
    assert_bad(
        &p,
        &[
            "range.toml",
            "linear_system.a0.entries[1]",
            "row index 2 is out of range",
        ],
    );
    let p = toml("negative.toml", &sparse("[0, -1, 1.0]"));
    assert_bad(&p, &["linear_system.a0.entries[0]", "column index -1"]);
    let p = toml("float_index.toml", &sparse("[0.5, 0, 1.0]"));
    assert_bad(&p, &["linear_system.a0.entries[0]", "must be an integer"]);
    let p = toml("nan.toml", &sparse("[0, 0, 1.0], [1, 1, nan]"));
    assert_bad(&p, &["linear_system.a0.entries[1][2]"]);
    let p = toml("inf.toml", &sparse("[0, 0, inf]"));
    assert_bad(&p, &["linear_system.a0.entries[0][2]"]);
    let p = toml("pair.toml", &sparse("[0, 1]"));
    assert_bad(&p, &["linear_system.a0.entries[0]", "[i, j, value]"]);
    let p = toml("bool.toml", &sparse("[0, 1, true]"));
    assert_bad(&p, &["linear_system.a0.entries[0][2]", "boolean"]);
    let p = toml("unknown_name.toml", &sparse("[0, 1, \"kk\"]"));
    assert_bad(&p, &["linear_system.a0.entries[0][2]", "kk"]);
    let p = toml("key.toml", "{ rows = 2, cols = 2, entrys = [] }");
    assert_bad(&p, &["linear_system.a0.entrys", "unknown key"]);
    let p = toml("no_size.toml", "{ cols = 2, entries = [] }");
    assert_bad(&p, &["linear_system.a0.rows", "missing"]);
    let p = toml("zero_size.toml", "{ rows = 0, cols = 2 }");
    assert_bad(&p, &["linear_system.a0.rows"]);
    let p = toml(
        "huge.toml",
        "{ rows = 1000000000000, cols = 1000000000000 }",
    );
    assert_bad(&p, &["linear_system.a0.rows"]);
    let p = toml("not_square.toml", "{ rows = 2, cols = 3 }");
    assert_bad(&p, &["linear_system.a0", "must be square"]);
    let p = toml("string.toml", "\"a0.mtx\"");
    assert_bad(&p, &["linear_system.a0", "found a string"]);
    // Sizes of the matrices.
    let p = write(
        &dir,
        "mismatch.toml",
        "[linear_system]\na0 = { rows = 2, cols = 2 }\n[[linear_system.delayed]]\ntau = 1.0\n\
         a = { rows = 3, cols = 3, entries = [[2, 2, 1.0]] }\n",
    );
    assert_bad(&p, &["linear_system.delayed[0].a", "3 x 3", "a0 is 2 x 2"]);
    let p = write(
        &dir,
        "mismatch_dense.toml",
        "[linear_system]\na0 = [[1.0]]\n[[linear_system.delayed]]\ntau = 1.0\n\
         a = { rows = 2, cols = 2 }\n",
    );
    assert_bad(&p, &["linear_system.delayed[0].a", "a0 is 1 x 1"]);
    let p = write(
        &dir,
        "tau.toml",
        "[linear_system]\na0 = { rows = 1, cols = 1 }\n[[linear_system.delayed]]\ntau = 0.0\n\
         a = { rows = 1, cols = 1 }\n",
    );
    assert_bad(&p, &["linear_system.delayed[0].tau", "must be positive"]);
    // Matrix Market files.
    let mtx = |name: &str, text: &str| {
        write(&dir, name, text);
        toml(&format!("{name}.toml"), &format!("{{ file = \"{name}\" }}"))
    };
    let head = "%%MatrixMarket matrix coordinate real general\n";
    let p = toml("missing.toml", "{ file = \"nowhere.mtx\" }");
    assert_bad(&p, &["linear_system.a0.file", "nowhere.mtx", "cannot read"]);
    let p = toml("file_and_size.toml", "{ file = \"a.mtx\", rows = 2 }");
    assert_bad(&p, &["linear_system.a0.rows", "no other key"]);
    let p = mtx(
        "header.mtx",
        "%%MatrixMarket matrix coordinate real\n1 1 0\n",
    );
    assert_bad(
        &p,
        &["linear_system.a0.file", "header.mtx line 1", "header"],
    );
    let p = mtx(
        "pattern.mtx",
        "%%MatrixMarket matrix coordinate pattern general\n1 1 1\n1 1\n",
    );
    assert_bad(&p, &["pattern.mtx line 1", "pattern", "no values"]);
    let p = mtx(
        "complex.mtx",
        "%%MatrixMarket matrix coordinate complex general\n1 1 0\n",
    );
    assert_bad(&p, &["complex.mtx line 1", "complex"]);
    let p = mtx(
        "array.mtx",
        "%%MatrixMarket matrix array real general\n1 1\n1.0\n",
    );
    assert_bad(&p, &["array.mtx line 1", "array"]);
    let p = mtx(
        "mtx_range.mtx",
        &format!("{head}% c\n2 2 2\n1 1 1.0\n2 3 1.0\n"),
    );
    assert_bad(
        &p,
        &["mtx_range.mtx line 5", "column index 3 is out of range"],
    );
    let p = mtx("mtx_zero.mtx", &format!("{head}2 2 1\n0 1 1.0\n"));
    assert_bad(&p, &["mtx_zero.mtx line 3", "1-based"]);
    let p = mtx("mtx_nan.mtx", &format!("{head}2 2 2\n1 1 1.0\n2 2 NaN\n"));
    assert_bad(&p, &["mtx_nan.mtx line 4", "not finite"]);
    let p = mtx("mtx_inf.mtx", &format!("{head}2 2 1\n1 1 -inf\n"));
    assert_bad(&p, &["mtx_inf.mtx line 3", "not finite"]);
    let p = mtx("short.mtx", &format!("{head}2 2 3\n1 1 1.0\n"));
    assert_bad(&p, &["short.mtx", "after 1 of the 3 entries"]);
    let p = mtx("long.mtx", &format!("{head}2 2 1\n1 1 1.0\n2 2 1.0\n"));
    assert_bad(&p, &["long.mtx line 4", "more entries"]);
    let p = mtx("fields.mtx", &format!("{head}2 2 1\n1 1\n"));
    assert_bad(&p, &["fields.mtx line 3", "I J VALUE"]);
    let p = mtx(
        "upper.mtx",
        "%%MatrixMarket matrix coordinate real symmetric\n2 2 1\n1 2 1.0\n",
    );
    assert_bad(&p, &["upper.mtx line 3", "above the diagonal"]);
    let p = mtx("rect.mtx", &format!("{head}2 3 0\n"));
    assert_bad(&p, &["linear_system.a0", "must be square"]);
    let p = mtx("empty.mtx", "");
    assert_bad(&p, &["empty.mtx line 1"]);
    // The same errors through `simulate` and `abscissa`.
    let p = toml("range2.toml", &sparse("[5, 0, 1.0]"));
    for cmd in [
        vec!["simulate", p.to_str().unwrap(), "--t-end", "1"],
        vec!["abscissa", p.to_str().unwrap()],
    ] {
        let out = dde(&cmd);
        assert_eq!(out.status.code(), Some(2), "{cmd:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("linear_system.a0.entries[0]"));
    }
}

/// A uniform torsional chain: `m` inertias `J = 1`, the first tied to the ground and each to
/// the next by a shaft of stiffness `k`, stiffness-proportional dampers `C = beta K`, and the
/// last one's angle fed back with the gain `-g` after the delay `tau`. States
/// `[th_0, dth_0, th_1, dth_1, ...]`. Returns `A0` assembled shaft by shaft (so with
/// duplicates), `A1`, and the history (the first inertia turned by 1 rad, the rest at rest).
struct Chain {
    n: usize,
    a0: Vec<(usize, usize, f64)>,
    a1: Vec<(usize, usize, f64)>,
    history: Vec<f64>,
}

const K: f64 = 100.0;
const BETA: f64 = 1e-3;
const GAIN: f64 = 1.0;
const TAU: f64 = 0.05;

fn chain(m: usize) -> Chain {
    let mut a0 = Vec::new();
    for i in 0..m {
        a0.push((2 * i, 2 * i + 1, 1.0));
    }
    // Shaft s joins inertia s - 1 and s (shaft 0: the ground and inertia 0).
    for s in 0..m {
        let mut stamp = |i: usize, j: usize, sign: f64| {
            a0.push((2 * i + 1, 2 * j, -sign * K));
            a0.push((2 * i + 1, 2 * j + 1, -sign * BETA * K));
        };
        stamp(s, s, 1.0);
        if s > 0 {
            stamp(s - 1, s - 1, 1.0);
            stamp(s - 1, s, -1.0);
            stamp(s, s - 1, -1.0);
        }
    }
    let last = 2 * (m - 1);
    let mut history = vec![0.0; 2 * m];
    history[0] = 1.0;
    Chain {
        n: 2 * m,
        a0,
        a1: vec![(last + 1, last, -GAIN)],
        history,
    }
}

/// The summed entries of `t` (`n x n`), row-major dense.
fn assembled(n: usize, t: &[(usize, usize, f64)]) -> Vec<f64> {
    let mut d = vec![0.0; n * n];
    for &(i, j, v) in t {
        d[i * n + j] += v;
    }
    d
}

fn history_toml(h: &[f64]) -> String {
    let v: Vec<String> = h.iter().map(|x| format!("{x:?}")).collect();
    format!("[simulation]\nhistory = [{}]\n", v.join(", "))
}

fn triplets_toml(c: &Chain) -> String {
    let entries = |t: &[(usize, usize, f64)]| {
        let mut s = String::new();
        for (k, (i, j, v)) in t.iter().enumerate() {
            if k > 0 {
                s.push_str(",\n  ");
            }
            let _ = write!(s, "[{i}, {j}, {v:?}]");
        }
        s
    };
    format!(
        "[linear_system]\na0 = {{ rows = {n}, cols = {n}, entries = [\n  {}\n] }}\n\
         [[linear_system.delayed]]\ntau = {TAU}\na = {{ rows = {n}, cols = {n}, entries = [{}] }}\n{}",
        entries(&c.a0),
        entries(&c.a1),
        history_toml(&c.history),
        n = c.n
    )
}

/// A general Matrix Market file of the assembled matrix (its non-zeros, column by column).
fn mtx(n: usize, t: &[(usize, usize, f64)]) -> String {
    let mut summed = std::collections::BTreeMap::new();
    for &(i, j, v) in t {
        *summed.entry((j, i)).or_insert(0.0) += v;
    }
    let mut s = format!(
        "%%MatrixMarket matrix coordinate real general\n% torsional chain\n{n} {n} {}\n",
        summed.len()
    );
    for ((j, i), v) in summed {
        let _ = writeln!(s, "{} {} {v:e}", i + 1, j + 1);
    }
    s
}

fn mtx_toml(c: &Chain) -> String {
    format!(
        "[linear_system]\na0 = {{ file = \"a0.mtx\" }}\n[[linear_system.delayed]]\ntau = {TAU}\n\
         a = {{ file = \"a1.mtx\" }}\n{}",
        history_toml(&c.history)
    )
}

fn dense_toml(c: &Chain) -> String {
    let rows = |d: &[f64]| {
        let r: Vec<String> = (0..c.n)
            .map(|i| {
                let v: Vec<String> = (0..c.n).map(|j| format!("{:?}", d[i * c.n + j])).collect();
                format!("[{}]", v.join(", "))
            })
            .collect();
        format!("[{}]", r.join(",\n  "))
    };
    format!(
        "[linear_system]\na0 = {}\n[[linear_system.delayed]]\ntau = {TAU}\na = {}\n{}",
        rows(&assembled(c.n, &c.a0)),
        rows(&assembled(c.n, &c.a1)),
        history_toml(&c.history)
    )
}

fn chain_files(dir: &Path, m: usize) -> (Chain, PathBuf, PathBuf) {
    let c = chain(m);
    write(dir, "a0.mtx", &mtx(c.n, &c.a0));
    write(dir, "a1.mtx", &mtx(c.n, &c.a1));
    let t = write(dir, "triplets.toml", &triplets_toml(&c));
    let f = write(dir, "mtx.toml", &mtx_toml(&c));
    (c, t, f)
}

#[test]
fn small_chain_gives_the_same_trajectory_from_dense_triplets_and_mtx() {
    let dir = temp_dir("chain8");
    let (c, t, f) = chain_files(&dir, 8);
    let d = write(&dir, "dense.toml", &dense_toml(&c));
    let paths = [&d, &t, &f].map(|p| p.to_str().unwrap().to_string());
    let runs: Vec<(String, Vec<Vec<f64>>)> = paths
        .iter()
        .map(|p| csv_rows(&ok_stdout(&["simulate", p, "--t-end", "2", "--csv"])))
        .collect();
    assert_eq!(
        runs[0].1.len(),
        2001,
        "the default step 1e-3 (rho = 20, tau / 20 = 2.5e-3)"
    );
    for other in &runs[1..] {
        assert_eq!(other.0, runs[0].0);
        assert_close_rows(&other.1, &runs[0].1, 1e-12);
    }
    // The first inertia was turned: it moves.
    assert!(runs[0].1.last().unwrap()[1] != 1.0);
    // The spectrum agrees too (on 3 inertias: the certified abscissa of 16 states takes long in
    // a debug build).
    let dir = temp_dir("chain3");
    let (c, t, f) = chain_files(&dir, 3);
    let d = write(&dir, "dense.toml", &dense_toml(&c));
    let paths = [&d, &t, &f].map(|p| p.to_str().unwrap().to_string());
    let a: Vec<f64> = paths
        .iter()
        .map(|p| {
            json(&["abscissa", p, "--json"])["abscissa"]
                .as_f64()
                .unwrap()
        })
        .collect();
    assert!(a.iter().all(|x| (x - a[0]).abs() < 1e-12), "{a:?}");
}

#[test]
fn chain_of_4098_states_simulates_from_triplets_and_mtx() {
    let dir = temp_dir("chain2048");
    let (c, t, f) = chain_files(&dir, 2049);
    assert_eq!(c.n, 4098);
    let start = std::time::Instant::now();
    let last = format!("x{}", c.n - 1);
    let run = |p: &Path| {
        json(&[
            "simulate",
            p.to_str().unwrap(),
            "--t-end",
            "0.5",
            "--states",
            &format!("x0,x1,{last}"),
            "--json",
        ])
    };
    let (rt, rf) = (run(&t), run(&f));
    let elapsed = start.elapsed().as_secs_f64();
    assert!(elapsed < 20.0, "two runs took {elapsed} s");
    assert_eq!(rt["states"], serde_json::json!(["x0", "x1", last]));
    assert_eq!(rt["samples"], 501);
    let (xt, xf) = (
        rt["final_state"].as_array().unwrap(),
        rf["final_state"].as_array().unwrap(),
    );
    for (a, b) in xt.iter().zip(xf) {
        let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
        assert!((a - b).abs() <= 1e-12 * (1.0 + a.abs()), "{a} vs {b}");
    }
    // The first inertia swings back from 1 rad; the wave has not reached the far end in 0.5 s
    // (its speed is sqrt(k / J) = 10 inertias per second).
    let th0 = xt[0].as_f64().unwrap();
    assert!(th0 < 0.99 && th0.is_finite(), "{th0}");
    assert!(xt[2].as_f64().unwrap().abs() < 1e-12);
    // The first eight inertias match the 8-inertia chain only while the wave has not come back
    // from its far end: at t = 0.5 it has travelled 5 inertias, so they agree to round-off.
    let small = temp_dir("chain8b");
    let (_, t8, _) = chain_files(&small, 8);
    let r8 = json(&[
        "simulate",
        t8.to_str().unwrap(),
        "--t-end",
        "0.5",
        "--states",
        "x0,x1",
        "--json",
    ]);
    for k in 0..2 {
        let (a, b) = (
            xt[k].as_f64().unwrap(),
            r8["final_state"][k].as_f64().unwrap(),
        );
        assert!((a - b).abs() < 1e-9, "state {k}: {a} vs {b}");
    }
    // CSV with a state selection: the header and the columns asked for.
    let csv = ok_stdout(&[
        "simulate",
        f.to_str().unwrap(),
        "--t-end",
        "0.01",
        "--csv",
        "--states",
        &format!("{last},x0"),
    ]);
    let (header, rows) = csv_rows(&csv);
    assert_eq!(header, format!("t,{last},x0"));
    assert_eq!(rows.len(), 11);
    assert!(rows.iter().all(|r| r.len() == 3));
    // The subcommands that need dense matrices refuse a system this large: status 2 (`show`
    // describes it without them: `show_describes_a_large_sparse_chain_without_expanding_it`).
    let out = dde(&["roots", f.to_str().unwrap(), "--region", "-1,0,0,1"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "roots: {stderr}");
    assert!(
        stderr.contains("linear_system") && stderr.contains("4098 states"),
        "{stderr}"
    );
    assert!(stderr.contains("too large"), "{stderr}");
    // An unknown state in --states.
    let out = dde(&[
        "simulate",
        f.to_str().unwrap(),
        "--t-end",
        "0.01",
        "--states",
        "x4098",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--states: unknown state `x4098`"));
}

/// The largest `|i - j|` below and above the diagonal over `entries` and the diagonal.
fn band(n: usize, entries: &[(usize, usize, f64)]) -> (usize, usize) {
    let (mut lower, mut upper) = (0, 0);
    for &(i, j, _) in entries
        .iter()
        .chain(&(0..n).map(|i| (i, i, 1.0)).collect::<Vec<_>>())
    {
        if i > j {
            lower = usize::max(lower, i - j);
        } else {
            upper = usize::max(upper, j - i);
        }
    }
    (lower, upper)
}

/// `dde show` of the 4098-state chain (2049 inertias) above the dense limit: status 0, and the
/// structure known from the chain's definition, never an `n x n` array. With `m` inertias,
/// `A0` stores `m` entries `th_i' = dth_i` and, on each row `dth_i'`, two entries (angle,
/// velocity) for inertia `i` and for each of its neighbours: `m + 2 (m + 2 (m - 1)) = 7m - 4`;
/// `A1` one. The pattern of `M(s)` adds the diagonal of the angle rows (that of the velocity
/// rows is the damper's, and `A1`'s entry is the last inertia's own stiffness): `8m - 4`. Row
/// `dth_i'` reaches `th_{i-1}` (3 below the diagonal) and `dth_{i+1}` (2 above). In the
/// symmetrised pattern the velocity of an interior inertia has 5 neighbours, so no numbering
/// has a band below 3 on both sides: the chain's own numbering is optimal, and reverse
/// Cuthill-McKee finds that optimum from the chain's numbering and from a scrambled one.
#[test]
fn show_describes_a_large_sparse_chain_without_expanding_it() {
    let dir = temp_dir("show4098");
    let m = 2049;
    let (c, t, f) = chain_files(&dir, m);
    assert_eq!(c.n, 4098);
    // The states renumbered by k -> 1025 k mod 4098 (1025 = 5^2 41 is prime to 4098 = 2 3 683).
    let p = |k: usize| (k * 1025) % c.n;
    let scramble = |e: &[(usize, usize, f64)]| -> Vec<(usize, usize, f64)> {
        e.iter().map(|&(i, j, v)| (p(i), p(j), v)).collect()
    };
    let scrambled = Chain {
        n: c.n,
        a0: scramble(&c.a0),
        a1: scramble(&c.a1),
        history: c.history.clone(),
    };
    let s = write(&dir, "scrambled.toml", &triplets_toml(&scrambled));
    let scrambled_band = band(c.n, &[scrambled.a0.clone(), scrambled.a1.clone()].concat());
    assert!(
        scrambled_band.0 > 1000 && scrambled_band.1 > 1000,
        "{scrambled_band:?}"
    );
    for (file, as_numbered) in [(&t, (3, 2)), (&f, (3, 2)), (&s, scrambled_band)] {
        let start = std::time::Instant::now();
        let v = json(&["show", file.to_str().unwrap(), "--json"]);
        let elapsed = start.elapsed().as_secs_f64();
        assert!(elapsed < 20.0, "{}: {elapsed} s", file.display());
        assert_eq!(v["dim"], 4098);
        assert_eq!(v["kind"], "linear_system");
        assert_eq!(v["delays"], serde_json::json!([TAU]));
        assert_eq!(v["neutral"], false);
        assert_eq!(v["delay_type"], "retarded");
        assert_eq!(v["degree"], 4098);
        assert!(v.get("quasi_polynomial").is_none(), "not expanded");
        let sp = &v["sparse"];
        assert_eq!(sp["nonzeros"]["a0"], 7 * m - 4);
        assert_eq!(sp["nonzeros"]["delayed"], serde_json::json!([1]));
        assert_eq!(sp["nonzeros"]["total"], 7 * m - 3);
        let pattern = &sp["pattern"];
        assert_eq!(pattern["nonzeros"], 8 * m - 4);
        let b = |k: &str| {
            (
                pattern[k]["lower"].as_u64().unwrap() as usize,
                pattern[k]["upper"].as_u64().unwrap() as usize,
            )
        };
        assert_eq!(b("bandwidth"), as_numbered, "{}", file.display());
        let (lo, up) = b("bandwidth_rcm");
        assert_eq!(lo.max(up), 3, "{}: {lo}, {up}", file.display());
    }
    // The table says the same.
    let table = ok_stdout(&["show", t.to_str().unwrap()]);
    for needle in [
        "dim       4098",
        "delays    [0.05]",
        "type      retarded",
        &format!("A0 {}, A1 1 (tau = 0.05); total {}", 7 * m - 4, 7 * m - 3),
        &format!("pattern of {} entries", 8 * m - 4),
        "3 below, 2 above the diagonal as numbered",
        "after reverse Cuthill-McKee",
        "not expanded: 4098 states",
    ] {
        assert!(table.contains(needle), "`{needle}` not in\n{table}");
    }
}

/// `dde abscissa` above the dense limit takes the sparse path (sparse LU, shift-and-invert
/// Arnoldi, the argument-principle certificate) and finds the closed-form rightmost root of
/// the passive chain (gain 0): the fixed-free chain's `K / J` has the eigenvalues
/// `lambda_j = 4 k sin^2((2j - 1) pi / (2 (2m + 1)))`, and each mode the roots of
/// `s^2 + beta lambda_j s + lambda_j = 0`; the lowest is the rightmost.
#[test]
fn abscissa_of_a_large_sparse_chain_matches_the_closed_form() {
    let dir = temp_dir("chain_abscissa");
    let m = 101;
    let mut c = chain(m);
    c.a1 = vec![(c.n - 1, c.n - 2, 0.0)];
    let p = write(&dir, "passive.toml", &triplets_toml(&c));
    let start = std::time::Instant::now();
    let r = json(&["abscissa", p.to_str().unwrap(), "--json"]);
    let elapsed = start.elapsed().as_secs_f64();
    let lambda = 4.0
        * K
        * (std::f64::consts::PI / (2.0 * (2 * m + 1) as f64))
            .sin()
            .powi(2);
    let re = -BETA * lambda / 2.0;
    let im = (lambda - re * re).sqrt();
    assert_eq!(r["certified"], true, "{r}");
    assert_eq!(r["stable"], true, "{r}");
    assert!(r["stats"]["krylov_shifts"].as_u64().unwrap() > 0, "{r}");
    let root = &r["rightmost"];
    let (a, b) = (root["re"].as_f64().unwrap(), root["im"].as_f64().unwrap());
    assert!(
        (a - re).abs() < 1e-9 && (b - im).abs() < 1e-9,
        "{a} + {b}i vs {re} + {im}i"
    );
    assert!(elapsed < 60.0, "{elapsed} s");
    eprintln!("abscissa of {} sparse states: {elapsed:.2} s", c.n);
}
