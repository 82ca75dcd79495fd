//! Root finders for quasi-polynomials and linear delay systems.
//!
//! Every finder implements the object-safe [`RootFinder`] trait: given a [`Problem`] (a
//! quasi-polynomial `h(s) = sum_j p_j(s) e^{-s tau_j}` and, when available, a linear delay system
//! whose characteristic quasi-polynomial it is) and a closed rectangle [`Region`], it returns a
//! [`RootsResult`]: the roots it found, the number of roots in the region by the argument
//! principle, and whether the two agree (`certified`).
//!
//! | name | type | method |
//! |---|---|---|
//! | `"qpmr"` | [`qpmr::Qpmr`] | grid mapping of the `Re h = 0` contours, `Im h` sign changes along them, Newton polish (Vyhlidal & Zitek 2009, 2014) |
//! | `"spectral"` | [`spectral::SpectralFinder`] | Chebyshev collocation of the infinitesimal generator, Newton polish (Breda, Maset & Vermiglio 2005) |
//! | `"newton"` | [`newton::NewtonFinder`] | Newton's method from user guesses or from another finder's roots |
//! | `"auto"` | [`AutoFinder`] | spectral for retarded problems when its estimated cost is small ([`auto`]), QPmR otherwise or when spectral cannot certify |
//!
//! The argument principle ([`argument::count_roots`]) and certified rightmost roots
//! ([`rightmost::rightmost`]) are shared by all of them.
//!
//! # Conventions
//! - A region is closed. A root on (or within about `1e-9` of the size of the region from) an
//!   edge makes the argument principle ill-conditioned; the counting moves that edge slightly
//!   outward (noted in [`RootsResult::notes`]), and the roots returned are those in the moved
//!   region [`RootsResult::counted_region`]. This matters for `im_min = 0`, where real roots lie
//!   on the edge: they are counted and returned.
//! - Roots of a quasi-polynomial with real coefficients come in conjugate pairs; a root is
//!   listed only when it lies in the region. Roots whose imaginary part is below rounding level
//!   are reported as real.
//! - Residuals are relative: `|h(s)| / sum_j |p_j(s)| |e^{-s tau_j}|`
//!   ([`QuasiPolynomial::eval_scale`]).
//! - Every root carries an error bound [`Root::error`] from [`verify`]: a disc that holds it, or
//!   for `multiplicity > 1` a cluster of exactly that many roots (its radius the cluster
//!   radius). A certified result is complete within those discs (docs/accuracy.md, "What
//!   certified means").

use std::fmt;

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::characteristic::{Characteristic, Determinant};
use crate::error::SpectralError;
use crate::linear_system::{DelayedTerm, LinearDelaySystem, MAX_EXPANSION_DIM};
use crate::quasi_polynomial::{DelayType, ErrorModel, QuasiPolynomial};

pub mod argument;
pub mod auto;
pub mod newton;
pub mod qpmr;
pub mod rightmost;
pub mod spectral;
pub mod verify;

pub use crate::characteristic::{chain_bound, torus_chain_bound};
pub use argument::{count_roots, ArgumentOptions, CountError, RootCount};
pub use auto::{AutoFinder, CostEstimate};
pub use newton::{newton_on_matrix, NewtonFinder, NewtonOptions};
pub use qpmr::{Qpmr, QpmrOptions};
pub use rightmost::{rightmost, rightmost_with_guesses, Rightmost, RightmostOptions};
pub use spectral::{SpectralFinder, SpectralOptions, SpectralPlan};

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
    /// roots; then it is the cluster radius). See [`verify`] for how it is obtained.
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
    /// roots of the associated difference equation (see [`chain_bound`]).
    pub chain_bound: Option<f64>,
}

impl RootsResult {
    /// Sum of the multiplicities of the roots.
    pub fn multiplicity_sum(&self) -> usize {
        self.roots.iter().map(|r| r.multiplicity).sum()
    }
}

/// A root-finding problem: the characteristic function ([`Characteristic`]) and, when
/// available, a linear delay system whose characteristic function it is.
///
/// The function is the quasi-polynomial for a quasi-polynomial problem. For a system it is the
/// exact expansion of `det M(s)` when that fits its budget (cheaper to evaluate for small
/// systems, and shown by `dde show`), and otherwise [`Determinant`], `det M(s)` by LU: any
/// dimension works.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    function: Function,
    /// The system as given by the user, or `None` for a quasi-polynomial problem.
    given_system: Option<LinearDelaySystem>,
    /// The companion system of a quasi-polynomial problem, built on first use.
    companion: std::sync::OnceLock<Option<LinearDelaySystem>>,
    /// A model's proof that `s = 0` is an exact root ([`Problem::with_exact_zero_root`]).
    known_zero_root: Option<String>,
}

