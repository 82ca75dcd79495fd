//! Bifurcation analysis of nonlinear delay systems (`[nonlinear_system]` files): branches of
//! equilibria in one parameter with the certified stability of every point, their Hopf points
//! and folds located by Newton on the defining systems, and each Hopf point's first Lyapunov
//! coefficient (the direction of the bifurcation).
//!
//! - [`mod@branch`]: pseudo-arclength continuation of `f(x, ..., x; p) = 0`.
//! - [`mod@characteristic`]: `Delta(lambda)` of the linearisation at a point and null vectors.
//! - [`mod@special`]: the Hopf and fold defining systems.
//! - [`mod@normal_form`]: the first Lyapunov coefficient of a Hopf point.
//! - [`mod@curve`]: Hopf points and folds continued in two parameters.
//! - [`orbit`]: periodic orbits by orthogonal collocation, their Floquet multipliers, and their
//!   continuation in a parameter, started from a Hopf point.
//! - [`continue_equilibria`] (here): the branch, the stability of each point, the special points
//!   between points whose certified counts of unstable roots differ.
//!
//! The methods follow DDE-BIFTOOL (Engelborghs, Luzyanina & Roose, *ACM Trans. Math. Softw.* 28
//! (2002) 1-21; Sieber, Engelborghs, Luzyanina, Samaey & Roose, DDE-BIFTOOL manual,
//! arXiv:1406.7144), with one difference: stability is the crate's certified verdict (the
//! argument principle), not an eigenvalue approximation, so a point near a crossing says it is
//! undecided instead of guessing.

pub mod branch;
pub mod characteristic;
pub mod curve;
pub mod error;
pub mod normal_form;
pub mod orbit;
pub mod special;
#[cfg(test)]
mod tests;

use num_complex::Complex64;
use spectral::roots::argument::{count_roots_symmetric, ArgumentOptions};
use spectral::roots::rightmost::root_modulus_bound;
use spectral::roots::Problem as RootProblem;

pub use branch::{BranchPoint, ContinuationOptions, Family};
pub use curve::{follow_curve, CurvePoint, Plane, SpecialCurve};
pub use error::BifurcationError;
pub use normal_form::{hopf_normal_form, HopfNormalForm};
pub use special::{locate_fold, locate_hopf, FoldPoint, HopfPoint};

use crate::nonlinear::{linearise, NonlinearSystem};
use crate::stability::{abscissa_with_guesses, AbscissaMethod};

/// A point of a branch with the certified stability of its linearisation.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalysedPoint {
    /// The point.
    pub point: BranchPoint,
    /// The spectral abscissa of the linearisation (`None` when it could not be computed).
    pub abscissa: Option<f64>,
    /// Its error bound.
    pub abscissa_error: Option<f64>,
    /// Whether the abscissa is certified.
    pub certified: bool,
    /// The verdict: `None` when undecided.
    pub stable: Option<bool>,
    /// The certified number of roots with `Re s > 0` (conjugates and multiplicities counted);
    /// `None` when undecided (a root on or near the imaginary axis, or no certificate).
    pub unstable_count: Option<usize>,
    /// The rightmost roots located (`Im >= 0`), for the special-point guesses.
    pub roots: Vec<Complex64>,
    /// Why a value is missing.
    pub note: Option<String>,
}

impl AnalysedPoint {
    /// A point whose stability could not be computed, with the reason.
    fn unanalysed(point: BranchPoint, note: Option<String>) -> Self {
        AnalysedPoint {
            point,
            abscissa: None,
            abscissa_error: None,
            certified: false,
            stable: None,
            unstable_count: None,
            roots: Vec::new(),
            note,
        }
    }
}

/// What kind of special point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpecialKind {
    /// A pair of roots crosses the imaginary axis.
    Hopf,
    /// The branch turns back in the parameter (a real root crosses 0).
    Fold,
}

impl SpecialKind {
    /// The JSON name.
    pub fn name(self) -> &'static str {
        match self {
            SpecialKind::Hopf => "hopf",
            SpecialKind::Fold => "fold",
        }
    }
}

