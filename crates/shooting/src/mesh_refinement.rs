//! Mesh refinement: solve, estimate each interval's error ([`IntervalError`]), split the
//! intervals above the tolerance and merge neighbours far below it, warm-start the next mesh
//! from the last solution, until every interval meets the tolerance (docs/shooting.md "Mesh
//! refinement").

use std::io::Write;

use ascent_ode::{sample_trajectory, Method};
use ascent_sqp::SqpStatus;

use crate::guess::InitialGuess;
use crate::solution::OcpSolution;
use crate::solve::{solve_from, OptimalControlProblem, SolveOptions};

use crate::guess::interpolate;
use crate::interval_error::{accurate_method, IntervalError};
use crate::model::OcpModel;
use crate::problem::{ControlParameterization, ProblemError};
use crate::transcription::{NodeValues, Transcription};

/// What mesh refinement aims at and how far it may go.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshRefinement {
    /// Largest error estimate allowed on any interval (dimensionless: state errors over the
    /// state scales, path violations over the path scales).
    pub tolerance: f64,
    /// Largest number of intervals of a mesh (default 2000).
    pub max_intervals: usize,
    /// Largest number of meshes solved, the first included (default 10).
    pub max_meshes: usize,
    /// Whether a phase with piecewise-constant controls may go on with piecewise-linear
    /// controls where that is predicted to cost less (default true; docs/shooting.md "The
    /// control parameterization").
    pub linear_controls: bool,
}

impl MeshRefinement {
    /// Refinement to `tolerance` with the default limits.
    pub fn to_tolerance(tolerance: f64) -> Self {
        Self {
            tolerance,
            max_intervals: 2000,
            max_meshes: 10,
            linear_controls: true,
        }
    }

    pub(crate) fn validate(&self) -> Result<(), ProblemError> {
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(ProblemError::new(
                "transcription.refinement.tolerance",
                format!(
                    "= {}; give a positive error tolerance such as 1e-6",
                    self.tolerance
                ),
            ));
        }
        if self.max_meshes == 0 {
            return Err(ProblemError::new(
                "transcription.refinement.max_meshes",
                "= 0; allow at least 1 mesh (the first is the file's grid)",
            ));
        }
        if self.max_intervals == 0 {
            return Err(ProblemError::new(
                "transcription.refinement.max_intervals",
                "= 0; allow at least as many intervals as the first mesh has",
            ));
        }
        Ok(())
    }
}

/// One solved mesh of a refinement.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshRecord {
    /// Number of intervals N.
    pub intervals: usize,
    /// The SQP's status on this mesh.
    pub status: SqpStatus,
    /// Objective (model units, as minimized).
    pub objective: f64,
    /// SQP iterations on this mesh.
    pub iterations: usize,
    /// Wall-clock seconds of this mesh's SQP solve.
    pub seconds: f64,
    /// Largest error estimate over the intervals ([`IntervalError::max`]).
    pub max_error: f64,
    /// Largest integration error.
    pub max_integration_error: f64,
    /// Largest control-representation error.
    pub max_control_error: f64,
    /// Largest path or state-bound violation between the nodes.
    pub max_path_violation: f64,
    /// Intervals split to make the next mesh (0 for the last mesh).
    pub split: usize,
    /// Pairs of neighbouring intervals merged to make the next mesh.
    pub merged: usize,
    /// The control parameterization of each phase on this mesh (one entry for one phase).
    pub controls: Vec<ControlParameterization>,
    /// The RK4 steps per interval of each phase on this mesh (`None`: an adaptive
    /// integrator).
    pub steps: Vec<Option<usize>>,
}

/// How a refinement ended.
#[derive(Clone, Debug, PartialEq)]
pub struct RefinementOutcome {
    /// The tolerance asked for.
    pub tolerance: f64,
    /// True when the last mesh converged with every interval within the tolerance.
    pub tolerance_met: bool,
    /// Why the refinement stopped, as a sentence.
    pub message: String,
    /// Every mesh solved, in order; the last is the solution's.
    pub meshes: Vec<MeshRecord>,
}

/// Order of each error measure in the interval length h, as used to choose how many pieces an
/// interval is split into: integration (RK4's local error over an interval of fixed steps),
/// control representation, path violation between nodes.
fn orders(controls: ControlParameterization) -> (f64, f64, f64) {
    match controls {
        ControlParameterization::PiecewiseConstant => (4.0, 2.0, 2.0),
        ControlParameterization::PiecewiseLinear => (4.0, 3.0, 2.0),
    }
}

/// Largest number of pieces one interval is split into per mesh.
const MAX_PIECES: usize = 8;

/// An interval's error estimate grows by up to about a fifth when a neighbour is split
/// (its reconstruction then spans unequal lengths: measured 8.8e-7 to 1.04e-6 on the
/// shuttle): a neighbour of a split interval above this share of the tolerance is split
/// as well, so that the next mesh does not find it just above the tolerance.
const GRADING_SHARE: f64 = 0.75;

/// Neighbours are merged when both errors are below `tolerance / MERGE_RATIO`: with orders up
/// to 4 the merged interval's error stays a sixth of the tolerance.
const MERGE_RATIO: f64 = 100.0;

