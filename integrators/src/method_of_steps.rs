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
//! evaluation per delay and stage: a cursor per delay walks to the stored step holding
//! `t - tau` (the delayed times move forward with `t`, so the walk is O(1) amortised; it also
//! walks back after a rejected step) and a 5-term Horner. The stages are stored contiguously and
//! summed four components at a time in registers; the step loop allocates nothing once the store
//! of the last `tau_max` of steps is warm; the controller costs one `ln` and one `exp` per step.
//! The engine (`integrate_pair`) is shared with [`crate::MethodOfStepsDop853`].
//! Accuracy (measured by the harness): the error falls with `rtol` as `steps^-5.0` to
//! `steps^-5.6` on the gallery problems, reaching `1e-13`-`1e-14` at `rtol = 1e-12`; the method is
//! exact (to rounding) on `x' = -x(t - 1)` over `[0, 5]`, whose pieces are polynomials of degree
//! `<= 5`. On the JiTCDDE problem `rtol = 3e-9` reaches `5.5e-10` in 16 678 steps
//! (`benches/integrators.rs`; timings in `docs/performance.md`).

use crate::{
    call_rhs, validate_common, Counts, DdeIntegrator, DdeSystem, History, IntegratorError,
    IntegratorOptions, Output, SampleSink, Trajectory,
};

/// The method of steps with Dormand-Prince 5(4); see the [module documentation](self).
#[derive(Debug, Clone, Copy, Default)]
pub struct MethodOfSteps;

/// An explicit Runge-Kutta pair with a continuous extension, as the step engine of the method of
/// steps uses it.
///
/// Stage `s` is `k_s = f(t + c_s h, x + h sum_{j<s} a_{sj} k_j)`. Stage `STAGES - 1` is the
/// first-same-as-last stage `f(t + h, x_new)` with `x_new = x + h sum_j a_{STAGES-1, j} k_j`;
/// stages `STAGES .. STAGES + EXTRA` are evaluated after acceptance for the continuous extension
/// only. The continuous extension has `NCOEF` coefficients per component,
/// `r_1 = x`, `r_2 = x_new - x`, `r_3 = h k_1 - r_2`, `r_4 = r_2 - h k_{FSAL} - r_3`,
/// `r_m = h sum_j d_{m-5, j} k_j` for `m >= 5`, evaluated in the alternating Horner form
/// `r_1 + theta (r_2 + (1 - theta) (r_3 + theta (r_4 + (1 - theta) (r_5 + ...))))`
/// (the form of Hairer's `DOPRI5` and `DOP853` codes).
pub(crate) trait Pair {
    /// The order of the propagated solution.
    const ORDER: u32;
    /// Stages of a step, the first-same-as-last one included.
    const STAGES: usize;
    /// Stages evaluated after acceptance for the continuous extension.
    const EXTRA: usize;
    /// Coefficients of the continuous extension per component.
    const NCOEF: usize;
    /// Nodes `c_s`, `STAGES + EXTRA` of them.
    const C: &'static [f64];
    /// Rows `a_{s, 0..s}`; row `STAGES - 1` holds the weights of `x_new`.
    const A: &'static [&'static [f64]];
    /// Rows of the weights of `r_5 ..` over all `STAGES + EXTRA` stages.
    const D: &'static [&'static [f64]];
    /// Step-size controller: `fac = err^EXPO1 / err_old^BETA`, `h_new = h * clamp(SAFE / fac,
    /// FAC_MIN, FAC_MAX)`.
    const EXPO1: f64;
    /// See [`Pair::EXPO1`].
    const BETA: f64;
    /// See [`Pair::EXPO1`].
    const SAFE: f64;
    /// See [`Pair::EXPO1`].
    const FAC_MIN: f64;
    /// See [`Pair::EXPO1`].
    const FAC_MAX: f64;
    /// Breakpoints up to at least this order are stepped onto.
    const MIN_BREAKPOINT_ORDER: usize;
    /// The scaled error norm of a step from the stages `k` (`STAGES * dim` values, stage-major).
    fn error_norm(k: &[f64], dim: usize, h: f64, scale: &[f64]) -> f64;
    /// The continuous extension `r` (`NCOEF * dim` values) at `theta`: an
    /// [`alternating_horner`] with `N = NCOEF` known at compile time.
    fn dense_eval(r: &[f64], dim: usize, theta: f64, out: &mut [f64]);
}

/// Dormand-Prince 5(4) (Dormand & Prince 1980) with the continuous extension of `DOPRI5`.
pub(crate) struct Dp54;

