//! `ascent bench [PROBLEMS...] [--intervals LIST] [--repeat K]`: solve problem files several
//! times and print a table of iterations, median wall time, time per iteration and the time
//! split of the SQP (docs/performance.md). Medians only: the machine is noisy.

use std::path::PathBuf;
use std::time::Instant;

use ascent_problem::{load_problem, ResultFile};
use ascent_shooting::solve;

use crate::exit_code;
use crate::progress::Progress;

/// Options of the command.
pub struct BenchArgs {
    pub problems: Vec<PathBuf>,
    pub intervals: Option<String>,
    pub repeat: usize,
    /// With a tolerance: the refinement table instead (docs/performance.md).
    pub refine: Option<f64>,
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
    if let Some(tolerance) = args.refine {
        return run_refinement(args, tolerance);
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
    let progress = Progress::new(args.problems.len() * intervals.len() * args.repeat, "bench");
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
            for k in 0..args.repeat {
                progress.step(&format!(
                    "{} at N = {}, solve {} of {}",
                    compiled.name,
                    compiled.options.transcription.intervals,
                    k + 1,
                    args.repeat
                ));
                let start = Instant::now();
                let solved = solve(&compiled.problem, &compiled.guess, &compiled.options, None);
                progress.advance();
                match solved {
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
            progress.suspend(|| {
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
                )
            });
        }
    }
    exit_code::SUCCESS
}

/// Largest uniform N tried when looking for the uniform grid as accurate as a refined one.
const MAX_UNIFORM_INTERVALS: usize = 16000;

/// One solve's numbers: median wall time over the repeats and the last solution.
fn timed(
    compiled: &ascent_problem::CompiledProblem,
    repeat: usize,
) -> Result<(f64, ascent_shooting::OcpSolution), String> {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..repeat {
        let start = Instant::now();
        let s = solve(&compiled.problem, &compiled.guess, &compiled.options, None)
            .map_err(|e| e.to_string())?;
        times.push(start.elapsed().as_secs_f64());
        last = Some(s);
    }
    Ok((median(times), last.expect("at least one run")))
}

fn solved(s: &ascent_shooting::OcpSolution) -> bool {
    matches!(
        s.status,
        ascent_sqp::SqpStatus::Converged | ascent_sqp::SqpStatus::AcceptableLevel
    )
}

/// The shooting intervals of a solution (a link between phases is not one).
fn shooting_intervals(s: &ascent_shooting::OcpSolution) -> usize {
    s.interval_errors.len() - s.phases.len().saturating_sub(1)
}

fn largest_error(s: &ascent_shooting::OcpSolution) -> f64 {
    s.interval_errors
        .iter()
        .map(|e| e.max())
        .fold(0.0, f64::max)
}

