//! Root finders for quasi-polynomials and linear delay systems.
//!
//! Every finder implements the object-safe [`RootFinder`] trait: given a [`Problem`] (its
//! characteristic function, a [`crate::Characteristic`], and, when available, a linear delay
//! system) and a closed rectangle [`Region`], it returns a [`RootsResult`]: the roots it found,
//! the number of roots in the region by the argument principle, and whether the two agree
//! (`certified`). The built-in finders are listed in [`registry()`]:
//!
//! | name | type | method |
//! |---|---|---|
//! | `"qpmr"` | [`qpmr::Qpmr`] | grid mapping of the `Re h = 0` contours, `Im h` sign changes along them, Newton polish (Vyhlidal & Zitek 2009, 2014) |
//! | `"spectral"` | [`spectral::SpectralFinder`] | Chebyshev collocation of the infinitesimal generator, Newton polish (Breda, Maset & Vermiglio 2005) |
//! | `"newton"` | [`NewtonFinder`] | Newton's method from user guesses or from another finder's roots |
//! | `"auto"` | [`AutoFinder`] | spectral for retarded problems when its estimated cost is small ([`auto`]), QPmR otherwise or when spectral cannot certify |
//!
//! # Layers
//! Each layer imports only from the layers above it in this list (docs/architecture.md):
//! 1. vocabulary ([`Region`], [`Root`], [`Stats`], [`StopReason`], [`RootsResult`]) and
//!    exact arithmetic at zero ([`exact_zero`]);
//! 2. the [`Problem`] and the [`RootFinder`] trait;
//! 3. kernels ([`kernels`]): the argument principle ([`argument`]), Newton's method
//!    ([`newton`]), root verification ([`verify`]), the shared tail [`certify`];
//! 4. finders ([`finders`]): [`qpmr`] and [`spectral`];
//! 5. composites ([`composite`]): [`NewtonFinder`] (refine any finder's roots), [`auto`],
//!    certified rightmost roots ([`mod@rightmost`]);
//! 6. the [`registry()`] of finders by name.
//!
//! # Conventions
//! - A region is closed. A root on (or within about `1e-9` of the size of the region from) an
//!   edge makes the argument principle ill-conditioned; the counting moves that edge slightly
//!   outward (noted in [`RootsResult::notes`]), and the roots returned are those in the moved
//!   region [`RootsResult::counted_region`]. This matters for `im_min = 0`, where real roots lie
//!   on the edge: they are counted and returned.
//! - Roots of a quasi-polynomial with real coefficients come in conjugate pairs; a root is
//!   listed only when it lies in the region. Roots whose imaginary part is below rounding level
//!   are reported as real.
//! - Residuals are relative: `|h(s)| / scale(s)` ([`crate::Characteristic::scale`]; for a
//!   quasi-polynomial `sum_j |p_j(s)| |e^{-s tau_j}|`).
//! - Every root carries an error bound [`Root::error`] from [`verify`]: a disc that holds it, or
//!   for `multiplicity > 1` a cluster of exactly that many roots (its radius the cluster
//!   radius). A certified result is complete within those discs (docs/accuracy.md, "What
//!   certified means").

pub mod composite;
pub mod exact_zero;
pub mod finder;
pub mod finders;
pub mod kernels;
pub mod problem;
pub mod registry;
pub mod vocabulary;

pub use crate::characteristic::{
    chain_bound, commensurate_difference, torus_chain_bound, CommensurateDifference,
};
pub use composite::{auto, refine::NewtonFinder, rightmost};
pub use finder::RootFinder;
pub use finders::{qpmr, spectral};
pub use kernels::certify::{certify, check_problem, Certified};
pub use kernels::{argument, newton, verify};
pub use problem::{balanced_system, companion_system, Problem, MAX_COMPANION_ENTRIES};
pub use registry::{finder_by_name, finder_names, registry, FinderEntry};
pub use vocabulary::{Region, Root, RootsResult, Stats, StopReason};

pub use argument::{count_roots, ArgumentOptions, CountError, RootCount};
pub use auto::{AutoFinder, CostEstimate};
pub use newton::{newton_on_matrix, NewtonOptions};
pub use qpmr::{Qpmr, QpmrOptions};
pub use rightmost::{
    rightmost, rightmost_with_guesses, Rightmost, RightmostOptions, StrongAbscissa,
};
pub use spectral::{SpectralFinder, SpectralOptions, SpectralPlan};
