//! Root maps: the characteristic roots found by QPmR and the zero-level curves `Re h = 0`,
//! `Im h = 0` of the characteristic quasi-polynomial, at `wbar = 0.5, 1, 2.67`.

use rayon::prelude::*;
use spectral::roots::{Problem, Qpmr, Region, RootFinder};
use spectral::Complex64;
use torsional_dr::coupled::CoupledSystem;
use torsional_dr::tuning::tune;
use torsional_dr::{Parameters, Variant};

use crate::contour::zero_contour;
use crate::plot::{Figure, LegendPos, Panel, Series};
use crate::FigureError;

/// The plotted region `[RE_MIN, RE_MAX] x [0, IM_MAX]` (wide enough on the right for the
/// unstable classical roots, up to `Re s ~ 42` at `wbar = 2.67`).
const RE_MIN: f64 = -200.0;
const RE_MAX: f64 = 60.0;
const IM_MAX: f64 = 1500.0;
/// Contour grid.
const NX: usize = 401;
const NY: usize = 601;

/// One map: `(Re h = 0 curves, Im h = 0 curves, roots, certified, abscissa in the region)`.
type Map = (Vec<(f64, f64)>, Vec<(f64, f64)>, Vec<(f64, f64)>, bool);

fn map(variant: Variant, wbar: f64) -> Result<Map, FigureError> {
    let p = Parameters::TABLE_1;
    let err = |e: String| FigureError::Compute {
        figure: "root_maps".into(),
        message: format!("{variant} at wbar = {wbar}: {e}"),
    };
    let t =
        tune(&p, variant, wbar * p.natural_frequency(), 1.0, 2).map_err(|e| err(e.to_string()))?;
    let problem = Problem::from_system(CoupledSystem::new(p, t).linear_system());
    let region = Region::new(RE_MIN, RE_MAX, 0.0, IM_MAX).map_err(|e| err(e.to_string()))?;
    let res = Qpmr::default()
        .find(&problem, &region)
        .map_err(|e| err(e.to_string()))?;
    let q = problem.characteristic();
    let xs: Vec<f64> = (0..NX)
        .map(|i| RE_MIN + (RE_MAX - RE_MIN) * i as f64 / (NX - 1) as f64)
        .collect();
    let ys: Vec<f64> = (0..NY)
        .map(|j| IM_MAX * j as f64 / (NY - 1) as f64)
        .collect();
    let h: Vec<Complex64> = ys
        .par_iter()
        .flat_map_iter(|&y| xs.iter().map(move |&x| q.eval(Complex64::new(x, y))))
        .collect();
    let re: Vec<f64> = h.iter().map(|z| z.re).collect();
    let im: Vec<f64> = h.iter().map(|z| z.im).collect();
    let roots = res.roots.iter().map(|r| (r.value.re, r.value.im)).collect();
    Ok((
        zero_contour(&xs, &ys, &re),
        zero_contour(&xs, &ys, &im),
        roots,
        res.certified,
    ))
}

/// Extended DR (alpha = 1, l = 2) in the first row, classical DR (l = 2) in the second.
pub fn build() -> Result<Figure, FigureError> {
    let cases: Vec<(Variant, f64)> = [Variant::Extended, Variant::Classical]
        .into_iter()
        .flat_map(|v| [0.5, 1.0, 2.67].map(|w| (v, w)))
        .collect();
    let maps: Vec<Map> = cases
        .par_iter()
        .map(|&(v, w)| map(v, w))
        .collect::<Result<_, _>>()?;
    let panels = cases
        .iter()
        .zip(maps)
        .map(|(&(variant, wbar), (re0, im0, roots, certified))| {
            let rightmost = roots.iter().map(|r| r.0).fold(f64::NEG_INFINITY, f64::max);
            let name = match variant {
                Variant::Extended => "extended DR, alpha = 1",
                _ => "classical DR",
            };
            Panel {
                title: format!("{name}, wbar = {wbar}"),
                x_label: "Re s  [1/s]".into(),
                y_label: "Im s  [rad/s]".into(),
                x_range: Some((RE_MIN, RE_MAX)),
                y_range: Some((0.0, IM_MAX)),
                series: vec![
                    Series::line("Re h = 0", re0, 5),
                    Series::line("Im h = 0", im0, 4),
                    Series::points(format!("QPmR roots ({})", roots.len()), roots, 6),
                ],
                vlines: vec![(0.0, String::new())],
                notes: vec![format!(
                    "max Re s = {rightmost:.3} 1/s; {}",
                    if certified {
                        "count certified"
                    } else {
                        "NOT certified"
                    }
                )],
                legend: LegendPos::UpperRight,
                ..Panel::default()
            }
        })
        .collect();
    Ok(Figure {
        name: "root_maps".into(),
        title: format!(
            "Characteristic roots (QPmR) and zero-level curves of h(s) in [{RE_MIN}, {RE_MAX}] x [0, {IM_MAX}], l = 2"
        ),
        grid: (2, 3),
        panels,
        size: (1800, 1300),
    })
}
