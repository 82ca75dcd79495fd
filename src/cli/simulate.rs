//! `dde simulate`: integrate a linear system or a forced resonator from a problem file.

use std::io::{self, Write};
use std::path::PathBuf;

use clap::Args;
use integrators::{DdeSystem, History, IntegratorError, IntegratorOptions, Output, SampleSink};
use serde_json::json;

use super::study::Progress;
use super::{fmt_num, CliError};
use crate::problem::{Problem, ProblemKind};
use crate::simulation::{
    default_step, forced_coupled_system, simulate_into, LinearDde, SimulationError,
};

/// Arguments of `dde simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The problem file (TOML): a linear_system or a resonator.
    file: PathBuf,
    /// End time (s); the simulation starts at t = 0.
    #[arg(long, allow_hyphen_values = true)]
    t_end: f64,
    /// Step of RK4 and first/maximum step of the adaptive method (s). Default for RK4: the
    /// largest step <= min(1e-3, tau_min/20, 0.05/rho(A0)) that divides the smallest delay,
    /// rho(A0) the spectral radius of the undelayed matrix (its fastest time scale).
    #[arg(long, allow_hyphen_values = true)]
    dt: Option<f64>,
    /// The integrator, one of `integrators::registry()`.
    #[arg(long, default_value = "rk4-hermite", value_parser = integrator_names())]
    method: String,
    /// Relative tolerance of the adaptive method.
    #[arg(long, default_value_t = 1e-8, allow_hyphen_values = true)]
    rtol: f64,
    /// Absolute tolerance of the adaptive method.
    #[arg(long, default_value_t = 1e-10, allow_hyphen_values = true)]
    atol: f64,
    /// Output every K-th step (the first and last time always).
    #[arg(long, default_value_t = 1)]
    every: usize,
    /// Print the trajectory as CSV (`t,x0,x1,...`) on stdout.
    #[arg(long, conflicts_with = "json")]
    csv: bool,
    /// Print a JSON summary (final state, counts).
    #[arg(long)]
    json: bool,
    /// No progress bar (one is drawn on stderr only when it is a terminal).
    #[arg(long)]
    quiet: bool,
}

/// The `--method` values: the integrators' registry, with their descriptions for `--help`.
fn integrator_names() -> clap::builder::PossibleValuesParser {
    clap::builder::PossibleValuesParser::new(
        integrators::registry()
            .iter()
            .map(|e| clap::builder::PossibleValue::new(e.name).help(e.about)),
    )
}

/// Passes samples on to `inner` and moves the progress bar to `t / t_end`.
struct Progressed<'a, S> {
    inner: S,
    progress: &'a Progress,
    t_end: f64,
}

impl<S: SampleSink> SampleSink for Progressed<'_, S> {
    fn sample(&mut self, t: f64, x: &[f64], dx: &[f64]) -> Result<(), IntegratorError> {
        self.progress
            .set_position((t / self.t_end * PROGRESS_STEPS as f64) as u64);
        self.inner.sample(t, x, dx)
    }
}

/// Resolution of the simulation's progress bar.
const PROGRESS_STEPS: u64 = 1000;

/// A run that failed (blow-up, a step-size collapse, a fixed point that did not converge) exits
/// with 1; everything decided by the input alone (including a step too small for the horizon:
/// `TooManySteps`) with 2.
fn integrator_error(e: SimulationError) -> CliError {
    // Name the argument behind each error decided by the input.
    let arg = match &e {
        SimulationError::Integrator(i) => match i {
            IntegratorError::InvalidInterval { .. } => Some("--t-end"),
            IntegratorError::InvalidStep { .. } | IntegratorError::DelayShorterThanStep { .. } => {
                Some("--dt")
            }
            IntegratorError::TooManySteps { .. } => Some("--t-end and --dt"),
            IntegratorError::InvalidTolerance { .. } => Some("--rtol/--atol"),
            IntegratorError::InvalidOutput { .. } => Some("--every"),
            IntegratorError::UnknownIntegrator { .. } => Some("--method"),
            IntegratorError::TooManyBreakpoints { .. } => Some("--t-end"),
            _ => None,
        },
        SimulationError::NonFiniteForcing { .. } => Some("simulation.forcing_amplitude"),
        _ => None,
    };
    if let Some(arg) = arg {
        return CliError::input(format!("{arg}: {e}"));
    }
    match e {
        SimulationError::Integrator(
            IntegratorError::NonFiniteState { .. }
            | IntegratorError::StepSizeTooSmall { .. }
            | IntegratorError::IterationDidNotConverge { .. },
        ) => CliError::failure(e),
        _ => CliError::input(e),
    }
}

