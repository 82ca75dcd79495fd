//! Sparse LU factorisation of `M(s)` with a scaled log-determinant.
//!
//! `M(s)` is factorised as `P M Q = L U` (Gilbert-Peierls left-looking LU with partial pivoting,
//! faer's simplicial sparse LU; `Q` a COLAMD fill-reducing column order computed once for the
//! fixed pattern, `P` the row pivoting). `L` has a unit diagonal, so
//! `det M = sign(P) sign(Q) prod_j U_jj`. For thousands of states that product overflows or
//! underflows `f64`, so it is returned as a [`LogDet`]: `ln |det M|` and the unit phase
//! `det M / |det M|`, summed and multiplied pivot by pivot.
//!
//! When the pattern has a narrow band after a reverse Cuthill-McKee order (a chain of
//! inertias, a 1-D semi-discretisation), the factorisation is instead the banded LU of the
//! private module `sparse::banded`, with the same log-determinant, solves and error model and
//! no symbolic work per column; [`SparseLuSymbolic::is_banded`] tells which path a pattern
//! takes.
//!
//! Partial pivoting is backward stable in practice: the computed factors are those of
//! `M + E` with `|E| <= gamma_n |L| |U|` (Higham, *Accuracy and Stability of Numerical
//! Algorithms*, 2nd ed., SIAM 2002, thm. 9.3); [`SparseLuFactor::growth`] reports the observed
//! growth `max|U| / max|M|` that enters the error model of the determinant.
//!
//! `||M^{-1}||_1` is estimated by Hager's method as refined by Higham (*FORTRAN codes for
//! estimating the one-norm of a real or complex matrix*, ACM TOMS 14 (1988) 381-396): a few
//! solves with `M` and `M^T`, a lower bound that is exact or within a small factor in practice.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::perm::PermRef;
use faer::sparse::linalg::colamd;
use faer::sparse::linalg::lu::simplicial::{self, SimplicialLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par};
use num_complex::Complex64;

use std::sync::Arc;

use super::banded::{modulus, BandOrder, BandedLu, LogProduct};
use super::SparseMatrix;
use crate::error::SpectralError;

/// `ln |det M|` and the phase `det M / |det M|`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogDet {
    /// `ln |det M|` (`-inf` when a pivot is exactly zero).
    pub ln_abs: f64,
    /// `det M / |det M|` (1 when `det M = 0`).
    pub phase: Complex64,
}

impl LogDet {
    /// `det M`, when it is representable (`exp(ln_abs)` may overflow to infinity or underflow
    /// to 0 for large systems).
    pub fn value(&self) -> Complex64 {
        self.phase * self.ln_abs.exp()
    }

    /// `det M = 0`: a pivot exactly zero.
    pub const ZERO: Self = Self {
        ln_abs: f64::NEG_INFINITY,
        phase: Complex64::new(1.0, 0.0),
    };

    /// True when a pivot was exactly zero (`det M = 0` to working precision).
    pub fn is_zero(&self) -> bool {
        self.ln_abs == f64::NEG_INFINITY
    }
}

/// The symbolic part of the factorisation of matrices on one pattern: the fill-reducing column
/// order.
#[derive(Debug, Clone)]
pub struct SparseLuSymbolic {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    col_perm: Vec<usize>,
    col_perm_inv: Vec<usize>,
    col_perm_sign: f64,
    /// The banded path, when the pattern has a narrow band after reordering.
    band: Option<Arc<Band>>,
}

/// The band order of a pattern and where each stored entry of the pattern goes in the band.
#[derive(Debug)]
struct Band {
    order: BandOrder,
    /// Where each entry of the pattern (in its storage order) goes in the band storage.
    slots: Vec<usize>,
}

/// One numeric factorisation.
#[derive(Debug, Clone)]
pub struct SparseLuFactor {
    n: usize,
    numeric: Numeric,
    log_det: LogDet,
    growth: f64,
    /// A zero pivot stopped the factorisation: no solves.
    singular: bool,
}

/// The numeric factors of one of the two paths.
#[derive(Debug, Clone)]
enum Numeric {
    /// faer's simplicial LU, `P M Q = L U`.
    General {
        lu: SimplicialLu<usize, Complex64>,
        row_perm: Vec<usize>,
        row_perm_inv: Vec<usize>,
        col_perm: Vec<usize>,
        col_perm_inv: Vec<usize>,
    },
    /// The banded LU of the symmetrically permuted matrix (`sparse::banded`).
    Banded { lu: BandedLu, band: Arc<Band> },
}

