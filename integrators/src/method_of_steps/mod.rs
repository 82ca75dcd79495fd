//! The method of steps with an embedded Runge-Kutta pair and its continuous extension:
//! Dormand-Prince 5(4) ([`Dp54`], `"method-of-steps"`) or DOP853 ([`Dop853`],
//! `"method-of-steps-dop853"`).
//!
//! Files: [`pair`] (the [`EmbeddedPair`] trait), [`dp54`] and [`dop853`] (the two tableaux),
//! [`mod@breakpoints`], [`dense`] (the continuous extension of the stored steps) and the step
//! engine, generic over the pair.
//!
//! # Method
//! Between two consecutive breakpoints the delayed arguments `x(t - tau_k)` are known functions
//! (the history before `t0`, the dense output already computed after it), so each piece is an
//! ODE (Bellen & Zennaro, *Numerical Methods for Delay Differential Equations*, OUP 2003).
//! The breakpoints `t0 + sum_k m_k tau_k`, `1 <= sum_k m_k <=`
//! [`MethodOfStepsOptions::breakpoint_order`], up to `t_end`, are merged (within `1e-12` relative)
//! and stepped onto exactly, so no step straddles a jump in a derivative of order below the
//! method's. The step never exceeds the smallest delay, so every delayed stage time
//! `t_n + c_i h - tau_k <= t_n` lies in the computed past: the method is explicit.
//!
//! Each step is the Dormand-Prince 5(4) pair (Dormand & Prince, *J. Comput. Appl. Math.* 6, 1980)
//! with local extrapolation (the 5th-order solution is propagated) and the first-same-as-last
//! property: six new evaluations per step. The delayed values come from the standard
//! continuous extension of order 4 (Hairer, Norsett & Wanner, *Solving Ordinary Differential
//! Equations I*, 2nd ed., §II.6, as in their `DOPRI5`):
//! `x(t_n + theta h) = r1 + theta (r2 + (1-theta) (r3 + theta (r4 + (1-theta) r5)))`. Its local
//! error `O(h^5)` enters the step multiplied by `h`, so the global order stays 5.
//!
//! Error control: `err = sqrt(mean_i (e_i / (atol + rtol max(|x_n,i|, |x_{n+1},i|)))^2)` with the
//! embedded 4th-order estimate `e`; a step is accepted when `err <= 1`; the new step is
//! `h / fac`, `fac = clamp(err^{0.2 - 0.75 beta} / err_old^beta / 0.9, 1/10, 5)`, `beta = 0.04`
//! (the PI-stabilised controller of Hairer's `DOPRI5` code). Memory: the dense output of the
//! last `tau_max` of time only.
//!
//! Cost: six right-hand side evaluations per accepted step (seven for the first), plus one dense
//! evaluation per delay and stage: a cursor per delay walks to the stored step holding
//! `t - tau` (the delayed times move forward with `t`, so the walk is O(1) amortised; it also
//! walks back after a rejected step) and a 5-term Horner. The stages are stored contiguously and
//! summed four components at a time in registers; the step loop allocates nothing once the store
//! of the last `tau_max` of steps is warm; the controller costs one `ln` and one `exp` per step.
//! The engine is shared by every pair; DOP853 costs fifteen evaluations per accepted step.
//! Accuracy (measured by the harness): the error falls with `rtol` as `steps^-5.0` to
//! `steps^-5.6` on the gallery problems, reaching `1e-13`-`1e-14` at `rtol = 1e-12`; the method is
//! exact (to rounding) on `x' = -x(t - 1)` over `[0, 5]`, whose pieces are polynomials of degree
//! `<= 5`. On the JiTCDDE problem `rtol = 3e-9` reaches `5.5e-10` in 16 678 steps
//! (`benches/integrators.rs`; timings in `docs/performance.md`).

pub mod breakpoints;
pub mod dense;
pub mod dop853;
pub mod dp54;
mod engine;
pub mod pair;

pub use breakpoints::breakpoints;
pub use dense::alternating_horner;
pub use dop853::Dop853;
pub use dp54::Dp54;
pub use pair::EmbeddedPair;

use crate::{
    Counts, DdeIntegrator, DdeSystem, History, IntegratorError, IntegratorOptions,
    MethodOfStepsOptions, SampleSink, Trajectory,
};

/// The method of steps with the embedded pair `P` (Dormand-Prince 5(4) by default); see the
/// [module documentation](self).
///
/// ```
/// use integrators::{Dop853, FnSystem, History, MethodOfSteps, MethodOfStepsOptions};
/// // x' = -x(t - 1), x = 1 before 0: x(2) = -1/2 (the method of steps by hand).
/// let sys = FnSystem::new(1, vec![1.0], |_t, _x, d, dx| dx[0] = -d[0][0]);
/// let opts = MethodOfStepsOptions::with_tolerances(1e-10, 1e-12);
/// let tr = MethodOfSteps(Dop853).solve(&sys, &History::constant(vec![1.0]), 0.0, 2.0, &opts)?;
/// assert!((tr.final_state()[0] + 0.5).abs() < 1e-12);
/// # Ok::<(), integrators::IntegratorError>(())
/// ```
#[derive(Debug, Clone, Copy, Default)]
pub struct MethodOfSteps<P: EmbeddedPair = Dp54>(pub P);

/// The method of steps with DOP853 (`"method-of-steps-dop853"`).
pub type MethodOfStepsDop853 = MethodOfSteps<Dop853>;

impl<P: EmbeddedPair> MethodOfSteps<P> {
    /// Integrates from `t0` to `t_end` with `x(t) = history(t)` for `t <= t0`.
    ///
    /// # Errors
    /// Invalid tolerances, steps, delays, history, output or interval; blow-up; step-size
    /// collapse; the budgets [`crate::MAX_HISTORY_BYTES`] and [`crate::MAX_BREAKPOINTS`].
    pub fn solve(
        &self,
        system: &dyn DdeSystem,
        history: &History,
        t0: f64,
        t_end: f64,
        options: &MethodOfStepsOptions,
    ) -> Result<Trajectory, IntegratorError> {
        let mut traj = Trajectory::empty(system.dim(), P::INTEGRATOR_NAME);
        let counts = self.solve_into(system, history, t0, t_end, options, &mut traj)?;
        traj.set_counts(counts);
        Ok(traj)
    }

    /// Like [`MethodOfSteps::solve`], each output sample handed to `sink` as it is produced.
    ///
    /// # Errors
    /// Those of [`MethodOfSteps::solve`], and any error of the sink.
    pub fn solve_into(
        &self,
        system: &dyn DdeSystem,
        history: &History,
        t0: f64,
        t_end: f64,
        options: &MethodOfStepsOptions,
        sink: &mut dyn SampleSink,
    ) -> Result<Counts, IntegratorError> {
        engine::integrate_pair::<P>(system, history, t0, t_end, options, sink)
    }
}

impl<P: EmbeddedPair> DdeIntegrator for MethodOfSteps<P> {
    fn name(&self) -> &'static str {
        P::INTEGRATOR_NAME
    }

    fn order(&self) -> u32 {
        P::ORDER
    }

    fn is_adaptive(&self) -> bool {
        true
    }

    fn integrate_into(
        &self,
        system: &dyn DdeSystem,
        history: &History,
        t0: f64,
        t_end: f64,
        options: &IntegratorOptions,
        sink: &mut dyn SampleSink,
    ) -> Result<Counts, IntegratorError> {
        self.solve_into(
            system,
            history,
            t0,
            t_end,
            &MethodOfStepsOptions::from(options),
            sink,
        )
    }
}
