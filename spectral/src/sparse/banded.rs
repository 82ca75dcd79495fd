//! Banded LU with partial pivoting, after a bandwidth-reducing order: the fast path of the
//! sparse factorisation for chains, lattices of oscillators and semi-discretised 1-D problems.
//!
//! A symmetric permutation `P M P^T` (reverse Cuthill-McKee on the symmetrised pattern, George
//! & Liu, *Computer Solution of Large Sparse Positive Definite Systems*, Prentice-Hall 1981,
//! sec. 4.3, started from a pseudo-peripheral node) brings many structural matrices to a band
//! with `kl` sub- and `ku` super-diagonals. Gaussian elimination with partial pivoting keeps
//! `L` within `kl` sub-diagonals and `U` within `kl + ku` super-diagonals (Golub & Van Loan,
//! *Matrix Computations*, 4th ed., 2013, sec. 4.3.5; LAPACK's `xGBTF2`), so a factorisation
//! costs `O(n kl (kl + ku))` flops with no indexing overhead, against the symbolic work per
//! column of a general left-looking sparse LU. The symmetric permutation leaves `det M`
//! unchanged; the row interchanges give its sign.
//!
//! The error model is that of any LU with partial pivoting (Higham 2002, thm. 9.3): the
//! factors are exact for `M + E`, `|E| <= gamma_w |L| |U|`, with `w = kl + ku + 1` the most
//! products summed in an entry of `L U`.

use num_complex::Complex64;

use super::SparseMatrix;

/// The band of a sparse matrix: every stored entry `(i, j)` has `i - j <= lower` and
/// `j - i <= upper`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bandwidths {
    /// Sub-diagonals: the largest `i - j` over the stored entries (0 if none is below the
    /// diagonal).
    pub lower: usize,
    /// Super-diagonals: the largest `j - i` over the stored entries (0 if none is above).
    pub upper: usize,
}

impl SparseMatrix {
    /// The band of the stored entries in the order given (an `O(nnz)` pass).
    pub fn bandwidths(&self) -> Bandwidths {
        let (mut lower, mut upper) = (0usize, 0usize);
        for (i, j, _) in self.triplets() {
            if i > j {
                lower = lower.max(i - j);
            } else {
                upper = upper.max(j - i);
            }
        }
        Bandwidths { lower, upper }
    }

    /// The band after the symmetric reordering `P A P^T` by reverse Cuthill-McKee on the
    /// symmetrised pattern, the order the banded LU of `M(s)` uses (module docs of
    /// `sparse::banded`): `O(nnz log nnz)` work and `O(n + nnz)` memory, no dense array.
    ///
    /// # Panics
    /// If the matrix is not square.
    pub fn reordered_bandwidths(&self) -> Bandwidths {
        assert_eq!(
            self.rows(),
            self.cols(),
            "a symmetric reordering needs a square matrix"
        );
        let order = BandOrder::reverse_cuthill_mckee(self.rows(), self.col_ptr(), self.row_idx());
        Bandwidths {
            lower: order.kl,
            upper: order.ku,
        }
    }
}

/// Order of the states that makes the pattern banded, and the band's widths.
#[derive(Debug, Clone)]
pub(crate) struct BandOrder {
    /// `perm[new] = old`.
    pub perm: Vec<usize>,
    /// `inverse[old] = new`.
    pub inverse: Vec<usize>,
    /// Sub-diagonals of the permuted pattern.
    pub kl: usize,
    /// Super-diagonals of the permuted pattern.
    pub ku: usize,
}

