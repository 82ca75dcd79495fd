//! A root finder written outside the `spectral` crate, as a user would write one.
//!
//! [`LatticeNewton`] starts Newton's method ([`spectral::roots::newton::newton`]) from every
//! point of a lattice over the region and hands what converged to the public tail
//! ([`spectral::roots::certify`]): deduplication, the argument-principle count, the comparison,
//! the stop reason, the notes. It sees the problem only through its characteristic function
//! ([`spectral::Characteristic`]), so it works alike on quasi-polynomials, on expansions of
//! `det M(s)` and on determinants evaluated by LU. Its tests run the public harness
//! (`spectral::testing::check_root_finder`).

use std::time::Instant;

use spectral::roots::newton::newton;
use spectral::roots::{certify, check_problem, ArgumentOptions, NewtonOptions, Stats};
use spectral::{Complex64, Problem, Region, Root, RootFinder, RootsResult, SpectralError};

/// Newton's method from a lattice of starting points (module docs).
#[derive(Debug, Clone, Copy)]
pub struct LatticeNewton {
    /// Lattice spacing (in the complex plane).
    pub step: f64,
}

impl Default for LatticeNewton {
    fn default() -> Self {
        Self { step: 0.25 }
    }
}

impl RootFinder for LatticeNewton {
    fn name(&self) -> &str {
        "lattice-newton"
    }

    fn find(&self, problem: &Problem, region: &Region) -> Result<RootsResult, SpectralError> {
        region.validate()?;
        check_problem(problem, self.name())?;
        let started = Instant::now();
        let h = problem.characteristic();
        let mut stats = Stats::default();
        let mut roots: Vec<Root> = Vec::new();
        let nx = (region.width() / self.step).ceil() as usize + 1;
        let ny = (region.height() / self.step).ceil() as usize + 1;
        for i in 0..nx {
            for k in 0..ny {
                let start = Complex64::new(
                    region.re_min + i as f64 * self.step,
                    region.im_min + k as f64 * self.step,
                );
                let outcome = newton(h, start, &NewtonOptions::default());
                stats.evaluations += outcome.evaluations;
                stats.newton_iterations += outcome.iterations;
                roots.extend(outcome.roots);
            }
        }
        let notes = vec![format!("{} Newton starts", nx * ny)];
        Ok(
            certify(h, region, roots, &ArgumentOptions::default()).into_result(
                self.name(),
                problem,
                region,
                stats,
                notes,
                started,
            ),
        )
    }
}
