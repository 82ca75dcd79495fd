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
//! ```toml
//! [nonlinear_system]            # x' = f(x(t), x(t - tau_k)); see crate::nonlinear::file
//! states = ["x"]
//! equations = ["2 * x(t - 2) / (1 + x(t - 2)^9.65) - x"]
//! ```
//! An optional `[simulation]` table gives `history` (a constant initial state, default zeros)
//! and, for a resonator, `forcing_amplitude` (N m, default 1) of `f = F sin(w t)`.
//!
//! An optional `[parameters]` table names numbers (design document §8); wherever a number goes,
//! a string expression of them may stand instead ([`crate::expr`]: `+ - * / ^`, parentheses,
//! `sqrt exp ln sin cos tan abs`, `pi`):
//! ```toml
//! [parameters]
//! k = 0.5
//! tau = 5.0
//! [quasi_polynomial]            # s^2 + 0.1 s + 1 + k e^{-s tau}
//! delays = [0.0, "tau"]
//! coefficients = [[1.0, 0.1, 1.0], ["k"]]
//! ```
//! The file is kept as read, so that [`Problem::with_parameter`] evaluates it again at another
//! value (sweeps and charts); a resonator's own fields ([`RESONATOR_PARAMETERS`]) are parameters
//! too.
//!
//! Unknown fields or names, wrong types, non-finite numbers, a division by zero, negative
//! inertias or delays and mismatched sizes are errors naming the file and the field.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use nalgebra::DMatrix;
use serde::Deserialize;
use spectral::roots::Problem as RootProblem;
use spectral::sparse::{SparseDelaySystem, SparseDelayedTerm, SparseMatrix};
use spectral::{DelayedTerm, LinearDelaySystem, QuasiPolynomial};

