//! Special points of a branch of equilibria located by Newton on their defining systems
//! (Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed., sec. 10.2; Engelborghs,
//! Luzyanina & Roose, *ACM TOMS* 28 (2002) 1-21, the DDE-BIFTOOL systems):
//!
//! - Hopf: `F(x, p) = 0`, `Delta(i omega; x, p) v = 0`, `c^H v = 1` (real and imaginary parts:
//!   `3n + 2` equations in `x, p, omega, Re v, Im v`);
//! - fold (turning point): `F(x, p) = 0`, `F_x(x, p) v = 0`, `c . v = 1` (`2n + 1` equations in
//!   `x, p, v`),
//!
//! with `c` the first guess of the null vector. Both are regular at a generic point of their kind
//! (a simple pair crossing with non-zero speed; a quadratic fold). The Jacobians are central
//! differences of the exact residuals, so Newton converges linearly with a small rate; it stops
//! when the residual is below [`LOCATE_TOLERANCE`] and the step below 1e-12 relative, which
//! places the point to about 1e-10 for a well-conditioned system.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use super::branch::Family;
use super::characteristic::{null_vectors, Linearised};
use super::error::BifurcationError;

/// The residual below which a special point counts as located.
pub const LOCATE_TOLERANCE: f64 = 1e-11;

/// A located Hopf point.
#[derive(Debug, Clone, PartialEq)]
pub struct HopfPoint {
    /// The parameter.
    pub parameter: f64,
    /// The equilibrium.
    pub state: Vec<f64>,
    /// The crossing frequency: the roots `+-i omega`.
    pub omega: f64,
    /// The critical eigenvector (`c^H v = 1` normalisation).
    pub eigenvector: Vec<Complex64>,
    /// The residual of the defining system.
    pub residual: f64,
}

