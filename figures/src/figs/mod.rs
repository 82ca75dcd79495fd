//! One module per figure; each `build()` computes its data through the root library.

pub mod bifurcation;
pub mod convergence;
pub mod driveline;
pub mod primary_response;
pub mod receptance;
pub mod root_maps;
pub mod stability;
pub mod tuning;
pub mod work_precision;
