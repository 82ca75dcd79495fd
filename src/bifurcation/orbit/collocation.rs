//! The collocation system of a periodic orbit and its correction by Newton's method.
//!
//! With `s = t / T` the orbit `x(t) = u(t / T)` of `x'(t) = f(x(t), x(t - tau_1), ...,
//! x(t - tau_K))` satisfies the periodic boundary value problem
//!
//! ```text
//! u'(s) = T f(u(s), u(s - tau_1 / T), ..., u(s - tau_K / T)),   u(s + 1) = u(s),
//! ```
//!
//! the delayed arguments taken modulo 1 (as many periods back as `tau_k / T` asks). The
//! piecewise polynomial `u` ([`super::profile`]) is required to satisfy it at the `m`
//! Gauss-Legendre points of each mesh interval: `L m n` equations for the `L m n` values (the
//! periodicity is built into the representation). The time shift invariance is removed by the
//! integral phase condition of AUTO (Doedel) and DDE-BIFTOOL (Engelborghs et al. 2000, eq. 3.4),
//!
//! ```text
//! int_0^1 <u(s), u_ref'(s)> ds = 0,
//! ```
//!
//! `u_ref` the previous (or guessed) orbit, integrated by the same Gauss rule (exact: the
//! integrand is a polynomial of degree `2m - 1` on each interval). The `L m n + 1` equations in
//! the values and `T` are solved by Newton's method with the exact Jacobian: `A_0` and
//! `A_k = df/dx(t - tau_k)` from [`crate::nonlinear::NonlinearSystem::jacobians_at`] at each
//! collocation point, times the Lagrange basis at the point and at its wrapped delayed
//! arguments; the `T` column is `-f - T sum_k A_k u'(c - tau_k / T) tau_k / T^2` (the delayed
//! arguments move with `T`).

use integrators::DdeSystem;
use nalgebra::{DMatrix, DVector};

use super::error::{invalid, OrbitError};
use super::profile::{Lagrange, PeriodicOrbit};
use super::quadrature::gauss_legendre;
use crate::nonlinear::NonlinearSystem;

/// The largest number of unknowns of a dense collocation (or monodromy) system: 4000 (a 128 MB
/// matrix).
pub const MAX_UNKNOWNS: usize = 4000;

/// Options of Newton's method on the collocation system.
#[derive(Debug, Clone, PartialEq)]
pub struct OrbitOptions {
    /// Converged when the Newton step is below `tolerance * (1 + max |unknown|)` and the
    /// residual (max-norm) below `tolerance * (1 + max |value|)`.
    pub tolerance: f64,
    /// The most Newton iterations.
    pub max_iterations: usize,
    /// A converged orbit whose largest peak-to-peak amplitude is below this collapsed onto an
    /// equilibrium and is rejected ([`OrbitError::Collapsed`]).
    pub min_amplitude: f64,
}

impl Default for OrbitOptions {
    fn default() -> Self {
        OrbitOptions {
            tolerance: 1e-10,
            max_iterations: 20,
            min_amplitude: 1e-6,
        }
    }
}

impl OrbitOptions {
    pub(crate) fn validate(&self) -> Result<(), OrbitError> {
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(invalid("tolerance", "must be finite and positive"));
        }
        if self.max_iterations == 0 || self.max_iterations > 1000 {
            return Err(invalid("max_iterations", "must be in 1..=1000"));
        }
        if !(self.min_amplitude.is_finite() && self.min_amplitude >= 0.0) {
            return Err(invalid("min_amplitude", "must be finite and >= 0"));
        }
        Ok(())
    }
}

/// Checks the orbit against the system and the size limit.
pub(crate) fn check(
    system: &NonlinearSystem,
    orbit: &PeriodicOrbit,
    extra: usize,
) -> Result<(), OrbitError> {
    orbit.validate()?;
    if orbit.dim() != system.dim() {
        return Err(invalid(
            "values",
            format!(
                "orbit of dimension {} for a system of {} states",
                orbit.dim(),
                system.dim()
            ),
        ));
    }
    let size = orbit.points() * orbit.dim() + 1 + extra;
    if size > MAX_UNKNOWNS {
        return Err(OrbitError::TooLarge {
            what: "the collocation system".into(),
            size,
            limit: MAX_UNKNOWNS,
        });
    }
    Ok(())
}