/// A special point of a branch.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecialPoint {
    /// Hopf or fold.
    pub kind: SpecialKind,
    /// The parameter.
    pub parameter: f64,
    /// The equilibrium.
    pub state: Vec<f64>,
    /// For a Hopf point, the crossing frequency.
    pub omega: Option<f64>,
    /// For a Hopf point, the first Lyapunov coefficient (negative: supercritical).
    pub lyapunov: Option<f64>,
    /// For a Hopf point, the critical eigenvector; for a fold, the null vector of `F_x`.
    pub eigenvector: Vec<Complex64>,
    /// The residual of the defining system.
    pub residual: f64,
    /// The index of the branch point after which it lies.
    pub after: usize,
    /// Anything to know (a normal form that could not be computed).
    pub notes: Vec<String>,
}

/// A branch of equilibria with its stability and special points.
#[derive(Debug, Clone, PartialEq)]
pub struct EquilibriumBranch {
    /// The parameter varied.
    pub parameter: String,
    /// The points in order along the branch.
    pub points: Vec<AnalysedPoint>,
    /// Hopf points and folds, in order along the branch.
    pub special_points: Vec<SpecialPoint>,
    /// Why the branch ended where it did; special points detected but not located.
    pub notes: Vec<String>,
}

/// The stability of the linearisation of `system` at `x`.
pub fn analyse_point(
    system: &NonlinearSystem,
    point: BranchPoint,
    guesses: &[Complex64],
) -> AnalysedPoint {
    let mut out = AnalysedPoint::unanalysed(point, None);
    let problem = match linearise(system, &out.point.state)
        .map_err(|e| e.to_string())
        .and_then(|lin| RootProblem::try_from_system(lin).map_err(|e| e.to_string()))
    {
        Ok(p) => p,
        Err(e) => {
            out.note = Some(e);
            return out;
        }
    };
    let a = match abscissa_with_guesses(&problem, AbscissaMethod::Spectral, guesses) {
        Ok(a) => a,
        Err(e) => {
            out.note = Some(e.to_string());
            return out;
        }
    };
    out.abscissa = Some(a.abscissa);
    out.abscissa_error = Some(a.abscissa_error);
    out.certified = a.certified;
    out.stable = a.stable;
    out.roots = a.located.iter().map(|r| r.value).collect();
    out.unstable_count = if a.stable == Some(true) {
        Some(0)
    } else if a.stable == Some(false) {
        unstable_count(&problem)
    } else {
        None
    };
    out
}

/// The certified number of roots right of the imaginary axis, `None` when a root lies on it or
/// the count fails.
fn unstable_count(problem: &RootProblem) -> Option<usize> {
    let r = root_modulus_bound(problem, 0.0);
    if !r.is_finite() {
        return None;
    }
    let count = count_roots_symmetric(
        problem.characteristic(),
        0.0,
        r,
        r,
        &ArgumentOptions::default(),
    )
    .ok()?;
    // An edge moved off a root near the axis counts a region other than Re s > 0.
    (count.region.re_min == 0.0).then_some(count.count)
}

/// The branch of equilibria of `system` through the equilibrium near `guess` at
/// `parameter = from`, continued towards `to`; every point with its certified stability, and
/// the Hopf points and folds on it (module docs).
///
/// # Errors
/// A parameter that is not in `[parameters]`, an empty range, bad options (input errors); no
/// equilibrium at `from` (a numerical failure).
pub fn continue_equilibria(
    system: &NonlinearSystem,
    parameter: &str,
    guess: &[f64],
    from: f64,
    to: f64,
    options: &ContinuationOptions,
) -> Result<EquilibriumBranch, BifurcationError> {
    if !system.parameters().contains(parameter) {
        let known: Vec<&str> = system.parameters().names().collect();
        return Err(BifurcationError::Invalid {
            field: "--vary".into(),
            message: format!(
                "\"{parameter}\" is not in [parameters] (known: {})",
                known.join(", ")
            ),
        });
    }
    let family = Family { system, parameter };
    let traced = branch::trace(&family, guess, from, to, options)?;
    let mut notes = traced.notes;
    let mut points: Vec<AnalysedPoint> = Vec::with_capacity(traced.points.len());
    for point in traced.points {
        let guesses = points.last().map(|p| p.roots.clone()).unwrap_or_default();
        let analysed = match family.at(point.parameter) {
            Ok(s) => analyse_point(&s, point, &guesses),
            Err(e) => AnalysedPoint::unanalysed(point, Some(e.to_string())),
        };
        points.push(analysed);
    }
    let special_points = special_points(&family, &points, &mut notes);
    Ok(EquilibriumBranch {
        parameter: parameter.into(),
        points,
        special_points,
        notes,
    })
}

