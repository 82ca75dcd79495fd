//! Branches of equilibria `F(x, p) = f(x, x, ..., x; p) = 0` by pseudo-arclength continuation
//! (Keller 1977; Allgower & Georg, *Introduction to Numerical Continuation Methods*, SIAM 2003,
//! ch. 2 and 6; Doedel's AUTO): with `y = (x, p)` and the unit tangent `t` of the branch at
//! `y_j`, the next point solves
//!
//! ```text
//! F(y) = 0,   t . (y - y_j - h t) = 0
//! ```
//!
//! by Newton from the prediction `y_j + h t`, with the exact `F_x = A0 + sum_k A_k` (symbolic)
//! and `F_p` by central differences. The tangent at the new point is the null vector of
//! `[F_x F_p]`, oriented along the old one, so the branch passes folds (where `p` turns back)
//! without a change of variables. The step `h` grows after quick convergence and shrinks after
//! slow or failed convergence or a turn of the tangent by more than
//! [`ContinuationOptions::max_turn`] (the branch's curvature).
//!
//! Every point carries the certified spectral abscissa of its linearisation
//! ([`crate::stability`]) and the certified number of roots right of the imaginary axis
//! (argument principle; `None` when undecided). A change of that count between two points is a
//! special point: by two (a complex pair) a Hopf point, by one at a turn of `p` a fold; each is
//! located by Newton on its defining system ([`super::special`]).

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use super::error::BifurcationError;
use crate::nonlinear::{equilibrium, NewtonOptions, NonlinearSystem};

/// Step control and stopping rules of a continuation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuationOptions {
    /// The first step, in arclength of `(x, p)`; `None`: a fiftieth of the parameter range.
    pub step: Option<f64>,
    /// The smallest step before the branch stops, relative to the first.
    pub min_step_ratio: f64,
    /// The largest step, relative to the first.
    pub max_step_ratio: f64,
    /// Most points on the branch.
    pub max_points: usize,
    /// Newton's tolerance on `max |F|` (relative to `1 + max |x|`).
    pub tolerance: f64,
    /// Newton iterations per corrector.
    pub max_iterations: usize,
    /// Largest angle between consecutive tangents (radians).
    pub max_turn: f64,
}

impl Default for ContinuationOptions {
    fn default() -> Self {
        Self {
            step: None,
            min_step_ratio: 1e-6,
            max_step_ratio: 4.0,
            max_points: 2_000,
            tolerance: 1e-12,
            max_iterations: 12,
            max_turn: 0.25,
        }
    }
}

/// The largest [`ContinuationOptions::max_points`] accepted.
pub const MAX_BRANCH_POINTS: usize = 100_000;

/// A point of a branch of equilibria (the stability fields are filled by
/// [`super::analyse_point`]).
#[derive(Debug, Clone, PartialEq)]
pub struct BranchPoint {
    /// The parameter value.
    pub parameter: f64,
    /// The equilibrium.
    pub state: Vec<f64>,
    /// `max |F(x, p)|` there.
    pub residual: f64,
    /// The `p`-component of the unit tangent (a sign change marks a fold).
    pub tangent_p: f64,
}

/// The parameter family `p -> system(p)` of a continuation.
#[derive(Debug, Clone)]
pub struct Family<'a> {
    /// The system at the file's parameter values.
    pub system: &'a NonlinearSystem,
    /// The parameter varied.
    pub parameter: &'a str,
}

