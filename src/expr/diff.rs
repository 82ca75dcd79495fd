//! Symbolic differentiation with respect to a state's current or delayed value, with the trivial
//! simplifications (`0 + a = a`, `1 * a = a`, `0 * a = 0`, `a ^ 1 = a`, constants folded) that
//! keep derivative trees small.
//!
//! The rules are the usual ones: sum, product and quotient rules, the chain rule for the
//! functions, `d(u^c) = c u^(c-1) du` for an exponent free of the variable and
//! `d(u^v) = u^v (dv ln u + v du / u)` otherwise; `d|u| = sign(u) du`. Parameters and delays are
//! constants. Two delayed values are the same variable when their states are equal and their
//! delay expressions are equal as trees (the parser writes `t - tau - 1` and `t - (tau + 1)` the
//! same way).

use super::ast::{Expr, Function};

/// A variable to differentiate with respect to.
#[derive(Debug, Clone, PartialEq)]
pub enum Variable {
    /// A state's current value `NAME(t)` (also written as the bare name).
    Current(String),
    /// A state's delayed value `NAME(t - DELAY)`.
    Delayed {
        /// The state.
        state: String,
        /// The delay expression.
        delay: Expr,
    },
}

impl Expr {
    /// The derivative with respect to `wrt`, simplified.
    ///
    /// ```
    /// use torsional_dr::expr::{parse, Variable};
    /// let e = parse("x^3 + 2 * x(t - 1)").unwrap();
    /// assert_eq!(e.derivative(&Variable::Current("x".into())).to_string(), "3 * x^2");
    /// ```
    pub fn derivative(&self, wrt: &Variable) -> Expr {
        match self {
            Expr::Number(_) => zero(),
            Expr::Name(n) | Expr::Current(n) => match wrt {
                Variable::Current(s) if s == n => one(),
                _ => zero(),
            },
            Expr::Delayed { state, delay } => match wrt {
                Variable::Delayed { state: s, delay: d } if s == state && d == &**delay => one(),
                _ => zero(),
            },
            Expr::Neg(a) => neg(a.derivative(wrt)),
            Expr::Add(a, b) => add(a.derivative(wrt), b.derivative(wrt)),
            Expr::Sub(a, b) => sub(a.derivative(wrt), b.derivative(wrt)),
            Expr::Mul(a, b) => add(
                mul(a.derivative(wrt), (**b).clone()),
                mul((**a).clone(), b.derivative(wrt)),
            ),
            Expr::Div(a, b) => {
                let da = a.derivative(wrt);
                let db = b.derivative(wrt);
                if is_zero(&db) {
                    div(da, (**b).clone())
                } else {
                    div(
                        sub(mul(da, (**b).clone()), mul((**a).clone(), db)),
                        pow((**b).clone(), Expr::Number(2.0)),
                    )
                }
            }
            Expr::Pow(a, b) => {
                let da = a.derivative(wrt);
                let db = b.derivative(wrt);
                if is_zero(&db) {
                    let lowered = pow((**a).clone(), sub((**b).clone(), one()));
                    mul(mul((**b).clone(), lowered), da)
                } else {
                    let ln_a = Expr::Call(Function::Ln, a.clone());
                    let inner = add(mul(db, ln_a), mul((**b).clone(), div(da, (**a).clone())));
                    mul(self.clone(), inner)
                }
            }
            Expr::Call(f, a) => {
                let da = a.derivative(wrt);
                if is_zero(&da) {
                    return zero();
                }
                let u = (**a).clone();
                let outer = match f {
                    Function::Sqrt => div(one(), mul(Expr::Number(2.0), self.clone())),
                    Function::Exp => self.clone(),
                    Function::Ln => div(one(), u),
                    Function::Sin => Expr::Call(Function::Cos, Box::new(u)),
                    Function::Cos => neg(Expr::Call(Function::Sin, Box::new(u))),
                    Function::Tan => div(
                        one(),
                        pow(Expr::Call(Function::Cos, Box::new(u)), Expr::Number(2.0)),
                    ),
                    Function::Abs => Expr::Call(Function::Sign, Box::new(u)),
                    Function::Tanh => div(
                        one(),
                        pow(Expr::Call(Function::Cosh, Box::new(u)), Expr::Number(2.0)),
                    ),
                    Function::Sinh => Expr::Call(Function::Cosh, Box::new(u)),
                    Function::Cosh => Expr::Call(Function::Sinh, Box::new(u)),
                    // Piecewise constant: zero wherever it is differentiable.
                    Function::Sign => zero(),
                };
                mul(outer, da)
            }
        }
    }

