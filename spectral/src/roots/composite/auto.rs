//! The `auto` finder: spectral collocation or QPmR, chosen by a cost estimate.
//!
//! Both methods certify by the same argument-principle count; what differs is their cost.
//!
//! - **Spectral** ([`crate::roots::spectral`]) solves dense eigenproblems of dimension `n (N + 1)`,
//!   `N` growing with `|s| tau_max` over the region
//!   ([`crate::collocation::default_nodes`]); a tall region or a long delay is split into
//!   shifted windows ([`crate::roots::spectral::plan`]). Its cost is estimated as
//!   `windows * size^3 * c_eig`, with `c_eig` [`EIG_REAL_NS`] for one unshifted (real) window
//!   and [`EIG_COMPLEX_NS`] for shifted (complex) ones.
//! - **QPmR** ([`crate::roots::qpmr`]) evaluates `h` on a grid of step
//!   [`crate::roots::qpmr::default_grid_step`] over the region plus a margin of three steps; its cost
//!   is estimated as `grid points * c_grid`, [`QPMR_NS_PER_POINT`] (the whole run, Newton polish
//!   and argument principle included, per point of the first grid).
//!
//! `auto` uses spectral for a retarded problem with a system when its plan fits the default
//! spectral budget ([`crate::roots::SpectralOptions::max_work`]) and its estimate is below
//! [`SPECTRAL_AFFORDABLE_S`] or below QPmR's; QPmR otherwise (and for neutral problems, and
//! when the spectral result does not certify, unless QPmR is estimated over
//! [`QPMR_FALLBACK_MAX_S`]: then the uncertified spectral result is returned, saying so). The choice and both estimates are the first
//! entry of [`crate::roots::RootsResult::notes`], e.g. on the 8-delay benchmark of Vyhlidal & Zitek
//! (2009) over `[-4.5, 2.5] x [0, 50]`:
//!
//! ```text
//! auto: qpmr (spectral: one collocation would need N = 668 (5352-dimensional); 8 shifted
//! windows of N = 78 (632-dimensional complex eigenproblems), est. 5.0 s (over the spectral
//! budget); QPmR: grid of 2.2e6 points, est. 337 ms)
//! ```
//!
//! (measured: QPmR 0.22-0.36 s there, the windows 3.5-6.2 s and uncertified.) Small problems
//! keep spectral: the coupled 4-state system over `[-50, 5] x [0, 300]` is one real collocation
//! of `N = 25` (104-dimensional, est. 1.3 ms; QPmR est. 0.5 ms).
//!
//! # The constants
//! Measured on the project's machine (2 cores shared with other builds; times vary by up to 2x
//! between runs) by `RUNS=5 cargo run --release -p dde-spectral --example cost_constants` (medians
//! of 5 runs each, three sessions):
//! - dense real eigenvalues of collocation matrices of the benchmark of dimension 408, 608, 808:
//!   0.95-1.4, 0.93-1.45, 0.8-2.0 ns per `size^3` (about 4 ns at 208, where the sequential
//!   solver's overheads dominate): [`EIG_REAL_NS`] = 1.2;
//! - complex (shifted windows): 2.4-2.9, 2.5-3.1, 1.6-2.4 ns per `size^3`: [`EIG_COMPLEX_NS`] =
//!   2.5;
//! - a whole QPmR run per point of its first grid: 104-144 ns on the benchmark (9 terms of
//!   degree up to 8, 202 roots to polish), 22-37 ns on `s + e^{-s}` over `[-10, 2] x [0, 300]`:
//!   [`QPMR_NS_PER_POINT`] = 150, the dearer case, so that small problems lean to spectral.
//!
//! The estimate only has to tell milliseconds from seconds.
//!
//! # The cost of one evaluation
//! The constants above are for quasi-polynomials, whose evaluation costs tens of nanoseconds.
//! `det M(s)` by LU costs `O(n^3)` per evaluation (about 30 µs at 32 states), so the estimates
//! of every other characteristic function also use the **measured** time of one evaluation
//! `t_h` (the median of
//! [`TIMED_EVALUATIONS`] evaluations of `h` and `h'` inside the region): QPmR costs at least
//! [`QPMR_EVALUATIONS_PER_POINT`] `t_h` per grid point, and spectral adds its argument-principle
//! count, about `4 span / pi` samples per unit of the region's perimeter (the count's first pass,
//! [`crate::roots::argument`]) at `t_h` each. After the run, a note says when the chosen
//! method's estimate was off by more than 3x.

use std::time::Instant;

use crate::error::SpectralError;
use crate::roots::finder::RootFinder;
use crate::roots::finders::qpmr::{default_grid_step, Qpmr};
use crate::roots::finders::spectral::{plan, SpectralFinder, SpectralOptions, SpectralPlan};
use crate::roots::problem::Problem;
use crate::roots::vocabulary::{Region, RootsResult};

