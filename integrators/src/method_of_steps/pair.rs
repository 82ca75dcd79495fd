//! The embedded Runge-Kutta pair the method of steps is generic over.
//!
//! An explicit pair with a continuous extension is a table of coefficients, two orders and a
//! dense-output formula (Hairer, Norsett & Wanner, *Solving Ordinary Differential Equations I*,
//! 2nd ed., §II.4-II.6 and §II.10); the engine of [`crate::MethodOfSteps`] does the rest
//! (breakpoints, delayed values, step control, output). A new pair is one `impl` of
//! [`EmbeddedPair`] on a unit struct: [`crate::Dp54`] and [`crate::Dop853`] are the two rows.

/// An explicit Runge-Kutta pair with a continuous extension, as the step engine of the method of
/// steps uses it.
///
/// Stage `s` is `k_s = f(t + c_s h, x + h sum_{j<s} a_{sj} k_j)`. Stage `STAGES - 1` is the
/// first-same-as-last stage `f(t + h, x_new)` with `x_new = x + h sum_j a_{STAGES-1, j} k_j`;
/// stages `STAGES .. STAGES + EXTRA` are evaluated after acceptance for the continuous extension
/// only. The continuous extension has `NCOEF` coefficients per component,
/// `r_1 = x`, `r_2 = x_new - x`, `r_3 = h k_1 - r_2`, `r_4 = r_2 - h k_{FSAL} - r_3`,
/// `r_m = h sum_j d_{m-5, j} k_j` for `m >= 5`, evaluated in the alternating Horner form
/// `r_1 + theta (r_2 + (1 - theta) (r_3 + theta (r_4 + (1 - theta) (r_5 + ...))))`
/// (the form of Hairer's `DOPRI5` and `DOP853` codes).
///
/// Step control: a step is accepted when [`EmbeddedPair::error_norm`] `<= 1`; the next step is
/// `h / fac`, `fac = clamp(err^EXPO1 / err_old^BETA / SAFE, 1 / FAC_MAX, 1 / FAC_MIN)` (the
/// PI-stabilised controller of Hairer's codes; `BETA = 0` is the classical one).
pub trait EmbeddedPair: Send + Sync + 'static {
    /// The name of the method of steps with this pair in [`crate::registry()`].
    const INTEGRATOR_NAME: &'static str;
    /// The order of the propagated solution.
    const ORDER: u32;
    /// The order of the embedded error estimate (the lowest, for several).
    const EMBEDDED_ORDER: u32;
    /// Stages of a step, the first-same-as-last one included.
    const STAGES: usize;
    /// Stages evaluated after acceptance for the continuous extension.
    const EXTRA: usize;
    /// Coefficients of the continuous extension per component.
    const NCOEF: usize;
    /// Nodes `c_s`, `STAGES + EXTRA` of them.
    const C: &'static [f64];
    /// Rows `a_{s, 0..s}`; row `STAGES - 1` holds the weights of `x_new`.
    const A: &'static [&'static [f64]];
    /// Rows of the weights of `r_5 ..` over all `STAGES + EXTRA` stages.
    const D: &'static [&'static [f64]];
    /// Step-size controller exponent of the current error.
    const EXPO1: f64;
    /// Step-size controller exponent of the previous error (0: no PI stabilisation).
    const BETA: f64;
    /// Safety factor of the step-size controller.
    const SAFE: f64;
    /// The smallest factor a step may shrink by.
    const FAC_MIN: f64;
    /// The largest factor a step may grow by.
    const FAC_MAX: f64;
    /// Breakpoints up to at least this order are stepped onto.
    const MIN_BREAKPOINT_ORDER: usize;
    /// The scaled error norm of a step from the stages `k` (`STAGES * dim` values, stage-major)
    /// and the scales `atol + rtol max(|x_n,i|, |x_{n+1},i|)`.
    fn error_norm(k: &[f64], dim: usize, h: f64, scale: &[f64]) -> f64;
    /// The continuous extension `r` (`NCOEF * dim` values) at `theta`: usually
    /// [`crate::method_of_steps::alternating_horner`] with `N = NCOEF`, known at compile time.
    fn dense_eval(r: &[f64], dim: usize, theta: f64, out: &mut [f64]);
}
