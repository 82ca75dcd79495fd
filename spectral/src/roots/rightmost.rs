//! Certified rightmost roots (spectral abscissa) of retarded problems.
//!
//! # The bound
//! For a retarded quasi-polynomial, normalise by the leading coefficient `a` of the principal
//! term and by `e^{-s tau_0}`: a root `s` with `Re s >= c` satisfies
//! `|s|^n <= sum_{i<n} b_i(c) |s|^i`, `b_i(c) = |c_{0,i} / a| + sum_{j>=1} |c_{j,i} / a|
//! e^{-c (tau_j - tau_0)}`, hence `|s| <= R(c)`, the positive root of
//! `r^n = sum_i b_i(c) r^i` (Cauchy's bound). For a linear system also
//! `|s| <= ||A0|| + sum_k ||A_k|| e^{-c tau_k}` (from `s v = (A0 + sum_k A_k e^{-s tau_k}) v`);
//! the smaller of the two is used. So every root with `Re s >= c` and `Im s >= 0` lies in the
//! rectangle `[c, R] x [0, R]` (conjugates give the rest).
//!
//! # The algorithm
//! 1. Candidates: Newton from the guesses (when given, e.g. the previous point of a sweep), else
//!    from the eigenvalues of a small Chebyshev collocation (`N = 6` by default), polished to
//!    full accuracy.
//! 2. `c` is put below the rightmost candidate, at half the gap to the next real part (at most
//!    `0.1 (1 + |a|)` below it), so the left edge stays away from known roots.
//! 3. The roots in `[c, R] x [0, R]` are counted by the argument principle. If the count equals
//!    the candidates there (with multiplicity), the rightmost candidate is certified: no other root
//!    has a larger real part. Otherwise more candidates are sought (collocation with `N` doubled,
//!    up to [`RightmostOptions::max_nodes`], then QPmR on the rectangle if its grid fits the
//!    budget), and the count repeated.
//!
//! `stable` is `Some(true)` when certified with abscissa `< 0`, `Some(false)` when certified
//! with abscissa `>= 0`, and `None` (unknown) when not certified.

use std::time::Instant;

use num_complex::Complex64;

use super::newton::{polish_all, NewtonOptions};
use super::{
    count_roots, dedup_roots, ArgumentOptions, Problem, Qpmr, Region, Root, RootFinder, Stats,
};
use crate::collocation::generator_eigenvalues;
use crate::error::SpectralError;
use crate::quasi_polynomial::{DelayType, QuasiPolynomial};

/// Options of [`rightmost`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RightmostOptions {
    /// Collocation intervals for the first candidates.
    pub nodes: usize,
    /// Largest collocation tried before falling back to QPmR.
    pub max_nodes: usize,
    /// Newton options.
    pub newton: NewtonOptions,
    /// Argument-principle options.
    pub argument: ArgumentOptions,
}

impl Default for RightmostOptions {
    fn default() -> Self {
        Self {
            nodes: 6,
            max_nodes: 96,
            newton: NewtonOptions::default(),
            argument: ArgumentOptions::default(),
        }
    }
}

/// The rightmost root and its certificate.
#[derive(Debug, Clone, PartialEq)]
pub struct Rightmost {
    /// The spectral abscissa: the largest real part of a root.
    pub abscissa: f64,
    /// A root with that real part (`Im >= 0`).
    pub rightmost: Root,
    /// True when the argument-principle count over `certification_region` equals the roots
    /// found there.
    pub certified: bool,
    /// `Some(abscissa < 0)` when certified, `None` otherwise (see the module docs).
    pub stable: Option<bool>,
    /// The rectangle `[c, R] x [0, R]` counted (edges possibly moved off roots).
    pub certification_region: Region,
    /// Its argument-principle count.
    pub count: Option<usize>,
    /// The roots found in it, rightmost first.
    pub roots: Vec<Root>,
    /// Every root located on the way (folded to `Im >= 0`), in or out of the rectangle: the
    /// starting guesses to pass to [`rightmost_with_guesses`] at the next point of a sweep.
    pub located: Vec<Root>,
    /// Work done.
    pub stats: Stats,
    /// Notes.
    pub notes: Vec<String>,
}

