//! Problem files: one TOML section describing a delay system (`docs/cli.md`, "Problem files").
//!
//! ```toml
//! [quasi_polynomial]            # h(s) = sum_j p_j(s) exp(-s tau_j), ascending powers of s
//! delays = [0.0, 1.0]
//! coefficients = [[0.0, 1.0], [1.0]]
//! ```
//! ```toml
//! [linear_system]               # x'(t) = A0 x(t) + sum_k A_k x(t - tau_k)
//! a0 = [[0.0, 1.0], [-4.0, -0.2]]
//! [[linear_system.delayed]]
//! tau = 1.3
//! a = [[0.0, 0.0], [0.0, 0.3]]
//! ```
//! ```toml
//! [resonator]                   # the paper's coupled system, Table 1 unless overridden
//! variant = "extended"          # "classical", "extended" or "passive"
//! freq_hz = 15.0                # or wbar = 0.5; exactly one of the two
//! alpha = 1.0                   # default 1
//! branch = 2                    # default 2, the paper's choice
//! params = { k_a = 320.0 }      # any of k_a, b_a, j_a, k_1, b_1, j_1
//! ```
//! An optional `[simulation]` table gives `history` (a constant initial state, default zeros)
//! and, for a resonator, `forcing_amplitude` (N m, default 1) of `f = F sin(w t)`.
//!
//! Unknown fields, wrong types, non-finite numbers, negative inertias or delays and mismatched
//! sizes are errors naming the file and the field.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use nalgebra::DMatrix;
use serde::Deserialize;
use spectral::{DelayedTerm, LinearDelaySystem, QuasiPolynomial};

