//! `figures`: regenerates every figure (or those given with `--only`) into `--out`, by default
//! `./figures-out` in the current directory.
//!
//! `--update-docs`, run from the repository root, also refreshes the PNGs of the paper's figures
//! shown by the README (`docs/figures/fig3.png` ... `fig8.png`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use figures::{plot, select, FigureError};

/// Regenerate the paper's figures and the crate's own, as SVG, PNG and CSV.
#[derive(Debug, Parser)]
#[command(name = "figures", version, about)]
struct Args {
    /// Output folder.
    #[arg(long, default_value = "figures-out")]
    out: PathBuf,
    /// Comma-separated figure names (default: all).
    #[arg(long, value_delimiter = ',')]
    only: Option<Vec<String>>,
    /// List the figures and exit.
    #[arg(long)]
    list: bool,
    /// Also copy the paper's figures (fig3 ... fig8) into docs/figures/ for the README; run
    /// from the repository root.
    #[arg(long)]
    update_docs: bool,
}

/// Progress and listings on stdout; a closed or full stdout does not stop (or panic) the run:
/// the files are its product, and their failures are reported.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

fn main() -> ExitCode {
    let args = Args::parse();
    if args.list {
        for e in figures::registry() {
            say!("{:<16} {}", e.name, e.about);
        }
        return ExitCode::SUCCESS;
    }
    let docs = Path::new("docs").join("figures");
    if args.update_docs && !docs.is_dir() {
        eprintln!(
            "error: --update-docs: no folder {} here; run from the repository root",
            docs.display()
        );
        return ExitCode::from(2);
    }
    let readme_copies = args.update_docs.then_some(docs);
    let entries = match select(args.only.as_deref()) {
        Ok(e) => e,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    if readme_copies.is_some() {
        let drawn: Vec<&str> = entries.iter().map(|e| e.name).collect();
        if let Some(missing) = PAPER_FIGURES.iter().find(|f| !drawn.contains(f)) {
            eprintln!(
                "error: --update-docs needs {missing} drawn too (leave out --only, or list it)"
            );
            return ExitCode::from(2);
        }
    }
    match run(&args.out, &entries, readme_copies.as_deref()) {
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

/// The paper's figures, whose PNGs the README shows.
const PAPER_FIGURES: [&str; 6] = ["fig3", "fig4", "fig5", "fig6", "fig7", "fig8"];

fn run(
    out: &Path,
    entries: &[figures::Entry],
    readme_copies: Option<&Path>,
) -> Result<(), FigureError> {
    plot::register_font()?;
    let start = Instant::now();
    for e in entries {
        let t = Instant::now();
        let fig = (e.build)()?;
        fig.write(out)?;
        say!(
            "{:<16} {:>8.3} s  {}",
            e.name,
            t.elapsed().as_secs_f64(),
            out.join(format!("{}.png", e.name)).display()
        );
    }
    say!(
        "{:<16} {:>8.3} s",
        "all figures",
        start.elapsed().as_secs_f64()
    );
    if let Some(dir) = readme_copies {
        std::fs::create_dir_all(dir).map_err(|e| FigureError::Io(dir.display().to_string(), e))?;
        for name in PAPER_FIGURES {
            let from = out.join(format!("{name}.png"));
            let to = dir.join(format!("{name}.png"));
            plot::write_atomically(&to, |tmp| {
                std::fs::copy(&from, tmp)
                    .map(|_| ())
                    .map_err(|e| FigureError::Io(String::new(), e))
            })?;
        }
        say!(
            "README copies of {} in {}",
            PAPER_FIGURES.join(", "),
            dir.display()
        );
    }
    Ok(())
}
