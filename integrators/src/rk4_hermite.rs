//! Classical fourth-order Runge-Kutta with a fixed step and a cubic Hermite history.
//!
//! # Method
//! On the grid `t_n = t0 + n h` the step is the classical RK4 of the ODE whose delayed arguments
//! are frozen functions of the past (Bellen & Zennaro, *Numerical Methods for Delay Differential
//! Equations*, OUP 2003: a Runge-Kutta method with a continuous extension of the past):
//! ```text
//! k1 = f(t_n,       x_n,            eta(t_n       - tau))
//! k2 = f(t_n + h/2, x_n + h/2 k1,   eta(t_n + h/2 - tau))
//! k3 = f(t_n + h/2, x_n + h/2 k2,   eta(t_n + h/2 - tau))
//! k4 = f(t_n + h,   x_n + h k3,     eta(t_n + h   - tau))
//! x_{n+1} = x_n + h/6 (k1 + 2 k2 + 2 k3 + k4)
//! ```
//! `eta` is the cubic Hermite interpolant of the stored `(t_j, x_j, x'_j = f(t_j, x_j, ...))`
//! (error `h^4/384 max |x''''|`, see [`crate::trajectory`]) and the history `phi` before `t0`.
//! The delayed stage times `t_n + c h - tau_k` are `t0 + (n + c - tau_k/h) h`: their grid index
//! and Hermite weights depend only on `c - tau_k/h`, so they are computed once per integration.
//! When `tau_k` is a multiple of `h` (to a relative `1e-10`), the stages `c = 0, 1` use the stored
//! `x_j` exactly and `c = 1/2` the Hermite midpoint. The derivative `x'_{n+1}` stored for the
//! interpolant is the `k1` of the next step, so a step costs exactly **four** right-hand side
//! evaluations (plus two Hermite evaluations per delay), and the memory is a ring buffer of
//! `ceil(tau_max / h) + 3` samples whatever the length of the simulation.
//!
//! # Order
//! The local error is `O(h^5)` (RK4) plus `h * O(h^4)` (interpolation), so the method converges
//! with order 4 on pieces where the solution is `C^5`: when every delay is a multiple of `h` (then
//! the breakpoints `t0 + sum m_k tau_k` are grid points) or the history is consistent with a
//! smooth solution. A breakpoint inside a step reduces the order locally (Bellen & Zennaro).
//!
//! # Stated accuracy and cost (measured)
//! The crate's harness (`integrators/tests/harness.rs`) observes orders 4.00-4.05 on every
//! gallery problem from the errors at `h, h/2, h/4`, and `x' = -x(t - 1)` to `1.4e-11` at
//! `h = 0.01` on `[0, 5]`. On the paper's 4-dimensional coupled system
//! (`benches/integrators.rs`, release) a step costs about 1.9 times four right-hand side
//! evaluations (166 ns against 88 ns), and `h = tau/1200` reaches `6e-10` of the JiTCDDE
//! reference in 12 ms.
//!
//! # Delays shorter than the step
//! If `tau_k < h` the stages need `x` inside the current step. With
//! [`Rk4Options::iterate_short_delays`] the step is iterated to a fixed point: the Hermite
//! interpolant on `[t_n, t_{n+1}]` is first predicted by extrapolating the previous step's
//! interpolant, then the step and `x'_{n+1}` are recomputed from the current interpolant until
//! the change is below `1e-13` relative (at most `max_iterations`). The converged scheme is an
//! implicit ("overlapping") use of the continuous extension, as discussed by Bellen & Zennaro,
//! and keeps order 4 (verified by the harness on `u' = -e^{-0.002} u(t - 0.002)`); each iteration costs
//! four evaluations. Without the option such a delay is an error.

use crate::trajectory::{hermite_combine, hermite_weight_derivatives, hermite_weights};
use crate::{
    call_rhs, validate_problem, Counts, DdeIntegrator, DdeSystem, History, IntegratorError,
    IntegratorOptions, Output, Rk4Options, SampleSink, Trajectory,
};

/// RK4 with a cubic Hermite history; see the [module documentation](self).
#[derive(Debug, Clone, Copy, Default)]
pub struct Rk4Hermite;

/// Where the delayed value of one delay at one stage comes from, relative to the step index.
#[derive(Debug, Clone, Copy)]
struct Tap {
    /// `c - tau/h`.
    q: f64,
    /// `floor(q)`: the sample index offset.
    j_off: i64,
    /// `theta == 0`: use the stored sample.
    exact: bool,
    /// Hermite weights with `h` folded in.
    w: [f64; 4],
}

