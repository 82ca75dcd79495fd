//! Certified rightmost roots (spectral abscissa) of retarded and neutral problems.
//!
//! # The bound
//! Normalise by the leading coefficient `a` of the principal term and by `e^{-s tau_0}`. A root
//! `s` with `Re s >= c` satisfies `d(c) |s|^n <= sum_{i<n} b_i(c) |s|^i`, with
//! `b_i(c) = sum_j |c_{j,i} / a| e^{-c (tau_j - tau_0)}` and `d(c) = 1 - sum_{j>=1} |a_j / a|
//! e^{-c (tau_j - tau_0)}` (`a_j` the coefficients of `s^n` in the delayed terms: none for a
//! retarded problem, so `d = 1`; for a neutral one `d(c) > 0` exactly when `c` exceeds the chain
//! bound [`crate::roots::chain_bound`]). Hence `|s| <= R(c)`, the positive root of
//! `d r^n = sum_i b_i r^i` (Cauchy's bound). For a linear system also
//! `|s| <= ||A0|| + sum_k ||A_k|| e^{-c tau_k}` (from `s v = (A0 + sum_k A_k e^{-s tau_k}) v`);
//! the smaller of the two is used. So every root with `Re s >= c` lies in the rectangle
//! `[c, R] x [-R, R]`. For a linear system the numerical ranges also bound the real and the
//! imaginary part apart: `Re s <= mu(A0) + sum_k ||A_k||_2 e^{-c tau_k}` and
//! `|Im s| <= ||(A0 - A0^T)/2||_2 + sum_k ||A_k||_2 e^{-c tau_k}` (`mu` the logarithmic
//! 2-norm; [`crate::linear_system::NumericalRange`]), and the rectangle is
//! `[c, min(R, x)] x [-min(R, y), min(R, y)]`: for dense systems whose matrices are not
//! dominated by a few large entries, a box a third as long as `R` on each side.
//!
//! # The algorithm
//! 1. Candidates: Newton from the guesses (when given, e.g. the previous point of a sweep), else
//!    from the eigenvalues of a small Chebyshev collocation (`N = 6` by default), or from QPmR
//!    ([`CandidateSource`]); every candidate is verified, with an error bound
//!    ([`crate::roots::verify`]).
//! 2. `c` is put left of the rightmost candidate by more than its error bound, in the gap to the
//!    next candidate (at most `0.1 (1 + |a|)` below it), and never inside another candidate's
//!    error disc; for a neutral problem never left of the chain bound plus a margin.
//! 3. The roots in `[c, R] x [-R, R]` are counted by the argument principle along the upper
//!    half of the boundary ([`crate::roots::argument::count_roots_symmetric`]). If the count equals the
//!    candidates there (with multiplicity, conjugates included), no other root lies right of
//!    `c`: the result is certified. Otherwise more candidates are sought (collocation with `N`
//!    doubled, up to [`RightmostOptions::max_nodes`], then QPmR on the rectangle if its grid fits
//!    the budget), and the count repeated.
//!
//! A large sparse system ([`Problem::from_sparse_system`]) takes its candidates from
//! shift-and-invert Arnoldi ([`crate::roots::composite::sparse_candidates`]) and counts
//! `det M(s) e^{-phi(s)} / p(s)` instead of `det M(s)`, `p` with the Krylov eigenvalues as zeros
//! (the same count once those inside are added back: [`crate::roots::kernels::detrend`]).
//! When its sparsity pattern falls into several connected components, each is certified on its
//! own and the results combined ([`crate::roots::composite::components`]; exact, the
//! determinant being the product of the components').
//!
//! # The abscissa and its error
//! The certified roots right of `c` have real parts in `[re_i - e_i, re_i + e_i]` (`e_i` their
//! error bounds), so the abscissa lies in `[max_i (re_i - e_i), max_i (re_i + e_i)]`; it is
//! reported as the largest `re_i` with [`Rightmost::abscissa_error`] the larger distance to the
//! ends.
//!
//! # Neutral problems
//! [`Rightmost::abscissa`] is the **nominal** spectral abscissa (the delays as given): the
//! larger of the nominal chain bound `c_N` ([`crate::roots::chain_bound`]) and the rightmost
//! root right of the counted line `c = c_N + delta`. Right of `c_N` the roots are finitely
//! many, and their moduli are bounded by `R(c)` with `d(c)` a lower bound on the difference
//! operator there (for commensurate delays from its polynomial on a circle:
//! [`crate::characteristic::neutral`]). When no root lies right of `c`, the abscissa is `c_N`
//! with the error `delta`, and `delta` is cut by 4 and the count repeated (Newton started on
//! the chains' asymptotic roots) until a root turns up, the error is below `1e-6 (1 + |c_N|)`,
//! or the rectangle grows too tall; so a root close to the chain bound is the abscissa, never
//! "none right of the bound". An inexact chain bound (some delays commensurate, others not)
//! is only an upper end: the lower end then comes from verified roots left of the line, and
//! without one the result is not certified. [`Rightmost::strong`] holds the **strong**
//! abscissa `max(c_S, abscissa)` (`c_S` the torus bound, [`crate::roots::torus_chain_bound`]),
//! the supremum over small changes of the delays, and its own verdict.
//!
//! # The verdict
//! [`verdict`] decides `stable` (exponential stability): `Some(false)` when `s = 0` is an exact
//! root ([`crate::roots::exact_zero::exact_zero_root`]), when a verified root has `Re s` above 0 by more than
//! its error bound, or when an exact chain bound is `>= 0`; `Some(true)` only when certified and
//! the abscissa plus its error is below 0; `None` (undecided) otherwise, in particular whenever
//! the abscissa lies within its error bound of 0.

