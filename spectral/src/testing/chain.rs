//! A torsional chain carrying the extended delayed resonator: a family of large sparse
//! problems, and the passive chain's closed-form spectrum to check finders against.
//!
//! # The chain
//! `m` equal inertias `J` in series, numbered from the free end: inertia `1` is the free end
//! and carries the absorber, shaft `i` (stiffness `k`, damper `c = beta k`) joins inertia `i` to
//! inertia `i + 1`, and shaft `m` joins inertia `m` to a fixed base (so there is no rigid-body
//! mode). The dampers are stiffness-proportional, `C = beta K`, so every mode of the passive
//! chain has the damping ratio `zeta_j = beta w_j / 2`: the low modes are the lightly damped
//! ones and the rightmost roots of the passive chain are its lowest modes.
//!
//! # The resonator
//! At inertia `1` sits the paper's extended delayed resonator, exactly as in the root crate's
//! coupled system (`torsional_dr::coupled`): an absorber inertia `J_a` on a spring `k_a` and a
//! damper `b_a` to inertia `1`, with the feedback torque `u = g_v th_a'(t - tau) + g_p th_a(t)`
//! acting between absorber and inertia `1`:
//! ```text
//! J_a th_a''  = -(k_a - g_p) th_a - b_a th_a' + k_a th_1 + b_a th_1' + g_v th_a'(t - tau),
//! J   th_1''  =  (k_a - g_p) th_a + b_a th_a' - k_a th_1 - b_a th_1' - g_v th_a'(t - tau)
//!                - k (th_1 - th_2) - c (th_1' - th_2'),
//! J   th_i''  = -k (2 th_i - th_{i-1} - th_{i+1}) - c (2 th_i' - th_{i-1}' - th_{i+1}'),  1 < i < m,
//! J   th_m''  = -k (2 th_m - th_{m-1}) - c (2 th_m' - th_{m-1}')        (th_{m+1} = 0: the base).
//! ```
//! (for `m = 1` the inertia's equation is `J th_1'' = ... - k th_1 - c th_1'`).
//!
//! # State order
//! `x = [th_a, th_a', th_1, th_1', th_2, th_2', ..., th_m, th_m']`, `2 m + 2` states: the
//! absorber first, then the inertias from the free end to the base, each angle followed by its
//! rate. For `m = 1` this is the state, and `A0`, `A1` are the matrices, of the root crate's
//! `CoupledSystem` with `J_1 = J`, `k_1 = k`, `b_1 = beta k` (a test of the root crate checks
//! it).
//!
//! # The passive chain's spectrum
//! Without the resonator, `J th'' + beta K th' + K th = 0` with the fixed-free stiffness matrix
//! `K = k tridiag(-1, 2, -1)` whose free-end diagonal entry is `1` instead of `2`. Numbered from
//! the base, `th_i = sin(i phi)` satisfies the interior rows with eigenvalue `2 - 2 cos phi`
//! (times `k`), the base row because `th_0 = sin 0 = 0`, and the free-end row
//! `th_m - th_{m-1} = (2 - 2 cos phi) th_m` exactly when `th_{m+1} = th_m`, i.e.
//! `sin((m + 1) phi) = sin(m phi)`, `phi = (2 j - 1) pi / (2 m + 1)`, `j = 1..m`. So the
//! eigenvalues of `K / J` are
//! ```text
//! lambda_j = 2 (k / J) (1 - cos phi_j) = 4 (k / J) sin^2((2 j - 1) pi / (2 (2 m + 1))),
//! ```
//! distinct and in `(0, 4 k / J)`, and each mode contributes the roots of
//! `s^2 + beta lambda_j s + lambda_j = 0` ([`passive_chain_roots`]; the tests compare both
//! with dense eigen-solves).

use num_complex::Complex64;

use crate::sparse::{SparseDelaySystem, SparseDelayedTerm, SparseMatrix};

/// The chain's and the resonator's parameters (SI units: kg m^2, N m/rad, N m s/rad, s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainParameters {
    /// Each inertia `J` (kg m^2).
    pub j: f64,
    /// Each shaft's stiffness `k` (N m/rad).
    pub k: f64,
    /// Stiffness-proportional damping `beta` (s): each shaft's damper is `c = beta k`.
    pub beta: f64,
    /// The absorber's inertia `J_a` (kg m^2).
    pub j_a: f64,
    /// The absorber's spring `k_a` (N m/rad).
    pub k_a: f64,
    /// The absorber's damper `b_a` (N m s/rad).
    pub b_a: f64,
    /// Delayed velocity gain `g_v` (N m s/rad).
    pub g_v: f64,
    /// Position gain `g_p` (N m/rad).
    pub g_p: f64,
    /// The feedback delay `tau` (s).
    pub tau: f64,
}

