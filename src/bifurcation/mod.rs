//! Bifurcation analysis of nonlinear delay systems beyond equilibria.
//!
//! - [`orbit`]: periodic orbits by orthogonal collocation, their Floquet multipliers, and their
//!   continuation in a parameter (in the style of DDE-BIFTOOL).

pub mod orbit;