use std::time::Instant;

use num_complex::Complex64;

use crate::characteristic::{Characteristic, CommensurateDifference};
use crate::collocation::generator_eigenvalues;
use crate::error::SpectralError;
use crate::quasi_polynomial::DelayType;
use crate::roots::composite::block_candidates::block_round;
use crate::roots::composite::sparse_candidates::{polish_and_verify, sweep_shifts};
use crate::roots::finder::RootFinder;
use crate::roots::finders::qpmr::Qpmr;
use crate::roots::kernels::argument::count_roots_symmetric;
use crate::roots::kernels::certify::dedup_roots;
use crate::roots::kernels::detrend::Detrended;
use crate::roots::kernels::newton::polish_all;
use crate::roots::problem::Problem;
use crate::roots::vocabulary::{Region, Root, Stats};

pub use super::certificate::{
    verdict, CandidateSource, Rightmost, RightmostOptions, StrongAbscissa,
};

/// Relative width below which a neutral abscissa that is the chain bound is not tightened
/// further ([`rightmost_with_guesses`]).
const NEUTRAL_TOLERANCE: f64 = 1e-6;

/// Largest `R(c) tau_max` of a rectangle counted to tighten a neutral abscissa.
const NEUTRAL_MAX_TURNS: f64 = 1e4;

/// Most Newton starts on the chains per tightening of a neutral abscissa.
const NEUTRAL_MAX_STARTS: usize = 20_000;

/// Evaluations of `h` spent at most on tightening a neutral abscissa.
const NEUTRAL_REFINE_EVALUATIONS: u64 = 2_000_000;

/// Certified rightmost root of a retarded or neutral problem (see the module docs).
///
/// # Errors
/// [`SpectralError::NotApplicable`] for advanced problems, or when the problem has no roots
/// (degree 0).
pub fn rightmost(
    problem: &Problem,
    options: &RightmostOptions,
) -> Result<Rightmost, SpectralError> {
    rightmost_with_guesses(problem, &[], options)
}