/// Patterns whose band, after reverse Cuthill-McKee, has `kl (kl + ku + 1)` at most this take
/// the banded path: there a factorisation is a few hundred flops per column, several times
/// faster than the general sparse LU's symbolic work per column (measured on the torsional
/// chain, `kl = ku = 3`: docs/performance.md).
pub const BANDED_MAX_WORK_PER_COLUMN: usize = 256;

/// The sign of a permutation, from its cycles.
fn permutation_sign(p: &[usize]) -> f64 {
    let mut seen = vec![false; p.len()];
    let mut sign = 1.0;
    for start in 0..p.len() {
        if seen[start] {
            continue;
        }
        let mut len = 0usize;
        let mut j = start;
        while !seen[j] {
            seen[j] = true;
            j = p[j];
            len += 1;
        }
        if len.is_multiple_of(2) {
            sign = -sign;
        }
    }
    sign
}

impl SparseLuSymbolic {
    /// The column order for matrices with the pattern of `pattern` (square, rows sorted within
    /// each column, as [`SparseMatrix`] keeps them).
    ///
    /// # Errors
    /// [`SpectralError::SparseLu`] when the ordering fails (out of memory).
    pub fn new(pattern: &SparseMatrix) -> Result<Self, SpectralError> {
        Self::with_band_limit(pattern, Some(BANDED_MAX_WORK_PER_COLUMN))
    }

    /// As [`Self::new`], with the general sparse LU whatever the band (to compare the paths).
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn general(pattern: &SparseMatrix) -> Result<Self, SpectralError> {
        Self::with_band_limit(pattern, None)
    }

    /// The banded path when its work per column is at most `limit` (never for `None`);
    /// otherwise the general path with its column order.
    fn with_band_limit(
        pattern: &SparseMatrix,
        limit: Option<usize>,
    ) -> Result<Self, SpectralError> {
        let n = pattern.rows();
        let col_ptr = pattern.col_ptr().to_vec();
        let row_idx = pattern.row_idx().to_vec();
        let band = limit.and_then(|limit| {
            let order = BandOrder::reverse_cuthill_mckee(n, &col_ptr, &row_idx);
            (order.kl * (order.kl + order.ku + 1) <= limit).then(|| {
                let mut slots = Vec::with_capacity(row_idx.len());
                for j in 0..n {
                    for &i in &row_idx[col_ptr[j]..col_ptr[j + 1]] {
                        slots.push(BandedLu::slot(
                            order.kl,
                            order.ku,
                            order.inverse[i],
                            order.inverse[j],
                        ));
                    }
                }
                Arc::new(Band { order, slots })
            })
        });
        // The banded path needs no column order.
        let ordered = if band.is_some() { 0 } else { n };
        let mut col_perm = vec![0usize; ordered];
        let mut col_perm_inv = vec![0usize; ordered];
        if band.is_none() {
            let sym = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
            let mut mem = MemBuffer::try_new(colamd::order_scratch::<usize>(n, n, row_idx.len()))
                .map_err(|e| SpectralError::SparseLu {
                what: "M(s)".into(),
                reason: format!("workspace of the column ordering: {e:?}"),
            })?;
            colamd::order(
                &mut col_perm,
                &mut col_perm_inv,
                sym,
                colamd::Control::default(),
                MemStack::new(&mut mem),
            )
            .map_err(|e| SpectralError::SparseLu {
                what: "M(s)".into(),
                reason: format!("column ordering: {e:?}"),
            })?;
        }
        let col_perm_sign = permutation_sign(&col_perm);
        Ok(Self {
            n,
            col_ptr,
            row_idx,
            col_perm,
            col_perm_inv,
            col_perm_sign,
            band,
        })
    }

    /// True when matrices on this pattern are factorised by the banded LU.
    pub fn is_banded(&self) -> bool {
        self.band.is_some()
    }

    /// The band's sub- and super-diagonals after reordering (reverse Cuthill-McKee).
    pub fn bandwidths(&self) -> Option<(usize, usize)> {
        self.band.as_ref().map(|b| (b.order.kl, b.order.ku))
    }