    /// The expression with its trivial terms removed and its constant sub-expressions folded
    /// (the same simplifications [`Expr::derivative`] applies).
    pub fn simplified(&self) -> Expr {
        match self {
            Expr::Number(_) | Expr::Name(_) | Expr::Current(_) => self.clone(),
            Expr::Delayed { state, delay } => Expr::Delayed {
                state: state.clone(),
                delay: Box::new(delay.simplified()),
            },
            Expr::Neg(a) => neg(a.simplified()),
            Expr::Add(a, b) => add(a.simplified(), b.simplified()),
            Expr::Sub(a, b) => sub(a.simplified(), b.simplified()),
            Expr::Mul(a, b) => mul(a.simplified(), b.simplified()),
            Expr::Div(a, b) => div(a.simplified(), b.simplified()),
            Expr::Pow(a, b) => pow(a.simplified(), b.simplified()),
            Expr::Call(f, a) => {
                let a = a.simplified();
                match a {
                    Expr::Number(v) if f.apply(v).is_finite() => Expr::Number(f.apply(v)),
                    a => Expr::Call(*f, Box::new(a)),
                }
            }
        }
    }
}

fn zero() -> Expr {
    Expr::Number(0.0)
}

fn one() -> Expr {
    Expr::Number(1.0)
}

fn is_zero(e: &Expr) -> bool {
    matches!(e, Expr::Number(v) if *v == 0.0)
}

fn is_one(e: &Expr) -> bool {
    matches!(e, Expr::Number(v) if *v == 1.0)
}

fn number(e: &Expr) -> Option<f64> {
    match e {
        Expr::Number(v) => Some(*v),
        _ => None,
    }
}

/// `Some(Number(v))` when `v` is finite: folding never hides a division by zero or an overflow
/// that evaluation would report.
fn fold(v: f64) -> Option<Expr> {
    v.is_finite().then_some(Expr::Number(v))
}

fn neg(a: Expr) -> Expr {
    match a {
        Expr::Number(v) => Expr::Number(-v),
        Expr::Neg(inner) => *inner,
        a => Expr::Neg(Box::new(a)),
    }
}

fn add(a: Expr, b: Expr) -> Expr {
    if is_zero(&a) {
        return b;
    }
    if is_zero(&b) {
        return a;
    }
    if let (Some(x), Some(y)) = (number(&a), number(&b)) {
        if let Some(e) = fold(x + y) {
            return e;
        }
    }
    if let Expr::Neg(nb) = b {
        return sub(a, *nb);
    }
    Expr::Add(Box::new(a), Box::new(b))
}

fn sub(a: Expr, b: Expr) -> Expr {
    if is_zero(&b) {
        return a;
    }
    if is_zero(&a) {
        return neg(b);
    }
    if let (Some(x), Some(y)) = (number(&a), number(&b)) {
        if let Some(e) = fold(x - y) {
            return e;
        }
    }
    Expr::Sub(Box::new(a), Box::new(b))
}

fn mul(a: Expr, b: Expr) -> Expr {
    if is_zero(&a) || is_zero(&b) {
        return zero();
    }
    if is_one(&a) {
        return b;
    }
    if is_one(&b) {
        return a;
    }
    if let (Some(x), Some(y)) = (number(&a), number(&b)) {
        if let Some(e) = fold(x * y) {
            return e;
        }
    }
    if number(&a) == Some(-1.0) {
        return neg(b);
    }
    if number(&b) == Some(-1.0) {
        return neg(a);
    }
    Expr::Mul(Box::new(a), Box::new(b))
}

fn div(a: Expr, b: Expr) -> Expr {
    if is_one(&b) {
        return a;
    }
    if is_zero(&a) && number(&b).is_none_or(|y| y != 0.0) {
        return zero();
    }
    if let (Some(x), Some(y)) = (number(&a), number(&b)) {
        if y != 0.0 {
            if let Some(e) = fold(x / y) {
                return e;
            }
        }
    }
    Expr::Div(Box::new(a), Box::new(b))
}

fn pow(a: Expr, b: Expr) -> Expr {
    if is_zero(&b) {
        return one();
    }
    if is_one(&b) {
        return a;
    }
    if let (Some(x), Some(y)) = (number(&a), number(&b)) {
        if let Some(e) = fold(x.powf(y)) {
            return e;
        }
    }
    Expr::Pow(Box::new(a), Box::new(b))
}