/// The next grid (interval fractions) from the current grid and its errors, with the number
/// of intervals split and of pairs merged; `None` when nothing can change (every interval
/// within the tolerance, or the interval budget spent).
pub(crate) fn next_grid(
    grid: &[f64],
    errors: &[IntervalError],
    controls: ControlParameterization,
    refinement: &MeshRefinement,
) -> Option<(Vec<f64>, usize, usize)> {
    let tol = refinement.tolerance;
    let (oi, oc, op) = orders(controls);
    let pieces_for = |e: &IntervalError| -> usize {
        let need = |v: f64, order: f64| {
            if v > tol {
                (v / tol).powf(1.0 / order).ceil().max(2.0)
            } else {
                1.0
            }
        };
        let p = need(e.integration, oi)
            .max(need(e.control, oc))
            .max(need(e.path, op));
        if p.is_finite() {
            (p as usize).min(MAX_PIECES)
        } else {
            MAX_PIECES
        }
    };
    let mut pieces: Vec<usize> = errors.iter().map(pieces_for).collect();
    // grading: an unsplit neighbour of a split interval above GRADING_SHARE of the
    // tolerance is halved too, and so on along the run of such intervals
    let near = |i: usize| errors[i].max() > GRADING_SHARE * tol;
    let mut graded = true;
    while graded {
        graded = false;
        for i in 0..grid.len() {
            let next_to_split =
                (i > 0 && pieces[i - 1] > 1) || (i + 1 < grid.len() && pieces[i + 1] > 1);
            if pieces[i] == 1 && near(i) && next_to_split {
                pieces[i] = 2;
                graded = true;
            }
        }
    }
    // merge pairs of neighbours (left to right) that are both far below the tolerance
    let mut merge_with_next = vec![false; grid.len()];
    let mut merged = 0;
    let mut k = 0;
    while k + 1 < grid.len() {
        let small = |i: usize| pieces[i] == 1 && errors[i].max() < tol / MERGE_RATIO;
        if small(k) && small(k + 1) {
            merge_with_next[k] = true;
            merged += 1;
            k += 2;
        } else {
            k += 1;
        }
    }
    let base = grid.len() - merged;
    let mut extra: usize = pieces.iter().map(|p| p - 1).sum();
    if base + extra > refinement.max_intervals {
        // the budget goes to the largest errors first
        let budget = refinement.max_intervals.saturating_sub(base);
        let mut order: Vec<usize> = (0..grid.len()).filter(|&i| pieces[i] > 1).collect();
        order.sort_by(|&a, &b| errors[b].max().total_cmp(&errors[a].max()).then(a.cmp(&b)));
        let mut left = budget;
        for i in order {
            let want = pieces[i] - 1;
            let give = want.min(left);
            pieces[i] = 1 + give;
            left -= give;
        }
        extra = budget - left;
    }
    let split = pieces.iter().filter(|&&p| p > 1).count();
    if errors.iter().all(|e| e.max() <= tol) || extra == 0 {
        // the tolerance is met (a coarser mesh is not solved again), or the budget is spent
        return None;
    }
    let mut next = Vec::with_capacity(base + extra);
    let mut k = 0;
    while k < grid.len() {
        if merge_with_next[k] {
            next.push(grid[k] + grid[k + 1]);
            k += 2;
            continue;
        }
        let p = pieces[k];
        for _ in 0..p {
            next.push(grid[k] / p as f64);
        }
        k += 1;
    }
    // the fractions sum to 1 up to rounding; the last node is placed at 1 by the transcription
    let sum: f64 = next.iter().sum();
    next.iter_mut().for_each(|h| *h /= sum);
    Some((next, split, merged))
}

/// The states and the controls of a segment's new nodes (per node, physical units).
type SegmentNodes = (Vec<Vec<f64>>, Vec<Vec<f64>>);

impl<M: OcpModel> Transcription<'_, M> {
    /// The nodes of new grids from this mesh's solution `nodes`, phase by phase (one phase:
    /// the whole horizon): phase j's nodes at its new normalized node times `taus[j]` (0 to
    /// 1 over the phase), from its own old nodes. States are re-integrated accurately from
    /// the old node before each new node with the old controls, piecewise-constant controls
    /// averaged over each new interval (the old value where the interval lies inside an old
    /// one), piecewise-linear controls interpolated; parameters, final time and phase end
    /// times copied from the last node.
    pub(crate) fn resample(
        &self,
        nodes: &NodeValues,
        taus: &[Vec<f64>],
        targets: &[ControlParameterization],
    ) -> Result<NodeValues, String> {
        let l = &self.layout;
        let n_old = l.intervals;
        let segments = if l.phase_nodes.is_empty() {
            vec![(0, n_old)]
        } else {
            l.phase_nodes.clone()
        };
        let mut states = Vec::new();
        let mut controls = Vec::new();
        for ((&(first, last), tau), &target) in segments.iter().zip(taus).zip(targets) {
            let (s, c) = self.resample_segment(nodes, first, last, tau, target)?;
            states.extend(s);
            controls.extend(c);
        }
        let count = states.len();
        Ok(NodeValues {
            states,
            controls,
            parameters: vec![nodes.parameters[n_old].clone(); count],
            final_times: vec![nodes.final_times[n_old]; count],
            phase_end_times: vec![nodes.phase_end_times[n_old].clone(); count],
        })
    }

    /// States and controls (per node) at the new normalized node times `tau` (0 to 1) of the
    /// segment of old nodes `first..=last` (one phase, or all nodes of a one-phase problem),
    /// the controls in the parameterization `target` (a piecewise-constant control becomes
    /// piecewise linear through its interval midpoints, [`Self::midpoint_interpolant`]).
    fn resample_segment(
        &self,
        nodes: &NodeValues,
        first: usize,
        last: usize,
        tau: &[f64],
        target: ControlParameterization,
    ) -> Result<SegmentNodes, String> {
        let n_old = last - first;
        let nx = self.layout.nx;
        let nu = self.layout.nu;
        let old = &self.tau[first..=last];
        let n_new = tau.len() - 1;
        // the old interval (local index) holding each new node
        let holder = |t: f64| -> usize { old.partition_point(|&o| o <= t).clamp(1, n_old) - 1 };
        let mut states = vec![Vec::new(); n_new + 1];
        let method = accurate_method();
        let mut j = 0;
        while j <= n_new {
            let k = holder(tau[j]);
            // the new nodes inside old interval k, at their fractions of it
            let mut members = Vec::new();
            while j <= n_new && (holder(tau[j]) == k) {
                members.push(j);
                j += 1;
            }
            let dtau = old[k + 1] - old[k];
            let sigmas: Vec<f64> = members
                .iter()
                .map(|&m| ((tau[m] - old[k]) / dtau).clamp(0.0, 1.0))
                .collect();
            if sigmas.iter().all(|&s| s == 0.0) {
                for &m in &members {
                    states[m] = nodes.states[first + k].clone();
                }
                continue;
            }
            let (x0, p) = self.interval_point(nodes, first + k);
            let traj = sample_trajectory(
                &self.interval_system(first + k),
                &method,
                0.0,
                1.0,
                &x0,
                &p,
                &sigmas,
            )
            .map_err(|e| {
                format!(
                    "re-integrating interval {} for the next mesh: {e}",
                    first + k
                )
            })?;
            for (&m, (s, x)) in members.iter().zip(sigmas.iter().zip(&traj.states)) {
                states[m] = if *s == 0.0 {
                    nodes.states[first + k].clone()
                } else {
                    x[..nx].to_vec()
                };
            }
        }
        states[n_new] = nodes.states[last].clone();
        use ControlParameterization::{PiecewiseConstant, PiecewiseLinear};
        let linear_at = |t: f64| -> Vec<f64> {
            let k = holder(t);
            let w = ((t - old[k]) / (old[k + 1] - old[k])).clamp(0.0, 1.0);
            nodes.controls[first + k]
                .iter()
                .zip(&nodes.controls[first + k + 1])
                .map(|(a, b)| a + (b - a) * w)
                .collect()
        };
        let controls: Vec<Vec<f64>> = match (self.layout.controls(first), target) {
            (PiecewiseConstant, PiecewiseLinear) => tau
                .iter()
                .map(|&t| self.midpoint_interpolant(nodes, first + holder(t), t))
                .collect(),
            (PiecewiseLinear, PiecewiseConstant) => {
                let mut c: Vec<Vec<f64>> = (0..n_new)
                    .map(|j| linear_at(0.5 * (tau[j] + tau[j + 1])))
                    .collect();
                c.push(c[n_new - 1].clone());
                c
            }
            (PiecewiseConstant, PiecewiseConstant) => {
                let mut c: Vec<Vec<f64>> = (0..n_new)
                    .map(|j| {
                        let (a, b) = (tau[j], tau[j + 1]);
                        let mut u = vec![0.0; nu];
                        for k in 0..n_old {
                            let overlap = (b.min(old[k + 1]) - a.max(old[k])).max(0.0);
                            if overlap > 0.0 {
                                for (ui, qi) in u.iter_mut().zip(&nodes.controls[first + k]) {
                                    *ui += qi * overlap / (b - a);
                                }
                            }
                        }
                        u
                    })
                    .collect();
                c.push(c[n_new - 1].clone());
                c
            }
            (PiecewiseLinear, PiecewiseLinear) => tau.iter().map(|&t| linear_at(t)).collect(),
        };
        Ok((states, controls))
    }
}

