//! Computed solutions: samples `(t_i, x(t_i), x'(t_i))`, cubic Hermite interpolation between them,
//! evaluation counts and CSV export.
//!
//! Between two samples `t_i < t_{i+1}`, `h = t_{i+1} - t_i`, `theta = (t - t_i)/h`, the cubic
//! Hermite interpolant is
//! `x(t) = h00(theta) x_i + h h10(theta) x'_i + h01(theta) x_{i+1} + h h11(theta) x'_{i+1}` with
//! `h00 = (1 + 2 theta)(1 - theta)^2`, `h10 = theta (1 - theta)^2`, `h01 = theta^2 (3 - 2 theta)`,
//! `h11 = theta^2 (theta - 1)`; its error is at most `h^4/384 max |x''''|` on a smooth piece.
//! The integrators put samples onto every breakpoint they step onto, so with output at every step
//! the interpolant is `O(h^4)` accurate everywhere.

use std::io::{self, Write};

use crate::IntegratorError;

/// Counts of the work done by an integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// Right-hand side evaluations.
    pub rhs_evaluations: u64,
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (adaptive methods).
    pub rejected_steps: u64,
    /// Fixed-point iterations of steps with a delay shorter than the step (RK4 with
    /// `iterate_short_delays`), summed over all steps.
    pub fixed_point_iterations: u64,
    /// The most steps of history held at once to look delayed values up (RK4: the ring buffer,
    /// `ceil(tau_max / h) + 3`; method of steps: the dense-output steps stored, of which those
    /// older than `t - tau_max` are dropped in batches of 1024, or fewer when 1024 steps of
    /// dense output would exceed 1 MiB). Bounded by the delay,
    /// not by the length of the simulation.
    pub peak_history_steps: u64,
}

/// Cubic Hermite weights `(h00, h10, h01, h11)` at `theta`.
#[inline]
pub(crate) fn hermite_weights(theta: f64) -> [f64; 4] {
    let s = 1.0 - theta;
    [
        (1.0 + 2.0 * theta) * s * s,
        theta * s * s,
        theta * theta * (3.0 - 2.0 * theta),
        theta * theta * (theta - 1.0),
    ]
}

/// Derivatives of the Hermite weights with respect to `theta`.
#[inline]
pub(crate) fn hermite_weight_derivatives(theta: f64) -> [f64; 4] {
    [
        6.0 * theta * theta - 6.0 * theta,
        3.0 * theta * theta - 4.0 * theta + 1.0,
        -6.0 * theta * theta + 6.0 * theta,
        3.0 * theta * theta - 2.0 * theta,
    ]
}

/// `out = w0 x0 + h w1 f0 + w2 x1 + h w3 f1`.
#[inline]
pub(crate) fn hermite_combine(
    w: &[f64; 4],
    h: f64,
    x0: &[f64],
    f0: &[f64],
    x1: &[f64],
    f1: &[f64],
    out: &mut [f64],
) {
    let (a, b, c, d) = (w[0], h * w[1], w[2], h * w[3]);
    for i in 0..out.len() {
        out[i] = a * x0[i] + b * f0[i] + c * x1[i] + d * f1[i];
    }
}

/// A computed solution: the samples `(t_i, x(t_i), x'(t_i))` at the output times, in increasing
/// time, with the counts of the integration that produced them.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    dim: usize,
    times: Vec<f64>,
    states: Vec<f64>,
    derivatives: Vec<f64>,
    counts: Counts,
    method: String,
}

impl Trajectory {
    /// An empty trajectory of dimension `dim` produced by `method`.
    pub(crate) fn empty(dim: usize, method: &str) -> Self {
        Self {
            dim,
            times: Vec::new(),
            states: Vec::new(),
            derivatives: Vec::new(),
            counts: Counts::default(),
            method: method.to_string(),
        }
    }

    /// Builds a trajectory from samples: `times` strictly increasing, `states` and `derivatives`
    /// row-major (`times.len() * dim` values each). Useful as a history given by the user.
    ///
    /// # Errors
    /// [`IntegratorError::InvalidSamples`] for `dim = 0`, no sample, wrong lengths, non-finite
    /// values or times not strictly increasing.
    pub fn from_samples(
        dim: usize,
        times: Vec<f64>,
        states: Vec<f64>,
        derivatives: Vec<f64>,
    ) -> Result<Self, IntegratorError> {
        let bad = |reason: &str| {
            Err(IntegratorError::InvalidSamples {
                reason: reason.to_string(),
            })
        };
        if dim == 0 || times.is_empty() {
            return bad("dimension 0 or no sample");
        }
        if states.len() != times.len() * dim || derivatives.len() != times.len() * dim {
            return bad("states and derivatives must hold times.len() * dim values");
        }
        if times
            .iter()
            .chain(&states)
            .chain(&derivatives)
            .any(|v| !v.is_finite())
        {
            return bad("non-finite value");
        }
        if times.windows(2).any(|w| w[1] <= w[0]) {
            return bad("times must be strictly increasing");
        }
        Ok(Self {
            dim,
            times,
            states,
            derivatives,
            counts: Counts::default(),
            method: "samples".into(),
        })
    }

