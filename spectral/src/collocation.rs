//! Spectral (Chebyshev) collocation of the infinitesimal generator of a linear delay system.
//!
//! # The generator
//! The delay system `x'(t) = A0 x(t) + sum_k A_k x(t - tau_k)`, `0 <= tau_k <= tau = max_k tau_k`,
//! defines a strongly continuous semigroup on the state space `X = C([-tau, 0], R^n)` of
//! histories `phi(theta) = x(t + theta)`. Its infinitesimal generator is
//!
//! ```text
//! (A phi)(theta) = phi'(theta),
//! D(A) = { phi in C^1 : phi'(0) = A0 phi(0) + sum_k A_k phi(-tau_k) },
//! ```
//!
//! and the spectrum of `A` is exactly the set of roots of `det M(s)`,
//! `M(s) = s I - A0 - sum_k A_k e^{-s tau_k}`, with eigenfunctions `phi(theta) = v e^{s theta}`,
//! `M(s) v = 0` (Hale & Verduyn Lunel, *Introduction to Functional Differential Equations*,
//! Springer 1993, ch. 7).
//!
//! # The collocation
//! Following Breda, Maset & Vermiglio (*Pseudospectral differencing methods for characteristic
//! roots of delay differential equations*, SIAM J. Sci. Comput. 27 (2005) 482-495; and
//! *Stability of Linear Delay Differential Equations*, Springer 2015, ch. 5), `phi` is replaced
//! by its values `u_j = phi(theta_j)` at the `N + 1` Chebyshev extremal nodes
//!
//! ```text
//! theta_j = tau (x_j - 1) / 2,   x_j = cos(pi j / N),   j = 0..N,
//! ```
//!
//! so `theta_0 = 0` and `theta_N = -tau`, and `A` by the matrix `A_N` of size `n (N + 1)`:
//!
//! - block row 0 (`theta = 0`) imposes the domain condition, i.e. the DDE itself:
//!   `A0 u_0 + sum_k A_k p(-tau_k)`, where `p` is the vector polynomial of degree `N`
//!   interpolating the nodal values. A delay that falls on a node picks that node's value; any
//!   other delay uses the Lagrange coefficients `l_j(-tau_k)`, so the row holds the blocks
//!   `A0 delta_{j0} + sum_k l_j(-tau_k) A_k`. This is what makes several, incommensurate
//!   delays work with a single mesh.
//! - block rows `i = 1..N` hold the derivative of the interpolant at `theta_i`:
//!   `(2 / tau) (D (x) I_n)`, with `D` the Chebyshev differentiation matrix on `[-1, 1]`
//!   (Trefethen, *Spectral Methods in MATLAB*, SIAM 2000, ch. 6):
//!   `D_ij = (c_i / c_j) (-1)^{i+j} / (x_i - x_j)` for `i != j`, `c_0 = c_N = 2`, `c_j = 1`
//!   otherwise, and the diagonal by the "negative sum trick" `D_ii = -sum_{j != i} D_ij`
//!   (which makes `D` differentiate constants exactly and reduces rounding). The differences
//!   `x_i - x_j` are evaluated as `2 sin(pi (i + j) / 2N) sin(pi (j - i) / 2N)`, without
//!   cancellation.
//!
//! The Lagrange coefficients are evaluated by the second (true) barycentric formula
//! (Berrut & Trefethen, *Barycentric Lagrange interpolation*, SIAM Review 46 (2004) 501-517):
//! for the Chebyshev extremal nodes the barycentric weights are, up to a common factor,
//! `w_j = (-1)^j delta_j`, `delta_0 = delta_N = 1/2`, `delta_j = 1` otherwise, and
//! `l_j(x) = (w_j / (x - x_j)) / sum_m (w_m / (x - x_m))`, which is backward stable for these
//! nodes; a point within a few ulps of a node is snapped to it.
//!
//! # Convergence and accuracy
//! An eigenvalue `s` of the generator is approximated with an error that decays
//! geometrically (spectrally) in `N` once the eigenfunction `e^{s theta}` is resolved by a
//! polynomial of degree `N` on `[-tau, 0]`: in the variable `x` it is `e^{(s tau / 2) x}` whose
//! Chebyshev coefficients are Bessel functions of argument `|s| tau / 2` and decay like
//! `(|s| tau / 4)^N / N!` (Breda-Maset-Vermiglio 2005, Thm. 3.6). Roughly, an eigenvalue is
//! resolved once `N` exceeds `|s| tau / 2`, i.e. about two nodes per unit of
//! `|s| tau / 4`... the rule that [`default_nodes`] uses was measured on the scalar equation
//! `x' = -x(t - 1)` and is stated there. The error then drops by orders of magnitude for each
//! few extra nodes (see the tests for the 4x4 coupled system).
//!
//! # Spurious eigenvalues
//! `A_N` has `n (N + 1)` eigenvalues but only those with `|s| tau` well inside the resolved
//! range approximate roots of `det M`. The others are discretisation artefacts, typically of
//! large modulus (they scale like `N^2 / tau`); for large `tau` relative to the dynamics, or
//! for weakly damped chains near the edge of the resolved range, some of them can lie close
//! to the imaginary axis or even in the right half-plane. A consumer must therefore never
//! trust an eigenvalue of `A_N` on its own: refine it by Newton's method on `M(s)` (or
//! `det M(s)`) and accept it only if the residual `|det M(s)|` relative to its scale is small.
//!
//! # Cost
//! Building `A_N` is `O(n^2 N (K + 1) + n N^2)` with a single allocation (the matrix). The
//! eigenvalues are computed by faer's dense real Hessenberg-QR, `O((n N)^3)`; the matrix size
//! is capped at [`MAX_GENERATOR_ROWS`] rows. The shifted collocation
//! ([`shifted_generator_eigenvalues`], used for windows of tall regions) is complex and costs
//! about twice as much per `(n N)^3` (measured in `crate::roots::auto`).

