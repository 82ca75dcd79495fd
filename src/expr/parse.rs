//! The parser: text to [`Expr`] by recursive descent.
//!
//! ```text
//! expr    := term (("+" | "-") term)*
//! term    := unary (("*" | "/") unary)*
//! unary   := ("-" | "+") unary | power
//! power   := primary ("^" unary)?            right-associative; -x^2 = -(x^2), 2^-1 = 0.5
//! primary := NUMBER | "pi" | NAME | FUNCTION "(" expr ")" | NAME "(" ARG ")" | "(" expr ")"
//! ARG     := "t" | "t" "-" expr | any sum of "t" and terms without "t"
//! ```
//! A state argument is read as a sum: `t - tau - 1` and `t - (tau + 1)` both give the delay
//! `tau + 1`; `t` alone gives [`Expr::Current`]. `t` may appear nowhere else.

use super::ast::{Expr, Function};
use super::error::ExprError;

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Number(f64),
    Ident(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    LParen,
    RParen,
    End,
}

impl Token {
    fn describe(&self) -> String {
        match self {
            Token::Number(v) => format!("number {v}"),
            Token::Ident(n) => format!("name \"{n}\""),
            Token::Plus => "\"+\"".into(),
            Token::Minus => "\"-\"".into(),
            Token::Star => "\"*\"".into(),
            Token::Slash => "\"/\"".into(),
            Token::Caret => "\"^\"".into(),
            Token::LParen => "\"(\"".into(),
            Token::RParen => "\")\"".into(),
            Token::End => "the end".into(),
        }
    }
}

/// The longest expression accepted, in characters.
pub const MAX_LENGTH: usize = 4096;

/// The deepest nesting of parentheses (and calls) accepted.
pub const MAX_NESTING: usize = 64;

/// Parses an expression. Longer than [`MAX_LENGTH`] characters or nested deeper than
/// [`MAX_NESTING`] is an error (the evaluation and differentiation recurse over the tree).
///
/// # Errors
/// [`ExprError::Parse`] with the 1-based column of the offending character.
///
/// ```
/// use torsional_dr::expr::{parse, Bindings};
/// let e = parse("beta * x(t - tau) / (1 + x(t - tau)^p) - x").unwrap();
/// let env = Bindings::new()
///     .with("beta", 2.0).with("p", 2.0).with("tau", 1.0)
///     .with_current("x", 0.5).with_delayed("x", 1.0, 1.0);
/// assert_eq!(e.eval(&env).unwrap(), 2.0 * 1.0 / 2.0 - 0.5);
/// ```
pub fn parse(input: &str) -> Result<Expr, ExprError> {
    if input.chars().count() > MAX_LENGTH {
        return Err(ExprError::Parse {
            input: input.chars().take(40).chain("...".chars()).collect(),
            column: MAX_LENGTH + 1,
            message: format!("an expression may have at most {MAX_LENGTH} characters"),
        });
    }
    let tokens = lex(input)?;
    let mut p = Parser {
        input,
        tokens,
        pos: 0,
        state_arg: 0,
        depth: 0,
    };
    let e = p.expr()?;
    let (tok, col) = p.peek();
    if *tok != Token::End {
        return Err(p.error(col, format!("unexpected {}", tok.describe())));
    }
    Ok(e)
}

fn lex(input: &str) -> Result<Vec<(Token, usize)>, ExprError> {
    let chars: Vec<char> = input.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    let err = |column: usize, message: String| ExprError::Parse {
        input: input.into(),
        column,
        message,
    };
    while i < chars.len() {
        let c = chars[i];
        let col = i + 1;
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        let single = match c {
            '+' => Some(Token::Plus),
            '-' => Some(Token::Minus),
            '*' => Some(Token::Star),
            '/' => Some(Token::Slash),
            '^' => Some(Token::Caret),
            '(' => Some(Token::LParen),
            ')' => Some(Token::RParen),
            _ => None,
        };
        if let Some(t) = single {
            out.push((t, col));
            i += 1;
        } else if c.is_ascii_digit() || c == '.' {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                let mut j = i + 1;
                if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
                    j += 1;
                }
                if j < chars.len() && chars[j].is_ascii_digit() {
                    i = j;
                    while i < chars.len() && chars[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let text: String = chars[start..i].iter().collect();
            let v: f64 = text
                .parse()
                .map_err(|_| err(col, format!("\"{text}\" is not a number")))?;
            out.push((Token::Number(v), col));
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            out.push((Token::Ident(chars[start..i].iter().collect()), col));
        } else {
            return Err(err(col, format!("unexpected character '{c}'")));
        }
    }
    out.push((Token::End, chars.len() + 1));
    Ok(out)
}

struct Parser<'a> {
    input: &'a str,
    tokens: Vec<(Token, usize)>,
    pos: usize,
    /// Depth of state arguments being parsed (where `t` is allowed).
    state_arg: usize,
    /// Depth of parentheses and calls.
    depth: usize,
}

