//! The right-hand side of a DDE with constant delays: the [`DdeSystem`] trait and
//! [`FnSystem`], a system from a closure and its delays.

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

/// A [`DdeSystem`] from a closure `f(t, x, delayed, dx)` and its delays.
///
/// ```
/// use integrators::{DdeSystem, FnSystem};
/// // x' = -x(t - 1) + 0.5 x(t - 2)
/// let sys = FnSystem::new(1, vec![1.0, 2.0], |_t, _x, d, dx| dx[0] = -d[0][0] + 0.5 * d[1][0]);
/// let mut dx = [0.0];
/// sys.rhs(0.0, &[1.0], &[&[2.0], &[4.0]], &mut dx);
/// assert_eq!(dx[0], 0.0);
/// ```
pub struct FnSystem<F> {
    dim: usize,
    delays: Vec<f64>,
    f: F,
}

impl<F> FnSystem<F>
where
    F: Fn(f64, &[f64], &[&[f64]], &mut [f64]),
{
    /// The system of dimension `dim` with the delays `delays` and the right-hand side `f`
    /// (`f(t, x, delayed, dx)`, `delayed[k] = x(t - tau_k)`). The integrators check the
    /// dimension and the delays.
    pub fn new(dim: usize, delays: impl Into<Vec<f64>>, f: F) -> Self {
        Self {
            dim,
            delays: delays.into(),
            f,
        }
    }
}

impl<F> std::fmt::Debug for FnSystem<F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FnSystem")
            .field("dim", &self.dim)
            .field("delays", &self.delays)
            .finish_non_exhaustive()
    }
}

impl<F> DdeSystem for FnSystem<F>
where
    F: Fn(f64, &[f64], &[&[f64]], &mut [f64]),
{
    fn dim(&self) -> usize {
        self.dim
    }

    fn delays(&self) -> &[f64] {
        &self.delays
    }

    #[inline]
    fn rhs(&self, t: f64, x: &[f64], delayed: &[&[f64]], dx: &mut [f64]) {
        (self.f)(t, x, delayed, dx);
    }
}
