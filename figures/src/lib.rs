//! The figures of the paper and of the crate, each computed through the root library and drawn
//! with plotters as SVG and PNG, with a CSV of the numbers drawn.
//!
//! [`registry`] lists every figure by name; `figures` (the binary) draws all or some of them.
#![warn(missing_docs)]

pub mod figs;
pub mod plot;

use thiserror::Error;

pub use plot::Figure;

/// Why a figure could not be made.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum FigureError {
    /// A file could not be written.
    #[error("{0}: {1}")]
    Io(String, std::io::Error),
    /// Plotters failed.
    #[error("drawing failed: {0}")]
    Render(String),
    /// The computation behind a figure failed.
    #[error("{figure}: {message}")]
    Compute {
        /// The figure.
        figure: String,
        /// What failed.
        message: String,
    },
    /// A figure name that the registry does not hold.
    #[error("unknown figure `{0}`; known figures: {1}")]
    UnknownFigure(String, String),
}

/// A figure the binary can make.
pub struct Entry {
    /// Its name, also the output file stem.
    pub name: &'static str,
    /// One line on what it shows.
    pub about: &'static str,
    /// Computes it.
    pub build: fn() -> Result<Figure, FigureError>,
}

/// Every figure, in drawing order.
pub fn registry() -> Vec<Entry> {
    vec![Entry {
        name: "tuning",
        about: "tuning laws against wbar: classical g, tau (branches 1-3); extended g_p, g_v, tau (alpha = 1)",
        build: figs::tuning::build,
    },
    Entry {
        name: "work_precision",
        about: "error at t = 2 against wall time (log-log) on the JiTCDDE problem: every integrator, timed live, beside JiTCDDE's measured curve",
        build: figs::work_precision::build,
    }]
}

/// The entries named in `only` (all when `None`), in registry order.
///
/// # Errors
/// A name that is not in the registry.
pub fn select(only: Option<&[String]>) -> Result<Vec<Entry>, FigureError> {
    let all = registry();
    let Some(names) = only else {
        return Ok(all);
    };
    let known: Vec<&str> = all.iter().map(|e| e.name).collect();
    for n in names {
        if !known.contains(&n.as_str()) {
            return Err(FigureError::UnknownFigure(n.clone(), known.join(", ")));
        }
    }
    Ok(all
        .into_iter()
        .filter(|e| names.iter().any(|n| n == e.name))
        .collect())
}