use faer::Mat;
use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::error::SpectralError;
use crate::linear_system::LinearDelaySystem;

/// The largest collocation matrix (number of rows, `n (N + 1)`) that [`generator_matrix`]
/// builds; beyond it a [`SpectralError::MemoryBudget`] error is returned instead of a huge
/// allocation (4000 rows are 128 MB and an `O(10 * 4000^3)` eigenvalue computation).
pub const MAX_GENERATOR_ROWS: usize = 4000;

/// The hard cap on the number of collocation intervals returned by [`default_nodes`]
/// (further limited so that `n (N + 1) <= MAX_GENERATOR_ROWS`).
pub const MAX_DEFAULT_NODES: usize = 400;

/// The fewest collocation intervals returned by [`default_nodes`].
pub const MIN_DEFAULT_NODES: usize = 8;

/// Validates `nodes` and the size of the matrix, returning `n (N + 1)`.
fn checked_rows(n: usize, nodes: usize) -> Result<usize, SpectralError> {
    if nodes < 2 {
        return Err(SpectralError::InvalidOption {
            name: "collocation nodes".into(),
            reason: format!("need at least 2 Chebyshev intervals, got {nodes}"),
        });
    }
    let rows = nodes
        .checked_add(1)
        .and_then(|m| m.checked_mul(n))
        .unwrap_or(usize::MAX);
    if rows > MAX_GENERATOR_ROWS {
        let bytes = |r: usize| (r as u64).saturating_mul(r as u64).saturating_mul(8);
        return Err(SpectralError::MemoryBudget {
            what: format!(
                "the collocation matrix with {nodes} intervals for dimension {n} \
                 ({rows} rows, at most {MAX_GENERATOR_ROWS} allowed)"
            ),
            needed: bytes(rows),
            budget: bytes(MAX_GENERATOR_ROWS),
        });
    }
    Ok(rows)
}

/// `x_i - x_j` for the Chebyshev extremal nodes `x_j = cos(pi j / N)`, without cancellation.
#[inline]
fn node_difference(i: usize, j: usize, nodes: usize) -> f64 {
    let h = std::f64::consts::PI / (2.0 * nodes as f64);
    2.0 * (h * (i + j) as f64).sin() * (h * (j as f64 - i as f64)).sin()
}

/// The Chebyshev extremal node `x_j = cos(pi j / N)`, computed symmetrically as
/// `sin(pi (N - 2j) / 2N)`.
#[inline]
fn node(j: usize, nodes: usize) -> f64 {
    let h = std::f64::consts::PI / (2.0 * nodes as f64);
    (h * (nodes as f64 - 2.0 * j as f64)).sin()
}