/// The characteristic function a [`Problem`] holds.
#[derive(Debug, Clone, PartialEq)]
enum Function {
    QuasiPolynomial(QuasiPolynomial),
    Determinant(Determinant),
}

/// Largest companion system built for a quasi-polynomial problem, in matrix entries summed
/// over its matrices (8 bytes each): 32 million, 256 MB.
pub const MAX_COMPANION_ENTRIES: usize = 32_000_000;

impl Problem {
    /// A problem given by its linear delay system: its characteristic function is the exact
    /// expansion of `det M(s)` when the system has at most
    /// [`MAX_EXPANSION_DIM`] states and the expansion fits its budget, and [`Determinant`]
    /// (`det M(s)` by LU) otherwise.
    pub fn from_system(system: LinearDelaySystem) -> Self {
        if system.dim() <= MAX_EXPANSION_DIM {
            if let Ok(q) = system.try_characteristic_quasi_polynomial() {
                return Self::from_system_with_expansion(system, q);
            }
        }
        Self::from_system_determinant(system)
    }

    /// As [`Problem::from_system`], but an expansion whose coefficients overflow is an error
    /// (the LU determinant of such a system overflows too) instead of a problem whose
    /// evaluations are not finite (and whose results then never certify).
    ///
    /// # Errors
    /// [`SpectralError::ExpansionOverflow`].
    pub fn try_from_system(system: LinearDelaySystem) -> Result<Self, SpectralError> {
        if system.dim() > MAX_EXPANSION_DIM {
            return Ok(Self::from_system_determinant(system));
        }
        match system.try_characteristic_quasi_polynomial() {
            Ok(q) => Ok(Self::from_system_with_expansion(system, q)),
            Err(SpectralError::ExpansionTooLarge { .. }) => {
                Ok(Self::from_system_determinant(system))
            }
            Err(e) => Err(e),
        }
    }

    /// A problem given by its linear delay system, with `det M(s)` evaluated by LU
    /// ([`Determinant`]) whatever the dimension: no expansion.
    pub fn from_system_determinant(system: LinearDelaySystem) -> Self {
        Self {
            function: Function::Determinant(Determinant::new(system.clone())),
            given_system: Some(system),
            companion: std::sync::OnceLock::new(),
            known_zero_root: None,
        }
    }

    /// As [`Problem::from_system`], with the expansion of `det M(s)` already computed
    /// (`expansion` must be `system.characteristic_quasi_polynomial()`).
    pub fn from_system_with_expansion(
        system: LinearDelaySystem,
        expansion: QuasiPolynomial,
    ) -> Self {
        let model = expansion_error_model(&system);
        Self {
            function: Function::QuasiPolynomial(expansion.with_error_model(model)),
            given_system: Some(system),
            companion: std::sync::OnceLock::new(),
            known_zero_root: None,
        }
    }

    /// A problem given by a quasi-polynomial. A retarded one of degree at least 1 also gets its
    /// companion-form linear delay system (see [`companion_system`]) when first needed, so that
    /// the spectral method applies (unless it would exceed [`MAX_COMPANION_ENTRIES`]); a neutral
    /// one gets none.
    pub fn from_quasi_polynomial(quasi_polynomial: QuasiPolynomial) -> Self {
        Self {
            function: Function::QuasiPolynomial(quasi_polynomial),
            given_system: None,
            companion: std::sync::OnceLock::new(),
            known_zero_root: None,
        }
    }

    /// The characteristic function, as the finders see it.
    pub fn characteristic(&self) -> &dyn Characteristic {
        match &self.function {
            Function::QuasiPolynomial(q) => q,
            Function::Determinant(d) => d,
        }
    }

    /// The characteristic quasi-polynomial, when the problem holds one (a quasi-polynomial
    /// problem, or a system whose expansion fits its budget); `None` for a system evaluated
    /// by LU ([`Problem::from_system_determinant`]).
    pub fn quasi_polynomial(&self) -> Option<&QuasiPolynomial> {
        match &self.function {
            Function::QuasiPolynomial(q) => Some(q),
            Function::Determinant(_) => None,
        }
    }

