//! The stability figures' CSVs read back against direct calls of the root library.

use std::process::Command;

use spectral::roots::Problem;
use torsional_dr::coupled::CoupledSystem;
use torsional_dr::stability::{abscissa, AbscissaMethod};
use torsional_dr::tuning::tune;
use torsional_dr::{Parameters, Variant};

fn direct_abscissa(variant: Variant, alpha: f64, wbar: f64, method: AbscissaMethod) -> f64 {
    let p = Parameters::TABLE_1;
    let t = tune(&p, variant, wbar * p.natural_frequency(), alpha, 2).unwrap();
    let a = abscissa(
        &Problem::from_system(CoupledSystem::new(p, t).linear_system()),
        method,
    )
    .unwrap();
    assert!(a.certified);
    a.abscissa
}

/// `(panel, series, x, y)` rows of a figure CSV, read with the `csv` crate (text is quoted).
fn rows(csv: &str) -> Vec<(String, String, f64, f64)> {
    assert!(
        csv.starts_with("\"panel\",\"series\",\"x\",\"y\"\n"),
        "{}",
        &csv[..40]
    );
    csv::Reader::from_reader(csv.as_bytes())
        .records()
        .map(|r| {
            let r = r.unwrap();
            (
                r[0].to_string(),
                r[1].to_string(),
                r[2].parse().unwrap(),
                r[3].parse().unwrap(),
            )
        })
        .collect()
}

fn nearest<'a>(
    rows: &'a [(String, String, f64, f64)],
    series: &str,
    x: f64,
) -> &'a (String, String, f64, f64) {
    rows.iter()
        .filter(|r| r.1 == series)
        .min_by(|a, b| (a.2 - x).abs().total_cmp(&(b.2 - x).abs()))
        .unwrap_or_else(|| panic!("no series `{series}`"))
}

#[test]
fn only_fig3_writes_exactly_its_three_files_and_its_csv_holds_direct_abscissae() {
    let dir = std::env::temp_dir().join(format!("figures-test-fig3-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_figures"))
        .args(["--only", "fig3", "--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["fig3.csv", "fig3.png", "fig3.svg"]);
    let rows = rows(&std::fs::read_to_string(dir.join("fig3.csv")).unwrap());
    for (series, variant) in [
        ("classical DR, l = 2", Variant::Classical),
        ("extended DR, alpha = 1, l = 2", Variant::Extended),
    ] {
        assert_eq!(rows.iter().filter(|r| r.1 == series).count(), 541);
        for target in [0.5, 1.0, 2.0] {
            let r = nearest(&rows, series, target);
            assert!((r.2 - target).abs() < 1e-9, "grid point {target}");
            // An independent method (QPmR) at the same wbar.
            let q = direct_abscissa(variant, 1.0, r.2, AbscissaMethod::Qpmr);
            assert!(
                (r.3 - q).abs() < 1e-6 * (1.0 + q.abs()),
                "{series} at {}: csv {} direct {q}",
                r.2,
                r.3
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn stability_chart_cells_equal_direct_abscissae() {
    let fig = (figures::registry()
        .into_iter()
        .find(|e| e.name == "stability_chart")
        .unwrap()
        .build)()
    .unwrap();
    let rows = rows(&fig.csv().unwrap());
    // 60 x 40 cells.
    let cells: Vec<_> = rows
        .iter()
        .filter(|r| r.1.starts_with("spectral abscissa"))
        .collect();
    assert_eq!(cells.len(), 60 * 40);
    for k in [0, 777, 1234, 2399] {
        let r = cells[k];
        let alpha: f64 = r.1.rsplit("= ").next().unwrap().parse().unwrap();
        let d = direct_abscissa(Variant::Extended, alpha, r.2, AbscissaMethod::Qpmr);
        assert!(
            (r.3 - d).abs() < 1e-6 * (1.0 + d.abs()),
            "{r:?}: direct {d}"
        );
    }
}

#[test]
fn optimal_alpha_is_no_worse_than_a_finer_scan() {
    let p = Parameters::TABLE_1;
    for wbar in [0.5, 1.5, 2.67] {
        let (alpha, a) = figures::figs::stability::optimal_alpha(&p, wbar).unwrap();
        assert!((0.0..=2.0).contains(&alpha));
        let at_alpha = direct_abscissa(Variant::Extended, alpha, wbar, AbscissaMethod::Qpmr);
        assert!((a - at_alpha).abs() < 1e-6 * (1.0 + a.abs()));
        // A scan finer than the optimiser's own finds nothing lower (up to the scan's reach).
        let best_scan = (0..=80)
            .map(|k| {
                direct_abscissa(
                    Variant::Extended,
                    0.025 * k as f64,
                    wbar,
                    AbscissaMethod::Spectral,
                )
            })
            .fold(f64::INFINITY, f64::min);
        assert!(
            a <= best_scan + 1e-9,
            "wbar {wbar}: {a} vs scan {best_scan}"
        );
    }
}