/// The unknowns `(u_0, ..., u_{Lm-1}, T)`.
pub(crate) fn unknowns(orbit: &PeriodicOrbit) -> DVector<f64> {
    let n = orbit.dim();
    let np = orbit.points();
    let mut z = DVector::zeros(np * n + 1);
    for q in 0..np {
        for a in 0..n {
            z[q * n + a] = orbit.values[q][a];
        }
    }
    z[np * n] = orbit.period;
    z
}

/// Adds `dz` (ordered as [`unknowns`]) to the orbit.
pub(crate) fn apply_step(orbit: &mut PeriodicOrbit, dz: &[f64]) {
    let n = orbit.dim();
    let np = orbit.points();
    for q in 0..np {
        for a in 0..n {
            orbit.values[q][a] += dz[q * n + a];
        }
    }
    orbit.values[np] = orbit.values[0].clone();
    orbit.period += dz[np * n];
}

/// The collocation residual (`L m n` rows) and phase condition (one row) of `orbit` for
/// `system`, with `extra` further zero rows and columns appended for the caller; and the
/// Jacobian with respect to the unknowns of [`unknowns`] when `jacobian` is set.
pub(crate) fn assemble(
    system: &NonlinearSystem,
    orbit: &PeriodicOrbit,
    reference: &PeriodicOrbit,
    jacobian: bool,
    extra: usize,
) -> (DVector<f64>, Option<DMatrix<f64>>) {
    let n = orbit.dim();
    let m = orbit.degree;
    let np = orbit.points();
    let size = np * n + 1 + extra;
    let t_col = np * n;
    let period = orbit.period;
    let delays = system.delay_values();
    let basis = Lagrange::new(m);
    let (gauss, weights) = gauss_legendre(m);
    let mut r = DVector::zeros(size);
    let mut jac = jacobian.then(|| DMatrix::zeros(size, size));
    let mut u = vec![0.0; n];
    let mut du = vec![0.0; n];
    let mut lags = vec![vec![0.0; n]; delays.len()];
    let mut lag_d = vec![vec![0.0; n]; delays.len()];
    let mut f = vec![0.0; n];
    let mut du_ref = vec![0.0; n];
    for i in 0..orbit.intervals() {
        let h = orbit.mesh[i + 1] - orbit.mesh[i];
        for (g, (&x, &w)) in gauss.iter().zip(&weights).enumerate() {
            let c = orbit.mesh[i] + x * h;
            let row = (i * m + g) * n;
            let lv = basis.values(x);
            let ld = basis.derivatives(x);
            orbit.eval_into(c, &mut u);
            orbit.derivative_into(c, &mut du);
            for (k, &tau) in delays.iter().enumerate() {
                orbit.eval_into(c - tau / period, &mut lags[k]);
                orbit.derivative_into(c - tau / period, &mut lag_d[k]);
            }
            let lag_refs: Vec<&[f64]> = lags.iter().map(Vec::as_slice).collect();
            system.rhs(0.0, &u, &lag_refs, &mut f);
            for a in 0..n {
                r[row + a] = du[a] - period * f[a];
            }
            reference.derivative_into(c, &mut du_ref);
            r[t_col] += w * h * u.iter().zip(&du_ref).map(|(p, q)| p * q).sum::<f64>();
            let Some(jm) = jac.as_mut() else { continue };
            let (a0, ak) = system.jacobians_at(&u, &lag_refs);
            for j in 0..=m {
                let col = ((i * m + j) % np) * n;
                for a in 0..n {
                    jm[(row + a, col + a)] += ld[j] / h;
                    for b in 0..n {
                        jm[(row + a, col + b)] -= period * a0[(a, b)] * lv[j];
                    }
                    jm[(t_col, col + a)] += w * h * lv[j] * du_ref[a];
                }
            }
            for (k, &tau) in delays.iter().enumerate() {
                let (ik, xk) = orbit.locate(c - tau / period);
                let lk = basis.values(xk);
                for (j, lkj) in lk.iter().enumerate().take(m + 1) {
                    let col = ((ik * m + j) % np) * n;
                    for a in 0..n {
                        for b in 0..n {
                            jm[(row + a, col + b)] -= period * ak[k][(a, b)] * lkj;
                        }
                    }
                }
            }
            for a in 0..n {
                let mut d = -f[a];
                for (k, &tau) in delays.iter().enumerate() {
                    let s: f64 = (0..n).map(|b| ak[k][(a, b)] * lag_d[k][b]).sum();
                    d -= s * tau / period;
                }
                jm[(row + a, t_col)] = d;
            }
        }
    }
    (r, jac)
}