/// The multipliers of a solution as functions of the mesh coordinate (normalized time;
/// with phases, `2 j + tau` in phase j, so that the phases follow each other with a gap),
/// free of the grid: the continuity and chain multipliers (costate-like, physical units) at
/// the interval ends, the path and interior state-bound and control-bound multipliers as
/// densities (over the normalized length each row stands for), those at the phases' first
/// and last nodes and the endpoint and duration ones as they are.
pub(crate) struct MultiplierProfile {
    end_tau: Vec<f64>,
    continuity: Vec<Vec<f64>>,
    chain: Vec<Vec<f64>>,
    path_tau: Vec<f64>,
    path: Vec<Vec<f64>>,
    boundary: Vec<f64>,
    duration: Vec<f64>,
    interior_tau: Vec<f64>,
    interior_state: Vec<Vec<f64>>,
    end_state: Vec<Vec<f64>>,
    control_tau: Vec<f64>,
    control: Vec<Vec<f64>>,
    chained: Vec<f64>,
}

/// [`interpolate`] of `values` over `taus` at `t`, empty without samples.
fn profile_at(taus: &[f64], values: &[Vec<f64>], t: f64) -> Vec<f64> {
    if taus.is_empty() {
        return Vec::new();
    }
    interpolate(taus, values, t)
}

impl<M: OcpModel> Transcription<'_, M> {
    /// The mesh coordinate of every node: tau_k, plus 2 j in phase j.
    fn mesh_coordinate(&self) -> Vec<f64> {
        let l = &self.layout;
        self.tau
            .iter()
            .zip(&l.node_phase)
            .map(|(&t, &j)| if j == 0 { t } else { t + 2.0 * j as f64 })
            .collect()
    }

    /// The phases' first and last nodes in order (for one phase: 0 and N).
    fn phase_end_nodes(&self) -> Vec<usize> {
        let l = &self.layout;
        if l.phase_nodes.is_empty() {
            return vec![0, l.intervals];
        }
        l.phase_nodes.iter().flat_map(|&(a, b)| [a, b]).collect()
    }

    /// Normalized length node k's point rows stand for: `own` (the interval after it, for
    /// piecewise-constant controls and their path rows) or the half-intervals around it (a
    /// link between phases has no length).
    fn node_weight(&self, k: usize, own: bool) -> f64 {
        let l = &self.layout;
        let n = l.intervals;
        let h = |j: usize| {
            if l.link[j] {
                0.0
            } else {
                self.tau[j + 1] - self.tau[j]
            }
        };
        if own {
            return h(k.min(n - 1));
        }
        let left = if k > 0 { 0.5 * h(k - 1) } else { 0.0 };
        let right = if k < n { 0.5 * h(k) } else { 0.0 };
        left + right
    }

    /// [`Self::node_weight`] of node k's control and path rows: its own interval for
    /// piecewise-constant controls in its phase, else the half-intervals around it.
    fn control_node_weight(&self, k: usize) -> f64 {
        let constant = self.layout.controls(k) == ControlParameterization::PiecewiseConstant;
        self.node_weight(k, constant)
    }

    /// The multiplier profile of the scaled NLP multipliers `constraints` and `bounds` of a
    /// solution on this grid.
    pub(crate) fn multiplier_profile(
        &self,
        constraints: &[f64],
        bounds: &[f64],
    ) -> MultiplierProfile {
        let l = &self.layout;
        let n = l.intervals;
        let row = |r: usize| constraints[r] / self.constraint_scale[r];
        let var = |v: usize| bounds[v] / self.variable_scale[v];
        let coordinate = self.mesh_coordinate();
        let ends = self.phase_end_nodes();
        let interior: Vec<usize> = (0..=n).filter(|k| !ends.contains(k)).collect();
        let mut chained = vec![0.0; l.chained_len()];
        for k in 0..=n {
            for (c, v) in chained.iter_mut().zip(l.chained(k)) {
                *c += var(v);
            }
        }
        let control_nodes: Vec<usize> = (0..=n).filter(|&k| l.has_control(k)).collect();
        MultiplierProfile {
            end_tau: coordinate[1..].to_vec(),
            continuity: (0..n)
                .map(|k| l.continuity_rows(k).map(row).collect())
                .collect(),
            chain: (0..n).map(|k| l.chain_rows(k).map(row).collect()).collect(),
            path_tau: l.path_nodes().iter().map(|&k| coordinate[k]).collect(),
            path: l
                .path_nodes()
                .iter()
                .enumerate()
                .map(|(i, &k)| {
                    let w = self.control_node_weight(k);
                    l.path_rows(i).map(|r| row(r) / w).collect()
                })
                .collect(),
            boundary: l.boundary_rows().map(row).collect(),
            duration: l.duration_rows().map(row).collect(),
            interior_tau: interior.iter().map(|&k| coordinate[k]).collect(),
            interior_state: interior
                .iter()
                .map(|&k| {
                    let w = self.node_weight(k, false);
                    l.state(k).map(|v| var(v) / w).collect()
                })
                .collect(),
            end_state: ends
                .iter()
                .map(|&k| l.state(k).map(var).collect())
                .collect(),
            control_tau: control_nodes.iter().map(|&k| coordinate[k]).collect(),
            control: control_nodes
                .iter()
                .map(|&k| {
                    let w = self.control_node_weight(k);
                    l.control(k).map(|v| var(v) / w).collect()
                })
                .collect(),
            chained,
        }
    }

    /// Scaled NLP multipliers (constraint rows, variable bounds) on this grid from a profile
    /// of another grid's solution of the same problem (the same phases; the sub-step path
    /// rows start at zero).
    pub(crate) fn multipliers_from_profile(&self, p: &MultiplierProfile) -> (Vec<f64>, Vec<f64>) {
        let l = &self.layout;
        let n = l.intervals;
        let mut c = vec![0.0; l.constraints()];
        let mut b = vec![0.0; l.variables()];
        let coordinate = self.mesh_coordinate();
        for k in 0..n {
            let t = coordinate[k + 1];
            for (r, v) in l
                .continuity_rows(k)
                .zip(profile_at(&p.end_tau, &p.continuity, t))
            {
                c[r] = v * self.constraint_scale[r];
            }
            for (r, v) in l.chain_rows(k).zip(profile_at(&p.end_tau, &p.chain, t)) {
                c[r] = v * self.constraint_scale[r];
            }
        }
        for (i, &k) in l.path_nodes().iter().enumerate() {
            let w = self.control_node_weight(k);
            for (r, v) in l
                .path_rows(i)
                .zip(profile_at(&p.path_tau, &p.path, coordinate[k]))
            {
                c[r] = v * w * self.constraint_scale[r];
            }
        }
        for (r, v) in l.boundary_rows().zip(&p.boundary) {
            c[r] = v * self.constraint_scale[r];
        }
        for (r, v) in l.duration_rows().zip(&p.duration) {
            c[r] = v * self.constraint_scale[r];
        }
        let ends = self.phase_end_nodes();
        for (k, &at) in coordinate.iter().enumerate() {
            let values = match ends.iter().position(|&e| e == k) {
                Some(i) => p.end_state[i].clone(),
                None => {
                    // the interior density, without the phases' end values
                    let w = self.node_weight(k, false);
                    profile_at(&p.interior_tau, &p.interior_state, at)
                        .into_iter()
                        .map(|v| v * w)
                        .collect()
                }
            };
            for (v, x) in l.state(k).zip(values) {
                b[v] = x * self.variable_scale[v];
            }
            if l.has_control(k) {
                let w = self.control_node_weight(k);
                for (v, x) in l.control(k).zip(profile_at(&p.control_tau, &p.control, at)) {
                    b[v] = x * w * self.variable_scale[v];
                }
            }
        }
        for (v, x) in l.chained(n).into_iter().zip(&p.chained) {
            b[v] = x * self.variable_scale[v];
        }
        (c, b)
    }
}

