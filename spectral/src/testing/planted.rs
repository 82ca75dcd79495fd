//! Random sparse delay systems with a planted rightmost pair, known by the Lambert W function.
//!
//! # Construction
//! A block-diagonal system of
//!
//! - scalar blocks `x' = a x + b x(t - tau)`, whose roots are
//!   `a + W_k(b tau e^{-a tau}) / tau` (Corless et al., *Adv. Comput. Math.* 5 (1996) 329-359),
//! - and 2 x 2 rotation blocks `x' = [[a, -w], [w, a]] x + b x(t - tau)`: in `z = x_1 + i x_2`
//!   the block is `z' = (a + i w) z + b z(t - tau)` and its conjugate, so its roots are
//!   `a + i w + W_k(b tau e^{-(a + i w) tau}) / tau` and their conjugates,
//!
//! with delays in `{1, 0.5}`. Block `0` is a rotation block whose rightmost root `s*` (with
//! `Im s* > 0`) is the planted one; every other root of every block lies at least
//! [`PLANTED_MARGIN`] left of it (checked on the branches `-8..=8`; the real part of
//! `W_k` decreases with `|k|` away from the first few branches). Then a sparse similarity
//! `B = P^T (I - L) A (I + L) P` is applied to `A0` and every `A_k` (the same `T`): `L` has
//! entries `(r, c)` with each row index `r` a "target" and each column index `c` a "source",
//! targets and sources disjoint, so `L^2 = 0` and `(I + L)^{-1} = I - L` exactly; `P` is a
//! random permutation. So `det M(s)` is unchanged (up to the rounding of the products; the
//! entries of `L` are small dyadic rationals) and the result has a few entries per row.

use num_complex::Complex64;

use crate::lambert_w::lambert_w;
use crate::sparse::{SparseDelaySystem, SparseDelayedTerm, SparseMatrix};

/// The distance by which every root other than the planted pair lies left of it.
pub const PLANTED_MARGIN: f64 = 0.2;

/// The delays of the planted systems' blocks.
pub const PLANTED_DELAYS: [f64; 2] = [1.0, 0.5];

/// SplitMix64 (Steele, Lea & Flood, *Fast splittable pseudorandom number generators*, OOPSLA
/// 2014): a tiny deterministic generator for reproducible test problems.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// The generator started at `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)` (53 bits).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Uniform in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// `+1` or `-1`, each with probability 1/2.
    pub fn sign(&mut self) -> f64 {
        if self.next_u64() & 1 == 0 {
            1.0
        } else {
            -1.0
        }
    }
}

/// One diagonal block.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Block {
    /// `x' = a x + b x(t - tau)`.
    Scalar { a: f64, b: f64, tau: f64 },
    /// `x' = [[a, -w], [w, a]] x + b x(t - tau)`.
    Rotation { a: f64, w: f64, b: f64, tau: f64 },
}

impl Block {
    fn dim(&self) -> usize {
        match self {
            Block::Scalar { .. } => 1,
            Block::Rotation { .. } => 2,
        }
    }

    /// The roots on the branches `-8..=8` (for a rotation block, those of `z`; the conjugates
    /// are roots too).
    fn roots(&self) -> Vec<Complex64> {
        let (lambda, b, tau) = match *self {
            Block::Scalar { a, b, tau } => (Complex64::new(a, 0.0), b, tau),
            Block::Rotation { a, w, b, tau } => (Complex64::new(a, w), b, tau),
        };
        let z = b * tau * (-lambda * tau).exp();
        (-8..=8).map(|k| lambda + lambert_w(k, z) / tau).collect()
    }

