//! `dde simulate`: integrate a linear system or a forced resonator from a problem file.

use std::io::{self, Write};
use std::path::PathBuf;

use clap::Args;
use integrators::{DdeSystem, History, IntegratorError, IntegratorOptions, Output, SampleSink};
use serde_json::json;

use super::study::Progress;
use super::{fmt_num, json, values, CliError};
use crate::problem::{Problem, ProblemKind};
use crate::simulation::{
    default_step, default_step_sparse, forced_coupled_system, simulate_into, sparse_linear_dde,
    LinearDde, SimulationError,
};

/// Arguments of `dde simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The problem file (TOML): a linear_system or a resonator.
    file: PathBuf,
    /// End time (s); the simulation starts at t = 0.
    #[arg(long, allow_hyphen_values = true)]
    t_end: f64,
    /// RK4's fixed step (s). Default: the largest step <= min(1e-3, tau_min/20, 0.05/rho(A0))
    /// that divides the smallest delay, rho(A0) the spectral radius of the undelayed matrix
    /// (its fastest time scale).
    #[arg(long, allow_hyphen_values = true, value_name = "H")]
    step: Option<f64>,
    /// The adaptive methods' maximum step (s). Default: none (a step never exceeds the smallest
    /// delay).
    #[arg(long, allow_hyphen_values = true, value_name = "H")]
    max_step: Option<f64>,
    /// The adaptive methods' first trial step (s). Default: Hairer-Norsett-Wanner's heuristic.
    #[arg(long, allow_hyphen_values = true, value_name = "H")]
    first_step: Option<f64>,
    /// One step for every method: RK4's step, and the adaptive methods' first and maximum step
    /// (the same as `--step H --first-step H --max-step H`).
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "H",
        conflicts_with_all = ["step", "max_step", "first_step"]
    )]
    dt: Option<f64>,
    /// The integrator.
    #[arg(long, default_value = "rk4-hermite", value_parser = values::integrator())]
    method: String,
    /// Relative tolerance of the adaptive methods.
    #[arg(long, default_value = "1e-8", allow_hyphen_values = true)]
    rtol: f64,
    /// Absolute tolerance of the adaptive methods.
    #[arg(long, default_value = "1e-10", allow_hyphen_values = true)]
    atol: f64,
    /// Output every K-th step (the first and last time always).
    #[arg(long, default_value_t = 1)]
    every: usize,
    /// Print the trajectory as CSV on stdout: `t` and one column per state (`th_a, dth_a, th_1,
    /// dth_1` for a resonator, `x0, x1, ...` for a linear system).
    #[arg(long, conflicts_with = "json")]
    csv: bool,
    /// Print a JSON summary (final state, counts).
    #[arg(long)]
    json: bool,
    /// Only these states in the output (the CSV's columns, the summary's final state): names
    /// as in the CSV header (`x0,x17` for a linear system, `th_1,dth_1` for a resonator),
    /// comma-separated, in the order given. Default: every state.
    #[arg(long, value_delimiter = ',', value_name = "NAME,...")]
    states: Vec<String>,
    /// No progress bar (one is drawn on stderr only when it is a terminal).
    #[arg(long)]
    quiet: bool,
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

