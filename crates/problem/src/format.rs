//! The JSON problem format as serde structs (reference: docs/problem-format.md, schema:
//! docs/problem.schema.json). Unknown keys are rejected everywhere. Omitted bounds mean
//! "unbounded"; units are the user's own and must be consistent.

use std::collections::BTreeMap;
use std::fmt;

use ascent_sqp::{Globalization, HessianMode, InertiaCorrection, InitialMultipliers, SqpOptions};
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize};

/// A whole problem file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemFile {
    /// Optional JSON Schema reference for editors (ignored).
    #[serde(rename = "$schema", default)]
    pub schema: Option<String>,
    /// Short name of the problem (reported in the result).
    #[serde(default)]
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The model: a user model or a built-in one.
    pub model: ModelSpec,
    /// Initial conditions by state name (omitted states are free).
    #[serde(default)]
    pub initial: BTreeMap<String, Condition>,
    /// Final conditions by state name (omitted states are free).
    #[serde(default, rename = "final")]
    pub final_conditions: BTreeMap<String, Condition>,
    /// Final time: a number (fixed) or `{lower, upper, guess}` (free). Required for one
    /// phase; with `phases` optional, bounding the end of the last phase.
    #[serde(default)]
    pub final_time: Option<FinalTimeSpec>,
    /// Unit of the time t and the final time (e.g. "s"; "1" for a dimensionless model;
    /// default "s" for the built-in vehicle, else unstated).
    #[serde(default)]
    pub time_unit: Option<String>,
    /// `{"minimize": expr}` or `{"maximize": expr}`.
    pub objective: ObjectiveSpec,
    /// Path constraints, enforced at every node.
    #[serde(default)]
    pub path_constraints: Vec<ConstraintSpec>,
    /// General boundary constraints in initial(x), final(x), tf.
    #[serde(default)]
    pub boundary_constraints: Vec<ConstraintSpec>,
    /// Transcription options.
    #[serde(default)]
    pub transcription: TranscriptionSpec,
    /// Solver options.
    #[serde(default)]
    pub solver: SolverSpec,
    /// Initial guess.
    #[serde(default)]
    pub guess: GuessSpec,
    /// The phases of a multi-phase problem, in time order (empty: one phase on
    /// `[0, final_time]`). `initial` holds at the start of the first, `final` at the end of
    /// the last; `objective`, `boundary_constraints` and `path_constraints` are the whole
    /// problem's.
    #[serde(default)]
    pub phases: Vec<PhaseSpec>,
}

