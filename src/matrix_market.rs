//! A reader of Matrix Market coordinate files (`.mtx`), for the sparse matrices of problem
//! files (`a0 = { file = "a0.mtx" }`, `docs/cli.md`, "Sparse matrices").
//!
//! Accepted: the header `%%MatrixMarket matrix coordinate real|integer general|symmetric|
//! skew-symmetric` (case-insensitive), `%` comment lines and blank lines, the size line
//! `ROWS COLS ENTRIES`, then exactly `ENTRIES` lines `I J VALUE` with 1-based indices. A
//! symmetric file stores the lower triangle (`I >= J`) and each off-diagonal entry is mirrored;
//! a skew-symmetric one the strict lower triangle, mirrored with the opposite sign. Refused
//! with the file and the line: `pattern` (no values: nothing to put in a matrix of a delay
//! system), `complex` and `hermitian`, the dense `array` format, indices out of range, an entry
//! above the diagonal of a symmetric file (it would be counted twice), non-finite values, and
//! too few or too many entries.
//!
//! Why not a crate: of the readers on crates.io, `matrix-market-rs` declares no licence,
//! `nalgebra-sparse`'s `io` feature brings `pest` and its derive macros (and a second sparse
//! matrix type), `sprs` brings `ndarray`, `alga` and more; none reports the line of a bad
//! entry, which the problem-file contract asks for. The format is a header and lines of three
//! numbers: 200 lines here, no dependency.

use std::path::{Path, PathBuf};

/// The entries of a Matrix Market file, 0-based, symmetric parts mirrored.
#[derive(Debug, Clone, PartialEq)]
pub struct MatrixMarket {
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// `(row, col, value)`, 0-based, in file order (a mirrored entry right after its original);
    /// duplicates are kept (the sparse matrix sums them).
    pub entries: Vec<(usize, usize, f64)>,
}

