//! The multiple-shooting NLP: variables, constraints, exact Jacobian and Lagrangian Hessian,
//! all in scaled units, evaluated interval by interval (in parallel when asked).

use std::collections::HashMap;

use ascent_ode::{integrate, DenseMatrix, Method, SecondOrderTensor, StepSequence};
use ascent_sqp::{EvalError, NlpStructure};
use rayon::prelude::*;

use crate::layout::Layout;
use crate::model::OcpModel;
use crate::point_function::PointFunction;
use crate::problem::{
    ControlParameterization, FinalTime, IntervalParallelism, OcpBounds, Phase, ProblemError,
    Scaling, TranscriptionOptions, PARALLEL_MIN_PASS_SECONDS,
};
use crate::shooting_interval::{ShootingInterval, MAX_CONTROLS};

/// Physical values of every node, unpacked from the scaled NLP vector.
#[derive(Clone, Debug, PartialEq)]
pub struct NodeValues {
    /// State at each node (N + 1 vectors).
    pub states: Vec<Vec<f64>>,
    /// Control applied at each node (N + 1 vectors; for piecewise-constant controls the
    /// last node repeats q_{N-1}).
    pub controls: Vec<Vec<f64>>,
    /// Static-parameter copy of each node (N + 1 vectors of `np` values, all equal at a
    /// feasible point; empty vectors without parameters).
    pub parameters: Vec<Vec<f64>>,
    /// Final-time copy of each node (all equal at a feasible point; with phases, the copy
    /// of the last phase's end time).
    pub final_times: Vec<f64>,
    /// Multi-phase problems: each node's copies of the phase end times t_1..t_K (time
    /// units; empty vectors for one phase).
    pub phase_end_times: Vec<Vec<f64>>,
}

/// The transcribed problem; implements [`Nlp`] for the SQP solver.
pub struct Transcription<'a, M: OcpModel> {
    pub(crate) model: &'a M,
    pub(crate) layout: Layout,
    pub(crate) bounds: OcpBounds,
    pub(crate) final_time: FinalTime,
    pub(crate) scaling: Scaling,
    pub(crate) options: TranscriptionOptions,
    /// The phases of a multi-phase problem (empty for one phase).
    pub(crate) phases: Vec<Phase>,
    /// Normalized node times tau_k (k / N on the uniform grid; with phases, 0 to 1 over
    /// each phase).
    pub(crate) tau: Vec<f64>,
    /// Scale of each NLP variable.
    pub(crate) variable_scale: Vec<f64>,
    /// Scale of each constraint row.
    pub(crate) constraint_scale: Vec<f64>,
    jacobian_pattern: Vec<(usize, usize)>,
    hessian_pattern: Vec<(usize, usize)>,
    pub(crate) hessian_index: HashMap<(usize, usize), usize>,
    /// For each interval, the entries of its Hessian block in the NLP Hessian, in the
    /// order the Lagrangian Hessian adds them (built once with the pattern).
    pub(crate) interval_hessian_entries: Vec<Vec<HessianEntry>>,
    pub(crate) cache: Cache,
    /// Per state group of the endpoint function (one phase: x(0), x(tf); K phases: the
    /// phases' start states, then their end states, then each end time), whether the Mayer
    /// term or a boundary constraint depends on it (x(tf) and t_K always count).
    endpoint_uses: Vec<bool>,
    /// Compute the interval second derivatives together with the Jacobians (one pass), for
    /// an exact-Hessian solve that asks for both at every accepted iterate.
    second_order_with_jacobians: bool,
    /// The solver's hint ([`Nlp::hessian_expected`](ascent_sqp::Nlp::hessian_expected)):
    /// with `false` the next Jacobians come from a first-order pass.
    pub(crate) hessian_expected: bool,
    /// The derivative passes' bookkeeping for [`ensure_values`](Self::ensure_values)'s
    /// speculative second-order pass.
    speculation: Speculation,
}

/// When to compute a new point's interval derivatives together with its values (one
/// second-order pass instead of a value pass now and a second-order pass when the solver
/// asks for the derivatives): at the solve's first point, and at the first point valued
/// after a point whose derivatives were asked for once the solver's last
/// [`FULL_STEP_STREAK`] accepted points were each the first point valued after the previous
/// one (full steps: every trial is accepted). A miss costs a second-order pass where a
/// value pass would do.
#[derive(Clone, Copy, Debug)]
struct Speculation {
    /// Speculate at all: by default when every interval's second-order pass has at most
    /// [`SPECULATION_MAX_INPUTS`] inputs, else as set by
    /// [`Transcription::set_speculative_derivatives`].
    enabled: bool,
    /// Whether the solver has asked for derivatives yet.
    started: bool,
    /// Consecutive points whose derivatives were asked for, each the first point valued
    /// after the previous one.
    full_steps: usize,
    /// New points valued since the last point whose derivatives were asked for.
    values_since_derivatives: usize,
}

/// The most inputs of an interval's second-order pass for [`Speculation`]. A
/// `SecondOrderDual<M, L>` operation costs about 1 + M + M(M + 1)/2 value operations (28 at
/// M = 6, 36 at M = 7), so with many inputs the misses (a rejected trial) and the likely
/// last point (where the Jacobian alone would do) cost more than the value passes saved:
/// SSTO's intervals (M = 7) took 0.6-1.2% more instructions with speculation,
/// min-time-to-climb's (M = 6) 1.2% fewer (commit history, speed-up 23).
const SPECULATION_MAX_INPUTS: usize = 6;

/// Consecutive full steps before [`Speculation`] starts: 2 (with 1, min-time-to-climb's
/// alternation of full and cut steps made every other first trial a miss).
const FULL_STEP_STREAK: usize = 2;

impl Default for Speculation {
    fn default() -> Self {
        Self {
            enabled: true,
            started: false,
            full_steps: 0,
            values_since_derivatives: 0,
        }
    }
}

#[derive(Default)]
pub(crate) struct Cache {
    pub x: Vec<f64>,
    pub nodes: Option<NodeValues>,
    /// Per interval: the frozen steps and the (augmented) end state.
    pub ends: Option<Vec<(StepSequence, Vec<f64>)>>,
    /// Per interval: the Jacobian of the augmented end state (nx_aug x nz).
    pub jacobians: Option<Vec<DenseMatrix>>,
    /// Per interval: the Hessians of every end-state component, when computed with the
    /// Jacobians.
    pub tensors: Option<Vec<SecondOrderTensor>>,
    /// Whether the solver asked for the derivatives at `x`.
    pub derivatives_asked: bool,
}

/// Mayer term and boundary constraints of `z = (x(0), x(tf), p, tf)`, or with K phases of
/// `z = (the K phases' start states, their end states, p, t_1..t_K)`: output 0 is the Mayer
/// term, outputs 1.. the boundary constraints.
pub(crate) struct Endpoint<'a, M> {
    pub model: &'a M,
    /// Number of phases (0 for one phase).
    pub phases: usize,
}

