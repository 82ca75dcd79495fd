//! The expression tree, its printing, its evaluation against an [`Env`], and the names and
//! delayed values it uses.

use std::collections::BTreeSet;
use std::fmt;

use super::error::ExprError;

/// The functions of the language.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Function {
    /// `sqrt`.
    Sqrt,
    /// `exp`.
    Exp,
    /// `ln`, the natural logarithm.
    Ln,
    /// `sin`.
    Sin,
    /// `cos`.
    Cos,
    /// `tan`.
    Tan,
    /// `abs`.
    Abs,
    /// `sign` (`-1`, `0`, `1`): the derivative of `abs`; accepted by the parser as well.
    Sign,
    /// `tanh` (an extension of the contract's list: the neuron models' sigmoid).
    Tanh,
    /// `sinh` (extension).
    Sinh,
    /// `cosh` (extension).
    Cosh,
}

impl Function {
    /// Every function, in the order of [`Function::name`].
    pub const ALL: [Function; 11] = [
        Function::Sqrt,
        Function::Exp,
        Function::Ln,
        Function::Sin,
        Function::Cos,
        Function::Tan,
        Function::Abs,
        Function::Sign,
        Function::Tanh,
        Function::Sinh,
        Function::Cosh,
    ];

    /// The function's name in the language.
    pub fn name(self) -> &'static str {
        match self {
            Function::Sqrt => "sqrt",
            Function::Exp => "exp",
            Function::Ln => "ln",
            Function::Sin => "sin",
            Function::Cos => "cos",
            Function::Tan => "tan",
            Function::Abs => "abs",
            Function::Sign => "sign",
            Function::Tanh => "tanh",
            Function::Sinh => "sinh",
            Function::Cosh => "cosh",
        }
    }

    /// The function of that name.
    pub fn from_name(name: &str) -> Option<Function> {
        Function::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The function's value.
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Function::Sqrt => x.sqrt(),
            Function::Exp => x.exp(),
            Function::Ln => x.ln(),
            Function::Sin => x.sin(),
            Function::Cos => x.cos(),
            Function::Tan => x.tan(),
            Function::Abs => x.abs(),
            Function::Tanh => x.tanh(),
            Function::Sinh => x.sinh(),
            Function::Cosh => x.cosh(),
            Function::Sign => {
                if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
        }
    }
}

/// Names that cannot be parameters or states: `t`, `pi` and the functions.
pub fn is_reserved(name: &str) -> bool {
    name == "t" || name == "pi" || Function::from_name(name).is_some()
}

/// An expression. `pi` is parsed as the number; a bare name is a parameter or, in an equation,
/// the current value of a state.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A number.
    Number(f64),
    /// A bare name: a parameter, or a state's current value.
    Name(String),
    /// `NAME(t)`: a state's current value, written explicitly.
    Current(String),
    /// `NAME(t - DELAY)`: a state's delayed value; `delay` is an expression of parameters.
    Delayed {
        /// The state.
        state: String,
        /// The delay.
        delay: Box<Expr>,
    },
    /// `-a`.
    Neg(Box<Expr>),
    /// `a + b`.
    Add(Box<Expr>, Box<Expr>),
    /// `a - b`.
    Sub(Box<Expr>, Box<Expr>),
    /// `a * b`.
    Mul(Box<Expr>, Box<Expr>),
    /// `a / b`.
    Div(Box<Expr>, Box<Expr>),
    /// `a ^ b`.
    Pow(Box<Expr>, Box<Expr>),
    /// `f(a)`.
    Call(Function, Box<Expr>),
}

/// Values an expression is evaluated against.
pub trait Env {
    /// The value of a bare name (a parameter, or a state's current value), `None` if unknown.
    fn name(&self, name: &str) -> Option<f64>;
    /// The current value of a state, `None` if `state` is not one (or no states are available).
    fn current(&self, state: &str) -> Option<f64> {
        let _ = state;
        None
    }
    /// The value of `state` at `t - delay`, `None` if not available.
    fn delayed(&self, state: &str, delay: f64) -> Option<f64> {
        let _ = (state, delay);
        None
    }
}

