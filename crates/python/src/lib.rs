//! The native part of the Python package `ascent` (docs/python.md): every function takes and
//! returns JSON text, so that numbers cross the boundary exactly (shortest round-trip
//! formatting on both sides); the Python modules in `python/ascent/` turn it into dicts,
//! numpy arrays and `Result` objects. Solves release the GIL.

use std::path::{Path, PathBuf};

use ascent_problem::{
    bundle_problem, load_problem_edited, load_problem_value, non_smooth_terms, parse_problem_value,
    write_result, CompiledProblem, InputError, ResultFile, SolveOverrides,
};
use ascent_shooting::{transcribe, FinalTime, OcpModel};
use ascent_sweep::{
    print_to_stderr, run_local, solve_case, summary_csv, CaseOutcome, Shard, SweepCase, SweepFile,
    SweepPlan,
};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use serde_json::{json, Value};

/// Rust allocations of the extension use mimalloc, as the `ascent` binary does (the same
/// numbers; docs/performance.md).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// `ascent.ProblemError(message, path, file)` (defined in `ascent/_errors.py`).
fn problem_error(py: Python<'_>, file: &str, path: &str, message: &str) -> PyErr {
    let class = py
        .import("ascent._errors")
        .and_then(|m| m.getattr("ProblemError"));
    let text = match (file.is_empty(), path.is_empty()) {
        (true, true) => message.to_string(),
        (true, false) => format!("{path}: {message}"),
        (false, true) => format!("{file}: {message}"),
        (false, false) => format!("{file}: {path}: {message}"),
    };
    match class.and_then(|c| c.call1((text.clone(), path, file, message))) {
        Ok(e) => PyErr::from_value(e),
        Err(_) => PyValueError::new_err(text),
    }
}

fn input_error(py: Python<'_>, file: &str, e: &InputError) -> PyErr {
    problem_error(py, file, &e.path, &e.message)
}

fn parse_json(py: Python<'_>, what: &str, text: &str) -> PyResult<Value> {
    serde_json::from_str(text)
        .map_err(|e| problem_error(py, "", "", &format!("{what} is not valid JSON: {e}")))
}

/// A problem given as a path or as JSON text: (the problem's display name for errors, the
/// compile step).
enum Source {
    File(PathBuf),
    Json(Value, PathBuf),
}

fn source(py: Python<'_>, problem: &str, is_path: bool, base_dir: &str) -> PyResult<Source> {
    Ok(if is_path {
        Source::File(PathBuf::from(problem))
    } else {
        Source::Json(
            parse_json(py, "the problem", problem)?,
            PathBuf::from(base_dir),
        )
    })
}

impl Source {
    fn label(&self) -> String {
        match self {
            Source::File(p) => p.display().to_string(),
            Source::Json(..) => String::new(),
        }
    }

    fn compile(
        &self,
        edit: impl FnOnce(&mut ascent_problem::ProblemFile),
    ) -> Result<CompiledProblem, InputError> {
        match self {
            Source::File(p) => load_problem_edited(p, edit),
            Source::Json(v, base) => load_problem_value(v.clone(), base, "problem", edit),
        }
    }
}

fn overrides_from(py: Python<'_>, text: &str) -> PyResult<(SolveOverrides, Option<u8>)> {
    let v = parse_json(py, "the solve options", text)?;
    let num = |k: &str| v.get(k).and_then(Value::as_f64);
    let count = |k: &str| v.get(k).and_then(Value::as_u64).map(|n| n as usize);
    Ok((
        SolveOverrides {
            intervals: count("intervals"),
            refine: num("refine"),
            max_iterations: count("max_iterations"),
            tolerance: num("tolerance"),
            verbosity: None,
            guess_file: v
                .get("guess_file")
                .and_then(Value::as_str)
                .map(PathBuf::from),
            guess_result: v.get("guess_result").filter(|g| !g.is_null()).cloned(),
        },
        v.get("verbosity")
            .and_then(Value::as_u64)
            .map(|n| n.min(2) as u8),
    ))
}

