//! Stability sweeps over the tuned frequency: the certified spectral abscissa of the coupled
//! system at each `wbar` (`w = wbar sqrt(k_a/J_a)`), and the maximal stable intervals with
//! refined, doubly confirmed ends.
//!
//! # Points
//! The grid `wbar_min .. wbar_max` is split into chunks evaluated in parallel (rayon). Within a
//! chunk the first point is computed cold (collocation candidates) and each later point starts
//! Newton from the previous point's located roots ([`abscissa_with_guesses`]); the certificate
//! (argument-principle count) is the same either way, so a poor warm start costs time, never
//! correctness. A point where the delay branch does not exist (the tuning law gives `tau < 0`)
//! is reported as such ([`SweepPoint::abscissa`] is `None`), not as an error of the sweep.
//!
//! # Interval ends
//! A stable interval is a maximal run of grid points with certified negative abscissa. Each end
//! that lies between a stable and an unstable grid point is refined by Brent's root finder
//! (argmin's [`BrentRoot`]) on `a(wbar) = 0`, `a` the spectral abscissa, to
//! [`SweepOptions::end_tolerance`] in `wbar`. The end is then checked by both methods
//! ([`AbscissaMethod::Spectral`] and [`AbscissaMethod::Qpmr`], which share only the
//! quasi-polynomial): at `end -+ `[`SweepOptions::confirm_offset`] (inside and outside) each
//! must be certified, negative inside and positive outside. The rightmost root at the end is the
//! crossing root (real part ~ 0, imaginary part the crossing frequency).
//!
//! The abscissa of a retarded system is continuous in the parameters, but the root pair that is
//! rightmost can change; `a` then has a kink, not a jump, and Brent still converges. A jump
//! across zero (abscissa values on both sides of the refined end that are far apart although the
//! end is within the tolerance) would mean a root entering from far away; it is detected and
//! reported in [`IntervalEnd::jump`], never hidden.
//!
//! Ends at the sweep's range, at a branch boundary (`tau = 0`), or next to an uncertified point
//! are reported with their [`EndKind`] and not refined by Brent (a branch boundary is found by
//! bisection on the existence of the branch).

use std::cell::Cell;
use std::time::Instant;

use argmin::core::{CostFunction, Executor, State};
use argmin::solver::brent::BrentRoot;
use num_complex::Complex64;
use rayon::prelude::*;

use crate::coupled::CoupledSystem;
use crate::error::{Error, ModelError};
use crate::params::Parameters;
use crate::stability::{abscissa_with_guesses, Abscissa, AbscissaMethod};
use crate::tuning::{self, Variant};

/// Options of [`sweep_with_options`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepOptions {
    /// Points per chunk; within a chunk each point is warm-started from the previous one.
    pub chunk_size: usize,
    /// Use the previous point's roots as Newton starts (false: every point cold).
    pub warm_start: bool,
    /// Absolute tolerance in `wbar` of the refined interval ends.
    pub end_tolerance: f64,
    /// Distance from a refined end at which both methods check the sign of the abscissa.
    pub confirm_offset: f64,
    /// Refine and confirm the interval ends (false: ends at grid points, unconfirmed).
    pub refine: bool,
}

impl Default for SweepOptions {
    fn default() -> Self {
        Self {
            chunk_size: 16,
            warm_start: true,
            end_tolerance: 1e-10,
            confirm_offset: 1e-6,
            refine: true,
        }
    }
}

/// One grid point of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// Normalised frequency.
    pub wbar: f64,
    /// Tuned frequency `w` [rad/s].
    pub omega: f64,
    /// The delay of the tuning law (s); negative when the branch does not exist.
    pub tau: f64,
    /// The spectral abscissa [1/s]; `None` when the delay branch does not exist here.
    pub abscissa: Option<f64>,
    /// The rightmost root (`Im >= 0`); `None` when the branch does not exist.
    pub rightmost: Option<Complex64>,
    /// True when the argument principle certified the abscissa.
    pub certified: bool,
    /// `Some(abscissa < 0)` when certified; `None` when uncertified or the branch is absent.
    pub stable: Option<bool>,
    /// Whether the point was started from the previous point's roots.
    pub warm_started: bool,
    /// Characteristic-function evaluations spent on the point.
    pub evaluations: u64,
}

impl SweepPoint {
    /// False when the delay branch does not exist at this frequency (`tau < 0`).
    pub fn branch_exists(&self) -> bool {
        self.abscissa.is_some()
    }
}

