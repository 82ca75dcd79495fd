//! Newton's method for roots of quasi-polynomials, with multiplicity.
//!
//! Near a simple root Newton's iteration `s <- s - h(s) / h'(s)` converges quadratically. Near a
//! root of multiplicity `m` it converges only linearly, with ratio `(m - 1) / m` between
//! successive steps (Ostrowski, *Solution of Equations and Systems of Equations*, 1966, ch. 8);
//! the ratio is observed, `m` estimated from it, and the iteration switched to Newton's method
//! on `h^{(m-1)}`, for which the root is simple (equivalent to the modified step
//! `s <- s - m h / h'` to first order, but it converges quadratically and reaches full accuracy
//! instead of the `eps^{1/m}` that iterating on `h` allows). The end point is then verified
//! ([`crate::roots::verify`]): a simple root gets a first-order error bound, a suspected multiple root
//! is either separated into distinct close roots or confirmed as a cluster by the argument
//! principle on a disc whose radius becomes its error bound.
//! A start is accepted only if the iteration converges (relative step below
//! [`NewtonOptions::step_tolerance`]) to a point whose relative residual
//! `|h| / sum_j |p_j| |e^{-s tau_j}|` is below [`NewtonOptions::residual_tolerance`] (a simple
//! root), or to a verified cluster.
//!
//! The iteration sees only the characteristic function ([`crate::Characteristic`]): for a linear
//! system that is the exact expansion of `det M` when it is small enough (cheaper to evaluate),
//! and `det M(s)` by LU otherwise ([`crate::Determinant`]). [`newton_on_matrix`] iterates on
//! `M(s)` directly, with Jacobi's formula `(det M)'/det M = tr(M^{-1} M')` and no multiplicity
//! detection: an independent check. Its residual is `sigma_min(M(s))` relative to the size of the
//! terms of `M(s)`.

use num_complex::Complex64;

use super::verify::{verify_root, MAX_MULTIPLICITY};
use crate::characteristic::Characteristic;
use crate::roots::vocabulary::{Root, Stats};

/// Options of Newton's method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonOptions {
    /// Iteration limit per start.
    pub max_iterations: usize,
    /// Convergence when `|step| <= step_tolerance (1 + |s|)`.
    pub step_tolerance: f64,
    /// Accept a converged point only when its relative residual is at most this.
    pub residual_tolerance: f64,
    /// Largest multiplicity looked for.
    pub max_multiplicity: usize,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            max_iterations: 60,
            step_tolerance: 1e-15,
            residual_tolerance: 1e-8,
            max_multiplicity: 8,
        }
    }
}

/// The outcome of one Newton start.
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonOutcome {
    /// The verified roots the iteration led to ([`crate::roots::verify`]): none when it did not
    /// converge to a root, one usually, several when a suspected multiple root separated into
    /// distinct close roots.
    pub roots: Vec<Root>,
    /// Iterations done.
    pub iterations: u64,
    /// Evaluations of `h` and its derivatives.
    pub evaluations: u64,
}

impl NewtonOutcome {
    /// The first root, when there is one.
    pub fn root(&self) -> Option<Root> {
        self.roots.first().copied()
    }
}

/// Newton's method from `guess` on `q` (see the module docs), its end point verified by
/// [`crate::roots::verify`].
pub fn newton(q: &dyn Characteristic, guess: Complex64, options: &NewtonOptions) -> NewtonOutcome {
    let it = iterate(q, guess, options);
    let Some((s, m)) = it.end else {
        return NewtonOutcome {
            roots: Vec::new(),
            iterations: it.iterations,
            evaluations: it.evaluations,
        };
    };
    let v = verify_root(q, s, m, options.residual_tolerance);
    NewtonOutcome {
        roots: v.roots,
        iterations: it.iterations,
        evaluations: it.evaluations + v.evaluations,
    }
}