impl Family<'_> {
    /// The system at `p`.
    ///
    /// # Errors
    /// As [`NonlinearSystem::with_parameter`].
    pub fn at(&self, p: f64) -> Result<NonlinearSystem, BifurcationError> {
        Ok(self.system.with_parameter(self.parameter, p)?)
    }

    /// `F(x, p)`.
    ///
    /// # Errors
    /// As [`Family::at`].
    pub fn residual(&self, x: &[f64], p: f64) -> Result<Vec<f64>, BifurcationError> {
        Ok(self.at(p)?.residual(x))
    }

    /// The step of the central difference in `p` at `p`.
    pub fn difference_step(p: f64) -> f64 {
        // The cube root of the rounding unit balances truncation and rounding error.
        6e-6 * (1.0 + p.abs())
    }

    /// `[F_x F_p]` at `(x, p)`: `F_x` exact, `F_p` by central differences.
    ///
    /// # Errors
    /// As [`Family::at`].
    pub fn jacobian(&self, x: &[f64], p: f64) -> Result<DMatrix<f64>, BifurcationError> {
        let n = x.len();
        let system = self.at(p)?;
        let fx = system.equilibrium_jacobian(x);
        let dp = Self::difference_step(p);
        let plus = self.residual(x, p + dp)?;
        let minus = self.residual(x, p - dp)?;
        let mut j = DMatrix::zeros(n, n + 1);
        j.view_mut((0, 0), (n, n)).copy_from(&fx);
        for i in 0..n {
            j[(i, n)] = (plus[i] - minus[i]) / (2.0 * dp);
        }
        Ok(j)
    }
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The unit null vector of the `n x (n + 1)` matrix `j`, with positive component along `along`.
fn tangent(j: &DMatrix<f64>, along: &DVector<f64>) -> Option<DVector<f64>> {
    let n = j.nrows();
    let mut a = DMatrix::zeros(n + 1, n + 1);
    a.view_mut((0, 0), (n, n + 1)).copy_from(j);
    a.row_mut(n).copy_from(&along.transpose());
    let mut rhs = DVector::zeros(n + 1);
    rhs[n] = 1.0;
    let t = a.lu().solve(&rhs)?;
    let norm = t.norm();
    (norm.is_finite() && norm > 0.0).then(|| t / norm)
}

/// Why a branch ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Traced {
    /// The points, in order along the branch.
    pub points: Vec<BranchPoint>,
    /// Why it ended where it did, and anything the user should know.
    pub notes: Vec<String>,
}

/// The branch of equilibria through the equilibrium near `guess` at `p = from`, followed
/// towards `to` until `p` reaches `to` (landed on exactly), leaves `[from, to]` (after a fold)
/// or the step control gives up (the reason in [`Traced::notes`]).
///
/// # Errors
/// Bad options or range ([`BifurcationError::Invalid`]), no equilibrium at `from`, or a
/// singular `[F_x F_p]` there.
pub fn trace(
    family: &Family<'_>,
    guess: &[f64],
    from: f64,
    to: f64,
    options: &ContinuationOptions,
) -> Result<Traced, BifurcationError> {
    let invalid = |field: &str, message: String| BifurcationError::Invalid {
        field: field.into(),
        message,
    };
    if !(from.is_finite() && to.is_finite()) || from == to {
        return Err(invalid(
            "--vary",
            format!("the range {from}..{to} is empty or not finite"),
        ));
    }
    if options.max_points < 2 || options.max_points > MAX_BRANCH_POINTS {
        return Err(invalid(
            "max_points",
            format!(
                "{} points: between 2 and {MAX_BRANCH_POINTS}",
                options.max_points
            ),
        ));
    }
    let h0 = options.step.unwrap_or((to - from).abs() / 50.0);
    if !(h0.is_finite() && h0 > 0.0) {
        return Err(invalid("--step", format!("{h0} is not a positive number")));
    }
    let n = family.system.dim();
    let start_system = family.at(from)?;
    let x0 = equilibrium(&start_system, guess, &NewtonOptions::default())?.state;
    let direction = (to - from).signum();
    let mut e_p = DVector::zeros(n + 1);
    e_p[n] = direction;
    let j0 = family.jacobian(&x0, from)?;
    let mut t = tangent(&j0, &e_p).ok_or_else(|| {
        BifurcationError::Numerical(format!(
            "[F_x F_p] is singular at the start (p = {from}): no unique branch leaves it"
        ))
    })?;
    if t[n] * direction < 0.0 {
        t = -t;
    }
    let (lo, hi) = (from.min(to), from.max(to));
    let mut y = DVector::from_iterator(n + 1, x0.iter().copied().chain([from]));
    let mut points = vec![BranchPoint {
        parameter: from,
        state: x0.clone(),
        residual: max_abs(&start_system.residual(&x0)),
        tangent_p: t[n],
    }];
    let mut notes = Vec::new();
    let mut h = h0;
    let (h_min, h_max) = (h0 * options.min_step_ratio, h0 * options.max_step_ratio);
    while points.len() < options.max_points {
        let predicted = &y + &t * h;
        let corrected = correct(family, &predicted, &t, options);
        let accepted = match corrected {
            Ok((z, iterations)) => {
                let x: Vec<f64> = z.rows(0, n).iter().copied().collect();
                let j = family.jacobian(&x, z[n])?;
                match tangent(&j, &t) {
                    Some(t_new) if t_new.dot(&t).clamp(-1.0, 1.0).acos() <= options.max_turn => {
                        Some((z, t_new, iterations))
                    }
                    _ => None,
                }
            }
            Err(_) => None,
        };
        let Some((z, t_new, iterations)) = accepted else {
            h *= 0.5;
            if h < h_min {
                notes.push(format!(
                    "the branch stops at p = {}: the corrector did not converge (or the branch turned by more than {} rad) down to the smallest step {h_min:e}",
                    y[n], options.max_turn
                ));
                break;
            }
            continue;
        };
        let p = z[n];
        if (p - to) * direction >= 0.0 {
            // Crossed the end: land on p = to from the secant between y and z.
            let r = (to - y[n]) / (p - y[n]);
            let guess: Vec<f64> = (0..n).map(|i| y[i] + r * (z[i] - y[i])).collect();
            let system = family.at(to)?;
            match equilibrium(&system, &guess, &NewtonOptions::default()) {
                Ok(eq) => points.push(BranchPoint {
                    parameter: to,
                    residual: eq.residual,
                    state: eq.state,
                    tangent_p: t_new[n],
                }),
                Err(e) => notes.push(format!(
                    "the branch reaches p = {to} but Newton at p = {to} failed: {e}"
                )),
            }
            break;
        }
        let x: Vec<f64> = z.rows(0, n).iter().copied().collect();
        let residual = max_abs(&family.residual(&x, p)?);
        points.push(BranchPoint {
            parameter: p,
            state: x,
            residual,
            tangent_p: t_new[n],
        });
        if p < lo || p > hi {
            notes.push(format!(
                "the branch turned back and left the range [{lo}, {hi}] at p = {p}"
            ));
            break;
        }
        y = z;
        t = t_new;
        h = if iterations <= 3 {
            (h * 1.5).min(h_max)
        } else if iterations >= 7 {
            h * 0.5
        } else {
            h
        };
    }
    if points.len() >= options.max_points {
        notes.push(format!(
            "the branch stops after {} points (the most allowed)",
            options.max_points
        ));
    }
    Ok(Traced { points, notes })
}

