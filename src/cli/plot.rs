//! `dde chart --plot OUT.png|OUT.svg`: the chart drawn with plotters: the certified abscissa as
//! colour (blue stable, red unstable, white at 0, grey uncertified or without a member), the
//! traced boundaries as black lines, the axes labelled with the parameter names.
//!
//! The `figures` crate has the paper's renderer, but it depends on this crate, so the command
//! line cannot use it without a dependency cycle; this is the small renderer the command needs,
//! with the same colour scale and the same bundled font (DejaVu Sans, licence in
//! `figures/assets/DejaVuSans-LICENSE.txt`).

use std::path::Path;

use plotters::prelude::*;
use plotters::style::FontStyle;

use super::CliError;
use crate::study::chart::Chart;

static FONT: &[u8] = include_bytes!("../../figures/assets/DejaVuSans.ttf");

/// Accepts `.png` and `.svg` only (exit 2 otherwise), before any computation.
pub(crate) fn check_extension(out: &Path) -> Result<(), CliError> {
    match out.extension().and_then(|e| e.to_str()) {
        Some("png" | "svg") => Ok(()),
        _ => Err(CliError::input(format!(
            "--plot {}: expected a file name ending in .png or .svg",
            out.display()
        ))),
    }
}

/// Blue (`-r_neg`) - white (0) - red (`r_pos`), saturating; grey for NaN.
fn diverging(v: f64, r_neg: f64, r_pos: f64) -> RGBColor {
    if !v.is_finite() {
        return RGBColor(170, 170, 170);
    }
    let (t, end) = if v < 0.0 {
        ((-v / r_neg).clamp(0.0, 1.0), (33.0, 102.0, 172.0))
    } else {
        ((v / r_pos).clamp(0.0, 1.0), (178.0, 24.0, 43.0))
    };
    let mix = |a: f64| (255.0 + (a - 255.0) * t).round() as u8;
    RGBColor(mix(end.0), mix(end.1), mix(end.2))
}

fn render<DB: DrawingBackend>(
    c: &Chart,
    root: DrawingArea<DB, plotters::coord::Shift>,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let values: Vec<f64> = c
        .rows
        .iter()
        .flat_map(|r| r.points.iter())
        .filter(|p| p.certified)
        .filter_map(|p| p.abscissa)
        .collect();
    // Colour scales: the 95th percentile of each sign's magnitudes (a few huge values would
    // wash out the rest).
    let scale = |sign: f64| {
        let mut m: Vec<f64> = values
            .iter()
            .map(|v| v * sign)
            .filter(|v| *v > 0.0)
            .collect();
        m.sort_by(f64::total_cmp);
        m.get(m.len().saturating_sub(1) * 95 / 100)
            .copied()
            .unwrap_or(1.0)
    };
    let (r_neg, r_pos) = (scale(-1.0), scale(1.0));
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("spectral abscissa (blue to -{r_neg:.3}, red to {r_pos:.3}); black: traced boundaries"),
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(c.x.min..c.x.max, c.y.min..c.y.max)
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(c.x.name.as_str())
        .y_desc(c.y.name.as_str())
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(e)?;
    // Cells centred on the grid points.
    let (nx, ny) = (c.x.points, c.y.points);
    let hx = (c.x.max - c.x.min) / (nx - 1) as f64 / 2.0;
    let hy = (c.y.max - c.y.min) / (ny - 1) as f64 / 2.0;
    let cells = c.rows.iter().flat_map(|row| {
        let yv = c.y.value(row.index);
        row.points.iter().map(move |p| {
            let v = if p.certified {
                p.abscissa.unwrap_or(f64::NAN)
            } else {
                f64::NAN
            };
            let x0 = (p.value - hx).max(c.x.min);
            let x1 = (p.value + hx).min(c.x.max);
            let y0 = (yv - hy).max(c.y.min);
            let y1 = (yv + hy).min(c.y.max);
            Rectangle::new([(x0, y0), (x1, y1)], diverging(v, r_neg, r_pos).filled())
        })
    });
    chart.draw_series(cells).map_err(e)?;
    for b in &c.boundaries {
        chart
            .draw_series(LineSeries::new(
                b.points.iter().map(|p| (p[0], p[1])),
                BLACK.stroke_width(2),
            ))
            .map_err(e)?;
    }
    root.present().map_err(e)
}

/// Registers the bundled font as `sans-serif` for every plot of the command line. Registering
/// twice is harmless; a font that does not parse is a build defect.
pub(crate) fn register_font() -> Result<(), CliError> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| CliError::failure("the bundled font cannot be parsed"))
}

/// Draws `c` into `out` (PNG or SVG by its extension).
pub(crate) fn draw(c: &Chart, out: &Path) -> Result<(), CliError> {
    check_extension(out)?;
    register_font()?;
    let size = (1000, 800);
    let result = if out.extension().and_then(|e| e.to_str()) == Some("svg") {
        render(c, SVGBackend::new(out, size).into_drawing_area())
    } else {
        crate::png::render_png(out, size, |root| render(c, root), |m| m)
    };
    result.map_err(|m| CliError::failure(format!("--plot {}: {m}", out.display())))
}