impl BandOrder {
    /// Reverse Cuthill-McKee on the pattern `(row_idx, col_ptr)` (CSC, square `n`), symmetrised.
    pub fn reverse_cuthill_mckee(n: usize, col_ptr: &[usize], row_idx: &[usize]) -> Self {
        // Adjacency of the symmetrised pattern, without the diagonal.
        let mut degree = vec![0usize; n];
        for j in 0..n {
            for &i in &row_idx[col_ptr[j]..col_ptr[j + 1]] {
                if i != j {
                    degree[i] += 1;
                    degree[j] += 1;
                }
            }
        }
        let mut start = vec![0usize; n + 1];
        for v in 0..n {
            start[v + 1] = start[v] + degree[v];
        }
        let mut fill = start.clone();
        let mut adjacent = vec![0usize; start[n]];
        for j in 0..n {
            for &i in &row_idx[col_ptr[j]..col_ptr[j + 1]] {
                if i != j {
                    adjacent[fill[i]] = j;
                    fill[i] += 1;
                    adjacent[fill[j]] = i;
                    fill[j] += 1;
                }
            }
        }
        // Sort each adjacency list by degree (Cuthill-McKee visits low degrees first); a
        // duplicate edge (i, j) and (j, i) only repeats a neighbour, which the visit skips.
        for v in 0..n {
            adjacent[start[v]..start[v + 1]].sort_unstable_by_key(|&w| (degree[w], w));
        }
        let neighbours = |v: usize| &adjacent[start[v]..start[v + 1]];

        let mut order = Vec::with_capacity(n);
        let mut visited = vec![false; n];
        let mut level = vec![usize::MAX; n];
        // Breadth-first levels from `root` within its component: (the nodes, the last level).
        let bfs = |root: usize, level: &mut Vec<usize>| -> (Vec<usize>, usize) {
            let mut queue = vec![root];
            level[root] = 0;
            let mut head = 0;
            while head < queue.len() {
                let v = queue[head];
                head += 1;
                for &w in neighbours(v) {
                    if level[w] == usize::MAX {
                        level[w] = level[v] + 1;
                        queue.push(w);
                    }
                }
            }
            let depth = queue.last().map_or(0, |&v| level[v]);
            (queue, depth)
        };
        let mut by_degree: Vec<usize> = (0..n).collect();
        by_degree.sort_unstable_by_key(|&v| (degree[v], v));
        for &seed in &by_degree {
            if visited[seed] {
                continue;
            }
            // Pseudo-peripheral root: move to a node of least degree in the last level while the
            // depth grows (George & Liu's algorithm, a few sweeps in practice).
            let mut root = seed;
            let (mut nodes, mut depth) = bfs(root, &mut level);
            for _ in 0..8 {
                let last = nodes
                    .iter()
                    .copied()
                    .filter(|&v| level[v] == depth)
                    .min_by_key(|&v| (degree[v], v))
                    .expect("the last level is not empty");
                for &v in &nodes {
                    level[v] = usize::MAX;
                }
                let (next_nodes, next_depth) = bfs(last, &mut level);
                if next_depth <= depth {
                    for &v in &next_nodes {
                        level[v] = usize::MAX;
                    }
                    let again = bfs(root, &mut level);
                    nodes = again.0;
                    break;
                }
                root = last;
                nodes = next_nodes;
                depth = next_depth;
            }
            for &v in &nodes {
                level[v] = usize::MAX;
            }
            // Cuthill-McKee from the root.
            let first = order.len();
            order.push(root);
            visited[root] = true;
            let mut head = first;
            while head < order.len() {
                let v = order[head];
                head += 1;
                for &w in neighbours(v) {
                    if !visited[w] {
                        visited[w] = true;
                        order.push(w);
                    }
                }
            }
        }
        order.reverse();
        let mut inverse = vec![0usize; n];
        for (new, &old) in order.iter().enumerate() {
            inverse[old] = new;
        }
        let (mut kl, mut ku) = (0usize, 0usize);
        for j in 0..n {
            for &i in &row_idx[col_ptr[j]..col_ptr[j + 1]] {
                let (pi, pj) = (inverse[i], inverse[j]);
                if pi > pj {
                    kl = kl.max(pi - pj);
                } else {
                    ku = ku.max(pj - pi);
                }
            }
        }
        Self {
            perm: order,
            inverse,
            kl,
            ku,
        }
    }
}

