//! The rightmost root of a reducible sparse system, one connected component at a time.
//!
//! # Why it is exact
//! Let the states fall into the connected components of the undirected graph with an edge
//! `{i, j}` for every entry `(i, j)` of the pattern of `A0` or of any `A_k`. Ordering the
//! states component by component makes every `A0`, `A_k`, hence `M(s)`, block diagonal with
//! one block per component, so `det M(s)` is the product of the blocks' determinants and the
//! roots of the system are the union (with multiplicity) of the roots of the components'
//! subsystems. No entry is dropped or rounded: a block is the submatrix of the given one.
//!
//! # The certificate
//! Every component is solved by [`crate::roots::rightmost()`] on its own problem (a component
//! of at most [`crate::linear_system::MAX_EXPANSION_DIM`] states by its exact expansion, as a
//! dense file is, a larger one on the sparse path), in parallel. A component `k` that is
//! certified has all its roots right of its counted line `c_k` among its roots, and its
//! abscissa in `[lo_k, hi_k]` (its rightmost root's real part less and plus its error bound).
//! When **every** component is certified, the system's abscissa is `max_k` of the components'
//! abscissae, in `[max_k lo_k, max_k hi_k]`; every root of the system right of
//! `c = max_k c_k` is among the components' roots, and the reported region is
//! `[c, ...]` with the number of those roots as its count (the sum over the components of
//! their argument-principle counts restricted to `Re s >= c`; a root whose error disc
//! crosses `c` is reported in a note and left out of the region's roots, never out of the
//! abscissa's bounds). When some component is not certified, this path gives no result and
//! the system is solved as a whole (the caller's ordinary path): a reducible system is never
//! certified on less evidence than a connected one. Starting guesses
//! ([`crate::roots::rightmost_with_guesses`]) are not used on this path.
//!
//! A modal system of `M` uncoupled modes (`spectral::testing::modal_system`) becomes `M`
//! problems of 2 states: the cost is linear in `M` instead of quadratic.

use rayon::prelude::*;

use crate::error::SpectralError;
use crate::linear_system::MAX_EXPANSION_DIM;
use crate::roots::composite::certificate::{verdict, Rightmost, RightmostOptions};
use crate::roots::problem::Problem;
use crate::roots::vocabulary::{Region, Root, Stats};
use crate::sparse::{SparseDelaySystem, SparseDelayedTerm, SparseMatrix};

/// The connected components of the pattern's graph (module docs), each a sorted list of
/// states, ordered by their smallest state.
pub fn connected_components(system: &SparseDelaySystem) -> Vec<Vec<usize>> {
    let n = system.dim();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    let mut union = |i: usize, j: usize| {
        let (a, b) = (find(&mut parent, i), find(&mut parent, j));
        if a != b {
            parent[a.max(b)] = a.min(b);
        }
    };
    // The pattern of M(s) is the union of the patterns of A0 and every A_k (and the diagonal).
    for (i, j, _) in system.pattern().triplets() {
        union(i, j);
    }
    let mut index = vec![usize::MAX; n];
    let mut components: Vec<Vec<usize>> = Vec::new();
    for x in 0..n {
        let r = find(&mut parent, x);
        if index[r] == usize::MAX {
            index[r] = components.len();
            components.push(Vec::new());
        }
        components[index[r]].push(x);
    }
    components
}

