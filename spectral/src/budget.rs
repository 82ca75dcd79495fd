//! The budgets of the exact expansion of `det M(s)` (bottom layer: the error messages and the
//! expansion both read them).

/// The largest state dimension for [`crate::LinearDelaySystem::characteristic_quasi_polynomial`]: the
/// exact expansion takes `O(2^n n)` products of multivariate polynomials.
pub const MAX_EXPANSION_DIM: usize = 16;

/// Work budget of the exact expansion: at most this many products of a monomial by an entry
/// term, as estimated by [`crate::LinearDelaySystem::expansion_cost`] (under a second in a release
/// build; a 16 x 16 dense system with three delays needs far more and is refused at once).
pub const EXPANSION_WORK_BUDGET: f64 = 5.0e6;

/// Memory budget of the exact expansion: at most this many monomials held at once (about
/// 100 bytes each), as estimated by [`crate::LinearDelaySystem::expansion_cost`].
pub const EXPANSION_TERM_BUDGET: f64 = 5.0e5;

/// Work budget of the expansion when a root problem chooses between it and `det M(s)` by LU
/// ([`crate::roots::Problem::from_system`], `try_from_system`): about 10 ms of build (110 ns per
/// product, measured on planted dense systems: 8 states with two delays, 1.0e5 products, 11 ms;
/// 10 states, 8.3e5, 92 ms). Above it the LU determinant, which certifies too, is cheaper than
/// the build: a 12-state system took 0.5 s to expand for a 4 ms certified abscissa, and every
/// point of a study paid that again.
pub const ROOT_PROBLEM_EXPANSION_WORK: f64 = 1.0e5;
