//! The integrator interface: [`DdeIntegrator`] (object safe), [`SampleSink`] (streamed output),
//! the common validation of a problem and the memory budgets.

use crate::{Counts, DdeSystem, History, IntegratorError, IntegratorOptions, Output, Trajectory};

/// Memory budget of the history an integrator keeps to look delayed values up: 256 MiB.
/// [`crate::Rk4Hermite`] checks its ring buffer against it before allocating, the method of steps its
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
    /// The name used by [`crate::integrator_by_name`].
    fn name(&self) -> &'static str;
    /// The declared order of convergence.
    fn order(&self) -> u32;
    /// True for error-controlled step sizes (accuracy set by `rtol`/`atol`), false for a fixed
    /// step (`dt`).
    fn is_adaptive(&self) -> bool;
    /// Integrates from `t0` to `t_end` with `x(t) = history(t)` for `t <= t0`, handing each
    /// output sample to `sink` as it is produced (nothing is kept), and returns the counts. The
    /// memory is the history the method needs (bounded by the delay, [`MAX_HISTORY_BYTES`])
    /// plus what the sink keeps. `options` is the union of every method's options: a method
    /// reads its own fields (see [`crate::options`]).
    ///
    /// # Errors
    /// Invalid options, delays, history or interval; blow-up; step-size failure; any error of
    /// the sink.
    fn integrate_into(
        &self,
        system: &dyn DdeSystem,
        history: &History,
        t0: f64,
        t_end: f64,
        options: &IntegratorOptions,
        sink: &mut dyn SampleSink,
    ) -> Result<Counts, IntegratorError>;

    /// Integrates like [`DdeIntegrator::integrate_into`] and keeps every sample in a
    /// [`Trajectory`] with the counts.
    ///
    /// # Errors
    /// Those of [`DdeIntegrator::integrate_into`].
    fn integrate(
        &self,
        system: &dyn DdeSystem,
        history: &History,
        t0: f64,
        t_end: f64,
        options: &IntegratorOptions,
    ) -> Result<Trajectory, IntegratorError> {
        let mut traj = Trajectory::empty(system.dim(), self.name());
        let counts = self.integrate_into(system, history, t0, t_end, options, &mut traj)?;
        traj.set_counts(counts);
        Ok(traj)
    }
}

/// Checks what every method needs (a positive dimension, a finite interval with `t_end >= t0`,
/// positive finite delays, a history of the system's dimension covering `[t0 - tau_max, t0]`,
/// a valid output request) and returns the largest delay (0 without delays). An integrator
/// written outside this crate calls it first to reject bad input with the same typed errors.
///
/// # Errors
/// [`IntegratorError::ZeroDimension`], [`IntegratorError::InvalidInterval`],
/// [`IntegratorError::InvalidDelay`], [`IntegratorError::HistoryDimension`],
/// [`IntegratorError::HistoryTooShort`], [`IntegratorError::InvalidOutput`].
pub fn validate_problem(
    system: &dyn DdeSystem,
    history: &History,
    t0: f64,
    t_end: f64,
    output: &Output,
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
    match output {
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
