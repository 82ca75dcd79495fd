//! Figures as data and their drawing, in two layers: [`model`] (figures, panels, series, bands,
//! heat maps, and their CSV; no drawing code) and [`render`] (plotters, SVG and PNG, atomic
//! writes), which imports the model and nothing imports back.

pub mod model;
pub mod render;

pub use model::{Band, Figure, HeatMap, LegendPos, Panel, Series, Style};
pub use render::{clip_run, diverging, envelope, register_font, write_atomically, PALETTE};
