//! `dde continue --plot` and `dde orbits --plot`: a bifurcation diagram drawn with plotters. A
//! chosen state (or its maximum and minimum over a period) against the parameter; stable parts
//! solid blue, unstable parts dashed red, undecided parts dotted grey; special points marked and
//! labelled. The bundled font of [`super::plot`].

use std::path::Path;

use plotters::prelude::*;

use super::CliError;

/// One curve of the diagram: `(parameter, value)` with the stability of each point.
pub(crate) struct Curve {
    /// The legend entry (the first curve of each kind gets one).
    pub label: String,
    /// The points in order along the branch.
    pub points: Vec<(f64, f64)>,
    /// The verdict at each point.
    pub stable: Vec<Option<bool>>,
    /// Drawn as one solid line of this colour labelled `label` (a curve of special points),
    /// instead of by verdict.
    pub solid: Option<RGBColor>,
}

/// A labelled marker.
pub(crate) struct Marker {
    /// Where.
    pub at: (f64, f64),
    /// The label ("H", "LP", "PD", ...).
    pub label: String,
}

/// The diagram.
pub(crate) struct Diagram {
    /// The caption.
    pub title: String,
    /// The x axis (the parameter, with its unit if known).
    pub x_label: String,
    /// The y axis.
    pub y_label: String,
    /// The curves.
    pub curves: Vec<Curve>,
    /// The special points.
    pub markers: Vec<Marker>,
}

fn style(stable: Option<bool>) -> (RGBColor, &'static str) {
    match stable {
        Some(true) => (RGBColor(33, 102, 172), "stable"),
        Some(false) => (RGBColor(178, 24, 43), "unstable"),
        None => (RGBColor(130, 130, 130), "undecided"),
    }
}

/// Runs of equal verdicts, each extended to the first point of the next run so that the
/// curve has no gaps.
/// A run of points with one verdict.
type Run = (Option<bool>, Vec<(f64, f64)>);

fn runs(curve: &Curve) -> Vec<Run> {
    let mut out: Vec<Run> = Vec::new();
    for (&p, &s) in curve.points.iter().zip(&curve.stable) {
        match out.last_mut() {
            Some((v, pts)) if *v == s => pts.push(p),
            last => {
                if let Some((_, pts)) = last {
                    pts.push(p);
                }
                out.push((s, vec![p]));
            }
        }
    }
    out
}

fn bounds(d: &Diagram) -> ((f64, f64), (f64, f64)) {
    let all = d
        .curves
        .iter()
        .flat_map(|c| c.points.iter().copied())
        .chain(d.markers.iter().map(|m| m.at))
        .filter(|(x, y)| x.is_finite() && y.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !x0.is_finite() {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let pad = |a: f64, b: f64| {
        let w = (b - a).abs().max(1e-9 * (1.0 + a.abs()));
        (a - 0.05 * w, b + 0.05 * w)
    };
    (pad(x0, x1), pad(y0, y1))
}

/// A tick label without the `-0` of a value that rounds to zero.
fn tick(v: f64) -> String {
    let t = format!("{v:.3}");
    let t = t.trim_end_matches('0').trim_end_matches('.').to_string();
    if t == "-0" {
        "0".into()
    } else {
        t
    }
}

fn render<DB: DrawingBackend>(
    d: &Diagram,
    root: DrawingArea<DB, plotters::coord::Shift>,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let ((x0, x1), (y0, y1)) = bounds(d);
    let mut chart = ChartBuilder::on(&root)
        .caption(d.title.as_str(), ("sans-serif", 22))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(75)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(235, 235, 235))
        .x_desc(d.x_label.as_str())
        .y_desc(d.y_label.as_str())
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 19))
        .draw()
        .map_err(e)?;
    let mut legend_done: Vec<(String, usize)> = Vec::new();
    for curve in &d.curves {
        if let Some(colour) = curve.solid {
            chart
                .draw_series(LineSeries::new(
                    curve.points.clone(),
                    colour.stroke_width(3),
                ))
                .map_err(e)?
                .label(curve.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
                });
            continue;
        }
        for (s, pts) in runs(curve) {
            let (colour, name) = style(s);
            let slot = match s {
                Some(true) => 0,
                Some(false) => 1,
                None => 2,
            };
            let line = colour.stroke_width(3);
            let drawn = match s {
                Some(true) => chart.draw_series(LineSeries::new(pts, line)).map_err(e)?,
                Some(false) => chart
                    .draw_series(DashedLineSeries::new(pts, 10, 6, line))
                    .map_err(e)?,
                None => chart
                    .draw_series(DashedLineSeries::new(pts, 2, 5, line))
                    .map_err(e)?,
            };
            if !legend_done.contains(&(curve.label.clone(), slot)) {
                legend_done.push((curve.label.clone(), slot));
                let label = if curve.label.is_empty() {
                    name.to_string()
                } else {
                    format!("{name} {}", curve.label)
                };
                drawn.label(label).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
                });
            }
        }
    }
    for m in &d.markers {
        let label = m.label.clone();
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(m.at)
                    + Circle::new((0, 0), 6, BLACK.filled())
                    + Text::new(
                        label,
                        (9, -22),
                        ("sans-serif", 17).into_font().color(&BLACK),
                    ),
            ))
            .map_err(e)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .draw()
        .map_err(e)?;
    root.present().map_err(e)
}

/// Draws `d` into `out` (PNG or SVG by its extension, checked by
/// [`super::plot::check_extension`] before any computation).
pub(crate) fn draw(d: &Diagram, out: &Path) -> Result<(), CliError> {
    super::plot::check_extension(out)?;
    super::plot::register_font()?;
    let size = (1000, 700);
    let result = if out.extension().and_then(|e| e.to_str()) == Some("svg") {
        render(d, SVGBackend::new(out, size).into_drawing_area())
    } else {
        crate::png::render_png(out, size, |root| render(d, root), |m| m)
    };
    result.map_err(|m| CliError::failure(format!("--plot {}: {m}", out.display())))
}
