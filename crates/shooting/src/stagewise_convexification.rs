//! Stage-wise convexification of the multiple-shooting QP Hessian (Verschueren, Zanelli &
//! Diehl, "Sparsity preserving convexification of quadratic programs with application to the
//! real-time control of multiple shooting", 2017; acados' CONVEXIFY).
//!
//! With stage states `x_k = (s_k, T_k)`, controls `u_k = q_k` and the linearized continuity
//! `dx_{k+1} = A_k dx_k + B_k du_k` (the time copy has `T_{k+1} = T_k`), a backward recursion
//! moves curvature between stages along the dynamics:
//!
//! ```text
//! P_N = H_N,                         H~_N = H_N - P_N = 0
//! Hbar_k = H_k + [A_k B_k]' P_{k+1} [A_k B_k] = [Q S'; S R]
//! P_k = Q - S' R^-1 S,               H~_k = [Q - P_k, S'; S, R]   (PSD: zero Schur complement)
//! ```
//!
//! when `R` has all eigenvalues at least `floor`. Where it has not (far from a solution, or
//! on a singular arc), the stage alone is regularized: `H~_k = Hbar_k` with its eigenvalues
//! raised to `floor`, and `P_k = 0`, so the recursion restarts before it. This is the only
//! change of the QP.
//!
//! The added terms telescope along the dynamics, so where every `R` is already positive
//! definite the convex QP has exactly the solution of the exact-Hessian QP (full Newton steps
//! survive). States fixed by equal bounds (terminal conditions) get extra curvature, which
//! leaves the QP solution unchanged but lets the recursion see that directions violating
//! them are not free. Stage 0 keeps the PSD part of `P_0` (it only acts on the initial-state
//! directions, fixed in most problems). The recursion needs a block-diagonal Hessian with one
//! block per node and piecewise-constant controls; otherwise the solver falls back to
//! per-block eigenvalue clipping.

use std::collections::HashMap;

use ascent_sqp::{Convexification, ConvexificationInput, ConvexificationReport};
use nalgebra::{DMatrix, SymmetricEigen};

/// Variables of one stage, in stage order.
#[derive(Clone, Debug)]
struct Stage {
    /// State variables: s_k then T_k (free final time).
    states: Vec<usize>,
    /// Local indices (into `states`) of states fixed by equal bounds.
    fixed: Vec<usize>,
    /// Control variables q_k (empty at the last node).
    controls: Vec<usize>,
}

/// What a stage whose reduced Hessian `R` is not positive definite gets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StageFallback {
    /// Raise the eigenvalues of the whole stage matrix (with the curvature moved into it)
    /// to the floor and restart the recursion before it (`P_k = 0`).
    RegularizeStage,
    /// Mirror the negative eigenvalues of `R` (`|lambda|`, at least 1e-2 of the largest)
    /// and go on with the recursion.
    MirrorReducedHessian,
}

/// The stage-wise convexification strategy for the SQP solver.
#[derive(Clone, Debug)]
pub struct StagewiseConvexification {
    /// Smallest eigenvalue allowed in each reduced control Hessian (scaled units).
    pub floor: f64,
    /// Treatment of stages whose reduced Hessian is not positive definite.
    pub fallback: StageFallback,
    stages: Vec<Stage>,
    /// Continuity rows of each interval (nx rows).
    continuity_rows: Vec<Vec<usize>>,
    /// Position of each (row, variable) Jacobian entry in the user's pattern order.
    jacobian_position: HashMap<(usize, usize), usize>,
    /// Position of each (row, col) upper-triangle Hessian entry in the QP pattern.
    hessian_position: HashMap<(usize, usize), usize>,
}

impl StagewiseConvexification {
    /// Builds the strategy from the stage variables and the Jacobian pattern.
    pub(crate) fn new(
        floor: f64,
        fallback: StageFallback,
        fixed_variables: &[bool],
        stage_states: Vec<Vec<usize>>,
        stage_controls: Vec<Vec<usize>>,
        continuity_rows: Vec<Vec<usize>>,
        jacobian_pattern: &[(usize, usize)],
    ) -> Self {
        let stages = stage_states
            .into_iter()
            .zip(stage_controls)
            .map(|(states, controls): (Vec<usize>, Vec<usize>)| Stage {
                fixed: (0..states.len())
                    .filter(|&i| fixed_variables[states[i]])
                    .collect(),
                states,
                controls,
            })
            .collect();
        let mut jacobian_position = HashMap::new();
        for (k, &rc) in jacobian_pattern.iter().enumerate() {
            jacobian_position.entry(rc).or_insert(k);
        }
        Self {
            floor,
            fallback,
            stages,
            continuity_rows,
            jacobian_position,
            hessian_position: HashMap::new(),
        }
    }

