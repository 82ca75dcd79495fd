//! The public harness (feature `testing`): the [`gallery()`] of DDEs with exact solutions and
//! [`check_integrator`], which runs any [`DdeIntegrator`] on every problem and asserts its
//! accuracy and its declared order of convergence.
//!
//! The checks, per gallery problem ([`ExactProblem`]):
//! - **accuracy**: at the problem's step `h_accurate` (fixed-step methods) or tolerance
//!   `rtol_accurate` (adaptive ones, `atol = rtol / 100`) the largest error over the samples is
//!   at most `tol`, and the trajectory ends at `t_end`;
//! - **order**, fixed step: the errors at `h, h/2, h/4` (`h = h_order`) give two observed
//!   orders `log2(e(h) / e(h/2))`, each within `order() +- 0.2`;
//! - **order**, adaptive: over `rtol = 1e-6, 1e-8, 1e-10, 1e-12` the error decreases, falls by at
//!   least `1e3`, and its slope against the number of steps exceeds `order() - 1` (the step is
//!   capped by the smallest delay, so a loose tolerance may not change it); a method exact to
//!   `1e-13` at every tolerance (polynomial pieces) must stay exact.
//!
//! [`CheckSettings`] loosens the accuracy check for a low-order method and leaves out the
//! problem whose delay is shorter than the step, for a method that cannot take it.
//!
//! ```
//! use integrators::testing::{check_integrator, CheckSettings};
//! use integrators::Rk4Hermite;
//! let report = check_integrator(&Rk4Hermite, &CheckSettings::default());
//! assert_eq!(report.rows.len(), 6);
//! ```

pub mod exact;
pub mod gallery;

use std::fmt;

pub use exact::{neg_delay_exact, neg_delay_pieces, Rational};
pub use gallery::{
    gallery, max_error, ExactProblem, ExpDecay, NegDelay, Product, Rotation, TwoDelay,
};

use crate::{DdeIntegrator, IntegratorOptions};

/// How strict [`check_integrator`] is; the default is what the integrators of this crate pass.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckSettings {
    /// The accuracy check's step is `h_accurate * step_scale` (fixed-step methods).
    pub step_scale: f64,
    /// The accuracy check's bound is `tol * tolerance_scale`.
    pub tolerance_scale: f64,
    /// Include the problems with a delay shorter than the step (fixed-step methods get
    /// `iterate_short_delays`).
    pub short_delays: bool,
}

impl Default for CheckSettings {
    fn default() -> Self {
        Self {
            step_scale: 1.0,
            tolerance_scale: 1.0,
            short_delays: true,
        }
    }
}

/// What [`evaluate_integrator`] measured on one problem.
#[derive(Debug, Clone, PartialEq)]
pub struct ProblemReport {
    /// The problem.
    pub problem: &'static str,
    /// The error of the accuracy run.
    pub error: f64,
    /// The bound it was held to.
    pub bound: f64,
    /// Accepted steps of the accuracy run.
    pub steps: u64,
    /// The observed orders (fixed step: two; adaptive: the slope of the error against the
    /// steps; none for a method exact on the problem).
    pub observed_orders: Vec<f64>,
    /// What failed (empty: passed).
    pub failures: Vec<String>,
}

/// The harness's findings for one integrator.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// [`DdeIntegrator::name`].
    pub integrator: &'static str,
    /// [`DdeIntegrator::order`].
    pub declared_order: u32,
    /// One row per gallery problem checked.
    pub rows: Vec<ProblemReport>,
}

impl Report {
    /// Every failure, prefixed by its problem.
    pub fn failures(&self) -> Vec<String> {
        self.rows
            .iter()
            .flat_map(|r| {
                r.failures
                    .iter()
                    .map(move |f| format!("{}: {f}", r.problem))
            })
            .collect()
    }

    /// True when every check passed.
    pub fn passed(&self) -> bool {
        self.rows.iter().all(|r| r.failures.is_empty())
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{} (declared order {}):",
            self.integrator, self.declared_order
        )?;
        for r in &self.rows {
            let orders: Vec<String> = r
                .observed_orders
                .iter()
                .map(|q| format!("{q:.2}"))
                .collect();
            writeln!(
                f,
                "  {:<58} | error {:.2e} <= {:.0e} | steps {:>6} | orders [{}]{}",
                r.problem,
                r.error,
                r.bound,
                r.steps,
                orders.join(", "),
                if r.failures.is_empty() {
                    ""
                } else {
                    " | FAILED"
                }
            )?;
        }
        Ok(())
    }
}

fn options_for(
    integ: &dyn DdeIntegrator,
    p: &ExactProblem,
    h: f64,
    rtol: f64,
) -> IntegratorOptions {
    IntegratorOptions {
        dt: h,
        rtol,
        atol: rtol * 1e-2,
        iterate_short_delays: p.iterate_short_delays,
        first_step: if integ.is_adaptive() { None } else { Some(h) },
        ..Default::default()
    }
}