struct Ring {
    cap: usize,
    dim: usize,
    x: Vec<f64>,
    f: Vec<f64>,
}

impl Ring {
    #[inline]
    fn slot(&self, n: usize) -> usize {
        (n % self.cap) * self.dim
    }
    #[inline]
    fn x(&self, n: usize) -> &[f64] {
        let s = self.slot(n);
        &self.x[s..s + self.dim]
    }
    #[inline]
    fn f(&self, n: usize) -> &[f64] {
        let s = self.slot(n);
        &self.f[s..s + self.dim]
    }
    #[inline]
    fn x_mut(&mut self, n: usize) -> &mut [f64] {
        let s = self.slot(n);
        &mut self.x[s..s + self.dim]
    }
    #[inline]
    fn f_mut(&mut self, n: usize) -> &mut [f64] {
        let s = self.slot(n);
        &mut self.f[s..s + self.dim]
    }
}

/// The uniform step grid `t_n = t0 + n h` and the history before it.
struct StepGrid<'a> {
    t0: f64,
    h: f64,
    dim: usize,
    history: &'a History,
}

impl StepGrid<'_> {
    #[inline]
    fn t(&self, n: usize) -> f64 {
        self.t0 + n as f64 * self.h
    }

    /// Delayed values of all delays for the stage described by `taps`, at step `n`.
    #[inline]
    fn fill(&self, taps: &[Tap], n: usize, ring: &Ring, out: &mut [f64]) {
        for (tap, o) in taps.iter().zip(out.chunks_exact_mut(self.dim)) {
            let idx = n as i64 + tap.j_off;
            if idx < 0 {
                self.history.eval(self.t0 + (n as f64 + tap.q) * self.h, o);
            } else {
                let i = idx as usize;
                if tap.exact {
                    o.copy_from_slice(ring.x(i));
                } else {
                    hermite_combine(
                        &tap.w,
                        1.0,
                        ring.x(i),
                        ring.f(i),
                        ring.x(i + 1),
                        ring.f(i + 1),
                        o,
                    );
                }
            }
        }
    }
}

fn axpy(out: &mut [f64], x: &[f64], a: f64, y: &[f64]) {
    for ((o, &xi), &yi) in out.iter_mut().zip(x).zip(y) {
        *o = xi + a * yi;
    }
}

/// Hermite value and derivative on samples `a`, `a + 1` of the ring at `theta`.
fn hermite_point(ring: &Ring, a: usize, h: f64, theta: f64, x: &mut [f64], dx: &mut [f64]) {
    let w = hermite_weights(theta);
    hermite_combine(&w, h, ring.x(a), ring.f(a), ring.x(a + 1), ring.f(a + 1), x);
    let d = hermite_weight_derivatives(theta);
    let d = [d[0] / h, d[1], d[2] / h, d[3]];
    hermite_combine(
        &d,
        1.0,
        ring.x(a),
        ring.f(a),
        ring.x(a + 1),
        ring.f(a + 1),
        dx,
    );
}

impl Rk4Hermite {
    /// Integrates from `t0` to `t_end` with `x(t) = history(t)` for `t <= t0`.
    ///
    /// # Errors
    /// An invalid step, delays, history, output or interval; a delay shorter than the step
    /// without [`Rk4Options::iterate_short_delays`]; blow-up; a fixed point that does not
    /// converge; the budget [`crate::MAX_HISTORY_BYTES`].
    pub fn solve(
        &self,
        system: &dyn DdeSystem,
        history: &History,
        t0: f64,
        t_end: f64,
        options: &Rk4Options,
    ) -> Result<Trajectory, IntegratorError> {
        let mut traj = Trajectory::empty(system.dim(), "rk4-hermite");
        let counts = self.solve_into(system, history, t0, t_end, options, &mut traj)?;
        traj.set_counts(counts);
        Ok(traj)
    }