    /// The linear delay system, when there is one (the given one, or the companion system of a
    /// retarded quasi-polynomial).
    pub fn system(&self) -> Option<&LinearDelaySystem> {
        if self.given_system.is_some() {
            return self.given_system.as_ref();
        }
        self.companion
            .get_or_init(|| {
                let q = self.quasi_polynomial()?;
                let n = q.degree();
                let entries = n.saturating_mul(n).saturating_mul(q.num_terms());
                if entries > MAX_COMPANION_ENTRIES {
                    None
                } else {
                    companion_system(q)
                }
            })
            .as_ref()
    }

    /// True when the problem was given as a linear system (its quasi-polynomial, if any, is
    /// then an expansion computed in floating point, not the user's exact data).
    pub fn is_from_system(&self) -> bool {
        self.given_system.is_some()
    }

    /// The same problem, with a model's proof that `s = 0` is an exact root (for instance a
    /// closed form of `det M(0)` that vanishes for the model's parameters, a rigid-body mode),
    /// which floating-point data cannot always show: the verdict is then "not asymptotically
    /// stable" with `reason`.
    pub fn with_exact_zero_root(mut self, reason: impl Into<String>) -> Self {
        self.known_zero_root = Some(reason.into());
        self
    }

    /// Why `s = 0` is an exact root, when the problem's own data prove it
    /// ([`verify::exact_zero_root`]) or a model said so ([`Problem::with_exact_zero_root`]).
    pub fn exact_zero_root(&self) -> Option<String> {
        if let Some(reason) = &self.known_zero_root {
            return Some(reason.clone());
        }
        match &self.given_system {
            Some(sys) => verify::exact_zero_root(None, Some(sys)),
            None => verify::exact_zero_root(self.quasi_polynomial(), None),
        }
    }

    /// Retarded, neutral or advanced.
    pub fn delay_type(&self) -> DelayType {
        self.characteristic().delay_type()
    }

    /// For a neutral problem, the chain bound `(c_D, exact)` ([`chain_bound`]).
    pub fn chain_bound(&self) -> Option<(f64, bool)> {
        if self.characteristic().degree() == 0 {
            return None;
        }
        self.characteristic().chain_bound()
    }
}

/// Systems up to this dimension get the expanded permanent as their error model; larger ones
/// the product of row sums ([`ErrorModel`]).
const PERMANENT_MAX_DIM: usize = 10;

/// The error model of the expansion of `det M(s)` ([`ErrorModel`]): the permanent of `|M|`
/// expanded by a dynamic programme over column subsets (rows in order; a state is the set of
/// columns used, with its polynomial in `|s|` and the delay sums), for small systems.
fn expansion_error_model(system: &LinearDelaySystem) -> ErrorModel {
    let n = system.dim();
    let mats: Vec<(f64, &DMatrix<f64>)> = std::iter::once((0.0, system.a0()))
        .chain(system.delayed().iter().map(|t| (t.tau, &t.matrix)))
        .collect();
    if n > PERMANENT_MAX_DIM {
        return ErrorModel::RowSums {
            row_sums: (0..n)
                .map(|i| {
                    mats.iter()
                        .map(|(_, a)| a.row(i).iter().map(|x| x.abs()).sum())
                        .collect()
                })
                .collect(),
            delays: mats.iter().map(|(t, _)| *t).collect(),
        };
    }
    // A polynomial: (power of |s|, delay multiplicities) -> coefficient, ordered for
    // reproducible sums.
    type Poly = std::collections::BTreeMap<(u32, Vec<u8>), f64>;
    let k = mats.len() - 1;
    let mut dp: Vec<Option<Poly>> = vec![None; 1 << n];
    let mut unit = Poly::new();
    unit.insert((0, vec![0; k]), 1.0);
    dp[0] = Some(unit);
    for mask in 0..(1usize << n) {
        let row = mask.count_ones() as usize;
        if row >= n {
            continue;
        }
        let Some(poly) = dp[mask].take() else {
            continue;
        };
        for col in 0..n {
            if mask & (1 << col) != 0 {
                continue;
            }
            // |M|_{row, col} = delta r + |A0| + sum_k |A_k| w_k.
            let mut entry: Vec<(u32, Option<usize>, f64)> = Vec::new();
            if row == col {
                entry.push((1, None, 1.0));
            }
            for (idx, (_, a)) in mats.iter().enumerate() {
                let v = a[(row, col)].abs();
                if v > 0.0 {
                    entry.push((0, idx.checked_sub(1), v));
                }
            }
            if entry.is_empty() {
                continue;
            }
            let target = dp[mask | (1 << col)].get_or_insert_with(Poly::new);
            for ((p, mult), c) in &poly {
                for &(dp_pow, delay, v) in &entry {
                    let mut m = mult.clone();
                    if let Some(d) = delay {
                        m[d] = m[d].saturating_add(1);
                    }
                    *target.entry((p + dp_pow, m)).or_insert(0.0) += c * v;
                }
            }
        }
    }
    let full = dp[(1 << n) - 1].take().unwrap_or_default();
    // Group by delay multiplicities (then by power), in the map's order.
    let mut grouped: std::collections::BTreeMap<Vec<u8>, Vec<f64>> = Default::default();
    for ((p, mult), c) in full {
        let row = grouped.entry(mult).or_default();
        if row.len() <= p as usize {
            row.resize(p as usize + 1, 0.0);
        }
        row[p as usize] += c;
    }
    let terms = grouped
        .into_iter()
        .map(|(mult, coefficients)| {
            let d: f64 = mult
                .iter()
                .zip(&mats[1..])
                .map(|(&m, (tau, _))| f64::from(m) * tau)
                .sum();
            (d, coefficients)
        })
        .collect();
    ErrorModel::Permanent { terms, dim: n }
}

