//! The result file: serde structs built from an [`OcpSolution`], written atomically.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

use ascent_shooting::OcpSolution;
use serde::{Deserialize, Serialize};

use crate::convert::{CompiledProblem, Sense};

/// A named quantity with its unit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NamedUnit {
    /// Name as in the problem file.
    pub name: String,
    /// Unit as in the problem file.
    pub unit: String,
    /// The unit the plots show it in (`display_unit` of a state or control), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub display_unit: Option<String>,
}

/// A path constraint as results report it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConstraintInfo {
    /// Its `name` in the file, or `path_constraints[k]` without one.
    pub name: String,
    /// Unit as in the problem file.
    pub unit: String,
    /// Lower bound (the constraint's unit; `null`: none).
    pub lower: Option<f64>,
    /// Upper bound (the constraint's unit; `null`: none).
    pub upper: Option<f64>,
}

/// Samples of a trajectory: `states[k][i]` is state i at `times[k]`. A value that is not
/// finite is written as `null` (and read back as NaN).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrajectorySamples {
    /// Times (model time units).
    pub times: Vec<f64>,
    /// State vectors, one per time (the states' units).
    #[serde(deserialize_with = "nan_for_null")]
    pub states: Vec<Vec<f64>>,
    /// Control vectors, one per time (the controls' units).
    #[serde(deserialize_with = "nan_for_null")]
    pub controls: Vec<Vec<f64>>,
    /// Values of the definitions, one vector per time in the order of `definitions` (their
    /// units); empty without definitions.
    #[serde(default, deserialize_with = "nan_for_null")]
    pub definitions: Vec<Vec<f64>>,
    /// Values of the path constraints' expressions, one vector per time in the order of
    /// `path_constraints` (their units); empty without path constraints.
    #[serde(default, deserialize_with = "nan_for_null")]
    pub path_constraints: Vec<Vec<f64>>,
}

/// Reads `null` entries (non-finite values as written) as NaN.
fn nan_for_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<Vec<f64>>, D::Error> {
    let rows: Vec<Vec<Option<f64>>> = Deserialize::deserialize(d)?;
    Ok(rows
        .into_iter()
        .map(|r| r.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect())
        .collect())
}

/// How well the result satisfies the constraints; `null` for a measure the solve never
/// evaluated (a failure at the starting point).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConstraintViolations {
    /// Largest continuity defect |Phi_k - s_{k+1}| / state scale.
    pub max_continuity_defect: Option<f64>,
    /// Largest violation of a bound, path or boundary constraint (scaled units).
    pub max_constraint_violation: Option<f64>,
    /// Largest deviation of the dense re-integration (DOPRI5, 1e-10) from the node
    /// states / state scale.
    pub dense_deviation: Option<f64>,
    /// Scaled KKT stationarity error at the final iterate.
    pub stationarity: Option<f64>,
    /// Scaled complementarity error at the final iterate.
    pub complementarity: Option<f64>,
}

/// Multipliers of the NLP (scaled NLP units unless stated).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Multipliers {
    /// Costate estimates at t_1..t_N (continuity multipliers in physical units).
    pub costates: Vec<Vec<f64>>,
    /// Multipliers of the static-parameter chain rows `p_k - p_{k+1} = 0` of intervals
    /// 0..N-1 (one value per static parameter, scaled like `costates`; empty vectors without
    /// static parameters).
    #[serde(default)]
    pub parameter_costates: Vec<Vec<f64>>,
    /// Multiplier of every NLP constraint row.
    pub constraints: Vec<f64>,
    /// Multiplier of every NLP variable bound.
    pub bounds: Vec<f64>,
    /// Multipliers of the path constraints at each node where they are enforced
    /// (`path_constraints[k][i]`, nodes 0..N-1, or 0..N with piecewise-linear controls),
    /// scaled like `costates` (the row multiplier over the constraint's scale): > 0 at an
    /// active upper bound, < 0 at an active lower bound, 0 when inactive; empty without path
    /// constraints.
    #[serde(default)]
    pub path_constraints: Vec<Vec<f64>>,
}