/// The largest peak-to-peak amplitude over the states.
pub(crate) fn peak_to_peak(orbit: &PeriodicOrbit) -> f64 {
    orbit
        .amplitude()
        .iter()
        .fold(0.0f64, |acc, a| acc.max(2.0 * a))
}

pub(crate) fn max_abs_value(orbit: &PeriodicOrbit) -> f64 {
    orbit
        .values
        .iter()
        .flatten()
        .fold(0.0f64, |acc, v| acc.max(v.abs()))
}

/// Corrects `guess` to a periodic orbit of `system` at its current parameters (the parameter
/// is not an unknown; `guess.parameter` is carried over), by Newton's method on the collocation
/// system with the phase condition against `guess`.
///
/// # Errors
/// [`OrbitError::Invalid`] for an invalid orbit or options, or an orbit whose dimension is not
/// the system's; [`OrbitError::TooLarge`] above [`MAX_UNKNOWNS`]; [`OrbitError::Newton`] when
/// Newton does not converge (singular Jacobian, non-finite residual, iterations exhausted, a
/// non-positive period); [`OrbitError::Collapsed`] when it converged onto an equilibrium.
pub fn correct(
    system: &NonlinearSystem,
    guess: &PeriodicOrbit,
    options: &OrbitOptions,
) -> Result<PeriodicOrbit, OrbitError> {
    options.validate()?;
    check(system, guess, 0)?;
    let mut orbit = guess.clone();
    newton(options, &mut orbit, false, |o, jacobian| {
        Ok(assemble(system, o, guess, jacobian, 0))
    })?;
    check_collapse(&orbit, options)?;
    Ok(orbit)
}

pub(crate) fn check_collapse(
    orbit: &PeriodicOrbit,
    options: &OrbitOptions,
) -> Result<(), OrbitError> {
    let amplitude = peak_to_peak(orbit);
    if amplitude < options.min_amplitude {
        return Err(OrbitError::Collapsed {
            amplitude,
            threshold: options.min_amplitude,
        });
    }
    Ok(())
}

/// Newton's method on `F(orbit) = 0`, the unknowns those of [`unknowns`] followed, when
/// `free_parameter`, by `orbit.parameter`; `f(orbit, jacobian)` returns the residual and, when
/// asked, the Jacobian. Returns the iterations used.
pub(crate) fn newton<F>(
    options: &OrbitOptions,
    orbit: &mut PeriodicOrbit,
    free_parameter: bool,
    mut f: F,
) -> Result<usize, OrbitError>
where
    F: FnMut(&PeriodicOrbit, bool) -> Result<(DVector<f64>, Option<DMatrix<f64>>), OrbitError>,
{
    let fail = |iterations: usize, residual: f64, reason: &str| OrbitError::Newton {
        iterations,
        residual,
        reason: reason.into(),
    };
    let base = orbit.points() * orbit.dim() + 1;
    let mut residual = f64::INFINITY;
    for it in 1..=options.max_iterations {
        let (r, j) = f(orbit, true)?;
        let j = j.ok_or_else(|| fail(it - 1, residual, "no Jacobian"))?;
        residual = r.amax();
        if !residual.is_finite() || j.iter().any(|v| !v.is_finite()) {
            return Err(fail(it - 1, residual, "a non-finite residual or Jacobian"));
        }
        let dz = j
            .lu()
            .solve(&(-&r))
            .ok_or_else(|| fail(it - 1, residual, "singular Jacobian"))?;
        if dz.iter().any(|v| !v.is_finite()) {
            return Err(fail(it - 1, residual, "a non-finite Newton step"));
        }
        apply_step(orbit, &dz.as_slice()[..base]);
        if free_parameter {
            orbit.parameter += dz[base];
        }
        if orbit.period.is_nan() || orbit.period <= 0.0 {
            return Err(fail(it, residual, "the period became non-positive"));
        }
        let scale = 1.0
            + max_abs_value(orbit)
                .max(orbit.period)
                .max(orbit.parameter.abs());
        if dz.amax() <= options.tolerance * scale {
            let (r, _) = f(orbit, false)?;
            residual = r.amax();
            if residual <= options.tolerance * (1.0 + max_abs_value(orbit)) {
                return Ok(it);
            }
        }
    }
    Err(fail(
        options.max_iterations,
        residual,
        "no convergence within the iteration limit",
    ))
}

