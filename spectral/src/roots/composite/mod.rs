//! Composites: finders built from other finders.
//!
//! - [`refine`]: Newton's method from guesses or from another finder's roots;
//! - [`auto`]: spectral or QPmR by a cost estimate;
//! - [`rightmost`]: the certified rightmost root (spectral abscissa), with its vocabulary in
//!   [`certificate`] (options, result, verdict);
//! - [`components`]: the rightmost root of a reducible sparse system from its connected
//!   components';
//! - [`sparse_candidates`]: its candidates for large sparse systems (shift-and-invert Arnoldi,
//!   Newton on `M(s) v = 0`, disc counts);
//! - [`block_candidates`]: more of them from the roots of the weakly coupled diagonal blocks,
//!   polished on the full system.

pub mod auto;
pub mod block_candidates;
pub mod certificate;
pub mod components;
pub mod refine;
pub mod rightmost;
pub mod sparse_candidates;
