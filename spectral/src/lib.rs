//! Spectra of linear delay differential equations.
//!
//! - [`QuasiPolynomial`]: `h(s) = sum_j p_j(s) e^{-s tau_j}`, its evaluation and derivative,
//!   and its classification as retarded or neutral.
//! - [`LinearDelaySystem`]: `x'(t) = A0 x(t) + sum_k A_k x(t - tau_k)`, its characteristic matrix
//!   `M(s)`, `M'(s)`, and the exact expansion of `det M(s)`.
//! - [`characteristic`]: the [`Characteristic`] trait, what every root finder sees of `h`,
//!   implemented by the quasi-polynomial and by [`Determinant`] (`det M(s)` by LU, any
//!   dimension).
//! - [`roots`]: the [`roots::RootFinder`] trait and its implementations (QPmR, spectral
//!   collocation with Newton polish, Newton), the argument principle, certified rightmost roots.
//! - [`lambert_w`]: the complex Lambert W function, every branch (an oracle for scalar DDEs).
//! - `testing` (feature `testing`): a gallery of problems with known roots and
//!   `check_root_finder`, the harness any finder (built in or not) must pass.
//! - [`collocation`]: Chebyshev collocation of the infinitesimal generator.
//!
//! # Example
//! The certified rightmost root of `x'(t) = -x(t - 1)` (`h(s) = s + e^{-s}`, whose rightmost
//! roots are `W_0(-1)` and its conjugate), and every root of a two-state system in a region,
//! each in one call:
//! ```
//! use spectral::{all_roots, rightmost_root, DMatrix, DelayedTerm, LinearDelaySystem};
//! use spectral::{Complex64, Problem, QuasiPolynomial, Region};
//!
//! let q = QuasiPolynomial::new(vec![0.0, 1.0], vec![vec![0.0, 1.0], vec![1.0]])?;
//! let r = rightmost_root(&Problem::from_quasi_polynomial(q))?;
//! assert!(r.certified && r.stable == Some(true));
//! assert!((r.abscissa + 0.318131505204764).abs() < 1e-12);
//!
//! let system = LinearDelaySystem::new(
//!     DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, -0.2]),
//!     vec![DelayedTerm { tau: 1.3, matrix: DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 0.3]) }],
//! )?;
//! let found = all_roots(&Problem::from_system(system), &Region::new(-3.0, 1.0, 0.0, 10.0)?)?;
//! assert!(found.certified);
//! # Ok::<(), spectral::SpectralError>(())
//! ```
#![warn(missing_docs)]

pub mod budget;
pub mod characteristic;
pub mod collocation;
pub mod error;
pub mod lambert_w;
pub mod linear_system;
pub mod quasi_polynomial;
pub mod roots;
pub mod sparse;
#[cfg(feature = "testing")]
pub mod testing;

pub use characteristic::{Characteristic, Determinant};
pub use error::SpectralError;
pub use linear_system::{DelayedTerm, LinearDelaySystem};
pub use nalgebra::DMatrix;
pub use num_complex::Complex64;
pub use quasi_polynomial::{DelayType, QuasiPolynomial};
pub use roots::{finder_by_name, Problem, Region, Root, RootFinder, RootsResult};
pub use sparse::{SparseDelaySystem, SparseDelayedTerm, SparseMatrix};

/// All roots of `problem` in the closed rectangle `region`, certified by the argument principle,
/// with the automatic finder ([`roots::AutoFinder`]) and default options.
///
/// # Errors
/// As [`RootFinder::find`].
pub fn all_roots(problem: &Problem, region: &Region) -> Result<RootsResult, SpectralError> {
    roots::AutoFinder.find(problem, region)
}

/// The certified rightmost root (spectral abscissa) and the stability verdict, with default
/// options ([`roots::rightmost()`]).
///
/// # Errors
/// As [`roots::rightmost()`].
pub fn rightmost_root(problem: &Problem) -> Result<roots::Rightmost, SpectralError> {
    roots::rightmost(problem, &roots::RightmostOptions::default())
}

/// The README's example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