/// Runs `dde simulate`, writing to `out`. The samples are streamed (CSV rows written as they
/// are produced, or only the last one kept for the summary), so the memory is the integrator's
/// history, bounded by the delay, whatever `--t-end`.
pub(crate) fn run(args: &SimulateArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let problem = Problem::from_file(&args.file)?;
    if let ProblemKind::Nonlinear(nl) = &problem.kind {
        return run_nonlinear(args, &problem, nl, out);
    }
    let (system, dde) = match &problem.kind {
        ProblemKind::QuasiPolynomial(_) => {
            return Err(CliError::input(format!(
            "{}: [quasi_polynomial] has no state to simulate; give a [linear_system] or a [resonator]",
            problem.path.display()
        )))
        }
        ProblemKind::LinearSystem(sys) => (
            sys.clone(),
            LinearDde::new(sys, None).map_err(integrator_error)?,
        ),
        ProblemKind::Resonator(cs) => (
            cs.linear_system(),
            forced_coupled_system(cs, problem.simulation.forcing_amplitude)
                .map_err(integrator_error)?,
        ),
        ProblemKind::Nonlinear(_) => unreachable!("handled above"),
    };
    if args.every == 0 {
        return Err(CliError::input("--every must be at least 1"));
    }
    let dt = args.dt.unwrap_or_else(|| default_step(&system));
    let longest = system
        .delays()
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(k, _)| k);
    // The field a history over its budget is blamed on, besides --dt.
    let delay_field = match (&problem.kind, longest) {
        (ProblemKind::Resonator(_), _) => "resonator.branch and resonator.freq_hz".to_string(),
        (_, Some(k)) => format!("linear_system.delayed[{k}].tau"),
        _ => "linear_system".to_string(),
    };
    // --dt is RK4's step and the adaptive method's first and maximum step; without it the
    // adaptive method chooses its own.
    let options = IntegratorOptions {
        dt,
        rtol: args.rtol,
        atol: args.atol,
        first_step: args.dt,
        max_step: args.dt,
        output: Output::Every(args.every),
        ..IntegratorOptions::default()
    };
    let header: Vec<String> = (0..problem.dim()).map(|j| format!("x{j}")).collect();
    finish(args, &problem, &dde, &header, &options, out).map_err(|mut e| {
        if e.status == 2 && e.message.contains("the history for the delay") {
            e.message = format!(
                "{}: field `{delay_field}` with --dt: {}",
                problem.path.display(),
                e.message
            );
        }
        e
    })
}

/// Writes each sample as a CSV row `t,x0,x1,...` (the format of
/// `integrators::Trajectory::write_csv`) as it arrives; keeps the write error, if any, and
/// stops the integration with it.
struct CsvSink<'a> {
    out: &'a mut dyn Write,
    error: Option<io::Error>,
}

impl SampleSink for CsvSink<'_> {
    fn sample(&mut self, t: f64, x: &[f64], _dx: &[f64]) -> Result<(), IntegratorError> {
        let mut row = || -> io::Result<()> {
            write!(self.out, "{t}")?;
            for v in x {
                write!(self.out, ",{v:e}")?;
            }
            writeln!(self.out)
        };
        row().map_err(|e| {
            let reason = e.to_string();
            self.error = Some(e);
            IntegratorError::OutputStopped { reason }
        })
    }
}

/// Keeps the count of samples and the last one, for the summary.
struct SummarySink {
    samples: usize,
    t: f64,
    x: Vec<f64>,
}