    pub(crate) fn push(&mut self, t: f64, x: &[f64], dx: &[f64]) {
        self.times.push(t);
        self.states.extend_from_slice(x);
        self.derivatives.extend_from_slice(dx);
    }

    pub(crate) fn set_counts(&mut self, counts: Counts) {
        self.counts = counts;
    }

    /// The state dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The number of samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// True when there is no sample.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The sample times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// All states, row-major (`len() * dim()` values).
    pub fn states(&self) -> &[f64] {
        &self.states
    }

    /// The state at sample `i`.
    pub fn state(&self, i: usize) -> &[f64] {
        &self.states[i * self.dim..(i + 1) * self.dim]
    }

    /// The derivative `x'(t_i)` at sample `i` (the right derivative at the initial time).
    pub fn derivative(&self, i: usize) -> &[f64] {
        &self.derivatives[i * self.dim..(i + 1) * self.dim]
    }

    /// The first time.
    pub fn start(&self) -> f64 {
        self.times[0]
    }

    /// The last time.
    pub fn end(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// The last state.
    pub fn final_state(&self) -> &[f64] {
        self.state(self.len() - 1)
    }

    /// Component `j` at every sample.
    pub fn component(&self, j: usize) -> Vec<f64> {
        self.states.chunks_exact(self.dim).map(|x| x[j]).collect()
    }

    /// Evaluation counts of the integration.
    pub fn counts(&self) -> Counts {
        self.counts
    }

    /// The name of the method that produced the trajectory.
    pub fn method(&self) -> &str {
        &self.method
    }

    /// `x(t)` by cubic Hermite interpolation between the samples, written into `out`.
    ///
    /// # Errors
    /// [`IntegratorError::OutOfRange`] when `t` is outside `[start, end]` (or NaN).
    pub fn interpolate_into(&self, t: f64, out: &mut [f64]) -> Result<(), IntegratorError> {
        let (start, end) = (self.start(), self.end());
        if !(t >= start && t <= end) {
            return Err(IntegratorError::OutOfRange { t, start, end });
        }
        self.eval_clamped(t, out);
        Ok(())
    }

    /// `x(t)` by cubic Hermite interpolation between the samples.
    ///
    /// # Errors
    /// [`IntegratorError::OutOfRange`] when `t` is outside `[start, end]` (or NaN).
    pub fn interpolate(&self, t: f64) -> Result<Vec<f64>, IntegratorError> {
        let mut out = vec![0.0; self.dim];
        self.interpolate_into(t, &mut out)?;
        Ok(out)
    }

    /// Hermite evaluation with `t` clamped into the sampled range.
    pub(crate) fn eval_clamped(&self, t: f64, out: &mut [f64]) {
        let n = self.times.len();
        let i = self.times.partition_point(|&ti| ti <= t);
        if i == 0 {
            out.copy_from_slice(self.state(0));
            return;
        }
        if i == n {
            out.copy_from_slice(self.state(n - 1));
            return;
        }
        let (a, b) = (i - 1, i);
        if self.times[a] == t {
            out.copy_from_slice(self.state(a));
            return;
        }
        let h = self.times[b] - self.times[a];
        let w = hermite_weights((t - self.times[a]) / h);
        hermite_combine(
            &w,
            h,
            self.state(a),
            self.derivative(a),
            self.state(b),
            self.derivative(b),
            out,
        );
    }

    /// Writes the CSV `t,x0,x1,...` with one row per sample (full precision, `{:e}`-free
    /// shortest round-trip formatting).
    ///
    /// # Errors
    /// Any error of the writer.
    pub fn write_csv<W: Write>(&self, mut w: W) -> io::Result<()> {
        let mut header = String::from("t");
        for j in 0..self.dim {
            header.push_str(&format!(",x{j}"));
        }
        writeln!(w, "{header}")?;
        for (i, &t) in self.times.iter().enumerate() {
            write!(w, "{t}")?;
            // Exponent form: shortest round-trip digits without runs of leading zeros.
            for v in self.state(i) {
                write!(w, ",{v:e}")?;
            }
            writeln!(w)?;
        }
        Ok(())
    }

    /// The CSV of [`Trajectory::write_csv`] as a string.
    pub fn to_csv_string(&self) -> String {
        let mut buf = Vec::new();
        self.write_csv(&mut buf)
            .expect("writing to a Vec cannot fail");
        String::from_utf8(buf).expect("the CSV is ASCII")
    }
}