/// One SQP iteration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IterationRow {
    /// Iteration number (0 = starting point).
    pub iteration: usize,
    /// Objective of the scaled NLP.
    pub objective: f64,
    /// Constraint violation (scaled).
    pub constraint_violation: f64,
    /// Scaled stationarity error.
    pub stationarity: f64,
    /// Scaled complementarity error.
    #[serde(default)]
    pub complementarity: f64,
    /// Step length of the step into this iterate.
    pub step_length: f64,
    /// l1 merit penalty at that step (the log's `penalty` column; 0 for the starting point).
    #[serde(default)]
    pub penalty: f64,
    /// Clarabel interior-point iterations spent on that step (all its QPs; 0 when the QP was
    /// solved on the predicted active set).
    #[serde(default)]
    pub qp_iterations: u32,
    /// Regularization of that step's QP Hessian reported by the convexification (the log's
    /// `regul` column; 0: no block modified).
    #[serde(default)]
    pub regularization: f64,
    /// The step used a second-order correction (log flag `s`).
    #[serde(default)]
    pub second_order_correction: bool,
    /// The step came from the elastic QP (log flag `e`).
    #[serde(default)]
    pub elastic: bool,
    /// The step's QP was solved on the predicted active set (log flag `a`).
    #[serde(default)]
    pub predicted_active_set: bool,
    /// The step's QP had the Lagrangian Hessian itself instead of the convexified one (log
    /// flag `x`).
    #[serde(default)]
    pub lagrangian_hessian: bool,
    /// A Clarabel solve of the step was started on a second thread while the predicted active
    /// set was tried, and its answer used (log flag `c`; same numbers as without).
    #[serde(default)]
    pub speculative_qp: bool,
}

/// The error estimate of one shooting interval (docs/shooting.md "Mesh refinement"); every
/// measure is dimensionless.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IntervalErrorRow {
    /// Start of the interval (model time units).
    pub start_time: f64,
    /// End of the interval (model time units).
    pub end_time: f64,
    /// The transcription's integrator against DOPRI5 at 1e-10 at the interval's end, over
    /// the state scales.
    pub integration: Option<f64>,
    /// State effect of the control variation the parameterization misses, over the state
    /// scales.
    pub control: Option<f64>,
    /// Largest violation of a path constraint (over its scale) or a state bound (over the
    /// state scale) between the nodes.
    pub path: Option<f64>,
}

/// One mesh of a refinement.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeshRow {
    /// Number of intervals.
    pub intervals: usize,
    /// SQP status on this mesh.
    pub status: String,
    /// The objective as the user wrote it (the maximized value for maximize).
    pub objective: Option<f64>,
    /// SQP iterations on this mesh.
    pub iterations: usize,
    /// Wall-clock seconds of this mesh's SQP solve.
    pub solve_seconds: f64,
    /// Largest error estimate of its intervals (dimensionless).
    pub max_error: Option<f64>,
    /// Largest integration error (dimensionless).
    pub max_integration_error: Option<f64>,
    /// Largest control-representation error (dimensionless).
    pub max_control_error: Option<f64>,
    /// Largest path or state-bound violation between nodes (dimensionless).
    pub max_path_violation: Option<f64>,
    /// Intervals split to make the next mesh.
    pub split: usize,
    /// Pairs of neighbouring intervals merged to make the next mesh.
    pub merged: usize,
    /// Each phase's control parameterization on this mesh, "constant" or "linear" (one
    /// entry for one phase).
    #[serde(default)]
    pub controls: Vec<String>,
    /// Each phase's RK4 steps per interval on this mesh (null for an adaptive integrator;
    /// `transcription.steps` or `phases[j].transcription.steps` accepts it).
    #[serde(default)]
    pub steps: Vec<Option<usize>>,
}