/// The bound `R(c)` of the module docs (`+inf` when `d(c) <= 0`, i.e. `c` is not right of a
/// neutral problem's chain bound).
pub fn root_modulus_bound(problem: &Problem, c: f64) -> f64 {
    let q = problem.characteristic();
    let mut r = q.modulus_bound(c);
    // Commensurate neutral delays: |D| bounded below on the circle, right of the nominal chain
    // bound as well (crate::characteristic::neutral's module docs).
    if let Some(qp) = q.as_quasi_polynomial() {
        if let Some(d) =
            crate::characteristic::commensurate_difference(qp).and_then(|cd| cd.min_modulus(c))
        {
            r = r.min(crate::characteristic::cauchy_bound(qp, c, d));
        }
    }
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
    // A reducible sparse system: its components one by one (exact: the determinant is the
    // product of theirs), else the system as a whole.
    if let Some(det) = problem
        .sparse_determinant()
        .filter(|_| options.split_components)
    {
        if let Some(mut r) = crate::roots::composite::components::rightmost_by_components(
            det.system(),
            options,
            &rightmost,
        ) {
            r.stats.wall_time_s = start.elapsed().as_secs_f64();
            return Ok(r);
        }
    }
    let mut best = rightmost_at(problem, guesses, options, None)?;
    let Some((c_n, exact)) = best.chain_bound else {
        return Ok(best);
    };
    let mut stats = best.stats;
    // 1. No root right of the counted line: the abscissa is c_N with the line's distance as its
    //    error; count again nearer the chains, until a root turns up or the error is small.
    let tolerance = NEUTRAL_TOLERANCE * (1.0 + c_n.abs());
    // Commensurate delays: the difference polynomial's roots, whose chains give Newton starts.
    let mut chains: Option<(CommensurateDifference, Vec<(Complex64, f64)>)> = None;
    while best.certified
        && best.rightmost.is_none()
        && best.abscissa_error > tolerance
        && stats.evaluations < NEUTRAL_REFINE_EVALUATIONS
    {
        let line = best.certification_region.re_min;
        let margin = (line - c_n) / 4.0;
        if margin.is_nan() || margin <= 0.0 {
            break;
        }
        // The count's cost grows with the height of its rectangle times the largest delay
        // (the phase of e^{-s tau} turns once per 2 pi / tau): stop where that is too tall.
        let height = root_modulus_bound(problem, c_n + margin);
        let turns = height * problem.characteristic().delay_span().max(1.0);
        if turns.is_nan() || turns > NEUTRAL_MAX_TURNS {
            best.notes.push(format!(
                "neutral: not counted right of Re s = {:e} (the roots' modulus bound there, {height:.1e}, is too large)",
                c_n + margin
            ));
            break;
        }
        let mut starts: Vec<Complex64> = best.located.iter().map(|r| r.value).collect();
        // Commensurate delays: Newton from the chains' asymptotic roots in the new strip.
        if chains.is_none() {
            chains = problem
                .characteristic()
                .as_quasi_polynomial()
                .and_then(crate::characteristic::commensurate_difference)
                .map(|cd| {
                    let roots = cd.roots();
                    (cd, roots)
                });
        }
        if let Some((cd, roots)) = &chains {
            starts.extend(cd.chain_starts(roots, c_n - margin, height, NEUTRAL_MAX_STARTS));
        }
        let Ok(next) = rightmost_at(problem, &starts, options, Some(margin)) else {
            break;
        };
        stats.absorb(&next.stats);
        if !next.certified
            || (next.rightmost.is_none() && next.abscissa_error >= best.abscissa_error)
        {
            best.notes.push(format!(
                "neutral: counting right of Re s = {:e} did not tighten the abscissa ({})",
                c_n + margin,
                next.notes.last().map_or("", String::as_str)
            ));
            break;
        }
        let mut notes = std::mem::take(&mut best.notes);
        notes.push(format!(
            "neutral: no root right of Re s = {line:e}; counted again right of {:e}",
            next.certification_region.re_min
        ));
        notes.extend(next.notes.iter().cloned());
        best = Rightmost { notes, ..next };
    }
    // 2. An inexact chain bound (some delays commensurate, others not): c_N may lie below it,
    //    so without a root right of the line the abscissa has no lower end. Verified roots left
    //    of the line give one (and prove instability when right of 0).
    if !exact && best.rightmost.is_none() {
        lower_end_from_roots(problem, &mut best, &mut stats);
    }
    best.strong = strong_abscissa(problem, &best);
    stats.wall_time_s = start.elapsed().as_secs_f64();
    best.stats = stats;
    Ok(best)
}

