//! Root sensitivities: the derivative `ds/dp` of a simple root `s` of a problem file's
//! characteristic function with respect to each `[parameters]` entry `p`.
//!
//! For a system, `M(s) = s I - A0 - sum_k A_k e^{-s tau_k}` and a simple root `s` with right and
//! left null vectors `M(s) v = 0`, `w^H M(s) = 0`, differentiating `w^H M(s(p), p) v = 0` gives
//!
//! ```text
//! ds/dp = -(w^H dM/dp v) / (w^H M'(s) v),
//! dM/dp = -dA0/dp - sum_k (dA_k/dp - s (d tau_k/dp) A_k) e^{-s tau_k},
//! M'(s) = I + sum_k tau_k A_k e^{-s tau_k},
//! ```
//!
//! with `v` and `w` the right and left singular vectors of the smallest singular value of
//! `M(s)` (nalgebra's complex SVD). For a quasi-polynomial `h(s) = sum_j p_j(s) e^{-s tau_j}`,
//! `ds/dp = -(dh/dp)/h'(s)` with `dh/dp = sum_j (dp_j/dp(s) - s (d tau_j/dp) p_j(s)) e^{-s tau_j}`.
//! The derivatives of the entries are exact: symbolic partial derivatives of their expressions
//! chained through the parameters defined from others ([`Problem::section_derivative`]). The
//! accuracy of `ds/dp` is that of the root it is evaluated at.
//!
//! A root that is not simple (a cluster of multiplicity above 1, a second small singular value
//! of `M(s)`, or `w^H M'(s) v` negligible against `|M'(s)|`) gets no sensitivity, never a
//! number. Resonator and nonlinear files are refused ([`SensitivityError::Unsupported`]): a
//! resonator's matrices come from the tuning laws rather than from entries of the file, and a
//! nonlinear system's linearisation depends on a parameter also through its equilibrium.

use std::path::PathBuf;

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use spectral::quasi_polynomial::{exp_neg, horner_with_derivative};

use crate::error::ProblemError;
use crate::problem::{Problem, ProblemKind, SectionDerivative};

/// Below this fraction of its scale, `w^H M'(s) v` (or `h'(s)`) is taken as zero: the root is
/// not simple.
pub const SIMPLE_ROOT_TOLERANCE: f64 = 1e-8;

