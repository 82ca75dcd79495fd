//! The method of steps with the Dormand-Prince 5(4) pair and its continuous extension.
//!
//! # Method
//! Between two consecutive breakpoints the delayed arguments `x(t - tau_k)` are known functions
//! (the history before `t0`, the dense output already computed after it), so each piece is an
//! ODE (Bellen & Zennaro, *Numerical Methods for Delay Differential Equations*, OUP 2003).
//! The breakpoints `t0 + sum_k m_k tau_k`, `1 <= sum_k m_k <=`
//! [`IntegratorOptions::breakpoint_order`], up to `t_end`, are merged (within `1e-12` relative)
//! and stepped onto exactly, so no step straddles a jump in a derivative of order below the
//! method's. The step never exceeds the smallest delay, so every delayed stage time
//! `t_n + c_i h - tau_k <= t_n` lies in the computed past: the method is explicit.
//!
//! Each step is the Dormand-Prince 5(4) pair (Dormand & Prince, *J. Comput. Appl. Math.* 6, 1980)
//! with local extrapolation (the 5th-order solution is propagated) and the first-same-as-last
//! property: six new evaluations per step. The delayed values come from the standard
//! continuous extension of order 4 (Hairer, Norsett & Wanner, *Solving Ordinary Differential
//! Equations I*, 2nd ed., §II.6, as in their `DOPRI5`):
//! `x(t_n + theta h) = r1 + theta (r2 + (1-theta) (r3 + theta (r4 + (1-theta) r5)))`. Its local
//! error `O(h^5)` enters the step multiplied by `h`, so the global order stays 5.
//!
//! Error control: `err = sqrt(mean_i (e_i / (atol + rtol max(|x_n,i|, |x_{n+1},i|)))^2)` with the
//! embedded 4th-order estimate `e`; a step is accepted when `err <= 1`; the new step is
//! `h / fac`, `fac = clamp(err^{0.2 - 0.75 beta} / err_old^beta / 0.9, 1/10, 5)`, `beta = 0.04`
//! (the PI-stabilised controller of Hairer's `DOPRI5` code). Memory: the dense output of the
//! last `tau_max` of time only.
//!
//! Cost: six right-hand side evaluations per accepted step (seven for the first), plus one dense
//! evaluation per delay and stage (a binary search among the stored steps and a 5-term Horner).
//! Accuracy (measured by the harness): the error falls with `rtol` as `steps^-5.0` to
//! `steps^-5.6` on the gallery problems, reaching `1e-13`-`1e-14` at `rtol = 1e-12`; the method is
//! exact (to rounding) on `x' = -x(t - 1)` over `[0, 5]`, whose pieces are polynomials of degree
//! `<= 5`. On the JiTCDDE problem `rtol = 3e-9` reaches `5.5e-10` in 16 678 steps (13 ms).

use crate::{
    call_rhs, validate_common, Counts, DdeIntegrator, DdeSystem, History, IntegratorError,
    IntegratorOptions, Output, Trajectory,
};

/// The method of steps with Dormand-Prince 5(4); see the [module documentation](self).
#[derive(Debug, Clone, Copy, Default)]
pub struct MethodOfSteps;

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Error coefficients `b - b_hat` for k1..k7.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
/// Dense output coefficients for k1..k7.
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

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

/// The dense output of the recent steps: contiguous storage from `start` on; the prefix of
/// steps older than `tau_max` is dropped in amortised O(1) (capacity is kept, so the step loop
/// does not allocate once warmed up).
struct Dense {
    dim: usize,
    /// `(t_start, h)` of each stored step.
    steps: Vec<(f64, f64)>,
    /// `r1..r5` of each step, `5 dim` values per step.
    coef: Vec<f64>,
    /// First live step.
    start: usize,
}

impl Dense {
    fn is_empty(&self) -> bool {
        self.steps.len() == self.start
    }

    fn push(&mut self, t: f64, h: f64, r: &[f64]) {
        self.steps.push((t, h));
        self.coef.extend_from_slice(r);
    }

