//! Reference data shipped with the crate, read from `docs/data/` (one copy, with its
//! provenance in the file's header).
//!
//! [`ReferenceState::jitcdde`] is the final state `x(2)` of the JiTCDDE problem
//! (`benches/peers/README.md`: the coupled system at `wbar = 1`, extended DR, `F = 1 N m` at
//! `w = w_n`, zero history, `[0, 2]` s) with the per-component scales of its error measure
//! `max_j |x_j - ref_j| / scale_j`. The benches, the `work_precision` figure, the peers' scripts
//! and the tests all read this file.

use crate::error::ProblemError;

/// `docs/data/jitcdde_work_precision.csv`: JiTCDDE's measured work-precision on the same problem
/// (comment lines with the provenance, then `tol,seconds,error`), drawn by the figures.
pub const JITCDDE_WORK_PRECISION_CSV: &str =
    include_str!("../docs/data/jitcdde_work_precision.csv");

/// `docs/data/jitcdde_reference.csv`: comment lines, then `component,state,scale`.
pub const JITCDDE_REFERENCE_CSV: &str = include_str!("../docs/data/jitcdde_reference.csv");

/// A reference final state with the scales of its error measure.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceState {
    /// The components' names.
    pub names: Vec<String>,
    /// The reference values.
    pub state: Vec<f64>,
    /// The scale each component's error is divided by.
    pub scale: Vec<f64>,
}

impl ReferenceState {
    /// Parses `component,state,scale` rows after `#` comment lines and the header.
    ///
    /// # Errors
    /// [`ProblemError::Syntax`] naming the line that is not three fields with finite numbers
    /// and a positive scale.
    pub fn parse(what: &str, text: &str) -> Result<Self, ProblemError> {
        let mut r = ReferenceState {
            names: Vec::new(),
            state: Vec::new(),
            scale: Vec::new(),
        };
        let bad = |n: usize, line: &str, why: &str| ProblemError::Syntax {
            file: what.into(),
            message: format!("line {}: `{line}`: {why}", n + 1),
        };
        let rows = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.starts_with('#') && !l.trim().is_empty())
            .skip(1);
        for (n, line) in rows {
            let f: Vec<&str> = line.split(',').map(str::trim).collect();
            if f.len() != 3 {
                return Err(bad(n, line, "expected component,state,scale"));
            }
            let num = |s: &str| s.parse::<f64>().ok().filter(|x| x.is_finite());
            let (Some(x), Some(s)) = (num(f[1]), num(f[2])) else {
                return Err(bad(n, line, "state and scale must be finite numbers"));
            };
            if s <= 0.0 {
                return Err(bad(n, line, "the scale must be positive"));
            }
            r.names.push(f[0].to_string());
            r.state.push(x);
            r.scale.push(s);
        }
        if r.state.is_empty() {
            return Err(bad(0, "", "no rows"));
        }
        Ok(r)
    }

    /// The JiTCDDE problem's reference final state (`docs/data/jitcdde_reference.csv`).
    ///
    /// # Errors
    /// As [`ReferenceState::parse`] (only if the shipped file was damaged).
    pub fn jitcdde() -> Result<Self, ProblemError> {
        Self::parse("docs/data/jitcdde_reference.csv", JITCDDE_REFERENCE_CSV)
    }

    /// `max_j |x_j - state_j| / scale_j` (infinite if `x` has another length).
    pub fn error(&self, x: &[f64]) -> f64 {
        if x.len() != self.state.len() {
            return f64::INFINITY;
        }
        x.iter()
            .zip(&self.state)
            .zip(&self.scale)
            .map(|((a, r), s)| (a - r).abs() / s)
            .fold(0.0, f64::max)
    }
}
