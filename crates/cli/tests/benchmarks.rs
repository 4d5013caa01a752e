//! The benchmark problems of problems/benchmarks/ solved through the `ascent` binary,
//! checked against their published optima (validation/reference/benchmark-optima.md).

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

mod common;
use common::ascent;

fn problem(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../problems/benchmarks")
        .join(format!("{name}.json"))
}

fn scratch(test: &str) -> PathBuf {
    common::scratch("cli", test)
}

/// Solves `name`, returns (exit code, result JSON).
fn solve(name: &str, extra: &[&str]) -> (i32, Value) {
    let dir = scratch(name);
    let out = dir.join("result.json");
    let p = problem(name);
    let mut args = vec!["solve", p.to_str().unwrap(), "-o", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = ascent(&args);
    let stderr = String::from_utf8_lossy(&o.stderr);
    eprintln!(
        "{}",
        stderr.lines().rev().take(4).collect::<Vec<_>>().join("\n")
    );
    eprintln!("{}", String::from_utf8_lossy(&o.stdout));
    let text = std::fs::read_to_string(&out).expect("the result file is written");
    let result: Value = serde_json::from_str(&text).unwrap();
    (o.status.code().unwrap(), result)
}

/// Solves a copy of `name` changed by `edit` (written to a scratch directory named after
/// `name` and `variant`); it must converge (exit code 0). Returns the result JSON.
fn solve_edited(name: &str, variant: &str, edit: impl FnOnce(&mut Value)) -> Value {
    let dir = scratch(&format!("{name}-{variant}"));
    let mut file: Value =
        serde_json::from_str(&std::fs::read_to_string(problem(name)).unwrap()).unwrap();
    edit(&mut file);
    let input = dir.join(format!("{name}-{variant}.json"));
    std::fs::write(&input, serde_json::to_string(&file).unwrap()).unwrap();
    let out = dir.join("result.json");
    let o = ascent(&[
        "solve",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0));
    serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap()
}

fn number(r: &Value, key: &str) -> f64 {
    r[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {r}"))
}

#[test]
fn brachistochrone_reaches_the_analytic_minimum_time() {
    let dir = scratch("brachistochrone-plots");
    let plots = dir.join("plots");
    let (code, r) = solve("brachistochrone", &["--plots", plots.to_str().unwrap()]);
    assert_eq!(code, 0);
    assert_eq!(r["status"], "Converged");
    let exact = (std::f64::consts::PI / 32.174_f64).sqrt();
    let tf = number(&r, "final_time");
    assert!((tf - exact).abs() < 1e-4, "tf = {tf}, analytic {exact}");
    assert!((number(&r, "objective") - tf).abs() < 1e-12);
    // Issue 5's goal: no more SQP iterations than IPOPT on the same transcription (CasADi +
    // IPOPT, exact Hessian: 17 in the measurement, 14 with
    // validation/peers/casadi on this file, docs/performance.md)
    let iterations = number(&r, "iterations");
    assert!(iterations <= 14.0, "{iterations} SQP iterations, IPOPT 14");
    // Node and dense trajectories, with the boundary conditions met.
    let nodes = r["nodes"]["states"].as_array().unwrap();
    assert_eq!(nodes.len(), 51);
    assert!((nodes[50][0].as_f64().unwrap() - 1.0).abs() < 1e-8);
    assert!(r["violations"]["dense_deviation"].as_f64().unwrap() < 1e-3);
    assert_eq!(r["states"][2]["unit"], "ft/s");
    for f in ["states.svg", "controls.svg"] {
        let svg = std::fs::read_to_string(plots.join(f)).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("theta") == (f == "controls.svg"));
    }
}

/// The result's `history` carries the iteration log's columns: solved with the log on
/// stderr, every row's flags (`s`, `e`, `a`), Clarabel iterations and step length equal the
/// log line of the same iteration, and the last row meets the convergence tolerances.
#[test]
fn result_history_matches_the_iteration_log() {
    let dir = scratch("history");
    let out = dir.join("result.json");
    let p = problem("brachistochrone");
    let o = ascent(&["solve", p.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let history = r["history"].as_array().unwrap();
    assert_eq!(history.len() as f64, number(&r, "iterations") + 1.0);
    let log = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<Vec<&str>> = log
        .lines()
        .map(|l| l.split_whitespace().collect::<Vec<_>>())
        .filter(|w| w.len() >= 9 && w[0].parse::<usize>().is_ok() && w[1].parse::<f64>().is_ok())
        .collect();
    assert_eq!(lines.len(), history.len(), "{log}");
    let mut predicted = 0;
    for (row, words) in history.iter().zip(&lines).skip(1) {
        let flags = words.get(9).copied().unwrap_or("");
        let flag = |key: &str| row[key].as_bool().unwrap();
        assert_eq!(
            flag("second_order_correction"),
            flags.contains('s'),
            "{words:?}"
        );
        assert_eq!(flag("elastic"), flags.contains('e'), "{words:?}");
        assert_eq!(flag("lagrangian_hessian"), flags.contains('x'), "{words:?}");
        assert_eq!(flag("speculative_qp"), flags.contains('c'), "{words:?}");
        assert_eq!(
            flag("predicted_active_set"),
            flags.contains('a'),
            "{words:?}"
        );
        assert_eq!(
            row["qp_iterations"].as_u64().unwrap(),
            words[7].parse::<u64>().unwrap()
        );
        let alpha: f64 = words[5].parse().unwrap();
        assert!((number(row, "step_length") - alpha).abs() <= 1e-2 * alpha);
        predicted += usize::from(flag("predicted_active_set"));
    }
    assert!(
        predicted > 0,
        "brachistochrone's settled QPs are solved on the prediction"
    );
    let last = history.last().unwrap();
    assert!(number(last, "stationarity") < 1e-8 && number(last, "constraint_violation") < 1e-8);
}

#[test]
fn bryson_denham_reaches_four() {
    let (code, r) = solve("bryson-denham", &[]);
    assert_eq!(code, 0);
    let j = number(&r, "objective");
    assert!((j - 4.0).abs() < 2e-3, "J = {j}, published 4");
}

#[test]
fn bryson_denham_seeded_rounds_solve_the_first_qp_without_clarabel() {
    // The file's seeded_qp_rounds (30) revises the first QP's seeded working set one change
    // per round; with 1 (the seed as it is) the QP goes to Clarabel. The two solvers of the
    // same QP must agree, and the state constraint x <= 1/9 must hold at the nodes.
    let (code, revised) = solve("bryson-denham", &[]);
    assert_eq!(code, 0);
    let clarabel = solve_edited("bryson-denham", "seed-as-it-is", |file| {
        file["solver"]["seeded_qp_rounds"] = Value::from(1);
    });
    let first_qp = |r: &Value| number(&r["history"][1], "qp_iterations");
    assert_eq!(first_qp(&revised), 0.0, "solved on the revised seed");
    assert!(first_qp(&clarabel) > 0.0, "solved by Clarabel");
    let (a, b) = (
        number(&revised, "objective"),
        number(&clarabel, "objective"),
    );
    assert!(
        (a - b).abs() < 1e-10 * b,
        "J = {a} on the revised seed, {b} by Clarabel"
    );
    assert!((a - 4.0).abs() < 2e-3, "J = {a}, published 4");
    for node in revised["nodes"]["states"].as_array().unwrap() {
        let x = node[0].as_f64().unwrap();
        assert!(x <= 1.0 / 9.0 + 1e-12, "x = {x} above 1/9");
    }
}

#[test]
fn orbit_raising_reaches_the_published_radius() {
    let (code, r) = solve("orbit-raising", &[]);
    assert_eq!(code, 0);
    assert_eq!(r["sense"], "maximize");
    let rf = number(&r, "objective");
    assert!(
        (rf - 1.5252777).abs() < 1e-3,
        "r(tf) = {rf}, published 1.5252777"
    );
}

#[test]
fn hypersensitive_reaches_the_published_cost() {
    let (code, r) = solve("hypersensitive", &[]);
    assert_eq!(code, 0);
    let j = number(&r, "objective");
    assert!((j - 1.3308).abs() < 1e-3, "J = {j}, published 1.3308");
}

#[test]
fn minimum_time_to_climb_is_within_one_percent_of_the_published_range() {
    let (code, r) = solve("min-time-to-climb", &[]);
    assert_eq!(code, 0);
    let tf = number(&r, "final_time");
    // Published 320.25 s (GPOPS-II) to 321.11 s (PSOPT); the issue allows 1 %.
    assert!(tf > 320.25 * 0.99 && tf < 321.11 * 1.01, "tf = {tf} s");
    let last = r["nodes"]["states"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .clone();
    assert!((last[0].as_f64().unwrap() - 65_600.0).abs() < 1e-3);
}

#[test]
fn goddard_reaches_the_published_altitude() {
    // The singular arc keeps the stage regularization active to the end; the steps with
    // the Lagrangian Hessian on the predicted active set converge to the optimum IPOPT
    // finds on the same transcription (1.012836514, validation/reference/
    // benchmark-optima.md); with the regularized QPs only, the solve stopped at the
    // acceptable level 4.8e-6 below it after a linear tail.
    let (code, r) = solve("goddard", &[]);
    assert_eq!(code, 0, "status {}", r["status"]);
    assert_eq!(r["status"], "Converged");
    let hf = number(&r, "objective");
    assert!(
        (hf - 1.01283).abs() < 1e-4,
        "h(tf) = {hf}, published 1.01283"
    );
    assert!(
        (hf - 1.012836514).abs() < 1e-6 * 1.012836514,
        "h(tf) = {hf}, IPOPT on the same transcription 1.012836514"
    );
    // Issue 5's goal: no more SQP iterations than IPOPT on the same transcription (22 in
    // the measurement, 26 with validation/peers/casadi on this file); the inertia
    // correction of the Lagrangian Hessian's QP (docs/sqp.md) takes it from 27 to 15
    let iterations = number(&r, "iterations");
    assert!(
        iterations <= 22.0,
        "{iterations} SQP iterations, IPOPT 22-26"
    );
    let history = r["history"].as_array().unwrap();
    assert!(history.iter().any(|h| h["lagrangian_hessian"] == true));
    // some of those steps were inertia-corrected (a shift delta > 0 in their regularization)
    assert!(history
        .iter()
        .any(|h| h["lagrangian_hessian"] == true && number(h, "regularization") > 0.0));
    // the last step is Newton's: its KKT error is quadratic in the one before
    let error = |h: &Value| number(h, "constraint_violation").max(number(h, "stationarity"));
    let (before, last) = (&history[history.len() - 2], &history[history.len() - 1]);
    assert!(
        error(last) <= 10.0 * error(before).powi(2),
        "{} after {}",
        error(last),
        error(before)
    );
}

/// The result JSON without its timing.
fn without_timing(mut r: Value) -> Value {
    r.as_object_mut().unwrap().remove("solve_seconds");
    r
}

/// The path of the first entry where `a` and `b` differ, with both values.
fn first_difference(a: &Value, b: &Value, path: &str) -> Option<String> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) if x.len() == y.len() => x
            .iter()
            .find_map(|(k, v)| first_difference(v, y.get(k)?, &format!("{path}.{k}"))),
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (v, w))| first_difference(v, w, &format!("{path}[{i}]"))),
        _ => (a != b).then(|| format!("{path}: {a} against {b}")),
    }
}

