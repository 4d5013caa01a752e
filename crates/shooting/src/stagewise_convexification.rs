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
//! definite and the continuity rows are satisfied (as at a solution, and after full steps up
//! to second-order terms) the convex QP has exactly the solution of the exact-Hessian QP (full
//! Newton steps survive). With a continuity residual `b_k` (the QP rows
//! `x_{k+1} = A_k x_k + B_k u_k + b_k`) the moved curvature leaves `-b_k' P_{k+1} x_{k+1}` on
//! the feasible set; `gradient_correction` adds `P_{k+1} b_k` to the gradient to cancel it,
//! and `recover_multipliers` adds `P_{k+1} (dx_{k+1} - b_k)` to the multipliers of the rows
//! continuing stage k + 1, which gives the exact QP's multipliers (docs/shooting.md). States fixed by equal bounds (terminal conditions) get extra curvature, which
//! leaves the QP solution unchanged but lets the recursion see that directions violating
//! them are not free. `P_0` goes back onto stage 0's states: exactly on their free directions
//! (a free initial state, the final-time and parameter copies), as its PSD part on the
//! directions the QP cannot move in (fixed states); negative curvature on a free direction is
//! raised to 0 and reported as a modification.
//!
//! Piecewise-linear controls: interval k depends on `q_k` and `q_{k+1}`, so the stage state is
//! `x_k = (s_k, q_k, T_k)` and the stage control `u_k = q_{k+1}`, with the copy
//! `q_{k+1} = u_k` as part of the dynamics; stage 0 has states `(s_0, T_0)` and controls
//! `(q_0, q_1)`, so that the free `q_0` is not an initial-state direction. The control variable is shared by stage k (as
//! control) and stage k + 1 (as state): every Hessian entry is assigned to the last stage that
//! holds both of its variables, and the convexified stage matrices are added back, so the
//! stage matrices still sum to the Hessian. The recursion needs a Hessian without entries
//! across stages (no boundary constraint coupling the initial and the final state); otherwise
//! the solver falls back to per-block eigenvalue clipping.
//!
//! Active constraints: when the recursion above regularizes a stage at a nearly feasible
//! iterate, it is run again carrying the active constraints (equality rows, fixed variables,
//! controls held at a bound, inequality rows at a bound) backward like a constrained Riccati
//! recursion (`stage_constraints`): the rows a stage's controls can meet get curvature
//! `w C1' C1` (constant on the QP's feasible set, so the QP solution is unchanged), the rest
//! go on to the previous stage as rows on its next state. That result is used if no stage
//! needs the fallback; then the QP is again the exact-Hessian one (docs/shooting.md).

use std::collections::HashMap;

use ascent_sqp::{Convexification, ConvexificationInput, ConvexificationReport};
use nalgebra::{DMatrix, DVector, SymmetricEigen};

use crate::stage_constraints::{
    add_constraint_curvature, constraint_active, fixed_by_bounds, held_at_bound, max_violation,
    split_constraints,
};

/// Variables of one stage, in stage order.
#[derive(Clone, Debug)]
struct Stage {
    /// State variables: s_k, then (piecewise-linear controls) q_k, then the chained copies
    /// (parameters, T_k for a free final time).
    states: Vec<usize>,
    /// Local indices (into `states`) of the copies chained by equalities to the next stage's
    /// copies in the same order (`T_{k+1} = T_k`, `p_{k+1} = p_k`).
    chained: Vec<usize>,
    /// Local indices (into `states`) of states fixed by equal bounds.
    fixed: Vec<usize>,
    /// Control variables q_k (empty at the last node).
    controls: Vec<usize>,
}

/// A constraint row on one stage's variables: (row, [(local index, Jacobian position)]).
type StageRow = (usize, Vec<(usize, usize)>);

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
    /// When the plain recursion regularizes a stage at a nearly feasible iterate, try the
    /// recursion that carries the active constraints (module docs) and use it if it needs no
    /// regularization (default true).
    pub active_set_recursion: bool,
    stages: Vec<Stage>,
    /// Continuity rows of each interval (nx rows).
    continuity_rows: Vec<Vec<usize>>,
    /// Per interval k: the constraint row that continues each state of stage k + 1 (its
    /// continuity row, or the chain row of a chained copy; `None` for a piecewise-linear
    /// node control, which is stage k's control itself). Every such row reads
    /// `x_{k+1} = [A_k B_k] (x_k, u_k) + c0` in the QP.
    dynamics_rows: Vec<Vec<Option<usize>>>,
    /// Per interval k: the cost-to-go Hessian `P_{k+1}` the last convexification moved onto
    /// stage k (empty before the first).
    cost_to_go: Vec<DMatrix<f64>>,
    /// Position of each (row, variable) Jacobian entry in the user's pattern order.
    jacobian_position: HashMap<(usize, usize), usize>,
    /// Position of each (row, col) upper-triangle Hessian entry in the QP pattern.
    hessian_position: HashMap<(usize, usize), usize>,
    /// Per stage: the Hessian entries it owns, as (local row, local col, position).
    owned: Vec<Vec<(usize, usize, usize)>>,
    /// Per stage: every upper-triangle QP Hessian entry between two of its variables, as
    /// (local row, local col, position); the convexified stage matrix is added there.
    stage_entries: Vec<Vec<(usize, usize, usize)>>,
    /// Per interval k: the continuity Jacobian entries of `[A_k B_k]` as (row i, stage k
    /// variable j, Jacobian position), and the identity entries (i, j) of the copies.
    dynamics_entries: Vec<Vec<(usize, usize, usize)>>,
    dynamics_identity: Vec<Vec<(usize, usize)>>,
    /// Per stage: the constraint rows (other than continuity and chaining) whose variables
    /// all belong to the stage.
    stage_rows: Vec<Vec<StageRow>>,
    /// Per stage: the variables it owns (the last stage holding them), as (local, variable).
    owned_variables: Vec<Vec<(usize, usize)>>,
}

