//! Newton's method for roots of quasi-polynomials, with multiplicity.
//!
//! Near a simple root Newton's iteration `s <- s - h(s) / h'(s)` converges quadratically. Near a
//! root of multiplicity `m` it converges only linearly, with ratio `(m - 1) / m` between
//! successive steps (Ostrowski, *Solution of Equations and Systems of Equations*, 1966, ch. 8);
//! the ratio is observed, `m` estimated from it, and the iteration switched to Newton's method
//! on `h^{(m-1)}`, for which the root is simple (equivalent to the modified step
//! `s <- s - m h / h'` to first order, but it converges quadratically and reaches full accuracy
//! instead of the `eps^{1/m}` that iterating on `h` allows). The end point is then verified
//! ([`super::verify`]): a simple root gets a first-order error bound, a suspected multiple root
//! is either separated into distinct close roots or confirmed as a cluster by the argument
//! principle on a disc whose radius becomes its error bound.
//! A start is accepted only if the iteration converges (relative step below
//! [`NewtonOptions::step_tolerance`]) to a point whose relative residual
//! `|h| / sum_j |p_j| |e^{-s tau_j}|` is below [`NewtonOptions::residual_tolerance`] (a simple
//! root), or to a verified cluster.
//!
//! For a linear system the finders iterate on `h`, the exact expansion of `det M` (see
//! [`crate::LinearDelaySystem::characteristic_quasi_polynomial`]), which is cheaper for the small
//! systems of interest and has the same roots. [`newton_on_matrix`] iterates on `M(s)` itself
//! instead, with Jacobi's formula `(det M)'/det M = tr(M^{-1} M')`, one LU decomposition per
//! step and no expansion: an independent check of the expansion, and the way to refine roots of
//! systems too large to expand. Its residual is `sigma_min(M(s))` relative to the size of the
//! terms of `M(s)`.

use std::time::Instant;

use num_complex::Complex64;

use super::verify::{verify_root, MAX_MULTIPLICITY};
use super::{
    assemble, check_problem, ArgumentOptions, Problem, Region, Root, RootFinder, RootsResult, Stats,
};
use crate::characteristic::Characteristic;
use crate::error::SpectralError;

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
    /// The verified roots the iteration led to ([`super::verify`]): none when it did not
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
/// [`super::verify`].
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

/// Newton's method as a finder: from the user's guesses and/or from the roots of another finder
/// (the seed finder), each start polished, the converged ones in the region kept, counted by the
/// argument principle.
///
/// With no guesses and no seed finder, the seeds are the eigenvalues of a small collocation
/// (spectral finder with at most 20 nodes, no certification loop) when the problem has a
/// system, otherwise a QPmR pass on a grid twice as coarse as the default; if those do not
/// certify, the roots of [`super::AutoFinder`] are added as seeds.
#[derive(Default)]
pub struct NewtonFinder {
    /// Starting points.
    pub guesses: Vec<Complex64>,
    /// A finder whose roots are refined (and used as starting points).
    pub seed_finder: Option<Box<dyn RootFinder>>,
    /// Newton options.
    pub options: NewtonOptions,
    /// Argument-principle options.
    pub argument: ArgumentOptions,
}

impl std::fmt::Debug for NewtonFinder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NewtonFinder")
            .field("guesses", &self.guesses)
            .field(
                "seed_finder",
                &self.seed_finder.as_ref().map(|s| s.name().to_string()),
            )
            .field("options", &self.options)
            .finish()
    }
}

impl NewtonFinder {
    /// A Newton finder from the given starting points only.
    pub fn from_guesses(guesses: Vec<Complex64>) -> Self {
        Self {
            guesses,
            ..Self::default()
        }
    }

    /// A wrapper refining the roots of `inner`.
    pub fn refining(inner: Box<dyn RootFinder>) -> Self {
        Self {
            seed_finder: Some(inner),
            ..Self::default()
        }
    }
}

impl RootFinder for NewtonFinder {
    fn name(&self) -> &str {
        "newton"
    }

    fn find(&self, problem: &Problem, region: &Region) -> Result<RootsResult, SpectralError> {
        region.validate()?;
        check_problem(problem, "newton")?;
        let start = Instant::now();
        let q = problem.characteristic();
        let mut stats = Stats::default();
        let mut notes = Vec::new();
        let mut seeds: Vec<Complex64> = self.guesses.clone();
        if let Some(inner) = &self.seed_finder {
            let r = inner.find(problem, region)?;
            stats.absorb(&r.stats);
            notes.push(format!(
                "seeds: {} roots from {}",
                r.roots.len(),
                inner.name()
            ));
            seeds.extend(r.roots.iter().map(|r| r.value));
        } else if self.guesses.is_empty() {
            let r = if problem.system().is_some() {
                let mut sf = super::SpectralFinder::default();
                sf.options.certify_retries = 0;
                if let Some(sys) = problem.system() {
                    sf.options.nodes = Some(
                        crate::collocation::default_nodes(sys, Some(region.collocation_hint()))
                            .min(20),
                    );
                }
                sf.find(problem, region)?
            } else {
                let mut qf = super::Qpmr::default();
                qf.options.grid_step = Some(2.0 * super::qpmr::default_grid_step(q, region));
                qf.options.max_refinements = 0;
                qf.find(problem, region)?
            };
            stats.absorb(&r.stats);
            notes.push(format!(
                "seeds: {} roots from a coarse {}",
                r.roots.len(),
                r.method
            ));
            seeds.extend(r.roots.iter().map(|r| r.value));
        }
        let (polished, s) = polish_all(q, &seeds, &self.options);
        stats.absorb(&s);
        let dropped = seeds.len().saturating_sub(polished.len());
        if dropped > 0 {
            notes.push(format!("{dropped} starts did not converge"));
        }
        let mut roots: Vec<Root> = polished.into_iter().map(|(_, r)| r).collect();
        let mut a = assemble(q, region, roots.clone(), &self.argument);
        if !a.certified && self.guesses.is_empty() && self.seed_finder.is_none() {
            // The coarse seeds missed roots: take the seeds of the full automatic finder.
            let r = super::AutoFinder.find(problem, region)?;
            stats.absorb(&r.stats);
            notes.push(format!(
                "coarse seeds not certified; added {} seeds from auto",
                r.roots.len()
            ));
            let more: Vec<Complex64> = r.roots.iter().map(|r| r.value).collect();
            let (p, s) = polish_all(q, &more, &self.options);
            stats.absorb(&s);
            roots.extend(p.into_iter().map(|(_, r)| r));
            a = assemble(q, region, roots, &self.argument);
        }
        stats.evaluations += a.evaluations;
        let stop_reason = a.stop_reason();
        notes.extend(a.notes);
        stats.wall_time_s = start.elapsed().as_secs_f64();
        Ok(RootsResult {
            method: "newton".into(),
            region: *region,
            counted_region: a.counted_region,
            stop_reason,
            roots: a.roots,
            count: a.count,
            certified: a.certified,
            stats,
            notes,
            chain_bound: q.chain_bound().filter(|_| q.degree() > 0).map(|c| c.0),
        })
    }
}
