//! The `[parameters]` table: named numbers, each a number or an expression of other parameters
//! (in any order, without cycles), and the evaluation of a problem-file value that is a number or
//! an expression string.
//!
//! ```toml
//! [parameters]
//! gamma = 1.0
//! beta = "2 * gamma"
//! tau = "pi / 2"
//! ```

use std::collections::BTreeMap;

use serde::Deserialize;

use super::ast::{is_reserved, Env, Expr};
use super::diff::Variable;
use super::error::ExprError;
use super::parse::parse;

/// How a parameter is defined.
#[derive(Debug, Clone, PartialEq)]
pub enum Definition {
    /// A number.
    Number(f64),
    /// An expression of other parameters, with its text.
    Expr(Expr),
}

/// Parameters: definitions in the order given, and their values.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Parameters {
    definitions: Vec<(String, Definition)>,
    values: BTreeMap<String, f64>,
}

/// Whether `name` is an identifier of the language (a letter or `_`, then letters, digits, `_`).
pub fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_alphabetic() || c == '_')
        && chars.all(|c| c.is_alphanumeric() || c == '_')
}

impl Parameters {
    /// No parameters.
    pub fn new() -> Self {
        Self::default()
    }

    /// Reads a `[parameters]` table; errors are located in `parameters.NAME`.
    ///
    /// # Errors
    /// A value that is neither a number nor a string, an expression that does not parse, a
    /// reserved name, an unknown name, a cycle, a division by zero or a non-finite value.
    pub fn from_toml(table: &toml::Table) -> Result<Self, ExprError> {
        let mut defs = Vec::with_capacity(table.len());
        for (name, value) in table {
            let field = format!("parameters.{name}");
            let def = match value {
                toml::Value::Integer(i) => Definition::Number(*i as f64),
                toml::Value::Float(f) => Definition::Number(*f),
                toml::Value::String(s) => {
                    Definition::Expr(parse(s).map_err(|e| e.in_field(&field))?)
                }
                other => {
                    return Err(ExprError::WrongType {
                        found: other.type_str().into(),
                    }
                    .in_field(field))
                }
            };
            defs.push((name.clone(), def));
        }
        Self::from_definitions(defs)
    }

    /// Builds parameters from definitions; errors are located in `parameters.NAME`.
    ///
    /// # Errors
    /// As [`Parameters::from_toml`].
    pub fn from_definitions(definitions: Vec<(String, Definition)>) -> Result<Self, ExprError> {
        for (i, (name, _)) in definitions.iter().enumerate() {
            let field = format!("parameters.{name}");
            if is_reserved(name) {
                return Err(ExprError::Reserved { name: name.clone() }.in_field(field));
            }
            if !is_identifier(name) {
                return Err(ExprError::Parse {
                    input: name.clone(),
                    column: 1,
                    message:
                        "a parameter's name must be a letter or _ followed by letters, digits or _"
                            .into(),
                }
                .in_field(field));
            }
            if definitions[..i].iter().any(|(n, _)| n == name) {
                return Err(ExprError::Parse {
                    input: name.clone(),
                    column: 1,
                    message: "the parameter is defined twice".into(),
                }
                .in_field(field));
            }
        }
        let mut p = Parameters {
            definitions,
            values: BTreeMap::new(),
        };
        p.evaluate_all()?;
        Ok(p)
    }

    fn evaluate_all(&mut self) -> Result<(), ExprError> {
        self.values.clear();
        let mut stack: Vec<String> = Vec::new();
        for i in 0..self.definitions.len() {
            let name = self.definitions[i].0.clone();
            self.evaluate(&name, &mut stack)?;
        }
        Ok(())
    }

    fn evaluate(&mut self, name: &str, stack: &mut Vec<String>) -> Result<f64, ExprError> {
        if let Some(&v) = self.values.get(name) {
            return Ok(v);
        }
        if let Some(start) = stack.iter().position(|n| n == name) {
            let mut cycle: Vec<String> = stack[start..].to_vec();
            cycle.push(name.into());
            return Err(ExprError::Cycle { cycle }.in_field(format!("parameters.{}", stack[start])));
        }
        let field = format!("parameters.{name}");
        let def = match self.definitions.iter().find(|(n, _)| n == name) {
            Some((_, d)) => d.clone(),
            None => return Err(ExprError::UnknownName { name: name.into() }),
        };
        let value = match def {
            Definition::Number(v) => {
                if !v.is_finite() {
                    return Err(ExprError::NonFinite {
                        expr: v.to_string(),
                        value: v,
                    }
                    .in_field(field));
                }
                v
            }
            Definition::Expr(e) => {
                stack.push(name.into());
                let usage = e.usage();
                for dep in &usage.names {
                    if let Err(err) = self.evaluate(dep, stack) {
                        stack.pop();
                        return Err(err.in_field(&field));
                    }
                }
                stack.pop();
                e.eval(&*self).map_err(|err| err.in_field(&field))?
            }
        };
        self.values.insert(name.into(), value);
        Ok(value)
    }

