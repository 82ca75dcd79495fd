//! The spectral finder: collocation eigenvalues polished by Newton's method.
//!
//! The roots of `det M(s)` are the eigenvalues of the infinitesimal generator of the delay
//! equation's solution semigroup on `C([-tau_max, 0], R^n)`; its Chebyshev collocation
//! ([`crate::collocation::generator_eigenvalues`], Breda, Maset & Vermiglio, *SIAM J. Sci.
//! Comput.* 27 (2005) 482-495) gives approximations that converge spectrally in the number of
//! nodes `N` for the rightmost roots, and more slowly for the others. Some eigenvalues of the
//! discretisation approximate no root at all (spurious eigenvalues, typical for large delays).
//!
//! Here every eigenvalue within a margin of the region is used as a start for Newton's method
//! on `h` ([`crate::roots::newton`]); only starts that converge with a small residual to a point in the
//! region are kept, so spurious eigenvalues are dropped (a spurious eigenvalue from which Newton
//! happens to reach a true root only duplicates that root, and duplicates are merged). The
//! roots are then counted by the argument principle; when the count exceeds what was found and
//! the node count is automatic, `N` is doubled (up to [`SpectralOptions::max_nodes`] and
//! within [`SpectralOptions::max_eigenproblem_size`]).
//!
//! # Tall regions and long delays: windows, then a budget
//! The collocation size grows with `|s| tau_max` over the region
//! ([`crate::collocation::default_nodes`]): the 8-delay benchmark of Vyhlidal & Zitek (2009)
//! (`tau_max = 24.99`, degree 8) over `[-4.5, 2.5] x [0, 50]` would need `N = 668`, a
//! 5352-dimensional eigenproblem. When the single collocation that resolves the whole region
//! exceeds [`SpectralOptions::max_eigenproblem_size`] (or the cap of `default_nodes`), the
//! region is split along `Im s` into `k` windows of equal height, and each window with centre
//! `c` is solved with the shifted system `y = e^{-c t} x`
//! ([`crate::collocation::shifted_generator_eigenvalues`]), whose roots are `s - c`, after a
//! diagonal similarity that balances the null vector of `M(c)`: the collocation resolves roots
//! of small modulus first, so a window only needs `N` for `rho = tau_max |half-diagonal|`.
//! `k` minimises the estimated work `k (n (N_k + 1))^3` over `k <= SpectralOptions::max_windows`
//! among the splits whose eigenproblems fit `max_eigenproblem_size` ([`plan`]).
//!
//! If that work exceeds [`SpectralOptions::max_work`] (well under a second), or no
//! split fits (a region too wide for the delay: windows split only the imaginary direction),
//! the finder gives up at once: it returns an uncertified result with no roots, the
//! argument-principle count of the region, [`StopReason::BudgetExhausted`], and as first note
//! the [`SpectralError::Budget`] message naming the collocation it would need ([`plan`] returns
//! that error itself). The `auto` finder estimates the same plan and uses QPmR then. The
//! doubling retry never exceeds `max_eigenproblem_size` either (it stops with
//! [`StopReason::BudgetExhausted`]).
//!
//! Measured (`cargo run --release -p dde-spectral --example cost_constants`, medians of 5):
//! - `s + e^{-s}` over `[-10, 2] x [0, 3000]` (one collocation would need `N = 1553`): 61
//!   windows of `N = 25`, all 478 roots certified (Lambert W values to `1e-12`) in about 15 ms
//!   (`spectral/tests/large_delay.rs`).
//! - The benchmark above: 8 windows of `N = 78` (632-dimensional complex eigenproblems), work
//!   `2.0e9`, over the default budget, so the default finder gives up (with the count, 202)
//!   in a few milliseconds.
//!   With `max_work = f64::INFINITY` the windows find 199 of the 202 roots in 3.5-6.2 s and the
//!   result is honestly uncertified: the three missing roots lie at `Re s ~ -2.5`, where
//!   `e^{s theta}` spans `e^{37}` over the delay interval and the window eigenvalues stay
//!   about 0.2 off whatever `N`. QPmR certifies all 202 in 0.2-0.3 s.
//!
//! A retarded quasi-polynomial given without a system gets its companion-form system
//! ([`crate::roots::companion_system`]); a neutral problem is [`SpectralError::NotApplicable`].