    /// Like [`Rk4Hermite::solve`], each output sample handed to `traj` as it is produced.
    ///
    /// # Errors
    /// Those of [`Rk4Hermite::solve`], and any error of the sink.
    pub fn solve_into(
        &self,
        system: &dyn DdeSystem,
        history: &History,
        t0: f64,
        t_end: f64,
        options: &Rk4Options,
        traj: &mut dyn SampleSink,
    ) -> Result<Counts, IntegratorError> {
        let tau_max = validate_problem(system, history, t0, t_end, &options.output)?;
        let h = options.dt;
        if !(h > 0.0 && h.is_finite()) {
            return Err(IntegratorError::InvalidStep {
                what: "dt",
                value: h,
            });
        }
        let dim = system.dim();
        let delays = system.delays();
        let nd = delays.len();

        // Stage taps for c = 0, 1/2, 1 (stages 2 and 3 share c = 1/2).
        let mut needs_iteration = false;
        let mut taps: [Vec<Tap>; 3] = [
            Vec::with_capacity(nd),
            Vec::with_capacity(nd),
            Vec::with_capacity(nd),
        ];
        for (index, &tau) in delays.iter().enumerate() {
            let mut m = tau / h;
            let mr = m.round();
            if (m - mr).abs() <= 1e-10 * m.max(1.0) {
                m = mr;
            }
            if m < 1.0 {
                if !options.iterate_short_delays {
                    return Err(IntegratorError::DelayShorterThanStep { index, tau, dt: h });
                }
                needs_iteration = true;
            }
            for (ci, c) in [0.0, 0.5, 1.0].into_iter().enumerate() {
                let q = c - m;
                let fl = q.floor();
                let theta = q - fl;
                let w = hermite_weights(theta);
                taps[ci].push(Tap {
                    q,
                    j_off: fl as i64,
                    exact: theta == 0.0,
                    w: [w[0], h * w[1], w[2], h * w[3]],
                });
            }
        }

        let span = (t_end - t0) / h;
        let n_steps = (span - 1e-9).ceil().max(0.0);
        if n_steps >= options.max_steps as f64 {
            return Err(IntegratorError::TooManySteps {
                max_steps: options.max_steps,
                t: t0,
            });
        }
        let n_steps = n_steps as usize;

        // The ring buffer: x and x' of `cap` samples, checked against the budget first.
        let cap_f = (tau_max / h).ceil() + 3.0;
        let bytes = cap_f * (2 * dim * std::mem::size_of::<f64>()) as f64;
        if bytes.is_nan() || bytes > crate::MAX_HISTORY_BYTES as f64 {
            return Err(IntegratorError::HistoryTooLarge {
                tau_max,
                dt: h,
                bytes,
                budget: crate::MAX_HISTORY_BYTES,
            });
        }
        let cap = cap_f as usize;
        let mut ring = Ring {
            cap,
            dim,
            x: vec![0.0; cap * dim],
            f: vec![0.0; cap * dim],
        };
        let grid = StepGrid {
            t0,
            h,
            dim,
            history,
        };
        let mut counts = Counts {
            peak_history_steps: cap as u64,
            ..Counts::default()
        };

        let mut xn = vec![0.0; dim];
        let mut k1 = vec![0.0; dim];
        let mut k2 = vec![0.0; dim];
        let mut k3 = vec![0.0; dim];
        let mut k4 = vec![0.0; dim];
        let mut tmp = vec![0.0; dim];
        let mut xnew = vec![0.0; dim];
        let mut out_x = vec![0.0; dim];
        let mut out_f = vec![0.0; dim];
        let mut dh = vec![0.0; nd * dim];
        let mut d1 = vec![0.0; nd * dim];

        history.eval(t0, &mut xn);
        ring.x_mut(0).copy_from_slice(&xn);
        grid.fill(&taps[0], 0, &ring, &mut d1);
        call_rhs(system, t0, &xn, &d1, dim, &mut k1);
        counts.rhs_evaluations += 1;
        ring.f_mut(0).copy_from_slice(&k1);

        let mut next_time = 0usize; // for Output::Times
        for n in 0..=n_steps {
            // Sample n is complete: emit the output up to t_n.
            let tn = grid.t(n);
            match &options.output {
                Output::Every(k) => {
                    if n == n_steps {
                        if n == 0 || (tn - t_end).abs() <= 1e-9 * h {
                            traj.sample(t_end, ring.x(n), ring.f(n))?;
                        } else {
                            let theta = (t_end - grid.t(n - 1)) / h;
                            hermite_point(&ring, n - 1, h, theta, &mut out_x, &mut out_f);
                            traj.sample(t_end, &out_x, &out_f)?;
                        }
                    } else if n % k == 0 {
                        traj.sample(tn, ring.x(n), ring.f(n))?;
                    }
                }
                Output::Times(ts) => {
                    while next_time < ts.len() && (ts[next_time] <= tn + 1e-9 * h || n == n_steps) {
                        let t = ts[next_time];
                        if n == 0 {
                            traj.sample(t, ring.x(0), ring.f(0))?;
                        } else {
                            let theta = (t - grid.t(n - 1)) / h;
                            hermite_point(&ring, n - 1, h, theta, &mut out_x, &mut out_f);
                            traj.sample(t, &out_x, &out_f)?;
                        }
                        next_time += 1;
                    }
                }
            }
            if n == n_steps {
                break;
            }

            xn.copy_from_slice(ring.x(n));
            k1.copy_from_slice(ring.f(n));
            let t_half = tn + 0.5 * h;
            let t_next = grid.t(n + 1);
            if !needs_iteration {
                grid.fill(&taps[1], n, &ring, &mut dh);
                axpy(&mut tmp, &xn, 0.5 * h, &k1);
                call_rhs(system, t_half, &tmp, &dh, dim, &mut k2);
                axpy(&mut tmp, &xn, 0.5 * h, &k2);
                call_rhs(system, t_half, &tmp, &dh, dim, &mut k3);
                grid.fill(&taps[2], n, &ring, &mut d1);
                axpy(&mut tmp, &xn, h, &k3);
                call_rhs(system, t_next, &tmp, &d1, dim, &mut k4);
                for i in 0..dim {
                    xnew[i] = xn[i] + h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
                }
                if xnew.iter().any(|v| !v.is_finite()) {
                    return Err(IntegratorError::NonFiniteState { t: t_next });
                }
                ring.x_mut(n + 1).copy_from_slice(&xnew);
                // x'_{n+1}: the delayed value at t_{n+1} - tau is the one of stage 4.
                call_rhs(system, t_next, &xnew, &d1, dim, &mut tmp);
                ring.f_mut(n + 1).copy_from_slice(&tmp);
                counts.rhs_evaluations += 4;
            } else {
                // Predict the interpolant on [t_n, t_{n+1}] by extrapolation.
                if n >= 1 {
                    hermite_point(&ring, n - 1, h, 2.0, &mut out_x, &mut out_f);
                } else {
                    axpy(&mut out_x, &xn, h, &k1);
                    out_f.copy_from_slice(&k1);
                }
                ring.x_mut(n + 1).copy_from_slice(&out_x);
                ring.f_mut(n + 1).copy_from_slice(&out_f);
                let mut converged = false;
                let mut iterations = 0;
                while iterations < options.max_iterations {
                    iterations += 1;
                    grid.fill(&taps[1], n, &ring, &mut dh);
                    axpy(&mut tmp, &xn, 0.5 * h, &k1);
                    call_rhs(system, t_half, &tmp, &dh, dim, &mut k2);
                    axpy(&mut tmp, &xn, 0.5 * h, &k2);
                    call_rhs(system, t_half, &tmp, &dh, dim, &mut k3);
                    grid.fill(&taps[2], n, &ring, &mut d1);
                    axpy(&mut tmp, &xn, h, &k3);
                    call_rhs(system, t_next, &tmp, &d1, dim, &mut k4);
                    for i in 0..dim {
                        xnew[i] = xn[i] + h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
                    }
                    if xnew.iter().any(|v| !v.is_finite()) {
                        return Err(IntegratorError::NonFiniteState { t: t_next });
                    }
                    let mut change = 0.0_f64;
                    for (a, b) in xnew.iter().zip(ring.x(n + 1)) {
                        change = change.max((a - b).abs() / (1.0 + a.abs()));
                    }
                    ring.x_mut(n + 1).copy_from_slice(&xnew);
                    grid.fill(&taps[2], n, &ring, &mut d1);
                    call_rhs(system, t_next, &xnew, &d1, dim, &mut tmp);
                    for ((a, b), xv) in tmp.iter().zip(ring.f(n + 1)).zip(&xnew) {
                        change = change.max(h * (a - b).abs() / (1.0 + xv.abs()));
                    }
                    ring.f_mut(n + 1).copy_from_slice(&tmp);
                    counts.rhs_evaluations += 4;
                    if change <= 1e-13 {
                        converged = true;
                        break;
                    }
                }
                counts.fixed_point_iterations += iterations as u64;
                if !converged {
                    return Err(IntegratorError::IterationDidNotConverge { t: tn, iterations });
                }
            }
            counts.steps += 1;
        }
        Ok(counts)
    }
}

impl DdeIntegrator for Rk4Hermite {
    fn name(&self) -> &'static str {
        "rk4-hermite"
    }

    fn order(&self) -> u32 {
        4
    }

    fn is_adaptive(&self) -> bool {
        false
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
        self.solve_into(system, history, t0, t_end, &Rk4Options::from(options), sink)
    }
}
