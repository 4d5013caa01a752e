//! Compressed-sparse-column layouts built once from triplet patterns.

/// A fixed CSC sparsity layout (values live elsewhere).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct CscLayout {
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// Column pointers (length cols + 1).
    pub colptr: Vec<usize>,
    /// Row index of each stored entry.
    pub rowval: Vec<usize>,
}

impl CscLayout {
    /// Builds the layout of `entries` (row, col), merging duplicates. Returns the layout
    /// and, for each input entry, the index of its stored value.
    pub fn from_entries(
        rows: usize,
        cols: usize,
        entries: &[(usize, usize)],
    ) -> (Self, Vec<usize>) {
        let mut order: Vec<usize> = (0..entries.len()).collect();
        order.sort_by_key(|&k| (entries[k].1, entries[k].0));
        let mut colptr = vec![0usize; cols + 1];
        let mut rowval = Vec::with_capacity(entries.len());
        let mut position = vec![0usize; entries.len()];
        let mut last: Option<(usize, usize)> = None;
        for &k in &order {
            let (r, c) = entries[k];
            if last != Some((r, c)) {
                rowval.push(r);
                colptr[c + 1] += 1;
                last = Some((r, c));
            }
            position[k] = rowval.len() - 1;
        }
        for c in 0..cols {
            colptr[c + 1] += colptr[c];
        }
        (
            CscLayout {
                rows,
                cols,
                colptr,
                rowval,
            },
            position,
        )
    }

    /// Storage index of entry (row, col), if present.
    pub fn position(&self, row: usize, col: usize) -> Option<usize> {
        let range = self.colptr[col]..self.colptr[col + 1];
        self.rowval[range.clone()]
            .binary_search(&row)
            .ok()
            .map(|k| range.start + k)
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.rowval.len()
    }

    /// (row, col) of every stored entry, in storage order.
    pub fn entries(&self) -> Vec<(usize, usize)> {
        let mut out = Vec::with_capacity(self.nnz());
        for c in 0..self.cols {
            for k in self.colptr[c]..self.colptr[c + 1] {
                out.push((self.rowval[k], c));
            }
        }
        out
    }

    /// The same layout with `extra` empty columns appended.
    pub fn with_empty_columns(&self, extra: usize) -> Self {
        let mut colptr = self.colptr.clone();
        let last = *colptr.last().unwrap_or(&0);
        colptr.extend(std::iter::repeat_n(last, extra));
        CscLayout {
            rows: self.rows + extra,
            cols: self.cols + extra,
            colptr,
            rowval: self.rowval.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duplicates_merge_and_columns_sort() {
        let entries = [(1, 1), (0, 0), (0, 1), (1, 1)];
        let (layout, pos) = CscLayout::from_entries(2, 2, &entries);
        assert_eq!(layout.colptr, vec![0, 1, 3]);
        assert_eq!(layout.rowval, vec![0, 0, 1]);
        assert_eq!(pos, vec![2, 0, 1, 2]);
        assert_eq!(layout.entries(), vec![(0, 0), (0, 1), (1, 1)]);
    }
}
