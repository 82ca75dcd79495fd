//! Integrators for delay differential equations (DDEs) with constant delays
//!
//! `x'(t) = f(t, x(t), x(t - tau_1), ..., x(t - tau_K))`, `t >= t0`, `x(t) = phi(t)` for `t <= t0`.
//!
//! - [`DdeSystem`]: the right-hand side and its delays ([`FnSystem`] from a closure,
//!   [`LinearDde`] for `x' = A0 x + sum_k A_k x(t - tau_k)` with dense matrices,
//!   [`SparseLinearDde`] with sparse ones at `O(nnz)` per evaluation); [`History`]: the initial function
//!   `phi` (constant, a closure, or a previous [`Trajectory`]).
//! - [`DdeIntegrator`]: one object-safe trait for every method; the [`registry()`] lists them
//!   (with [`integrator_by_name`] and [`INTEGRATOR_NAMES`]):
//!   - [`Rk4Hermite`] (`"rk4-hermite"`): classical RK4 with a fixed step and a cubic Hermite
//!     history, order 4, four right-hand side evaluations per step;
//!   - [`MethodOfSteps`] (`"method-of-steps"`): Dormand-Prince 5(4) with its continuous
//!     extension, stepping exactly onto the propagated breakpoints, adaptive under `rtol`/`atol`,
//!     order 5, six evaluations per accepted step (FSAL);
//!   - [`MethodOfStepsDop853`] (`"method-of-steps-dop853"`): the same method of steps with
//!     Dormand-Prince 8(5,3) ("DOP853") and its 7th-order continuous extension, order 8,
//!     fifteen evaluations per accepted step. The method of steps is generic over the
//!     [`EmbeddedPair`]; the two pairs are [`Dp54`] and [`Dop853`].
//! - Options per method ([`Rk4Options`], [`MethodOfStepsOptions`]) for a method called by its
//!   type, and their union [`IntegratorOptions`] for a method chosen by name ([`options`]).
//! - [`Trajectory`]: samples with derivatives, Hermite interpolation, [`Counts`], CSV export.
//! - With the `testing` feature, `integrators::testing`: the gallery of DDEs with exact
//!   solutions and `check_integrator`, the harness every integrator here passes.
//!
//! # Smoothness and breakpoints
//! The solution of a DDE is in general not smooth: `x'` jumps at `t0` (the history's derivative
//! need not match `f`), and the jump propagates to `x''` at `t0 + tau_k`, to `x'''` at
//! `t0 + tau_j + tau_k`, ... (Bellen & Zennaro, *Numerical Methods for Delay Differential
//! Equations*, OUP 2003, on the propagation of discontinuities). A one-step method of order `p` keeps its order only if its
//! steps do not straddle breakpoints of order `< p` and the delayed values it uses are accurate to
//! `O(h^{p})` (Bellen & Zennaro, on continuous extensions of one-step methods). [`MethodOfSteps`] steps onto every breakpoint up to
//! [`MethodOfStepsOptions::breakpoint_order`]; [`Rk4Hermite`] has a fixed grid, so it is of order 4
//! when every delay is a multiple of the step (the breakpoints are then grid points) or when the
//! history is consistent enough for the solution to be smooth; otherwise its order drops near
//! `t0 + tau_k`.
//!
//! # Example
//! ```
//! use integrators::{integrator_by_name, FnSystem, History, IntegratorOptions};
//! // x' = -x(t - 1), x = 1 before 0.
//! let decay = FnSystem::new(1, vec![1.0], |_t, _x, d, dx| dx[0] = -d[0][0]);
//! let rk4 = integrator_by_name("rk4-hermite").unwrap();
//! let opts = IntegratorOptions { dt: 0.01, ..Default::default() };
//! let tr = rk4.integrate(&decay, &History::constant(vec![1.0]), 0.0, 2.0, &opts).unwrap();
//! assert!((tr.final_state()[0] + 0.5).abs() < 1e-9); // x(2) = -1/2
//! ```
#![warn(missing_docs)]

pub mod error;
pub mod history;
pub mod integrator;
pub mod linear;
pub mod method_of_steps;
pub mod options;
pub mod registry;
pub mod rk4_hermite;
pub mod sparse;
pub mod system;
#[cfg(feature = "testing")]
pub mod testing;
pub mod trajectory;

pub use error::IntegratorError;
pub use history::{History, HistoryFn};
pub(crate) use integrator::call_rhs;
pub use integrator::{
    validate_problem, DdeIntegrator, SampleSink, MAX_BREAKPOINTS, MAX_HISTORY_BYTES,
};
pub use linear::LinearDde;
pub use method_of_steps::{Dop853, Dp54, EmbeddedPair, MethodOfSteps, MethodOfStepsDop853};
pub use options::{IntegratorOptions, MethodOfStepsOptions, Output, Rk4Options};
pub use registry::{integrator_by_name, registry, IntegratorEntry, INTEGRATOR_NAMES};
pub use rk4_hermite::Rk4Hermite;
pub use sparse::{CsrMatrix, SparseLinearDde};
pub use system::{DdeSystem, FnSystem};
pub use trajectory::{Counts, Trajectory};