/// How a mesh refinement ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RefinementRow {
    /// The tolerance asked for (dimensionless).
    pub tolerance: f64,
    /// True when the last mesh converged with every interval within the tolerance.
    pub tolerance_met: bool,
    /// Why the refinement stopped.
    pub message: String,
    /// Every mesh solved, in order; the last is this result's.
    pub meshes: Vec<MeshRow>,
}

/// The mesh of the result and its error estimate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeshSection {
    /// Interval lengths as fractions of the horizon (N values summing to 1); a problem
    /// file's `transcription.grid` accepts them as they are.
    pub grid: Vec<f64>,
    /// The error estimate of each interval.
    pub interval_errors: Vec<IntervalErrorRow>,
    /// The largest error estimate over the intervals (dimensionless).
    pub max_error: Option<f64>,
    /// Each phase's control parameterization, "constant" or "linear" (one entry for one
    /// phase; `transcription.controls` or `phases[j].transcription.controls` accepts it).
    #[serde(default)]
    pub controls: Vec<String>,
    /// With mesh refinement, its outcome and history; absent without.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refinement: Option<RefinementRow>,
}

/// The result file written by `ascent solve`. Non-finite numbers are written as `null`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResultFile {
    /// Problem name.
    pub problem: String,
    /// SQP status: Converged, AcceptableLevel, MaxIterations, LineSearchFailed,
    /// LocallyInfeasible, QpFailed, EvaluationError or Interrupted.
    pub status: String,
    /// True only for status Converged.
    pub converged: bool,
    /// Why the solver stopped.
    pub message: String,
    /// "minimize" or "maximize".
    pub sense: String,
    /// The objective as the user wrote it (the maximized value for maximize).
    pub objective: Option<f64>,
    /// Final time (in `time_unit`).
    pub final_time: f64,
    /// Unit of every time in the file (`final_time`, the sample and interval times); empty
    /// when the problem file does not state it.
    #[serde(default)]
    pub time_unit: String,
    /// The optimal static parameters by name, each in the unit of its
    /// `model.static_parameters` entry (listed in `static_parameter_units`); empty without
    /// static parameters.
    #[serde(default)]
    pub static_parameters: BTreeMap<String, Option<f64>>,
    /// The static parameters with their units, in the order of the problem file.
    #[serde(default)]
    pub static_parameter_units: Vec<NamedUnit>,
    /// SQP iterations.
    pub iterations: usize,
    /// Wall-clock seconds of the SQP solve.
    pub solve_seconds: f64,
    /// States in order.
    pub states: Vec<NamedUnit>,
    /// Controls in order.
    pub controls: Vec<NamedUnit>,
    /// Definitions in file order, with units (values in `nodes` and `dense`).
    #[serde(default)]
    pub definitions: Vec<NamedUnit>,
    /// Path constraints in file order, with units and bounds (values in `nodes` and
    /// `dense`, multipliers in `multipliers.path_constraints`).
    #[serde(default)]
    pub path_constraints: Vec<ConstraintInfo>,
    /// Node values (N + 1 nodes).
    pub nodes: TrajectorySamples,
    /// Dense re-integration of the optimal controls.
    pub dense: TrajectorySamples,
    /// Constraint violations and KKT errors.
    pub violations: ConstraintViolations,
    /// Multipliers.
    pub multipliers: Multipliers,
    /// SQP iteration history.
    pub history: Vec<IterationRow>,
    /// The mesh and its error estimate per interval (with refinement, its history).
    #[serde(default)]
    pub mesh: Option<MeshSection>,
    /// Settings given on the command line over the problem file's (`ascent solve
    /// --intervals ...`), by option name with the value as given; empty without overrides.
    #[serde(default)]
    pub overrides: BTreeMap<String, String>,
    /// A multi-phase problem's phases, in time order: where each lies in `nodes` and
    /// `dense` (empty for one phase).
    #[serde(default)]
    pub phases: Vec<PhaseRow>,
}

