//! Periodic orbits of nonlinear delay systems `x'(t) = f(x(t), x(t - tau_1), ..., x(t -
//! tau_K))` by orthogonal collocation, their Floquet multipliers, and their continuation in a
//! parameter, in the style of DDE-BIFTOOL (Engelborghs, Luzyanina, in 't Hout & Roose,
//! "Collocation methods for the computation of periodic solutions of delay differential
//! equations", SIAM J. Sci. Comput. 22 (2000) 1593-1609; Engelborghs, Luzyanina & Roose,
//! DDE-BIFTOOL v. 2.00 user manual, TW-330, K.U. Leuven 2001).
//!
//! - [`mod@profile`]: [`PeriodicOrbit`], the profile `u(s)`, `s = t / T`, as a continuous piecewise
//!   polynomial of degree 3 to 5 on a mesh of `[0, 1]`; evaluation with wrap-around,
//!   derivative, extrema; the first guess near a Hopf point ([`PeriodicOrbit::from_hopf`]).
//! - [`mod@collocation`]: [`correct`], Newton's method on the collocation equations `u'(c) = T
//!   f(u(c), u(c - tau_k / T))` at the Gauss points plus the integral phase condition, with
//!   the exact Jacobian.
//! - [`mod@mesh`]: [`adapt_mesh()`], equidistribution of the estimated `(m + 1)`-th derivative.
//! - [`mod@floquet`]: [`floquet()`], the multipliers as eigenvalues of the collocated monodromy
//!   operator, with the trivial multiplier's error as the accuracy check and a stability
//!   verdict with a margin.
//! - [`mod@continuation`]: [`continue_orbits`], pseudo-arclength continuation in one parameter
//!   (AUTO's predictor-corrector, Doedel), with folds, period doublings and tori located on the
//!   branch.
//! - [`mod@error`]: the errors, [`OrbitError`].

pub mod collocation;
pub mod continuation;
pub mod error;
pub mod floquet;
pub mod mesh;
pub mod profile;
mod quadrature;

pub use collocation::{correct, OrbitOptions, MAX_UNKNOWNS};
pub use continuation::{
    continue_orbits, ContinuationOptions, OrbitBranch, OrbitPoint, OrbitSpecialKind,
    OrbitSpecialPoint,
};
pub use error::OrbitError;
pub use floquet::{floquet, Floquet};
pub use mesh::{adapt_mesh, equidistributed_mesh};
pub use profile::{PeriodicOrbit, MAX_DEGREE, MAX_INTERVALS, MIN_DEGREE};
