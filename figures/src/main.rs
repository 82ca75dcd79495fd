//! `figures`: regenerates every figure (or those given with `--only`) into `--out`.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use figures::{plot, select, FigureError};

/// Regenerate the paper's figures and the crate's own, as SVG, PNG and CSV.
#[derive(Debug, Parser)]
#[command(name = "figures", version, about)]
struct Args {
    /// Output folder (default: figures/out in the workspace).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Comma-separated figure names (default: all).
    #[arg(long, value_delimiter = ',')]
    only: Option<Vec<String>>,
    /// List the figures and exit.
    #[arg(long)]
    list: bool,
}

fn main() -> ExitCode {
    let args = Args::parse();
    if args.list {
        for e in figures::registry() {
            println!("{:<12} {}", e.name, e.about);
        }
        return ExitCode::SUCCESS;
    }
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("out"));
    match run(&out, args.only.as_deref()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e @ FigureError::UnknownFigure(..)) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

fn run(out: &std::path::Path, only: Option<&[String]>) -> Result<(), FigureError> {
    let entries = select(only)?;
    plot::register_font()?;
    let start = Instant::now();
    for e in entries {
        let t = Instant::now();
        let fig = (e.build)()?;
        fig.write(out)?;
        println!(
            "{:<16} {:>8.3} s  {}",
            e.name,
            t.elapsed().as_secs_f64(),
            out.join(format!("{}.png", e.name)).display()
        );
    }
    println!("{:<16} {:>8.3} s", "all figures", start.elapsed().as_secs_f64());
    Ok(())
}
