//! The `dde` command line; its contract (subcommands, arguments, problem files, JSON fields)
//! is `docs/cli.md` in the repository.
//!
//! Every subcommand prints a readable table by default and one JSON object with `--json`.
//! Errors go to stderr; bad input exits with status 2, a failed computation with 1.
//!
//! Output goes through a writer ([`run_with`]): an output that cannot be written (a full disk,
//! a file-size limit) is reported as `error: writing output: ...` with status 1. A closed pipe
//! (`dde roots ... | head -1`) is not an error: the command stops quietly with status 0, as the
//! reader asked for no more.
//!
//! The subcommands, their arguments, the problem-file format and the JSON fields are described
//! in `docs/cli.md` of the repository; the JSON Schemas of the outputs are in `docs/schemas/`.

mod branch;
mod chart;
mod diagram;
mod equilibrium;
mod json;
mod margin;
mod merge;
mod orbits;
mod plot;
mod roots;
mod show;
mod simulate;
pub mod status;
mod study;
mod sweep;
mod tune;
mod values;

use std::ffi::OsString;
use std::io::{self, Write};
use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand};

pub use status::ExitStatus;

/// An error ending a command, with its exit status.
#[derive(Debug)]
pub struct CliError {
    /// What to print on stderr.
    pub message: String,
    /// The exit status: [`status::INPUT`] (2) for bad input, [`status::FAILURE`] (1) for a
    /// failed computation or output, 0 for a closed pipe.
    pub status: u8,
}

impl CliError {
    /// Bad input found by the command line itself (an argument, a combination of arguments):
    /// exit status 2. A library error goes through [`CliError::from_error`] instead.
    pub fn input(e: impl std::fmt::Display) -> Self {
        Self {
            message: e.to_string(),
            status: status::INPUT,
        }
    }

    /// A failure of the command line itself (a plot that cannot be drawn, a CSV that cannot
    /// be written): exit status 1. A library error goes through [`CliError::from_error`].
    pub fn failure(e: impl std::fmt::Display) -> Self {
        Self {
            message: e.to_string(),
            status: status::FAILURE,
        }
    }

    /// The output could not be written: status 1 with `writing output: ...`, except for a
    /// closed pipe, which ends the command quietly (empty message, status 0).
    pub fn output(e: &io::Error) -> Self {
        if e.kind() == io::ErrorKind::BrokenPipe {
            Self {
                message: String::new(),
                status: 0,
            }
        } else {
            Self {
                message: format!("writing output: {e}"),
                status: status::FAILURE,
            }
        }
    }
}

impl CliError {
    /// A library error, its message as it prints and its status from the one map
    /// ([`status::ExitStatus`]).
    pub fn from_error(e: &impl ExitStatus) -> Self {
        Self {
            message: e.to_string(),
            status: e.exit_status(),
        }
    }

    /// A library error about `context` (a file, an argument): `CONTEXT: MESSAGE`, its status
    /// from the one map ([`status::ExitStatus`]).
    pub fn in_context(context: impl std::fmt::Display, e: &impl ExitStatus) -> Self {
        Self {
            message: format!("{context}: {e}"),
            status: e.exit_status(),
        }
    }
}

/// `?` on any library error: its status from the one map ([`status::ExitStatus`]).
impl<E: ExitStatus> From<E> for CliError {
    fn from(e: E) -> Self {
        CliError::from_error(&e)
    }
}

