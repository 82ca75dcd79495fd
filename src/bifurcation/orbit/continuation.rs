//! Continuation of periodic orbits in one parameter `p` by pseudo-arclength (Keller; AUTO,
//! Doedel; DDE-BIFTOOL's `br_contn`, Engelborghs et al. TW-330 §5).
//!
//! The unknowns are `y = (u_0, ..., u_{Lm-1}, T, p)`; the equations the collocation system
//! and phase condition `F(y) = 0` of [`super::collocation`] (the phase against the previous
//! point) plus the pseudo-arclength condition `<t, y - (y_0 + h t)>_W = 0`, `t` the unit
//! tangent at the previous point `y_0`, `h` the step. The inner product weighs the values by
//! `1 / (L m)` (a quadrature of `int_0^1 |u|^2 ds`, so the mesh size does not change the
//! geometry) and `T`, `p` by 1. The tangent is the null vector of the extended Jacobian
//! `[F_u F_T F_p]`, `F_p` by central differences of `F` in `p` (the system rebuilt with
//! [`NonlinearSystem::with_parameter`], so `p` may be a delay), oriented along the previous
//! tangent. The step grows after quick corrections, shrinks after slow or failed ones, and the
//! continuation stops at `to` (landed on exactly by a fixed-parameter correction), when the
//! step falls below its minimum (with a note saying why), or at the point cap.
//!
//! Special points between consecutive points:
//! - a fold of cycles where the `p`-component of the tangent changes sign;
//! - a period doubling where the number of real multipliers below -1 changes;
//! - a torus (Neimark-Sacker) bifurcation where the number of non-real multipliers outside the
//!   unit circle changes.
//!
//! Each is located by the Illinois variant of regula falsi on the step length `sigma` from
//! the earlier point (each trial a pseudo-arclength correction), on the tangent's
//! `p`-component, on `mu + 1` of the real multiplier nearest -1, or on `|mu| - 1` of the
//! non-real multiplier nearest the unit circle.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use super::collocation::{
    assemble, check, check_collapse, correct, newton, unknowns, OrbitOptions,
};
use super::error::{invalid, OrbitError};
use super::floquet::{floquet, Floquet};
use super::mesh::adapt_mesh;
use super::profile::PeriodicOrbit;
use crate::nonlinear::NonlinearSystem;

/// A kind of multiplier crossing: its count of multipliers beyond the crossing, and the
/// indicator whose zero is the crossing.
type Detector = (OrbitSpecialKind, fn(&Floquet) -> Option<f64>);

/// A distance of the trivial multiplier from 1 above which the multipliers are too inaccurate
/// to detect crossings of the unit circle (near a homoclinic orbit on too coarse a mesh, say).
pub const UNRELIABLE_TRIVIAL_ERROR: f64 = 1e-3;

/// The largest number of points of a branch.
pub const MAX_POINTS: usize = 100_000;

/// Options of [`continue_orbits`].
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuationOptions {
    /// Newton's method of every correction.
    pub orbit: OrbitOptions,
    /// The first step (in the weighted norm of the module documentation).
    pub initial_step: f64,
    /// The step below which the continuation gives up.
    pub min_step: f64,
    /// The largest step.
    pub max_step: f64,
    /// The most points on the branch (landed points included).
    pub max_points: usize,
    /// Adapt the mesh ([`adapt_mesh()`]) every this many steps; 0 never.
    pub adapt_every: usize,
    /// Compute the Floquet multipliers of every point (needed for the stability and the period
    /// doubling and torus points).
    pub floquet: bool,
    /// Locate the special points (otherwise they are reported at the later point of the step).
    pub locate: bool,
    /// The relative step of the central differences in the parameter.
    pub parameter_step: f64,
}

impl Default for ContinuationOptions {
    fn default() -> Self {
        ContinuationOptions {
            orbit: OrbitOptions::default(),
            initial_step: 0.05,
            min_step: 1e-6,
            max_step: 0.5,
            max_points: 200,
            adapt_every: 5,
            floquet: true,
            locate: true,
            parameter_step: 1e-6,
        }
    }
}

/// A point of a branch.
#[derive(Debug, Clone, PartialEq)]
pub struct OrbitPoint {
    /// The orbit (its parameter is the branch parameter's value).
    pub orbit: PeriodicOrbit,
    /// Its multipliers, when computed (and when their computation succeeded).
    pub floquet: Option<Floquet>,
    /// [`Floquet::stable`], `None` when undecided or not computed.
    pub stable: Option<bool>,
}

