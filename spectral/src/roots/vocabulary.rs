//! The vocabulary every finder shares: regions, roots, work counters, stop reasons, results.

use std::fmt;

use num_complex::Complex64;

use crate::error::SpectralError;

/// A closed rectangle `[re_min, re_max] x [im_min, im_max]` of the complex plane.
///
/// Build it with [`Region::new`], which rejects inverted, empty and non-finite rectangles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// Smallest real part.
    pub re_min: f64,
    /// Largest real part.
    pub re_max: f64,
    /// Smallest imaginary part.
    pub im_min: f64,
    /// Largest imaginary part.
    pub im_max: f64,
}

impl Region {
    /// Validates and builds the rectangle.
    ///
    /// # Errors
    /// [`SpectralError::InvalidRegion`] when a bound is not finite or `re_min >= re_max` or
    /// `im_min >= im_max`.
    pub fn new(re_min: f64, re_max: f64, im_min: f64, im_max: f64) -> Result<Self, SpectralError> {
        let r = Self {
            re_min,
            re_max,
            im_min,
            im_max,
        };
        r.validate()?;
        Ok(r)
    }

    /// Checks the invariants of [`Region::new`] (the fields are public, so a finder checks again).
    ///
    /// # Errors
    /// As [`Region::new`].
    pub fn validate(&self) -> Result<(), SpectralError> {
        let fail = |reason: &str| {
            Err(SpectralError::InvalidRegion {
                re_min: self.re_min,
                re_max: self.re_max,
                im_min: self.im_min,
                im_max: self.im_max,
                reason: reason.to_string(),
            })
        };
        if ![self.re_min, self.re_max, self.im_min, self.im_max]
            .iter()
            .all(|v| v.is_finite())
        {
            return fail("every bound must be finite");
        }
        if self.re_min >= self.re_max {
            return fail("re_min must be smaller than re_max");
        }
        if self.im_min >= self.im_max {
            return fail("im_min must be smaller than im_max");
        }
        Ok(())
    }

    /// Width `re_max - re_min`.
    pub fn width(&self) -> f64 {
        self.re_max - self.re_min
    }

    /// Height `im_max - im_min`.
    pub fn height(&self) -> f64 {
        self.im_max - self.im_min
    }

    /// True when `s` lies in the closed rectangle.
    pub fn contains(&self, s: Complex64) -> bool {
        self.contains_with_tolerance(s, 0.0)
    }

    /// True when `s` lies in the rectangle enlarged by `tol` on every side.
    pub fn contains_with_tolerance(&self, s: Complex64, tol: f64) -> bool {
        s.re >= self.re_min - tol
            && s.re <= self.re_max + tol
            && s.im >= self.im_min - tol
            && s.im <= self.im_max + tol
    }

    /// The rectangle enlarged by `dx` on the left and right and `dy` at the bottom and top.
    pub fn expanded(&self, dx: f64, dy: f64) -> Region {
        Region {
            re_min: self.re_min - dx,
            re_max: self.re_max + dx,
            im_min: self.im_min - dy,
            im_max: self.im_max + dy,
        }
    }

    /// `max(width, height)`.
    pub fn size(&self) -> f64 {
        self.width().max(self.height())
    }

    /// The hint `(largest |Im s|, leftmost Re s)` that
    /// [`crate::collocation::default_nodes`] takes to size the collocation for this region.
    pub fn collocation_hint(&self) -> (f64, f64) {
        (self.im_min.abs().max(self.im_max.abs()), self.re_min)
    }
}

impl fmt::Display for Region {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "[{}, {}] x [{}, {}]",
            self.re_min, self.re_max, self.im_min, self.im_max
        )
    }
}

/// One root.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Root {
    /// The root.
    pub value: Complex64,
    /// `|h(s)| / sum_j |p_j(s)| |e^{-s tau_j}|` at the root.
    pub residual: f64,
    /// Its multiplicity (1 for a simple root). Above 1 the root is a *cluster*: the disc
    /// `|s - value| <= error` holds exactly `multiplicity` roots, by the argument principle.
    pub multiplicity: usize,
    /// Error bound: the disc `|s - value| <= error` holds this root (for a cluster, all of its
    /// roots; then it is the cluster radius). See [`crate::roots::verify`] for how it is obtained.
    pub error: f64,
}

/// What a finder spent.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stats {
    /// Evaluations of `h` (or of `h` with derivatives) on grids, contours and in Newton steps.
    pub evaluations: u64,
    /// Size of the largest eigenvalue problem solved (0 when none).
    pub eigenproblem_size: usize,
    /// Newton iterations, summed over every start.
    pub newton_iterations: u64,
    /// Grid points evaluated by QPmR (also included in `evaluations`).
    pub grid_points: u64,
    /// Shift-and-invert Arnoldi runs on the collocation (the large sparse path of the
    /// rightmost root; 0 on the dense path).
    pub krylov_shifts: u64,
    /// Wall-clock time of the whole call, in seconds.
    pub wall_time_s: f64,
}

impl Stats {
    /// Adds the counters of `other` (not the wall time).
    pub fn absorb(&mut self, other: &Stats) {
        self.evaluations += other.evaluations;
        self.eigenproblem_size = self.eigenproblem_size.max(other.eigenproblem_size);
        self.newton_iterations += other.newton_iterations;
        self.grid_points += other.grid_points;
        self.krylov_shifts += other.krylov_shifts;
    }
}

/// Why a finder stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum StopReason {
    /// The argument-principle count equals the sum of the multiplicities found.
    Certified,
    /// The count and the roots disagree after every refinement allowed.
    RefinementLimit,
    /// Refining further would exceed the memory or sample budget.
    BudgetExhausted,
    /// The argument principle could not give a count (a root on an edge that moving it did not
    /// avoid, or too many samples).
    CountFailed,
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            StopReason::Certified => "certified",
            StopReason::RefinementLimit => "refinement limit reached without agreement",
            StopReason::BudgetExhausted => "budget exhausted",
            StopReason::CountFailed => "argument principle failed",
        })
    }
}

/// The result of a root finder.
#[derive(Debug, Clone, PartialEq)]
pub struct RootsResult {
    /// The finder's name.
    pub method: String,
    /// The region asked for.
    pub region: Region,
    /// The region actually counted (the asked one, or with an edge moved off a root; see
    /// [`RootsResult::notes`]); `roots` are those in it.
    pub counted_region: Region,
    /// The roots found, sorted by decreasing real part, then increasing imaginary part.
    pub roots: Vec<Root>,
    /// The number of roots in `counted_region` with multiplicity, by the argument principle;
    /// `None` when it could not be computed.
    pub count: Option<usize>,
    /// True only when `count` equals the sum of the multiplicities of `roots`.
    pub certified: bool,
    /// Work done.
    pub stats: Stats,
    /// Why the finder stopped.
    pub stop_reason: StopReason,
    /// Human-readable notes (edges moved, grids refined, eigenvalues dropped, ...).
    pub notes: Vec<String>,
    /// For a neutral problem, the chain bound `c_D`: the supremum of the real parts of the
    /// roots of the associated difference equation (see [`crate::roots::chain_bound`]).
    pub chain_bound: Option<f64>,
}

impl RootsResult {
    /// Sum of the multiplicities of the roots.
    pub fn multiplicity_sum(&self) -> usize {
        self.roots.iter().map(|r| r.multiplicity).sum()
    }
}
