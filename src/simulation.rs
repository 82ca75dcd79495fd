//! Time simulation of linear delay systems with harmonic forcing.
//!
//! [`LinearDde`] turns a [`spectral::LinearDelaySystem`]
//! `x'(t) = A0 x(t) + sum_k A_k x(t - tau_k)` plus an optional forcing `B F sin(w t)` into an
//! [`integrators::DdeSystem`], so the same model feeds both the spectral methods and the
//! integrators. The matrices are copied once into dense row-major arrays; the right-hand side
//! allocates nothing and costs `n^2 (K + 1)` multiply-adds and one `sin`.
//!
//! [`simulate`] runs any integrator of [`integrators::INTEGRATOR_NAMES`] from `t0 = 0`. A zero
//! delay (allowed in a `LinearDelaySystem`, where it is part of `A0`'s role) is rejected by the
//! integrators with [`integrators::IntegratorError::InvalidDelay`]: fold it into `A0` instead.

use integrators::{
    integrator_by_name, Counts, DdeSystem, History, IntegratorError, IntegratorOptions, SampleSink,
    Trajectory,
};
use spectral::LinearDelaySystem;

/// A harmonic forcing `B F sin(omega t)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Forcing {
    /// The input vector `B` (length `n`).
    pub b: Vec<f64>,
    /// The amplitude `F`.
    pub amplitude: f64,
    /// The angular frequency `omega` in rad/s.
    pub omega: f64,
}

