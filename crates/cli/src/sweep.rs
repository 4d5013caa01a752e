//! `ascent sweep SWEEP.json --jobs N --out DIR [--shard K/M]` (docs/sweeps.md).

use std::path::{Path, PathBuf};

use ascent_sweep::{run_local, Shard, SweepFile, SweepPlan};

use crate::exit_code::{BAD_INPUT, INTERRUPTED, OUTPUT_ERROR, SOME_CASES_FAILED, SUCCESS};
use crate::progress::Progress;

/// Runs the sweep file's cases (of one shard) on `jobs` threads; returns the exit code.
pub fn run(path: &Path, jobs: usize, out: &Path, shard: Option<&str>, quiet: bool) -> u8 {
    let shard = match shard.map(Shard::parse).transpose() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: --shard {e}");
            return BAD_INPUT;
        }
    };
    let plan = match SweepFile::load(path).and_then(|(file, dir)| SweepPlan::new(&file, &dir)) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {}: {e}", path.display());
            return BAD_INPUT;
        }
    };
    if let Err(e) = crate::output_paths::check_folder(out, "sweep output folder") {
        eprintln!("error: {e}");
        return OUTPUT_ERROR;
    }
    let (members, solves) = plan.shard(shard);
    if !quiet {
        eprintln!(
            "sweep {} ({}): {} cases{}, {} solves on {} threads, warm start {}; results in {}",
            plan.name,
            path.display(),
            plan.cases.len(),
            shard.map_or(String::new(), |s| format!(
                ", shard {}/{}: {} of them",
                s.index,
                s.count,
                members.len()
            )),
            solves.len(),
            jobs,
            plan.warm_start.as_str(),
            out.display()
        );
    }
    let progress = if quiet {
        Progress::hidden()
    } else {
        Progress::new(solves.len(), "sweep").ticking()
    };
    let log = |line: &str| {
        progress.line(line);
        progress.advance();
    };
    let log: Option<&(dyn Fn(&str) + Sync)> = if quiet { None } else { Some(&log) };
    let run = run_local(&plan, jobs, shard, Some(out), log);
    drop(progress);
    let run = match run {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return OUTPUT_ERROR;
        }
    };
    let count = |s: &str| run.outcomes.iter().filter(|o| o.status == s).count();
    let converged = run.outcomes.iter().filter(|o| o.converged).count();
    let iterations: usize = run.outcomes.iter().map(|o| o.total_iterations).sum();
    println!(
        "sweep {}: {} of {} cases converged ({} retried from the base guess, {} bad input, {} not run), {} SQP iterations; summary in {}",
        plan.name,
        converged,
        run.outcomes.len(),
        run.outcomes.iter().filter(|o| o.retried).count(),
        count("BadInput"),
        count("NotRun"),
        iterations,
        out.join("summary.csv").display()
    );
    if count("NotRun") > 0 || count("Interrupted") > 0 {
        INTERRUPTED
    } else if converged == run.outcomes.len() {
        SUCCESS
    } else {
        SOME_CASES_FAILED
    }
}

/// The default output folder: `<sweep stem>.sweep` in the current directory.
pub fn default_out(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "sweep".into());
    PathBuf::from(format!("{stem}.sweep"))
}