use crate::coupled::CoupledSystem;
use crate::error::{ModelError, ProblemError};
use crate::expr::{ExprError, NumberOrExpr, Parameters as ExprParameters};
use crate::nonlinear::NonlinearProblem;
use crate::params::Parameters;
use crate::tuning::{self, Variant};

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    parameters: Option<toml::Table>,
    quasi_polynomial: Option<RawQuasiPolynomial>,
    linear_system: Option<RawLinearSystem>,
    resonator: Option<RawResonator>,
    simulation: Option<RawSimulation>,
    /// The matrices of `[linear_system]`, resolved from their TOML values (dense rows, triplets
    /// or a Matrix Market file, read once) by [`resolve_linear_system`].
    #[serde(skip)]
    linear: Option<LinearSource>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawQuasiPolynomial {
    delays: Vec<NumberOrExpr>,
    coefficients: Vec<Vec<NumberOrExpr>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLinearSystem {
    /// Dense rows, `{ rows, cols, entries }` or `{ file }`: see [`MatrixSource`].
    a0: toml::Value,
    #[serde(default)]
    delayed: Vec<RawDelayed>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDelayed {
    tau: NumberOrExpr,
    a: toml::Value,
}

/// How a matrix of a `[linear_system]` is given.
#[derive(Debug, Clone)]
enum MatrixSource {
    /// `a0 = [[...], ...]`: dense rows, each entry a number or an expression.
    Dense(Vec<Vec<NumberOrExpr>>),
    /// `a0 = { rows = R, cols = C, entries = [[i, j, value], ...] }`: 0-based triplets
    /// (indices checked against the size), duplicates summed; a value may be an expression.
    Triplets {
        rows: usize,
        cols: usize,
        entries: Vec<(usize, usize, NumberOrExpr)>,
    },
    /// `a0 = { file = "a0.mtx" }`: a Matrix Market file beside the problem file, read once.
    File {
        rows: usize,
        cols: usize,
        entries: std::sync::Arc<Vec<(usize, usize, f64)>>,
    },
}

impl MatrixSource {
    fn is_dense(&self) -> bool {
        matches!(self, MatrixSource::Dense(_))
    }
}

/// The resolved matrices of a `[linear_system]`: `A0` and each `(tau_k, A_k)`.
#[derive(Debug, Clone)]
struct LinearSource {
    a0: MatrixSource,
    delayed: Vec<(NumberOrExpr, MatrixSource)>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawResonator {
    variant: Variant,
    freq_hz: Option<NumberOrExpr>,
    wbar: Option<NumberOrExpr>,
    alpha: Option<NumberOrExpr>,
    #[serde(default = "default_branch")]
    branch: u32,
    #[serde(default)]
    params: RawTableParams,
}

/// Table 1 overrides, each a number or an expression of the `[parameters]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTableParams {
    k_a: Option<NumberOrExpr>,
    b_a: Option<NumberOrExpr>,
    j_a: Option<NumberOrExpr>,
    k_1: Option<NumberOrExpr>,
    b_1: Option<NumberOrExpr>,
    j_1: Option<NumberOrExpr>,
}

impl RawTableParams {
    fn slot(&mut self, name: &str) -> Option<&mut Option<NumberOrExpr>> {
        Some(match name {
            "k_a" => &mut self.k_a,
            "b_a" => &mut self.b_a,
            "j_a" => &mut self.j_a,
            "k_1" => &mut self.k_1,
            "b_1" => &mut self.b_1,
            "j_1" => &mut self.j_1,
            _ => return None,
        })
    }
}

/// The names of a `[resonator]` that `--vary` and `--x/--y` take without a `[parameters]` entry.
pub const RESONATOR_PARAMETERS: [&str; 9] = [
    "freq_hz", "wbar", "alpha", "k_a", "b_a", "j_a", "k_1", "b_1", "j_1",
];

fn default_branch() -> u32 {
    2
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSimulation {
    history: Option<Vec<NumberOrExpr>>,
    forcing_amplitude: Option<NumberOrExpr>,
}

/// What a problem file describes.
#[derive(Debug, Clone)]
pub enum ProblemKind {
    /// A characteristic quasi-polynomial given directly.
    QuasiPolynomial(QuasiPolynomial),
    /// A linear delay system with dense matrices (every matrix given as dense rows).
    LinearSystem(LinearDelaySystem),
    /// A linear delay system with sparse matrices (at least one matrix given as triplets or a
    /// Matrix Market file), kept sparse: `dde simulate` integrates it at `O(nnz)` per
    /// evaluation and `dde abscissa` routes it through [`spectral_problem_of`]; the other
    /// subcommands convert it to dense matrices up to [`MAX_DENSE_FROM_SPARSE`] states.
    SparseSystem(SparseDelaySystem),
    /// The paper's coupled absorber + primary system.
    Resonator(CoupledSystem),
    /// A nonlinear system; its linear system is the linearisation at its equilibrium.
    Nonlinear(Box<NonlinearProblem>),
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
    /// The `[parameters]` table (empty without one).
    pub parameters: ExprParameters,
    /// The file's sections as read, to evaluate again at other parameter values.
    raw: std::sync::Arc<RawFile>,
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
        if let Some(problem) = nonlinear_problem(text, &file)? {
            return Ok(problem);
        }
        let mut raw: RawFile = toml::from_str(text).map_err(|e| ProblemError::Syntax {
            file: file.clone(),
            message: e.to_string().trim_end().to_string(),
        })?;
        if let Some(ls) = &raw.linear_system {
            let dir = file.parent().unwrap_or_else(|| Path::new(""));
            raw.linear = Some(resolve_linear_system(ls, dir, &file)?);
        }
        let parameters = match &raw.parameters {
            None => ExprParameters::new(),
            Some(table) => {
                ExprParameters::from_toml(table).map_err(|e| expr_error(&file, "parameters", e))?
            }
        };
        Self::evaluate(std::sync::Arc::new(raw), parameters, file)
    }

    /// Builds the problem from its raw sections at the given parameter values.
    fn evaluate(
        raw: std::sync::Arc<RawFile>,
        parameters: ExprParameters,
        file: PathBuf,
    ) -> Result<Self, ProblemError> {
        let invalid = |field: String, message: String| ProblemError::Invalid {
            file: file.clone(),
            field,
            message,
        };
        let ev = Eval {
            params: &parameters,
            file: &file,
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
        let kind = if let Some(qp) = &raw.quasi_polynomial {
            ProblemKind::QuasiPolynomial(parse_quasi_polynomial(qp, &ev, &invalid)?)
        } else if let Some(ls) = &raw.linear {
            parse_linear_system(ls, &ev, &invalid)?
        } else if let Some(r) = &raw.resonator {
            ProblemKind::Resonator(parse_resonator(r, &ev, &invalid)?)
        } else {
            unreachable!("exactly one section is present")
        };
        let sim = raw.simulation.clone().unwrap_or_default();
        let simulation = parse_simulation(&sim, &kind, &ev, &invalid)?;
        Ok(Problem {
            path: file,
            kind,
            simulation,
            parameters,
            raw,
        })
    }

    /// The names `--vary` and `--x/--y` accept: the `[parameters]` table's, and for a
    /// `[resonator]` also [`RESONATOR_PARAMETERS`].
    pub fn parameter_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.parameters.names().map(str::to_string).collect();
        if self.raw.resonator.is_some() {
            for n in RESONATOR_PARAMETERS {
                if !names.iter().any(|m| m == n) {
                    names.push(n.to_string());
                }
            }
        }
        names
    }

    /// The same file with parameter `name` set to `value` (a `[parameters]` entry, the entries
    /// defined from it re-evaluated; or a resonator's own field, see [`RESONATOR_PARAMETERS`]:
    /// `wbar` and `freq_hz` replace each other).
    ///
    /// # Errors
    /// [`ProblemError::UnknownParameter`] for a name that is neither; any error of the file at
    /// the new value, naming its field (a delay that becomes negative, a division by zero).
    pub fn with_parameter(&self, name: &str, value: f64) -> Result<Problem, ProblemError> {
        self.with_parameters(&[(name, value)])
    }

    /// As [`Problem::with_parameter`], several at once.
    ///
    /// # Errors
    /// As [`Problem::with_parameter`].
    pub fn with_parameters(&self, values: &[(&str, f64)]) -> Result<Problem, ProblemError> {
        if let ProblemKind::Nonlinear(nl) = &self.kind {
            for &(name, _) in values {
                if !self.parameters.contains(name) {
                    return Err(ProblemError::UnknownParameter {
                        file: self.path.clone(),
                        name: name.into(),
                        known: self.parameter_names().join(", "),
                    });
                }
            }
            // Newton starts from the file's guess: every member on its own, so that a point's
            // numbers do not depend on which other points were computed (shards).
            let next = nl
                .with_parameters(values, None)
                .map_err(|e| crate::nonlinear::file::problem_error(&self.path, &e))?;
            return Ok(Problem {
                path: self.path.clone(),
                parameters: next.system.parameters().clone(),
                kind: ProblemKind::Nonlinear(Box::new(next)),
                simulation: self.simulation.clone(),
                raw: self.raw.clone(),
            });
        }
        let mut parameters = self.parameters.clone();
        let mut raw: Option<RawFile> = None;
        for &(name, value) in values {
            if parameters.contains(name) {
                parameters = parameters
                    .with_value(name, value)
                    .map_err(|e| expr_error(&self.path, &format!("parameters.{name}"), e))?;
                continue;
            }
            let r = raw.get_or_insert_with(|| (*self.raw).clone());
            let slot: Option<&mut Option<NumberOrExpr>> = match r.resonator.as_mut() {
                None => None,
                Some(res) => match name {
                    "freq_hz" => {
                        res.wbar = None;
                        Some(&mut res.freq_hz)
                    }
                    "wbar" => {
                        res.freq_hz = None;
                        Some(&mut res.wbar)
                    }
                    "alpha" => Some(&mut res.alpha),
                    other => res.params.slot(other),
                },
            };
            match slot {
                Some(slot) => *slot = Some(NumberOrExpr::Number(value)),
                None => {
                    return Err(ProblemError::UnknownParameter {
                        file: self.path.clone(),
                        name: name.into(),
                        known: self.parameter_names().join(", "),
                    })
                }
            }
        }
        let raw = raw.map_or_else(|| self.raw.clone(), std::sync::Arc::new);
        Self::evaluate(raw, parameters, self.path.clone())
    }

    /// The root finders' problem: the one place that decides which characteristic function a
    /// problem file gets, for every subcommand and study. A quasi-polynomial as given; a
    /// system through [`RootProblem::try_from_system`] (the exact expansion of `det M(s)` when
    /// it fits its budget, else `det M(s)` by LU: any dimension); a resonator also with its
    /// model's exact zero root (`CoupledSystem::exact_zero_root`). A sparse system is converted
    /// to dense up to [`MAX_DENSE_FROM_SPARSE`] states (`dde abscissa` routes larger ones, and
    /// delayed ones above the expansion's reach, through [`spectral_problem_of`]).
    ///
    /// # Errors
    /// A sparse system over the dense limit, a nonlinear system without an equilibrium, or a
    /// coefficient of the expansion that overflows: [`ProblemError::Invalid`] naming the section.
    pub fn root_problem(&self) -> Result<RootProblem, ProblemError> {
        self.check_dense_conversion("the root finders")?;
        let field = match &self.kind {
            ProblemKind::QuasiPolynomial(q) => {
                return Ok(RootProblem::from_quasi_polynomial(q.clone()))
            }
            ProblemKind::Resonator(_) => "resonator.params",
            ProblemKind::Nonlinear(_) => "nonlinear_system",
            ProblemKind::LinearSystem(_) | ProblemKind::SparseSystem(_) => "linear_system",
        };
        let system = match &self.kind {
            ProblemKind::Nonlinear(nl) => {
                nl.linearise()
                    .map_err(|e| crate::nonlinear::file::problem_error(&self.path, &e))?
                    .system
            }
            _ => self
                .linear_system()
                .expect("every kind but a quasi-polynomial has a system within the dense limit"),
        };
        let problem = RootProblem::try_from_system(system).map_err(|e| ProblemError::Invalid {
            file: self.path.clone(),
            field: field.into(),
            message: e.to_string(),
        })?;
        Ok(match &self.kind {
            ProblemKind::Resonator(c) => match c.exact_zero_root() {
                Some(reason) => problem.with_exact_zero_root(reason),
                None => problem,
            },
            _ => problem,
        })
    }

    /// `"quasi_polynomial"`, `"linear_system"` or `"resonator"`.
    pub fn kind_name(&self) -> &'static str {
        match self.kind {
            ProblemKind::QuasiPolynomial(_) => "quasi_polynomial",
            ProblemKind::LinearSystem(_) | ProblemKind::SparseSystem(_) => "linear_system",
            ProblemKind::Resonator(_) => "resonator",
            ProblemKind::Nonlinear(_) => "nonlinear_system",
        }
    }

    /// For a sparse system over [`MAX_DENSE_FROM_SPARSE`] states, the error saying that `what`
    /// (the subcommand or the computation) needs dense matrices; `Ok` for everything else.
    ///
    /// # Errors
    /// [`ProblemError::TooLargeForDense`] naming the file, the field `linear_system`, the
    /// dimension and the limit.
    pub fn check_dense_conversion(&self, what: &str) -> Result<(), ProblemError> {
        match &self.kind {
            ProblemKind::SparseSystem(sys) if sys.dim() > MAX_DENSE_FROM_SPARSE => {
                Err(ProblemError::TooLargeForDense {
                    file: self.path.clone(),
                    what: what.to_string(),
                    dim: sys.dim(),
                    limit: MAX_DENSE_FROM_SPARSE,
                })
            }
            _ => Ok(()),
        }
    }

    /// The linear delay system, for the kinds that have one (for a nonlinear system, its
    /// linearisation at the equilibrium; `None` if Newton's method fails). A sparse system is
    /// converted to dense matrices up to [`MAX_DENSE_FROM_SPARSE`] states, `None` above (see
    /// [`Problem::check_dense_conversion`] for the error to report).
    pub fn linear_system(&self) -> Option<LinearDelaySystem> {
        match &self.kind {
            ProblemKind::QuasiPolynomial(_) => None,
            ProblemKind::SparseSystem(sys) => {
                (sys.dim() <= MAX_DENSE_FROM_SPARSE).then(|| sys.to_dense())
            }
            ProblemKind::Nonlinear(nl) => nl.linearise().ok().map(|l| l.system),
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
            ProblemKind::SparseSystem(sys) => {
                self.check_dense_conversion("the characteristic quasi-polynomial")?;
                (sys.to_dense(), "linear_system")
            }
            ProblemKind::Resonator(cs) => (cs.linear_system(), "resonator.params"),
            ProblemKind::Nonlinear(nl) => (
                nl.linearise()
                    .map_err(|e| crate::nonlinear::file::problem_error(&self.path, &e))?
                    .system,
                "nonlinear_system",
            ),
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
            ProblemKind::SparseSystem(sys) => sys.dim(),
            ProblemKind::Resonator(_) => 4,
            ProblemKind::Nonlinear(nl) => nl.system.dim(),
        }
    }
}

/// The numbers of a `[quasi_polynomial]` or `[linear_system]` section, evaluated at the file's
/// parameters, with their total derivatives with respect to one `[parameters]` entry
/// ([`Problem::section_derivative`], for [`crate::sensitivity`]). Terms are in the file's
/// order (not merged or sorted); a system's matrices are dense.
#[derive(Debug, Clone)]
pub enum SectionDerivative {
    /// `h(s) = sum_j p_j(s) e^{-s tau_j}`.
    QuasiPolynomial {
        /// `tau_j`.
        delays: Vec<f64>,
        /// The coefficients of `p_j`, ascending powers of `s`.
        coefficients: Vec<Vec<f64>>,
        /// `d tau_j / dp`.
        d_delays: Vec<f64>,
        /// `d p_j / dp`, coefficient by coefficient.
        d_coefficients: Vec<Vec<f64>>,
    },
    /// `x'(t) = A0 x(t) + sum_k A_k x(t - tau_k)`.
    LinearSystem {
        /// `A0`.
        a0: DMatrix<f64>,
        /// `(tau_k, A_k)`.
        delayed: Vec<(f64, DMatrix<f64>)>,
        /// `dA0/dp`.
        d_a0: DMatrix<f64>,
        /// `(d tau_k / dp, d A_k / dp)`.
        d_delayed: Vec<(f64, DMatrix<f64>)>,
    },
}

impl Problem {
    /// The section's numbers and their total derivatives with respect to the `[parameters]`
    /// entry `wrt` ([`ExprParameters::derivatives_with_respect_to`]: symbolic partial
    /// derivatives of each expression, chained through the parameters defined from others).
    /// `None` for a resonator or a nonlinear system, whose matrices are not entries of the file.
    ///
    /// # Errors
    /// [`ProblemError::UnknownParameter`] for a name not in `[parameters]`;
    /// [`ProblemError::TooLargeForDense`] for a sparse system over [`MAX_DENSE_FROM_SPARSE`]
    /// states; [`ProblemError::Invalid`] naming the field whose derivative cannot be evaluated
    /// (`sqrt(q)` at `q = 0`).
    pub fn section_derivative(&self, wrt: &str) -> Result<Option<SectionDerivative>, ProblemError> {
        if !self.parameters.contains(wrt) {
            return Err(ProblemError::UnknownParameter {
                file: self.path.clone(),
                name: wrt.into(),
                known: self.parameters.names().collect::<Vec<_>>().join(", "),
            });
        }
        if matches!(
            self.kind,
            ProblemKind::Resonator(_) | ProblemKind::Nonlinear(_)
        ) {
            return Ok(None);
        }
        self.check_dense_conversion("root sensitivities")?;
        let derivatives = self
            .parameters
            .derivatives_with_respect_to(wrt)
            .map_err(|e| expr_error(&self.path, &format!("parameters.{wrt}"), e))?;
        let ev = Eval {
            params: &self.parameters,
            file: &self.path,
        };
        let value = |field: &str, v: &NumberOrExpr| ev.num(field, v);
        let derivative = |field: &str, v: &NumberOrExpr| {
            v.derivative(field, &self.parameters, &derivatives)
                .map_err(|e| expr_error(&self.path, field, e))
        };
        let row = |field: &str, r: &[NumberOrExpr], f: &Entry<'_>| {
            r.iter()
                .enumerate()
                .map(|(i, v)| f(&format!("{field}[{i}]"), v))
                .collect::<Result<Vec<f64>, ProblemError>>()
        };
        if let Some(qp) = &self.raw.quasi_polynomial {
            let rows = |f: &Entry<'_>| {
                qp.coefficients
                    .iter()
                    .enumerate()
                    .map(|(j, r)| row(&format!("quasi_polynomial.coefficients[{j}]"), r, f))
                    .collect::<Result<Vec<_>, ProblemError>>()
            };
            return Ok(Some(SectionDerivative::QuasiPolynomial {
                delays: row("quasi_polynomial.delays", &qp.delays, &value)?,
                coefficients: rows(&value)?,
                d_delays: row("quasi_polynomial.delays", &qp.delays, &derivative)?,
                d_coefficients: rows(&derivative)?,
            }));
        }
        let Some(ls) = &self.raw.linear else {
            return Ok(None);
        };
        let delayed = |f: &Entry<'_>| {
            ls.delayed
                .iter()
                .enumerate()
                .map(|(k, (tau, a))| {
                    Ok((
                        f(&format!("linear_system.delayed[{k}].tau"), tau)?,
                        dense_matrix(a, &format!("linear_system.delayed[{k}].a"), f)?,
                    ))
                })
                .collect::<Result<Vec<_>, ProblemError>>()
        };
        Ok(Some(SectionDerivative::LinearSystem {
            a0: dense_matrix(&ls.a0, "linear_system.a0", &value)?,
            delayed: delayed(&value)?,
            d_a0: dense_matrix(&ls.a0, "linear_system.a0", &derivative)?,
            d_delayed: delayed(&derivative)?,
        }))
    }
}

