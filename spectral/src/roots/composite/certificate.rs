//! The vocabulary of the certified rightmost root ([`super::rightmost`]): where its candidates
//! come from, its options, its result, the strong abscissa of neutral problems, and the
//! verdict rule (module docs of [`super::rightmost`], "The verdict"). Kept apart from the
//! algorithm so that [`super::components`], which certifies a reducible system piece by piece,
//! shares them without depending on the algorithm.

use crate::roots::kernels::argument::ArgumentOptions;
use crate::roots::kernels::newton::NewtonOptions;
use crate::roots::vocabulary::{Region, Root, Stats};

/// Where the first candidates come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CandidateSource {
    /// Eigenvalues of a Chebyshev collocation of the generator (retarded problems with a
    /// system), then QPmR when those do not certify.
    #[default]
    Collocation,
    /// QPmR on rectangles `[c, R(c)] x [0, R(c)]`, `c` moving left from 0 until one holds a
    /// root; independent of the collocation.
    Qpmr,
}

/// Options of [`crate::roots::rightmost()`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RightmostOptions {
    /// Collocation intervals for the first candidates.
    pub nodes: usize,
    /// Largest collocation tried before falling back to QPmR.
    pub max_nodes: usize,
    /// Where the first candidates come from.
    pub source: CandidateSource,
    /// Newton options.
    pub newton: NewtonOptions,
    /// Argument-principle options.
    pub argument: ArgumentOptions,
    /// A large sparse system whose pattern falls into several connected components is
    /// certified component by component ([`crate::roots::composite::components`]); `false`
    /// solves it as a whole (for tests and comparisons; the same roots, more work).
    pub split_components: bool,
    /// A large sparse system that falls into small blocks once its weak couplings are dropped
    /// takes candidates from the blocks' roots polished on the full system
    /// ([`crate::roots::composite::block_candidates`]) before the Krylov sweeps; `false` goes
    /// from the shift at 0 to the sweeps (for tests and comparisons; the count decides either
    /// way).
    pub block_candidates: bool,
}

impl Default for RightmostOptions {
    fn default() -> Self {
        Self {
            nodes: 6,
            max_nodes: 96,
            source: CandidateSource::Collocation,
            newton: NewtonOptions::default(),
            argument: ArgumentOptions::default(),
            split_components: true,
            block_candidates: true,
        }
    }
}

/// The rightmost root and its certificate.
#[derive(Debug, Clone, PartialEq)]
pub struct Rightmost {
    /// The spectral abscissa: the largest real part of a root (for a neutral problem the
    /// nominal one, the delays as given: module docs).
    pub abscissa: f64,
    /// The true abscissa lies within this distance of [`Rightmost::abscissa`] (module docs).
    pub abscissa_error: f64,
    /// A root with the largest real part (`Im >= 0`); `None` for a neutral problem with no
    /// root right of the counted line (the chain bound is then the abscissa).
    pub rightmost: Option<Root>,
    /// True when the argument-principle count over `certification_region` equals the roots
    /// found there.
    pub certified: bool,
    /// The verdict on exponential stability ([`verdict`]): `None` when undecided.
    pub stable: Option<bool>,
    /// Why `stable` is what it is.
    pub verdict: String,
    /// The rectangle `[c, R] x [-R, R]` counted (edges possibly moved off roots).
    pub certification_region: Region,
    /// Its argument-principle count (conjugates included).
    pub count: Option<usize>,
    /// The roots found in it, rightmost first (`Im >= 0`; each stands for its conjugate too).
    pub roots: Vec<Root>,
    /// Every root located on the way (folded to `Im >= 0`), in or out of the rectangle: the
    /// starting guesses to pass to [`crate::roots::rightmost_with_guesses`] at the next point of a sweep.
    pub located: Vec<Root>,
    /// For a neutral problem, the nominal chain bound and whether it is exact
    /// ([`crate::roots::chain_bound`]).
    pub chain_bound: Option<(f64, bool)>,
    /// For a neutral problem, the strong spectral abscissa and its verdict (module docs).
    pub strong: Option<StrongAbscissa>,
    /// Work done.
    pub stats: Stats,
    /// Notes.
    pub notes: Vec<String>,
}