/// The companion-form system of a retarded quasi-polynomial of degree `n >= 1`.
///
/// Divide `h` by `e^{-s tau_0}` (same roots) and by the leading coefficient `a` of `p_0`:
/// `s^n + sum_{i<n} (c_{0,i} + sum_{j>=1} c_{j,i} e^{-s (tau_j - tau_0)}) s^i / a`. That is
/// `det(s I - A0 - sum_j A_j e^{-s (tau_j - tau_0)})` for the companion matrices with
/// superdiagonal ones in `A0` and last rows `-c_{0,i} / a` (in `A0`) and `-c_{j,i} / a` (in `A_j`).
/// `None` for neutral, advanced or degree-0 quasi-polynomials.
pub fn companion_system(q: &QuasiPolynomial) -> Option<LinearDelaySystem> {
    if q.delay_type() != DelayType::Retarded || q.degree() == 0 {
        return None;
    }
    let n = q.degree();
    let tau0 = q.delays()[0];
    let lead = q.coefficients()[0][n];
    let mut a0 = DMatrix::<f64>::zeros(n, n);
    for i in 0..n - 1 {
        a0[(i, i + 1)] = 1.0;
    }
    for (i, &c) in q.coefficients()[0].iter().take(n).enumerate() {
        a0[(n - 1, i)] = -c / lead;
    }
    let delayed = q
        .delays()
        .iter()
        .zip(q.coefficients())
        .skip(1)
        .map(|(&tau, row)| {
            let mut a = DMatrix::<f64>::zeros(n, n);
            for (i, &c) in row.iter().enumerate() {
                a[(n - 1, i)] = -c / lead;
            }
            DelayedTerm {
                tau: tau - tau0,
                matrix: a,
            }
        })
        .collect();
    LinearDelaySystem::new(a0, delayed).ok()
}

/// The system `D^{-1} A_k D` for every `A_k` (and `A0`), with the diagonal `D` (powers of 2)
/// of the Parlett-Reinsch balancing of `|A0| + sum_k |A_k|`.
///
/// The similarity leaves `det M(s)`, hence every root, unchanged, and bounds the norms used by
/// the collocation; badly scaled physical systems (entries from 1 to 1e5 in the paper's coupled
/// system) give collocation matrices whose eigenvalues are then computed faster and more
/// accurately (Parlett & Reinsch, *Numer. Math.* 13 (1969) 293-304).
pub fn balanced_system(system: &LinearDelaySystem) -> LinearDelaySystem {
    let n = system.dim();
    let mut b = system.a0().map(f64::abs);
    for t in system.delayed() {
        b += t.matrix.map(f64::abs);
    }
    let mut d = vec![1.0f64; n];
    for _ in 0..50 {
        let mut changed = false;
        for i in 0..n {
            let c: f64 = (0..n).filter(|&j| j != i).map(|j| b[(j, i)]).sum();
            let r: f64 = (0..n).filter(|&j| j != i).map(|j| b[(i, j)]).sum();
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let mut f: f64 = 1.0;
            let mut cc = c;
            while cc < r / 2.0 {
                cc *= 4.0;
                f *= 2.0;
            }
            while cc > r * 2.0 {
                cc /= 4.0;
                f /= 2.0;
            }
            if f != 1.0 && c * f + r / f < 0.95 * (c + r) {
                changed = true;
                d[i] *= f;
                for j in 0..n {
                    b[(j, i)] *= f;
                    b[(i, j)] /= f;
                }
            }
        }
        if !changed {
            break;
        }
    }
    let scale = |a: &DMatrix<f64>| DMatrix::from_fn(n, n, |i, j| a[(i, j)] * d[j] / d[i]);
    let delayed = system
        .delayed()
        .iter()
        .map(|t| DelayedTerm {
            tau: t.tau,
            matrix: scale(&t.matrix),
        })
        .collect();
    LinearDelaySystem::new(scale(system.a0()), delayed).expect("a similarity keeps validity")
}

