//! Bounds, final time, scaling and transcription options of an optimal control problem.

use ascent_ode::Method;
use std::fmt;

/// Lower and upper bounds of a vector (`f64::INFINITY` magnitudes for none; equal values fix it).
#[derive(Clone, Debug, PartialEq)]
pub struct Bounds {
    /// Lower bounds.
    pub lower: Vec<f64>,
    /// Upper bounds.
    pub upper: Vec<f64>,
}

impl Bounds {
    /// No bounds on `n` components.
    pub fn free(n: usize) -> Self {
        Self {
            lower: vec![f64::NEG_INFINITY; n],
            upper: vec![f64::INFINITY; n],
        }
    }

    /// Every component fixed to `values`.
    pub fn fixed(values: &[f64]) -> Self {
        Self {
            lower: values.to_vec(),
            upper: values.to_vec(),
        }
    }

    /// Bounds from lower and upper slices.
    pub fn new(lower: &[f64], upper: &[f64]) -> Self {
        Self {
            lower: lower.to_vec(),
            upper: upper.to_vec(),
        }
    }

    /// Number of components.
    pub fn len(&self) -> usize {
        self.lower.len()
    }

    /// True for zero components.
    pub fn is_empty(&self) -> bool {
        self.lower.is_empty()
    }

    /// Component-wise intersection with `other`.
    pub fn intersect(&self, other: &Bounds) -> Bounds {
        Bounds {
            lower: self
                .lower
                .iter()
                .zip(&other.lower)
                .map(|(a, b)| a.max(*b))
                .collect(),
            upper: self
                .upper
                .iter()
                .zip(&other.upper)
                .map(|(a, b)| a.min(*b))
                .collect(),
        }
    }

    fn validate(&self, field: &str, n: usize) -> Result<(), ProblemError> {
        if self.lower.len() != n || self.upper.len() != n {
            return Err(ProblemError::new(
                field,
                format!(
                    "has {} lower and {} upper bounds, expected {n}",
                    self.lower.len(),
                    self.upper.len()
                ),
            ));
        }
        for i in 0..n {
            let (lo, hi) = (self.lower[i], self.upper[i]);
            if lo.is_nan() || hi.is_nan() {
                return Err(ProblemError::new(
                    format!("{field}[{i}]"),
                    "is NaN; use +-infinity for no bound",
                ));
            }
            if lo > hi {
                return Err(ProblemError::new(
                    format!("{field}[{i}]"),
                    format!("lower bound {lo} exceeds upper bound {hi}; swap or fix them"),
                ));
            }
        }
        Ok(())
    }
}

/// The final time `tf` (the initial time is 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FinalTime {
    /// Fixed final time (time units).
    Fixed(f64),
    /// Free final time with bounds and an initial guess (time units).
    Free {
        /// Lower bound (> 0).
        lower: f64,
        /// Upper bound.
        upper: f64,
        /// Initial guess, inside the bounds.
        guess: f64,
    },
}

impl FinalTime {
    /// The guess (or the fixed value).
    pub fn guess(&self) -> f64 {
        match *self {
            FinalTime::Fixed(t) => t,
            FinalTime::Free { guess, .. } => guess,
        }
    }

    /// True when the final time is an optimization variable.
    pub fn is_free(&self) -> bool {
        matches!(self, FinalTime::Free { .. })
    }
}

/// All bounds of the problem.
#[derive(Clone, Debug, PartialEq)]
pub struct OcpBounds {
    /// Bounds on x(0) (equal bounds fix the initial state).
    pub initial_state: Bounds,
    /// Bounds on x(tf).
    pub final_state: Bounds,
    /// Bounds on the state at every node.
    pub state: Bounds,
    /// Bounds on the controls.
    pub control: Bounds,
    /// Bounds of the path constraints.
    pub path: Bounds,
    /// Bounds of the boundary constraints.
    pub boundary: Bounds,
    /// Bounds of the static parameters (parameter units; `Bounds::free(0)` without
    /// parameters, equal bounds fix a parameter).
    pub parameter: Bounds,
}

