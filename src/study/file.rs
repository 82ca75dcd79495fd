//! The families of a problem file: its member at given parameter values ([`member`], the root
//! problem of [`Problem::root_problem`]) and the two-parameter family of a chart
//! ([`FileFamily`]), whose samples for the boundary tracer need no expansion.
//!
//! # Samples without the expansion
//! For a system, `h(s; p) = det M(s; p)` with `M(s; p) = s I - A0(p) - sum_k A_k(p) e^{-s tau_k(p)}`.
//! The root problem of a small system holds the exact expansion of `det M`, whose build costs
//! far more than an evaluation; the tracer wants `h` at a new `(x, y)` every time (five points
//! per Newton step with differences), so [`FileFamily`]'s samples take `det M(s)` by LU of the
//! member's matrices instead: the same function, so the same zeros and curves. Its derivatives
//! are Jacobi's formula, `dh/dq = tr(adj M dM/dq) = det M tr(M^{-1} dM/dq)` for `q = s, x, y`,
//! with `dM/ds = I + sum_k tau_k A_k e^{-s tau_k}` exact and
//! `dM/dx = (M(s; x + dx, y) - M(s; x - dx, y)) / (2 dx) + O(dx^2)` from the matrices alone
//! (delays that depend on `x` included; exact up to rounding for entries affine in `x`): one LU
//! factorisation and inverse per sample, the neighbours' matrices evaluated but not factorised.
//! Where `M(s)` is singular to working precision (no inverse; `adj M` is then not
//! `det M M^{-1}`), `dh/dx` is the central difference of the neighbours' LU determinants and
//! `dh/ds` is [`Determinant`]'s (a Cauchy integral). A quasi-polynomial file (nothing to expand)
//! and a member without dense matrices are sampled by rebuilds ([`sample_by_rebuilds`]).
//!
//! The root counts, the grid's certificates and the tracer's confirmations, use
//! [`Family2::at`]: the root problem, whichever function [`Problem::root_problem`] gives it.

use nalgebra::DMatrix;
use num_complex::Complex64;
use spectral::roots::Problem as RootProblem;
use spectral::{Characteristic, Determinant, LinearDelaySystem};

use crate::error::{Error, ProblemError};
use crate::problem::Problem;
use crate::study::plane::{sample_by_rebuilds, Family2, PlaneSample};

/// `Ok(None)` for a resonator whose delay branch does not exist; an invalid field's message
/// gains the parameter values.
fn locate<T>(result: Result<T, ProblemError>, values: &[(&str, f64)]) -> Result<Option<T>, Error> {
    match result {
        Ok(p) => Ok(Some(p)),
        Err(ProblemError::NoDelayBranch { .. }) => Ok(None),
        Err(ProblemError::Invalid {
            file,
            field,
            message,
        }) => {
            let at = values
                .iter()
                .map(|(n, v)| format!("{n} = {v}"))
                .collect::<Vec<_>>()
                .join(", ");
            Err(ProblemError::Invalid {
                file,
                field,
                message: format!("at {at}: {message}"),
            }
            .into())
        }
        Err(e) => Err(e.into()),
    }
}

/// The root problem of `problem` with `values` set; `Ok(None)` where a resonator's delay branch
/// does not exist. Other errors name the field and the values.
///
/// # Errors
/// As [`Problem::with_parameters`] and [`Problem::root_problem`].
pub fn member(problem: &Problem, values: &[(&str, f64)]) -> Result<Option<RootProblem>, Error> {
    locate(
        problem
            .with_parameters(values)
            .and_then(|p| p.root_problem()),
        values,
    )
}

/// What a member offers for a sample.
enum Matrices {
    /// No member here.
    Absent,
    /// No dense system (a quasi-polynomial, say): sampled by rebuilds.
    Rebuild,
    /// The member's linear delay system.
    System(LinearDelaySystem),
}

/// The family `(x, y) -> member` of a problem file over two of its parameters (module docs).
#[derive(Debug, Clone, Copy)]
pub struct FileFamily<'a> {
    problem: &'a Problem,
    x: &'a str,
    y: &'a str,
}

impl<'a> FileFamily<'a> {
    /// The family over parameters `x` and `y` of `problem`.
    pub fn new(problem: &'a Problem, x: &'a str, y: &'a str) -> Self {
        Self { problem, x, y }
    }

    fn matrices(&self, x: f64, y: f64) -> Result<Matrices, Error> {
        let values = [(self.x, x), (self.y, y)];
        Ok(
            match locate(self.problem.with_parameters(&values), &values)? {
                None => Matrices::Absent,
                Some(p) => p
                    .linear_system()
                    .map_or(Matrices::Rebuild, Matrices::System),
            },
        )
    }
}

