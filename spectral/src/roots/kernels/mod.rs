//! Kernels: the computations every finder shares, on a [`crate::Characteristic`] alone.
//!
//! - [`argument`]: the argument principle on rectangles, half-rectangles and discs;
//! - [`detrend`]: the same count from fewer samples (`h e^{-phi} / p`, detrended and deflated);
//! - [`newton`]: Newton's method with multiplicity detection;
//! - [`verify`]: error bounds of roots and clusters;
//! - [`certify`]: the shared tail (deduplicate, count, compare).

pub mod argument;
pub mod certify;
pub mod detrend;
pub mod newton;
pub mod verify;
