//! The nonlinear program: its fixed structure ([`NlpStructure`]) and the user's
//! evaluation routines ([`Nlp`]).

use std::fmt;
use std::ops::Range;

/// A bound whose magnitude is at least this is treated as infinite (no bound), as in IPOPT.
pub const INFINITE_BOUND: f64 = 1e20;

/// An error reported by one of the user's evaluation routines (for example a model
/// evaluated outside its domain). The solver stops with
/// [`SqpStatus::EvaluationError`](crate::SqpStatus::EvaluationError) unless the error
/// happened at a line-search trial point, where it shortens the step instead.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EvalError {
    /// What went wrong, in the user's words.
    pub message: String,
}

impl EvalError {
    /// An evaluation error with the given message.
    pub fn new(message: impl Into<String>) -> Self {
        EvalError {
            message: message.into(),
        }
    }
}

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for EvalError {}

/// The user's functions of the NLP
///
/// ```text
/// minimize f(x)  subject to  c_L <= c(x) <= c_U,  x_L <= x <= x_U
/// ```
///
/// with `x` of length `n` and `c` of length `m` as declared in [`NlpStructure`].
/// Units are the user's; the solver is unit-agnostic.
pub trait Nlp {
    /// Objective value f(x).
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError>;

    /// Objective gradient: writes df/dx_j into `gradient[j]` (length n).
    fn gradient(&mut self, x: &[f64], gradient: &mut [f64]) -> Result<(), EvalError>;

    /// Constraint values: writes c_i(x) into `constraints[i]` (length m).
    fn constraints(&mut self, x: &[f64], constraints: &mut [f64]) -> Result<(), EvalError>;

    /// Constraint Jacobian values in the order of
    /// [`NlpStructure::jacobian_pattern`]: `values[k]` = dc_row/dx_col for the k-th
    /// pattern entry (row, col). Duplicate entries are summed.
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError>;

    /// A hint before the gradient and Jacobian at a new point: whether the solver expects
    /// to ask for the Lagrangian Hessian there too (`false` when the point is likely to
    /// end the solve). An NLP that computes second derivatives together with the Jacobian
    /// can then skip them; the Hessian must still be correct if asked for. The default
    /// ignores the hint.
    fn hessian_expected(&mut self, expected: bool) {
        let _ = expected;
    }

    /// Values of the Hessian of the Lagrangian
    /// `objective_factor * f(x) + sum_i multipliers[i] * c_i(x)` in the order of
    /// [`NlpStructure::hessian_pattern`] (upper triangle, row <= col). Needed only
    /// for [`HessianMode::Exact`](crate::HessianMode::Exact); the default returns an error.
    fn lagrangian_hessian_values(
        &mut self,
        x: &[f64],
        objective_factor: f64,
        multipliers: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        let _ = (x, objective_factor, multipliers, values);
        Err(EvalError::new(
            "lagrangian_hessian_values is not implemented for this problem; \
             use HessianMode::Bfgs or HessianMode::BlockBfgs",
        ))
    }
}

/// The fixed structure of an NLP: sizes, bounds and sparsity patterns. Bounds are
/// in the user's units; a bound with magnitude >= [`INFINITE_BOUND`] (or an infinite
/// value) means "no bound".
#[derive(Debug, Clone, PartialEq)]
pub struct NlpStructure {
    /// Number of variables n.
    pub variables: usize,
    /// Lower bounds x_L (length n).
    pub variable_lower: Vec<f64>,
    /// Upper bounds x_U (length n).
    pub variable_upper: Vec<f64>,
    /// Lower bounds c_L of the constraints (length m). `c_L[i] == c_U[i]` makes
    /// constraint i an equality.
    pub constraint_lower: Vec<f64>,
    /// Upper bounds c_U of the constraints (length m).
    pub constraint_upper: Vec<f64>,
    /// Jacobian sparsity pattern as (row, col) = (constraint, variable) triplets.
    pub jacobian_pattern: Vec<(usize, usize)>,
    /// Lagrangian Hessian sparsity pattern as (row, col) triplets with row <= col
    /// (upper triangle). May be empty when no exact Hessian is used.
    pub hessian_pattern: Vec<(usize, usize)>,
    /// Optional variable blocks: contiguous, non-overlapping ranges in increasing
    /// order that together cover 0..n (for example one per shooting node). Used by
    /// [`BlockEigenClipping`](crate::BlockEigenClipping) and
    /// [`HessianMode::BlockBfgs`](crate::HessianMode::BlockBfgs). Empty means one block.
    pub variable_blocks: Vec<Range<usize>>,
    /// Constraints the elastic QP keeps hard (no slack): rows linear in x whose bounds the
    /// variable bounds can always meet (for example bounds on differences of variables).
    /// The plain and the elastic QP then satisfy them exactly, and so does every line-search
    /// trial point once the iterate does. Empty: every row may be relaxed.
    pub hard_rows: Vec<usize>,
}

impl NlpStructure {
    /// A structure with `variables` unbounded variables and no constraints.
    pub fn unconstrained(variables: usize) -> Self {
        NlpStructure {
            variables,
            variable_lower: vec![f64::NEG_INFINITY; variables],
            variable_upper: vec![f64::INFINITY; variables],
            constraint_lower: Vec::new(),
            constraint_upper: Vec::new(),
            jacobian_pattern: Vec::new(),
            hessian_pattern: Vec::new(),
            variable_blocks: Vec::new(),
            hard_rows: Vec::new(),
        }
    }

