//! LDL' factorization of a symmetric matrix whose sparsity pattern never changes, with its
//! elimination program computed once.
//!
//! The predicted-active-set solver refactorizes one KKT pattern up to a hundred times per
//! solve (every working set and every inertia-correction shift; docs/sqp.md). QDLDL
//! (Clarabel's LDL') recomputes, at every factorization, each row's nonzero pattern by
//! walking the elimination tree, which on these banded matrices costs several times the
//! arithmetic itself. Here the symbolic part of QDLDL's up-looking algorithm (Davis,
//! *Direct Methods for Sparse Linear Systems*, SIAM 2006, Ch. 4) runs once and records, for
//! every row k of L, which columns it updates and where each value goes; the numeric
//! factorization then replays that program. The arithmetic is QDLDL's, in QDLDL's order, so the factors and
//! solutions are the same bit for bit (tested against QDLDL below).

use crate::csc_layout::CscLayout;

/// Pivot tolerance of the forced signs (QDLDL's `regularize_eps`): a pivot `d` with
/// `d * sign < 1e-12` has the wrong sign.
const SIGN_TOLERANCE: f64 = 1e-12;

/// Why a numeric factorization stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum LdlFailure {
    /// A pivot is exactly zero.
    ZeroPivot,
    /// A pivot has the wrong sign (or is below 1e-12 in magnitude) for forced signs.
    WrongSign,
}

/// The elimination program of one pattern and the numeric factors `P K P' = L D L'`.
#[derive(Debug, Clone)]
pub(crate) struct StaticLdl {
    /// Elimination order: pivot i is the original row/column `perm[i]`.
    perm: Vec<usize>,
    /// For pivot k: the input value of its diagonal, if the pattern has one.
    diagonal_source: Vec<Option<usize>>,
    /// For pivot k, `scatter[scatter_start[k]..scatter_start[k + 1]]`: (row of the permuted
    /// upper triangle above k, input value index), in QDLDL's order.
    scatter_start: Vec<usize>,
    scatter: Vec<(usize, usize)>,
    /// For pivot k, `elimination[elimination_start[k]..elimination_start[k + 1]]`: (column c
    /// of L that row k updates from, the start of column c, position of L(k, c)), in
    /// QDLDL's order.
    elimination_start: Vec<usize>,
    elimination: Vec<(usize, usize, usize)>,
    /// Length of the value arrays the pattern indexes.
    values_needed: usize,
    /// L's columns (strictly lower part, rows ascending) and values.
    l_start: Vec<usize>,
    l_row: Vec<usize>,
    l_value: Vec<f64>,
    /// D and its inverse, in pivot order.
    d: Vec<f64>,
    d_inverse: Vec<f64>,
    /// Work vectors (the sparse accumulator and the permuted right-hand side).
    accumulator: Vec<f64>,
    permuted: Vec<f64>,
}

