//! The outside finder passes the same public harness as the built-in ones.

use outside_finder::LatticeNewton;
use spectral::testing::check_root_finder;

#[test]
fn lattice_newton_passes_the_public_harness() {
    let report = check_root_finder(&LatticeNewton::default());
    println!("{report}");
    assert!(report.outcomes.iter().all(|o| !o.not_applicable));
}