/// A simulation error naming the argument behind it where one is (`--t-end`, the step flag,
/// `--rtol/--atol`, ...); its status from the one map ([`super::status`]): a run that failed
/// (blow-up, a step-size collapse, a fixed point that did not converge) 1, everything decided
/// by the input alone (including a step too small for the horizon: `TooManySteps`) 2.
fn integrator_error(e: SimulationError, step_flag: &str) -> CliError {
    // Name the argument behind each error decided by the input.
    let arg = match &e {
        SimulationError::Integrator(i) => match i {
            IntegratorError::InvalidInterval { .. } => Some("--t-end"),
            IntegratorError::InvalidStep { .. } | IntegratorError::DelayShorterThanStep { .. } => {
                Some(step_flag)
            }
            IntegratorError::TooManySteps { .. } => {
                return CliError::in_context(format!("--t-end and {step_flag}"), &e)
            }
            IntegratorError::InvalidTolerance { .. } => Some("--rtol/--atol"),
            IntegratorError::InvalidOutput { .. } => Some("--every"),
            IntegratorError::UnknownIntegrator { .. } => Some("--method"),
            IntegratorError::TooManyBreakpoints { .. } => Some("--t-end"),
            _ => None,
        },
        SimulationError::NonFiniteForcing { .. } => Some("simulation.forcing_amplitude"),
        _ => None,
    };
    match arg {
        Some(arg) => CliError::in_context(arg, &e),
        None => CliError::from(e),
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
    let mut dense: Option<(spectral::LinearDelaySystem, LinearDde)> = None;
    let mut sparse: Option<(
        &spectral::sparse::SparseDelaySystem,
        integrators::SparseLinearDde,
    )> = None;
    match &problem.kind {
        ProblemKind::QuasiPolynomial(_) => {
            return Err(CliError::input(format!(
            "{}: [quasi_polynomial] has no state to simulate; give a [linear_system] or a [resonator]",
            problem.path.display()
        )))
        }
        ProblemKind::LinearSystem(sys) => {
            dense = Some((
                sys.clone(),
                LinearDde::new(sys, None).map_err(|e| integrator_error(e, "--step"))?,
            ))
        }
        // Compressed rows, O(nnz) per evaluation: no n x n matrix at any size.
        ProblemKind::SparseSystem(sys) => {
            sparse = Some((
                sys,
                sparse_linear_dde(sys).map_err(|e| integrator_error(e, "--step"))?,
            ))
        }
        ProblemKind::Resonator(cs) => {
            dense = Some((
                cs.linear_system(),
                forced_coupled_system(cs, problem.simulation.forcing_amplitude)
                    .map_err(|e| integrator_error(e, "--step"))?,
            ))
        }
        ProblemKind::Nonlinear(_) => unreachable!("handled above"),
    }
    let (dde, delays): (&dyn DdeSystem, Vec<f64>) = match (&dense, &sparse) {
        (Some((system, dde)), _) => (dde as &dyn DdeSystem, system.delays()),
        (None, Some((system, dde))) => (dde as &dyn DdeSystem, system.delays()),
        (None, None) => unreachable!("one of the two was built"),
    };
    let fixed_step = args.method == "rk4-hermite";
    let misplaced = if fixed_step {
        [
            ("--max-step", args.max_step),
            ("--first-step", args.first_step),
        ]
        .into_iter()
        .find(|(_, v)| v.is_some())
    } else {
        Some(("--step", args.step)).filter(|(_, v)| v.is_some())
    };
    if let Some((flag, _)) = misplaced {
        return Err(CliError::input(format!(
            "{flag} does not apply to --method {} ({})",
            args.method,
            if fixed_step {
                "a fixed-step method: give --step"
            } else {
                "an adaptive method: give --max-step or --first-step"
            }
        )));
    }
    let step_flag = match (args.dt, fixed_step) {
        (Some(_), _) => "--dt",
        (None, true) => "--step",
        (None, false) => "--max-step/--first-step",
    };
    if args.every == 0 {
        return Err(CliError::input("--every must be at least 1"));
    }
    let dt = args
        .step
        .or(args.dt)
        .unwrap_or_else(|| match (&dense, &sparse) {
            (Some((system, _)), _) => default_step(system),
            (None, Some((system, dde))) => default_step_sparse(system, dde),
            (None, None) => unreachable!("one of the two was built"),
        });
    let longest = delays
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
    let options = IntegratorOptions {
        dt,
        rtol: args.rtol,
        atol: args.atol,
        first_step: args.first_step.or(args.dt),
        max_step: args.max_step.or(args.dt),
        output: Output::Every(args.every),
        ..IntegratorOptions::default()
    };
    let header = state_names(&problem);
    finish(args, &problem, dde, &header, &options, step_flag, out).map_err(|mut e| {
        if e.status == super::status::INPUT && e.message.contains("the history for the delay") {
            e.message = format!(
                "{}: field `{delay_field}` with {step_flag}: {}",
                problem.path.display(),
                e.message
            );
        }
        e
    })
}

/// The names of the state's components: the resonator's `th_a, dth_a, th_1, dth_1`, else
/// `x0, x1, ...`.
fn state_names(problem: &Problem) -> Vec<String> {
    match &problem.kind {
        ProblemKind::Resonator(_) => crate::coupled::STATE_NAMES
            .iter()
            .map(|n| (*n).to_string())
            .collect(),
        _ => (0..problem.dim()).map(|j| format!("x{j}")).collect(),
    }
}

/// Writes each sample as a CSV row `t,x0,x1,...` (the format of
/// `integrators::Trajectory::write_csv`) as it arrives; keeps the write error, if any, and
/// stops the integration with it.
struct CsvSink<'a> {
    out: &'a mut dyn Write,
    error: Option<io::Error>,
    /// The states written (`--states`), in order.
    select: &'a [usize],
}

