//! Shared by the problem crate's tests.

use ascent_problem::{CompiledProblem, InputError};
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

/// Asserts that `result` is an input error at `path` whose message contains every `needle`.
pub fn expect_field_error<T>(result: Result<T, InputError>, path: &str, needles: &[&str]) {
    let Err(e) = result else {
        panic!("bad input must fail (expected an error at {path})");
    };
    assert_eq!(e.path, path, "{e}");
    for n in needles {
        assert!(e.message.contains(n), "'{n}' not in: {e}");
    }
}