impl StaticLdl {
    /// The elimination program of the upper-triangle pattern `k` in the order `perm`
    /// (pivot i is the original index `perm[i]`), as QDLDL's symbolic factorization.
    pub fn new(k: &CscLayout, perm: Vec<usize>) -> Self {
        let n = k.cols;
        let mut iperm = vec![0; n];
        for (i, &p) in perm.iter().enumerate() {
            iperm[p] = i;
        }
        let (p_start, p_row, p_source) = permuted_upper_triangle(k, &iperm);
        let (parent, column_counts) = elimination_tree(n, &p_start, &p_row);
        let mut l_start = vec![0; n + 1];
        for j in 0..n {
            l_start[j + 1] = l_start[j] + column_counts[j];
        }
        let mut l_row = vec![0; l_start[n]];
        let mut next_position = l_start[..n].to_vec();
        let mut marked = vec![false; n];
        let mut path = Vec::with_capacity(n);
        let mut pattern = Vec::with_capacity(n);
        let mut diagonal_source = vec![None; n];
        let (mut scatter_start, mut scatter) = (vec![0], Vec::new());
        let (mut elimination_start, mut elimination) = (vec![0], Vec::new());
        for kk in 0..n {
            pattern.clear();
            for e in p_start[kk]..p_start[kk + 1] {
                let b = p_row[e];
                if b == kk {
                    diagonal_source[kk] = Some(p_source[e]);
                    continue;
                }
                scatter.push((b, p_source[e]));
                if marked[b] {
                    continue;
                }
                // the unvisited part of b's path up the elimination tree, then reversed
                path.clear();
                marked[b] = true;
                path.push(b);
                let mut next = parent[b];
                while let Some(j) = next.filter(|&j| j < kk && !marked[j]) {
                    marked[j] = true;
                    path.push(j);
                    next = parent[j];
                }
                pattern.extend(path.iter().rev());
            }
            for &c in pattern.iter().rev() {
                let position = next_position[c];
                elimination.push((c, l_start[c], position));
                l_row[position] = kk;
                next_position[c] += 1;
                marked[c] = false;
            }
            scatter_start.push(scatter.len());
            elimination_start.push(elimination.len());
        }
        let nnz = l_start[n];
        Self {
            perm,
            diagonal_source,
            scatter_start,
            scatter,
            elimination_start,
            elimination,
            values_needed: k.rowval.len(),
            l_start,
            l_row,
            l_value: vec![0.0; nnz],
            d: vec![0.0; n],
            d_inverse: vec![0.0; n],
            accumulator: vec![0.0; n],
            permuted: vec![0.0; n],
        }
    }

    /// Numeric factorization of `values` (the pattern's value order). With `signs` (one
    /// per original row, +1 or -1) every pivot must have its row's sign; the number of
    /// positive pivots otherwise.
    pub fn factor(&mut self, values: &[f64], signs: Option<&[i8]>) -> Result<usize, LdlFailure> {
        let n = self.d.len();
        assert!(values.len() >= self.values_needed && signs.is_none_or(|s| s.len() == n));
        let mut positive = 0;
        let y = &mut self.accumulator;
        let ls = &mut self.l_value;
        let (mut scatter, mut update) = (0, 0);
        for k in 0..n {
            let mut dk = self.diagonal_source[k].map_or(0.0, |s| values[s]);
            // SAFETY: `new` builds every index below the length it indexes: scatter rows
            // and update columns below n = y.len() = d_inverse.len(), value indices below
            // values_needed (asserted above), L positions below nnz(L) = ls.len(), with
            // scatter_start and elimination_start nondecreasing up to their lists' lengths
            unsafe {
                let scatter_end = *self.scatter_start.get_unchecked(k + 1);
                while scatter < scatter_end {
                    let (b, s) = *self.scatter.get_unchecked(scatter);
                    *y.get_unchecked_mut(b) = *values.get_unchecked(s);
                    scatter += 1;
                }
                let update_end = *self.elimination_start.get_unchecked(k + 1);
                while update < update_end {
                    let (c, start, position) = *self.elimination.get_unchecked(update);
                    let yc = *y.get_unchecked(c);
                    for p in start..position {
                        *y.get_unchecked_mut(*self.l_row.get_unchecked(p)) -=
                            *ls.get_unchecked(p) * yc;
                    }
                    let l = yc * *self.d_inverse.get_unchecked(c);
                    *ls.get_unchecked_mut(position) = l;
                    dk -= yc * l;
                    *y.get_unchecked_mut(c) = 0.0;
                    update += 1;
                }
            }
            if let Some(signs) = signs {
                let sign = f64::from(signs[self.perm[k]]);
                // (row k's scatter entries are all cleared by its updates above, so the
                // accumulator is zero for the next factorization)
                if dk * sign < SIGN_TOLERANCE {
                    return Err(LdlFailure::WrongSign);
                }
            }
            if dk == 0.0 {
                return Err(LdlFailure::ZeroPivot);
            }
            if dk > 0.0 {
                positive += 1;
            }
            self.d[k] = dk;
            self.d_inverse[k] = dk.recip();
        }
        Ok(positive)
    }