impl SampleSink for CsvSink<'_> {
    fn sample(&mut self, t: f64, x: &[f64], _dx: &[f64]) -> Result<(), IntegratorError> {
        let mut row = || -> io::Result<()> {
            write!(self.out, "{t}")?;
            for &i in self.select {
                write!(self.out, ",{:e}", x[i])?;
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

/// Keeps the count of samples and the last one (its selected states), for the summary.
struct SummarySink<'a> {
    samples: usize,
    t: f64,
    x: Vec<f64>,
    select: &'a [usize],
}

impl SampleSink for SummarySink<'_> {
    fn sample(&mut self, t: f64, x: &[f64], _dx: &[f64]) -> Result<(), IntegratorError> {
        self.samples += 1;
        self.t = t;
        self.x.clear();
        self.x.extend(self.select.iter().map(|&i| x[i]));
        Ok(())
    }
}

/// The indices of `--states` among `names` (every state without the option).
fn selection(states: &[String], names: &[String]) -> Result<Vec<usize>, CliError> {
    if states.is_empty() {
        return Ok((0..names.len()).collect());
    }
    states
        .iter()
        .map(|s| {
            let s = s.trim();
            names.iter().position(|n| n == s).ok_or_else(|| {
                let known = if names.len() > 8 {
                    format!("{} .. {}", names[0], names[names.len() - 1])
                } else {
                    names.join(", ")
                };
                CliError::input(format!(
                    "--states: unknown state `{s}` (the states: {known})"
                ))
            })
        })
        .collect()
}

fn finish(
    args: &SimulateArgs,
    problem: &Problem,
    dde: &dyn DdeSystem,
    header_names: &[String],
    options: &IntegratorOptions,
    step_flag: &str,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    let history = History::constant(
        problem
            .simulation
            .history
            .clone()
            .unwrap_or_else(|| vec![0.0; problem.dim()]),
    );
    let select = selection(&args.states, header_names)?;
    let selected_names: Vec<String> = select.iter().map(|&i| header_names[i].clone()).collect();
    let start = std::time::Instant::now();
    if args.csv {
        let mut header = String::from("t");
        for name in &selected_names {
            header.push(',');
            header.push_str(name);
        }
        writeln!(out, "{header}").map_err(|e| CliError::output(&e))?;
        let progress = Progress::new(PROGRESS_STEPS, args.quiet, "simulate");
        let mut sink = Progressed {
            inner: CsvSink {
                out,
                error: None,
                select: &select,
            },
            progress: &progress,
            t_end: args.t_end,
        };
        let result = simulate_into(dde, &args.method, &history, args.t_end, options, &mut sink);
        progress.finish();
        if let Some(e) = sink.inner.error {
            return Err(CliError::output(&e));
        }
        result.map_err(|e| integrator_error(e, step_flag))?;
        return Ok(());
    }
    let progress = Progress::new(PROGRESS_STEPS, args.quiet, "simulate");
    let mut progressed = Progressed {
        inner: SummarySink {
            samples: 0,
            t: 0.0,
            x: Vec::new(),
            select: &select,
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
    .map_err(|e| integrator_error(e, step_flag))?;
    progress.finish();
    let sink = progressed.inner;
    let wall = start.elapsed().as_secs_f64();
    let text = if args.json {
        let v = json!({
            "file": problem.path.display().to_string(),
            "method": method,
            "t_end": sink.t,
            "states": selected_names,
            "final_state": sink.x,
            "samples": sink.samples,
            "stats": json::stats(wall, json!({
                "evaluations": counts.rhs_evaluations,
                "steps": counts.steps,
                "rejected_steps": counts.rejected_steps,
            })),
        });
        json::document("simulate", json::SIMULATE_UNITS, v).to_string()
    } else {
        let state: Vec<String> = sink.x.iter().map(|v| format!("{v:.10e}")).collect();
        [
            format!("method      {method}"),
            format!("t           0 .. {}", fmt_num(sink.t)),
            format!("states      [{}]", selected_names.join(", ")),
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
        dt: args
            .step
            .or(args.dt)
            .unwrap_or_else(|| system.default_step(&x0)),
        rtol: args.rtol,
        atol: args.atol,
        first_step: args.first_step.or(args.dt),
        max_step: args.max_step.or(args.dt),
        output: Output::Every(args.every),
        ..IntegratorOptions::default()
    };
    let step_flag = if args.dt.is_some() { "--dt" } else { "--step" };
    finish(
        args,
        problem,
        system,
        system.states(),
        &options,
        step_flag,
        out,
    )
    .map_err(|mut e| {
        if e.status == super::status::INPUT && e.message.contains("the history for the delay") {
            e.message = format!(
                "{}: field `nonlinear_system.equations` (its longest delay) with --dt: {}",
                problem.path.display(),
                e.message
            );
        }
        e
    })
}
