//! The renderer: draws a [`Figure`] with plotters onto any [`DrawingBackend`] (SVG and PNG), so
//! one code path draws every figure and a figure's CSV always holds exactly the numbers drawn;
//! and writes the three files of a figure atomically.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::model::{Figure, HeatMap, LegendPos, Panel, Style};
use crate::FigureError;

/// The bundled font (DejaVu Sans; licence in `figures/assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Registers the bundled font as `sans-serif`, so that PNG text needs no system font library.
pub fn register_font() -> Result<(), FigureError> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| FigureError::Render("the bundled font cannot be parsed".into()))
}

/// Colour-blind-safe palette (Okabe & Ito).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

impl HeatMap {
    /// The colour of `v`.
    pub fn color_of(&self, v: f64) -> RGBColor {
        diverging(v, self.range)
    }
}

/// Blue (`lo`) - white (0) - red (`hi`); saturates outside `[lo, hi]`; grey for NaN.
pub fn diverging(v: f64, (lo, hi): (f64, f64)) -> RGBColor {
    if !v.is_finite() {
        return RGBColor(170, 170, 170);
    }
    let blue = (33.0, 102.0, 172.0);
    let red = (178.0, 24.0, 43.0);
    let (t, end) = if v < 0.0 {
        ((v / lo.min(-f64::MIN_POSITIVE)).clamp(0.0, 1.0), blue)
    } else {
        ((v / hi.max(f64::MIN_POSITIVE)).clamp(0.0, 1.0), red)
    };
    let mix = |a: f64| (255.0 + (a - 255.0) * t).round() as u8;
    RGBColor(mix(end.0), mix(end.1), mix(end.2))
}

impl Figure {
    /// Writes `NAME.svg`, `NAME.png` and `NAME.csv` into `dir`. Each file is written under a
    /// temporary name in `dir` and renamed into place once complete ([`write_atomically`]),
    /// so a failed write never leaves a truncated file under its final name.
    ///
    /// # Errors
    /// [`FigureError::Io`] or [`FigureError::Render`] naming the file that failed.
    pub fn write(&self, dir: &Path) -> Result<(), FigureError> {
        std::fs::create_dir_all(dir).map_err(|e| FigureError::Io(dir.display().to_string(), e))?;
        let svg = dir.join(format!("{}.svg", self.name));
        write_atomically(&svg, |tmp| {
            let root = SVGBackend::new(tmp, self.size).into_drawing_area();
            self.draw(&root)?;
            root.present().map_err(render_error)
        })?;
        let png = dir.join(format!("{}.png", self.name));
        write_atomically(&png, |tmp| {
            torsional_dr::png::render_png(
                tmp,
                self.size,
                |root| {
                    self.draw(&root)?;
                    root.present().map_err(render_error)
                },
                FigureError::Render,
            )
        })?;
        let csv = dir.join(format!("{}.csv", self.name));
        write_atomically(&csv, |tmp| {
            std::fs::write(tmp, self.csv()?).map_err(|e| FigureError::Io(String::new(), e))
        })
    }

    /// Draws onto any backend.
    pub fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), FigureError> {
        root.fill(&WHITE).map_err(render_error)?;
        let area = root
            .titled(&self.title, ("sans-serif", 26).into_font())
            .map_err(render_error)?;
        let cells = area.split_evenly(self.grid);
        for (panel, cell) in self.panels.iter().zip(cells.iter()) {
            draw_panel(panel, cell)?;
        }
        Ok(())
    }
}

/// Writes `path` by calling `write` on a temporary name in the same folder (same extension, so
/// that plotters picks the same format), syncing it and renaming it into place. On any failure
/// the temporary file is removed, the final name is left as it was, and the error names `path`.
///
/// # Errors
/// That of `write`, of the sync or of the rename, naming `path`.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), FigureError>,
) -> Result<(), FigureError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.{}.tmp{ext}", std::process::id()));
    let shown = path.display().to_string();
    let result = write(&tmp)
        .and_then(|()| {
            std::fs::File::open(&tmp)
                .and_then(|f| f.sync_all())
                .map_err(|e| FigureError::Io(String::new(), e))
        })
        .and_then(|()| std::fs::rename(&tmp, path).map_err(|e| FigureError::Io(String::new(), e)));
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        match e {
            FigureError::Io(_, io) => FigureError::Io(shown, io),
            FigureError::Render(m) => FigureError::Render(format!("{shown}: {m}")),
            other => other,
        }
    })
}

fn render_error<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> FigureError {
    FigureError::Render(e.to_string())
}

