//! The breakpoints of a DDE with constant delays.
//!
//! A jump of `x'` at `t0` (the history's derivative need not match `f`) reappears, smoothed by
//! one order per delay, in `x''` at `t0 + tau_k`, in `x'''` at `t0 + tau_j + tau_k`, ...: the
//! breakpoints of order `m` are the sums `t0 + sum_k m_k tau_k` with `sum_k m_k = m` (Bellen &
//! Zennaro, *Numerical Methods for Delay Differential Equations*, OUP 2003, on the propagation of
//! discontinuities). A one-step method of order `p` keeps its order when it steps onto every
//! breakpoint of order `< p`.

use crate::IntegratorError;

/// The breakpoints `t0 + sum m_k tau_k` in `(t0, t_end)`, merged, followed by `t_end`.
pub fn breakpoints(t0: f64, t_end: f64, delays: &[f64], order: usize) -> Vec<f64> {
    let span = t_end - t0;
    let tol = 1e-12 * (1.0 + t0.abs().max(t_end.abs()));
    let mut all: Vec<f64> = Vec::new();
    let mut level: Vec<f64> = vec![0.0];
    for _ in 0..order {
        let mut next = Vec::new();
        for &s in &level {
            for &tau in delays {
                let v = s + tau;
                if v < span - tol {
                    next.push(v);
                }
            }
        }
        next.sort_by(f64::total_cmp);
        next.dedup_by(|a, b| (*a - *b).abs() <= tol);
        all.extend_from_slice(&next);
        level = next;
        if level.is_empty() {
            break;
        }
    }
    all.sort_by(f64::total_cmp);
    let mut out: Vec<f64> = Vec::with_capacity(all.len() + 1);
    for s in all {
        let t = t0 + s;
        if t > t0 + tol && out.last().is_none_or(|&l| t - l > tol) {
            out.push(t);
        }
    }
    out.push(t_end);
    out
}

/// Checks that [`breakpoints`] stays within [`crate::MAX_BREAKPOINTS`] before computing them:
/// counts the candidates level by level (each level is at most the previous one times the
/// number of delays, and only sums below `span` count).
pub(crate) fn check_breakpoint_budget(
    span: f64,
    delays: &[f64],
    order: usize,
) -> Result<(), IntegratorError> {
    let too_many = IntegratorError::TooManyBreakpoints {
        order,
        delays: delays.len(),
        budget: crate::MAX_BREAKPOINTS,
    };
    let mut level: Vec<f64> = vec![0.0];
    let mut total = 0usize;
    for _ in 0..order {
        if level.len().saturating_mul(delays.len()) > crate::MAX_BREAKPOINTS {
            return Err(too_many);
        }
        let mut next: Vec<f64> = level
            .iter()
            .flat_map(|&s| delays.iter().map(move |&tau| s + tau))
            .filter(|&v| v < span)
            .collect();
        next.sort_by(f64::total_cmp);
        next.dedup();
        total += next.len();
        if total > crate::MAX_BREAKPOINTS {
            return Err(too_many);
        }
        if next.is_empty() {
            break;
        }
        level = next;
    }
    Ok(())
}
