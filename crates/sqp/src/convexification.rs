//! Convexification of the exact Lagrangian Hessian before it becomes the QP matrix P.
//!
//! Clarabel needs a positive semidefinite P and does not detect an indefinite one, so
//! in [`HessianMode::Exact`](crate::HessianMode::Exact) the solver hands the Hessian to a
//! [`Convexification`] strategy every iteration. The default is [`BlockEigenClipping`].

use std::ops::Range;

use nalgebra::{DMatrix, SymmetricEigen};

/// What a convexification strategy sees each iteration. The Hessian pattern is the
/// QP pattern: upper triangle (row <= col), unique entries sorted by column then row,
/// every diagonal entry present, plus whatever the strategy asked for in
/// [`Convexification::required_pattern`]. The values are passed separately to
/// [`Convexification::convexify`] for modification.
#[derive(Debug, Clone, Copy)]
pub struct ConvexificationInput<'a> {
    /// Number of variables n.
    pub variables: usize,
    /// SQP iteration counter (0 for the first QP).
    pub iteration: usize,
    /// Row of each Hessian entry.
    pub hessian_rows: &'a [usize],
    /// Column of each Hessian entry.
    pub hessian_cols: &'a [usize],
    /// The user's Jacobian pattern rows (constraint index), in the user's order.
    pub jacobian_rows: &'a [usize],
    /// The user's Jacobian pattern columns (variable index), in the user's order.
    pub jacobian_cols: &'a [usize],
    /// Jacobian values at the current iterate, in the user's pattern order.
    pub jacobian_values: &'a [f64],
    /// Constraint lower bounds c_L (equalities have c_L == c_U).
    pub constraint_lower: &'a [f64],
    /// Constraint upper bounds c_U.
    pub constraint_upper: &'a [f64],
    /// Constraint values c(x) at the current iterate.
    pub constraint_values: &'a [f64],
    /// Current constraint multipliers (sign convention of the crate docs).
    pub multipliers: &'a [f64],
    /// Current variable values x.
    pub variable_values: &'a [f64],
    /// Variable lower bounds x_L.
    pub variable_lower: &'a [f64],
    /// Variable upper bounds x_U.
    pub variable_upper: &'a [f64],
    /// Current bound multipliers nu (positive at an active upper bound, negative at an
    /// active lower bound).
    pub bound_multipliers: &'a [f64],
    /// Variable blocks (a single block 0..n when the problem gave none).
    pub blocks: &'a [Range<usize>],
}

/// What a convexification did; printed in the log's `regul` column and stored in the
/// iteration history.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ConvexificationReport {
    /// Size of the modification, in Hessian units: for eigenvalue clipping the largest
    /// amount by which an eigenvalue was raised; 0 when the Hessian was left unchanged.
    pub regularization: f64,
    /// Number of blocks (or stages) whose values were changed.
    pub modified_blocks: usize,
}

/// A strategy that makes the QP Hessian positive semidefinite (ideally positive
/// definite on the null space of the active constraints) by changing its values
/// within the fixed pattern.
pub trait Convexification {
    /// Extra upper-triangle (row <= col) entries the strategy needs in the QP pattern
    /// (fill-in created by the modification). Called once when the solver is built.
    fn required_pattern(
        &self,
        variables: usize,
        blocks: &[Range<usize>],
        hessian_pattern: &[(usize, usize)],
    ) -> Vec<(usize, usize)> {
        let _ = (variables, blocks, hessian_pattern);
        Vec::new()
    }

    /// Modifies `hessian_values` (same order as `input.hessian_rows/cols`) in place.
    /// An error stops the solve with [`SqpStatus::QpFailed`](crate::SqpStatus::QpFailed).
    fn convexify(
        &mut self,
        input: &ConvexificationInput<'_>,
        hessian_values: &mut [f64],
    ) -> Result<ConvexificationReport, String>;

