//! Spectra of linear delay differential equations.
//!
//! - [`QuasiPolynomial`]: `h(s) = sum_j p_j(s) e^{-s tau_j}`, its evaluation and derivative,
//!   and its classification as retarded or neutral.
//! - [`LinearDelaySystem`]: `x'(t) = A0 x(t) + sum_k A_k x(t - tau_k)`, its characteristic matrix
//!   `M(s)`, `M'(s)`, and the exact expansion of `det M(s)`.
//! - [`roots`]: the [`roots::RootFinder`] trait and its implementations (QPmR, spectral
//!   collocation with Newton polish, Newton), the argument principle, certified rightmost roots.
//! - [`lambert_w`]: the complex Lambert W function, every branch (an oracle for scalar DDEs).
//! - [`collocation`]: Chebyshev collocation of the infinitesimal generator.
#![warn(missing_docs)]

pub mod collocation;
pub mod error;
pub mod lambert_w;
pub mod linear_system;
pub mod quasi_polynomial;
pub mod roots;

pub use error::SpectralError;
pub use linear_system::{DelayedTerm, LinearDelaySystem};
pub use num_complex::Complex64;
pub use quasi_polynomial::{DelayType, QuasiPolynomial};
pub use roots::{finder_by_name, Problem, Region, Root, RootFinder, RootsResult};

/// The README's example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