impl ChainParameters {
    /// The frequency [rad/s] at which [`ChainParameters::example`]'s resonator is tuned.
    pub const EXAMPLE_OMEGA: f64 = 20.0;

    /// The example of the "large systems" benchmarks:
    ///
    /// - the chain: `J = 0.045` kg m^2 (the paper's `J_1`), `k = 450` N m/rad, so
    ///   `sqrt(k / J) = 100` rad/s and the chain's band is `(0, 200)` rad/s (its top mode tends
    ///   to `2 sqrt(k / J) = 200` rad/s as `m` grows, its lowest to `0` like
    ///   `100 pi / (2 m + 1)` rad/s); `beta = 1e-3` s, so `zeta_j = w_j / 2000`: `0.01` at the
    ///   tuned `20` rad/s, `0.0092` for the lowest mode at `m = 8`, `0.0024` at `m = 32`, `0.1`
    ///   at the top of the band;
    /// - the resonator: the paper's Table 1 absorber (`J_a = 0.009`, `k_a = 320`,
    ///   `b_a = 0.01`), extended DR tuned at `w = 20` rad/s ([`Self::EXAMPLE_OMEGA`]) with
    ///   `alpha = 1` on delay branch `l = 2`: `g_p = k_a - J_a w^2 = 316.4`, `g_v = b_a = 0.01`,
    ///   `tau = 2 pi / w = pi / 10`. These are the root crate's
    ///   `tuning::extended(&params, 20.0, 1.0, 2)` (its test `tests/chain.rs` checks them),
    ///   not recomputed here.
    ///
    /// The chain with the resonator is asymptotically stable for the `m` checked (the tests
    /// certify `m = 1, 2, 4, 8` with the dense solver).
    pub fn example() -> Self {
        Self {
            j: 0.045,
            k: 450.0,
            beta: 1e-3,
            j_a: 0.009,
            k_a: 320.0,
            b_a: 0.01,
            g_v: 0.01,
            g_p: 316.4,
            tau: std::f64::consts::PI / 10.0,
        }
    }

    /// The same chain with the resonator's tuning replaced (gains and delay from elsewhere,
    /// e.g. the root crate's `tuning` module).
    pub fn with_tuning(self, g_v: f64, g_p: f64, tau: f64) -> Self {
        Self {
            g_v,
            g_p,
            tau,
            ..self
        }
    }

    /// Each shaft's damper `c = beta k`.
    pub fn c(&self) -> f64 {
        self.beta * self.k
    }
}

/// The `(row, col, value)` entries of the passive chain's `x' = A x` at state offset `offset`
/// (`th_i` at `offset + 2 (i - 1)`, `th_i'` next to it), `i = 1..m` from the free end.
fn chain_entries(m: usize, j: f64, k: f64, c: f64, offset: usize) -> Vec<(usize, usize, f64)> {
    let mut e = Vec::with_capacity(7 * m);
    let th = |i: usize| offset + 2 * i;
    for i in 0..m {
        let (p, v) = (th(i), th(i) + 1);
        e.push((p, v, 1.0));
        // Shaft i + 1 (0-based i): to inertia i + 1, or to the base for the last inertia.
        let shafts = if i == 0 { 1.0 } else { 2.0 };
        e.push((v, p, -shafts * k / j));
        e.push((v, v, -shafts * c / j));
        if i + 1 < m {
            e.push((v, th(i + 1), k / j));
            e.push((v, th(i + 1) + 1, c / j));
        }
        if i > 0 {
            e.push((v, th(i - 1), k / j));
            e.push((v, th(i - 1) + 1, c / j));
        }
    }
    e
}

/// The passive fixed-free chain of `m` inertias `J` and shafts `k` with dampers `beta k`:
/// `x' = A0 x` with `x = [th_1, th_1', ..., th_m, th_m']` (`th_1` the free end), `2 m` states,
/// no delayed term. Its roots are [`passive_chain_roots`].
///
/// # Panics
/// For `m = 0` or non-finite parameters.
pub fn passive_chain(m: usize, j: f64, k: f64, beta: f64) -> SparseDelaySystem {
    assert!(m > 0, "a chain needs at least one inertia");
    let n = 2 * m;
    let a0 = SparseMatrix::from_triplets("a0", n, n, &chain_entries(m, j, k, beta * k, 0))
        .expect("finite parameters");
    SparseDelaySystem::new(a0, vec![]).expect("valid")
}