/// One phase of a multi-phase result. Consecutive phases have their own boundary nodes
/// and samples, at the same time (a state jump shows between them).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhaseRow {
    /// The phase's name.
    pub name: String,
    /// Start time (in `time_unit`).
    pub start_time: f64,
    /// End time (in `time_unit`).
    pub end_time: f64,
    /// Duration (in `time_unit`).
    pub duration: f64,
    /// Index of its first node in `nodes`.
    pub first_node: usize,
    /// Index of its last node in `nodes`.
    pub last_node: usize,
    /// Index of its first sample in `dense`.
    pub first_sample: usize,
    /// Index of its last sample in `dense`.
    pub last_sample: usize,
    /// Its interval lengths as fractions of its duration (dimensionless, summing to 1); a
    /// problem file's `phases[j].grid` accepts them as they are.
    #[serde(default)]
    pub grid: Vec<f64>,
    /// The states the phase has (the problem file's `phases[j].uses.states`; all of them
    /// unless it says otherwise); a state it does not have keeps its value through it.
    #[serde(default)]
    pub states: Vec<String>,
    /// The controls the phase has; a control it does not have is fixed in it (at 0, or
    /// its bound nearest 0).
    #[serde(default)]
    pub controls: Vec<String>,
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// Values at sample i (time s, states, controls).
type SampleFn<'a> = dyn Fn(usize, f64, &[f64], &[f64]) -> Vec<f64> + 'a;

/// The samples at `times` with the definitions' and path constraints' values computed
/// from the problem's expressions (static parameters `parameters`); with phases, sample i
/// lies in phase `phase_of[i]` and takes that phase's expressions.
fn samples(
    problem: &CompiledProblem,
    parameters: &[f64],
    times: &[f64],
    states: &[Vec<f64>],
    controls: &[Vec<f64>],
    phase_of: &[usize],
) -> TrajectorySamples {
    let top = &problem.problem.model;
    let model = |i: usize| {
        phase_of
            .get(i)
            .and_then(|&j| top.phases.get(j))
            .unwrap_or(top)
    };
    let at = |f: &SampleFn, wanted: bool| {
        if !wanted {
            return Vec::new();
        }
        (times.iter().zip(states).zip(controls))
            .enumerate()
            .map(|(i, ((t, x), u))| f(i, *t, x, u))
            .collect()
    };
    TrajectorySamples {
        times: times.to_vec(),
        states: states.to_vec(),
        controls: controls.to_vec(),
        definitions: at(
            &|i, t, x, u| model(i).definition_values(t, x, u, parameters),
            !problem.definitions.is_empty(),
        ),
        path_constraints: at(
            &|i, t, x, u| model(i).path_values(t, x, u, parameters),
            !problem.path_constraints.is_empty(),
        ),
    }
}

/// The phase of every node and dense sample of `solution` (empty for one phase).
fn phase_indices(solution: &OcpSolution) -> (Vec<usize>, Vec<usize>) {
    let mut nodes = Vec::new();
    let mut dense = Vec::new();
    for (j, p) in solution.phases.iter().enumerate() {
        nodes.resize(p.nodes.1 + 1, j);
        dense.resize(p.dense_samples.1 + 1, j);
    }
    (nodes, dense)
}