/// A banded LU factorisation `P_r (P M P^T) = L U` (module docs), in LAPACK's band storage:
/// entry `(i, j)` of the permuted matrix at `ab[j * ld + kv + i - j]`, `kv = kl + ku`,
/// `ld = 2 kl + ku + 1`, `L`'s multipliers below the diagonal of each column.
#[derive(Debug, Clone)]
pub(crate) struct BandedLu {
    n: usize,
    kl: usize,
    ku: usize,
    ab: Vec<Complex64>,
    /// Row interchanged with row `j` at step `j`.
    pivots: Vec<usize>,
    /// `1 / u_jj` (the solves multiply instead of dividing).
    inverse_pivots: Vec<Complex64>,
}

impl BandedLu {
    /// Storage of the band, zeroed, for an `n x n` matrix with `kl`, `ku` diagonals.
    pub fn zeros(n: usize, kl: usize, ku: usize) -> Self {
        Self {
            n,
            kl,
            ku,
            ab: vec![Complex64::new(0.0, 0.0); n * (2 * kl + ku + 1)],
            pivots: vec![0; n],
            inverse_pivots: vec![Complex64::new(0.0, 0.0); n],
        }
    }

    fn ld(&self) -> usize {
        2 * self.kl + self.ku + 1
    }

    fn index(&self, i: usize, j: usize) -> usize {
        j * self.ld() + self.kl + self.ku + i - j
    }

    /// Where entry `(i, j)` of the (permuted) matrix, which must lie in the band, is stored
    /// for `kl`, `ku` diagonals.
    pub fn slot(kl: usize, ku: usize, i: usize, j: usize) -> usize {
        debug_assert!(i <= j + kl && j <= i + ku);
        j * (2 * kl + ku + 1) + kl + ku + i - j
    }

    /// Adds `v` to entry `(i, j)` of the (permuted) matrix, which must lie in the band.
    #[cfg(test)]
    pub fn add(&mut self, i: usize, j: usize, v: Complex64) {
        let k = Self::slot(self.kl, self.ku, i, j);
        self.ab[k] += v;
    }

    /// Adds `values[k]` to the entry stored at `slots[k]` ([`Self::slot`]), for every `k`.
    pub fn scatter(&mut self, slots: &[usize], values: &[Complex64]) {
        for (&k, v) in slots.iter().zip(values) {
            self.ab[k] += v;
        }
    }

    /// Factorises in place; the index of the first exactly zero pivot, if any (the
    /// factorisation then stops: the matrix is singular to working precision).
    pub fn factor(&mut self) -> Option<usize> {
        // The same elimination with the multipliers in a fixed-size array for the narrow
        // bands of chains (the compiler unrolls the row operations); any width otherwise.
        match self.kl {
            1 => self.factor_with::<1>(),
            2 => self.factor_with::<2>(),
            3 => self.factor_with::<3>(),
            4 => self.factor_with::<4>(),
            _ => self.factor_general(),
        }
    }

    /// [`Self::factor`] for `kl == KL`: columns with `KL` entries below the diagonal take the
    /// unrolled path, the last `KL` columns the general one.
    fn factor_with<const KL: usize>(&mut self) -> Option<usize> {
        let (n, ku) = (self.n, self.ku);
        debug_assert_eq!(self.kl, KL);
        let kv = KL + ku;
        let ld = self.ld();
        let at = |i: usize, c: usize| c * (ld - 1) + kv + i;
        let mut ju = 0usize;
        let full = n.saturating_sub(KL);
        for j in 0..full {
            let Some((col, inv)) = self.pivot_column(j, KL, &mut ju) else {
                return Some(j);
            };
            let ab = &mut self.ab;
            let mut multipliers = [Complex64::new(0.0, 0.0); KL];
            {
                let column: &mut [Complex64; KL] =
                    (&mut ab[col + 1..col + 1 + KL]).try_into().ok()?;
                for (l, a) in multipliers.iter_mut().zip(column.iter_mut()) {
                    *a *= inv;
                    *l = *a;
                }
            }
            for c in (j + 1)..=ju {
                let row_j = at(j, c);
                let u = ab[row_j];
                let below: &mut [Complex64; KL] =
                    (&mut ab[row_j + 1..row_j + 1 + KL]).try_into().ok()?;
                for (a, l) in below.iter_mut().zip(&multipliers) {
                    *a -= l * u;
                }
            }
        }
        self.factor_from(full, ju)
    }