    /// The banded factorisation (module docs of `sparse::banded`).
    fn factor_banded(&self, band: &Arc<Band>, values: &[Complex64]) -> SparseLuFactor {
        let n = self.n;
        let mut lu = BandedLu::zeros(n, band.order.kl, band.order.ku);
        lu.scatter(&band.slots, values);
        let max_m = values
            .iter()
            .map(|v| v.norm_sqr())
            .fold(0.0, f64::max)
            .sqrt();
        let singular = lu.factor().is_some();
        let log_det = if singular {
            LogDet::ZERO
        } else {
            let mut product = LogProduct::new(lu.pivot_sign());
            for j in 0..n {
                product.push(lu.u_diagonal(j));
            }
            let (ln_abs, phase) = product.finish();
            LogDet { ln_abs, phase }
        };
        let growth = if singular || max_m == 0.0 {
            1.0
        } else {
            (lu.max_u() / max_m).max(1.0)
        };
        SparseLuFactor {
            n,
            numeric: Numeric::Banded {
                lu,
                band: Arc::clone(band),
            },
            log_det,
            growth,
            singular,
        }
    }

    /// Entries of the pattern.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Factorises the matrix with `values` on the pattern (in its storage order).
    ///
    /// A pivot that is exactly zero gives a factor with `det M = 0` ([`LogDet::is_zero`]) that
    /// cannot solve.
    ///
    /// # Errors
    /// [`SpectralError::SparseLu`] on a failure other than a zero pivot (out of memory).
    pub fn factor(&self, values: &[Complex64]) -> Result<SparseLuFactor, SpectralError> {
        let n = self.n;
        assert_eq!(values.len(), self.row_idx.len(), "values on the pattern");
        if let Some(band) = &self.band {
            return Ok(self.factor_banded(band, values));
        }
        let mut lu = SimplicialLu::<usize, Complex64>::new();
        let mut row_perm = vec![0usize; n];
        let mut row_perm_inv = vec![0usize; n];
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx);
        let a = SparseColMatRef::new(sym, values);
        let col_perm = PermRef::new_checked(&self.col_perm, &self.col_perm_inv, n);
        let mut mem = MemBuffer::try_new(simplicial::factorize_simplicial_numeric_lu_scratch::<
            usize,
            Complex64,
        >(n, n))
        .map_err(|e| SpectralError::SparseLu {
            what: "M(s)".into(),
            reason: format!("workspace: {e:?}"),
        })?;
        let result = simplicial::factorize_simplicial_numeric_lu(
            &mut row_perm,
            &mut row_perm_inv,
            &mut lu,
            a,
            col_perm,
            MemStack::new(&mut mem),
        );
        let max_m = values.iter().map(|z| modulus(*z)).fold(0.0, f64::max);
        let singular = match result {
            Ok(()) => false,
            Err(faer::sparse::linalg::LuError::SymbolicSingular { .. }) => true,
            Err(e) => {
                return Err(SpectralError::SparseLu {
                    what: "M(s)".into(),
                    reason: format!("{e:?}"),
                })
            }
        };
        let (log_det, growth) = if singular {
            (LogDet::ZERO, 1.0)
        } else {
            let u = lu.u_factor_unsorted();
            let l = lu.l_factor_unsorted();
            let mut product = LogProduct::new(permutation_sign(&row_perm) * self.col_perm_sign);
            let mut max_u: f64 = 0.0;
            let mut zero = false;
            for j in 0..n {
                let mut diag = Complex64::new(0.0, 0.0);
                for (&i, &v) in u.row_idx_of_col_raw(j).iter().zip(u.val_of_col(j)) {
                    max_u = max_u.max(v.norm_sqr());
                    if i == j {
                        diag = v;
                    }
                }
                // L is unit lower triangular; a stored diagonal is 1 but is multiplied in to be
                // safe with any storage convention.
                for (&i, &v) in l.row_idx_of_col_raw(j).iter().zip(l.val_of_col(j)) {
                    if i == j && v != Complex64::new(1.0, 0.0) {
                        diag *= v;
                    }
                }
                if diag == Complex64::new(0.0, 0.0) {
                    zero = true;
                    break;
                }
                product.push(diag);
            }
            let max_u = max_u.sqrt();
            let (ln_abs, phase) = product.finish();
            if zero {
                (LogDet::ZERO, 1.0)
            } else {
                let growth = if max_m > 0.0 {
                    (max_u / max_m).max(1.0)
                } else {
                    1.0
                };
                (LogDet { ln_abs, phase }, growth)
            }
        };
        Ok(SparseLuFactor {
            n,
            numeric: Numeric::General {
                lu,
                row_perm,
                row_perm_inv,
                col_perm: self.col_perm.clone(),
                col_perm_inv: self.col_perm_inv.clone(),
            },
            singular: singular || log_det.is_zero(),
            log_det,
            growth,
        })
    }
}