impl StagewiseConvexification {
    /// Builds the strategy from the stage variables and the Jacobian pattern. Stage k's
    /// states start with the nx states continued by `continuity_rows[k - 1]`; `stage_chained`
    /// gives the variables among them chained by equalities to the same position of the
    /// next stage (final-time and parameter copies); any other state must be a control
    /// variable of stage k - 1 (a piecewise-linear node control). `chain_rows[k]` holds the
    /// equality rows of interval k's chained copies, in `stage_chained` order (empty: none).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        floor: f64,
        fallback: StageFallback,
        fixed_variables: &[bool],
        stage_states: Vec<Vec<usize>>,
        stage_chained: Vec<Vec<usize>>,
        stage_controls: Vec<Vec<usize>>,
        continuity_rows: Vec<Vec<usize>>,
        chain_rows: Vec<Vec<usize>>,
        jacobian_pattern: &[(usize, usize)],
    ) -> Self {
        let stages = stage_states
            .into_iter()
            .zip(stage_chained)
            .zip(stage_controls)
            .map(|((states, chained), controls)| Stage {
                fixed: (0..states.len())
                    .filter(|&i| fixed_variables[states[i]])
                    .collect(),
                chained: chained
                    .iter()
                    .filter_map(|c| states.iter().position(|v| v == c))
                    .collect(),
                states,
                controls,
            })
            .collect();
        let mut jacobian_position = HashMap::new();
        for (k, &rc) in jacobian_pattern.iter().enumerate() {
            jacobian_position.entry(rc).or_insert(k);
        }
        let mut strategy = Self {
            floor,
            fallback,
            active_set_recursion: true,
            stages,
            continuity_rows,
            dynamics_rows: Vec::new(),
            cost_to_go: Vec::new(),
            stage_entries: Vec::new(),
            dynamics_entries: Vec::new(),
            dynamics_identity: Vec::new(),
            jacobian_position,
            hessian_position: HashMap::new(),
            owned: Vec::new(),
            stage_rows: Vec::new(),
            owned_variables: Vec::new(),
        };
        strategy.index_dynamics(&chain_rows);
        strategy
    }

    /// Fills `dynamics_entries` and `dynamics_identity` (the pattern of each `[A_k B_k]`)
    /// and `dynamics_rows` (the row continuing each state of stage k + 1; `chain_rows[k]`:
    /// the chain rows of interval k, in the order of the chained copies).
    fn index_dynamics(&mut self, chain_rows: &[Vec<usize>]) {
        let intervals = self.continuity_rows.len();
        let mut entries = vec![Vec::new(); intervals];
        let mut identity = vec![Vec::new(); intervals];
        let mut rows = vec![Vec::new(); intervals];
        for k in 0..intervals {
            let (st, next) = (&self.stages[k], &self.stages[k + 1]);
            let cols = self.stage_variables(k);
            let nx = self.continuity_rows[k].len();
            for (i, &r) in self.continuity_rows[k].iter().enumerate() {
                for (j, &v) in cols.iter().enumerate() {
                    if let Some(&p) = self.jacobian_position.get(&(r, v)) {
                        entries[k].push((i, j, p));
                    }
                }
            }
            rows[k].extend(self.continuity_rows[k].iter().map(|&r| Some(r)));
            for (i, &v) in next.states.iter().enumerate().skip(nx) {
                if let Some(c) = next.chained.iter().position(|&j| j == i) {
                    if let Some(&t) = st.chained.get(c) {
                        identity[k].push((i, t));
                    }
                    rows[k].push(chain_rows.get(k).and_then(|r| r.get(c)).copied());
                } else {
                    if let Some(j) = cols.iter().position(|&c| c == v) {
                        identity[k].push((i, j));
                    }
                    rows[k].push(None);
                }
            }
        }
        self.dynamics_entries = entries;
        self.dynamics_identity = identity;
        self.dynamics_rows = rows;
    }

    /// Number of variables of stage k.
    fn stage_len(&self, k: usize) -> usize {
        self.stages[k].states.len() + self.stages[k].controls.len()
    }

    /// All variables of stage k: states then controls.
    fn stage_variables(&self, k: usize) -> Vec<usize> {
        let st = &self.stages[k];
        st.states.iter().chain(&st.controls).copied().collect()
    }

    /// Assigns every constraint row other than the dynamics to the last stage holding all its
    /// variables, and every variable to the last stage holding it.
    fn assign_rows(&mut self, input: &ConvexificationInput<'_>) {
        let stages = self.stages.len();
        let mut last_stage = vec![usize::MAX; input.variables];
        let mut local = vec![0usize; input.variables];
        let mut owned_variables = vec![Vec::new(); stages];
        for k in 0..stages {
            for (l, v) in self.stage_variables(k).into_iter().enumerate() {
                last_stage[v] = k;
                local[v] = l;
            }
        }
        for (v, &k) in last_stage.iter().enumerate() {
            if k != usize::MAX {
                owned_variables[k].push((local[v], v));
            }
        }
        let m = input.constraint_lower.len();
        let mut columns: Vec<Vec<(usize, usize)>> = vec![Vec::new(); m];
        for (p, (&r, &c)) in input
            .jacobian_rows
            .iter()
            .zip(input.jacobian_cols)
            .enumerate()
        {
            columns[r].push((c, p));
        }
        let dynamics: std::collections::HashSet<usize> =
            self.continuity_rows.iter().flatten().copied().collect();
        let mut stage_rows = vec![Vec::new(); stages];
        for (r, cols) in columns.iter().enumerate() {
            if dynamics.contains(&r) || cols.is_empty() {
                continue;
            }
            // the last stage holding every variable of the row
            'stage: for k in (0..stages).rev() {
                let vars = self.stage_variables(k);
                let mut entries = Vec::new();
                for &(c, p) in cols {
                    match vars.iter().position(|&v| v == c) {
                        Some(l) => entries.push((l, p)),
                        None => continue 'stage,
                    }
                }
                stage_rows[k].push((r, entries));
                break;
            }
        }
        self.stage_rows = stage_rows;
        self.owned_variables = owned_variables;
    }

    /// The active constraints stage k owns, as rows over its variables: active constraint
    /// rows (equalities, inequalities at a bound with a multiplier of the pushing sign),
    /// variables fixed by equal bounds, and controls held at a bound. (States held at a bound
    /// are left out: with them the SSTO minimum-time solve ran to the iteration limit.)
    fn local_constraints(&self, k: usize, input: &ConvexificationInput<'_>) -> Vec<DVector<f64>> {
        let nz = self.stage_len(k);
        let ns = self.stages[k].states.len();
        let mut rows = Vec::new();
        for (r, entries) in &self.stage_rows[k] {
            if constraint_active(input, *r) {
                let mut row = DVector::zeros(nz);
                for &(l, p) in entries {
                    row[l] += input.jacobian_values[p];
                }
                rows.push(row);
            }
        }
        for &(l, v) in &self.owned_variables[k] {
            let held = if l < ns {
                self.stages[k].fixed.contains(&l)
            } else {
                fixed_by_bounds(input, v) || held_at_bound(input, v)
            };
            if held {
                let mut row = DVector::zeros(nz);
                row[l] = 1.0;
                rows.push(row);
            }
        }
        rows
    }

    /// Assigns every Hessian entry to the last stage holding both its variables, and lists
    /// each stage's entries.
    fn assign_entries(&mut self) {
        let mut claimed = vec![false; self.hessian_position.len()];
        let mut owned = vec![Vec::new(); self.stages.len()];
        let mut stage_entries = vec![Vec::new(); self.stages.len()];
        for k in (0..self.stages.len()).rev() {
            let vars = self.stage_variables(k);
            for a in 0..vars.len() {
                for b in a..vars.len() {
                    let key = (vars[a].min(vars[b]), vars[a].max(vars[b]));
                    if let Some(&p) = self.hessian_position.get(&key) {
                        stage_entries[k].push((a, b, p));
                        if !claimed[p] {
                            claimed[p] = true;
                            owned[k].push((a, b, p));
                        }
                    }
                }
            }
        }
        self.owned = owned;
        self.stage_entries = stage_entries;
    }

    /// The stage-k Hessian block plus `FIXED_STATE_CURVATURE` (relative to the block's largest
    /// entry, at least 1) on the states fixed by equal bounds: those variables cannot move,
    /// so the QP solution is unchanged, and the recursion sees the terminal conditions.
    fn stage_matrix_with(&self, carry: bool, k: usize, h: &[f64]) -> DMatrix<f64> {
        let mut m = self.raw_stage_matrix(k, h);
        if carry {
            // the fixed states are carried as constraint rows instead
            return m;
        }
        let scale = m.amax().max(1.0);
        for &i in &self.stages[k].fixed {
            m[(i, i)] += FIXED_STATE_CURVATURE * scale;
        }
        m
    }

    /// Unit rows (one per fixed state, over stage k's states) on the states fixed by equal
    /// bounds.
    fn fixed_rows(&self, k: usize) -> DMatrix<f64> {
        let st = &self.stages[k];
        let mut rows = DMatrix::zeros(st.fixed.len(), st.states.len());
        for (r, &i) in st.fixed.iter().enumerate() {
            rows[(r, i)] = 1.0;
        }
        rows
    }

    /// The Hessian entries stage k owns, as a symmetric matrix in stage order.
    fn raw_stage_matrix(&self, k: usize, h: &[f64]) -> DMatrix<f64> {
        let n = self.stage_len(k);
        let mut m = DMatrix::zeros(n, n);
        for &(a, b, p) in &self.owned[k] {
            m[(a, b)] = h[p];
            m[(b, a)] = h[p];
        }
        m
    }

    /// Adds the symmetric stage matrix `m` of stage k into `h` (upper-triangle positions).
    fn add_stage(&self, k: usize, m: &DMatrix<f64>, h: &mut [f64]) {
        for &(a, b, p) in &self.stage_entries[k] {
            h[p] += 0.5 * (m[(a, b)] + m[(b, a)]);
        }
    }

    /// `[A_k B_k]` of interval k in stage order (states, controls): the continuity Jacobian
    /// for s_{k+1}, identities for a control copied into the next state (piecewise-linear
    /// controls) and for the chained copies (`T_{k+1} = T_k`, `p_{k+1} = p_k`).
    fn dynamics_matrix(&self, k: usize, input: &ConvexificationInput<'_>) -> DMatrix<f64> {
        let next = &self.stages[k + 1];
        let mut m = DMatrix::zeros(next.states.len(), self.stage_len(k));
        for &(i, j, p) in &self.dynamics_entries[k] {
            m[(i, j)] = input.jacobian_values[p];
        }
        for &(i, j) in &self.dynamics_identity[k] {
            m[(i, j)] = 1.0;
        }
        m
    }
}