/// Fills `l` (length `N + 1`) with the Lagrange coefficients `l_j(x)` of the Chebyshev extremal
/// nodes at `x in [-1, 1]` (second barycentric formula).
fn lagrange_coefficients(x: f64, nodes: usize, l: &mut [f64]) {
    debug_assert_eq!(l.len(), nodes + 1);
    // A point within a few ulps of a node is that node.
    l.fill(0.0);
    if let Some(j) = (0..=nodes).find(|&j| (x - node(j, nodes)).abs() <= 4.0 * f64::EPSILON) {
        l[j] = 1.0;
        return;
    }
    let mut denominator = 0.0;
    for (j, lj) in l.iter_mut().enumerate() {
        let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
        let w = if j == 0 || j == nodes {
            0.5 * sign
        } else {
            sign
        };
        let t = w / (x - node(j, nodes));
        *lj = t;
        denominator += t;
    }
    for lj in l.iter_mut() {
        *lj /= denominator;
    }
}

/// The Lagrange coefficients `l_j(x)`, `j = 0..=N`, of the Chebyshev extremal nodes at
/// `x in [-1, 1]` into `l` (length `N + 1`), by the second barycentric formula (module docs).
pub fn lagrange_at(x: f64, nodes: usize, l: &mut [f64]) {
    lagrange_coefficients(x, nodes, l);
}

/// The Chebyshev differentiation matrix `D` on `[-1, 1]` for the extremal nodes
/// `x_j = cos(pi j / N)` (size `N + 1`; module docs: Trefethen's formula with the negative sum
/// trick on the diagonal).
pub fn chebyshev_differentiation(nodes: usize) -> DMatrix<f64> {
    let c = |j: usize| if j == 0 || j == nodes { 2.0 } else { 1.0 };
    let mut d = DMatrix::zeros(nodes + 1, nodes + 1);
    for i in 0..=nodes {
        let mut diagonal = 0.0;
        for j in 0..=nodes {
            if j == i {
                continue;
            }
            let sign = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
            let v = c(i) / c(j) * sign / node_difference(i, j, nodes);
            d[(i, j)] = v;
            diagonal -= v;
        }
        d[(i, i)] = diagonal;
    }
    d
}

/// The Chebyshev collocation `A_N` of the infinitesimal generator (see the module docs), of size
/// `n (N + 1)` with `N = nodes`; block `j` of the state is the value at
/// `theta_j = tau_max (cos(pi j / N) - 1) / 2`.
///
/// For an ODE (no delayed term, or all delays zero) the generator is the matrix itself and
/// `A0 + sum_k A_k` (which is `A0` when there is no delayed term) is returned, of size `n`.
///
/// # Errors
/// [`SpectralError::InvalidOption`] if `nodes < 2`; [`SpectralError::MemoryBudget`] if
/// `n (N + 1) > MAX_GENERATOR_ROWS`.
pub fn generator_matrix(
    system: &LinearDelaySystem,
    nodes: usize,
) -> Result<Mat<f64>, SpectralError> {
    let n = system.dim();
    let rows = checked_rows(n, nodes)?;
    let tau = system.max_delay();
    let a0 = system.a0();
    if tau == 0.0 {
        let mut m = Mat::from_fn(n, n, |i, j| a0[(i, j)]);
        for term in system.delayed() {
            for j in 0..n {
                for i in 0..n {
                    m[(i, j)] += term.matrix[(i, j)];
                }
            }
        }
        return Ok(m);
    }

    let mut m = Mat::<f64>::zeros(rows, rows);
    fill_generator(system, nodes, |i, j, v| m[(i, j)] += v, |_| 1.0);
    Ok(m)
}

