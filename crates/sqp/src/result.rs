//! What a solve returns: status, solution, multipliers, history and timings.

use std::fmt;

/// Why the solver stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SqpStatus {
    /// All scaled KKT errors are below their tolerances.
    Converged,
    /// The KKT errors stayed below the acceptable tolerances for
    /// `acceptable_iterations` consecutive iterates (or at the iteration limit).
    AcceptableLevel,
    /// The iteration limit was reached.
    MaxIterations,
    /// No step length down to `min_step` decreased the merit function.
    LineSearchFailed,
    /// The elastic QP at the largest penalty cannot reduce the linearized constraint
    /// violation: `x` is (close to) a point of least violation.
    LocallyInfeasible,
    /// Clarabel failed on the QP subproblem (or the convexification failed).
    QpFailed,
    /// A user function returned an error or a NaN/inf value; `x` is where it happened.
    EvaluationError,
    /// Stopped on request ([`request_interrupt`](crate::request_interrupt)) at the start of
    /// an iteration; `x` is the current iterate.
    Interrupted,
}

impl fmt::Display for SqpStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}

/// Scaled KKT errors at an iterate (see docs/sqp.md for the scaling).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct KktErrors {
    /// Max-norm of the constraint violation (constraint units).
    pub primal_infeasibility: f64,
    /// Scaled max-norm of grad f + J' lambda + nu.
    pub stationarity: f64,
    /// Scaled max of |multiplier| times distance to its bound.
    pub complementarity: f64,
}

impl KktErrors {
    /// Errors that were never evaluated (NaN): a failure at the starting point.
    pub fn not_evaluated() -> Self {
        Self {
            primal_infeasibility: f64::NAN,
            stationarity: f64::NAN,
            complementarity: f64::NAN,
        }
    }

    /// The largest of the three errors.
    pub fn max(&self) -> f64 {
        self.primal_infeasibility
            .max(self.stationarity)
            .max(self.complementarity)
    }
}

/// One row of the iteration history (the log prints the same values). The step
/// columns describe the step that produced this iterate (zero for iteration 0).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct IterationRecord {
    /// Iteration number (0 = starting point).
    pub iteration: usize,
    /// Objective f(x).
    pub objective: f64,
    /// Max-norm constraint violation (constraint units).
    pub constraint_violation: f64,
    /// Scaled stationarity error.
    pub stationarity: f64,
    /// Scaled complementarity error.
    pub complementarity: f64,
    /// Step length alpha of the step into this iterate.
    pub step_length: f64,
    /// l1 merit penalty used for that step.
    pub penalty: f64,
    /// Clarabel iterations spent on that step (all QPs, including SOC and elastic).
    pub qp_iterations: u32,
    /// Regularization reported by the convexification for that step's QP.
    pub regularization: f64,
    /// The step used a second-order correction.
    pub second_order_correction: bool,
    /// The step came from the elastic QP.
    pub elastic: bool,
    /// The step's QP was solved on the active set predicted from the previous QP (one KKT
    /// factorization instead of Clarabel's iterations).
    pub predicted_active_set: bool,
    /// The step's QP had the Lagrangian Hessian itself, not the convexified one (solved on
    /// the predicted active set with the inertia of a minimizer; log flag `x`).
    pub lagrangian_hessian: bool,
    /// A Clarabel solve of that step was started on the second thread while the predicted
    /// active set was tried, and its answer used (`qp_speculation`; log flag `c`).
    pub speculative_qp: bool,
}

/// Wall-clock time split in seconds.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SqpTimings {
    /// Objective and constraint evaluations outside the line search.
    pub function_evaluations: f64,
    /// Gradient and Jacobian evaluations.
    pub derivatives: f64,
    /// Exact Hessian evaluation plus convexification, or the BFGS update.
    pub hessian: f64,
    /// Assembling QP data and passing it to Clarabel (set-up or data update).
    pub qp_setup: f64,
    /// Clarabel solves (including second-order-correction and elastic QPs).
    pub qp_solve: f64,
    /// The line search, including its objective and constraint evaluations.
    pub line_search: f64,
    /// The whole solve.
    pub total: f64,
}

/// Evaluation counts of the user's functions.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EvaluationCounts {
    /// Objective evaluations.
    pub objective: usize,
    /// Gradient evaluations.
    pub gradient: usize,
    /// Constraint evaluations.
    pub constraints: usize,
    /// Jacobian evaluations.
    pub jacobian: usize,
    /// Lagrangian Hessian evaluations.
    pub hessian: usize,
}

/// The result of a solve. It always holds the last iterate, whatever the status.
#[derive(Debug, Clone, PartialEq)]
pub struct SqpResult {
    /// Why the solver stopped.
    pub status: SqpStatus,
    /// A sentence saying why, e.g. which function returned NaN.
    pub message: String,
    /// Final iterate (for EvaluationError: the point where the evaluation failed).
    pub x: Vec<f64>,
    /// Objective at `x` (NaN if it could not be evaluated).
    pub objective: f64,
    /// Constraint values c(x).
    pub constraint_values: Vec<f64>,
    /// Constraint multipliers lambda: grad f + J' lambda + nu = 0; lambda_i > 0 when
    /// the upper bound c_U is active, < 0 when c_L is active.
    pub constraint_multipliers: Vec<f64>,
    /// Bound multipliers nu: > 0 at an active upper bound, < 0 at an active lower bound.
    pub bound_multipliers: Vec<f64>,
    /// Number of SQP iterations (QPs whose step was taken).
    pub iterations: usize,
    /// KKT errors at the final iterate.
    pub kkt: KktErrors,
    /// One record per iterate, starting with the initial point.
    pub history: Vec<IterationRecord>,
    /// Time split.
    pub timings: SqpTimings,
    /// Evaluation counts.
    pub evaluations: EvaluationCounts,
}