impl<M: OcpModel> PointFunction for Endpoint<'_, M> {
    fn outputs(&self) -> usize {
        1 + self.model.boundary_dim()
    }
    fn eval<D: ascent_ode::Scalar>(&self, z: &[D], out: &mut [D]) {
        let nx = self.model.state_dim();
        let np = self.model.parameter_dim();
        if self.phases > 0 {
            let k = self.phases;
            let (starts, rest) = z.split_at(k * nx);
            let (ends, rest) = rest.split_at(k * nx);
            let (p, times) = rest.split_at(np);
            self.model.phase_endpoint(starts, ends, times, p, out);
            return;
        }
        let (x0, rest) = z.split_at(nx);
        let (xf, rest) = rest.split_at(nx);
        let (p, tf) = rest.split_at(np);
        out[0] = self.model.mayer_cost(x0, xf, tf[0], p);
        self.model
            .boundary_constraints(x0, xf, tf[0], p, &mut out[1..]);
    }
}

/// Path constraints at a node of normalized time `tau`: `z = (x, u, p, tf)`, or with phases
/// `z = (x, u, p, t_start, t_end)` of the node's phase.
pub(crate) struct PathAtNode<'a, M> {
    pub model: &'a M,
    pub tau: f64,
    /// The node's phase, for a multi-phase problem.
    pub phase: Option<usize>,
}

impl<M: OcpModel> PointFunction for PathAtNode<'_, M> {
    fn outputs(&self) -> usize {
        self.model.path_dim()
    }
    fn eval<D: ascent_ode::Scalar>(&self, z: &[D], out: &mut [D]) {
        let nx = self.model.state_dim();
        let nu = self.model.control_dim();
        let np = self.model.parameter_dim();
        let (x, u, p) = (&z[..nx], &z[nx..nx + nu], &z[nx + nu..nx + nu + np]);
        match self.phase {
            None => self
                .model
                .path_constraints(z[nx + nu + np] * self.tau, x, u, p, out),
            Some(j) => {
                let (t0, t1) = (z[nx + nu + np], z[nx + nu + np + 1]);
                let t = t0 + (t1 - t0) * self.tau;
                self.model.phase_path_constraints(j, t, x, u, p, out)
            }
        }
    }
}

/// Path constraints at interior sub-step point `sigma_j = j / steps` of one interval: the
/// input `z` is the interval's differentiated inputs `(s_k, q_k, [q_{k+1}], p_k, T)` (all of
/// them, in the order of `Layout::interval_inputs`). Replays the interval's first j RK4 steps
/// from s_k and evaluates `c(t, x, u, p)` at `sigma_j` with `t = T (tau_k + sigma_j dtau_k)`
/// and the control there (interpolated for piecewise-linear controls).
pub(crate) struct PathAtSubsteps<'a, M> {
    pub system: ShootingInterval<'a, M>,
    /// The interval's steps; the path constraints are evaluated at every step end but the last.
    pub steps: StepSequence,
}

impl<M: OcpModel> PointFunction for PathAtSubsteps<'_, M> {
    fn outputs(&self) -> usize {
        self.system.model.path_dim() * (self.steps.len() - 1)
    }
    /// One replay of the interval's steps; output block j - 1 holds the path constraints at
    /// the end of step j.
    fn eval<D: ascent_ode::Scalar>(&self, z: &[D], out: &mut [D]) {
        let model = self.system.model;
        let (nx, nu, np) = (
            model.state_dim(),
            model.control_dim(),
            model.parameter_dim(),
        );
        let (s, p) = z.split_at(nx);
        let mut x0 = s.to_vec();
        if model.has_running_cost() {
            x0.push(D::zero());
        }
        let npath = model.path_dim();
        let interior = self.steps.len() - 1;
        if self.system.link {
            // a link has no interior points: its rows are free and constant
            out.iter_mut().for_each(|o| *o = D::zero());
            return;
        }
        // the ODE parameters end with T, or with phases with the phase's (t_start, t_end)
        let times = 1 + usize::from(self.system.phased);
        let (t_start, t_end) = if self.system.phased {
            (p[p.len() - 2], p[p.len() - 1])
        } else {
            (D::zero(), p[p.len() - 1])
        };
        let params = &p[p.len() - times - np..p.len() - times];
        let mut j = 0;
        let replay =
            self.steps
                .propagate_with(&self.system, 0.0, D::one(), &mut x0, p, |sigma, x| {
                    if j < interior {
                        let mut u = [D::zero(); MAX_CONTROLS];
                        if self.system.piecewise_linear {
                            for i in 0..nu {
                                u[i] = p[i] + (p[nu + i] - p[i]) * sigma;
                            }
                        } else {
                            u[..nu].copy_from_slice(&p[..nu]);
                        }
                        let tau = self.system.tau_start + sigma * self.system.tau_length;
                        let block = &mut out[j * npath..(j + 1) * npath];
                        if self.system.phased {
                            let t = t_start + (t_end - t_start) * tau;
                            model.phase_path_constraints(
                                self.system.phase,
                                t,
                                &x[..nx],
                                &u[..nu],
                                params,
                                block,
                            );
                        } else {
                            let t = t_end * tau;
                            model.path_constraints(t, &x[..nx], &u[..nu], params, block);
                        }
                    }
                    j += 1;
                });
        if replay.is_err() {
            // the value pass replayed these steps already; a failure here shows up as a
            // non-finite constraint value
            out.iter_mut().for_each(|o| *o = D::from(f64::NAN));
        }
    }
}

impl<'a, M: OcpModel> Transcription<'a, M> {
    /// Transcribes the problem; fails with the offending field when the data are inconsistent.
    pub fn new(
        model: &'a M,
        bounds: OcpBounds,
        final_time: FinalTime,
        scaling: Scaling,
        options: TranscriptionOptions,
    ) -> Result<Self, ProblemError> {
        Self::with_phases(model, bounds, final_time, scaling, options, Vec::new())
    }