    /// `x(s)` for `s` inside the stored steps (clamped to them).
    #[inline]
    fn eval(&self, s: f64, out: &mut [f64]) {
        let live = &self.steps[self.start..];
        let i = live
            .partition_point(|&(t, h)| t + h < s)
            .min(live.len() - 1);
        let (t, h) = live[i];
        let theta = (s - t) / h;
        let th1 = 1.0 - theta;
        let d = self.dim;
        let base = (self.start + i) * 5 * d;
        let r = &self.coef[base..base + 5 * d];
        for (j, o) in out.iter_mut().enumerate() {
            *o = r[j]
                + theta
                    * (r[d + j]
                        + th1 * (r[2 * d + j] + theta * (r[3 * d + j] + th1 * r[4 * d + j])));
        }
    }

    fn prune(&mut self, t_keep: f64) {
        while self.start + 1 < self.steps.len() {
            let (t, h) = self.steps[self.start];
            if t + h < t_keep {
                self.start += 1;
            } else {
                break;
            }
        }
        if self.start >= 1024 && 2 * self.start >= self.steps.len() {
            self.steps.drain(..self.start);
            self.coef.drain(..self.start * 5 * self.dim);
            self.start = 0;
        }
    }
}

/// Value and time-derivative of the continuous extension `r` (5 dim values) at `theta`.
fn dense_point(r: &[f64], dim: usize, h: f64, theta: f64, x: &mut [f64], dx: &mut [f64]) {
    let th1 = 1.0 - theta;
    for j in 0..dim {
        let [r1, r2, r3, r4, r5] = [
            r[j],
            r[dim + j],
            r[2 * dim + j],
            r[3 * dim + j],
            r[4 * dim + j],
        ];
        let u = r4 + th1 * r5;
        let du = -r5;
        let v = r3 + theta * u;
        let dv = u + theta * du;
        let w = r2 + th1 * v;
        let dw = -v + th1 * dv;
        x[j] = r1 + theta * w;
        dx[j] = (w + theta * dw) / h;
    }
}

struct Ctx<'a> {
    system: &'a dyn DdeSystem,
    history: &'a History,
    t0: f64,
    dim: usize,
}

impl Ctx<'_> {
    /// Delayed values at stage time `t` into `out`.
    #[inline]
    fn fill(&self, dense: &Dense, t: f64, out: &mut [f64]) {
        for (&tau, o) in self
            .system
            .delays()
            .iter()
            .zip(out.chunks_exact_mut(self.dim))
        {
            let s = t - tau;
            if s <= self.t0 || dense.is_empty() {
                self.history.eval(s, o);
            } else {
                dense.eval(s, o);
            }
        }
    }
}

fn rms_norm(x: &[f64], scale: &[f64]) -> f64 {
    (x.iter()
        .zip(scale)
        .map(|(a, s)| (a / s) * (a / s))
        .sum::<f64>()
        / x.len() as f64)
        .sqrt()
}

