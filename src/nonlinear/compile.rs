//! Expression trees compiled for fast evaluation: parameters replaced by their values, states by
//! their indices, delayed values by `(delay index, state index)`. The right-hand side and the
//! Jacobian entries are evaluated this way, thousands of times per simulated time unit.

use crate::expr::{Expr, Function};

/// A compiled expression.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Node {
    Const(f64),
    /// `x_j(t)`.
    State(usize),
    /// `x_j(t - tau_k)`: `(k, j)`.
    Lag(usize, usize),
    Neg(Box<Node>),
    Add(Box<Node>, Box<Node>),
    Sub(Box<Node>, Box<Node>),
    Mul(Box<Node>, Box<Node>),
    Div(Box<Node>, Box<Node>),
    Pow(Box<Node>, Box<Node>),
    /// An integer power (`powi`: exact for negative bases, faster).
    Powi(Box<Node>, i32),
    Call(Function, Box<Node>),
}

/// How names and delayed values resolve, for [`compile`].
pub(crate) trait Resolver {
    /// A bare name: `Node::State(j)` or `Node::Const(parameter value)`.
    fn name(&self, name: &str) -> Node;
    /// `state(t - delay)`: `Node::Lag(k, j)`, or `Node::State(j)` for a zero delay.
    fn delayed(&self, state: &str, delay: &Expr) -> Node;
}

/// Compiles an expression whose names were validated (the resolver never fails).
pub(crate) fn compile(e: &Expr, r: &dyn Resolver) -> Node {
    let b = |e: &Expr| Box::new(compile(e, r));
    match e {
        Expr::Number(v) => Node::Const(*v),
        Expr::Name(n) | Expr::Current(n) => r.name(n),
        Expr::Delayed { state, delay } => r.delayed(state, delay),
        Expr::Neg(a) => Node::Neg(b(a)),
        Expr::Add(x, y) => Node::Add(b(x), b(y)),
        Expr::Sub(x, y) => Node::Sub(b(x), b(y)),
        Expr::Mul(x, y) => Node::Mul(b(x), b(y)),
        Expr::Div(x, y) => Node::Div(b(x), b(y)),
        Expr::Pow(x, y) => match compile(y, r) {
            Node::Const(p) if p.fract() == 0.0 && p.abs() <= 64.0 => Node::Powi(b(x), p as i32),
            exponent => Node::Pow(b(x), Box::new(exponent)),
        },
        Expr::Call(f, a) => Node::Call(*f, b(a)),
    }
}

impl Node {
    /// The value at current state `x` and delayed states `lag[k] = x(t - tau_k)`.
    pub(crate) fn eval(&self, x: &[f64], lag: &[&[f64]]) -> f64 {
        match self {
            Node::Const(v) => *v,
            Node::State(j) => x[*j],
            Node::Lag(k, j) => lag[*k][*j],
            Node::Neg(a) => -a.eval(x, lag),
            Node::Add(a, b) => a.eval(x, lag) + b.eval(x, lag),
            Node::Sub(a, b) => a.eval(x, lag) - b.eval(x, lag),
            Node::Mul(a, b) => a.eval(x, lag) * b.eval(x, lag),
            Node::Div(a, b) => a.eval(x, lag) / b.eval(x, lag),
            Node::Pow(a, b) => a.eval(x, lag).powf(b.eval(x, lag)),
            Node::Powi(a, n) => a.eval(x, lag).powi(*n),
            Node::Call(f, a) => f.apply(a.eval(x, lag)),
        }
    }

    /// The value with every delayed state equal to the current one (at an equilibrium).
    pub(crate) fn eval_constant(&self, x: &[f64]) -> f64 {
        match self {
            Node::Const(v) => *v,
            Node::State(j) | Node::Lag(_, j) => x[*j],
            Node::Neg(a) => -a.eval_constant(x),
            Node::Add(a, b) => a.eval_constant(x) + b.eval_constant(x),
            Node::Sub(a, b) => a.eval_constant(x) - b.eval_constant(x),
            Node::Mul(a, b) => a.eval_constant(x) * b.eval_constant(x),
            Node::Div(a, b) => a.eval_constant(x) / b.eval_constant(x),
            Node::Pow(a, b) => a.eval_constant(x).powf(b.eval_constant(x)),
            Node::Powi(a, n) => a.eval_constant(x).powi(*n),
            Node::Call(f, a) => f.apply(a.eval_constant(x)),
        }
    }
}
