//! Parameter studies of any problem: one-parameter sweeps ([`sweep`]) with refined stable
//! intervals and their crossings, two-parameter stability charts ([`chart`]) with boundary
//! curves traced by continuation ([`boundary`]), and shards of both for a cluster ([`shard`]);
//! the families of a problem file ([`mod@file`]).
pub mod boundary;
pub mod chart;
pub mod file;
pub mod margin;
pub mod plane;
pub mod shard;
pub mod sweep;
