//! Build one figure of the registry and write it (SVG, PNG, CSV) into `./figures-out`.
//!
//! `cargo run -p dde-figures --example one_figure -- tuning`

use std::path::Path;

fn main() -> Result<(), figures::FigureError> {
    let name = std::env::args().nth(1).unwrap_or_else(|| "tuning".into());
    let entries = figures::select(Some(&[name]))?;
    figures::plot::register_font()?;
    for e in entries {
        let figure = (e.build)()?;
        let series: usize = figure.panels.iter().map(|p| p.series.len()).sum();
        figure.write(Path::new("figures-out"))?;
        println!(
            "{}: {} panels, {series} series -> figures-out/{}.png",
            e.name,
            figure.panels.len(),
            e.name
        );
    }
    Ok(())
}