/// Errors of building or running a simulation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimulationError {
    /// The forcing vector has another length than the state.
    #[error("the forcing vector B has length {found}, the state dimension is {expected}")]
    ForcingDimension {
        /// The state dimension.
        expected: usize,
        /// The length of `B`.
        found: usize,
    },
    /// A forcing parameter is not finite.
    #[error("the forcing parameter `{what}` = {value} is not finite")]
    NonFiniteForcing {
        /// `B`, `amplitude` or `omega`.
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// The integrator failed (invalid options or delays, blow-up, ...).
    #[error(transparent)]
    Integrator(#[from] IntegratorError),
}

/// A linear delay system with an optional harmonic forcing, as a [`DdeSystem`].
#[derive(Debug, Clone, PartialEq)]
pub struct LinearDde {
    n: usize,
    /// `A0`, row-major.
    a0: Vec<f64>,
    delays: Vec<f64>,
    /// `A_1 .. A_K`, each row-major, concatenated.
    ak: Vec<f64>,
    /// `B F` (empty without forcing).
    bf: Vec<f64>,
    omega: f64,
    forcing: Option<Forcing>,
}

impl LinearDde {
    /// Wraps `system` with an optional forcing.
    ///
    /// # Errors
    /// A forcing vector of the wrong length or a non-finite forcing parameter.
    pub fn new(
        system: &LinearDelaySystem,
        forcing: Option<Forcing>,
    ) -> Result<Self, SimulationError> {
        let n = system.dim();
        let a = system.a0();
        let a0: Vec<f64> = (0..n)
            .flat_map(|i| (0..n).map(move |j| a[(i, j)]))
            .collect();
        let mut delays = Vec::new();
        let mut ak = Vec::new();
        for term in system.delayed() {
            delays.push(term.tau);
            ak.extend((0..n).flat_map(|i| (0..n).map(move |j| term.matrix[(i, j)])));
        }
        let (bf, omega) = match &forcing {
            None => (Vec::new(), 0.0),
            Some(f) => {
                if f.b.len() != n {
                    return Err(SimulationError::ForcingDimension {
                        expected: n,
                        found: f.b.len(),
                    });
                }
                for (what, value) in
                    f.b.iter()
                        .map(|&v| ("B", v))
                        .chain([("amplitude", f.amplitude), ("omega", f.omega)])
                {
                    if !value.is_finite() {
                        return Err(SimulationError::NonFiniteForcing { what, value });
                    }
                }
                let bf: Vec<f64> = f.b.iter().map(|b| b * f.amplitude).collect();
                if bf.iter().any(|v| !v.is_finite()) {
                    // B F overflows: the amplitude is too large for this B.
                    return Err(SimulationError::NonFiniteForcing {
                        what: "amplitude * B",
                        value: f.amplitude,
                    });
                }
                (bf, f.omega)
            }
        };
        Ok(Self {
            n,
            a0,
            delays,
            ak,
            bf,
            omega,
            forcing,
        })
    }

    /// The forcing, if any.
    pub fn forcing(&self) -> Option<&Forcing> {
        self.forcing.as_ref()
    }
}

impl DdeSystem for LinearDde {
    fn dim(&self) -> usize {
        self.n
    }

    fn delays(&self) -> &[f64] {
        &self.delays
    }

    #[inline]
    fn rhs(&self, t: f64, x: &[f64], delayed: &[&[f64]], dx: &mut [f64]) {
        let n = self.n;
        for (i, d) in dx.iter_mut().enumerate().take(n) {
            let row = &self.a0[i * n..(i + 1) * n];
            *d = row.iter().zip(x).map(|(a, v)| a * v).sum();
        }
        for (k, xd) in delayed.iter().enumerate() {
            let m = &self.ak[k * n * n..(k + 1) * n * n];
            for (i, d) in dx.iter_mut().enumerate().take(n) {
                let row = &m[i * n..(i + 1) * n];
                *d += row.iter().zip(xd.iter()).map(|(a, v)| a * v).sum::<f64>();
            }
        }
        if !self.bf.is_empty() {
            let s = (self.omega * t).sin();
            for (d, b) in dx.iter_mut().zip(&self.bf) {
                *d += b * s;
            }
        }
    }
}

/// Integrates `system` from `t0 = 0` to `t_end` with the integrator called `method`.
///
/// # Errors
/// An unknown method, invalid options, a zero or negative delay, blow-up, ...
pub fn simulate(
    system: &LinearDde,
    method: &str,
    history: &History,
    t_end: f64,
    options: &IntegratorOptions,
) -> Result<Trajectory, SimulationError> {
    let integrator = integrator_by_name(method)?;
    Ok(integrator.integrate(system, history, 0.0, t_end, options)?)
}

/// Like [`simulate`], but each output sample goes to `sink` as it is produced (nothing is
/// kept): the memory is the integrator's history, bounded by the delay. Returns the counts and
/// the integrator's name.
///
/// # Errors
/// An unknown method name, the integrator's errors, and those of the sink.
pub fn simulate_into(
    system: &dyn DdeSystem,
    method: &str,
    history: &History,
    t_end: f64,
    options: &IntegratorOptions,
    sink: &mut dyn SampleSink,
) -> Result<(Counts, &'static str), SimulationError> {
    let integrator = integrator_by_name(method)?;
    let counts = integrator.integrate_into(system, history, 0.0, t_end, options, sink)?;
    Ok((counts, integrator.name()))
}

/// `min(1e-3, tau_min / 20, 0.05 / rho(A0))`, shrunk so that it divides the smallest delay (no
/// interpolation of the delayed state at that delay). `0.05 / rho` keeps `h lambda` of the
/// fastest undelayed mode at 0.05, where RK4's local error `(h lambda)^5 / 120` is ~3e-9.
pub fn default_step(system: &spectral::LinearDelaySystem) -> f64 {
    let rho = system
        .a0()
        .complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max);
    let mut h = 1e-3f64;
    if rho > 0.0 && rho.is_finite() {
        h = h.min(0.05 / rho);
    }
    let tau_min = system.delays().into_iter().fold(f64::INFINITY, f64::min);
    if tau_min.is_finite() && tau_min > 0.0 {
        h = h.min(tau_min / 20.0);
        h = tau_min / (tau_min / h).ceil();
    }
    h
}

/// The coupled system of [`crate::coupled`] forced by `f = F sin(w t)` on the primary, `w` the
/// absorber's tuned frequency.
///
/// # Errors
/// A non-finite amplitude.
pub fn forced_coupled_system(
    system: &crate::coupled::CoupledSystem,
    amplitude: f64,
) -> Result<LinearDde, SimulationError> {
    LinearDde::new(
        &system.linear_system(),
        Some(Forcing {
            b: system.forcing_vector(),
            amplitude,
            omega: system.tuning.omega,
        }),
    )
}
