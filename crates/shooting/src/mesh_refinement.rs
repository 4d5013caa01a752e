//! Mesh refinement: solve, estimate each interval's error ([`IntervalError`]), split the
//! intervals above the tolerance and merge neighbours far below it, warm-start the next mesh
//! from the last solution, until every interval meets the tolerance (docs/shooting.md "Mesh
//! refinement").

use std::io::Write;

use ascent_ode::sample_trajectory;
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
}

impl MeshRefinement {
    /// Refinement to `tolerance` with the default limits.
    pub fn to_tolerance(tolerance: f64) -> Self {
        Self {
            tolerance,
            max_intervals: 2000,
            max_meshes: 10,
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
        for (&(first, last), tau) in segments.iter().zip(taus) {
            let (s, c) = self.resample_segment(nodes, first, last, tau)?;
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

    /// States and controls (per node) at the new normalized node times `tau` (0 to 1) of the segment of
    /// old nodes `first..=last` (one phase, or all nodes of a one-phase problem).
    fn resample_segment(
        &self,
        nodes: &NodeValues,
        first: usize,
        last: usize,
        tau: &[f64],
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
        let controls: Vec<Vec<f64>> = match self.layout.controls(first) {
            ControlParameterization::PiecewiseConstant => {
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
            ControlParameterization::PiecewiseLinear => tau
                .iter()
                .map(|&t| {
                    let k = holder(t);
                    let w = ((t - old[k]) / (old[k + 1] - old[k])).clamp(0.0, 1.0);
                    nodes.controls[first + k]
                        .iter()
                        .zip(&nodes.controls[first + k + 1])
                        .map(|(a, b)| a + (b - a) * w)
                        .collect()
                })
                .collect(),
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
        };
        let solved = matches!(
            solution.status,
            SqpStatus::Converged | SqpStatus::AcceptableLevel
        );
        let met = solved && record.max_error <= refinement.tolerance;
        let next = if solved && !met && meshes.len() + 1 < refinement.max_meshes {
            if phases.is_empty() {
                next_grid(
                    &solution.grid,
                    e,
                    transcription_options.controls,
                    refinement,
                )
                .map(|(grid, split, merged)| (vec![grid], split, merged))
            } else {
                next_phase_grids(&solution, &transcription.layout.phase_controls, refinement)
            }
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
                        "  mesh  intervals  iterations  seconds   objective          largest error"
                    );
                    for (i, m) in meshes.iter().enumerate() {
                        let _ = writeln!(
                            w,
                            "  {:>4}  {:>9}  {:>10}  {:>7.3}   {:<17.10e}  {:.2e}",
                            i + 1,
                            m.intervals,
                            m.iterations,
                            m.seconds,
                            m.objective,
                            m.max_error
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
        start = Some((
            transcription
                .resample(&nodes, &taus)
                .map_err(|m| ProblemError::new("transcription.refinement", m))?,
            profile,
        ));
        if phases.is_empty() {
            let grid = grids.pop().expect("one grid for one phase");
            transcription_options.intervals = grid.len();
            transcription_options.grid = grid;
        } else {
            for (phase, grid) in phases.iter_mut().zip(grids) {
                phase.intervals = grid.len();
                phase.grid = grid;
            }
        }
    }
}

/// The next grid of every phase of a multi-phase solution ([`next_grid`] phase by phase,
/// each with the interval budget the other phases leave), with the intervals split and the
/// pairs merged over all phases; `None` when no phase changes.
fn next_phase_grids(
    solution: &OcpSolution,
    controls: &[ControlParameterization],
    refinement: &MeshRefinement,
) -> Option<(Vec<Vec<f64>>, usize, usize)> {
    let mut grids: Vec<Vec<f64>> = solution.phases.iter().map(|p| p.grid.clone()).collect();
    let (mut split, mut merged, mut changed) = (0, 0, false);
    for (j, span) in solution.phases.iter().enumerate() {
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
        let errors = &solution.interval_errors[span.nodes.0..span.nodes.1];
        if let Some((grid, s, m)) = next_grid(&grids[j], errors, controls[j], &budget) {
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
}
