//! Eigenvalues of the collocated generator near a shift, by shift-and-invert Arnoldi, without
//! forming the collocation matrix.
//!
//! # The operator
//! The Chebyshev collocation `A_N` of the generator ([`crate::collocation`], Breda, Maset &
//! Vermiglio 2005) of the *shifted* system `y' = (A0 - sigma I) y + sum_k A_k e^{-sigma tau_k}
//! y(t - tau_k)` (whose roots are `s - sigma`, so the roots near `sigma` are its small ones,
//! which collocation resolves first) has the block rows
//!
//! ```text
//! row 0:      (A0 - sigma I) u_0 + sum_k e^{-sigma tau_k} A_k sum_j l_j(-tau_k) u_j
//! rows i>=1:  sum_j Dh_ij u_j,      Dh = (2 / tau) D  (Chebyshev differentiation)
//! ```
//!
//! Solving `A_N u = y` takes one `n x n` solve: rows `i >= 1` give
//! `u_i = w_i - g_i u_0` with `w = E^{-1} y_{1..N}`, `g = E^{-1} Dh_{1..N, 0}`,
//! `E = Dh_{1..N, 1..N}` (an `N x N` scalar matrix, inverted once); substituted into row 0,
//! `K u_0 = y_0 - sum_k e^{-sigma tau_k} A_k sum_{i>=1} l_i(-tau_k) w_i` with
//! `K = A0 - sigma I + sum_k c_k e^{-sigma tau_k} A_k`, `c_k = l_0(-tau_k) - sum_{i>=1}
//! l_i(-tau_k) g_i`. Since `Dh` differentiates constants exactly, `g = -1` and `c_k = 1`:
//! `K = -M(sigma)`, factorised once per shift by sparse LU on the pattern of `M`. Applying
//! `A_N^{-1}` costs that solve plus `O(N^2 n)`; the `n (N + 1)` matrix is never formed.
//!
//! # The iteration
//! Arnoldi's method on `A_N^{-1}` with full (twice-repeated classical Gram-Schmidt)
//! reorthogonalisation builds an orthonormal basis `V_m` and the Hessenberg `H_m`; a Ritz pair
//! `(theta, V_m y)` of `A_N^{-1}` has residual `|h_{m+1,m}| |y_m|`, and gives the eigenvalue
//! `s = sigma + 1 / theta` of the collocation, the nearest ones to `sigma` first (Saad,
//! *Numerical Methods for Large Eigenvalue Problems*, 2nd ed., SIAM 2011, ch. 6-7). The
//! first block of the Ritz vector is the eigenvector `v` of `M(s)`, which starts Newton's
//! method on `M(s) v = 0` ([`crate::roots::rightmost()`]). These are candidates, not results:
//! each is polished and verified on `det M(s)` before it counts.

use faer::linalg::matmul::matmul;
use faer::{Accum, Col, ColMut, ColRef, Mat, Par};
use nalgebra::DMatrix;
use num_complex::Complex64;

use super::SparseDeterminant;
use crate::collocation::chebyshev_differentiation;
use crate::error::SpectralError;
use crate::quasi_polynomial::exp_neg;

/// Options of [`eigenvalues_near`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShiftInvertOptions {
    /// Chebyshev intervals `N` of the collocation.
    pub nodes: usize,
    /// Arnoldi steps (the dimension of the Krylov space).
    pub steps: usize,
    /// Ritz pairs whose relative residual `|h_{m+1,m} y_m| / |theta|` is below this are kept.
    pub tolerance: f64,
}

impl Default for ShiftInvertOptions {
    fn default() -> Self {
        Self {
            nodes: 16,
            steps: 40,
            tolerance: 1e-6,
        }
    }
}

/// An eigenvalue of the collocation near the shift, with the eigenvector of `M(s)` it carries.
#[derive(Debug, Clone, PartialEq)]
pub struct RitzPair {
    /// The eigenvalue `s = sigma + 1 / theta`.
    pub value: Complex64,
    /// Relative residual of the Ritz pair of `A_N^{-1}`.
    pub residual: f64,
    /// `|s - sigma|`.
    pub distance: f64,
    /// The first block of the Ritz vector (length `n`): an approximate null vector of `M(s)`.
    pub vector: Vec<Complex64>,
}