    /// The stage-k Hessian block plus `FIXED_STATE_CURVATURE` (relative to the block's largest
    /// entry, at least 1) on the states fixed by equal bounds: those variables cannot move,
    /// so the QP solution is unchanged, and the recursion sees the terminal conditions.
    fn stage_matrix(&self, k: usize, h: &[f64]) -> DMatrix<f64> {
        let mut m = self.raw_stage_matrix(k, h);
        let scale = m.amax().max(1.0);
        for &i in &self.stages[k].fixed {
            m[(i, i)] += FIXED_STATE_CURVATURE * scale;
        }
        m
    }

    fn raw_stage_matrix(&self, k: usize, h: &[f64]) -> DMatrix<f64> {
        let st = &self.stages[k];
        let vars: Vec<usize> = st.states.iter().chain(&st.controls).copied().collect();
        let n = vars.len();
        let mut m = DMatrix::zeros(n, n);
        for a in 0..n {
            for b in a..n {
                let key = (vars[a].min(vars[b]), vars[a].max(vars[b]));
                if let Some(&p) = self.hessian_position.get(&key) {
                    m[(a, b)] = h[p];
                    m[(b, a)] = h[p];
                }
            }
        }
        m
    }

    fn write_stage(&self, k: usize, m: &DMatrix<f64>, h: &mut [f64]) {
        let st = &self.stages[k];
        let vars: Vec<usize> = st.states.iter().chain(&st.controls).copied().collect();
        for a in 0..vars.len() {
            for b in a..vars.len() {
                let key = (vars[a].min(vars[b]), vars[a].max(vars[b]));
                if let Some(&p) = self.hessian_position.get(&key) {
                    h[p] = 0.5 * (m[(a, b)] + m[(b, a)]);
                }
            }
        }
    }

    /// `[A_k B_k]` of interval k in stage order (states, controls).
    fn dynamics_matrix(&self, k: usize, input: &ConvexificationInput<'_>) -> DMatrix<f64> {
        let st = &self.stages[k];
        let next = &self.stages[k + 1];
        let ns = st.states.len();
        let cols: Vec<usize> = st.states.iter().chain(&st.controls).copied().collect();
        let mut m = DMatrix::zeros(next.states.len(), cols.len());
        let nx = self.continuity_rows[k].len();
        for (i, &r) in self.continuity_rows[k].iter().enumerate() {
            for (j, &v) in cols.iter().enumerate() {
                if let Some(&p) = self.jacobian_position.get(&(r, v)) {
                    m[(i, j)] = input.jacobian_values[p];
                }
            }
        }
        if next.states.len() > nx {
            // the final-time copy: T_{k+1} = T_k
            m[(nx, ns - 1)] = 1.0;
        }
        m
    }
}

/// Curvature added on states fixed by equal bounds (terminal conditions, a fixed initial
/// state), relative to the stage block's largest entry (at least 1). Measured on the SSTO
/// minimum-fuel problem (N = 50): 0 -> no convergence in 200 iterations, 1 -> 33 iterations,
/// 10 -> none in 100, 100 -> 63 (another local optimum).
const FIXED_STATE_CURVATURE: f64 = 1.0;

/// Relative size of the smallest eigenvalue a mirrored reduced Hessian gets, against its
/// largest one: keeps `R^-1` (and so the cost-to-go) bounded when `R` is indefinite.
const RELATIVE_FLOOR: f64 = 1e-2;