/// A root finder: one method of locating the roots of a [`Problem`] in a [`Region`].
///
/// The trait is object safe; [`finder_by_name`] returns any built-in finder as a
/// `Box<dyn RootFinder>`. See `docs/adding-a-solver.md` for adding one.
pub trait RootFinder: Send + Sync {
    /// The finder's name, as accepted by [`finder_by_name`].
    fn name(&self) -> &str;

    /// The roots of `problem` in the closed rectangle `region`.
    ///
    /// # Errors
    /// An invalid region, a problem the method does not apply to, or a budget that cannot be
    /// met. A result that merely fails to certify is not an error: it comes back with
    /// `certified == false` and its [`StopReason`].
    fn find(&self, problem: &Problem, region: &Region) -> Result<RootsResult, SpectralError>;
}

/// The names accepted by [`finder_by_name`].
pub const FINDER_NAMES: [&str; 4] = ["qpmr", "spectral", "newton", "auto"];

/// A built-in finder with default options, by name: `"qpmr"`, `"spectral"`, `"newton"` or
/// `"auto"` (case-insensitive).
///
/// # Errors
/// [`SpectralError::UnknownMethod`] for any other name.
pub fn finder_by_name(name: &str) -> Result<Box<dyn RootFinder>, SpectralError> {
    match name.to_ascii_lowercase().as_str() {
        "qpmr" => Ok(Box::new(Qpmr::default())),
        "spectral" => Ok(Box::new(SpectralFinder::default())),
        "newton" => Ok(Box::new(NewtonFinder::default())),
        "auto" => Ok(Box::new(AutoFinder)),
        _ => Err(SpectralError::UnknownMethod(name.to_string())),
    }
}

/// Checks that the problem can be handled by a finder over a region at all.
pub(crate) fn check_problem(problem: &Problem, method: &str) -> Result<(), SpectralError> {
    if problem.delay_type() == DelayType::Advanced {
        return Err(SpectralError::NotApplicable {
            method: method.into(),
            reason: "the quasi-polynomial is of advanced type (a delayed term has a higher power \
                     of s than the principal term): every right half-plane holds infinitely \
                     many roots"
                .into(),
        });
    }
    Ok(())
}

/// Sorts roots by decreasing real part, then increasing imaginary part.
pub(crate) fn sort_roots(roots: &mut [Root]) {
    roots.sort_by(|a, b| {
        b.value
            .re
            .total_cmp(&a.value.re)
            .then(a.value.im.total_cmp(&b.value.im))
    });
}

/// Merges duplicates: two roots whose distance is within four times the sum of their error
/// bounds (or `64 eps (1 + |s|)`) are one. A cluster absorbs the simple roots inside its disc;
/// of two simple roots the smaller residual is kept.
pub(crate) fn dedup_roots(mut roots: Vec<Root>) -> Vec<Root> {
    // Clusters first, so that they absorb their members.
    roots.sort_by(|a, b| {
        b.multiplicity
            .cmp(&a.multiplicity)
            .then(b.value.re.total_cmp(&a.value.re))
            .then(a.value.im.total_cmp(&b.value.im))
    });
    let mut out: Vec<Root> = Vec::with_capacity(roots.len());
    for r in roots {
        let same = |e: &Root| {
            let d = (e.value - r.value).norm();
            let floor = 64.0 * f64::EPSILON * (1.0 + r.value.norm());
            if e.multiplicity > 1 || r.multiplicity > 1 {
                d <= e.error.max(r.error) + floor
            } else {
                d <= 4.0 * (e.error + r.error) + floor
            }
        };
        if let Some(existing) = out.iter_mut().find(|e| same(e)) {
            let better = r.error < existing.error
                || (r.error == existing.error && r.residual < existing.residual);
            if existing.multiplicity == r.multiplicity && better {
                *existing = r;
            }
        } else {
            out.push(r);
        }
    }
    sort_roots(&mut out);
    out
}

