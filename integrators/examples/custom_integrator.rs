//! An integrator written outside the crate: Heun's method (the explicit trapezoidal rule, order
//! 2) with a fixed step and a cubic Hermite history, checked by the public harness.
//!
//! `x_{n+1} = x_n + h/2 (k1 + k2)`, `k1 = f(t_n, x_n, eta(t_n - tau))`,
//! `k2 = f(t_n + h, x_n + h k1, eta(t_n + h - tau))`, where `eta` is the cubic Hermite
//! interpolant of the stored `(t_j, x_j, x'_j)` (error `O(h^4)`) and the history before `t0`.
//! The local error is `O(h^3)`, the global `O(h^2)` (Hairer, Norsett & Wanner, *Solving Ordinary
//! Differential Equations I*, §II.1; Bellen & Zennaro, *Numerical Methods for Delay Differential
//! Equations*, OUP 2003, for the continuous extension). Delays shorter than the step are
//! refused, so the harness leaves out the gallery problem that needs them.
//!
//! Run with `cargo run -p dde-integrators --example custom_integrator`; the test
//! `integrators/tests/custom_integrator.rs` runs it too.

use integrators::testing::{check_integrator, CheckSettings};
use integrators::{
    validate_problem, Counts, DdeIntegrator, DdeSystem, History, IntegratorError,
    IntegratorOptions, Output, SampleSink,
};

/// Heun's method with a cubic Hermite history.
pub struct HeunHermite;

/// The stored samples `(t_j, x_j, x'_j)` on the uniform grid `t_j = t0 + j h`.
struct Samples {
    t0: f64,
    h: f64,
    dim: usize,
    x: Vec<f64>,
    f: Vec<f64>,
}

impl Samples {
    fn len(&self) -> usize {
        self.x.len() / self.dim
    }

    /// Value and derivative of the cubic Hermite interpolant on `[t_i, t_{i+1}]` at `theta`.
    fn hermite(&self, i: usize, theta: f64, x: &mut [f64], dx: &mut [f64]) {
        let (h, n) = (self.h, self.dim);
        let s = 1.0 - theta;
        let w = [
            (1.0 + 2.0 * theta) * s * s,
            h * theta * s * s,
            theta * theta * (3.0 - 2.0 * theta),
            h * theta * theta * (theta - 1.0),
        ];
        let dw = [
            (6.0 * theta * theta - 6.0 * theta) / h,
            3.0 * theta * theta - 4.0 * theta + 1.0,
            (-6.0 * theta * theta + 6.0 * theta) / h,
            3.0 * theta * theta - 2.0 * theta,
        ];
        let (x0, f0) = (&self.x[i * n..(i + 1) * n], &self.f[i * n..(i + 1) * n]);
        let (x1, f1) = (
            &self.x[(i + 1) * n..(i + 2) * n],
            &self.f[(i + 1) * n..(i + 2) * n],
        );
        for j in 0..n {
            x[j] = w[0] * x0[j] + w[1] * f0[j] + w[2] * x1[j] + w[3] * f1[j];
            dx[j] = dw[0] * x0[j] + dw[1] * f0[j] + dw[2] * x1[j] + dw[3] * f1[j];
        }
    }

    /// `x(s)` for `s <= t_last`: the history before `t0`, else the interpolant.
    fn eval(&self, history: &History, s: f64, out: &mut [f64]) {
        if s <= self.t0 || self.len() < 2 {
            history.eval(s.min(self.t0), out);
            return;
        }
        let i = (((s - self.t0) / self.h).floor() as usize).min(self.len() - 2);
        let theta = (s - self.t0) / self.h - i as f64;
        let mut scratch = vec![0.0; self.dim];
        self.hermite(i, theta, out, &mut scratch);
    }
}

/// `f(t, x, x(t - tau_1), ...)` with the delayed values from `samples`.
fn rhs(
    system: &dyn DdeSystem,
    samples: &Samples,
    history: &History,
    t: f64,
    x: &[f64],
    out: &mut [f64],
) {
    let n = system.dim();
    let delayed: Vec<Vec<f64>> = system
        .delays()
        .iter()
        .map(|&tau| {
            let mut v = vec![0.0; n];
            samples.eval(history, t - tau, &mut v);
            v
        })
        .collect();
    let refs: Vec<&[f64]> = delayed.iter().map(Vec::as_slice).collect();
    system.rhs(t, x, &refs, out);
}