/// For [`rightmost_with_guesses`] step 2: QPmR on a strip left of the counted line; the
/// abscissa is then the interval from the largest verified real part to the line, or not
/// certified when no root turns up.
fn lower_end_from_roots(problem: &Problem, best: &mut Rightmost, stats: &mut Stats) {
    let line = best.certification_region.re_min;
    let width = 1.0 + line.abs();
    let found = Region::new(line - width, line, 0.0, 50.0)
        .ok()
        .and_then(|region| {
            Qpmr::default()
                .find(problem, &region)
                .ok()
                .map(|r| (region, r))
        });
    let lower = found.as_ref().map_or(f64::NEG_INFINITY, |(_, r)| {
        r.roots
            .iter()
            .map(|x| x.value.re - x.error)
            .fold(f64::NEG_INFINITY, f64::max)
    });
    if let Some((region, r)) = found {
        stats.absorb(&r.stats);
        best.notes.push(format!(
            "neutral: the chain bound is an upper bound only (some delays commensurate); qpmr on {region}: {} roots",
            r.roots.len()
        ));
        best.located.extend(r.roots.into_iter().map(fold));
        best.located = dedup_roots(std::mem::take(&mut best.located));
    }
    if lower.is_finite() && lower <= line {
        best.abscissa = 0.5 * (lower + line);
        best.abscissa_error = 0.5 * (line - lower);
    } else {
        best.certified = false;
        best.notes.push(
            "not certified: the chain bound is an upper bound only and no root left of the counted line bounds the abscissa from below".into(),
        );
    }
    let (stable, why) = verdict(
        best.abscissa,
        best.abscissa_error,
        best.certified,
        &best.located,
        problem.exact_zero_root().as_deref(),
        best.chain_bound,
    );
    best.stable = stable;
    best.verdict = why;
}

/// The strong spectral abscissa of a neutral result ([`StrongAbscissa`]).
fn strong_abscissa(problem: &Problem, r: &Rightmost) -> Option<StrongAbscissa> {
    let c_s = problem
        .characteristic()
        .as_quasi_polynomial()
        .and_then(crate::characteristic::torus_chain_bound)?;
    // c_S is the upper end of a bisection: the true value lies within this below it.
    let c_s_error = 1e-14 * (1.0 + c_s.abs());
    let (abscissa, abscissa_error) = if c_s - c_s_error >= r.abscissa + r.abscissa_error {
        (c_s, c_s_error)
    } else if r.abscissa - r.abscissa_error >= c_s {
        (r.abscissa, r.abscissa_error)
    } else {
        let hi = (r.abscissa + r.abscissa_error).max(c_s);
        let lo = (r.abscissa - r.abscissa_error).max(c_s - c_s_error);
        (0.5 * (hi + lo), 0.5 * (hi - lo))
    };
    let (stable, verdict) = if r.stable == Some(false) {
        (Some(false), format!("not strongly stable: {}", r.verdict))
    } else if c_s - c_s_error > 0.0 {
        (
            Some(false),
            format!(
                "not strongly stable: the strong chain bound {c_s:e} > 0 (arbitrarily small delay changes move root chains right of the imaginary axis)"
            ),
        )
    } else if r.certified && r.stable == Some(true) && abscissa + abscissa_error < 0.0 {
        (
            Some(true),
            format!(
                "strongly stable: the strong abscissa {abscissa:e} is below 0 by more than its error bound {abscissa_error:.1e}"
            ),
        )
    } else {
        (
            None,
            format!("undecided: the strong abscissa {abscissa:e} +- {abscissa_error:.1e}, nominal verdict: {}", r.verdict),
        )
    };
    Some(StrongAbscissa {
        chain_bound: c_s,
        abscissa,
        abscissa_error,
        stable,
        verdict,
    })
}