/// One phase of a multi-phase problem: what differs from the model in it, its duration,
/// its intervals and the link to the next phase.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseSpec {
    /// Name (unique; reported in the log, the result and the plots).
    pub name: String,
    /// The phase's duration (time units): a number (fixed) or `{lower, upper, guess}`.
    pub duration: FinalTimeSpec,
    /// Shooting intervals of the phase (default `transcription.intervals`).
    #[serde(default)]
    pub intervals: Option<usize>,
    /// Interval lengths as fractions of the phase (one per interval, summing to 1; empty:
    /// uniform), e.g. a refined result's `phases[j].grid`.
    #[serde(default)]
    pub grid: Vec<f64>,
    /// Values of `model.constants` in this phase (by name; each must be a model constant).
    #[serde(default)]
    pub constants: BTreeMap<String, ConstantSpec>,
    /// Dynamics of some states in this phase, replacing `model.dynamics` (user models); in
    /// a problem on the built-in vehicle, those of every state the phase has, replacing the
    /// vehicle's equations of motion in this phase (a user-model phase over the vehicle's
    /// states and controls).
    #[serde(default)]
    pub dynamics: BTreeMap<String, String>,
    /// The built-in model this phase runs on (`"generic-hypersonic-vehicle"`), in a problem
    /// whose user model has the vehicle's states and controls.
    #[serde(default)]
    pub builtin: Option<String>,
    /// The vehicle parameters of a phase on the built-in vehicle (a file path relative to the
    /// problem file, or an object; default: `model.parameters`, else the defaults).
    #[serde(default)]
    pub parameters: Option<serde_json::Value>,
    /// The states and controls of the model this phase has (default: all); a state it
    /// does not have keeps its value through the phase, a control it does not have is fixed
    /// (at 0, or the bound nearest 0).
    #[serde(default)]
    pub uses: Option<PhaseUsesSpec>,
    /// Bounds of states in this phase, on top of `model.states`' (by name).
    #[serde(default)]
    pub states: BTreeMap<String, BoundsSpec>,
    /// Bounds of controls in this phase, on top of `model.controls`' (by name).
    #[serde(default)]
    pub controls: BTreeMap<String, BoundsSpec>,
    /// Conditions at the phase's start, by state name.
    #[serde(default)]
    pub initial: BTreeMap<String, Condition>,
    /// Conditions at the phase's end, by state name.
    #[serde(default, rename = "final")]
    pub final_conditions: BTreeMap<String, Condition>,
    /// Path constraints of this phase only (on top of the problem's).
    #[serde(default)]
    pub path_constraints: Vec<ConstraintSpec>,
    /// The link to the next phase (default: every state continuous).
    #[serde(default)]
    pub link: LinkSpec,
    /// The phase's controls and integrator, replacing keys of `transcription` (default: its
    /// values).
    #[serde(default)]
    pub transcription: Option<PhaseTranscriptionSpec>,
}

/// A phase's `uses`: the names of the model's states and controls the phase has (a list
/// left out: all of them).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseUsesSpec {
    /// States the phase has, by name.
    #[serde(default)]
    pub states: Option<Vec<String>>,
    /// Controls the phase has, by name.
    #[serde(default)]
    pub controls: Option<Vec<String>>,
}

/// A phase's `transcription`: the control parameterization and integrator keys it replaces
/// in the problem's.
#[derive(Clone, Copy, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseTranscriptionSpec {
    /// Control parameterization of the phase (default `transcription.controls`).
    #[serde(default)]
    pub controls: Option<ControlsSpec>,
    /// Integrator of the phase's intervals (default `transcription.integrator`).
    #[serde(default)]
    pub integrator: Option<IntegratorSpec>,
    /// RK4 steps per interval (default `transcription.steps`).
    #[serde(default)]
    pub steps: Option<usize>,
    /// Relative tolerance of the adaptive integrators (default `transcription.rtol`).
    #[serde(default)]
    pub rtol: Option<f64>,
    /// Absolute tolerance of the adaptive integrators, state units (default
    /// `transcription.atol`).
    #[serde(default)]
    pub atol: Option<f64>,
}

/// Bounds of one variable in a phase.
#[derive(Clone, Copy, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundsSpec {
    /// Lower bound (omitted: the model's).
    #[serde(default)]
    pub lower: Option<f64>,
    /// Upper bound (omitted: the model's).
    #[serde(default)]
    pub upper: Option<f64>,
}

/// How a phase's end joins the next phase's start: by default every state continuously;
/// `jump` adds an expression in constants and static parameters to some states
/// (`start(next).x = end(this).x + jump`); `free` states start the next phase anywhere.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// Jumps by state name (state units; expressions in constants and static parameters).
    #[serde(default)]
    pub jump: BTreeMap<String, String>,
    /// States not linked (their next-phase start values are free).
    #[serde(default)]
    pub free: Vec<String>,
}

