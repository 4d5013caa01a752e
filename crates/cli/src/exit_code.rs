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

#[cfg(test)]
mod tests {
    use super::*;

    /// Every solver status has the exit code that docs/cli.md's table gives it (the row whose
    /// text starts "status <Name>:"), and no two statuses share one. The statuses the binary
    /// tests cannot reach from a problem file (LineSearchFailed needs derivatives that
    /// disagree with the values; exact derivatives of a file do not) are held here to the
    /// documentation; the others are also run end to end (tests/exit_codes.rs and others).
    #[test]
    fn every_status_has_its_documented_exit_code() {
        let doc = include_str!("../../../docs/cli.md");
        let table = &doc[doc
            .find("## Exit codes")
            .expect("docs/cli.md has its exit codes")..];
        let documented = |name: &str| -> u8 {
            let key = format!("status {name}:");
            let row = table
                .lines()
                .find(|l| l.starts_with("| ") && l.contains(&key))
                .unwrap_or_else(|| panic!("docs/cli.md has no exit code row for {name}"));
            row.split('|').nth(1).unwrap().trim().parse().unwrap()
        };
        let statuses = [
            SqpStatus::AcceptableLevel,
            SqpStatus::MaxIterations,
            SqpStatus::LineSearchFailed,
            SqpStatus::LocallyInfeasible,
            SqpStatus::QpFailed,
            SqpStatus::EvaluationError,
            SqpStatus::Interrupted,
        ];
        let mut codes = vec![of_status(SqpStatus::Converged)];
        assert_eq!(codes[0], 0);
        for s in statuses {
            let code = of_status(s);
            assert_eq!(code, documented(&s.to_string()), "{s}");
            assert!(!codes.contains(&code), "{s} shares exit code {code}");
            codes.push(code);
        }
    }
}