impl SparseLuFactor {
    /// `ln |det M|` and its phase.
    pub fn log_det(&self) -> LogDet {
        self.log_det
    }

    /// The observed growth factor `max |U| / max |M|` (at least 1).
    pub fn growth(&self) -> f64 {
        self.growth
    }

    /// True when a pivot was exactly zero: [`Self::solve_in_place`] would divide by zero.
    pub fn is_singular(&self) -> bool {
        self.singular
    }

    /// The largest number of stored entries in a column of `L` or of `U`: a bound on the number
    /// of products summed in any entry of `L U`, which replaces `n` in the backward error
    /// bound `|E| <= gamma_w |L| |U|` of a sparse factorisation (Higham 2002, sec. 9.3).
    pub fn max_column_count(&self) -> usize {
        let lu = match &self.numeric {
            Numeric::General { lu, .. } => lu,
            Numeric::Banded { band, .. } => return band.order.kl + band.order.ku + 1,
        };
        let l = lu.l_factor_unsorted();
        let u = lu.u_factor_unsorted();
        (0..self.n)
            .map(|j| {
                l.row_idx_of_col_raw(j)
                    .len()
                    .max(u.row_idx_of_col_raw(j).len())
            })
            .max()
            .unwrap_or(1)
    }

    /// Stored entries of `L` and `U`.
    pub fn nnz(&self) -> usize {
        match &self.numeric {
            Numeric::General { lu, .. } => {
                lu.l_factor_unsorted().compute_nnz() + lu.u_factor_unsorted().compute_nnz()
            }
            Numeric::Banded { band, .. } => self.n * (2 * band.order.kl + band.order.ku + 1),
        }
    }

    fn solve(&self, rhs: &mut [Complex64], transpose: bool) -> bool {
        if self.singular {
            return false;
        }
        let n = self.n;
        let (lu, row_perm, row_perm_inv, col_perm, col_perm_inv) = match &self.numeric {
            Numeric::General {
                lu,
                row_perm,
                row_perm_inv,
                col_perm,
                col_perm_inv,
            } => (lu, row_perm, row_perm_inv, col_perm, col_perm_inv),
            Numeric::Banded { lu, band } => {
                // (P M P^T) (P x) = P b.
                let perm = &band.order.perm;
                let mut y: Vec<Complex64> = perm.iter().map(|&old| rhs[old]).collect();
                if transpose {
                    lu.solve_transpose(&mut y);
                } else {
                    lu.solve(&mut y);
                }
                for (new, &old) in perm.iter().enumerate() {
                    rhs[old] = y[new];
                }
                return rhs.iter().all(|z| z.is_finite());
            }
        };
        let row_perm = PermRef::new_checked(row_perm, row_perm_inv, n);
        let col_perm = PermRef::new_checked(col_perm, col_perm_inv, n);
        let scratch = simplicial::solve_in_place_scratch::<usize, Complex64>(n, 1, Par::Seq);
        let Ok(mut mem) = MemBuffer::try_new(scratch) else {
            return false;
        };
        let x = MatMut::from_column_major_slice_mut(rhs, n, 1);
        if transpose {
            lu.solve_transpose_in_place_with_conj(
                row_perm,
                col_perm,
                Conj::No,
                x,
                Par::Seq,
                MemStack::new(&mut mem),
            );
        } else {
            lu.solve_in_place_with_conj(
                row_perm,
                col_perm,
                Conj::No,
                x,
                Par::Seq,
                MemStack::new(&mut mem),
            );
        }
        rhs.iter().all(|z| z.is_finite())
    }

    /// Solves `M x = b` in place; false (and `rhs` unspecified) when `M` is singular to working
    /// precision.
    pub fn solve_in_place(&self, rhs: &mut [Complex64]) -> bool {
        self.solve(rhs, false)
    }

