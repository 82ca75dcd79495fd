//! `dde simulate`: integrate a linear system or a forced resonator from a problem file.

use std::path::PathBuf;

use clap::Args;
use integrators::{History, IntegratorError, IntegratorOptions, Output};
use serde_json::json;

use super::{fmt_num, CliError};
use crate::problem::{Problem, ProblemKind};
use crate::simulation::{
    default_step, forced_coupled_system, simulate, LinearDde, SimulationError,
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
    /// rk4-hermite, method-of-steps (Dormand-Prince 5(4)) or method-of-steps-dop853.
    #[arg(long, default_value = "rk4-hermite")]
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
}

/// A run that failed (blow-up, a step-size collapse, a fixed point that did not converge) exits
/// with 1; everything decided by the input alone (including a step too small for the horizon:
/// `TooManySteps`) with 2.
fn integrator_error(e: SimulationError) -> CliError {
    match e {
        SimulationError::Integrator(
            IntegratorError::NonFiniteState { .. }
            | IntegratorError::StepSizeTooSmall { .. }
            | IntegratorError::IterationDidNotConverge { .. },
        ) => CliError::failure(e),
        _ => CliError::input(e),
    }
}

pub(crate) fn run(args: &SimulateArgs) -> Result<String, CliError> {
    let problem = Problem::from_file(&args.file)?;
    let (system, dde) = match &problem.kind {
        ProblemKind::QuasiPolynomial(_) => {
            return Err(CliError::input(format!(
            "{}: a quasi_polynomial has no state to simulate; give a linear_system or a resonator",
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
    };
    if args.every == 0 {
        return Err(CliError::input("--every must be at least 1"));
    }
    let dt = args.dt.unwrap_or_else(|| default_step(&system));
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
    finish(args, &problem, &dde, &options)
}

fn finish(
    args: &SimulateArgs,
    problem: &Problem,
    dde: &LinearDde,
    options: &IntegratorOptions,
) -> Result<String, CliError> {
    let history = History::constant(
        problem
            .simulation
            .history
            .clone()
            .unwrap_or_else(|| vec![0.0; problem.dim()]),
    );
    let start = std::time::Instant::now();
    let traj =
        simulate(dde, &args.method, &history, args.t_end, options).map_err(integrator_error)?;
    let wall = start.elapsed().as_secs_f64();
    if args.csv {
        return Ok(traj.to_csv_string().trim_end().to_string());
    }
    let counts = traj.counts();
    if args.json {
        return Ok(json!({
            "file": problem.path.display().to_string(),
            "method": traj.method(),
            "t_end": traj.end(),
            "final_state": traj.final_state(),
            "samples": traj.len(),
            "counts": {
                "rhs_evaluations": counts.rhs_evaluations,
                "steps": counts.steps,
                "rejected_steps": counts.rejected_steps,
            },
            "wall_time_s": wall,
        })
        .to_string());
    }
    let state: Vec<String> = traj
        .final_state()
        .iter()
        .map(|v| format!("{v:.10e}"))
        .collect();
    Ok([
        format!("method      {}", traj.method()),
        format!("t           0 .. {}", fmt_num(traj.end())),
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
    .join("\n"))
}
