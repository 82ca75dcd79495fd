//! A nonlinear delay system `x'(t) = f(x(t), x(t - tau_1), ..., x(t - tau_K))` given by its
//! equations, validated and compiled, with its exact Jacobians; it implements
//! [`integrators::DdeSystem`].

use std::collections::{BTreeMap, BTreeSet};

use nalgebra::DMatrix;

use super::compile::{compile, Node, Resolver};
use super::error::NonlinearError;
use crate::expr::{is_identifier, is_reserved, parse, Expr, ExprError, Parameters, Variable};

/// The largest dimension for dense linear algebra on the Jacobians (Newton's LU, the eigenvalues
/// behind the default step): 2000 states, 32 MB a matrix.
pub const MAX_DENSE_DIM: usize = 2000;

/// A validated nonlinear delay system with constant delays.
#[derive(Debug, Clone)]
pub struct NonlinearSystem {
    states: Vec<String>,
    sources: Vec<String>,
    equations: Vec<Expr>,
    parameters: Parameters,
    /// Every distinct delay expression with its value.
    delay_exprs: Vec<(Expr, f64)>,
    /// The distinct positive delay values, in order of first appearance.
    delays: Vec<f64>,
    rhs: Vec<Node>,
    /// The entries of the Jacobians that are not identically zero.
    jacobian: Vec<JacobianEntry>,
}

/// `d f_row / d x_col` of term `term`: 0 for `x(t)` (and zero-valued delays), `k + 1` for
/// `x(t - tau_k)` (summed over the delay expressions of value `tau_k`).
#[derive(Debug, Clone)]
struct JacobianEntry {
    term: usize,
    row: usize,
    col: usize,
    node: Node,
}

fn invalid(field: String, message: String) -> NonlinearError {
    NonlinearError::Invalid { field, message }
}

struct Names<'a> {
    states: &'a [String],
    parameters: &'a Parameters,
    delay_exprs: &'a [(Expr, f64)],
    delays: &'a [f64],
}

impl Resolver for Names<'_> {
    fn name(&self, name: &str) -> Node {
        match self.states.iter().position(|s| s == name) {
            Some(j) => Node::State(j),
            None => Node::Const(self.parameters.get(name).unwrap_or(f64::NAN)),
        }
    }
    fn delayed(&self, state: &str, delay: &Expr) -> Node {
        let j = self.states.iter().position(|s| s == state).unwrap_or(0);
        let value = self
            .delay_exprs
            .iter()
            .find(|(e, _)| e == delay)
            .map_or(f64::NAN, |p| p.1);
        match self.delays.iter().position(|&d| d == value) {
            Some(k) => Node::Lag(k, j),
            None => Node::State(j),
        }
    }
}