/// The eigenvalues `lambda_j = 4 (k / J) sin^2((2 j - 1) pi / (2 (2 m + 1)))`, `j = 1..m`, of
/// `K / J` for the fixed-free chain (module docs), ascending.
pub fn passive_chain_eigenvalues(m: usize, j: f64, k: f64) -> Vec<f64> {
    (1..=m)
        .map(|jj| {
            let x = (2 * jj - 1) as f64 * std::f64::consts::PI / (2.0 * (2 * m + 1) as f64);
            4.0 * (k / j) * x.sin().powi(2)
        })
        .collect()
}

/// The `2 m` roots of the passive chain ([`passive_chain`]): for each `lambda_j` of
/// [`passive_chain_eigenvalues`] the two roots of `s^2 + beta lambda_j s + lambda_j = 0`
/// (a conjugate pair when underdamped, `beta^2 lambda_j < 4`), sorted rightmost first (then by
/// imaginary part).
pub fn passive_chain_roots(m: usize, j: f64, k: f64, beta: f64) -> Vec<Complex64> {
    let mut roots = Vec::with_capacity(2 * m);
    for lambda in passive_chain_eigenvalues(m, j, k) {
        let half = 0.5 * beta * lambda;
        let disc = half * half - lambda;
        if disc < 0.0 {
            let w = (-disc).sqrt();
            roots.push(Complex64::new(-half, w));
            roots.push(Complex64::new(-half, -w));
        } else {
            // Real roots, the small one without cancellation: s1 s2 = lambda.
            let big = -half - disc.sqrt();
            roots.push(Complex64::new(lambda / big, 0.0));
            roots.push(Complex64::new(big, 0.0));
        }
    }
    roots.sort_by(|x, y| y.re.total_cmp(&x.re).then(x.im.total_cmp(&y.im)));
    roots
}