/// The model: either `builtin` (with `parameters`, the vehicle's parameter file) or the
/// user-model keys (with `static_parameters`, constant optimization parameters).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Name of a built-in model, e.g. `generic-hypersonic-vehicle`.
    #[serde(default)]
    pub builtin: Option<String>,
    /// Parameters of the built-in model: a file path (relative to the problem file) or inline.
    #[serde(default)]
    pub parameters: Option<serde_json::Value>,
    /// Named constants.
    #[serde(default)]
    pub constants: BTreeMap<String, ConstantSpec>,
    /// The states, in order.
    #[serde(default)]
    pub states: Vec<VariableSpec>,
    /// The controls, in order.
    #[serde(default)]
    pub controls: Vec<VariableSpec>,
    /// Static parameters, in order: values constant over the whole trajectory, chosen by the
    /// optimizer within their bounds, usable by name in every expression (user models only).
    #[serde(default)]
    pub static_parameters: Vec<StaticParameterSpec>,
    /// Named intermediate expressions, evaluated in order.
    #[serde(default)]
    pub definitions: Vec<DefinitionSpec>,
    /// One expression per state: its time derivative, by state name.
    #[serde(default)]
    pub dynamics: BTreeMap<String, String>,
    /// Interpolated tables, callable by name.
    #[serde(default)]
    pub tables: Vec<TableSpec>,
}

/// A constant: a number, or `{"value": v, "unit": "..."}`.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstantSpec {
    /// Value (in `unit`).
    pub value: f64,
    /// Unit (informative).
    pub unit: String,
}

/// A state or control.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariableSpec {
    /// Name used in expressions.
    pub name: String,
    /// Unit (informative; reported and used in plot labels).
    pub unit: String,
    /// Lower bound at every node (omitted: none).
    #[serde(default)]
    pub lower: Option<f64>,
    /// Upper bound at every node (omitted: none).
    #[serde(default)]
    pub upper: Option<f64>,
    /// Scale (default max(|lower|, |upper|) when both are finite, else 1).
    #[serde(default)]
    pub scale: Option<f64>,
    /// Unit the plots show it in (e.g. "deg" for a "rad" variable; the model, the solver and
    /// the result keep `unit`; conversions: docs/problem-format.md).
    #[serde(default)]
    pub display_unit: Option<String>,
}

/// A static (constant) optimization parameter.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StaticParameterSpec {
    /// Name used in expressions (unique among all names of the model).
    pub name: String,
    /// Unit (informative; reported in the result).
    pub unit: String,
    /// Lower bound, in `unit` (omitted: none).
    #[serde(default)]
    pub lower: Option<f64>,
    /// Upper bound, in `unit` (omitted: none).
    #[serde(default)]
    pub upper: Option<f64>,
    /// Scale, in `unit` (default max(|lower|, |upper|) when both are finite and not both 0,
    /// else 1).
    #[serde(default)]
    pub scale: Option<f64>,
    /// Initial guess, in `unit`, within the bounds (default: the value of a `result` guess
    /// file, else the middle of finite bounds, else 0 clipped into the bounds).
    #[serde(default)]
    pub guess: Option<f64>,
}

/// A named definition.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DefinitionSpec {
    /// Name used in later expressions.
    pub name: String,
    /// The expression (may use t, states, controls, constants, tables, earlier definitions).
    pub expr: String,
    /// Unit (informative).
    #[serde(default)]
    pub unit: String,
}

/// Interpolation method of a table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InterpolationSpec {
    /// 1-D natural cubic spline (C2), the 1-D default.
    Natural,
    /// 1-D monotone cubic, Fritsch-Carlson (C1).
    Monotone,
    /// 1-D piecewise linear (C0).
    Linear,
    /// 2-D tensor-product natural cubic spline (C2), the 2-D default.
    Bicubic,
    /// 2-D bilinear (C0).
    Bilinear,
}

/// Table values: numbers (1-D) or rows of numbers (2-D, `values[i][j] = f(x[i], y[j])`).
#[derive(Clone, Debug, PartialEq)]
pub enum TableValues {
    /// 1-D values, one per `x`.
    One(Vec<f64>),
    /// 2-D rows, one per `x`, each with one value per `y`.
    Two(Vec<Vec<f64>>),
}

