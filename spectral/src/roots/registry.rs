//! The registry of root finders: one row per finder, from which the command line's `--method`
//! values, its error messages, the docs tables and the test loops come. Adding a finder is one
//! file (under [`super::finders`] or [`super::composite`]) and one row here.

use super::{AutoFinder, NewtonFinder, Qpmr, RootFinder, SpectralFinder};
use crate::error::SpectralError;

/// One built-in finder.
#[derive(Debug, Clone, Copy)]
pub struct FinderEntry {
    /// Its name, as accepted by [`finder_by_name`] and `dde roots --method`.
    pub name: &'static str,
    /// One line on what it does.
    pub about: &'static str,
    /// The finder with default options.
    pub build: fn() -> Box<dyn RootFinder>,
}

const FINDERS: &[FinderEntry] = &[
    FinderEntry {
        name: "auto",
        about: "spectral when its estimated cost is small and the problem is retarded, QPmR otherwise",
        build: || Box::new(AutoFinder),
    },
    FinderEntry {
        name: "qpmr",
        about: "quasi-polynomial mapping: Re h = 0 contours on a grid, Im h sign changes, Newton polish",
        build: || Box::new(Qpmr::default()),
    },
    FinderEntry {
        name: "spectral",
        about: "Chebyshev collocation of the infinitesimal generator, Newton polish (retarded problems)",
        build: || Box::new(SpectralFinder::default()),
    },
    FinderEntry {
        name: "newton",
        about: "Newton's method from a coarse collocation or QPmR pass (or from given guesses)",
        build: || Box::new(NewtonFinder::default()),
    },
];

/// Every built-in finder, in the order the command line lists them.
pub fn registry() -> &'static [FinderEntry] {
    FINDERS
}

/// The names of the built-in finders.
pub fn finder_names() -> Vec<&'static str> {
    FINDERS.iter().map(|f| f.name).collect()
}

/// A built-in finder with default options, by name (case-insensitive).
///
/// # Errors
/// [`SpectralError::UnknownMethod`] for a name not in the [`registry()`].
pub fn finder_by_name(name: &str) -> Result<Box<dyn RootFinder>, SpectralError> {
    FINDERS
        .iter()
        .find(|f| f.name.eq_ignore_ascii_case(name))
        .map(|f| (f.build)())
        .ok_or_else(|| SpectralError::UnknownMethod(name.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_row_builds_a_finder_of_its_own_name() {
        for f in registry() {
            assert_eq!((f.build)().name(), f.name);
            assert_eq!(
                finder_by_name(&f.name.to_uppercase()).unwrap().name(),
                f.name
            );
        }
        assert!(matches!(
            finder_by_name("bisection"),
            Err(SpectralError::UnknownMethod(_))
        ));
    }
}
