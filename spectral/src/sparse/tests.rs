//! The sparse path against the dense one, an independent computation (dense LU determinant,
//! dense collocation eigenvalues, dense argument principle).

use num_complex::Complex64;

use super::*;
use crate::roots::{rightmost, Problem, RightmostOptions};

/// A grounded chain of `m` inertias (states `[th_1, dth_1, ..., th_m, dth_m]`), shafts `k`,
/// stiffness-proportional dampers `beta k`, with a delayed velocity feedback `-g dth_m(t - tau)`
/// on the last inertia.
pub(crate) fn chain(m: usize, k: f64, beta: f64, g: f64, tau: f64) -> SparseDelaySystem {
    let n = 2 * m;
    let mut a0 = Vec::new();
    for i in 0..m {
        let (th, om) = (2 * i, 2 * i + 1);
        a0.push((th, om, 1.0));
        // Shaft below (to the base for i = 0) and above (none for the last inertia).
        let mut add = |j: Option<usize>, sign: f64| {
            a0.push((om, th, -k * sign));
            a0.push((om, om, -beta * k * sign));
            if let Some(j) = j {
                a0.push((om, 2 * j, k * sign));
                a0.push((om, 2 * j + 1, beta * k * sign));
            }
        };
        add(if i == 0 { None } else { Some(i - 1) }, 1.0);
        if i + 1 < m {
            add(Some(i + 1), 1.0);
        }
    }
    let a0 = SparseMatrix::from_triplets("a0", n, n, &a0).unwrap();
    let a1 = SparseMatrix::from_triplets("a1", n, n, &[(n - 1, n - 1, -g)]).unwrap();
    SparseDelaySystem::new(a0, vec![SparseDelayedTerm { tau, matrix: a1 }]).unwrap()
}

#[test]
fn sparse_rightmost_matches_the_dense_one() {
    for (m, g) in [(3usize, 0.3), (8, 0.5), (20, 0.2)] {
        let sys = chain(m, 100.0, 0.002, g, 0.05);
        let dense = rightmost(
            &Problem::from_system_determinant(sys.to_dense()),
            &RightmostOptions::default(),
        )
        .unwrap();
        let sparse = rightmost(
            &Problem::from_sparse_system(sys).unwrap(),
            &RightmostOptions::default(),
        )
        .unwrap();
        assert!(dense.certified, "dense m = {m}: {:?}", dense.notes);
        assert!(sparse.certified, "sparse m = {m}: {:?}", sparse.notes);
        assert!(sparse.stats.krylov_shifts > 0);
        let (a, b) = (dense.rightmost.unwrap().value, sparse.rightmost.unwrap().value);
        assert!((a - b).norm() < 1e-9 * (1.0 + a.norm()), "m = {m}: {a} vs {b}");
        assert_eq!(dense.count, sparse.count, "m = {m}");
        assert_eq!(dense.stable, sparse.stable);
    }
}

#[test]
fn scaled_samples_have_the_phase_of_the_dense_determinant() {
    let sys = chain(5, 100.0, 0.002, 0.5, 0.05);
    let dense = crate::Determinant::new(sys.to_dense());
    let sparse = SparseDeterminant::new(sys).unwrap();
    use crate::Characteristic;
    for s in [Complex64::new(0.1, 3.0), Complex64::new(-2.0, 17.0)] {
        let a = dense.sample(s, true);
        let b = sparse.sample(s, true);
        assert!((a.h / a.h.norm() - b.h / b.h.norm()).norm() < 1e-10);
        assert!((a.dh / a.h - b.dh / b.h).norm() < 1e-5 * (a.dh / a.h).norm());
        assert!(((a.h.norm() / a.scale) / b.h.norm() - 1.0).abs() < 2.0);
        let mut d = [Complex64::new(0.0, 0.0); 3];
        let mut e = [Complex64::new(0.0, 0.0); 3];
        dense.derivatives(s, 2, &mut d);
        sparse.derivatives(s, 2, &mut e);
        for k in 1..3 {
            assert!((d[k] / d[0] - e[k] / e[0]).norm() < 1e-6 * (d[k] / d[0]).norm(), "k = {k}");
        }
    }
    // The Perron bound holds for every root right of the line and is far below the norm.
    let b = sparse.modulus_bound(-1.0);
    assert!(b < 0.5 * sparse.system().a0().norm_inf());
}