/// The kinds of special points on a branch of periodic orbits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OrbitSpecialKind {
    /// A fold (saddle-node) of cycles: the branch turns back in the parameter.
    Fold,
    /// A period doubling (flip): a real multiplier crosses -1.
    PeriodDoubling,
    /// A torus (Neimark-Sacker) bifurcation: a non-real pair crosses the unit circle.
    Torus,
}

/// A special point of a branch.
#[derive(Debug, Clone, PartialEq)]
pub struct OrbitSpecialPoint {
    /// Its kind.
    pub kind: OrbitSpecialKind,
    /// The parameter value.
    pub parameter: f64,
    /// The period there.
    pub period: f64,
    /// Whether it was located (otherwise the values are those of the later point of the step).
    pub located: bool,
}

/// A branch of periodic orbits.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OrbitBranch {
    /// The points in the order of the continuation.
    pub points: Vec<OrbitPoint>,
    /// The special points found, in order.
    pub special_points: Vec<OrbitSpecialPoint>,
    /// Why the continuation stopped when it did not reach `to`, and other remarks.
    pub notes: Vec<String>,
}

/// Continues `start` (an orbit of `system` at `parameter = start.parameter`, or a guess of one)
/// in `parameter` towards `to`, landing exactly on `to` and on every value of `at` the branch
/// crosses. The start is first corrected with the parameter free and its projection on its own
/// oscillation fixed (so a guess from [`PeriodicOrbit::from_hopf`] at the Hopf parameter itself
/// converges to the orbit of that amplitude); the first step goes towards `to`.
///
/// Never fails: invalid input, a failed start or a continuation that cannot go on end the
/// branch with a note in [`OrbitBranch::notes`].
pub fn continue_orbits(
    system: &NonlinearSystem,
    parameter: &str,
    start: PeriodicOrbit,
    to: f64,
    at: &[f64],
    options: &ContinuationOptions,
) -> OrbitBranch {
    let mut branch = OrbitBranch::default();
    let continuer = Continuer {
        base: system,
        name: parameter,
        options,
    };
    if let Err(e) = continuer.run(start, to, at, &mut branch) {
        branch.notes.push(format!("stopped: {e}"));
    }
    branch
}

struct Continuer<'a> {
    base: &'a NonlinearSystem,
    name: &'a str,
    options: &'a ContinuationOptions,
}

fn validate(options: &ContinuationOptions, to: f64, at: &[f64]) -> Result<(), OrbitError> {
    options.orbit.validate()?;
    let steps = [options.min_step, options.initial_step, options.max_step];
    if !steps.iter().all(|h| h.is_finite() && *h > 0.0)
        || options.min_step > options.initial_step
        || options.initial_step > options.max_step
    {
        return Err(invalid(
            "steps",
            "need 0 < min_step <= initial_step <= max_step, finite",
        ));
    }
    if options.max_points == 0 || options.max_points > MAX_POINTS {
        return Err(invalid(
            "max_points",
            format!("must be in 1..={MAX_POINTS}"),
        ));
    }
    if !(options.parameter_step.is_finite() && options.parameter_step > 0.0) {
        return Err(invalid("parameter_step", "must be finite and positive"));
    }
    if !to.is_finite() || at.iter().any(|v| !v.is_finite()) {
        return Err(invalid("to, at", "parameter values must be finite"));
    }
    Ok(())
}

/// The weight of unknown `i` of `y = (u, T, p)` in the inner product.
fn weight(i: usize, values: usize) -> f64 {
    if i < values {
        1.0 / values as f64
    } else {
        1.0
    }
}

fn dot(a: &DVector<f64>, b: &DVector<f64>, values: usize) -> f64 {
    a.iter()
        .zip(b.iter())
        .enumerate()
        .map(|(i, (x, y))| weight(i, values) * x * y)
        .sum()
}

fn normalised(mut t: DVector<f64>, values: usize) -> DVector<f64> {
    let norm = dot(&t, &t, values).sqrt();
    t /= norm;
    t
}

/// `(u, T, p)` of an orbit.
fn state(orbit: &PeriodicOrbit) -> DVector<f64> {
    let z = unknowns(orbit);
    let len = z.len();
    let mut y = z.resize_vertically(len + 1, 0.0);
    y[len] = orbit.parameter;
    y
}

