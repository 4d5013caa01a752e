//! Initial guesses for the node states, controls, static parameters and final time.

use ascent_ode::integrate;

use crate::model::OcpModel;
use crate::transcription::{NodeValues, Transcription};

/// How to build the starting point of the NLP. Values are physical (model units); they are
/// clipped into the bounds.
///
/// Every variant carries `parameters`, the static-parameter guess (parameter units, one
/// value per parameter, copied to every node). An empty vector asks for the default of each
/// parameter: the midpoint of its bounds when both are finite, else 0 clipped into the
/// bounds (see [`default_parameter_guess`]).
#[derive(Clone, Debug, PartialEq)]
pub enum InitialGuess {
    /// States linear in time from `initial` to `final_state`, constant controls.
    Linear {
        /// State at t = 0.
        initial: Vec<f64>,
        /// State at t = tf.
        final_state: Vec<f64>,
        /// Control at every node.
        control: Vec<f64>,
        /// Static parameters (empty: the default).
        parameters: Vec<f64>,
    },
    /// Forward simulation from `initial` with constant controls: the node states then
    /// satisfy continuity from the start.
    Simulation {
        /// State at t = 0.
        initial: Vec<f64>,
        /// Control at every node.
        control: Vec<f64>,
        /// Static parameters (empty: the default).
        parameters: Vec<f64>,
    },
    /// A trajectory (a previous result, or an energy-state path): samples at ascending
    /// `times` starting at 0, interpolated linearly in normalized time `t / times.last()`.
    /// Its last time is the final-time guess when the final time is free. A multi-phase
    /// trajectory (a multi-phase result) lists where its phases start: with as many phases
    /// as the problem, phase j takes its own samples, in the phase's normalized time, and
    /// its duration (clipped into the phase's bounds) as the duration guess.
    Trajectory {
        /// Sample times (time units), non-decreasing (a phase boundary repeats its time).
        times: Vec<f64>,
        /// State at each sample.
        states: Vec<Vec<f64>>,
        /// Control at each sample.
        controls: Vec<Vec<f64>>,
        /// Static parameters (empty: the default).
        parameters: Vec<f64>,
        /// Index of the first sample of each phase after the first (ascending; empty: one
        /// trajectory).
        phase_starts: Vec<usize>,
    },
}

impl InitialGuess {
    /// The static-parameter guess (empty: the default).
    pub fn parameters(&self) -> &[f64] {
        match self {
            InitialGuess::Linear { parameters, .. }
            | InitialGuess::Simulation { parameters, .. }
            | InitialGuess::Trajectory { parameters, .. } => parameters,
        }
    }
}

/// The default guess of a parameter bounded by `[lower, upper]`: the midpoint when both
/// bounds are finite, else 0 clipped into the bounds.
pub fn default_parameter_guess(lower: f64, upper: f64) -> f64 {
    if lower.is_finite() && upper.is_finite() {
        0.5 * (lower + upper)
    } else {
        0.0_f64.clamp(lower, upper)
    }
}

fn lerp(a: &[f64], b: &[f64], w: f64) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + (y - x) * w).collect()
}

/// Piecewise-linear interpolation of `values` over ascending `grid` at `s` (constant beyond
/// the ends).
pub(crate) fn interpolate(grid: &[f64], values: &[Vec<f64>], s: f64) -> Vec<f64> {
    if s <= grid[0] {
        return values[0].clone();
    }
    let i = grid.partition_point(|&g| g <= s);
    if i >= grid.len() {
        return values[grid.len() - 1].clone();
    }
    let w = (s - grid[i - 1]) / (grid[i] - grid[i - 1]);
    lerp(&values[i - 1], &values[i], w)
}

