//! One module per figure; each `build()` computes its data through the root library.

pub mod tuning;
pub mod work_precision;