impl ResultFile {
    /// The result of `solution` for `problem`.
    pub fn new(problem: &CompiledProblem, solution: &OcpSolution) -> Self {
        let objective = match problem.sense {
            Sense::Minimize => solution.objective,
            Sense::Maximize => -solution.objective,
        };
        let sqp = &solution.sqp;
        let (node_phase, sample_phase) = phase_indices(solution);
        ResultFile {
            problem: problem.name.clone(),
            status: solution.status.to_string(),
            converged: solution.status == ascent_sqp::SqpStatus::Converged,
            message: solution.message.clone(),
            sense: problem.sense.as_str().into(),
            objective: finite(objective),
            final_time: solution.final_time,
            time_unit: problem.time_unit.clone(),
            static_parameters: problem
                .parameters
                .iter()
                .zip(&solution.parameters)
                .map(|(p, v)| (p.name.clone(), finite(*v)))
                .collect(),
            static_parameter_units: problem.parameters.clone(),
            iterations: solution.iterations,
            solve_seconds: sqp.timings.total,
            states: problem.states.clone(),
            controls: problem.controls.clone(),
            definitions: problem.definitions.clone(),
            path_constraints: problem.path_constraints.clone(),
            nodes: samples(
                problem,
                &solution.parameters,
                &solution.node_times,
                &solution.states,
                &solution.controls,
                &node_phase,
            ),
            dense: samples(
                problem,
                &solution.parameters,
                &solution.dense.times,
                &solution.dense.states,
                &solution.dense.controls,
                &sample_phase,
            ),
            violations: ConstraintViolations {
                max_continuity_defect: finite(solution.max_continuity_defect),
                max_constraint_violation: finite(solution.max_constraint_violation),
                dense_deviation: finite(solution.dense_deviation),
                stationarity: finite(sqp.kkt.stationarity),
                complementarity: finite(sqp.kkt.complementarity),
            },
            multipliers: Multipliers {
                costates: solution.costates.clone(),
                parameter_costates: solution.parameter_costates.clone(),
                constraints: sqp.constraint_multipliers.clone(),
                bounds: sqp.bound_multipliers.clone(),
                path_constraints: solution.path_multipliers.clone(),
            },
            history: sqp
                .history
                .iter()
                .map(|h| IterationRow {
                    iteration: h.iteration,
                    objective: h.objective,
                    constraint_violation: h.constraint_violation,
                    stationarity: h.stationarity,
                    complementarity: h.complementarity,
                    step_length: h.step_length,
                    penalty: h.penalty,
                    qp_iterations: h.qp_iterations,
                    regularization: h.regularization,
                    second_order_correction: h.second_order_correction,
                    elastic: h.elastic,
                    predicted_active_set: h.predicted_active_set,
                    lagrangian_hessian: h.lagrangian_hessian,
                    speculative_qp: h.speculative_qp,
                })
                .collect(),
            mesh: Some(mesh_section(problem, solution)),
            overrides: BTreeMap::new(),
            phases: solution
                .phases
                .iter()
                .enumerate()
                .map(|(j, p)| PhaseRow {
                    name: p.name.clone(),
                    start_time: p.times.0,
                    end_time: p.times.1,
                    duration: p.times.1 - p.times.0,
                    first_node: p.nodes.0,
                    last_node: p.nodes.1,
                    first_sample: p.dense_samples.0,
                    last_sample: p.dense_samples.1,
                    grid: p.grid.clone(),
                    states: (problem.phase_uses.get(j)).map_or_else(
                        || problem.states.iter().map(|s| s.name.clone()).collect(),
                        |u| u.states.clone(),
                    ),
                    controls: (problem.phase_uses.get(j)).map_or_else(
                        || problem.controls.iter().map(|s| s.name.clone()).collect(),
                        |u| u.controls.clone(),
                    ),
                })
                .collect(),
        }
    }
}

fn mesh_section(problem: &CompiledProblem, solution: &OcpSolution) -> MeshSection {
    let user_objective = |v: f64| match problem.sense {
        Sense::Minimize => finite(v),
        Sense::Maximize => finite(-v),
    };
    let t = &solution.node_times;
    MeshSection {
        grid: solution.grid.clone(),
        interval_errors: solution
            .interval_errors
            .iter()
            .enumerate()
            .map(|(k, e)| IntervalErrorRow {
                start_time: t[k],
                end_time: t[k + 1],
                integration: finite(e.integration),
                control: finite(e.control),
                path: finite(e.path),
            })
            .collect(),
        max_error: finite(
            solution
                .interval_errors
                .iter()
                .map(|e| e.max())
                .fold(0.0, f64::max),
        ),
        controls: solution
            .control_parameterization
            .iter()
            .map(|c| c.word().into())
            .collect(),
        refinement: solution.refinement.as_ref().map(|r| RefinementRow {
            tolerance: r.tolerance,
            tolerance_met: r.tolerance_met,
            message: r.message.clone(),
            meshes: r
                .meshes
                .iter()
                .map(|m| MeshRow {
                    intervals: m.intervals,
                    status: m.status.to_string(),
                    objective: user_objective(m.objective),
                    iterations: m.iterations,
                    solve_seconds: m.seconds,
                    max_error: finite(m.max_error),
                    max_integration_error: finite(m.max_integration_error),
                    max_control_error: finite(m.max_control_error),
                    max_path_violation: finite(m.max_path_violation),
                    split: m.split,
                    merged: m.merged,
                    controls: m.controls.iter().map(|c| c.word().into()).collect(),
                    steps: m.steps.clone(),
                })
                .collect(),
        }),
    }
}