/// What bounds a stable interval at one end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndKind {
    /// A root pair crosses the imaginary axis: refined by Brent, checked by both methods.
    Crossing,
    /// The end of the swept range (the interval may continue beyond it).
    RangeEnd,
    /// The delay branch ends (`tau` reaches 0); found by bisection.
    BranchEnd,
    /// The neighbouring grid point is not certified; the end is left at the stable grid point.
    Uncertified,
}

/// Which side of an interval end a check was made on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Within the stable interval.
    Inside,
    /// Outside it.
    Outside,
}

/// One confirmation of an interval end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndCheck {
    /// The method.
    pub method: AbscissaMethod,
    /// Inside or outside the interval.
    pub side: Side,
    /// Where.
    pub wbar: f64,
    /// The abscissa there [1/s].
    pub abscissa: f64,
    /// Whether that abscissa is certified.
    pub certified: bool,
}

impl EndCheck {
    /// Certified, negative inside and positive outside.
    pub fn passes(&self) -> bool {
        self.certified
            && match self.side {
                Side::Inside => self.abscissa < 0.0,
                Side::Outside => self.abscissa > 0.0,
            }
    }
}

/// One end of a stable interval.
#[derive(Debug, Clone, PartialEq)]
pub struct IntervalEnd {
    /// The end [-].
    pub wbar: f64,
    /// What bounds the interval here.
    pub kind: EndKind,
    /// The grid points bracketing the end (stable one first).
    pub bracket: (f64, f64),
    /// The rightmost root at the end (for a crossing, `Re ~ 0` and `Im` the crossing frequency
    /// [rad/s]).
    pub crossing_root: Option<Complex64>,
    /// The checks by both methods on both sides (empty unless a crossing).
    pub checks: Vec<EndCheck>,
    /// True when every check passes (a crossing confirmed by both methods).
    pub confirmed: bool,
    /// `Some((inside, outside))` abscissae when the abscissa jumps across zero at the end instead
    /// of crossing continuously (see the module docs).
    pub jump: Option<(f64, f64)>,
    /// Abscissa evaluations by Brent.
    pub brent_evaluations: u64,
}

/// A maximal stable interval `[lo, hi]`.
#[derive(Debug, Clone, PartialEq)]
pub struct StableInterval {
    /// The lower end.
    pub lo: IntervalEnd,
    /// The upper end.
    pub hi: IntervalEnd,
}

impl StableInterval {
    /// `[lo, hi]` in `wbar`.
    pub fn bounds(&self) -> [f64; 2] {
        [self.lo.wbar, self.hi.wbar]
    }
}

/// Time and work of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SweepStats {
    /// Wall time of the grid points (s).
    pub points_s: f64,
    /// Wall time of the refinement and confirmation of the ends (s).
    pub refine_s: f64,
    /// Characteristic-function evaluations of the grid points.
    pub evaluations: u64,
    /// Points started from the previous point's roots.
    pub warm_starts: usize,
    /// Points started from collocation.
    pub cold_starts: usize,
}

/// The result of [`sweep`].
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The parameters.
    pub params: Parameters,
    /// The absorber.
    pub variant: Variant,
    /// `alpha` (extended DR).
    pub alpha: f64,
    /// The delay branch.
    pub branch: u32,
    /// The grid points, in increasing `wbar`.
    pub points: Vec<SweepPoint>,
    /// The maximal stable intervals, in increasing `wbar`.
    pub stable_intervals: Vec<StableInterval>,
    /// Time and work.
    pub stats: SweepStats,
}

/// The certified abscissa of the coupled system tuned at `wbar`; `Ok(None)` when the branch does
/// not exist there (with the negative delay it would have).
///
/// # Errors
/// Invalid parameters or tuning other than a missing branch, or a failure of the root finders.
pub fn abscissa_at(
    params: &Parameters,
    variant: Variant,
    alpha: f64,
    branch: u32,
    wbar: f64,
    method: AbscissaMethod,
    guesses: &[Complex64],
) -> Result<Result<Abscissa, f64>, Error> {
    let omega = wbar * params.natural_frequency();
    let t = match tuning::tune(params, variant, omega, alpha, branch) {
        Ok(t) => t,
        Err(ModelError::NegativeDelayBranch { tau, .. }) => return Ok(Err(tau)),
        Err(e) => return Err(e.into()),
    };
    let coupled = CoupledSystem::new(*params, t);
    // The checked expansion: an overflow is an error, not a panic in `from_system`.
    let problem = coupled.try_root_problem()?;
    Ok(Ok(abscissa_with_guesses(&problem, method, guesses)?))
}

