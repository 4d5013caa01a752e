//! Parameter sweeps (docs/sweeps.md): a base problem and a list or grid of overrides
//! addressed by JSON Pointer, each case solved on one thread, warm-started from the
//! solution of its nearest solved case.
//!
//! Data flows one way: [`SweepFile`] -> [`SweepPlan`] (cases, warm-start tree, shards) ->
//! [`solve_case`] per case -> [`CaseOutcome`] -> result files and `summary.csv`
//! ([`run_local`] runs a plan on local threads; the Python package's Ray engine runs the
//! same [`solve_case`] in Ray tasks).

mod case_solve;
mod json_pointer;
mod local_engine;
mod plan;
mod summary;
mod sweep_file;

pub use case_solve::{solve_case, CaseOutcome};
pub use json_pointer::set_pointer;
pub use local_engine::{print_to_stderr, run_local, write_case_result, LocalRun};
pub use plan::{Shard, SweepCase, SweepPlan, WarmStart};
pub use summary::summary_csv;
pub use sweep_file::{SweepError, SweepFile};