/// [`rightmost_with_guesses`] with the counted line of a neutral problem at least
/// `neutral_margin` right of its chain bound (default: module docs, step 2).
fn rightmost_at(
    problem: &Problem,
    guesses: &[Complex64],
    options: &RightmostOptions,
    neutral_margin: Option<f64>,
) -> Result<Rightmost, SpectralError> {
    let start = Instant::now();
    let q = problem.characteristic();
    if problem.delay_type() == DelayType::Advanced {
        return Err(SpectralError::NotApplicable {
            method: "rightmost".into(),
            reason: "the problem is advanced: every right half-plane holds infinitely many roots"
                .into(),
        });
    }
    if q.degree() == 0 {
        return Err(SpectralError::NotApplicable {
            method: "rightmost".into(),
            reason: "a degree-0 quasi-polynomial has no roots".into(),
        });
    }
    let chain = problem.chain_bound();
    // Neutral: the counted line stays right of the chain bound, by a margin that keeps it left
    // of 0 when the bound is negative (so that stability can be decided).
    let c_floor = chain.map(|(c_d, _)| {
        if let Some(m) = neutral_margin {
            return c_d + m;
        }
        let margin = 0.05 * (1.0 + c_d.abs());
        if c_d < 0.0 {
            c_d + margin.min(0.5 * c_d.abs())
        } else {
            c_d + margin
        }
    });
    let exact_zero = problem.exact_zero_root();
    let mut stats = Stats::default();
    let mut notes = Vec::new();
    let mut candidates: Vec<Root> = Vec::new();
    if let Some(why) = &exact_zero {
        notes.push(why.clone());
        // Start Newton at 0 as well, so that the exact root is among the candidates.
        let (p, s) = polish_all(q, &[Complex64::new(0.0, 0.0)], &options.newton);
        stats.absorb(&s);
        candidates.extend(p.into_iter().map(|(_, r)| fold(r)));
    }
    if !guesses.is_empty() {
        if let Some(det) = problem.sparse_determinant() {
            for &g in guesses {
                if let Some(r) = polish_and_verify(det, g, &[], &mut stats) {
                    candidates.push(fold(r));
                }
            }
        } else {
            let (p, s) = polish_all(q, guesses, &options.newton);
            stats.absorb(&s);
            candidates.extend(p.into_iter().map(|(_, r)| fold(r)));
        }
    }
    candidates = dedup_roots(candidates);
    let collocation = options.source == CandidateSource::Collocation
        && problem.delay_type() == DelayType::Retarded
        && problem.system().is_some();
    let mut more = MoreCandidates {
        next_nodes: if collocation {
            options.nodes.max(2)
        } else {
            usize::MAX
        },
        used_qpmr: false,
        probe: c_floor.unwrap_or(0.0),
        probes: 0,
        sparse_rounds: 0,
        blocks_tried: false,
        eigenvalues: Vec::new(),
        pending: Vec::new(),
    };
    let mut last_rect: Option<Region> = None;
    loop {
        if let Some(cf) = c_floor {
            // Only roots right of the neutral floor matter.
            candidates.retain(|r| r.value.re - r.error > cf);
        }
        if candidates.is_empty() && c_floor.is_none() {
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
        let mut c = counting_line(&candidates, c_floor);
        let mut bound = root_modulus_bound(problem, c);
        // Long delays make R(c) overflow left of the roots (e^{-c tau}): move the line towards
        // the rightmost candidate, still left of its error disc, until the bound is finite.
        if let Some(first) = candidates.first() {
            let lo = first.value.re - first.error;
            let mut gap = lo - c;
            for _ in 0..40 {
                if bound.is_finite() || gap <= 1e-300 {
                    break;
                }
                gap *= 0.25;
                let trial = lo - gap;
                if candidates
                    .iter()
                    .any(|r| r.value.re - r.error < trial && r.value.re + r.error > trial)
                {
                    continue;
                }
                c = c_floor.map_or(trial, |f| trial.max(f));
                bound = root_modulus_bound(problem, c);
            }
        }
        // Commensurate delays: the exact chain bound may lie left of the torus bound, where the
        // triangle inequality bounds no modulus; count right of the torus bound then (roots
        // between the two stay unknown, so the abscissa keeps that distance as its error).
        if !bound.is_finite() {
            if let Some(t) = q
                .as_quasi_polynomial()
                .and_then(crate::characteristic::torus_chain_bound)
            {
                let ct = t + 0.05 * (1.0 + t.abs());
                if ct > c {
                    notes.push(format!(
                        "no modulus bound right of Re s = {c:e} (commensurate chains): counting right of the torus bound {t:e} instead"
                    ));
                    c = ct;
                    bound = root_modulus_bound(problem, c);
                }
            }
        }
        if !bound.is_finite() {
            return Err(SpectralError::NotApplicable {
                method: "rightmost".into(),
                reason: format!("no finite bound on the roots right of Re s = {c}"),
            });
        }
        let a_max = candidates.first().map_or(c, |r| r.value.re);
        let reach = candidates
            .iter()
            .filter(|r| r.value.re - r.error >= c)
            .map(|r| (r.value.re + r.error).max(r.value.im + r.error))
            .fold(c + 1e-3, f64::max);
        // The numerical ranges bound the real and imaginary parts separately, often far inside
        // the modulus bound (module docs).
        let (x_bound, y_bound) = problem
            .root_box(c)
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map_or((bound, bound), |(x, y)| (x.min(bound), y.min(bound)));
        let widen = |b: f64| (b * (1.0 + 1e-6) + 1e-6).max(reach + 0.1 * (1.0 + a_max.abs()));
        let rect = Region {
            re_min: c,
            re_max: widen(x_bound).max(c + 1e-3),
            im_min: 0.0,
            im_max: widen(y_bound),
        };
        // Large sparse systems: count h e^{-phi} / p instead of h (the same count once the
        // zeros of p inside are added back; phi' fitted to h'/h - p'/p on the contour, so the
        // sampled phase turns a few times instead of about n/2 times, and p's zeros, the
        // eigenvalues the Krylov run found, take the roots next to the line out of the step
        // control: kernels::detrend).
        let detrended = if problem.sparse_determinant().is_some()
            || (problem.quasi_polynomial().is_none() && problem.system().is_some())
        {
            let degree = detrend_degree(q.degree());
            let poles = more.poles(&candidates);
            let (d, evaluations) = Detrended::fit(
                q,
                rect.re_min,
                rect.re_max,
                rect.im_max,
                degree,
                degree + 8,
                &poles,
            );
            stats.evaluations += evaluations;
            if d.is_some() {
                notes.push(format!(
                    "argument principle on h e^(-phi) / p, phi' the degree-{degree} fit of h'/h - p'/p on the contour ({evaluations} samples, in parallel), p with {} approximate roots as zeros",
                    poles.len()
                ));
            }
            d
        } else {
            None
        };
        let counted = match &detrended {
            Some(d) => d.count_symmetric(rect.re_min, rect.re_max, rect.im_max, &options.argument),
            None => {
                count_roots_symmetric(q, rect.re_min, rect.re_max, rect.im_max, &options.argument)
            }
        };
        let (count, counted_region) = match counted {
            Ok(rc) => {
                let cached = detrended.as_ref().map_or(0, Detrended::cache_hits);
                stats.evaluations += rc.evaluations.saturating_sub(cached);
                notes.extend(rc.notes);
                (Some(rc.count), rc.region)
            }
            Err(e) => {
                notes.push(format!("argument principle failed on {rect}: {e}"));
                (
                    None,
                    Region {
                        im_min: -rect.im_max,
                        ..rect
                    },
                )
            }
        };
        let c_counted = counted_region.re_min;
        let inside: Vec<Root> = candidates
            .iter()
            .copied()
            .filter(|r| r.value.re - r.error >= c_counted)
            .collect();
        let straddling = candidates
            .iter()
            .any(|r| r.value.re - r.error < c_counted && r.value.re + r.error > c_counted);
        let expected: usize = inside
            .iter()
            .map(|r| {
                if r.value.im == 0.0 {
                    r.multiplicity
                } else {
                    2 * r.multiplicity
                }
            })
            .sum();
        let certified = count == Some(expected) && !straddling;
        let missing = count.is_none_or(|n| n > expected) || straddling;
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
                    "not certified: count {} in {counted_region}, {expected} roots found there{}",
                    count.map_or_else(|| "unknown".to_string(), |n| n.to_string()),
                    if straddling {
                        " (a root's error disc crosses the counted line)"
                    } else {
                        ""
                    }
                ));
            }
            let top_root = inside.first().copied().or(candidates.first().copied());
            let (abscissa, abscissa_error) = match (top_root, chain) {
                (Some(r), None) => abscissa_interval(&inside, r),
                (Some(r), Some((c_d, _))) if r.value.re > c_d => abscissa_interval(&inside, r),
                (_, Some((c_d, _))) => (c_d, (c_counted - c_d).max(0.0)),
                (None, None) => {
                    return Err(SpectralError::NotApplicable {
                        method: "rightmost".into(),
                        reason: "no root could be located".into(),
                    })
                }
            };
            let rightmost = match chain {
                Some((c_d, _)) => top_root.filter(|r| r.value.re > c_d),
                None => top_root,
            };
            let (stable, why) = verdict(
                abscissa,
                abscissa_error,
                certified,
                &candidates,
                exact_zero.as_deref(),
                chain,
            );
            stats.wall_time_s = start.elapsed().as_secs_f64();
            return Ok(Rightmost {
                abscissa,
                abscissa_error,
                rightmost,
                certified,
                stable,
                verdict: why,
                certification_region: counted_region,
                count,
                roots: inside,
                located: candidates,
                chain_bound: chain,
                strong: None,
                stats,
                notes,
            });
        }
        notes.push(format!(
            "count {} in {counted_region} but {expected} roots found: looked for more",
            count.map_or_else(|| "unknown".to_string(), |n| n.to_string())
        ));
    }
}