impl DdeIntegrator for HeunHermite {
    fn name(&self) -> &'static str {
        "heun-hermite"
    }

    fn order(&self) -> u32 {
        2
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
        // The crate's own validation gives the typed errors for bad input.
        validate_problem(system, history, t0, t_end, &options.output)?;
        let h = options.dt;
        if !(h > 0.0 && h.is_finite()) {
            return Err(IntegratorError::InvalidStep {
                what: "dt",
                value: h,
            });
        }
        for (index, &tau) in system.delays().iter().enumerate() {
            if tau < h * (1.0 - 1e-12) {
                return Err(IntegratorError::DelayShorterThanStep { index, tau, dt: h });
            }
        }
        let steps = ((t_end - t0) / h - 1e-9).ceil().max(0.0);
        if steps > options.max_steps as f64 {
            return Err(IntegratorError::TooManySteps {
                max_steps: options.max_steps,
                t: t0,
            });
        }
        let steps = steps as usize;
        let n = system.dim();
        let mut s = Samples {
            t0,
            h,
            dim: n,
            x: vec![0.0; n],
            f: vec![0.0; n],
        };
        let mut counts = Counts::default();
        history.eval(t0, &mut s.x[..n]);
        let (x0, mut f0) = (s.x.clone(), vec![0.0; n]);
        rhs(system, &s, history, t0, &x0, &mut f0);
        s.f.copy_from_slice(&f0);
        counts.rhs_evaluations += 1;
        let (mut k2, mut xp, mut xnew, mut fnew) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for j in 0..steps {
            let t = t0 + j as f64 * h;
            let (x, k1) = (&s.x[j * n..(j + 1) * n], &s.f[j * n..(j + 1) * n]);
            for i in 0..n {
                xp[i] = x[i] + h * k1[i];
            }
            rhs(system, &s, history, t + h, &xp, &mut k2);
            let (x, k1) = (&s.x[j * n..(j + 1) * n], &s.f[j * n..(j + 1) * n]);
            for i in 0..n {
                xnew[i] = x[i] + 0.5 * h * (k1[i] + k2[i]);
            }
            if xnew.iter().any(|v| !v.is_finite()) {
                return Err(IntegratorError::NonFiniteState { t: t + h });
            }
            rhs(system, &s, history, t + h, &xnew, &mut fnew);
            s.x.extend_from_slice(&xnew);
            s.f.extend_from_slice(&fnew);
            counts.rhs_evaluations += 2;
            counts.steps += 1;
        }
        counts.peak_history_steps = s.len() as u64;
        // The output: grid samples, the last one interpolated onto t_end.
        let (mut ox, mut of) = (vec![0.0; n], vec![0.0; n]);
        let mut at = |t: f64, sink: &mut dyn SampleSink| -> Result<(), IntegratorError> {
            let last = s.len() - 1;
            if last == 0 {
                return sink.sample(t, &s.x[..n], &s.f[..n]);
            }
            let i = (((t - t0) / h).floor() as usize).min(last - 1);
            s.hermite(i, (t - t0) / h - i as f64, &mut ox, &mut of);
            sink.sample(t, &ox, &of)
        };
        match &options.output {
            Output::Every(k) => {
                for j in (0..steps).step_by(*k) {
                    at(t0 + j as f64 * h, sink)?;
                }
                at(t_end, sink)?;
            }
            Output::Times(ts) => {
                for &t in ts {
                    at(t, sink)?;
                }
            }
        }
        Ok(counts)
    }
}

/// Runs the harness on [`HeunHermite`]: a second-order method is held to bounds `1e4` times
/// looser than the built-in ones at a step ten times smaller, and skips the problem with a delay
/// shorter than the step.
pub fn main() {
    let settings = CheckSettings {
        step_scale: 0.1,
        tolerance_scale: 1e4,
        short_delays: false,
    };
    let report = check_integrator(&HeunHermite, &settings);
    print!("{report}");
}
