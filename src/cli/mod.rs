//! The `dde` command line (the contract of the design document, §4).
//!
//! Every subcommand prints a readable table by default and one JSON object with `--json`.
//! Errors go to stderr; bad input exits with status 2, a failed computation with 1.
//!
//! Output goes through a writer ([`run_with`]): an output that cannot be written (a full disk,
//! a file-size limit) is reported as `error: writing output: ...` with status 1. A closed pipe
//! (`dde roots ... | head -1`) is not an error: the command stops quietly with status 0, as the
//! reader asked for no more.

mod chart;
mod equilibrium;
mod merge;
mod plot;
mod roots;
mod show;
mod simulate;
mod study;
mod sweep;
mod tune;

use std::ffi::OsString;
use std::io::{self, Write};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// An error ending a command, with its exit status.
#[derive(Debug)]
pub struct CliError {
    /// What to print on stderr.
    pub message: String,
    /// The exit status (2 for bad input).
    pub status: u8,
}

impl CliError {
    /// Bad input: exit status 2.
    pub fn input(e: impl std::fmt::Display) -> Self {
        Self {
            message: e.to_string(),
            status: 2,
        }
    }

    /// A computation that failed: exit status 1.
    pub fn failure(e: impl std::fmt::Display) -> Self {
        Self {
            message: e.to_string(),
            status: 1,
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
                status: 1,
            }
        }
    }
}

impl From<crate::ProblemError> for CliError {
    fn from(e: crate::ProblemError) -> Self {
        CliError::input(e)
    }
}

impl From<crate::ModelError> for CliError {
    fn from(e: crate::ModelError) -> Self {
        CliError::input(e)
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
    Tune(tune::TuneArgs),
    /// Validate a problem file and print what it describes.
    Show(show::ShowArgs),
    /// Every characteristic root in a region, certified by the argument principle.
    Roots(roots::RootsArgs),
    /// The certified spectral abscissa (rightmost root) and stability.
    Abscissa(roots::AbscissaArgs),
    /// Integrate a linear system or a forced resonator (CSV with --csv).
    Simulate(simulate::SimulateArgs),
    /// The certified spectral abscissa over a range of tuned frequencies, and the stable
    /// intervals with refined ends.
    Sweep(sweep::SweepArgs),
    /// A stability chart in two parameters of a problem file: certified abscissa on a grid and
    /// the boundary curves traced by continuation.
    Chart(chart::ChartArgs),
    /// Join the parts of a sharded sweep or chart into the unsharded run's JSON.
    Merge(merge::MergeArgs),
    /// The equilibrium of a nonlinear system by Newton's method.
    Equilibrium(equilibrium::EquilibriumArgs),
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
                2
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
        Command::Equilibrium(args) => equilibrium::run(&args),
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

/// Bad input from the root finders names what it is about: `--region` for a region, `--method`
/// (with the problem file) for a method that does not apply or is unknown, else the file.
fn name_culprit(mut e: CliError, file: &std::path::Path, method: &str) -> CliError {
    let file = file.display().to_string();
    if e.status != 2 || e.message.starts_with(&file) || e.message.starts_with("--") {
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
