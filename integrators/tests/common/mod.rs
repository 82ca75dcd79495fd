//! The gallery of DDE problems with exact solutions, shared by the integration tests.
#![allow(dead_code)]

use integrators::{DdeSystem, History};

/// Exact rational arithmetic (i128) for the closed form of `x' = -x(t - 1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rational {
    pub num: i128,
    pub den: i128,
}

fn gcd(a: i128, b: i128) -> i128 {
    if b == 0 {
        a.abs()
    } else {
        gcd(b, a % b)
    }
}

impl Rational {
    pub fn new(num: i128, den: i128) -> Self {
        assert!(den != 0);
        let g = gcd(num, den).max(1);
        let s = if den < 0 { -1 } else { 1 };
        Self {
            num: s * num / g,
            den: s * den / g,
        }
    }
    pub fn int(n: i128) -> Self {
        Self::new(n, 1)
    }
    pub fn add(self, o: Self) -> Self {
        Self::new(self.num * o.den + o.num * self.den, self.den * o.den)
    }
    pub fn neg(self) -> Self {
        Self::new(-self.num, self.den)
    }
    pub fn div_int(self, k: i128) -> Self {
        Self::new(self.num, self.den * k)
    }
    pub fn to_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }
}

/// The pieces `p_k(u)`, `u = t - (k - 1) in [0, 1]`, of the solution of `x' = -x(t - 1)`,
/// `x = 1` on `[-1, 0]`, on `[k - 1, k]`, `k = 1..=pieces`, with exact rational coefficients
/// (ascending powers of `u`), by the method of steps done by hand:
/// `p_k(u) = p_{k-1}(1) - int_0^u p_{k-1}(v) dv`, `p_0 = 1`.
pub fn neg_delay_pieces(pieces: usize) -> Vec<Vec<Rational>> {
    let mut prev = vec![Rational::int(1)];
    let mut out = Vec::new();
    for _ in 0..pieces {
        let at_one = prev.iter().fold(Rational::int(0), |acc, &c| acc.add(c));
        let mut p = vec![at_one];
        for (j, &c) in prev.iter().enumerate() {
            p.push(c.neg().div_int(j as i128 + 1));
        }
        out.push(p.clone());
        prev = p;
    }
    out
}

/// Evaluates the closed form of `x' = -x(t - 1)` at `t` in `[-inf, pieces.len()]`.
pub fn neg_delay_exact(pieces: &[Vec<Rational>], t: f64) -> f64 {
    if t <= 0.0 {
        return 1.0;
    }
    let k = (t.ceil() as usize).clamp(1, pieces.len());
    let u = t - (k - 1) as f64;
    pieces[k - 1]
        .iter()
        .rev()
        .fold(0.0, |acc, c| acc * u + c.to_f64())
}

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
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub lambda: f64,
    pub tau: [f64; 2],
}
impl TwoDelay {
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
    pub m0: [[f64; 2]; 2],
    pub m1: [[f64; 2]; 2],
    pub sigma: f64,
    pub omega: f64,
    pub tau: [f64; 1],
}
impl Rotation {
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
pub struct Problem {
    pub name: &'static str,
    pub system: Box<dyn DdeSystem>,
    pub history: fn() -> History,
    pub t0: f64,
    pub t_end: f64,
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
pub fn gallery() -> Vec<Problem> {
    let pieces = neg_delay_pieces(5);
    let two = TwoDelay::new(-0.5, 0.4, -0.3, 0.5, 1.0 / 3.0);
    let (a, b, c, l) = (two.a, two.b, two.c, two.lambda);
    let _ = (a, b, c);
    let rot = Rotation::new(-0.3, 2.0, 0.4, 0.5);
    let rot_exact = Rotation::new(-0.3, 2.0, 0.4, 0.5);
    vec![
        Problem {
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
        Problem {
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
        Problem {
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
        Problem {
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
        Problem {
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
        Problem {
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

/// Maximum over the samples of the largest component error, relative to `max(1, max |x|)`.
pub fn max_error(tr: &integrators::Trajectory, exact: &dyn Fn(f64) -> Vec<f64>) -> f64 {
    let mut e = 0.0_f64;
    for (i, &t) in tr.times().iter().enumerate() {
        let ex = exact(t);
        for (a, b) in tr.state(i).iter().zip(&ex) {
            e = e.max((a - b).abs());
        }
    }
    e
}