/// The refinement loop of [`crate::solve`] with `refinement` (docs/shooting.md): solve,
/// estimate, make the next grid, warm-start it, until the tolerance is met or a limit stops
/// it. The solution is the last mesh's, with its [`RefinementOutcome`].
pub(crate) fn solve_refined<M: OcpModel>(
    problem: &OptimalControlProblem<M>,
    guess: &InitialGuess,
    options: &SolveOptions,
    refinement: &MeshRefinement,
    mut log: Option<&mut (dyn Write + '_)>,
) -> Result<OcpSolution, ProblemError> {
    refinement.validate()?;
    let mut transcription_options = options.transcription.clone();
    let mut phases = problem.phases.clone();
    let mut meshes: Vec<MeshRecord> = Vec::new();
    let mut start: Option<(NodeValues, MultiplierProfile)> = None;
    loop {
        let mut transcription = Transcription::with_phases(
            &problem.model,
            problem.bounds.clone(),
            problem.final_time,
            problem.scaling.clone(),
            transcription_options.clone(),
            phases.clone(),
        )?;
        let (nodes, multipliers) = match start.take() {
            Some((nodes, profile)) => (
                nodes,
                Some(transcription.multipliers_from_profile(&profile)),
            ),
            None => (
                transcription
                    .guess_nodes(guess)
                    .map_err(|m| ProblemError::new("guess", m))?,
                None,
            ),
        };
        let mut solution = solve_from(
            &mut transcription,
            &nodes,
            multipliers,
            options,
            log.as_deref_mut(),
        )?;
        let e = &solution.interval_errors;
        let largest = |f: fn(&IntervalError) -> f64| e.iter().map(f).fold(0.0, f64::max);
        // the shooting intervals (a link between phases is not one)
        let shooting_intervals = e.len() - phases.len().saturating_sub(1);
        let mut record = MeshRecord {
            intervals: shooting_intervals,
            status: solution.status,
            objective: solution.objective,
            iterations: solution.iterations,
            seconds: solution.sqp.timings.total,
            max_error: largest(IntervalError::max),
            max_integration_error: largest(|e| e.integration),
            max_control_error: largest(|e| e.control),
            max_path_violation: largest(|e| e.path),
            split: 0,
            merged: 0,
            controls: transcription.layout.phase_controls.clone(),
            steps: phase_methods(&transcription_options, &phases)
                .iter()
                .map(rk4_steps)
                .collect(),
        };
        let solved = matches!(
            solution.status,
            SqpStatus::Converged | SqpStatus::AcceptableLevel
        );
        let met = solved && record.max_error <= refinement.tolerance;
        let go_on = solved && !met && meshes.len() + 1 < refinement.max_meshes;
        // each phase's grid and shooting intervals (one phase: the whole horizon)
        let spans: Vec<(Vec<f64>, std::ops::Range<usize>)> = if phases.is_empty() {
            vec![(solution.grid.clone(), 0..e.len())]
        } else {
            solution
                .phases
                .iter()
                .map(|p| (p.grid.clone(), p.nodes.0..p.nodes.1))
                .collect()
        };
        let controls = transcription.layout.phase_controls.clone();
        let choices = if go_on && refinement.linear_controls {
            control_choices(
                problem,
                &transcription_options,
                &phases,
                &transcription,
                &solution,
                &spans,
                refinement.tolerance,
            )?
        } else {
            Vec::new()
        };
        let raises = if go_on && !transcription_options.path_at_substeps {
            step_raises(
                &spans,
                e,
                &controls,
                &choices,
                &phase_methods(&transcription_options, &phases),
                refinement.tolerance,
            )
        } else {
            Vec::new()
        };
        let next = if go_on {
            next_grids(&spans, e, &controls, &choices, &raises, refinement)
        } else {
            None
        };
        let stop_reason = if met {
            Some(format!(
                "every interval within the tolerance {:e} on mesh {} ({} intervals)",
                refinement.tolerance,
                meshes.len() + 1,
                record.intervals
            ))
        } else if !solved {
            Some(format!(
                "the solve on mesh {} ended {}; the refinement stopped there",
                meshes.len() + 1,
                solution.status
            ))
        } else if next.is_none() {
            Some(if meshes.len() + 1 >= refinement.max_meshes {
                format!(
                    "max_meshes = {} reached with a largest error of {:.2e} > {:e}; allow more meshes or a looser tolerance",
                    refinement.max_meshes, record.max_error, refinement.tolerance
                )
            } else {
                format!(
                    "max_intervals = {} reached with a largest error of {:.2e} > {:e}; allow more intervals or a looser tolerance",
                    refinement.max_intervals, record.max_error, refinement.tolerance
                )
            })
        } else {
            None
        };
        if let Some((grids, split, merged)) = &next {
            record.split = *split;
            record.merged = *merged;
            if options.sqp.verbosity >= 1 {
                if let Some(w) = log.as_deref_mut() {
                    let _ = writeln!(
                        w,
                        "mesh {}: {} intervals, objective {:.10e}, largest error {:.2e} (integration {:.1e}, control {:.1e}, path {:.1e}) > {:e}: {} split, {} pairs merged -> {} intervals",
                        meshes.len() + 1,
                        record.intervals,
                        record.objective,
                        record.max_error,
                        record.max_integration_error,
                        record.max_control_error,
                        record.max_path_violation,
                        refinement.tolerance,
                        split,
                        merged,
                        grids.iter().map(Vec::len).sum::<usize>()
                    );
                    for c in &choices {
                        let name = phases.get(c.phase).map(|p| p.name.as_str());
                        let _ = writeln!(w, "  {}", c.describe(name, meshes.len() + 2));
                    }
                    for r in &raises {
                        let name = phases.get(r.phase).map(|p| p.name.as_str());
                        let _ = writeln!(w, "  {}", r.describe(name, meshes.len() + 2));
                    }
                }
            }
        }
        meshes.push(record);
        if let Some(message) = stop_reason {
            if options.sqp.verbosity >= 1 {
                if let Some(w) = log.as_deref_mut() {
                    let _ = writeln!(w, "mesh refinement: {message}");
                    let _ = writeln!(
                        w,
                        "  mesh  intervals  iterations  seconds   objective          largest error  controls"
                    );
                    for (i, m) in meshes.iter().enumerate() {
                        let controls: Vec<&str> = m.controls.iter().map(|c| c.word()).collect();
                        let _ = writeln!(
                            w,
                            "  {:>4}  {:>9}  {:>10}  {:>7.3}   {:<17.10e}  {:<13.2e}  {}",
                            i + 1,
                            m.intervals,
                            m.iterations,
                            m.seconds,
                            m.objective,
                            m.max_error,
                            controls.join(", ")
                        );
                    }
                }
            }
            solution.refinement = Some(RefinementOutcome {
                tolerance: refinement.tolerance,
                tolerance_met: met,
                message,
                meshes,
            });
            return Ok(solution);
        }
        let (mut grids, _, _) = next.expect("a next mesh when the refinement goes on");
        let nodes = transcription.unpack(&solution.sqp.x);
        let taus: Vec<Vec<f64>> = grids
            .iter()
            .map(|g| crate::problem::node_fractions(g.len(), g))
            .collect();
        let profile = transcription.multiplier_profile(
            &solution.sqp.constraint_multipliers,
            &solution.sqp.bound_multipliers,
        );
        let mut next_controls = controls;
        for c in &choices {
            next_controls[c.phase] = ControlParameterization::PiecewiseLinear;
        }
        start = Some((
            transcription
                .resample(&nodes, &taus, &next_controls)
                .map_err(|m| ProblemError::new("transcription.refinement", m))?,
            profile,
        ));
        for r in &raises {
            let raised = Method::Rk4 { steps: r.steps };
            match phases.get_mut(r.phase) {
                Some(phase) => phase.integrator = Some(raised),
                None => transcription_options.integrator = raised,
            }
        }
        if phases.is_empty() {
            let grid = grids.pop().expect("one grid for one phase");
            transcription_options.intervals = grid.len();
            transcription_options.grid = grid;
            transcription_options.controls = next_controls[0];
        } else {
            for ((phase, grid), c) in phases.iter_mut().zip(grids).zip(&next_controls) {
                phase.intervals = grid.len();
                phase.grid = grid;
                phase.controls = Some(*c);
            }
        }
    }
}

/// A phase whose piecewise-constant controls become piecewise linear on the next mesh, with
/// the prediction that chose it.
struct ControlChoice {
    /// The phase (0 for one phase).
    phase: usize,
    /// The error estimates of the phase's intervals with piecewise-linear controls
    /// ([`Transcription::linear_control_nodes`] of this mesh's solution).
    errors: Vec<IntervalError>,
    /// Predicted intervals with piecewise-constant controls ([`predicted_intervals`]).
    constant_intervals: f64,
    /// Predicted intervals with piecewise-linear controls.
    linear_intervals: f64,
    /// Sensitivity columns of one interval with constant controls ([`interval_columns`]).
    constant_columns: usize,
    /// The same with linear controls.
    linear_columns: usize,
}

impl ControlChoice {
    /// The log line of the switch, for the phase `name` (none for one phase) from mesh
    /// `next_mesh` (counted from 1).
    fn describe(&self, name: Option<&str>, next_mesh: usize) -> String {
        let which = name.map_or(String::new(), |n| format!("phase {n}: "));
        format!(
            "{which}piecewise-linear controls from mesh {next_mesh}: predicted {:.0} intervals of {} sensitivity columns against {:.0} of {} with constant controls",
            self.linear_intervals, self.linear_columns, self.constant_intervals, self.constant_columns
        )
    }
}

/// Intervals a phase is predicted to need for `tolerance` from its intervals' estimates:
/// each interval counts `max(1, (e / tolerance)^(1 / order))` for the largest of its three
/// measures (the pieces of [`next_grid`] without their per-mesh cap); infinite where an
/// estimate is.
fn predicted_intervals(
    errors: &[IntervalError],
    controls: ControlParameterization,
    tolerance: f64,
) -> f64 {
    let (oi, oc, op) = orders(controls);
    let need = |v: f64, order: f64| {
        if v.is_nan() {
            f64::INFINITY
        } else {
            (v / tolerance).powf(1.0 / order).max(1.0)
        }
    };
    errors
        .iter()
        .map(|e| {
            need(e.integration, oi)
                .max(need(e.control, oc))
                .max(need(e.path, op))
        })
        .sum()
}

/// A jump in a phase's piecewise-constant controls `q` (one vector per interval, of
/// lengths `h`): the first interval boundary k (between q[k - 1] and q[k]) where a control's
/// slope between the interval midpoints, `|q[k] - q[k - 1]| / ((h[k - 1] + h[k]) / 2)`, is
/// more than [`JUMP_RATIO`] times its slope at both neighbouring boundaries (0 outside the
/// phase) and its change more than [`JUMP_SHARE`] of its range over the phase. A smooth
/// control has about the same slope u' at neighbouring boundaries; a switch, a bang-bang
/// arc's end or the wrap of an unbounded angle by 2 pi has a slope of about jump / h. A
/// continuous piecewise-linear control cannot follow a jump, and its ramp across one is a
/// local optimum the SQP may not leave (orbit raising's thrust angle).
fn control_jump(q: &[Vec<f64>], h: &[f64]) -> Option<usize> {
    let n = q.len();
    if n < 3 {
        return None;
    }
    let nu = q[0].len();
    (0..nu).find_map(|i| {
        let (lo, hi) = q
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v[i]), b.max(v[i]))
            });
        let change = |k: usize| (q[k][i] - q[k - 1][i]).abs();
        // the slope at boundary k (0 outside the phase)
        let slope = |k: usize| {
            if k == 0 || k >= n {
                0.0
            } else {
                change(k) / (0.5 * (h[k - 1] + h[k]))
            }
        };
        (1..n).find(|&k| {
            let s = slope(k);
            change(k) > JUMP_SHARE * (hi - lo)
                && s > JUMP_RATIO * slope(k - 1)
                && s > JUMP_RATIO * slope(k + 1)
        })
    })
}