use std::time::Instant;

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::collocation::{
    default_nodes, nodes_for, shifted_generator_eigenvalues, MAX_GENERATOR_ROWS, MIN_DEFAULT_NODES,
};
use crate::error::SpectralError;
use crate::linear_system::{DelayedTerm, LinearDelaySystem};
use crate::quasi_polynomial::DelayType;
use crate::roots::finder::RootFinder;
use crate::roots::kernels::argument::ArgumentOptions;
use crate::roots::kernels::certify::certify;
use crate::roots::kernels::newton::{polish_all, NewtonOptions};
use crate::roots::problem::Problem;
use crate::roots::vocabulary::{Region, Root, RootsResult, Stats, StopReason};

/// Options of [`SpectralFinder`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectralOptions {
    /// Collocation intervals `N`; `None` for [`crate::collocation::default_nodes`] (or the
    /// windows of the module docs when that does not fit the budget).
    pub nodes: Option<usize>,
    /// Largest `N` reached by doubling when the count disagrees.
    pub max_nodes: usize,
    /// How many times `N` may be doubled when the count disagrees (never beyond
    /// `max_nodes` or `max_eigenproblem_size`).
    pub certify_retries: usize,
    /// Largest dimension `n (N + 1)` of one collocation eigenproblem. Beyond it the region is
    /// split into windows, and when no split fits the finder gives up (module docs). The
    /// default, 640, is a real eigenproblem of 0.2-0.4 s or a complex one of 0.55-0.7 s on the
    /// project's machine (see [`crate::roots::auto`]).
    pub max_eigenproblem_size: usize,
    /// Most windows a region may be split into.
    pub max_windows: usize,
    /// Largest total work `windows * (n (N + 1))^3` of one attempt; beyond it the finder
    /// gives up at once (module docs). The default, `2.7e8` (one 646-dimensional problem), is
    /// about 0.3 s of real or 0.7 s of complex eigenvalues on the project's machine.
    pub max_work: f64,
    /// Eigenvalues within this fraction of the region's (or window's) size outside it are used
    /// as starts.
    pub margin: f64,
    /// Newton options.
    pub newton: NewtonOptions,
    /// Argument-principle options.
    pub argument: ArgumentOptions,
}

impl Default for SpectralOptions {
    fn default() -> Self {
        Self {
            nodes: None,
            max_nodes: 400,
            certify_retries: 2,
            max_eigenproblem_size: 640,
            max_windows: 64,
            max_work: 2.7e8,
            margin: 0.25,
            newton: NewtonOptions::default(),
            argument: ArgumentOptions::default(),
        }
    }
}

/// How [`SpectralFinder`] covers a region: the collocation size and the windows.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralPlan {
    /// Collocation intervals `N` of every window.
    pub nodes: usize,
    /// Dimension `n (N + 1)` of each eigenproblem.
    pub size: usize,
    /// The windows and the shift each is solved with (one window, the region itself, with
    /// shift 0 when a single real collocation resolves the region).
    pub windows: Vec<(Region, Complex64)>,
    /// The `N` a single unshifted collocation of the whole region would need (unclamped).
    pub single_nodes: usize,
}

impl SpectralPlan {
    /// True when the windows are shifted (complex eigenproblems).
    pub fn shifted(&self) -> bool {
        self.windows
            .iter()
            .any(|(_, c)| *c != Complex64::new(0.0, 0.0))
    }
}

fn budget_error(what: &str, needed: f64, budget: f64, reason: String) -> SpectralError {
    SpectralError::Budget {
        method: "spectral".into(),
        what: what.into(),
        needed,
        budget,
        reason,
    }
}

/// `N` for a message (`usize::MAX` stands for one too large to compute).
fn shown(nodes: usize) -> String {
    if nodes == usize::MAX {
        "more than 1e12".into()
    } else {
        nodes.to_string()
    }
}

const SIZE: &str = "the collocation eigenproblem dimension n (N + 1)";
const WORK: &str = "the collocation work windows x (n (N + 1))^3";