/// Curvature added on states fixed by equal bounds (terminal conditions, a fixed initial
/// state), relative to the stage block's largest entry (at least 1). Measured on the SSTO
/// minimum-fuel problem (N = 50): 0 -> no convergence in 200 iterations, 1 -> 33 iterations,
/// 10 -> none in 100, 100 -> 63 (another local optimum).
const FIXED_STATE_CURVATURE: f64 = 1.0;

/// Largest constraint violation (scaled units) at which the recursion with the active
/// constraints is tried: far from feasibility the active set is not yet known.
const ACTIVE_SET_VIOLATION: f64 = 1e-2;

/// Smallest eigenvalue of every reduced control Hessian the recursion with the active
/// constraints must reach to be used (scaled units). At the floor of the plain recursion
/// (1e-6) it was taken on Goddard's singular arc (reduced Hessian eigenvalues down to 3e-7 at
/// the solution), whose exact-Hessian steps then stalled (iteration limit instead of 86 with
/// the merit penalty rule of the time).
const ACTIVE_SET_FLOOR: f64 = 1e-5;

/// Relative size of the smallest eigenvalue a mirrored reduced Hessian gets, against its
/// largest one: keeps `R^-1` (and so the cost-to-go) bounded when `R` is indefinite.
const RELATIVE_FLOOR: f64 = 1e-2;

