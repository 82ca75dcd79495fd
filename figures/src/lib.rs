//! The figures of the paper and of the crate, each computed through the root library and drawn
//! with plotters as SVG and PNG, with a CSV of the numbers drawn.
//!
//! [`registry`] lists every figure by name; `figures` (the binary) draws all or some of them.
#![warn(missing_docs)]

pub mod contour;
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
    vec![
        Entry {
            name: "tuning",
            about: "tuning laws against wbar: classical g, tau (branches 1-3); extended g_p, g_v, tau (alpha = 1)",
            build: figs::tuning::build,
        },
        Entry {
            name: "fig3",
            about: "Fig. 3: spectral abscissa vs wbar, classical (l = 2) and extended (alpha = 1, l = 2), stable bands",
            build: figs::stability::fig3,
        },
        Entry {
            name: "fig4",
            about: "Fig. 4: th_1(t) at 30 Hz, passive absorber, classical DR, extended DR",
            build: figs::primary_response::fig4,
        },
        Entry {
            name: "fig5",
            about: "Fig. 5: th_1(t) at 15 Hz, passive absorber, classical DR, extended DR",
            build: figs::primary_response::fig5,
        },
        Entry {
            name: "fig6",
            about: "Fig. 6: th_1(t) at 80 Hz, passive absorber, classical DR, extended DR",
            build: figs::primary_response::fig6,
        },
        Entry {
            name: "fig7",
            about: "driveline output-shaft speed (rpm), 40 Hz ripple: extended DR switched on at 1.5 s vs never",
            build: figs::driveline::build_fig7,
        },
        Entry {
            name: "fig8",
            about: "zoom of fig7: the last 0.1 s without and with the DR, peak-to-peak in the notes",
            build: figs::driveline::build_fig8,
        },
        Entry {
            name: "root_maps",
            about: "QPmR roots and Re h = 0, Im h = 0 curves at wbar = 0.5, 1, 2.67 (extended and classical)",
            build: figs::root_maps::build,
        },
        Entry {
            name: "stability_chart",
            about: "extended DR: spectral abscissa over (wbar, alpha) in [0.3, 3] x [0, 2]",
            build: figs::stability::stability_chart,
        },
        Entry {
            name: "alpha_opt",
            about: "extended DR: alpha in [0, 2] minimising the abscissa at each wbar, against alpha = 1",
            build: figs::stability::alpha_opt,
        },
        Entry {
            name: "branches",
            about: "spectral abscissa vs wbar on delay branches 1-3, classical and extended",
            build: figs::stability::branches,
        },
        Entry {
            name: "receptance",
            about: "steady-state receptance of the primary, DR tuned at 15, 30, 80 Hz vs the passive absorber",
            build: figs::receptance::build,
        },
        Entry {
            name: "convergence",
            about: "collocation error of the rightmost root against N; RK4-Hermite error against the step",
            build: figs::convergence::build,
        },
        Entry {
            name: "bifurcation",
            about: "bifurcation diagrams: equilibria with certified stability, periodic orbits (max/min) with Floquet stability; Wright, Mackey-Glass, the neuron demo",
            build: figs::bifurcation::build,
        },
        Entry {
            name: "work_precision",
            about: "error at t = 2 against wall time (log-log) on the JiTCDDE problem: every integrator, timed live, beside JiTCDDE's measured curve",
            build: figs::work_precision::build,
        },
    ]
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