/// A control's slope at a jump against its slope at the neighbouring boundaries.
const JUMP_RATIO: f64 = 4.0;

/// A jump's least share of the control's range over the phase (smaller changes are noise).
const JUMP_SHARE: f64 = 0.05;

/// The cost measure of one interval: the columns of its sensitivity matrix, which the
/// derivative pass integrates (the states, the control vectors it depends on: one with
/// constant, two with linear controls, the static parameters and the time).
fn interval_columns(nx: usize, nu: usize, np: usize, controls: ControlParameterization) -> usize {
    let vectors = match controls {
        ControlParameterization::PiecewiseConstant => 1,
        ControlParameterization::PiecewiseLinear => 2,
    };
    nx + vectors * nu + np + 1
}

/// The phases of this mesh with piecewise-constant controls that go on with
/// piecewise-linear ones: those whose predicted intervals times columns are smaller with
/// linear controls, the linear estimates taken from the solution's controls made
/// piecewise linear through their midpoints on the same grid (docs/shooting.md "The
/// control parameterization").
fn control_choices<M: OcpModel>(
    problem: &OptimalControlProblem<M>,
    options: &crate::TranscriptionOptions,
    phases: &[crate::Phase],
    transcription: &Transcription<'_, M>,
    solution: &OcpSolution,
    spans: &[(Vec<f64>, std::ops::Range<usize>)],
    tolerance: f64,
) -> Result<Vec<ControlChoice>, ProblemError> {
    use ControlParameterization::{PiecewiseConstant, PiecewiseLinear};
    let l = &transcription.layout;
    if l.nu == 0 {
        return Ok(Vec::new());
    }
    // the phases with piecewise-constant controls that do not jump
    let solved_nodes = transcription.unpack(&solution.sqp.x);
    let candidates: Vec<usize> = (0..spans.len())
        .filter(|&j| {
            l.phase_controls[j] == PiecewiseConstant
                && control_jump(&solved_nodes.controls[spans[j].1.clone()], &spans[j].0).is_none()
        })
        .collect();
    if candidates.is_empty() {
        return Ok(Vec::new());
    }
    let mut linear_options = options.clone();
    linear_options.controls = PiecewiseLinear;
    if phases.is_empty() {
        linear_options.grid = solution.grid.clone();
    }
    let mut linear_phases = phases.to_vec();
    for (phase, span) in linear_phases.iter_mut().zip(&solution.phases) {
        phase.controls = Some(PiecewiseLinear);
        phase.grid = span.grid.clone();
    }
    let trial = Transcription::with_phases(
        &problem.model,
        problem.bounds.clone(),
        problem.final_time,
        problem.scaling.clone(),
        linear_options,
        linear_phases,
    )?;
    // (the trial covers every phase at once; only the candidates' parts are read)
    let errors = trial.interval_errors(&transcription.linear_control_nodes(&solved_nodes));
    let np = problem.bounds.parameter.lower.len();
    let constant_columns = interval_columns(l.nx, l.nu, np, PiecewiseConstant);
    let linear_columns = interval_columns(l.nx, l.nu, np, PiecewiseLinear);
    let mut choices = Vec::new();
    for j in candidates {
        let range = spans[j].1.clone();
        let constant = predicted_intervals(
            &solution.interval_errors[range.clone()],
            PiecewiseConstant,
            tolerance,
        );
        let linear = predicted_intervals(&errors[range.clone()], PiecewiseLinear, tolerance);
        if linear * (linear_columns as f64) < constant * (constant_columns as f64) {
            choices.push(ControlChoice {
                phase: j,
                errors: errors[range.clone()].to_vec(),
                constant_intervals: constant,
                linear_intervals: linear,
                constant_columns,
                linear_columns,
            });
        }
    }
    Ok(choices)
}

