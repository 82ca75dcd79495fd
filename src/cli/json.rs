//! The shape every `--json` output shares (docs/cli.md, "JSON output"; one JSON Schema per
//! subcommand in `docs/schemas/`).
//!
//! Each object carries `schema_version` ([`SCHEMA_VERSION`], raised when a field changes
//! meaning or shape), `command` (the subcommand) and `units` (field name to unit; `1` for a
//! dimensionless number, `s` the time unit of the problem file, seconds for a resonator).
//! Regions are `{re_min, re_max, im_min, im_max}`, ranges `{min, max, points}`, complex numbers
//! `{re, im}`, and `stats` always holds `wall_time_s`.

use serde_json::{json, Map, Value};
use spectral::roots::Region;

/// The version of the JSON outputs' schema.
pub(crate) const SCHEMA_VERSION: u64 = 1;

/// Units of `dde tune --json`.
pub(crate) const TUNE_UNITS: &[(&str, &str)] = &[
    ("freq_hz", "Hz"),
    ("omega", "rad/s"),
    ("wbar", "1"),
    ("alpha", "1"),
    ("g_p", "N m/rad"),
    ("g_v", "N m s/rad"),
    ("tau", "s"),
    ("wall_time_s", "s"),
];

/// Units of `dde show --json`.
pub(crate) const SHOW_UNITS: &[(&str, &str)] = &[
    ("delays", "s"),
    ("quasi_polynomial.delays", "s"),
    ("wall_time_s", "s"),
];

/// Units of `dde roots --json` and `dde abscissa --json`.
pub(crate) const ROOTS_UNITS: &[(&str, &str)] = &[
    ("re", "1/s"),
    ("im", "rad/s"),
    ("region", "1/s (real part), rad/s (imaginary part)"),
    ("error", "1/s"),
    ("cluster_radius", "1/s"),
    ("residual", "1 (relative to the scale of h)"),
    (
        "sensitivity",
        "ds/dp: 1/s (re) and rad/s (im) per unit of the parameter",
    ),
    ("abscissa", "1/s"),
    ("abscissa_error", "1/s"),
    ("chain_bound", "1/s"),
    ("strong_chain_bound", "1/s"),
    ("strong_abscissa", "1/s"),
    ("strong_abscissa_error", "1/s"),
    ("wall_time_s", "s"),
];

/// Units of `dde simulate --json`.
pub(crate) const SIMULATE_UNITS: &[(&str, &str)] = &[
    ("t_end", "s"),
    (
        "final_state",
        "the states' units (rad and rad/s for a resonator)",
    ),
    ("wall_time_s", "s"),
];

/// Units of `dde sweep --json`.
pub(crate) const SWEEP_UNITS: &[(&str, &str)] = &[
    ("wbar", "1"),
    ("alpha", "1"),
    ("abscissa", "1/s"),
    ("tau", "s"),
    ("re", "1/s"),
    ("im", "rad/s"),
    ("wall_time_s", "s"),
    ("points_wall_time_s", "s"),
    ("refine_wall_time_s", "s"),
];

/// Units of `dde sweep FILE --vary --json` (the parameter's own unit is the problem file's).
pub(crate) const STUDY_SWEEP_UNITS: &[(&str, &str)] = &[
    ("value", "the parameter's unit"),
    ("abscissa", "1/s"),
    ("abscissa_error", "1/s"),
    ("re", "1/s"),
    ("im", "rad/s"),
    ("omega", "rad/s"),
    ("speed", "1/s per unit of the parameter"),
];

/// Units of `dde chart --json`.
pub(crate) const CHART_UNITS: &[(&str, &str)] = &[
    ("x", "the x parameter's unit"),
    ("y", "the y parameter's unit"),
    ("abscissa", "1/s"),
    ("boundaries.points", "[x, y, omega in rad/s]"),
];

/// Units of `dde equilibrium --json`.
pub(crate) const EQUILIBRIUM_UNITS: &[(&str, &str)] = &[
    ("state", "the states' units"),
    (
        "residual",
        "the equations' units (max norm of f at the state)",
    ),
];

