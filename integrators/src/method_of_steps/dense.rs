//! The dense output of the method of steps: the continuous extension of each stored step, the
//! look-up of delayed values in it, and the pruning of steps older than the largest delay.
//!
//! A step `[t_n, t_n + h]` stores the `N` coefficients `r_1 .. r_N` of its continuous extension
//! (see [`crate::EmbeddedPair`]), evaluated at `theta = (s - t_n) / h` in the alternating Horner
//! form `r_1 + theta (r_2 + (1 - theta) (r_3 + theta (r_4 + ...)))` of Hairer's `DOPRI5` and
//! `DOP853` codes (Hairer, Norsett & Wanner, *Solving Ordinary Differential Equations I*, 2nd ed.,
//! §II.6). The delayed times `t - tau_k` move forward with `t`, so a cursor per delay finds the
//! step holding `t - tau_k` by a short walk (O(1) amortised; it also walks back after a rejected
//! step). Only the steps of the last `tau_max` are kept.

use super::pair::EmbeddedPair;

/// The dead coefficients [`Dense::prune`] lets accumulate before it drops them: 1 MiB.
const DRAIN_BYTES: usize = 1 << 20;

/// The dense output of the recent steps: contiguous storage from `start` on; the prefix of
/// steps older than `tau_max` is dropped in amortised O(1) (capacity is kept, so the step loop
/// does not allocate once warmed up).
pub(crate) struct Dense {
    pub(crate) dim: usize,
    /// Coefficients per component and step.
    pub(crate) ncoef: usize,
    /// `(t_start, t_start + h, 1 / h)` of each stored step.
    pub(crate) steps: Vec<(f64, f64, f64)>,
    /// `r_1 .. r_ncoef` of each step, `ncoef dim` values per step (coefficient-major).
    pub(crate) coef: Vec<f64>,
    /// First live step.
    pub(crate) start: usize,
}

/// The `N` coefficients `r` (coefficient-major, `N dim` values) in the alternating Horner form of
/// [`EmbeddedPair`] at `theta`, for each of the `dim` components.
#[inline(always)]
pub fn alternating_horner<const N: usize>(r: &[f64], dim: usize, theta: f64, out: &mut [f64]) {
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
pub(crate) fn dense_point(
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
    pub(crate) fn is_empty(&self) -> bool {
        self.steps.len() == self.start
    }

    pub(crate) fn push(&mut self, t: f64, h: f64, r: &[f64]) {
        self.steps.push((t, t + h, 1.0 / h));
        self.coef.extend_from_slice(r);
    }

    /// `x(s)` for `s` inside the stored steps (clamped to them). `cursor` is the step used last
    /// for this delay: the delayed times `t - tau` move forward with `t` (and back only a little
    /// after a rejected step), so the step holding `s` is found by a short walk from it.
    #[inline(always)]
    pub(crate) fn eval<P: EmbeddedPair>(&self, s: f64, cursor: &mut usize, out: &mut [f64]) {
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
    pub(crate) fn prune(&mut self, t_keep: f64, cursors: &mut [usize]) {
        while self.start + 1 < self.steps.len() && self.steps[self.start].1 < t_keep {
            self.start += 1;
        }
        // Drop in batches (amortised O(1) per step: at most as many steps are moved as were
        // dropped) of at least 1024 steps or 1 MiB of coefficients, whichever is fewer steps,
        // so that a system of thousands of states holds about twice its live window, not 1024
        // dead steps of `ncoef n` values each (168 MB at 4098 states with Dormand-Prince 5(4)).
        let step_bytes = (self.ncoef * self.dim * std::mem::size_of::<f64>()).max(1);
        let batch = (1024usize).min((DRAIN_BYTES / step_bytes).max(1));
        if self.start >= batch && 2 * self.start >= self.steps.len() {
            self.steps.drain(..self.start);
            self.coef.drain(..self.start * self.ncoef * self.dim);
            for c in cursors.iter_mut() {
                *c = c.saturating_sub(self.start);
            }
            self.start = 0;
        }
    }
}
