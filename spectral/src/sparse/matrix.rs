//! A real sparse matrix in compressed-column (CSC) form.

use crate::error::SpectralError;

/// A real `rows x cols` matrix in compressed-column form: the entries of column `j` are
/// `values[col_ptr[j]..col_ptr[j + 1]]` in rows `row_idx[..]` (strictly increasing within a
/// column; no explicit zeros are dropped, duplicates are summed at construction).
#[derive(Debug, Clone, PartialEq)]
pub struct SparseMatrix {
    rows: usize,
    cols: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
}

impl SparseMatrix {
    /// Builds the matrix from `(row, col, value)` triplets (0-based); duplicates are summed.
    ///
    /// `what` names the matrix in errors (for instance `"a0"`).
    ///
    /// # Errors
    /// [`SpectralError::IndexOutOfRange`] for an index outside the matrix (naming the entry's
    /// position in `entries`), [`SpectralError::NonFinite`] for a NaN or infinite value.
    pub fn from_triplets(
        what: &str,
        rows: usize,
        cols: usize,
        entries: &[(usize, usize, f64)],
    ) -> Result<Self, SpectralError> {
        for (k, &(i, j, v)) in entries.iter().enumerate() {
            if i >= rows || j >= cols {
                return Err(SpectralError::IndexOutOfRange {
                    what: format!("{what} entry {k}"),
                    row: i,
                    col: j,
                    rows,
                    cols,
                });
            }
            crate::error::check_finite(|| format!("{what} entry {k} ({i}, {j})"), v)?;
        }
        let mut order: Vec<usize> = (0..entries.len()).collect();
        order.sort_unstable_by_key(|&k| (entries[k].1, entries[k].0));
        let mut col_ptr = vec![0usize; cols + 1];
        let mut row_idx = Vec::with_capacity(entries.len());
        let mut values: Vec<f64> = Vec::with_capacity(entries.len());
        let mut last: Option<(usize, usize)> = None;
        for k in order {
            let (i, j, v) = entries[k];
            if last == Some((i, j)) {
                *values.last_mut().expect("a previous entry") += v;
            } else {
                row_idx.push(i);
                values.push(v);
                col_ptr[j + 1] += 1;
                last = Some((i, j));
            }
        }
        for j in 0..cols {
            col_ptr[j + 1] += col_ptr[j];
        }
        Ok(Self {
            rows,
            cols,
            col_ptr,
            row_idx,
            values,
        })
    }

    /// The matrix of a dense column-major array (`data[i + j rows]`), keeping the non-zeros.
    pub fn from_dense_column_major(rows: usize, cols: usize, data: &[f64]) -> Self {
        let mut col_ptr = Vec::with_capacity(cols + 1);
        let mut row_idx = Vec::new();
        let mut values = Vec::new();
        col_ptr.push(0);
        for j in 0..cols {
            for i in 0..rows {
                let v = data[i + j * rows];
                if v != 0.0 {
                    row_idx.push(i);
                    values.push(v);
                }
            }
            col_ptr.push(row_idx.len());
        }
        Self {
            rows,
            cols,
            col_ptr,
            row_idx,
            values,
        }
    }

    /// The `n x n` identity.
    pub fn identity(n: usize) -> Self {
        Self {
            rows: n,
            cols: n,
            col_ptr: (0..=n).collect(),
            row_idx: (0..n).collect(),
            values: vec![1.0; n],
        }
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.values.len()
    }

    /// Column pointers (`cols + 1` of them).
    pub fn col_ptr(&self) -> &[usize] {
        &self.col_ptr
    }

    /// Row indices of the stored entries, column by column.
    pub fn row_idx(&self) -> &[usize] {
        &self.row_idx
    }

    /// Values of the stored entries, column by column.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The stored entries as `(row, col, value)`, column by column.
    pub fn triplets(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        (0..self.cols).flat_map(move |j| {
            (self.col_ptr[j]..self.col_ptr[j + 1])
                .map(move |p| (self.row_idx[p], j, self.values[p]))
        })
    }

    /// True when no entry is stored.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// `y += alpha A x`.
    pub fn mul_add(&self, alpha: f64, x: &[f64], y: &mut [f64]) {
        for (j, &xj) in x.iter().enumerate().take(self.cols) {
            let a = alpha * xj;
            if a == 0.0 {
                continue;
            }
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                y[self.row_idx[p]] += a * self.values[p];
            }
        }
    }

    /// The dense column-major array of the matrix.
    pub fn to_dense_column_major(&self) -> Vec<f64> {
        let mut d = vec![0.0; self.rows * self.cols];
        for (i, j, v) in self.triplets() {
            d[i + j * self.rows] += v;
        }
        d
    }

    /// The induced 1-norm (largest column sum of magnitudes).
    pub fn norm_1(&self) -> f64 {
        (0..self.cols)
            .map(|j| {
                self.values[self.col_ptr[j]..self.col_ptr[j + 1]]
                    .iter()
                    .map(|v| v.abs())
                    .sum::<f64>()
            })
            .fold(0.0, f64::max)
    }

    /// The induced infinity-norm (largest row sum of magnitudes).
    pub fn norm_inf(&self) -> f64 {
        let mut sums = vec![0.0; self.rows];
        for (i, _, v) in self.triplets() {
            sums[i] += v.abs();
        }
        sums.into_iter().fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triplets_sum_duplicates_and_sort_rows() {
        let a = SparseMatrix::from_triplets(
            "a",
            3,
            3,
            &[(2, 0, 1.0), (0, 0, 2.0), (2, 0, 0.5), (1, 2, -1.0)],
        )
        .unwrap();
        assert_eq!(a.nnz(), 3);
        assert_eq!(a.col_ptr(), &[0, 2, 2, 3]);
        assert_eq!(a.row_idx(), &[0, 2, 1]);
        assert_eq!(a.values(), &[2.0, 1.5, -1.0]);
        let d = a.to_dense_column_major();
        assert_eq!(d, vec![2.0, 0.0, 1.5, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0]);
        let mut y = vec![0.0; 3];
        a.mul_add(2.0, &[1.0, 10.0, 100.0], &mut y);
        assert_eq!(y, vec![4.0, -200.0, 3.0]);
        assert_eq!(a.norm_1(), 3.5);
        assert_eq!(a.norm_inf(), 2.0);
    }

    #[test]
    fn bad_entries_are_named() {
        let e = SparseMatrix::from_triplets("a0", 2, 2, &[(0, 0, 1.0), (0, 2, 1.0)]).unwrap_err();
        assert!(e.to_string().contains("a0 entry 1"), "{e}");
        let e = SparseMatrix::from_triplets("a1", 2, 2, &[(1, 1, f64::NAN)]).unwrap_err();
        assert!(e.to_string().contains("a1 entry 0"), "{e}");
    }
}