/// The orbit `base + sigma * direction` (same mesh).
fn shifted(base: &PeriodicOrbit, direction: &DVector<f64>, sigma: f64) -> PeriodicOrbit {
    let mut o = base.clone();
    let n = o.dim();
    let np = o.points();
    for q in 0..np {
        for a in 0..n {
            o.values[q][a] += sigma * direction[q * n + a];
        }
    }
    o.values[np] = o.values[0].clone();
    o.period += sigma * direction[np * n];
    o.parameter += sigma * direction[np * n + 1];
    o
}

fn real(z: &Complex64) -> bool {
    z.im.abs() <= 1e-10 * z.norm().max(1.0)
}

fn flip_indicator(f: &Floquet) -> Option<f64> {
    f.nontrivial()
        .iter()
        .filter(|z| real(z) && z.re < 0.0)
        .map(|z| z.re + 1.0)
        .min_by(|a, b| a.abs().total_cmp(&b.abs()))
}

fn torus_indicator(f: &Floquet) -> Option<f64> {
    f.nontrivial()
        .iter()
        .filter(|z| !real(z))
        .map(|z| z.norm() - 1.0)
        .min_by(|a, b| a.abs().total_cmp(&b.abs()))
}

impl Continuer<'_> {
    fn system(&self, p: f64) -> Result<NonlinearSystem, OrbitError> {
        Ok(self.base.with_parameter(self.name, p)?)
    }

    /// The residual `(F, phase, 0)` and, when asked, the Jacobian `[F_u F_T F_p; phase; 0]`
    /// (the last row left for the caller).
    fn extended(
        &self,
        orbit: &PeriodicOrbit,
        reference: &PeriodicOrbit,
        jacobian: bool,
    ) -> Result<(DVector<f64>, Option<DMatrix<f64>>), OrbitError> {
        let p = orbit.parameter;
        let (r, mut j) = assemble(&self.system(p)?, orbit, reference, jacobian, 1);
        if let Some(jm) = j.as_mut() {
            let d = self.options.parameter_step * p.abs().max(1.0);
            let plus = assemble(&self.system(p + d)?, orbit, reference, false, 1).0;
            let minus = assemble(&self.system(p - d)?, orbit, reference, false, 1).0;
            let col = r.len() - 1;
            for i in 0..col {
                jm[(i, col)] = (plus[i] - minus[i]) / (2.0 * d);
            }
        }
        Ok((r, j))
    }

    /// The unit tangent at `orbit`, oriented along `orient`.
    fn tangent(
        &self,
        orbit: &PeriodicOrbit,
        reference: &PeriodicOrbit,
        orient: &DVector<f64>,
    ) -> Result<DVector<f64>, OrbitError> {
        let values = orbit.points() * orbit.dim();
        let (_, j) = self.extended(orbit, reference, true)?;
        let mut j = j.unwrap_or_else(|| DMatrix::zeros(0, 0));
        let last = j.nrows() - 1;
        for i in 0..=last {
            j[(last, i)] = weight(i, values) * orient[i];
        }
        let mut rhs = DVector::zeros(last + 1);
        rhs[last] = 1.0;
        let t = j.lu().solve(&rhs).ok_or_else(|| OrbitError::Newton {
            iterations: 0,
            residual: 0.0,
            reason: "singular extended Jacobian (tangent)".into(),
        })?;
        if t.iter().any(|v| !v.is_finite()) {
            return Err(OrbitError::Newton {
                iterations: 0,
                residual: 0.0,
                reason: "non-finite tangent".into(),
            });
        }
        Ok(normalised(t, values))
    }

    /// Pseudo-arclength correction of `predicted` on the hyperplane through it orthogonal to
    /// `tangent`; returns the orbit and Newton's iteration count.
    fn corrector(
        &self,
        predicted: &PeriodicOrbit,
        tangent: &DVector<f64>,
        reference: &PeriodicOrbit,
    ) -> Result<(PeriodicOrbit, usize), OrbitError> {
        let values = predicted.points() * predicted.dim();
        let y0 = state(predicted);
        let mut orbit = predicted.clone();
        let iterations = newton(&self.options.orbit, &mut orbit, true, |o, jacobian| {
            let (mut r, mut j) = self.extended(o, reference, jacobian)?;
            let y = state(o);
            let last = r.len() - 1;
            r[last] = (0..=last)
                .map(|i| weight(i, values) * tangent[i] * (y[i] - y0[i]))
                .sum();
            if let Some(jm) = j.as_mut() {
                for i in 0..=last {
                    jm[(last, i)] = weight(i, values) * tangent[i];
                }
            }
            Ok((r, j))
        })?;
        check_collapse(&orbit, &self.options.orbit)?;
        Ok((orbit, iterations))
    }

    fn point(&self, orbit: PeriodicOrbit, notes: &mut Vec<String>) -> OrbitPoint {
        let floquet = if self.options.floquet {
            match self
                .system(orbit.parameter)
                .and_then(|s| floquet(&s, &orbit))
            {
                Ok(f) => Some(f),
                Err(e) => {
                    notes.push(format!(
                        "multipliers at {} = {}: {e}",
                        self.name, orbit.parameter
                    ));
                    None
                }
            }
        } else {
            None
        };
        let stable = floquet.as_ref().and_then(Floquet::stable);
        OrbitPoint {
            orbit,
            floquet,
            stable,
        }
    }

    fn run(
        &self,
        start: PeriodicOrbit,
        to: f64,
        at: &[f64],
        branch: &mut OrbitBranch,
    ) -> Result<(), OrbitError> {
        validate(self.options, to, at)?;
        let system0 = self.system(start.parameter)?;
        check(&system0, &start, 1)?;
        let values = start.points() * start.dim();
        let size = values + 2;

        // The start: parameter free, the projection on its own oscillation fixed.
        let n = start.dim();
        let np = start.points();
        let mut oscillation = DVector::zeros(size);
        for a in 0..n {
            let mean = (0..np).map(|q| start.values[q][a]).sum::<f64>() / np as f64;
            for q in 0..np {
                oscillation[q * n + a] = start.values[q][a] - mean;
            }
        }
        if dot(&oscillation, &oscillation, values) <= 0.0 {
            return Err(OrbitError::Collapsed {
                amplitude: 0.0,
                threshold: self.options.orbit.min_amplitude,
            });
        }
        let oscillation = normalised(oscillation, values);
        let (mut y, _) = self.corrector(&start, &oscillation, &start)?;
        let direction = if to >= y.parameter { 1.0 } else { -1.0 };
        let mut along_p = DVector::zeros(size);
        along_p[size - 1] = direction;
        let mut t = self.tangent(&y, &y, &along_p)?;
        let first = self.point(y.clone(), &mut branch.notes);
        let mut floquet_prev = first.floquet.clone();
        let mut unreliable_crossings = 0usize;
        branch.points.push(first);
        if y.parameter == to {
            return Ok(());
        }
        let mut targets: Vec<f64> = at.to_vec();
        targets.push(to);

        let o = self.options;
        let mut h = o.initial_step;
        let mut steps = 0usize;
        let mut attempts = 0usize;
        while branch.points.len() < o.max_points {
            attempts += 1;
            if attempts > 20 * o.max_points {
                branch.notes.push("too many rejected steps".into());
                return Ok(());
            }
            let predicted = shifted(&y, &t, h);
            let outcome = self
                .corrector(&predicted, &t, &y)
                .and_then(|(ynew, it)| Ok((self.tangent(&ynew, &y, &t)?, ynew, it)));
            let (t_new, ynew, iterations) = match outcome {
                Ok((t_new, ynew, it)) if dot(&t_new, &t, values) > 0.5 => (t_new, ynew, it),
                Ok(_) | Err(_) if h * 0.5 >= o.min_step => {
                    h *= 0.5;
                    continue;
                }
                Ok(_) => {
                    branch.notes.push(format!(
                        "stopped at {} = {}: the tangent turns by more than 60 degrees even at the minimum step",
                        self.name, y.parameter
                    ));
                    return Ok(());
                }
                Err(e) => {
                    branch.notes.push(format!(
                        "stopped at {} = {}: the corrector fails at the minimum step {:e}: {e}",
                        self.name, y.parameter, h
                    ));
                    return Ok(());
                }
            };
            steps += 1;

            // Landings on `at` and `to` crossed by this step, in the order of the step.
            let (p0, p1) = (y.parameter, ynew.parameter);
            let mut crossed: Vec<f64> = targets
                .iter()
                .copied()
                .filter(|&v| v != p0 && (p0 - v) * (p1 - v) <= 0.0)
                .collect();
            crossed.sort_by(|a, b| (a - p0).abs().total_cmp(&(b - p0).abs()));
            crossed.dedup();
            let mut landed = Vec::new();
            let mut reached_to = false;
            for &v in &crossed {
                let theta = (v - p0) / (p1 - p0);
                let mut guess = shifted(&y, &(state(&ynew) - state(&y)), theta);
                guess.parameter = v;
                match self.system(v).and_then(|s| correct(&s, &guess, &o.orbit)) {
                    Ok(mut orbit) => {
                        orbit.parameter = v;
                        landed.push(orbit);
                    }
                    Err(e) => branch
                        .notes
                        .push(format!("landing on {} = {v} failed: {e}", self.name)),
                }
                if v == to {
                    reached_to = true;
                    break;
                }
            }

            let mut ynew = ynew;
            let mut t_new = t_new;
            if !reached_to && o.adapt_every > 0 && steps.is_multiple_of(o.adapt_every) {
                match self
                    .system(ynew.parameter)
                    .and_then(|s| adapt_mesh(&s, &ynew, &o.orbit))
                {
                    Ok(adapted) => {
                        let orient = resampled_tangent(&ynew, &t_new, &adapted);
                        match self.tangent(&adapted, &adapted, &orient) {
                            Ok(ta) => {
                                ynew = adapted;
                                t_new = ta;
                            }
                            Err(e) => branch.notes.push(format!(
                                "mesh adaptation at {} = {} skipped: {e}",
                                self.name, ynew.parameter
                            )),
                        }
                    }
                    Err(e) => branch.notes.push(format!(
                        "mesh adaptation at {} = {} skipped: {e}",
                        self.name, ynew.parameter
                    )),
                }
            }
            let new_point = self.point(ynew.clone(), &mut branch.notes);

            // Special points between y and ynew.
            let mut found = Vec::new();
            let tp = |v: &DVector<f64>| v[size - 1];
            if tp(&t) * tp(&t_new) < 0.0 {
                found.push(self.special(
                    OrbitSpecialKind::Fold,
                    (&y, &t, h),
                    (tp(&t), tp(&t_new)),
                    &new_point.orbit,
                    &|o: &PeriodicOrbit| Ok(tp(&self.tangent(o, &y, &t)?)),
                    &mut branch.notes,
                ));
            }
            if let (Some(f0), Some(f1)) = (&floquet_prev, &new_point.floquet) {
                let with_multipliers = |ind: fn(&Floquet) -> Option<f64>| {
                    move |o: &PeriodicOrbit| -> Result<f64, OrbitError> {
                        let f = floquet(&self.system(o.parameter)?, o)?;
                        ind(&f).ok_or_else(|| OrbitError::Floquet {
                            message: "no multiplier of the kind".into(),
                        })
                    }
                };
                // A crossing changes the number of nontrivial multipliers outside the unit
                // circle; the multiplier nearest the circle says which kind. (Counting real
                // multipliers below -1 alone would also change when two of them collide and
                // leave the real axis outside the circle, which is no bifurcation.)
                let outside =
                    |f: &Floquet| f.nontrivial().iter().filter(|z| z.norm() > 1.0).count();
                let reliable = f0.trivial_error.max(f1.trivial_error) <= UNRELIABLE_TRIVIAL_ERROR;
                if outside(f0) != outside(f1) && !reliable {
                    if unreliable_crossings == 0 {
                        branch.notes.push(format!(
                            "from {} = {} the trivial multiplier is {:.1e} from 1: the multipliers are too inaccurate to report crossings of the unit circle (refine the mesh with --intervals)",
                            self.name,
                            new_point.orbit.parameter,
                            f0.trivial_error.max(f1.trivial_error)
                        ));
                    }
                    unreliable_crossings += 1;
                } else if outside(f0) != outside(f1) {
                    let nearest = f1
                        .nontrivial()
                        .into_iter()
                        .min_by(|a, b| (a.norm() - 1.0).abs().total_cmp(&(b.norm() - 1.0).abs()));
                    let kind: Option<Detector> = match nearest {
                        Some(z) if real(&z) && z.re < 0.0 => {
                            Some((OrbitSpecialKind::PeriodDoubling, flip_indicator))
                        }
                        Some(z) if !real(&z) => Some((OrbitSpecialKind::Torus, torus_indicator)),
                        _ => None,
                    };
                    match kind {
                        Some((kind, ind)) => {
                            let values = (ind(f0).unwrap_or(f64::NAN), ind(f1).unwrap_or(f64::NAN));
                            found.push(self.special(
                                kind,
                                (&y, &t, h),
                                values,
                                &new_point.orbit,
                                &with_multipliers(ind),
                                &mut branch.notes,
                            ));
                        }
                        None => {
                            if !found.iter().any(|s| s.kind == OrbitSpecialKind::Fold) {
                                branch.notes.push(format!(
                                    "a real multiplier crosses +1 near {} = {} without a fold of cycles (a branch point of cycles): not located",
                                    self.name, new_point.orbit.parameter
                                ));
                            }
                        }
                    }
                }
            }
            let beyond = |p: f64| reached_to && (p - to) * direction > 0.0;
            branch
                .special_points
                .extend(found.into_iter().filter(|s| !beyond(s.parameter)));

            for orbit in landed {
                if branch.points.len() < o.max_points {
                    let point = self.point(orbit, &mut branch.notes);
                    branch.points.push(point);
                }
            }
            if reached_to {
                return Ok(());
            }
            if branch.points.len() >= o.max_points {
                break;
            }
            floquet_prev = new_point.floquet.clone();
            branch.points.push(new_point);
            y = ynew;
            t = t_new;
            if iterations <= 4 {
                h = (1.3 * h).min(o.max_step);
            } else if iterations >= 7 {
                h = (0.5 * h).max(o.min_step);
            }
        }
        branch.notes.push(format!(
            "stopped at the point limit {} before {} = {to}",
            o.max_points, self.name
        ));
        Ok(())
    }

    /// Locates a special point between `y` (step 0, indicator `values.0`) and the corrected
    /// point at step `h` (indicator `values.1`) by the Illinois method; on failure reports it at
    /// `later` unlocated, with a note.
    fn special(
        &self,
        kind: OrbitSpecialKind,
        (y, t, h): (&PeriodicOrbit, &DVector<f64>, f64),
        values: (f64, f64),
        later: &PeriodicOrbit,
        indicator: &dyn Fn(&PeriodicOrbit) -> Result<f64, OrbitError>,
        notes: &mut Vec<String>,
    ) -> OrbitSpecialPoint {
        let unlocated = OrbitSpecialPoint {
            kind,
            parameter: later.parameter,
            period: later.period,
            located: false,
        };
        if !self.options.locate {
            return unlocated;
        }
        let (mut a, mut fa, mut b, mut fb) = (0.0, values.0, h, values.1);
        if !(fa.is_finite() && fb.is_finite()) || fa * fb > 0.0 {
            notes.push(format!(
                "{kind:?} near {} = {}: not bracketed by its indicator, not located",
                self.name, later.parameter
            ));
            return unlocated;
        }
        let mut side = 0;
        let mut best: Option<PeriodicOrbit> = None;
        for _ in 0..60 {
            let sigma = if fb != fa {
                (a * fb - b * fa) / (fb - fa)
            } else {
                0.5 * (a + b)
            };
            let trial = self
                .corrector(&shifted(y, t, sigma), t, y)
                .and_then(|(o, _)| Ok((indicator(&o)?, o)));
            let (fs, o) = match trial {
                Ok(v) => v,
                Err(e) => {
                    notes.push(format!(
                        "{kind:?} near {} = {}: location failed ({e})",
                        self.name, later.parameter
                    ));
                    return unlocated;
                }
            };
            best = Some(o);
            if fs == 0.0 || (b - a).abs() < 1e-10 * (1.0 + h) || fs.abs() < 1e-13 {
                break;
            }
            if fs * fb > 0.0 {
                b = sigma;
                fb = fs;
                if side == -1 {
                    fa *= 0.5;
                }
                side = -1;
            } else {
                a = sigma;
                fa = fs;
                if side == 1 {
                    fb *= 0.5;
                }
                side = 1;
            }
        }
        match best {
            Some(o) => OrbitSpecialPoint {
                kind,
                parameter: o.parameter,
                period: o.period,
                located: true,
            },
            None => unlocated,
        }
    }
}

/// The tangent `t` (on `old`'s mesh) with its values interpolated onto `new`'s mesh.
fn resampled_tangent(old: &PeriodicOrbit, t: &DVector<f64>, new: &PeriodicOrbit) -> DVector<f64> {
    let n = old.dim();
    let np = old.points();
    let mut profile = old.clone();
    for q in 0..=np {
        for a in 0..n {
            profile.values[q][a] = t[(q % np) * n + a];
        }
    }
    let moved = profile.resampled(new.mesh.clone(), new.degree);
    let mut out = state(&moved);
    let len = out.len();
    out[len - 2] = t[np * n];
    out[len - 1] = t[np * n + 1];
    out
}
