//! Torsional delayed resonators (DRs) for driveline vibrations, after "Extended Torsional Delayed
//! Resonators as Applied to Reduce Driveline Vibrations", with the paper's errors corrected
//! (`docs/corrections.md`).
//!
//! - [`params`]: Table 1.
//! - [`tuning`]: classical and extended DR tuning laws (eqs. 4-5, 9-11, corrected).
//! - [`coupled`]: the coupled DR + primary system (eqs. 12-17, corrected) as a linear delay
//!   system for the `spectral` crate.
//! - [`driveline`]: a vehicle driveline with the extended DR on its output shaft (Figs. 7-8).
//! - [`harmonic`]: the least-squares amplitude of one harmonic in sampled data.
//! - [`expr`]: the expression language of problem files: parsing, evaluation, symbolic
//!   derivatives, `[parameters]`.
//! - [`nonlinear`]: nonlinear delay systems from their equations: simulation, equilibria by
//!   Newton, exact linearisation.
//! - [`problem`]: TOML problem files (format: `docs/cli.md`); [`matrix_market`]: the `.mtx`
//!   files their sparse matrices may be read from.
//! - [`reference`](mod@reference): reference data of `docs/data/` (the JiTCDDE problem's final state).
//! - [`stability`]: certified spectral abscissa by two independent methods.
//! - [`study`]: parameter studies of any problem: sweeps, stable intervals, crossings.
//! - [`sweep`]: the resonator's sweep over the tuned frequency (a [`study::sweep`] family).
//! - [`alpha_opt`]: the extended DR's `alpha` minimising the spectral abscissa (scan + Brent).
//! - [`sensitivity`]: the derivatives `ds/dp` of simple roots with respect to the `[parameters]`.
//! - [`simulation`]: linear delay systems with harmonic forcing as `integrators::DdeSystem`.
#![warn(missing_docs)]

pub mod alpha_opt;
pub mod bifurcation;
pub mod cli;
pub mod coupled;
pub mod driveline;
pub mod error;
pub mod expr;
pub mod harmonic;
pub mod matrix_market;
pub mod nonlinear;
pub mod params;
pub mod png;
pub mod problem;
pub mod reference;
pub mod sensitivity;
pub mod simulation;
pub mod stability;
pub mod study;
pub mod sweep;
pub mod tuning;

pub use error::{Error, ModelError, ProblemError};
pub use params::Parameters;
pub use tuning::{Tuning, Variant};