/// Phase j's estimates (shooting intervals `range` of `errors`) and parameterization for
/// the next mesh: the linear estimates of its switch in `choices`, else its own.
fn phase_estimates(
    j: usize,
    range: std::ops::Range<usize>,
    errors: &[IntervalError],
    controls: &[ControlParameterization],
    choices: &[ControlChoice],
) -> (Vec<IntervalError>, ControlParameterization) {
    match choices.iter().find(|c| c.phase == j) {
        Some(c) => (c.errors.clone(), ControlParameterization::PiecewiseLinear),
        None => (errors[range].to_vec(), controls[j]),
    }
}

/// Each phase's integrator on the transcription (one entry for one phase).
fn phase_methods(options: &crate::TranscriptionOptions, phases: &[crate::Phase]) -> Vec<Method> {
    if phases.is_empty() {
        return vec![options.integrator];
    }
    phases
        .iter()
        .map(|p| p.integrator.unwrap_or(options.integrator))
        .collect()
}

/// The steps of an RK4 integrator (`None` for an adaptive one).
fn rk4_steps(method: &Method) -> Option<usize> {
    match method {
        Method::Rk4 { steps } => Some((*steps).max(1)),
        _ => None,
    }
}

/// The per-interval work of the NLP besides the integration (Hessian blocks, their
/// convexification, the QP), in RK4 steps of the sensitivity pass: at the default 4 steps
/// the derivatives took 3-50% of an iteration (docs/performance.md), so the rest costs at
/// least about 4 steps.
const NLP_STEPS_PER_INTERVAL: f64 = 4.0;