    /// Step `j`'s pivot: the largest of the `km + 1` entries on and below the diagonal of column
    /// `j`, its row swapped with row `j` over the columns `j..=ju` (`ju` grown to the last
    /// column the row operations touch); `None` when it is exactly zero, else the diagonal's
    /// storage index and `1 / u_jj`.
    fn pivot_column(&mut self, j: usize, km: usize, ju: &mut usize) -> Option<(usize, Complex64)> {
        let (n, ku, kv, ld) = (self.n, self.ku, self.kl + self.ku, self.ld());
        let at = |i: usize, c: usize| c * (ld - 1) + kv + i;
        let ab = &mut self.ab;
        let col = at(j, j);
        let mut p = 0usize;
        let mut best = ab[col].norm_sqr();
        for (r, a) in ab[col + 1..=col + km].iter().enumerate() {
            let a = a.norm_sqr();
            if a > best {
                best = a;
                p = r + 1;
            }
        }
        self.pivots[j] = j + p;
        if ab[col + p] == Complex64::new(0.0, 0.0) {
            return None;
        }
        *ju = (*ju).max((j + ku + p).min(n - 1));
        if p != 0 {
            for c in j..=*ju {
                ab.swap(at(j, c), at(j + p, c));
            }
        }
        let inv = reciprocal(ab[col]);
        self.inverse_pivots[j] = inv;
        Some((col, inv))
    }

    /// [`Self::factor`] for any `kl`.
    fn factor_general(&mut self) -> Option<usize> {
        self.factor_from(0, 0)
    }

    /// The elimination from column `start` on, `ju` the last column touched so far.
    fn factor_from(&mut self, start: usize, ju: usize) -> Option<usize> {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        let kv = kl + ku;
        let ld = self.ld();
        // Entry (i, c) sits at c (ld - 1) + kv + i: along a row, columns are ld - 1 apart.
        let at = |i: usize, c: usize| c * (ld - 1) + kv + i;
        let mut multipliers = vec![Complex64::new(0.0, 0.0); kl];
        // Last column touched by the row operations so far.
        let mut ju = ju;
        for j in start..n {
            let km = kl.min(n - 1 - j);
            let Some((col, inv)) = self.pivot_column(j, km, &mut ju) else {
                return Some(j);
            };
            let ab = &mut self.ab;
            if km > 0 {
                for (r, l) in multipliers[..km].iter_mut().enumerate() {
                    ab[col + 1 + r] *= inv;
                    *l = ab[col + 1 + r];
                }
                for c in (j + 1)..=ju {
                    let row_j = at(j, c);
                    let u = ab[row_j];
                    if u == Complex64::new(0.0, 0.0) {
                        continue;
                    }
                    for (a, l) in ab[row_j + 1..row_j + 1 + km].iter_mut().zip(&multipliers) {
                        *a -= l * u;
                    }
                }
            }
        }
        None
    }

    /// `U`'s diagonal entry `j`.
    pub fn u_diagonal(&self, j: usize) -> Complex64 {
        self.ab[self.index(j, j)]
    }

    /// The sign of the row interchanges.
    pub fn pivot_sign(&self) -> f64 {
        let swaps = self
            .pivots
            .iter()
            .enumerate()
            .filter(|(j, &p)| p != *j)
            .count();
        if swaps % 2 == 0 {
            1.0
        } else {
            -1.0
        }
    }