    /// The pivots D (in elimination order) of the last factorization.
    pub fn pivots(&self) -> &[f64] {
        &self.d
    }

    /// Solves `K x = b` in place with the last factorization (QDLDL's permuted forward,
    /// diagonal and backward substitution).
    pub fn solve(&mut self, b: &mut [f64]) {
        let x = &mut self.permuted;
        for (xi, &p) in x.iter_mut().zip(&self.perm) {
            *xi = b[p];
        }
        let n = x.len();
        let (rows, ls, starts) = (&self.l_row, &self.l_value, &self.l_start);
        // SAFETY (both loops): l_start is nondecreasing up to nnz(L), and every row index
        // of L is below n = x.len() (set in `new` from pivot indices)
        unsafe {
            for i in 0..n {
                let xi = *x.get_unchecked(i);
                for p in *starts.get_unchecked(i)..*starts.get_unchecked(i + 1) {
                    *x.get_unchecked_mut(*rows.get_unchecked(p)) -= *ls.get_unchecked(p) * xi;
                }
            }
            for i in (0..n).rev() {
                let mut s = 0.0;
                for p in *starts.get_unchecked(i)..*starts.get_unchecked(i + 1) {
                    s += *ls.get_unchecked(p) * *x.get_unchecked(*rows.get_unchecked(p));
                }
                let xi = x.get_unchecked_mut(i);
                *xi *= *self.d_inverse.get_unchecked(i);
                *xi -= s;
            }
        }
        for (xi, &p) in x.iter().zip(&self.perm) {
            b[p] = *xi;
        }
    }
}

/// The upper triangle of `P K P'` (`iperm[i]` the new index of i): column starts, rows and
/// the input value index of each entry, in the order QDLDL's `permute_symmetric` stores them
/// (input columns ascending, then input entries ascending).
fn permuted_upper_triangle(k: &CscLayout, iperm: &[usize]) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
    let n = k.cols;
    let target = |row: usize, col: usize| {
        let (r, c) = (iperm[row], iperm[col]);
        (r.min(c), r.max(c))
    };
    let mut start = vec![0; n + 1];
    for col in 0..n {
        for &row in &k.rowval[k.colptr[col]..k.colptr[col + 1]] {
            if row <= col {
                start[target(row, col).1 + 1] += 1;
            }
        }
    }
    for j in 0..n {
        start[j + 1] += start[j];
    }
    let mut next = start[..n].to_vec();
    let mut rows = vec![0; start[n]];
    let mut source = vec![0; start[n]];
    for col in 0..n {
        for e in k.colptr[col]..k.colptr[col + 1] {
            let row = k.rowval[e];
            if row <= col {
                let (r, c) = target(row, col);
                rows[next[c]] = r;
                source[next[c]] = e;
                next[c] += 1;
            }
        }
    }
    (start, rows, source)
}

