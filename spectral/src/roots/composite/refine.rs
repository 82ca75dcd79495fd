//! Newton's method as a finder: from the user's guesses, or refining the roots of any other
//! finder (the seed finder), certified by the shared tail ([`crate::roots::certify`]).

use std::time::Instant;

use num_complex::Complex64;

use crate::error::SpectralError;
use crate::roots::composite::auto::AutoFinder;
use crate::roots::finder::RootFinder;
use crate::roots::finders::qpmr::default_grid_step;
use crate::roots::finders::qpmr::Qpmr;
use crate::roots::finders::spectral::SpectralFinder;
use crate::roots::kernels::argument::ArgumentOptions;
use crate::roots::kernels::certify::{certify, check_problem};
use crate::roots::kernels::newton::{polish_all, NewtonOptions};
use crate::roots::problem::Problem;
use crate::roots::vocabulary::{Region, Root, RootsResult, Stats};

/// Newton's method as a finder: from the user's guesses and/or from the roots of another finder
/// (the seed finder), each start polished, the converged ones in the region kept, counted by the
/// argument principle.
///
/// With no guesses and no seed finder, the seeds are the eigenvalues of a small collocation
/// (spectral finder with at most 20 nodes, no certification loop) when the problem has a
/// system, otherwise a QPmR pass on a grid twice as coarse as the default; if those do not
/// certify, the roots of [`crate::roots::AutoFinder`] are added as seeds.
#[derive(Default)]
pub struct NewtonFinder {
    /// Starting points.
    pub guesses: Vec<Complex64>,
    /// A finder whose roots are refined (and used as starting points).
    pub seed_finder: Option<Box<dyn RootFinder>>,
    /// Newton options.
    pub options: NewtonOptions,
    /// Argument-principle options.
    pub argument: ArgumentOptions,
}

impl std::fmt::Debug for NewtonFinder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NewtonFinder")
            .field("guesses", &self.guesses)
            .field(
                "seed_finder",
                &self.seed_finder.as_ref().map(|s| s.name().to_string()),
            )
            .field("options", &self.options)
            .finish()
    }
}

impl NewtonFinder {
    /// A Newton finder from the given starting points only.
    pub fn from_guesses(guesses: Vec<Complex64>) -> Self {
        Self {
            guesses,
            ..Self::default()
        }
    }

    /// A wrapper refining the roots of `inner`.
    pub fn refining(inner: Box<dyn RootFinder>) -> Self {
        Self {
            seed_finder: Some(inner),
            ..Self::default()
        }
    }
}

impl RootFinder for NewtonFinder {
    fn name(&self) -> &str {
        "newton"
    }

    fn find(&self, problem: &Problem, region: &Region) -> Result<RootsResult, SpectralError> {
        region.validate()?;
        check_problem(problem, "newton")?;
        let start = Instant::now();
        let q = problem.characteristic();
        let mut stats = Stats::default();
        let mut notes = Vec::new();
        let mut seeds: Vec<Complex64> = self.guesses.clone();
        if let Some(inner) = &self.seed_finder {
            let r = inner.find(problem, region)?;
            stats.absorb(&r.stats);
            notes.push(format!(
                "seeds: {} roots from {}",
                r.roots.len(),
                inner.name()
            ));
            seeds.extend(r.roots.iter().map(|r| r.value));
        } else if self.guesses.is_empty() {
            let r = if problem.system().is_some() {
                let mut sf = SpectralFinder::default();
                sf.options.certify_retries = 0;
                if let Some(sys) = problem.system() {
                    sf.options.nodes = Some(
                        crate::collocation::default_nodes(sys, Some(region.collocation_hint()))
                            .min(20),
                    );
                }
                sf.find(problem, region)?
            } else {
                let mut qf = Qpmr::default();
                qf.options.grid_step = Some(2.0 * default_grid_step(q, region));
                qf.options.max_refinements = 0;
                qf.find(problem, region)?
            };
            stats.absorb(&r.stats);
            notes.push(format!(
                "seeds: {} roots from a coarse {}",
                r.roots.len(),
                r.method
            ));
            seeds.extend(r.roots.iter().map(|r| r.value));
        }
        let (polished, s) = polish_all(q, &seeds, &self.options);
        stats.absorb(&s);
        let dropped = seeds.len().saturating_sub(polished.len());
        if dropped > 0 {
            notes.push(format!("{dropped} starts did not converge"));
        }
        let mut roots: Vec<Root> = polished.into_iter().map(|(_, r)| r).collect();
        let mut a = certify(q, region, roots.clone(), &self.argument);
        if !a.certified && self.guesses.is_empty() && self.seed_finder.is_none() {
            // The coarse seeds missed roots: take the seeds of the full automatic finder.
            let r = AutoFinder.find(problem, region)?;
            stats.absorb(&r.stats);
            notes.push(format!(
                "coarse seeds not certified; added {} seeds from auto",
                r.roots.len()
            ));
            let more: Vec<Complex64> = r.roots.iter().map(|r| r.value).collect();
            let (p, s) = polish_all(q, &more, &self.options);
            stats.absorb(&s);
            roots.extend(p.into_iter().map(|(_, r)| r));
            a = certify(q, region, roots, &self.argument);
        }
        Ok(a.into_result("newton", problem, region, stats, notes, start))
    }
}
