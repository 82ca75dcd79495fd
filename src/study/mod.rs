//! Parameter studies of any problem: one-parameter sweeps ([`sweep`]) with refined stable
//! intervals and their crossings.
pub mod sweep;