/// A function of one entry of a section (its value, or its derivative), errors naming the field.
type Entry<'a> = dyn Fn(&str, &NumberOrExpr) -> Result<f64, ProblemError> + 'a;

/// A matrix of a `[linear_system]` as a dense matrix of `f` of its entries (triplets summed;
/// a Matrix Market file's numbers are constants).
fn dense_matrix(
    source: &MatrixSource,
    field: &str,
    f: &Entry<'_>,
) -> Result<DMatrix<f64>, ProblemError> {
    Ok(match source {
        MatrixSource::Dense(rows) => {
            let n = rows.len();
            let mut m = DMatrix::zeros(n, n);
            for (i, r) in rows.iter().enumerate() {
                for (j, v) in r.iter().enumerate() {
                    m[(i, j)] = f(&format!("{field}[{i}][{j}]"), v)?;
                }
            }
            m
        }
        MatrixSource::Triplets {
            rows,
            cols,
            entries,
        } => {
            let mut m = DMatrix::zeros(*rows, *cols);
            for (k, (i, j, v)) in entries.iter().enumerate() {
                m[(*i, *j)] += f(&format!("{field}.entries[{k}][2]"), v)?;
            }
            m
        }
        MatrixSource::File {
            rows,
            cols,
            entries,
        } => {
            let mut m = DMatrix::zeros(*rows, *cols);
            for &(i, j, v) in entries.iter() {
                m[(i, j)] += f(&format!("{field}.file"), &NumberOrExpr::Number(v))?;
            }
            m
        }
    })
}

