//! Dense delay systems with several incommensurate delays whose every root is known by the
//! Lambert W function: a benchmark family that the crate's methods were not designed for.
//!
//! # Construction
//! A block-upper-triangular system whose diagonal blocks are
//!
//! - scalar blocks `x' = a x + b x(t - tau)`, roots `a + W_k(b tau e^{-a tau}) / tau`
//!   (Corless et al., *Adv. Comput. Math.* 5 (1996) 329-359),
//! - and 2 x 2 rotation blocks `x' = [[a, -w], [w, a]] x + b x(t - tau)`, moderately damped
//!   modes (`a = -zeta w`, damping ratios `zeta` of a few percent to 0.3): in `z = x_1 + i x_2`
//!   the block is `z' = (a + i w) z + b z(t - tau)`, roots `a + i w + W_k(b tau e^{-(a + i w)
//!   tau}) / tau` and their conjugates,
//!
//! each block with one of the given delays (all of them used), and random couplings above the
//! diagonal blocks in `A0` and in every `A_k`. `det M(s)` is the product of the diagonal
//! blocks' determinants, whatever the couplings. Then an orthogonal similarity `Q^T A Q` is
//! applied to `A0` and every `A_k` (`Q` a product of `n` random Householder reflections), so
//! that every matrix is dense. The roots move by the rounding of the products only (about
//! `n eps ||A||`, the matrices' norms being `O(10)`).
//!
//! Block 0 carries the planted rightmost pair; every other root lies at least
//! [`PLANTED_DENSE_MARGIN`] left of it (checked on the branches `-8..=8`).

use nalgebra::DMatrix;
use num_complex::Complex64;

use super::planted::SplitMix64;
use crate::lambert_w::lambert_w;
use crate::linear_system::{DelayedTerm, LinearDelaySystem};

/// The distance by which every root other than the planted pair lies left of it.
pub const PLANTED_DENSE_MARGIN: f64 = 0.1;

/// One diagonal block `x' = lambda x + b x(t - tau)` (`lambda` real: a scalar block; complex:
/// a 2 x 2 rotation block standing for `lambda` and its conjugate).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Block {
    lambda: Complex64,
    b: f64,
    /// Index into the delays.
    delay: usize,
}

impl Block {
    fn dim(&self) -> usize {
        if self.lambda.im == 0.0 {
            1
        } else {
            2
        }
    }

    /// The roots on the branches `-branches..=branches` (for a rotation block those of `z`;
    /// their conjugates are roots too).
    fn roots(&self, tau: f64, branches: i64) -> Vec<Complex64> {
        if self.b == 0.0 {
            return vec![self.lambda];
        }
        let z = self.b * tau * (-self.lambda * tau).exp();
        (-branches..=branches)
            .map(|k| self.lambda + lambert_w(k, z) / tau)
            .collect()
    }