/// A 1-D or 2-D table.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableSpec {
    /// Name used as a function in expressions.
    pub name: String,
    /// Breakpoints of the first argument, strictly ascending.
    pub x: Vec<f64>,
    /// Breakpoints of the second argument (2-D tables only), strictly ascending.
    #[serde(default)]
    pub y: Option<Vec<f64>>,
    /// The values.
    pub values: TableValues,
    /// Interpolation (default natural in 1-D, bicubic in 2-D).
    #[serde(default)]
    pub interpolation: Option<InterpolationSpec>,
    /// Unit of the first argument (informative).
    #[serde(default)]
    pub x_unit: String,
    /// Unit of the second argument (informative).
    #[serde(default)]
    pub y_unit: String,
    /// Unit of the values (informative).
    #[serde(default)]
    pub unit: String,
}

/// A boundary condition on one state: a number (fixed), `"free"`, or `{lower, upper}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Condition {
    /// Fixed value.
    Fixed(f64),
    /// No condition.
    Free,
    /// Bounded (either bound may be omitted).
    Range {
        /// Lower bound.
        lower: Option<f64>,
        /// Upper bound.
        upper: Option<f64>,
    },
}

/// The final time: fixed or free.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FinalTimeSpec {
    /// Fixed final time (time units of the model).
    Fixed(f64),
    /// Free final time with bounds and a guess.
    Free {
        /// Lower bound, > 0.
        lower: f64,
        /// Upper bound.
        upper: f64,
        /// Initial guess within the bounds.
        guess: f64,
    },
}

/// The objective.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSpec {
    /// Expression to minimize.
    #[serde(default)]
    pub minimize: Option<String>,
    /// Expression to maximize.
    #[serde(default)]
    pub maximize: Option<String>,
    /// Scale of the objective in the NLP (default 1).
    #[serde(default)]
    pub scale: Option<f64>,
}

/// A path or boundary constraint `lower <= expr <= upper`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstraintSpec {
    /// Name (reported).
    #[serde(default)]
    pub name: String,
    /// The expression.
    pub expr: String,
    /// Lower bound (omitted: none).
    #[serde(default)]
    pub lower: Option<f64>,
    /// Upper bound (omitted: none).
    #[serde(default)]
    pub upper: Option<f64>,
    /// Scale (default 1).
    #[serde(default)]
    pub scale: Option<f64>,
    /// Unit (informative).
    #[serde(default)]
    pub unit: String,
}

/// Control parameterization.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ControlsSpec {
    /// Piecewise constant (default).
    #[default]
    Constant,
    /// Piecewise linear, continuous.
    Linear,
}

/// Integrator on each shooting interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum IntegratorSpec {
    /// Classical RK4 with `steps` equal steps (default).
    #[default]
    Rk4,
    /// Dormand-Prince 5(4), adaptive with `rtol`, `atol`.
    Dopri5,
    /// DOP853, adaptive with `rtol`, `atol`.
    Dop853,
}

/// The `transcription` section.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct TranscriptionSpec {
    /// Number of shooting intervals (default 50).
    pub intervals: usize,
    /// Control parameterization (default constant).
    pub controls: ControlsSpec,
    /// Integrator (default rk4).
    pub integrator: IntegratorSpec,
    /// RK4 steps per interval (default 4).
    pub steps: usize,
    /// Relative tolerance of the adaptive integrators (default 1e-8).
    pub rtol: f64,
    /// Absolute tolerance of the adaptive integrators (default 1e-10).
    pub atol: f64,
    /// Integrate intervals in parallel: true, false, or absent for the automatic choice
    /// pass by pass (results are identical either way).
    pub parallel: Option<bool>,
    /// Also enforce the path constraints at the interior RK4 step ends of every interval
    /// (default false; needs `integrator: rk4`).
    pub path_at_substeps: bool,
    /// Interval lengths as fractions of the horizon, one per interval, summing to 1 (default
    /// empty: the uniform grid).
    pub grid: Vec<f64>,
    /// Mesh refinement to an error tolerance (default none).
    pub refinement: Option<RefinementSpec>,
}