use crate::coupled::CoupledSystem;
use crate::error::{ModelError, ProblemError};
use crate::params::Parameters;
use crate::tuning::{self, Variant};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    quasi_polynomial: Option<RawQuasiPolynomial>,
    linear_system: Option<RawLinearSystem>,
    resonator: Option<RawResonator>,
    simulation: Option<RawSimulation>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawQuasiPolynomial {
    delays: Vec<f64>,
    coefficients: Vec<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLinearSystem {
    a0: Vec<Vec<f64>>,
    #[serde(default)]
    delayed: Vec<RawDelayed>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDelayed {
    tau: f64,
    a: Vec<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawResonator {
    variant: Variant,
    freq_hz: Option<f64>,
    wbar: Option<f64>,
    #[serde(default = "default_alpha")]
    alpha: f64,
    #[serde(default = "default_branch")]
    branch: u32,
    #[serde(default)]
    params: Parameters,
}

fn default_alpha() -> f64 {
    1.0
}

fn default_branch() -> u32 {
    2
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSimulation {
    history: Option<Vec<f64>>,
    forcing_amplitude: Option<f64>,
}

/// What a problem file describes.
#[derive(Debug, Clone)]
pub enum ProblemKind {
    /// A characteristic quasi-polynomial given directly.
    QuasiPolynomial(QuasiPolynomial),
    /// A linear delay system.
    LinearSystem(LinearDelaySystem),
    /// The paper's coupled absorber + primary system.
    Resonator(CoupledSystem),
}

/// Settings of the optional `[simulation]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationSettings {
    /// Constant initial history; `None` means zeros.
    pub history: Option<Vec<f64>>,
    /// Amplitude `F` [N m] of the forcing `F sin(w t)` of a resonator problem.
    pub forcing_amplitude: f64,
}

/// A validated problem file.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The file it was read from.
    pub path: PathBuf,
    /// The system it describes.
    pub kind: ProblemKind,
    /// The `[simulation]` table.
    pub simulation: SimulationSettings,
}

impl Problem {
    /// Reads and validates a problem file.
    ///
    /// # Errors
    /// A [`ProblemError`] naming the file and the field.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, ProblemError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ProblemError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Self::from_toml(&text, path)
    }

    /// Parses and validates problem-file text; `path` is used in error messages.
    ///
    /// # Errors
    /// A [`ProblemError`] naming the file and the field.
    pub fn from_toml(text: &str, path: impl AsRef<Path>) -> Result<Self, ProblemError> {
        let file = path.as_ref().to_path_buf();
        let raw: RawFile = toml::from_str(text).map_err(|e| ProblemError::Syntax {
            file: file.clone(),
            message: e.to_string().trim_end().to_string(),
        })?;
        let invalid = |field: String, message: String| ProblemError::Invalid {
            file: file.clone(),
            field,
            message,
        };
        let sections: Vec<&str> = [
            raw.quasi_polynomial.as_ref().map(|_| "[quasi_polynomial]"),
            raw.linear_system.as_ref().map(|_| "[linear_system]"),
            raw.resonator.as_ref().map(|_| "[resonator]"),
        ]
        .into_iter()
        .flatten()
        .collect();
        if sections.len() != 1 {
            return Err(ProblemError::Sections {
                file: file.clone(),
                found: if sections.is_empty() {
                    "none".into()
                } else {
                    sections.join(", ")
                },
            });
        }
        let kind = if let Some(qp) = raw.quasi_polynomial {
            ProblemKind::QuasiPolynomial(parse_quasi_polynomial(qp, &invalid)?)
        } else if let Some(ls) = raw.linear_system {
            ProblemKind::LinearSystem(parse_linear_system(ls, &invalid)?)
        } else if let Some(r) = raw.resonator {
            ProblemKind::Resonator(parse_resonator(r, &invalid)?)
        } else {
            unreachable!("exactly one section is present")
        };
        let sim = raw.simulation.unwrap_or_default();
        let simulation = parse_simulation(sim, &kind, &invalid)?;
        Ok(Problem {
            path: file,
            kind,
            simulation,
        })
    }

    /// `"quasi_polynomial"`, `"linear_system"` or `"resonator"`.
    pub fn kind_name(&self) -> &'static str {
        match self.kind {
            ProblemKind::QuasiPolynomial(_) => "quasi_polynomial",
            ProblemKind::LinearSystem(_) => "linear_system",
            ProblemKind::Resonator(_) => "resonator",
        }
    }

    /// The linear delay system, for the kinds that have one.
    pub fn linear_system(&self) -> Option<LinearDelaySystem> {
        match &self.kind {
            ProblemKind::QuasiPolynomial(_) => None,
            ProblemKind::LinearSystem(sys) => Some(sys.clone()),
            ProblemKind::Resonator(cs) => Some(cs.linear_system()),
        }
    }

    /// The characteristic quasi-polynomial (for a system, the exact expansion of `det M(s)`,
    /// within the budgets of [`LinearDelaySystem::try_characteristic_quasi_polynomial`]).
    ///
    /// # Errors
    /// [`ProblemError::Invalid`] naming the section (`linear_system`, `resonator.params`) when
    /// the expansion is over its budget or a coefficient overflows.
    pub fn quasi_polynomial(&self) -> Result<QuasiPolynomial, ProblemError> {
        let (system, field) = match &self.kind {
            ProblemKind::QuasiPolynomial(q) => return Ok(q.clone()),
            ProblemKind::LinearSystem(sys) => (sys.clone(), "linear_system"),
            ProblemKind::Resonator(cs) => (cs.linear_system(), "resonator.params"),
        };
        system
            .try_characteristic_quasi_polynomial()
            .map_err(|e| ProblemError::Invalid {
                file: self.path.clone(),
                field: field.into(),
                message: e.to_string(),
            })
    }

    /// The state dimension (the degree for a quasi-polynomial).
    pub fn dim(&self) -> usize {
        match &self.kind {
            ProblemKind::QuasiPolynomial(q) => q.degree(),
            ProblemKind::LinearSystem(sys) => sys.dim(),
            ProblemKind::Resonator(_) => 4,
        }
    }
}

type Invalid<'a> = dyn Fn(String, String) -> ProblemError + 'a;