impl Pair for Dp54 {
    const ORDER: u32 = 5;
    const STAGES: usize = 7;
    const EXTRA: usize = 0;
    const NCOEF: usize = 5;
    const C: &'static [f64] = &[0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
    const A: &'static [&'static [f64]] = &[
        &[],
        &[0.2],
        &[3.0 / 40.0, 9.0 / 40.0],
        &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
        &[
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
        ],
        &[
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
        ],
        &[
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    const D: &'static [&'static [f64]] = &[&[
        -12715105075.0 / 11282082432.0,
        0.0,
        87487479700.0 / 32700410799.0,
        -10690763975.0 / 1880347072.0,
        701980252875.0 / 199316789632.0,
        -1453857185.0 / 822651844.0,
        69997945.0 / 29380423.0,
    ]];
    const EXPO1: f64 = 0.2 - 0.75 * 0.04;
    const BETA: f64 = 0.04;
    const SAFE: f64 = 0.9;
    const FAC_MIN: f64 = 0.2;
    const FAC_MAX: f64 = 10.0;
    const MIN_BREAKPOINT_ORDER: usize = 0;

    #[inline(always)]
    fn dense_eval(r: &[f64], dim: usize, theta: f64, out: &mut [f64]) {
        alternating_horner::<5>(r, dim, theta, out);
    }

    #[inline]
    fn error_norm(k: &[f64], dim: usize, h: f64, scale: &[f64]) -> f64 {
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
        let mut sum = 0.0;
        for (i, s) in scale.iter().enumerate().take(dim) {
            let mut acc = 0.0;
            for (j, e) in E.iter().enumerate() {
                acc += e * k[j * dim + i];
            }
            let v = h * acc / s;
            sum += v * v;
        }
        (sum / dim as f64).sqrt()
    }
}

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
fn check_breakpoint_budget(span: f64, delays: &[f64], order: usize) -> Result<(), IntegratorError> {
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

/// The dense output of the recent steps: contiguous storage from `start` on; the prefix of
/// steps older than `tau_max` is dropped in amortised O(1) (capacity is kept, so the step loop
/// does not allocate once warmed up).
struct Dense {
    dim: usize,
    /// Coefficients per component and step.
    ncoef: usize,
    /// `(t_start, t_start + h, 1 / h)` of each stored step.
    steps: Vec<(f64, f64, f64)>,
    /// `r_1 .. r_ncoef` of each step, `ncoef dim` values per step (coefficient-major).
    coef: Vec<f64>,
    /// First live step.
    start: usize,
}

/// The `N` coefficients `r` (coefficient-major, `N dim` values) in the alternating Horner form of
/// [`Pair`] at `theta`, for each of the `dim` components.
#[inline(always)]
pub(crate) fn alternating_horner<const N: usize>(
    r: &[f64],
    dim: usize,
    theta: f64,
    out: &mut [f64],
) {
    let th1 = 1.0 - theta;
    let r = &r[..N * dim];
    for (j, o) in out.iter_mut().enumerate().take(dim) {
        let mut v = r[(N - 1) * dim + j];
        for m in (0..N - 1).rev() {
            let f = if m % 2 == 0 { theta } else { th1 };
            v = r[m * dim + j] + f * v;
        }
        *o = v;
    }
}

/// Value and time-derivative of the continuous extension `r` at `theta` on a step of length `h`.
fn dense_point(
    r: &[f64],
    ncoef: usize,
    dim: usize,
    h: f64,
    theta: f64,
    x: &mut [f64],
    dx: &mut [f64],
) {
    let th1 = 1.0 - theta;
    for j in 0..dim {
        let mut v = r[(ncoef - 1) * dim + j];
        let mut dv = 0.0;
        for m in (0..ncoef - 1).rev() {
            let (f, df) = if m % 2 == 0 {
                (theta, 1.0)
            } else {
                (th1, -1.0)
            };
            dv = df * v + f * dv;
            v = r[m * dim + j] + f * v;
        }
        x[j] = v;
        dx[j] = dv / h;
    }
}

impl Dense {
    fn is_empty(&self) -> bool {
        self.steps.len() == self.start
    }

    fn push(&mut self, t: f64, h: f64, r: &[f64]) {
        self.steps.push((t, t + h, 1.0 / h));
        self.coef.extend_from_slice(r);
    }

    /// `x(s)` for `s` inside the stored steps (clamped to them). `cursor` is the step used last
    /// for this delay: the delayed times `t - tau` move forward with `t` (and back only a little
    /// after a rejected step), so the step holding `s` is found by a short walk from it.
    #[inline(always)]
    fn eval<P: Pair>(&self, s: f64, cursor: &mut usize, out: &mut [f64]) {
        let last = self.steps.len() - 1;
        let mut i = (*cursor).clamp(self.start, last);
        while i < last && self.steps[i].1 < s {
            i += 1;
        }
        while i > self.start && self.steps[i - 1].1 >= s {
            i -= 1;
        }
        *cursor = i;
        let (t, _, inv_h) = self.steps[i];
        let theta = (s - t) * inv_h;
        let n = self.ncoef * self.dim;
        P::dense_eval(&self.coef[i * n..], self.dim, theta, out);
    }

    /// Drops the steps ending before `t_keep`; `cursors` are kept valid.
    fn prune(&mut self, t_keep: f64, cursors: &mut [usize]) {
        while self.start + 1 < self.steps.len() && self.steps[self.start].1 < t_keep {
            self.start += 1;
        }
        if self.start >= 1024 && 2 * self.start >= self.steps.len() {
            self.steps.drain(..self.start);
            self.coef.drain(..self.start * self.ncoef * self.dim);
            for c in cursors.iter_mut() {
                *c = c.saturating_sub(self.start);
            }
            self.start = 0;
        }
    }
}

struct Ctx<'a> {
    system: &'a dyn DdeSystem,
    history: &'a History,
    delays: Vec<f64>,
    t0: f64,
    dim: usize,
}