/// Why sensitivities cannot be computed for a file.
#[derive(Debug, thiserror::Error)]
pub enum SensitivityError {
    /// The file's kind is not supported (bad input, exit status 2).
    #[error("{file}: root sensitivities are not computed for a {kind} file: {reason}")]
    Unsupported {
        /// The file.
        file: PathBuf,
        /// Its kind ([`Problem::kind_name`]).
        kind: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// The file's derivatives cannot be set up (a sparse system too large for dense matrices).
    #[error(transparent)]
    Problem(#[from] ProblemError),
}

/// The derivatives of a file's section with respect to each of its `[parameters]`, ready to be
/// evaluated at roots.
#[derive(Debug, Clone)]
pub struct Sensitivity {
    /// `(name, derivatives)` in the order of `[parameters]`; `Err` holds why that parameter's
    /// derivatives cannot be evaluated.
    parameters: Vec<(String, Result<SectionDerivative, String>)>,
}

/// The sensitivities of one root.
#[derive(Debug, Clone, PartialEq)]
pub struct RootSensitivity {
    /// `(name, ds/dp)` for each `[parameters]` entry, in their order; `None` where it is not
    /// defined (see [`RootSensitivity::reason`] and [`Sensitivity::notes`]).
    pub derivatives: Vec<(String, Option<Complex64>)>,
    /// Why no derivative is given for this root (it is not simple), if so.
    pub reason: Option<String>,
}

impl Sensitivity {
    /// Sets up the sensitivities of a quasi-polynomial or linear-system file.
    ///
    /// # Errors
    /// [`SensitivityError::Unsupported`] for a resonator or a nonlinear file;
    /// [`SensitivityError::Problem`] for a sparse system over the dense limit.
    pub fn of(problem: &Problem) -> Result<Self, SensitivityError> {
        let unsupported = |reason| SensitivityError::Unsupported {
            file: problem.path.clone(),
            kind: problem.kind_name(),
            reason,
        };
        match problem.kind {
            ProblemKind::Resonator(_) => {
                return Err(unsupported(
                    "its matrices come from the tuning laws, not from entries of the file",
                ))
            }
            ProblemKind::Nonlinear(_) => {
                return Err(unsupported(
                    "its linearisation depends on a parameter also through the equilibrium",
                ))
            }
            _ => {}
        }
        problem.check_dense_conversion("root sensitivities")?;
        let mut parameters = Vec::new();
        for name in problem.parameters.names() {
            let d = match problem.section_derivative(name) {
                Ok(Some(d)) => Ok(d),
                Ok(None) => unreachable!("quasi-polynomials and linear systems have derivatives"),
                Err(e @ ProblemError::Invalid { .. }) => Err(e.to_string()),
                Err(e) => return Err(e.into()),
            };
            parameters.push((name.to_string(), d));
        }
        Ok(Sensitivity { parameters })
    }

    /// The parameters' names, in their order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.parameters.iter().map(|(n, _)| n.as_str())
    }

    /// Why some parameters' derivatives are undefined everywhere (an entry's derivative that
    /// cannot be evaluated), one note per parameter.
    pub fn notes(&self) -> Vec<String> {
        self.parameters
            .iter()
            .filter_map(|(n, d)| {
                d.as_ref()
                    .err()
                    .map(|e| format!("sensitivity to {n} not defined: {e}"))
            })
            .collect()
    }

    /// The sensitivities of a root found by the root finders: none for a cluster
    /// (`multiplicity > 1`), else [`Sensitivity::at`] its value.
    pub fn of_root(&self, root: &spectral::Root) -> RootSensitivity {
        if root.multiplicity > 1 {
            return self.undefined(format!(
                "a cluster of {} roots, not a simple root",
                root.multiplicity
            ));
        }
        self.at(root.value)
    }

    /// The sensitivities `ds/dp` at a root `s` (taken as simple unless the checks of the module
    /// documentation say otherwise).
    pub fn at(&self, s: Complex64) -> RootSensitivity {
        let Some(values) = self.parameters.iter().find_map(|(_, d)| d.as_ref().ok()) else {
            return RootSensitivity {
                derivatives: self
                    .parameters
                    .iter()
                    .map(|(n, _)| (n.clone(), None))
                    .collect(),
                reason: None,
            };
        };
        let point = match values {
            SectionDerivative::QuasiPolynomial {
                delays,
                coefficients,
                ..
            } => quasi_polynomial_point(delays, coefficients, s),
            SectionDerivative::LinearSystem { a0, delayed, .. } => system_point(a0, delayed, s),
        };
        let point = match point {
            Ok(p) => p,
            Err(reason) => return self.undefined(reason),
        };
        let derivatives = self
            .parameters
            .iter()
            .map(|(n, d)| {
                let ds = d
                    .as_ref()
                    .ok()
                    .map(|d| -point.numerator(d, s) / point.denominator);
                (
                    n.clone(),
                    ds.filter(|z| z.re.is_finite() && z.im.is_finite()),
                )
            })
            .collect();
        RootSensitivity {
            derivatives,
            reason: None,
        }
    }

    fn undefined(&self, reason: String) -> RootSensitivity {
        RootSensitivity {
            derivatives: self
                .parameters
                .iter()
                .map(|(n, _)| (n.clone(), None))
                .collect(),
            reason: Some(reason),
        }
    }
}

/// What a root contributes to every parameter's `ds/dp`: the null vectors (for a system) and
/// the denominator `w^H M'(s) v` (or `h'(s)`).
struct Point {
    /// `(v, w)` for a system, `None` for a quasi-polynomial.
    vectors: Option<(DVector<Complex64>, DVector<Complex64>)>,
    denominator: Complex64,
}

impl Point {
    /// `w^H dM/dp v` (or `dh/dp`) at `s`.
    fn numerator(&self, d: &SectionDerivative, s: Complex64) -> Complex64 {
        match d {
            SectionDerivative::QuasiPolynomial {
                delays,
                coefficients,
                d_delays,
                d_coefficients,
            } => {
                let mut total = Complex64::new(0.0, 0.0);
                for (j, &tau) in delays.iter().enumerate() {
                    let p = horner_with_derivative(&coefficients[j], s).0;
                    let dp = horner_with_derivative(&d_coefficients[j], s).0;
                    total += (dp - s * d_delays[j] * p) * exp_neg(s, tau);
                }
                total
            }
            SectionDerivative::LinearSystem {
                delayed,
                d_a0,
                d_delayed,
                ..
            } => {
                let (v, w) = self.vectors.as_ref().expect("a system has null vectors");
                let mut dm = d_a0.map(|x| Complex64::new(-x, 0.0));
                for ((tau, a), (dtau, da)) in delayed.iter().zip(d_delayed) {
                    let e = exp_neg(s, *tau);
                    dm.zip_apply(da, |m, x| *m -= x * e);
                    if *dtau != 0.0 {
                        dm.zip_apply(a, |m, x| *m += s * *dtau * x * e);
                    }
                }
                w.dotc(&(dm * v))
            }
        }
    }
}

/// Whether `x` is below [`SIMPLE_ROOT_TOLERANCE`] of `scale` (or not a number).
fn negligible(x: f64, scale: f64) -> bool {
    x.is_nan() || x <= SIMPLE_ROOT_TOLERANCE * scale
}

fn quasi_polynomial_point(
    delays: &[f64],
    coefficients: &[Vec<f64>],
    s: Complex64,
) -> Result<Point, String> {
    let mut dh = Complex64::new(0.0, 0.0);
    let mut scale = 0.0;
    for (&tau, row) in delays.iter().zip(coefficients) {
        let (p, dp) = horner_with_derivative(row, s);
        let e = exp_neg(s, tau);
        dh += (dp - tau * p) * e;
        scale += (dp.norm() + tau * p.norm()) * e.norm();
    }
    if negligible(dh.norm(), scale) {
        return Err(format!(
            "h'(s) = {:.1e} is negligible against its terms ({scale:.1e}): not a simple root",
            dh.norm()
        ));
    }
    Ok(Point {
        vectors: None,
        denominator: dh,
    })
}

fn system_point(
    a0: &DMatrix<f64>,
    delayed: &[(f64, DMatrix<f64>)],
    s: Complex64,
) -> Result<Point, String> {
    let n = a0.nrows();
    let mut m = DMatrix::from_fn(n, n, |i, j| {
        Complex64::new(-a0[(i, j)], 0.0) + if i == j { s } else { Complex64::new(0.0, 0.0) }
    });
    let mut dm = DMatrix::<Complex64>::identity(n, n);
    for (tau, a) in delayed {
        let e = exp_neg(s, *tau);
        m.zip_apply(a, |x, y| *x -= y * e);
        dm.zip_apply(a, |x, y| *x += *tau * y * e);
    }
    let svd = m.svd(true, true);
    let sigma = &svd.singular_values;
    let (u, v_t) = match (&svd.u, &svd.v_t) {
        (Some(u), Some(v_t)) => (u, v_t),
        _ => return Err("the singular value decomposition of M(s) failed".into()),
    };
    let (k, _) = sigma
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .expect("a system has at least one state");
    let largest = sigma.max();
    if let Some(second) = sigma
        .iter()
        .enumerate()
        .filter(|&(i, _)| i != k)
        .map(|(_, &x)| x)
        .reduce(f64::min)
    {
        if negligible(second, largest) {
            return Err(format!(
                "M(s) has two singular values below {:.1e} (of {largest:.1e}): not a simple root",
                SIMPLE_ROOT_TOLERANCE * largest
            ));
        }
    }
    // M = U S V^H: the right null vector is V's column k (the conjugate of row k of V^H), the
    // left one U's column k (w^H M = sigma_k v^H, zero at a root).
    let v = DVector::from_fn(n, |i, _| v_t[(k, i)].conj());
    let w = u.column(k).into_owned();
    let denominator = w.dotc(&(&dm * &v));
    let scale = dm.norm();
    if negligible(denominator.norm(), scale) {
        return Err(format!(
            "w^H M'(s) v = {:.1e} is negligible against |M'(s)| = {scale:.1e}: not a simple root",
            denominator.norm()
        ));
    }
    Ok(Point {
        vectors: Some((v, w)),
        denominator,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problem(text: &str) -> Problem {
        Problem::from_toml(text, "test.toml").expect("valid problem")
    }

    /// `s - a - b e^{-s tau} = 0`: `ds/da = 1/D`, `ds/db = e^{-s tau}/D`,
    /// `ds/dtau = -b s e^{-s tau}/D` with `D = 1 + b tau e^{-s tau}`.
    fn closed_form(a: f64, b: f64, tau: f64, s: Complex64) -> [Complex64; 3] {
        let _ = a;
        let e = exp_neg(s, tau);
        let d = 1.0 + b * tau * e;
        [1.0 / d, e / d, -b * s * e / d]
    }

    #[test]
    fn scalar_system_matches_closed_form() {
        let p = problem(
            "[parameters]\na = -1.0\nb = 0.5\ntau = 1.0\n[linear_system]\na0 = [[\"a\"]]\n\
             [[linear_system.delayed]]\ntau = \"tau\"\na = [[\"b\"]]\n",
        );
        // A real root of s + 1 - 0.5 e^{-s} = 0, by Newton.
        let mut s = Complex64::new(-0.5, 0.0);
        for _ in 0..50 {
            let e = exp_neg(s, 1.0);
            s -= (s + 1.0 - 0.5 * e) / (1.0 + 0.5 * e);
        }
        let sens = Sensitivity::of(&p).unwrap().at(s);
        let want = closed_form(-1.0, 0.5, 1.0, s);
        for ((name, got), want) in sens.derivatives.iter().zip(want) {
            let got = got.expect("simple root");
            assert!((got - want).norm() < 1e-12, "{name}: {got} vs {want}");
        }
    }

    #[test]
    fn quasi_polynomial_matches_system() {
        let qp = problem(
            "[parameters]\na = -1.0\nb = 0.5\ntau = 1.0\n[quasi_polynomial]\ndelays = [0.0, \"tau\"]\n\
             coefficients = [[\"-a\", 1.0], [\"-b\"]]\n",
        );
        let mut s = Complex64::new(-0.5, 0.0);
        for _ in 0..50 {
            let e = exp_neg(s, 1.0);
            s -= (s + 1.0 - 0.5 * e) / (1.0 + 0.5 * e);
        }
        let sens = Sensitivity::of(&qp).unwrap().at(s);
        for ((_, got), want) in sens.derivatives.iter().zip(closed_form(-1.0, 0.5, 1.0, s)) {
            assert!((got.unwrap() - want).norm() < 1e-12);
        }
    }

    #[test]
    fn double_root_has_no_sensitivity() {
        // h(s) = s^2 + 2 s + 1 = (s + 1)^2 (plus a zero-delay parameter term).
        let qp = problem(
            "[parameters]\nc = 1.0\n[quasi_polynomial]\ndelays = [0.0]\n\
             coefficients = [[\"c\", 2.0, 1.0]]\n",
        );
        let sens = Sensitivity::of(&qp).unwrap().at(Complex64::new(-1.0, 0.0));
        assert_eq!(sens.derivatives, vec![("c".to_string(), None)]);
        assert!(sens.reason.unwrap().contains("not a simple root"));
        // The system x' = -x, y' = -y: a semi-simple double eigenvalue -1.
        let sys =
            problem("[parameters]\nc = -1.0\n[linear_system]\na0 = [[\"c\", 0.0], [0.0, -1.0]]\n");
        let sens = Sensitivity::of(&sys).unwrap().at(Complex64::new(-1.0, 0.0));
        assert_eq!(sens.derivatives[0].1, None);
        // A Jordan block [[-1, 1], [0, -1]]: one null vector, w^H v = 0.
        let jordan =
            problem("[parameters]\nc = 1.0\n[linear_system]\na0 = [[-1.0, \"c\"], [0.0, -1.0]]\n");
        let sens = Sensitivity::of(&jordan)
            .unwrap()
            .at(Complex64::new(-1.0, 0.0));
        assert_eq!(sens.derivatives[0].1, None);
        assert!(sens.reason.unwrap().contains("w^H M'(s) v"));
    }

    #[test]
    fn non_differentiable_entry_is_a_note() {
        let p = problem(
            "[parameters]\nq = 0.0\n[quasi_polynomial]\ndelays = [0.0]\n\
             coefficients = [[\"sqrt(q) - 1\", 1.0]]\n",
        );
        let sens = Sensitivity::of(&p).unwrap();
        assert_eq!(sens.notes().len(), 1, "{:?}", sens.notes());
        assert_eq!(sens.at(Complex64::new(1.0, 0.0)).derivatives[0].1, None);
    }
}
