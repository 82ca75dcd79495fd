//! Every built-in finder of the registry passes the public harness
//! (`spectral::testing::check_root_finder`) on the gallery of problems with known roots.

use spectral::roots::registry;
use spectral::testing::{check_root_finder, gallery};

#[test]
fn every_registered_finder_passes_the_gallery() {
    for entry in registry() {
        let finder = (entry.build)();
        let report = check_root_finder(finder.as_ref());
        println!("{report}");
        // Only spectral collocation may decline a problem, and only the neutral one.
        for o in &report.outcomes {
            if o.not_applicable {
                assert_eq!(entry.name, "spectral", "{report}");
                assert!(o.problem.contains("neutral"), "{report}");
            }
        }
    }
    assert!(gallery().len() >= 6);
}

/// The harness fails a finder that breaks the promise: one that drops a root and still claims
/// a certificate, and one whose error discs do not hold the roots they stand for.
#[test]
fn the_harness_fails_finders_that_lie() {
    use spectral::roots::{Problem, Qpmr, Region, RootFinder, RootsResult};
    use spectral::testing::evaluate_root_finder;
    use spectral::{Complex64, SpectralError};

    struct Dropping;
    impl RootFinder for Dropping {
        fn name(&self) -> &str {
            "dropping"
        }
        fn find(&self, p: &Problem, r: &Region) -> Result<RootsResult, SpectralError> {
            let mut res = Qpmr::default().find(p, r)?;
            res.roots.pop();
            Ok(res)
        }
    }
    struct Overconfident;
    impl RootFinder for Overconfident {
        fn name(&self) -> &str {
            "overconfident"
        }
        fn find(&self, p: &Problem, r: &Region) -> Result<RootsResult, SpectralError> {
            let mut res = Qpmr::default().find(p, r)?;
            for root in &mut res.roots {
                root.value += Complex64::new(1e-6, 0.0);
            }
            Ok(res)
        }
    }
    let report = evaluate_root_finder(&Dropping);
    assert!(
        report.outcomes.iter().all(|o| o.failure.is_some()),
        "{report}"
    );
    // A shift of 1e-6 leaves the known roots outside every simple root's disc; only the double
    // root's cluster disc is wider than that (and then still holds both roots).
    let report = evaluate_root_finder(&Overconfident);
    let failed = report
        .outcomes
        .iter()
        .filter(|o| o.failure.is_some())
        .count();
    assert_eq!(failed, report.outcomes.len() - 1, "{report}");
    assert!(!report.passed());
}