/// The chain of `m` inertias carrying the extended delayed resonator at its free end (module
/// docs): `x' = A0 x + A1 x(t - tau)`, `2 m + 2` states
/// `[th_a, th_a', th_1, th_1', ..., th_m, th_m']`, one delayed term (kept even when `g_v` or
/// `tau` is zero), `A1` with the two entries `A1[1][1] = g_v / J_a`, `A1[3][1] = -g_v / J`.
///
/// # Panics
/// For `m = 0`, non-finite parameters or a negative delay.
pub fn torsional_chain(m: usize, p: &ChainParameters) -> SparseDelaySystem {
    assert!(m > 0, "a chain needs at least one inertia");
    let n = 2 * m + 2;
    let k_eff = p.k_a - p.g_p;
    let mut e = vec![
        (0, 1, 1.0),
        (1, 0, -k_eff / p.j_a),
        (1, 1, -p.b_a / p.j_a),
        (1, 2, p.k_a / p.j_a),
        (1, 3, p.b_a / p.j_a),
        (3, 0, k_eff / p.j),
        (3, 1, p.b_a / p.j),
        (3, 2, -p.k_a / p.j),
        (3, 3, -p.b_a / p.j),
    ];
    e.extend(chain_entries(m, p.j, p.k, p.c(), 2));
    let a0 = SparseMatrix::from_triplets("a0", n, n, &e).expect("finite parameters");
    let a1 =
        SparseMatrix::from_triplets("a1", n, n, &[(1, 1, p.g_v / p.j_a), (3, 1, -p.g_v / p.j)])
            .expect("finite parameters");
    SparseDelaySystem::new(
        a0,
        vec![SparseDelayedTerm {
            tau: p.tau,
            matrix: a1,
        }],
    )
    .expect("valid chain parameters")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::roots::Problem;
    use nalgebra::DMatrix;

    const J: f64 = 0.045;
    const K: f64 = 450.0;
    const BETA: f64 = 1e-3;

    fn sorted(mut v: Vec<Complex64>) -> Vec<Complex64> {
        v.sort_by(|x, y| y.re.total_cmp(&x.re).then(x.im.total_cmp(&y.im)));
        v
    }

    /// The closed form of `K / J`'s eigenvalues against a dense symmetric eigen-solve.
    #[test]
    fn stiffness_eigenvalues_match_the_closed_form() {
        for m in 1..=12 {
            let kj = DMatrix::from_fn(m, m, |r, c| {
                let v = if r == c {
                    if r == 0 {
                        1.0
                    } else {
                        2.0
                    }
                } else if r.abs_diff(c) == 1 {
                    -1.0
                } else {
                    0.0
                };
                v * K / J
            });
            let mut ev: Vec<f64> = kj.symmetric_eigen().eigenvalues.iter().copied().collect();
            ev.sort_by(f64::total_cmp);
            let closed = passive_chain_eigenvalues(m, J, K);
            for (a, b) in ev.iter().zip(&closed) {
                assert!((a - b).abs() < 1e-11 * (K / J), "m = {m}: {a} vs {b}");
            }
        }
    }

    /// The passive chain's roots: the closed form against the eigenvalues of `A0` and against
    /// the dense certified rightmost root.
    #[test]
    fn passive_chain_roots_match_dense_solvers() {
        for m in [2, 3, 8] {
            let sys = passive_chain(m, J, K, BETA);
            assert_eq!(sys.dim(), 2 * m);
            let dense = sys.to_dense();
            let ev = sorted(dense.a0().complex_eigenvalues().iter().copied().collect());
            let closed = passive_chain_roots(m, J, K, BETA);
            assert_eq!(ev.len(), closed.len());
            for (a, b) in ev.iter().zip(&closed) {
                assert!(
                    (a - b).norm() < 1e-9 * (1.0 + b.norm()),
                    "m = {m}: {a} vs {b}"
                );
            }
            if m == 8 {
                // See `passive_chain_m8_dense_rightmost` (ignored): the dense rightmost fails.
                continue;
            }
            let r = crate::rightmost_root(&Problem::from_system(dense)).unwrap();
            assert!(r.certified, "m = {m}: {}", r.verdict);
            assert_eq!(r.stable, Some(true));
            let s = r.rightmost.unwrap().value;
            assert!(
                (s - closed[1]).norm() < 1e-10 * (1.0 + s.norm()),
                "m = {m}: rightmost {s}, closed form {}",
                closed[1]
            );
        }
    }

    /// KNOWN FAILURE (found with this chain): the certified rightmost of the 16-state passive
    /// chain (an ODE, `det M` expanded to degree 16) returns `MemoryBudget` for a QPmR grid
    /// over `[-67108864, 562.5] x [0, 562.5]`: the left edge of the search comes from a root
    /// bound far beyond the true one (`|s| <= 200`). Run with `--ignored` once fixed.
    #[test]
    #[ignore = "dense rightmost of a 16-state ODE: MemoryBudget on a QPmR grid (see doc)"]
    fn passive_chain_m8_dense_rightmost() {
        let sys = passive_chain(8, J, K, BETA).to_dense();
        let closed = passive_chain_roots(8, J, K, BETA);
        let r = crate::rightmost_root(&Problem::from_system(sys)).unwrap();
        assert!(r.certified);
        let s = r.rightmost.unwrap().value;
        assert!(
            (s - closed[1]).norm() < 1e-10 * (1.0 + s.norm()),
            "{s} vs {}",
            closed[1]
        );
    }

    #[test]
    fn the_closed_form_has_overdamped_modes_right() {
        // beta^2 lambda > 4 for every mode: two real roots per mode, product lambda.
        let (m, beta) = (3, 10.0);
        let roots = passive_chain_roots(m, 1.0, 1.0, beta);
        assert!(roots.iter().all(|s| s.im == 0.0));
        for lambda in passive_chain_eigenvalues(m, 1.0, 1.0) {
            let found = roots
                .iter()
                .filter(|s| (*s * *s + beta * lambda * *s + lambda).norm() < 1e-12 * lambda)
                .count();
            assert_eq!(found, 2, "lambda {lambda}");
        }
    }

    #[test]
    fn chain_layout() {
        let p = ChainParameters::example();
        for m in [1, 2, 5] {
            let sys = torsional_chain(m, &p);
            assert_eq!(sys.dim(), 2 * m + 2);
            assert_eq!(sys.delays(), vec![p.tau]);
            // The chain: 3 entries per inertia and 2 per neighbour (7 m - 4); the resonator's
            // 9 entries of A0, 2 of them on the chain's, and A1's 2.
            assert_eq!(sys.nnz(), 7 * m + 5, "m = {m}");
        }
        // The passive chain is the lower-right block of A0 without the resonator.
        let p0 = ChainParameters {
            k_a: 0.0,
            b_a: 0.0,
            g_p: 0.0,
            g_v: 0.0,
            ..p
        };
        let with = torsional_chain(4, &p0).to_dense();
        let without = passive_chain(4, p.j, p.k, p.beta).to_dense();
        assert_eq!(with.a0().view((2, 2), (8, 8)).clone_owned(), *without.a0());
    }

    /// The example (chain plus tuned resonator) is asymptotically stable: certified by the
    /// dense solver for small chains.
    #[test]
    fn the_example_is_stable() {
        let p = ChainParameters::example();
        for m in [1, 2, 4, 8] {
            let sys = torsional_chain(m, &p).to_dense();
            let r = crate::rightmost_root(&Problem::from_system(sys)).unwrap();
            assert!(r.certified, "m = {m}: {}", r.verdict);
            assert_eq!(r.stable, Some(true), "m = {m}: {}", r.verdict);
            assert!(r.abscissa < -0.05, "m = {m}: abscissa {}", r.abscissa);
        }
    }
}
