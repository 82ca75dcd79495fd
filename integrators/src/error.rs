//! The error type of the integrators.

/// What went wrong in an integration. Every variant names the offending quantity.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IntegratorError {
    /// The system has dimension 0.
    #[error("the system has dimension 0")]
    ZeroDimension,
    /// A step-size option (`dt`, `first_step`, `max_step`) is zero, negative or not finite.
    #[error("the step option `{what}` = {value} must be positive and finite")]
    InvalidStep {
        /// The name of the option.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// `t0` is not finite, or `t_end` is before `t0` or not finite.
    #[error("invalid interval: t0 = {t0}, t_end = {t_end} (both must be finite and t_end >= t0)")]
    InvalidInterval {
        /// The start.
        t0: f64,
        /// The end.
        t_end: f64,
    },
    /// The history has another dimension than the system.
    #[error("the history has dimension {found}, the system {expected}")]
    HistoryDimension {
        /// The dimension of the system.
        expected: usize,
        /// The dimension of the history.
        found: usize,
    },
    /// A history given as a trajectory does not cover `[t0 - tau_max, t0]`.
    #[error("the history trajectory covers [{start}, {end}] but [{needed_start}, {needed_end}] is needed")]
    HistoryTooShort {
        /// First time of the history trajectory.
        start: f64,
        /// Last time of the history trajectory.
        end: f64,
        /// `t0 - tau_max`.
        needed_start: f64,
        /// `t0`.
        needed_end: f64,
    },
    /// A delay is zero, negative or not finite.
    #[error("delay {index} is {value}: every delay must be positive and finite")]
    InvalidDelay {
        /// Index of the delay in `DdeSystem::delays()`.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A delay is shorter than the fixed step and iterating the step is not enabled.
    #[error("delay {index} = {tau} is shorter than the step dt = {dt}: reduce dt or set `iterate_short_delays`")]
    DelayShorterThanStep {
        /// Index of the delay.
        index: usize,
        /// Its value.
        tau: f64,
        /// The step.
        dt: f64,
    },
    /// A tolerance is zero, negative or not finite.
    #[error("the tolerance `{what}` = {value} must be positive and finite")]
    InvalidTolerance {
        /// `rtol` or `atol`.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// An output option is invalid (`every = 0`, or a requested time outside `[t0, t_end]` or out of order).
    #[error("invalid output request: {reason}")]
    InvalidOutput {
        /// What is wrong.
        reason: String,
    },
    /// The state became infinite or NaN (blow-up of the solution, or an unstable step).
    #[error(
        "the state became non-finite at t = {t} (blow-up of the solution or an unstable step size)"
    )]
    NonFiniteState {
        /// The time reached.
        t: f64,
    },
    /// The adaptive step size fell below the resolution of `t`.
    #[error("the step size {h} at t = {t} is too small (stiff problem or too strict tolerance)")]
    StepSizeTooSmall {
        /// The time reached.
        t: f64,
        /// The step size.
        h: f64,
    },
    /// More steps would be needed than `max_steps` allows.
    #[error("more than max_steps = {max_steps} steps would be needed (reached t = {t})")]
    TooManySteps {
        /// The limit.
        max_steps: usize,
        /// The time reached.
        t: f64,
    },
    /// The fixed-point iteration of a step with a delay shorter than the step did not converge.
    #[error("the fixed-point iteration of the step at t = {t} did not converge in {iterations} iterations (reduce dt)")]
    IterationDidNotConverge {
        /// Start of the step.
        t: f64,
        /// Iterations done.
        iterations: usize,
    },
    /// A time outside a trajectory was asked for.
    #[error("t = {t} is outside the trajectory [{start}, {end}]")]
    OutOfRange {
        /// The time asked for.
        t: f64,
        /// First time.
        start: f64,
        /// Last time.
        end: f64,
    },
    /// A trajectory was built from inconsistent samples.
    #[error("inconsistent trajectory samples: {reason}")]
    InvalidSamples {
        /// What is wrong.
        reason: String,
    },
    /// The history needed to look delayed values up would exceed
    /// [`crate::MAX_HISTORY_BYTES`]: a delay very long compared with the step (RK4 sizes its
    /// ring buffer as `ceil(tau_max / dt) + 3` samples; the method of steps keeps every step
    /// of the last `tau_max`). Checked before allocating.
    #[error("the history for the delay tau_max = {tau_max} s at the step {dt} s needs {bytes:.3e} bytes, more than the budget of {budget} bytes: increase dt or shorten the delay")]
    HistoryTooLarge {
        /// The largest delay.
        tau_max: f64,
        /// The step (RK4) or the current step (method of steps).
        dt: f64,
        /// Bytes needed.
        bytes: f64,
        /// Bytes allowed.
        budget: u64,
    },
    /// The breakpoints `t0 + sum m_k tau_k` inside the interval would exceed
    /// [`crate::MAX_BREAKPOINTS`] (many delays, short compared with the interval).
    #[error("more than {budget} breakpoints of order {order} for {delays} delays on this interval: lower breakpoint_order or shorten the interval")]
    TooManyBreakpoints {
        /// The breakpoint order.
        order: usize,
        /// The number of delays.
        delays: usize,
        /// The budget.
        budget: usize,
    },
    /// The [`crate::SampleSink`] receiving the output refused a sample (for example its output
    /// could not be written); the integration stopped there.
    #[error("the output stopped the integration: {reason}")]
    OutputStopped {
        /// Why.
        reason: String,
    },
    /// A system given by its matrices is malformed (wrong size, non-finite entry).
    #[error("invalid system: {reason}")]
    InvalidSystem {
        /// What is wrong.
        reason: String,
    },
    /// `integrator_by_name` got an unknown name.
    #[error("unknown integrator `{name}` (known: {known})")]
    UnknownIntegrator {
        /// The name given.
        name: String,
        /// The known names, comma separated.
        known: String,
    },
}