/// The `transcription.refinement` section.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RefinementSpec {
    /// Largest error estimate allowed on any interval (dimensionless: state errors over the
    /// state scales, path violations over the path scales).
    pub tolerance: f64,
    /// Largest number of intervals of a mesh (default 2000).
    #[serde(default = "default_max_intervals")]
    pub max_intervals: usize,
    /// Largest number of meshes solved, the first included (default 10).
    #[serde(default = "default_max_meshes")]
    pub max_meshes: usize,
    /// Whether a phase with piecewise-constant controls may go on with piecewise-linear
    /// controls where that is predicted to cost less (default true).
    #[serde(default = "default_linear_controls")]
    pub linear_controls: bool,
}

fn default_linear_controls() -> bool {
    true
}

fn default_max_intervals() -> usize {
    2000
}

fn default_max_meshes() -> usize {
    10
}

impl Default for TranscriptionSpec {
    fn default() -> Self {
        Self {
            intervals: 50,
            controls: ControlsSpec::Constant,
            integrator: IntegratorSpec::Rk4,
            steps: 4,
            rtol: 1e-8,
            atol: 1e-10,
            parallel: None,
            path_at_substeps: false,
            grid: Vec::new(),
            refinement: None,
        }
    }
}

/// Hessian mode of the SQP.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum HessianSpec {
    /// Exact Lagrangian Hessian, convexified (default).
    Exact,
    /// Dense damped BFGS.
    Bfgs,
    /// Block-diagonal damped BFGS.
    BlockBfgs,
}

/// Step-length rule of the SQP.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum GlobalizationSpec {
    /// Filter line search (Waechter & Biegler), falling back to the merit search (default).
    Filter,
    /// l1 exact-penalty merit line search.
    Merit,
}

/// Multiplier estimates of the first exact Hessian.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum InitialMultipliersSpec {
    /// The identity-Hessian QP's multipliers.
    IdentityQp,
    /// IPOPT's least-squares estimate on the equality rows (default).
    LeastSquares,
}

/// Reach of the Lagrangian Hessian's step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum InertiaCorrectionSpec {
    /// In the local phase, shifts up to 1e-3, positive curvature along the step.
    Limited,
    /// IPOPT's inertia correction at every iteration, shifts up to 1e4 (default).
    Full,
}

/// The `solver` section.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverSpec {
    /// Hessian mode (default exact).
    pub hessian: HessianSpec,
    /// Step-length rule (default filter).
    pub globalization: GlobalizationSpec,
    /// Iteration limit (default 200).
    pub max_iterations: usize,
    /// Tolerance on the constraint violation, stationarity and complementarity (default 1e-8).
    pub tolerance: f64,
    /// Acceptable-level tolerance (default 1e-6).
    pub acceptable_tolerance: f64,
    /// Consecutive acceptable iterates that stop the solve (default 15; 0 disables).
    pub acceptable_iterations: usize,
    /// Non-monotone line search memory: steps are accepted against the largest merit of the
    /// last this many iterates (default 1, monotone).
    pub nonmonotone_memory: usize,
    /// Clarabel's iterative refinement of the KKT solves in each QP (default true; false is
    /// faster on small problems, docs/sqp.md).
    pub qp_iterative_refinement: bool,
    /// Solve each QP first on the active set predicted from the previous QP (one KKT
    /// factorization, accepted only at a KKT point of the whole QP; default true, docs/sqp.md).
    pub qp_active_set_prediction: bool,
    /// After a regularized convexification, try the step's QP with the Lagrangian Hessian
    /// itself on the predicted active set first (accepted with the inertia of a minimizer;
    /// default true, docs/sqp.md).
    pub exact_hessian_on_prediction: bool,
    /// After a QP that went to Clarabel, start the next one's Clarabel solve on a second
    /// thread while its predicted active set is tried (same results bit for bit; default
    /// true, docs/sqp.md).
    pub qp_speculation: bool,
    /// Multiplier estimates of the first exact Hessian (default least-squares, docs/sqp.md).
    pub initial_multipliers: InitialMultipliersSpec,
    /// With least-squares initial multipliers, working-set rounds of the first QP on the rows
    /// active at the guess: 1 (default) the seed as it is, more one change per round
    /// (docs/sqp.md).
    pub seeded_qp_rounds: usize,
    /// Reach of the Lagrangian Hessian's step (default full, docs/sqp.md).
    pub inertia_correction: InertiaCorrectionSpec,
    /// 0 silent, 1 one log line per iteration, 2 details (default 1).
    pub verbosity: u8,
    /// Samples per interval of the dense trajectory in the result (default 10).
    pub dense_samples_per_interval: usize,
}

