//! The error estimate of each shooting interval at a solution (docs/shooting.md "Mesh
//! refinement").
//!
//! Three measures, each dimensionless (state errors over the state scales, the running cost's
//! quadrature over the objective scale, path violations over the path scales) and each a
//! maximum over the interval:
//! - `integration`: the transcription's integrator against DOPRI5 at rtol = atol = 1e-10,
//!   both from the node state s_k with the solution's controls: |Phi_k - x(t_{k+1})|.
//! - `control`: the effect on the states of the control's variation that the
//!   parameterization cannot follow. The interval is re-integrated (DOPRI5, 1e-10) with a
//!   control one order higher, reconstructed from the neighbours, and compared with the
//!   solution's control at every sample: a piecewise-constant q_k becomes the line through
//!   the piecewise-linear interpolant of the interval midpoints; a piecewise-linear control
//!   gets the midpoint value of the quadratic through three neighbouring nodes. Where the
//!   optimal control is smooth this is O(h^2) (constant) or O(h^3) (linear); at a switch the
//!   neighbours differ by the jump and the estimate is O(h).
//! - `path`: the largest violation of the path constraints and the state bounds at the
//!   samples between the nodes of the accurate re-integration.
//!
//! With phases, the reconstruction uses the neighbours in the interval's own phase only (a
//! phase boundary is a switch the grid already resolves), and a link between phases has no
//! error.

use ascent_ode::{sample_trajectory, AdaptiveOptions, Method};

use crate::model::OcpModel;
use crate::problem::ControlParameterization;
use crate::shooting_interval::{ShootingInterval, MAX_CONTROLS};
use crate::transcription::{NodeValues, Transcription};

/// The error estimate of one shooting interval (dimensionless, see the module docs). The
/// state measures include the running cost's quadrature (the interval's share of the
/// integral term) over the objective scale.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IntervalError {
    /// Transcription integrator against the accurate re-integration at the interval's end,
    /// over the state scales.
    pub integration: f64,
    /// State effect of the control variation the parameterization misses, over the state
    /// scales.
    pub control: f64,
    /// Largest violation of a path constraint (over its scale) or a state bound (over the
    /// state scale) at the samples between the nodes.
    pub path: f64,
}

impl IntervalError {
    /// The largest of the three measures (infinite if one is NaN).
    pub fn max(&self) -> f64 {
        let m = self.integration.max(self.control).max(self.path);
        if self.integration.is_nan() || self.control.is_nan() || self.path.is_nan() {
            f64::INFINITY
        } else {
            m
        }
    }
}

/// The accurate integrator of the estimates and of the dense trajectory.
pub(crate) fn accurate_method() -> Method {
    Method::Dopri5(AdaptiveOptions {
        rtol: 1e-10,
        atol: 1e-10,
        ..Default::default()
    })
}

/// Lagrange interpolation of the parabola through three points, at `t`.
fn quadratic(ts: [f64; 3], ys: [f64; 3], t: f64) -> f64 {
    let mut v = 0.0;
    for i in 0..3 {
        let mut w = 1.0;
        for j in 0..3 {
            if j != i {
                w *= (t - ts[j]) / (ts[i] - ts[j]);
            }
        }
        v += w * ys[i];
    }
    v
}

