//! Options of an integration: per method ([`Rk4Options`], [`MethodOfStepsOptions`]) and the
//! union [`IntegratorOptions`] that name-based dispatch ([`crate::DdeIntegrator`]) takes.
//!
//! A method called through its own type takes its own options, which hold only the fields it
//! reads ([`crate::Rk4Hermite::solve`], [`crate::MethodOfSteps::solve`]). A method chosen by name
//! at run time (`dde simulate --method NAME`, [`crate::integrator_by_name`]) takes the union and
//! converts it with `From<&IntegratorOptions>`: the fields another method reads are then
//! ignored, which is why the union exists only for that dispatch.

/// Which samples an integration returns.
#[derive(Debug, Clone, PartialEq)]
pub enum Output {
    /// Every `k`-th step, always with the first and the last time (`k >= 1`).
    Every(usize),
    /// Exactly these times (increasing, inside `[t0, t_end]`), interpolated (RK4: cubic Hermite
    /// on the step; method of steps: the Dormand-Prince continuous extension).
    Times(Vec<f64>),
}

/// The default bound on the number of steps.
const MAX_STEPS: usize = 100_000_000;

/// Options of [`crate::Rk4Hermite`]: a fixed step.
#[derive(Debug, Clone, PartialEq)]
pub struct Rk4Options {
    /// The fixed step.
    pub dt: f64,
    /// Allow delays shorter than `dt` by iterating each step to a fixed point (otherwise
    /// [`crate::IntegratorError::DelayShorterThanStep`]).
    pub iterate_short_delays: bool,
    /// Maximum fixed-point iterations per step.
    pub max_iterations: usize,
    /// Upper bound on the number of steps.
    pub max_steps: usize,
    /// Which samples to return.
    pub output: Output,
}

impl Default for Rk4Options {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            iterate_short_delays: false,
            max_iterations: 50,
            max_steps: MAX_STEPS,
            output: Output::Every(1),
        }
    }
}

impl Rk4Options {
    /// The defaults with the step `dt`.
    pub fn with_step(dt: f64) -> Self {
        Self {
            dt,
            ..Self::default()
        }
    }
}

/// Options of [`crate::MethodOfSteps`] (any embedded pair): error-controlled steps.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodOfStepsOptions {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// First trial step (`None`: Hairer-Norsett-Wanner's starting-step heuristic).
    pub first_step: Option<f64>,
    /// Maximum step (`None`: unbounded; the step never exceeds the smallest delay in any case).
    pub max_step: Option<f64>,
    /// Breakpoints `t0 + sum_k m_k tau_k` with `1 <= sum_k m_k <= order` are stepped onto
    /// exactly (at least [`crate::EmbeddedPair::MIN_BREAKPOINT_ORDER`] of the pair).
    pub breakpoint_order: usize,
    /// Upper bound on the number of steps (accepted plus rejected).
    pub max_steps: usize,
    /// Which samples to return.
    pub output: Output,
}

impl Default for MethodOfStepsOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-8,
            atol: 1e-10,
            first_step: None,
            max_step: None,
            breakpoint_order: 5,
            max_steps: MAX_STEPS,
            output: Output::Every(1),
        }
    }
}

impl MethodOfStepsOptions {
    /// The defaults with the tolerances `rtol`, `atol`.
    pub fn with_tolerances(rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol,
            ..Self::default()
        }
    }
}

/// The union of the options of every method, for a method chosen by name at run time
/// ([`crate::DdeIntegrator`]); each method converts it into its own options
/// ([`Rk4Options`], [`MethodOfStepsOptions`]) and ignores the other fields. Build it from a
/// method's own options with `From` to call that method by name with exactly those settings.
#[derive(Debug, Clone, PartialEq)]
pub struct IntegratorOptions {
    /// [`Rk4Options::dt`].
    pub dt: f64,
    /// [`MethodOfStepsOptions::rtol`].
    pub rtol: f64,
    /// [`MethodOfStepsOptions::atol`].
    pub atol: f64,
    /// [`MethodOfStepsOptions::first_step`].
    pub first_step: Option<f64>,
    /// [`MethodOfStepsOptions::max_step`].
    pub max_step: Option<f64>,
    /// [`MethodOfStepsOptions::breakpoint_order`].
    pub breakpoint_order: usize,
    /// [`Rk4Options::iterate_short_delays`].
    pub iterate_short_delays: bool,
    /// [`Rk4Options::max_iterations`].
    pub max_iterations: usize,
    /// Upper bound on the number of steps (every method).
    pub max_steps: usize,
    /// Which samples to return (every method).
    pub output: Output,
}

impl Default for IntegratorOptions {
    fn default() -> Self {
        let (r, m) = (Rk4Options::default(), MethodOfStepsOptions::default());
        Self {
            dt: r.dt,
            rtol: m.rtol,
            atol: m.atol,
            first_step: m.first_step,
            max_step: m.max_step,
            breakpoint_order: m.breakpoint_order,
            iterate_short_delays: r.iterate_short_delays,
            max_iterations: r.max_iterations,
            max_steps: MAX_STEPS,
            output: Output::Every(1),
        }
    }
}

impl From<&IntegratorOptions> for Rk4Options {
    fn from(o: &IntegratorOptions) -> Self {
        Self {
            dt: o.dt,
            iterate_short_delays: o.iterate_short_delays,
            max_iterations: o.max_iterations,
            max_steps: o.max_steps,
            output: o.output.clone(),
        }
    }
}

impl From<&IntegratorOptions> for MethodOfStepsOptions {
    fn from(o: &IntegratorOptions) -> Self {
        Self {
            rtol: o.rtol,
            atol: o.atol,
            first_step: o.first_step,
            max_step: o.max_step,
            breakpoint_order: o.breakpoint_order,
            max_steps: o.max_steps,
            output: o.output.clone(),
        }
    }
}

impl From<Rk4Options> for IntegratorOptions {
    fn from(o: Rk4Options) -> Self {
        Self {
            dt: o.dt,
            iterate_short_delays: o.iterate_short_delays,
            max_iterations: o.max_iterations,
            max_steps: o.max_steps,
            output: o.output,
            ..Self::default()
        }
    }
}

impl From<MethodOfStepsOptions> for IntegratorOptions {
    fn from(o: MethodOfStepsOptions) -> Self {
        Self {
            rtol: o.rtol,
            atol: o.atol,
            first_step: o.first_step,
            max_step: o.max_step,
            breakpoint_order: o.breakpoint_order,
            max_steps: o.max_steps,
            output: o.output,
            ..Self::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_round_trip_the_fields_a_method_reads() {
        let r = Rk4Options {
            dt: 0.25,
            iterate_short_delays: true,
            max_iterations: 7,
            max_steps: 11,
            output: Output::Times(vec![0.5]),
        };
        assert_eq!(Rk4Options::from(&IntegratorOptions::from(r.clone())), r);
        let m = MethodOfStepsOptions {
            rtol: 1e-5,
            atol: 1e-9,
            first_step: Some(0.1),
            max_step: Some(0.2),
            breakpoint_order: 3,
            max_steps: 13,
            output: Output::Every(4),
        };
        assert_eq!(
            MethodOfStepsOptions::from(&IntegratorOptions::from(m.clone())),
            m
        );
        // The union's defaults are the methods' defaults.
        let u = IntegratorOptions::default();
        assert_eq!(Rk4Options::from(&u), Rk4Options::default());
        assert_eq!(
            MethodOfStepsOptions::from(&u),
            MethodOfStepsOptions::default()
        );
    }
}