/// `(abscissa, error)` from the roots right of the counted line (module docs).
fn abscissa_interval(inside: &[Root], top: Root) -> (f64, f64) {
    let hi = inside
        .iter()
        .map(|r| r.value.re + r.error)
        .fold(top.value.re + top.error, f64::max);
    let lo = inside
        .iter()
        .map(|r| r.value.re - r.error)
        .fold(top.value.re - top.error, f64::max);
    let a = top.value.re;
    (a, (hi - a).max(a - lo).max(0.0))
}

/// Degree of the detrending polynomial for `n` states: its fit takes the count's first pass
/// and `degree + 8` more samples on an edge where that pass has fewer, a small fraction of the
/// `~6 n` a count of `h` itself takes (measured on the torsional chains: docs/performance.md); 32 suffices up to
/// thousands of states.
fn detrend_degree(n: usize) -> usize {
    (n / 16).clamp(2, 32)
}

/// The counted line `c` (module docs, step 2): left of the rightmost candidate by more than
/// its error, in the gap to the next, outside every candidate's error disc.
fn counting_line(candidates: &[Root], floor: Option<f64>) -> f64 {
    let Some(first) = candidates.first() else {
        return floor.unwrap_or(0.0);
    };
    let a_max = first.value.re;
    let lo = candidates
        .iter()
        .map(|r| r.value.re - r.error)
        .fold(f64::NEG_INFINITY, f64::max);
    let next = candidates
        .iter()
        .map(|r| r.value.re + r.error)
        .filter(|&hi| hi < lo)
        .fold(f64::NEG_INFINITY, f64::max);
    let mut delta = 0.1 * (1.0 + a_max.abs());
    if next.is_finite() {
        delta = delta.min(0.5 * (lo - next));
    }
    let mut c = lo - delta;
    for _ in 0..=candidates.len() {
        match candidates
            .iter()
            .find(|r| r.value.re - r.error < c && r.value.re + r.error > c)
        {
            Some(r) => c = r.value.re - r.error - 0.01 * delta,
            None => break,
        }
    }
    match floor {
        Some(f) => c.max(f),
        None => c,
    }
}

