//! The result of an optimal control solve, with a dense re-integration of the optimum.

use ascent_ode::{integrate, sample_trajectory};
use ascent_sqp::{SqpResult, SqpStatus};

use crate::interval_error::{accurate_method, IntervalError};
use crate::mesh_refinement::RefinementOutcome;
use crate::model::OcpModel;
use crate::transcription::{NodeValues, Transcription};

/// A trajectory sampled densely in time.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseTrajectory {
    /// Sample times (time units), ascending from 0 to tf.
    pub times: Vec<f64>,
    /// State at each sample.
    pub states: Vec<Vec<f64>>,
    /// Control at each sample.
    pub controls: Vec<Vec<f64>>,
}

/// The solution of an optimal control problem (physical units throughout).
#[derive(Clone, Debug)]
pub struct OcpSolution {
    /// Why the SQP stopped.
    pub status: SqpStatus,
    /// A sentence saying why.
    pub message: String,
    /// Objective (Mayer plus integral), model units.
    pub objective: f64,
    /// Final time tf (time units).
    pub final_time: f64,
    /// The optimal static parameters (parameter units; node N's copy, equal to every other
    /// copy up to the chain rows' violation; empty without parameters).
    pub parameters: Vec<f64>,
    /// SQP iterations.
    pub iterations: usize,
    /// Node times t_k = tau_k tf (N + 1).
    pub node_times: Vec<f64>,
    /// Node states s_k (N + 1).
    pub states: Vec<Vec<f64>>,
    /// Control at each node (N + 1; piecewise constant: the last repeats q_{N-1}).
    pub controls: Vec<Vec<f64>>,
    /// Continuity multipliers of each interval in physical units (costate estimates at
    /// t_{k+1}, up to the sign convention `L = f + lambda' (Phi - s_{k+1})`).
    pub costates: Vec<Vec<f64>>,
    /// Multipliers of the parameter chain rows `p_k - p_{k+1} = 0` of each interval (N
    /// vectors of np values, scaled like `costates`: the row multiplier over the parameter
    /// scale). They are the parameters' costates: with the convention of `costates`, at a
    /// solution with the parameters off their bounds the sensitivities of the rest of the
    /// Lagrangian to the copies p_{k+1}..p_N sum to the multiplier of interval k (and those
    /// to p_0..p_k to minus it); the last one balances the Mayer term's and the boundary
    /// constraints' parameter gradient.
    pub parameter_costates: Vec<Vec<f64>>,
    /// Multipliers of the path constraints at each node where they are enforced (N, or
    /// N + 1 with piecewise-linear controls, vectors of the path dimension), scaled like
    /// `costates` (the row multiplier over the row's scale).
    pub path_multipliers: Vec<Vec<f64>>,
    /// Largest continuity defect |Phi_k - s_{k+1}| divided by the state scale.
    pub max_continuity_defect: f64,
    /// Largest violation of a variable bound, path or boundary constraint (scaled units);
    /// includes the path rows at the interior sub-step points with `path_at_substeps`.
    pub max_constraint_violation: f64,
    /// The optimal controls re-integrated with DOPRI5 at rtol = atol = 1e-10, each interval
    /// from its node state (so an unstable system does not amplify round-off over the horizon).
    pub dense: DenseTrajectory,
    /// Largest deviation of each interval's re-integration from the next node state, divided
    /// by the state scale: the transcription's integration error.
    pub dense_deviation: f64,
    /// The interval lengths as fractions of the horizon (N values summing to 1).
    pub grid: Vec<f64>,
    /// The error estimate of each interval (docs/shooting.md "Mesh refinement").
    pub interval_errors: Vec<IntervalError>,
    /// Each phase's control parameterization (one entry for one phase); mesh refinement
    /// may have made piecewise-constant controls piecewise linear.
    pub control_parameterization: Vec<crate::ControlParameterization>,
    /// With mesh refinement, how it ended and every mesh solved (the last is this
    /// solution's); `None` without refinement.
    pub refinement: Option<RefinementOutcome>,
    /// The phases of a multi-phase problem, in time order (empty for one phase).
    pub phases: Vec<PhaseSpan>,
    /// The SQP result (scaled NLP variables, multipliers, history, timings).
    pub sqp: SqpResult,
}

