//! The parameter plane of a chart: its axes, the two-parameter family of problems over it, and
//! the seeds from which boundary curves are traced (shared by [`crate::study::chart`] and
//! [`crate::study::boundary`]).

use spectral::roots::Problem;

use crate::error::Error;
use crate::study::sweep as sweep1;

/// A two-parameter family of problems: `Ok(None)` where the family has no member.
pub trait Family2: Sync {
    /// The problem at `(x, y)`.
    ///
    /// # Errors
    /// Whatever building the problem can fail with.
    fn at(&self, x: f64, y: f64) -> Result<Option<Problem>, Error>;
}

impl<F> Family2 for F
where
    F: Fn(f64, f64) -> Result<Option<Problem>, Error> + Sync,
{
    fn at(&self, x: f64, y: f64) -> Result<Option<Problem>, Error> {
        self(x, y)
    }
}

/// One axis of a chart: `points` values from `min` to `max`.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The parameter's name.
    pub name: String,
    /// The first value.
    pub min: f64,
    /// The last value.
    pub max: f64,
    /// How many values.
    pub points: usize,
}

impl Axis {
    /// The `i`-th value.
    pub fn value(&self, i: usize) -> f64 {
        sweep1::grid_value(self.min, self.max, self.points, i)
    }
}

/// A starting guess for the tracing: where the abscissa changes sign between two grid
/// neighbours, and the frequency of the rightmost root there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seed {
    /// `x` (interpolated where the abscissa vanishes when `along` is 0).
    pub x: f64,
    /// `y` (interpolated when `along` is 1).
    pub y: f64,
    /// `|Im|` of the rightmost roots of the two neighbours, the unstable one's first (the
    /// rightmost pair can change between the neighbours; the one that crossed is usually the
    /// unstable side's).
    pub omegas: [f64; 2],
    /// The coordinate the neighbours differ in (0: a row pair, 1: a column pair); the other is
    /// held fixed when the seed is solved onto the curve.
    pub along: usize,
}