/// One phase of a multi-phase problem ([`OptimalControlProblem::phases`]): its shooting
/// intervals, its duration and the bounds that hold in it, on top of the problem's own
/// [`OcpBounds`] (which hold in every phase). The model tells the phase's functions apart by
/// the phase index ([`OcpModel::phase_dynamics_and_running_cost`](crate::OcpModel)).
#[derive(Clone, Debug, PartialEq)]
pub struct Phase {
    /// Name (messages and results).
    pub name: String,
    /// Number of shooting intervals of the phase.
    pub intervals: usize,
    /// Interval lengths as fractions of the phase's duration (`intervals` positive values
    /// summing to 1; empty for the uniform grid), as [`TranscriptionOptions::grid`] is for
    /// one phase.
    pub grid: Vec<f64>,
    /// The phase's duration (time units): fixed, or free with bounds and a guess.
    pub duration: FinalTime,
    /// Bounds on the state at the phase's first node (intersected with `state`).
    pub start_state: Bounds,
    /// Bounds on the state at the phase's last node.
    pub end_state: Bounds,
    /// Bounds on the state at every node of the phase.
    pub state: Bounds,
    /// Bounds on the controls in the phase.
    pub control: Bounds,
    /// Bounds of the path constraints in the phase (a phase without a given constraint
    /// gives it infinite bounds).
    pub path: Bounds,
    /// The phase's control parameterization (`None`: [`TranscriptionOptions::controls`]).
    pub controls: Option<ControlParameterization>,
    /// The phase's integrator (`None`: [`TranscriptionOptions::integrator`]), e.g. fewer
    /// RK4 steps on a coast, or DOPRI5 where the dynamics are stiffer.
    pub integrator: Option<Method>,
    /// Per state, for the link to the next phase: `true` joins the state continuously (plus
    /// the model's [`link_jump`](crate::OcpModel::link_jump)), `false` leaves the next
    /// phase's start value free (ignored in the last phase).
    pub linked: Vec<bool>,
}

/// How controls vary over a shooting interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControlParameterization {
    /// One constant value per interval (N control vectors).
    PiecewiseConstant,
    /// Continuous, linear on each interval between node values (N + 1 control vectors).
    PiecewiseLinear,
}

impl ControlParameterization {
    /// The problem file's word for it (`transcription.controls`): "constant" or "linear".
    pub fn word(self) -> &'static str {
        match self {
            Self::PiecewiseConstant => "constant",
            Self::PiecewiseLinear => "linear",
        }
    }
}

/// Scales: the NLP works with `x / scale`. Choose them near the typical magnitude of each
/// quantity (for the vehicle: h ~ 1e5 ft, V ~ 1e4 ft/s, gamma ~ 0.1 rad, W ~ 1e5 lb).
#[derive(Clone, Debug, PartialEq)]
pub struct Scaling {
    /// One scale per state (state units); continuity constraints are scaled alike.
    pub state: Vec<f64>,
    /// One scale per control (control units).
    pub control: Vec<f64>,
    /// Scale of the final time (time units).
    pub time: f64,
    /// Scale of the objective (objective units).
    pub objective: f64,
    /// One scale per path constraint.
    pub path: Vec<f64>,
    /// One scale per boundary constraint.
    pub boundary: Vec<f64>,
    /// One scale per static parameter (parameter units; empty without parameters); the
    /// parameter chain rows are scaled alike.
    pub parameter: Vec<f64>,
}

/// Whether a pass over the shooting intervals runs them in parallel. Each interval is
/// integrated on its own and the results are collected in interval order, so every choice
/// gives the same numbers bit for bit; only the wall time differs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntervalParallelism {
    /// Decided pass by pass: interval 0 is integrated first and timed; when the pass's
    /// estimated serial time (that time x N) is below [`PARALLEL_MIN_PASS_SECONDS`], or the
    /// pool has one thread, the other intervals follow serially, else in parallel.
    Auto,
    /// Always on rayon's pool.
    Parallel,
    /// Always serially on the calling thread.
    Serial,
}

/// Estimated serial time of an interval pass (s) below which [`IntervalParallelism::Auto`]
/// stays serial: handing a pass to rayon's second worker and waiting for it costs about
/// 10-30 us on the development machines, so shorter passes gain nothing
/// (docs/shooting.md).
pub const PARALLEL_MIN_PASS_SECONDS: f64 = 100e-6;

/// Options of the transcription.
#[derive(Clone, Debug, PartialEq)]
pub struct TranscriptionOptions {
    /// Number of shooting intervals N (default 50).
    pub intervals: usize,
    /// Control parameterization (default piecewise constant).
    pub controls: ControlParameterization,
    /// Integrator on each interval (default RK4 with 4 steps).
    pub integrator: Method,
    /// Whether the intervals are integrated in parallel on rayon's pool (default
    /// [`IntervalParallelism::Auto`]); the results are identical either way.
    pub parallel: IntervalParallelism,
    /// Also enforce the path constraints at the interior step ends of each interval's
    /// fixed-step integrator (sigma_j = j / steps, j = 1..steps-1), which catches violations
    /// between nodes (default false). Needs a fixed-step integrator (`Method::Rk4`).
    pub path_at_substeps: bool,
    /// Interval lengths as fractions of the horizon (N positive values summing to 1; empty,
    /// the default, for the uniform grid 1/N). Node k sits at normalized time
    /// `tau_k = grid[0] + ... + grid[k-1]`.
    pub grid: Vec<f64>,
}

