//! The figure model: plain data (figures of panels holding series, shaded bands, marker
//! lines, notes and heat maps) with no drawing code, and its CSV.
//!
//! The CSV is tidy, one row per point drawn: `panel,series,x,y`, the panel and the series named
//! by their titles, text fields quoted (the `csv` crate), numbers as given (before any log
//! axis). Each figure's builder only fills this model; [`super::render`] draws it.

use crate::FigureError;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
    /// Markers only.
    Points,
}

/// One curve or point set.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// The points; a NaN `y` breaks a line (a gap).
    pub points: Vec<(f64, f64)>,
    /// Line or markers.
    pub style: Style,
    /// Index into the palette.
    pub color: usize,
}

impl Series {
    /// A solid line.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>, color: usize) -> Self {
        Self {
            label: label.into(),
            points,
            style: Style::Line,
            color,
        }
    }

    /// A dashed line.
    pub fn dashed(label: impl Into<String>, points: Vec<(f64, f64)>, color: usize) -> Self {
        Self {
            label: label.into(),
            points,
            style: Style::Dashed,
            color,
        }
    }

    /// Markers.
    pub fn points(label: impl Into<String>, points: Vec<(f64, f64)>, color: usize) -> Self {
        Self {
            label: label.into(),
            points,
            style: Style::Points,
            color,
        }
    }
}

/// A shaded vertical band `x0 <= x <= x1`.
#[derive(Debug, Clone)]
pub struct Band {
    /// Left end.
    pub x0: f64,
    /// Right end.
    pub x1: f64,
    /// Palette index of its colour (drawn translucent).
    pub color: usize,
}

/// Where the legend of a panel goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LegendPos {
    /// Upper right corner (the default).
    #[default]
    UpperRight,
    /// Upper left corner.
    UpperLeft,
    /// Lower right corner.
    LowerRight,
    /// Lower left corner.
    LowerLeft,
    /// Upper middle.
    UpperMiddle,
    /// Lower middle.
    LowerMiddle,
    /// No legend.
    Hidden,
}

/// A heat map of cells `[x_edges[i], x_edges[i+1]] x [y_edges[j], y_edges[j+1]]` filled by a
/// diverging colour scale (blue below 0, white at 0, red above), clipped to `range`, with a
/// colour bar on the right of the panel. NaN cells are grey.
#[derive(Debug, Clone, Default)]
pub struct HeatMap {
    /// Cell edges along x (`n + 1` for `n` columns).
    pub x_edges: Vec<f64>,
    /// Cell edges along y (`m + 1` for `m` rows).
    pub y_edges: Vec<f64>,
    /// `values[j][i]`: row `j` (y), column `i` (x).
    pub values: Vec<Vec<f64>>,
    /// What the colour means, with units (colour-bar label).
    pub label: String,
    /// Name of the y variable (for the CSV series names).
    pub y_name: String,
    /// Colour-scale limits; values outside take the end colours.
    pub range: (f64, f64),
}

/// One set of axes.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    /// Caption above the axes.
    pub title: String,
    /// Horizontal axis label, with units.
    pub x_label: String,
    /// Vertical axis label, with units.
    pub y_label: String,
    /// Fixed horizontal range; from the data when `None`.
    pub x_range: Option<(f64, f64)>,
    /// Fixed vertical range; from the data when `None`.
    pub y_range: Option<(f64, f64)>,
    /// Draw `log10(y)`, ticks labelled with the values of `y`.
    pub y_log: bool,
    /// Draw `log10(x)`, ticks labelled with the values of `x`.
    pub x_log: bool,
    /// The curves.
    pub series: Vec<Series>,
    /// Shaded bands (drawn under the curves).
    pub bands: Vec<Band>,
    /// Vertical marker lines `(x, label)`.
    pub vlines: Vec<(f64, String)>,
    /// A horizontal reference line (e.g. `y = 0`).
    pub hline: Option<f64>,
    /// Lines of text written in the upper left corner.
    pub notes: Vec<String>,
    /// Where the legend goes.
    pub legend: LegendPos,
    /// A heat map drawn under everything else, with a colour bar.
    pub heatmap: Option<HeatMap>,
    /// Draw the bands as strips along the bottom of the axes, one strip per colour (for bands of
    /// several series that overlap), instead of full-height shading.
    pub band_strips: bool,
}

/// A whole figure: a grid of panels.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File stem (`fig3`).
    pub name: String,
    /// Title over the whole figure.
    pub title: String,
    /// Rows and columns of the panel grid.
    pub grid: (usize, usize),
    /// The panels, row by row.
    pub panels: Vec<Panel>,
    /// Pixel size of the PNG.
    pub size: (u32, u32),
}

impl Figure {
    /// The numbers drawn, one row per point: `panel,series,x,y` (as given, before any log),
    /// every text field quoted. A panel without a title is named `panel K` (from 1).
    ///
    /// # Errors
    /// [`FigureError::Render`] if the CSV writer fails (it writes to memory).
    pub fn csv(&self) -> Result<String, FigureError> {
        let fail = |e: &dyn std::fmt::Display| FigureError::Render(format!("CSV: {e}"));
        let mut w = csv::WriterBuilder::new()
            .quote_style(csv::QuoteStyle::NonNumeric)
            .from_writer(Vec::new());
        w.write_record(["panel", "series", "x", "y"])
            .map_err(|e| fail(&e))?;
        for (p, panel) in self.panels.iter().enumerate() {
            let name = if panel.title.is_empty() {
                format!("panel {}", p + 1)
            } else {
                panel.title.clone()
            };
            let mut row = |series: &str, x: f64, y: f64| {
                w.write_field(&name)
                    .and_then(|()| w.write_field(series))
                    .and_then(|()| w.write_field(format!("{x:e}")))
                    .and_then(|()| w.write_field(format!("{y:e}")))
                    .and_then(|()| w.write_record(None::<&[u8]>))
                    .map_err(|e| fail(&e))
            };
            if let Some(h) = &panel.heatmap {
                for (j, values) in h.values.iter().enumerate() {
                    let yc = 0.5 * (h.y_edges[j] + h.y_edges[j + 1]);
                    let series = format!("{} at {} = {yc}", h.label, h.y_name);
                    for (i, &v) in values.iter().enumerate() {
                        row(&series, 0.5 * (h.x_edges[i] + h.x_edges[i + 1]), v)?;
                    }
                }
            }
            for s in &panel.series {
                for &(x, y) in &s.points {
                    row(&s.label, x, y)?;
                }
            }
        }
        let bytes = w.into_inner().map_err(|e| fail(&e))?;
        String::from_utf8(bytes).map_err(|e| fail(&e))
    }
}