/// Solves a problem; returns the result file's text (as `ascent solve` writes it).
#[pyfunction]
fn solve(
    py: Python<'_>,
    problem: &str,
    is_path: bool,
    base_dir: &str,
    options: &str,
) -> PyResult<String> {
    let src = source(py, problem, is_path, base_dir)?;
    let (overrides, verbosity) = overrides_from(py, options)?;
    let compiled = src
        .compile(|f| {
            overrides.apply(f);
            f.solver.verbosity = verbosity.unwrap_or(0);
        })
        .map_err(|e| {
            let mut e = e;
            if e.path.starts_with("guess")
                && (overrides.guess_file.is_some() || overrides.guess_result.is_some())
            {
                e.message.push_str(" (the guess given to ascent.solve)");
            }
            input_error(py, &src.label(), &e)
        })?;
    let outcome = py.detach(|| {
        let mut stderr = std::io::stderr();
        let log: Option<&mut dyn std::io::Write> = if compiled.options.sqp.verbosity > 0 {
            Some(&mut stderr)
        } else {
            None
        };
        ascent_shooting::solve(&compiled.problem, &compiled.guess, &compiled.options, log).map(
            |solution| {
                let mut result = ResultFile::new(&compiled, &solution);
                result.overrides = overrides.recorded();
                let mut text = serde_json::to_string_pretty(&result).expect("a result serializes");
                text.push('\n');
                text
            },
        )
    });
    outcome.map_err(|e| problem_error(py, &src.label(), "", &e.to_string()))
}

/// Validates a problem; returns its dimensions as JSON.
#[pyfunction]
fn check(py: Python<'_>, problem: &str, is_path: bool, base_dir: &str) -> PyResult<String> {
    let src = source(py, problem, is_path, base_dir)?;
    let p = src
        .compile(|_| {})
        .map_err(|e| input_error(py, &src.label(), &e))?;
    let m = &p.problem.model;
    let t = &p.options.transcription;
    let tr = transcribe(&p.problem, t)
        .map_err(|e| problem_error(py, &src.label(), "", &e.to_string()))?;
    let st = tr.structure();
    let file_value = match &src {
        Source::File(path) => std::fs::read_to_string(path)
            .ok()
            .and_then(|t| serde_json::from_str::<Value>(&t).ok()),
        Source::Json(v, _) => Some(v.clone()),
    };
    let warnings: Vec<String> = file_value
        .and_then(|v| parse_problem_value(v).ok())
        .map(|f| non_smooth_terms(&f).iter().map(|t| t.to_string()).collect())
        .unwrap_or_default();
    let named = |v: &[ascent_problem::NamedUnit]| -> Vec<Value> {
        v.iter()
            .map(|s| json!({"name": s.name, "unit": s.unit}))
            .collect()
    };
    let final_time = match p.problem.final_time {
        FinalTime::Fixed(tf) => json!({"fixed": tf}),
        FinalTime::Free {
            lower,
            upper,
            guess,
        } => json!({"lower": lower, "upper": upper, "guess": guess}),
    };
    let report = json!({
        "name": p.name,
        "states": named(&p.states),
        "controls": named(&p.controls),
        "static_parameters": named(&p.parameters),
        "definitions": p.definitions.len(),
        "tables": {"one_dimensional": p.tables.0, "two_dimensional": p.tables.1},
        "path_constraints": m.path_dim(),
        "boundary_constraints": m.boundary_dim(),
        "sense": p.sense.as_str(),
        "running_cost": m.has_running_cost(),
        "final_time": final_time,
        "intervals": if p.problem.phases.is_empty() {
            t.intervals
        } else {
            p.problem.phases.iter().map(|ph| ph.intervals).sum()
        },
        "phases": p.problem.phases.iter().zip(&p.phase_uses).map(|(ph, uses)| json!({
            "name": ph.name,
            "intervals": ph.intervals,
            "states": uses.states,
            "controls": uses.controls,
            "duration": match ph.duration {
                FinalTime::Fixed(d) => json!({"fixed": d}),
                FinalTime::Free { lower, upper, guess } => {
                    json!({"lower": lower, "upper": upper, "guess": guess})
                }
            },
        })).collect::<Vec<_>>(),
        "variables": st.variables,
        "constraints": st.constraints(),
        "warnings": warnings,
    });
    Ok(report.to_string())
}