/// Certified rightmost root of a retarded problem (see the module docs).
///
/// # Errors
/// [`SpectralError::NotApplicable`] for neutral or advanced problems, or when the problem has
/// no roots (degree 0).
pub fn rightmost(
    problem: &Problem,
    options: &RightmostOptions,
) -> Result<Rightmost, SpectralError> {
    rightmost_with_guesses(problem, &[], options)
}

/// The bound `R(c)` of the module docs.
pub fn root_modulus_bound(problem: &Problem, c: f64) -> f64 {
    let q = problem.quasi_polynomial();
    let mut r = cauchy_bound(q, c);
    if let Some(sys) = problem.system() {
        let (n0, nk) = sys.matrix_norms();
        let b = n0
            + nk.iter()
                .zip(sys.delayed())
                .map(|(n, t)| n * (-c * t.tau).exp())
                .sum::<f64>();
        r = r.min(b);
    }
    r
}

fn cauchy_bound(q: &QuasiPolynomial, c: f64) -> f64 {
    let n = q.degree();
    let lead = q.coefficients()[0][n].abs();
    let tau0 = q.delays()[0];
    let mut b = vec![0.0; n];
    for (&tau, row) in q.delays().iter().zip(q.coefficients()) {
        let w = (-c * (tau - tau0)).exp();
        for (i, &ci) in row.iter().enumerate().take(n) {
            b[i] += ci.abs() / lead * w;
        }
    }
    let f = |r: f64| {
        let mut acc = 1.0;
        for &bi in b.iter().rev() {
            acc = acc * r - bi;
        }
        // acc = r^n - sum b_i r^i
        acc
    };
    let mut hi = 1.0 + b.iter().cloned().fold(0.0, f64::max);
    let sum: f64 = b.iter().sum();
    hi = hi.min(sum.max(1.0));
    if f(hi) < 0.0 {
        hi = 1.0 + b.iter().cloned().fold(0.0, f64::max);
    }
    let mut lo = 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) >= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// As [`rightmost`], starting Newton from `guesses` first; the collocation is used only if the
/// guesses do not certify. In a parameter sweep, pass the [`Rightmost::located`] roots of the
/// previous point, so that the next rectangle's count is matched without an eigenvalue problem
/// when the parameters moved little.
///
/// # Errors
/// As [`rightmost`].
pub fn rightmost_with_guesses(
    problem: &Problem,
    guesses: &[Complex64],
    options: &RightmostOptions,
) -> Result<Rightmost, SpectralError> {
    let start = Instant::now();
    let q = problem.quasi_polynomial();
    if problem.delay_type() != DelayType::Retarded {
        return Err(SpectralError::NotApplicable {
            method: "rightmost".into(),
            reason: format!(
                "the problem is {}: the certified abscissa needs a retarded problem (a neutral \
                 one has root chains approaching Re s = c_D, see roots::chain_bound)",
                problem.delay_type()
            ),
        });
    }
    if q.degree() == 0 {
        return Err(SpectralError::NotApplicable {
            method: "rightmost".into(),
            reason: "a degree-0 retarded quasi-polynomial has no roots".into(),
        });
    }
    let mut stats = Stats::default();
    let mut notes = Vec::new();
    let mut candidates: Vec<Root> = Vec::new();
    if !guesses.is_empty() {
        let (p, s) = polish_all(q, guesses, &options.newton);
        stats.absorb(&s);
        candidates = dedup_roots(p.into_iter().map(|(_, r)| fold(r)).collect());
    }
    let mut more = MoreCandidates {
        next_nodes: options.nodes.max(2),
        used_qpmr: false,
    };
    let mut last_rect: Option<Region> = None;
    loop {
        if candidates.is_empty() {
            if !more.add(
                problem,
                options,
                last_rect,
                &mut candidates,
                &mut stats,
                &mut notes,
            )? {
                return Err(SpectralError::NotApplicable {
                    method: "rightmost".into(),
                    reason: "no root could be located (no guess converged, no candidates left)"
                        .into(),
                });
            }
            continue;
        }
        // Choose c below the rightmost candidate, away from the next real part.
        let a_max = candidates[0].value.re;
        let tol = 1e-9 * (1.0 + a_max.abs());
        let next = candidates
            .iter()
            .map(|r| r.value.re)
            .find(|&re| re < a_max - tol);
        let mut delta = 0.1 * (1.0 + a_max.abs());
        if let Some(nr) = next {
            delta = delta.min(0.5 * (a_max - nr));
        }
        let c = a_max - delta;
        let bound = root_modulus_bound(problem, c);
        let top = bound * (1.0 + 1e-6) + 1e-6;
        let rect = Region {
            re_min: c,
            re_max: top.max(a_max + delta),
            im_min: 0.0,
            im_max: top.max(delta),
        };
        let (count, counted_region) = match count_roots(q, &rect, &options.argument) {
            Ok(rc) => {
                stats.evaluations += rc.evaluations;
                notes.extend(rc.notes);
                (Some(rc.count), rc.region)
            }
            Err(e) => {
                notes.push(format!("argument principle failed on {rect}: {e}"));
                (None, rect)
            }
        };
        let tol_in = 1e-12 * (1.0 + counted_region.size());
        let inside: Vec<Root> = candidates
            .iter()
            .copied()
            .filter(|r| counted_region.contains_with_tolerance(r.value, tol_in))
            .collect();
        let found: usize = inside.iter().map(|r| r.multiplicity).sum();
        let certified = count == Some(found);
        let missing = count.is_none_or(|n| n > found);
        last_rect = Some(rect);
        let done = certified
            || !missing
            || !more.add(
                problem,
                options,
                last_rect,
                &mut candidates,
                &mut stats,
                &mut notes,
            )?;
        if done {
            if !certified {
                notes.push(format!(
                    "not certified: count {count:?} in {counted_region}, {found} roots found there"
                ));
            }
            let top_root = candidates[0];
            stats.wall_time_s = start.elapsed().as_secs_f64();
            return Ok(Rightmost {
                abscissa: top_root.value.re,
                rightmost: top_root,
                certified,
                stable: certified.then_some(top_root.value.re < 0.0),
                certification_region: counted_region,
                count,
                roots: inside,
                located: candidates,
                stats,
                notes,
            });
        }
        notes.push(format!(
            "count {count:?} in {counted_region} but {found} roots found: looked for more"
        ));
    }
}