    /// Adds to `correction` (length n, zeroed by the caller) the linear term that makes the
    /// QP with the last convexified Hessian equal, on its feasible set, to the QP with the
    /// exact Hessian, for the constraint constants `c0` the QP rows are built from
    /// (`c_L <= c0 + J d <= c_U`). The solver uses it (and [`recover_multipliers`]) only
    /// after a convexification that reported no modified block. Default: none.
    ///
    /// [`recover_multipliers`]: Convexification::recover_multipliers
    fn gradient_correction(&self, c0: &[f64], correction: &mut [f64]) {
        let _ = (c0, correction);
    }

    /// Turns the constraint multipliers of the convexified QP's solution `step` (built from
    /// `c0`) into those of the exact-Hessian QP (where the two QPs have the same solution).
    /// Default: unchanged.
    fn recover_multipliers(&self, c0: &[f64], step: &[f64], multipliers: &mut [f64]) {
        let _ = (c0, step, multipliers);
    }
}

/// Per-block eigenvalue clipping: each block of the Hessian is eigen-decomposed
/// densely and every eigenvalue below `floor` is raised to `floor`; a block whose
/// eigenvalues are all at least `floor` is left unchanged. Never a global shift.
///
/// Blocks are the problem's variable blocks. Blocks coupled by a Hessian pattern
/// entry (row in one block, column in another) are merged into one group, so the
/// result is exact for any pattern; a Hessian that is block-diagonal in the given
/// blocks keeps that structure. Each group's full dense upper triangle is added to
/// the QP pattern, so use blocks of moderate size (without blocks the whole
/// Hessian is one dense block).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockEigenClipping {
    /// Smallest eigenvalue allowed in any block (Hessian units; default 1e-6).
    pub floor: f64,
}

impl Default for BlockEigenClipping {
    fn default() -> Self {
        BlockEigenClipping { floor: 1e-6 }
    }
}

/// Groups of variables: blocks merged when a pattern entry couples them.
fn coupled_groups(
    variables: usize,
    blocks: &[Range<usize>],
    pattern: impl Iterator<Item = (usize, usize)>,
) -> Vec<Vec<usize>> {
    let mut block_of = vec![0usize; variables];
    for (b, range) in blocks.iter().enumerate() {
        for j in range.clone() {
            block_of[j] = b;
        }
    }
    let mut parent: Vec<usize> = (0..blocks.len()).collect();
    fn find(parent: &mut [usize], mut a: usize) -> usize {
        while parent[a] != a {
            parent[a] = parent[parent[a]];
            a = parent[a];
        }
        a
    }
    for (r, c) in pattern {
        let (a, b) = (
            find(&mut parent, block_of[r]),
            find(&mut parent, block_of[c]),
        );
        if a != b {
            let (lo, hi) = (a.min(b), a.max(b));
            parent[hi] = lo;
        }
    }
    let mut groups: Vec<Vec<usize>> = vec![Vec::new(); blocks.len()];
    for (b, range) in blocks.iter().enumerate() {
        let root = find(&mut parent, b);
        groups[root].extend(range.clone());
    }
    groups.retain(|g| !g.is_empty());
    groups
}

impl Convexification for BlockEigenClipping {
    fn required_pattern(
        &self,
        variables: usize,
        blocks: &[Range<usize>],
        hessian_pattern: &[(usize, usize)],
    ) -> Vec<(usize, usize)> {
        let groups = coupled_groups(variables, blocks, hessian_pattern.iter().copied());
        let mut out = Vec::new();
        for g in &groups {
            for (a, &j) in g.iter().enumerate() {
                for &i in &g[..=a] {
                    out.push((i.min(j), i.max(j)));
                }
            }
        }
        out
    }

