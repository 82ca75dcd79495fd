//! The step engine of the method of steps, generic over the [`EmbeddedPair`].
//!
//! Between two consecutive breakpoints the delayed arguments `x(t - tau_k)` are known functions
//! (the history before `t0`, the dense output already computed after it), so each piece is an
//! ODE (Bellen & Zennaro, *Numerical Methods for Delay Differential Equations*, OUP 2003). The
//! engine steps exactly onto the breakpoints ([`super::breakpoints`]), never further than the
//! smallest delay (so every delayed stage time `t_n + c_i h - tau_k <= t_n` lies in the computed
//! past and the method is explicit), takes the delayed values from the dense output
//! ([`super::dense`]), controls the step with the pair's error estimate, and hands the output
//! samples to a [`SampleSink`].
//!
//! The stages are stored contiguously and summed four components at a time in registers; the
//! step loop allocates nothing once the store of the last `tau_max` of steps is warm; the
//! controller costs one `ln` and one `exp` per step.

use super::breakpoints::{breakpoints, check_breakpoint_budget};
use super::dense::{dense_point, Dense};
use super::pair::EmbeddedPair;
use crate::{
    call_rhs, validate_problem, Counts, DdeSystem, History, IntegratorError, MethodOfStepsOptions,
    Output, SampleSink,
};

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
    fn fill<P: EmbeddedPair>(&self, dense: &Dense, cursors: &mut [usize], t: f64, out: &mut [f64]) {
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
    fn rhs<P: EmbeddedPair>(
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
/// output sampling, for every pair.
pub(crate) fn integrate_pair<P: EmbeddedPair>(
    system: &dyn DdeSystem,
    history: &History,
    t0: f64,
    t_end: f64,
    options: &MethodOfStepsOptions,
    traj: &mut dyn SampleSink,
) -> Result<Counts, IntegratorError> {
    let tau_max = validate_problem(system, history, t0, t_end, &options.output)?;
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
