//! The spectral finder: collocation eigenvalues polished by Newton's method.
//!
//! The roots of `det M(s)` are the eigenvalues of the infinitesimal generator of the delay
//! equation's solution semigroup on `C([-tau_max, 0], R^n)`; its Chebyshev collocation
//! ([`crate::collocation::generator_eigenvalues`], Breda, Maset & Vermiglio, *SIAM J. Sci.
//! Comput.* 27 (2005) 482-495) gives approximations that converge spectrally in the number of
//! nodes `N` for the rightmost roots, and more slowly for the others. Some eigenvalues of the
//! discretisation approximate no root at all (spurious eigenvalues, typical for large delays).
//!
//! Here every eigenvalue within a margin of the region is used as a start for Newton's method
//! on `h` ([`super::newton`]); only starts that converge with a small residual to a point in the
//! region are kept, so spurious eigenvalues are dropped (a spurious eigenvalue from which Newton
//! happens to reach a true root only duplicates that root, and duplicates are merged). The
//! roots are then counted by the argument principle; when the count exceeds what was found and
//! the node count is automatic, `N` is doubled (up to [`SpectralOptions::max_nodes`]).
//!
//! A retarded quasi-polynomial given without a system gets its companion-form system
//! ([`super::companion_system`]); a neutral problem is [`SpectralError::NotApplicable`].

use std::time::Instant;

use num_complex::Complex64;

use super::newton::{polish_all, NewtonOptions};
use super::{assemble, ArgumentOptions, Problem, Region, Root, RootFinder, RootsResult, Stats};
use crate::collocation::{default_nodes, generator_eigenvalues};
use crate::error::SpectralError;
use crate::quasi_polynomial::DelayType;

/// Options of [`SpectralFinder`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectralOptions {
    /// Collocation intervals `N`; `None` for [`crate::collocation::default_nodes`].
    pub nodes: Option<usize>,
    /// Largest `N` reached by doubling when the count disagrees.
    pub max_nodes: usize,
    /// How many times `N` may be doubled when the count disagrees.
    pub certify_retries: usize,
    /// Eigenvalues within this fraction of the region's size outside it are used as starts.
    pub margin: f64,
    /// Newton options.
    pub newton: NewtonOptions,
    /// Argument-principle options.
    pub argument: ArgumentOptions,
}

impl Default for SpectralOptions {
    fn default() -> Self {
        Self {
            nodes: None,
            max_nodes: 400,
            certify_retries: 2,
            margin: 0.25,
            newton: NewtonOptions::default(),
            argument: ArgumentOptions::default(),
        }
    }
}

/// The spectral finder (module docs).
#[derive(Debug, Clone, Copy, Default)]
pub struct SpectralFinder {
    /// Its options.
    pub options: SpectralOptions,
}

impl RootFinder for SpectralFinder {
    fn name(&self) -> &str {
        "spectral"
    }

    fn find(&self, problem: &Problem, region: &Region) -> Result<RootsResult, SpectralError> {
        region.validate()?;
        let system = match (problem.delay_type(), problem.system()) {
            (DelayType::Retarded, Some(s)) => s,
            (t, _) => {
                return Err(SpectralError::NotApplicable {
                    method: "spectral".into(),
                    reason: format!(
                    "the problem is {t}; the collocation of the infinitesimal generator needs a \
                         retarded linear delay system (use qpmr)"
                ),
                })
            }
        };
        let start = Instant::now();
        let q = problem.quasi_polynomial();
        let mut nodes = self
            .options
            .nodes
            .unwrap_or_else(|| default_nodes(system, Some(region.collocation_hint())));
        let mut stats = Stats::default();
        let mut notes = Vec::new();
        let mut attempt = 0;
        loop {
            let eig = generator_eigenvalues(system, nodes)?;
            stats.eigenproblem_size = stats.eigenproblem_size.max(system.dim() * (nodes + 1));
            let window = region.expanded(
                self.options.margin * region.size(),
                self.options.margin * region.size(),
            );
            let starts: Vec<Complex64> = eig.into_iter().filter(|&e| window.contains(e)).collect();
            let (polished, s) = polish_all(q, &starts, &self.options.newton);
            stats.absorb(&s);
            let unconverged = starts.len() - polished.len();
            let roots: Vec<Root> = polished.into_iter().map(|(_, r)| r).collect();
            let a = assemble(q, region, roots, &self.options.argument);
            let stop_reason = a.stop_reason();
            stats.evaluations += a.evaluations;
            let found: usize = a.roots.iter().map(|r| r.multiplicity).sum();
            let can_retry = attempt < self.options.certify_retries
                && 2 * nodes <= self.options.max_nodes
                && a.count.is_some_and(|c| c > found);
            if a.certified || !can_retry {
                notes.push(format!(
                    "N = {nodes}: {} eigenvalues near the region, {unconverged} dropped by Newton",
                    starts.len()
                ));
                notes.extend(a.notes);
                if !a.certified {
                    notes.push(format!(
                        "not certified: argument principle counts {:?}, roots found sum to {found}",
                        a.count
                    ));
                }
                stats.wall_time_s = start.elapsed().as_secs_f64();
                return Ok(RootsResult {
                    method: "spectral".into(),
                    region: *region,
                    counted_region: a.counted_region,
                    stop_reason,
                    roots: a.roots,
                    count: a.count,
                    certified: a.certified,
                    stats,
                    notes,
                    chain_bound: None,
                });
            }
            notes.push(format!(
                "N = {nodes}: count {:?} but {found} roots found; doubling N",
                a.count
            ));
            nodes *= 2;
            attempt += 1;
        }
    }
}
