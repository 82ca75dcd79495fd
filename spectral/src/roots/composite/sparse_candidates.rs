//! Candidates for the rightmost roots of a large sparse system, without a dense eigenproblem.
//!
//! 1. *Shifts along the imaginary axis.* At `sigma = i y`, the shift-and-invert Arnoldi method
//!    on the collocation ([`crate::sparse::krylov`]) gives the eigenvalues nearest `sigma`;
//!    the distance `rho` of the farthest one accepted is the radius it covers, and the next
//!    shift is `i (y + rho)`, until `y` passes the bound on the moduli of the roots right of
//!    the search line ([`crate::sparse::perron`]). Round 0 is one shift at 0 with 8 nodes and
//!    40 steps; each later round (a call of `sweep_shifts`) sweeps the axis, first with 8 nodes
//!    and 40 steps, then with 32 nodes and 80 steps, then 64 and 160. Every eigenvalue found is returned as well: the caller
//!    deflates its count by them ([`crate::roots::kernels::detrend`]).
//! 2. *Newton's method on `M(s) v = 0`* from each eigenvalue right of the search line, with
//!    its eigenvector (nonlinear inverse iteration, Ruhe, *Algorithms for the nonlinear
//!    eigenvalue problem*, SIAM J. Numer. Anal. 10 (1973) 674-689): with `u` fixed,
//!    `x = M(s)^{-1} M'(s) v`, `s <- s - (u^H v) / (u^H x)`, `v <- x / (u^H x)`; quadratic
//!    for a simple root, one sparse LU per step.
//! 3. *Verification* by the argument principle on a small disc around the converged value
//!    ([`crate::roots::kernels::argument`]): a count of 1 puts exactly one root within the
//!    radius, which is the reported error bound. No derivatives of `det M` are needed.
//!
//! Whether these candidates are all the roots right of the counted line is decided by the
//! caller's count on the bounding rectangle ([`crate::roots::rightmost()`]), not here.

use num_complex::Complex64;

use crate::characteristic::Characteristic;
use crate::roots::kernels::argument::count_in_disc;
use crate::roots::vocabulary::{Root, Stats};
use crate::sparse::krylov::{eigenvalues_near, ShiftInvertOptions};
use crate::sparse::perron::modulus_bound;
use crate::sparse::SparseDeterminant;

/// Most shifts in one round (a bound on the work of a round).
pub const MAX_SHIFTS_PER_ROUND: usize = 2000;

/// What one round found.
pub(crate) struct Round {
    pub roots: Vec<Root>,
    /// Every eigenvalue of the collocation the shifts found (unverified), folded into the
    /// upper half-plane: the caller deflates its count by them ([`crate::roots::kernels::detrend`]).
    pub eigenvalues: Vec<Complex64>,
    pub shifts: usize,
    pub note: String,
}