#[test]
fn speculative_qp_solves_change_no_number() {
    // Four of min-time-to-climb's iterations follow QPs that Clarabel solved, and their
    // predicted active sets fail: with qp_speculation (the default) those QPs' Clarabel
    // solves start on the pool's second thread while the predictions are tried. The answers
    // must be the serial ones bit for bit (JSON numbers printed in full), only the flag
    // differs.
    let (code, on) = solve("min-time-to-climb", &[]);
    assert_eq!(code, 0);
    let off = solve_edited("min-time-to-climb", "serial-qp", |file| {
        file["solver"]["qp_speculation"] = Value::Bool(false);
    });
    let used = |r: &Value| {
        r["history"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|h| h["speculative_qp"] == true)
            .count()
    };
    assert_eq!(used(&off), 0);
    // the binary speculates only on a pool of two or more threads (rayon's size: its
    // RAYON_NUM_THREADS, else the machine's parallelism)
    let pool = std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        .filter(|&n| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if pool >= 2 {
        assert!(used(&on) >= 2, "{} speculative QP solves used", used(&on));
    }
    let mut on = without_timing(on);
    for h in on["history"].as_array_mut().unwrap() {
        h["speculative_qp"] = Value::Bool(false);
    }
    let off = without_timing(off);
    assert_eq!(first_difference(&on, &off, "result"), None);
    assert_eq!(on, off);
}

#[test]
fn iteration_limit_gives_its_exit_code_and_still_writes_the_result() {
    let dir = scratch("limit");
    let text = std::fs::read_to_string(problem("orbit-raising"))
        .unwrap()
        .replace("\"max_iterations\": 300", "\"max_iterations\": 3");
    let p = dir.join("limited.json");
    std::fs::write(&p, text).unwrap();
    let out = dir.join("limited.result.json");
    let o = ascent(&["solve", p.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(4));
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(r["status"], "MaxIterations");
    assert_eq!(r["converged"], false);
    assert_eq!(r["iterations"], 3);
    // The atomic write leaves no temporary file behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn check_prints_the_dimensions() {
    let p = problem("min-time-to-climb");
    let o = ascent(&["check", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("states:      4"), "{s}");
    assert!(s.contains("controls:    1"), "{s}");
    assert!(s.contains("5 1-D, 1 2-D"), "{s}");
    assert!(s.contains("50 intervals"), "{s}");
    assert!(
        s.contains("solver:      Exact Hessian, FilterLineSearch, at most"),
        "{s}"
    );
    assert!(s.contains("QP refinement on"), "{s}");
    assert!(s.contains("QP active-set prediction on"), "{s}");
    assert!(s.contains("exact-Hessian try on the prediction on"), "{s}");
}

#[test]
fn check_names_the_line_search_of_the_file() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/ssto-min-fuel.json");
    let o = ascent(&["check", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("FilterLineSearch, at most 500 iterations"),
        "{s}"
    );
    assert!(s.contains("QP refinement on"), "{s}");
}

/// Serial, parallel and automatic interval passes give the same result file bit for bit
/// (JSON numbers printed in full; only the timing differs), on a compiled problem file with
/// tables (min-time-to-climb) and on the built-in vehicle (SSTO minimum time), also with a
/// one-thread rayon pool.
#[test]
fn serial_and_parallel_intervals_give_the_same_results_bit_for_bit() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for file in [
        root.join("problems/benchmarks/min-time-to-climb.json"),
        root.join("problems/ssto-min-time.json"),
    ] {
        let stem = file.file_stem().unwrap().to_string_lossy().to_string();
        let dir = scratch(&format!("parallel-{stem}"));
        let mut results = Vec::new();
        for (variant, parallel, threads) in [
            ("auto", None, None),
            ("serial", Some(false), None),
            ("parallel", Some(true), None),
            ("one-thread", Some(true), Some("1")),
        ] {
            let mut p: Value =
                serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
            // a vehicle parameter file is relative to the problem file
            if let Some(v) = p["model"]["parameters"].as_str() {
                let full = file.parent().unwrap().join(v);
                p["model"]["parameters"] = Value::from(full.to_str().unwrap());
            }
            if let Some(on) = parallel {
                p["transcription"]["parallel"] = Value::Bool(on);
            }
            let input = dir.join(format!("{variant}.json"));
            std::fs::write(&input, serde_json::to_string(&p).unwrap()).unwrap();
            let out = dir.join(format!("{variant}.result.json"));
            let mut command = Command::new(env!("CARGO_BIN_EXE_ascent"));
            command.args([
                "solve",
                input.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
            ]);
            if let Some(n) = threads {
                command.env("RAYON_NUM_THREADS", n);
            }
            let o = command.output().unwrap();
            assert_eq!(o.status.code(), Some(0), "{stem} {variant}");
            let r: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
            let mut r = without_timing(r);
            // the speculative Clarabel solve runs only on a pool of two threads; its flag is
            // the one column allowed to differ
            for h in r["history"].as_array_mut().unwrap() {
                h["speculative_qp"] = Value::Bool(false);
            }
            r["problem"] = Value::from(stem.as_str());
            results.push((variant, r));
        }
        let (_, first) = &results[0];
        for (variant, r) in &results[1..] {
            assert_eq!(
                first_difference(first, r, "result"),
                None,
                "{stem}: auto against {variant}"
            );
        }
    }
}