struct MoreCandidates {
    next_nodes: usize,
    used_qpmr: bool,
}

impl MoreCandidates {
    /// Adds candidates from the next source; false when every source is used up.
    fn add(
        &mut self,
        problem: &Problem,
        options: &RightmostOptions,
        rect: Option<Region>,
        candidates: &mut Vec<Root>,
        stats: &mut Stats,
        notes: &mut Vec<String>,
    ) -> Result<bool, SpectralError> {
        let q = problem.quasi_polynomial();
        if let Some(sys) = problem.system() {
            if self.next_nodes <= options.max_nodes {
                let nodes = self.next_nodes;
                self.next_nodes *= 2;
                let eig = generator_eigenvalues(sys, nodes)?;
                stats.eigenproblem_size = stats.eigenproblem_size.max(sys.dim() * (nodes + 1));
                let starts: Vec<Complex64> = eig.into_iter().filter(|e| e.im >= -1e-9).collect();
                let (p, s) = polish_all(q, &starts, &options.newton);
                stats.absorb(&s);
                notes.push(format!(
                    "collocation N = {nodes}: {} starts, {} converged",
                    starts.len(),
                    p.len()
                ));
                candidates.extend(p.into_iter().map(|(_, r)| fold(r)));
                *candidates = dedup_roots(std::mem::take(candidates));
                return Ok(true);
            }
        }
        if let (Some(rect), false) = (rect, self.used_qpmr) {
            self.used_qpmr = true;
            match Qpmr::default().find(problem, &rect) {
                Ok(r) => {
                    stats.absorb(&r.stats);
                    notes.push(format!("qpmr on {rect}: {} roots", r.roots.len()));
                    candidates.extend(r.roots.into_iter().map(fold));
                    *candidates = dedup_roots(std::mem::take(candidates));
                }
                Err(e) => notes.push(format!("qpmr fallback failed: {e}")),
            }
            return Ok(true);
        }
        Ok(false)
    }
}

fn fold(r: Root) -> Root {
    Root {
        value: if r.value.im < 0.0 {
            r.value.conj()
        } else {
            r.value
        },
        ..r
    }
}