    /// The largest modulus in `U`.
    pub fn max_u(&self) -> f64 {
        let kv = self.kl + self.ku;
        let ld = self.ld();
        let mut m: f64 = 0.0;
        for j in 0..self.n {
            let top = kv - j.min(kv);
            for z in &self.ab[j * ld + top..=j * ld + kv] {
                m = m.max(z.norm_sqr());
            }
        }
        if m.is_finite() {
            m.sqrt()
        } else {
            f64::INFINITY
        }
    }

    /// Solves `(P_r^{-1} L U) x = b` in place (the permuted system).
    pub fn solve(&self, b: &mut [Complex64]) {
        self.solve_interleaved::<1>(b);
    }

    /// Solves for two right-hand sides in one pass over the factors: `b[2 i + r]` is entry
    /// `i` of right-hand side `r`.
    pub fn solve_two(&self, b: &mut [Complex64]) {
        self.solve_interleaved::<2>(b);
    }

    /// Solves for `R` right-hand sides stored interleaved (`b[R i + r]`).
    fn solve_interleaved<const R: usize>(&self, b: &mut [Complex64]) {
        let (n, kl) = (self.n, self.kl);
        let kv = kl + self.ku;
        let ld = self.ld();
        let ab = &self.ab;
        for j in 0..n {
            let p = self.pivots[j];
            if p != j {
                for r in 0..R {
                    b.swap(R * p + r, R * j + r);
                }
            }
            let mut bj = [Complex64::new(0.0, 0.0); R];
            bj.copy_from_slice(&b[R * j..R * j + R]);
            let km = kl.min(n - 1 - j);
            let col = j * ld + kv;
            for (x, l) in b[R * (j + 1)..R * (j + 1 + km)]
                .chunks_exact_mut(R)
                .zip(&ab[col + 1..col + 1 + km])
            {
                for (xr, br) in x.iter_mut().zip(&bj) {
                    *xr -= l * br;
                }
            }
        }
        for j in (0..n).rev() {
            let inv = self.inverse_pivots[j];
            let mut bj = [Complex64::new(0.0, 0.0); R];
            for (o, x) in bj.iter_mut().zip(&mut b[R * j..R * j + R]) {
                *x *= inv;
                *o = *x;
            }
            let top = j.min(kv);
            // Column j of U above the diagonal: rows j - top..j at j ld + kv - top...
            let column = &ab[j * ld + kv - top..j * ld + kv];
            for (x, u) in b[R * (j - top)..R * j].chunks_exact_mut(R).zip(column) {
                for (xr, br) in x.iter_mut().zip(&bj) {
                    *xr -= u * br;
                }
            }
        }
    }

    /// Solves `(P_r^{-1} L U)^T x = b` in place (transpose, not conjugate).
    pub fn solve_transpose(&self, b: &mut [Complex64]) {
        let (n, kl) = (self.n, self.kl);
        let kv = kl + self.ku;
        let ld = self.ld();
        let ab = &self.ab;
        for j in 0..n {
            let top = j.min(kv);
            let column = &ab[j * ld + kv - top..j * ld + kv];
            let mut sum = b[j];
            for (x, u) in b[j - top..j].iter().zip(column) {
                sum -= u * x;
            }
            b[j] = sum * self.inverse_pivots[j];
        }
        for j in (0..n).rev() {
            let km = kl.min(n - 1 - j);
            let col = j * ld + kv;
            let mut sum = b[j];
            for (x, l) in b[j + 1..j + 1 + km].iter().zip(&ab[col + 1..col + 1 + km]) {
                sum -= l * x;
            }
            b[j] = sum;
            let p = self.pivots[j];
            if p != j {
                b.swap(p, j);
            }
        }
    }
}

/// `1 / z` by one real division where `|z|^2` is in range, by the complex division otherwise.
fn reciprocal(z: Complex64) -> Complex64 {
    let inv = z.conj() / z.norm_sqr();
    if inv.is_finite() && inv != Complex64::new(0.0, 0.0) {
        inv
    } else {
        Complex64::new(1.0, 0.0) / z
    }
}