impl Parser<'_> {
    fn peek(&self) -> (&Token, usize) {
        let (t, c) = &self.tokens[self.pos];
        (t, *c)
    }

    fn next(&mut self) -> (Token, usize) {
        let t = self.tokens[self.pos].clone();
        if self.pos + 1 < self.tokens.len() {
            self.pos += 1;
        }
        t
    }

    fn error(&self, column: usize, message: String) -> ExprError {
        ExprError::Parse {
            input: self.input.into(),
            column,
            message,
        }
    }

    fn expect_rparen(&mut self, open: usize) -> Result<(), ExprError> {
        let (tok, col) = self.next();
        if tok == Token::RParen {
            Ok(())
        } else {
            Err(self.error(
                col,
                format!(
                    "expected \")\" closing the \"(\" at column {open}, found {}",
                    tok.describe()
                ),
            ))
        }
    }

    fn expr(&mut self) -> Result<Expr, ExprError> {
        let mut acc = self.term()?;
        loop {
            match self.peek().0 {
                Token::Plus => {
                    self.next();
                    acc = Expr::Add(Box::new(acc), Box::new(self.term()?));
                }
                Token::Minus => {
                    self.next();
                    acc = Expr::Sub(Box::new(acc), Box::new(self.term()?));
                }
                _ => return Ok(acc),
            }
        }
    }

    fn term(&mut self) -> Result<Expr, ExprError> {
        let mut acc = self.unary()?;
        loop {
            match self.peek().0 {
                Token::Star => {
                    self.next();
                    acc = Expr::Mul(Box::new(acc), Box::new(self.unary()?));
                }
                Token::Slash => {
                    self.next();
                    acc = Expr::Div(Box::new(acc), Box::new(self.unary()?));
                }
                _ => return Ok(acc),
            }
        }
    }

    fn unary(&mut self) -> Result<Expr, ExprError> {
        match self.peek().0 {
            Token::Minus => {
                self.next();
                Ok(Expr::Neg(Box::new(self.unary()?)))
            }
            Token::Plus => {
                self.next();
                self.unary()
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<Expr, ExprError> {
        let base = self.primary()?;
        if *self.peek().0 == Token::Caret {
            self.next();
            let exponent = self.unary()?;
            Ok(Expr::Pow(Box::new(base), Box::new(exponent)))
        } else {
            Ok(base)
        }
    }

    fn primary(&mut self) -> Result<Expr, ExprError> {
        let (_, col) = self.peek();
        if self.depth >= MAX_NESTING {
            return Err(self.error(col, format!("parentheses nested deeper than {MAX_NESTING}")));
        }
        self.depth += 1;
        let result = self.primary_inner();
        self.depth -= 1;
        result
    }

    fn primary_inner(&mut self) -> Result<Expr, ExprError> {
        let (tok, col) = self.next();
        match tok {
            Token::Number(v) => Ok(Expr::Number(v)),
            Token::LParen => {
                let e = self.expr()?;
                self.expect_rparen(col)?;
                Ok(e)
            }
            Token::Ident(name) => {
                let called = *self.peek().0 == Token::LParen;
                if let Some(f) = Function::from_name(&name) {
                    if !called {
                        return Err(self.error(
                            col,
                            format!("function \"{name}\" needs an argument in parentheses"),
                        ));
                    }
                    let (_, open) = self.next();
                    let arg = self.expr()?;
                    self.expect_rparen(open)?;
                    return Ok(Expr::Call(f, Box::new(arg)));
                }
                if name == "pi" {
                    return Ok(Expr::Number(std::f64::consts::PI));
                }
                if name == "t" {
                    if self.state_arg == 0 || called {
                        return Err(self.error(
                            col,
                            "time \"t\" may appear only in a state's argument, NAME(t) or NAME(t - DELAY)".into(),
                        ));
                    }
                    return Ok(Expr::Name(name));
                }
                if !called {
                    return Ok(Expr::Name(name));
                }
                let (_, open) = self.next();
                self.state_arg += 1;
                let arg = self.expr();
                self.state_arg -= 1;
                let arg = arg?;
                self.expect_rparen(open)?;
                self.state_value(name, arg, open + 1)
            }
            other => Err(self.error(
                col,
                format!(
                    "expected a number, a name or \"(\", found {}",
                    other.describe()
                ),
            )),
        }
    }

    /// `NAME(ARG)`: `ARG` must be `t` plus terms free of `t`.
    fn state_value(&self, state: String, arg: Expr, column: usize) -> Result<Expr, ExprError> {
        let mut terms = Vec::new();
        flatten(arg, true, &mut terms);
        let t = Expr::Name("t".into());
        let mut found_t = false;
        let mut rest = Vec::new();
        for (positive, term) in terms {
            if term == t && positive && !found_t {
                found_t = true;
            } else if term.usage().names.contains("t") || term == t {
                return Err(self.error(
                    column,
                    format!("the argument of \"{state}\" must be t - DELAY with a constant DELAY"),
                ));
            } else {
                rest.push((positive, term));
            }
        }
        if !found_t {
            return Err(self.error(
                column,
                format!("the argument of \"{state}\" must be t or t - DELAY"),
            ));
        }
        // DELAY = t - ARG = -(sum of the other signed terms).
        let mut delay: Option<Expr> = None;
        for (positive, term) in rest {
            delay = Some(match (delay, positive) {
                (None, false) => term,
                (None, true) => Expr::Neg(Box::new(term)),
                (Some(d), false) => Expr::Add(Box::new(d), Box::new(term)),
                (Some(d), true) => Expr::Sub(Box::new(d), Box::new(term)),
            });
        }
        Ok(match delay {
            None => Expr::Current(state),
            Some(d) => Expr::Delayed {
                state,
                delay: Box::new(d),
            },
        })
    }
}

fn flatten(e: Expr, positive: bool, out: &mut Vec<(bool, Expr)>) {
    match e {
        Expr::Add(a, b) => {
            flatten(*a, positive, out);
            flatten(*b, positive, out);
        }
        Expr::Sub(a, b) => {
            flatten(*a, positive, out);
            flatten(*b, !positive, out);
        }
        other => out.push((positive, other)),
    }
}
