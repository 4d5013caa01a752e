//! `ascent bench [PROBLEMS...] [--intervals LIST] [--repeat K]`: solve problem files several
//! times and print a table of iterations, median wall time, time per iteration and the time
//! split of the SQP (docs/performance.md). Medians only: the machine is noisy.

use std::path::PathBuf;
use std::time::Instant;

use ascent_problem::{load_problem, ResultFile};
use ascent_shooting::solve;

use crate::exit_code;

/// Options of the command.
pub struct BenchArgs {
    pub problems: Vec<PathBuf>,
    pub intervals: Option<String>,
    pub repeat: usize,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

pub fn run(args: &BenchArgs) -> u8 {
    if args.repeat == 0 {
        eprintln!("error: --repeat: 0 solves; give at least 1 (the median is over the repeats)");
        return exit_code::BAD_INPUT;
    }
    let intervals: Vec<Option<usize>> = match &args.intervals {
        None => vec![None],
        Some(list) => {
            let mut out = Vec::new();
            for item in list.split(',') {
                match item.trim().parse::<usize>() {
                    Ok(n) if n > 0 => out.push(Some(n)),
                    _ => {
                        eprintln!("error: --intervals: '{item}' is not a positive whole number; give e.g. 25,50,100");
                        return exit_code::BAD_INPUT;
                    }
                }
            }
            out
        }
    };
    println!(
        "| problem | N | status | objective (as in the file) | iterations | median solve (s) | per iteration (ms) | derivatives | Hessian + convexification | QP set-up | QP solve | line search |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for path in &args.problems {
        let mut compiled = match load_problem(path) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("error: {}: {e}", path.display());
                return exit_code::BAD_INPUT;
            }
        };
        compiled.options.sqp.verbosity = 0;
        for n in &intervals {
            if let Some(n) = n {
                compiled.options.transcription.intervals = *n;
            }
            let mut times = Vec::new();
            let mut last = None;
            for _ in 0..args.repeat {
                let start = Instant::now();
                match solve(&compiled.problem, &compiled.guess, &compiled.options, None) {
                    Ok(s) => {
                        times.push(start.elapsed().as_secs_f64());
                        last = Some(s);
                    }
                    Err(e) => {
                        eprintln!("error: {}: {e}", path.display());
                        return exit_code::BAD_INPUT;
                    }
                }
            }
            let s = last.expect("at least one run");
            let t = &s.sqp.timings;
            let share = |x: f64| format!("{:.0}%", 100.0 * x / t.total.max(1e-12));
            let wall = median(times);
            // the objective as the file states it (a maximized value is positive), not the
            // scaled NLP's
            let objective = ResultFile::new(&compiled, &s).objective.unwrap_or(f64::NAN);
            println!(
                "| {} | {} | {:?} | {:.8e} | {} | {:.3} | {:.2} | {} | {} | {} | {} | {} |",
                compiled.name,
                compiled.options.transcription.intervals,
                s.status,
                objective,
                s.iterations,
                wall,
                1e3 * wall / s.iterations.max(1) as f64,
                share(t.derivatives),
                share(t.hessian),
                share(t.qp_setup),
                share(t.qp_solve),
                share(t.line_search),
            );
        }
    }
    exit_code::SUCCESS
}
