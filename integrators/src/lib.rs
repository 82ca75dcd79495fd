//! Integrators for delay differential equations (DDEs) with constant delays
//!
//! `x'(t) = f(t, x(t), x(t - tau_1), ..., x(t - tau_K))`, `t >= t0`, `x(t) = phi(t)` for `t <= t0`.
//!
//! - [`DdeSystem`]: the right-hand side and its delays; [`History`]: the initial function `phi`
//!   (constant, a closure, or a previous [`Trajectory`]).
//! - [`DdeIntegrator`]: one object-safe trait for every method; [`integrator_by_name`] and
//!   [`INTEGRATOR_NAMES`] list them:
//!   - [`Rk4Hermite`] (`"rk4-hermite"`): classical RK4 with a fixed step and a cubic Hermite
//!     history, order 4, four right-hand side evaluations per step;
//!   - [`MethodOfSteps`] (`"method-of-steps"`): Dormand-Prince 5(4) with its continuous
//!     extension, stepping exactly onto the propagated breakpoints, adaptive under `rtol`/`atol`,
//!     order 5, six evaluations per accepted step (FSAL);
//!   - [`MethodOfStepsDop853`] (`"method-of-steps-dop853"`): the same method of steps with
//!     Dormand-Prince 8(5,3) ("DOP853") and its 7th-order continuous extension, order 8,
//!     fifteen evaluations per accepted step.
//! - [`Trajectory`]: samples with derivatives, Hermite interpolation, [`Counts`], CSV export.
//!
//! # Smoothness and breakpoints
//! The solution of a DDE is in general not smooth: `x'` jumps at `t0` (the history's derivative
//! need not match `f`), and the jump propagates to `x''` at `t0 + tau_k`, to `x'''` at
//! `t0 + tau_j + tau_k`, ... (Bellen & Zennaro, *Numerical Methods for Delay Differential
//! Equations*, OUP 2003, on the propagation of discontinuities). A one-step method of order `p` keeps its order only if its
//! steps do not straddle breakpoints of order `< p` and the delayed values it uses are accurate to
//! `O(h^{p})` (Bellen & Zennaro, on continuous extensions of one-step methods). [`MethodOfSteps`] steps onto every breakpoint up to
//! [`IntegratorOptions::breakpoint_order`]; [`Rk4Hermite`] has a fixed grid, so it is of order 4
//! when every delay is a multiple of the step (the breakpoints are then grid points) or when the
//! history is consistent enough for the solution to be smooth; otherwise its order drops near
//! `t0 + tau_k`.
//!
//! # Example
//! ```
//! use integrators::{integrator_by_name, DdeSystem, History, IntegratorOptions};
//! struct Decay;
//! impl DdeSystem for Decay {
//!     fn dim(&self) -> usize { 1 }
//!     fn delays(&self) -> &[f64] { &[1.0] }
//!     fn rhs(&self, _t: f64, _x: &[f64], d: &[&[f64]], dx: &mut [f64]) { dx[0] = -d[0][0]; }
//! }
//! let rk4 = integrator_by_name("rk4-hermite").unwrap();
//! let opts = IntegratorOptions { dt: 0.01, ..Default::default() };
//! let tr = rk4.integrate(&Decay, &History::constant(vec![1.0]), 0.0, 2.0, &opts).unwrap();
//! assert!((tr.final_state()[0] + 0.5).abs() < 1e-9); // x(2) = -1/2
//! ```
#![warn(missing_docs)]

pub mod dop853;
pub mod error;
pub mod history;
pub mod method_of_steps;
pub mod rk4_hermite;
pub mod trajectory;

pub use dop853::MethodOfStepsDop853;
pub use error::IntegratorError;
pub use history::{History, HistoryFn};
pub use method_of_steps::MethodOfSteps;
pub use rk4_hermite::Rk4Hermite;
pub use trajectory::{Counts, Trajectory};

/// A delay differential equation `x'(t) = f(t, x(t), x(t - tau_1), ..., x(t - tau_K))` with
/// constant delays.
pub trait DdeSystem {
    /// The state dimension `n >= 1`.
    fn dim(&self) -> usize;
    /// The delays `tau_k > 0` (possibly none: an ODE).
    fn delays(&self) -> &[f64];
    /// Writes `f(t, x, delayed)` into `dx`; `delayed[k]` is `x(t - tau_k)`.
    fn rhs(&self, t: f64, x: &[f64], delayed: &[&[f64]], dx: &mut [f64]);
}