/// Largest sparse system (states) that the subcommands needing dense matrices (`roots`,
/// `sweep`, `chart`, `show` for the expansion of `det M(s)`, and `abscissa` until
/// [`spectral_problem_of`] routes large ones to the sparse characteristic function) convert to
/// dense: `200^2` entries per matrix. Above it `show` describes the system's structure only.
pub const MAX_DENSE_FROM_SPARSE: usize = 200;

/// Largest number of rows or columns of a sparse matrix read from a problem file (its column
/// pointers alone take 8 bytes per column).
pub const MAX_SPARSE_DIM: usize = crate::matrix_market::MAX_DIM;

/// The root finders' problem of a sparse system, for `dde abscissa`.
///
/// Up to [`MAX_DENSE_FROM_SPARSE`] states the system is converted to dense matrices and
/// treated as a dense file is (the exact expansion of `det M(s)` within its budget, else
/// `det M(s)` by LU); a system with a delay and more states than the exact expansion takes
/// (16) stays sparse, as does every system above the limit:
/// [`spectral::roots::Problem::from_sparse_system`] (`det M(s)` by sparse LU, and the
/// rightmost root's candidates from shift-and-invert Arnoldi on the collocation).
///
/// # Errors
/// [`ProblemError::Invalid`] for an overflowing coefficient of the expansion or a failed
/// sparse ordering (naming `linear_system`).
pub fn spectral_problem_of(
    system: &SparseDelaySystem,
    file: &Path,
) -> Result<RootProblem, ProblemError> {
    // With a delay, anything beyond the exact expansion's reach is cheaper on the sparse path
    // (its candidates need a delay: an ODE stays dense up to the limit).
    let sparse_path = system.dim() > MAX_DENSE_FROM_SPARSE
        || (system.max_delay() > 0.0 && system.dim() > spectral::linear_system::MAX_EXPANSION_DIM);
    if sparse_path {
        return RootProblem::from_sparse_system(system.clone()).map_err(|e| {
            ProblemError::Invalid {
                file: file.to_path_buf(),
                field: "linear_system".into(),
                message: e.to_string(),
            }
        });
    }
    RootProblem::try_from_system(system.to_dense()).map_err(|e| ProblemError::Invalid {
        file: file.to_path_buf(),
        field: "linear_system".into(),
        message: e.to_string(),
    })
}