/// Interpolates the states of points `i` and `j` at weight `r` (0 at `i`).
fn between(points: &[AnalysedPoint], i: usize, j: usize, r: f64) -> (Vec<f64>, f64) {
    let (a, b) = (&points[i].point, &points[j].point);
    let x = a
        .state
        .iter()
        .zip(&b.state)
        .map(|(u, v)| u + r * (v - u))
        .collect();
    (x, a.parameter + r * (b.parameter - a.parameter))
}

/// Detects and locates the special points between consecutive decided points.
fn special_points(
    family: &Family<'_>,
    points: &[AnalysedPoint],
    notes: &mut Vec<String>,
) -> Vec<SpecialPoint> {
    let mut out = Vec::new();
    // Folds: the p-component of the tangent changes sign.
    for i in 1..points.len() {
        let (a, b) = (points[i - 1].point.tangent_p, points[i].point.tangent_p);
        if a * b < 0.0 {
            let r = a / (a - b);
            let (x, p) = between(points, i - 1, i, r);
            match locate_fold(family, &x, p) {
                Ok(f) => out.push(SpecialPoint {
                    kind: SpecialKind::Fold,
                    parameter: f.parameter,
                    state: f.state,
                    omega: None,
                    lyapunov: None,
                    eigenvector: f
                        .null_vector
                        .iter()
                        .map(|&v| Complex64::new(v, 0.0))
                        .collect(),
                    residual: f.residual,
                    after: i - 1,
                    notes: Vec::new(),
                }),
                Err(e) => notes.push(format!(
                    "a fold between p = {} and p = {} was detected but not located: {e}",
                    points[i - 1].point.parameter,
                    points[i].point.parameter
                )),
            }
        }
    }
    // Hopf points: the certified unstable count changes by an even number between decided
    // points.
    let decided: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].unstable_count.is_some())
        .collect();
    for w in decided.windows(2) {
        let (i, j) = (w[0], w[1]);
        let (ci, cj) = (
            points[i].unstable_count.unwrap_or(0),
            points[j].unstable_count.unwrap_or(0),
        );
        if ci == cj {
            continue;
        }
        let change = ci.abs_diff(cj);
        if change % 2 == 1 {
            let folded = out
                .iter()
                .any(|s| s.kind == SpecialKind::Fold && s.after >= i && s.after < j);
            if !folded {
                notes.push(format!(
                    "a real root crosses 0 between p = {} and p = {} without a fold (a branch point): not located",
                    points[i].point.parameter, points[j].point.parameter
                ));
            }
            if change == 1 {
                continue;
            }
        }
        if change > 2 {
            notes.push(format!(
                "the unstable count changes by {change} between p = {} and p = {}: only one Hopf point there is located; refine with --step",
                points[i].point.parameter, points[j].point.parameter
            ));
        }
        let (Some(si), Some(sj)) = (
            branch::critical_pair(&points[i].roots),
            branch::critical_pair(&points[j].roots),
        ) else {
            notes.push(format!(
                "a Hopf point between p = {} and p = {} was detected but no complex root was located there",
                points[i].point.parameter, points[j].point.parameter
            ));
            continue;
        };
        let r = if si.re != sj.re {
            (si.re / (si.re - sj.re)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let (x, p) = between(points, i, j, r);
        let omega = si.im + r * (sj.im - si.im);
        match locate_hopf(family, &x, p, omega) {
            Ok(h) => {
                let mut notes_h = Vec::new();
                let lyapunov = match family
                    .at(h.parameter)
                    .and_then(|s| hopf_normal_form(&s, &h.state, h.omega))
                {
                    Ok(nf) => Some(nf.lyapunov),
                    Err(e) => {
                        notes_h.push(format!("the first Lyapunov coefficient: {e}"));
                        None
                    }
                };
                out.push(SpecialPoint {
                    kind: SpecialKind::Hopf,
                    parameter: h.parameter,
                    state: h.state,
                    omega: Some(h.omega),
                    lyapunov,
                    eigenvector: h.eigenvector,
                    residual: h.residual,
                    after: i,
                    notes: notes_h,
                });
            }
            Err(e) => notes.push(format!(
                "a Hopf point between p = {} and p = {} was detected but not located: {e}",
                points[i].point.parameter, points[j].point.parameter
            )),
        }
    }
    out.sort_by_key(|s| s.after);
    out
}