/// The collocation size and windows [`SpectralFinder`] uses for `region` (module docs).
///
/// # Errors
/// [`SpectralError::Budget`] when a fixed `nodes` exceeds `max_eigenproblem_size`, or when no
/// split into at most `max_windows` windows fits it.
pub fn plan(
    system: &LinearDelaySystem,
    region: &Region,
    options: &SpectralOptions,
) -> Result<SpectralPlan, SpectralError> {
    let n = system.dim();
    let tau = system.max_delay();
    let budget = options.max_eigenproblem_size.min(MAX_GENERATOR_ROWS);
    let size_of = |nodes: usize| n.saturating_mul(nodes.saturating_add(1));
    let (im_max, re_min) = region.collocation_hint();
    let rho = tau * im_max.hypot(re_min.min(0.0));
    let single_nodes = if rho.is_finite() && rho < 1e12 {
        (nodes_for(rho) as usize).max(MIN_DEFAULT_NODES)
    } else {
        usize::MAX
    };
    let single = |nodes: usize| SpectralPlan {
        nodes,
        size: size_of(nodes),
        windows: vec![(*region, Complex64::new(0.0, 0.0))],
        single_nodes,
    };
    if let Some(nodes) = options.nodes {
        if size_of(nodes) > budget {
            return Err(budget_error(
                SIZE,
                size_of(nodes) as f64,
                budget as f64,
                format!("the requested N = {nodes} for dimension {n}"),
            ));
        }
        return Ok(single(nodes));
    }
    let nodes = default_nodes(system, Some(region.collocation_hint()));
    if tau == 0.0 || (nodes >= single_nodes && size_of(nodes) <= budget) {
        let work = (size_of(nodes) as f64).powi(3);
        if work > options.max_work {
            return Err(budget_error(
                WORK,
                work,
                options.max_work,
                format!("one collocation of N = {nodes}; raise max_work or use qpmr"),
            ));
        }
        return Ok(single(nodes));
    }
    // Windows along Im s, each shifted to its centre.
    let mut best: Option<(f64, usize, usize)> = None;
    for k in 1..=options.max_windows.max(1) {
        let h = region.height() / k as f64;
        let rho = tau * (0.5 * region.width()).hypot(0.5 * h);
        if !(rho.is_finite() && rho < 1e12) {
            break;
        }
        let nodes = (nodes_for(rho) as usize).max(MIN_DEFAULT_NODES);
        let size = size_of(nodes);
        if size > budget {
            continue;
        }
        let cost = k as f64 * (size as f64).powi(3);
        if best.is_none_or(|(c, _, _)| cost < c) {
            best = Some((cost, k, nodes));
        }
    }
    let Some((_, k, nodes)) = best else {
        let h = region.height() / options.max_windows.max(1) as f64;
        let rho = tau * (0.5 * region.width()).hypot(0.5 * h);
        let nodes = if rho.is_finite() && rho < 1e12 {
            nodes_for(rho) as usize
        } else {
            usize::MAX
        };
        return Err(budget_error(
            SIZE,
            size_of(nodes) as f64,
            budget as f64,
            format!(
                "resolving the region with tau_max = {tau} needs N = {}; even split into {} \
                 windows along Im s each needs N = {} (the width {} alone needs it); use qpmr \
                 or a narrower region",
                shown(single_nodes),
                options.max_windows.max(1),
                shown(nodes),
                region.width()
            ),
        ));
    };
    let work = k as f64 * (size_of(nodes) as f64).powi(3);
    if work > options.max_work {
        return Err(budget_error(
            WORK,
            work,
            options.max_work,
            format!(
                "tau_max = {tau} needs N = {single_nodes} in one collocation, or {k} shifted \
                 windows of N = {nodes} ({}-dimensional complex eigenproblems); use qpmr, or \
                 raise max_work",
                size_of(nodes),
            ),
        ));
    }
    let h = region.height() / k as f64;
    let windows = (0..k)
        .map(|j| {
            let im_min = region.im_min + j as f64 * h;
            let im_max = if j + 1 == k {
                region.im_max
            } else {
                region.im_min + (j + 1) as f64 * h
            };
            let w = Region {
                im_min,
                im_max,
                ..*region
            };
            let c = Complex64::new(
                0.5 * (region.re_min + region.re_max),
                0.5 * (im_min + im_max),
            );
            (w, c)
        })
        .collect();
    Ok(SpectralPlan {
        nodes,
        size: size_of(nodes),
        windows,
        single_nodes,
    })
}