    /// Solves `M x = a` and `M y = b` in place, in one pass over banded factors; false as
    /// [`Self::solve_in_place`] when either solution is not finite.
    pub fn solve_two_in_place(&self, a: &mut [Complex64], b: &mut [Complex64]) -> bool {
        if self.singular {
            return false;
        }
        let Numeric::Banded { lu, band } = &self.numeric else {
            return self.solve(a, false) && self.solve(b, false);
        };
        // (P M P^T) (P x) = P b, both right-hand sides interleaved.
        let perm = &band.order.perm;
        let mut y: Vec<Complex64> = perm.iter().flat_map(|&old| [a[old], b[old]]).collect();
        lu.solve_two(&mut y);
        for (new, &old) in perm.iter().enumerate() {
            a[old] = y[2 * new];
            b[old] = y[2 * new + 1];
        }
        a.iter().chain(b.iter()).all(|z| z.is_finite())
    }

    /// Solves `M^T x = b` (transpose, not conjugate) in place; false as [`Self::solve_in_place`].
    pub fn solve_transpose_in_place(&self, rhs: &mut [Complex64]) -> bool {
        self.solve(rhs, true)
    }

    /// An estimate (a lower bound, exact or within a small factor in practice) of
    /// `||M^{-1}||_1` (module docs); `+inf` when `M` is singular.
    pub fn inverse_norm_1_estimate(&self) -> f64 {
        self.inverse_norm_1_estimate_with(5)
    }