/// Adds the entries of the collocation of the generator of the system with `A0` and every
/// `A_k e^{-shift tau_k}` (`factor(tau_k)` gives the scalar multiplying `A_k`) through `add`.
/// The differentiation rows do not depend on the factors.
fn fill_generator<T: Copy + std::ops::Mul<f64, Output = T>>(
    system: &LinearDelaySystem,
    nodes: usize,
    mut add: impl FnMut(usize, usize, T),
    factor: impl Fn(f64) -> T,
) where
    f64: Into<T>,
{
    let n = system.dim();
    let tau = system.max_delay();
    let a0 = system.a0();
    // Block row 0: A0 u_0 + sum_k A_k sum_j l_j(-tau_k) u_j.
    for j in 0..n {
        for i in 0..n {
            add(i, j, a0[(i, j)].into());
        }
    }
    let mut l = vec![0.0; nodes + 1];
    for term in system.delayed() {
        // theta = -tau_k  <=>  x = 1 - 2 tau_k / tau.
        let x = 1.0 - 2.0 * term.tau / tau;
        let f = factor(term.tau);
        lagrange_coefficients(x, nodes, &mut l);
        for (node_index, &lj) in l.iter().enumerate() {
            if lj == 0.0 {
                continue;
            }
            let offset = node_index * n;
            for j in 0..n {
                for i in 0..n {
                    let a = term.matrix[(i, j)];
                    if a != 0.0 {
                        add(i, offset + j, f * (lj * a));
                    }
                }
            }
        }
    }

    // Block rows 1..N: (2 / tau) (D (x) I_n).
    let scale = 2.0 / tau;
    let c = |j: usize| if j == 0 || j == nodes { 2.0 } else { 1.0 };
    for i in 1..=nodes {
        let mut diagonal = 0.0;
        for j in 0..=nodes {
            if j == i {
                continue;
            }
            let sign = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
            let d = c(i) / c(j) * sign / node_difference(i, j, nodes);
            diagonal -= d;
            let value = scale * d;
            for r in 0..n {
                add(i * n + r, j * n + r, value.into());
            }
        }
        let value = scale * diagonal;
        for r in 0..n {
            add(i * n + r, i * n + r, value.into());
        }
    }
}

/// The collocation of the generator of the shifted system
/// `y'(t) = (A0 - shift I) y(t) + sum_k A_k e^{-shift tau_k} y(t - tau_k)`, whose solutions are
/// `y = e^{-shift t} x` and whose characteristic roots are `s - shift` for the roots `s` of
/// `det M(s)`: `det(z I - A0 + shift I - sum_k A_k e^{-(z + shift) tau_k}) = det M(z + shift)`.
///
/// Collocation resolves the roots of small modulus first (module docs), so this matrix resolves
/// the roots `s` near `shift` with the `N` that [`nodes_for`] gives for
/// `|s - shift| tau_max` instead of `|s| tau_max`. It is complex for a non-real shift, of the
/// same size `n (N + 1)` as [`generator_matrix`].
///
/// # Errors
/// As [`generator_matrix`].
pub fn shifted_generator_matrix(
    system: &LinearDelaySystem,
    nodes: usize,
    shift: Complex64,
) -> Result<Mat<Complex64>, SpectralError> {
    let n = system.dim();
    let rows = checked_rows(n, nodes)?;
    if system.max_delay() == 0.0 {
        let real = generator_matrix(system, nodes)?;
        return Ok(Mat::from_fn(n, n, |i, j| {
            Complex64::from(real[(i, j)])
                - if i == j {
                    shift
                } else {
                    Complex64::new(0.0, 0.0)
                }
        }));
    }
    let mut m = Mat::<Complex64>::zeros(rows, rows);
    fill_generator(
        system,
        nodes,
        |i, j, v| m[(i, j)] += v,
        |tau_k| (-shift * tau_k).exp(),
    );
    for i in 0..n {
        m[(i, i)] -= shift;
    }
    Ok(m)
}

/// The eigenvalues of a real square matrix by faer's dense Hessenberg-QR (sequential for the
/// small matrices of rightmost-root searches, parallel for large ones).
fn real_eigenvalues(m: &Mat<f64>) -> Result<Vec<Complex64>, SpectralError> {
    use faer::diag::Diag;
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd::{self, ComputeEigenvectors};

    let size = m.nrows();
    let par = if size >= 512 {
        faer::Par::rayon(0)
    } else {
        faer::Par::Seq
    };
    let mut s_re = Diag::<f64>::zeros(size);
    let mut s_im = Diag::<f64>::zeros(size);
    let mut buffer = MemBuffer::new(evd::evd_scratch::<f64>(
        size,
        ComputeEigenvectors::No,
        ComputeEigenvectors::No,
        par,
        Default::default(),
    ));
    evd::evd_real(
        m.as_ref(),
        s_re.as_mut(),
        s_im.as_mut(),
        None,
        None,
        par,
        MemStack::new(&mut buffer),
        Default::default(),
    )
    .map_err(|_| SpectralError::EigenSolver {
        what: "the collocation matrix".into(),
        size,
    })?;
    Ok(s_re
        .column_vector()
        .iter()
        .zip(s_im.column_vector().iter())
        .map(|(&re, &im)| Complex64::new(re, im))
        .collect())
}