/// A simple [`Env`]: names, current and delayed state values given one by one.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Bindings {
    names: Vec<(String, f64)>,
    current: Vec<(String, f64)>,
    delayed: Vec<(String, f64, f64)>,
}

impl Bindings {
    /// No values.
    pub fn new() -> Self {
        Self::default()
    }

    /// Binds a bare name (a parameter).
    pub fn with(mut self, name: &str, value: f64) -> Self {
        self.names.retain(|(n, _)| n != name);
        self.names.push((name.into(), value));
        self
    }

    /// Binds a state's current value (`state` and `state(t)`).
    pub fn with_current(mut self, state: &str, value: f64) -> Self {
        self.current.retain(|(n, _)| n != state);
        self.current.push((state.into(), value));
        self.with(state, value)
    }

    /// Binds `state(t - delay)`.
    pub fn with_delayed(mut self, state: &str, delay: f64, value: f64) -> Self {
        self.delayed.push((state.into(), delay, value));
        self
    }
}

impl Env for Bindings {
    fn name(&self, name: &str) -> Option<f64> {
        self.names.iter().find(|(n, _)| n == name).map(|p| p.1)
    }
    fn current(&self, state: &str) -> Option<f64> {
        self.current.iter().find(|(n, _)| n == state).map(|p| p.1)
    }
    fn delayed(&self, state: &str, delay: f64) -> Option<f64> {
        self.delayed
            .iter()
            .find(|(n, d, _)| n == state && (d - delay).abs() <= 1e-12 * d.abs().max(1.0))
            .map(|p| p.2)
    }
}

/// The names and state values an expression uses ([`Expr::usage`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Usage {
    /// Bare names outside delays (parameters, or states' current values).
    pub names: BTreeSet<String>,
    /// States written `NAME(t)`.
    pub current: BTreeSet<String>,
    /// Distinct `(state, delay)` of `NAME(t - DELAY)`, in order of first appearance (delays
    /// compared as trees).
    pub delayed: Vec<(String, Expr)>,
}

impl Usage {
    /// Every name the delays use.
    pub fn delay_names(&self) -> BTreeSet<String> {
        let mut out = BTreeSet::new();
        for (_, d) in &self.delayed {
            out.extend(d.usage().names);
        }
        out
    }

    /// The distinct delay expressions, in order of first appearance.
    pub fn delays(&self) -> Vec<Expr> {
        let mut out: Vec<Expr> = Vec::new();
        for (_, d) in &self.delayed {
            if !out.contains(d) {
                out.push(d.clone());
            }
        }
        out
    }
}

impl Expr {
    /// Evaluates the expression. Every sub-expression must be finite and no divisor zero.
    ///
    /// # Errors
    /// [`ExprError::UnknownName`], [`ExprError::NotAState`], [`ExprError::DivisionByZero`],
    /// [`ExprError::NonFinite`].
    pub fn eval(&self, env: &dyn Env) -> Result<f64, ExprError> {
        let value = match self {
            Expr::Number(v) => *v,
            Expr::Name(n) => env
                .name(n)
                .ok_or_else(|| ExprError::UnknownName { name: n.clone() })?,
            Expr::Current(s) => env
                .current(s)
                .ok_or_else(|| ExprError::NotAState { name: s.clone() })?,
            Expr::Delayed { state, delay } => {
                let d = delay.eval(env)?;
                env.delayed(state, d).ok_or_else(|| ExprError::NotAState {
                    name: state.clone(),
                })?
            }
            Expr::Neg(a) => -a.eval(env)?,
            Expr::Add(a, b) => a.eval(env)? + b.eval(env)?,
            Expr::Sub(a, b) => a.eval(env)? - b.eval(env)?,
            Expr::Mul(a, b) => a.eval(env)? * b.eval(env)?,
            Expr::Div(a, b) => {
                let num = a.eval(env)?;
                let den = b.eval(env)?;
                if den == 0.0 {
                    return Err(ExprError::DivisionByZero {
                        expr: self.to_string(),
                    });
                }
                num / den
            }
            Expr::Pow(a, b) => a.eval(env)?.powf(b.eval(env)?),
            Expr::Call(f, a) => f.apply(a.eval(env)?),
        };
        if value.is_finite() {
            Ok(value)
        } else {
            Err(ExprError::NonFinite {
                expr: self.to_string(),
                value,
            })
        }
    }

