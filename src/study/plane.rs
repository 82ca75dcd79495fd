//! The parameter plane of a chart: its axes, the two-parameter family of problems over it, and
//! the seeds from which boundary curves are traced (shared by [`crate::study::chart`] and
//! [`crate::study::boundary`]).
//!
//! # What the tracer asks of a family
//! Besides the problem at a point ([`Family2::at`], what the grid certifies and the tracer's
//! root counts use), the boundary tracer needs `h(s; x, y)` with `dh/ds`, `dh/dx` and `dh/dy`
//! at many points ([`Family2::sample`]). By default these come from rebuilding the problem:
//! `dh/ds` from its characteristic function, `dh/dx ~ (h(s; x + dx, y) - h(s; x - dx, y)) / 2 dx`
//! (central differences, error `O(dx^2)`), five builds per sample ([`sample_by_rebuilds`]). A
//! family that can evaluate `h` more cheaply (without expanding a determinant, say) overrides
//! it; the zeros of `h`, and so the curves, must be those of [`Family2::at`]'s function.

use num_complex::Complex64;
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

    /// `h(s; x, y)` and its first derivatives (module docs), `dx` and `dy` the steps of the
    /// parameter derivatives when they are differences; `Ok(None)` where the family, or a
    /// neighbour a difference needs, has no member. Default: [`sample_by_rebuilds`].
    ///
    /// # Errors
    /// Whatever building the problems can fail with.
    fn sample(
        &self,
        x: f64,
        y: f64,
        s: Complex64,
        dx: f64,
        dy: f64,
    ) -> Result<Option<PlaneSample>, Error> {
        sample_by_rebuilds(self, x, y, s, dx, dy)
    }

    /// The size of the terms of `h(s; x, y)` that cancel at a root (the tracer's scale of its
    /// equations; [`spectral::Characteristic::scale`] of the function [`Family2::sample`]
    /// evaluates). Default: that of [`Family2::at`]'s function.
    ///
    /// # Errors
    /// Whatever building the problem can fail with.
    fn scale(&self, x: f64, y: f64, s: Complex64) -> Result<Option<f64>, Error> {
        Ok(self.at(x, y)?.map(|p| p.characteristic().scale(s)))
    }
}

/// `h(s; x, y)` and its first derivatives at one point of the plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneSample {
    /// `h`.
    pub h: Complex64,
    /// `dh/ds`.
    pub dh_ds: Complex64,
    /// `dh/dx`.
    pub dh_dx: Complex64,
    /// `dh/dy`.
    pub dh_dy: Complex64,
}

impl PlaneSample {
    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        self.h.is_finite()
            && self.dh_ds.is_finite()
            && self.dh_dx.is_finite()
            && self.dh_dy.is_finite()
    }
}

/// [`Family2::sample`] from five builds of the family's problems: `h` and `dh/ds` from the
/// characteristic function at `(x, y)`, the parameter derivatives by central differences of it
/// at `(x +- dx, y)` and `(x, y +- dy)` (module docs).
///
/// # Errors
/// As [`Family2::at`].
pub fn sample_by_rebuilds<F: Family2 + ?Sized>(
    family: &F,
    x: f64,
    y: f64,
    s: Complex64,
    dx: f64,
    dy: f64,
) -> Result<Option<PlaneSample>, Error> {
    let h = |x: f64, y: f64| -> Result<Option<Complex64>, Error> {
        Ok(family.at(x, y)?.map(|p| p.characteristic().eval(s)))
    };
    let Some(p) = family.at(x, y)? else {
        return Ok(None);
    };
    let (h0, dh_ds) = p.characteristic().eval_with_derivative(s);
    let (Some(xp), Some(xm), Some(yp), Some(ym)) =
        (h(x + dx, y)?, h(x - dx, y)?, h(x, y + dy)?, h(x, y - dy)?)
    else {
        return Ok(None);
    };
    Ok(Some(PlaneSample {
        h: h0,
        dh_ds,
        dh_dx: (xp - xm) / (2.0 * dx),
        dh_dy: (yp - ym) / (2.0 * dy),
    }))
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
