//! Stability sweeps of the paper's resonator over the tuned frequency: the certified spectral
//! abscissa of the coupled system at each `wbar` (`w = wbar sqrt(k_a/J_a)`), and the maximal
//! stable intervals with refined, doubly confirmed ends.
//!
//! This is the resonator's shorthand (`dde sweep --variant`) of the general engine
//! [`crate::study::sweep`], run on the family `wbar -> coupled system tuned at wbar` (`None`
//! where the delay branch does not exist); what follows is that engine's method in the
//! resonator's words.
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
//! (argmin's `BrentRoot`) on `a(wbar) = 0`, `a` the spectral abscissa, to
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

use std::time::Instant;

use num_complex::Complex64;
use spectral::roots::Problem;

use crate::coupled::CoupledSystem;
use crate::error::{Error, ModelError};
use crate::params::Parameters;
use crate::stability::{abscissa_with_guesses, Abscissa, AbscissaMethod};
use crate::study::sweep as engine;
use crate::tuning::{self, Variant};

pub use crate::study::sweep::{EndCheck, EndKind, Side, SweepOptions, MAX_POINTS};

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
    /// The checks by both methods on both sides (empty unless a crossing); their `value` is
    /// `wbar`.
    pub checks: Vec<EndCheck>,
    /// True when every check passes (a crossing confirmed by both methods).
    pub confirmed: bool,
    /// `Some((inside, outside))` abscissae when the abscissa jumps across zero at the end instead
    /// of crossing continuously (see the module docs).
    pub jump: Option<(f64, f64)>,
    /// Abscissa evaluations by Brent.
    pub brent_evaluations: u64,
}

impl IntervalEnd {
    /// The engine's form of this end (`value` is `wbar`).
    pub fn to_end(&self) -> engine::End {
        engine::End {
            value: self.wbar,
            kind: self.kind,
            bracket: self.bracket,
            crossing_root: self.crossing_root,
            checks: self.checks.clone(),
            confirmed: self.confirmed,
            jump: self.jump,
            brent_evaluations: self.brent_evaluations,
        }
    }
}

impl From<engine::End> for IntervalEnd {
    fn from(e: engine::End) -> Self {
        IntervalEnd {
            wbar: e.value,
            kind: e.kind,
            bracket: e.bracket,
            crossing_root: e.crossing_root,
            checks: e.checks,
            confirmed: e.confirmed,
            jump: e.jump,
            brent_evaluations: e.brent_evaluations,
        }
    }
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
    /// The crossings at the refined ends (parameter `wbar`).
    pub crossings: Vec<engine::Crossing>,
    /// Time and work.
    pub stats: SweepStats,
}

/// The coupled system tuned at `wbar` as a root problem; `Ok(Err(tau))` when the branch does not
/// exist there (with the negative delay it would have).
///
/// # Errors
/// Invalid parameters or tuning other than a missing branch, or an overflowing expansion.
pub fn problem_at(
    params: &Parameters,
    variant: Variant,
    alpha: f64,
    branch: u32,
    wbar: f64,
) -> Result<Result<Problem, f64>, Error> {
    let omega = wbar * params.natural_frequency();
    let t = match tuning::tune(params, variant, omega, alpha, branch) {
        Ok(t) => t,
        Err(ModelError::NegativeDelayBranch { tau, .. }) => return Ok(Err(tau)),
        Err(e) => return Err(e.into()),
    };
    // The checked expansion: an overflow is an error, not a panic in `from_system`.
    Ok(Ok(CoupledSystem::new(*params, t).try_root_problem()?))
}

/// The resonator family `wbar -> problem` of the engine [`crate::study::sweep`].
pub fn family(
    params: Parameters,
    variant: Variant,
    alpha: f64,
    branch: u32,
) -> impl Fn(f64) -> Result<Option<Problem>, Error> + Sync {
    move |wbar| Ok(problem_at(&params, variant, alpha, branch, wbar)?.ok())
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
    match problem_at(params, variant, alpha, branch, wbar)? {
        Err(tau) => Ok(Err(tau)),
        Ok(problem) => Ok(Ok(abscissa_with_guesses(&problem, method, guesses)?)),
    }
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
    engine::grid(wbar_min, wbar_max, points)
}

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
    let fam = family(*params, variant, alpha, branch);
    let start = Instant::now();
    let indices: Vec<usize> = (0..points).collect();
    let pts = engine::points(&fam, wbar_min, wbar_max, points, &indices, options, &|_| {})?;
    let points_s = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let s = engine::finish(&fam, pts, options)?;
    let refine_s = start.elapsed().as_secs_f64();
    let wn = params.natural_frequency();
    let points: Vec<SweepPoint> = s
        .points
        .into_iter()
        .map(|p| {
            let omega = p.value * wn;
            let tau = tuning::tune(params, variant, omega, alpha, branch).map_or_else(
                |e| match e {
                    ModelError::NegativeDelayBranch { tau, .. } => tau,
                    _ => f64::NAN,
                },
                |t| t.tau,
            );
            SweepPoint {
                wbar: p.value,
                omega,
                tau,
                abscissa: p.abscissa,
                rightmost: p.rightmost,
                certified: p.certified,
                stable: p.stable,
                warm_started: p.warm_started,
                evaluations: p.evaluations,
            }
        })
        .collect();
    let stats = SweepStats {
        points_s,
        refine_s,
        evaluations: points.iter().map(|p| p.evaluations).sum(),
        warm_starts: points.iter().filter(|p| p.warm_started).count(),
        cold_starts: points
            .iter()
            .filter(|p| p.branch_exists() && !p.warm_started)
            .count(),
    };
    Ok(Sweep {
        params: *params,
        variant,
        alpha,
        branch,
        points,
        stable_intervals: s
            .stable_intervals
            .into_iter()
            .map(|i| StableInterval {
                lo: i.lo.into(),
                hi: i.hi.into(),
            })
            .collect(),
        crossings: s.crossings,
        stats,
    })
}
