//! The linearisation at an equilibrium: `y'(t) = A0 y(t) + sum_k A_k y(t - tau_k)` with
//! `A0 = df/dx(t)` and `A_k = df/dx(t - tau_k)` at `x*` (exact, symbolic), one term per distinct
//! delay. Its characteristic roots decide the local stability of `x*` (the principle of
//! linearised stability for retarded equations: Hale & Verduyn Lunel, *Introduction to
//! Functional Differential Equations*, Springer 1993, ch. 10; Diekmann et al., *Delay
//! Equations*, Springer 1995, ch. VII).

use spectral::{DelayedTerm, LinearDelaySystem};

use super::equilibrium::Equilibrium;
use super::error::NonlinearError;
use super::model::NonlinearSystem;

/// An equilibrium with its linearisation.
#[derive(Debug, Clone)]
pub struct Linearisation {
    /// The equilibrium.
    pub equilibrium: Equilibrium,
    /// `A0`, and `(tau_k, A_k)` for each delay whose `A_k` is not zero.
    pub system: LinearDelaySystem,
}

/// The linear delay system of `system` at the constant state `x`. Terms whose `A_k` vanishes at
/// `x` are left out (they do not change the characteristic equation).
///
/// # Errors
/// [`NonlinearError::Linearisation`] for a non-finite Jacobian entry or a system the spectral
/// crate refuses.
pub fn linearise(system: &NonlinearSystem, x: &[f64]) -> Result<LinearDelaySystem, NonlinearError> {
    let (a0, ak) = system.jacobians(x);
    let fail = |message: String| NonlinearError::Linearisation {
        state: x.to_vec(),
        message,
    };
    if a0
        .iter()
        .chain(ak.iter().flat_map(|m| m.iter()))
        .any(|v| !v.is_finite())
    {
        return Err(fail("a Jacobian entry is not finite".into()));
    }
    let delayed = system
        .delay_values()
        .iter()
        .zip(ak)
        .filter(|(_, m)| m.iter().any(|&v| v != 0.0))
        .map(|(&tau, matrix)| DelayedTerm { tau, matrix })
        .collect();
    LinearDelaySystem::new(a0, delayed).map_err(|e| fail(e.to_string()))
}