/// A phase on RK4 whose steps are raised for the next mesh instead of splitting its
/// intervals for their integration error.
struct StepRaise {
    /// The phase (0 for one phase).
    phase: usize,
    /// Steps on this mesh.
    from: usize,
    /// Steps on the next mesh (at most [`MAX_PIECES`] times `from`).
    steps: usize,
    /// Predicted intervals when splitting ([`predicted_intervals`]).
    split_intervals: f64,
    /// Predicted intervals with the raised steps.
    raised_intervals: f64,
}

impl StepRaise {
    /// The estimates with the integration measure scaled to the raised steps (RK4's error
    /// over a fixed interval falls as steps^-4).
    fn raised(&self, errors: &[IntervalError]) -> Vec<IntervalError> {
        let factor = (self.from as f64 / self.steps as f64).powi(4);
        errors
            .iter()
            .map(|e| IntervalError {
                integration: e.integration * factor,
                ..*e
            })
            .collect()
    }

    /// The log line of the raise, for the phase `name` (none for one phase) from mesh
    /// `next_mesh` (counted from 1).
    fn describe(&self, name: Option<&str>, next_mesh: usize) -> String {
        let which = name.map_or(String::new(), |n| format!("phase {n}: "));
        format!(
            "{which}RK4 steps {} -> {} from mesh {next_mesh}: predicted {:.0} intervals of {} steps against {:.0} of {} by splitting (each interval also costs about {NLP_STEPS_PER_INTERVAL} steps of NLP work)",
            self.from, self.steps, self.raised_intervals, self.steps, self.split_intervals, self.from
        )
    }
}

/// The phases on RK4 whose integration error is better met by more steps than by splitting:
/// with s steps and the phase's largest integration estimate e above the tolerance, the
/// steps that bring it to the tolerance are `s r`, `r = ceil((e / tolerance)^(1/4))` (at
/// most [`MAX_PIECES`] per mesh); the predicted intervals with those steps (the integration
/// estimates scaled by `r^-4`) times `s r + NLP_STEPS_PER_INTERVAL` are compared with the
/// predicted intervals of splitting times `s + NLP_STEPS_PER_INTERVAL`.
fn step_raises(
    spans: &[(Vec<f64>, std::ops::Range<usize>)],
    errors: &[IntervalError],
    controls: &[ControlParameterization],
    choices: &[ControlChoice],
    methods: &[Method],
    tolerance: f64,
) -> Vec<StepRaise> {
    let mut raises = Vec::new();
    for (j, (_, range)) in spans.iter().enumerate() {
        let Some(s) = rk4_steps(&methods[j]) else {
            continue;
        };
        let (errors, controls) = phase_estimates(j, range.clone(), errors, controls, choices);
        let largest = errors.iter().map(|e| e.integration).fold(0.0, f64::max);
        if !(largest > tolerance && largest.is_finite()) {
            continue;
        }
        let needed = (largest / tolerance).powf(0.25).ceil();
        let r = needed.min(MAX_PIECES as f64) as usize;
        let candidate = StepRaise {
            phase: j,
            from: s,
            steps: s * r,
            split_intervals: predicted_intervals(&errors, controls, tolerance),
            raised_intervals: 0.0,
        };
        let raised_intervals = predicted_intervals(&candidate.raised(&errors), controls, tolerance);
        let split_cost = candidate.split_intervals * (s as f64 + NLP_STEPS_PER_INTERVAL);
        let raise_cost = raised_intervals * ((s * r) as f64 + NLP_STEPS_PER_INTERVAL);
        if raise_cost < split_cost {
            raises.push(StepRaise {
                raised_intervals,
                ..candidate
            });
        }
    }
    raises
}