impl StagewiseConvexification {
    /// One backward step at stage k: returns the convexified stage matrix and the cost-to-go
    /// Hessian passed to stage k - 1, updating the report.
    fn backward_step(
        &self,
        k: usize,
        hbar: DMatrix<f64>,
        report: &mut ConvexificationReport,
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        let ns = self.stages[k].states.len();
        let total = hbar.nrows();
        let nu = total - ns;
        let r = hbar.view((ns, ns), (nu, nu)).into_owned();
        let r_eigen = SymmetricEigen::new(0.5 * (&r + r.transpose()));
        let r_min = if nu == 0 {
            f64::INFINITY
        } else {
            r_eigen.eigenvalues.min()
        };
        let mut eigenvalues = r_eigen.eigenvalues.clone();
        if r_min < self.floor {
            report.modified_blocks += 1;
            match self.fallback {
                StageFallback::RegularizeStage => {
                    let (stage, raised) = modify_eigenvalues(&hbar, self.floor, |l, f| l.max(f));
                    report.regularization = report.regularization.max(raised);
                    return (stage, DMatrix::zeros(ns, ns));
                }
                StageFallback::MirrorReducedHessian => {
                    let least = self.floor.max(RELATIVE_FLOOR * eigenvalues.amax());
                    eigenvalues = eigenvalues.map(|l| {
                        if l >= self.floor {
                            l
                        } else {
                            l.abs().max(least)
                        }
                    });
                    report.regularization = report.regularization.max(eigenvalues.min() - r_min);
                }
            }
        }
        let v = &r_eigen.eigenvectors;
        let r_used = v * DMatrix::from_diagonal(&eigenvalues) * v.transpose();
        let r_inverse = v * DMatrix::from_diagonal(&eigenvalues.map(|l| 1.0 / l)) * v.transpose();
        let q = hbar.view((0, 0), (ns, ns)).into_owned();
        let s = hbar.view((ns, 0), (nu, ns)).into_owned();
        let mut pk = &q - s.transpose() * &r_inverse * &s;
        pk = 0.5 * (&pk + pk.transpose());
        let mut stage = hbar;
        stage.view_mut((ns, ns), (nu, nu)).copy_from(&r_used);
        let mut top = stage.view_mut((0, 0), (ns, ns));
        top -= &pk;
        if k == 0 {
            // stage 0 keeps the PSD part of the cost-to-go (initial-state directions)
            let (psd, _) = modify_eigenvalues(&pk, 0.0, |l, f| l.max(f));
            let mut top = stage.view_mut((0, 0), (ns, ns));
            top += &psd;
        }
        (stage, pk)
    }
}

/// Replaces each eigenvalue `l` of symmetric `m` by `change(l, floor)`; returns the matrix and
/// the largest amount an eigenvalue was raised.
fn modify_eigenvalues(
    m: &DMatrix<f64>,
    floor: f64,
    change: impl Fn(f64, f64) -> f64,
) -> (DMatrix<f64>, f64) {
    if m.nrows() == 0 {
        return (m.clone(), 0.0);
    }
    let eig = SymmetricEigen::new(0.5 * (m + m.transpose()));
    let new = eig.eigenvalues.map(|l| change(l, floor));
    let raised = new
        .iter()
        .zip(eig.eigenvalues.iter())
        .map(|(a, b)| a - b)
        .fold(0.0, f64::max);
    let v = &eig.eigenvectors;
    (v * DMatrix::from_diagonal(&new) * v.transpose(), raised)
}

impl Convexification for StagewiseConvexification {
    fn convexify(
        &mut self,
        input: &ConvexificationInput<'_>,
        hessian_values: &mut [f64],
    ) -> Result<ConvexificationReport, String> {
        if !(self.floor.is_finite() && self.floor > 0.0) {
            return Err(format!(
                "stage-wise convexification floor = {} must be finite and > 0",
                self.floor
            ));
        }
        if self.hessian_position.len() != input.hessian_rows.len() {
            self.hessian_position = input
                .hessian_rows
                .iter()
                .zip(input.hessian_cols)
                .enumerate()
                .map(|(p, (&r, &c))| ((r, c), p))
                .collect();
        }
        let n = self.stages.len() - 1;
        let mut report = ConvexificationReport::default();
        // P_N = H_N; the terminal stage keeps H_N - P_N = 0.
        let mut p = self.stage_matrix(n, hessian_values);
        self.write_stage(n, &DMatrix::zeros(p.nrows(), p.ncols()), hessian_values);
        for k in (0..n).rev() {
            let ab = self.dynamics_matrix(k, input);
            let hbar = self.stage_matrix(k, hessian_values) + ab.transpose() * &p * &ab;
            let (stage, pk) = self.backward_step(k, hbar, &mut report);
            self.write_stage(k, &stage, hessian_values);
            p = pk;
        }
        if hessian_values.iter().any(|v| !v.is_finite()) {
            return Err("stage-wise convexification produced a non-finite Hessian".into());
        }
        Ok(report)
    }
}