impl Default for SolverSpec {
    /// The SQP solver's own defaults ([`SqpOptions::default`]), so that a file without a
    /// `solver` section solves exactly as the library does.
    fn default() -> Self {
        let o = SqpOptions::default();
        Self {
            hessian: match o.hessian_mode {
                HessianMode::Exact => HessianSpec::Exact,
                HessianMode::Bfgs => HessianSpec::Bfgs,
                HessianMode::BlockBfgs => HessianSpec::BlockBfgs,
            },
            globalization: match o.globalization {
                Globalization::FilterLineSearch => GlobalizationSpec::Filter,
                Globalization::MeritLineSearch => GlobalizationSpec::Merit,
            },
            max_iterations: o.max_iterations,
            tolerance: o.primal_tolerance,
            acceptable_tolerance: o.acceptable_primal_tolerance,
            acceptable_iterations: o.acceptable_iterations,
            nonmonotone_memory: o.nonmonotone_memory,
            qp_iterative_refinement: o.qp_iterative_refinement,
            qp_active_set_prediction: o.qp_active_set_prediction,
            exact_hessian_on_prediction: o.exact_hessian_on_prediction,
            qp_speculation: o.qp_speculation,
            initial_multipliers: match o.initial_multipliers {
                InitialMultipliers::IdentityQp => InitialMultipliersSpec::IdentityQp,
                InitialMultipliers::LeastSquares => InitialMultipliersSpec::LeastSquares,
            },
            seeded_qp_rounds: o.seeded_qp_rounds,
            inertia_correction: match o.inertia_correction {
                InertiaCorrection::Limited => InertiaCorrectionSpec::Limited,
                InertiaCorrection::Full => InertiaCorrectionSpec::Full,
            },
            verbosity: o.verbosity,
            dense_samples_per_interval: 10,
        }
    }
}

/// How the initial guess is made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum GuessMethod {
    /// States linear in time from `initial` to `final`, constant controls (default).
    #[default]
    Linear,
    /// Forward simulation from `initial` with constant controls.
    Simulate,
    /// The node trajectory of a result file (`file`).
    Result,
}

/// The `guess` section.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GuessSpec {
    /// Method (default linear).
    pub method: GuessMethod,
    /// Initial state values by name (default: the fixed initial condition, else the middle
    /// of a bounded one).
    pub initial: BTreeMap<String, f64>,
    /// Final state values by name (linear guess; default: the fixed final condition, else
    /// the middle of a bounded one, else the initial value).
    #[serde(rename = "final")]
    pub final_values: BTreeMap<String, f64>,
    /// Control values by name (default: the middle of finite bounds, else the finite bound,
    /// else 0).
    pub controls: BTreeMap<String, f64>,
    /// Result file for the `result` method (relative to the problem file).
    pub file: Option<String>,
    /// The `result` method's result given inline instead of `file`: the content of a result
    /// file (at least its `states`, `controls`, `nodes` and `static_parameters`), as
    /// `ascent sweep` and `ascent.bundle` write it so that a problem needs no other file.
    pub result: Option<serde_json::Value>,
}