fn finite(field: &str, value: f64, invalid: &Invalid<'_>) -> Result<(), ProblemError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(invalid(
            field.into(),
            format!("{value} is not a finite number"),
        ))
    }
}

fn parse_quasi_polynomial(
    raw: RawQuasiPolynomial,
    invalid: &Invalid<'_>,
) -> Result<QuasiPolynomial, ProblemError> {
    if raw.delays.is_empty() {
        return Err(invalid(
            "quasi_polynomial.delays".into(),
            "at least one term is needed".into(),
        ));
    }
    if raw.delays.len() != raw.coefficients.len() {
        return Err(invalid(
            "quasi_polynomial.coefficients".into(),
            format!(
                "{} rows for {} delays (one row of coefficients per delay)",
                raw.coefficients.len(),
                raw.delays.len()
            ),
        ));
    }
    for (j, &tau) in raw.delays.iter().enumerate() {
        let field = format!("quasi_polynomial.delays[{j}]");
        finite(&field, tau, invalid)?;
        if tau < 0.0 {
            return Err(invalid(field, format!("delay {tau} is negative")));
        }
    }
    for (j, row) in raw.coefficients.iter().enumerate() {
        for (i, &c) in row.iter().enumerate() {
            finite(
                &format!("quasi_polynomial.coefficients[{j}][{i}]"),
                c,
                invalid,
            )?;
        }
    }
    QuasiPolynomial::new(raw.delays, raw.coefficients)
        .map_err(|e| invalid("quasi_polynomial".into(), e.to_string()))
}

fn parse_matrix(
    rows: &[Vec<f64>],
    field: &str,
    expected: Option<usize>,
    invalid: &Invalid<'_>,
) -> Result<DMatrix<f64>, ProblemError> {
    let n = rows.len();
    if n == 0 {
        return Err(invalid(field.into(), "the matrix is empty".into()));
    }
    if let Some(m) = expected {
        if n != m {
            return Err(invalid(
                field.into(),
                format!("{n} rows, but a0 is {m} x {m}"),
            ));
        }
    }
    for (i, row) in rows.iter().enumerate() {
        if row.len() != n {
            return Err(invalid(
                format!("{field}[{i}]"),
                format!(
                    "row has {} entries; the matrix must be square ({n} x {n})",
                    row.len()
                ),
            ));
        }
        for (j, &v) in row.iter().enumerate() {
            finite(&format!("{field}[{i}][{j}]"), v, invalid)?;
        }
    }
    Ok(DMatrix::from_fn(n, n, |i, j| rows[i][j]))
}

fn parse_linear_system(
    raw: RawLinearSystem,
    invalid: &Invalid<'_>,
) -> Result<LinearDelaySystem, ProblemError> {
    let a0 = parse_matrix(&raw.a0, "linear_system.a0", None, invalid)?;
    let n = a0.nrows();
    if n > spectral::linear_system::MAX_EXPANSION_DIM {
        return Err(invalid(
            "linear_system.a0".into(),
            format!(
                "a {n} x {n} system is larger than the {m} x {m} whose det M(s) can be expanded exactly",
                m = spectral::linear_system::MAX_EXPANSION_DIM
            ),
        ));
    }
    let mut delayed = Vec::with_capacity(raw.delayed.len());
    for (k, d) in raw.delayed.iter().enumerate() {
        let field = format!("linear_system.delayed[{k}].tau");
        finite(&field, d.tau, invalid)?;
        if d.tau <= 0.0 {
            return Err(invalid(
                field,
                format!(
                    "delay {} must be positive (a term without delay belongs in a0)",
                    d.tau
                ),
            ));
        }
        let matrix = parse_matrix(
            &d.a,
            &format!("linear_system.delayed[{k}].a"),
            Some(n),
            invalid,
        )?;
        delayed.push(DelayedTerm { tau: d.tau, matrix });
    }
    LinearDelaySystem::new(a0, delayed).map_err(|e| invalid("linear_system".into(), e.to_string()))
}