    /// Number of constraints m.
    pub fn constraints(&self) -> usize {
        self.constraint_lower.len()
    }

    /// The variable blocks, or the single block 0..n when none were given.
    pub fn blocks(&self) -> Vec<Range<usize>> {
        if self.variable_blocks.is_empty() {
            std::iter::once(0..self.variables).collect()
        } else {
            self.variable_blocks.clone()
        }
    }

    /// Checks sizes, bounds and patterns; the error names the field and the fix.
    pub fn validate(&self) -> Result<(), InputError> {
        let n = self.variables;
        let m = self.constraint_lower.len();
        if self.variable_lower.len() != n {
            return Err(InputError::new(
                "variable_lower",
                format!("has length {} but variables = {n}; give one lower bound per variable (use f64::NEG_INFINITY for none)", self.variable_lower.len()),
            ));
        }
        if self.variable_upper.len() != n {
            return Err(InputError::new(
                "variable_upper",
                format!("has length {} but variables = {n}; give one upper bound per variable (use f64::INFINITY for none)", self.variable_upper.len()),
            ));
        }
        if self.constraint_upper.len() != m {
            return Err(InputError::new(
                "constraint_upper",
                format!(
                    "has length {} but constraint_lower has length {m}; give both bounds for every constraint",
                    self.constraint_upper.len()
                ),
            ));
        }
        check_bounds("variable", &self.variable_lower, &self.variable_upper)?;
        check_bounds("constraint", &self.constraint_lower, &self.constraint_upper)?;
        for (k, &(r, c)) in self.jacobian_pattern.iter().enumerate() {
            if r >= m || c >= n {
                return Err(InputError::new(
                    format!("jacobian_pattern[{k}]"),
                    format!("entry (row {r}, col {c}) is outside the {m} x {n} Jacobian; rows are constraints, columns variables"),
                ));
            }
        }
        for (k, &(r, c)) in self.hessian_pattern.iter().enumerate() {
            if r >= n || c >= n {
                return Err(InputError::new(
                    format!("hessian_pattern[{k}]"),
                    format!("entry (row {r}, col {c}) is outside the {n} x {n} Hessian"),
                ));
            }
            if r > c {
                return Err(InputError::new(
                    format!("hessian_pattern[{k}]"),
                    format!("entry (row {r}, col {c}) is in the lower triangle; give the upper-triangle entry (row {c}, col {r})"),
                ));
            }
        }
        if let Some((k, r)) = (self.hard_rows.iter().enumerate()).find(|(_, &r)| r >= m) {
            return Err(InputError::new(
                format!("hard_rows[{k}]"),
                format!("is row {r} but there are {m} constraints; list constraint indices"),
            ));
        }
        if !self.variable_blocks.is_empty() {
            let mut next = 0;
            for (k, b) in self.variable_blocks.iter().enumerate() {
                if b.start != next || b.end <= b.start {
                    return Err(InputError::new(
                        format!("variable_blocks[{k}]"),
                        format!("is {}..{} but must start at {next} and be non-empty; blocks are contiguous, in order, and cover 0..{n}", b.start, b.end),
                    ));
                }
                next = b.end;
            }
            if next != n {
                return Err(InputError::new(
                    "variable_blocks",
                    format!("cover 0..{next} but there are {n} variables; the blocks must cover every variable"),
                ));
            }
        }
        Ok(())
    }
}

fn check_bounds(kind: &str, lower: &[f64], upper: &[f64]) -> Result<(), InputError> {
    for (i, (&l, &u)) in lower.iter().zip(upper).enumerate() {
        if l.is_nan() {
            return Err(InputError::new(
                format!("{kind}_lower[{i}]"),
                "is NaN; use f64::NEG_INFINITY for no bound",
            ));
        }
        if u.is_nan() {
            return Err(InputError::new(
                format!("{kind}_upper[{i}]"),
                "is NaN; use f64::INFINITY for no bound",
            ));
        }
        if l > u {
            return Err(InputError::new(
                format!("{kind}_lower[{i}]"),
                format!("= {l} exceeds {kind}_upper[{i}] = {u}; the bounds are inconsistent, swap or fix them"),
            ));
        }
        if l >= INFINITE_BOUND || u <= -INFINITE_BOUND {
            return Err(InputError::new(
                format!("{kind}_lower[{i}]"),
                format!("bounds [{l}, {u}] admit no finite value; use finite bounds"),
            ));
        }
    }
    Ok(())
}

/// Bad input to the solver: which field, what is wrong and how to fix it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputError {
    /// The offending field, e.g. `variable_lower[3]` or `options.max_iterations`.
    pub field: String,
    /// What is wrong and the fix.
    pub message: String,
}

impl InputError {
    /// An input error for `field`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        InputError {
            field: field.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "invalid {}: {}", self.field, self.message)
    }
}

impl std::error::Error for InputError {}

/// True when `bound` is a finite bound (magnitude below [`INFINITE_BOUND`]).
pub(crate) fn is_finite_bound(bound: f64) -> bool {
    bound.abs() < INFINITE_BOUND
}
