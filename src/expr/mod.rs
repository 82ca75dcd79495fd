//! Expressions of problem files (design document §8): numbers, names, `+ - * / ^` (`^`
//! right-associative and binding tighter than unary minus, so `-x^2 = -(x^2)`), parentheses, the
//! functions `sqrt exp ln sin cos tan abs` (and `sign`, the derivative of `abs`), the constant
//! `pi`, a state's current value `NAME` or `NAME(t)` and its delayed value `NAME(t - DELAY)` with
//! `DELAY` an expression of parameters.
//!
//! - [`parse`]: text to an [`Expr`] tree ([`ExprError::Parse`] gives the column).
//! - [`Expr::eval`]: evaluation against an [`Env`] (parameters, current and delayed states);
//!   every sub-expression is checked finite and every divisor non-zero.
//! - [`Expr::derivative`]: exact symbolic derivatives with respect to a [`Variable`], a current or
//!   a delayed state value, for the Jacobians `df/dx(t)` and `df/dx(t - tau_k)` of a nonlinear
//!   system's linearisation (differentiation rules as in any calculus text; the simplification of
//!   trivial terms is that of computer-algebra systems, e.g. Cohen, *Computer Algebra and
//!   Symbolic Computation*, A K Peters 2003, ch. 3).
//! - [`Expr::usage`]: the names, current and delayed state values an expression uses.
//! - [`Parameters`]: the `[parameters]` table (numbers or expressions of each other, cycles and
//!   unknown names detected), [`value_from_toml`] and [`NumberOrExpr`] for a field that takes a
//!   number or an expression.
//!
//! A small parser is written here rather than taking an expression crate (`meval`, `evalexpr`,
//! `fasteval`): none of them parses `NAME(t - DELAY)` as a delayed state value, and none gives a
//! tree to differentiate symbolically, which the exact Jacobians need.

mod ast;
mod diff;
mod error;
mod parameters;
mod parse;
#[cfg(test)]
mod tests;

pub use ast::{is_reserved, Bindings, Env, Expr, Function, Usage};
pub use diff::Variable;
pub use error::ExprError;
pub use parameters::{is_identifier, value_from_toml, Definition, NumberOrExpr, Parameters};
pub use parse::{parse, MAX_LENGTH, MAX_NESTING};