    /// The names and state values the expression uses.
    pub fn usage(&self) -> Usage {
        let mut u = Usage::default();
        self.collect(&mut u);
        u
    }

    fn collect(&self, u: &mut Usage) {
        match self {
            Expr::Number(_) => {}
            Expr::Name(n) => {
                u.names.insert(n.clone());
            }
            Expr::Current(s) => {
                u.current.insert(s.clone());
            }
            Expr::Delayed { state, delay } => {
                let key = (state.clone(), (**delay).clone());
                if !u.delayed.contains(&key) {
                    u.delayed.push(key);
                }
            }
            Expr::Neg(a) | Expr::Call(_, a) => a.collect(u),
            Expr::Add(a, b)
            | Expr::Sub(a, b)
            | Expr::Mul(a, b)
            | Expr::Div(a, b)
            | Expr::Pow(a, b) => {
                a.collect(u);
                b.collect(u);
            }
        }
    }

    /// The number of nodes of the tree.
    pub fn size(&self) -> usize {
        match self {
            Expr::Number(_) | Expr::Name(_) | Expr::Current(_) => 1,
            Expr::Delayed { delay, .. } => 1 + delay.size(),
            Expr::Neg(a) | Expr::Call(_, a) => 1 + a.size(),
            Expr::Add(a, b)
            | Expr::Sub(a, b)
            | Expr::Mul(a, b)
            | Expr::Div(a, b)
            | Expr::Pow(a, b) => 1 + a.size() + b.size(),
        }
    }

    /// Binding strength for printing: sums 1, products 2, negation 3, powers 4, atoms 5.
    fn precedence(&self) -> u8 {
        match self {
            Expr::Add(..) | Expr::Sub(..) => 1,
            Expr::Mul(..) | Expr::Div(..) => 2,
            Expr::Neg(_) => 3,
            Expr::Number(v) if *v < 0.0 || v.to_string().contains('e') => 3,
            Expr::Pow(..) => 4,
            _ => 5,
        }
    }

    fn fmt_at(&self, f: &mut fmt::Formatter<'_>, min: u8) -> fmt::Result {
        if self.precedence() < min {
            write!(f, "(")?;
            self.fmt_at(f, 0)?;
            return write!(f, ")");
        }
        match self {
            Expr::Number(v) => write!(f, "{v}"),
            Expr::Name(n) => write!(f, "{n}"),
            Expr::Current(s) => write!(f, "{s}(t)"),
            Expr::Delayed { state, delay } => {
                write!(f, "{state}(t - ")?;
                delay.fmt_at(f, 2)?;
                write!(f, ")")
            }
            Expr::Neg(a) => {
                write!(f, "-")?;
                a.fmt_at(f, 3)
            }
            Expr::Add(a, b) => {
                a.fmt_at(f, 1)?;
                write!(f, " + ")?;
                b.fmt_at(f, 2)
            }
            Expr::Sub(a, b) => {
                a.fmt_at(f, 1)?;
                write!(f, " - ")?;
                b.fmt_at(f, 2)
            }
            Expr::Mul(a, b) => {
                a.fmt_at(f, 2)?;
                write!(f, " * ")?;
                b.fmt_at(f, 3)
            }
            Expr::Div(a, b) => {
                a.fmt_at(f, 2)?;
                write!(f, " / ")?;
                b.fmt_at(f, 3)
            }
            Expr::Pow(a, b) => {
                a.fmt_at(f, 5)?;
                write!(f, "^")?;
                b.fmt_at(f, 3)
            }
            Expr::Call(func, a) => {
                write!(f, "{}(", func.name())?;
                a.fmt_at(f, 0)?;
                write!(f, ")")
            }
        }
    }
}

/// Prints the expression in the language's syntax (it parses back to the same tree, with `pi`
/// printed as its value).
impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.fmt_at(f, 0)
    }
}