/// The strong spectral abscissa of a neutral problem: the supremum of the spectral abscissa
/// over arbitrarily small changes of the delays, `max(c_S, abscissa)` with `c_S` the strong
/// chain bound ([`crate::roots::torus_chain_bound`]; Michiels, Vyhlidal, Zitek, Nijmeijer &
/// Henrion, *SIAM J. Control Optim.* 48 (2009) 763-786). What a physical system with inexact
/// delays needs to be stable.
#[derive(Debug, Clone, PartialEq)]
pub struct StrongAbscissa {
    /// The strong chain bound `c_S` (exact to rounding, from above).
    pub chain_bound: f64,
    /// `max(c_S, abscissa)`.
    pub abscissa: f64,
    /// Its error bound.
    pub abscissa_error: f64,
    /// Strong stability: stable for the delays given and every delay change small enough.
    pub stable: Option<bool>,
    /// Why `stable` is what it is.
    pub verdict: String,
}

/// The verdict on exponential stability from a result (module docs): `(stable, why)`.
///
/// `roots` are the verified roots located (any of them right of 0 by more than its error
/// proves instability, certified or not); `exact_zero` the reason `s = 0` is an exact root,
/// if it is; `chain` a neutral problem's chain bound.
pub fn verdict(
    abscissa: f64,
    abscissa_error: f64,
    certified: bool,
    roots: &[Root],
    exact_zero: Option<&str>,
    chain: Option<(f64, bool)>,
) -> (Option<bool>, String) {
    // A neutral abscissa that is the chain bound, not a root, and not exact, is only an upper
    // bound on the true one: it can prove stability, never instability.
    let upper_bound_only = chain.is_some_and(|(c_d, exact)| !exact && abscissa <= c_d);
    if let Some(why) = exact_zero {
        return (Some(false), format!("not asymptotically stable: {why}"));
    }
    if let Some(r) = roots
        .iter()
        .filter(|r| r.value.re - r.error > 0.0)
        .max_by(|a, b| a.value.re.total_cmp(&b.value.re))
    {
        return (
            Some(false),
            format!(
                "unstable: the root {} {} {}i has Re s > 0 by more than its error bound {:.1e}",
                r.value.re,
                if r.value.im < 0.0 { '-' } else { '+' },
                r.value.im.abs(),
                r.error
            ),
        );
    }
    if let Some((c_d, true)) = chain {
        if c_d >= 0.0 {
            return (
                Some(false),
                format!(
                    "not exponentially stable: neutral root chains approach Re s = c_D = {c_d} >= 0"
                ),
            );
        }
    }
    if !certified {
        return (None, "undecided: the abscissa is not certified".into());
    }
    if abscissa + abscissa_error < 0.0 {
        (
            Some(true),
            format!(
                "stable: the certified abscissa {abscissa:e} is below 0 by more than its error bound {abscissa_error:.1e}"
            ),
        )
    } else if upper_bound_only {
        (
            None,
            format!(
                "undecided: the chain bound {abscissa:e} is an upper bound on the neutral chains' \
                 real parts (exact only for rationally independent delays), and no root right of \
                 it was found"
            ),
        )
    } else if abscissa - abscissa_error > 0.0 {
        (
            Some(false),
            format!(
                "unstable: the certified abscissa {abscissa:e} is above 0 by more than its error bound {abscissa_error:.1e}"
            ),
        )
    } else {
        (
            None,
            format!(
                "undecided: the abscissa {abscissa:e} lies within its error bound {abscissa_error:.1e} of 0"
            ),
        )
    }
}
