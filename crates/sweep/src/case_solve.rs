//! One case of a sweep: solved from its warm start, retried from the base guess if that fails.

use std::path::Path;
use std::time::Instant;

use ascent_problem::{guess_part, load_problem_value, ResultFile, SolveOverrides};
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::plan::SweepCase;

/// What became of one case (a row of `summary.csv`, and the result).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CaseOutcome {
    /// The case's index in the sweep.
    pub case: usize,
    /// The case's name (`case-0007`).
    pub name: String,
    /// SQP status of the result kept (`BadInput` if the case's problem is invalid,
    /// `NotRun` if the sweep was interrupted before it).
    pub status: String,
    /// True only for status Converged.
    pub converged: bool,
    /// SQP iterations of the result kept.
    pub iterations: usize,
    /// SQP iterations of every attempt (the warm start and the retry).
    pub total_iterations: usize,
    /// The objective as the problem states it (problem units).
    pub objective: Option<f64>,
    /// Final time (problem time unit).
    pub final_time: Option<f64>,
    /// The case whose solution started this one; `None`: the base problem's guess.
    pub warm_start: Option<String>,
    /// The warm start did not converge and the case was solved again from the base guess
    /// (the kept result is the retry's).
    pub retried: bool,
    /// Status of the warm-started attempt when it was retried.
    pub first_status: Option<String>,
    /// Why the solver stopped, or what is wrong with the case's problem.
    pub message: String,
    /// Wall-clock seconds of the case, every attempt included.
    pub wall_seconds: f64,
    /// The result file's text (as `ascent solve` writes it); `None` without a result.
    pub result: Option<String>,
}

impl CaseOutcome {
    /// A case that was not started (the sweep was interrupted).
    pub fn not_run(case: &SweepCase) -> CaseOutcome {
        CaseOutcome {
            case: case.index,
            name: case.name.clone(),
            status: "NotRun".into(),
            converged: false,
            iterations: 0,
            total_iterations: 0,
            objective: None,
            final_time: None,
            warm_start: None,
            retried: false,
            first_status: None,
            message: "the sweep was interrupted before this case started".into(),
            wall_seconds: 0.0,
            result: None,
        }
    }

    /// The start this case hands to the cases that warm-start from it: its own solution
    /// (case name, result's guess part) if it converged, else the start it was given.
    pub fn start_for_children(
        &self,
        inherited: Option<(String, Value)>,
    ) -> Option<(String, Value)> {
        match (&self.result, self.converged) {
            (Some(text), true) => serde_json::from_str::<Value>(text)
                .ok()
                .map(|v| (self.name.clone(), guess_part(&v))),
            _ => inherited,
        }
    }
}

/// One attempt: the result, or the input error.
fn attempt(
    case: &SweepCase,
    base_dir: &Path,
    start: Option<&(String, Value)>,
) -> Result<ResultFile, String> {
    let overrides = SolveOverrides {
        // the sweep's parallelism is across cases: each case on one thread (the same
        // numbers bit for bit as in parallel, docs/shooting.md)
        verbosity: Some(0),
        guess_result: start.map(|(_, g)| g.clone()),
        ..SolveOverrides::default()
    };
    let compiled = load_problem_value(case.problem.clone(), base_dir, &case.name, |f| {
        overrides.apply(f);
        f.transcription.parallel = Some(false);
    })
    .map_err(|e| e.to_string())?;
    let solution =
        ascent_shooting::solve(&compiled.problem, &compiled.guess, &compiled.options, None)
            .map_err(|e| e.to_string())?;
    let mut result = ResultFile::new(&compiled, &solution);
    for (pointer, value) in &case.overrides {
        result.overrides.insert(pointer.clone(), value.to_string());
    }
    if let Some((name, _)) = start {
        result
            .overrides
            .insert("guess".into(), format!("the solution of {name}"));
    }
    Ok(result)
}

/// Solves `case` from `start` (the name and guess part of a solved case) or, without one,
/// from the base problem's guess; a warm-started attempt that does not converge is retried
/// from the base guess. Never fails: an invalid case comes back with status `BadInput`.
pub fn solve_case(
    case: &SweepCase,
    base_dir: &Path,
    start: Option<&(String, Value)>,
) -> CaseOutcome {
    let clock = Instant::now();
    let mut outcome = CaseOutcome {
        case: case.index,
        name: case.name.clone(),
        status: String::new(),
        converged: false,
        iterations: 0,
        total_iterations: 0,
        objective: None,
        final_time: None,
        warm_start: start.map(|(n, _)| n.clone()),
        retried: false,
        first_status: None,
        message: String::new(),
        wall_seconds: 0.0,
        result: None,
    };
    let mut kept = attempt(case, base_dir, start);
    if let (Some(_), Ok(first)) = (start, &kept) {
        if !first.converged {
            outcome.retried = true;
            outcome.first_status = Some(first.status.clone());
            outcome.total_iterations += first.iterations;
            kept = attempt(case, base_dir, None);
        }
    }
    match kept {
        Ok(r) => {
            outcome.status = r.status.clone();
            outcome.converged = r.converged;
            outcome.iterations = r.iterations;
            outcome.total_iterations += r.iterations;
            outcome.objective = r.objective;
            outcome.final_time = Some(r.final_time);
            outcome.message = r.message.clone();
            let mut text = serde_json::to_string_pretty(&r).expect("a result serializes");
            text.push('\n');
            outcome.result = Some(text);
        }
        Err(e) => {
            outcome.status = "BadInput".into();
            outcome.message = e;
        }
    }
    outcome.wall_seconds = clock.elapsed().as_secs_f64();
    outcome
}
