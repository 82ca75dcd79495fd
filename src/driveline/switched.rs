//! The switched simulation: the DR off on `[0, t_on]` and on after, as two RK4-Hermite segments
//! whose joint is a step boundary (the second segment's history is the first segment), so that no
//! step straddles the switch (a jump in the right-hand side would cost RK4 its order there).

use integrators::{
    Counts, DdeSystem, History, IntegratorError, Output, Rk4Hermite, Rk4Options, Trajectory,
};

use super::model::{Control, Driveline};
use super::{DIM, W_R};

impl Driveline {
    /// Simulates from the operating point (constant history) from `t = 0` to `t_end` with the
    /// RK4-Hermite integrator and step `dt`; a switch-on time inside `(0, t_end)` is a segment
    /// boundary (the second segment's history is the first segment), so that no RK4 step
    /// straddles the switch. Samples every step.
    ///
    /// # Errors
    /// Invalid options (e.g. a step larger than the delay), blow-up.
    pub fn simulate(&self, t_end: f64, dt: f64) -> Result<Run, IntegratorError> {
        let rk4 = Rk4Hermite;
        let options = Rk4Options {
            dt,
            output: Output::Every(1),
            ..Rk4Options::default()
        };
        let history = History::constant(self.op.state.to_vec());
        match self.control {
            Control::SwitchedOn { t_on, .. } if t_on > 0.0 && t_on < t_end => {
                let off = Segment {
                    model: self,
                    dr_on: false,
                };
                let first = rk4.solve(&off, &history, 0.0, t_on, &options)?;
                let on = Segment {
                    model: self,
                    dr_on: true,
                };
                let second = rk4.solve(
                    &on,
                    &History::from_trajectory(first.clone()),
                    t_on,
                    t_end,
                    &options,
                )?;
                Ok(Run {
                    trajectory: concatenate(&first, &second)?,
                    counts: add_counts(first.counts(), second.counts()),
                })
            }
            _ => {
                let trajectory = rk4.solve(self, &history, 0.0, t_end, &options)?;
                Ok(Run {
                    counts: trajectory.counts(),
                    trajectory,
                })
            }
        }
    }
}

/// One segment of a switched simulation: the DR fixed on or off.
struct Segment<'a> {
    model: &'a Driveline,
    dr_on: bool,
}

impl DdeSystem for Segment<'_> {
    fn dim(&self) -> usize {
        DIM
    }

    fn delays(&self) -> &[f64] {
        &self.model.delays
    }

    #[inline]
    fn rhs(&self, t: f64, x: &[f64], delayed: &[&[f64]], dx: &mut [f64]) {
        let w_r_delayed = delayed.first().map_or(0.0, |d| d[W_R]);
        self.model.rhs_with(t, x, w_r_delayed, self.dr_on, dx);
    }
}

/// `first` followed by `second` (whose first sample, at the joint, is dropped).
fn concatenate(first: &Trajectory, second: &Trajectory) -> Result<Trajectory, IntegratorError> {
    let n = first.dim();
    let mut times = first.times().to_vec();
    let mut states = first.states().to_vec();
    let mut derivatives: Vec<f64> = (0..first.len())
        .flat_map(|i| first.derivative(i).to_vec())
        .collect();
    for i in 1..second.len() {
        times.push(second.times()[i]);
        states.extend_from_slice(second.state(i));
        derivatives.extend_from_slice(second.derivative(i));
    }
    Trajectory::from_samples(n, times, states, derivatives)
}

fn add_counts(a: Counts, b: Counts) -> Counts {
    Counts {
        rhs_evaluations: a.rhs_evaluations + b.rhs_evaluations,
        steps: a.steps + b.steps,
        rejected_steps: a.rejected_steps + b.rejected_steps,
        fixed_point_iterations: a.fixed_point_iterations + b.fixed_point_iterations,
        peak_history_steps: a.peak_history_steps.max(b.peak_history_steps),
    }
}

/// A simulation: the samples and the work done.
#[derive(Debug, Clone)]
pub struct Run {
    /// The samples (absolute states, every step).
    pub trajectory: Trajectory,
    /// The work of all segments together.
    pub counts: Counts,
}
