//! Torsional delayed resonators.
pub mod simulation;