/// `|z|` without `hypot`'s cost where `|z|^2` is a normal number (the common case), exact to
/// rounding; `hypot` otherwise (overflow, underflow, zero).
pub(crate) fn modulus(z: Complex64) -> f64 {
    let r = z.norm_sqr();
    if r.is_normal() {
        r.sqrt()
    } else {
        z.norm()
    }
}

/// `ln |prod_j d_j|` and the phase of the product, accumulated without overflow and with one
/// logarithm per `1e100` of range instead of one per factor.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LogProduct {
    ln_abs: f64,
    product: Complex64,
}

impl LogProduct {
    pub fn new(sign: f64) -> Self {
        Self {
            ln_abs: 0.0,
            product: Complex64::new(sign, 0.0),
        }
    }

    /// Multiplies by `d` (non-zero and finite).
    pub fn push(&mut self, d: Complex64) {
        // The range tests on squared moduli: no square root unless a rescaling is due.
        const RANGE_SQUARED: std::ops::RangeInclusive<f64> = 1e-200..=1e200;
        if RANGE_SQUARED.contains(&d.norm_sqr()) {
            // |product| and |d| both within 1e+-100: the product cannot overflow.
            self.product *= d;
        } else {
            let r = modulus(d);
            self.ln_abs += r.ln();
            self.product *= d / r;
        }
        if !RANGE_SQUARED.contains(&self.product.norm_sqr()) {
            let m = modulus(self.product);
            self.ln_abs += m.ln();
            self.product /= m;
        }
    }