    /// As [`Self::inverse_norm_1_estimate`] with at most `iterations` Hager steps (each two
    /// solves; one step and Higham's extra vector give a lower bound within a small factor for
    /// most matrices, at a third of the cost).
    pub fn inverse_norm_1_estimate_with(&self, iterations: usize) -> f64 {
        if self.singular {
            return f64::INFINITY;
        }
        let n = self.n;
        let mut x = vec![Complex64::new(1.0 / n as f64, 0.0); n];
        // Higham's extra test vector with alternating, growing entries guards against the
        // (rare) matrices on which the iteration stalls at a poor estimate; it is solved with
        // the first iterate.
        let mut alt: Vec<Complex64> = (0..n)
            .map(|i| {
                let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                Complex64::new(sign * (1.0 + i as f64 / (n.max(2) - 1) as f64), 0.0)
            })
            .collect();
        let alt_solved = self.solve_two_in_place(&mut x, &mut alt);
        if !x.iter().all(|z| z.is_finite()) {
            return f64::INFINITY;
        }
        let mut estimate = 0.0;
        let mut last_j = usize::MAX;
        for iteration in 0..iterations.max(1) {
            if iteration > 0 && !self.solve_in_place(&mut x) {
                return f64::INFINITY;
            }
            let norm: f64 = x.iter().map(|z| modulus(*z)).sum();
            if norm <= estimate {
                break;
            }
            estimate = norm;
            // xi = sign(x); z = M^{-T} xi... for complex matrices the "sign" is x / |x| and the
            // adjoint is needed: M^{-H} xi = conj(M^{-T} conj(xi)).
            let mut z: Vec<Complex64> = x
                .iter()
                .map(|v| {
                    let r = modulus(*v);
                    if r > 0.0 {
                        (v / r).conj()
                    } else {
                        Complex64::new(1.0, 0.0)
                    }
                })
                .collect();
            if !self.solve_transpose_in_place(&mut z) {
                return f64::INFINITY;
            }
            let (j, zmax) = z
                .iter()
                .map(|v| modulus(*v))
                .enumerate()
                .fold((0, 0.0), |acc, (i, v)| if v > acc.1 { (i, v) } else { acc });
            let re_zx: f64 = z
                .iter()
                .zip(&x)
                .map(|(a, b)| (a.conj() * b).re)
                .sum::<f64>()
                .abs();
            if zmax <= re_zx || j == last_j {
                break;
            }
            last_j = j;
            x.iter_mut().for_each(|v| *v = Complex64::new(0.0, 0.0));
            x[j] = Complex64::new(1.0, 0.0);
        }
        if alt_solved {
            let alt_norm = 2.0 * alt.iter().map(|z| modulus(*z)).sum::<f64>() / (3.0 * n as f64);
            estimate = estimate.max(alt_norm);
        }
        estimate
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// A small deterministic generator (splitmix64).
    fn rng(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn random_pattern(n: usize, seed: &mut u64) -> (SparseMatrix, Vec<Complex64>) {
        let mut t: Vec<(usize, usize, f64)> = (0..n).map(|i| (i, i, 1.0)).collect();
        for _ in 0..3 * n {
            let i = (rng(seed) * n as f64) as usize;
            let j = (rng(seed) * n as f64) as usize;
            t.push((i.min(n - 1), j.min(n - 1), 1.0));
        }
        let p = SparseMatrix::from_triplets("p", n, n, &t).unwrap();
        let v = (0..p.nnz())
            .map(|_| Complex64::new(rng(seed) - 0.5, rng(seed) - 0.5))
            .collect();
        (p, v)
    }

    fn dense(p: &SparseMatrix, v: &[Complex64]) -> DMatrix<Complex64> {
        let n = p.rows();
        let mut m = DMatrix::from_element(n, n, Complex64::new(0.0, 0.0));
        for ((i, j, _), z) in p.triplets().zip(v) {
            m[(i, j)] = *z;
        }
        m
    }

    /// The log-determinant, the solves and the norm estimate against nalgebra's dense LU, an
    /// independent computation.
    #[test]
    fn matches_dense_lu() {
        let mut seed = 7u64;
        for n in [1usize, 2, 5, 17, 40] {
            let (p, v) = random_pattern(n, &mut seed);
            let sym = SparseLuSymbolic::new(&p).unwrap();
            let f = sym.factor(&v).unwrap();
            let m = dense(&p, &v);
            let det = m.clone().lu().determinant();
            let ld = f.log_det();
            assert!((ld.ln_abs - det.norm().ln()).abs() < 1e-10, "n = {n}");
            assert!((ld.phase - det / det.norm()).norm() < 1e-10, "n = {n}");
            let b: Vec<Complex64> = (0..n).map(|i| Complex64::new(i as f64, 1.0)).collect();
            let mut x = b.clone();
            assert!(f.solve_in_place(&mut x));
            let r = &m * nalgebra::DVector::from_vec(x) - nalgebra::DVector::from_vec(b.clone());
            assert!(r.norm() < 1e-10 * (1.0 + b.iter().map(|z| z.norm()).sum::<f64>()));
            let mut y = b.clone();
            assert!(f.solve_transpose_in_place(&mut y));
            let r = m.transpose() * nalgebra::DVector::from_vec(y) - nalgebra::DVector::from_vec(b);
            assert!(r.norm() < 1e-9);
            let inv = m.try_inverse().unwrap();
            let exact = (0..n)
                .map(|j| inv.column(j).iter().map(|z| z.norm()).sum::<f64>())
                .fold(0.0, f64::max);
            let est = f.inverse_norm_1_estimate();
            assert!(
                est <= exact * (1.0 + 1e-10) && est >= exact / 10.0,
                "n = {n}: {est} vs {exact}"
            );
        }
    }

    /// A determinant far outside the range of `f64` is carried in logarithms.
    #[test]
    fn log_det_does_not_overflow() {
        let n = 3000;
        let p = SparseMatrix::identity(n);
        let v = vec![Complex64::new(0.0, 1e3); n];
        let f = SparseLuSymbolic::new(&p).unwrap().factor(&v).unwrap();
        let ld = f.log_det();
        assert!((ld.ln_abs - n as f64 * 1e3f64.ln()).abs() < 1e-8 * ld.ln_abs);
        // i^3000 = 1.
        assert!((ld.phase - Complex64::new(1.0, 0.0)).norm() < 1e-9);
        let mut z = vec![Complex64::new(0.0, 0.0); n];
        let zero = SparseLuSymbolic::new(&p).unwrap().factor(&z).unwrap();
        assert!(zero.log_det().is_zero() && zero.is_singular());
        assert!(!zero.solve_in_place(&mut z));
    }

    /// A scrambled banded pattern takes the banded path; its log-determinant, solves and norm
    /// estimate equal those of the general sparse LU and of nalgebra's dense LU.
    #[test]
    fn banded_path_matches_general_and_dense() {
        let mut seed = 11u64;
        for n in [3usize, 12, 60] {
            // A pentadiagonal pattern under a scrambling of the states.
            let scramble: Vec<usize> = (0..n).map(|i| (i * 7 + 3) % n).collect();
            let scramble = if n % 7 == 0 {
                (0..n).collect()
            } else {
                scramble
            };
            let mut t = Vec::new();
            for i in 0..n {
                for j in i.saturating_sub(2)..(i + 3).min(n) {
                    t.push((scramble[i], scramble[j], 1.0));
                }
            }
            let p = SparseMatrix::from_triplets("p", n, n, &t).unwrap();
            let v: Vec<Complex64> = (0..p.nnz())
                .map(|_| Complex64::new(rng(&mut seed) - 0.5, rng(&mut seed) - 0.5))
                .collect();
            let banded = SparseLuSymbolic::new(&p).unwrap();
            assert!(banded.is_banded(), "n = {n}");
            let (kl, ku) = banded.bandwidths().unwrap();
            assert!(kl <= 4 && ku <= 4, "n = {n}: band {kl}, {ku}");
            let general = SparseLuSymbolic::general(&p).unwrap();
            assert!(!general.is_banded());
            let fb = banded.factor(&v).unwrap();
            let fg = general.factor(&v).unwrap();
            let m = dense(&p, &v);
            let det = m.clone().lu().determinant();
            for f in [&fb, &fg] {
                let ld = f.log_det();
                assert!((ld.ln_abs - det.norm().ln()).abs() < 1e-10, "n = {n}");
                assert!((ld.phase - det / det.norm()).norm() < 1e-10, "n = {n}");
            }
            let b: Vec<Complex64> = (0..n).map(|i| Complex64::new(1.0, i as f64)).collect();
            for transpose in [false, true] {
                let mut x = b.clone();
                let mut y = b.clone();
                if transpose {
                    assert!(fb.solve_transpose_in_place(&mut x));
                    assert!(fg.solve_transpose_in_place(&mut y));
                } else {
                    assert!(fb.solve_in_place(&mut x));
                    assert!(fg.solve_in_place(&mut y));
                }
                let a = if transpose { m.transpose() } else { m.clone() };
                let r = a * nalgebra::DVector::from_vec(x) - nalgebra::DVector::from_vec(b.clone());
                assert!(
                    r.norm() < 1e-9 * (1.0 + n as f64),
                    "n = {n}, transpose {transpose}"
                );
            }
            // Two right-hand sides at once (one pass on the banded path): the single solves.
            let c: Vec<Complex64> = (0..n).map(|i| Complex64::new(i as f64, -2.0)).collect();
            for f in [&fb, &fg] {
                let (mut x, mut y) = (b.clone(), c.clone());
                assert!(f.solve_two_in_place(&mut x, &mut y));
                let (mut x1, mut y1) = (b.clone(), c.clone());
                assert!(f.solve_in_place(&mut x1) && f.solve_in_place(&mut y1));
                for (u, v) in x.iter().chain(&y).zip(x1.iter().chain(&y1)) {
                    assert!((u - v).norm() <= 1e-13 * (1.0 + v.norm()), "n = {n}");
                }
            }
            let (eb, eg) = (fb.inverse_norm_1_estimate(), fg.inverse_norm_1_estimate());
            assert!((eb - eg).abs() <= 1e-8 * eg, "n = {n}: {eb} vs {eg}");
            // Against the exact ||M^{-1}||_1: a lower bound, within a small factor.
            let inverse = m.clone().try_inverse().unwrap();
            let exact = (0..n)
                .map(|j| inverse.column(j).iter().map(|z| z.norm()).sum::<f64>())
                .fold(0.0, f64::max);
            for e in [eb, fb.inverse_norm_1_estimate_with(1)] {
                assert!(
                    e <= exact * (1.0 + 1e-10) && e >= exact / 10.0,
                    "n = {n}: {e} vs {exact}"
                );
            }
            assert!(fb.max_column_count() <= kl + ku + 1);
        }
        // A zero matrix on a banded pattern is singular on the banded path too.
        let p = SparseMatrix::identity(50);
        let f = SparseLuSymbolic::new(&p)
            .unwrap()
            .factor(&vec![Complex64::new(0.0, 0.0); 50])
            .unwrap();
        assert!(f.is_singular() && f.log_det().is_zero());
    }
}