fn transform(panel: &Panel, y: f64) -> f64 {
    if panel.y_log {
        if y > 0.0 {
            y.log10()
        } else if y == 0.0 {
            // An exact zero (e.g. a receptance notch) is drawn as far below the axes, so a line
            // dives off the bottom instead of breaking.
            f64::MIN_POSITIVE.log10()
        } else {
            f64::NAN
        }
    } else {
        y
    }
}

fn transform_x(panel: &Panel, x: f64) -> f64 {
    if panel.x_log {
        if x > 0.0 {
            x.log10()
        } else {
            f64::NAN
        }
    } else {
        x
    }
}

fn data_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo.is_finite() {
        let pad = if hi > lo {
            0.04 * (hi - lo)
        } else {
            lo.abs().max(1.0) * 0.1
        };
        Some((lo - pad, hi + pad))
    } else {
        None
    }
}

fn draw_panel<DB: DrawingBackend>(
    panel: &Panel,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), FigureError> {
    let area = &match &panel.heatmap {
        Some(h) => {
            let w = area.dim_in_pixel().0;
            let (main, bar) = area.split_horizontally(w.saturating_sub(130));
            draw_colour_bar(h, &bar)?;
            main
        }
        None => area.clone(),
    };
    // Notes, and the labels of the marker lines, go in a caption strip under the axes, never
    // over the data.
    let caption_lines: Vec<String> = panel
        .notes
        .iter()
        .cloned()
        .chain(
            panel
                .vlines
                .iter()
                .map(|(x, label)| format!("dashed line at {}: {label}", format_tick(*x))),
        )
        .collect();
    let caption_h = if caption_lines.is_empty() {
        0
    } else {
        18 * caption_lines.len() as u32 + 8
    };
    let (area, caption) = area.split_vertically(area.dim_in_pixel().1.saturating_sub(caption_h));
    let area = &area;
    for (i, note) in caption_lines.iter().enumerate() {
        caption
            .draw(&Text::new(
                note.clone(),
                (90, 2 + 18 * i as i32),
                ("sans-serif", 15).into_font(),
            ))
            .map_err(render_error)?;
    }
    let (x0, x1) = panel
        .x_range
        .map(|(a, b)| (transform_x(panel, a), transform_x(panel, b)))
        .or_else(|| {
            data_range(
                panel
                    .series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| transform_x(panel, p.0))),
            )
        })
        .unwrap_or((0.0, 1.0));
    let (y0, y1) = panel
        .y_range
        .map(|(a, b)| (transform(panel, a), transform(panel, b)))
        .or_else(|| {
            data_range(
                panel
                    .series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| transform(panel, p.1))),
            )
        })
        .unwrap_or((0.0, 1.0));
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 20).into_font())
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(78)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(render_error)?;
    let y_decades = panel.y_log && y1 - y0 >= 2.0;
    let y_log = panel.y_log;
    // A tick at zero computed as -1e-16 is labelled 0.
    let snap = |v: f64, span: f64| if v.abs() <= 1e-9 * span.abs() { 0.0 } else { v };
    let y_formatter = move |v: &f64| log_or_linear_tick(snap(*v, y1 - y0), y_log, y_decades);
    let x_decades = panel.x_log && x1 - x0 >= 2.0;
    let x_log = panel.x_log;
    let x_formatter = move |v: &f64| log_or_linear_tick(snap(*v, x1 - x0), x_log, x_decades);
    let decade_labels = |lo: f64, hi: f64, linear: usize| {
        // One label per decade (at most 12), else plotters' default count.
        let n = (hi.floor() - lo.ceil()) as usize + 1;
        if n >= 2 {
            n.min(12)
        } else {
            linear
        }
    };
    let x_labels = if x_decades {
        decade_labels(x0, x1, 10)
    } else {
        10
    };
    let y_labels = if y_decades {
        decade_labels(y0, y1, 10)
    } else {
        10
    };
    chart
        .configure_mesh()
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .label_style(("sans-serif", 15).into_font())
        .axis_desc_style(("sans-serif", 17).into_font())
        .x_label_formatter(&x_formatter)
        .y_label_formatter(&y_formatter)
        .x_labels(x_labels)
        .y_labels(y_labels)
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(render_error)?;

    if let Some(h) = &panel.heatmap {
        let mut cells = Vec::new();
        for (j, row) in h.values.iter().enumerate() {
            for (i, &v) in row.iter().enumerate() {
                let (cx0, cx1) = (h.x_edges[i].max(x0), h.x_edges[i + 1].min(x1));
                let (cy0, cy1) = (h.y_edges[j].max(y0), h.y_edges[j + 1].min(y1));
                if cx0 < cx1 && cy0 < cy1 {
                    cells.push(Rectangle::new(
                        [(cx0, cy0), (cx1, cy1)],
                        h.color_of(v).filled(),
                    ));
                }
            }
        }
        chart.draw_series(cells).map_err(render_error)?;
    }
    let mut strip_colors: Vec<usize> = Vec::new();
    for band in &panel.bands {
        if !strip_colors.contains(&band.color) {
            strip_colors.push(band.color);
        }
    }
    for band in &panel.bands {
        let (b0, b1) = if panel.band_strips {
            let k = strip_colors
                .iter()
                .position(|&c| c == band.color)
                .unwrap_or(0) as f64;
            let h = 0.035 * (y1 - y0);
            (y0 + k * h, y0 + (k + 1.0) * h)
        } else {
            (y0, y1)
        };
        let c = color(band.color).mix(if panel.band_strips { 0.7 } else { 0.18 });
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [
                    (transform_x(panel, band.x0).max(x0), b0),
                    (transform_x(panel, band.x1).min(x1), b1),
                ],
                c.filled(),
            )))
            .map_err(render_error)?;
    }
    if let Some(h) = panel.hline {
        let h = transform(panel, h);
        chart
            .draw_series(LineSeries::new(
                [(x0, h), (x1, h)],
                BLACK.mix(0.5).stroke_width(1),
            ))
            .map_err(render_error)?;
    }
    for (x, _) in &panel.vlines {
        let x = &transform_x(panel, *x);
        let c = RGBColor(90, 90, 90);
        chart
            .draw_series(DashedLineSeries::new(
                [(*x, y0), (*x, y1)],
                6,
                4,
                c.stroke_width(1),
            ))
            .map_err(render_error)?;
    }
    let columns = chart.plotting_area().dim_in_pixel().0 as usize;
    for s in &panel.series {
        let c = color(s.color);
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|&(x, y)| (transform_x(panel, x), transform(panel, y)))
            .collect();
        match s.style {
            Style::Points => {
                chart
                    .draw_series(
                        pts.iter()
                            .filter(|p| {
                                p.0.is_finite()
                                    && p.1.is_finite()
                                    && (x0..=x1).contains(&p.0)
                                    && (y0..=y1).contains(&p.1)
                            })
                            .map(|&p| Circle::new(p, 3, c.filled())),
                    )
                    .map_err(render_error)?
                    .label(&s.label)
                    .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
            }
            Style::Line | Style::Dashed => {
                // A series without a label (the second half of a pair) has no legend entry.
                let mut first = !s.label.is_empty();
                let runs: Vec<Vec<(f64, f64)>> = pts
                    .split(|p| !p.1.is_finite() || !p.0.is_finite())
                    .filter(|r| !r.is_empty())
                    .flat_map(|r| clip_run(r, (x0, x1), (y0, y1)))
                    .map(|r| envelope(&r, (x0, x1), columns))
                    .collect();
                for clipped in runs {
                    if s.style == Style::Line && oscillates_faster_than(&clipped, (x0, x1), columns)
                    {
                        // Too fast to draw as a line: the band between its running extremes.
                        let cells = band_columns(&clipped, (x0, x1), columns, 6);
                        let anno = chart
                            .draw_series(
                                cells
                                    .into_iter()
                                    .map(|(a, b)| Rectangle::new([a, b], c.filled())),
                            )
                            .map_err(render_error)?;
                        if first {
                            anno.label(format!("{} (envelope)", s.label))
                                .legend(move |(x, y)| {
                                    Rectangle::new(
                                        [(x, y - 5), (x + 20, y + 5)],
                                        c.mix(0.85).filled(),
                                    )
                                });
                            first = false;
                        }
                        continue;
                    }
                    let anno = if s.style == Style::Line {
                        chart
                            .draw_series(LineSeries::new(clipped, c.stroke_width(2)))
                            .map_err(render_error)?
                    } else {
                        chart
                            .draw_series(DashedLineSeries::new(clipped, 8, 5, c.stroke_width(2)))
                            .map_err(render_error)?
                    };
                    if first {
                        anno.label(&s.label).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                        });
                        first = false;
                    }
                }
            }
        }
    }
    if panel.legend != LegendPos::Hidden && panel.series.iter().any(|s| !s.label.is_empty()) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .label_font(("sans-serif", 14).into_font())
            .position(match panel.legend {
                LegendPos::UpperRight | LegendPos::Hidden => SeriesLabelPosition::UpperRight,
                LegendPos::UpperLeft => SeriesLabelPosition::UpperLeft,
                LegendPos::LowerRight => SeriesLabelPosition::LowerRight,
                LegendPos::LowerLeft => SeriesLabelPosition::LowerLeft,
                LegendPos::UpperMiddle => SeriesLabelPosition::UpperMiddle,
                LegendPos::LowerMiddle => SeriesLabelPosition::LowerMiddle,
            })
            .draw()
            .map_err(render_error)?;
    }
    Ok(())
}

