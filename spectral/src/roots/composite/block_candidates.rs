//! Candidates for the rightmost roots of a large sparse system from its weakly coupled blocks.
//!
//! # The blocks
//! Give every off-diagonal position `(i, j)` of the pattern of `M(s)` the weight
//! `w_ij = |A0_ij| + sum_k |A_k,ij|`, and call it *weak* when `w_ij <= theta min(r_i, c_j)`,
//! `r_i` and `c_j` the largest weights in row `i` and column `j` (the diagonal included),
//! `theta =` [`WEAK_COUPLING`]. The blocks are the connected components of the pattern
//! without its weak positions ([`weak_blocks`]). A modal system whose modes are joined by
//! springs of relative stiffness `eps < theta` falls into its `2 x 2` modes.
//!
//! # The candidates
//! Each block's subsystem (the exact submatrices, as in
//! [`crate::roots::composite::components`]) is small: the eigenvalues of its dense
//! collocation ([`crate::collocation::generator_eigenvalues`]) right of the search line are
//! starts, each with the null vector of the block's `M_b(s)` (the smallest singular vector)
//! embedded in the block's states. For weak couplings the full system is a perturbation of the
//! block-diagonal one, so Newton's method on the **full** `M(s) v = 0` from there
//! ([`crate::roots::composite::sparse_candidates`], step 2) converges to the system's roots
//! nearby; the starts are independent, and polished in parallel.
//!
//! # What it decides
//! Nothing. Every converged value deflates the count ([`crate::roots::kernels::detrend`]: any
//! points give the count of `h`), and those right of the line the caller will count on are
//! verified by a disc count, as the Krylov sweep's are; whether they are all the roots right
//! of the line is decided by the caller's argument-principle count, and when it is not, the
//! caller goes on to the sweeps. A start that converges to no root, or to one already found,
//! costs samples, never a result.

use nalgebra::DMatrix;
use num_complex::Complex64;
use rayon::prelude::*;

use crate::collocation::generator_eigenvalues;
use crate::roots::composite::components::subsystem;
use crate::roots::composite::sparse_candidates::{newton, newton_to, stop_line, verify, Round};
use crate::roots::vocabulary::{Root, Stats};
use crate::sparse::{SparseDelaySystem, SparseDeterminant};

/// The relative weight `theta` at or below which a coupling is weak (module docs).
pub const WEAK_COUPLING: f64 = 0.1;

/// Largest block whose roots are computed (its collocation is dense).
pub const MAX_BLOCK: usize = 32;

/// A value Newton converged to and its last step.
type Polished = (Complex64, f64);

/// The relative Newton step at which a deflation point is accurate enough (its error is then
/// about the square of this; any point gives the count, a better one saves samples).
const DEFLATION_STEP: f64 = 1e-6;

/// Chebyshev intervals of a block's collocation (its eigenvalues only start Newton).
const BLOCK_NODES: usize = 12;