/// Writes `contents` to `path` atomically: a temporary file in the same directory, synced,
/// then renamed over `path`. A crash leaves either the old file or the new one. An existing
/// file keeps its permissions and (on Unix) its owner and group; where the owner cannot be
/// kept (another user's file, no privilege to give it back), the file is rewritten in place
/// instead, which keeps them but is not atomic.
pub fn write_atomically(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    let existing = std::fs::metadata(path).ok().filter(|m| m.is_file());
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "result.json".into());
    let temp = dir.join(format!(".{file_name}.{}.tmp", std::process::id()));
    let outcome = (|| {
        let mut f = std::fs::File::create(&temp)?;
        f.write_all(contents)?;
        f.sync_all()?;
        if let Some(meta) = &existing {
            if !keep_owner(&temp, meta) {
                std::fs::remove_file(&temp)?;
                return rewrite_in_place(path, meta, contents);
            }
            std::fs::set_permissions(&temp, meta.permissions())?;
        }
        std::fs::rename(&temp, path)
    })();
    if outcome.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    outcome
}

/// Gives `temp` the owner and group of `meta`; false if that is not allowed.
#[cfg(unix)]
fn keep_owner(temp: &Path, meta: &std::fs::Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    let Ok(mine) = std::fs::metadata(temp) else {
        return false;
    };
    if mine.uid() == meta.uid() && mine.gid() == meta.gid() {
        return true;
    }
    std::os::unix::fs::chown(temp, Some(meta.uid()), Some(meta.gid())).is_ok()
}

#[cfg(not(unix))]
fn keep_owner(_temp: &Path, _meta: &std::fs::Metadata) -> bool {
    true
}

/// Overwrites `path` in place (its owner, group and permissions stay); a read-only file is
/// made writable for the write and read-only again after it.
fn rewrite_in_place(path: &Path, meta: &std::fs::Metadata, contents: &[u8]) -> std::io::Result<()> {
    let permissions = meta.permissions();
    if permissions.readonly() {
        let mut writable = permissions.clone();
        #[allow(clippy::permissions_set_readonly_false)]
        writable.set_readonly(false);
        std::fs::set_permissions(path, writable)?;
    }
    let written = (|| {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .truncate(true)
            .open(path)?;
        f.write_all(contents)?;
        f.sync_all()
    })();
    if permissions.readonly() {
        std::fs::set_permissions(path, permissions)?;
    }
    written
}

/// Serializes `result` (pretty JSON) and writes it atomically to `path`.
pub fn write_result(path: &Path, result: &ResultFile) -> std::io::Result<()> {
    let mut text = serde_json::to_string_pretty(result).map_err(std::io::Error::other)?;
    text.push('\n');
    write_atomically(path, text.as_bytes())
}

/// The parts of a result file a guess needs (the rest may hold `null`s).
#[derive(Clone, Debug, Deserialize)]
pub(crate) struct ResultTrajectory {
    pub states: Vec<NamedUnit>,
    pub controls: Vec<NamedUnit>,
    pub nodes: TrajectorySamples,
    #[serde(default)]
    pub static_parameters: BTreeMap<String, Option<f64>>,
    #[serde(default)]
    pub phases: Vec<PhaseRow>,
}
