//! Large sparse linear delay systems.
//!
//! The dense path of this crate factorises `n x n` matrices (`O(n^3)` per evaluation of
//! `det M(s)`) and discretises the generator into a dense `n (N + 1)` matrix; both stop being
//! practical at a few hundred states. This module holds what a system with thousands of states
//! needs:
//!
//! - [`SparseMatrix`]: a real matrix in compressed-column form, built from triplets
//!   (duplicates summed), validated (indices in range, finite values).
//! - [`SparseDelaySystem`]: `x'(t) = A0 x(t) + sum_k A_k x(t - tau_k)` with sparse `A0, A_k`,
//!   its characteristic matrix `M(s) = s I - A0 - sum_k A_k e^{-s tau_k}` assembled on one
//!   fixed pattern (the union of the patterns and the diagonal), so that the symbolic part of
//!   a sparse LU is computed once and reused at every `s`.
//!
//! The characteristic function on top of it ([`SparseDeterminant`]), the sparse LU with a
//! scaled log-determinant ([`lu`]), the shift-and-invert Arnoldi method on the collocation
//! ([`krylov`]) and the bound on the roots' moduli ([`perron`]) are in the submodules.

mod banded;
mod determinant;
pub mod krylov;
pub mod lu;
mod matrix;
pub mod perron;
mod system;

pub use banded::Bandwidths;
pub use determinant::SparseDeterminant;

pub use matrix::SparseMatrix;
pub use system::{SparseDelaySystem, SparseDelayedTerm};

#[cfg(test)]
mod tests;