/// The system `D^{-1} A_k D` (every `A_k` and `A0`; same roots) with the diagonal `D` (powers
/// of 2) of the moduli of the right singular vector of the smallest singular value of
/// `M(c)`: near `c` the eigenvectors `v` of the collocation are close to it, and scaling
/// them to comparable components keeps the eigenvalues well conditioned. For a companion
/// system `v` is about `(1, c, ..., c^{n-1})`; unscaled, the 8-delay benchmark of the module
/// docs loses 18 of its 202 roots in 8 windows, scaled 3.
fn scaled_for(system: &LinearDelaySystem, c: Complex64) -> LinearDelaySystem {
    let n = system.dim();
    let zero = Complex64::new(0.0, 0.0);
    let mut m = DMatrix::<Complex64>::from_fn(n, n, |i, j| {
        let diagonal = if i == j { c } else { zero };
        diagonal - system.a0()[(i, j)]
    });
    for t in system.delayed() {
        let f = (-c * t.tau).exp();
        for j in 0..n {
            for i in 0..n {
                m[(i, j)] -= f * t.matrix[(i, j)];
            }
        }
    }
    if !m.iter().all(|v| v.re.is_finite() && v.im.is_finite()) {
        return system.clone();
    }
    let svd = m.svd(false, true);
    let Some(vt) = svd.v_t else {
        return system.clone();
    };
    let kmin = (0..n)
        .min_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]))
        .unwrap_or(0);
    let v: Vec<f64> = (0..n).map(|i| vt[(kmin, i)].norm()).collect();
    let largest = v.iter().copied().fold(0.0, f64::max);
    if !(largest.is_finite() && largest > 0.0) {
        return system.clone();
    }
    let d: Vec<f64> = v
        .iter()
        .map(|&x| 2f64.powi(x.max(largest * 1e-100).log2().round() as i32))
        .collect();
    let scale = |a: &DMatrix<f64>| DMatrix::from_fn(n, n, |i, j| a[(i, j)] * d[j] / d[i]);
    let delayed = system
        .delayed()
        .iter()
        .map(|t| DelayedTerm {
            tau: t.tau,
            matrix: scale(&t.matrix),
        })
        .collect();
    LinearDelaySystem::new(scale(system.a0()), delayed).unwrap_or_else(|_| system.clone())
}

/// The spectral finder (module docs).
#[derive(Debug, Clone, Copy, Default)]
pub struct SpectralFinder {
    /// Its options.
    pub options: SpectralOptions,
}

impl SpectralFinder {
    /// The system the finder collocates, or why it does not apply.
    pub(crate) fn system(problem: &Problem) -> Result<&LinearDelaySystem, SpectralError> {
        match (problem.delay_type(), problem.system()) {
            (DelayType::Retarded, Some(s)) => Ok(s),
            (DelayType::Retarded, None) => Err(SpectralError::NotApplicable {
                method: "spectral".into(),
                reason: format!(
                    "the quasi-polynomial has degree {}: its companion system would exceed {} \
                     matrix entries (use qpmr)",
                    problem.characteristic().degree(),
                    crate::roots::problem::MAX_COMPANION_ENTRIES
                ),
            }),
            (t, _) => Err(SpectralError::NotApplicable {
                method: "spectral".into(),
                reason: format!(
                    "the problem is {t}; the collocation of the infinitesimal generator needs a \
                     retarded linear delay system (use qpmr)"
                ),
            }),
        }
    }
}

impl RootFinder for SpectralFinder {
    fn name(&self) -> &str {
        "spectral"
    }