impl StagewiseConvexification {
    /// One backward step at stage k with the constraint rows on its variables (the carried
    /// rows of stage k + 1 moved back through the dynamics, and its own): the rows its controls
    /// meet get curvature, the rest go back to stage k - 1. Returns the convexified stage
    /// matrix, the cost-to-go Hessian and the rows passed to stage k - 1.
    fn backward_step(
        &self,
        k: usize,
        mut hbar: DMatrix<f64>,
        constraints: &[DVector<f64>],
        floor: f64,
        report: &mut ConvexificationReport,
    ) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let ns = self.stages[k].states.len();
        let split = split_constraints(constraints, ns);
        add_constraint_curvature(&mut hbar, &split.control_rows, ns, floor);
        let (stage, pk) = self.reduced_step(k, hbar, floor, report);
        (stage, pk, split.state_rows)
    }

    /// The recursion step of stage k on `hbar` (`[Q S'; S R]`): the stage matrix with zero
    /// Schur complement and `P_k = Q - S' R^-1 S` when R has all eigenvalues at least
    /// `floor`, else the fallback.
    fn reduced_step(
        &self,
        k: usize,
        hbar: DMatrix<f64>,
        floor: f64,
        report: &mut ConvexificationReport,
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        if hbar.nrows() == self.stages[k].states.len() + 1 {
            return self.reduced_step_one_control(k, hbar, floor, report);
        }
        self.reduced_step_matrices(k, hbar, floor, report)
    }

    /// [`Self::reduced_step`] on matrices, for any number of controls.
    fn reduced_step_matrices(
        &self,
        k: usize,
        hbar: DMatrix<f64>,
        floor: f64,
        report: &mut ConvexificationReport,
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        let ns = self.stages[k].states.len();
        let total = hbar.nrows();
        let nu = total - ns;
        if nu == 0 {
            // a stage without controls (the last node of a phase before a link): all of
            // its curvature goes on to the previous stage
            let pk = 0.5 * (&hbar + hbar.transpose());
            return (less_cost_to_go(hbar, &pk), pk);
        }
        let r = hbar.view((ns, ns), (nu, nu)).into_owned();
        let r_eigen = SymmetricEigen::new(0.5 * (&r + r.transpose()));
        let r_min = r_eigen.eigenvalues.min();
        let mut eigenvalues = r_eigen.eigenvalues.clone();
        if r_min < floor {
            report.modified_blocks += 1;
            match self.fallback {
                StageFallback::RegularizeStage => {
                    return regularized_stage(&hbar, ns, floor, report);
                }
                StageFallback::MirrorReducedHessian => {
                    let largest = eigenvalues.amax();
                    eigenvalues = eigenvalues.map(|l| mirrored(l, floor, largest));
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
        (less_cost_to_go(stage, &pk), pk)
    }
}

impl StagewiseConvexification {
    /// [`Self::reduced_step`] for a stage with one control, where `R` is the number `r`: the
    /// same operations on numbers instead of 1 x 1 matrices, so the same results bit for bit
    /// without the general path's eigendecomposition and matrix temporaries. (nalgebra's
    /// eigenvalue of `[r]` is `(r / |r|) |r| = r`, its eigenvector 1; its small products add
    /// the terms in index order, here one term each.)
    fn reduced_step_one_control(
        &self,
        k: usize,
        hbar: DMatrix<f64>,
        floor: f64,
        report: &mut ConvexificationReport,
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        let ns = self.stages[k].states.len();
        let r = 0.5 * (hbar[(ns, ns)] + hbar[(ns, ns)]);
        let mut eigenvalue = r;
        if r < floor {
            report.modified_blocks += 1;
            match self.fallback {
                StageFallback::RegularizeStage => {
                    return regularized_stage(&hbar, ns, floor, report);
                }
                StageFallback::MirrorReducedHessian => {
                    eigenvalue = mirrored(r, floor, r.abs());
                    report.regularization = report.regularization.max(eigenvalue - r);
                }
            }
        }
        let r_inverse = 1.0 / eigenvalue;
        // P_k = Q - S' R^-1 S, symmetrized
        let mut pk = DMatrix::from_fn(ns, ns, |i, j| {
            hbar[(i, j)] - hbar[(ns, i)] * r_inverse * hbar[(ns, j)]
        });
        pk = DMatrix::from_fn(ns, ns, |i, j| 0.5 * (pk[(i, j)] + pk[(j, i)]));
        let mut stage = hbar;
        stage[(ns, ns)] = eigenvalue;
        (less_cost_to_go(stage, &pk), pk)
    }
}

/// The fallback [`StageFallback::MirrorReducedHessian`] on one eigenvalue `l` of `R` (its
/// eigenvalues' largest magnitude `largest`): `l` if at least `floor`, else `|l|` raised to
/// `max(floor, RELATIVE_FLOOR largest)`.
fn mirrored(l: f64, floor: f64, largest: f64) -> f64 {
    if l >= floor {
        l
    } else {
        l.abs().max(floor.max(RELATIVE_FLOOR * largest))
    }
}

/// The fallback [`StageFallback::RegularizeStage`]: the stage matrix `hbar` with its
/// eigenvalues raised to `floor`, and `P_k = 0` (`ns` states).
fn regularized_stage(
    hbar: &DMatrix<f64>,
    ns: usize,
    floor: f64,
    report: &mut ConvexificationReport,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let (stage, raised) = modify_eigenvalues(hbar, floor, |l, f| l.max(f));
    report.regularization = report.regularization.max(raised);
    (stage, DMatrix::zeros(ns, ns))
}

/// Stage k's matrix with the cost-to-go `pk` taken off its state block.
fn less_cost_to_go(mut stage: DMatrix<f64>, pk: &DMatrix<f64>) -> DMatrix<f64> {
    let ns = pk.nrows();
    let mut top = stage.view_mut((0, 0), (ns, ns));
    top -= pk;
    stage
}

/// The part of the cost-to-go `p0` of stage 0 that goes back onto stage 0's states, where
/// nothing is left to move it to. `held` (orthonormal rows on the stage-0 states) spans the
/// directions the QP cannot move in (states fixed by equal bounds; with the carried
/// recursion, every row left on the states); the others are free (a free initial state, the
/// final-time and parameter copies). In the basis `[Z Y]` of free and held directions `p0`
/// is `[A B; B' D]`. The free block `A` is kept exactly but for its negative eigenvalues
/// (the QP is not convex there), raised to 0; one below `-tolerance` is reported as a
/// modified block, since the QP is then no longer the exact-Hessian one. The coupling `B` is kept where it
/// lies in the range of `A` (elsewhere no curvature on the held directions could make the
/// matrix PSD, and dropping it changes only the held directions' rows), and `D` is raised by
/// the negative part of its Schur complement `D - B' A^+ B`, so the result is PSD: on the
/// held directions, which do not move, extra curvature leaves the QP solution unchanged.
fn initial_cost_to_go(
    p0: &DMatrix<f64>,
    held: &DMatrix<f64>,
    tolerance: f64,
    report: &mut ConvexificationReport,
) -> DMatrix<f64> {
    let ns = p0.nrows();
    if ns == 0 {
        return p0.clone();
    }
    let on_free = DMatrix::<f64>::identity(ns, ns) - held.transpose() * held;
    let split = SymmetricEigen::new(0.5 * (&on_free + on_free.transpose()));
    let columns = |free: bool| -> Vec<usize> {
        (0..ns)
            .filter(|&i| (split.eigenvalues[i] > 0.5) == free)
            .collect()
    };
    let pick =
        |cols: &[usize]| DMatrix::from_fn(ns, cols.len(), |r, c| split.eigenvectors[(r, cols[c])]);
    let (z, y) = (pick(&columns(true)), pick(&columns(false)));
    if z.ncols() == 0 {
        // every direction held: any PSD curvature will do
        return modify_eigenvalues(p0, 0.0, |l, f| l.max(f)).0;
    }
    let a = z.transpose() * p0 * &z;
    let b = z.transpose() * p0 * &y;
    let d = y.transpose() * p0 * &y;
    let a_eigen = SymmetricEigen::new(0.5 * (&a + a.transpose()));
    let lowest = a_eigen.eigenvalues.iter().copied().fold(0.0, f64::min);
    if -lowest > tolerance {
        report.modified_blocks += 1;
        report.regularization = report.regularization.max(-lowest);
    }
    let largest = a_eigen.eigenvalues.amax().max(1.0);
    let range: Vec<usize> = (0..a.nrows())
        .filter(|&i| a_eigen.eigenvalues[i] > 1e-10 * largest)
        .collect();
    let v = DMatrix::from_fn(a.nrows(), range.len(), |r, c| {
        a_eigen.eigenvectors[(r, range[c])]
    });
    let inverse = DMatrix::from_diagonal(&DVector::from_iterator(
        range.len(),
        range.iter().map(|&i| 1.0 / a_eigen.eigenvalues[i]),
    ));
    let a_kept = &a_eigen.eigenvectors
        * DMatrix::from_diagonal(&a_eigen.eigenvalues.map(|l| l.max(0.0)))
        * a_eigen.eigenvectors.transpose();
    let vb = v.transpose() * &b;
    let b_kept = &v * &vb;
    let schur = &d - vb.transpose() * &inverse * &vb;
    let (schur_psd, _) = modify_eigenvalues(&schur, 0.0, |l, f| l.max(f));
    let d_kept = &d + (schur_psd - &schur);
    let zb = &z * &b_kept * y.transpose();
    &z * a_kept * z.transpose() + &zb + zb.transpose() + &y * d_kept * y.transpose()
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

impl StagewiseConvexification {
    /// The backward recursion: the convexified stage matrices and the report. With
    /// `carried_floor`, the active constraints are carried along the stages and every reduced
    /// Hessian must reach that floor (at least `floor`); such a recursion stops at the first
    /// stage that needs the fallback (its result is then not used, and the report says so).
    /// Without, the plain recursion.
    fn recursion(
        &self,
        input: &ConvexificationInput<'_>,
        hessian_values: &[f64],
        carried_floor: Option<f64>,
    ) -> Recursion {
        let carry = carried_floor.is_some();
        let floor = carried_floor.map_or(self.floor, |f| f.max(self.floor));
        let n = self.stages.len() - 1;
        let mut report = ConvexificationReport::default();
        let mut convexified = vec![DMatrix::zeros(0, 0); n + 1];
        let mut cost_to_go = vec![DMatrix::zeros(0, 0); n];
        // P_N = H_N; the terminal stage keeps H_N - P_N = 0.
        let mut p = self.stage_matrix_with(carry, n, hessian_values);
        convexified[n] = DMatrix::zeros(p.nrows(), p.ncols());
        let mut d = if carry {
            split_constraints(&self.local_constraints(n, input), p.nrows()).state_rows
        } else {
            DMatrix::zeros(0, p.nrows())
        };
        for k in (0..n).rev() {
            let ab = self.dynamics_matrix(k, input);
            let hbar = self.stage_matrix_with(carry, k, hessian_values) + ab.transpose() * &p * &ab;
            let mut rows: Vec<DVector<f64>> = Vec::new();
            if carry {
                let m = &d * &ab;
                rows.extend((0..m.nrows()).map(|i| m.row(i).transpose()));
                rows.extend(self.local_constraints(k, input));
            }
            let (stage, pk, dk) = self.backward_step(k, hbar, &rows, floor, &mut report);
            if carry && report.modified_blocks > 0 {
                break;
            }
            convexified[k] = stage;
            cost_to_go[k] = std::mem::replace(&mut p, pk);
            d = dk;
        }
        let stage_fallbacks = report.modified_blocks;
        if !(carry && stage_fallbacks > 0) {
            // p = P_0; the plain recursion's held directions are the fixed states
            let held = if carry { d } else { self.fixed_rows(0) };
            let kept = initial_cost_to_go(&p, &held, self.floor, &mut report);
            let ns = kept.nrows();
            let mut top = convexified[0].view_mut((0, 0), (ns, ns));
            top += &kept;
        }
        Recursion {
            convexified,
            cost_to_go,
            report,
            stage_fallbacks,
        }
    }
}

/// What one backward recursion gives.
struct Recursion {
    /// The convexified stage matrices.
    convexified: Vec<DMatrix<f64>>,
    /// `P_{k+1}` moved onto each stage k.
    cost_to_go: Vec<DMatrix<f64>>,
    /// Every modification, the initial cost-to-go's included.
    report: ConvexificationReport,
    /// Stages that needed the fallback (the initial cost-to-go not counted).
    stage_fallbacks: usize,
}

impl Convexification for StagewiseConvexification {
    fn required_pattern(
        &self,
        _variables: usize,
        _blocks: &[std::ops::Range<usize>],
        _hessian_pattern: &[(usize, usize)],
    ) -> Vec<(usize, usize)> {
        let mut entries = Vec::new();
        for k in 0..self.stages.len() {
            let vars = self.stage_variables(k);
            for a in 0..vars.len() {
                for b in a..vars.len() {
                    entries.push((vars[a].min(vars[b]), vars[a].max(vars[b])));
                }
            }
        }
        entries
    }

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
            self.assign_entries();
            self.assign_rows(input);
        }
        let plain = self.recursion(input, hessian_values, None);
        let Recursion {
            convexified,
            cost_to_go,
            report,
            ..
        } = if self.active_set_recursion
            && plain.report.modified_blocks > 0
            && max_violation(input) < ACTIVE_SET_VIOLATION
        {
            // the carried recursion is used when no stage needed the fallback (it may still
            // have raised the initial cost-to-go's free directions, and then says so)
            let carried = self.recursion(input, hessian_values, Some(ACTIVE_SET_FLOOR));
            if carried.stage_fallbacks == 0 {
                carried
            } else {
                plain
            }
        } else {
            plain
        };
        self.cost_to_go = cost_to_go;
        for owned in &self.owned {
            for &(_, _, p) in owned {
                hessian_values[p] = 0.0;
            }
        }
        for (k, stage) in convexified.iter().enumerate() {
            self.add_stage(k, stage, hessian_values);
        }
        if hessian_values.iter().any(|v| !v.is_finite()) {
            return Err("stage-wise convexification produced a non-finite Hessian".into());
        }
        Ok(report)
    }

    /// `P_{k+1} b_k` on the states of stage k + 1, with `b_k = c0` of the rows continuing
    /// them: with `x_{k+1} = [A B] w_k + b_k` the moved curvature
    /// `(A x + B u)' P (A x + B u) - x_{k+1}' P x_{k+1}` is `-2 b_k' P x_{k+1}` plus a constant
    /// on the QP's feasible set, so this term makes the QP the exact-Hessian one there even
    /// where the continuity rows are violated (module docs).
    fn gradient_correction(&self, c0: &[f64], correction: &mut [f64]) {
        for (k, p) in self.cost_to_go.iter().enumerate() {
            let b = self.continuation_constants(k, c0);
            if p.nrows() != b.len() || b.iter().all(|&v| v == 0.0) {
                continue;
            }
            let pb = p * b;
            for (&v, w) in self.stages[k + 1].states.iter().zip(pb.iter()) {
                correction[v] += w;
            }
        }
    }

    /// Adds `P_{k+1} (d x_{k+1} - b_k)` to the multipliers of the rows continuing stage
    /// k + 1's states: the gradient of the moved curvature on the QP's feasible set, which
    /// lies in the span of those rows.
    fn recover_multipliers(&self, c0: &[f64], step: &[f64], multipliers: &mut [f64]) {
        for (k, p) in self.cost_to_go.iter().enumerate() {
            let b = self.continuation_constants(k, c0);
            if p.nrows() != b.len() {
                continue;
            }
            let states = &self.stages[k + 1].states;
            let dx = DVector::from_iterator(states.len(), states.iter().map(|&v| step[v]));
            let y = p * (dx - b);
            for (row, yi) in self.dynamics_rows[k].iter().zip(y.iter()) {
                if let Some(r) = row {
                    multipliers[*r] += yi;
                }
            }
        }
    }
}

impl StagewiseConvexification {
    /// `b_k`: c0 of the rows continuing stage k + 1's states (0 for a node control).
    fn continuation_constants(&self, k: usize, c0: &[f64]) -> DVector<f64> {
        let rows = &self.dynamics_rows[k];
        DVector::from_iterator(rows.len(), rows.iter().map(|r| r.map_or(0.0, |r| c0[r])))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic pseudo-random number in [-1, 1] (no dependency needed).
    fn noise(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    /// The one-control recursion step on numbers equals the matrix step bit for bit: stage
    /// matrix, cost-to-go and report, with R above the floor, just below it and negative,
    /// for both fallbacks, at stage 0 and later.
    #[test]
    fn one_control_step_equals_the_matrix_step_bit_for_bit() {
        let mut seed = 11;
        for fallback in [
            StageFallback::RegularizeStage,
            StageFallback::MirrorReducedHessian,
        ] {
            let strategy = StagewiseConvexification::new(
                1e-6,
                fallback,
                &[false; 5],
                vec![vec![0, 1], vec![3, 4]],
                vec![Vec::new(), Vec::new()],
                vec![vec![2], Vec::new()],
                vec![vec![0, 1]],
                Vec::new(),
                &[(0, 0), (0, 2), (0, 3), (1, 1), (1, 2), (1, 4)],
            );
            for k in [0, 1] {
                for r in [2.5, 3e-7, -0.4, 0.0] {
                    let mut hbar = DMatrix::from_fn(3, 3, |_, _| noise(&mut seed));
                    hbar = &hbar + hbar.transpose();
                    hbar[(2, 2)] = r;
                    let (mut a, mut b) = (
                        ConvexificationReport::default(),
                        ConvexificationReport::default(),
                    );
                    let one = strategy.reduced_step_one_control(k, hbar.clone(), 1e-6, &mut a);
                    let general = strategy.reduced_step_matrices(k, hbar, 1e-6, &mut b);
                    let bits = |m: &DMatrix<f64>| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&one.0), bits(&general.0), "{fallback:?} k {k} r {r}");
                    assert_eq!(bits(&one.1), bits(&general.1), "{fallback:?} k {k} r {r}");
                    assert_eq!(a.modified_blocks, b.modified_blocks);
                    assert_eq!(a.regularization.to_bits(), b.regularization.to_bits());
                    assert_eq!(a.modified_blocks, usize::from(r < 1e-6));
                }
            }
        }
    }

    /// A shooting-structured equality QP: nx = 2 states and one control per node, N = 4
    /// intervals, linearized continuity `A_k s_k + B_k q_k (+ C_k q_{k+1}) - s_{k+1} = 0`, the
    /// initial state fixed, and per-interval Hessian pieces that are indefinite in the states
    /// but have positive control curvature.
    struct TestQp {
        n: usize,
        stage_states: Vec<Vec<usize>>,
        stage_controls: Vec<Vec<usize>>,
        continuity_rows: Vec<Vec<usize>>,
        jacobian: Vec<(usize, usize, f64)>,
        pieces: Vec<(Vec<usize>, DMatrix<f64>)>,
    }

    fn test_qp(linear: bool) -> TestQp {
        let (nx, intervals) = (2, 4);
        let per_node = nx + 1;
        let s = |k: usize| (k * per_node..k * per_node + nx).collect::<Vec<_>>();
        let q = |k: usize| vec![k * per_node + nx];
        let n = (intervals + 1) * per_node;
        let mut seed = 7;
        let mut jacobian = Vec::new();
        let mut pieces = Vec::new();
        let mut continuity_rows = Vec::new();
        for k in 0..intervals {
            let mut inputs = s(k);
            inputs.extend(q(k));
            if linear {
                inputs.extend(q(k + 1));
            }
            let rows: Vec<usize> = (k * nx..(k + 1) * nx).collect();
            for (i, &r) in rows.iter().enumerate() {
                for &v in &inputs {
                    let diagonal = if v == s(k)[i] { 1.0 } else { 0.0 };
                    jacobian.push((r, v, diagonal + 0.3 * noise(&mut seed)));
                }
                jacobian.push((r, s(k + 1)[i], -1.0));
            }
            continuity_rows.push(rows);
            let m = inputs.len();
            let mut h = DMatrix::from_fn(m, m, |_, _| noise(&mut seed));
            h = 0.5 * (&h + h.transpose());
            for j in nx..m {
                h[(j, j)] += 3.0;
            }
            pieces.push((inputs, h));
        }
        // terminal state cost, indefinite
        pieces.push((
            s(intervals),
            DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.5, -0.8]),
        ));
        if !linear {
            // the unused last-node control of the piecewise-constant layout
            pieces.push((q(intervals), DMatrix::identity(1, 1)));
        }
        let (stage_states, stage_controls) = (0..=intervals)
            .map(|k| {
                if linear && k == 0 {
                    (s(0), q(0).into_iter().chain(q(1)).collect())
                } else if linear {
                    let states = s(k).into_iter().chain(q(k)).collect();
                    let controls = if k < intervals { q(k + 1) } else { vec![] };
                    (states, controls)
                } else {
                    let controls = if k < intervals { q(k) } else { vec![] };
                    (s(k), controls)
                }
            })
            .unzip();
        TestQp {
            n,
            stage_states,
            stage_controls,
            continuity_rows,
            jacobian,
            pieces,
        }
    }

    /// Solves min 1/2 d'Hd + g'd s.t. J d = 0, d[s_0] = (0.3, -0.2) through the dense KKT
    /// system.
    fn solve_qp(qp: &TestQp, h: &DMatrix<f64>) -> DVector<f64> {
        solve_qp_holding(qp, h, &[])
    }

    /// The test QP's Hessian, summed from its pieces.
    fn dense_hessian(qp: &TestQp) -> DMatrix<f64> {
        let mut dense = DMatrix::zeros(qp.n, qp.n);
        for (inputs, h) in &qp.pieces {
            for (a, &va) in inputs.iter().enumerate() {
                for (b, &vb) in inputs.iter().enumerate() {
                    dense[(va, vb)] += h[(a, b)];
                }
            }
        }
        dense
    }

    /// What the strategy sees of the test QP besides its Hessian: the Jacobian pattern (empty:
    /// no constraint rows of its own), the constraint values (also their bounds and
    /// multipliers), x with its bounds and the bound multipliers (empty: none).
    struct TestPoint<'a> {
        jacobian_rows: &'a [usize],
        jacobian_cols: &'a [usize],
        constraints: &'a [f64],
        x: &'a [f64],
        lower: &'a [f64],
        upper: &'a [f64],
        bound_multipliers: &'a [f64],
    }

    /// Runs `strategy` on the Hessian `dense` of the test QP in the QP pattern (the strategy's,
    /// the pieces', the diagonal); returns the convexified Hessian and the report.
    fn run_strategy(
        strategy: &mut StagewiseConvexification,
        qp: &TestQp,
        dense: &DMatrix<f64>,
        point: &TestPoint<'_>,
    ) -> (DMatrix<f64>, ConvexificationReport) {
        let mut pattern: Vec<(usize, usize)> = strategy.required_pattern(qp.n, &[], &[]);
        for (inputs, _) in &qp.pieces {
            for &a in inputs {
                for &b in inputs {
                    pattern.push((a.min(b), a.max(b)));
                }
            }
        }
        pattern.extend((0..qp.n).map(|j| (j, j)));
        pattern.sort_by_key(|&(r, c)| (c, r));
        pattern.dedup();
        let rows: Vec<usize> = pattern.iter().map(|e| e.0).collect();
        let cols: Vec<usize> = pattern.iter().map(|e| e.1).collect();
        let mut values: Vec<f64> = pattern.iter().map(|&(r, c)| dense[(r, c)]).collect();
        let jacobian_values: Vec<f64> = qp.jacobian.iter().map(|&(_, _, a)| a).collect();
        let input = ConvexificationInput {
            variables: qp.n,
            iteration: 0,
            hessian_rows: &rows,
            hessian_cols: &cols,
            jacobian_rows: point.jacobian_rows,
            jacobian_cols: point.jacobian_cols,
            jacobian_values: &jacobian_values,
            constraint_lower: point.constraints,
            constraint_upper: point.constraints,
            constraint_values: point.constraints,
            multipliers: point.constraints,
            variable_values: point.x,
            variable_lower: point.lower,
            variable_upper: point.upper,
            bound_multipliers: point.bound_multipliers,
            blocks: &[],
        };
        let report = strategy.convexify(&input, &mut values).unwrap();
        let mut convex = DMatrix::zeros(qp.n, qp.n);
        for (&(r, c), v) in pattern.iter().zip(&values) {
            convex[(r, c)] = *v;
            convex[(c, r)] = *v;
        }
        (convex, report)
    }

    /// Runs the strategy on the test QP; returns (exact H, convexified H, report).
    fn convexify(qp: &TestQp) -> (DMatrix<f64>, DMatrix<f64>, ConvexificationReport) {
        let (_, exact, convex, report) = convexify_keeping_strategy(qp);
        (exact, convex, report)
    }

    /// As [`convexify`], also returning the strategy (with its cost-to-go matrices).
    fn convexify_keeping_strategy(
        qp: &TestQp,
    ) -> (
        StagewiseConvexification,
        DMatrix<f64>,
        DMatrix<f64>,
        ConvexificationReport,
    ) {
        convexify_fixing(qp, &[0, 1])
    }

    /// As [`convexify_keeping_strategy`] with the variables `fixed` (fixed by equal bounds).
    fn convexify_fixing(
        qp: &TestQp,
        fixed_variables: &[usize],
    ) -> (
        StagewiseConvexification,
        DMatrix<f64>,
        DMatrix<f64>,
        ConvexificationReport,
    ) {
        let dense = dense_hessian(qp);
        let jacobian_pattern: Vec<(usize, usize)> =
            qp.jacobian.iter().map(|&(r, v, _)| (r, v)).collect();
        let mut fixed = vec![false; qp.n];
        for &v in fixed_variables {
            fixed[v] = true;
        }
        let chained = vec![Vec::new(); qp.stage_states.len()];
        let mut strategy = StagewiseConvexification::new(
            1e-8,
            StageFallback::RegularizeStage,
            &fixed,
            qp.stage_states.clone(),
            chained,
            qp.stage_controls.clone(),
            qp.continuity_rows.clone(),
            Vec::new(),
            &jacobian_pattern,
        );
        let zeros = vec![0.0; qp.jacobian.len()];
        let point = TestPoint {
            jacobian_rows: &[],
            jacobian_cols: &[],
            constraints: &zeros,
            x: &[],
            lower: &[],
            upper: &[],
            bound_multipliers: &[],
        };
        let (convex, report) = run_strategy(&mut strategy, qp, &dense, &point);
        (strategy, dense, convex, report)
    }

    /// Solves min 1/2 d'Hd + g'd s.t. c0 + J d = 0 (the continuity rows), d[s_0] = (0.3,
    /// -0.2) through the dense KKT system; returns d and the continuity multipliers lambda
    /// (H d + g + J'lambda + (initial-state terms) = 0).
    fn solve_kkt(
        qp: &TestQp,
        h: &DMatrix<f64>,
        g: &DVector<f64>,
        c0: &[f64],
    ) -> (DVector<f64>, DVector<f64>) {
        let (d, lambda, _) = solve_kkt_pinning(qp, h, g, c0, &[(0, 0.3), (1, -0.2)]);
        (d, lambda)
    }

    /// As [`solve_kkt`] with the steps of the variables `pinned` fixed at the given values;
    /// also returns the pinning rows' multipliers (the fixed variables' bound multipliers).
    fn solve_kkt_pinning(
        qp: &TestQp,
        h: &DMatrix<f64>,
        g: &DVector<f64>,
        c0: &[f64],
        pinned: &[(usize, f64)],
    ) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
        let (n, m, np) = (qp.n, c0.len(), pinned.len());
        let mut kkt = DMatrix::zeros(n + m + np, n + m + np);
        kkt.view_mut((0, 0), (n, n)).copy_from(h);
        for &(r, v, a) in &qp.jacobian {
            kkt[(n + r, v)] = a;
            kkt[(v, n + r)] = a;
        }
        let mut rhs = DVector::zeros(n + m + np);
        for (i, &(v, value)) in pinned.iter().enumerate() {
            kkt[(n + m + i, v)] = 1.0;
            kkt[(v, n + m + i)] = 1.0;
            rhs[n + m + i] = value;
        }
        for j in 0..n {
            rhs[j] = -g[j];
        }
        for (r, c) in c0.iter().enumerate() {
            rhs[n + r] = -c;
        }
        let x = kkt.lu().solve(&rhs).expect("KKT matrix is regular");
        (
            x.rows(0, n).into(),
            x.rows(n, m).into(),
            x.rows(n + m, np).into(),
        )
    }

    /// The test QP with the second initial state free (only s_0[0] fixed) and extra curvature
    /// `[fixed_curvature, 3; 3, free_curvature]` on the initial states.
    fn free_initial_state_qp(fixed_curvature: f64, free_curvature: f64) -> TestQp {
        let mut qp = test_qp(false);
        qp.pieces.push((
            vec![0, 1],
            DMatrix::from_row_slice(2, 2, &[fixed_curvature, 3.0, 3.0, free_curvature]),
        ));
        qp
    }

    /// A free initial state keeps its exact curvature: the cost-to-go left on stage 0 is
    /// indefinite only along the fixed initial state, so the convexified QP (with the gradient
    /// correction and the recovered multipliers) is the exact-Hessian QP, reported unmodified.
    /// Raising the negative eigenvalue of the whole cost-to-go instead would also change the
    /// coupled free direction (a step error of order 1).
    #[test]
    fn free_initial_state_keeps_its_exact_curvature() {
        let qp = free_initial_state_qp(-50.0, 40.0);
        let (strategy, exact, convex, report) = convexify_fixing(&qp, &[0]);
        assert_eq!(report.modified_blocks, 0, "{report:?}");
        let mut seed = 99;
        let c0: Vec<f64> = (0..qp.continuity_rows.len() * 2)
            .map(|_| 0.5 * noise(&mut seed))
            .collect();
        let g = DVector::from_fn(qp.n, |_, _| noise(&mut seed));
        // a state fixed by equal bounds at its value does not move
        let pinned = [(0, 0.0)];
        let (d_exact, lambda_exact, nu_exact) = solve_kkt_pinning(&qp, &exact, &g, &c0, &pinned);
        let mut correction = vec![0.0; qp.n];
        strategy.gradient_correction(&c0, &mut correction);
        let corrected = &g + DVector::from_vec(correction);
        let (d, mut lambda, nu) = solve_kkt_pinning(&qp, &convex, &corrected, &c0, &pinned);
        strategy.recover_multipliers(&c0, d.as_slice(), lambda.as_mut_slice());
        let step_error = (&d - &d_exact).amax() / d_exact.amax();
        let multiplier_error = (&lambda - &lambda_exact).amax() / lambda_exact.amax();
        assert!(step_error < 1e-10, "step error {step_error:e}");
        assert!(
            multiplier_error < 1e-10,
            "multiplier error {multiplier_error:e}"
        );
        // the fixed state's bound multiplier too: the coupling to the free state is kept
        let bound_error = (&nu - &nu_exact).amax() / nu_exact.amax();
        assert!(
            bound_error < 1e-10,
            "bound multiplier error {bound_error:e}"
        );
        let convex_min = SymmetricEigen::new(convex.clone()).eigenvalues.min();
        assert!(
            convex_min > -1e-9,
            "convexified Hessian indefinite: {convex_min:e}"
        );
        let exact_min = SymmetricEigen::new(exact).eigenvalues.min();
        assert!(
            exact_min < -1.0,
            "the exact Hessian must be indefinite: {exact_min:e}"
        );
    }

    /// Negative curvature along a free initial state is a nonconvex QP: the strategy raises it
    /// and reports a modified block, so the solver does not take the QP for the exact one.
    #[test]
    fn negative_curvature_on_a_free_initial_state_is_reported() {
        let qp = free_initial_state_qp(50.0, -40.0);
        let (_, _, convex, report) = convexify_fixing(&qp, &[0]);
        assert!(report.modified_blocks >= 1, "{report:?}");
        assert!(report.regularization > 1.0, "{report:?}");
        let convex_min = SymmetricEigen::new(convex).eigenvalues.min();
        assert!(
            convex_min > -1e-9,
            "convexified Hessian indefinite: {convex_min:e}"
        );
    }

    /// With continuity residuals (c0 != 0, as before any full step), the convexified QP with
    /// the strategy's gradient correction has the exact-Hessian QP's step, and its recovered
    /// multipliers are the exact QP's; without the correction the step differs.
    #[test]
    fn gradient_correction_and_recovered_multipliers_give_the_exact_qp() {
        for linear in [false, true] {
            let qp = test_qp(linear);
            let (strategy, exact, convex, report) = convexify_keeping_strategy(&qp);
            assert_eq!(report.modified_blocks, 0, "no stage needed regularization");
            let mut seed = 2024;
            let m = qp.continuity_rows.len() * 2;
            let c0: Vec<f64> = (0..m).map(|_| 0.5 * noise(&mut seed)).collect();
            let g = DVector::from_fn(qp.n, |_, _| noise(&mut seed));
            let (d_exact, lambda_exact) = solve_kkt(&qp, &exact, &g, &c0);
            let mut correction = vec![0.0; qp.n];
            strategy.gradient_correction(&c0, &mut correction);
            let corrected = &g + DVector::from_vec(correction);
            let (d, mut lambda) = solve_kkt(&qp, &convex, &corrected, &c0);
            let unrecovered = (&lambda - &lambda_exact).amax() / lambda_exact.amax();
            assert!(
                unrecovered > 1e-3,
                "the convexified QP's own multipliers differ"
            );
            strategy.recover_multipliers(&c0, d.as_slice(), lambda.as_mut_slice());
            let step_error = (&d - &d_exact).amax() / d_exact.amax();
            let multiplier_error = (&lambda - &lambda_exact).amax() / lambda_exact.amax();
            assert!(
                step_error < 1e-10,
                "linear {linear}: step error {step_error:e}"
            );
            assert!(
                multiplier_error < 1e-10,
                "linear {linear}: multiplier error {multiplier_error:e}"
            );
            let (d_plain, _) = solve_kkt(&qp, &convex, &g, &c0);
            let plain_error = (&d_plain - &d_exact).amax() / d_exact.amax();
            assert!(
                plain_error > 1e-3,
                "linear {linear}: without the correction the step should differ ({plain_error:e})"
            );
        }
    }

    fn check_same_solution(linear: bool) {
        let qp = test_qp(linear);
        let (exact, convex, report) = convexify(&qp);
        let exact_min = SymmetricEigen::new(exact.clone()).eigenvalues.min();
        let convex_min = SymmetricEigen::new(convex.clone()).eigenvalues.min();
        assert!(
            exact_min < -0.1,
            "test Hessian must be indefinite: {exact_min}"
        );
        assert!(
            convex_min > -1e-9,
            "convexified Hessian not PSD: {convex_min}"
        );
        assert_eq!(report.modified_blocks, 0, "no stage needed regularization");
        let d_exact = solve_qp(&qp, &exact);
        let d_convex = solve_qp(&qp, &convex);
        let err = (&d_exact - &d_convex).amax() / d_exact.amax();
        assert!(err < 1e-10, "QP solutions differ by {err:e}");
    }

    #[test]
    fn piecewise_constant_qp_solution_is_unchanged() {
        check_same_solution(false);
    }

    #[test]
    fn piecewise_linear_qp_solution_is_unchanged() {
        check_same_solution(true);
    }

    /// Solves the test QP with the steps of `fixed` variables held at 0 besides the
    /// initial-state step, through the dense KKT system.
    fn solve_qp_holding(qp: &TestQp, h: &DMatrix<f64>, fixed: &[usize]) -> DVector<f64> {
        let m = qp.continuity_rows.len() * 2;
        let rows = m + 2 + fixed.len();
        let n = qp.n;
        let mut kkt = DMatrix::zeros(n + rows, n + rows);
        kkt.view_mut((0, 0), (n, n)).copy_from(h);
        for &(r, v, a) in &qp.jacobian {
            kkt[(n + r, v)] = a;
            kkt[(v, n + r)] = a;
        }
        for (i, &v) in [0, 1].iter().chain(fixed).enumerate() {
            kkt[(n + m + i, v)] = 1.0;
            kkt[(v, n + m + i)] = 1.0;
        }
        let mut rhs = DVector::zeros(n + rows);
        let mut seed = 99;
        for j in 0..n {
            rhs[j] = -noise(&mut seed);
        }
        rhs[n + m] = 0.3;
        rhs[n + m + 1] = -0.2;
        kkt.lu()
            .solve(&rhs)
            .expect("KKT matrix is regular")
            .rows(0, n)
            .into()
    }

    /// A terminal state fixed by equal bounds, with strong negative curvature along it, and
    /// the last control held at its upper bound, with negative curvature in that control: the
    /// plain recursion regularizes the last stage, the recursion carrying the active constraints needs no regularization and
    /// leaves the QP solution (those steps held at zero) unchanged.
    #[test]
    fn carried_active_constraints_keep_the_qp_solution() {
        let mut qp = test_qp(false);
        let (terminal_state, last_control) = (12, 11);
        let last = qp
            .pieces
            .iter()
            .position(|(v, _)| v.contains(&last_control))
            .unwrap();
        qp.pieces[last].1[(2, 2)] -= 20.0;
        // strong negative curvature along the fixed terminal state
        let terminal = qp
            .pieces
            .iter()
            .position(|(v, _)| v[0] == terminal_state)
            .unwrap();
        qp.pieces[terminal].1[(0, 0)] = -30.0;
        let dense = dense_hessian(&qp);
        let jacobian_pattern: Vec<(usize, usize)> =
            qp.jacobian.iter().map(|&(r, v, _)| (r, v)).collect();
        let jacobian_rows: Vec<usize> = jacobian_pattern.iter().map(|e| e.0).collect();
        let jacobian_cols: Vec<usize> = jacobian_pattern.iter().map(|e| e.1).collect();
        let mut fixed = vec![false; qp.n];
        for v in [0, 1, terminal_state] {
            fixed[v] = true;
        }
        let (mut lower, mut upper) = (vec![-10.0; qp.n], vec![10.0; qp.n]);
        let mut values = vec![0.0; qp.n];
        let mut bound_multipliers = vec![0.0; qp.n];
        for v in [0, 1, terminal_state] {
            (lower[v], upper[v]) = (0.0, 0.0);
        }
        upper[last_control] = 1.0;
        values[last_control] = 1.0;
        bound_multipliers[last_control] = 2.0;
        let m = qp.continuity_rows.len() * 2;
        let zeros = vec![0.0; m];
        let run = |active_set_recursion: bool| {
            let mut strategy = StagewiseConvexification::new(
                1e-8,
                StageFallback::RegularizeStage,
                &fixed,
                qp.stage_states.clone(),
                vec![Vec::new(); qp.stage_states.len()],
                qp.stage_controls.clone(),
                qp.continuity_rows.clone(),
                Vec::new(),
                &jacobian_pattern,
            );
            strategy.active_set_recursion = active_set_recursion;
            let point = TestPoint {
                jacobian_rows: &jacobian_rows,
                jacobian_cols: &jacobian_cols,
                constraints: &zeros,
                x: &values,
                lower: &lower,
                upper: &upper,
                bound_multipliers: &bound_multipliers,
            };
            run_strategy(&mut strategy, &qp, &dense, &point)
        };
        let (_, plain) = run(false);
        assert!(
            plain.modified_blocks > 0,
            "the plain recursion must regularize"
        );
        let (convex, report) = run(true);
        assert_eq!(report.modified_blocks, 0, "{report:?}");
        let convex_min = SymmetricEigen::new(convex.clone()).eigenvalues.min();
        assert!(
            convex_min > -1e-9,
            "convexified Hessian not PSD: {convex_min}"
        );
        let held = [terminal_state, last_control];
        let d_exact = solve_qp_holding(&qp, &dense, &held);
        let d_convex = solve_qp_holding(&qp, &convex, &held);
        let err = (&d_exact - &d_convex).amax() / d_exact.amax();
        assert!(err < 1e-10, "QP solutions differ by {err:e}");
    }
}