/// Which samples an integration returns.
#[derive(Debug, Clone, PartialEq)]
pub enum Output {
    /// Every `k`-th step, always with the first and the last time (`k >= 1`).
    Every(usize),
    /// Exactly these times (increasing, inside `[t0, t_end]`), interpolated (RK4: cubic Hermite
    /// on the step; method of steps: the Dormand-Prince continuous extension).
    Times(Vec<f64>),
}

/// Options of an integration. Each method reads the fields it needs.
#[derive(Debug, Clone, PartialEq)]
pub struct IntegratorOptions {
    /// [`Rk4Hermite`]: the fixed step.
    pub dt: f64,
    /// [`MethodOfSteps`]: relative tolerance.
    pub rtol: f64,
    /// [`MethodOfSteps`]: absolute tolerance.
    pub atol: f64,
    /// [`MethodOfSteps`]: first trial step (`None`: Hairer-Norsett-Wanner's starting-step
    /// heuristic).
    pub first_step: Option<f64>,
    /// [`MethodOfSteps`]: maximum step (`None`: unbounded; the step never exceeds the smallest
    /// delay in any case).
    pub max_step: Option<f64>,
    /// [`MethodOfSteps`]: breakpoints `t0 + sum_k m_k tau_k` with `1 <= sum_k m_k <= order` are
    /// stepped onto exactly.
    pub breakpoint_order: usize,
    /// [`Rk4Hermite`]: allow delays shorter than `dt` by iterating each step to a fixed point
    /// (otherwise [`IntegratorError::DelayShorterThanStep`]).
    pub iterate_short_delays: bool,
    /// [`Rk4Hermite`]: maximum fixed-point iterations per step.
    pub max_iterations: usize,
    /// Upper bound on the number of steps (accepted plus rejected).
    pub max_steps: usize,
    /// Which samples to return.
    pub output: Output,
}

impl Default for IntegratorOptions {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            rtol: 1e-8,
            atol: 1e-10,
            first_step: None,
            max_step: None,
            breakpoint_order: 5,
            iterate_short_delays: false,
            max_iterations: 50,
            max_steps: 100_000_000,
            output: Output::Every(1),
        }
    }
}

/// Memory budget of the history an integrator keeps to look delayed values up: 256 MiB.
/// [`Rk4Hermite`] checks its ring buffer against it before allocating, the method of steps its
/// stored dense output as it grows ([`IntegratorError::HistoryTooLarge`]).
pub const MAX_HISTORY_BYTES: u64 = 1 << 28;

/// Budget of the breakpoints the method of steps steps onto: at most this many
/// ([`IntegratorError::TooManyBreakpoints`]), 8 MB of times.
pub const MAX_BREAKPOINTS: usize = 1 << 20;

/// Receives the output samples of an integration as they are produced, so that a long run need
/// not be held in memory ([`DdeIntegrator::integrate_into`]). A [`Trajectory`] is a sink that
/// keeps them all.
pub trait SampleSink {
    /// One sample `(t, x(t), x'(t))`, in increasing time.
    ///
    /// # Errors
    /// Any error stops the integration and is returned by it (for example
    /// [`IntegratorError::OutputStopped`] when the output cannot be written).
    fn sample(&mut self, t: f64, x: &[f64], dx: &[f64]) -> Result<(), IntegratorError>;
}

impl SampleSink for Trajectory {
    fn sample(&mut self, t: f64, x: &[f64], dx: &[f64]) -> Result<(), IntegratorError> {
        self.push(t, x, dx);
        Ok(())
    }
}

/// An integrator of [`DdeSystem`]s. Object safe: `Box<dyn DdeIntegrator>`.
pub trait DdeIntegrator: Send + Sync {
    /// The name used by [`integrator_by_name`].
    fn name(&self) -> &'static str;
    /// The declared order of convergence.
    fn order(&self) -> u32;
    /// True for error-controlled step sizes (accuracy set by `rtol`/`atol`), false for a fixed
    /// step (`dt`).
    fn is_adaptive(&self) -> bool;
    /// Integrates from `t0` to `t_end` with `x(t) = history(t)` for `t <= t0`.
    ///
    /// # Errors
    /// Invalid options, delays, history or interval; blow-up; step-size failure.
    fn integrate(
        &self,
        system: &dyn DdeSystem,
        history: &History,
        t0: f64,
        t_end: f64,
        options: &IntegratorOptions,
    ) -> Result<Trajectory, IntegratorError>;