/// The Ritz pairs of the shift-and-invert Arnoldi method at `shift` (module docs) whose
/// residuals pass [`ShiftInvertOptions::tolerance`], nearest first.
///
/// # Errors
/// [`SpectralError::InvalidOption`] for fewer than 2 nodes or 2 steps;
/// [`SpectralError::NotApplicable`] for a system without delay; [`SpectralError::SparseLu`]
/// when `M(shift)` cannot be factorised (the shift is a root to working precision).
pub fn eigenvalues_near(
    det: &SparseDeterminant,
    shift: Complex64,
    options: &ShiftInvertOptions,
) -> Result<Vec<RitzPair>, SpectralError> {
    let system = det.system();
    let n = system.dim();
    let nodes = options.nodes;
    if nodes < 2 || options.steps < 2 {
        return Err(SpectralError::InvalidOption {
            name: "shift-invert Arnoldi".into(),
            reason: format!(
                "need at least 2 nodes and 2 steps, got {nodes} and {}",
                options.steps
            ),
        });
    }
    let tau = system.max_delay();
    if tau == 0.0 {
        return Err(SpectralError::NotApplicable {
            method: "shift-invert Arnoldi on the collocation".into(),
            reason: "the system has no delay".into(),
        });
    }
    // Dh = (2 / tau) D, E = Dh[1.., 1..], g = E^{-1} Dh[1.., 0].
    let d = chebyshev_differentiation(nodes);
    let scale = 2.0 / tau;
    let e = DMatrix::from_fn(nodes, nodes, |i, j| scale * d[(i + 1, j + 1)]);
    let e_inv = e
        .try_inverse()
        .ok_or_else(|| SpectralError::NotApplicable {
            method: "shift-invert Arnoldi on the collocation".into(),
            reason: "the differentiation block is singular".into(),
        })?;
    let d0 = nalgebra::DVector::from_fn(nodes, |i, _| scale * d[(i + 1, 0)]);
    let g = &e_inv * d0;
    // Lagrange coefficients of each delay and c_k.
    let lagrange: Vec<Vec<f64>> = system
        .delayed()
        .iter()
        .map(|t| {
            let mut l = vec![0.0; nodes + 1];
            crate::collocation::lagrange_at(1.0 - 2.0 * t.tau / tau, nodes, &mut l);
            l
        })
        .collect();
    let c: Vec<f64> = lagrange
        .iter()
        .map(|l| l[0] - (1..=nodes).map(|i| l[i] * g[i - 1]).sum::<f64>())
        .collect();
    let phases: Vec<Complex64> = system
        .delayed()
        .iter()
        .map(|t| exp_neg(shift, t.tau))
        .collect();
    // K = A0 - sigma I + sum_k c_k e^{-sigma tau_k} A_k = -(sigma I - A0 - sum_k (c_k e_k) A_k).
    let weights: Vec<Complex64> = phases.iter().zip(&c).map(|(p, ck)| p * *ck).collect();
    let mut values = vec![Complex64::new(0.0, 0.0); system.pattern().nnz()];
    system.combine_into(shift, Complex64::new(1.0, 0.0), &weights, &mut values);
    let factored = det
        .factor_values(&values)
        .filter(|f| !f.factor.is_singular())
        .ok_or_else(|| SpectralError::SparseLu {
            what: format!("M({shift})"),
            reason: "singular to working precision (the shift is a root)".into(),
        })?;
    let len = n * (nodes + 1);
    // u = A_N^{-1} y.
    let apply = |y: &[Complex64], u: &mut [Complex64]| -> bool {
        // w_i = sum_j Einv_ij y_j (blocks 1..N), stored in u's blocks 1..N.
        for i in 0..nodes {
            let ui = &mut u[(i + 1) * n..(i + 2) * n];
            ui.iter_mut().for_each(|v| *v = Complex64::new(0.0, 0.0));
            for j in 0..nodes {
                let a = e_inv[(i, j)];
                if a == 0.0 {
                    continue;
                }
                let yj = &y[(j + 1) * n..(j + 2) * n];
                for (o, v) in ui.iter_mut().zip(yj) {
                    *o += v * a;
                }
            }
        }
        // rhs = y_0 - sum_k e_k A_k p_k, p_k = sum_{i>=1} l_ki w_i; u_0 = -M^{-1} rhs.
        let mut rhs: Vec<Complex64> = y[..n].to_vec();
        let mut p = vec![Complex64::new(0.0, 0.0); n];
        for (k, term) in system.delayed().iter().enumerate() {
            p.iter_mut().for_each(|v| *v = Complex64::new(0.0, 0.0));
            for i in 1..=nodes {
                let l = lagrange[k][i];
                if l == 0.0 {
                    continue;
                }
                for (o, v) in p.iter_mut().zip(&u[i * n..(i + 1) * n]) {
                    *o += v * l;
                }
            }
            for (r, col, a) in term.matrix.triplets() {
                rhs[r] -= phases[k] * a * p[col];
            }
        }
        if !factored.factor.solve_in_place(&mut rhs) {
            return false;
        }
        for (o, v) in u[..n].iter_mut().zip(&rhs) {
            *o = -v;
        }
        // u_i = w_i - g_i u_0.
        for i in 0..nodes {
            let gi = g[i];
            let (head, tail) = u.split_at_mut(n);
            for (o, v) in tail[i * n..(i + 1) * n].iter_mut().zip(head.iter()) {
                *o -= v * gi;
            }
        }
        true
    };

    let m = options.steps.min(len);
    // The basis as the columns of one matrix: the Gram-Schmidt projections are two
    // matrix-vector products each (classical Gram-Schmidt, repeated once).
    let mut basis = Mat::<Complex64>::zeros(len, m + 1);
    // A start vector with every component non-zero and no special structure.
    {
        let v0 = basis.col_as_slice_mut(0);
        for (i, v) in v0.iter_mut().enumerate() {
            let t = i as f64;
            *v = Complex64::new(1.0 + 0.5 * (0.7 * t).sin(), 0.3 * (1.3 * t).cos());
        }
        let norm0 = norm(v0);
        v0.iter_mut().for_each(|v| *v /= norm0);
    }
    let mut h = DMatrix::from_element(m + 1, m, Complex64::new(0.0, 0.0));
    let mut steps = 0;
    let mut w = vec![Complex64::new(0.0, 0.0); len];
    let mut coef = Col::<Complex64>::zeros(m + 1);
    for j in 0..m {
        if !apply(basis.col_as_slice(j), &mut w) || w.iter().any(|z| !z.is_finite()) {
            break;
        }
        for _ in 0..2 {
            let v = basis.as_ref().subcols(0, j + 1);
            let mut c = coef.as_mut().subrows_mut(0, j + 1);
            let wr = ColRef::from_slice(&w);
            matmul(c.as_mut(), Accum::Replace, v.adjoint(), wr, one(), Par::Seq);
            let mut wm = ColMut::from_slice_mut(&mut w);
            matmul(wm.as_mut(), Accum::Add, v, c.as_ref(), -one(), Par::Seq);
            for i in 0..=j {
                h[(i, j)] += c[i];
            }
        }
        let beta = norm(&w);
        h[(j + 1, j)] = Complex64::new(beta, 0.0);
        steps = j + 1;
        if beta <= 1e-14 * h.column(j).iter().map(|z| z.norm()).fold(0.0, f64::max) {
            break; // an invariant subspace: the Ritz values are exact
        }
        for (o, x) in basis.col_as_slice_mut(j + 1).iter_mut().zip(&w) {
            *o = x / beta;
        }
    }
    if steps == 0 {
        return Ok(Vec::new());
    }
    let hm = faer::Mat::<Complex64>::from_fn(steps, steps, |i, j| h[(i, j)]);
    let eig =
        faer::linalg::solvers::Eigen::new(hm.as_ref()).map_err(|_| SpectralError::EigenSolver {
            what: "the Arnoldi Hessenberg matrix".into(),
            size: steps,
        })?;
    let beta = h[(steps, steps - 1)].norm();
    let mut pairs = Vec::new();
    let eigvals = eig.S().column_vector();
    let vectors = eig.U();
    for k in 0..steps {
        let theta = eigvals[k];
        if theta.norm() == 0.0 || !theta.is_finite() {
            continue;
        }
        let y: Vec<Complex64> = (0..steps).map(|i| vectors[(i, k)]).collect();
        let y_norm = y.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        let residual = beta * y[steps - 1].norm() / (y_norm * theta.norm());
        if residual > options.tolerance {
            continue;
        }
        let mut vector = vec![Complex64::new(0.0, 0.0); n];
        for (i, yi) in y.iter().enumerate() {
            for (o, a) in vector.iter_mut().zip(&basis.col_as_slice(i)[..n]) {
                *o += a * yi;
            }
        }
        let z = Complex64::new(1.0, 0.0) / theta;
        pairs.push(RitzPair {
            value: shift + z,
            residual,
            distance: z.norm(),
            vector,
        });
    }
    pairs.sort_by(|a, b| a.distance.total_cmp(&b.distance));
    Ok(pairs)
}

fn one() -> Complex64 {
    Complex64::new(1.0, 0.0)
}

fn norm(v: &[Complex64]) -> f64 {
    v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt()
}