/// Newton on `F(y) = 0, t . (y - predicted) = 0`; the corrected point and the iterations.
fn correct(
    family: &Family<'_>,
    predicted: &DVector<f64>,
    t: &DVector<f64>,
    options: &ContinuationOptions,
) -> Result<(DVector<f64>, usize), BifurcationError> {
    let n = t.len() - 1;
    let mut z = predicted.clone();
    for iteration in 1..=options.max_iterations {
        let x: Vec<f64> = z.rows(0, n).iter().copied().collect();
        let f = family.residual(&x, z[n])?;
        if f.iter().any(|v| !v.is_finite()) {
            break;
        }
        let j = family.jacobian(&x, z[n])?;
        let mut a = DMatrix::zeros(n + 1, n + 1);
        a.view_mut((0, 0), (n, n + 1)).copy_from(&j);
        a.row_mut(n).copy_from(&t.transpose());
        let mut rhs = DVector::zeros(n + 1);
        for i in 0..n {
            rhs[i] = -f[i];
        }
        rhs[n] = -t.dot(&(&z - predicted));
        let Some(dz) = a.lu().solve(&rhs) else { break };
        z += &dz;
        let scale = 1.0 + z.amax();
        if dz.amax() <= 1e-13 * scale
            || max_abs(&f) <= options.tolerance * scale && dz.amax() <= 1e-9 * scale
        {
            let x: Vec<f64> = z.rows(0, n).iter().copied().collect();
            let f = family.residual(&x, z[n])?;
            if max_abs(&f) <= options.tolerance.max(1e-14) * 100.0 * scale {
                return Ok((z, iteration));
            }
        }
    }
    Err(BifurcationError::Numerical(
        "the pseudo-arclength corrector did not converge".into(),
    ))
}

/// The root of `roots` closest to the imaginary axis with `Im > 0`.
pub(crate) fn critical_pair(roots: &[Complex64]) -> Option<Complex64> {
    roots
        .iter()
        .filter(|s| s.im > 1e-8 * (1.0 + s.norm()))
        .min_by(|a, b| a.re.abs().total_cmp(&b.re.abs()))
        .copied()
}