/// The sweep with [`SweepOptions::default`] (see the module docs).
///
/// # Errors
/// `wbar_min >= wbar_max` (or not positive, not finite), `points < 2`, branch 0, invalid
/// parameters or `alpha`, or a failure of the root finders.
pub fn sweep(
    params: &Parameters,
    variant: Variant,
    alpha: f64,
    branch: u32,
    wbar_min: f64,
    wbar_max: f64,
    points: usize,
) -> Result<Sweep, Error> {
    sweep_with_options(
        params,
        variant,
        alpha,
        branch,
        wbar_min,
        wbar_max,
        points,
        &SweepOptions::default(),
    )
}

/// The uniform grid of [`sweep`].
pub fn grid(wbar_min: f64, wbar_max: f64, points: usize) -> Vec<f64> {
    let n = points.max(2);
    (0..n)
        .map(|i| {
            if i == n - 1 {
                wbar_max
            } else {
                wbar_min + (wbar_max - wbar_min) * i as f64 / (n - 1) as f64
            }
        })
        .collect()
}

/// The most points a sweep takes (a million certified roots: tens of seconds).
pub const MAX_POINTS: usize = 1_000_000;

fn validate(
    params: &Parameters,
    alpha: f64,
    branch: u32,
    wbar_min: f64,
    wbar_max: f64,
    points: usize,
) -> Result<(), ModelError> {
    params.validate()?;
    for (field, value) in [
        ("wbar_min", wbar_min),
        ("wbar_max", wbar_max),
        ("alpha", alpha),
    ] {
        if !value.is_finite() {
            return Err(ModelError::NonFinite {
                field: field.into(),
                value,
            });
        }
    }
    if wbar_min <= 0.0 || wbar_min >= wbar_max {
        return Err(ModelError::InvalidRange {
            field: "wbar".into(),
            min: wbar_min,
            max: wbar_max,
        });
    }
    if !(2..=MAX_POINTS).contains(&points) {
        return Err(ModelError::PointCount {
            field: "points".into(),
            found: points,
            max: MAX_POINTS,
        });
    }
    if branch == 0 {
        return Err(ModelError::BranchZero(branch));
    }
    Ok(())
}

/// As [`sweep`], with options.
///
/// # Errors
/// As [`sweep`].
#[allow(clippy::too_many_arguments)]
pub fn sweep_with_options(
    params: &Parameters,
    variant: Variant,
    alpha: f64,
    branch: u32,
    wbar_min: f64,
    wbar_max: f64,
    points: usize,
    options: &SweepOptions,
) -> Result<Sweep, Error> {
    validate(params, alpha, branch, wbar_min, wbar_max, points)?;
    let wbars = grid(wbar_min, wbar_max, points);
    let start = Instant::now();
    let chunks: Vec<Vec<SweepPoint>> = wbars
        .par_chunks(options.chunk_size.max(1))
        .map(|chunk| {
            let mut out = Vec::with_capacity(chunk.len());
            let mut guesses: Vec<Complex64> = Vec::new();
            for &wbar in chunk {
                let warm = options.warm_start && !guesses.is_empty();
                let g: &[Complex64] = if warm { &guesses } else { &[] };
                let omega = wbar * params.natural_frequency();
                let point = match abscissa_at(
                    params,
                    variant,
                    alpha,
                    branch,
                    wbar,
                    AbscissaMethod::Spectral,
                    g,
                )? {
                    Ok(a) => {
                        guesses = a.located.iter().map(|r| r.value).collect();
                        let tau = tuning::tune(params, variant, omega, alpha, branch)
                            .map_or(f64::NAN, |t| t.tau);
                        SweepPoint {
                            wbar,
                            omega,
                            tau,
                            abscissa: Some(a.abscissa),
                            rightmost: a.rightmost.map(|r| r.value),
                            certified: a.certified,
                            stable: a.stable,
                            warm_started: warm,
                            evaluations: a.evaluations,
                        }
                    }
                    Err(tau) => {
                        guesses.clear();
                        SweepPoint {
                            wbar,
                            omega,
                            tau,
                            abscissa: None,
                            rightmost: None,
                            certified: false,
                            stable: None,
                            warm_started: false,
                            evaluations: 0,
                        }
                    }
                };
                out.push(point);
            }
            Ok(out)
        })
        .collect::<Result<_, Error>>()?;
    let points: Vec<SweepPoint> = chunks.into_iter().flatten().collect();
    let mut stats = SweepStats {
        points_s: start.elapsed().as_secs_f64(),
        evaluations: points.iter().map(|p| p.evaluations).sum(),
        warm_starts: points.iter().filter(|p| p.warm_started).count(),
        cold_starts: points
            .iter()
            .filter(|p| p.branch_exists() && !p.warm_started)
            .count(),
        ..SweepStats::default()
    };
    let start = Instant::now();
    let ctx = Context {
        params: *params,
        variant,
        alpha,
        branch,
        options: *options,
    };
    let runs = stable_runs(&points);
    let stable_intervals = runs
        .par_iter()
        .map(|&(i, j)| {
            Ok(StableInterval {
                lo: ctx.end(&points, i, i.checked_sub(1))?,
                hi: ctx.end(&points, j, (j + 1 < points.len()).then_some(j + 1))?,
            })
        })
        .collect::<Result<Vec<_>, Error>>()?;
    stats.refine_s = start.elapsed().as_secs_f64();
    Ok(Sweep {
        params: *params,
        variant,
        alpha,
        branch,
        points,
        stable_intervals,
        stats,
    })
}