/// "piecewise-constant" or "piecewise-linear".
fn controls_in_words(controls: ControlParameterization) -> &'static str {
    match controls {
        ControlParameterization::PiecewiseConstant => "piecewise-constant",
        ControlParameterization::PiecewiseLinear => "piecewise-linear",
    }
}

/// "RK4 with 4 steps per interval", "DOPRI5 (rtol 1e-8, atol 1e-10)".
fn integrator_in_words(method: &Method) -> String {
    match method {
        Method::Rk4 { steps } => format!(
            "RK4 with {steps} step{} per interval",
            if *steps == 1 { "" } else { "s" }
        ),
        Method::Dopri5(a) => format!("DOPRI5 (rtol {:e}, atol {:e})", a.rtol, a.atol),
        Method::Dop853(a) => format!("DOP853 (rtol {:e}, atol {:e})", a.rtol, a.atol),
    }
}

impl TranscriptionOptions {
    /// In words, for logs and reports: "50 intervals, piecewise-constant controls, RK4 with
    /// 4 steps per interval" (", non-uniform grid" when `grid` is set).
    pub fn describe(&self) -> String {
        let controls = controls_in_words(self.controls);
        let integrator = integrator_in_words(&self.integrator);
        format!(
            "{} intervals{}, {controls} controls, {integrator}",
            self.intervals,
            if self.grid.is_empty() {
                ""
            } else {
                " (non-uniform grid)"
            }
        )
    }

    /// [`Self::describe`] for a problem with `phases` (with none, the same): "2 phases
    /// (climb: 30 intervals, zoom: 10 intervals), piecewise-constant controls, ...".
    pub fn describe_with_phases(&self, phases: &[Phase]) -> String {
        let text = self.describe();
        if phases.is_empty() {
            return text;
        }
        let list: Vec<String> = phases
            .iter()
            .map(|p| {
                let grid = if p.grid.is_empty() {
                    ""
                } else {
                    " (non-uniform)"
                };
                let mut own = format!("{}: {} intervals{grid}", p.name, p.intervals);
                if let Some(c) = p.controls.filter(|&c| c != self.controls) {
                    own += &format!(", {} controls", controls_in_words(c));
                }
                if let Some(m) = p.integrator.filter(|m| *m != self.integrator) {
                    own += &format!(", {}", integrator_in_words(&m));
                }
                own
            })
            .collect();
        let rest = text.split_once(", ").map_or("", |(_, rest)| rest);
        format!("{} phases ({}), {rest}", phases.len(), list.join(", "))
    }

    /// Normalized node times `tau_0 = 0 < tau_1 < ... < tau_N = 1` of the grid.
    pub fn node_fractions(&self) -> Vec<f64> {
        node_fractions(self.intervals, &self.grid)
    }
}

/// Normalized node times `tau_0 = 0 < ... < tau_n = 1` of `n` intervals with the lengths
/// `grid` (fractions summing to 1; empty: uniform).
pub(crate) fn node_fractions(n: usize, grid: &[f64]) -> Vec<f64> {
    if grid.is_empty() {
        return (0..=n).map(|k| k as f64 / n as f64).collect();
    }
    let mut tau = Vec::with_capacity(n + 1);
    let mut sum = 0.0;
    tau.push(0.0);
    for h in &grid[..n - 1] {
        sum += h;
        tau.push(sum);
    }
    tau.push(1.0);
    tau
}

/// Checks a grid of interval fractions (`field`, e.g. `transcription.grid`) for `n`
/// intervals: empty, or n finite positive values summing to 1 (to 1e-9).
pub(crate) fn validate_grid(
    field: &str,
    grid: &[f64],
    n: usize,
    intervals_field: &str,
) -> Result<(), ProblemError> {
    if grid.is_empty() {
        return Ok(());
    }
    if grid.len() != n {
        return Err(ProblemError::new(
            field,
            format!(
                "has {} interval lengths but {intervals_field} = {n}; give one fraction per \
                 interval or leave the grid empty for a uniform one",
                grid.len()
            ),
        ));
    }
    if let Some(i) = grid.iter().position(|h| !(h.is_finite() && *h > 0.0)) {
        return Err(ProblemError::new(
            format!("{field}[{i}]"),
            format!("= {}; interval fractions must be finite and > 0", grid[i]),
        ));
    }
    let sum: f64 = grid.iter().sum();
    if (sum - 1.0).abs() > 1e-9 {
        return Err(ProblemError::new(
            field,
            format!("sums to {sum}; the interval fractions must sum to 1"),
        ));
    }
    Ok(())
}

