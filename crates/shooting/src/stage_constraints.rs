//! Active constraints carried through the stage-wise recursion (see
//! `stagewise_convexification`): splitting a stage's constraint rows into those its controls
//! meet and those left on its states, and the curvature that makes the controls meet them.
//!
//! Every row handled here is constant on the QP's feasible set: an equality row, a variable
//! fixed by equal bounds, a control held at a bound (while the bound stays active), or a
//! combination of those moved back along the linearized dynamics. Curvature `w * r r'` along
//! such a row `r` therefore changes the QP objective by a constant and its solution not at all.

use ascent_sqp::ConvexificationInput;
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// Singular values of unit-length constraint rows below this count as zero: a row whose
/// control part is smaller stays on the states (and goes on to the previous stage).
const CONSTRAINT_RANK_TOLERANCE: f64 = 1e-10;

/// Curvature along the rows a stage's controls meet, relative to the stage block's largest
/// entry (at least 1); raised 100-fold up to three times when the reduced Hessian is still
/// below the floor.
const CONSTRAINT_CURVATURE: f64 = 1.0;

/// Distance from a bound, relative to 1 + |bound| in scaled units, within which a value counts
/// as at the bound.
const AT_BOUND_TOLERANCE: f64 = 1e-6;

/// True if `x` is within [`AT_BOUND_TOLERANCE`] of the finite bound `b`.
pub(crate) fn at_bound(x: f64, b: f64) -> bool {
    b.is_finite() && (x - b).abs() <= AT_BOUND_TOLERANCE * (1.0 + b.abs())
}

/// True if constraint row `r` is active: an equality, or at a bound with a multiplier of the
/// pushing sign (positive at the upper bound, negative at the lower).
pub(crate) fn constraint_active(input: &ConvexificationInput<'_>, r: usize) -> bool {
    let (lo, up) = (input.constraint_lower[r], input.constraint_upper[r]);
    let (c, y) = (input.constraint_values[r], input.multipliers[r]);
    lo == up || (y > 0.0 && at_bound(c, up)) || (y < 0.0 && at_bound(c, lo))
}

/// True if variable `v` is held at a bound by a bound multiplier of the pushing sign.
pub(crate) fn held_at_bound(input: &ConvexificationInput<'_>, v: usize) -> bool {
    if input.variable_values.len() != input.variables
        || input.bound_multipliers.len() != input.variables
    {
        return false;
    }
    let (x, nu) = (input.variable_values[v], input.bound_multipliers[v]);
    (nu > 0.0 && at_bound(x, input.variable_upper[v]))
        || (nu < 0.0 && at_bound(x, input.variable_lower[v]))
}

/// True if variable `v` has equal bounds.
pub(crate) fn fixed_by_bounds(input: &ConvexificationInput<'_>, v: usize) -> bool {
    input.variable_lower.len() == input.variables
        && input.variable_lower[v] == input.variable_upper[v]
}

/// Largest violation of a constraint row's bounds at the current iterate (scaled units).
pub(crate) fn max_violation(input: &ConvexificationInput<'_>) -> f64 {
    input
        .constraint_values
        .iter()
        .zip(input.constraint_lower.iter().zip(input.constraint_upper))
        .map(|(&c, (&lo, &up))| (lo - c).max(c - up).max(0.0))
        .fold(0.0, f64::max)
}

/// A stage's constraint rows, split.
pub(crate) struct SplitConstraints {
    /// Rows the stage's controls meet (`r1 x (ns + nu)`, control parts of full row rank).
    pub control_rows: DMatrix<f64>,
    /// Orthonormal rows left on the states alone (`r2 x ns`), for the previous stage.
    pub state_rows: DMatrix<f64>,
}

/// Splits the rows on a stage (`ns` states, then its controls): each row is scaled to unit
/// length, the rows are rotated so that the first ones have control parts of full row rank
/// (singular value decomposition of the control part), and what is left of them lies on the
/// states alone.
pub(crate) fn split_constraints(rows: &[DVector<f64>], ns: usize) -> SplitConstraints {
    let rows: Vec<DVector<f64>> = rows
        .iter()
        .filter(|r| r.norm() > 0.0)
        .map(|r| r / r.norm())
        .collect();
    let nz = rows.first().map_or(ns, |r| r.len());
    let mut split = SplitConstraints {
        control_rows: DMatrix::zeros(0, nz),
        state_rows: DMatrix::zeros(0, ns),
    };
    if rows.is_empty() {
        return split;
    }
    let c = DMatrix::from_fn(rows.len(), nz, |i, j| rows[i][j]);
    let mut rest = c.clone();
    if nz > ns {
        let svd = c.columns(ns, nz - ns).into_owned().svd(true, false);
        let u = svd.u.as_ref().expect("U was requested");
        let kept: Vec<usize> = (0..svd.singular_values.len())
            .filter(|&i| svd.singular_values[i] > CONSTRAINT_RANK_TOLERANCE)
            .collect();
        if !kept.is_empty() {
            let u1 = DMatrix::from_fn(c.nrows(), kept.len(), |i, j| u[(i, kept[j])]);
            split.control_rows = u1.transpose() * &c;
            rest = &c - &u1 * &split.control_rows;
        }
    }
    let svd = rest.columns(0, ns).into_owned().svd(false, true);
    let vt = svd.v_t.as_ref().expect("V' was requested");
    let kept: Vec<usize> = (0..svd.singular_values.len())
        .filter(|&i| svd.singular_values[i] > CONSTRAINT_RANK_TOLERANCE)
        .collect();
    split.state_rows = DMatrix::from_fn(kept.len(), ns, |i, j| vt[(kept[i], j)]);
    split
}

/// Adds curvature `w * C'C` along the rows `C` the controls meet to the stage matrix `hbar`
/// (`ns` states first): `w` is [`CONSTRAINT_CURVATURE`] times the block's largest entry, raised
/// until the reduced control Hessian reaches `floor` (at most three times 100-fold).
pub(crate) fn add_constraint_curvature(
    hbar: &mut DMatrix<f64>,
    control_rows: &DMatrix<f64>,
    ns: usize,
    floor: f64,
) {
    if control_rows.nrows() == 0 {
        return;
    }
    let nu = hbar.nrows() - ns;
    let g = control_rows.transpose() * control_rows;
    let mut w = CONSTRAINT_CURVATURE * hbar.amax().max(1.0);
    for _ in 0..3 {
        let r = (&*hbar + w * &g).view((ns, ns), (nu, nu)).into_owned();
        if SymmetricEigen::new(0.5 * (&r + r.transpose()))
            .eigenvalues
            .min()
            >= floor
        {
            break;
        }
        w *= 100.0;
    }
    *hbar += w * g;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_split_into_control_and_state_parts() {
        // ns = 2, nu = 1: rows (1, 0 | 2), (0, 1 | 4) -> one control row, one state row
        // proportional to 2 * (0, 1) - 4 * (1, 0)
        let rows = [
            DVector::from_vec(vec![1.0, 0.0, 2.0]),
            DVector::from_vec(vec![0.0, 1.0, 4.0]),
        ];
        let split = split_constraints(&rows, 2);
        assert_eq!(split.control_rows.nrows(), 1);
        assert_eq!(split.state_rows.nrows(), 1);
        let s = split.state_rows.row(0);
        // orthogonal to the combination the control meets: s . (2, 4) / |(2, 4)| scaled rows
        let expected = DVector::from_vec(vec![-2.0, 1.0]).normalize();
        let dot = (s[0] * expected[0] + s[1] * expected[1]).abs();
        assert!((dot - 1.0).abs() < 1e-12, "state row {s}");
    }
}
