//! Nonlinear delay systems from their equations (design document §8):
//! `x'(t) = f(x(t), x(t - tau_1), ..., x(t - tau_K))` with constant delays `tau_k`, the
//! right-hand sides written in the expression language of [`crate::expr`].
//!
//! - [`model`]: the validated system, compiled for evaluation, an [`integrators::DdeSystem`];
//!   its exact Jacobians `A0 = df/dx(t)`, `A_k = df/dx(t - tau_k)` by symbolic differentiation
//!   ([`crate::expr::Expr::derivative`]), never by finite differences.
//! - [`mod@equilibrium`]: constant solutions `f(x*, ..., x*) = 0` by damped Newton with the
//!   Jacobian `A0 + sum_k A_k`.
//! - [`mod@linearise`]: `y' = A0 y(t) + sum_k A_k y(t - tau_k)` at `x*`, a
//!   [`spectral::LinearDelaySystem`]; `x*` is locally asymptotically stable when every root of
//!   `det(s I - A0 - sum_k A_k e^{-s tau_k}) = 0` has `Re s < 0`, unstable when one has
//!   `Re s > 0` (Hale & Verduyn Lunel 1993, ch. 10), and a pair crossing the imaginary axis at
//!   `s = +-i omega` as a parameter varies is a Hopf point.
//! - [`mod@follow`]: the equilibrium followed along a parameter (secant predictor + Newton).
//! - [`mod@file`]: the `[nonlinear_system]` problem file.

mod compile;
pub mod equilibrium;
pub mod error;
pub mod file;
pub mod follow;
pub mod linearise;
pub mod model;
#[cfg(test)]
mod tests;

pub use equilibrium::{equilibrium, Equilibrium, NewtonOptions};
pub use error::NonlinearError;
pub use file::NonlinearProblem;
pub use follow::follow;
pub use linearise::{linearise, Linearisation};
pub use model::NonlinearSystem;
