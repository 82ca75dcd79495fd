//! Equilibria by Newton's method: `x*` with `F(x*) = f(x*, x*, ..., x*) = 0`.
//!
//! A constant solution `x(t) = x*` of `x'(t) = f(x(t), x(t - tau_1), ..., x(t - tau_K))` makes
//! every delayed value equal to `x*`, so it solves the algebraic system `F(x) = 0` whose Jacobian
//! is `F'(x) = A0(x) + sum_k A_k(x)`, `A0 = df/dx(t)`, `A_k = df/dx(t - tau_k)` (exact, from the
//! symbolic derivatives). The Newton step `F'(x) dx = -F(x)` is damped by backtracking
//! (Armijo's rule on `|F|`, the step halved until `|F(x + l dx)| <= (1 - l/2) |F(x)|`; Dennis &
//! Schnabel, *Numerical Methods for Unconstrained Optimization and Nonlinear Equations*, SIAM
//! 1996, §6.3), which keeps the iteration from being thrown far off by a poor guess.

use super::error::NonlinearError;
use super::model::NonlinearSystem;

/// An equilibrium found by Newton's method.
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// `x*`.
    pub state: Vec<f64>,
    /// `max_i |f_i(x*, ..., x*)|`.
    pub residual: f64,
    /// Newton iterations taken.
    pub iterations: usize,
}

/// Options of [`equilibrium`].
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonOptions {
    /// Converged when `max |F| <= tolerance * (1 + max |x|)`, or when the Newton step is at
    /// rounding level (`max |dx| <= 4 eps (1 + max |x|)`) with `max |F| <= 1e-8 (1 + max |x|)`.
    pub tolerance: f64,
    /// At most this many iterations.
    pub max_iterations: usize,
    /// At most this many halvings of a step.
    pub max_halvings: usize,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-15,
            max_iterations: 100,
            max_halvings: 40,
        }
    }
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The equilibrium reached by damped Newton from `guess`.
///
/// # Errors
/// [`NonlinearError::Invalid`] for a guess of the wrong size or not finite;
/// [`NonlinearError::Newton`] when `f` is not finite at an iterate, the Jacobian is singular,
/// no damped step decreases `|F|`, or the iterations run out.
pub fn equilibrium(
    system: &NonlinearSystem,
    guess: &[f64],
    options: &NewtonOptions,
) -> Result<Equilibrium, NonlinearError> {
    let n = system.dim();
    if n > super::model::MAX_DENSE_DIM {
        return Err(NonlinearError::Invalid {
            field: "nonlinear_system.states".into(),
            message: format!(
                "{n} states: Newton's dense Jacobian is limited to {} states",
                super::model::MAX_DENSE_DIM
            ),
        });
    }
    if guess.len() != n {
        return Err(NonlinearError::Invalid {
            field: "equilibrium.guess".into(),
            message: format!("{} values for {n} states", guess.len()),
        });
    }
    if let Some(i) = guess.iter().position(|v| !v.is_finite()) {
        return Err(NonlinearError::Invalid {
            field: format!("equilibrium.guess[{i}]"),
            message: format!("{} is not finite", guess[i]),
        });
    }
    let fail = |iterations: usize, residual: f64, reason: String| NonlinearError::Newton {
        guess: guess.to_vec(),
        iterations,
        residual,
        reason,
    };
    let mut x = guess.to_vec();
    let mut f = system.residual(&x);
    if f.iter().any(|v| !v.is_finite()) {
        return Err(fail(0, f64::NAN, "f is not finite at the guess".into()));
    }
    for iteration in 0..=options.max_iterations {
        let residual = max_abs(&f);
        if residual <= options.tolerance * (1.0 + max_abs(&x)) {
            return Ok(Equilibrium {
                state: x,
                residual,
                iterations: iteration,
            });
        }
        if iteration == options.max_iterations {
            break;
        }
        let jacobian = system.equilibrium_jacobian(&x);
        if jacobian.iter().any(|v| !v.is_finite()) {
            return Err(fail(
                iteration,
                residual,
                "the Jacobian is not finite".into(),
            ));
        }
        let rhs = nalgebra::DVector::from_iterator(n, f.iter().map(|v| -v));
        let step = match jacobian.lu().solve(&rhs) {
            Some(s) if s.iter().all(|v| v.is_finite()) => s,
            _ => {
                return Err(fail(
                    iteration,
                    residual,
                    format!("the Jacobian A0 + sum_k A_k is singular at {x:?}"),
                ))
            }
        };
        let scale = 1.0 + max_abs(&x);
        let step_size = step.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if step_size <= 4.0 * f64::EPSILON * scale && residual <= 1e-8 * scale {
            return Ok(Equilibrium {
                state: x,
                residual,
                iterations: iteration,
            });
        }
        let f_norm = norm(&f);
        let mut lambda = 1.0;
        let mut accepted = None;
        for _ in 0..=options.max_halvings {
            let trial: Vec<f64> = x
                .iter()
                .zip(step.iter())
                .map(|(a, d)| a + lambda * d)
                .collect();
            let ft = system.residual(&trial);
            if ft.iter().all(|v| v.is_finite()) && norm(&ft) <= (1.0 - 0.5 * lambda) * f_norm {
                accepted = Some((trial, ft));
                break;
            }
            lambda *= 0.5;
        }
        match accepted {
            Some((trial, ft)) => {
                x = trial;
                f = ft;
            }
            None => {
                // Near rounding level no step may decrease |F|: accept if the full step is
                // already negligible against x.
                if step_size <= 1e-13 * scale && residual <= 1e-8 * scale {
                    return Ok(Equilibrium {
                        state: x,
                        residual,
                        iterations: iteration,
                    });
                }
                return Err(fail(
                    iteration,
                    residual,
                    "no damped Newton step decreases |f|".into(),
                ));
            }
        }
    }
    let residual = max_abs(&f);
    Err(fail(
        options.max_iterations,
        residual,
        "the iterations ran out".into(),
    ))
}