    /// `(ln |prod|, prod / |prod|)`.
    pub fn finish(self) -> (f64, Complex64) {
        let m = modulus(self.product);
        (self.ln_abs + m.ln(), self.product / m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn rng(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    fn random_band(n: usize, kl: usize, ku: usize, seed: &mut u64) -> DMatrix<Complex64> {
        DMatrix::from_fn(n, n, |i, j| {
            if i <= j + kl && j <= i + ku {
                // Weak diagonal, so that pivoting happens.
                Complex64::new(rng(seed), rng(seed)) * if i == j { 0.1 } else { 1.0 }
            } else {
                Complex64::new(0.0, 0.0)
            }
        })
    }

    fn band_of(a: &DMatrix<Complex64>, kl: usize, ku: usize) -> BandedLu {
        let n = a.nrows();
        let mut b = BandedLu::zeros(n, kl, ku);
        for j in 0..n {
            for i in j.saturating_sub(ku)..(j + kl + 1).min(n) {
                b.add(i, j, a[(i, j)]);
            }
        }
        b
    }

    #[test]
    fn determinant_and_solves_match_dense_lu() {
        let mut seed = 7u64;
        // kl = 1..=4 take the unrolled path (`factor_with`), the others the general one; n <= kl
        // only the general tail.
        for &(n, kl, ku) in &[
            (1, 0, 0),
            (5, 1, 1),
            (30, 3, 2),
            (40, 0, 4),
            (25, 5, 0),
            (60, 2, 3),
            (50, 4, 4),
            (8, 4, 1),
            (3, 4, 4),
            (45, 6, 2),
        ] {
            let a = random_band(n, kl, ku, &mut seed);
            let mut f = band_of(&a, kl, ku);
            assert_eq!(f.factor(), None);
            let mut det = Complex64::new(f.pivot_sign(), 0.0);
            for j in 0..n {
                det *= f.u_diagonal(j);
            }
            let exact = a.clone().lu().determinant();
            assert!(
                (det - exact).norm() <= 1e-10 * exact.norm(),
                "{n} {kl} {ku}"
            );
            let b: Vec<Complex64> = (0..n).map(|i| Complex64::new(1.0, i as f64)).collect();
            // Backward error: residual relative to |A| |x| + |b| (a triangular band with a weak
            // diagonal is badly conditioned, so x itself may be large).
            let bv = nalgebra::DVector::from_vec(b.clone());
            for transpose in [false, true] {
                let mut x = b.clone();
                let m = if transpose {
                    f.solve_transpose(&mut x);
                    a.transpose()
                } else {
                    f.solve(&mut x);
                    a.clone()
                };
                let x = nalgebra::DVector::from_vec(x);
                let r = &m * &x - &bv;
                let size = m.norm() * x.norm() + bv.norm();
                assert!(
                    r.norm() <= 1e-12 * size,
                    "{n} {kl} {ku} transpose {transpose}"
                );
            }
        }
    }

    /// The unrolled elimination is the general one: same pivots, same factors.
    #[test]
    fn unrolled_path_equals_the_general_one() {
        let mut seed = 11u64;
        for &(n, kl, ku) in &[(40, 1, 2), (40, 2, 2), (70, 3, 3), (33, 4, 5)] {
            let a = random_band(n, kl, ku, &mut seed);
            let mut fast = band_of(&a, kl, ku);
            let mut general = band_of(&a, kl, ku);
            assert_eq!(fast.factor(), None);
            assert_eq!(general.factor_general(), None);
            assert_eq!(fast.pivots, general.pivots, "{n} {kl} {ku}");
            for (x, y) in fast.ab.iter().zip(&general.ab) {
                assert!((x - y).norm() <= 1e-14 * (1.0 + y.norm()), "{n} {kl} {ku}");
            }
        }
    }

    #[test]
    fn log_product_matches_the_product_over_a_wide_range() {
        let mut seed = 5u64;
        let factors: Vec<Complex64> = (0..400)
            .map(|k| {
                let m = 10f64.powf(150.0 * rng(&mut seed));
                Complex64::from_polar(m, 3.0 * rng(&mut seed)) * if k == 7 { 1e-170 } else { 1.0 }
            })
            .collect();
        let mut p = LogProduct::new(1.0);
        let (mut ln_abs, mut arg) = (0.0, 0.0);
        for &d in &factors {
            p.push(d);
            ln_abs += d.norm().ln();
            arg += d.arg();
        }
        let (l, phase) = p.finish();
        assert!(
            (l - ln_abs).abs() <= 1e-9 * ln_abs.abs().max(1.0),
            "{l} {ln_abs}"
        );
        assert!((phase - Complex64::from_polar(1.0, arg)).norm() <= 1e-9);
    }

    #[test]
    fn singular_band_reports_its_zero_pivot() {
        let mut a = DMatrix::from_element(4, 4, Complex64::new(0.0, 0.0));
        a[(0, 0)] = Complex64::new(1.0, 0.0);
        a[(1, 1)] = Complex64::new(2.0, 0.0);
        let mut f = band_of(&a, 1, 1);
        assert_eq!(f.factor(), Some(2));
    }

    #[test]
    fn reverse_cuthill_mckee_finds_a_scrambled_tridiagonal_band() {
        // A path graph 0-1-...-(n-1) under a scrambling permutation: RCM recovers bandwidth 1.
        let n = 200;
        let scramble: Vec<usize> = (0..n).map(|i| (i * 73) % n).collect();
        let mut entries: Vec<(usize, usize)> = Vec::new();
        for i in 0..n {
            entries.push((scramble[i], scramble[i]));
            if i + 1 < n {
                entries.push((scramble[i], scramble[i + 1]));
                entries.push((scramble[i + 1], scramble[i]));
            }
        }
        entries.sort_by_key(|&(i, j)| (j, i));
        let mut col_ptr = vec![0usize; n + 1];
        let mut row_idx = Vec::new();
        for &(i, j) in &entries {
            col_ptr[j + 1] += 1;
            row_idx.push(i);
        }
        for j in 0..n {
            col_ptr[j + 1] += col_ptr[j];
        }
        let order = BandOrder::reverse_cuthill_mckee(n, &col_ptr, &row_idx);
        assert_eq!((order.kl, order.ku), (1, 1));
        let mut seen = order.perm.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..n).collect::<Vec<_>>());
    }
}