/// One round of shifts (module docs, step 1), then Newton and verification (steps 2-3) of the
/// eigenvalues right of `line` (every eigenvalue when `line` is `None`, the first round).
pub(crate) fn sweep_shifts(
    det: &SparseDeterminant,
    round: usize,
    line: Option<f64>,
    stats: &mut Stats,
) -> Round {
    let options = ShiftInvertOptions {
        // Round 0 is one shift at 0, where the roots that matter are the small ones, which few
        // nodes resolve (Newton polishes them anyway). Round 1 sweeps with as few: the
        // collocation of the system shifted to `sigma` resolves the roots within a few
        // `1 / tau` of `sigma` first, and those are the ones each shift takes. Then the sweeps
        // take 32 nodes and 80 steps, and twice that.
        nodes: match round {
            0 | 1 => 8,
            r => 16 << (r - 1).min(3),
        },
        steps: match round {
            0 | 1 => 40,
            r => 40 << (r - 1).min(2),
        },
        // The first sweep keeps Ritz pairs of residual up to 1e-4: they only start Newton and
        // deflate the count (which decides nothing), and at 1e-6 a shift among many close
        // modes keeps so few that the sweep takes 1.2-1.5x more shifts (measured on the
        // coupled modal systems, docs/performance.md).
        tolerance: if round == 1 { 1e-4 } else { 1e-6 },
    };
    let mut eigen: Vec<(Complex64, Vec<Complex64>)> = Vec::new();
    let mut y = 0.0;
    let mut shifts = 0;
    let mut failures = 0;
    // The roots that matter lie right of the line, within the modulus bound there (on the
    // first round, right of 1 left of 0).
    let search = line.unwrap_or(-1.0).min(0.0);
    let top = modulus_bound(det.system(), search);
    let top = if top.is_finite() { top } else { f64::MAX };
    let min_step = 1e-3 * (1.0 + top.min(1e6));
    // Round 0 is one shift at 0: for lightly damped structures the rightmost roots are the
    // low modes, and the caller's count tells whether that sufficed. Later rounds sweep the
    // whole axis up to the bound.
    let max_shifts = if round == 0 { 1 } else { MAX_SHIFTS_PER_ROUND };
    while y <= top && shifts < max_shifts {
        shifts += 1;
        let sigma = Complex64::new(0.0, y);
        match eigenvalues_near(det, sigma, &options) {
            Ok(pairs) => {
                let reach = pairs.iter().map(|p| p.distance).fold(0.0, f64::max);
                for p in pairs {
                    if line.is_none_or(|c| p.value.re >= c - 0.1 * (1.0 + c.abs())) {
                        eigen.push((p.value, p.vector));
                    }
                }
                y += reach.max(min_step);
            }
            Err(crate::error::SpectralError::SparseLu { .. }) => {
                // The shift is a root to working precision: step past it.
                failures += 1;
                y += min_step;
            }
            Err(e) => {
                // Not applicable (no delay) or a failed eigensolver: no candidates from here.
                return Round {
                    roots: Vec::new(),
                    eigenvalues: Vec::new(),
                    shifts,
                    note: format!("shift-invert Arnoldi on the collocation: {e}"),
                };
            }
        }
    }
    stats.krylov_shifts += shifts as u64;
    // Verify from the right; stop once the eigenvalues left are clearly left of the line the
    // caller will count on (the gap below the verified ones), so that only the few roots that
    // matter pay for Newton and a disc count.
    eigen.sort_by(|a, b| b.0.re.total_cmp(&a.0.re));
    // A conjugate pair folds to one point twice: keep one (a double pole where h has a simple
    // zero would cost the count samples, never its result).
    let mut eigenvalues: Vec<Complex64> = Vec::new();
    for (s, _) in &eigen {
        let s = fold(*s);
        if !eigenvalues
            .iter()
            .any(|e| (e - s).norm() <= 1e-6 * (1.0 + s.norm()))
        {
            eigenvalues.push(s);
        }
    }
    let mut roots: Vec<Root> = Vec::new();
    let mut keep = f64::NEG_INFINITY;
    for (s0, v0) in eigen {
        if s0.re < keep {
            break;
        }
        if roots
            .iter()
            .any(|q| (q.value - fold(s0)).norm() <= q.error + 1e-6 * (1.0 + q.value.norm()))
        {
            continue; // the conjugate, or the same root from two shifts
        }
        if let Some(r) = polish_and_verify(det, s0, &v0, stats) {
            if !roots
                .iter()
                .any(|q| (q.value - r.value).norm() <= q.error + r.error)
            {
                roots.push(r);
                keep = stop_line(&roots, line);
            }
        }
    }
    roots.sort_by(|a, b| b.value.re.total_cmp(&a.value.re));
    Round {
        note: format!(
            "shift-invert Arnoldi on the collocation (N = {}, {} steps): {shifts} shifts up to \
             Im s = {top:.4e}{}, {} roots verified right of {keep:.4e}",
            options.nodes,
            options.steps,
            if failures > 0 {
                format!(" ({failures} on roots)")
            } else {
                String::new()
            },
            roots.len()
        ),
        roots,
        eigenvalues,
        shifts,
    }
}