#[cfg(test)]
mod tests {
    use num_complex::Complex64;

    use super::*;
    use crate::expr::Parameters;

    fn system() -> NonlinearSystem {
        let table: toml::Table = toml::from_str("a = 1.3\ntau = 0.7\nsigma = 5.1\n").unwrap();
        NonlinearSystem::new(
            vec!["x".into(), "y".into()],
            vec![
                "-a * y(t - tau) * (1 + x) + sin(x(t - sigma))".into(),
                "x - 0.5 * y^3 + x(t - tau) * y".into(),
            ],
            Parameters::from_toml(&table).unwrap(),
        )
        .unwrap()
    }

    /// The exact Jacobian, the `T` column with the moving delayed arguments included, against
    /// central differences (a delay longer than the period among them).
    #[test]
    fn jacobian_matches_central_differences() {
        let sys = system();
        let v = [Complex64::new(1.0, 0.3), Complex64::new(-0.2, 0.8)];
        let orbit = PeriodicOrbit::from_hopf(0.0, &[0.1, -0.2], 2.5, &v, 0.4, 7, 4).unwrap();
        let mut reference = orbit.clone();
        reference.values.iter_mut().for_each(|u| u[0] += 0.1 * u[1]);
        let (_, j) = assemble(&sys, &orbit, &reference, true, 0);
        let j = j.unwrap();
        let z = unknowns(&orbit);
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for col in 0..z.len() {
            let mut dz = vec![0.0; z.len()];
            dz[col] = h;
            let mut plus = orbit.clone();
            apply_step(&mut plus, &dz);
            dz[col] = -h;
            let mut minus = orbit.clone();
            apply_step(&mut minus, &dz);
            let rp = assemble(&sys, &plus, &reference, false, 0).0;
            let rm = assemble(&sys, &minus, &reference, false, 0).0;
            for row in 0..z.len() {
                let fd = (rp[row] - rm[row]) / (2.0 * h);
                worst = worst.max((fd - j[(row, col)]).abs() / (1.0 + j[(row, col)].abs()));
            }
        }
        assert!(worst < 1e-6, "worst relative difference {worst:e}");
    }

    #[test]
    fn a_solution_is_a_fixed_point_and_the_phase_condition_holds() {
        let table: toml::Table = toml::from_str("alpha = 2\n").unwrap();
        let sys = NonlinearSystem::new(
            vec!["y".into()],
            vec!["-alpha * y(t - 1) * (1 + y)".into()],
            Parameters::from_toml(&table).unwrap(),
        )
        .unwrap();
        let guess = PeriodicOrbit::from_hopf(
            2.0,
            &[0.0],
            std::f64::consts::FRAC_PI_2,
            &[Complex64::new(1.0, 0.0)],
            1.5,
            30,
            5,
        )
        .unwrap();
        let o = correct(&sys, &guess, &OrbitOptions::default()).unwrap();
        let (r, _) = assemble(&sys, &o, &o, false, 0);
        assert!(r.amax() < 1e-9);
        let again = correct(&sys, &o, &OrbitOptions::default()).unwrap();
        assert!((again.period - o.period).abs() < 1e-12);
        assert!(o.period > 4.0 && o.values.first() == o.values.last());
    }
}
