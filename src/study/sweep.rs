//! One-parameter stability sweeps of any problem family `p -> problem(p)`: the certified
//! spectral abscissa `a(p)` on a grid, the maximal stable intervals with refined, doubly
//! confirmed ends, and the crossings of the imaginary axis at those ends.
//!
//! # Points
//! The grid `min .. max` ([`grid`]) is split into chunks of [`SweepOptions::chunk_size`] points
//! evaluated in parallel (rayon). Within a chunk the first point is computed cold (collocation
//! candidates) and each later point starts Newton from the previous point's located roots; the
//! certificate (the argument-principle count of `spectral::roots::rightmost`) is the same either
//! way, so a poor warm start costs time, never correctness. The chunks are fixed by the global
//! grid index, so a point's numbers do not depend on the thread count or on sharding
//! ([`crate::study::shard`]). A value where the family has no member (the family returns
//! `Ok(None)`, e.g. a resonator's delay branch with `tau < 0`) is reported as such
//! ([`Point::abscissa`] is `None`).
//!
//! # Interval ends
//! A stable interval is a maximal run of grid points with certified negative abscissa. Each end
//! that lies between a stable and an unstable grid point is refined by Brent's root finder
//! (argmin's [`BrentRoot`]) on `a(p) = 0` to [`SweepOptions::end_tolerance`] in `p`. The end is
//! then checked by both methods ([`AbscissaMethod::Spectral`] and [`AbscissaMethod::Qpmr`], which
//! share only the quasi-polynomial): at `end -+ `[`SweepOptions::confirm_offset`] (inside and
//! outside) each must be certified, negative inside and positive outside.
//!
//! The abscissa of a retarded system is continuous in the parameters, but the root pair that is
//! rightmost can change; `a` then has a kink, not a jump, and Brent still converges. A jump
//! across zero (abscissa values on both sides of the refined end that are far apart although the
//! end is within the tolerance) would mean a root entering from far away; it is detected and
//! reported in [`End::jump`], never hidden.
//!
//! Ends at the sweep's range, where the family stops existing (found by bisection on the
//! existence of a member), or next to an uncertified point are reported with their [`EndKind`]
//! and not refined by Brent.
//!
//! # Crossings
//! At a refined end the rightmost root `s* = i omega` lies on the imaginary axis: `omega > 0` a
//! conjugate pair (a Hopf point), `omega = 0` a real root through 0. Its direction is the sign
//! of `d Re s / dp` from the implicit function theorem on `h(s; p) = 0`,
//! `ds/dp = -(dh/dp) / (dh/ds)` (Hale & Verduyn Lunel, *Introduction to Functional Differential
//! Equations*, 1993, §7.2; Michiels & Niculescu, *Stability and Stabilization of Time-Delay
//! Systems*, 2007, ch. 4), `dh/ds` exact and `dh/dp` by a central difference of the family at the
//! fixed `s*` (the family is only known as a map to problems).

use argmin::core::{CostFunction, Executor, State};
use argmin::solver::brent::BrentRoot;
use num_complex::Complex64;
use rayon::prelude::*;
use spectral::roots::Problem;

use crate::error::{Error, ModelError};
use crate::stability::{abscissa_with_guesses, Abscissa, AbscissaMethod};

/// A one-parameter family of problems: `Ok(None)` where the family has no member.
pub trait Family: Sync {
    /// The problem at parameter value `p`.
    ///
    /// # Errors
    /// Whatever building the problem can fail with (bad parameters).
    fn at(&self, p: f64) -> Result<Option<Problem>, Error>;
}

impl<F> Family for F
where
    F: Fn(f64) -> Result<Option<Problem>, Error> + Sync,
{
    fn at(&self, p: f64) -> Result<Option<Problem>, Error> {
        self(p)
    }
}

