//! TEMPORARY minimal Chebyshev collocation of the infinitesimal generator.
//!
//! This file is a stand-in written on the `roots` branch only so that
//! [`crate::roots::SpectralFinder`] can be tested; the full implementation lives on the
//! collocation branch and replaces this file when merged (same two public functions).
//!
//! The generator of `x' = A0 x + sum_k A_k x(t - tau_k)` acts on `phi` on `[-tau_max, 0]` by
//! `phi'` with the domain condition `phi'(0) = A0 phi(0) + sum_k A_k phi(-tau_k)`. Collocating
//! at the Chebyshev points `theta_j = tau_max (cos(pi j / N) - 1) / 2`, `j = 0..N`, gives the
//! `n (N + 1)` square matrix whose first block row is the domain condition (values at `-tau_k`
//! by barycentric interpolation) and whose other rows are the differentiation matrix
//! (Breda, Maset & Vermiglio, *SIAM J. Sci. Comput.* 27 (2005) 482-495; Trefethen, *Spectral
//! Methods in MATLAB*, SIAM 2000, ch. 6). Its eigenvalues approximate the rightmost roots with
//! spectral accuracy in `N`.

use faer::Mat;
use num_complex::Complex64;

use crate::error::SpectralError;
use crate::linear_system::LinearDelaySystem;
use crate::roots::Region;

/// Eigenvalues of the collocation matrix with `nodes` Chebyshev intervals (`nodes + 1` points).
///
/// # Errors
/// [`SpectralError::InvalidOption`] for `nodes == 0` or a failed eigenvalue computation.
pub fn generator_eigenvalues(
    system: &LinearDelaySystem,
    nodes: usize,
) -> Result<Vec<Complex64>, SpectralError> {
    let n = system.dim();
    let tau = system.max_delay();
    if tau == 0.0 {
        // An ODE: the eigenvalues of A0 + sum A_k.
        let mut a = system.a0().clone();
        for t in system.delayed() {
            a += &t.matrix;
        }
        let m = Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
        return m
            .eigenvalues()
            .map(|v| v.into_iter().map(|c| Complex64::new(c.re, c.im)).collect())
            .map_err(|e| SpectralError::InvalidOption {
                name: "eigenvalues".into(),
                reason: format!("{e:?}"),
            });
    }
    if nodes == 0 {
        return Err(SpectralError::InvalidOption {
            name: "nodes".into(),
            reason: "at least one collocation interval is needed".into(),
        });
    }
    let big_n = nodes;
    let x: Vec<f64> = (0..=big_n)
        .map(|j| (std::f64::consts::PI * j as f64 / big_n as f64).cos())
        .collect();
    let theta: Vec<f64> = x.iter().map(|&xj| tau * (xj - 1.0) / 2.0).collect();
    // Chebyshev differentiation matrix on [-1, 1] (Trefethen), scaled to [-tau, 0].
    let c: Vec<f64> = (0..=big_n)
        .map(|j| {
            let e = if j == 0 || j == big_n { 2.0 } else { 1.0 };
            e * if j % 2 == 0 { 1.0 } else { -1.0 }
        })
        .collect();
    let mut d = vec![vec![0.0; big_n + 1]; big_n + 1];
    for i in 0..=big_n {
        let mut row_sum = 0.0;
        for j in 0..=big_n {
            if i != j {
                d[i][j] = c[i] / c[j] / (x[i] - x[j]);
                row_sum += d[i][j];
            }
        }
        d[i][i] = -row_sum;
    }
    let scale = 2.0 / tau;
    // Barycentric weights for interpolation at the delays.
    let w: Vec<f64> = (0..=big_n)
        .map(|j| {
            let h = if j == 0 || j == big_n { 0.5 } else { 1.0 };
            h * if j % 2 == 0 { 1.0 } else { -1.0 }
        })
        .collect();
    let interp = |t: f64| -> Vec<f64> {
        if let Some(j) = theta.iter().position(|&th| (th - t).abs() <= 1e-14 * tau) {
            let mut l = vec![0.0; big_n + 1];
            l[j] = 1.0;
            return l;
        }
        let terms: Vec<f64> = (0..=big_n).map(|j| w[j] / (t - theta[j])).collect();
        let sum: f64 = terms.iter().sum();
        terms.iter().map(|v| v / sum).collect()
    };
    let size = n * (big_n + 1);
    let mut m = Mat::<f64>::zeros(size, size);
    // Block row 0: A0 phi(0) + sum_k A_k phi(-tau_k).
    for r in 0..n {
        for col in 0..n {
            m[(r, col)] += system.a0()[(r, col)];
        }
    }
    for term in system.delayed() {
        let l = interp(-term.tau);
        for (j, &lj) in l.iter().enumerate() {
            if lj == 0.0 {
                continue;
            }
            for r in 0..n {
                for col in 0..n {
                    m[(r, j * n + col)] += lj * term.matrix[(r, col)];
                }
            }
        }
    }
    for i in 1..=big_n {
        for j in 0..=big_n {
            let v = scale * d[i][j];
            if v == 0.0 {
                continue;
            }
            for r in 0..n {
                m[(i * n + r, j * n + r)] = v;
            }
        }
    }
    m.eigenvalues()
        .map(|v| v.into_iter().map(|c| Complex64::new(c.re, c.im)).collect())
        .map_err(|e| SpectralError::InvalidOption {
            name: "eigenvalues".into(),
            reason: format!("{e:?}"),
        })
}

/// A node count: enough to resolve imaginary parts up to the region's top (about
/// `N ~ tau_max |Im|_max / 2 + 10`), between 10 and 200.
pub fn default_nodes(system: &LinearDelaySystem, region_hint: Option<&Region>) -> usize {
    let tau = system.max_delay();
    let im = region_hint
        .map(|r| r.im_max.abs().max(r.im_min.abs()))
        .unwrap_or(0.0);
    ((0.6 * tau * im) as usize + 12).clamp(10, 200)
}