impl NonlinearSystem {
    /// Validates and compiles a system; errors name the field (`nonlinear_system.states[i]`,
    /// `nonlinear_system.equations[i]`).
    ///
    /// # Errors
    /// No states, a state name that is not an identifier, reserved, repeated or also a
    /// parameter; not one equation per state; an equation that does not parse, uses an unknown
    /// name or a delay that depends on a state or is negative.
    pub fn new(
        states: Vec<String>,
        equations: Vec<String>,
        parameters: Parameters,
    ) -> Result<Self, NonlinearError> {
        if states.is_empty() {
            return Err(invalid(
                "nonlinear_system.states".into(),
                "at least one state is needed".into(),
            ));
        }
        for (i, s) in states.iter().enumerate() {
            let field = format!("nonlinear_system.states[{i}]");
            if is_reserved(s) {
                return Err(ExprError::Reserved { name: s.clone() }
                    .in_field(field)
                    .into());
            }
            if !is_identifier(s) {
                return Err(invalid(
                    field,
                    format!("\"{s}\" is not a name (a letter or _, then letters, digits or _)"),
                ));
            }
            if states[..i].contains(s) {
                return Err(invalid(field, format!("state \"{s}\" is listed twice")));
            }
            if parameters.contains(s) {
                return Err(invalid(
                    field,
                    format!("\"{s}\" is both a state and a parameter"),
                ));
            }
        }
        if equations.len() != states.len() {
            return Err(invalid(
                "nonlinear_system.equations".into(),
                format!(
                    "{} equations for {} states (one equation per state, in the order of states)",
                    equations.len(),
                    states.len()
                ),
            ));
        }
        let known_states = states.join(", ");
        let mut parsed = Vec::with_capacity(equations.len());
        let mut delay_exprs: Vec<(Expr, f64)> = Vec::new();
        for (i, text) in equations.iter().enumerate() {
            let field = format!("nonlinear_system.equations[{i}]");
            let e = parse(text).map_err(|err| err.in_field(&field))?;
            let usage = e.usage();
            for n in &usage.names {
                if !states.contains(n) && !parameters.contains(n) {
                    return Err(ExprError::UnknownName { name: n.clone() }
                        .in_field(&field)
                        .into());
                }
            }
            let unknown_state = |s: &str| {
                invalid(
                    field.clone(),
                    format!("\"{s}\" is not a state (the states are {known_states})"),
                )
            };
            for s in &usage.current {
                if !states.contains(s) {
                    return Err(unknown_state(s));
                }
            }
            for (s, delay) in &usage.delayed {
                if !states.contains(s) {
                    return Err(unknown_state(s));
                }
                let du = delay.usage();
                let state_in_delay = du
                    .names
                    .iter()
                    .find(|n| states.contains(n))
                    .cloned()
                    .or_else(|| du.current.iter().next().cloned())
                    .or_else(|| du.delayed.first().map(|p| p.0.clone()));
                if let Some(x) = state_in_delay {
                    return Err(invalid(
                        field.clone(),
                        format!(
                            "the delay of {s}(t - {delay}) depends on the state \"{x}\"; delays must be constant (expressions of parameters)"
                        ),
                    ));
                }
                let value = parameters.eval(delay).map_err(|err| err.in_field(&field))?;
                if value < 0.0 {
                    return Err(invalid(
                        field.clone(),
                        format!("the delay of {s}(t - {delay}) is {value}, negative"),
                    ));
                }
                if !delay_exprs.iter().any(|(d, _)| d == delay) {
                    delay_exprs.push((delay.clone(), value));
                }
            }
            parsed.push(e);
        }
        let mut delays: Vec<f64> = Vec::new();
        for &(_, v) in &delay_exprs {
            if v > 0.0 && !delays.contains(&v) {
                delays.push(v);
            }
        }
        let names = Names {
            states: &states,
            parameters: &parameters,
            delay_exprs: &delay_exprs,
            delays: &delays,
        };
        let rhs = parsed.iter().map(|e| compile(e, &names)).collect();
        // Only the variables an equation uses have non-zero derivatives: the Jacobians are
        // built and stored sparse, one entry per (term, row, column) that can be non-zero.
        let mut sums: BTreeMap<(usize, usize, usize), Expr> = BTreeMap::new();
        let mut add = |key: (usize, usize, usize), d: Expr| {
            let entry = sums.entry(key).or_insert(Expr::Number(0.0));
            *entry = Expr::Add(Box::new(entry.clone()), Box::new(d));
        };
        let index = |s: &str| states.iter().position(|x| x == s);
        for (i, f) in parsed.iter().enumerate() {
            let usage = f.usage();
            let current: BTreeSet<&String> = usage
                .names
                .iter()
                .chain(&usage.current)
                .filter(|n| states.contains(n))
                .collect();
            for s in current {
                if let Some(j) = index(s) {
                    add((0, i, j), f.derivative(&Variable::Current(s.clone())));
                }
            }
            for (s, d) in &usage.delayed {
                let (Some(j), Some(&(_, value))) =
                    (index(s), delay_exprs.iter().find(|(e, _)| e == d))
                else {
                    continue;
                };
                let term = delays.iter().position(|&v| v == value).map_or(0, |k| k + 1);
                let wrt = Variable::Delayed {
                    state: s.clone(),
                    delay: d.clone(),
                };
                add((term, i, j), f.derivative(&wrt));
            }
        }
        let jacobian = sums
            .into_iter()
            .filter_map(|((term, i, j), e)| {
                let e = e.simplified();
                (e != Expr::Number(0.0)).then(|| JacobianEntry {
                    term,
                    row: i,
                    col: j,
                    node: compile(&e, &names),
                })
            })
            .collect();
        Ok(NonlinearSystem {
            states,
            sources: equations,
            equations: parsed,
            parameters,
            delay_exprs,
            delays,
            rhs,
            jacobian,
        })
    }

    /// The same equations with other parameter values (for sweeps).
    ///
    /// # Errors
    /// As [`NonlinearSystem::new`] (a delay that becomes negative, say).
    pub fn with_parameters(&self, parameters: Parameters) -> Result<Self, NonlinearError> {
        Self::new(self.states.clone(), self.sources.clone(), parameters)
    }