/// Spectra, stability and simulation of delay differential equations and torsional delayed
/// resonators.
#[derive(Debug, Parser)]
#[command(name = "dde", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Gains and delay of a delayed resonator tuned at one frequency.
    #[command(after_help = "Examples:
  dde tune --variant extended --freq-hz 80 --branch 2 --json
  dde tune --variant classical --wbar 1.0 --param k_a=300")]
    Tune(tune::TuneArgs),
    /// Validate a problem file and print what it describes.
    #[command(after_help = "Examples:
  dde show docs/examples/resonator.toml
  dde show docs/examples/neutral.toml --json")]
    Show(show::ShowArgs),
    /// Every characteristic root in a region, certified by the argument principle.
    #[command(after_help = "Examples:
  dde roots docs/examples/resonator.toml --region -200,20,0,3000 --method qpmr
  dde roots docs/examples/retarded_scalar.toml --region -1,0,0,2 --method newton --guess -0.3,1.3")]
    Roots(roots::RootsArgs),
    /// The certified spectral abscissa (rightmost root) and stability.
    #[command(after_help = "Examples:
  dde abscissa docs/examples/resonator.toml
  dde abscissa docs/examples/resonator.toml --method qpmr --json")]
    Abscissa(roots::AbscissaArgs),
    /// Integrate a linear system or a forced resonator (CSV with --csv).
    #[command(after_help = "Examples:
  dde simulate docs/examples/resonator.toml --t-end 2 --csv > th.csv
  dde simulate docs/examples/resonator.toml --t-end 2 --method method-of-steps --rtol 1e-10")]
    Simulate(simulate::SimulateArgs),
    /// The certified spectral abscissa along a parameter of a problem file (or over the
    /// resonator's tuned frequency), the stable intervals with refined ends, and the crossings.
    #[command(after_help = "Examples:
  dde sweep docs/examples/hayes.toml --vary b=-2,0.5,26 --json
  dde sweep --variant classical --wbar 0.3,3,541 --json
  dde sweep --variant extended --alpha 0.5 --wbar 0.5,2,61")]
    Sweep(sweep::SweepArgs),
    /// A stability chart in two parameters of a problem file: certified abscissa on a grid and
    /// the boundary curves traced by continuation.
    #[command(after_help = "Examples:
  dde chart docs/examples/hayes.toml --x a=-2,0.9,12 --y b=-3,1.5,12 --json
  dde chart docs/examples/delayed_feedback.toml --x tau=0.1,20,16 --y k=0.01,1,16")]
    Chart(chart::ChartArgs),
    /// The stability margin of a parameter: the largest interval around its value in the file
    /// on which the problem stays stable, ends refined and confirmed, with their crossings.
    #[command(after_help = "Examples:
  dde margin docs/examples/hayes.toml --vary b=-3,3 --json
  dde margin docs/examples/delayed_feedback.toml --vary tau=0,20")]
    Margin(margin::MarginArgs),
    /// Join the parts of a sharded sweep or chart into the unsharded run's JSON.
    #[command(
        after_help = "Example (a study in 4 parts, e.g. the tasks of a SLURM job array):
  dde chart FILE --x a=-2,1,100 --y b=-3,1,100 --shard K/4 > part-K.json   (K = 1..4)
  dde merge part-1.json part-2.json part-3.json part-4.json > chart.json"
    )]
    Merge(merge::MergeArgs),
    /// The equilibrium of a nonlinear system by Newton's method.
    #[command(after_help = "Examples:
  dde equilibrium docs/examples/mackey_glass.toml --json
  dde equilibrium docs/examples/neuron.toml")]
    Equilibrium(equilibrium::EquilibriumArgs),
    /// The branch of equilibria of a nonlinear system in one parameter: certified stability
    /// of every point, Hopf points (omega, first Lyapunov coefficient) and folds.
    #[command(after_help = "Examples:
  dde continue docs/examples/neuron.toml --vary a21=0.5,1.2 --json
  dde continue docs/examples/wright.toml --vary alpha=1,2.5 --plot wright.png")]
    Continue(branch::ContinueArgs),
    /// Periodic orbits born at the first Hopf point of a nonlinear system: collocation,
    /// Floquet multipliers, stability, folds of cycles and period doublings.
    #[command(after_help = "Examples:
  dde orbits docs/examples/wright.toml --vary alpha=1,2.5 --at 2 --json
  dde orbits docs/examples/mackey_glass.toml --vary tau=0.3,1.6 --plot mg.png")]
    Orbits(orbits::OrbitsArgs),
    /// Print a shell completion script on stdout.
    #[command(after_help = "Examples:
  dde completions bash > ~/.local/share/bash-completion/completions/dde
  dde completions zsh > ~/.zfunc/_dde")]
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
}

