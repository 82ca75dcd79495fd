//! The `dde` command line (contract: `../shared/design.md` §4).
//!
//! Every subcommand prints a readable table by default and one JSON object with `--json`.
//! Errors go to stderr; bad input exits with status 2, a failed computation with 1.

mod roots;
mod show;
mod simulate;
mod sweep;
mod tune;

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
}

/// Runs the command line with the process arguments.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    let result = match cli.command {
        Command::Tune(args) => tune::run(&args),
        Command::Show(args) => show::run(&args),
        Command::Roots(args) => roots::run_roots(&args),
        Command::Abscissa(args) => roots::run_abscissa(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Sweep(args) => sweep::run(&args),
    };
    match result {
        Ok(output) => {
            println!("{output}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {}", e.message);
            ExitCode::from(e.status)
        }
    }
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
