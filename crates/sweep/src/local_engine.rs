//! The local engine: a plan's cases on `jobs` threads, each case on one thread, results
//! written as they finish.

use std::path::Path;
use std::sync::{Condvar, Mutex};

use serde_json::Value;

use crate::case_solve::{solve_case, CaseOutcome};
use crate::plan::{Shard, SweepPlan};
use crate::summary::summary_csv;

/// What a local run did.
#[derive(Clone, Debug)]
pub struct LocalRun {
    /// The outcomes of the shard's cases, by case index.
    pub outcomes: Vec<CaseOutcome>,
    /// Cases of other shards solved only as warm starts (not written).
    pub ancestors_solved: usize,
}

/// Writes a case's result as `DIR/<name>.result.json` (atomically); nothing without a result.
pub fn write_case_result(dir: &Path, outcome: &CaseOutcome) -> std::io::Result<()> {
    match &outcome.result {
        Some(text) => ascent_problem::write_atomically(
            &dir.join(format!("{}.result.json", outcome.name)),
            text.as_bytes(),
        ),
        None => Ok(()),
    }
}

struct Board {
    /// Per case: None until solved; then the start its children get.
    starts: Vec<Option<Option<(String, Value)>>>,
    /// Cases not yet started, in the plan's order.
    waiting: Vec<usize>,
    outcomes: Vec<Option<CaseOutcome>>,
    error: Option<String>,
}

/// The `log` of [`run_local`] that prints each line on stderr.
pub fn print_to_stderr(line: &str) {
    eprintln!("{line}");
}

/// Runs the cases of `shard` (all without one) on `jobs` threads. With `out_dir`, each
/// member's result is written as it finishes and `summary.csv` at the end (also after an
/// interrupt: cases not started are rows with status NotRun). `log` is given a line per
/// case as it ends ([`print_to_stderr`] prints it).
pub fn run_local(
    plan: &SweepPlan,
    jobs: usize,
    shard: Option<Shard>,
    out_dir: Option<&Path>,
    log: Option<&(dyn Fn(&str) + Sync)>,
) -> Result<LocalRun, String> {
    if let Some(dir) = out_dir {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create the output folder {}: {e}", dir.display()))?;
    }
    let (members, solves) = plan.shard(shard);
    let is_member = {
        let mut m = vec![false; plan.cases.len()];
        members.iter().for_each(|&i| m[i] = true);
        m
    };
    let n = plan.cases.len();
    let board = Mutex::new(Board {
        starts: vec![None; n],
        waiting: solves.clone(),
        outcomes: vec![None; n],
        error: None,
    });
    let ready = Condvar::new();
    let total = solves.len();
    let worker = || loop {
        let (case, start) = {
            let mut b = board.lock().expect("no worker panics holding the board");
            loop {
                if b.waiting.is_empty() || b.error.is_some() {
                    return;
                }
                if ascent_sqp::interrupt_requested() {
                    let rest = std::mem::take(&mut b.waiting);
                    for i in rest {
                        b.outcomes[i] = Some(CaseOutcome::not_run(&plan.cases[i]));
                    }
                    ready.notify_all();
                    return;
                }
                let found = b.waiting.iter().position(|&i| match plan.cases[i].parent {
                    None => true,
                    Some(p) => b.starts[p].is_some(),
                });
                if let Some(k) = found {
                    let case = b.waiting.remove(k);
                    let start = plan.cases[case]
                        .parent
                        .and_then(|p| b.starts[p].clone().flatten());
                    break (case, start);
                }
                b = ready.wait(b).expect("no worker panics holding the board");
            }
        };
        let outcome = solve_case(&plan.cases[case], &plan.base_dir, start.as_ref());
        let written = match out_dir {
            Some(dir) if is_member[case] => write_case_result(dir, &outcome).map_err(|e| {
                format!(
                    "cannot write the result of {} in {}: {e}",
                    outcome.name,
                    dir.display()
                )
            }),
            _ => Ok(()),
        };
        let mut b = board.lock().expect("no worker panics holding the board");
        if let Some(log) = log {
            let done = b.outcomes.iter().filter(|o| o.is_some()).count() + 1;
            log(&format!(
                "[{done}/{total}] {}{}: {}, {} iterations, objective {}, {:.2} s{}{}",
                outcome.name,
                if is_member[case] {
                    ""
                } else {
                    " (warm start for this shard)"
                },
                outcome.status,
                outcome.iterations,
                outcome.objective.map_or("-".into(), |v| format!("{v:.10}")),
                outcome.wall_seconds,
                outcome
                    .warm_start
                    .as_ref()
                    .map_or(String::new(), |w| format!(", from {w}")),
                if outcome.retried {
                    ", retried from the base guess"
                } else {
                    ""
                },
            ));
        }
        b.starts[case] = Some(outcome.start_for_children(start));
        b.outcomes[case] = Some(outcome);
        if let Err(e) = written {
            b.error = Some(e);
        }
        ready.notify_all();
    };
    std::thread::scope(|s| {
        for _ in 1..jobs.max(1) {
            s.spawn(worker);
        }
        worker();
    });
    let b = board
        .into_inner()
        .expect("no worker panics holding the board");
    let mut all = b.outcomes;
    let outcomes: Vec<CaseOutcome> = members
        .iter()
        .map(|&i| {
            all[i]
                .take()
                .unwrap_or_else(|| CaseOutcome::not_run(&plan.cases[i]))
        })
        .collect();
    if let Some(dir) = out_dir {
        let path = dir.join("summary.csv");
        ascent_problem::write_atomically(&path, summary_csv(plan, &outcomes).as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    if let Some(e) = b.error {
        return Err(e);
    }
    Ok(LocalRun {
        outcomes,
        ancestors_solved: solves.len() - members.len(),
    })
}
