//! Exit codes of the `ascent` binary (documented in docs/cli.md).

use ascent_sqp::SqpStatus;

/// The solve converged / the file is valid.
pub const SUCCESS: u8 = 0;
/// An output (result file, plots) could not be written.
pub const OUTPUT_ERROR: u8 = 1;
/// Bad input: the problem file is invalid (one error message on stderr).
pub const BAD_INPUT: u8 = 2;

/// A model, constraint or objective value is not finite (a solve at the starting point,
/// `check` at the guess).
pub const EVALUATION_ERROR: u8 = 8;

/// Mesh refinement stopped at its limits (max_meshes, max_intervals) before every interval
/// met its tolerance; the last mesh converged and its result was written.
pub const REFINEMENT_INCOMPLETE: u8 = 11;

/// A sweep finished with some cases not converged (each has its result and summary row).
pub const SOME_CASES_FAILED: u8 = 12;

/// The solve was interrupted (SIGINT or SIGTERM); its result was written.
pub const INTERRUPTED: u8 = 10;

/// The exit code of a solver status: 0 only for `Converged`.
pub fn of_status(status: SqpStatus) -> u8 {
    match status {
        SqpStatus::Converged => SUCCESS,
        SqpStatus::AcceptableLevel => 3,
        SqpStatus::MaxIterations => 4,
        SqpStatus::LineSearchFailed => 5,
        SqpStatus::LocallyInfeasible => 6,
        SqpStatus::QpFailed => 7,
        SqpStatus::EvaluationError => EVALUATION_ERROR,
        SqpStatus::Interrupted => INTERRUPTED,
    }
}