/// The largest collocation-matrix entry handed to the eigensolver (its products must not
/// overflow).
pub const MAX_ENTRY: f64 = 1e150;

/// All `n (N + 1)` eigenvalues of [`generator_matrix`]`(system, nodes)`, in no particular order
/// (complex ones come in conjugate pairs). Only those well inside the resolved range
/// approximate characteristic roots; see the module docs on spurious eigenvalues.
///
/// # Errors
/// Those of [`generator_matrix`], and [`SpectralError::EigenSolver`] if the QR iteration does
/// not converge, or when an entry is not finite or above [`MAX_ENTRY`].
pub fn generator_eigenvalues(
    system: &LinearDelaySystem,
    nodes: usize,
) -> Result<Vec<Complex64>, SpectralError> {
    let m = generator_matrix(system, nodes)?;
    // Entries overflow for extreme systems (e.g. coefficients near f64::MAX), and the
    // eigensolver's own products overflow well before f64::MAX: it must see neither.
    let mut largest = 0.0f64;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            let v = m[(i, j)];
            if !v.is_finite() {
                return Err(SpectralError::NonFinite {
                    what: format!("entry ({i}, {j}) of the collocation matrix (N = {nodes})"),
                    value: v,
                });
            }
            largest = largest.max(v.abs());
        }
    }
    if largest > MAX_ENTRY {
        return Err(SpectralError::NotApplicable {
            method: "spectral collocation".into(),
            reason: format!(
                "the collocation matrix has entries up to {largest:.3e} (above {MAX_ENTRY:.0e}); \
                 rescale time or the coefficients"
            ),
        });
    }
    real_eigenvalues(&m)
}

/// The eigenvalues of a complex square matrix by faer's dense complex Schur (QR) iteration.
fn complex_eigenvalues(m: &Mat<Complex64>) -> Result<Vec<Complex64>, SpectralError> {
    use faer::diag::Diag;
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd::{self, ComputeEigenvectors};

    let size = m.nrows();
    let par = if size >= 512 {
        faer::Par::rayon(0)
    } else {
        faer::Par::Seq
    };
    let mut s = Diag::<Complex64>::zeros(size);
    let mut buffer = MemBuffer::new(evd::evd_scratch::<Complex64>(
        size,
        ComputeEigenvectors::No,
        ComputeEigenvectors::No,
        par,
        Default::default(),
    ));
    evd::evd_cplx(
        m.as_ref(),
        s.as_mut(),
        None,
        None,
        par,
        MemStack::new(&mut buffer),
        Default::default(),
    )
    .map_err(|_| SpectralError::EigenSolver {
        what: "the shifted collocation matrix".into(),
        size,
    })?;
    Ok(s.column_vector().iter().copied().collect())
}

/// The eigenvalues of [`shifted_generator_matrix`]`(system, nodes, shift)` plus `shift`: the
/// approximations of the roots of `det M(s)`, most accurate near `shift`. A zero shift is
/// [`generator_eigenvalues`] (real arithmetic).
///
/// # Errors
/// As [`generator_eigenvalues`].
pub fn shifted_generator_eigenvalues(
    system: &LinearDelaySystem,
    nodes: usize,
    shift: Complex64,
) -> Result<Vec<Complex64>, SpectralError> {
    if shift == Complex64::new(0.0, 0.0) || system.max_delay() == 0.0 {
        return generator_eigenvalues(system, nodes);
    }
    let m = shifted_generator_matrix(system, nodes, shift)?;
    let mut largest = 0.0f64;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            let v = m[(i, j)];
            if !(v.re.is_finite() && v.im.is_finite()) {
                return Err(SpectralError::NonFinite {
                    what: format!(
                        "entry ({i}, {j}) of the shifted collocation matrix (N = {nodes})"
                    ),
                    value: if v.re.is_finite() { v.im } else { v.re },
                });
            }
            largest = largest.max(v.re.abs().max(v.im.abs()));
        }
    }
    if largest > MAX_ENTRY {
        return Err(SpectralError::NotApplicable {
            method: "spectral collocation".into(),
            reason: format!(
                "the shifted collocation matrix has entries up to {largest:.3e} (above \
                 {MAX_ENTRY:.0e}); rescale time or the coefficients"
            ),
        });
    }
    Ok(complex_eigenvalues(&m)?
        .into_iter()
        .map(|z| z + shift)
        .collect())
}

