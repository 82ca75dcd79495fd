//! The gallery of DDE problems with exact solutions, shared by the integration tests: the
//! crate's public harness, `integrators::testing` (feature `testing`, enabled for the tests).
#![allow(dead_code, unused_imports)]

pub use integrators::testing::{
    gallery, max_error, neg_delay_exact, neg_delay_pieces, ExactProblem as Problem, ExpDecay,
    NegDelay, Product, Rational, Rotation, TwoDelay,
};