impl Family2 for FileFamily<'_> {
    fn at(&self, x: f64, y: f64) -> Result<Option<RootProblem>, Error> {
        member(self.problem, &[(self.x, x), (self.y, y)])
    }

    fn sample(
        &self,
        x: f64,
        y: f64,
        s: Complex64,
        dx: f64,
        dy: f64,
    ) -> Result<Option<PlaneSample>, Error> {
        let centre = match self.matrices(x, y)? {
            Matrices::Absent => return Ok(None),
            Matrices::Rebuild => return sample_by_rebuilds(self, x, y, s, dx, dy),
            Matrices::System(sys) => sys,
        };
        let mut neighbours = Vec::with_capacity(4);
        for (a, b) in [(x + dx, y), (x - dx, y), (x, y + dy), (x, y - dy)] {
            match self.matrices(a, b)? {
                Matrices::Absent => return Ok(None),
                Matrices::System(sys) if sys.dim() == centre.dim() => {
                    neighbours.push(sys.characteristic_matrix(s));
                }
                // The member changes shape nearby: the problems' own functions.
                _ => return sample_by_rebuilds(self, x, y, s, dx, dy),
            }
        }
        let [xp, xm, yp, ym] =
            <[DMatrix<Complex64>; 4]>::try_from(neighbours).expect("four neighbours were pushed");
        Ok(Some(determinant_sample(
            &centre,
            s,
            [(&xp, &xm, dx), (&yp, &ym, dy)],
        )))
    }

    fn scale(&self, x: f64, y: f64, s: Complex64) -> Result<Option<f64>, Error> {
        match self.matrices(x, y)? {
            Matrices::Absent => Ok(None),
            Matrices::Rebuild => Ok(self.at(x, y)?.map(|p| p.characteristic().scale(s))),
            Matrices::System(sys) => Ok(Some(Determinant::new(sys).scale(s))),
        }
    }
}

/// `tr(A B) = sum_ij A_ij B_ji`.
fn trace_of_product(a: &DMatrix<Complex64>, b: &DMatrix<Complex64>) -> Complex64 {
    let n = a.nrows();
    let mut t = Complex64::new(0.0, 0.0);
    for j in 0..n {
        for i in 0..n {
            t += a[(i, j)] * b[(j, i)];
        }
    }
    t
}