/// Rounds of shifts for a sparse problem before giving up on certifying.
const SPARSE_ROUNDS: usize = 4;

struct MoreCandidates {
    next_nodes: usize,
    used_qpmr: bool,
    /// For the QPmR source: the left end of the next probe rectangle.
    probe: f64,
    probes: usize,
    /// For a sparse problem: rounds of shifts done ([`sweep_shifts`]).
    sparse_rounds: usize,
    /// For a sparse problem: whether the weakly coupled blocks' roots were tried
    /// ([`block_round`]).
    blocks_tried: bool,
    /// For a sparse problem: the eigenvalues of the collocation the shifts found.
    eigenvalues: Vec<Complex64>,
    /// Eigenvalues of the last collocation left of the window polished first.
    pending: Vec<Complex64>,
}

impl MoreCandidates {
    /// The points the count is deflated by: the candidates (polished roots), and the
    /// eigenvalues of the collocation that are none of them (approximate roots). Which points
    /// these are decides only the samples the count takes, never the count.
    fn poles(&self, candidates: &[Root]) -> Vec<Complex64> {
        let mut poles: Vec<Complex64> = candidates.iter().map(|r| r.value).collect();
        for &e in &self.eigenvalues {
            let known = candidates
                .iter()
                .any(|r| (r.value - e).norm() <= 1e-6 * (1.0 + r.value.norm()) + r.error);
            if !known {
                poles.push(e);
            }
        }
        poles
    }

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
        let q = problem.characteristic();
        if let Some(det) = problem.sparse_determinant() {
            // Large sparse systems: shift-and-invert Arnoldi, never a dense eigenproblem nor
            // QPmR's grid.
            if self.sparse_rounds >= SPARSE_ROUNDS {
                return Ok(false);
            }
            let line = rect.map(|r| r.re_min);
            // After the shift at 0, before the sweeps: the roots of the weakly coupled blocks
            // polished on the full system, when the pattern has such blocks (they only add
            // candidates and deflation points; the count decides).
            if self.sparse_rounds >= 1 && !self.blocks_tried && options.block_candidates {
                self.blocks_tried = true;
                if let Some(round) = block_round(det, line, stats) {
                    notes.push(round.note);
                    if !round.eigenvalues.is_empty() {
                        self.eigenvalues.extend(round.eigenvalues);
                        candidates.extend(round.roots);
                        *candidates = dedup_roots(std::mem::take(candidates));
                        return Ok(true);
                    }
                }
            }
            let round = sweep_shifts(det, self.sparse_rounds, line, stats);
            self.sparse_rounds += 1;
            notes.push(round.note);
            self.eigenvalues.extend(round.eigenvalues);
            candidates.extend(round.roots);
            *candidates = dedup_roots(std::mem::take(candidates));
            return Ok(round.shifts > 0);
        }
        if !self.pending.is_empty() {
            let starts = std::mem::take(&mut self.pending);
            let converged = polish_into(q, &starts, options, candidates, stats);
            notes.push(format!(
                "collocation: the {} further starts polished, {converged} converged",
                starts.len()
            ));
            return Ok(true);
        }
        if let Some(sys) = problem.system() {
            if self.next_nodes <= options.max_nodes {
                let nodes = self.next_nodes;
                self.next_nodes *= 2;
                let eig = match generator_eigenvalues(sys, nodes) {
                    Ok(eig) => eig,
                    Err(
                        e @ (SpectralError::MemoryBudget { .. } | SpectralError::Budget { .. }),
                    ) => {
                        // Larger collocations will not fit either: on to QPmR.
                        self.next_nodes = usize::MAX;
                        notes.push(format!("collocation N = {nodes} skipped: {e}"));
                        return self.add(problem, options, rect, candidates, stats, notes);
                    }
                    Err(e) => return Err(e),
                };
                stats.eigenproblem_size = stats.eigenproblem_size.max(sys.dim() * (nodes + 1));
                let upper: Vec<Complex64> = eig.into_iter().filter(|e| e.im >= -1e-9).collect();
                // Only the roots near the right end of the spectrum decide the count: polish
                // the eigenvalues within a window of the rightmost one now, the others only if
                // the count asks for more (the next call, before a larger collocation).
                let top = upper.iter().map(|e| e.re).fold(f64::NEG_INFINITY, f64::max);
                let window = top - (0.5f64).max(0.25 * (1.0 + top.abs()));
                let (starts, later): (Vec<Complex64>, Vec<Complex64>) =
                    upper.into_iter().partition(|e| e.re >= window);
                self.pending = later;
                let converged = polish_into(q, &starts, options, candidates, stats);
                notes.push(format!(
                    "collocation N = {nodes}: {} starts, {converged} converged",
                    starts.len()
                ));
                return Ok(true);
            }
        }
        if rect.is_none() && candidates.is_empty() && self.probes < 60 {
            // QPmR probes right of `probe`, moving left until a root turns up.
            self.probes += 1;
            let c = self.probe;
            let bound = root_modulus_bound(problem, c);
            if !bound.is_finite() {
                return Ok(false);
            }
            let top = bound * (1.0 + 1e-6) + 1e-6;
            let region = Region::new(c, top.max(c + 1e-3), 0.0, top.max(1e-3))?;
            let r = match Qpmr::default().find(problem, &region) {
                Ok(r) => r,
                Err(e) if e.is_bad_input() => {
                    notes.push(format!("qpmr on {region} skipped: {e}"));
                    return Ok(false);
                }
                Err(e) => return Err(e),
            };
            stats.absorb(&r.stats);
            notes.push(format!(
                "qpmr on {region}: {} roots, count {}, {}",
                r.roots.len(),
                r.count
                    .map_or_else(|| "unknown".to_string(), |n| n.to_string()),
                r.stop_reason
            ));
            candidates.extend(r.roots.into_iter().map(fold));
            *candidates = dedup_roots(std::mem::take(candidates));
            self.probe = c - c.abs().max(1.0);
            return Ok(true);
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

/// Newton from `starts`; the verified roots join `candidates` (folded to `Im >= 0`, merged).
/// Returns how many converged.
fn polish_into(
    q: &dyn Characteristic,
    starts: &[Complex64],
    options: &RightmostOptions,
    candidates: &mut Vec<Root>,
    stats: &mut Stats,
) -> usize {
    let (p, s) = polish_all(q, starts, &options.newton);
    stats.absorb(&s);
    let converged = p.len();
    candidates.extend(p.into_iter().map(|(_, r)| fold(r)));
    *candidates = dedup_roots(std::mem::take(candidates));
    converged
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