/// Newton's method from every guess, as [`newton`] each, but the iterations run in parallel and
/// an end point inside the disc of a cluster already verified from an earlier guess reuses that
/// cluster instead of counting it again (the disc counts are the expensive part at a cluster,
/// which many seeds reach). The order of `guesses` decides which verification is kept, so the
/// result does not depend on the thread count.
pub fn newton_batch(
    q: &dyn Characteristic,
    guesses: &[Complex64],
    options: &NewtonOptions,
) -> Vec<NewtonOutcome> {
    use rayon::prelude::*;
    let ends: Vec<Iteration> = guesses
        .par_iter()
        .map(|&g| iterate(q, g, options))
        .collect();
    let mut clusters: Vec<Root> = Vec::new();
    ends.into_iter()
        .map(|it| {
            let Some((s, m)) = it.end else {
                return NewtonOutcome {
                    roots: Vec::new(),
                    iterations: it.iterations,
                    evaluations: it.evaluations,
                };
            };
            if let Some(c) = clusters
                .iter()
                .find(|c| (c.value - s).norm() <= c.error || (c.value.conj() - s).norm() <= c.error)
            {
                let root = if (c.value - s).norm() <= c.error {
                    *c
                } else {
                    Root {
                        value: c.value.conj(),
                        ..*c
                    }
                };
                return NewtonOutcome {
                    roots: vec![root],
                    iterations: it.iterations,
                    evaluations: it.evaluations,
                };
            }
            let v = verify_root(q, s, m, options.residual_tolerance);
            clusters.extend(v.roots.iter().filter(|r| r.multiplicity > 1).copied());
            NewtonOutcome {
                roots: v.roots,
                iterations: it.iterations,
                evaluations: it.evaluations + v.evaluations,
            }
        })
        .collect()
}

/// Where an iteration ended: the point and the multiplicity estimate (`None` when it did not
/// converge), and the work done.
struct Iteration {
    end: Option<(Complex64, usize)>,
    iterations: u64,
    evaluations: u64,
}

/// The iteration of [`newton`], without the verification of its end point.
fn iterate(q: &dyn Characteristic, guess: Complex64, options: &NewtonOptions) -> Iteration {
    let mut evaluations = 0u64;
    let mut iterations = 0u64;
    let mut s = guess;
    let mut m = 1usize;
    let mut d = [Complex64::new(0.0, 0.0); 17];
    let max_m = options.max_multiplicity.clamp(1, MAX_MULTIPLICITY);
    let mut ratios: Vec<f64> = Vec::new();
    let mut prev_step: Option<f64> = None;
    let mut converged = false;
    for _ in 0..options.max_iterations {
        iterations += 1;
        evaluations += 1;
        q.derivatives(s, m, &mut d);
        let (g, dg) = (d[m - 1], d[m]);
        if g == Complex64::new(0.0, 0.0) {
            converged = true;
            break;
        }
        if dg == Complex64::new(0.0, 0.0) || !dg.is_finite() || !g.is_finite() {
            break;
        }
        let step = g / dg;
        s -= step;
        if !s.is_finite() {
            break;
        }
        let size = step.norm();
        if size <= options.step_tolerance * (1.0 + s.norm()) {
            converged = true;
            break;
        }
        // At a cluster the steps stall at the noise level of the derivative: stop there (the
        // end point is verified below, not trusted).
        if size < 1e-9 * (1.0 + s.norm()) && prev_step.is_some_and(|p| size >= 0.5 * p) {
            converged = true;
            break;
        }
        // Linear convergence with a steady ratio (k - 1) / k reveals a multiple root (or, while
        // iterating on h^{(m-1)}, k - 1 more multiplicity than estimated).
        if let Some(p) = prev_step {
            if p > 0.0 && size < 1e-2 * (1.0 + s.norm()) {
                ratios.push(size / p);
                let n = ratios.len();
                if m < max_m && n >= 3 {
                    let r = &ratios[n - 3..];
                    let mean = (r[0] + r[1] + r[2]) / 3.0;
                    let steady = r.iter().all(|&x| (x - mean).abs() < 0.05);
                    if steady && mean > 0.4 && mean < 0.95 {
                        let est = (1.0 / (1.0 - mean)).round() as usize;
                        if est >= 2 {
                            m = est.min(max_m);
                            ratios.clear();
                            prev_step = None;
                            continue;
                        }
                    }
                }
            }
        }
        prev_step = Some(size);
    }
    // A multiple root whose iteration stalled just above its tolerance is still verified.
    let nearly = m > 1 && prev_step.is_some_and(|p| p < 1e-3 * (1.0 + s.norm()));
    if !converged && !nearly {
        return Iteration {
            end: None,
            iterations,
            evaluations,
        };
    }
    // Snap roots real to rounding level onto the real axis.
    if s.im != 0.0 && s.im.abs() <= 1e-13 * (1.0 + s.norm()) {
        let sr = Complex64::new(s.re, 0.0);
        if q.eval(sr).norm() <= q.eval(s).norm() * (1.0 + 1e-6) {
            s = sr;
        }
        evaluations += 2;
    }
    Iteration {
        end: Some((s, m)),
        iterations,
        evaluations,
    }
}