    /// Integrates like [`DdeIntegrator::integrate`] but hands each output sample to `sink` as
    /// it is produced instead of keeping them, and returns the counts. The memory then is the
    /// history the method needs (bounded by the delay, [`MAX_HISTORY_BYTES`]) plus what the
    /// sink keeps. The default runs [`DdeIntegrator::integrate`] and replays its samples; the
    /// built-in methods stream.
    ///
    /// # Errors
    /// Those of [`DdeIntegrator::integrate`], and any error of the sink.
    fn integrate_into(
        &self,
        system: &dyn DdeSystem,
        history: &History,
        t0: f64,
        t_end: f64,
        options: &IntegratorOptions,
        sink: &mut dyn SampleSink,
    ) -> Result<Counts, IntegratorError> {
        let traj = self.integrate(system, history, t0, t_end, options)?;
        for i in 0..traj.len() {
            sink.sample(traj.times()[i], traj.state(i), traj.derivative(i))?;
        }
        Ok(traj.counts())
    }
}

/// The names accepted by [`integrator_by_name`].
pub const INTEGRATOR_NAMES: &[&str] = &["rk4-hermite", "method-of-steps", "method-of-steps-dop853"];

/// The integrator called `name` (one of [`INTEGRATOR_NAMES`]).
///
/// # Errors
/// [`IntegratorError::UnknownIntegrator`].
pub fn integrator_by_name(name: &str) -> Result<Box<dyn DdeIntegrator>, IntegratorError> {
    match name {
        "rk4-hermite" => Ok(Box::new(Rk4Hermite)),
        "method-of-steps" => Ok(Box::new(MethodOfSteps)),
        "method-of-steps-dop853" => Ok(Box::new(MethodOfStepsDop853)),
        _ => Err(IntegratorError::UnknownIntegrator {
            name: name.to_string(),
            known: INTEGRATOR_NAMES.join(", "),
        }),
    }
}

/// Checks what every method needs; returns the largest delay (0 without delays).
pub(crate) fn validate_common(
    system: &dyn DdeSystem,
    history: &History,
    t0: f64,
    t_end: f64,
    options: &IntegratorOptions,
) -> Result<f64, IntegratorError> {
    let dim = system.dim();
    if dim == 0 {
        return Err(IntegratorError::ZeroDimension);
    }
    if !t0.is_finite() || !t_end.is_finite() || t_end < t0 {
        return Err(IntegratorError::InvalidInterval { t0, t_end });
    }
    let mut tau_max = 0.0_f64;
    for (index, &value) in system.delays().iter().enumerate() {
        if !(value > 0.0 && value.is_finite()) {
            return Err(IntegratorError::InvalidDelay { index, value });
        }
        tau_max = tau_max.max(value);
    }
    history.validate(dim, t0, tau_max)?;
    match &options.output {
        Output::Every(0) => {
            return Err(IntegratorError::InvalidOutput {
                reason: "Output::Every(0): k must be at least 1".into(),
            })
        }
        Output::Every(_) => {}
        Output::Times(ts) => {
            for (i, &t) in ts.iter().enumerate() {
                if !(t >= t0 && t <= t_end) {
                    return Err(IntegratorError::InvalidOutput {
                        reason: format!("output time {t} outside [{t0}, {t_end}]"),
                    });
                }
                if i > 0 && t <= ts[i - 1] {
                    return Err(IntegratorError::InvalidOutput {
                        reason: format!("output times not strictly increasing at {t}"),
                    });
                }
            }
        }
    }
    Ok(tau_max)
}

/// Calls `system.rhs` with `delayed` cut into `K` slices of length `dim`, without allocating for
/// `K <= 8`.
#[inline]
pub(crate) fn call_rhs(
    system: &dyn DdeSystem,
    t: f64,
    x: &[f64],
    delayed: &[f64],
    dim: usize,
    dx: &mut [f64],
) {
    const STACK: usize = 8;
    let k = delayed.len() / dim;
    if k <= STACK {
        let mut slices: [&[f64]; STACK] = [&[]; STACK];
        for (s, c) in slices.iter_mut().zip(delayed.chunks_exact(dim)) {
            *s = c;
        }
        system.rhs(t, x, &slices[..k], dx);
    } else {
        let slices: Vec<&[f64]> = delayed.chunks_exact(dim).collect();
        system.rhs(t, x, &slices, dx);
    }
}