impl Default for TranscriptionOptions {
    fn default() -> Self {
        Self {
            intervals: 50,
            controls: ControlParameterization::PiecewiseConstant,
            integrator: Method::Rk4 { steps: 4 },
            parallel: IntervalParallelism::Auto,
            path_at_substeps: false,
            grid: Vec::new(),
        }
    }
}

/// Bad problem data: the field and the fix.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ProblemError {
    /// The offending field, e.g. `bounds.state[2]`.
    pub field: String,
    /// What is wrong and what to do.
    pub message: String,
}

impl ProblemError {
    /// A problem error for `field`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for ProblemError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

impl std::error::Error for ProblemError {}

/// Checks sizes and consistency of bounds, final time, scaling and options against the
/// model's dimensions `(nx, nu, np, npath, nboundary)`.
pub(crate) fn validate(
    (nx, nu, np, npath, nbound): (usize, usize, usize, usize, usize),
    bounds: &OcpBounds,
    final_time: &FinalTime,
    scaling: &Scaling,
    options: &TranscriptionOptions,
    phased: bool,
) -> Result<(), ProblemError> {
    bounds.initial_state.validate("bounds.initial_state", nx)?;
    bounds.final_state.validate("bounds.final_state", nx)?;
    bounds.state.validate("bounds.state", nx)?;
    bounds.control.validate("bounds.control", nu)?;
    bounds.path.validate("bounds.path", npath)?;
    bounds.boundary.validate("bounds.boundary", nbound)?;
    bounds.parameter.validate("bounds.parameter", np)?;
    for (name, b) in [
        (
            "initial_state",
            bounds.initial_state.intersect(&bounds.state),
        ),
        ("final_state", bounds.final_state.intersect(&bounds.state)),
    ] {
        b.validate(&format!("bounds.{name} within bounds.state"), nx)?;
    }
    match *final_time {
        // with phases the final time bounds the end of the last phase (crate::phases)
        _ if phased => {}
        FinalTime::Fixed(t) => {
            if !(t.is_finite() && t > 0.0) {
                return Err(ProblemError::new(
                    "final_time",
                    format!("fixed final time {t} must be finite and > 0"),
                ));
            }
        }
        FinalTime::Free {
            lower,
            upper,
            guess,
        } => {
            if !(lower > 0.0 && lower.is_finite()) {
                return Err(ProblemError::new(
                    "final_time.lower",
                    format!("= {lower}; the final time bound must be finite and > 0"),
                ));
            }
            if upper.is_nan() || upper < lower {
                return Err(ProblemError::new(
                    "final_time.upper",
                    format!("= {upper} is below final_time.lower = {lower}"),
                ));
            }
            if !(guess >= lower && guess <= upper) {
                return Err(ProblemError::new(
                    "final_time.guess",
                    format!("= {guess} lies outside [{lower}, {upper}]"),
                ));
            }
        }
    }
    let positive = |field: &str, v: &[f64], n: usize| -> Result<(), ProblemError> {
        if v.len() != n {
            return Err(ProblemError::new(
                field,
                format!("has {} entries, expected {n}", v.len()),
            ));
        }
        if let Some(i) = v.iter().position(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(ProblemError::new(
                format!("{field}[{i}]"),
                format!("= {}; scales must be finite and > 0", v[i]),
            ));
        }
        Ok(())
    };
    positive("scaling.state", &scaling.state, nx)?;
    positive("scaling.control", &scaling.control, nu)?;
    positive("scaling.time", &[scaling.time], 1)?;
    positive("scaling.objective", &[scaling.objective], 1)?;
    positive("scaling.path", &scaling.path, npath)?;
    positive("scaling.boundary", &scaling.boundary, nbound)?;
    positive("scaling.parameter", &scaling.parameter, np)?;
    if options.intervals == 0 && !phased {
        return Err(ProblemError::new(
            "transcription.intervals",
            "must be at least 1",
        ));
    }
    if !phased {
        validate_grid(
            "transcription.grid",
            &options.grid,
            options.intervals,
            "transcription.intervals",
        )?;
    }
    if options.path_at_substeps && !matches!(options.integrator, Method::Rk4 { .. }) {
        return Err(ProblemError::new(
            "transcription.path_at_substeps",
            "needs a fixed-step integrator (the sub-step points are its step ends); use \
             Method::Rk4 { steps } (problem files: \"integrator\": \"rk4\") or set it to false",
        ));
    }
    Ok(())
}
