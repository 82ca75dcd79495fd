//! The repository runs from a clone: no tracked file names a sibling checkout (the shared folder
//! beside the repository) or an absolute path of a developer's machine (a home directory, a work
//! or temporary folder, or the folder this checkout lives in).
//!
//! In a git checkout the files are those of `git ls-files`; otherwise (an unpacked crate, a
//! source archive) every file under the package root except build output and version-control
//! folders.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Fragments that only a machine-specific reference contains. Split so that this file does not
/// match itself.
fn needles() -> Vec<String> {
    let mut n: Vec<String> = [
        ["..", "/shared"],
        ["/wo", "rk/"],
        ["/ho", "me/"],
        ["/ro", "ot/"],
        ["/Us", "ers/"],
        ["/t", "mp/"],
        ["/m", "nt/"],
        ["C:", "\\Users"],
    ]
    .iter()
    .map(|p| p.concat())
    .collect();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // This checkout's own location, and the folder holding it.
    for p in [Some(root), root.parent()].into_iter().flatten() {
        let s = p.display().to_string();
        if s.len() > 1 {
            n.push(s);
        }
    }
    n.push(std::env::temp_dir().display().to_string());
    n.retain(|s| s.len() > 1);
    n
}

fn git_files(root: &Path) -> Option<Vec<PathBuf>> {
    let inside = Command::new("git")
        .args(["rev-parse", "--show-toplevel"])
        .current_dir(root)
        .output()
        .ok()?;
    if !inside.status.success() {
        return None;
    }
    let out = Command::new("git")
        .args(["ls-files", "-z"])
        .current_dir(root)
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    Some(
        out.stdout
            .split(|&b| b == 0)
            .filter(|p| !p.is_empty())
            .map(|p| root.join(String::from_utf8_lossy(p).as_ref()))
            .collect(),
    )
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        let name = e.file_name().to_string_lossy().to_string();
        if p.is_dir() {
            if !matches!(
                name.as_str(),
                "target" | ".git" | ".venv" | "figures-out" | "out"
            ) {
                walk(&p, out);
            }
        } else {
            out.push(p);
        }
    }
}

/// Which files name a needle, with the line.
fn offenders(files: &[PathBuf], needles: &[String]) -> Vec<String> {
    let mut bad = Vec::new();
    for f in files {
        let Ok(bytes) = std::fs::read(f) else {
            continue;
        };
        let Ok(text) = String::from_utf8(bytes) else {
            continue; // PNGs, the font
        };
        for (i, line) in text.lines().enumerate() {
            // A shebang and the Debian licence text's system paths are not this machine's.
            if line.starts_with("#!") {
                continue;
            }
            for n in needles {
                if line.contains(n.as_str()) {
                    bad.push(format!("{}:{}: `{n}`", f.display(), i + 1));
                }
            }
        }
    }
    bad
}

#[test]
fn no_tracked_file_names_a_sibling_checkout_or_an_absolute_path() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // An unpacked crate inside another checkout (target/package/) is not tracked there: walk it.
    let files = git_files(root)
        .filter(|f| f.iter().any(|p| p.ends_with("Cargo.toml")))
        .unwrap_or_else(|| {
            let mut v = Vec::new();
            walk(root, &mut v);
            v
        });
    assert!(
        files.iter().any(|f| f.ends_with("Cargo.toml")),
        "no files found under {}",
        root.display()
    );
    let bad = offenders(&files, &needles());
    assert!(
        bad.is_empty(),
        "machine-specific paths:\n{}",
        bad.join("\n")
    );
}

#[test]
fn the_check_finds_what_it_looks_for() {
    let dir = std::env::temp_dir().join(format!("dde-self-contained-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("note.md");
    let home = ["/ho", "me/someone/.venv/bin/python"].concat();
    std::fs::write(&f, format!("clean line\nrun {home}\n")).unwrap();
    let shared = dir.join("shared.md");
    std::fs::write(&shared, ["see ..", "/shared/design.md"].concat()).unwrap();
    let mut files = Vec::new();
    walk(&dir, &mut files);
    let bad = offenders(&files, &needles());
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(bad.len(), 2, "{bad:?}");
    assert!(bad.iter().any(|b| b.contains("note.md:2")));
}