/// Nanoseconds per `size^3` of a real collocation eigenproblem (module docs).
pub const EIG_REAL_NS: f64 = 1.2;
/// Nanoseconds per `size^3` of a complex (shifted-window) collocation eigenproblem.
pub const EIG_COMPLEX_NS: f64 = 2.5;
/// Nanoseconds per point of QPmR's first grid, for the whole QPmR run.
pub const QPMR_NS_PER_POINT: f64 = 150.0;
/// Spectral is used below this estimated time (seconds) even when QPmR is estimated cheaper.
pub const SPECTRAL_AFFORDABLE_S: f64 = 0.05;
/// Evaluations of `h` per point of QPmR's first grid over a whole run (refined grids, Newton
/// polish, the count): 11 million for 2.1 million points on a 32-state LU determinant.
pub const QPMR_EVALUATIONS_PER_POINT: f64 = 5.0;
/// QPmR is not run as the fallback of an uncertified spectral result when estimated longer
/// than this (seconds).
pub const QPMR_FALLBACK_MAX_S: f64 = 30.0;
/// Evaluations timed to measure the cost of one.
pub const TIMED_EVALUATIONS: usize = 9;

/// The median wall time of one evaluation of `(h, h')` at points spread over `region`, in
/// seconds.
pub fn evaluation_time(problem: &Problem, region: &Region) -> f64 {
    let q = problem.characteristic();
    let mut times: Vec<f64> = (0..TIMED_EVALUATIONS)
        .map(|k| {
            let t = (k as f64 + 0.5) / TIMED_EVALUATIONS as f64;
            let s = num_complex::Complex64::new(
                region.re_min + t * region.width(),
                region.im_min
                    + ((k * 5) % TIMED_EVALUATIONS) as f64 / TIMED_EVALUATIONS as f64
                        * region.height(),
            );
            let start = Instant::now();
            std::hint::black_box(q.eval_with_derivative(std::hint::black_box(s)));
            start.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// The two cost estimates `auto` chooses from (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct CostEstimate {
    /// The spectral plan without a work limit, or why spectral does not apply or gives up.
    pub spectral: Result<SpectralPlan, SpectralError>,
    /// True when that plan is within the default [`crate::roots::SpectralOptions::max_work`] (so
    /// that [`SpectralFinder::default`] runs it).
    pub spectral_within_budget: bool,
    /// Estimated spectral time in seconds (`None` when it does not apply).
    pub spectral_s: Option<f64>,
    /// Points of QPmR's first grid.
    pub qpmr_points: f64,
    /// Estimated QPmR time in seconds.
    pub qpmr_s: f64,
    /// The measured time of one evaluation of `h` (seconds; 0 for a quasi-polynomial, whose
    /// evaluations the constants already price).
    pub evaluation_s: f64,
}

impl CostEstimate {
    /// Both estimates for `problem` over `region` with default options.
    pub fn new(problem: &Problem, region: &Region) -> Self {
        let defaults = SpectralOptions::default();
        let unlimited = SpectralOptions {
            max_work: f64::INFINITY,
            ..defaults
        };
        let system = SpectralFinder::system(problem);
        let spectral = system
            .as_ref()
            .map_err(Clone::clone)
            .and_then(|system| plan(system, region, &unlimited));
        let spectral_within_budget = system
            .as_ref()
            .is_ok_and(|system| plan(system, region, &defaults).is_ok());
        // A quasi-polynomial's evaluation is what the constants were measured with: keep them
        // (and the choice deterministic); an LU determinant's is measured.
        let measured = problem.characteristic().as_quasi_polynomial().is_none();
        let evaluation_s = if measured {
            evaluation_time(problem, region)
        } else {
            0.0
        };
        let span = problem.characteristic().delay_span().max(1.0);
        let count_samples =
            2.0 * (region.width() + region.height()) * 4.0 * span / std::f64::consts::PI;
        let spectral_s = spectral.as_ref().ok().map(|p| {
            let per = if p.shifted() {
                EIG_COMPLEX_NS
            } else {
                EIG_REAL_NS
            };
            p.windows.len() as f64 * (p.size as f64).powi(3) * per * 1e-9
                + count_samples * evaluation_s
        });
        let ds = default_grid_step(problem.characteristic(), region);
        let qpmr_points = (region.width() / ds + 7.0) * (region.height() / ds + 7.0);
        let per_point = (QPMR_NS_PER_POINT * 1e-9).max(QPMR_EVALUATIONS_PER_POINT * evaluation_s);
        Self {
            spectral,
            spectral_within_budget,
            spectral_s,
            qpmr_points,
            qpmr_s: qpmr_points * per_point,
            evaluation_s,
        }
    }

    /// True when `auto` uses spectral.
    pub fn prefers_spectral(&self) -> bool {
        self.spectral_within_budget
            && self
                .spectral_s
                .is_some_and(|t| t <= SPECTRAL_AFFORDABLE_S || t <= self.qpmr_s)
    }

    /// The estimates in words, for the notes.
    pub fn describe(&self) -> String {
        let spectral = match (&self.spectral, self.spectral_s) {
            (Ok(p), Some(t)) => {
                let kind = if p.shifted() { "complex" } else { "real" };
                let windows = if p.windows.len() > 1 || p.shifted() {
                    format!(
                        "one collocation would need N = {} ({}-dimensional); {} shifted windows \
                         of N = {} ({}-dimensional {kind} eigenproblems)",
                        p.single_nodes,
                        p.size / (p.nodes + 1) * (p.single_nodes.saturating_add(1)),
                        p.windows.len(),
                        p.nodes,
                        p.size
                    )
                } else {
                    format!(
                        "collocation N = {}, one {}-dimensional {kind} eigenproblem",
                        p.nodes, p.size
                    )
                };
                let over = if self.spectral_within_budget {
                    ""
                } else {
                    " (over the spectral budget)"
                };
                format!("spectral: {windows}, est. {}{over}", seconds(t))
            }
            (Err(e), _) => format!("spectral: {e}"),
            (Ok(_), None) => "spectral: no estimate".into(),
        };
        format!(
            "{spectral}; QPmR: grid of {:.1e} points, est. {}; one evaluation of h {}",
            self.qpmr_points,
            seconds(self.qpmr_s),
            if self.evaluation_s > 0.0 {
                seconds(self.evaluation_s)
            } else {
                "as the constants".into()
            }
        )
    }
}

fn seconds(t: f64) -> String {
    if t >= 1.0 {
        format!("{t:.1} s")
    } else if t >= 0.01 {
        format!("{:.0} ms", t * 1e3)
    } else if t >= 1e-3 {
        format!("{:.1} ms", t * 1e3)
    } else {
        format!("{:.1} µs", t * 1e6)
    }
}

/// Spectral collocation with Newton polish when its estimated cost is small, QPmR otherwise and
/// as a fallback when the spectral result is not certified (module docs).
#[derive(Debug, Clone, Copy, Default)]
pub struct AutoFinder;

impl RootFinder for AutoFinder {
    fn name(&self) -> &str {
        "auto"
    }

    fn find(&self, problem: &Problem, region: &Region) -> Result<RootsResult, SpectralError> {
        region.validate()?;
        let start = Instant::now();
        let estimate = CostEstimate::new(problem, region);
        let why = estimate.describe();
        if estimate.prefers_spectral() {
            match SpectralFinder::default().find(problem, region) {
                Ok(spectral) if spectral.certified => {
                    let mut r = spectral;
                    r.method = "auto".into();
                    r.notes.insert(0, format!("auto: spectral ({why})"));
                    r.stats.wall_time_s = start.elapsed().as_secs_f64();
                    note_misestimate(&mut r, "spectral", estimate.spectral_s);
                    return Ok(r);
                }
                Ok(mut spectral) if estimate.qpmr_s > QPMR_FALLBACK_MAX_S => {
                    // QPmR's grid would take far longer than anyone waits for a fallback: the
                    // uncertified spectral result, saying why.
                    spectral.method = "auto".into();
                    spectral.notes.insert(
                        0,
                        format!(
                            "auto: spectral, not certified; no qpmr fallback (estimated {}, over {} s) ({why})",
                            seconds(estimate.qpmr_s),
                            QPMR_FALLBACK_MAX_S
                        ),
                    );
                    spectral.stats.wall_time_s = start.elapsed().as_secs_f64();
                    return Ok(spectral);
                }
                Ok(spectral) => {
                    let mut r = Qpmr::default().find(problem, region)?;
                    r.method = "auto".into();
                    r.notes.insert(
                        0,
                        format!("auto: spectral not certified, used qpmr ({why})"),
                    );
                    r.stats.absorb(&spectral.stats);
                    r.stats.wall_time_s = start.elapsed().as_secs_f64();
                    return Ok(r);
                }
                Err(SpectralError::Budget { .. }) => {}
                Err(e) => return Err(e),
            }
        }
        let mut r = Qpmr::default().find(problem, region)?;
        r.method = "auto".into();
        r.notes.insert(0, format!("auto: qpmr ({why})"));
        r.stats.wall_time_s = start.elapsed().as_secs_f64();
        note_misestimate(&mut r, "QPmR", Some(estimate.qpmr_s));
        Ok(r)
    }
}

/// Says so in the notes when the chosen method took more than 3x its estimate or less than a
/// third of it (times under 10 ms are noise and not compared).
fn note_misestimate(r: &mut RootsResult, method: &str, estimate: Option<f64>) {
    let Some(estimate) = estimate else {
        return;
    };
    let actual = r.stats.wall_time_s;
    if actual.max(estimate) < 0.01 {
        return;
    }
    if actual > 3.0 * estimate || actual < estimate / 3.0 {
        r.notes.push(format!(
            "auto: the {method} estimate was off by more than 3x ({} estimated, {} taken)",
            seconds(estimate),
            seconds(actual)
        ));
    }
}