    /// The value of a parameter.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.values.get(name).copied()
    }

    /// Whether a parameter of that name exists.
    pub fn contains(&self, name: &str) -> bool {
        self.values.contains_key(name)
    }

    /// The definition of a parameter.
    pub fn definition(&self, name: &str) -> Option<&Definition> {
        self.definitions
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, d)| d)
    }

    /// The names, in the order of their definitions.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.definitions.iter().map(|(n, _)| n.as_str())
    }

    /// `(name, value)` in the order of the definitions.
    pub fn iter(&self) -> impl Iterator<Item = (&str, f64)> {
        self.definitions
            .iter()
            .map(|(n, _)| (n.as_str(), self.values[n]))
    }

    /// The number of parameters.
    pub fn len(&self) -> usize {
        self.definitions.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.definitions.is_empty()
    }

    /// Redefines parameter `name` as the number `value` and re-evaluates the parameters defined
    /// from it (for sweeps). On error the parameters are unchanged.
    ///
    /// # Errors
    /// [`ExprError::UnknownName`] if there is no such parameter; the evaluation errors of the
    /// parameters that depend on it (a division by zero at the new value, say).
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ExprError> {
        let mut next = self.clone();
        match next.definitions.iter_mut().find(|(n, _)| n == name) {
            Some((_, d)) => *d = Definition::Number(value),
            None => return Err(ExprError::UnknownName { name: name.into() }),
        }
        next.evaluate_all()?;
        *self = next;
        Ok(())
    }

    /// A copy with `name` set to `value` ([`Parameters::set`]).
    ///
    /// # Errors
    /// As [`Parameters::set`].
    pub fn with_value(&self, name: &str, value: f64) -> Result<Self, ExprError> {
        let mut p = self.clone();
        p.set(name, value)?;
        Ok(p)
    }

    /// Evaluates an expression of the parameters (no state values).
    ///
    /// # Errors
    /// As [`Expr::eval`].
    pub fn eval(&self, expr: &Expr) -> Result<f64, ExprError> {
        expr.eval(self)
    }

    /// Parses and evaluates an expression of the parameters.
    ///
    /// # Errors
    /// As [`parse`] and [`Expr::eval`].
    pub fn eval_str(&self, text: &str) -> Result<f64, ExprError> {
        parse(text)?.eval(self)
    }

    /// The total derivatives `dq/dp` of every parameter `q` with respect to the parameter `wrt`,
    /// by the chain rule through the definitions: `1` for `wrt` itself, `0` for any other number,
    /// and for `q` defined by an expression `e`, `sum_r (de/dr) (dr/dp)` over the parameters `r`
    /// that `e` names, each partial derivative symbolic ([`Expr::derivative`]) and evaluated at
    /// the parameters' values. `wrt` itself has derivative `1` even when it is defined by an
    /// expression: it is varied as [`Parameters::set`] varies it, as a number, its definition
    /// replaced.
    ///
    /// ```
    /// use torsional_dr::expr::Parameters;
    /// let t: toml::Table = toml::from_str("a = 2.0\nb = \"a^2\"\nc = \"3 * b + a\"").unwrap();
    /// let p = Parameters::from_toml(&t).unwrap();
    /// let d = p.derivatives_with_respect_to("a").unwrap();
    /// assert_eq!((d["a"], d["b"], d["c"]), (1.0, 4.0, 13.0));
    /// assert_eq!(p.derivatives_with_respect_to("b").unwrap()["c"], 3.0);
    /// ```
    ///
    /// # Errors
    /// [`ExprError::UnknownName`] if `wrt` is not a parameter; the evaluation errors of a partial
    /// derivative at the parameters' values (`sqrt(q)` at `q = 0` divides by zero), located in
    /// `parameters.NAME`.
    pub fn derivatives_with_respect_to(
        &self,
        wrt: &str,
    ) -> Result<BTreeMap<String, f64>, ExprError> {
        if !self.contains(wrt) {
            return Err(ExprError::UnknownName { name: wrt.into() });
        }
        let mut done = BTreeMap::new();
        for (name, _) in &self.definitions {
            self.parameter_derivative(name, wrt, &mut done)?;
        }
        Ok(done)
    }

    fn parameter_derivative(
        &self,
        name: &str,
        wrt: &str,
        done: &mut BTreeMap<String, f64>,
    ) -> Result<f64, ExprError> {
        if let Some(&d) = done.get(name) {
            return Ok(d);
        }
        let d = match self.definition(name) {
            None => return Err(ExprError::UnknownName { name: name.into() }),
            // `wrt` varies on its own even if the file defines it from others, as
            // `Parameters::set` (and so `--vary`) redefines it as a number.
            _ if name == wrt => 1.0,
            Some(Definition::Number(_)) => 0.0,
            Some(Definition::Expr(e)) => {
                // The definitions are acyclic (checked when they were read): the recursion ends.
                for dep in &e.usage().names {
                    if self.contains(dep) {
                        self.parameter_derivative(dep, wrt, done)?;
                    }
                }
                self.chain_rule(e, done)
                    .map_err(|err| err.in_field(format!("parameters.{name}")))?
            }
        };
        done.insert(name.into(), d);
        Ok(d)
    }

    /// `sum_r (de/dr) (dr/dp)` over the parameters `r` that `e` names, given every `dr/dp`.
    fn chain_rule(&self, e: &Expr, derivatives: &BTreeMap<String, f64>) -> Result<f64, ExprError> {
        let mut total = 0.0;
        for dep in &e.usage().names {
            let dr = derivatives.get(dep).copied().unwrap_or(0.0);
            if dr != 0.0 {
                let partial = e.derivative(&Variable::Current(dep.clone())).simplified();
                total += partial.eval(self)? * dr;
            }
        }
        if total.is_finite() {
            Ok(total)
        } else {
            Err(ExprError::NonFinite {
                expr: e.to_string(),
                value: total,
            })
        }
    }

    /// The total derivative of an expression of the parameters, given the derivatives of every
    /// parameter from [`Parameters::derivatives_with_respect_to`].
    ///
    /// # Errors
    /// The evaluation errors of a partial derivative (see [`Expr::eval`]).
    pub fn total_derivative(
        &self,
        expr: &Expr,
        derivatives: &BTreeMap<String, f64>,
    ) -> Result<f64, ExprError> {
        self.chain_rule(expr, derivatives)
    }
}