/// Newton's method on the characteristic matrix, `s <- s - 1 / tr(M(s)^{-1} M'(s))` (Jacobi's
/// formula for `det M / (det M)'`), from `guess`; quadratically convergent at a simple root.
///
/// The root's residual is `sigma_min(M(s))` relative to the size of the terms of `M(s)`,
/// `|s| sqrt(n) + ||A0||_F + sum_k ||A_k||_F |e^{-s tau_k}|` (zero at an exact root); a start is
/// accepted when the step falls below [`NewtonOptions::step_tolerance`] and the residual below
/// [`NewtonOptions::residual_tolerance`]. Multiplicity is not estimated here (reported as 1):
/// use [`newton`] on the expansion for multiple roots.
pub fn newton_on_matrix(
    system: &crate::LinearDelaySystem,
    guess: Complex64,
    options: &NewtonOptions,
) -> NewtonOutcome {
    let mut s = guess;
    let mut iterations = 0u64;
    let mut converged = false;
    for _ in 0..options.max_iterations {
        iterations += 1;
        let lu = system.characteristic_matrix(s).lu();
        let Some(x) = lu.solve(&system.characteristic_matrix_derivative(s)) else {
            converged = true; // M(s) exactly singular: s is a root
            break;
        };
        let trace = x.trace();
        if trace == Complex64::new(0.0, 0.0) || !trace.is_finite() {
            break;
        }
        let step = trace.inv();
        s -= step;
        if !s.is_finite() {
            break;
        }
        if step.norm() <= options.step_tolerance * (1.0 + s.norm()) {
            converged = true;
            break;
        }
    }
    let singular_values = system
        .characteristic_matrix(s)
        .svd(false, false)
        .singular_values;
    let smallest = singular_values
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    // The size of the terms of M(s) = sI - A0 - sum A_k e^{-s tau_k}, in Frobenius norm.
    let scale = s.norm() * (system.dim() as f64).sqrt()
        + system.a0().norm()
        + system
            .delayed()
            .iter()
            .map(|t| t.matrix.norm() * (-s.re * t.tau).exp())
            .sum::<f64>();
    let residual = smallest / scale.max(f64::MIN_POSITIVE);
    // The error bound to first order: sigma_min(M) / sigma_min(d/ds M) is not available
    // cheaply; |1 / tr(M^{-1} M')| (the last Newton step) bounds the distance to the root to
    // first order, with a rounding floor for the evaluation of M.
    let last_step = system
        .characteristic_matrix(s)
        .lu()
        .solve(&system.characteristic_matrix_derivative(s))
        .map(|x| x.trace())
        .filter(|t| *t != Complex64::new(0.0, 0.0) && t.is_finite())
        .map_or(0.0, |t| t.inv().norm());
    let floor = 16.0 * f64::EPSILON * (system.dim() as f64) * (1.0 + s.norm());
    let root = (converged && residual <= options.residual_tolerance).then_some(Root {
        value: s,
        residual,
        multiplicity: 1,
        error: 2.0 * last_step + floor,
    });
    NewtonOutcome {
        roots: root.into_iter().collect(),
        iterations,
        evaluations: iterations + 2,
    }
}

/// Newton from each guess; returns the roots (not deduplicated) and the work done.
pub(crate) fn polish_all(
    q: &dyn Characteristic,
    guesses: &[Complex64],
    options: &NewtonOptions,
) -> (Vec<(Complex64, Root)>, Stats) {
    let mut stats = Stats::default();
    let mut out = Vec::with_capacity(guesses.len());
    for (&g, o) in guesses.iter().zip(newton_batch(q, guesses, options)) {
        stats.evaluations += o.evaluations;
        stats.newton_iterations += o.iterations;
        out.extend(o.roots.into_iter().map(|r| (g, r)));
    }
    (out, stats)
}