/// The next grid of every phase (one phase: the whole horizon), from the phase's grid and
/// the estimates of its intervals (`spans`: grid and shooting intervals per phase), each
/// phase with the interval budget the other phases leave: [`next_grid`] with the phase's
/// parameterization, or for a phase of `choices` with the linear estimates, and for a phase
/// of `raises` with its integration estimates scaled to the raised steps (its grid kept when
/// the estimates meet the tolerance). Also the intervals split and the pairs merged over
/// all phases; `None` when no phase changes.
fn next_grids(
    spans: &[(Vec<f64>, std::ops::Range<usize>)],
    errors: &[IntervalError],
    controls: &[ControlParameterization],
    choices: &[ControlChoice],
    raises: &[StepRaise],
    refinement: &MeshRefinement,
) -> Option<(Vec<Vec<f64>>, usize, usize)> {
    let mut grids: Vec<Vec<f64>> = spans.iter().map(|(g, _)| g.clone()).collect();
    let (mut split, mut merged) = (0, 0);
    let mut changed = !choices.is_empty() || !raises.is_empty();
    for (j, (_, range)) in spans.iter().enumerate() {
        let others: usize = grids
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != j)
            .map(|(_, g)| g.len())
            .sum();
        let budget = MeshRefinement {
            max_intervals: refinement.max_intervals.saturating_sub(others),
            ..refinement.clone()
        };
        let (errors, controls) = phase_estimates(j, range.clone(), errors, controls, choices);
        let errors = match raises.iter().find(|r| r.phase == j) {
            Some(r) => r.raised(&errors),
            None => errors,
        };
        if let Some((grid, s, m)) = next_grid(&grids[j], &errors, controls, &budget) {
            grids[j] = grid;
            split += s;
            merged += m;
            changed = true;
        }
    }
    changed.then_some((grids, split, merged))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error(integration: f64, control: f64, path: f64) -> IntervalError {
        IntervalError {
            integration,
            control,
            path,
        }
    }

    const PC: ControlParameterization = ControlParameterization::PiecewiseConstant;

    /// The pieces follow the order of the largest measure: a control error 16 x the tolerance
    /// at order 2 needs 4 pieces, an integration error 32 x at order 4 needs
    /// ceil(32^(1/4)) = 3, one just above the tolerance 2; the lengths are kept in proportion.
    #[test]
    fn intervals_are_split_by_the_order_of_their_error() {
        let r = MeshRefinement::to_tolerance(1e-6);
        let grid = [0.25; 4];
        let errors = [
            error(0.0, 16e-6, 0.0),
            error(32e-6, 0.0, 0.0),
            error(0.0, 0.0, 1.01e-6),
            error(1e-7, 1e-7, 0.0),
        ];
        let (next, split, merged) = next_grid(&grid, &errors, PC, &r).unwrap();
        assert_eq!((split, merged), (3, 0));
        assert_eq!(next.len(), 4 + 3 + 2 + 1);
        assert!((next[0] - 0.0625).abs() < 1e-15);
        assert!((next[4] - 0.25 / 3.0).abs() < 1e-15);
        assert!((next.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        // linear controls: the control error is O(h^3), 8 x needs 2 pieces
        let (next, ..) = next_grid(
            &[0.5, 0.5],
            &[error(0.0, 8e-6, 0.0), error(0.0, 0.0, 0.0)],
            ControlParameterization::PiecewiseLinear,
            &r,
        )
        .unwrap();
        assert_eq!(next.len(), 3);
    }

    /// Neighbours far below the tolerance merge in pairs while another interval is split;
    /// with every interval within the tolerance no new mesh is made.
    #[test]
    fn quiet_neighbours_merge_and_a_met_tolerance_stops() {
        let r = MeshRefinement::to_tolerance(1e-6);
        let grid = [0.2; 5];
        let quiet = error(1e-9, 1e-9, 0.0);
        let errors = [quiet, quiet, quiet, error(0.0, 4e-6, 0.0), quiet];
        let (next, split, merged) = next_grid(&grid, &errors, PC, &r).unwrap();
        assert_eq!((split, merged), (1, 1));
        assert_eq!(next.len(), 1 + 1 + 2 + 1);
        assert!((next[0] - 0.4).abs() < 1e-15);
        assert!(next_grid(&grid, &[quiet; 5], PC, &r).is_none());
    }

    /// Over the interval budget the largest errors are split first.
    #[test]
    fn the_interval_budget_goes_to_the_largest_errors() {
        let mut r = MeshRefinement::to_tolerance(1e-6);
        r.max_intervals = 6;
        let grid = [0.25; 4];
        let errors = [
            error(0.0, 4e-6, 0.0),
            error(0.0, 64e-6, 0.0),
            error(0.0, 4e-6, 0.0),
            error(0.0, 0.0, 0.0),
        ];
        let (next, split, _) = next_grid(&grid, &errors, PC, &r).unwrap();
        assert_eq!(next.len(), 6);
        assert_eq!(split, 1);
        assert!((next[1] - 0.25 / 3.0).abs() < 1e-15);
        r.max_intervals = 4;
        assert!(next_grid(&grid, &errors, PC, &r).is_none());
    }

    /// Grading: the unsplit neighbours of a split interval above 3/4 of the tolerance are
    /// halved, along the whole run of such intervals; one below 3/4 stops the run.
    #[test]
    fn grading_halves_the_run_of_near_neighbours_of_a_split_interval() {
        let r = MeshRefinement::to_tolerance(1e-6);
        let grid = [0.2; 5];
        let errors = [
            error(0.0, 0.5e-6, 0.0),
            error(0.0, 0.8e-6, 0.0),
            error(0.0, 0.9e-6, 0.0),
            error(0.0, 4e-6, 0.0),
            error(0.0, 0.7e-6, 0.0),
        ];
        let (next, split, merged) = next_grid(&grid, &errors, PC, &r).unwrap();
        // pieces 1, 2, 2, 2 (order 2: (4)^(1/2)), 1
        assert_eq!(next.len(), 8);
        assert_eq!((split, merged), (3, 0));
        let expected = [0.2, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.2];
        for (h, e) in next.iter().zip(expected) {
            assert!((h - e).abs() < 1e-15, "{next:?}");
        }
    }

    /// A smooth control (on a uniform or a graded grid) has no jump; a bang-bang switch
    /// and an angle wrapped by 2 pi have one, at the boundary where it happens.
    #[test]
    fn control_jumps_are_found_where_they_are() {
        let uniform = vec![0.05; 20];
        let smooth = |h: &[f64]| -> Vec<Vec<f64>> {
            let mut t = 0.0;
            h.iter()
                .map(|&hk| {
                    let mid = t + 0.5 * hk;
                    t += hk;
                    vec![(3.0 * mid).sin(), 2.0 * mid]
                })
                .collect()
        };
        assert_eq!(control_jump(&smooth(&uniform), &uniform), None);
        // halves and eighths next to whole lengths
        let graded: Vec<f64> = (0..20)
            .map(|k| match k {
                5..=6 => 0.025,
                10..=17 => 0.00625,
                _ => 0.05,
            })
            .collect();
        let sum: f64 = graded.iter().sum();
        let graded: Vec<f64> = graded.iter().map(|h| h / sum).collect();
        assert_eq!(control_jump(&smooth(&graded), &graded), None);
        // bang (3.5) then singular (about 2) then off, as Goddard's thrust at N = 50
        let mut bang: Vec<Vec<f64>> = (0..20).map(|k| vec![2.0 + 0.02 * k as f64]).collect();
        for q in bang.iter_mut().take(6) {
            q[0] = 3.5;
        }
        assert_eq!(control_jump(&bang, &uniform), Some(6));
        // a thrust angle rising through 4.7 rad, wrapped to -1.58 (orbit raising)
        let wrapped: Vec<Vec<f64>> = (0..20)
            .map(|k| {
                let a = 3.0 + 0.2 * k as f64;
                vec![if a > 4.75 {
                    a - std::f64::consts::TAU
                } else {
                    a
                }]
            })
            .collect();
        assert_eq!(control_jump(&wrapped, &uniform), Some(9));
    }

    /// The predicted intervals count each interval's pieces for its largest measure at its
    /// order, without the per-mesh cap: 400 x the tolerance in the control measure is 20
    /// pieces with constant controls (order 2), 7.37 with linear ones (order 3).
    #[test]
    fn predicted_intervals_follow_the_orders() {
        let errors = [error(0.0, 400e-6, 0.0), error(1e-7, 1e-7, 0.0)];
        let constant = predicted_intervals(&errors, PC, 1e-6);
        assert!((constant - 21.0).abs() < 1e-12, "{constant}");
        let linear = predicted_intervals(&errors, ControlParameterization::PiecewiseLinear, 1e-6);
        assert!((linear - (400f64.cbrt() + 1.0)).abs() < 1e-12, "{linear}");
        assert_eq!(
            predicted_intervals(&[error(f64::NAN, 0.0, 0.0)], PC, 1e-6),
            f64::INFINITY
        );
    }
}