/// Options of [`sweep`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepOptions {
    /// Points per chunk; within a chunk each point is warm-started from the previous one.
    pub chunk_size: usize,
    /// Use the previous point's roots as Newton starts (false: every point cold).
    pub warm_start: bool,
    /// Absolute tolerance in the parameter of the refined interval ends.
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
pub struct Point {
    /// The parameter value.
    pub value: f64,
    /// The spectral abscissa; `None` when the family has no member here.
    pub abscissa: Option<f64>,
    /// Its error bound (for a neutral member whose abscissa is the chain bound, the distance to
    /// the counted line).
    pub abscissa_error: Option<f64>,
    /// The rightmost root (`Im >= 0`), when there is one.
    pub rightmost: Option<Complex64>,
    /// True when the argument principle certified the abscissa.
    pub certified: bool,
    /// The verdict (`None`: undecided, or no member).
    pub stable: Option<bool>,
    /// Whether the point was started from the previous point's roots.
    pub warm_started: bool,
    /// Characteristic-function evaluations spent on the point.
    pub evaluations: u64,
}

impl Point {
    /// False when the family has no member at this value.
    pub fn exists(&self) -> bool {
        self.abscissa.is_some()
    }

    fn absent(value: f64) -> Self {
        Point {
            value,
            abscissa: None,
            abscissa_error: None,
            rightmost: None,
            certified: false,
            stable: None,
            warm_started: false,
            evaluations: 0,
        }
    }
}

/// What bounds a stable interval at one end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndKind {
    /// A root crosses the imaginary axis: refined by Brent, checked by both methods.
    Crossing,
    /// The end of the swept range (the interval may continue beyond it).
    RangeEnd,
    /// The family stops existing (for a resonator: its delay branch reaches `tau = 0`); found by
    /// bisection.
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
    /// Where (parameter value).
    pub value: f64,
    /// The abscissa there.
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
pub struct End {
    /// The parameter value of the end.
    pub value: f64,
    /// What bounds the interval here.
    pub kind: EndKind,
    /// The grid points bracketing the end (stable one first).
    pub bracket: (f64, f64),
    /// The rightmost root at the end (for a crossing, `Re ~ 0` and `Im` the crossing frequency).
    pub crossing_root: Option<Complex64>,
    /// The checks by both methods on both sides (empty unless a crossing).
    pub checks: Vec<EndCheck>,
    /// True when every check passes (a crossing confirmed by both methods).
    pub confirmed: bool,
    /// `Some((inside, outside))` abscissae when the abscissa jumps across zero at the end.
    pub jump: Option<(f64, f64)>,
    /// Abscissa evaluations by Brent.
    pub brent_evaluations: u64,
}

/// A maximal stable interval `[lo, hi]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Interval {
    /// The lower end.
    pub lo: End,
    /// The upper end.
    pub hi: End,
}

impl Interval {
    /// `[lo, hi]` in the parameter.
    pub fn bounds(&self) -> [f64; 2] {
        [self.lo.value, self.hi.value]
    }
}

/// A root crossing the imaginary axis at a refined interval end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// The parameter value.
    pub value: f64,
    /// `|Im s*|` of the crossing root: `> 0` a Hopf pair, `0` a real root through 0.
    pub omega: f64,
    /// `d Re s / dp` of the crossing root (module docs); `None` when not computable (a
    /// multiple root, or the family missing at `p +- dp`).
    pub speed: Option<f64>,
    /// `+1` when the root moves into the right half-plane as the parameter increases, `-1` out
    /// of it (from `speed`, else from which side of the end is stable).
    pub direction: i8,
    /// Whether both methods confirmed the end.
    pub confirmed: bool,
}

/// The result of [`sweep`].
#[derive(Debug, Clone, PartialEq)]
pub struct FamilySweep {
    /// The grid points, in increasing parameter.
    pub points: Vec<Point>,
    /// The maximal stable intervals, in increasing parameter.
    pub stable_intervals: Vec<Interval>,
    /// The crossings at the refined ends, in increasing parameter.
    pub crossings: Vec<Crossing>,
}

/// The uniform grid of `points` values from `min` to `max` (both included exactly).
pub fn grid(min: f64, max: f64, points: usize) -> Vec<f64> {
    let n = points.max(2);
    (0..n).map(|i| grid_value(min, max, n, i)).collect()
}

/// The `i`-th of the `n` values of [`grid`].
pub fn grid_value(min: f64, max: f64, n: usize, i: usize) -> f64 {
    if i == n - 1 {
        max
    } else {
        min + (max - min) * i as f64 / (n - 1) as f64
    }
}