    /// The largest real part of a root.
    fn abscissa(&self) -> f64 {
        self.roots()
            .iter()
            .map(|s| s.re)
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Rows of a sparse matrix under construction: `(col, value)` pairs, unsorted, summed later.
type Rows = Vec<Vec<(usize, f64)>>;

fn to_triplets(rows: &Rows) -> Vec<(usize, usize, f64)> {
    rows.iter()
        .enumerate()
        .flat_map(|(i, r)| r.iter().map(move |&(j, v)| (i, j, v)))
        .collect()
}

/// Sums duplicate columns of each row and drops exact zeros.
fn compress(rows: Rows) -> Rows {
    rows.into_iter()
        .map(|mut r| {
            r.sort_by_key(|e| e.0);
            let mut out: Vec<(usize, f64)> = Vec::with_capacity(r.len());
            for (j, v) in r {
                match out.last_mut() {
                    Some(last) if last.0 == j => last.1 += v,
                    _ => out.push((j, v)),
                }
            }
            out.retain(|e| e.1 != 0.0);
            out
        })
        .collect()
}

/// `P^T (I - L) A (I + L) P` with `L` given by its rows (`L^2 = 0`) and `perm[i]` the new index
/// of `i`.
fn transform(a: &Rows, l: &Rows, perm: &[usize]) -> Rows {
    let n = a.len();
    // B1 = A (I + L): row i += sum_j a_ij L_j.
    let mut b1: Rows = a.clone();
    for (i, row) in a.iter().enumerate() {
        for &(j, aij) in row {
            for &(c, lv) in &l[j] {
                b1[i].push((c, aij * lv));
            }
        }
    }
    let b1 = compress(b1);
    // B = (I - L) B1: row r -= sum_c l_rc B1_c.
    let mut b = b1.clone();
    for (r, lr) in l.iter().enumerate() {
        for &(c, lv) in lr {
            for &(j, v) in &b1[c] {
                b[r].push((j, -lv * v));
            }
        }
    }
    let b = compress(b);
    let mut out: Rows = vec![Vec::new(); n];
    for (i, row) in b.into_iter().enumerate() {
        out[perm[i]] = row.into_iter().map(|(j, v)| (perm[j], v)).collect();
    }
    out
}

/// A random sparse system of `n_blocks` diagonal blocks (at least 2 blocks; a dimension
/// between `n_blocks + 1` and `2 n_blocks`) with a planted rightmost pair (module docs), and
/// the planted root `s*` (`Im s* > 0`; its conjugate is the other root of the pair). The same
/// `seed` gives the same system on every platform.
///
/// # Panics
/// For `n_blocks < 2`.
pub fn planted_sparse_system(n_blocks: usize, seed: u64) -> (SparseDelaySystem, Vec<Complex64>) {
    assert!(n_blocks >= 2, "a planted system needs at least two blocks");
    let mut rng = SplitMix64::new(seed ^ 0x5EED_B10C);
    // The planted block: |b| < |a| keeps it stable for every delay.
    let planted = loop {
        let a = rng.range(-0.5, -0.2);
        let block = Block::Rotation {
            a,
            w: rng.range(1.0, 3.0),
            b: rng.sign() * rng.range(0.05, 0.15),
            tau: PLANTED_DELAYS[0],
        };
        let mut roots = block.roots();
        roots.sort_by(|x, y| y.re.total_cmp(&x.re));
        if roots[1].re <= roots[0].re - PLANTED_MARGIN && roots[0].im.abs() > 0.5 {
            break block;
        }
    };
    let star = {
        let s = planted
            .roots()
            .into_iter()
            .max_by(|x, y| x.re.total_cmp(&y.re))
            .expect("17 branches");
        if s.im < 0.0 {
            s.conj()
        } else {
            s
        }
    };
    let limit = star.re - PLANTED_MARGIN;
    let mut blocks = vec![planted];
    while blocks.len() < n_blocks {
        let a = rng.range(limit - 3.0, limit - 0.3);
        let b = rng.sign() * rng.range(0.0, 0.6);
        let tau = PLANTED_DELAYS[rng.below(PLANTED_DELAYS.len())];
        let block = if rng.uniform() < 0.5 {
            Block::Scalar { a, b, tau }
        } else {
            Block::Rotation {
                a,
                w: rng.range(0.5, 6.0),
                b,
                tau,
            }
        };
        if block.abscissa() <= limit {
            blocks.push(block);
        }
    }

    // The block-diagonal matrices: A0 and one A_k per delay.
    let n: usize = blocks.iter().map(Block::dim).sum();
    let mut a0: Rows = vec![Vec::new(); n];
    let mut ak: Vec<Rows> = vec![vec![Vec::new(); n]; PLANTED_DELAYS.len()];
    let delay_index = |tau: f64| {
        PLANTED_DELAYS
            .iter()
            .position(|&t| t == tau)
            .expect("a planted delay")
    };
    let mut i = 0;
    for block in &blocks {
        match *block {
            Block::Scalar { a, b, tau } => {
                a0[i].push((i, a));
                ak[delay_index(tau)][i].push((i, b));
            }
            Block::Rotation { a, w, b, tau } => {
                a0[i].extend([(i, a), (i + 1, -w)]);
                a0[i + 1].extend([(i, w), (i + 1, a)]);
                let d = delay_index(tau);
                ak[d][i].push((i, b));
                ak[d][i + 1].push((i + 1, b));
            }
        }
        i += block.dim();
    }

    // L: targets and sources disjoint (L^2 = 0), one or two sources per target, entries in
    // {+-1/4, +-1/2, +-3/4, +-1}.
    let is_target: Vec<bool> = (0..n).map(|_| rng.uniform() < 0.5).collect();
    let sources: Vec<usize> = (0..n).filter(|&i| !is_target[i]).collect();
    let mut l: Rows = vec![Vec::new(); n];
    if !sources.is_empty() {
        for (r, row) in l.iter_mut().enumerate() {
            if !is_target[r] {
                continue;
            }
            let count = if rng.uniform() < 0.3 { 2 } else { 1 };
            for _ in 0..count {
                let c = sources[rng.below(sources.len())];
                let v = rng.sign() * (1 + rng.below(4)) as f64 / 4.0;
                row.push((c, v));
            }
        }
    }
    let l = compress(l);
    // A random permutation (Fisher-Yates).
    let mut perm: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        perm.swap(i, rng.below(i + 1));
    }

    let matrix = |what: &str, rows: &Rows| {
        SparseMatrix::from_triplets(what, n, n, &to_triplets(&transform(rows, &l, &perm)))
            .expect("finite entries in range")
    };
    let a0 = matrix("a0", &a0);
    let delayed = PLANTED_DELAYS
        .iter()
        .zip(&ak)
        .enumerate()
        .map(|(k, (&tau, rows))| SparseDelayedTerm {
            tau,
            matrix: matrix(&format!("a{}", k + 1), rows),
        })
        .collect();
    let system = SparseDelaySystem::new(a0, delayed).expect("valid");
    (system, vec![star])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::roots::Problem;

    #[test]
    fn splitmix_is_the_reference_sequence() {
        // The first outputs of SplitMix64 seeded with 0 (as in Vigna's reference C code).
        let mut r = SplitMix64::new(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        let u = SplitMix64::new(7).uniform();
        assert!((0.0..1.0).contains(&u));
    }

    #[test]
    fn planted_systems_are_sparse_and_similar_to_their_blocks() {
        for seed in 0..20 {
            let (sys, star) = planted_sparse_system(40, seed);
            let n = sys.dim();
            assert!((41..=80).contains(&n));
            assert_eq!(star.len(), 1);
            assert!(star[0].im > 0.0);
            // A few entries per row.
            let mut per_row = vec![0usize; n];
            for (i, _, _) in sys.a0().triplets() {
                per_row[i] += 1;
            }
            let max = per_row.iter().copied().max().unwrap();
            assert!(max <= 16, "seed {seed}: {max} entries in a row of A0");
            assert!(
                sys.a0().nnz() <= 8 * n,
                "seed {seed}: nnz {}",
                sys.a0().nnz()
            );
            // The planted root is a root: M(s*) is singular.
            let m = sys.to_dense().characteristic_matrix(star[0]);
            let sv = m.singular_values();
            let (smin, smax) = (sv.min(), sv.max());
            assert!(
                smin < 1e-12 * smax,
                "seed {seed}: sigma_min / sigma_max = {}",
                smin / smax
            );
        }
    }

    /// The dense certified rightmost root is the planted one.
    #[test]
    fn dense_rightmost_finds_the_planted_pair() {
        for (n_blocks, seed) in [(3, 1), (4, 2), (5, 3), (6, 4), (8, 5), (12, 6)] {
            let (sys, star) = planted_sparse_system(n_blocks, seed);
            let r = crate::rightmost_root(&Problem::from_system(sys.to_dense())).unwrap();
            assert!(r.certified, "{n_blocks} blocks, seed {seed}: {}", r.verdict);
            assert_eq!(r.stable, Some(true));
            let s = r.rightmost.unwrap().value;
            assert!(
                (s - star[0]).norm() < 1e-10,
                "{n_blocks} blocks, seed {seed}: rightmost {s}, planted {}",
                star[0]
            );
        }
    }
}