/// Builds the common tail of a result: filters to the counted region, counts, certifies.
pub(crate) struct Assembled {
    pub roots: Vec<Root>,
    pub count: Option<usize>,
    pub counted_region: Region,
    pub certified: bool,
    pub notes: Vec<String>,
    pub evaluations: u64,
}

impl Assembled {
    /// Why a finder that stops with this assembly stopped: certified, no count, or a count the
    /// roots do not match.
    pub fn stop_reason(&self) -> StopReason {
        if self.certified {
            StopReason::Certified
        } else if self.count.is_none() {
            StopReason::CountFailed
        } else {
            StopReason::RefinementLimit
        }
    }
}

/// True when the error disc of `r` meets the boundary of `region` (the root is in the region,
/// but its disc reaches outside).
pub(crate) fn straddles(region: &Region, r: &Root) -> bool {
    let e = r.error;
    let v = r.value;
    v.re - e < region.re_min
        || v.re + e > region.re_max
        || v.im - e < region.im_min
        || v.im + e > region.im_max
}

/// Counts roots in `region` and compares with `roots` (which are filtered to the counted region).
pub(crate) fn assemble(
    q: &dyn Characteristic,
    region: &Region,
    roots: Vec<Root>,
    options: &ArgumentOptions,
) -> Assembled {
    let roots = dedup_roots(roots);
    let mut target = *region;
    let mut notes = Vec::new();
    let mut evaluations = 0;
    let mut attempt = 0;
    loop {
        let c = match count_roots(q, &target, options) {
            Ok(c) => c,
            Err(e) => return count_failed(region, roots, e, notes, evaluations),
        };
        evaluations += c.evaluations;
        let tol = 1e-12 * (1.0 + c.region.size());
        let kept: Vec<Root> = roots
            .iter()
            .copied()
            .filter(|r| c.region.contains_with_tolerance(r.value, tol))
            .collect();
        let sum: usize = kept.iter().map(|r| r.multiplicity).sum();
        notes.extend(c.notes);
        // A root whose error disc crosses the boundary may lie on either side of it: the count
        // cannot confirm the list then. Move those edges outward past the discs and count again.
        let straddling: Vec<Root> = kept
            .iter()
            .copied()
            .filter(|r| straddles(&c.region, r))
            .collect();
        if straddling.is_empty() || attempt == 3 {
            if !straddling.is_empty() {
                notes.push(format!(
                    "{} roots lie within their error bound of the boundary of {}: not certified",
                    straddling.len(),
                    c.region
                ));
            }
            return Assembled {
                certified: sum == c.count && straddling.is_empty(),
                roots: kept,
                count: Some(c.count),
                counted_region: c.region,
                notes,
                evaluations,
            };
        }
        let margin = 1e-3 * c.region.size();
        let mut grown = c.region;
        for r in &straddling {
            grown.re_min = grown.re_min.min(r.value.re - r.error - margin);
            grown.re_max = grown.re_max.max(r.value.re + r.error + margin);
            grown.im_min = grown.im_min.min(r.value.im - r.error - margin);
            grown.im_max = grown.im_max.max(r.value.im + r.error + margin);
        }
        notes.push(format!(
            "{} root clusters reach across the boundary of {}: counting {grown} instead",
            straddling.len(),
            c.region
        ));
        target = grown;
        attempt += 1;
    }
}

/// The result when no count was possible.
fn count_failed(
    region: &Region,
    roots: Vec<Root>,
    e: CountError,
    mut notes: Vec<String>,
    evaluations: u64,
) -> Assembled {
    notes.push(format!("argument principle failed: {e}"));
    let kept: Vec<Root> = roots
        .into_iter()
        .filter(|r| region.contains(r.value))
        .collect();
    Assembled {
        roots: kept,
        count: None,
        counted_region: *region,
        certified: false,
        notes,
        evaluations,
    }
}