    /// Transcribes a multi-phase problem ([`OptimalControlProblem::phases`](crate::OptimalControlProblem);
    /// empty `phases`: one phase, as [`Self::new`]).
    pub fn with_phases(
        model: &'a M,
        bounds: OcpBounds,
        final_time: FinalTime,
        scaling: Scaling,
        options: TranscriptionOptions,
        phases: Vec<Phase>,
    ) -> Result<Self, ProblemError> {
        let (nx, nu, np) = (
            model.state_dim(),
            model.control_dim(),
            model.parameter_dim(),
        );
        let (npath, nboundary) = (model.path_dim(), model.boundary_dim());
        crate::problem::validate(
            (nx, nu, np, npath, nboundary),
            &bounds,
            &final_time,
            &scaling,
            &options,
            !phases.is_empty(),
        )?;
        if nu > MAX_CONTROLS {
            return Err(ProblemError::new(
                "model.controls",
                format!("{nu} controls; at most {MAX_CONTROLS} are supported"),
            ));
        }
        let substeps = match options.integrator {
            Method::Rk4 { steps } if options.path_at_substeps && npath > 0 => steps.max(1) - 1,
            _ => 0,
        };
        let (layout, tau) = if phases.is_empty() {
            let layout = Layout::new(
                options.intervals,
                nx,
                nu,
                np,
                options.controls,
                final_time.is_free(),
                npath,
                nboundary,
                substeps,
            );
            (layout, options.node_fractions())
        } else {
            crate::phases::validate(&phases, &final_time, (nx, nu, npath), &options)?;
            let counts: Vec<usize> = phases.iter().map(|p| p.intervals).collect();
            let controls: Vec<ControlParameterization> = (phases.iter())
                .map(|p| p.controls.unwrap_or(options.controls))
                .collect();
            let layout = Layout::phased(&counts, nx, nu, np, &controls, npath, nboundary, substeps);
            let tau = phases
                .iter()
                .flat_map(|p| crate::problem::node_fractions(p.intervals, &p.grid))
                .collect();
            (layout, tau)
        };
        let n = layout.intervals;
        let mut t = Self {
            model,
            layout,
            bounds,
            final_time,
            scaling,
            options,
            phases,
            tau,
            variable_scale: Vec::new(),
            constraint_scale: Vec::new(),
            jacobian_pattern: Vec::new(),
            hessian_pattern: Vec::new(),
            hessian_index: HashMap::new(),
            interval_hessian_entries: Vec::new(),
            cache: Cache::default(),
            second_order_with_jacobians: false,
            hessian_expected: true,
            speculation: Speculation::default(),
            endpoint_uses: Vec::new(),
        };
        t.endpoint_uses = t.detect_endpoint_dependence();
        t.variable_scale = t.build_variable_scale();
        t.constraint_scale = t.build_constraint_scale();
        t.jacobian_pattern = t.build_jacobian_pattern();
        t.build_hessian_pattern();
        t.speculation.enabled = (0..n).all(|k| {
            let inputs = t.interval_selection(k).iter().filter(|&&v| v).count();
            inputs <= SPECULATION_MAX_INPUTS
        });
        Ok(t)
    }