/// The connected components of the pattern without its weak positions (module docs), each a
/// sorted list of states, ordered by their smallest state.
pub fn weak_blocks(system: &SparseDelaySystem, theta: f64) -> Vec<Vec<usize>> {
    let n = system.dim();
    let mut weight: std::collections::HashMap<(usize, usize), f64> =
        std::collections::HashMap::with_capacity(system.pattern().nnz());
    for m in std::iter::once(system.a0()).chain(system.delayed().iter().map(|t| &t.matrix)) {
        for (i, j, v) in m.triplets() {
            *weight.entry((i, j)).or_insert(0.0) += v.abs();
        }
    }
    let mut row = vec![0.0f64; n];
    let mut col = vec![0.0f64; n];
    for (&(i, j), &w) in &weight {
        row[i] = row[i].max(w);
        col[j] = col[j].max(w);
    }
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    for (&(i, j), &w) in &weight {
        if i != j && w > theta * row[i].min(col[j]) {
            let (a, b) = (find(&mut parent, i), find(&mut parent, j));
            if a != b {
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut index = vec![usize::MAX; n];
    let mut blocks: Vec<Vec<usize>> = Vec::new();
    for x in 0..n {
        let r = find(&mut parent, x);
        if index[r] == usize::MAX {
            index[r] = blocks.len();
            blocks.push(Vec::new());
        }
        blocks[index[r]].push(x);
    }
    blocks
}

/// The starts of one block: its collocation's eigenvalues in the closed upper half-plane
/// right of `search`, each with the block's null vector embedded in `n` states.
fn block_starts(
    system: &SparseDelaySystem,
    states: &[usize],
    search: f64,
) -> Vec<(Complex64, Vec<Complex64>)> {
    let Ok(sub) = subsystem(system, states) else {
        return Vec::new();
    };
    let dense = sub.to_dense();
    let Ok(eigenvalues) = generator_eigenvalues(&dense, BLOCK_NODES) else {
        return Vec::new();
    };
    let b = states.len();
    let mut starts = Vec::new();
    for s in eigenvalues {
        if s.im < 0.0 || s.re < search || !s.is_finite() {
            continue;
        }
        // M_b(s) = s I - A0 - sum_k A_k e^{-s tau_k}; its smallest right singular vector.
        let mut m = DMatrix::<Complex64>::zeros(b, b);
        for i in 0..b {
            m[(i, i)] = s;
        }
        for (i, j, v) in sub.a0().triplets() {
            m[(i, j)] -= v;
        }
        for t in sub.delayed() {
            let e = (-s * t.tau).exp();
            for (i, j, v) in t.matrix.triplets() {
                m[(i, j)] -= e * v;
            }
        }
        let svd = m.svd(false, true);
        let mut v = vec![Complex64::new(0.0, 0.0); system.dim()];
        if let Some(v_t) = svd.v_t {
            let k = (0..b)
                .min_by(|&x, &y| svd.singular_values[x].total_cmp(&svd.singular_values[y]))
                .unwrap_or(0);
            for (l, &x) in states.iter().enumerate() {
                v[x] = v_t[(k, l)].conj();
            }
        }
        starts.push((s, v));
    }
    starts
}

/// Candidates from the weakly coupled blocks (module docs), right of `line` less the sweep's
/// margin (of `-1` on the first call, `line` `None`); `None` when the pattern does not fall
/// into at least two blocks, all of at most [`MAX_BLOCK`] states.
pub(crate) fn block_round(
    det: &SparseDeterminant,
    line: Option<f64>,
    stats: &mut Stats,
) -> Option<Round> {
    let system = det.system();
    let blocks = weak_blocks(system, WEAK_COUPLING);
    if blocks.len() < 2 || blocks.iter().any(|b| b.len() > MAX_BLOCK) {
        return None;
    }
    let search = line.map_or(-1.0, |c| c - 0.1 * (1.0 + c.abs()));
    let starts: Vec<(Complex64, Vec<Complex64>)> = blocks
        .par_iter()
        .flat_map_iter(|states| block_starts(system, states, search))
        .collect();
    // Newton to a step of DEFLATION_STEP only (the error is then about its square): these
    // points deflate the count; the few to verify are polished to convergence below.
    let polished: Vec<(usize, Option<Polished>, Stats)> = starts
        .par_iter()
        .enumerate()
        .map(|(k, (s0, v0))| {
            let mut st = Stats::default();
            let r = newton_to(det, *s0, v0, DEFLATION_STEP, &mut st);
            (k, r, st)
        })
        .collect();
    let mut converged: Vec<(Complex64, usize)> = Vec::new();
    let mut eigenvalues: Vec<Complex64> = Vec::new();
    let mut failed = 0usize;
    for (k, r, st) in polished {
        stats.absorb(&st);
        match r {
            Some((s, _)) => converged.push((s, k)),
            None => {
                failed += 1;
                // An approximate root still deflates (it decides only samples).
                eigenvalues.push(starts[k].0);
            }
        }
    }
    converged.sort_by(|a, b| b.0.re.total_cmp(&a.0.re));
    // Two starts converging to one root: keep one.
    let mut distinct: Vec<(Complex64, usize)> = Vec::with_capacity(converged.len());
    for (s, k) in converged {
        if !distinct
            .iter()
            .any(|(t, _)| (t - s).norm() <= 1e-6 * (1.0 + s.norm()))
        {
            distinct.push((s, k));
        }
    }
    let mut roots: Vec<Root> = Vec::new();
    let mut keep = f64::NEG_INFINITY;
    for &(s, k) in &distinct {
        if s.re < keep {
            break;
        }
        // To convergence from the block's start (with its vector), then the disc count.
        let Some((s, step)) = newton(det, starts[k].0, &starts[k].1, stats) else {
            continue;
        };
        if let Some(r) = verify(det, s, step, stats) {
            if !roots
                .iter()
                .any(|q| (q.value - r.value).norm() <= q.error + r.error)
            {
                roots.push(r);
                keep = stop_line(&roots, line);
            }
        }
    }
    roots.sort_by(|a, b| b.value.re.total_cmp(&a.value.re));
    let found = distinct.len();
    eigenvalues.extend(distinct.into_iter().map(|(s, _)| s));
    Some(Round {
        note: format!(
            "weakly coupled blocks: {} blocks (couplings <= {WEAK_COUPLING} of their row's and column's largest dropped), {} starts right of {search:.4e}, {found} distinct roots by Newton on the full system ({failed} starts did not converge), {} verified right of {keep:.4e}",
            blocks.len(),
            starts.len(),
            roots.len()
        ),
        roots,
        eigenvalues,
        shifts: 0,
    })
}