/// The most points a sweep takes.
pub const MAX_POINTS: usize = 1_000_000;

/// Checks a range: finite, `min < max`, `2 <= points <= MAX_POINTS`; `field` names it.
///
/// # Errors
/// [`ModelError::NonFinite`], [`ModelError::InvalidRange`] or [`ModelError::PointCount`].
pub fn validate_range(field: &str, min: f64, max: f64, points: usize) -> Result<(), ModelError> {
    for (end, value) in [("min", min), ("max", max)] {
        if !value.is_finite() {
            return Err(ModelError::NonFinite {
                field: format!("{field} {end}"),
                value,
            });
        }
    }
    if min >= max {
        return Err(ModelError::InvalidRange {
            field: field.into(),
            min,
            max,
        });
    }
    if !(2..=MAX_POINTS).contains(&points) {
        return Err(ModelError::PointCount {
            field: field.into(),
            found: points,
            max: MAX_POINTS,
        });
    }
    Ok(())
}

/// The certified abscissa of the family's member at `p` by `method`, `Ok(None)` without one.
///
/// # Errors
/// Building the member, or a failure of the root finders.
pub fn abscissa_at(
    family: &dyn Family,
    p: f64,
    method: AbscissaMethod,
    guesses: &[Complex64],
) -> Result<Option<Abscissa>, Error> {
    match family.at(p)? {
        None => Ok(None),
        Some(problem) => Ok(Some(abscissa_with_guesses(&problem, method, guesses)?)),
    }
}

/// The grid points with indices `indices` (increasing) of the `n`-point grid, each chunk of
/// `options.chunk_size` consecutive global indices warm-started along itself.
///
/// # Errors
/// As [`abscissa_at`].
pub fn points(
    family: &dyn Family,
    min: f64,
    max: f64,
    n: usize,
    indices: &[usize],
    options: &SweepOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<Point>, Error> {
    let chunk = options.chunk_size.max(1);
    // Group the requested indices by their global chunk.
    let mut groups: Vec<&[usize]> = Vec::new();
    let mut start = 0;
    for k in 1..=indices.len() {
        if k == indices.len() || indices[k] / chunk != indices[start] / chunk {
            groups.push(&indices[start..k]);
            start = k;
        }
    }
    let chunks: Vec<Vec<Point>> = groups
        .par_iter()
        .map(|group| {
            let mut out = Vec::with_capacity(group.len());
            let mut guesses: Vec<Complex64> = Vec::new();
            let mut previous: Option<usize> = None;
            for &i in group.iter() {
                // A warm start only from the global predecessor, so that a shard's points equal
                // the unsharded run's.
                if previous != i.checked_sub(1) {
                    guesses.clear();
                }
                previous = Some(i);
                let value = grid_value(min, max, n, i);
                let warm = options.warm_start && !guesses.is_empty();
                let g: &[Complex64] = if warm { &guesses } else { &[] };
                let point = match abscissa_at(family, value, AbscissaMethod::Spectral, g)? {
                    Some(a) => {
                        guesses = a.located.iter().map(|r| r.value).collect();
                        Point {
                            value,
                            abscissa: Some(a.abscissa),
                            abscissa_error: Some(a.abscissa_error),
                            rightmost: a.rightmost.map(|r| r.value),
                            certified: a.certified,
                            stable: a.stable,
                            warm_started: warm,
                            evaluations: a.evaluations,
                        }
                    }
                    None => {
                        guesses.clear();
                        Point::absent(value)
                    }
                };
                out.push(point);
                progress(1);
            }
            Ok(out)
        })
        .collect::<Result<_, Error>>()?;
    Ok(chunks.into_iter().flatten().collect())
}

/// The sweep of `family` over `points` values from `min` to `max` (see the module docs).
///
/// # Errors
/// A bad range ([`validate_range`]), or as [`abscissa_at`].
pub fn sweep(
    family: &dyn Family,
    min: f64,
    max: f64,
    n: usize,
    options: &SweepOptions,
) -> Result<FamilySweep, Error> {
    validate_range("range", min, max, n)?;
    let indices: Vec<usize> = (0..n).collect();
    let pts = points(family, min, max, n, &indices, options, &|_| {})?;
    finish(family, pts, options)
}

/// The stable intervals and crossings of a complete, ordered grid of points.
///
/// # Errors
/// As [`abscissa_at`].
pub fn finish(
    family: &dyn Family,
    points: Vec<Point>,
    options: &SweepOptions,
) -> Result<FamilySweep, Error> {
    let ctx = Context {
        family,
        options: *options,
    };
    let runs = stable_runs(&points);
    let stable_intervals = runs
        .par_iter()
        .map(|&(i, j)| {
            Ok(Interval {
                lo: ctx.end(&points, i, i.checked_sub(1))?,
                hi: ctx.end(&points, j, (j + 1 < points.len()).then_some(j + 1))?,
            })
        })
        .collect::<Result<Vec<_>, Error>>()?;
    let mut crossings = Vec::new();
    for iv in &stable_intervals {
        for (end, stable_below) in [(&iv.lo, false), (&iv.hi, true)] {
            if end.kind == EndKind::Crossing {
                crossings.push(ctx.crossing(end, stable_below));
            }
        }
    }
    Ok(FamilySweep {
        points,
        stable_intervals,
        crossings,
    })
}

/// Index ranges `(first, last)` of the maximal runs of certified stable points.
fn stable_runs(points: &[Point]) -> Vec<(usize, usize)> {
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

struct Context<'a> {
    family: &'a dyn Family,
    options: SweepOptions,
}

/// `a(p)` for Brent, warm-started from the roots of the stable grid point next to the end.
/// `a(p)` for Brent. It counts its own evaluations: argmin's `cost_count` is kept only when
/// counting is switched on for the executor, and reads 0 otherwise.
struct AbscissaCost<'a> {
    family: &'a dyn Family,
    guesses: Vec<Complex64>,
    evaluations: &'a std::cell::Cell<u64>,
}