/// A polyline reduced to what `columns` pixel columns can show: where more than two points fall
/// in one column, only the first, the smallest and the largest `y` of that column are kept, in
/// the order they occur. A fast oscillation is then drawn as its min/max envelope instead of
/// aliasing into gaps, and a slow curve (at most two points per column) is kept whole.
pub fn envelope(run: &[(f64, f64)], (x0, x1): (f64, f64), columns: usize) -> Vec<(f64, f64)> {
    if columns == 0 || run.len() <= 2 * columns || x1 <= x0 {
        return run.to_vec();
    }
    let column = |x: f64| (((x - x0) / (x1 - x0)) * columns as f64).floor() as i64;
    let mut out = Vec::with_capacity(4 * columns);
    let mut start = 0;
    while start < run.len() {
        let c = column(run[start].0);
        let mut end = start + 1;
        while end < run.len() && column(run[end].0) == c {
            end += 1;
        }
        let bucket = &run[start..end];
        if bucket.len() <= 3 {
            out.extend_from_slice(bucket);
        } else {
            let (mut lo, mut hi) = (0, 0);
            for (i, p) in bucket.iter().enumerate() {
                if p.1 < bucket[lo].1 {
                    lo = i;
                }
                if p.1 > bucket[hi].1 {
                    hi = i;
                }
            }
            let mut keep = vec![0, lo, hi, bucket.len() - 1];
            keep.sort_unstable();
            keep.dedup();
            out.extend(keep.into_iter().map(|i| bucket[i]));
        }
        start = end;
    }
    out
}

