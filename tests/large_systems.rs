//! Systems too large to expand: a 32 x 32 linear system with two delays through `dde abscissa`
//! and `dde roots --method qpmr`, against roots known by construction.
//!
//! The system is `H diag(...) H` for a Householder reflection `H` (its own inverse, so the
//! similarity is exact up to rounding): 32 decoupled scalar equations
//! `x_i' = a_i x_i + b_i x_i(t - tau_i)`, `tau_i` in `{1, 0.7}`, mixed by `H` into dense
//! matrices. `det M(s) = prod_i (s - a_i - b_i e^{-s tau_i})`, so the roots are the Lambert W
//! values `a_i + W_k(b_i tau_i e^{-a_i tau_i}) / tau_i`, the rightmost of each block on the
//! principal branch (Shinozaki & Mori, *Automatica* 42 (2006) 1791-1799). The expansion of a
//! dense 32 x 32 determinant is far over its budget: these runs evaluate `det M(s)` by LU.

use std::path::PathBuf;
use std::process::Command;

use nalgebra::DMatrix;
use num_complex::Complex64;
use serde_json::Value;
use spectral::lambert_w::lambert_w;

const N: usize = 32;

/// `(a_i, b_i, tau_i)`: block 0 holds the rightmost pair.
fn blocks() -> Vec<(f64, f64, f64)> {
    (0..N)
        .map(|i| {
            if i == 0 {
                (-0.1, -0.9, 1.0)
            } else {
                let tau = if i % 2 == 0 { 1.0 } else { 0.7 };
                let sign = if i % 3 == 0 { 1.0 } else { -1.0 };
                (-1.5 - 0.03 * i as f64, sign * (0.2 + 0.005 * i as f64), tau)
            }
        })
        .collect()
}

/// Every root of block `(a, b, tau)` on the branches `-k..=k`.
fn block_roots(a: f64, b: f64, tau: f64, k: i64) -> Vec<Complex64> {
    let z = Complex64::new(b * tau * (-a * tau).exp(), 0.0);
    (-k..=k)
        .map(|branch| a + lambert_w(branch, z) / tau)
        .collect()
}

fn householder() -> DMatrix<f64> {
    let v = DMatrix::from_fn(N, 1, |i, _| 1.0 + ((i * 7 + 3) % 11) as f64 / 5.0);
    let vv = (v.transpose() * &v)[(0, 0)];
    DMatrix::identity(N, N) - (&v * v.transpose()) * (2.0 / vv)
}

fn toml_matrix(m: &DMatrix<f64>) -> String {
    let rows: Vec<String> = (0..N)
        .map(|i| {
            let r: Vec<String> = (0..N).map(|j| format!("{:e}", m[(i, j)])).collect();
            format!("[{}]", r.join(", "))
        })
        .collect();
    format!("[{}]", rows.join(",\n  "))
}

fn problem_file() -> PathBuf {
    let h = householder();
    let bl = blocks();
    let diag =
        |f: &dyn Fn(usize) -> f64| DMatrix::from_fn(N, N, |i, j| if i == j { f(i) } else { 0.0 });
    let a0 = &h * diag(&|i| bl[i].0) * &h;
    let a1 = &h * diag(&|i| if bl[i].2 == 1.0 { bl[i].1 } else { 0.0 }) * &h;
    let a2 = &h * diag(&|i| if bl[i].2 == 0.7 { bl[i].1 } else { 0.0 }) * &h;
    let text = format!(
        "[linear_system]\na0 = {}\n[[linear_system.delayed]]\ntau = 1.0\na = {}\n\
         [[linear_system.delayed]]\ntau = 0.7\na = {}\n",
        toml_matrix(&a0),
        toml_matrix(&a1),
        toml_matrix(&a2)
    );
    let dir = std::env::temp_dir().join(format!("dde-large-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("dense32.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn dde_json(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_dde"))
        .args(args)
        .output()
        .expect("dde runs");
    assert!(
        out.status.success(),
        "dde {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

#[test]
fn dense_32_state_system_gets_its_certified_rightmost_root() {
    let p = problem_file();
    let v = dde_json(&["abscissa", p.to_str().unwrap(), "--json"]);
    let (a, b, tau) = blocks()[0];
    let expected = block_roots(a, b, tau, 0)[0];
    // The planted block is the rightmost: every other block's principal root lies left of it.
    for &(a, b, tau) in &blocks()[1..] {
        assert!(block_roots(a, b, tau, 0)[0].re < expected.re - 0.1);
    }
    let abscissa = v["abscissa"].as_f64().unwrap();
    assert_eq!(v["certified"], Value::Bool(true), "{v}");
    assert!(
        (abscissa - expected.re).abs() < 1e-8,
        "{abscissa} vs {expected}"
    );
    let err = v["abscissa_error"].as_f64().unwrap();
    assert!((0.0..1e-6).contains(&err), "{err}");
    assert_eq!(v["stable"], Value::Bool(expected.re + err < 0.0), "{v}");
}

#[test]
fn dense_32_state_system_gets_all_its_roots_from_qpmr() {
    let p = problem_file();
    let (re_min, re_max, im_max) = (-2.2, 0.5, 5.0);
    let region = format!("{re_min},{re_max},0,{im_max}");
    let v = dde_json(&[
        "roots",
        p.to_str().unwrap(),
        "--region",
        &region,
        "--method",
        "qpmr",
        "--json",
    ]);
    let mut expected: Vec<Complex64> = blocks()
        .iter()
        .flat_map(|&(a, b, tau)| block_roots(a, b, tau, 6))
        .filter(|s| s.re >= re_min && s.re <= re_max && s.im >= -1e-12 && s.im <= im_max)
        .collect();
    expected.sort_by(|x, y| y.re.total_cmp(&x.re));
    assert!(expected.len() >= 10, "{}", expected.len());
    assert_eq!(v["certified"], Value::Bool(true), "{v}");
    let roots: Vec<Complex64> = v["roots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| Complex64::new(r["re"].as_f64().unwrap(), r["im"].as_f64().unwrap()))
        .collect();
    assert_eq!(roots.len(), expected.len(), "{roots:?}\nvs {expected:?}");
    for e in &expected {
        let d = roots
            .iter()
            .map(|r| (r - e).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(d < 1e-8, "{e}: nearest found at {d}");
    }
}
