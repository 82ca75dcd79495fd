//! The extended DR's `alpha` that minimises the spectral abscissa at a given tuned frequency.
//!
//! With `g_p = k_a - alpha J_a w^2` ([`crate::tuning`], eqs. 9-11) every `alpha` puts the
//! absorber's roots at `+- j w`; the other roots of the coupled system (eqs. 12-17) move with
//! `alpha`, so `a(alpha) = max Re s` over the coupled system's roots is a function of `alpha`
//! whose minimiser on `[0, 2]` is the most damped tuning. `a` is continuous but not smooth (the
//! maximum switches between root branches), and may have several local minima, so
//! [`optimal_alpha`] first scans 21 points `alpha = 0, 0.1, ..., 2` and then runs Brent's
//! minimiser (Brent, *Algorithms for Minimization without Derivatives*, 1973, ch. 5; argmin's
//! `BrentOpt`) on the bracket of the best scan point, keeping the scan point if Brent finds
//! nothing lower. The abscissa is the spectral method's, certified ([`crate::sweep::abscissa_at`]).

use argmin::core::{CostFunction, Executor, State};
use argmin::solver::brent::BrentOpt;

use crate::error::Error;
use crate::params::Parameters;
use crate::stability::AbscissaMethod;
use crate::sweep::abscissa_at;
use crate::tuning::Variant;

/// The delay branch of the extended DR the optimisation runs on.
pub const BRANCH: u32 = 2;
/// The scan of `alpha in [0, ALPHA_MAX]` in `SCAN_STEPS` steps before Brent.
pub const ALPHA_MAX: f64 = 2.0;
/// See [`ALPHA_MAX`].
pub const SCAN_STEPS: u32 = 20;

/// The certified spectral abscissa of the extended DR (branch 2) at `alpha`, `wbar`.
///
/// # Errors
/// A failure of the root finder, an uncertified abscissa, or a branch that does not exist.
pub fn abscissa_of_alpha(params: &Parameters, wbar: f64, alpha: f64) -> Result<f64, Error> {
    match abscissa_at(
        params,
        Variant::Extended,
        alpha,
        BRANCH,
        wbar,
        AbscissaMethod::Spectral,
        &[],
    )? {
        Ok(a) if a.certified => Ok(a.abscissa),
        Ok(a) => Err(Error::Solver {
            context: format!("alpha = {alpha}, wbar = {wbar}"),
            message: format!("uncertified abscissa {}", a.abscissa),
        }),
        Err(tau) => Err(Error::Solver {
            context: format!("alpha = {alpha}, wbar = {wbar}"),
            message: format!("branch 2 does not exist (tau = {tau})"),
        }),
    }
}

/// The abscissa as a function of `alpha`, for argmin.
struct AlphaCost {
    params: Parameters,
    wbar: f64,
}

impl CostFunction for AlphaCost {
    type Param = f64;
    type Output = f64;
    fn cost(&self, alpha: &f64) -> Result<f64, argmin::core::Error> {
        abscissa_of_alpha(&self.params, self.wbar, *alpha)
            .map_err(|e| argmin::core::Error::msg(e.to_string()))
    }
}

/// The minimiser of the abscissa over `alpha in [0, 2]` at `wbar` (see the
/// [module documentation](self)): returns `(alpha*, abscissa(alpha*))`.
///
/// # Errors
/// Those of [`abscissa_of_alpha`] at a scan point, and a failure of Brent's minimiser.
pub fn optimal_alpha(params: &Parameters, wbar: f64) -> Result<(f64, f64), Error> {
    let cost = AlphaCost {
        params: *params,
        wbar,
    };
    let scan: Vec<(f64, f64)> = (0..=SCAN_STEPS)
        .map(|k| {
            let a = ALPHA_MAX / f64::from(SCAN_STEPS) * f64::from(k);
            abscissa_of_alpha(params, wbar, a).map(|v| (a, v))
        })
        .collect::<Result<_, _>>()?;
    let (k, best) = scan
        .iter()
        .copied()
        .enumerate()
        .min_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
        .unwrap_or((0, scan[0]));
    let lo = scan[k.saturating_sub(1)].0;
    let hi = scan[(k + 1).min(scan.len() - 1)].0;
    let solver = BrentOpt::new(lo, hi).set_tolerance(1e-8, 1e-10);
    let res = Executor::new(cost, solver)
        .configure(|s| s.max_iters(100))
        .run()
        .map_err(|e| Error::Solver {
            context: format!("optimal alpha at wbar = {wbar}"),
            message: e.to_string(),
        })?;
    let a = res.state().get_best_param().copied().unwrap_or(best.0);
    let v = res.state().get_best_cost();
    Ok(if v < best.1 { (a, v) } else { best })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against an independent grid search: a scan four times finer than the optimiser's own
    /// (81 points) by the QPmR method finds nothing lower, and the abscissa at `alpha*` by QPmR
    /// equals the one returned.
    #[test]
    fn optimal_alpha_beats_a_finer_independent_grid() {
        let p = Parameters::TABLE_1;
        let qpmr = |alpha: f64, wbar: f64| {
            abscissa_at(
                &p,
                Variant::Extended,
                alpha,
                BRANCH,
                wbar,
                AbscissaMethod::Qpmr,
                &[],
            )
            .unwrap()
            .unwrap()
            .abscissa
        };
        for wbar in [0.5, 1.5] {
            let (alpha, a) = optimal_alpha(&p, wbar).unwrap();
            assert!((0.0..=2.0).contains(&alpha), "{alpha}");
            assert!((a - qpmr(alpha, wbar)).abs() < 1e-6 * (1.0 + a.abs()));
            let best_grid = (0..=80)
                .map(|k| qpmr(0.025 * f64::from(k), wbar))
                .fold(f64::INFINITY, f64::min);
            println!("wbar {wbar}: alpha* {alpha}, abscissa {a}, best of 81 by QPmR {best_grid}");
            assert!(
                a <= best_grid + 1e-6 * (1.0 + a.abs()),
                "{a} vs {best_grid}"
            );
        }
    }
}