    fn abscissa(&self, tau: f64) -> f64 {
        self.roots(tau, 8)
            .iter()
            .map(|s| s.re)
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// A dense system with a planted spectrum (module docs).
#[derive(Debug, Clone)]
pub struct PlantedDense {
    /// The system (every matrix dense).
    pub system: LinearDelaySystem,
    /// The rightmost root (`Im >= 0`; its conjugate is a root too).
    pub rightmost: Complex64,
    blocks: Vec<Block>,
    delays: Vec<f64>,
}

impl PlantedDense {
    /// Every root with `re_min <= Re s` and `im_min <= Im s <= im_max`, conjugates included,
    /// sorted by imaginary then real part. The branches of each block are taken far enough
    /// that the next ones lie outside the strip (the `k`-th root of `s - a - b e^{-s tau}` has
    /// `|Im s| >= (2 |k| - 1) pi / tau - |Im lambda|`).
    pub fn roots_in(&self, re_min: f64, im_min: f64, im_max: f64) -> Vec<Complex64> {
        let mut out = Vec::new();
        for b in &self.blocks {
            let tau = self.delays[b.delay];
            let reach = im_max.abs().max(im_min.abs()) + b.lambda.im.abs();
            let branches = ((reach * tau / std::f64::consts::PI + 1.0) / 2.0).ceil() as i64 + 2;
            let mut roots = b.roots(tau, branches);
            if b.lambda.im != 0.0 {
                let conj: Vec<Complex64> = roots.iter().map(|s| s.conj()).collect();
                roots.extend(conj);
            } else {
                // A real block's roots come in conjugate pairs already (branches k and -k-1);
                // snap the real ones.
                for s in &mut roots {
                    if s.im.abs() < 1e-12 * (1.0 + s.norm()) {
                        s.im = 0.0;
                    }
                }
            }
            out.extend(
                roots
                    .into_iter()
                    .filter(|s| s.re >= re_min && s.im >= im_min && s.im <= im_max),
            );
        }
        out.sort_by(|x, y| x.im.total_cmp(&y.im).then(x.re.total_cmp(&y.re)));
        out
    }

    /// The delays, as given.
    pub fn delays(&self) -> &[f64] {
        &self.delays
    }
}

/// A random dense system of dimension `n` (at least 2) with the given delays (each positive and
/// used by at least one block when `n` allows) and a planted rightmost pair (module docs). The
/// same arguments give the same system on every platform.
///
/// # Panics
/// For `n < 2`, no delays, or a delay that is not positive and finite.
pub fn planted_dense_system(n: usize, delays: &[f64], seed: u64) -> PlantedDense {
    planted_dense_system_coupled(n, delays, seed, 1.0)
}

/// As [`planted_dense_system`], with the couplings above the diagonal blocks scaled by
/// `coupling` (1 in [`planted_dense_system`]). Couplings of size `O(1)` make the inverse of the
/// triangular `M(s)` grow like `2^n`: at 32 states `M(s)` has condition numbers of `1e11` and
/// more left of the rightmost roots, so `det M(s)` by LU, and the Newton polish of the roots
/// there, lose most of their digits; a coupling of `8 / n` keeps the matrices dense and the
/// spectrum planted with well-conditioned roots. The spectrum does not depend on `coupling`.
///
/// # Panics
/// As [`planted_dense_system`], and for a `coupling` that is not finite.
pub fn planted_dense_system_coupled(
    n: usize,
    delays: &[f64],
    seed: u64,
    coupling: f64,
) -> PlantedDense {
    assert!(coupling.is_finite(), "the coupling must be finite");
    assert!(n >= 2, "a planted dense system needs at least two states");
    assert!(!delays.is_empty(), "at least one delay");
    assert!(
        delays.iter().all(|t| t.is_finite() && *t > 0.0),
        "delays must be positive"
    );
    let mut rng = SplitMix64::new(seed ^ 0xDE45_E5EE);
    // The planted block: a lightly damped mode whose delayed feedback is weak.
    let planted = loop {
        let w = rng.range(1.0, 3.0);
        let block = Block {
            lambda: Complex64::new(-rng.range(0.02, 0.08) * w, w),
            b: rng.sign() * rng.range(0.02, 0.1),
            delay: 0,
        };
        let tau = delays[0];
        let mut roots = block.roots(tau, 8);
        roots.sort_by(|x, y| y.re.total_cmp(&x.re));
        if roots[1].re <= roots[0].re - PLANTED_DENSE_MARGIN && roots[0].im.abs() > 0.5 {
            break block;
        }
    };
    let star = planted
        .roots(delays[0], 8)
        .into_iter()
        .max_by(|x, y| x.re.total_cmp(&y.re))
        .map(|s| if s.im < 0.0 { s.conj() } else { s })
        .expect("17 branches");
    let limit = star.re - PLANTED_DENSE_MARGIN;
    let mut blocks = vec![planted];
    let mut dim = 2;
    while dim < n {
        let delay = if blocks.len() < delays.len() {
            blocks.len()
        } else {
            rng.below(delays.len())
        };
        let tau = delays[delay];
        let scalar = dim + 1 == n || rng.uniform() < 0.25;
        let block = if scalar {
            Block {
                lambda: Complex64::new(rng.range(limit - 3.0, limit - 0.3), 0.0),
                b: rng.sign() * rng.range(0.0, 0.5),
                delay,
            }
        } else {
            // Natural frequencies over a decade, damping ratios 0.02-0.3.
            let w = (rng.range(0.0, 1.0) * std::f64::consts::LN_10).exp() * 0.8;
            let zeta = rng.range(0.02, 0.3);
            Block {
                lambda: Complex64::new(-zeta * w, w * (1.0 - zeta * zeta).sqrt()),
                b: rng.sign() * rng.range(0.0, 0.3),
                delay,
            }
        };
        if block.abscissa(tau) <= limit {
            dim += block.dim();
            blocks.push(block);
        }
    }

    // Block-upper-triangular matrices: the blocks on the diagonal, random couplings above.
    let k = delays.len();
    let mut a0 = DMatrix::<f64>::zeros(n, n);
    let mut ak = vec![DMatrix::<f64>::zeros(n, n); k];
    let mut starts = Vec::with_capacity(blocks.len());
    let mut at = 0;
    for b in &blocks {
        starts.push(at);
        if b.dim() == 1 {
            a0[(at, at)] = b.lambda.re;
            ak[b.delay][(at, at)] = b.b;
        } else {
            a0[(at, at)] = b.lambda.re;
            a0[(at + 1, at + 1)] = b.lambda.re;
            a0[(at, at + 1)] = -b.lambda.im;
            a0[(at + 1, at)] = b.lambda.im;
            ak[b.delay][(at, at)] = b.b;
            ak[b.delay][(at + 1, at + 1)] = b.b;
        }
        at += b.dim();
    }
    for (bi, b) in blocks.iter().enumerate() {
        let row_end = starts[bi] + b.dim();
        for i in starts[bi]..row_end {
            for j in row_end..n {
                a0[(i, j)] = coupling * rng.range(-0.3, 0.3);
                for m in ak.iter_mut() {
                    m[(i, j)] = coupling * rng.range(-0.2, 0.2);
                }
            }
        }
    }
    // Q = H_1 ... H_n, H_i = I - 2 v v^T / v^T v.
    let mut q = DMatrix::<f64>::identity(n, n);
    for _ in 0..n {
        let v = nalgebra::DVector::<f64>::from_fn(n, |_, _| rng.range(-1.0, 1.0));
        let vv = v.dot(&v);
        if vv == 0.0 {
            continue;
        }
        let qv = &q * &v;
        q -= (2.0 / vv) * qv * v.transpose();
    }
    let similar = |m: &DMatrix<f64>| q.transpose() * m * &q;
    let system = LinearDelaySystem::new(
        similar(&a0),
        delays
            .iter()
            .zip(&ak)
            .map(|(&tau, m)| DelayedTerm {
                tau,
                matrix: similar(m),
            })
            .collect(),
    )
    .expect("finite square matrices and positive delays");
    PlantedDense {
        system,
        rightmost: star,
        blocks,
        delays: delays.to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `det M(s)` vanishes (relative to the product of the factors' scales) at every planted
    /// root: the orthogonal similarity and the couplings keep the spectrum.
    #[test]
    fn planted_roots_are_roots_of_the_dense_system() {
        for (n, delays) in [(8, vec![1.0, 2.0]), (20, vec![1.0, 1.7, 2.9])] {
            let p = planted_dense_system(n, &delays, 3);
            assert_eq!(p.system.dim(), n);
            let roots = p.roots_in(-3.0, 0.0, 10.0);
            assert!(roots.len() > n / 2, "{} roots", roots.len());
            for s in roots {
                let m = p.system.characteristic_matrix(s);
                let sv = m.singular_values();
                let smallest = sv.iter().copied().fold(f64::INFINITY, f64::min);
                assert!(
                    smallest < 1e-9 * sv.max(),
                    "s = {s}: smallest singular value {smallest:e} of {:e}",
                    sv.max()
                );
            }
            assert!(p.rightmost.im > 0.0);
            let top = p
                .roots_in(-3.0, -10.0, 10.0)
                .iter()
                .map(|s| s.re)
                .fold(f64::NEG_INFINITY, f64::max);
            assert_eq!(top, p.rightmost.re);
        }
    }

    #[test]
    fn matrices_are_dense_and_reproducible() {
        let a = planted_dense_system(12, &[1.0, 2.0], 7);
        let b = planted_dense_system(12, &[1.0, 2.0], 7);
        assert_eq!(a.system, b.system);
        let zeros = a.system.a0().iter().filter(|x| **x == 0.0).count();
        assert_eq!(zeros, 0);
    }
}