/// A Matrix Market file that cannot be read or is malformed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{}: {message}", file.display(), line.map(|l| format!(" line {l}")).unwrap_or_default())]
pub struct MatrixMarketError {
    /// The file.
    pub file: PathBuf,
    /// The 1-based line, where the error is on one.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

/// Largest number of rows or columns read (a size line of `10^12` is an error, not an
/// allocation).
pub const MAX_DIM: usize = 10_000_000;

#[derive(Clone, Copy, PartialEq)]
enum Symmetry {
    General,
    Symmetric,
    Skew,
}

/// Reads a Matrix Market coordinate file.
///
/// # Errors
/// A [`MatrixMarketError`] naming the file and, for a malformed line, the line.
pub fn read(path: &Path) -> Result<MatrixMarket, MatrixMarketError> {
    let text = std::fs::read_to_string(path).map_err(|e| MatrixMarketError {
        file: path.to_path_buf(),
        line: None,
        message: format!("cannot read: {e}"),
    })?;
    parse(&text, path)
}

/// Parses the text of a Matrix Market coordinate file; `path` is used in errors.
///
/// # Errors
/// As [`read`].
pub fn parse(text: &str, path: &Path) -> Result<MatrixMarket, MatrixMarketError> {
    let err = |line: usize, message: String| MatrixMarketError {
        file: path.to_path_buf(),
        line: Some(line),
        message,
    };
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let (_, header) = lines
        .next()
        .ok_or_else(|| err(1, "the file is empty".into()))?;
    let words: Vec<String> = header
        .split_whitespace()
        .map(str::to_ascii_lowercase)
        .collect();
    if words.first().map(String::as_str) != Some("%%matrixmarket") || words.len() != 5 {
        return Err(err(
            1,
            format!(
                "expected the header `%%MatrixMarket matrix coordinate real general`, found `{}`",
                header.trim()
            ),
        ));
    }
    if words[1] != "matrix" {
        return Err(err(
            1,
            format!("object `{}`: only `matrix` is read", words[1]),
        ));
    }
    match words[2].as_str() {
        "coordinate" => {}
        "array" => {
            return Err(err(
                1,
                "format `array` (dense) is not read: write the matrix as `coordinate`, or as dense rows in the problem file".into(),
            ))
        }
        other => return Err(err(1, format!("format `{other}`: expected `coordinate`"))),
    }
    match words[3].as_str() {
        "real" | "integer" => {}
        "pattern" => {
            return Err(err(
                1,
                "field `pattern` has no values: a matrix of a delay system needs `real` or `integer` entries".into(),
            ))
        }
        other => {
            return Err(err(
                1,
                format!("field `{other}`: only `real` and `integer` are read (the matrices of a delay system are real)"),
            ))
        }
    }
    let symmetry = match words[4].as_str() {
        "general" => Symmetry::General,
        "symmetric" => Symmetry::Symmetric,
        "skew-symmetric" => Symmetry::Skew,
        other => {
            return Err(err(
                1,
                format!("symmetry `{other}`: expected `general`, `symmetric` or `skew-symmetric`"),
            ))
        }
    };
    let mut content = lines.filter(|(_, l)| {
        let t = l.trim_start();
        !t.is_empty() && !t.starts_with('%')
    });
    let last_line = text.lines().count().max(1);
    let (size_no, size_line) = content.next().ok_or_else(|| {
        err(
            last_line,
            "the size line `ROWS COLS ENTRIES` is missing".into(),
        )
    })?;
    let size: Vec<&str> = size_line.split_whitespace().collect();
    let count = |s: &str, what: &str| -> Result<usize, MatrixMarketError> {
        s.parse::<usize>().map_err(|_| {
            err(
                size_no,
                format!("{what} `{s}` is not a non-negative integer"),
            )
        })
    };
    if size.len() != 3 {
        return Err(err(
            size_no,
            format!(
                "expected the size line `ROWS COLS ENTRIES`, found `{}`",
                size_line.trim()
            ),
        ));
    }
    let rows = count(size[0], "ROWS")?;
    let cols = count(size[1], "COLS")?;
    let nnz = count(size[2], "ENTRIES")?;
    if rows == 0 || cols == 0 || rows > MAX_DIM || cols > MAX_DIM {
        return Err(err(
            size_no,
            format!("a {rows} x {cols} matrix: each size must be between 1 and {MAX_DIM}"),
        ));
    }
    if symmetry != Symmetry::General && rows != cols {
        return Err(err(
            size_no,
            format!("a symmetric or skew-symmetric matrix must be square, not {rows} x {cols}"),
        ));
    }
    // Bounded by the text: an entry line takes at least 6 bytes.
    let capacity = nnz.min(text.len() / 6 + 1);
    let mut entries = Vec::with_capacity(if symmetry == Symmetry::General {
        capacity
    } else {
        2 * capacity
    });
    let mut read = 0usize;
    for (no, line) in content {
        if read == nnz {
            return Err(err(
                no,
                format!("more entries than the {nnz} of the size line"),
            ));
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.len() != 3 {
            return Err(err(
                no,
                format!(
                    "expected an entry `I J VALUE`, found `{}` ({} fields)",
                    line.trim(),
                    fields.len()
                ),
            ));
        }
        let index = |s: &str, what: &str, size: usize| -> Result<usize, MatrixMarketError> {
            match s.parse::<usize>() {
                Ok(v) if (1..=size).contains(&v) => Ok(v - 1),
                Ok(v) => Err(err(
                    no,
                    format!("{what} index {v} is out of range 1..={size} (indices are 1-based)"),
                )),
                Err(_) => Err(err(
                    no,
                    format!("{what} index `{s}` is not a positive integer"),
                )),
            }
        };
        let i = index(fields[0], "row", rows)?;
        let j = index(fields[1], "column", cols)?;
        let v: f64 = fields[2]
            .parse()
            .map_err(|_| err(no, format!("value `{}` is not a number", fields[2])))?;
        if !v.is_finite() {
            return Err(err(no, format!("value {v} is not finite")));
        }
        match symmetry {
            Symmetry::General => entries.push((i, j, v)),
            Symmetry::Symmetric | Symmetry::Skew => {
                if i < j {
                    return Err(err(
                        no,
                        format!(
                            "entry ({}, {}) is above the diagonal: a symmetric file stores the lower triangle only",
                            i + 1,
                            j + 1
                        ),
                    ));
                }
                if i == j && symmetry == Symmetry::Skew {
                    if v != 0.0 {
                        return Err(err(
                            no,
                            format!("diagonal entry ({0}, {0}) = {v} of a skew-symmetric matrix must be 0", i + 1),
                        ));
                    }
                    read += 1;
                    continue;
                }
                entries.push((i, j, v));
                if i != j {
                    let mirrored = if symmetry == Symmetry::Skew { -v } else { v };
                    entries.push((j, i, mirrored));
                }
            }
        }
        read += 1;
    }
    if read < nnz {
        return Err(err(
            last_line,
            format!("the file ends after {read} of the {nnz} entries of the size line"),
        ));
    }
    Ok(MatrixMarket {
        rows,
        cols,
        entries,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(text: &str) -> Result<MatrixMarket, MatrixMarketError> {
        parse(text, Path::new("m.mtx"))
    }

    #[test]
    fn general_and_symmetric_files() {
        let m = p("%%MatrixMarket matrix coordinate real general\n% a comment\n\n2 3 3\n1 1 1.5\n2 3 -2e-1\n1 1 1\n")
            .unwrap();
        assert_eq!((m.rows, m.cols), (2, 3));
        assert_eq!(m.entries, vec![(0, 0, 1.5), (1, 2, -0.2), (0, 0, 1.0)]);
        let s = p("%%MatrixMarket matrix coordinate integer symmetric\n2 2 2\n1 1 4\n2 1 -1\n")
            .unwrap();
        assert_eq!(s.entries, vec![(0, 0, 4.0), (1, 0, -1.0), (0, 1, -1.0)]);
        let k = p("%%matrixmarket MATRIX Coordinate real skew-symmetric\n2 2 1\n2 1 3\n").unwrap();
        assert_eq!(k.entries, vec![(1, 0, 3.0), (0, 1, -3.0)]);
    }

    #[test]
    fn errors_name_the_line() {
        let cases = [
            (
                "%%MatrixMarket matrix coordinate pattern general\n2 2 1\n1 1\n",
                "line 1",
                "pattern",
            ),
            (
                "%%MatrixMarket matrix array real general\n2 2\n1\n2\n3\n4\n",
                "line 1",
                "array",
            ),
            (
                "%%MatrixMarket matrix coordinate complex general\n",
                "line 1",
                "complex",
            ),
            ("hello\n", "line 1", "header"),
            (
                "%%MatrixMarket matrix coordinate real general\n2 2 1\n3 1 1.0\n",
                "line 3",
                "row index 3",
            ),
            (
                "%%MatrixMarket matrix coordinate real general\n2 2 1\n0 1 1.0\n",
                "line 3",
                "row index 0",
            ),
            (
                "%%MatrixMarket matrix coordinate real general\n2 2 1\n1 1 nan\n",
                "line 3",
                "not finite",
            ),
            (
                "%%MatrixMarket matrix coordinate real general\n2 2 1\n1 1 x\n",
                "line 3",
                "not a number",
            ),
            (
                "%%MatrixMarket matrix coordinate real general\n2 2 2\n1 1 1\n",
                "line 3",
                "after 1 of the 2",
            ),
            (
                "%%MatrixMarket matrix coordinate real general\n2 2 1\n1 1 1\n2 2 2\n",
                "line 4",
                "more entries",
            ),
            (
                "%%MatrixMarket matrix coordinate real symmetric\n2 2 1\n1 2 1\n",
                "line 3",
                "above the diagonal",
            ),
            (
                "%%MatrixMarket matrix coordinate real general\n2 -2 1\n",
                "line 2",
                "COLS",
            ),
            (
                "%%MatrixMarket matrix coordinate real general\n",
                "line 1",
                "size line",
            ),
        ];
        for (text, line, what) in cases {
            let e = p(text).unwrap_err().to_string();
            assert!(e.contains("m.mtx"), "{e}");
            assert!(e.contains(line), "{text}: {e}");
            assert!(e.contains(what), "{text}: {e}");
        }
        let e = read(Path::new("/nonexistent/a0.mtx"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("/nonexistent/a0.mtx: cannot read"), "{e}");
    }
}