/// Left of this, eigenvalues need no verification: the line the caller will count on
/// ([`crate::roots::rightmost()`]: `c = lo - min(0.1 (1 + |a|), (lo - next) / 2)`, `lo` the
/// largest `re - error`, `next` the largest `re + error` below it), less a margin for the
/// collocation's error. The eigenvalues are verified from the right, so the first two roots
/// verified fix `c`.
pub(crate) fn stop_line(roots: &[Root], _line: Option<f64>) -> f64 {
    let a = roots
        .iter()
        .map(|r| r.value.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let lo = roots
        .iter()
        .map(|r| r.value.re - r.error)
        .fold(f64::NEG_INFINITY, f64::max);
    let next = roots
        .iter()
        .map(|r| r.value.re + r.error)
        .filter(|&hi| hi < lo)
        .fold(f64::NEG_INFINITY, f64::max);
    let mut delta = 0.1 * (1.0 + a.abs());
    if next.is_finite() {
        delta = delta.min(0.5 * (lo - next));
    }
    lo - delta - 1e-6 * (1.0 + a.abs())
}

fn fold(s: Complex64) -> Complex64 {
    if s.im < 0.0 {
        s.conj()
    } else {
        s
    }
}

/// Newton's method on `M(s) v = 0` from `(s, v)` and the disc count (module docs).
pub(crate) fn polish_and_verify(
    det: &SparseDeterminant,
    s0: Complex64,
    v0: &[Complex64],
    stats: &mut Stats,
) -> Option<Root> {
    let (s, last_step) = newton(det, s0, v0, stats)?;
    verify(det, s, last_step, stats)
}

/// Newton's method on `M(s) v = 0` from `(s, v)` (module docs, step 2): the converged value
/// (folded to `Im >= 0`) and the length of its last step, or `None` when it does not converge.
/// Unverified: a point to deflate the count by, or to pass to [`verify`].
pub(crate) fn newton(
    det: &SparseDeterminant,
    s0: Complex64,
    v0: &[Complex64],
    stats: &mut Stats,
) -> Option<(Complex64, f64)> {
    newton_to(det, s0, v0, 0.0, stats)
}

/// As [`newton`], stopping once a step is below `tolerance (1 + |s|)` (0: to convergence, as
/// [`verify`] needs; larger for a point that only deflates the count, whose error after such
/// a step is about its square).
pub(crate) fn newton_to(
    det: &SparseDeterminant,
    s0: Complex64,
    v0: &[Complex64],
    tolerance: f64,
    stats: &mut Stats,
) -> Option<(Complex64, f64)> {
    let system = det.system();
    let n = system.dim();
    let mut v: Vec<Complex64> = if v0.len() == n && v0.iter().any(|z| z.norm() > 0.0) {
        v0.to_vec()
    } else {
        (0..n)
            .map(|i| Complex64::new(1.0, 0.1 * i as f64))
            .collect()
    };
    let u_norm = v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
    let u: Vec<Complex64> = v.iter().map(|z| z / u_norm).collect();
    let dot = |a: &[Complex64], b: &[Complex64]| -> Complex64 {
        a.iter().zip(b).map(|(x, y)| x.conj() * y).sum()
    };
    let mut s = s0;
    let mut values = vec![Complex64::new(0.0, 0.0); system.pattern().nnz()];
    let mut derivative = vec![Complex64::new(0.0, 0.0); system.pattern().nnz()];
    let mut last_step = f64::INFINITY;
    for _ in 0..40 {
        stats.newton_iterations += 1;
        stats.evaluations += 1;
        system.characteristic_values(s, &mut values);
        let f = det.factor_values(&values)?;
        if f.factor.is_singular() {
            last_step = 0.0;
            break;
        }
        system.characteristic_derivative_values(s, &mut derivative);
        let mut x = vec![Complex64::new(0.0, 0.0); n];
        for ((i, j, _), d) in system.pattern().triplets().zip(&derivative) {
            x[i] += d * v[j];
        }
        if !f.factor.solve_in_place(&mut x) {
            return None;
        }
        let denom = dot(&u, &x);
        if denom.norm() == 0.0 || !denom.is_finite() {
            return None;
        }
        let step = dot(&u, &v) / denom;
        s -= step;
        v = x.iter().map(|z| z / denom).collect();
        let previous_step = last_step;
        last_step = step.norm();
        if !s.is_finite() {
            return None;
        }
        // Converged, or stalled at the rounding level (the steps no longer halve once
        // they are below 1e-10 relative: quadratic convergence is over).
        if last_step <= 1e-14 * (1.0 + s.norm())
            || (last_step <= 1e-10 * (1.0 + s.norm()) && last_step > 0.5 * previous_step)
            || last_step <= tolerance * (1.0 + s.norm())
        {
            break;
        }
    }
    if last_step > tolerance.max(1e-8) * (1.0 + s.norm()) {
        return None;
    }
    Some((fold(s), last_step))
}

/// The disc count around a value Newton converged to with the last step `last_step` (module
/// docs, step 3): the verified root with its error bound, or `None`.
pub(crate) fn verify(
    det: &SparseDeterminant,
    s: Complex64,
    last_step: f64,
    stats: &mut Stats,
) -> Option<Root> {
    // The disc: from ten times the last step up, until the count is robust and equals 1.
    let mut radius = (10.0 * last_step).max(1e-10 * (1.0 + s.norm()));
    let mut evaluations = 0u64;
    let mut verified = None;
    for _ in 0..8 {
        if let Some(count) = count_in_disc(det, s, radius, 32, 10.0, &mut evaluations) {
            if count == 1 {
                verified = Some(radius);
            }
            break;
        }
        radius *= 10.0;
        if radius > 1e-3 * (1.0 + s.norm()) {
            break;
        }
    }
    let mut error = match verified {
        Some(r) => r,
        None => {
            stats.evaluations += evaluations;
            return None;
        }
    };
    let mut s = s;
    // A real root found with a tiny imaginary part: with real coefficients the disc centred
    // on the real axis, radius `error + |Im s|`, holds the conjugate too; a count of 1 there
    // proves the root is real (roots off the axis come in pairs).
    if s.im != 0.0 && s.im <= 10.0 * error {
        let axis = Complex64::new(s.re, 0.0);
        if count_in_disc(det, axis, error + s.im, 32, 10.0, &mut evaluations) == Some(1) {
            error += s.im;
            s = axis;
        }
    }
    stats.evaluations += evaluations;
    let residual = det.eval(s).norm();
    Some(Root {
        value: s,
        residual,
        multiplicity: 1,
        error,
    })
}