impl SampleSink for SummarySink {
    fn sample(&mut self, t: f64, x: &[f64], _dx: &[f64]) -> Result<(), IntegratorError> {
        self.samples += 1;
        self.t = t;
        self.x.clear();
        self.x.extend_from_slice(x);
        Ok(())
    }
}

fn finish(
    args: &SimulateArgs,
    problem: &Problem,
    dde: &dyn DdeSystem,
    header_names: &[String],
    options: &IntegratorOptions,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    let history = History::constant(
        problem
            .simulation
            .history
            .clone()
            .unwrap_or_else(|| vec![0.0; problem.dim()]),
    );
    let start = std::time::Instant::now();
    if args.csv {
        let mut header = String::from("t");
        for name in header_names {
            header.push(',');
            header.push_str(name);
        }
        writeln!(out, "{header}").map_err(|e| CliError::output(&e))?;
        let progress = Progress::new(PROGRESS_STEPS, args.quiet, "simulate");
        let mut sink = Progressed {
            inner: CsvSink { out, error: None },
            progress: &progress,
            t_end: args.t_end,
        };
        let result = simulate_into(dde, &args.method, &history, args.t_end, options, &mut sink);
        progress.finish();
        if let Some(e) = sink.inner.error {
            return Err(CliError::output(&e));
        }
        result.map_err(integrator_error)?;
        return Ok(());
    }
    let progress = Progress::new(PROGRESS_STEPS, args.quiet, "simulate");
    let mut progressed = Progressed {
        inner: SummarySink {
            samples: 0,
            t: 0.0,
            x: Vec::new(),
        },
        progress: &progress,
        t_end: args.t_end,
    };
    let (counts, method) = simulate_into(
        dde,
        &args.method,
        &history,
        args.t_end,
        options,
        &mut progressed,
    )
    .map_err(integrator_error)?;
    progress.finish();
    let sink = progressed.inner;
    let wall = start.elapsed().as_secs_f64();
    let text = if args.json {
        json!({
            "file": problem.path.display().to_string(),
            "method": method,
            "t_end": sink.t,
            "final_state": sink.x,
            "samples": sink.samples,
            "counts": {
                "rhs_evaluations": counts.rhs_evaluations,
                "steps": counts.steps,
                "rejected_steps": counts.rejected_steps,
            },
            "wall_time_s": wall,
        })
        .to_string()
    } else {
        let state: Vec<String> = sink.x.iter().map(|v| format!("{v:.10e}")).collect();
        [
            format!("method      {method}"),
            format!("t           0 .. {}", fmt_num(sink.t)),
            format!("x(t_end)    [{}]", state.join(", ")),
            format!(
                "work        {} steps ({} rejected), {} right-hand sides, {} s",
                counts.steps,
                counts.rejected_steps,
                counts.rhs_evaluations,
                fmt_num(wall)
            ),
            "use --csv for the trajectory".to_string(),
        ]
        .join("\n")
    };
    writeln!(out, "{text}").map_err(|e| CliError::output(&e))
}

/// `dde simulate` of a `[nonlinear_system]`: the CSV header names its states; the default RK4
/// step is [`crate::nonlinear::NonlinearSystem::default_step`] at the initial history.
fn run_nonlinear(
    args: &SimulateArgs,
    problem: &Problem,
    nl: &crate::nonlinear::NonlinearProblem,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    if args.every == 0 {
        return Err(CliError::input("--every must be at least 1"));
    }
    let system = &nl.system;
    let x0 = nl
        .history
        .clone()
        .unwrap_or_else(|| vec![0.0; system.dim()]);
    let options = IntegratorOptions {
        dt: args.dt.unwrap_or_else(|| system.default_step(&x0)),
        rtol: args.rtol,
        atol: args.atol,
        first_step: args.dt,
        max_step: args.dt,
        output: Output::Every(args.every),
        ..IntegratorOptions::default()
    };
    finish(args, problem, system, system.states(), &options, out).map_err(|mut e| {
        if e.status == 2 && e.message.contains("the history for the delay") {
            e.message = format!(
                "{}: field `nonlinear_system.equations` (its longest delay) with --dt: {}",
                problem.path.display(),
                e.message
            );
        }
        e
    })
}