impl DdeIntegrator for MethodOfSteps {
    fn name(&self) -> &'static str {
        "method-of-steps"
    }

    fn order(&self) -> u32 {
        5
    }

    fn is_adaptive(&self) -> bool {
        true
    }

    fn integrate(
        &self,
        system: &dyn DdeSystem,
        history: &History,
        t0: f64,
        t_end: f64,
        options: &IntegratorOptions,
    ) -> Result<Trajectory, IntegratorError> {
        let tau_max = validate_common(system, history, t0, t_end, options)?;
        let (rtol, atol) = (options.rtol, options.atol);
        if !(rtol > 0.0 && rtol.is_finite()) {
            return Err(IntegratorError::InvalidTolerance {
                what: "rtol",
                value: rtol,
            });
        }
        if !(atol > 0.0 && atol.is_finite()) {
            return Err(IntegratorError::InvalidTolerance {
                what: "atol",
                value: atol,
            });
        }
        for (what, v) in [
            ("first_step", options.first_step),
            ("max_step", options.max_step),
        ] {
            if let Some(value) = v {
                if !(value > 0.0 && value.is_finite()) {
                    return Err(IntegratorError::InvalidStep { what, value });
                }
            }
        }
        let dim = system.dim();
        let nd = system.delays().len();
        let tau_min = system
            .delays()
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let h_max = options
            .max_step
            .unwrap_or(f64::INFINITY)
            .min(tau_min)
            .min((t_end - t0).max(f64::MIN_POSITIVE));
        let bps = breakpoints(t0, t_end, system.delays(), options.breakpoint_order);
        let ctx = Ctx {
            system,
            history,
            t0,
            dim,
        };
        let mut dense = Dense {
            dim,
            steps: Vec::new(),
            coef: Vec::new(),
            start: 0,
        };
        let mut counts = Counts::default();
        let mut traj = Trajectory::empty(dim, self.name());

        let mut x = vec![0.0; dim];
        let mut xnew = vec![0.0; dim];
        let mut tmp = vec![0.0; dim];
        let mut k: Vec<Vec<f64>> = (0..7).map(|_| vec![0.0; dim]).collect();
        let mut err = vec![0.0; dim];
        let mut scale = vec![0.0; dim];
        let mut dbuf = vec![0.0; nd * dim];
        let mut rcont = vec![0.0; 5 * dim];
        let mut out_x = vec![0.0; dim];
        let mut out_f = vec![0.0; dim];

        history.eval(t0, &mut x);
        ctx.fill(&dense, t0, &mut dbuf);
        call_rhs(system, t0, &x, &dbuf, dim, &mut k[0]);
        counts.rhs_evaluations += 1;

        let (every, times): (usize, &[f64]) = match &options.output {
            Output::Every(e) => (*e, &[]),
            Output::Times(ts) => (0, ts.as_slice()),
        };
        let mut next_time = 0;
        if every > 0 || times.first() == Some(&t0) {
            traj.push(t0, &x, &k[0]);
            next_time += usize::from(every == 0);
        }
        if t_end == t0 {
            traj.set_counts(counts);
            return Ok(traj);
        }

        // Starting step.
        let mut h = match options.first_step {
            Some(h0) => h0,
            None => {
                for (s, &xi) in scale.iter_mut().zip(&x) {
                    *s = atol + rtol * xi.abs();
                }
                let d0 = rms_norm(&x, &scale);
                let d1 = rms_norm(&k[0], &scale);
                let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
                    1e-6
                } else {
                    0.01 * d0 / d1
                };
                h0 = h0.min(h_max);
                for i in 0..dim {
                    tmp[i] = x[i] + h0 * k[0][i];
                }
                ctx.fill(&dense, t0 + h0, &mut dbuf);
                call_rhs(system, t0 + h0, &tmp, &dbuf, dim, &mut k[1]);
                counts.rhs_evaluations += 1;
                for i in 0..dim {
                    err[i] = (k[1][i] - k[0][i]) / h0;
                }
                let d2 = rms_norm(&err, &scale);
                let dm = d1.max(d2);
                let h1 = if dm <= 1e-15 {
                    (h0 * 1e-3).max(1e-6)
                } else {
                    (0.01 / dm).powf(0.2)
                };
                (100.0 * h0).min(h1)
            }
        }
        .min(h_max);

        let beta = 0.04;
        let expo1 = 0.2 - 0.75 * beta;
        let (safe, fac_min, fac_max) = (0.9, 0.2, 10.0);
        let mut err_old: f64 = 1e-4;
        let mut last_rejected = false;
        let mut t = t0;
        let mut bp = 0usize;
        let mut total_steps = 0usize;
        let mut accepted_since_output = 0usize;
        loop {
            total_steps += 1;
            if total_steps > options.max_steps {
                return Err(IntegratorError::TooManySteps {
                    max_steps: options.max_steps,
                    t,
                });
            }
            while bps[bp] <= t {
                bp += 1;
            }
            let target = bps[bp];
            let h_try = h;
            let mut hit = false;
            if t + 1.01 * h >= target {
                h = target - t;
                hit = true;
            }
            if h <= 1e-14 * t.abs().max(1.0) {
                return Err(IntegratorError::StepSizeTooSmall { t, h });
            }
            // Stages 2..6.
            for s in 1..6 {
                for i in 0..dim {
                    let mut acc = 0.0;
                    for (j, kj) in k.iter().enumerate().take(s) {
                        acc += A[s][j] * kj[i];
                    }
                    tmp[i] = x[i] + h * acc;
                }
                let ts = t + C[s] * h;
                ctx.fill(&dense, ts, &mut dbuf);
                let (_, rest) = k.split_at_mut(s);
                call_rhs(system, ts, &tmp, &dbuf, dim, &mut rest[0]);
            }
            for i in 0..dim {
                let mut acc = 0.0;
                for (j, kj) in k.iter().enumerate().take(6) {
                    acc += A[6][j] * kj[i];
                }
                xnew[i] = x[i] + h * acc;
            }
            let t_new = if hit { target } else { t + h };
            let finite = xnew.iter().all(|v| v.is_finite());
            if finite {
                ctx.fill(&dense, t_new, &mut dbuf);
                let (_, rest) = k.split_at_mut(6);
                call_rhs(system, t_new, &xnew, &dbuf, dim, &mut rest[0]);
            }
            counts.rhs_evaluations += if finite { 6 } else { 5 };
            let e = if finite {
                for i in 0..dim {
                    let mut acc = 0.0;
                    for (j, kj) in k.iter().enumerate() {
                        acc += E[j] * kj[i];
                    }
                    err[i] = h * acc;
                    scale[i] = atol + rtol * x[i].abs().max(xnew[i].abs());
                }
                rms_norm(&err, &scale)
            } else {
                f64::INFINITY
            };
            if !e.is_finite() {
                counts.rejected_steps += 1;
                h *= 0.1;
                last_rejected = true;
                if h <= 1e-14 * t.abs().max(1.0) {
                    return Err(IntegratorError::NonFiniteState { t });
                }
                continue;
            }
            let fac11 = e.powf(expo1);
            if e <= 1.0 {
                // Accept: dense output of [t, t_new].
                for i in 0..dim {
                    let ydiff = xnew[i] - x[i];
                    let bspl = h * k[0][i] - ydiff;
                    rcont[i] = x[i];
                    rcont[dim + i] = ydiff;
                    rcont[2 * dim + i] = bspl;
                    rcont[3 * dim + i] = ydiff - h * k[6][i] - bspl;
                    let mut acc = 0.0;
                    for (j, kj) in k.iter().enumerate() {
                        acc += D[j] * kj[i];
                    }
                    rcont[4 * dim + i] = h * acc;
                }
                dense.push(t, h, &rcont);
                counts.steps += 1;
                // Output.
                if every > 0 {
                    accepted_since_output += 1;
                    if t_new >= t_end || accepted_since_output == every {
                        traj.push(t_new, &xnew, &k[6]);
                        accepted_since_output = 0;
                    }
                } else {
                    while next_time < times.len() && (times[next_time] <= t_new || t_new >= t_end) {
                        let theta = ((times[next_time] - t) / h).min(1.0);
                        dense_point(&rcont, dim, h, theta, &mut out_x, &mut out_f);
                        traj.push(times[next_time], &out_x, &out_f);
                        next_time += 1;
                    }
                }
                t = t_new;
                std::mem::swap(&mut x, &mut xnew);
                let (first, rest) = k.split_at_mut(6);
                std::mem::swap(&mut first[0], &mut rest[0]);
                if t >= t_end {
                    break;
                }
                dense.prune(t - tau_max);
                // New step size (PI controller).
                let mut fac = fac11 / err_old.powf(beta);
                fac = (fac / safe).clamp(1.0 / fac_max, 1.0 / fac_min);
                let mut h_new = h / fac;
                if hit {
                    h_new = h_new.max(h_try.min(h_new * fac_max));
                }
                if last_rejected {
                    h_new = h_new.min(h);
                }
                err_old = e.max(1e-4);
                last_rejected = false;
                h = h_new.min(h_max);
            } else {
                counts.rejected_steps += 1;
                h /= (fac11 / safe).min(1.0 / fac_min);
                last_rejected = true;
            }
        }
        traj.set_counts(counts);
        Ok(traj)
    }
}
