//! The problem a finder is given: the characteristic function and, when there is one, the
//! linear delay system; companion and balanced systems.

use nalgebra::DMatrix;

use super::exact_zero;
use crate::budget::ROOT_PROBLEM_EXPANSION_WORK;
use crate::characteristic::{Characteristic, Determinant};
use crate::error::SpectralError;
use crate::linear_system::{DelayedTerm, LinearDelaySystem, NumericalRange, MAX_EXPANSION_DIM};
use crate::quasi_polynomial::{DelayType, ErrorModel, QuasiPolynomial};
use crate::sparse::{SparseDelaySystem, SparseDeterminant};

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
    /// The numerical-range bounds of the system, computed on first use ([`Problem::root_box`]).
    numerical_range: std::sync::OnceLock<Option<NumericalRange>>,
    /// The nominal chain bound, computed once (a commensurate one costs an eigenproblem of up to
    /// 320 dimensions).
    chain: std::sync::OnceLock<Option<(f64, bool)>>,
}

/// The characteristic function a [`Problem`] holds.
#[derive(Debug, Clone, PartialEq)]
enum Function {
    QuasiPolynomial(QuasiPolynomial),
    Determinant(Determinant),
    Sparse(Box<SparseDeterminant>),
}

/// True when the exact expansion of `det M(s)` is worth building for a root problem: at most
/// [`MAX_EXPANSION_DIM`] states and [`ROOT_PROBLEM_EXPANSION_WORK`] estimated products.
fn expansion_pays(system: &LinearDelaySystem) -> bool {
    system.dim() <= MAX_EXPANSION_DIM && system.expansion_cost().0 <= ROOT_PROBLEM_EXPANSION_WORK
}

/// Largest system whose numerical-range bounds [`Problem::root_box`] computes.
pub const MAX_NUMERICAL_RANGE_DIM: usize = 512;

/// Largest companion system built for a quasi-polynomial problem, in matrix entries summed
/// over its matrices (8 bytes each): 32 million, 256 MB.
pub const MAX_COMPANION_ENTRIES: usize = 32_000_000;

impl Problem {
    /// A problem given by its linear delay system: its characteristic function is the exact
    /// expansion of `det M(s)` when the system has at most [`MAX_EXPANSION_DIM`] states and the
    /// expansion's estimated work is within [`ROOT_PROBLEM_EXPANSION_WORK`] (about 10 ms to
    /// build), and [`Determinant`] (`det M(s)` by LU) otherwise.
    pub fn from_system(system: LinearDelaySystem) -> Self {
        if expansion_pays(&system) {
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
        if !expansion_pays(&system) {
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
            numerical_range: std::sync::OnceLock::new(),
            chain: std::sync::OnceLock::new(),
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
            numerical_range: std::sync::OnceLock::new(),
            chain: std::sync::OnceLock::new(),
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
            numerical_range: std::sync::OnceLock::new(),
            chain: std::sync::OnceLock::new(),
        }
    }

    /// A problem given by a large sparse system: its characteristic function is
    /// [`SparseDeterminant`] (`det M(s)` by sparse LU, scaled so that it never overflows), and
    /// [`crate::roots::rightmost()`] takes its candidates from the shift-and-invert Arnoldi
    /// method on the collocation instead of a dense eigenproblem. [`Problem::system`] is
    /// `None` (no dense matrices are formed).
    ///
    /// # Errors
    /// [`SpectralError::SparseLu`] when the fill-reducing ordering fails.
    pub fn from_sparse_system(system: SparseDelaySystem) -> Result<Self, SpectralError> {
        Ok(Self {
            function: Function::Sparse(Box::new(SparseDeterminant::new(system)?)),
            given_system: None,
            companion: std::sync::OnceLock::new(),
            known_zero_root: None,
            numerical_range: std::sync::OnceLock::new(),
            chain: std::sync::OnceLock::new(),
        })
    }

    /// The sparse determinant of a problem built by [`Problem::from_sparse_system`].
    pub fn sparse_determinant(&self) -> Option<&SparseDeterminant> {
        match &self.function {
            Function::Sparse(d) => Some(d.as_ref()),
            _ => None,
        }
    }

    /// The characteristic function, as the finders see it.
    pub fn characteristic(&self) -> &dyn Characteristic {
        match &self.function {
            Function::QuasiPolynomial(q) => q,
            Function::Determinant(d) => d,
            Function::Sparse(d) => d.as_ref(),
        }
    }

    /// The characteristic quasi-polynomial, when the problem holds one (a quasi-polynomial
    /// problem, or a system whose expansion fits its budget); `None` for a system evaluated
    /// by LU ([`Problem::from_system_determinant`]).
    pub fn quasi_polynomial(&self) -> Option<&QuasiPolynomial> {
        match &self.function {
            Function::QuasiPolynomial(q) => Some(q),
            Function::Determinant(_) | Function::Sparse(_) => None,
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
        self.given_system.is_some() || matches!(self.function, Function::Sparse(_))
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
    /// ([`exact_zero::exact_zero_root`]) or a model said so ([`Problem::with_exact_zero_root`]).
    pub fn exact_zero_root(&self) -> Option<String> {
        if let Some(reason) = &self.known_zero_root {
            return Some(reason.clone());
        }
        match &self.given_system {
            Some(sys) => exact_zero::exact_zero_root(None, Some(sys)),
            None => exact_zero::exact_zero_root(self.quasi_polynomial(), None),
        }
    }

    /// `(x, y)` such that every root with `Re s >= c` has `Re s <= x` and `|Im s| <= y`, from
    /// the numerical ranges of the system's matrices ([`NumericalRange::root_box`]); `None`
    /// without a system or above [`MAX_NUMERICAL_RANGE_DIM`] states (the bounds cost an SVD per
    /// matrix).
    pub fn root_box(&self, c: f64) -> Option<(f64, f64)> {
        let sys = self.system()?;
        self.numerical_range
            .get_or_init(|| (sys.dim() <= MAX_NUMERICAL_RANGE_DIM).then(|| NumericalRange::of(sys)))
            .as_ref()
            .map(|r| r.root_box(sys, c))
    }

    /// Retarded, neutral or advanced.
    pub fn delay_type(&self) -> DelayType {
        self.characteristic().delay_type()
    }

    /// For a neutral problem, the chain bound `(c_D, exact)` ([`crate::roots::chain_bound`]).
    pub fn chain_bound(&self) -> Option<(f64, bool)> {
        *self.chain.get_or_init(|| {
            if self.characteristic().degree() == 0 {
                return None;
            }
            self.characteristic().chain_bound()
        })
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