impl<M: OcpModel> Transcription<'_, M> {
    /// Node values of a guess (physical units, clipped into the bounds).
    pub fn guess_nodes(&self, guess: &InitialGuess) -> Result<NodeValues, String> {
        let n = self.layout.intervals;
        let (nx, nu) = (self.layout.nx, self.layout.nu);
        let mut tf = self.final_time_guess();
        let np = self.layout.np;
        // with phases: the phase end times of the duration guesses, and every node's time
        // as a fraction of the whole
        let phase_end_times: Vec<f64> = self
            .phases
            .iter()
            .scan(0.0, |t, p| {
                *t += p.duration.guess();
                Some(*t)
            })
            .collect();
        let fractions: Vec<f64> = if self.phases.is_empty() {
            self.tau.clone()
        } else {
            (0..=n)
                .map(|k| {
                    let j = self.layout.node_phase[k];
                    let t0 = if j == 0 { 0.0 } else { phase_end_times[j - 1] };
                    (t0 + (phase_end_times[j] - t0) * self.tau[k]) / tf
                })
                .collect()
        };
        let pb = &self.bounds.parameter;
        let parameters: Vec<f64> = if guess.parameters().is_empty() {
            (0..np)
                .map(|i| default_parameter_guess(pb.lower[i], pb.upper[i]))
                .collect()
        } else {
            guess.parameters().to_vec()
        };
        let check = |what: &str, v: &[f64], len: usize| -> Result<(), String> {
            if v.len() != len {
                return Err(format!(
                    "guess.{what} has {} entries, expected {len}",
                    v.len()
                ));
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(format!("guess.{what}[{i}] = {} is not finite", v[i]));
            }
            Ok(())
        };
        check("parameters", &parameters, np)?;
        let parameters: Vec<f64> = parameters
            .iter()
            .enumerate()
            .map(|(i, v)| v.clamp(pb.lower[i], pb.upper[i]))
            .collect();
        let (states, controls): (Vec<Vec<f64>>, Vec<Vec<f64>>) = match guess {
            InitialGuess::Linear {
                initial,
                final_state,
                control,
                ..
            } => {
                check("initial", initial, nx)?;
                check("final_state", final_state, nx)?;
                check("control", control, nu)?;
                (
                    fractions
                        .iter()
                        .map(|&t| lerp(initial, final_state, t))
                        .collect(),
                    vec![control.clone(); n + 1],
                )
            }
            InitialGuess::Simulation {
                initial, control, ..
            } => {
                check("initial", initial, nx)?;
                check("control", control, nu)?;
                let controls = vec![control.clone(); n + 1];
                let mut states = vec![initial.clone()];
                let mut nodes = NodeValues {
                    states: vec![initial.clone(); n + 1],
                    controls: controls.clone(),
                    parameters: vec![parameters.clone(); n + 1],
                    final_times: vec![tf; n + 1],
                    phase_end_times: vec![phase_end_times.clone(); n + 1],
                };
                for k in 0..n {
                    let method = self.interval_method(k);
                    nodes.states[k] = self.clip_state(k, states[k].clone());
                    let (x0, p) = self.interval_point(&nodes, k);
                    let system = self.interval_system(k);
                    let end = if self.layout.link[k] {
                        crate::transcription::link_steps().propagate(&system, 0.0, 1.0, &x0, &p)
                    } else {
                        integrate(&system, &method, 0.0, 1.0, &x0, &p).map(|o| o.x_end)
                    }
                    .map_err(|e| format!("simulating the guess, interval {k}: {e}"))?;
                    states.push(end[..nx].to_vec());
                }
                (states, controls)
            }
            InitialGuess::Trajectory {
                times,
                states,
                controls,
                phase_starts,
                ..
            } => {
                if times.len() < 2 || states.len() != times.len() || controls.len() != times.len() {
                    return Err(format!(
                        "guess trajectory needs at least 2 samples and as many states and controls as times (got {} times, {} states, {} controls)",
                        times.len(),
                        states.len(),
                        controls.len()
                    ));
                }
                let end = times[times.len() - 1];
                // a phase of zero duration may come back from a solve a rounding error
                // shorter than 0 (its duration row holds to the solver's tolerance)
                let slack = 1e-9 * (end - times[0]).abs();
                if times.iter().any(|t| t.is_nan())
                    || times.windows(2).any(|w| w[1] < w[0] - slack)
                    || end.partial_cmp(&times[0]) != Some(std::cmp::Ordering::Greater)
                {
                    return Err("guess.times must be ascending (a repeated time only at a phase boundary) and end after they start".into());
                }
                let mut starts = vec![0];
                starts.extend(phase_starts.iter().copied());
                starts.push(times.len());
                if starts.windows(2).any(|w| w[1] <= w[0]) {
                    return Err("guess: the phases' first samples must be ascending indices into the samples".into());
                }
                for (i, (x, u)) in states.iter().zip(controls).enumerate() {
                    check(&format!("states[{i}]"), x, nx)?;
                    check(&format!("controls[{i}]"), u, nu)?;
                }
                if !self.phases.is_empty() && starts.len() == self.phases.len() + 1 {
                    // phase by phase: each phase's own samples and duration
                    return Ok(
                        self.phased_trajectory_guess(times, states, controls, &starts, parameters)
                    );
                }
                let grid: Vec<f64> = times
                    .iter()
                    .map(|t| (t - times[0]) / (end - times[0]))
                    .collect();
                if self.final_time.is_free() && self.phases.is_empty() {
                    tf = end - times[0];
                }
                (
                    fractions
                        .iter()
                        .map(|&s| interpolate(&grid, states, s))
                        .collect(),
                    fractions
                        .iter()
                        .map(|&s| interpolate(&grid, controls, s))
                        .collect(),
                )
            }
        };
        if let (crate::FinalTime::Free { lower, upper, .. }, true) =
            (self.final_time, self.phases.is_empty())
        {
            tf = tf.clamp(lower, upper);
        }
        Ok(NodeValues {
            states: states
                .into_iter()
                .enumerate()
                .map(|(k, x)| self.clip_state(k, x))
                .collect(),
            controls: controls
                .into_iter()
                .enumerate()
                .map(|(k, u)| {
                    let b = self.node_control_bounds(k);
                    u.iter()
                        .enumerate()
                        .map(|(i, v)| v.clamp(b.lower[i], b.upper[i]))
                        .collect()
                })
                .collect(),
            parameters: vec![parameters; n + 1],
            final_times: vec![tf; n + 1],
            phase_end_times: vec![phase_end_times; n + 1],
        })
    }

    /// The node values of a multi-phase trajectory with one segment per phase (`starts`:
    /// the first sample of each phase, then the number of samples): phase j's nodes
    /// interpolate its own samples in the phase's normalized time, and its duration is the
    /// segment's (clipped into the phase's bounds). `parameters` are checked and clipped.
    fn phased_trajectory_guess(
        &self,
        times: &[f64],
        states: &[Vec<f64>],
        controls: &[Vec<f64>],
        starts: &[usize],
        parameters: Vec<f64>,
    ) -> NodeValues {
        let l = &self.layout;
        let n = l.intervals;
        let mut end_times = Vec::with_capacity(self.phases.len());
        let mut t = 0.0;
        for (j, phase) in self.phases.iter().enumerate() {
            let span = times[starts[j + 1] - 1] - times[starts[j]];
            let d = match phase.duration {
                crate::FinalTime::Fixed(d) => d,
                crate::FinalTime::Free { lower, upper, .. } => span.clamp(lower, upper),
            };
            t += d;
            end_times.push(t);
        }
        let (mut node_states, mut node_controls) = (Vec::new(), Vec::new());
        for k in 0..=n {
            let j = l.node_phase[k];
            let segment = starts[j]..starts[j + 1];
            let (t0, t1) = (times[segment.start], times[segment.end - 1]);
            let m = segment.len();
            let grid: Vec<f64> = (0..m)
                .map(|i| {
                    if t1 > t0 {
                        (times[segment.start + i] - t0) / (t1 - t0)
                    } else {
                        i as f64 / (m.max(2) - 1) as f64
                    }
                })
                .collect();
            let x = interpolate(&grid, &states[segment.clone()], self.tau[k]);
            let u = interpolate(&grid, &controls[segment], self.tau[k]);
            node_states.push(self.clip_state(k, x));
            let b = self.node_control_bounds(k);
            node_controls.push(
                u.iter()
                    .enumerate()
                    .map(|(i, v)| v.clamp(b.lower[i], b.upper[i]))
                    .collect(),
            );
        }
        let tf = t;
        NodeValues {
            states: node_states,
            controls: node_controls,
            parameters: vec![parameters; n + 1],
            final_times: vec![tf; n + 1],
            phase_end_times: vec![end_times; n + 1],
        }
    }

    fn clip_state(&self, k: usize, x: Vec<f64>) -> Vec<f64> {
        let b = self.node_state_bounds(k);
        x.iter()
            .enumerate()
            .map(|(i, v)| v.clamp(b.lower[i], b.upper[i]))
            .collect()
    }
}

/// The default guess method name, for reports.
pub fn describe(guess: &InitialGuess) -> &'static str {
    match guess {
        InitialGuess::Linear { .. } => "linear",
        InitialGuess::Simulation { .. } => "simulation",
        InitialGuess::Trajectory { .. } => "trajectory",
    }
}