/// The energy-state analysis of `{vehicle, mission, options}`; returns its result as JSON.
#[pyfunction]
fn energy_state(py: Python<'_>, analysis: &str, is_path: bool, base_dir: &str) -> PyResult<String> {
    let (label, input) = if is_path {
        (
            analysis.to_string(),
            ascent_energy_state::analysis_from_file(Path::new(analysis)),
        )
    } else {
        (
            String::new(),
            ascent_energy_state::analysis_from_value(
                parse_json(py, "the analysis", analysis)?,
                Path::new(base_dir),
            ),
        )
    };
    let (vehicle, mission, options) = input.map_err(|e| problem_error(py, &label, "", &e))?;
    let result =
        py.detach(|| ascent_energy_state::energy_state_analysis(&vehicle, &mission, &options));
    let result = result.map_err(|e| problem_error(py, &label, "", &e.to_string()))?;
    serde_json::to_string(&result).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// Every force, coefficient, fuel flow, Isp and state rate of the vehicle at one condition
/// (ft, ft/s, rad, -, rad, lb); `parameters`: JSON text of a parameter object, a file path
/// (`is_path`), or empty for the built-in vehicle.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn vehicle(
    py: Python<'_>,
    h: f64,
    v: f64,
    alpha: f64,
    phi: f64,
    gamma: f64,
    weight: Option<f64>,
    parameters: &str,
    is_path: bool,
) -> PyResult<String> {
    use ascent_vehicle::VehicleParameters;
    let params = if parameters.is_empty() {
        VehicleParameters::default()
    } else if is_path {
        VehicleParameters::from_json_file(parameters)
            .map_err(|e| problem_error(py, parameters, "", &e.to_string()))?
    } else {
        let p: VehicleParameters = serde_json::from_str(parameters)
            .map_err(|e| problem_error(py, "", "parameters", &e.to_string()))?;
        p.validate()
            .map_err(|e| problem_error(py, "", "parameters", &e.to_string()))?;
        p
    };
    let report = ascent_vehicle::condition_report(&params, h, v, alpha, phi, gamma, weight)
        .map_err(|e| problem_error(py, "", "", &e.to_string()))?;
    Ok(ascent_vehicle::condition_report_json(&report))
}

/// The problem file with every file it refers to inlined, as JSON text.
#[pyfunction]
fn bundle(py: Python<'_>, path: &str) -> PyResult<String> {
    let v = bundle_problem(Path::new(path)).map_err(|e| input_error(py, path, &e))?;
    Ok(v.to_string())
}