/// The subsystem on `states` (sorted): the submatrices of `A0` and every `A_k` on those rows
/// and columns (exact copies of the entries).
pub fn subsystem(
    system: &SparseDelaySystem,
    states: &[usize],
) -> Result<SparseDelaySystem, SpectralError> {
    let mut local = vec![usize::MAX; system.dim()];
    for (k, &x) in states.iter().enumerate() {
        local[x] = k;
    }
    let m = states.len();
    let restrict = |name: &str, a: &SparseMatrix| -> Result<SparseMatrix, SpectralError> {
        let mut e = Vec::new();
        for &j in states {
            let (lo, hi) = (a.col_ptr()[j], a.col_ptr()[j + 1]);
            for p in lo..hi {
                let i = a.row_idx()[p];
                if local[i] != usize::MAX {
                    e.push((local[i], local[j], a.values()[p]));
                }
            }
        }
        SparseMatrix::from_triplets(name, m, m, &e)
    };
    let a0 = restrict("a0", system.a0())?;
    let delayed = system
        .delayed()
        .iter()
        .map(|t| {
            Ok(SparseDelayedTerm {
                tau: t.tau,
                matrix: restrict("a", &t.matrix)?,
            })
        })
        .collect::<Result<Vec<_>, SpectralError>>()?;
    SparseDelaySystem::new(a0, delayed)
}

/// The root problem of a component: the exact expansion up to [`MAX_EXPANSION_DIM`] states
/// (or an ODE up to 200 states, by LU), the sparse path above.
fn component_problem(sub: SparseDelaySystem) -> Result<Problem, SpectralError> {
    let dense = sub.dim() <= MAX_EXPANSION_DIM || (sub.max_delay() == 0.0 && sub.dim() <= 200);
    if dense {
        Problem::try_from_system(sub.to_dense())
    } else {
        Problem::from_sparse_system(sub)
    }
}

/// The certified rightmost root of a reducible `system` from its components' (module docs);
/// `None` when the system is connected, or when a component fails or is not certified (then
/// the caller solves the system as a whole). `solve` certifies one component: the caller's
/// [`crate::roots::rightmost()`], passed in so that this module does not depend on the
/// algorithm that depends on it.
pub(crate) fn rightmost_by_components(
    system: &SparseDelaySystem,
    options: &RightmostOptions,
    solve: &(dyn Fn(&Problem, &RightmostOptions) -> Result<Rightmost, SpectralError> + Sync),
) -> Option<Rightmost> {
    let components = connected_components(system);
    if components.len() < 2 {
        return None;
    }
    let results: Vec<Option<Rightmost>> = components
        .par_iter()
        .map(|states| {
            let problem = component_problem(subsystem(system, states).ok()?).ok()?;
            solve(&problem, options)
                .ok()
                .filter(|r| r.certified && r.rightmost.is_some())
        })
        .collect();
    let mut parts: Vec<Rightmost> = Vec::with_capacity(results.len());
    for r in results {
        parts.push(r?);
    }
    let mut stats = Stats::default();
    for p in &parts {
        stats.absorb(&p.stats);
    }
    let top = parts
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.abscissa.total_cmp(&b.1.abscissa))
        .map(|(k, _)| k)?;
    let abscissa = parts[top].abscissa;
    let lo = parts
        .iter()
        .map(|p| p.abscissa - p.abscissa_error)
        .fold(f64::NEG_INFINITY, f64::max);
    let hi = parts
        .iter()
        .map(|p| p.abscissa + p.abscissa_error)
        .fold(f64::NEG_INFINITY, f64::max);
    let abscissa_error = (hi - abscissa).max(abscissa - lo).max(0.0);
    let line = parts
        .iter()
        .map(|p| p.certification_region.re_min)
        .fold(f64::NEG_INFINITY, f64::max);
    let mut roots: Vec<Root> = Vec::new();
    let mut straddling = 0usize;
    for p in &parts {
        for r in &p.roots {
            if r.value.re - r.error >= line {
                roots.push(*r);
            } else if r.value.re + r.error > line {
                straddling += 1;
            }
        }
    }
    roots.sort_by(|a, b| b.value.re.total_cmp(&a.value.re));
    let count = roots
        .iter()
        .map(|r| {
            if r.value.im == 0.0 {
                r.multiplicity
            } else {
                2 * r.multiplicity
            }
        })
        .sum();
    let region = Region {
        re_min: line,
        re_max: parts
            .iter()
            .map(|p| p.certification_region.re_max)
            .fold(line, f64::max),
        im_min: parts
            .iter()
            .map(|p| p.certification_region.im_min)
            .fold(0.0, f64::min),
        im_max: parts
            .iter()
            .map(|p| p.certification_region.im_max)
            .fold(0.0, f64::max),
    };
    let mut located: Vec<Root> = parts
        .iter()
        .flat_map(|p| p.located.iter().copied())
        .collect();
    located.sort_by(|a, b| b.value.re.total_cmp(&a.value.re));
    let (mut stable, mut why) = verdict(abscissa, abscissa_error, true, &located, None, None);
    // A component proven unstable (an exact zero root, say) makes the system unstable.
    if stable != Some(false) {
        if let Some(p) = parts.iter().find(|p| p.stable == Some(false)) {
            stable = Some(false);
            why = format!("a component: {}", p.verdict);
        }
    }
    let largest = components.iter().map(Vec::len).max().unwrap_or(0);
    let mut notes = vec![format!(
        "reducible: {} connected components of the sparsity pattern (the largest {largest} \
         states), each certified on its own; the determinant is their product",
        components.len()
    )];
    if straddling > 0 {
        notes.push(format!(
            "{straddling} roots' error discs cross the common line Re s = {line:e} (left out of \
             its roots, not of the abscissa's bounds)"
        ));
    }
    notes.extend(
        parts[top]
            .notes
            .iter()
            .map(|n| format!("the rightmost component: {n}")),
    );
    let rightmost_root = parts[top].rightmost;
    Some(Rightmost {
        abscissa,
        abscissa_error,
        rightmost: rightmost_root,
        certified: true,
        stable,
        verdict: why,
        certification_region: region,
        count: Some(count),
        roots,
        located,
        chain_bound: None,
        strong: None,
        stats,
        notes,
    })
}