/// A `[nonlinear_system]` file is read by [`crate::nonlinear::file`]; `None` for other files.
fn nonlinear_problem(text: &str, file: &Path) -> Result<Option<Problem>, ProblemError> {
    let Ok(table) = toml::from_str::<toml::Table>(text) else {
        return Ok(None); // the syntax error is reported by the main parser
    };
    if !table.contains_key("nonlinear_system") {
        return Ok(None);
    }
    let others: Vec<String> = ["quasi_polynomial", "linear_system", "resonator"]
        .into_iter()
        .filter(|k| table.contains_key(*k))
        .map(|k| format!("[{k}]"))
        .collect();
    if !others.is_empty() {
        return Err(ProblemError::Sections {
            file: file.to_path_buf(),
            found: format!("[nonlinear_system], {}", others.join(", ")),
        });
    }
    let nl = crate::nonlinear::file::from_toml(text, file)?;
    let simulation = SimulationSettings {
        history: nl.history.clone(),
        forcing_amplitude: 1.0,
    };
    Ok(Some(Problem {
        path: file.to_path_buf(),
        parameters: nl.system.parameters().clone(),
        kind: ProblemKind::Nonlinear(Box::new(nl)),
        simulation,
        raw: std::sync::Arc::new(RawFile::default()),
    }))
}

type Invalid<'a> = dyn Fn(String, String) -> ProblemError + 'a;

fn expr_error(file: &Path, field: &str, e: ExprError) -> ProblemError {
    let (field, message) = match &e {
        ExprError::InField { field, source } => (field.clone(), source.to_string()),
        other => (field.to_string(), other.to_string()),
    };
    ProblemError::Invalid {
        file: file.to_path_buf(),
        field,
        message,
    }
}

/// Evaluates number-or-expression fields against the parameters, errors naming the field.
struct Eval<'a> {
    params: &'a ExprParameters,
    file: &'a Path,
}

