//! The gallery: DDEs with exact solutions and the settings at which the harness checks them.
//!
//! - `x' = -x(t - 1)`, history 1: the piecewise-polynomial closed form of [`super::exact`];
//! - `u' = -e^{-tau} u(t - tau)` with the history `e^{-t}`: solution `e^{-t}` (the
//!   characteristic equation `lambda = -e^{-tau} e^{-lambda tau}` has the root `-1`), for
//!   `tau = 0.2` and for `tau = 0.002`, shorter than the step;
//! - `x' = a x + b x(t - 1/2) + c x(t - 1/3)` with `a` chosen so that `e^{-t/2}` solves it;
//! - a damped rotation `e^{sigma t} R(omega t) [1, 0]` as a 2-dimensional system with one delay;
//! - the nonlinear `x' = -e^{t - 1/2} x(t) x(t - 1/2)`, solution `e^{-t}`.
//!
//! Every solution is checked against its equation in this module's tests, independently of any
//! integrator.

use crate::{DdeSystem, History, Trajectory};

use super::exact::neg_delay_exact;
use super::exact::neg_delay_pieces;

/// `x'(t) = -x(t - 1)`.
pub struct NegDelay;
impl DdeSystem for NegDelay {
    fn dim(&self) -> usize {
        1
    }
    fn delays(&self) -> &[f64] {
        &[1.0]
    }
    fn rhs(&self, _t: f64, _x: &[f64], d: &[&[f64]], dx: &mut [f64]) {
        dx[0] = -d[0][0];
    }
}

/// `u'(t) = -e^{-tau} u(t - tau)`, exact solution `e^{-t}` for the history `e^{-t}`.
pub struct ExpDecay {
    /// `[tau]`.
    pub tau: [f64; 1],
}
impl DdeSystem for ExpDecay {
    fn dim(&self) -> usize {
        1
    }
    fn delays(&self) -> &[f64] {
        &self.tau
    }
    fn rhs(&self, _t: f64, _x: &[f64], d: &[&[f64]], dx: &mut [f64]) {
        dx[0] = -(-self.tau[0]).exp() * d[0][0];
    }
}

/// `x' = a x(t) + b x(t - tau1) + c x(t - tau2)` with `a` chosen so that `e^{lambda t}` solves it.
pub struct TwoDelay {
    /// The coefficient of `x(t)`.
    pub a: f64,
    /// The coefficient of `x(t - tau1)`.
    pub b: f64,
    /// The coefficient of `x(t - tau2)`.
    pub c: f64,
    /// The exponent of the solution `e^{lambda t}`.
    pub lambda: f64,
    /// `[tau1, tau2]`.
    pub tau: [f64; 2],
}
impl TwoDelay {
    /// The problem with solution `e^{lambda t}` for the given `b`, `c`, delays.
    pub fn new(lambda: f64, b: f64, c: f64, tau1: f64, tau2: f64) -> Self {
        // Characteristic equation lambda = a + b e^{-lambda tau1} + c e^{-lambda tau2}.
        let a = lambda - b * (-lambda * tau1).exp() - c * (-lambda * tau2).exp();
        Self {
            a,
            b,
            c,
            lambda,
            tau: [tau1, tau2],
        }
    }
}
impl DdeSystem for TwoDelay {
    fn dim(&self) -> usize {
        1
    }
    fn delays(&self) -> &[f64] {
        &self.tau
    }
    fn rhs(&self, _t: f64, x: &[f64], d: &[&[f64]], dx: &mut [f64]) {
        dx[0] = self.a * x[0] + self.b * d[0][0] + self.c * d[1][0];
    }
}