/// The plan of a sweep (JSON text of a sweep file's content; relative paths from `base_dir`).
#[pyfunction]
fn sweep_plan(py: Python<'_>, sweep: &str, base_dir: &str) -> PyResult<String> {
    let v = parse_json(py, "the sweep", sweep)?;
    let plan = SweepFile::from_value(v)
        .and_then(|f| SweepPlan::new(&f, Path::new(base_dir)))
        .map_err(|e| problem_error(py, "", &e.path, &e.message))?;
    serde_json::to_string(&plan).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// The plan of a sweep file.
#[pyfunction]
fn sweep_plan_file(py: Python<'_>, path: &str) -> PyResult<String> {
    let plan = SweepFile::load(Path::new(path))
        .and_then(|(f, dir)| SweepPlan::new(&f, &dir))
        .map_err(|e| problem_error(py, path, &e.path, &e.message))?;
    serde_json::to_string(&plan).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

fn plan_from(py: Python<'_>, text: &str) -> PyResult<SweepPlan> {
    serde_json::from_str(text)
        .map_err(|e| problem_error(py, "", "", &format!("not a sweep plan: {e}")))
}

fn start_from(py: Python<'_>, start: Option<&str>) -> PyResult<Option<(String, Value)>> {
    match start {
        None => Ok(None),
        Some(t) => serde_json::from_str(t)
            .map_err(|e| problem_error(py, "", "", &format!("not a warm start: {e}"))),
    }
}

/// Solves one case of a plan from `start` (JSON `[name, guess part]` or None); returns
/// `(outcome JSON, start for its children JSON)`.
#[pyfunction]
#[pyo3(signature = (case, base_dir, start=None))]
fn run_case(
    py: Python<'_>,
    case: &str,
    base_dir: &str,
    start: Option<&str>,
) -> PyResult<(String, String)> {
    let case: SweepCase = serde_json::from_str(case)
        .map_err(|e| problem_error(py, "", "", &format!("not a sweep case: {e}")))?;
    let start = start_from(py, start)?;
    let (outcome, next) = py.detach(|| {
        let outcome = solve_case(&case, Path::new(base_dir), start.as_ref());
        let next = outcome.start_for_children(start.clone());
        (outcome, next)
    });
    let outcome = serde_json::to_string(&outcome).expect("an outcome serializes");
    let next = serde_json::to_string(&next).expect("a warm start serializes");
    Ok((outcome, next))
}

/// Asks running solves to stop at their next iteration (Ctrl-C in Python); what they have
/// is kept, cases not started come back as NotRun.
#[pyfunction]
fn request_interrupt() {
    ascent_sqp::request_interrupt();
}

/// Clears an interrupt request before a new run.
#[pyfunction]
fn clear_interrupt() {
    ascent_sqp::clear_interrupt();
}

/// Runs a plan (of one shard `[k, m]`) on `jobs` local threads; returns the outcomes as JSON.
#[pyfunction]
#[pyo3(signature = (plan, jobs, out_dir=None, shard=None, log=false))]
fn run_sweep_local(
    py: Python<'_>,
    plan: &str,
    jobs: usize,
    out_dir: Option<&str>,
    shard: Option<(usize, usize)>,
    log: bool,
) -> PyResult<String> {
    let plan = plan_from(py, plan)?;
    let shard = shard.map(|(index, count)| Shard { index, count });
    let log: Option<&(dyn Fn(&str) + Sync)> = if log { Some(&print_to_stderr) } else { None };
    let run = py.detach(|| run_local(&plan, jobs, shard, out_dir.map(Path::new), log));
    let run = run.map_err(PyOSError::new_err)?;
    serde_json::to_string(&run.outcomes).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// The cases of shard `[k, m]` (all without one) and the cases it solves, as JSON
/// `[members, solves]`.
#[pyfunction]
#[pyo3(signature = (plan, shard=None))]
fn shard_cases(py: Python<'_>, plan: &str, shard: Option<(usize, usize)>) -> PyResult<String> {
    let plan = plan_from(py, plan)?;
    let parts = plan.shard(shard.map(|(index, count)| Shard { index, count }));
    Ok(serde_json::to_string(&parts).expect("indices serialize"))
}

/// Writes an outcome's result file into `out_dir` (`<case>.result.json`).
#[pyfunction]
fn write_case_result(py: Python<'_>, out_dir: &str, outcome: &str) -> PyResult<()> {
    let o: CaseOutcome = serde_json::from_str(outcome)
        .map_err(|e| problem_error(py, "", "", &format!("not a case outcome: {e}")))?;
    ascent_sweep::write_case_result(Path::new(out_dir), &o)
        .map_err(|e| PyOSError::new_err(format!("{out_dir}: {e}")))
}

/// `summary.csv` of a plan's outcomes (JSON list).
#[pyfunction]
fn sweep_summary(py: Python<'_>, plan: &str, outcomes: &str) -> PyResult<String> {
    let plan = plan_from(py, plan)?;
    let o: Vec<CaseOutcome> = serde_json::from_str(outcomes)
        .map_err(|e| problem_error(py, "", "", &format!("not case outcomes: {e}")))?;
    Ok(summary_csv(&plan, &o))
}

/// Writes a file atomically (a result file or the summary), as the CLI does.
#[pyfunction]
fn write_file(path: &str, text: &str) -> PyResult<()> {
    ascent_problem::write_atomically(Path::new(path), text.as_bytes())
        .map_err(|e| PyOSError::new_err(format!("{path}: {e}")))
}

/// Checks that `text` is a result file (the `ResultFile` structure).
#[pyfunction]
fn validate_result(py: Python<'_>, text: &str, path: &str) -> PyResult<()> {
    serde_json::from_str::<ResultFile>(text)
        .map(|_| ())
        .map_err(|e| {
            problem_error(
                py,
                path,
                "",
                &format!("not a result file written by ascent: {e}"),
            )
        })
}

/// A result's text exactly as `ascent solve` writes it (pretty JSON and a newline).
#[pyfunction]
fn result_text(py: Python<'_>, text: &str) -> PyResult<String> {
    let r: ResultFile = serde_json::from_str(text)
        .map_err(|e| problem_error(py, "", "", &format!("not a result: {e}")))?;
    let mut text = serde_json::to_string_pretty(&r).expect("a result serializes");
    text.push('\n');
    Ok(text)
}

/// Writes a result file's text after checking it (used by `Result.save`).
#[pyfunction]
fn save_result(py: Python<'_>, path: &str, text: &str) -> PyResult<()> {
    let r: ResultFile = serde_json::from_str(text)
        .map_err(|e| problem_error(py, path, "", &format!("not a result: {e}")))?;
    write_result(Path::new(path), &r)
        .map_err(|e| PyOSError::new_err(format!("cannot write the result file {path}: {e}")))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(energy_state, m)?)?;
    m.add_function(wrap_pyfunction!(vehicle, m)?)?;
    m.add_function(wrap_pyfunction!(bundle, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_plan, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_plan_file, m)?)?;
    m.add_function(wrap_pyfunction!(run_case, m)?)?;
    m.add_function(wrap_pyfunction!(run_sweep_local, m)?)?;
    m.add_function(wrap_pyfunction!(shard_cases, m)?)?;
    m.add_function(wrap_pyfunction!(write_case_result, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_summary, m)?)?;
    m.add_function(wrap_pyfunction!(write_file, m)?)?;
    m.add_function(wrap_pyfunction!(validate_result, m)?)?;
    m.add_function(wrap_pyfunction!(save_result, m)?)?;
    m.add_function(wrap_pyfunction!(result_text, m)?)?;
    m.add_function(wrap_pyfunction!(request_interrupt, m)?)?;
    m.add_function(wrap_pyfunction!(clear_interrupt, m)?)?;
    Ok(())
}