impl Env for Parameters {
    fn name(&self, name: &str) -> Option<f64> {
        self.get(name)
    }
}

/// A problem-file value that is a number or a string expression of the parameters; deserialise
/// it from TOML with serde and evaluate it with [`NumberOrExpr::evaluate`].
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum NumberOrExpr {
    /// A number.
    Number(f64),
    /// An expression of the parameters.
    Expr(String),
}

impl NumberOrExpr {
    /// The value, given the parameters; errors are located in `field`.
    ///
    /// # Errors
    /// A parse error, an unknown name, a division by zero or a non-finite value, in `field`.
    pub fn evaluate(&self, field: &str, params: &Parameters) -> Result<f64, ExprError> {
        match self {
            NumberOrExpr::Number(v) => finite_number(*v, field),
            NumberOrExpr::Expr(s) => params.eval_str(s).map_err(|e| e.in_field(field)),
        }
    }

    /// The total derivative with respect to one parameter, given the derivatives of every
    /// parameter ([`Parameters::derivatives_with_respect_to`]): `0` for a number; errors are
    /// located in `field`.
    ///
    /// # Errors
    /// A parse error, or an evaluation error of a partial derivative, in `field`.
    pub fn derivative(
        &self,
        field: &str,
        params: &Parameters,
        derivatives: &BTreeMap<String, f64>,
    ) -> Result<f64, ExprError> {
        match self {
            NumberOrExpr::Number(_) => Ok(0.0),
            NumberOrExpr::Expr(s) => parse(s)
                .and_then(|e| params.total_derivative(&e, derivatives))
                .map_err(|e| e.in_field(field)),
        }
    }
}

fn finite_number(v: f64, field: &str) -> Result<f64, ExprError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ExprError::NonFinite {
            expr: v.to_string(),
            value: v,
        }
        .in_field(field))
    }
}

/// The value of a TOML value that is a number or a string expression of the parameters; errors
/// are located in `field` (e.g. `linear_system.a0[1][0]: unknown name "kk"`).
///
/// # Errors
/// [`ExprError::WrongType`] for other TOML types, and the errors of [`NumberOrExpr::evaluate`].
pub fn value_from_toml(
    value: &toml::Value,
    field: &str,
    params: &Parameters,
) -> Result<f64, ExprError> {
    match value {
        toml::Value::Integer(i) => finite_number(*i as f64, field),
        toml::Value::Float(f) => finite_number(*f, field),
        toml::Value::String(s) => params.eval_str(s).map_err(|e| e.in_field(field)),
        other => Err(ExprError::WrongType {
            found: other.type_str().into(),
        }
        .in_field(field)),
    }
}
