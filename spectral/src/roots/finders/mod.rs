//! Finders: methods that locate the roots in a region from the problem alone.
//!
//! - [`qpmr`]: the quasi-polynomial mapping root finder (any [`crate::Characteristic`]);
//! - [`spectral`]: collocation of the infinitesimal generator (problems with a system).

pub mod qpmr;
pub mod spectral;