/// `ascent bench --refine TOL`: each file refined from its own N to TOL, then the coarsest
/// uniform grid whose objective is as accurate (doubling from the file's N, then bisection
/// to 5%), both timed from the file's guess. The accuracy of an objective is its distance
/// from a reference: the same file refined to TOL / 100 (not timed).
fn run_refinement(args: &BenchArgs, tolerance: f64) -> u8 {
    println!(
        "| problem | file N | meshes | refined N | status | objective (as in the file) | largest error | distance from the reference | SQP iterations (all meshes) | refined solve (s) | uniform N, as accurate | its objective | its iterations | uniform solve (s) | refined / uniform time |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let progress = Progress::new(args.problems.len(), "bench --refine");
    for path in &args.problems {
        let mut compiled = match load_problem(path) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("error: {}: {e}", path.display());
                return exit_code::BAD_INPUT;
            }
        };
        progress.step(&compiled.name);
        compiled.options.sqp.verbosity = 0;
        // with phases: their intervals, each phase's share kept on the uniform grids
        let file_phase_intervals: Vec<usize> = compiled
            .problem
            .phases
            .iter()
            .map(|p| p.intervals)
            .collect();
        let file_n = if file_phase_intervals.is_empty() {
            compiled.options.transcription.intervals
        } else {
            file_phase_intervals.iter().sum()
        };
        let user_objective = |c: &ascent_problem::CompiledProblem,
                              s: &ascent_shooting::OcpSolution| {
            ResultFile::new(c, s).objective.unwrap_or(f64::NAN)
        };
        compiled.options.refinement = Some(ascent_shooting::MeshRefinement::to_tolerance(
            tolerance / 100.0,
        ));
        let reference = match timed(&compiled, 1) {
            Ok((_, s)) => s.objective,
            Err(e) => {
                eprintln!("error: {}: {e}", path.display());
                return exit_code::BAD_INPUT;
            }
        };
        compiled.options.refinement =
            Some(ascent_shooting::MeshRefinement::to_tolerance(tolerance));
        let (refined_time, refined) = match timed(&compiled, args.repeat) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("error: {}: {e}", path.display());
                return exit_code::BAD_INPUT;
            }
        };
        let outcome = refined.refinement.clone().expect("a refinement outcome");
        let accuracy = |s: &ascent_shooting::OcpSolution| (s.objective - reference).abs();
        let target = accuracy(&refined);
        let refined_objective = user_objective(&compiled, &refined);
        compiled.options.refinement = None;
        compiled.options.transcription.grid.clear();
        for phase in &mut compiled.problem.phases {
            phase.grid.clear();
        }
        // (N, median time, solution) of the uniform grids tried
        let mut uniform = |n: usize| -> Result<(f64, ascent_shooting::OcpSolution), String> {
            compiled.options.transcription.intervals = n;
            for (phase, &n0) in compiled
                .problem
                .phases
                .iter_mut()
                .zip(&file_phase_intervals)
            {
                phase.intervals = ((n * n0) as f64 / file_n as f64).round().max(1.0) as usize;
            }
            timed(&compiled, args.repeat)
        };
        let mut found = None;
        let mut below = 0usize;
        let mut n = file_n;
        while n <= MAX_UNIFORM_INTERVALS {
            match uniform(n) {
                Ok((t, s)) if solved(&s) && accuracy(&s) <= target => {
                    found = Some((n, t, s));
                    break;
                }
                Ok(_) => below = n,
                Err(e) => {
                    eprintln!("error: {}: {e}", path.display());
                    return exit_code::BAD_INPUT;
                }
            }
            n *= 2;
        }
        if let Some(first) = found.as_ref().map(|f| f.0) {
            let mut hi = first;
            let mut lo = below;
            while lo > 0 && (hi - lo) as f64 > 0.05 * hi as f64 {
                let mid = (lo + hi) / 2;
                match uniform(mid) {
                    Ok((t, s)) if solved(&s) && accuracy(&s) <= target => {
                        hi = mid;
                        found = Some((mid, t, s));
                    }
                    Ok(_) => lo = mid,
                    Err(e) => {
                        eprintln!("error: {}: {e}", path.display());
                        return exit_code::BAD_INPUT;
                    }
                }
            }
        }
        let iterations: usize = outcome.meshes.iter().map(|m| m.iterations).sum();
        let (un, uobj, uit, utime, ratio) = match &found {
            Some((_, t, s)) => (
                shooting_intervals(s).to_string(),
                format!("{:.8e}", user_objective(&compiled, s)),
                s.iterations.to_string(),
                format!("{t:.3}"),
                format!("{:.2}", refined_time / t),
            ),
            None => (
                format!("> {MAX_UNIFORM_INTERVALS}"),
                "-".into(),
                "-".into(),
                "-".into(),
                "-".into(),
            ),
        };
        progress.suspend(|| println!(
            "| {} | {} | {} | {} | {:?}{} | {:.8e} | {:.2e} | {:.1e} | {} | {:.3} | {} | {} | {} | {} | {} |",
            compiled.name,
            file_n,
            outcome.meshes.len(),
            shooting_intervals(&refined),
            refined.status,
            if outcome.tolerance_met { "" } else { " (tolerance not met)" },
            refined_objective,
            largest_error(&refined),
            target,
            iterations,
            refined_time,
            un,
            uobj,
            uit,
            utime,
            ratio
        ));
        progress.advance();
    }
    exit_code::SUCCESS
}