/// The sample of `det M(s)` of `centre` (module docs), each parameter given as
/// `(M(s; p + dp), M(s; p - dp), dp)`.
fn determinant_sample(
    centre: &LinearDelaySystem,
    s: Complex64,
    parameters: [(&DMatrix<Complex64>, &DMatrix<Complex64>, f64); 2],
) -> PlaneSample {
    let lu = centre.characteristic_matrix(s).lu();
    let det = lu.determinant();
    let inverse = lu
        .try_inverse()
        .filter(|_| det != Complex64::new(0.0, 0.0) && det.is_finite());
    let [(xp, xm, dx), (yp, ym, dy)] = parameters;
    match inverse {
        Some(inv) => {
            let dm = |p: &DMatrix<Complex64>, m: &DMatrix<Complex64>, step: f64| {
                (p - m) / Complex64::from(2.0 * step)
            };
            PlaneSample {
                h: det,
                dh_ds: det * trace_of_product(&inv, &centre.characteristic_matrix_derivative(s)),
                dh_dx: det * trace_of_product(&inv, &dm(xp, xm, dx)),
                dh_dy: det * trace_of_product(&inv, &dm(yp, ym, dy)),
            }
        }
        None => {
            let det_of = |m: &DMatrix<Complex64>| m.clone().lu().determinant();
            PlaneSample {
                h: det,
                dh_ds: Determinant::new(centre.clone()).eval_with_derivative(s).1,
                dh_dx: (det_of(xp) - det_of(xm)) / (2.0 * dx),
                dh_dy: (det_of(yp) - det_of(ym)) / (2.0 * dy),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn file(text: &str) -> Problem {
        Problem::from_toml(text, Path::new("family.toml")).unwrap()
    }

    /// `x'' + 2 zeta x' + x = -k^2 x(t - tau)`: `h = s^2 + 2 zeta s + 1 + k^2 e^{-s tau}`, the
    /// delay and a non-affine entry varying.
    const OSCILLATOR: &str = "[parameters]\nzeta = 0.05\nk = 0.7\ntau = 2.0\n\n\
        [linear_system]\na0 = [[0.0, 1.0], [-1.0, \"-2 * zeta\"]]\n\n\
        [[linear_system.delayed]]\ntau = \"tau\"\na = [[0.0, 0.0], [\"-k^2\", 0.0]]\n";

    fn close(a: Complex64, b: Complex64, tol: f64) -> bool {
        (a - b).norm() <= tol * (1.0 + b.norm())
    }

    /// The cheap sample against the closed form and against central differences of full
    /// rebuilds (each member's root problem, the expanded determinant).
    #[test]
    fn sample_matches_the_closed_form_and_rebuilds() {
        let problem = file(OSCILLATOR);
        let family = FileFamily::new(&problem, "tau", "k");
        let rebuilt = |x: f64, y: f64| member(&problem, &[("tau", x), ("k", y)]);
        assert!(rebuilt(2.0, 0.7)
            .unwrap()
            .unwrap()
            .quasi_polynomial()
            .is_some());
        let (tau, k, zeta) = (2.0, 0.7, 0.05);
        for s in [
            Complex64::new(0.0, 0.0),
            Complex64::new(0.0, 1.3),
            Complex64::new(-0.2, 0.8),
        ] {
            let got = family.sample(tau, k, s, 1e-6, 1e-6).unwrap().unwrap();
            let e = (-s * tau).exp();
            let h = s * s + 2.0 * zeta * s + 1.0 + k * k * e;
            assert!(close(got.h, h, 1e-14), "{s}: {} vs {h}", got.h);
            let dh_ds = 2.0 * s + 2.0 * zeta - tau * k * k * e;
            assert!(
                close(got.dh_ds, dh_ds, 1e-13),
                "{s}: {} vs {dh_ds}",
                got.dh_ds
            );
            let dh_dtau = -s * k * k * e;
            assert!(
                close(got.dh_dx, dh_dtau, 1e-8),
                "{s}: {} vs {dh_dtau}",
                got.dh_dx
            );
            let dh_dk = 2.0 * k * e;
            assert!(
                close(got.dh_dy, dh_dk, 1e-8),
                "{s}: {} vs {dh_dk}",
                got.dh_dy
            );

            let by_rebuilds = sample_by_rebuilds(&rebuilt, tau, k, s, 1e-5, 1e-5)
                .unwrap()
                .unwrap();
            assert!(close(got.h, by_rebuilds.h, 1e-13));
            assert!(close(got.dh_ds, by_rebuilds.dh_ds, 1e-12));
            assert!(close(got.dh_dx, by_rebuilds.dh_dx, 1e-8));
            assert!(close(got.dh_dy, by_rebuilds.dh_dy, 1e-8));
        }
    }

    /// At a point where `M(0)` is exactly singular (no inverse), the fallback differences:
    /// `h = (s + 1 - g - b e^{-s}) (s + 3 - 0.5 e^{-s})` at `g = 0.25`, `b = 0.75`, `s = 0`.
    #[test]
    fn exactly_singular_points_fall_back_to_differences() {
        let problem = file(
            "[parameters]\ng = 0.0\nb = 0.5\n\n\
             [linear_system]\na0 = [[\"-1 + g\", 0.1], [0.0, -3.0]]\n\n\
             [[linear_system.delayed]]\ntau = 1.0\na = [[\"b\", 0.0], [0.0, 0.5]]\n",
        );
        let family = FileFamily::new(&problem, "g", "b");
        let zero = Complex64::new(0.0, 0.0);
        let got = family
            .sample(0.25, 0.75, zero, 1e-6, 1e-6)
            .unwrap()
            .unwrap();
        assert_eq!(got.h, zero);
        // dh/ds = (1 + b) (3 - 0.5), dh/dg = dh/db = -(3 - 0.5).
        assert!(
            close(got.dh_ds, Complex64::new(4.375, 0.0), 1e-8),
            "{got:?}"
        );
        assert!(close(got.dh_dx, Complex64::new(-2.5, 0.0), 1e-8), "{got:?}");
        assert!(close(got.dh_dy, Complex64::new(-2.5, 0.0), 1e-8), "{got:?}");
    }

    /// A quasi-polynomial file is sampled by rebuilds; a scale exists where a member does.
    #[test]
    fn quasi_polynomials_are_sampled_by_rebuilds() {
        let problem = file(
            "[parameters]\nk = 0.5\ntau = 1.0\n\n\
             [quasi_polynomial]\ndelays = [0.0, \"tau\"]\ncoefficients = [[1.0, 0.1, 1.0], [\"k\"]]\n",
        );
        let family = FileFamily::new(&problem, "tau", "k");
        let s = Complex64::new(0.1, 1.0);
        let got = family.sample(1.0, 0.5, s, 1e-6, 1e-6).unwrap().unwrap();
        let e = (-s).exp();
        assert!(close(got.dh_dy, e, 1e-8), "{got:?}");
        assert!(close(got.dh_dx, -s * 0.5 * e, 1e-8), "{got:?}");
        assert!(family.scale(1.0, 0.5, s).unwrap().unwrap() > 0.0);
    }
}
