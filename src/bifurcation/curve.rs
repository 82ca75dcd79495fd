//! Hopf points and folds continued in two parameters: the curves of a nonlinear system's
//! stability boundary in the plane of `(p1, p2)` (Kuznetsov, *Elements of Applied Bifurcation
//! Theory*, 3rd ed., ch. 10.3; the two-parameter continuation of DDE-BIFTOOL, Engelborghs,
//! Luzyanina & Roose, *ACM TOMS* 28 (2002) 1-21).
//!
//! The defining systems of [`super::special`] with both parameters free have one unknown more
//! than equations, so their solutions form curves: `G(z) = 0` with `z = (x, p1, p2, omega,
//! Re v, Im v)` for a Hopf point (`3n + 2` equations) and `z = (x, p1, p2, v)` for a fold
//! (`2n + 1` equations). Each curve is followed by pseudo-arclength continuation (the same
//! predictor, corrector and step control as [`super::branch`]) in both directions from the
//! point found on a one-parameter branch, until it leaves the box `[x_min, x_max] x
//! [y_min, y_max]` (the last point is moved onto the edge), closes on itself, or the step control
//! gives up. The Jacobian of `G` is by central differences of its exact residual; the
//! normalisation vector `c` of the null vector is renewed at every point (`c = v / |v|^2`), so
//! it never becomes orthogonal to `v`.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use super::characteristic::Linearised;
use super::error::BifurcationError;
use super::{SpecialKind, SpecialPoint};
use crate::nonlinear::NonlinearSystem;

/// The two parameters and the box of a two-parameter continuation.
#[derive(Debug, Clone)]
pub struct Plane<'a> {
    /// The system at the file's values.
    pub system: &'a NonlinearSystem,
    /// The first parameter (the branch's) and its range.
    pub x: (&'a str, f64, f64),
    /// The second parameter and its range.
    pub y: (&'a str, f64, f64),
}

impl Plane<'_> {
    fn at(&self, p1: f64, p2: f64) -> Result<NonlinearSystem, BifurcationError> {
        Ok(self
            .system
            .with_parameter(self.x.0, p1)?
            .with_parameter(self.y.0, p2)?)
    }

    fn inside(&self, p1: f64, p2: f64) -> bool {
        (self.x.1..=self.x.2).contains(&p1) && (self.y.1..=self.y.2).contains(&p2)
    }
}

/// A point of a curve.
#[derive(Debug, Clone, PartialEq)]
pub struct CurvePoint {
    /// The first parameter.
    pub x: f64,
    /// The second parameter.
    pub y: f64,
    /// The equilibrium.
    pub state: Vec<f64>,
    /// For a Hopf curve, the frequency.
    pub omega: Option<f64>,
}

/// A curve of Hopf points or folds.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecialCurve {
    /// Hopf or fold.
    pub kind: SpecialKind,
    /// The points in order along the curve.
    pub points: Vec<CurvePoint>,
    /// How each end of the curve ended.
    pub notes: Vec<String>,
}

/// Most points per direction of a curve.
pub const MAX_CURVE_POINTS: usize = 2_000;

struct System<'a> {
    plane: &'a Plane<'a>,
    kind: SpecialKind,
    n: usize,
}