/// A damped rotation `x(t) = e^{sigma t} R(omega t) [1, 0]` written as
/// `x' = alpha M x(t) + (1 - alpha) M e^{sigma tau} R(omega tau) x(t - tau)`, `M = sigma I + omega J`.
pub struct Rotation {
    /// The matrix of `x(t)`.
    pub m0: [[f64; 2]; 2],
    /// The matrix of `x(t - tau)`.
    pub m1: [[f64; 2]; 2],
    /// The decay rate.
    pub sigma: f64,
    /// The angular frequency.
    pub omega: f64,
    /// `[tau]`.
    pub tau: [f64; 1],
}
impl Rotation {
    /// The rotation with the share `alpha` of `M` on the undelayed term.
    pub fn new(sigma: f64, omega: f64, tau: f64, alpha: f64) -> Self {
        let m = [[sigma, -omega], [omega, sigma]];
        let (c, s) = ((omega * tau).cos(), (omega * tau).sin());
        let r = [[c, -s], [s, c]];
        let g = (1.0 - alpha) * (sigma * tau).exp();
        let mut m1 = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                m1[i][j] = g * (m[i][0] * r[0][j] + m[i][1] * r[1][j]);
            }
        }
        let m0 = [
            [alpha * m[0][0], alpha * m[0][1]],
            [alpha * m[1][0], alpha * m[1][1]],
        ];
        Self {
            m0,
            m1,
            sigma,
            omega,
            tau: [tau],
        }
    }
    /// The exact solution at `t`.
    pub fn exact(&self, t: f64) -> Vec<f64> {
        let e = (self.sigma * t).exp();
        vec![e * (self.omega * t).cos(), e * (self.omega * t).sin()]
    }
}
impl DdeSystem for Rotation {
    fn dim(&self) -> usize {
        2
    }
    fn delays(&self) -> &[f64] {
        &self.tau
    }
    fn rhs(&self, _t: f64, x: &[f64], d: &[&[f64]], dx: &mut [f64]) {
        for ((out, m0), m1) in dx.iter_mut().zip(&self.m0).zip(&self.m1) {
            *out = m0[0] * x[0] + m0[1] * x[1] + m1[0] * d[0][0] + m1[1] * d[0][1];
        }
    }
}

/// Nonlinear: `x'(t) = -e^{t - tau} x(t) x(t - tau)`, exact solution `e^{-t}`.
pub struct Product {
    /// `[tau]`.
    pub tau: [f64; 1],
}
impl DdeSystem for Product {
    fn dim(&self) -> usize {
        1
    }
    fn delays(&self) -> &[f64] {
        &self.tau
    }
    fn rhs(&self, t: f64, x: &[f64], d: &[&[f64]], dx: &mut [f64]) {
        dx[0] = -(t - self.tau[0]).exp() * x[0] * d[0][0];
    }
}

/// A gallery problem with its exact solution and the settings of the harness.
pub struct ExactProblem {
    /// What it is.
    pub name: &'static str,
    /// The system.
    pub system: Box<dyn DdeSystem>,
    /// Builds the history.
    pub history: fn() -> History,
    /// The start.
    pub t0: f64,
    /// The end.
    pub t_end: f64,
    /// The exact solution.
    pub exact: Box<dyn Fn(f64) -> Vec<f64>>,
    /// The largest step of the fixed-step order check (then h/2, h/4), in the asymptotic range.
    pub h_order: f64,
    /// Fixed step and tolerance for the accuracy check.
    pub h_accurate: f64,
    /// Relative tolerance of adaptive methods for the accuracy check.
    pub rtol_accurate: f64,
    /// Maximum error asserted at those settings.
    pub tol: f64,
    /// Fixed-step methods need to iterate steps (a delay shorter than the step).
    pub iterate_short_delays: bool,
}

fn exp_history() -> History {
    History::function(1, |t, out| out[0] = (-t).exp())
}