// ------------------------------------------------------------------ custom deserializers

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeFields {
    #[serde(default)]
    lower: Option<f64>,
    #[serde(default)]
    upper: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FreeTimeFields {
    lower: f64,
    upper: f64,
    guess: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ConstantFields {
    value: f64,
    #[serde(default)]
    unit: String,
}

/// A visitor accepting a number or a map (and, for conditions, the string "free").
struct NumberOrMap<T> {
    expecting: &'static str,
    number: fn(f64) -> T,
    free: Option<T>,
}

macro_rules! number_or_map_impl {
    ($ty:ty, $fields:ty, $from_fields:expr) => {
        impl<'de> Visitor<'de> for NumberOrMap<$ty> {
            type Value = $ty;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(self.expecting)
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<$ty, E> {
                Ok((self.number)(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<$ty, E> {
                Ok((self.number)(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<$ty, E> {
                Ok((self.number)(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<$ty, E> {
                match (&self.free, v) {
                    (Some(free), "free") => Ok(free.clone()),
                    _ => Err(E::invalid_value(de::Unexpected::Str(v), &self)),
                }
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<$ty, A::Error> {
                let fields: $fields =
                    Deserialize::deserialize(de::value::MapAccessDeserializer::new(map))?;
                Ok($from_fields(fields))
            }
        }
    };
}

number_or_map_impl!(Condition, RangeFields, |f: RangeFields| Condition::Range {
    lower: f.lower,
    upper: f.upper
});
number_or_map_impl!(FinalTimeSpec, FreeTimeFields, |f: FreeTimeFields| {
    FinalTimeSpec::Free {
        lower: f.lower,
        upper: f.upper,
        guess: f.guess,
    }
});
number_or_map_impl!(ConstantSpec, ConstantFields, |f: ConstantFields| {
    ConstantSpec {
        value: f.value,
        unit: f.unit,
    }
});

impl<'de> Deserialize<'de> for Condition {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(NumberOrMap {
            expecting:
                "a number (fixed), \"free\", or {\"lower\": number, \"upper\": number} (bounded)",
            number: Condition::Fixed,
            free: Some(Condition::Free),
        })
    }
}

impl<'de> Deserialize<'de> for FinalTimeSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(NumberOrMap {
            expecting: "a number (fixed final time) or {\"lower\": number, \"upper\": number, \"guess\": number} (free final time)",
            number: FinalTimeSpec::Fixed,
            free: None,
        })
    }
}

impl<'de> Deserialize<'de> for ConstantSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(NumberOrMap {
            expecting: "a number or {\"value\": number, \"unit\": string}",
            number: |v| ConstantSpec {
                value: v,
                unit: String::new(),
            },
            free: None,
        })
    }
}

impl<'de> Deserialize<'de> for TableValues {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = serde_json::Value::deserialize(d)?;
        let bad = || {
            de::Error::custom(
                "expected an array of numbers (1-D table) or an array of rows of numbers (2-D table, one row per x)",
            )
        };
        let serde_json::Value::Array(items) = v else {
            return Err(bad());
        };
        if items.iter().all(|i| i.is_number()) {
            return Ok(TableValues::One(
                items.iter().filter_map(|i| i.as_f64()).collect(),
            ));
        }
        let mut rows = Vec::new();
        for (k, item) in items.iter().enumerate() {
            let serde_json::Value::Array(row) = item else {
                return Err(bad());
            };
            if !row.iter().all(|i| i.is_number()) {
                return Err(de::Error::custom(format!(
                    "row {k} has an entry that is not a number"
                )));
            }
            rows.push(row.iter().filter_map(|i| i.as_f64()).collect());
        }
        Ok(TableValues::Two(rows))
    }
}