    fn convexify(
        &mut self,
        input: &ConvexificationInput<'_>,
        hessian_values: &mut [f64],
    ) -> Result<ConvexificationReport, String> {
        if !(self.floor.is_finite() && self.floor >= 0.0) {
            return Err(format!(
                "BlockEigenClipping.floor = {} must be finite and >= 0",
                self.floor
            ));
        }
        let n = input.variables;
        let pattern = || {
            input
                .hessian_rows
                .iter()
                .copied()
                .zip(input.hessian_cols.iter().copied())
        };
        let groups = coupled_groups(n, input.blocks, pattern());
        // local index of each variable within its group
        let mut group_of = vec![0usize; n];
        let mut local = vec![0usize; n];
        for (g, vars) in groups.iter().enumerate() {
            for (l, &j) in vars.iter().enumerate() {
                group_of[j] = g;
                local[j] = l;
            }
        }
        let mut entries: Vec<Vec<usize>> = vec![Vec::new(); groups.len()];
        for (k, (r, _)) in pattern().enumerate() {
            entries[group_of[r]].push(k);
        }
        let mut report = ConvexificationReport::default();
        for (g, vars) in groups.iter().enumerate() {
            let size = vars.len();
            let mut h = DMatrix::<f64>::zeros(size, size);
            for &k in &entries[g] {
                let (i, j) = (local[input.hessian_rows[k]], local[input.hessian_cols[k]]);
                h[(i, j)] = hessian_values[k];
                h[(j, i)] = hessian_values[k];
            }
            let eig = SymmetricEigen::new(h);
            let min = eig
                .eigenvalues
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            if !min.is_finite() {
                return Err(format!(
                    "the Hessian block starting at variable {} has non-finite eigenvalues",
                    vars[0]
                ));
            }
            if min >= self.floor {
                continue;
            }
            report.regularization = report.regularization.max(self.floor - min);
            report.modified_blocks += 1;
            let clipped = eig.eigenvalues.map(|l| l.max(self.floor));
            let v = &eig.eigenvectors;
            let rebuilt = v * DMatrix::from_diagonal(&clipped) * v.transpose();
            for &k in &entries[g] {
                let (i, j) = (local[input.hessian_rows[k]], local[input.hessian_cols[k]]);
                hessian_values[k] = 0.5 * (rebuilt[(i, j)] + rebuilt[(j, i)]);
            }
        }
        Ok(report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input<'a>(
        rows: &'a [usize],
        cols: &'a [usize],
        blocks: &'a [Range<usize>],
    ) -> ConvexificationInput<'a> {
        ConvexificationInput {
            variables: 3,
            iteration: 0,
            hessian_rows: rows,
            hessian_cols: cols,
            jacobian_rows: &[],
            jacobian_cols: &[],
            jacobian_values: &[],
            constraint_lower: &[],
            constraint_upper: &[],
            constraint_values: &[],
            multipliers: &[],
            variable_values: &[],
            variable_lower: &[],
            variable_upper: &[],
            bound_multipliers: &[],
            blocks,
        }
    }

    #[test]
    fn clipping_raises_only_negative_eigenvalues_per_block() {
        // block 0: [[1, 2], [2, 1]] has eigenvalues 3 and -1; block 1: [5]
        let rows = [0, 0, 1, 2];
        let cols = [0, 1, 1, 2];
        let blocks = [0..2, 2..3];
        let mut values = [1.0, 2.0, 1.0, 5.0];
        let mut clip = BlockEigenClipping { floor: 0.5 };
        let report = clip
            .convexify(&input(&rows, &cols, &blocks), &mut values)
            .unwrap();
        // eigenvectors (1,1)/sqrt2 -> 3 and (1,-1)/sqrt2 -> 0.5: H = [[1.75, 1.25], [1.25, 1.75]]
        assert!((values[0] - 1.75).abs() < 1e-14);
        assert!((values[1] - 1.25).abs() < 1e-14);
        assert!((values[2] - 1.75).abs() < 1e-14);
        assert_eq!(values[3], 5.0);
        assert!((report.regularization - 1.5).abs() < 1e-14);
        assert_eq!(report.modified_blocks, 1);
    }

    #[test]
    fn coupling_entries_merge_blocks() {
        let groups = coupled_groups(4, &[0..1, 1..2, 2..4], [(0, 2), (1, 1)].into_iter());
        assert_eq!(groups, vec![vec![0, 2, 3], vec![1]]);
    }
}