#[cfg(test)]
#[cfg(feature = "testing")]
mod tests {
    use super::*;
    use crate::roots::composite::rightmost::rightmost;
    use crate::testing::{modal_system, ModalParameters};

    #[test]
    fn components_of_a_modal_system_and_a_coupled_one() {
        let m = modal_system(&ModalParameters::uncoupled(5, 2));
        let c = connected_components(&m.system);
        assert_eq!(
            c,
            (0..5).map(|j| vec![2 * j, 2 * j + 1]).collect::<Vec<_>>()
        );
        let sub = subsystem(&m.system, &c[3]).unwrap();
        let d = sub.to_dense();
        let w = m.omega[3];
        assert_eq!(d.a0()[(1, 0)], -w * w);
        assert_eq!(d.a0()[(1, 1)], -2.0 * m.zeta[3] * w);
        assert_eq!(d.delayed()[0].matrix[(1, 0)], -m.gain[3]);
        let coupled = modal_system(&ModalParameters {
            coupling: 0.01,
            ..ModalParameters::uncoupled(5, 2)
        });
        assert_eq!(connected_components(&coupled.system).len(), 1);
        assert!(
            rightmost_by_components(&coupled.system, &RightmostOptions::default(), &rightmost)
                .is_none()
        );
    }

    #[test]
    fn the_split_result_is_the_whole_systems() {
        let m = modal_system(&ModalParameters::uncoupled(24, 5));
        let problem = Problem::from_sparse_system(m.system.clone()).unwrap();
        let split = rightmost(&problem, &RightmostOptions::default()).unwrap();
        let whole = rightmost(
            &problem,
            &RightmostOptions {
                split_components: false,
                ..RightmostOptions::default()
            },
        )
        .unwrap();
        assert!(split.certified && whole.certified);
        assert_eq!(split.stable, Some(true));
        let (a, b) = (
            split.rightmost.unwrap().value,
            whole.rightmost.unwrap().value,
        );
        assert!((a - b).norm() <= 1e-9 * (1.0 + a.norm()), "{a} {b}");
        assert!(split.abscissa_error < 1e-9);
        assert!(split.notes[0].starts_with("reducible: 24 connected components"));
    }
}