impl CostFunction for AbscissaCost<'_> {
    type Param = f64;
    type Output = f64;

    fn cost(&self, p: &f64) -> Result<f64, argmin::core::Error> {
        self.evaluations.set(self.evaluations.get() + 1);
        match abscissa_at(self.family, *p, AbscissaMethod::Spectral, &self.guesses) {
            Ok(Some(a)) => Ok(a.abscissa),
            Ok(None) => Err(argmin::core::Error::msg(format!(
                "the family has no member inside the bracket (at {p})"
            ))),
            Err(e) => Err(argmin::core::Error::msg(e.to_string())),
        }
    }
}

impl Context<'_> {
    fn abscissa(
        &self,
        p: f64,
        method: AbscissaMethod,
        guesses: &[Complex64],
    ) -> Result<Option<Abscissa>, Error> {
        abscissa_at(self.family, p, method, guesses)
    }

    /// The end of the run at stable point `inside` whose neighbour (if any) is `outside`.
    fn end(&self, points: &[Point], inside: usize, outside: Option<usize>) -> Result<End, Error> {
        let p_in = &points[inside];
        let at_grid = |kind: EndKind, other: f64| End {
            value: p_in.value,
            kind,
            bracket: (p_in.value, other),
            crossing_root: p_in.rightmost,
            checks: Vec::new(),
            confirmed: false,
            jump: None,
            brent_evaluations: 0,
        };
        let Some(outside) = outside else {
            return Ok(at_grid(EndKind::RangeEnd, p_in.value));
        };
        let p_out = &points[outside];
        if !p_out.exists() {
            return self.branch_end(p_in.value, p_out.value);
        }
        if p_out.stable != Some(false) || !self.options.refine {
            let kind = if p_out.stable.is_none() {
                EndKind::Uncertified
            } else {
                EndKind::Crossing
            };
            return Ok(at_grid(kind, p_out.value));
        }
        // Brent on a(p) = 0 between the stable and the unstable grid point.
        let guesses = self
            .abscissa(p_in.value, AbscissaMethod::Spectral, &[])?
            .map(|a| a.located.iter().map(|r| r.value).collect::<Vec<_>>())
            .unwrap_or_default();
        let (a, b) = (p_in.value.min(p_out.value), p_in.value.max(p_out.value));
        let evaluations = std::cell::Cell::new(0);
        let cost = AbscissaCost {
            family: self.family,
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
            return Ok(at_grid(EndKind::Uncertified, p_out.value));
        };
        let brent_evaluations = evaluations.get();
        let end = res
            .state()
            .get_best_param()
            .copied()
            .unwrap_or(0.5 * (a + b));
        let crossing_root = self
            .abscissa(end, AbscissaMethod::Spectral, &guesses)?
            .and_then(|a| a.rightmost.map(|r| r.value));
        // Both methods, just inside and just outside.
        let dir = if p_out.value > p_in.value { 1.0 } else { -1.0 };
        let d = self.options.confirm_offset;
        let mut checks = Vec::with_capacity(4);
        for (side, w) in [
            (Side::Inside, end - dir * d),
            (Side::Outside, end + dir * d),
        ] {
            for method in [AbscissaMethod::Spectral, AbscissaMethod::Qpmr] {
                let (abscissa, certified) = match self.abscissa(w, method, &[])? {
                    Some(a) => (a.abscissa, a.certified),
                    None => (f64::NAN, false),
                };
                checks.push(EndCheck {
                    method,
                    side,
                    value: w,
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
            / (p_out.value - p_in.value).abs();
        let expected = 2.0 * d * slope.max(1.0) * 1e3;
        let jump = ((a_out - a_in).abs() > expected).then_some((a_in, a_out));
        Ok(End {
            value: end,
            kind: EndKind::Crossing,
            bracket: (p_in.value, p_out.value),
            crossing_root,
            checks,
            confirmed,
            jump,
            brent_evaluations,
        })
    }

    /// Where the family stops existing between `w_in` (exists) and `w_out` (does not).
    fn branch_end(&self, w_in: f64, w_out: f64) -> Result<End, Error> {
        let (mut good, mut bad) = (w_in, w_out);
        while (bad - good).abs() > self.options.end_tolerance {
            let mid = 0.5 * (good + bad);
            if self.family.at(mid).is_ok_and(|m| m.is_some()) {
                good = mid;
            } else {
                bad = mid;
            }
        }
        let crossing_root = self
            .abscissa(good, AbscissaMethod::Spectral, &[])?
            .and_then(|a| a.rightmost.map(|r| r.value));
        Ok(End {
            value: good,
            kind: EndKind::BranchEnd,
            bracket: (w_in, w_out),
            crossing_root,
            checks: Vec::new(),
            confirmed: false,
            jump: None,
            brent_evaluations: 0,
        })
    }

    /// The crossing at a refined end; `stable_below`: the stable side is below the end.
    fn crossing(&self, end: &End, stable_below: bool) -> Crossing {
        let from_side: i8 = if stable_below { 1 } else { -1 };
        let Some(s) = end.crossing_root else {
            return Crossing {
                value: end.value,
                omega: f64::NAN,
                speed: None,
                direction: from_side,
                confirmed: end.confirmed,
            };
        };
        let speed = root_speed(self.family, end.value, s);
        let direction = match speed {
            Some(v) if v != 0.0 => {
                if v > 0.0 {
                    1
                } else {
                    -1
                }
            }
            _ => from_side,
        };
        Crossing {
            value: end.value,
            omega: s.im.abs(),
            speed,
            direction,
            confirmed: end.confirmed,
        }
    }
}

/// `d Re s / dp` of a simple root `s` of the member at `p` (module docs).
pub fn root_speed(family: &dyn Family, p: f64, s: Complex64) -> Option<f64> {
    let at = |q: f64| family.at(q).ok().flatten();
    let h = 1e-6 * p.abs().max(1e-3);
    let (lo, mid, hi) = (at(p - h)?, at(p)?, at(p + h)?);
    let dh_dp =
        (hi.characteristic().eval(s) - lo.characteristic().eval(s)) / Complex64::from(2.0 * h);
    let (_, dh_ds) = mid.characteristic().eval_with_derivative(s);
    if dh_ds.norm() == 0.0 || !dh_dp.is_finite() {
        return None;
    }
    let v = -(dh_dp / dh_ds).re;
    v.is_finite().then_some(v)
}