/// True when `run` crosses its mean more often than once per six pixel columns: a line would
/// then be a moire of strokes, and the renderer draws the band of its extremes instead.
fn oscillates_faster_than(run: &[(f64, f64)], (x0, x1): (f64, f64), columns: usize) -> bool {
    if run.len() < 8 || columns == 0 {
        return false;
    }
    let span = (run[run.len() - 1].0 - run[0].0) / (x1 - x0);
    let mean = run.iter().map(|p| p.1).sum::<f64>() / run.len() as f64;
    let crossings = run
        .windows(2)
        .filter(|w| (w[0].1 - mean) * (w[1].1 - mean) < 0.0)
        .count();
    crossings as f64 > span * columns as f64 / 6.0
}

/// For each pixel column that `run` reaches, the rectangle from the running minimum to the
/// running maximum of `run` over `window` columns around it (corners `(x_left, lo)` and
/// `(x_right, hi)`).
fn band_columns(
    run: &[(f64, f64)],
    (x0, x1): (f64, f64),
    columns: usize,
    window: usize,
) -> Vec<((f64, f64), (f64, f64))> {
    let col = |x: f64| ((((x - x0) / (x1 - x0)) * columns as f64).floor() as usize).min(columns);
    let mut lo = vec![f64::INFINITY; columns + 1];
    let mut hi = vec![f64::NEG_INFINITY; columns + 1];
    for p in run {
        let c = col(p.0);
        lo[c] = lo[c].min(p.1);
        hi[c] = hi[c].max(p.1);
    }
    let used: Vec<usize> = (0..=columns).filter(|&c| lo[c].is_finite()).collect();
    let x_of = |c: usize| x0 + c as f64 / columns as f64 * (x1 - x0);
    let extreme = |c: usize, upper: bool| {
        let (a, b) = (c.saturating_sub(window / 2), (c + window / 2).min(columns));
        (a..=b)
            .filter(|&k| lo[k].is_finite())
            .map(|k| if upper { hi[k] } else { lo[k] })
            .fold(
                if upper {
                    f64::NEG_INFINITY
                } else {
                    f64::INFINITY
                },
                |m, v| {
                    if upper {
                        m.max(v)
                    } else {
                        m.min(v)
                    }
                },
            )
    };
    used.iter()
        .map(|&c| {
            (
                (x_of(c), extreme(c, false)),
                // Three columns wide: neighbours overlap, so no pixel column is left out by
                // rounding (a rectangle narrower than a pixel may cover none).
                (x_of(c + 3).min(x1), extreme(c, true)),
            )
        })
        .collect()
}