/// Index ranges `(first, last)` of the maximal runs of certified stable points.
fn stable_runs(points: &[SweepPoint]) -> Vec<(usize, usize)> {
    let mut runs = Vec::new();
    let mut i = 0;
    while i < points.len() {
        if points[i].stable == Some(true) {
            let mut j = i;
            while j + 1 < points.len() && points[j + 1].stable == Some(true) {
                j += 1;
            }
            runs.push((i, j));
            i = j + 1;
        } else {
            i += 1;
        }
    }
    runs
}

struct Context {
    params: Parameters,
    variant: Variant,
    alpha: f64,
    branch: u32,
    options: SweepOptions,
}

/// `a(wbar)` for Brent, warm-started from the roots of the stable grid point next to the end.
/// It counts its own evaluations: argmin's `cost_count` is kept only when counting is switched
/// on for the executor, and reads 0 otherwise.
struct AbscissaCost<'a> {
    ctx: &'a Context,
    guesses: Vec<Complex64>,
    evaluations: &'a Cell<u64>,
}

impl CostFunction for AbscissaCost<'_> {
    type Param = f64;
    type Output = f64;

    fn cost(&self, wbar: &f64) -> Result<f64, argmin::core::Error> {
        self.evaluations.set(self.evaluations.get() + 1);
        match self
            .ctx
            .abscissa(*wbar, AbscissaMethod::Spectral, &self.guesses)
        {
            Ok(Ok(a)) => Ok(a.abscissa),
            Ok(Err(tau)) => Err(argmin::core::Error::msg(format!(
                "the delay branch ends inside the bracket (tau = {tau} at wbar = {wbar})"
            ))),
            Err(e) => Err(argmin::core::Error::msg(e.to_string())),
        }
    }
}

impl Context {
    fn abscissa(
        &self,
        wbar: f64,
        method: AbscissaMethod,
        guesses: &[Complex64],
    ) -> Result<Result<Abscissa, f64>, Error> {
        abscissa_at(
            &self.params,
            self.variant,
            self.alpha,
            self.branch,
            wbar,
            method,
            guesses,
        )
    }

