//! Shared by the problem crate's tests.

use ascent_problem::CompiledProblem;
use ascent_shooting::{solve, OcpSolution};
use ascent_sqp::SqpStatus;

/// Solves `compiled` from its guess on its options; the solve must end Converged.
pub fn solve_converged(compiled: &CompiledProblem) -> OcpSolution {
    let solution = solve(&compiled.problem, &compiled.guess, &compiled.options, None).unwrap();
    assert_eq!(
        solution.status,
        SqpStatus::Converged,
        "{}",
        solution.message
    );
    solution
}