fn model_error(field_prefix: &str, e: ModelError, invalid: &Invalid<'_>) -> ProblemError {
    let field = match &e {
        ModelError::NonFinite { field, .. }
        | ModelError::NotPositive { field, .. }
        | ModelError::Overflow { field, .. } => {
            match field.as_str() {
                "omega" => format!("{field_prefix}.freq_hz"),
                "alpha" => format!("{field_prefix}.alpha"),
                // Overflowed outputs of the tuning laws: caused by the frequency and alpha.
                "g_p" | "g_v" | "tau" => format!("{field_prefix}.alpha and {field_prefix}.freq_hz"),
                other => format!("{field_prefix}.params.{other}"),
            }
        }
        ModelError::BranchZero(_) | ModelError::NegativeDelayBranch { .. } => {
            format!("{field_prefix}.branch")
        }
        ModelError::FrequencyChoice => format!("{field_prefix}.freq_hz"),
        ModelError::InvalidRange { field, .. } | ModelError::PointCount { field, .. } => {
            format!("{field_prefix}.{field}")
        }
    };
    invalid(field, e.to_string())
}

fn parse_resonator(
    raw: RawResonator,
    invalid: &Invalid<'_>,
) -> Result<CoupledSystem, ProblemError> {
    raw.params
        .validate()
        .map_err(|e| model_error("resonator", e, invalid))?;
    let omega = match (raw.freq_hz, raw.wbar) {
        (Some(f), None) => {
            finite("resonator.freq_hz", f, invalid)?;
            if f <= 0.0 {
                return Err(invalid(
                    "resonator.freq_hz".into(),
                    format!("frequency {f} Hz must be positive"),
                ));
            }
            2.0 * PI * f
        }
        (None, Some(wbar)) => {
            finite("resonator.wbar", wbar, invalid)?;
            if wbar <= 0.0 {
                return Err(invalid(
                    "resonator.wbar".into(),
                    format!("normalised frequency {wbar} must be positive"),
                ));
            }
            wbar * raw.params.natural_frequency()
        }
        _ => {
            return Err(invalid(
                "resonator.freq_hz".into(),
                ModelError::FrequencyChoice.to_string(),
            ))
        }
    };
    let tuning = tuning::tune(&raw.params, raw.variant, omega, raw.alpha, raw.branch)
        .map_err(|e| model_error("resonator", e, invalid))?;
    let system = CoupledSystem::new(raw.params, tuning);
    // Finite parameters can still give overflowing matrix entries (b_1 = 1e308).
    system
        .try_linear_system()
        .map_err(|e| model_error("resonator", e, invalid))?;
    Ok(system)
}

fn parse_simulation(
    raw: RawSimulation,
    kind: &ProblemKind,
    invalid: &Invalid<'_>,
) -> Result<SimulationSettings, ProblemError> {
    if let Some(history) = &raw.history {
        let dim = match kind {
            ProblemKind::QuasiPolynomial(_) => {
                return Err(invalid(
                    "simulation.history".into(),
                    "a quasi_polynomial problem has no state to simulate".into(),
                ))
            }
            ProblemKind::LinearSystem(sys) => sys.dim(),
            ProblemKind::Resonator(_) => 4,
        };
        if history.len() != dim {
            return Err(invalid(
                "simulation.history".into(),
                format!("{} values for a state of dimension {dim}", history.len()),
            ));
        }
        for (i, &v) in history.iter().enumerate() {
            finite(&format!("simulation.history[{i}]"), v, invalid)?;
        }
    }
    let forcing_amplitude = match raw.forcing_amplitude {
        None => 1.0,
        Some(f) => {
            if !matches!(kind, ProblemKind::Resonator(_)) {
                return Err(invalid(
                    "simulation.forcing_amplitude".into(),
                    "only a resonator problem has a forcing".into(),
                ));
            }
            finite("simulation.forcing_amplitude", f, invalid)?;
            f
        }
    };
    Ok(SimulationSettings {
        history: raw.history,
        forcing_amplitude,
    })
}