impl<M: OcpModel> Transcription<'_, M> {
    /// The shooting intervals of interval k's phase (all intervals for one phase).
    pub(crate) fn phase_intervals(&self, k: usize) -> std::ops::Range<usize> {
        let l = &self.layout;
        match l.phase_nodes.get(l.node_phase[k]) {
            Some(&(first, last)) => first..last,
            None => 0..l.intervals,
        }
    }

    /// Value at normalized time `tau` of the piecewise-linear interpolant of the
    /// piecewise-constant controls of interval k's phase through the interval midpoints
    /// (extrapolated linearly beyond the first and last midpoints, clipped into the control
    /// bounds).
    pub(crate) fn midpoint_interpolant(&self, nodes: &NodeValues, k: usize, tau: f64) -> Vec<f64> {
        let range = self.phase_intervals(k);
        let bounds = self.node_control_bounds(k);
        let clamp = |i: usize, v: f64| v.clamp(bounds.lower[i], bounds.upper[i]);
        let nu = self.layout.nu;
        if range.len() == 1 {
            return nodes.controls[range.start].clone();
        }
        let mid = |k: usize| 0.5 * (self.tau[k] + self.tau[k + 1]);
        // the pair of midpoints that brackets tau (or the nearest pair)
        let mut a = range.start;
        while a + 2 < range.end && mid(a + 1) < tau {
            a += 1;
        }
        let (ta, tb) = (mid(a), mid(a + 1));
        let w = (tau - ta) / (tb - ta);
        (0..nu)
            .map(|i| {
                let (ya, yb) = (nodes.controls[a][i], nodes.controls[a + 1][i]);
                clamp(i, ya + (yb - ya) * w)
            })
            .collect()
    }

    /// `nodes` with the controls of every piecewise-constant phase replaced by the node
    /// values of a piecewise-linear control: [`Self::midpoint_interpolant`] at each node.
    pub(crate) fn linear_control_nodes(&self, nodes: &NodeValues) -> NodeValues {
        let l = &self.layout;
        let mut out = nodes.clone();
        for k in 0..=l.intervals {
            if l.controls(k) != ControlParameterization::PiecewiseConstant {
                continue;
            }
            // an interval of node k's phase: its own, or the one before its phase's last node
            let own = k.min(l.intervals - 1);
            let interval = if self.phase_intervals(own).contains(&k) {
                k
            } else {
                k - 1
            };
            out.controls[k] = self.midpoint_interpolant(nodes, interval, self.tau[k]);
        }
        out
    }

    /// Midpoint value of interval k of the quadratic through three neighbouring nodes (of
    /// its phase) of a piecewise-linear control (the mean of both choices where both exist),
    /// clipped.
    fn quadratic_midpoint(&self, nodes: &NodeValues, k: usize) -> Vec<f64> {
        let range = self.phase_intervals(k);
        let bounds = self.node_control_bounds(k);
        let nu = self.layout.nu;
        let tm = 0.5 * (self.tau[k] + self.tau[k + 1]);
        let mut starts = Vec::new();
        if k > range.start {
            starts.push(k - 1);
        }
        if k + 2 <= range.end {
            starts.push(k);
        }
        (0..nu)
            .map(|i| {
                if starts.is_empty() {
                    return 0.5 * (nodes.controls[k][i] + nodes.controls[k + 1][i]);
                }
                let sum: f64 = starts
                    .iter()
                    .map(|&s| {
                        let ts = [self.tau[s], self.tau[s + 1], self.tau[s + 2]];
                        let ys = [
                            nodes.controls[s][i],
                            nodes.controls[s + 1][i],
                            nodes.controls[s + 2][i],
                        ];
                        quadratic(ts, ys, tm)
                    })
                    .sum();
                (sum / starts.len() as f64).clamp(bounds.lower[i], bounds.upper[i])
            })
            .collect()
    }

    /// States of interval k at `sigmas` (fractions of the interval, ascending, ending at 1)
    /// with the higher-order control reconstruction; `None` if an integration fails.
    fn reconstructed_states(
        &self,
        nodes: &NodeValues,
        k: usize,
        sigmas: &[f64],
    ) -> Option<Vec<Vec<f64>>> {
        let (x0, _) = self.interval_point(nodes, k);
        let phased = self.layout.phases > 0;
        // the ODE parameters' times: the final time, or the phase's start and end times
        let times: Vec<f64> = if phased {
            let (t0, t1) = self.phase_span_values(nodes, k);
            vec![t0, t1]
        } else {
            vec![nodes.final_times[k]]
        };
        let params = &nodes.parameters[k];
        let method = accurate_method();
        let (tau_k, dtau) = (self.tau[k], self.tau[k + 1] - self.tau[k]);
        // (start, end) of each linear piece, as fractions of the interval, and its end values
        let pieces: Vec<(f64, f64, Vec<f64>, Vec<f64>)> = match self.layout.controls(k) {
            ControlParameterization::PiecewiseConstant => vec![(
                0.0,
                1.0,
                self.midpoint_interpolant(nodes, k, self.tau[k]),
                self.midpoint_interpolant(nodes, k, self.tau[k + 1]),
            )],
            ControlParameterization::PiecewiseLinear => {
                let um = self.quadratic_midpoint(nodes, k);
                vec![
                    (0.0, 0.5, nodes.controls[k].clone(), um.clone()),
                    (0.5, 1.0, um, nodes.controls[k + 1].clone()),
                ]
            }
        };
        let mut x = x0;
        let mut out = Vec::with_capacity(sigmas.len());
        for (s0, s1, ua, ub) in pieces {
            let system = ShootingInterval {
                model: self.model,
                tau_start: tau_k + s0 * dtau,
                tau_length: (s1 - s0) * dtau,
                piecewise_linear: true,
                final_time_fixed: true,
                phase: self.layout.node_phase[k],
                phased,
                link: false,
            };
            let mut p = Vec::with_capacity(2 * ua.len() + params.len() + 2);
            p.extend_from_slice(&ua);
            p.extend_from_slice(&ub);
            p.extend_from_slice(params);
            p.extend_from_slice(&times);
            let mut local: Vec<f64> = sigmas
                .iter()
                .filter(|&&s| s > s0 && s <= s1)
                .map(|s| (s - s0) / (s1 - s0))
                .collect();
            let count = local.len();
            if local.last() != Some(&1.0) {
                local.push(1.0);
            }
            let traj = sample_trajectory(&system, &method, 0.0, 1.0, &x, &p, &local).ok()?;
            out.extend(traj.states[..count].iter().cloned());
            x = traj.states[traj.states.len() - 1].clone();
        }
        Some(out)
    }

    /// The error estimate of interval k. `sigmas` are the sample fractions (ascending, from 0
    /// to 1) and `states`/`controls` the accurate re-integration with the solution's controls
    /// at them; `end` is the transcription's own end state Phi_k.
    pub(crate) fn interval_error(
        &self,
        nodes: &NodeValues,
        k: usize,
        sigmas: &[f64],
        states: &[Vec<f64>],
        controls: &[Vec<f64>],
        end: &[f64],
    ) -> IntervalError {
        let l = &self.layout;
        let nx = l.nx;
        let scale = &self.scaling.state;
        // the states, then the running cost's quadrature over the objective scale
        let mut augmented_scale = scale.clone();
        augmented_scale.push(self.scaling.objective);
        let scaled_distance = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .zip(&augmented_scale)
                .map(|((x, y), s)| (x - y).abs() / s)
                .fold(0.0, f64::max)
        };
        let last = states.len() - 1;
        let integration = scaled_distance(&states[last], end);
        let interior: Vec<f64> = sigmas[1..].to_vec();
        let reconstructed = self.reconstructed_states(nodes, k, &interior);
        let control = match reconstructed {
            Some(rec) => rec
                .iter()
                .zip(&states[1..])
                .map(|(r, s)| scaled_distance(r, s))
                .fold(0.0, f64::max),
            None => f64::INFINITY,
        };
        let mut path: f64 = 0.0;
        let npath = l.npath;
        let (tau_k, dtau) = (self.tau[k], self.tau[k + 1] - self.tau[k]);
        let mut c = vec![0.0; npath];
        let phase = self.phases.get(l.node_phase[k]);
        let sb = &match phase {
            Some(phase) => self.bounds.state.intersect(&phase.state),
            None => self.bounds.state.clone(),
        };
        let path_bounds = match phase {
            Some(phase) => self.bounds.path.intersect(&phase.path),
            None => self.bounds.path.clone(),
        };
        for j in 1..last {
            let x = &states[j][..nx];
            for i in 0..nx {
                let v = (sb.lower[i] - x[i]).max(x[i] - sb.upper[i]).max(0.0);
                path = path.max(v / scale[i]);
            }
            if npath > 0 {
                let mut u = [0.0; MAX_CONTROLS];
                u[..l.nu].copy_from_slice(&controls[j]);
                let t = self.time_at(nodes, k, tau_k + sigmas[j] * dtau);
                let params = &nodes.parameters[k];
                if l.phases > 0 {
                    let j = l.node_phase[k];
                    self.model
                        .phase_path_constraints(j, t, x, &u[..l.nu], params, &mut c);
                } else {
                    self.model
                        .path_constraints(t, x, &u[..l.nu], params, &mut c);
                }
                for (r, value) in c.iter().enumerate() {
                    let (lo, hi) = (path_bounds.lower[r], path_bounds.upper[r]);
                    let v = if value.is_nan() {
                        f64::INFINITY
                    } else {
                        (lo - value).max(value - hi).max(0.0)
                    };
                    path = path.max(v / self.scaling.path[r]);
                }
            }
        }
        IntervalError {
            integration,
            control,
            path,
        }
    }
}