/// A tick label: on a log axis spanning decades, `1e-8` at each whole decade and nothing
/// between; otherwise the value (of `10^v` on a log axis).
fn log_or_linear_tick(v: f64, log: bool, decades: bool) -> String {
    if decades {
        if (v - v.round()).abs() < 1e-9 {
            format!("1e{}", v.round() as i64)
        } else {
            String::new()
        }
    } else if log {
        format_tick(10f64.powf(v))
    } else {
        format_tick(v)
    }
}

/// The parts of the polyline `run` inside the rectangle `[x0, x1] x [y0, y1]` (Liang-Barsky
/// on each segment), so that clipped data never spill out of the axes.
pub fn clip_run(
    run: &[(f64, f64)],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: (f64, f64)| p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1;
    if run.len() == 1 {
        return if inside(run[0]) {
            vec![run.to_vec()]
        } else {
            vec![]
        };
    }
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    for w in run.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let mut visible = true;
        for (p, q) in [
            (-dx, a.0 - x0),
            (dx, x1 - a.0),
            (-dy, a.1 - y0),
            (dy, y1 - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    visible = false;
                    break;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        if !visible || t0 > t1 {
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
            continue;
        }
        let pa = (a.0 + t0 * dx, a.1 + t0 * dy);
        let pb = (a.0 + t1 * dx, a.1 + t1 * dy);
        if cur.last() != Some(&pa) {
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
            cur.push(pa);
        }
        cur.push(pb);
        if t1 < 1.0 {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

fn draw_colour_bar<DB: DrawingBackend>(
    h: &HeatMap,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), FigureError> {
    let (lo, hi) = h.range;
    let mut chart = ChartBuilder::on(area)
        .margin_top(52)
        .margin_bottom(60)
        .margin_right(8)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(render_error)?;
    let y_formatter = |v: &f64| format_tick(*v);
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .x_labels(0)
        .y_desc(&h.label)
        .label_style(("sans-serif", 14).into_font())
        .axis_desc_style(("sans-serif", 15).into_font())
        .y_label_formatter(&y_formatter)
        .draw()
        .map_err(render_error)?;
    let n = 120;
    chart
        .draw_series((0..n).map(|k| {
            let a = lo + (hi - lo) * k as f64 / n as f64;
            let b = lo + (hi - lo) * (k + 1) as f64 / n as f64;
            Rectangle::new([(0.0, a), (1.0, b)], h.color_of(0.5 * (a + b)).filled())
        }))
        .map_err(render_error)?;
    Ok(())
}

fn format_tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".into()
        } else {
            s.to_string()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::envelope;

    /// 80 Hz over 3 s sampled every 0.1 ms (30 000 points) into 1000 columns: each column of
    /// 3 ms holds a quarter of a period or more, so its extremes are those of the sine,
    /// `+-1`, to within the sampling (`1 - cos(2 pi 80 * 5e-5) < 1e-3`).
    #[test]
    fn envelope_keeps_each_columns_extremes_and_bounds_the_points() {
        let run: Vec<(f64, f64)> = (0..=30_000)
            .map(|k| {
                let t = k as f64 * 1e-4;
                (t, (2.0 * std::f64::consts::PI * 80.0 * t).sin())
            })
            .collect();
        let e = envelope(&run, (0.0, 3.0), 1000);
        assert!(e.len() <= 4 * 1001, "{}", e.len());
        let max = e.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        let min = e.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        assert!(max > 1.0 - 1e-3 && min < -1.0 + 1e-3);
        // In every column the kept extremes are the samples' extremes.
        let col = |x: f64| (((x / 3.0) * 1000.0).floor() as usize).min(1000);
        let mut want = vec![(f64::MAX, f64::MIN); 1001];
        let mut got = want.clone();
        for (points, acc) in [(&run, &mut want), (&e, &mut got)] {
            for p in points.iter() {
                let a = &mut acc[col(p.0)];
                *a = (a.0.min(p.1), a.1.max(p.1));
            }
        }
        assert_eq!(want, got);
        // Points stay in time order, and a sparse curve is kept whole.
        assert!(e.windows(2).all(|w| w[0].0 <= w[1].0));
        let sparse: Vec<(f64, f64)> = (0..100).map(|k| (k as f64, k as f64)).collect();
        assert_eq!(envelope(&sparse, (0.0, 99.0), 1000), sparse);
    }
}