    /// The end of the run at stable point `inside` whose neighbour (if any) is `outside`.
    fn end(
        &self,
        points: &[SweepPoint],
        inside: usize,
        outside: Option<usize>,
    ) -> Result<IntervalEnd, Error> {
        let p_in = &points[inside];
        let at_grid = |kind: EndKind, other: f64| IntervalEnd {
            wbar: p_in.wbar,
            kind,
            bracket: (p_in.wbar, other),
            crossing_root: p_in.rightmost,
            checks: Vec::new(),
            confirmed: false,
            jump: None,
            brent_evaluations: 0,
        };
        let Some(outside) = outside else {
            return Ok(at_grid(EndKind::RangeEnd, p_in.wbar));
        };
        let p_out = &points[outside];
        if !p_out.branch_exists() {
            return self.branch_end(p_in.wbar, p_out.wbar);
        }
        if p_out.stable != Some(false) || !self.options.refine {
            let kind = if p_out.stable.is_none() {
                EndKind::Uncertified
            } else {
                EndKind::Crossing
            };
            return Ok(at_grid(kind, p_out.wbar));
        }
        // Brent on a(wbar) = 0 between the stable and the unstable grid point.
        let guesses = self
            .abscissa(p_in.wbar, AbscissaMethod::Spectral, &[])?
            .map(|a| a.located.iter().map(|r| r.value).collect::<Vec<_>>())
            .unwrap_or_default();
        let (a, b) = (p_in.wbar.min(p_out.wbar), p_in.wbar.max(p_out.wbar));
        let evaluations = Cell::new(0);
        let cost = AbscissaCost {
            ctx: self,
            guesses: guesses.clone(),
            evaluations: &evaluations,
        };
        let solver = BrentRoot::new(a, b, self.options.end_tolerance);
        // A failed refinement (an abscissa that could not be computed inside the bracket)
        // leaves this end at the grid point, unconfirmed, rather than failing the whole sweep.
        let Ok(res) = Executor::new(cost, solver)
            .configure(|s| s.max_iters(200))
            .run()
        else {
            return Ok(at_grid(EndKind::Uncertified, p_out.wbar));
        };
        let brent_evaluations = evaluations.get();
        let end = res
            .state()
            .get_best_param()
            .copied()
            .unwrap_or(0.5 * (a + b));
        let crossing_root = self
            .abscissa(end, AbscissaMethod::Spectral, &guesses)?
            .ok()
            .and_then(|a| a.rightmost.map(|r| r.value));
        // Both methods, just inside and just outside.
        let dir = if p_out.wbar > p_in.wbar { 1.0 } else { -1.0 };
        let d = self.options.confirm_offset;
        let mut checks = Vec::with_capacity(4);
        for (side, w) in [
            (Side::Inside, end - dir * d),
            (Side::Outside, end + dir * d),
        ] {
            for method in [AbscissaMethod::Spectral, AbscissaMethod::Qpmr] {
                let (abscissa, certified) = match self.abscissa(w, method, &[])? {
                    Ok(a) => (a.abscissa, a.certified),
                    Err(_) => (f64::NAN, false),
                };
                checks.push(EndCheck {
                    method,
                    side,
                    wbar: w,
                    abscissa,
                    certified,
                });
            }
        }
        let confirmed = checks.iter().all(EndCheck::passes);
        // A continuous crossing has |a| ~ slope * offset on both sides; a jump does not.
        let spectral_side = |side: Side| {
            checks
                .iter()
                .find(|c| c.side == side && c.method == AbscissaMethod::Spectral)
                .map_or(f64::NAN, |c| c.abscissa)
        };
        let (a_in, a_out) = (spectral_side(Side::Inside), spectral_side(Side::Outside));
        let slope = (p_out.abscissa.unwrap_or(0.0) - p_in.abscissa.unwrap_or(0.0)).abs()
            / (p_out.wbar - p_in.wbar).abs();
        let expected = 2.0 * d * slope.max(1.0) * 1e3;
        let jump = ((a_out - a_in).abs() > expected).then_some((a_in, a_out));
        Ok(IntervalEnd {
            wbar: end,
            kind: EndKind::Crossing,
            bracket: (p_in.wbar, p_out.wbar),
            crossing_root,
            checks,
            confirmed,
            jump,
            brent_evaluations,
        })
    }

    /// Where the branch stops existing between `w_in` (exists) and `w_out` (does not).
    fn branch_end(&self, w_in: f64, w_out: f64) -> Result<IntervalEnd, Error> {
        let exists = |w: f64| {
            tuning::tune(
                &self.params,
                self.variant,
                w * self.params.natural_frequency(),
                self.alpha,
                self.branch,
            )
            .is_ok()
        };
        let (mut good, mut bad) = (w_in, w_out);
        while (bad - good).abs() > self.options.end_tolerance {
            let mid = 0.5 * (good + bad);
            if exists(mid) {
                good = mid;
            } else {
                bad = mid;
            }
        }
        let crossing_root = self
            .abscissa(good, AbscissaMethod::Spectral, &[])?
            .ok()
            .and_then(|a| a.rightmost.map(|r| r.value));
        Ok(IntervalEnd {
            wbar: good,
            kind: EndKind::BranchEnd,
            bracket: (w_in, w_out),
            crossing_root,
            checks: Vec::new(),
            confirmed: false,
            jump: None,
            brent_evaluations: 0,
        })
    }
}