/// A located fold.
#[derive(Debug, Clone, PartialEq)]
pub struct FoldPoint {
    /// The parameter.
    pub parameter: f64,
    /// The equilibrium.
    pub state: Vec<f64>,
    /// The null vector of `F_x` (`c . v = 1` normalisation).
    pub null_vector: Vec<f64>,
    /// The residual of the defining system.
    pub residual: f64,
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Newton's method on `g(z) = 0` with a central-difference Jacobian and step halving.
/// A residual function of the unknowns.
type Residual<'a> = dyn Fn(&[f64]) -> Result<Vec<f64>, BifurcationError> + 'a;

fn newton(g: &Residual<'_>, z0: Vec<f64>, what: &str) -> Result<(Vec<f64>, f64), BifurcationError> {
    let m = z0.len();
    let mut z = z0;
    let mut r = g(&z)?;
    for _ in 0..40 {
        let res = max_abs(&r);
        if !res.is_finite() {
            break;
        }
        let mut jac = DMatrix::zeros(r.len(), m);
        for j in 0..m {
            let h = 1e-7 * (1.0 + z[j].abs());
            let mut zp = z.clone();
            zp[j] += h;
            let mut zm = z.clone();
            zm[j] -= h;
            let (gp, gm) = (g(&zp)?, g(&zm)?);
            for i in 0..r.len() {
                jac[(i, j)] = (gp[i] - gm[i]) / (2.0 * h);
            }
        }
        let rhs = DVector::from_iterator(r.len(), r.iter().map(|v| -v));
        let Some(dz) = jac.lu().solve(&rhs) else {
            return Err(BifurcationError::Numerical(format!(
                "{what}: the defining system is singular"
            )));
        };
        let scale = 1.0 + z.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let mut lambda = 1.0;
        let mut next = None;
        for _ in 0..8 {
            let trial: Vec<f64> = z
                .iter()
                .zip(dz.iter())
                .map(|(a, d)| a + lambda * d)
                .collect();
            if let Ok(rt) = g(&trial) {
                if max_abs(&rt) < res || max_abs(&rt) <= LOCATE_TOLERANCE * 0.1 {
                    next = Some((trial, rt));
                    break;
                }
            }
            lambda *= 0.5;
        }
        let step = dz.amax() * lambda;
        match next {
            Some((zn, rn)) => {
                z = zn;
                r = rn;
            }
            None => break,
        }
        if max_abs(&r) <= LOCATE_TOLERANCE && step <= 1e-12 * scale {
            return Ok((z, max_abs(&r)));
        }
    }
    let res = max_abs(&r);
    if res <= LOCATE_TOLERANCE {
        return Ok((z, res));
    }
    Err(BifurcationError::Numerical(format!(
        "{what}: Newton on the defining system stopped at residual {res:e}"
    )))
}

/// Locates a Hopf point from a guess of the equilibrium `x`, the parameter `p` and the
/// frequency `omega` (module docs).
///
/// # Errors
/// A singular defining system or no convergence (a numerical failure).
pub fn locate_hopf(
    family: &Family<'_>,
    x: &[f64],
    p: f64,
    omega: f64,
) -> Result<HopfPoint, BifurcationError> {
    let n = x.len();
    let system = family.at(p)?;
    let (v0, _, _) = null_vectors(&Linearised::at(&system, x).delta(Complex64::new(0.0, omega)));
    // c = v0, so c^H v0 = 1.
    let c = v0.clone();
    let g = |z: &[f64]| -> Result<Vec<f64>, BifurcationError> {
        let (x, p, w) = (&z[..n], z[n], z[n + 1]);
        let v: Vec<Complex64> = (0..n)
            .map(|j| Complex64::new(z[n + 2 + j], z[2 * n + 2 + j]))
            .collect();
        let system = family.at(p)?;
        let mut out = system.residual(x);
        let dv = Linearised::at(&system, x).delta(Complex64::new(0.0, w))
            * DVector::from_column_slice(&v);
        out.extend(dv.iter().map(|z| z.re));
        out.extend(dv.iter().map(|z| z.im));
        let cv: Complex64 = c.iter().zip(&v).map(|(a, b)| a.conj() * b).sum();
        out.push(cv.re - 1.0);
        out.push(cv.im);
        Ok(out)
    };
    let z0: Vec<f64> = x
        .iter()
        .copied()
        .chain([p, omega])
        .chain(v0.iter().map(|z| z.re))
        .chain(v0.iter().map(|z| z.im))
        .collect();
    let (z, residual) = newton(&g, z0, "Hopf point")?;
    let omega = z[n + 1];
    if omega.is_nan() || omega.abs() <= 1e-8 {
        return Err(BifurcationError::Numerical(
            "Hopf point: the frequency converged to 0 (a fold or a Bogdanov-Takens point, not a Hopf point)"
                .into(),
        ));
    }
    // The sign of omega is a convention: report the root in the upper half plane.
    let sign = omega.signum();
    Ok(HopfPoint {
        parameter: z[n],
        state: z[..n].to_vec(),
        omega: omega.abs(),
        eigenvector: (0..n)
            .map(|j| {
                let v = Complex64::new(z[n + 2 + j], z[2 * n + 2 + j]);
                if sign > 0.0 {
                    v
                } else {
                    v.conj()
                }
            })
            .collect(),
        residual,
    })
}

/// Locates a fold from a guess `(x, p)` (module docs).
///
/// # Errors
/// A singular defining system or no convergence (a numerical failure).
pub fn locate_fold(family: &Family<'_>, x: &[f64], p: f64) -> Result<FoldPoint, BifurcationError> {
    let n = x.len();
    let system = family.at(p)?;
    let a = system
        .equilibrium_jacobian(x)
        .map(|v| Complex64::new(v, 0.0));
    let (v0, _, _) = null_vectors(&a);
    // The singular vector of a real matrix is real up to a phase: take it out.
    let big = v0
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or(Complex64::new(1.0, 0.0));
    let phase = if big.norm() > 0.0 {
        big.conj() / big.norm()
    } else {
        1.0.into()
    };
    let v0: Vec<f64> = v0.iter().map(|z| (z * phase).re).collect();
    let norm = v0.iter().map(|v| v * v).sum::<f64>();
    let c: Vec<f64> = v0.iter().map(|v| v / norm).collect();
    let g = |z: &[f64]| -> Result<Vec<f64>, BifurcationError> {
        let (x, p, v) = (&z[..n], z[n], &z[n + 1..]);
        let system = family.at(p)?;
        let mut out = system.residual(x);
        let av = system.equilibrium_jacobian(x) * DVector::from_column_slice(v);
        out.extend(av.iter());
        out.push(c.iter().zip(v).map(|(a, b)| a * b).sum::<f64>() - 1.0);
        Ok(out)
    };
    let z0: Vec<f64> = x.iter().copied().chain([p]).chain(v0).collect();
    let (z, residual) = newton(&g, z0, "fold")?;
    Ok(FoldPoint {
        parameter: z[n],
        state: z[..n].to_vec(),
        null_vector: z[n + 1..].to_vec(),
        residual,
    })
}