/// All gallery problems.
pub fn gallery() -> Vec<ExactProblem> {
    let pieces = neg_delay_pieces(5);
    let two = TwoDelay::new(-0.5, 0.4, -0.3, 0.5, 1.0 / 3.0);
    let l = two.lambda;
    let rot = Rotation::new(-0.3, 2.0, 0.4, 0.5);
    let rot_exact = Rotation::new(-0.3, 2.0, 0.4, 0.5);
    vec![
        ExactProblem {
            name: "x' = -x(t-1), history 1",
            system: Box::new(NegDelay),
            history: || History::constant(vec![1.0]),
            t0: 0.0,
            t_end: 5.0,
            exact: Box::new(move |t| vec![neg_delay_exact(&pieces, t)]),
            h_order: 0.1,
            h_accurate: 0.01,
            rtol_accurate: 1e-11,
            tol: 1e-10,
            iterate_short_delays: false,
        },
        ExactProblem {
            name: "u' = -e^{-0.2} u(t-0.2), history e^{-t}",
            system: Box::new(ExpDecay { tau: [0.2] }),
            history: exp_history,
            t0: 0.0,
            t_end: 5.0,
            exact: Box::new(|t| vec![(-t).exp()]),
            h_order: 0.1,
            h_accurate: 0.01,
            rtol_accurate: 1e-11,
            tol: 1e-10,
            iterate_short_delays: false,
        },
        ExactProblem {
            name: "u' = -e^{-0.002} u(t-0.002), delay shorter than the step",
            system: Box::new(ExpDecay { tau: [0.002] }),
            history: exp_history,
            t0: 0.0,
            t_end: 3.0,
            exact: Box::new(|t| vec![(-t).exp()]),
            h_order: 0.2,
            h_accurate: 0.02,
            rtol_accurate: 1e-11,
            tol: 1e-9,
            iterate_short_delays: true,
        },
        ExactProblem {
            name: "x' = a x + b x(t-1/2) + c x(t-1/3), x = e^{-t/2}",
            system: Box::new(two),
            history: || History::function(1, |t, out| out[0] = (-0.5 * t).exp()),
            t0: 0.0,
            t_end: 4.0,
            exact: Box::new(move |t| vec![(l * t).exp()]),
            h_order: 0.1,
            h_accurate: 0.01,
            rtol_accurate: 1e-11,
            tol: 1e-10,
            iterate_short_delays: false,
        },
        ExactProblem {
            name: "damped rotation, 2-dimensional, tau = 0.4",
            system: Box::new(rot),
            history: || {
                let r = Rotation::new(-0.3, 2.0, 0.4, 0.5);
                History::function(2, move |t, out| out.copy_from_slice(&r.exact(t)))
            },
            t0: 0.0,
            t_end: 4.0,
            exact: Box::new(move |t| rot_exact.exact(t)),
            h_order: 0.1,
            h_accurate: 0.01,
            rtol_accurate: 1e-11,
            tol: 1e-9,
            iterate_short_delays: false,
        },
        ExactProblem {
            name: "nonlinear x' = -e^{t-1/2} x(t) x(t-1/2), x = e^{-t}",
            system: Box::new(Product { tau: [0.5] }),
            history: exp_history,
            t0: 0.0,
            t_end: 3.0,
            exact: Box::new(|t| vec![(-t).exp()]),
            h_order: 0.1,
            h_accurate: 0.01,
            rtol_accurate: 1e-11,
            tol: 1e-9,
            iterate_short_delays: false,
        },
    ]
}

/// The largest absolute component error over the samples of `tr` against `exact`.
pub fn max_error(tr: &Trajectory, exact: &dyn Fn(f64) -> Vec<f64>) -> f64 {
    let mut e = 0.0_f64;
    for (i, &t) in tr.times().iter().enumerate() {
        let ex = exact(t);
        for (a, b) in tr.state(i).iter().zip(&ex) {
            e = e.max((a - b).abs());
        }
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each exact solution satisfies its equation: a central difference of the solution against
    /// the right-hand side at the solution (no integrator involved).
    #[test]
    fn every_exact_solution_solves_its_equation() {
        for p in gallery() {
            let sys = p.system.as_ref();
            let n = sys.dim();
            for &t in &[0.31, 0.77, 1.4, 2.3, 2.9] {
                let d = 1e-5;
                let (xp, xm) = ((p.exact)(t + d), (p.exact)(t - d));
                let x = (p.exact)(t);
                let hist = (p.history)();
                let delayed: Vec<Vec<f64>> = sys
                    .delays()
                    .iter()
                    .map(|&tau| {
                        if t - tau <= p.t0 {
                            let mut v = vec![0.0; n];
                            hist.eval(t - tau, &mut v);
                            v
                        } else {
                            (p.exact)(t - tau)
                        }
                    })
                    .collect();
                let refs: Vec<&[f64]> = delayed.iter().map(Vec::as_slice).collect();
                let mut f = vec![0.0; n];
                sys.rhs(t, &x, &refs, &mut f);
                for i in 0..n {
                    let fd = (xp[i] - xm[i]) / (2.0 * d);
                    assert!(
                        (fd - f[i]).abs() < 1e-8,
                        "{} at t = {t}: {fd} vs {}",
                        p.name,
                        f[i]
                    );
                }
            }
        }
    }
}