/// The error and the accepted steps of one run, or what went wrong.
fn run(
    integ: &dyn DdeIntegrator,
    p: &ExactProblem,
    h: f64,
    rtol: f64,
) -> Result<(f64, u64), String> {
    let tr = integ
        .integrate(
            p.system.as_ref(),
            &(p.history)(),
            p.t0,
            p.t_end,
            &options_for(integ, p, h, rtol),
        )
        .map_err(|e| format!("h = {h}, rtol = {rtol}: {e}"))?;
    if (tr.end() - p.t_end).abs() >= 1e-12 {
        return Err(format!("ends at {} instead of {}", tr.end(), p.t_end));
    }
    Ok((max_error(&tr, p.exact.as_ref()), tr.counts().steps))
}

/// The order checks of one problem: the observed orders and the failures.
fn check_order(
    integ: &dyn DdeIntegrator,
    p: &ExactProblem,
) -> Result<(Vec<f64>, Vec<String>), String> {
    let order = f64::from(integ.order());
    let mut failures = Vec::new();
    if integ.is_adaptive() {
        let rtols = [1e-6, 1e-8, 1e-10, 1e-12];
        let runs = rtols
            .iter()
            .map(|&r| run(integ, p, 0.0, r))
            .collect::<Result<Vec<_>, _>>()?;
        if runs[0].0 < 1e-13 {
            if !runs.iter().all(|r| r.0 < 1e-13) {
                failures.push(format!(
                    "exact at rtol 1e-6 but not at every rtol: {runs:?}"
                ));
            }
            return Ok((Vec::new(), failures));
        }
        if runs.windows(2).any(|w| w[1].0 >= w[0].0) {
            failures.push(format!("the error does not decrease with rtol: {runs:?}"));
        }
        if runs[3].0 >= 1e-3 * runs[0].0 {
            failures.push(format!(
                "the error falls too little over rtol 1e-6..1e-12: {runs:?}"
            ));
        }
        let ((e1, n1), (e3, n3)) = (runs[0], runs[3]);
        let slope = (e1 / e3).ln() / (n3 as f64 / n1 as f64).ln();
        if slope.is_nan() || slope <= order - 1.0 {
            failures.push(format!("error ~ steps^-{slope:.2}, declared order {order}"));
        }
        Ok((vec![slope], failures))
    } else {
        let hs = [p.h_order, p.h_order / 2.0, p.h_order / 4.0];
        let errs = hs
            .iter()
            .map(|&h| run(integ, p, h, 0.0).map(|r| r.0))
            .collect::<Result<Vec<_>, _>>()?;
        let qs = vec![(errs[0] / errs[1]).log2(), (errs[1] / errs[2]).log2()];
        for &q in &qs {
            if !(order - 0.2..=order + 0.2).contains(&q) {
                failures.push(format!(
                    "observed order {q:.3}, declared {order} (errors {errs:?} at h = {hs:?})"
                ));
            }
        }
        Ok((qs, failures))
    }
}

/// Runs `integ` on every gallery problem (see the [module documentation](self)) and reports what
/// it measured and what failed, without panicking.
pub fn evaluate_integrator(integ: &dyn DdeIntegrator, settings: &CheckSettings) -> Report {
    let mut rows = Vec::new();
    for p in gallery() {
        if p.iterate_short_delays && !settings.short_delays {
            continue;
        }
        let bound = p.tol * settings.tolerance_scale;
        let mut row = ProblemReport {
            problem: p.name,
            error: f64::NAN,
            bound,
            steps: 0,
            observed_orders: Vec::new(),
            failures: Vec::new(),
        };
        match run(
            integ,
            &p,
            p.h_accurate * settings.step_scale,
            p.rtol_accurate,
        ) {
            Ok((error, steps)) => {
                row.error = error;
                row.steps = steps;
                if error.is_nan() || error > bound {
                    row.failures.push(format!("error {error:e} > {bound:e}"));
                }
            }
            Err(e) => row.failures.push(e),
        }
        match check_order(integ, &p) {
            Ok((orders, failures)) => {
                row.observed_orders = orders;
                row.failures.extend(failures);
            }
            Err(e) => row.failures.push(e),
        }
        rows.push(row);
    }
    Report {
        integrator: integ.name(),
        declared_order: integ.order(),
        rows,
    }
}

/// Runs [`evaluate_integrator`] and asserts that every check passed.
///
/// # Panics
/// When a check fails, listing every failure.
pub fn check_integrator(integ: &dyn DdeIntegrator, settings: &CheckSettings) -> Report {
    let report = evaluate_integrator(integ, settings);
    assert!(
        report.passed(),
        "{} fails the harness:\n{}\n{report}",
        report.integrator,
        report.failures().join("\n")
    );
    report
}
