//! Value parsers shared by the subcommands: enumerated names (so that `--help` lists them and
//! clap rejects anything else with status 2) and comma-separated lists split by clap.
//!
//! The names come from the crates that own them: [`spectral::roots::registry`] for the root
//! finders and [`integrators::registry`] for the integrators (each with its one-line
//! description, which `--help` prints), [`VARIANT_NAMES`] for the absorber's feedback law.

use clap::builder::{PossibleValuesParser, TypedValueParser};

use crate::tuning::Variant;

/// The names `--variant` accepts, in the order `--help` lists them.
pub(crate) const VARIANT_NAMES: [&str; 3] = ["classical", "extended", "passive"];

/// The names `abscissa --method` accepts (`auto` is the spectral method).
pub(crate) const ABSCISSA_METHOD_NAMES: [&str; 3] = ["auto", "spectral", "qpmr"];

/// `--variant classical|extended|passive`.
pub(crate) fn variant() -> impl TypedValueParser<Value = Variant> {
    PossibleValuesParser::new(VARIANT_NAMES).try_map(|s| s.parse::<Variant>())
}

/// `roots --method`: one of the root finders of the `spectral` crate.
pub(crate) fn finder() -> PossibleValuesParser {
    PossibleValuesParser::new(
        spectral::roots::registry()
            .iter()
            .map(|e| clap::builder::PossibleValue::new(e.name).help(e.about)),
    )
}

/// `abscissa --method`.
pub(crate) fn abscissa_method() -> PossibleValuesParser {
    PossibleValuesParser::new(ABSCISSA_METHOD_NAMES)
}

/// `simulate --method`: one of the integrators of the `integrators` crate.
pub(crate) fn integrator() -> PossibleValuesParser {
    PossibleValuesParser::new(
        integrators::registry()
            .iter()
            .map(|e| clap::builder::PossibleValue::new(e.name).help(e.about)),
    )
}

/// Checks the length of a list that clap split at commas, naming the argument and its shape.
pub(crate) fn exactly<'a>(
    values: &'a [f64],
    n: usize,
    arg: &str,
    shape: &str,
) -> Result<&'a [f64], super::CliError> {
    if values.len() == n {
        Ok(values)
    } else {
        Err(super::CliError::input(format!(
            "{arg}: expected {shape} ({n} comma-separated numbers), found {} number{}",
            values.len(),
            if values.len() == 1 { "" } else { "s" }
        )))
    }
}