/// Units of `dde continue --json`.
pub(crate) const CONTINUE_UNITS: &[(&str, &str)] = &[
    ("parameter", "the parameter's unit"),
    ("state", "the states' units"),
    (
        "residual",
        "the equations' units (max norm of f at the state)",
    ),
    ("abscissa", "1/s"),
    ("abscissa_error", "1/s"),
    ("omega", "rad/s"),
    (
        "lyapunov",
        "1 (Re c1 / omega with a unit critical eigenvector)",
    ),
    ("wall_time_s", "s"),
];

/// Units of `dde orbits --json`.
pub(crate) const ORBITS_UNITS: &[(&str, &str)] = &[
    ("parameter", "the parameter's unit"),
    ("period", "s"),
    ("max", "the states' units"),
    ("min", "the states' units"),
    ("multipliers", "1"),
    ("omega", "rad/s"),
    ("wall_time_s", "s"),
];

/// Units of `dde margin --json`.
pub(crate) const MARGIN_UNITS: &[(&str, &str)] = &[
    ("value", "the parameter's unit"),
    ("interval", "the parameter's unit"),
    ("abscissa", "1/s"),
    ("omega", "rad/s"),
    ("speed", "1/s per unit of the parameter"),
    ("grid_spacing", "the parameter's unit"),
    ("wall_time_s", "s"),
];

/// Adds `schema_version`, `command` and `units` to a subcommand's object.
pub(crate) fn document(command: &str, units: &[(&str, &str)], mut body: Value) -> Value {
    let units: Map<String, Value> = units
        .iter()
        .map(|(k, u)| ((*k).to_string(), Value::from(*u)))
        .collect();
    if let Value::Object(map) = &mut body {
        map.insert("schema_version".into(), json!(SCHEMA_VERSION));
        map.insert("command".into(), json!(command));
        map.insert("units".into(), Value::Object(units));
    }
    body
}

/// A rectangle of the complex plane.
pub(crate) fn region(r: &Region) -> Value {
    json!({"re_min": r.re_min, "re_max": r.re_max, "im_min": r.im_min, "im_max": r.im_max})
}

/// An evenly spaced range of a parameter.
pub(crate) fn range(min: f64, max: f64, points: usize) -> Value {
    json!({"min": min, "max": max, "points": points})
}

/// `stats`: `wall_time_s` first, then the subcommand's counters.
pub(crate) fn stats(wall_time_s: f64, counters: Value) -> Value {
    let mut map = Map::new();
    map.insert("wall_time_s".into(), json!(wall_time_s));
    if let Value::Object(c) = counters {
        map.extend(c);
    }
    Value::Object(map)
}

/// Notes as a reader should see them: a count the finders wrote with Rust's debug formatting
/// (`Some(3)`, `None`) becomes `3` or `unknown`.
pub(crate) fn notes(notes: &[String]) -> Vec<String> {
    notes.iter().map(|n| plain_note(n)).collect()
}

fn plain_note(note: &str) -> String {
    let mut out = String::with_capacity(note.len());
    let mut rest = note;
    while !rest.is_empty() {
        if let Some(tail) = rest.strip_prefix("Some(") {
            if let Some(close) = tail.find(')') {
                out.push_str(&tail[..close]);
                rest = &tail[close + 1..];
                continue;
            }
        }
        if rest.starts_with("None") && !rest[4..].starts_with(|c: char| c.is_alphanumeric()) {
            out.push_str("unknown");
            rest = &rest[4..];
            continue;
        }
        let c = rest.chars().next().unwrap_or_default();
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::plain_note;

    #[test]
    fn debug_counts_become_plain_numbers() {
        assert_eq!(
            plain_note("count Some(3) but roots sum to 2"),
            "count 3 but roots sum to 2"
        );
        assert_eq!(
            plain_note("argument principle counts None, no roots computed"),
            "argument principle counts unknown, no roots computed"
        );
        assert_eq!(plain_note("Nonetheless Some"), "Nonetheless Some");
    }
}