    fn find(&self, problem: &Problem, region: &Region) -> Result<RootsResult, SpectralError> {
        region.validate()?;
        let system = Self::system(problem)?;
        let start = Instant::now();
        let q = problem.characteristic();
        let plan = match plan(system, region, &self.options) {
            Ok(plan) => plan,
            Err(e @ SpectralError::Budget { .. }) => {
                // Give up honestly: no roots, but the count, so the result says what is missing.
                let a = certify(q, region, Vec::new(), &self.options.argument);
                let mut notes = vec![e.to_string()];
                notes.extend(a.notes);
                if !a.certified {
                    notes.push(format!(
                        "not certified: argument principle counts {:?}, no roots computed",
                        a.count
                    ));
                }
                let stop_reason = if a.certified {
                    StopReason::Certified
                } else {
                    StopReason::BudgetExhausted
                };
                return Ok(RootsResult {
                    method: "spectral".into(),
                    region: *region,
                    counted_region: a.counted_region,
                    stop_reason,
                    roots: a.roots,
                    count: a.count,
                    certified: a.certified,
                    stats: Stats {
                        evaluations: a.evaluations,
                        wall_time_s: start.elapsed().as_secs_f64(),
                        ..Stats::default()
                    },
                    notes,
                    chain_bound: None,
                });
            }
            Err(e) => return Err(e),
        };
        let budget = self.options.max_eigenproblem_size.min(MAX_GENERATOR_ROWS);
        let n = system.dim();
        let mut nodes = plan.nodes;
        let mut stats = Stats::default();
        let mut notes = Vec::new();
        if plan.shifted() {
            notes.push(format!(
                "a single collocation would need N = {} ({}-dimensional); split into {} windows \
                 of height {:.4} along Im s, each shifted to its centre",
                plan.single_nodes,
                n.saturating_mul(plan.single_nodes.saturating_add(1)),
                plan.windows.len(),
                plan.windows[0].0.height()
            ));
        }
        let mut attempt = 0;
        loop {
            let mut starts: Vec<Complex64> = Vec::new();
            for (w, shift) in &plan.windows {
                let eig = if *shift == Complex64::new(0.0, 0.0) {
                    shifted_generator_eigenvalues(system, nodes, *shift)?
                } else {
                    shifted_generator_eigenvalues(&scaled_for(system, *shift), nodes, *shift)?
                };
                let near = w.expanded(
                    self.options.margin * w.size(),
                    self.options.margin * w.size(),
                );
                starts.extend(eig.into_iter().filter(|&e| near.contains(e)));
            }
            stats.eigenproblem_size = stats.eigenproblem_size.max(n * (nodes + 1));
            let (polished, s) = polish_all(q, &starts, &self.options.newton);
            stats.absorb(&s);
            let unconverged = starts.len().saturating_sub(polished.len());
            let roots: Vec<Root> = polished.into_iter().map(|(_, r)| r).collect();
            let a = certify(q, region, roots, &self.options.argument);
            let mut stop_reason = a.stop_reason();
            stats.evaluations += a.evaluations;
            let found: usize = a.roots.iter().map(|r| r.multiplicity).sum();
            let wants_retry =
                attempt < self.options.certify_retries && a.count.is_some_and(|c| c > found);
            let doubled_fits = 2 * nodes <= self.options.max_nodes && n * (2 * nodes + 1) <= budget;
            if a.certified || !wants_retry || !doubled_fits {
                let windows = if plan.windows.len() > 1 {
                    format!(" in {} windows", plan.windows.len())
                } else {
                    String::new()
                };
                notes.push(format!(
                    "N = {nodes}{windows}: {} eigenvalues near the region, {unconverged} dropped \
                     by Newton",
                    starts.len()
                ));
                notes.extend(a.notes);
                if !a.certified {
                    notes.push(format!(
                        "not certified: argument principle counts {:?}, roots found sum to {found}",
                        a.count
                    ));
                    if wants_retry && !doubled_fits {
                        if n * (2 * nodes + 1) > budget {
                            stop_reason = StopReason::BudgetExhausted;
                        }
                        notes.push(format!(
                            "doubling N to {} would exceed max_nodes = {} or \
                             max_eigenproblem_size = {budget} (dimension {})",
                            2 * nodes,
                            self.options.max_nodes,
                            n * (2 * nodes + 1)
                        ));
                    }
                }
                stats.wall_time_s = start.elapsed().as_secs_f64();
                return Ok(RootsResult {
                    method: "spectral".into(),
                    region: *region,
                    counted_region: a.counted_region,
                    stop_reason,
                    roots: a.roots,
                    count: a.count,
                    certified: a.certified,
                    stats,
                    notes,
                    chain_bound: None,
                });
            }
            notes.push(format!(
                "N = {nodes}: count {:?} but {found} roots found; doubling N",
                a.count
            ));
            nodes *= 2;
            attempt += 1;
        }
    }
}