    /// The endpoint function (Mayer term and boundary constraints).
    pub(crate) fn endpoint_function(&self) -> Endpoint<'_, M> {
        Endpoint {
            model: self.model,
            phases: self.layout.phases,
        }
    }

    /// Probes the endpoint function's derivatives with respect to each state group (x(0),
    /// x(tf); with phases every phase's start and end state) at two points; any nonzero or
    /// non-finite derivative keeps the group as an input. The final state of the last phase
    /// always counts.
    fn detect_endpoint_dependence(&self) -> Vec<bool> {
        let (nx, np) = (self.layout.nx, self.layout.np);
        let k = self.layout.phases.max(1);
        let groups = 2 * k;
        let endpoint = self.endpoint_function();
        // the state groups, then (with phases) one per end time
        let times = if self.layout.phases > 0 { k } else { 0 };
        let mut used = vec![false; groups + times];
        used[groups - 1] = true;
        if times > 0 {
            used[groups + k - 1] = true;
        }
        for probe in [0.0, 1.0] {
            let mut z: Vec<f64> = (0..groups * nx + np)
                .map(|i| 1.0 + 0.1 * i as f64 + 0.37 * probe)
                .collect();
            if self.layout.phases == 0 {
                z.push(self.final_time_guess());
            } else {
                let mut t = 0.0;
                for phase in &self.phases {
                    t += phase.duration.guess();
                    z.push(t);
                }
            }
            let (values, jac) = crate::point_function::values_and_jacobian(&endpoint, &z);
            if values.iter().any(|v| !v.is_finite()) {
                return vec![true; groups + times];
            }
            for (g, u) in used.iter_mut().enumerate() {
                let columns = if g < groups {
                    g * nx..(g + 1) * nx
                } else {
                    let c = groups * nx + np + (g - groups);
                    c..c + 1
                };
                *u |= (0..jac.rows).any(|i| {
                    columns
                        .clone()
                        .any(|j| jac.get(i, j) != 0.0 || !jac.get(i, j).is_finite())
                });
            }
        }
        used
    }

    /// Variables of stage k of the stage-wise convexification: states `(s_k, p_k, T_k)` and
    /// controls `q_k` (piecewise constant), or states `(s_k, q_k, p_k, T_k)` and controls
    /// `q_{k+1}` (piecewise linear; none at a phase's last node; at a phase's first node
    /// states `(s_k, p_k, T_k)`, controls `(q_k, q_{k+1})`). The chained globals `(p_k, T_k)`
    /// are always stage states.
    fn stage_variables(&self, k: usize) -> (Vec<usize>, Vec<usize>) {
        let l = &self.layout;
        // a phase's first node starts its controls; its last node (before a link or the
        // end) has no interval with controls after it
        let phase = |k: usize| l.node_phase.get(k).copied().unwrap_or(0);
        let first = k == 0 || phase(k - 1) != phase(k);
        let last = k == l.intervals || phase(k + 1) != phase(k);
        match l.controls(k) {
            ControlParameterization::PiecewiseConstant => (
                l.state(k).chain(l.chained(k)).collect(),
                l.control(k).collect(),
            ),
            ControlParameterization::PiecewiseLinear if first => (
                l.state(k).chain(l.chained(k)).collect(),
                l.control(k).chain(l.control(k + 1)).collect(),
            ),
            ControlParameterization::PiecewiseLinear => (
                l.state(k).chain(l.control(k)).chain(l.chained(k)).collect(),
                if last {
                    Vec::new()
                } else {
                    l.control(k + 1).collect()
                },
            ),
        }
    }

    /// True when every Hessian pattern entry lies inside one stage of the stage-wise
    /// convexification (no entry couples nodes other than through an interval) and the model
    /// has controls. Without controls (e.g. a parameter estimation) the recursion would move
    /// all curvature onto stage 0; per-block clipping took 5 SQP iterations on
    /// problems/examples/parameter-estimation.json where the recursion took 12.
    pub fn stagewise_applicable(&self) -> bool {
        let l = &self.layout;
        if l.nu == 0 {
            return false;
        }
        // the stages a variable belongs to: one, or two for a piecewise-linear node control
        let mut stages_of = vec![Vec::new(); l.variables()];
        for k in 0..=l.intervals {
            let (states, controls) = self.stage_variables(k);
            for v in states.into_iter().chain(controls) {
                stages_of[v].push(k);
            }
        }
        self.hessian_pattern
            .iter()
            .all(|&(r, c)| stages_of[r].iter().any(|k| stages_of[c].contains(k)))
    }

    /// The stage-wise convexification for this transcription (see
    /// [`StagewiseConvexification`](crate::StagewiseConvexification)).
    pub fn stagewise_convexification(
        &self,
        floor: f64,
        fallback: crate::StageFallback,
    ) -> crate::StagewiseConvexification {
        let l = &self.layout;
        let (states, controls): (Vec<_>, Vec<_>) =
            (0..=l.intervals).map(|k| self.stage_variables(k)).unzip();
        // the parameter copies then T_k, in the same order at every stage
        let chained = (0..=l.intervals).map(|k| l.chained(k)).collect();
        let rows = (0..l.intervals)
            .map(|k| l.continuity_rows(k).collect())
            .collect();
        let chain_rows = (0..l.intervals)
            .map(|k| l.chain_rows(k).collect())
            .collect();
        let st = self.structure();
        let fixed: Vec<bool> = st
            .variable_lower
            .iter()
            .zip(&st.variable_upper)
            .map(|(lo, hi)| lo == hi)
            .collect();
        crate::StagewiseConvexification::new(
            floor,
            fallback,
            &fixed,
            states,
            chained,
            controls,
            rows,
            chain_rows,
            &self.jacobian_pattern,
        )
    }

    fn build_variable_scale(&self) -> Vec<f64> {
        let l = &self.layout;
        let mut s = vec![1.0; l.variables()];
        for k in 0..=l.intervals {
            for (i, v) in l.state(k).enumerate() {
                s[v] = self.scaling.state[i];
            }
            for (i, v) in l.control(k).enumerate() {
                s[v] = self.scaling.control[i];
            }
            for (i, v) in l.parameter(k).enumerate() {
                s[v] = self.scaling.parameter[i];
            }
            for v in l.time(k).into_iter().chain(l.phase_times(k)) {
                s[v] = self.scaling.time;
            }
        }
        s
    }

    /// Scale of chained global i (a parameter's scale, or the time scale).
    fn chained_scale(&self, i: usize) -> f64 {
        if i < self.layout.np {
            self.scaling.parameter[i]
        } else {
            self.scaling.time
        }
    }

    /// Physical values of node k's chained globals (parameter copy, then the final-time copy
    /// for a free final time), in the order of `Layout::chained`.
    pub(crate) fn chained_values(&self, nodes: &NodeValues, k: usize) -> Vec<f64> {
        let mut v = nodes.parameters[k].clone();
        if self.layout.phases > 0 {
            v.extend_from_slice(&nodes.phase_end_times[k]);
        } else if self.layout.free_time {
            v.push(nodes.final_times[k]);
        }
        v
    }

    fn build_constraint_scale(&self) -> Vec<f64> {
        let l = &self.layout;
        let mut s = vec![1.0; l.constraints()];
        for k in 0..l.intervals {
            for (i, r) in l.continuity_rows(k).enumerate() {
                s[r] = self.scaling.state[i];
            }
            for (i, r) in l.chain_rows(k).enumerate() {
                s[r] = self.chained_scale(i);
            }
        }
        for i in 0..l.path_nodes().len() {
            for (c, r) in l.path_rows(i).enumerate() {
                s[r] = self.scaling.path[c];
            }
        }
        for k in 0..l.intervals {
            for (i, r) in l.substep_rows(k).enumerate() {
                s[r] = self.scaling.path[i % l.npath];
            }
        }
        for (i, r) in l.boundary_rows().enumerate() {
            s[r] = self.scaling.boundary[i];
        }
        for r in l.duration_rows() {
            s[r] = self.scaling.time;
        }
        s
    }

    /// Variables of the path constraints at node k: (x_k, u_k, p_k, tf) with `None` for a
    /// fixed tf.
    pub(crate) fn path_inputs(&self, k: usize) -> Vec<Option<usize>> {
        let l = &self.layout;
        let mut v: Vec<Option<usize>> = l.state(k).map(Some).collect();
        v.extend(l.control(l.control_node(k)).map(Some));
        v.extend(l.parameter(k).map(Some));
        if l.phases > 0 {
            let (start, end) = l.phase_span(k);
            v.extend([start, Some(end)]);
        } else {
            v.push(l.time(k));
        }
        v
    }

    /// Variables of the endpoint function: (x_0, x_N, p_N, tf); x_0 is left out (None) when
    /// the Mayer term and boundary constraints do not depend on it. The endpoint sees node
    /// N's copies of the parameters and the final time, so it adds curvature to block N only.
    pub(crate) fn endpoint_inputs(&self) -> Vec<Option<usize>> {
        let l = &self.layout;
        if l.phases > 0 {
            let nodes = l
                .phase_nodes
                .iter()
                .map(|n| n.0)
                .chain(l.phase_nodes.iter().map(|n| n.1));
            let mut v: Vec<Option<usize>> = Vec::new();
            for (k, used) in nodes.zip(&self.endpoint_uses) {
                if *used {
                    v.extend(l.state(k).map(Some));
                } else {
                    v.extend(std::iter::repeat_n(None, l.nx));
                }
            }
            v.extend(l.parameter(l.intervals).map(Some));
            let times = l
                .phase_times(l.intervals)
                .zip(&self.endpoint_uses[2 * l.phases..]);
            v.extend(times.map(|(t, used)| used.then_some(t)));
            return v;
        }
        let mut v: Vec<Option<usize>> = if self.endpoint_uses[0] {
            l.state(0).map(Some).collect()
        } else {
            vec![None; l.nx]
        };
        v.extend(l.state(l.intervals).map(Some));
        v.extend(l.parameter(l.intervals).map(Some));
        v.push(l.time(l.intervals));
        v
    }

    /// Calls `entry(row, variable)` for every Jacobian entry, in pattern order.
    fn for_each_jacobian_entry(&self, mut entry: impl FnMut(usize, usize)) {
        let l = &self.layout;
        for k in 0..l.intervals {
            let inputs = l.interval_inputs(k);
            for (i, r) in l.continuity_rows(k).enumerate() {
                for v in inputs.iter().flatten() {
                    entry(r, *v);
                }
                entry(r, l.state(k + 1).start + i);
            }
            let (here, next) = (l.chained(k), l.chained(k + 1));
            for (i, r) in l.chain_rows(k).enumerate() {
                entry(r, here[i]);
                entry(r, next[i]);
            }
        }
        for (i, &k) in l.path_nodes().iter().enumerate() {
            let inputs = self.path_inputs(k);
            for r in l.path_rows(i) {
                for v in inputs.iter().flatten() {
                    entry(r, *v);
                }
            }
        }
        for k in 0..l.intervals {
            let inputs = l.interval_inputs(k);
            for r in l.substep_rows(k) {
                for v in inputs.iter().flatten() {
                    entry(r, *v);
                }
            }
        }
        let inputs = self.endpoint_inputs();
        for r in l.boundary_rows() {
            for v in inputs.iter().flatten() {
                entry(r, *v);
            }
        }
        let times = l.phase_times(l.intervals);
        for (j, r) in l.duration_rows().enumerate() {
            if j > 0 {
                entry(r, times.start + j - 1);
            }
            entry(r, times.start + j);
        }
    }

    fn build_jacobian_pattern(&self) -> Vec<(usize, usize)> {
        let mut p = Vec::new();
        self.for_each_jacobian_entry(|r, c| p.push((r, c)));
        p
    }

    /// Every group of variables whose Hessian block is dense: intervals, path nodes, endpoint.
    pub(crate) fn hessian_sources(&self) -> Vec<Vec<Option<usize>>> {
        let l = &self.layout;
        let mut sources: Vec<Vec<Option<usize>>> = (0..l.intervals)
            .map(|k| l.interval_inputs(k).to_vec())
            .collect();
        if l.npath > 0 {
            sources.extend(l.path_nodes().iter().map(|&k| self.path_inputs(k)));
        }
        sources.push(self.endpoint_inputs());
        sources
    }

    fn build_hessian_pattern(&mut self) {
        let mut index = HashMap::new();
        let mut pattern = Vec::new();
        for inputs in self.hessian_sources() {
            let vars: Vec<usize> = inputs.iter().flatten().copied().collect();
            for (a, &va) in vars.iter().enumerate() {
                for &vb in &vars[a..] {
                    let key = (va.min(vb), va.max(vb));
                    index.entry(key).or_insert_with(|| {
                        pattern.push(key);
                        pattern.len() - 1
                    });
                }
            }
        }
        self.interval_hessian_entries = (0..self.layout.intervals)
            .map(|k| hessian_entries(self.layout.interval_inputs(k), &index))
            .collect();
        self.hessian_pattern = pattern;
        self.hessian_index = index;
    }

    /// The NLP structure for [`ascent_sqp::Sqp::new`]: scaled bounds, patterns, one variable
    /// block per node.
    pub fn structure(&self) -> NlpStructure {
        let l = &self.layout;
        let n = l.variables();
        let (mut lo, mut hi) = (vec![f64::NEG_INFINITY; n], vec![f64::INFINITY; n]);
        let implied = self.implied_end_time_bounds();
        for k in 0..=l.intervals {
            let b = self.node_state_bounds(k);
            let control = self.node_control_bounds(k);
            for (i, v) in l.state(k).enumerate() {
                lo[v] = b.lower[i];
                hi[v] = b.upper[i];
            }
            for (i, v) in l.control(k).enumerate() {
                lo[v] = control.lower[i];
                hi[v] = control.upper[i];
            }
            for (i, v) in l.parameter(k).enumerate() {
                lo[v] = self.bounds.parameter.lower[i];
                hi[v] = self.bounds.parameter.upper[i];
            }
            if let (Some(v), FinalTime::Free { lower, upper, .. }) = (l.time(k), self.final_time) {
                lo[v] = lower;
                hi[v] = upper;
            }
            if l.phases > 0 {
                // the end of the last phase is the final time
                let v = l.phase_times(k).end - 1;
                let (a, b) = match self.final_time {
                    FinalTime::Fixed(t) => (t, t),
                    FinalTime::Free { lower, upper, .. } => (lower, upper),
                };
                lo[v] = a;
                hi[v] = b;
                // and every copy keeps within what the durations allow (for the first
                // phase: its duration bounds, so no step gives it a negative duration);
                // an end time the durations fix keeps its bounds and a hard chain instead
                // (fixed copies chained by rows make the QP's rows dependent)
                for (v, &(a, b)) in l.phase_times(k).zip(&implied) {
                    if a < b {
                        lo[v] = lo[v].max(a);
                        hi[v] = hi[v].min(b);
                    }
                }
            }
        }
        for v in 0..n {
            lo[v] /= self.variable_scale[v];
            hi[v] /= self.variable_scale[v];
        }
        let m = l.constraints();
        let (mut clo, mut chi) = (vec![0.0; m], vec![0.0; m]);
        for (i, &k) in l.path_nodes().iter().enumerate() {
            let path = match self.phases.get(l.node_phase[k]) {
                Some(phase) => self.bounds.path.intersect(&phase.path),
                None => self.bounds.path.clone(),
            };
            for (c, r) in l.path_rows(i).enumerate() {
                clo[r] = path.lower[c] / self.constraint_scale[r];
                chi[r] = path.upper[c] / self.constraint_scale[r];
            }
        }
        for k in 0..l.intervals {
            let path = match self.phases.get(l.node_phase[k]) {
                _ if l.link[k] => crate::Bounds::free(l.npath),
                Some(phase) => self.bounds.path.intersect(&phase.path),
                None => self.bounds.path.clone(),
            };
            for r in l.substep_rows(k) {
                let i = (r - l.substep_rows(k).start) % l.npath;
                clo[r] = path.lower[i] / self.constraint_scale[r];
                chi[r] = path.upper[i] / self.constraint_scale[r];
            }
        }
        for k in (0..l.intervals).filter(|&k| l.link[k]) {
            // a free link leaves the next phase's start value free
            let phase = &self.phases[l.node_phase[k]];
            for (i, r) in l.continuity_rows(k).enumerate() {
                if !phase.linked[i] {
                    clo[r] = f64::NEG_INFINITY;
                    chi[r] = f64::INFINITY;
                }
            }
        }
        for (j, r) in l.duration_rows().enumerate() {
            let (a, b) = match self.phases[j].duration {
                FinalTime::Fixed(d) => (d, d),
                FinalTime::Free { lower, upper, .. } => (lower, upper),
            };
            clo[r] = a / self.constraint_scale[r];
            chi[r] = b / self.constraint_scale[r];
        }
        for (i, r) in l.boundary_rows().enumerate() {
            clo[r] = self.bounds.boundary.lower[i] / self.constraint_scale[r];
            chi[r] = self.bounds.boundary.upper[i] / self.constraint_scale[r];
        }
        NlpStructure {
            variables: n,
            variable_lower: lo,
            variable_upper: hi,
            constraint_lower: clo,
            constraint_upper: chi,
            jacobian_pattern: self.jacobian_pattern.clone(),
            hessian_pattern: self.hessian_pattern.clone(),
            variable_blocks: (0..=l.intervals).map(|k| l.block(k)).collect(),
            hard_rows: self.hard_rows(),
        }
    }

    /// The rows the elastic QP keeps: the phase durations, and the chain rows of the end
    /// times that the durations fix. The other end times' chain rows stay elastic, as one
    /// phase's final time's do; their copies' bounds keep them within the durations.
    fn hard_rows(&self) -> Vec<usize> {
        let l = &self.layout;
        let fixed: Vec<bool> = (self.implied_end_time_bounds().iter())
            .map(|(a, b)| a >= b)
            .collect();
        (0..l.intervals)
            .flat_map(|k| l.chain_rows(k).skip(l.np).zip(&fixed))
            .filter(|(_, fixed)| **fixed)
            .map(|(r, _)| r)
            .chain(l.duration_rows())
            .collect()
    }

    /// Bounds on the phases' end times t_1..t_K implied by the durations' bounds and the
    /// final time's: t_j within the sums of the first j durations' bounds, and within the
    /// final time's bounds less the later durations'.
    fn implied_end_time_bounds(&self) -> Vec<(f64, f64)> {
        let range = |t: FinalTime| match t {
            FinalTime::Fixed(d) => (d, d),
            FinalTime::Free { lower, upper, .. } => (lower, upper),
        };
        let d: Vec<(f64, f64)> = self.phases.iter().map(|p| range(p.duration)).collect();
        let sum = |d: &[(f64, f64)]| d.iter().fold((0.0, 0.0), |s, x| (s.0 + x.0, s.1 + x.1));
        let (fl, fu) = range(self.final_time);
        (0..d.len())
            .map(|j| {
                let (before, after) = (sum(&d[..=j]), sum(&d[j + 1..]));
                (before.0.max(fl - after.1), before.1.min(fu - after.0))
            })
            .collect()
    }

    /// Physical node values of the scaled NLP vector `x`.
    pub fn unpack(&self, x: &[f64]) -> NodeValues {
        let l = &self.layout;
        let phys = |v: usize| x[v] * self.variable_scale[v];
        let states = (0..=l.intervals)
            .map(|k| l.state(k).map(phys).collect())
            .collect();
        let controls = (0..=l.intervals)
            .map(|k| l.control(l.control_node(k)).map(phys).collect())
            .collect();
        let parameters = (0..=l.intervals)
            .map(|k| l.parameter(k).map(phys).collect())
            .collect();
        let phase_end_times: Vec<Vec<f64>> = (0..=l.intervals)
            .map(|k| l.phase_times(k).map(phys).collect())
            .collect();
        let final_times = (0..=l.intervals)
            .map(|k| match phase_end_times[k].last() {
                Some(&t) => t,
                None => l.time(k).map_or(self.final_time.guess(), phys),
            })
            .collect();
        NodeValues {
            states,
            controls,
            parameters,
            final_times,
            phase_end_times,
        }
    }

    /// Scaled NLP vector of physical node values (controls of node N ignored when
    /// piecewise constant; parameters from `parameters[k]`, final time from
    /// `final_times[k]`).
    pub fn pack(&self, nodes: &NodeValues) -> Vec<f64> {
        let l = &self.layout;
        let mut x = vec![0.0; l.variables()];
        for k in 0..=l.intervals {
            for (i, v) in l.state(k).enumerate() {
                x[v] = nodes.states[k][i] / self.variable_scale[v];
            }
            for (i, v) in l.control(k).enumerate() {
                x[v] = nodes.controls[k][i] / self.variable_scale[v];
            }
            for (i, v) in l.parameter(k).enumerate() {
                x[v] = nodes.parameters[k][i] / self.variable_scale[v];
            }
            if let Some(v) = l.time(k) {
                x[v] = nodes.final_times[k] / self.variable_scale[v];
            }
            for (i, v) in l.phase_times(k).enumerate() {
                x[v] = nodes.phase_end_times[k][i] / self.variable_scale[v];
            }
        }
        x
    }

    /// The final-time guess: the fixed final time, its guess, or with phases the sum of the
    /// phases' duration guesses.
    pub(crate) fn final_time_guess(&self) -> f64 {
        if self.phases.is_empty() {
            self.final_time.guess()
        } else {
            self.phases.iter().map(|p| p.duration.guess()).sum()
        }
    }

    /// Start and end time (time units) of node k's phase at the node values `nodes` (for
    /// one phase: 0 and the final time).
    pub(crate) fn phase_span_values(&self, nodes: &NodeValues, k: usize) -> (f64, f64) {
        if self.layout.phases == 0 {
            return (0.0, nodes.final_times[k]);
        }
        let j = self.layout.node_phase[k];
        let times = &nodes.phase_end_times[k];
        (if j == 0 { 0.0 } else { times[j - 1] }, times[j])
    }

    /// Physical time of normalized time `tau` in node k's phase (`tau` = tau_k at the node).
    pub(crate) fn time_at(&self, nodes: &NodeValues, k: usize, tau: f64) -> f64 {
        let (t0, t1) = self.phase_span_values(nodes, k);
        if self.layout.phases == 0 {
            t1 * tau
        } else {
            t0 + (t1 - t0) * tau
        }
    }

    /// The bounds of node k's state: the state bounds, the initial or final state's at the
    /// first and last node, and with phases the node's phase's.
    pub(crate) fn node_state_bounds(&self, k: usize) -> crate::Bounds {
        let l = &self.layout;
        let mut b = self.bounds.state.clone();
        if k == 0 {
            b = b.intersect(&self.bounds.initial_state);
        }
        if k == l.intervals {
            b = b.intersect(&self.bounds.final_state);
        }
        if let Some(phase) = self.phases.get(l.node_phase[k]) {
            b = b.intersect(&phase.state);
            if l.is_phase_start(k) {
                b = b.intersect(&phase.start_state);
            }
            if l.is_phase_end(k) {
                b = b.intersect(&phase.end_state);
            }
        }
        b
    }

    /// The bounds of node k's controls (with phases, intersected with its phase's).
    pub(crate) fn node_control_bounds(&self, k: usize) -> crate::Bounds {
        match self.phases.get(self.layout.node_phase[k]) {
            Some(phase) => self.bounds.control.intersect(&phase.control),
            None => self.bounds.control.clone(),
        }
    }

    /// The path constraints at node k.
    pub(crate) fn path_function(&self, k: usize) -> PathAtNode<'_, M> {
        PathAtNode {
            model: self.model,
            tau: self.tau[k],
            phase: (self.layout.phases > 0).then(|| self.layout.node_phase[k]),
        }
    }

    /// The integrator of interval k: its phase's, else the transcription's.
    pub(crate) fn interval_method(&self, k: usize) -> Method {
        self.phases
            .get(self.layout.node_phase[k])
            .and_then(|p| p.integrator)
            .unwrap_or(self.options.integrator)
    }

    /// RK4 step count of every interval when all use RK4 (links excluded), else `None`.
    fn rk4_steps(&self) -> Option<Vec<usize>> {
        (0..self.layout.intervals)
            .map(|k| match self.interval_method(k) {
                Method::Rk4 { steps } => Some(steps.max(1)),
                _ => None,
            })
            .collect()
    }

    pub(crate) fn interval_system(&self, k: usize) -> ShootingInterval<'_, M> {
        ShootingInterval {
            model: self.model,
            tau_start: self.tau[k],
            tau_length: self.tau[k + 1] - self.tau[k],
            piecewise_linear: self.layout.controls(k) == ControlParameterization::PiecewiseLinear,
            final_time_fixed: self.layout.phases == 0 && self.layout.time(k).is_none(),
            phase: self.layout.node_phase[k],
            phased: self.layout.phases > 0,
            link: self.layout.link[k],
        }
    }

    /// Augmented initial state (x_k, 0 for the quadrature) and ODE parameters
    /// (q, [q+], p_k, tf).
    pub(crate) fn interval_point(&self, nodes: &NodeValues, k: usize) -> (Vec<f64>, Vec<f64>) {
        let quadrature = usize::from(self.model.has_running_cost());
        let mut x0 = Vec::with_capacity(nodes.states[k].len() + quadrature);
        x0.extend_from_slice(&nodes.states[k]);
        if quadrature == 1 {
            x0.push(0.0);
        }
        let linear = self.layout.controls(k) == ControlParameterization::PiecewiseLinear;
        let nu = nodes.controls[k].len();
        let mut p =
            Vec::with_capacity(nu * (1 + usize::from(linear)) + nodes.parameters[k].len() + 2);
        if !self.layout.link[k] {
            p.extend_from_slice(&nodes.controls[k]);
            if linear {
                p.extend_from_slice(&nodes.controls[k + 1]);
            }
        }
        p.extend_from_slice(&nodes.parameters[k]);
        if self.layout.phases > 0 {
            let (t0, t1) = self.phase_span_values(nodes, k);
            p.extend([t0, t1]);
        } else {
            p.push(nodes.final_times[k]);
        }
        (x0, p)
    }

    /// Runs `f` on every interval, in parallel as [`IntervalParallelism`] says; the results
    /// (and the first error, by interval index) are the same either way.
    pub(crate) fn map_intervals<R: Send>(
        &self,
        f: impl Fn(usize) -> Result<R, EvalError> + Sync + Send,
    ) -> Result<Vec<R>, EvalError> {
        let n = self.layout.intervals;
        let parallel = |range: std::ops::Range<usize>| -> Vec<Result<R, EvalError>> {
            range.into_par_iter().map(&f).collect()
        };
        let results: Vec<Result<R, EvalError>> = match self.options.parallel {
            IntervalParallelism::Parallel => parallel(0..n),
            IntervalParallelism::Serial => (0..n).map(&f).collect(),
            IntervalParallelism::Auto => {
                if n == 0 {
                    return Ok(Vec::new());
                }
                let start = std::time::Instant::now();
                let first = f(0);
                let estimate = start.elapsed().as_secs_f64() * n as f64;
                let rest =
                    if rayon::current_num_threads() < 2 || estimate < PARALLEL_MIN_PASS_SECONDS {
                        (1..n).map(&f).collect()
                    } else {
                        parallel(1..n)
                    };
                std::iter::once(first).chain(rest).collect()
            }
        };
        results.into_iter().collect()
    }

    fn refresh(&mut self, x: &[f64]) {
        if self.cache.x != x {
            self.cache = Cache {
                x: x.to_vec(),
                nodes: Some(self.unpack(x)),
                ..Cache::default()
            };
        }
    }

    pub(crate) fn ensure_values(&mut self, x: &[f64]) -> Result<(), EvalError> {
        self.refresh(x);
        if self.cache.ends.is_some() {
            return Ok(());
        }
        self.speculation.values_since_derivatives += 1;
        if let Some(steps) = self.rk4_steps() {
            if self.speculation_due() {
                // a failed second-order pass (a non-finite derivative) falls back to the
                // value pass, whose own errors are the ones to report
                if let Ok(tensors) = self.uniform_tensors(&steps) {
                    let (ends, tensors): (Vec<_>, Vec<_>) = tensors
                        .into_iter()
                        .map(|(seq, t)| ((seq, t.x_end.clone()), t))
                        .unzip();
                    self.cache.ends = Some(ends);
                    self.cache_tensors(tensors);
                    return Ok(());
                }
            }
        }
        let nodes = self.cache.nodes.as_ref().unwrap();
        let ends = self.map_intervals(|k| {
            let system = self.interval_system(k);
            let (x0, p) = self.interval_point(nodes, k);
            if self.layout.link[k] {
                let seq = link_steps();
                let end = seq
                    .propagate(&system, 0.0, 1.0, &x0, &p)
                    .map_err(|e| self.interval_eval_error(k, e))?;
                return Ok((seq, end));
            }
            let method = self.interval_method(k);
            match method {
                Method::Rk4 { steps } => {
                    let seq = StepSequence::uniform(method.tableau(), steps.max(1));
                    let end = seq
                        .propagate(&system, 0.0, 1.0, &x0, &p)
                        .map_err(|e| self.interval_eval_error(k, e))?;
                    Ok((seq, end))
                }
                _ => {
                    let out = integrate(&system, &method, 0.0, 1.0, &x0, &p)
                        .map_err(|e| self.interval_eval_error(k, e))?;
                    Ok((out.steps, out.x_end))
                }
            }
        })?;
        self.cache.ends = Some(ends);
        Ok(())
    }

    /// Whether the point being valued gets its derivatives now ([`Speculation`]): the
    /// solver will ask for second-order derivatives with the Jacobians, this is the first
    /// point valued since the last derivatives, and it is the solve's first point or the
    /// last [`FULL_STEP_STREAK`] accepted points were first trials.
    fn speculation_due(&self) -> bool {
        let s = &self.speculation;
        s.enabled
            && (!s.started || s.full_steps >= FULL_STEP_STREAK)
            && s.values_since_derivatives == 1
            && self.second_order_with_jacobians
            && self.hessian_expected
    }

    /// Records that the solver asks for the derivatives at the cached point (once per point).
    fn note_derivatives_asked(&mut self) {
        if !self.cache.derivatives_asked {
            self.cache.derivatives_asked = true;
            let s = &mut self.speculation;
            s.started = true;
            s.full_steps = if s.values_since_derivatives == 1 {
                s.full_steps + 1
            } else {
                0
            };
            s.values_since_derivatives = 0;
        }
    }

    /// Turns the speculative second-order pass of [`ensure_values`](Self::ensure_values) on
    /// whatever the intervals' inputs (`true`) or off (`false`); by default it is on when
    /// every interval's pass has at most [`SPECULATION_MAX_INPUTS`] inputs. Results are the
    /// same bit for bit while the solver expects Hessians (the pass's values are the value
    /// pass's); only the work differs.
    pub fn set_speculative_derivatives(&mut self, on: bool) {
        self.speculation.enabled = on;
    }

    pub(crate) fn ensure_jacobians(&mut self, x: &[f64]) -> Result<(), EvalError> {
        self.ensure_values(x)?;
        self.note_derivatives_asked();
        if self.cache.jacobians.is_some() {
            return Ok(());
        }
        if self.second_order_with_jacobians && self.hessian_expected {
            let tensors = self.interval_tensors()?;
            self.cache_tensors(tensors);
            return Ok(());
        }
        let nodes = self.cache.nodes.as_ref().unwrap();
        let ends = self.cache.ends.as_ref().unwrap();
        let jacobians = self.map_intervals(|k| {
            let system = self.interval_system(k);
            let (x0, p) = self.interval_point(nodes, k);
            let s = ends[k]
                .0
                .first_order_selected(&system, 0.0, 1.0, &x0, &p, &self.interval_selection(k))
                .map_err(|e| self.interval_eval_error(k, e))?;
            Ok(s.jacobian)
        })?;
        self.cache.jacobians = Some(jacobians);
        Ok(())
    }

    /// Caches the second-order passes' Jacobians and tensors at the cached point.
    fn cache_tensors(&mut self, tensors: Vec<SecondOrderTensor>) {
        self.cache.jacobians = Some(tensors.iter().map(|t| t.jacobian.clone()).collect());
        self.cache.tensors = Some(tensors);
    }

    /// Per interval: end state, Jacobian and every end-state Hessian at the cached point
    /// (one vector second-order pass per interval; values must be cached).
    pub(crate) fn interval_tensors(&self) -> Result<Vec<SecondOrderTensor>, EvalError> {
        let ends = self.cache.ends.as_ref().unwrap();
        self.map_intervals(|k| self.interval_tensor(k, &ends[k].0))
    }

    /// Per interval: the uniform steps of `steps` RK4 steps and their second-order pass (end
    /// state, Jacobian and every end-state Hessian) at the cached nodes, without a value
    /// pass first.
    fn uniform_tensors(
        &self,
        steps: &[usize],
    ) -> Result<Vec<(StepSequence, SecondOrderTensor)>, EvalError> {
        self.map_intervals(|k| {
            let seq = if self.layout.link[k] {
                link_steps()
            } else {
                StepSequence::uniform(&ascent_ode::tableau::RK4, steps[k])
            };
            let tensor = self.interval_tensor(k, &seq)?;
            Ok((seq, tensor))
        })
    }

    /// Interval k's second-order pass over the steps `seq` at the cached nodes.
    fn interval_tensor(
        &self,
        k: usize,
        seq: &StepSequence,
    ) -> Result<SecondOrderTensor, EvalError> {
        let nodes = self.cache.nodes.as_ref().unwrap();
        let system = self.interval_system(k);
        let (x0, p) = self.interval_point(nodes, k);
        seq.second_order_tensor_selected(&system, 0.0, 1.0, &x0, &p, &self.interval_selection(k))
            .map_err(|e| self.interval_eval_error(k, e))
    }

    /// Computes the interval second derivatives together with the Jacobians (one pass per
    /// interval instead of two), for solvers that ask for the exact Hessian at every point
    /// where they ask for the Jacobian. Off by default; `solve` turns it on for
    /// `HessianMode::Exact`.
    pub fn set_second_order_with_jacobians(&mut self, on: bool) {
        self.second_order_with_jacobians = on;
    }

    /// Which sensitivity columns of interval k are needed: the node state, the controls, the
    /// static parameters and a free final time (not the quadrature's zero start value, a
    /// fixed final time or the normalized interval length).
    pub(crate) fn interval_selection(&self, k: usize) -> Vec<bool> {
        let inputs = self.layout.interval_inputs(k);
        let quad = usize::from(self.model.has_running_cost());
        let mut selected = vec![false; inputs.len() + quad + 1];
        for (a, v) in inputs.iter().enumerate() {
            selected[self.interval_column(a)] = v.is_some();
        }
        selected
    }

    /// Interval Jacobian column of input `a` of `interval_inputs` (skipping the quadrature's
    /// initial value and the length column).
    pub(crate) fn interval_column(&self, a: usize) -> usize {
        let nx = self.layout.nx;
        let quad = usize::from(self.model.has_running_cost());
        if a < nx {
            a
        } else {
            a + quad
        }
    }

    pub(crate) fn endpoint_point(&self, nodes: &NodeValues) -> Vec<f64> {
        let l = &self.layout;
        let n = l.intervals;
        if l.phases > 0 {
            let mut z = Vec::with_capacity(2 * l.phases * l.nx + l.np + l.phases);
            for &(first, _) in &l.phase_nodes {
                z.extend_from_slice(&nodes.states[first]);
            }
            for &(_, last) in &l.phase_nodes {
                z.extend_from_slice(&nodes.states[last]);
            }
            z.extend_from_slice(&nodes.parameters[n]);
            z.extend_from_slice(&nodes.phase_end_times[n]);
            return z;
        }
        let mut z = nodes.states[0].clone();
        z.extend_from_slice(&nodes.states[n]);
        z.extend_from_slice(&nodes.parameters[n]);
        z.push(nodes.final_times[n]);
        z
    }

    /// The path constraints at the interior sub-step points of interval k.
    pub(crate) fn substep_function(&self, k: usize) -> PathAtSubsteps<'_, M> {
        let steps = self.layout.substeps + 1;
        PathAtSubsteps {
            // its inputs include the final time, fixed or not
            system: ShootingInterval {
                final_time_fixed: false,
                ..self.interval_system(k)
            },
            steps: StepSequence::uniform(self.interval_method(k).tableau(), steps),
        }
    }

    /// Values of interval k's differentiated inputs (`Layout::interval_inputs`, including a
    /// fixed final time): `(s_k, q_k, [q_{k+1}], p_k, T_k)`.
    pub(crate) fn substep_point(&self, nodes: &NodeValues, k: usize) -> Vec<f64> {
        let (_, p) = self.interval_point(nodes, k);
        let mut z = nodes.states[k].clone();
        z.extend(p);
        z
    }

    pub(crate) fn path_point(&self, nodes: &NodeValues, k: usize) -> Vec<f64> {
        let mut z = nodes.states[k].clone();
        z.extend_from_slice(&nodes.controls[k]);
        z.extend_from_slice(&nodes.parameters[k]);
        if self.layout.phases > 0 {
            let (t0, t1) = self.phase_span_values(nodes, k);
            z.extend([t0, t1]);
        } else {
            z.push(nodes.final_times[k]);
        }
        z
    }

    /// The unscaled objective at the cached point (values must be current).
    pub(crate) fn physical_objective(&self) -> f64 {
        let nodes = self.cache.nodes.as_ref().unwrap();
        let mut out = vec![0.0; 1 + self.layout.nboundary];
        self.endpoint_function()
            .eval(&self.endpoint_point(nodes), &mut out);
        let mut f = out[0];
        if self.model.has_running_cost() {
            let nx = self.layout.nx;
            f += self
                .cache
                .ends
                .as_ref()
                .unwrap()
                .iter()
                .map(|(_, e)| e[nx])
                .sum::<f64>();
        }
        f
    }

    /// The physical objective (Mayer plus integral) at the scaled point `x`.
    pub fn objective_value(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        self.ensure_values(x)?;
        Ok(self.physical_objective())
    }
}