impl Eval<'_> {
    fn num(&self, field: &str, v: &NumberOrExpr) -> Result<f64, ProblemError> {
        v.evaluate(field, self.params)
            .map_err(|e| expr_error(self.file, field, e))
    }

    fn row(&self, field: &str, row: &[NumberOrExpr]) -> Result<Vec<f64>, ProblemError> {
        row.iter()
            .enumerate()
            .map(|(i, v)| self.num(&format!("{field}[{i}]"), v))
            .collect()
    }

    fn rows(&self, field: &str, rows: &[Vec<NumberOrExpr>]) -> Result<Vec<Vec<f64>>, ProblemError> {
        rows.iter()
            .enumerate()
            .map(|(i, r)| self.row(&format!("{field}[{i}]"), r))
            .collect()
    }
}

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
    raw: &RawQuasiPolynomial,
    ev: &Eval<'_>,
    invalid: &Invalid<'_>,
) -> Result<QuasiPolynomial, ProblemError> {
    let raw = QpValues {
        delays: ev.row("quasi_polynomial.delays", &raw.delays)?,
        coefficients: ev.rows("quasi_polynomial.coefficients", &raw.coefficients)?,
    };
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

struct QpValues {
    delays: Vec<f64>,
    coefficients: Vec<Vec<f64>>,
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

/// Largest `n^2` of a linear system read from a file (a complex `n x n` matrix of this size
/// takes 256 MB).
pub const MAX_SYSTEM_ENTRIES: usize = 16_000_000;

fn parse_linear_system(
    raw: &LinearSource,
    ev: &Eval<'_>,
    invalid: &Invalid<'_>,
) -> Result<ProblemKind, ProblemError> {
    let sparse = !raw.a0.is_dense() || raw.delayed.iter().any(|(_, a)| !a.is_dense());
    let mut taus = Vec::with_capacity(raw.delayed.len());
    for (k, (tau, _)) in raw.delayed.iter().enumerate() {
        let field = format!("linear_system.delayed[{k}].tau");
        let tau = ev.num(&field, tau)?;
        finite(&field, tau, invalid)?;
        if tau <= 0.0 {
            return Err(invalid(
                field,
                format!("delay {tau} must be positive (a term without delay belongs in a0)"),
            ));
        }
        taus.push(tau);
    }
    if sparse {
        return parse_sparse_system(raw, &taus, ev, invalid).map(ProblemKind::SparseSystem);
    }
    fn dense_rows(m: &MatrixSource) -> &[Vec<NumberOrExpr>] {
        match m {
            MatrixSource::Dense(rows) => rows,
            _ => unreachable!("every matrix is dense here"),
        }
    }
    let a0 = parse_matrix(
        &ev.rows("linear_system.a0", dense_rows(&raw.a0))?,
        "linear_system.a0",
        None,
        invalid,
    )?;
    let n = a0.nrows();
    // Any dimension: systems too large to expand are evaluated by LU. The root finders hold a
    // few complex n x n matrices per thread; refuse what would not fit in memory.
    if n.saturating_mul(n) > MAX_SYSTEM_ENTRIES {
        return Err(invalid(
            "linear_system.a0".into(),
            format!("a {n} x {n} system is over the budget of {MAX_SYSTEM_ENTRIES} matrix entries"),
        ));
    }
    let mut delayed = Vec::with_capacity(raw.delayed.len());
    for (k, ((_, a), &tau)) in raw.delayed.iter().zip(&taus).enumerate() {
        let a_field = format!("linear_system.delayed[{k}].a");
        let matrix = parse_matrix(
            &ev.rows(&a_field, dense_rows(a))?,
            &a_field,
            Some(n),
            invalid,
        )?;
        delayed.push(DelayedTerm { tau, matrix });
    }
    LinearDelaySystem::new(a0, delayed)
        .map(ProblemKind::LinearSystem)
        .map_err(|e| invalid("linear_system".into(), e.to_string()))
}

/// A `[linear_system]` with at least one sparse matrix: every matrix evaluated to triplets
/// (dense rows keep their non-zeros), `A0` square, each `A_k` of its size.
fn parse_sparse_system(
    raw: &LinearSource,
    taus: &[f64],
    ev: &Eval<'_>,
    invalid: &Invalid<'_>,
) -> Result<SparseDelaySystem, ProblemError> {
    let a0 = sparse_matrix(&raw.a0, "linear_system.a0", ev, invalid)?;
    let n = a0.rows();
    if a0.cols() != n {
        return Err(invalid(
            "linear_system.a0".into(),
            format!("a {} x {} matrix: a0 must be square", a0.rows(), a0.cols()),
        ));
    }
    let mut delayed = Vec::with_capacity(raw.delayed.len());
    for (k, ((_, a), &tau)) in raw.delayed.iter().zip(taus).enumerate() {
        let field = format!("linear_system.delayed[{k}].a");
        let matrix = sparse_matrix(a, &field, ev, invalid)?;
        if matrix.rows() != n || matrix.cols() != n {
            return Err(invalid(
                field,
                format!(
                    "a {} x {} matrix, but a0 is {n} x {n}",
                    matrix.rows(),
                    matrix.cols()
                ),
            ));
        }
        delayed.push(SparseDelayedTerm { tau, matrix });
    }
    SparseDelaySystem::new(a0, delayed).map_err(|e| invalid("linear_system".into(), e.to_string()))
}

/// One matrix as a [`SparseMatrix`]; the triplets' values evaluated (errors naming
/// `FIELD.entries[k]`), dense rows checked as for a dense system.
fn sparse_matrix(
    source: &MatrixSource,
    field: &str,
    ev: &Eval<'_>,
    invalid: &Invalid<'_>,
) -> Result<SparseMatrix, ProblemError> {
    let (rows, cols, triplets) = match source {
        MatrixSource::Dense(rows) => {
            let m = parse_matrix(&ev.rows(field, rows)?, field, None, invalid)?;
            let n = m.nrows();
            if n > MAX_SPARSE_DIM {
                return Err(invalid(
                    field.into(),
                    format!("{n} rows: at most {MAX_SPARSE_DIM}"),
                ));
            }
            return Ok(SparseMatrix::from_dense_column_major(n, n, m.as_slice()));
        }
        MatrixSource::Triplets {
            rows,
            cols,
            entries,
        } => {
            let mut t = Vec::with_capacity(entries.len());
            for (k, (i, j, v)) in entries.iter().enumerate() {
                let value = ev.num(&format!("{field}.entries[{k}][2]"), v)?;
                finite(&format!("{field}.entries[{k}][2]"), value, invalid)?;
                t.push((*i, *j, value));
            }
            (*rows, *cols, std::borrow::Cow::Owned(t))
        }
        MatrixSource::File {
            rows,
            cols,
            entries,
        } => (*rows, *cols, std::borrow::Cow::Borrowed(entries.as_slice())),
    };
    // Indices and values were checked when the source was resolved; this names the entry if
    // anything slipped through.
    SparseMatrix::from_triplets(field, rows, cols, &triplets)
        .map_err(|e| invalid(field.into(), e.to_string()))
}

/// Resolves the matrices of a `[linear_system]` from their TOML values, reading Matrix Market
/// files relative to `dir` (the problem file's directory). Structural errors (a wrong shape
/// or type, an index out of range, a bad `.mtx` line) are reported here, naming the field,
/// the entry and, for a `.mtx` file, its line; values are evaluated later (they may be
/// expressions of the `[parameters]`).
fn resolve_linear_system(
    raw: &RawLinearSystem,
    dir: &Path,
    file: &Path,
) -> Result<LinearSource, ProblemError> {
    let a0 = resolve_matrix(&raw.a0, "linear_system.a0", dir, file)?;
    let delayed = raw
        .delayed
        .iter()
        .enumerate()
        .map(|(k, d)| {
            let m = resolve_matrix(&d.a, &format!("linear_system.delayed[{k}].a"), dir, file)?;
            Ok((d.tau.clone(), m))
        })
        .collect::<Result<Vec<_>, ProblemError>>()?;
    Ok(LinearSource { a0, delayed })
}

fn number_or_expr(value: &toml::Value) -> Option<NumberOrExpr> {
    match value {
        toml::Value::Integer(i) => Some(NumberOrExpr::Number(*i as f64)),
        toml::Value::Float(f) => Some(NumberOrExpr::Number(*f)),
        toml::Value::String(s) => Some(NumberOrExpr::Expr(s.clone())),
        _ => None,
    }
}

fn resolve_matrix(
    value: &toml::Value,
    field: &str,
    dir: &Path,
    file: &Path,
) -> Result<MatrixSource, ProblemError> {
    let invalid = |field: String, message: String| ProblemError::Invalid {
        file: file.to_path_buf(),
        field,
        message,
    };
    match value {
        toml::Value::Array(rows) => {
            let mut out = Vec::with_capacity(rows.len());
            for (i, row) in rows.iter().enumerate() {
                let toml::Value::Array(row) = row else {
                    return Err(invalid(
                        format!("{field}[{i}]"),
                        format!("expected a row of numbers, found a {}", row.type_str()),
                    ));
                };
                let mut r = Vec::with_capacity(row.len());
                for (j, v) in row.iter().enumerate() {
                    r.push(number_or_expr(v).ok_or_else(|| {
                        invalid(
                            format!("{field}[{i}][{j}]"),
                            format!(
                                "expected a number or an expression string, found a {}",
                                v.type_str()
                            ),
                        )
                    })?);
                }
                out.push(r);
            }
            Ok(MatrixSource::Dense(out))
        }
        toml::Value::Table(table) => {
            if let Some(path) = table.get("file") {
                if let Some(other) = table.keys().find(|k| *k != "file") {
                    return Err(invalid(
                        format!("{field}.{other}"),
                        "a matrix read from a file takes no other key (its size and entries are in the file)".into(),
                    ));
                }
                let toml::Value::String(name) = path else {
                    return Err(invalid(
                        format!("{field}.file"),
                        format!("expected a path string, found a {}", path.type_str()),
                    ));
                };
                let mtx = crate::matrix_market::read(&dir.join(name))
                    .map_err(|e| invalid(format!("{field}.file"), e.to_string()))?;
                return Ok(MatrixSource::File {
                    rows: mtx.rows,
                    cols: mtx.cols,
                    entries: std::sync::Arc::new(mtx.entries),
                });
            }
            if let Some(other) = table
                .keys()
                .find(|k| !matches!(k.as_str(), "rows" | "cols" | "entries"))
            {
                return Err(invalid(
                    format!("{field}.{other}"),
                    "unknown key: a sparse matrix is `{ rows, cols, entries }` or `{ file }`"
                        .into(),
                ));
            }
            let size = |key: &str| -> Result<usize, ProblemError> {
                let f = format!("{field}.{key}");
                match table.get(key) {
                    None => Err(invalid(
                        f,
                        "missing: a sparse matrix `{ rows, cols, entries }` needs its size".into(),
                    )),
                    Some(toml::Value::Integer(v)) if *v >= 1 && (*v as u64) <= MAX_SPARSE_DIM as u64 => {
                        Ok(*v as usize)
                    }
                    Some(toml::Value::Integer(v)) => Err(invalid(
                        f,
                        format!("{v}: a size must be between 1 and {MAX_SPARSE_DIM}"),
                    )),
                    Some(v) => Err(invalid(
                        f,
                        format!("expected an integer, found a {}", v.type_str()),
                    )),
                }
            };
            let rows = size("rows")?;
            let cols = size("cols")?;
            let none = Vec::new();
            let entries = match table.get("entries") {
                None => &none,
                Some(toml::Value::Array(a)) => a,
                Some(v) => {
                    return Err(invalid(
                        format!("{field}.entries"),
                        format!("expected an array of [i, j, value], found a {}", v.type_str()),
                    ))
                }
            };
            let mut triplets = Vec::with_capacity(entries.len());
            for (k, e) in entries.iter().enumerate() {
                let ef = format!("{field}.entries[{k}]");
                let parts = match e {
                    toml::Value::Array(p) if p.len() == 3 => p,
                    _ => {
                        return Err(invalid(
                            ef,
                            format!(
                                "expected [i, j, value] (0-based indices), found {}",
                                toml_short(e)
                            ),
                        ))
                    }
                };
                let index = |v: &toml::Value, what: &str, size: usize| match v {
                    toml::Value::Integer(i) if *i >= 0 && (*i as u64) < size as u64 => {
                        Ok(*i as usize)
                    }
                    toml::Value::Integer(i) => Err(invalid(
                        ef.clone(),
                        format!(
                            "{what} index {i} is out of range for a {rows} x {cols} matrix (indices are 0-based: 0..={})",
                            size - 1
                        ),
                    )),
                    other => Err(invalid(
                        ef.clone(),
                        format!("{what} index must be an integer, found {}", toml_short(other)),
                    )),
                };
                let i = index(&parts[0], "row", rows)?;
                let j = index(&parts[1], "column", cols)?;
                let v = number_or_expr(&parts[2]).ok_or_else(|| {
                    invalid(
                        format!("{ef}[2]"),
                        format!(
                            "expected a number or an expression string, found a {}",
                            parts[2].type_str()
                        ),
                    )
                })?;
                triplets.push((i, j, v));
            }
            Ok(MatrixSource::Triplets {
                rows,
                cols,
                entries: triplets,
            })
        }
        other => Err(invalid(
            field.into(),
            format!(
                "expected dense rows [[...], ...], a sparse matrix {{ rows, cols, entries }} or {{ file = \"NAME.mtx\" }}, found a {}",
                other.type_str()
            ),
        )),
    }
}

/// A TOML value for a message, cut to 40 characters.
fn toml_short(v: &toml::Value) -> String {
    let s = v.to_string();
    if s.chars().count() > 40 {
        format!("{}...", s.chars().take(40).collect::<String>())
    } else {
        s
    }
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
    raw: &RawResonator,
    ev: &Eval<'_>,
    invalid: &Invalid<'_>,
) -> Result<CoupledSystem, ProblemError> {
    let mut params = Parameters::TABLE_1;
    let rp = &raw.params;
    for (name, slot, target) in [
        ("k_a", &rp.k_a, &mut params.k_a),
        ("b_a", &rp.b_a, &mut params.b_a),
        ("j_a", &rp.j_a, &mut params.j_a),
        ("k_1", &rp.k_1, &mut params.k_1),
        ("b_1", &rp.b_1, &mut params.b_1),
        ("j_1", &rp.j_1, &mut params.j_1),
    ] {
        if let Some(v) = slot {
            *target = ev.num(&format!("resonator.params.{name}"), v)?;
        }
    }
    let freq_hz = raw
        .freq_hz
        .as_ref()
        .map(|v| ev.num("resonator.freq_hz", v))
        .transpose()?;
    let wbar = raw
        .wbar
        .as_ref()
        .map(|v| ev.num("resonator.wbar", v))
        .transpose()?;
    let alpha = match &raw.alpha {
        None => 1.0,
        Some(v) => ev.num("resonator.alpha", v)?,
    };
    params
        .validate()
        .map_err(|e| model_error("resonator", e, invalid))?;
    let omega = match (freq_hz, wbar) {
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
            wbar * params.natural_frequency()
        }
        _ => {
            return Err(invalid(
                "resonator.freq_hz".into(),
                ModelError::FrequencyChoice.to_string(),
            ))
        }
    };
    let tuning =
        tuning::tune(&params, raw.variant, omega, alpha, raw.branch).map_err(|e| match e {
            ModelError::NegativeDelayBranch { .. } => ProblemError::NoDelayBranch {
                file: ev.file.to_path_buf(),
                message: e.to_string(),
            },
            e => model_error("resonator", e, invalid),
        })?;
    let system = CoupledSystem::new(params, tuning);
    // Finite parameters can still give overflowing matrix entries (b_1 = 1e308).
    system
        .try_linear_system()
        .map_err(|e| model_error("resonator", e, invalid))?;
    Ok(system)
}

fn parse_simulation(
    raw: &RawSimulation,
    kind: &ProblemKind,
    ev: &Eval<'_>,
    invalid: &Invalid<'_>,
) -> Result<SimulationSettings, ProblemError> {
    let history = raw
        .history
        .as_ref()
        .map(|h| ev.row("simulation.history", h))
        .transpose()?;
    if let Some(history) = &history {
        let dim = match kind {
            ProblemKind::QuasiPolynomial(_) => {
                return Err(invalid(
                    "simulation.history".into(),
                    "a quasi_polynomial problem has no state to simulate".into(),
                ))
            }
            ProblemKind::LinearSystem(sys) => sys.dim(),
            ProblemKind::SparseSystem(sys) => sys.dim(),
            ProblemKind::Resonator(_) => 4,
            ProblemKind::Nonlinear(nl) => nl.system.dim(),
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
    let forcing_amplitude = match &raw.forcing_amplitude {
        None => 1.0,
        Some(f) => {
            let f = ev.num("simulation.forcing_amplitude", f)?;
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
        history,
        forcing_amplitude,
    })
}