/// Where one phase of a multi-phase solution lies.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseSpan {
    /// The phase's name.
    pub name: String,
    /// Its first and last node (indices into the node series; consecutive phases have
    /// their own boundary nodes, at the same time).
    pub nodes: (usize, usize),
    /// Its start and end time (time units).
    pub times: (f64, f64),
    /// Its first and last dense sample (indices into `dense`).
    pub dense_samples: (usize, usize),
    /// Its interval lengths as fractions of its duration (its intervals' values, summing to
    /// 1; [`Phase::grid`](crate::Phase) accepts them as they are).
    pub grid: Vec<f64>,
}

impl<M: OcpModel> Transcription<'_, M> {
    /// Builds the solution report from the SQP result.
    pub fn solution(&mut self, sqp: SqpResult, samples_per_interval: usize) -> OcpSolution {
        let nodes = self.unpack(&sqp.x);
        let objective = self.objective_value(&sqp.x).unwrap_or(f64::NAN);
        let l = &self.layout;
        let tf = nodes.final_times[l.intervals];
        let physical_multiplier = |r: usize| {
            sqp.constraint_multipliers
                .get(r)
                .copied()
                .unwrap_or(f64::NAN)
                / self.constraint_scale[r]
        };
        let costates = (0..l.intervals)
            .map(|k| l.continuity_rows(k).map(physical_multiplier).collect())
            .collect();
        let parameter_costates = (0..l.intervals)
            .map(|k| {
                l.chain_rows(k)
                    .take(l.np)
                    .map(physical_multiplier)
                    .collect()
            })
            .collect();
        let path_multipliers = if l.npath == 0 {
            Vec::new()
        } else {
            (0..l.path_nodes().len())
                .map(|i| l.path_rows(i).map(physical_multiplier).collect())
                .collect()
        };
        let mut max_defect: f64 = 0.0;
        let mut max_violation: f64 = 0.0;
        let structure = self.structure();
        for (r, c) in sqp.constraint_values.iter().enumerate() {
            let lo = structure.constraint_lower[r];
            let hi = structure.constraint_upper[r];
            let v = (lo - c).max(c - hi).max(0.0);
            if (0..l.intervals).any(|k| l.continuity_rows(k).contains(&r)) {
                max_defect = max_defect.max(v);
            } else {
                max_violation = max_violation.max(v);
            }
        }
        for (j, x) in sqp.x.iter().enumerate() {
            let v = (structure.variable_lower[j] - x)
                .max(x - structure.variable_upper[j])
                .max(0.0);
            max_violation = max_violation.max(v);
        }
        // constraints never evaluated (a failure at the starting point) have no violation
        if sqp.constraint_values.len() != structure.constraint_lower.len()
            || sqp.constraint_values.iter().any(|c| !c.is_finite())
        {
            max_defect = f64::NAN;
            max_violation = f64::NAN;
        }
        let (dense, dense_deviation, interval_errors) =
            self.reintegrate(&nodes, samples_per_interval.max(1));
        let node_times: Vec<f64> = (0..=l.intervals)
            .map(|k| self.reported_time(&nodes, k, self.tau[k]))
            .collect();
        let phases = self.phase_spans(&nodes, &dense, samples_per_interval.max(1));
        OcpSolution {
            status: sqp.status,
            message: sqp.message.clone(),
            objective,
            final_time: tf,
            parameters: nodes.parameters[l.intervals].clone(),
            iterations: sqp.iterations,
            node_times: node_times.clone(),
            states: nodes.states.clone(),
            controls: nodes.controls.clone(),
            costates,
            parameter_costates,
            path_multipliers,
            max_continuity_defect: max_defect,
            max_constraint_violation: max_violation,
            dense,
            dense_deviation,
            grid: if self.phases.is_empty() {
                self.tau.windows(2).map(|w| w[1] - w[0]).collect()
            } else {
                node_times.windows(2).map(|w| (w[1] - w[0]) / tf).collect()
            },
            interval_errors,
            control_parameterization: l.phase_controls.clone(),
            refinement: None,
            phases,
            sqp,
        }
    }

    /// The error estimate of every interval at the node values `nodes` (physical units):
    /// the measures of [`IntervalError`] on 10 samples per interval.
    pub fn interval_errors(&self, nodes: &NodeValues) -> Vec<IntervalError> {
        self.reintegrate(nodes, 10).2
    }

    /// Re-integrates the optimal controls interval by interval from the node states, and
    /// estimates each interval's error ([`IntervalError`]).
    pub(crate) fn reintegrate(
        &self,
        nodes: &NodeValues,
        samples: usize,
    ) -> (DenseTrajectory, f64, Vec<IntervalError>) {
        let l = &self.layout;
        let nx = l.nx;
        let method = accurate_method();
        let mut dense = DenseTrajectory {
            times: Vec::new(),
            states: Vec::new(),
            controls: Vec::new(),
        };
        let mut deviation: f64 = 0.0;
        let mut errors = Vec::with_capacity(l.intervals);
        let sigmas: Vec<f64> = (0..=samples).map(|j| j as f64 / samples as f64).collect();
        for k in 0..l.intervals {
            if l.link[k] {
                // a jump at one time: the next phase's first sample shows it
                errors.push(IntervalError::default());
                continue;
            }
            let (x0, p) = self.interval_point(nodes, k);
            let system = self.interval_system(k);
            let Ok(traj) = sample_trajectory(&system, &method, 0.0, 1.0, &x0, &p, &sigmas) else {
                errors.resize(
                    l.intervals,
                    IntervalError {
                        integration: f64::INFINITY,
                        control: f64::INFINITY,
                        path: f64::INFINITY,
                    },
                );
                return (dense, f64::INFINITY, errors);
            };
            let controls: Vec<Vec<f64>> = sigmas
                .iter()
                .map(|&j| match self.layout.controls(k) {
                    crate::ControlParameterization::PiecewiseConstant => nodes.controls[k].clone(),
                    crate::ControlParameterization::PiecewiseLinear => nodes.controls[k]
                        .iter()
                        .zip(&nodes.controls[k + 1])
                        .map(|(a, b)| a + (b - a) * j)
                        .collect(),
                })
                .collect();
            let skip = usize::from(!l.is_phase_start(k));
            for ((j, s), u) in traj
                .times
                .iter()
                .zip(&traj.states)
                .zip(&controls)
                .skip(skip)
            {
                let tau = self.tau[k] + j * (self.tau[k + 1] - self.tau[k]);
                dense.times.push(self.reported_time(nodes, k, tau));
                dense.states.push(s[..nx].to_vec());
                dense.controls.push(u.clone());
            }
            let x = &traj.states[samples][..nx];
            for ((xi, si), scale) in x.iter().zip(&nodes.states[k + 1]).zip(&self.scaling.state) {
                deviation = deviation.max((xi - si).abs() / scale);
            }
            let end = integrate(&system, &self.interval_method(k), 0.0, 1.0, &x0, &p)
                .map(|o| o.x_end)
                .unwrap_or_else(|_| vec![f64::NAN; x0.len()]);
            errors.push(self.interval_error(nodes, k, &sigmas, &traj.states, &controls, &end));
        }
        (dense, deviation, errors)
    }

    /// The reported time of normalized time `tau` in node k's phase: from node N's copies
    /// of the final time or the phase end times (as the reported parameters), so that the
    /// duplicated boundary nodes of consecutive phases share one time.
    fn reported_time(&self, nodes: &NodeValues, k: usize, tau: f64) -> f64 {
        let n = self.layout.intervals;
        if self.phases.is_empty() {
            return tau * nodes.final_times[n];
        }
        let j = self.layout.node_phase[k];
        let times = &nodes.phase_end_times[n];
        let t0 = if j == 0 { 0.0 } else { times[j - 1] };
        t0 + (times[j] - t0) * tau
    }

    /// The phases' nodes, times and dense samples (empty for one phase).
    fn phase_spans(
        &self,
        nodes: &NodeValues,
        dense: &DenseTrajectory,
        samples: usize,
    ) -> Vec<PhaseSpan> {
        let l = &self.layout;
        let mut spans = Vec::with_capacity(self.phases.len());
        let mut first_sample = 0;
        for (j, phase) in self.phases.iter().enumerate() {
            let first = (0..=l.intervals)
                .find(|&k| l.node_phase[k] == j)
                .unwrap_or(0);
            let last = (0..=l.intervals)
                .rfind(|&k| l.node_phase[k] == j)
                .unwrap_or(0);
            let times = (
                self.reported_time(nodes, first, 0.0),
                self.reported_time(nodes, first, 1.0),
            );
            // every interval adds `samples` samples, the phase's first one more
            let count = (last - first) * samples + 1;
            let last_sample = (first_sample + count - 1).min(dense.times.len().saturating_sub(1));
            spans.push(PhaseSpan {
                name: phase.name.clone(),
                nodes: (first, last),
                times,
                dense_samples: (first_sample, last_sample),
                grid: self.tau[first..=last]
                    .windows(2)
                    .map(|w| w[1] - w[0])
                    .collect(),
            });
            first_sample = last_sample + 1;
        }
        spans
    }
}
