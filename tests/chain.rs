//! The torsional chain of `spectral::testing` against this crate's model: for `m = 1` it is
//! the coupled system of `torsional_dr::coupled` (same state order, same `A0` and `A1`), and
//! `ChainParameters::example()`'s resonator is this crate's extended tuning at 20 rad/s.

use spectral::testing::{torsional_chain, ChainParameters};
use torsional_dr::coupled::CoupledSystem;
use torsional_dr::params::Parameters;
use torsional_dr::tuning;

fn table_1_absorber(p: &ChainParameters) -> Parameters {
    Parameters {
        k_a: p.k_a,
        b_a: p.b_a,
        j_a: p.j_a,
        k_1: p.k,
        b_1: p.beta * p.k,
        j_1: p.j,
    }
}

/// The example's gains and delay are `tuning::extended(.., 20 rad/s, alpha = 1, l = 2)` (to
/// rounding: the example writes `316.4` and `pi / 10`).
#[test]
fn the_example_is_the_crates_extended_tuning() {
    let p = ChainParameters::example();
    let params = table_1_absorber(&p);
    assert_eq!(
        (params.k_a, params.b_a, params.j_a),
        (
            Parameters::TABLE_1.k_a,
            Parameters::TABLE_1.b_a,
            Parameters::TABLE_1.j_a
        )
    );
    let t = tuning::extended(&params, ChainParameters::EXAMPLE_OMEGA, 1.0, 2).unwrap();
    let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * b.abs();
    assert!(close(p.g_p, t.g_p), "g_p {} vs {}", p.g_p, t.g_p);
    assert!(close(p.g_v, t.g_v), "g_v {} vs {}", p.g_v, t.g_v);
    assert!(close(p.tau, t.tau), "tau {} vs {}", p.tau, t.tau);
}

/// For `m = 1` the chain is the coupled system with `J_1 = J`, `k_1 = k`, `b_1 = beta k`:
/// the same matrices entry by entry, for the example and for other tunings.
#[test]
fn a_chain_of_one_inertia_is_the_coupled_system() {
    let base = ChainParameters::example();
    let params = table_1_absorber(&base);
    for (omega, alpha) in [(20.0, 1.0), (35.0, 0.7), (150.0, 1.3)] {
        let t = tuning::extended(&params, omega, alpha, 2).unwrap();
        let p = base.with_tuning(t.g_v, t.g_p, t.tau);
        let chain = torsional_chain(1, &p).to_dense();
        let coupled = CoupledSystem::new(params, t);
        assert_eq!(chain.dim(), 4);
        assert_eq!(chain.delays(), vec![t.tau]);
        let (a0, a1) = (coupled.a0(), coupled.a1());
        for i in 0..4 {
            for j in 0..4 {
                let (x, y) = (chain.a0()[(i, j)], a0[(i, j)]);
                assert!(
                    (x - y).abs() <= 1e-15 * y.abs().max(1.0),
                    "omega {omega}: A0[{i}][{j}] {x} vs {y}"
                );
                assert_eq!(
                    chain.delayed()[0].matrix[(i, j)],
                    a1[(i, j)],
                    "A1[{i}][{j}]"
                );
            }
        }
    }
}
