//! The table of integrators: one row `{name, about, build}` per method, from which
//! [`integrator_by_name`], [`INTEGRATOR_NAMES`], the command line's `--method` values and the
//! test loops come. Adding an integrator is its file and one row here.

use crate::{DdeIntegrator, Dop853, Dp54, IntegratorError, MethodOfSteps, Rk4Hermite};

/// One integrator of the [`registry`].
#[derive(Debug, Clone, Copy)]
pub struct IntegratorEntry {
    /// The name (`dde simulate --method NAME`), equal to [`DdeIntegrator::name`].
    pub name: &'static str,
    /// One line on what it is.
    pub about: &'static str,
    /// Builds it.
    pub build: fn() -> Box<dyn DdeIntegrator>,
}

const REGISTRY: &[IntegratorEntry] = &[
    IntegratorEntry {
        name: "rk4-hermite",
        about: "classical RK4, fixed step dt, cubic Hermite history; order 4",
        build: || Box::new(Rk4Hermite),
    },
    IntegratorEntry {
        name: "method-of-steps",
        about: "method of steps with Dormand-Prince 5(4), adaptive (rtol/atol); order 5",
        build: || Box::new(MethodOfSteps(Dp54)),
    },
    IntegratorEntry {
        name: "method-of-steps-dop853",
        about: "method of steps with Dormand-Prince 8(5,3), adaptive (rtol/atol); order 8",
        build: || Box::new(MethodOfSteps(Dop853)),
    },
];

/// Every integrator, in the order of [`INTEGRATOR_NAMES`].
pub fn registry() -> &'static [IntegratorEntry] {
    REGISTRY
}

const NAMES: [&str; REGISTRY.len()] = {
    let mut names = [""; REGISTRY.len()];
    let mut i = 0;
    while i < REGISTRY.len() {
        names[i] = REGISTRY[i].name;
        i += 1;
    }
    names
};

/// The names accepted by [`integrator_by_name`], from the [`registry`].
pub const INTEGRATOR_NAMES: &[&str] = &NAMES;

/// The integrator called `name` (one of [`INTEGRATOR_NAMES`]).
///
/// # Errors
/// [`IntegratorError::UnknownIntegrator`], listing the known names.
pub fn integrator_by_name(name: &str) -> Result<Box<dyn DdeIntegrator>, IntegratorError> {
    REGISTRY
        .iter()
        .find(|e| e.name == name)
        .map(|e| (e.build)())
        .ok_or_else(|| IntegratorError::UnknownIntegrator {
            name: name.to_string(),
            known: INTEGRATOR_NAMES.join(", "),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_row_builds_the_integrator_of_its_name() {
        // The built-in methods come first; a new row adds to the list without editing this.
        assert_eq!(
            INTEGRATOR_NAMES[..3],
            ["rk4-hermite", "method-of-steps", "method-of-steps-dop853"]
        );
        assert_eq!(INTEGRATOR_NAMES.len(), registry().len());
        for (e, name) in registry().iter().zip(INTEGRATOR_NAMES) {
            assert_eq!((e.build)().name(), e.name);
            assert_eq!(e.name, *name);
            assert!(integrator_by_name(name).is_ok());
        }
        let err = integrator_by_name("euler").err().unwrap();
        assert!(
            err.to_string().contains("rk4-hermite, method-of-steps"),
            "{err}"
        );
    }
}