/// The number of Chebyshev intervals that resolves to about `1e-6` every eigenvalue with
/// `|s| tau_max <= rho` (the rule of [`default_nodes`], unclamped): `rho / 2 + 3.5 rho^{1/3} + 2`,
/// rounded up.
pub fn nodes_for(rho: f64) -> f64 {
    nodes_for_radius(rho).ceil()
}

/// Nodes needed to resolve the eigenvalues with `|s| tau_max <= rho` to about `1e-6` relative
/// accuracy (measured, see [`default_nodes`]).
fn nodes_for_radius(rho: f64) -> f64 {
    0.5 * rho + 3.5 * rho.max(0.0).cbrt() + 2.0
}

/// A number of Chebyshev intervals `N` for [`generator_matrix`] that resolves the roots of
/// interest to about `1e-6` (relative to `max(1, |s|)`) before any Newton refinement.
///
/// `region_hint = Some((im_max, re_min))` asks for every root with `|Im s| <= im_max` and
/// `Re s >= re_min`; `None` asks for the rightmost roots only.
///
/// # The rule
/// An eigenvalue `s` is resolved once the eigenfunction `e^{s theta}` is, which depends on
/// `rho = |s| tau_max`: in `x in [-1, 1]` it is `e^{(s tau / 2) x}`, whose Chebyshev
/// coefficients are Bessel functions `I_k(s tau / 2)`; these decay super-geometrically once
/// `k` exceeds `rho / 2` by a transition layer of width `O(rho^{1/3})`. The constants were
/// measured (relative error `<= 1e-6` of the collocation eigenvalue against the Newton-polished
/// root, for every root up to `rho = 390`) on three scalar families: the damped chain of
/// `x' = -x(t - 1)` (`Re s tau` down to `-6`) and the weakly damped chains of
/// `x' = -c x + c x(t - 1)`, `c = 30, 1000`. The smallest sufficient `N` is, e.g., 14 at
/// `rho = 7.9`, 24 at `rho = 25`, 38 at `rho = 50`, 65 at `rho = 100`, 117-118 at `rho = 200`
/// and 213-221 at `rho = 390`, all at or below
///
/// ```text
/// N = ceil(rho / 2 + 3.5 rho^{1/3} + 2),
/// ```
///
/// i.e. an eigenvalue is resolved to `1e-6` up to `rho ~ 2 N - 9 N^{1/3}`, asymptotically two
/// units of `|s| tau_max` per node. The result is clamped to
/// `[MIN_DEFAULT_NODES, MAX_DEFAULT_NODES]` and to `n (N + 1) <= MAX_GENERATOR_ROWS` (the hard
/// cap: with `MAX_DEFAULT_NODES = 400`, roots up to `rho ~ 730` at most).
///
/// - With a hint, `rho = tau_max |re_min + i im_max|` (the farthest corner of the region;
///   `re_min` is taken as at most 0, so that the rightmost roots are always included).
/// - Without, `rho` estimates the modulus of the rightmost roots from two cheap sources (a few
///   `n x n` eigenvalue problems): the delay-free limits `A0 + sum_k A_k` (`tau -> 0`) and `A0`
///   (delayed terms decayed away), whose eigenvalues `lambda` with
///   `Re lambda >= max Re - 1 / tau_max` give `rho >= tau_max |lambda|`; and the first roots of
///   the delay-induced chains, whose modulus grows like `ln(tau ||A_k||)` (for
///   `x' = -b x(t - tau)` the rightmost roots are `W_0(-b tau) / tau` and
///   `|W_0(-z)| <= ln(1 + z) + pi`), `rho >= ln(1 + tau_max sum_k ||A_k||_inf) + pi`.
///   This keeps `N` small: for the 4x4 coupled resonator system of the tests it gives
///   `N = 12` (rightmost root `|s| tau = 6.3`, actual relative error `1.2e-9`).
///
/// The rule is conservative for systems whose delayed gain `tau ||A_k||` is small (the
/// collocation error is proportional to it): the 4x4 system above reaches `3e-6` at `N = 8`
/// and `7e-8` at `N = 10`.
///
/// For an ODE (`tau_max = 0`) the generator is `A0 + sum_k A_k` whatever `N`, and
/// `MIN_DEFAULT_NODES` is returned.
pub fn default_nodes(system: &LinearDelaySystem, region_hint: Option<(f64, f64)>) -> usize {
    let n = system.dim();
    let tau = system.max_delay();
    let cap = (MAX_GENERATOR_ROWS / n)
        .saturating_sub(1)
        .clamp(2, MAX_DEFAULT_NODES);
    if tau == 0.0 {
        return MIN_DEFAULT_NODES.min(cap);
    }
    let rho = match region_hint {
        Some((im_max, re_min)) => {
            let im = if im_max.is_nan() { 0.0 } else { im_max.abs() };
            let re = if re_min.is_nan() {
                0.0
            } else {
                re_min.min(0.0)
            };
            tau * im.hypot(re)
        }
        None => rightmost_radius(system),
    };
    if !rho.is_finite() {
        return cap;
    }
    let wanted = nodes_for_radius(rho).ceil();
    (wanted.max(MIN_DEFAULT_NODES as f64) as usize).min(cap)
}