/// Elimination tree (parent of each column, `None` at a root) and the number of entries
/// of each column of L below the diagonal, as QDLDL's `_etree`.
fn elimination_tree(n: usize, start: &[usize], rows: &[usize]) -> (Vec<Option<usize>>, Vec<usize>) {
    let mut parent = vec![None; n];
    let mut counts = vec![0; n];
    let mut visited = vec![usize::MAX; n];
    for j in 0..n {
        visited[j] = j;
        for &first in &rows[start[j]..start[j + 1]] {
            let mut i = first;
            while visited[i] != j {
                if parent[i].is_none() {
                    parent[i] = Some(j);
                }
                counts[i] += 1;
                visited[i] = j;
                i = parent[i].expect("set above");
            }
        }
    }
    (parent, counts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clarabel::algebra::CscMatrix;
    use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettings};

    /// A KKT-like quasi-definite matrix (upper triangle): a tridiagonal positive block of
    /// size `n`, `m` coupling rows with diagonal `-delta`.
    fn kkt(n: usize, m: usize, delta: f64, seed: u64) -> (CscLayout, Vec<f64>) {
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut entries = Vec::new();
        let mut values = Vec::new();
        for i in 0..n {
            entries.push((i, i));
            values.push(4.0 + next());
            if i + 1 < n {
                entries.push((i, i + 1));
                values.push(next());
            }
        }
        for r in 0..m {
            let row = n + r;
            for j in [r % n, (3 * r + 1) % n] {
                entries.push((j, row));
                values.push(1.0 + next());
            }
            entries.push((row, row));
            values.push(-delta);
        }
        let (layout, position) = CscLayout::from_entries(n + m, n + m, &entries);
        let mut v = vec![0.0; layout.rowval.len()];
        for (k, &p) in position.iter().enumerate() {
            v[p] += values[k];
        }
        (layout, v)
    }

    fn qdldl(
        layout: &CscLayout,
        values: &[f64],
        settings: QDLDLSettings<f64>,
    ) -> QDLDLFactorisation<f64> {
        let k = CscMatrix::new(
            layout.rows,
            layout.cols,
            layout.colptr.clone(),
            layout.rowval.clone(),
            values.to_vec(),
        );
        QDLDLFactorisation::new(&k, Some(settings)).expect("factorizable")
    }

    #[test]
    fn factors_and_solutions_equal_qdldl_bit_for_bit() {
        for seed in 1..6 {
            let (layout, values) = kkt(40, 25, 1e-8, seed);
            let n = layout.cols;
            let signs: Vec<i8> = (0..n).map(|i| if i < 40 { 1 } else { -1 }).collect();
            let mut reference = qdldl(
                &layout,
                &values,
                QDLDLSettings {
                    Dsigns: Some(signs.clone()),
                    ..QDLDLSettings::default()
                },
            );
            let mut ldl = StaticLdl::new(&layout, reference.perm.clone());
            let positive = ldl.factor(&values, Some(&signs)).expect("right signs");
            assert_eq!(positive, reference.positive_inertia());
            assert_eq!(reference.regularize_count(), 0);
            for (a, b) in ldl.pivots().iter().zip(&reference.D) {
                assert_eq!(a.to_bits(), b.to_bits());
            }
            let rhs: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
            let (mut x, mut y) = (rhs.clone(), rhs.clone());
            ldl.solve(&mut x);
            reference.solve(&mut y);
            for (a, b) in x.iter().zip(&y) {
                assert_eq!(a.to_bits(), b.to_bits());
            }
        }
    }

    /// `K x - rhs` for the symmetric matrix whose upper triangle is `layout, values`.
    fn residual(layout: &CscLayout, values: &[f64], x: &[f64], rhs: &[f64]) -> f64 {
        let mut residual = rhs.to_vec();
        for c in 0..layout.cols {
            let entries = layout.colptr[c]..layout.colptr[c + 1];
            for (&r, &v) in layout.rowval[entries.clone()].iter().zip(&values[entries]) {
                residual[r] -= v * x[c];
                if r != c {
                    residual[c] -= v * x[r];
                }
            }
        }
        residual.iter().fold(0.0f64, |a, v| a.max(v.abs()))
    }

    /// Clarabel's QDLDL (vendor/clarabel, patched to replay its elimination program on
    /// refactorization): after new values and a refactorization, its solve satisfies the
    /// new system, and its factors are still StaticLdl's bit for bit.
    #[test]
    fn clarabel_qdldl_refactor_solves_the_updated_system() {
        let (layout, first) = kkt(40, 25, 0.5, 3);
        let (_, second) = kkt(40, 25, 0.5, 4);
        let n = layout.cols;
        let signs: Vec<i8> = (0..n).map(|i| if i < 40 { 1 } else { -1 }).collect();
        let settings = QDLDLSettings {
            Dsigns: Some(signs.clone()),
            ..QDLDLSettings::default()
        };
        let mut clarabel = qdldl(&layout, &first, settings);
        let all: Vec<usize> = (0..second.len()).collect();
        clarabel.update_values(&all, &second);
        clarabel.refactor().expect("factorizable");
        let rhs: Vec<f64> = (0..n).map(|i| (0.3 * i as f64).cos()).collect();
        let mut x = rhs.clone();
        clarabel.solve(&mut x);
        let worst = residual(&layout, &second, &x, &rhs);
        assert!(worst < 1e-12, "residual {worst}");
        let mut ldl = StaticLdl::new(&layout, clarabel.perm.clone());
        ldl.factor(&second, Some(&signs)).expect("right signs");
        for (a, b) in ldl.pivots().iter().zip(&clarabel.D) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
    }

    /// QDLDL's dynamic regularization survives the patch: a pivot of the wrong sign (here
    /// the zero Schur complement of `[1 1; 1 1]` with signs (+, -)) becomes
    /// `regularize_delta * sign` (1e-7 by default) and is counted, at the first
    /// factorization and at a refactorization.
    #[test]
    fn clarabel_qdldl_regularizes_a_wrong_sign_pivot() {
        let (layout, _) = CscLayout::from_entries(2, 2, &[(0, 0), (0, 1), (1, 1)]);
        let settings = QDLDLSettings {
            Dsigns: Some(vec![1, -1]),
            perm: Some(vec![0, 1]),
            ..QDLDLSettings::default()
        };
        let mut clarabel = qdldl(&layout, &[1.0, 1.0, 1.0], settings);
        assert_eq!(clarabel.regularize_count(), 1);
        assert_eq!(clarabel.D, vec![1.0, -1e-7]);
        clarabel.update_values(&[2], &[3.0]);
        clarabel.refactor().expect("factorizable");
        // 3 - 1 = 2 has the wrong sign too
        assert_eq!(clarabel.regularize_count(), 1);
        assert_eq!(clarabel.D, vec![1.0, -1e-7]);
        clarabel.update_values(&[2], &[-1.0]);
        clarabel.refactor().expect("factorizable");
        assert_eq!(clarabel.regularize_count(), 0);
        assert_eq!(clarabel.D, vec![1.0, -2.0]);
    }

    #[test]
    fn solution_satisfies_the_system() {
        let (layout, values) = kkt(30, 12, 0.5, 7);
        let n = layout.cols;
        let perm = qdldl(&layout, &values, QDLDLSettings::default()).perm;
        let mut ldl = StaticLdl::new(&layout, perm);
        ldl.factor(&values, None).expect("nonsingular");
        let rhs: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let mut x = rhs.clone();
        ldl.solve(&mut x);
        let worst = residual(&layout, &values, &x, &rhs);
        assert!(worst < 1e-12, "residual {worst}");
    }

    #[test]
    fn inertia_of_an_indefinite_matrix_is_counted() {
        // diag(2, -3, 5) coupled by small off-diagonals: 2 positive pivots of 3
        let (layout, _) = CscLayout::from_entries(3, 3, &[(0, 0), (0, 1), (1, 1), (1, 2), (2, 2)]);
        let values = [2.0, 0.1, -3.0, 0.2, 5.0];
        let mut ldl = StaticLdl::new(&layout, vec![0, 1, 2]);
        assert_eq!(ldl.factor(&values, None), Ok(2));
        // forcing all signs positive refuses the second pivot
        assert_eq!(
            ldl.factor(&values, Some(&[1, 1, 1])),
            Err(LdlFailure::WrongSign)
        );
        // and the factorization after a refusal starts clean
        assert_eq!(ldl.factor(&values, Some(&[1, -1, 1])), Ok(2));
    }

    #[test]
    fn zero_pivot_is_reported() {
        let (layout, _) = CscLayout::from_entries(2, 2, &[(0, 0), (0, 1), (1, 1)]);
        let mut ldl = StaticLdl::new(&layout, vec![0, 1]);
        // [1 1; 1 1]: the second pivot is 1 - 1 = 0
        assert_eq!(
            ldl.factor(&[1.0, 1.0, 1.0], None),
            Err(LdlFailure::ZeroPivot)
        );
    }
}
