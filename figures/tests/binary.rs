//! The `figures` binary: outputs, selection, and CSVs that hold the numbers drawn.

use std::process::Command;

fn figures(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_figures"))
        .args(args)
        .output()
        .expect("figures runs")
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("figures-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn only_writes_exactly_the_three_files() {
    let dir = temp_dir("only");
    let out = figures(&["--only", "tuning", "--out", dir.to_str().unwrap()]);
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
    assert_eq!(names, ["tuning.csv", "tuning.png", "tuning.svg"]);
    let png = std::fs::read(dir.join("tuning.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let svg = std::fs::read_to_string(dir.join("tuning.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("normalised frequency"));
}

#[test]
fn unknown_figure_is_an_error() {
    let out = figures(&[
        "--only",
        "fig99",
        "--out",
        temp_dir("unknown").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("fig99") && err.contains("tuning"), "{err}");
}

#[test]
fn tuning_csv_holds_the_classical_gain_from_eq_4() {
    let fig = (figures::registry()
        .into_iter()
        .find(|e| e.name == "tuning")
        .unwrap()
        .build)()
    .unwrap();
    let csv = fig.csv().unwrap();
    let (ka, ba, ja) = (320.0f64, 0.01f64, 0.009f64);
    let wn = (ka / ja).sqrt();
    let mut checked = 0;
    let first_panel = fig.panels[0].title.clone();
    for record in csv::Reader::from_reader(csv.as_bytes()).records() {
        let cols = record.unwrap();
        if cols[0] == first_panel && cols[1].starts_with("classical g") {
            let wbar: f64 = cols[2].parse().unwrap();
            let g: f64 = cols[3].parse().unwrap();
            let w = wbar * wn;
            let expected = ((ba * w).powi(2) + (ka - ja * w * w).powi(2)).sqrt() / w;
            assert!(
                (g - expected).abs() <= 1e-12 * expected,
                "wbar {wbar}: {g} vs {expected}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 541);
}

#[test]
fn work_precision_reads_jitcdde_csv_and_measures_every_integrator() {
    use figures::figs::work_precision::{error, jitcdde_rows, measure, reference};
    let rows = jitcdde_rows().unwrap();
    assert_eq!(rows.len(), 7);
    assert_eq!(rows[0].0, 1e-6);
    assert_eq!(rows[6].0, 1e-12);
    assert!(rows.iter().all(|r| r.1 > 0.0 && r.2 > 0.0));
    assert_eq!(error(&reference().unwrap().state), 0.0);
    let points = measure(1).unwrap();
    for name in integrators::INTEGRATOR_NAMES {
        let p: Vec<_> = points.iter().filter(|p| p.method == *name).collect();
        assert!(p.len() >= 9, "{name}");
        // The loosest setting is far from the reference, the tightest within 1e-9 of it.
        assert!(p[0].error > 1e-8, "{name}: {:?}", p[0]);
        assert!(p[p.len() - 1].error < 1e-9, "{name}: {:?}", p[p.len() - 1]);
        assert!(p.iter().all(|q| q.seconds > 0.0 && q.steps > 0));
        // Tighter settings take more steps.
        assert!(p.windows(2).all(|w| w[1].steps >= w[0].steps), "{name}");
    }
}

#[test]
fn a_failed_write_names_the_file_exits_1_and_leaves_no_partial_file() {
    // `tuning.png` is a non-empty directory: the PNG cannot be renamed into place.
    let dir = temp_dir("failed-write");
    std::fs::create_dir_all(dir.join("tuning.png").join("keep")).unwrap();
    let out = figures(&["--only", "tuning", "--out", dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("tuning.png"), "{stderr}");
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    // The SVG before it is complete; no temporary file is left behind.
    assert!(names.iter().all(|n| !n.contains("tmp")), "{names:?}");
    assert!(names.contains(&"tuning.svg".to_string()), "{names:?}");
    assert!(!names.contains(&"tuning.csv".to_string()), "{names:?}");
}

#[test]
fn write_atomically_keeps_the_old_file_when_the_writer_fails() {
    let dir = temp_dir("atomic");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("data.csv");
    std::fs::write(&path, "old,complete\n").unwrap();
    let r = figures::plot::write_atomically(&path, |tmp| {
        std::fs::write(tmp, "new,trunc").unwrap();
        Err(figures::FigureError::Io(
            String::new(),
            std::io::Error::new(std::io::ErrorKind::StorageFull, "disk full"),
        ))
    });
    let e = r.unwrap_err();
    assert!(e.to_string().contains("data.csv"), "{e}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "old,complete\n");
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        1,
        "no temporary left"
    );
    figures::plot::write_atomically(&path, |tmp| {
        std::fs::write(tmp, "new,complete\n")
            .map_err(|e| figures::FigureError::Io(String::new(), e))
    })
    .unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "new,complete\n");
}

#[test]
fn default_output_is_figures_out_in_the_current_directory_and_docs_are_left_alone() {
    let cwd = temp_dir("default-out");
    std::fs::create_dir_all(&cwd).unwrap();
    let docs_png =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/figures/fig3.png");
    let before = std::fs::read(&docs_png).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_figures"))
        .current_dir(&cwd)
        .args(["--only", "tuning"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(cwd.join("figures-out").join("tuning.png").is_file());
    assert_eq!(std::fs::read(&docs_png).unwrap(), before);
    // --update-docs needs the repository's docs/figures in the current directory.
    let out = Command::new(env!("CARGO_BIN_EXE_figures"))
        .current_dir(&cwd)
        .args(["--update-docs"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--update-docs"));
    std::fs::create_dir_all(cwd.join("docs/figures")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_figures"))
        .current_dir(&cwd)
        .args(["--update-docs", "--only", "fig3"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "fig4 ... fig8 would be stale");
    let _ = std::fs::remove_dir_all(&cwd);
}

/// The README's table of figures has a row for every figure that `figures --list` prints.
#[test]
fn readme_lists_every_figure() {
    let readme = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../README.md"),
    )
    .unwrap();
    let listed = figures(&["--list"]);
    assert!(listed.status.success());
    let names: Vec<String> = String::from_utf8_lossy(&listed.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect();
    assert_eq!(names.len(), figures::registry().len());
    for name in names {
        let row = format!("| `{name}`");
        let in_group = readme
            .lines()
            .any(|l| l.starts_with('|') && l.contains(&format!("`{name}`")));
        assert!(
            readme.contains(&row) || in_group,
            "README has no row for {name}"
        );
    }
}