/// The steps of a link between phases: one explicit Euler step over the unit interval, so
/// that `x_end = x_start + jump(x_start, p)` exactly (docs/shooting.md "Phases").
pub(crate) fn link_steps() -> StepSequence {
    StepSequence::uniform(&ascent_ode::tableau::EULER, 1)
}

/// One entry of a group's Hessian block (an interval's, a path node's, the endpoint's) in
/// the NLP Hessian: the group's inputs `a <= b` (positions in its input list, e.g.
/// [`Layout::interval_inputs`]), their NLP variables `va, vb` and the entry's position in
/// the Hessian pattern.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct HessianEntry {
    pub a: usize,
    pub b: usize,
    pub va: usize,
    pub vb: usize,
    pub position: usize,
}

/// The entries of the Hessian block of a group with `inputs`, for every pair `a <= b` of
/// inputs that are variables, in row-major upper-triangle order (`index`: the Hessian
/// pattern's positions, which hold every such pair).
pub(crate) fn hessian_entries(
    inputs: &[Option<usize>],
    index: &HashMap<(usize, usize), usize>,
) -> Vec<HessianEntry> {
    let mut entries = Vec::new();
    for (a, va) in inputs.iter().enumerate() {
        let Some(va) = *va else { continue };
        for (b, vb) in inputs.iter().enumerate().skip(a) {
            let Some(vb) = *vb else { continue };
            let position = index[&(va.min(vb), va.max(vb))];
            entries.push(HessianEntry {
                a,
                b,
                va,
                vb,
                position,
            });
        }
    }
    entries
}