/// `rho` for the rightmost roots (see [`default_nodes`]).
fn rightmost_radius(system: &LinearDelaySystem) -> f64 {
    let tau = system.max_delay();
    let a0 = system.a0();
    let mut sum: DMatrix<f64> = a0.clone();
    let mut gain = 0.0;
    for term in system.delayed() {
        sum += &term.matrix;
        gain += operator_inf_norm(&term.matrix);
    }
    let mut eigenvalues = a0.clone().complex_eigenvalues().as_slice().to_vec();
    eigenvalues.extend_from_slice(sum.complex_eigenvalues().as_slice());
    let rightmost = eigenvalues
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let modal = eigenvalues
        .iter()
        .filter(|l| l.re >= rightmost - 1.0 / tau)
        .map(|l| tau * l.norm())
        .fold(0.0, f64::max);
    let chain = (tau * gain).ln_1p() + std::f64::consts::PI;
    modal.max(chain)
}

fn operator_inf_norm(m: &DMatrix<f64>) -> f64 {
    m.row_iter()
        .map(|r| r.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lagrange_coefficients_reproduce_polynomials() {
        let nodes = 7;
        let mut l = vec![0.0; nodes + 1];
        for &x in &[-0.93, -0.2, 0.0, 0.41, 0.999, 1.0, -1.0] {
            lagrange_coefficients(x, nodes, &mut l);
            for p in 0..=nodes as i32 {
                let interp: f64 = (0..=nodes).map(|j| l[j] * node(j, nodes).powi(p)).sum();
                assert!((interp - x.powi(p)).abs() < 1e-13, "x^{p} at {x}");
            }
        }
    }

    #[test]
    fn differentiation_rows_are_exact_on_polynomials() {
        // Scalar system with A0 = 0 and a single delay tau = 2, so theta = x - 1.
        let sys = LinearDelaySystem::new(
            DMatrix::zeros(1, 1),
            vec![crate::DelayedTerm {
                tau: 2.0,
                matrix: DMatrix::zeros(1, 1),
            }],
        )
        .unwrap();
        let nodes = 6;
        let m = generator_matrix(&sys, nodes).unwrap();
        for p in 1..=nodes as i32 {
            for i in 1..=nodes {
                let d: f64 = (0..=nodes)
                    .map(|j| m[(i, j)] * node(j, nodes).powi(p))
                    .sum();
                let expected = f64::from(p) * node(i, nodes).powi(p - 1);
                assert!((d - expected).abs() < 1e-11, "d/dx x^{p} at node {i}");
            }
        }
    }
}
