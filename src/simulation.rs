//! Time simulation of linear delay systems with harmonic forcing.
//!
//! [`LinearDde`] turns a [`spectral::LinearDelaySystem`]
//! `x'(t) = A0 x(t) + sum_k A_k x(t - tau_k)` plus an optional forcing `B F sin(w t)` into an
//! [`integrators::DdeSystem`] (the [`integrators::LinearDde`] of its matrices), so the same model
//! feeds both the spectral methods and the integrators. The matrices are copied once into dense
//! row-major arrays; the right-hand side allocates nothing and costs `n^2 (K + 1)` multiply-adds
//! and one `sin`.
//!
//! A sparse system ([`spectral::sparse::SparseDelaySystem`]) becomes an
//! [`integrators::SparseLinearDde`] ([`sparse_linear_dde`]): compressed rows, `O(nnz)` per
//! evaluation, no `n x n` array.
//!
//! [`simulate`] runs any integrator of [`integrators::registry()`] from `t0 = 0`. A zero
//! delay (allowed in a `LinearDelaySystem`, where it is part of `A0`'s role) is rejected by the
//! integrators with [`integrators::IntegratorError::InvalidDelay`]: fold it into `A0` instead.

use integrators::{
    integrator_by_name, Counts, DdeSystem, History, IntegratorError, IntegratorOptions, SampleSink,
    Trajectory,
};
use spectral::sparse::SparseDelaySystem;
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

/// A linear delay system with an optional harmonic forcing, as a [`DdeSystem`]: the
/// [`integrators::LinearDde`] of the system's matrices, with the forcing checked here.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearDde {
    inner: integrators::LinearDde,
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
        let row_major = |m: &dyn Fn(usize, usize) -> f64| -> Vec<f64> {
            (0..n).flat_map(|i| (0..n).map(move |j| m(i, j))).collect()
        };
        let a = system.a0();
        let a0 = row_major(&|i, j| a[(i, j)]);
        let ak: Vec<(f64, Vec<f64>)> = system
            .delayed()
            .iter()
            .map(|term| (term.tau, row_major(&|i, j| term.matrix[(i, j)])))
            .collect();
        let refs: Vec<(f64, &[f64])> = ak.iter().map(|(t, m)| (*t, m.as_slice())).collect();
        let mut inner = integrators::LinearDde::new(n, &a0, &refs)?;
        if let Some(f) = &forcing {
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
            inner = inner.with_forcing(bf, f.omega)?;
        }
        Ok(Self { inner, forcing })
    }

    /// The forcing, if any.
    pub fn forcing(&self) -> Option<&Forcing> {
        self.forcing.as_ref()
    }

    /// The unforced-or-forced system of the `integrators` crate.
    pub fn as_integrators(&self) -> &integrators::LinearDde {
        &self.inner
    }
}

impl DdeSystem for LinearDde {
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    fn delays(&self) -> &[f64] {
        self.inner.delays()
    }

    #[inline]
    fn rhs(&self, t: f64, x: &[f64], delayed: &[&[f64]], dx: &mut [f64]) {
        self.inner.rhs(t, x, delayed, dx);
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
    step_for(rho, &system.delays())
}

/// [`default_step`] of a sparse system. Up to
/// [`crate::problem::MAX_DENSE_FROM_SPARSE`] states `rho(A0)` is computed from the dense
/// eigenvalues, so a system gets the same step whether its file gives it dense or sparse;
/// above, it is replaced by the upper bound `min_k ||(|A0|^k) 1||_inf^(1/k)`, `k <= 32`
/// ([`integrators::CsrMatrix::spectral_radius_bound`], `O(nnz)` each), which for a mechanical
/// chain `[0 I; -K -C]` is within a few per cent of the fastest frequency (the step is a little
/// smaller, never larger, than the eigenvalues would give).
pub fn default_step_sparse(system: &SparseDelaySystem, dde: &integrators::SparseLinearDde) -> f64 {
    let n = system.dim();
    let rho = if n <= crate::problem::MAX_DENSE_FROM_SPARSE {
        nalgebra::DMatrix::from_column_slice(n, n, &system.a0().to_dense_column_major())
            .complex_eigenvalues()
            .iter()
            .map(|l| l.norm())
            .fold(0.0, f64::max)
    } else {
        dde.a0().spectral_radius_bound(32)
    };
    step_for(rho, &system.delays())
}

fn step_for(rho: f64, delays: &[f64]) -> f64 {
    let mut h = 1e-3f64;
    if rho > 0.0 && rho.is_finite() {
        h = h.min(0.05 / rho);
    }
    let tau_min = delays.iter().copied().fold(f64::INFINITY, f64::min);
    if tau_min.is_finite() && tau_min > 0.0 {
        h = h.min(tau_min / 20.0);
        h = tau_min / (tau_min / h).ceil();
    }
    h
}

/// The [`integrators::SparseLinearDde`] of a sparse system (compressed rows, `O(nnz)` per
/// evaluation; no dense matrix is formed).
///
/// # Errors
/// Those of [`integrators::SparseLinearDde::new`] (none for a validated system).
pub fn sparse_linear_dde(
    system: &SparseDelaySystem,
) -> Result<integrators::SparseLinearDde, SimulationError> {
    let n = system.dim();
    let csr = |what: &str, m: &spectral::sparse::SparseMatrix| {
        let t: Vec<(usize, usize, f64)> = m.triplets().collect();
        integrators::CsrMatrix::from_triplets(what, n, n, &t)
    };
    let a0 = csr("A0", system.a0())?;
    let delayed = system
        .delayed()
        .iter()
        .enumerate()
        .map(|(k, t)| Ok((t.tau, csr(&format!("A_{}", k + 1), &t.matrix)?)))
        .collect::<Result<Vec<_>, IntegratorError>>()?;
    Ok(integrators::SparseLinearDde::new(n, a0, delayed)?)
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