/// Runs the command line with the process arguments, stdout and stderr.
pub fn main() -> ExitCode {
    let stdout = io::stdout();
    let mut out = io::BufWriter::new(stdout.lock());
    let stderr = io::stderr();
    let mut err = stderr.lock();
    let status = run_with(std::env::args_os(), &mut out, &mut err);
    ExitCode::from(status)
}

/// Runs the command line in process: `args` as the process arguments (the first is the program
/// name), the output written to `out` (and flushed), messages to `err`. Returns the exit status:
/// 0 on success (and on a closed output pipe), 1 for a failed computation or an output that
/// cannot be written, 2 for bad input (arguments or problem file).
pub fn run_with<I, T>(args: I, out: &mut dyn Write, err: &mut dyn Write) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            let text = e.render().to_string();
            return if e.use_stderr() {
                let _ = write!(err, "{text}");
                status::INPUT
            } else {
                match write!(out, "{text}").and_then(|()| out.flush()) {
                    Ok(()) => 0,
                    Err(e) => report(&CliError::output(&e), err),
                }
            };
        }
    };
    let result = match cli.command {
        Command::Tune(args) => tune::run(&args),
        Command::Show(args) => show::run(&args),
        Command::Roots(args) => {
            roots::run_roots(&args).map_err(|e| name_culprit(e, &args.file, &args.method))
        }
        Command::Abscissa(args) => {
            roots::run_abscissa(&args).map_err(|e| name_culprit(e, &args.file, &args.method))
        }
        Command::Simulate(args) => simulate::run(&args, out).map(|()| String::new()),
        Command::Sweep(args) => sweep::run(&args),
        Command::Chart(args) => chart::run(&args),
        Command::Merge(args) => merge::run(&args),
        Command::Margin(args) => margin::run(&args),
        Command::Equilibrium(args) => equilibrium::run(&args),
        Command::Continue(args) => branch::run(&args),
        Command::Orbits(args) => orbits::run(&args),
        Command::Completions { shell } => completions(shell, out),
    };
    let written = result.and_then(|text| {
        if !text.is_empty() {
            writeln!(out, "{text}").map_err(|e| CliError::output(&e))?;
        }
        out.flush().map_err(|e| CliError::output(&e))
    });
    match written {
        Ok(()) => 0,
        Err(e) => report(&e, err),
    }
}

/// Writes the completion script of `shell`. It is generated in memory first because
/// `clap_complete` panics on a failed write (a closed pipe).
fn completions(shell: clap_complete::Shell, out: &mut dyn Write) -> Result<String, CliError> {
    let mut script = Vec::new();
    clap_complete::generate(shell, &mut Cli::command(), "dde", &mut script);
    out.write_all(&script).map_err(|e| CliError::output(&e))?;
    Ok(String::new())
}

/// Bad input from the root finders names what it is about: `--region` for a region, `--method`
/// (with the problem file) for a method that does not apply or is unknown, else the file.
fn name_culprit(mut e: CliError, file: &std::path::Path, method: &str) -> CliError {
    let file = file.display().to_string();
    if e.status != status::INPUT || e.message.starts_with(&file) || e.message.starts_with("--") {
        return e;
    }
    let m = &e.message;
    e.message = if m.contains("region") || m.contains("QPmR grid") {
        format!("--region: {m}")
    } else if m.contains("does not apply") || m.contains("unknown method") {
        format!("{file}: --method {method}: {m}")
    } else {
        format!("{file}: {m}")
    };
    e
}

/// Prints `error: ...` (unless the message is empty: a closed pipe) and returns the status.
fn report(e: &CliError, err: &mut dyn Write) -> u8 {
    if !e.message.is_empty() {
        let _ = writeln!(err, "error: {}", e.message);
    }
    e.status
}

/// Formats a number for tables: 6 significant digits, scientific when very large or small.
pub(crate) fn fmt_num(x: f64) -> String {
    if x == 0.0 || (1e-3..1e6).contains(&x.abs()) {
        let s = format!("{x:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{x:.6e}")
    }
}