impl Ctx<'_> {
    /// Delayed values at stage time `t` into `out`.
    #[inline(always)]
    fn fill<P: Pair>(&self, dense: &Dense, cursors: &mut [usize], t: f64, out: &mut [f64]) {
        for ((&tau, o), c) in self
            .delays
            .iter()
            .zip(out.chunks_exact_mut(self.dim))
            .zip(cursors.iter_mut())
        {
            let s = t - tau;
            if s <= self.t0 || dense.is_empty() {
                self.history.eval(s, o);
            } else {
                dense.eval::<P>(s, c, o);
            }
        }
    }

    /// `k_stage = f(t, x, delayed)`.
    #[inline(always)]
    fn rhs<P: Pair>(
        &self,
        dense: &Dense,
        cursors: &mut [usize],
        dbuf: &mut [f64],
        t: f64,
        x: &[f64],
        out: &mut [f64],
    ) {
        self.fill::<P>(dense, cursors, t, dbuf);
        call_rhs(self.system, t, x, dbuf, self.dim, out);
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

/// `out_i = sum_j a_j k_{j, i}` over the stages `j < a.len()` (`k` stage-major, `dim` values
/// per stage). Four components at a time in registers: accumulating in `out` itself would chain
/// every stage through a store and a load.
#[inline(always)]
fn stage_sum(out: &mut [f64], a: &[f64], k: &[f64], dim: usize) {
    let mut i0 = 0;
    while i0 + 4 <= dim {
        let mut acc = [0.0; 4];
        for (j, &aj) in a.iter().enumerate() {
            if aj != 0.0 {
                let kj = &k[j * dim + i0..j * dim + i0 + 4];
                for c in 0..4 {
                    acc[c] += aj * kj[c];
                }
            }
        }
        out[i0..i0 + 4].copy_from_slice(&acc);
        i0 += 4;
    }
    for (i, o) in out.iter_mut().enumerate().take(dim).skip(i0) {
        let mut acc = 0.0;
        for (j, &aj) in a.iter().enumerate() {
            acc += aj * k[j * dim + i];
        }
        *o = acc;
    }
}

/// `out = x + h sum_j a_j k_j` over the stages `j < a.len()` (`k` stage-major).
#[inline(always)]
fn combine(out: &mut [f64], x: &[f64], h: f64, a: &[f64], k: &[f64], dim: usize) {
    stage_sum(out, a, k, dim);
    for (o, xv) in out[..dim].iter_mut().zip(&x[..dim]) {
        *o = xv + h * *o;
    }
}

/// The method of steps with the pair `P`: validation, breakpoints, stepping, dense output and
/// output sampling, shared by [`MethodOfSteps`] and [`crate::MethodOfStepsDop853`].
pub(crate) fn integrate_pair<P: Pair>(
    system: &dyn DdeSystem,
    history: &History,
    t0: f64,
    t_end: f64,
    options: &IntegratorOptions,
    traj: &mut dyn SampleSink,
) -> Result<Counts, IntegratorError> {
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
    let delays = system.delays().to_vec();
    let nd = delays.len();
    let tau_min = delays.iter().copied().fold(f64::INFINITY, f64::min);
    let h_max = options
        .max_step
        .unwrap_or(f64::INFINITY)
        .min(tau_min)
        .min((t_end - t0).max(f64::MIN_POSITIVE));
    // Every step is at most h_max long: more than max_steps of them is known before starting.
    if (t_end - t0) / h_max > options.max_steps as f64 {
        return Err(IntegratorError::TooManySteps {
            max_steps: options.max_steps,
            t: t0,
        });
    }
    check_breakpoint_budget(
        t_end - t0,
        &delays,
        options.breakpoint_order.max(P::MIN_BREAKPOINT_ORDER),
    )?;
    let bps = breakpoints(
        t0,
        t_end,
        &delays,
        options.breakpoint_order.max(P::MIN_BREAKPOINT_ORDER),
    );
    let ctx = Ctx {
        system,
        history,
        delays,
        t0,
        dim,
    };
    let ncoef = P::NCOEF;
    let mut dense = Dense {
        dim,
        ncoef,
        steps: Vec::new(),
        coef: Vec::new(),
        start: 0,
    };
    let mut cursors = vec![0usize; nd];
    let mut counts = Counts::default();

    let (fsal, all) = (P::STAGES - 1, P::STAGES + P::EXTRA);
    let mut x = vec![0.0; dim];
    let mut xnew = vec![0.0; dim];
    let mut tmp = vec![0.0; dim];
    // The stages, stage-major: k[s * dim + i].
    let mut k = vec![0.0; all * dim];
    let mut err = vec![0.0; dim];
    let mut scale = vec![0.0; dim];
    let mut dbuf = vec![0.0; nd * dim];
    let mut rcont = vec![0.0; ncoef * dim];
    let mut out_x = vec![0.0; dim];
    let mut out_f = vec![0.0; dim];

    history.eval(t0, &mut x);
    ctx.rhs::<P>(&dense, &mut cursors, &mut dbuf, t0, &x, &mut k[..dim]);
    counts.rhs_evaluations += 1;

    let (every, times): (usize, &[f64]) = match &options.output {
        Output::Every(e) => (*e, &[]),
        Output::Times(ts) => (0, ts.as_slice()),
    };
    let mut next_time = 0;
    if every > 0 || times.first() == Some(&t0) {
        traj.sample(t0, &x, &k[..dim])?;
        next_time += usize::from(every == 0);
    }
    if t_end == t0 {
        return Ok(counts);
    }

    // Starting step (Hairer, Norsett & Wanner, II.4).
    let mut h = match options.first_step {
        Some(h0) => h0,
        None => {
            for (s, &xi) in scale.iter_mut().zip(&x) {
                *s = atol + rtol * xi.abs();
            }
            let d0 = rms_norm(&x, &scale);
            let d1 = rms_norm(&k[..dim], &scale);
            let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
                1e-6
            } else {
                0.01 * d0 / d1
            };
            h0 = h0.min(h_max);
            for i in 0..dim {
                tmp[i] = x[i] + h0 * k[i];
            }
            let (k0, k1) = k.split_at_mut(dim);
            ctx.rhs::<P>(
                &dense,
                &mut cursors,
                &mut dbuf,
                t0 + h0,
                &tmp,
                &mut k1[..dim],
            );
            counts.rhs_evaluations += 1;
            for i in 0..dim {
                err[i] = (k1[i] - k0[i]) / h0;
            }
            let d2 = rms_norm(&err, &scale);
            let dm = d1.max(d2);
            let h1 = if dm <= 1e-15 {
                (h0 * 1e-3).max(1e-6)
            } else {
                (0.01 / dm).powf(1.0 / f64::from(P::ORDER))
            };
            (100.0 * h0).min(h1)
        }
    }
    .min(h_max);

    // ln(err_old), for the PI controller (one ln and one exp per step instead of two powers).
    let mut ln_err_old: f64 = 1e-4_f64.ln();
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
        // Stages 2 .. STAGES - 1.
        for s in 1..fsal {
            let (done, rest) = k.split_at_mut(s * dim);
            combine(&mut tmp, &x, h, P::A[s], done, dim);
            let ts = t + P::C[s] * h;
            ctx.rhs::<P>(&dense, &mut cursors, &mut dbuf, ts, &tmp, &mut rest[..dim]);
        }
        combine(&mut xnew, &x, h, P::A[fsal], &k, dim);
        let t_new = if hit { target } else { t + h };
        let finite = xnew.iter().all(|v| v.is_finite());
        if finite {
            let (_, rest) = k.split_at_mut(fsal * dim);
            ctx.rhs::<P>(
                &dense,
                &mut cursors,
                &mut dbuf,
                t_new,
                &xnew,
                &mut rest[..dim],
            );
        }
        counts.rhs_evaluations += (fsal + usize::from(finite) - 1) as u64;
        let e = if finite {
            for i in 0..dim {
                scale[i] = atol + rtol * x[i].abs().max(xnew[i].abs());
            }
            P::error_norm(&k, dim, h, &scale)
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
        let ln_e = e.ln();
        if e <= 1.0 {
            // Accept: the extra stages, then the dense output of [t, t_new].
            for s in P::STAGES..all {
                let (done, rest) = k.split_at_mut(s * dim);
                combine(&mut tmp, &x, h, P::A[s], done, dim);
                let ts = t + P::C[s] * h;
                ctx.rhs::<P>(&dense, &mut cursors, &mut dbuf, ts, &tmp, &mut rest[..dim]);
            }
            counts.rhs_evaluations += P::EXTRA as u64;
            for i in 0..dim {
                let ydiff = xnew[i] - x[i];
                let bspl = h * k[i] - ydiff;
                rcont[i] = x[i];
                rcont[dim + i] = ydiff;
                rcont[2 * dim + i] = bspl;
                rcont[3 * dim + i] = ydiff - h * k[fsal * dim + i] - bspl;
            }
            for (m, d) in P::D.iter().enumerate() {
                let r = &mut rcont[(4 + m) * dim..(5 + m) * dim];
                stage_sum(r, d, &k, dim);
                for o in r.iter_mut() {
                    *o *= h;
                }
            }
            dense.push(t, h, &rcont);
            let live = (dense.steps.len() - dense.start) as f64;
            let bytes = live * (24 + 8 * ncoef * dim) as f64;
            if bytes > crate::MAX_HISTORY_BYTES as f64 {
                return Err(IntegratorError::HistoryTooLarge {
                    tau_max,
                    dt: h,
                    bytes,
                    budget: crate::MAX_HISTORY_BYTES,
                });
            }
            counts.steps += 1;
            // Output.
            if every > 0 {
                accepted_since_output += 1;
                if t_new >= t_end || accepted_since_output == every {
                    traj.sample(t_new, &xnew, &k[fsal * dim..(fsal + 1) * dim])?;
                    accepted_since_output = 0;
                }
            } else {
                while next_time < times.len() && (times[next_time] <= t_new || t_new >= t_end) {
                    let theta = ((times[next_time] - t) / h).min(1.0);
                    dense_point(&rcont, ncoef, dim, h, theta, &mut out_x, &mut out_f);
                    traj.sample(times[next_time], &out_x, &out_f)?;
                    next_time += 1;
                }
            }
            t = t_new;
            std::mem::swap(&mut x, &mut xnew);
            k.copy_within(fsal * dim..(fsal + 1) * dim, 0);
            if t >= t_end {
                break;
            }
            counts.peak_history_steps = counts.peak_history_steps.max(dense.steps.len() as u64);
            dense.prune(t - tau_max, &mut cursors);
            // New step size (PI controller): h / fac, fac = err^EXPO1 / err_old^BETA / SAFE.
            let fac = ((P::EXPO1 * ln_e - P::BETA * ln_err_old).exp() / P::SAFE)
                .clamp(1.0 / P::FAC_MAX, 1.0 / P::FAC_MIN);
            let mut h_new = h / fac;
            if hit {
                h_new = h_new.max(h_try.min(h_new * P::FAC_MAX));
            }
            if last_rejected {
                h_new = h_new.min(h);
            }
            ln_err_old = ln_e.max(1e-4_f64.ln());
            last_rejected = false;
            h = h_new.min(h_max);
        } else {
            counts.rejected_steps += 1;
            h /= ((P::EXPO1 * ln_e).exp() / P::SAFE).min(1.0 / P::FAC_MIN);
            last_rejected = true;
        }
    }
    Ok(counts)
}

impl DdeIntegrator for MethodOfSteps {
    fn name(&self) -> &'static str {
        "method-of-steps"
    }

    fn order(&self) -> u32 {
        Dp54::ORDER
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
        let mut traj = Trajectory::empty(system.dim(), self.name());
        let counts = self.integrate_into(system, history, t0, t_end, options, &mut traj)?;
        traj.set_counts(counts);
        Ok(traj)
    }

    fn integrate_into(
        &self,
        system: &dyn DdeSystem,
        history: &History,
        t0: f64,
        t_end: f64,
        options: &IntegratorOptions,
        sink: &mut dyn SampleSink,
    ) -> Result<Counts, IntegratorError> {
        integrate_pair::<Dp54>(system, history, t0, t_end, options, sink)
    }
}