    /// The same equations with parameter `name` set to `value` (and the parameters defined from
    /// it re-evaluated).
    ///
    /// # Errors
    /// An unknown parameter, or as [`NonlinearSystem::with_parameters`].
    pub fn with_parameter(&self, name: &str, value: f64) -> Result<Self, NonlinearError> {
        let p = self
            .parameters
            .with_value(name, value)
            .map_err(|e| e.in_field(format!("parameters.{name}")))?;
        self.with_parameters(p)
    }

    /// The state names.
    pub fn states(&self) -> &[String] {
        &self.states
    }

    /// The state dimension.
    pub fn dim(&self) -> usize {
        self.states.len()
    }

    /// The parameters.
    pub fn parameters(&self) -> &Parameters {
        &self.parameters
    }

    /// The parsed equations, one per state.
    pub fn equations(&self) -> &[Expr] {
        &self.equations
    }

    /// The distinct positive delays `tau_k`, in order of first appearance.
    pub fn delay_values(&self) -> &[f64] {
        &self.delays
    }

    /// Each distinct delay expression with its value (zero-valued ones included).
    pub fn delay_expressions(&self) -> &[(Expr, f64)] {
        &self.delay_exprs
    }

    /// `f(x, x, ..., x)`: the right-hand side at a constant history `x`.
    pub fn residual(&self, x: &[f64]) -> Vec<f64> {
        self.rhs.iter().map(|f| f.eval_constant(x)).collect()
    }

    /// The Jacobians at a constant history `x`: `A0 = df/dx(t)` and one
    /// `A_k = df/dx(t - tau_k)` per [`NonlinearSystem::delay_values`], exact (symbolic).
    pub fn jacobians(&self, x: &[f64]) -> (DMatrix<f64>, Vec<DMatrix<f64>>) {
        let n = self.dim();
        let mut terms = vec![DMatrix::zeros(n, n); self.delays.len() + 1];
        for e in &self.jacobian {
            terms[e.term][(e.row, e.col)] += e.node.eval_constant(x);
        }
        let a0 = terms.remove(0);
        (a0, terms)
    }

    /// The Jacobians at a general argument, current state `x` and `lags[k] = x(t - tau_k)`
    /// (one per [`NonlinearSystem::delay_values`]): `df/dx(t)` and `df/dx(t - tau_k)`, exact
    /// (symbolic). For the variational equation about a periodic orbit.
    pub fn jacobians_at(&self, x: &[f64], lags: &[&[f64]]) -> (DMatrix<f64>, Vec<DMatrix<f64>>) {
        let n = self.dim();
        let mut terms = vec![DMatrix::zeros(n, n); self.delays.len() + 1];
        for e in &self.jacobian {
            terms[e.term][(e.row, e.col)] += e.node.eval(x, lags);
        }
        let a0 = terms.remove(0);
        (a0, terms)
    }

    /// The Jacobian of `x -> f(x, x, ..., x)`: `A0 + sum_k A_k`.
    pub fn equilibrium_jacobian(&self, x: &[f64]) -> DMatrix<f64> {
        let (a0, ak) = self.jacobians(x);
        ak.iter().fold(a0, |acc, a| acc + a)
    }

    /// The default RK4 step from a constant history `x0`: `min(1e-3, tau_min / 20,
    /// 0.05 / rho(A0(x0)))`, shrunk to divide the smallest delay (as for linear systems).
    pub fn default_step(&self, x0: &[f64]) -> f64 {
        // The eigenvalues of A0 only for systems small enough for a dense eigensolver.
        let a0 = if self.dim() <= MAX_DENSE_DIM {
            self.jacobians(x0).0
        } else {
            DMatrix::zeros(0, 0)
        };
        let rho = if a0.iter().all(|v| v.is_finite()) && a0.nrows() > 0 {
            a0.complex_eigenvalues()
                .iter()
                .map(|l| l.norm())
                .fold(0.0, f64::max)
        } else {
            0.0
        };
        let mut h = 1e-3f64;
        if rho > 0.0 && rho.is_finite() {
            h = h.min(0.05 / rho);
        }
        let tau_min = self.delays.iter().copied().fold(f64::INFINITY, f64::min);
        if tau_min.is_finite() && tau_min > 0.0 {
            h = h.min(tau_min / 20.0);
            h = tau_min / (tau_min / h).ceil();
        }
        h
    }
}

impl integrators::DdeSystem for NonlinearSystem {
    fn dim(&self) -> usize {
        self.states.len()
    }
    fn delays(&self) -> &[f64] {
        &self.delays
    }
    fn rhs(&self, _t: f64, x: &[f64], delayed: &[&[f64]], dx: &mut [f64]) {
        for (d, f) in dx.iter_mut().zip(&self.rhs) {
            *d = f.eval(x, delayed);
        }
    }
}