impl System<'_> {
    /// The residual at `z` with the normalisation vector `c`.
    fn residual(&self, z: &[f64], c: &[Complex64]) -> Result<Vec<f64>, BifurcationError> {
        let n = self.n;
        let (x, p1, p2) = (&z[..n], z[n], z[n + 1]);
        let system = self.plane.at(p1, p2)?;
        let mut out = system.residual(x);
        match self.kind {
            SpecialKind::Hopf => {
                let omega = z[n + 2];
                let v: Vec<Complex64> = (0..n)
                    .map(|j| Complex64::new(z[n + 3 + j], z[2 * n + 3 + j]))
                    .collect();
                let dv = Linearised::at(&system, x).delta(Complex64::new(0.0, omega))
                    * DVector::from_column_slice(&v);
                out.extend(dv.iter().map(|z| z.re));
                out.extend(dv.iter().map(|z| z.im));
                let cv: Complex64 = c.iter().zip(&v).map(|(a, b)| a.conj() * b).sum();
                out.push(cv.re - 1.0);
                out.push(cv.im);
            }
            SpecialKind::Fold => {
                let v = &z[n + 2..];
                let av = system.equilibrium_jacobian(x) * DVector::from_column_slice(v);
                out.extend(av.iter());
                out.push(c.iter().zip(v).map(|(a, b)| a.re * b).sum::<f64>() - 1.0);
            }
        }
        Ok(out)
    }

    fn jacobian(&self, z: &[f64], c: &[Complex64]) -> Result<DMatrix<f64>, BifurcationError> {
        let f0 = self.residual(z, c)?;
        let mut j = DMatrix::zeros(f0.len(), z.len());
        for k in 0..z.len() {
            let h = 1e-7 * (1.0 + z[k].abs());
            let mut zp = z.to_vec();
            zp[k] += h;
            let mut zm = z.to_vec();
            zm[k] -= h;
            let (fp, fm) = (self.residual(&zp, c)?, self.residual(&zm, c)?);
            for i in 0..f0.len() {
                j[(i, k)] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
        Ok(j)
    }

    /// The normalisation vector renewed from the null vector in `z`: `c^H v = 1`.
    fn renewed(&self, z: &[f64]) -> Vec<Complex64> {
        let n = self.n;
        let v: Vec<Complex64> = match self.kind {
            SpecialKind::Hopf => (0..n)
                .map(|j| Complex64::new(z[n + 3 + j], z[2 * n + 3 + j]))
                .collect(),
            SpecialKind::Fold => z[n + 2..].iter().map(|&r| Complex64::new(r, 0.0)).collect(),
        };
        let norm2: f64 = v.iter().map(|a| a.norm_sqr()).sum();
        v.iter().map(|a| a / norm2).collect()
    }

    fn point(&self, z: &[f64]) -> CurvePoint {
        let n = self.n;
        CurvePoint {
            x: z[n],
            y: z[n + 1],
            state: z[..n].to_vec(),
            omega: (self.kind == SpecialKind::Hopf).then(|| z[n + 2].abs()),
        }
    }
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

fn null_vector(j: &DMatrix<f64>, along: &DVector<f64>) -> Option<DVector<f64>> {
    let m = j.nrows();
    let mut a = DMatrix::zeros(m + 1, m + 1);
    a.view_mut((0, 0), (m, m + 1)).copy_from(j);
    a.row_mut(m).copy_from(&along.transpose());
    let mut rhs = DVector::zeros(m + 1);
    rhs[m] = 1.0;
    let t = a.lu().solve(&rhs)?;
    let norm = t.norm();
    (norm.is_finite() && norm > 0.0).then(|| t / norm)
}

/// Newton on `G(z) = 0, a . z = b` from `z0` (`a = t`, `b = t . predicted` for the
/// pseudo-arclength step; `a = e_k` to land on an edge).
fn correct(
    sys: &System<'_>,
    z0: &DVector<f64>,
    a: &DVector<f64>,
    b: f64,
    c: &[Complex64],
) -> Result<(DVector<f64>, usize), BifurcationError> {
    let mut z = z0.clone();
    for iteration in 1..=10 {
        let g = sys.residual(z.as_slice(), c)?;
        let j = sys.jacobian(z.as_slice(), c)?;
        let m = g.len();
        let mut mat = DMatrix::zeros(m + 1, m + 1);
        mat.view_mut((0, 0), (m, m + 1)).copy_from(&j);
        mat.row_mut(m).copy_from(&a.transpose());
        let mut rhs = DVector::from_iterator(m + 1, g.iter().map(|v| -v).chain([0.0]));
        rhs[m] = b - a.dot(&z);
        let Some(dz) = mat.lu().solve(&rhs) else {
            break;
        };
        z += &dz;
        let scale = 1.0 + z.amax();
        if dz.amax() <= 1e-10 * scale {
            let g = sys.residual(z.as_slice(), c)?;
            if max_abs(&g) <= 1e-10 * scale {
                return Ok((z, iteration));
            }
        }
    }
    Err(BifurcationError::Numerical(
        "the corrector did not converge".into(),
    ))
}

/// The start vector `z` of a special point.
fn start_vector(point: &SpecialPoint, y: f64) -> Vec<f64> {
    let mut z: Vec<f64> = point.state.clone();
    z.push(point.parameter);
    z.push(y);
    match point.kind {
        SpecialKind::Hopf => {
            z.push(point.omega.unwrap_or(0.0));
            z.extend(point.eigenvector.iter().map(|v| v.re));
            z.extend(point.eigenvector.iter().map(|v| v.im));
        }
        SpecialKind::Fold => z.extend(point.eigenvector.iter().map(|v| v.re)),
    }
    z
}

/// Follows the curve of `point`'s kind through it in the plane, both directions (module docs).
/// `step` is the first step in arclength of `z`.
///
/// # Errors
/// A fold without its null vector, a start outside the box (input errors), or a start whose
/// defining system is singular.
pub fn follow_curve(
    plane: &Plane<'_>,
    point: &SpecialPoint,
    step: f64,
) -> Result<SpecialCurve, BifurcationError> {
    let n = plane.system.dim();
    let y0 = plane
        .system
        .parameters()
        .get(plane.y.0)
        .ok_or_else(|| BifurcationError::Invalid {
            field: "--follow".into(),
            message: format!("\"{}\" is not in [parameters]", plane.y.0),
        })?;
    if !plane.inside(point.parameter, y0) {
        return Err(BifurcationError::Invalid {
            field: "--follow".into(),
            message: format!(
                "the special point ({} = {}, {} = {y0}) is outside the box",
                plane.x.0, point.parameter, plane.y.0
            ),
        });
    }
    if point.eigenvector.len() != n {
        return Err(BifurcationError::Numerical(
            "the special point has no null vector to continue".into(),
        ));
    }
    let sys = System {
        plane,
        kind: point.kind,
        n,
    };
    let z0 = DVector::from_vec(start_vector(point, y0));
    let mut c = sys.renewed(z0.as_slice());
    // The first tangent: along increasing p2.
    let mut e = DVector::zeros(z0.len());
    e[n + 1] = 1.0;
    let j0 = sys.jacobian(z0.as_slice(), &c)?;
    let t0 = null_vector(&j0, &e).ok_or_else(|| {
        BifurcationError::Numerical("the defining system is singular at the start".into())
    })?;
    let mut halves: Vec<Vec<CurvePoint>> = Vec::new();
    let mut notes = Vec::new();
    for sign in [1.0, -1.0] {
        let mut z = z0.clone();
        let mut t = &t0 * sign;
        c = sys.renewed(z.as_slice());
        let mut h = step;
        let mut pts = Vec::new();
        let end = loop {
            if pts.len() >= MAX_CURVE_POINTS {
                break format!("stopped after {MAX_CURVE_POINTS} points");
            }
            let predicted = &z + &t * h;
            let next = correct(&sys, &predicted, &t, t.dot(&predicted), &c).and_then(|(zn, it)| {
                let j = sys.jacobian(zn.as_slice(), &c)?;
                Ok((zn, it, null_vector(&j, &t)))
            });
            let (zn, iterations, tn) = match next {
                Ok((zn, it, Some(tn))) if tn.dot(&t) > 0.95 => (zn, it, tn),
                _ => {
                    h *= 0.5;
                    if h < step * 1e-5 {
                        break format!(
                            "the corrector failed down to the smallest step at ({}, {})",
                            z[n],
                            z[n + 1]
                        );
                    }
                    continue;
                }
            };
            let (p1, p2) = (zn[n], zn[n + 1]);
            if !plane.inside(p1, p2) {
                // Onto the edge crossed first: Newton with that parameter fixed, from the
                // linear interpolation between z and zn.
                let (r, k, edge) = [
                    (plane.x.1, n),
                    (plane.x.2, n),
                    (plane.y.1, n + 1),
                    (plane.y.2, n + 1),
                ]
                .iter()
                .filter_map(|&(edge, k)| {
                    let (a, b) = (z[k], zn[k]);
                    let r = (edge - a) / (b - a);
                    (b != a && (0.0..=1.0).contains(&r)).then_some((r, k, edge))
                })
                .fold(
                    (1.0f64, n, p1),
                    |best, cand| if cand.0 < best.0 { cand } else { best },
                );
                let guess = DVector::from_iterator(
                    z.len(),
                    z.iter().zip(zn.iter()).map(|(a, b)| a + r * (b - a)),
                );
                let mut e_k = DVector::zeros(z.len());
                e_k[k] = 1.0;
                match correct(&sys, &guess, &e_k, edge, &c) {
                    Ok((ze, _)) => {
                        pts.push(sys.point(ze.as_slice()));
                        break format!("left the box at ({:.6}, {:.6})", ze[n], ze[n + 1]);
                    }
                    Err(_) => {
                        break format!(
                        "left the box after ({:.6}, {:.6}); the point on the edge did not converge",
                        z[n],
                        z[n + 1]
                    )
                    }
                }
            }
            pts.push(sys.point(zn.as_slice()));
            // Closed: back near the start after going round.
            let back = (p1 - z0[n]).hypot(p2 - z0[n + 1]);
            if pts.len() > 5 && back < 0.5 * h {
                break "closed on itself".into();
            }
            z = zn;
            t = tn;
            c = sys.renewed(z.as_slice());
            h = if iterations <= 3 {
                (h * 1.5).min(step * 4.0)
            } else if iterations >= 6 {
                h * 0.5
            } else {
                h
            };
        };
        notes.push(format!(
            "{} direction: {end}",
            if sign > 0.0 { "first" } else { "second" }
        ));
        halves.push(pts);
        if notes
            .last()
            .is_some_and(|n| n.ends_with("closed on itself"))
        {
            break;
        }
    }
    let mut points: Vec<CurvePoint> = halves.get(1).cloned().unwrap_or_default();
    points.reverse();
    points.push(sys.point(z0.as_slice()));
    points.extend(halves[0].iter().cloned());
    Ok(SpecialCurve {
        kind: point.kind,
        points,
        notes,
    })
}
