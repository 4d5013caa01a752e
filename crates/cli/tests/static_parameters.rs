//! The static-parameter examples of problems/examples/ solved through the `ascent` binary,
//! checked against their known optima, and a bad `model.static_parameters` entry.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

mod common;

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../problems/examples")
        .join(format!("{name}.json"))
}

fn scratch(test: &str) -> PathBuf {
    common::scratch("cli-static", test)
}

/// Solves `problem`; returns (exit code, stdout, result JSON if written).
fn solve(test: &str, problem: &Path) -> (i32, String, String, Option<Value>) {
    let out = scratch(test).join("result.json");
    let o = Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args([
            "solve",
            problem.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .output()
        .expect("run the ascent binary");
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    eprintln!("{stdout}");
    let result = std::fs::read_to_string(&out)
        .ok()
        .map(|t| serde_json::from_str(&t).unwrap());
    (o.status.code().unwrap(), stdout, stderr, result)
}

#[test]
fn static_parameter_example_reaches_p_one_half() {
    let (code, stdout, _, r) = solve("analytic", &example("static-parameter"));
    assert_eq!(code, 0);
    let r = r.expect("the result file is written");
    assert_eq!(r["status"], "Converged");
    // J(p) = p^2 + (1 - p)^2: p* = 1/2, J* = 1/2
    let p = r["static_parameters"]["p"].as_f64().unwrap();
    let j = r["objective"].as_f64().unwrap();
    assert!((p - 0.5).abs() < 1e-6, "p* = {p}");
    assert!((j - 0.5).abs() < 1e-6, "J* = {j}");
    assert_eq!(r["static_parameter_units"][0]["unit"], "m/s");
    assert_eq!(
        r["multipliers"]["parameter_costates"]
            .as_array()
            .unwrap()
            .len(),
        20
    );
    assert!(stdout.contains(", p = 0.5"), "{stdout}");
}

#[test]
fn parameter_estimation_example_recovers_k() {
    let (code, _, _, r) = solve("estimation", &example("parameter-estimation"));
    assert_eq!(code, 0);
    let r = r.expect("the result file is written");
    let k = r["static_parameters"]["k"].as_f64().unwrap();
    assert!((k - 0.7).abs() < 1e-6, "k* = {k}");
    assert_eq!(r["controls"].as_array().unwrap().len(), 0);
}

#[test]
fn problems_without_parameters_report_none() {
    let p =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/benchmarks/bryson-denham.json");
    let (code, _, _, r) = solve("none", &p);
    assert_eq!(code, 0);
    let r = r.unwrap();
    assert_eq!(r["static_parameters"], serde_json::json!({}));
}

#[test]
fn a_guess_outside_the_bounds_is_bad_input() {
    let text = std::fs::read_to_string(example("static-parameter"))
        .unwrap()
        .replace("\"guess\": 0 }", "\"guess\": 11 }");
    assert!(text.contains("\"guess\": 11"));
    let p = scratch("bad-problem").join("problem.json");
    std::fs::write(&p, text).unwrap();
    let (code, _, stderr, r) = solve("bad", &p);
    assert_eq!(code, 2);
    assert!(r.is_none(), "no result for bad input");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{stderr}");
    assert!(
        lines[0].contains("model.static_parameters[0].guess")
            && lines[0].contains("outside the bounds [-10, 10]"),
        "{stderr}"
    );
}

/// `ascent check` counts the parameter copies: N = 20 intervals, one state, one
/// piecewise-constant control and one parameter give 21 + 20 + 21 = 62 variables and
/// 20 continuity + 20 chain rows = 40 constraints.
#[test]
fn check_counts_the_parameter_copies() {
    let o = Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args(["check", example("static-parameter").to_str().unwrap()])
        .output()
        .expect("run the ascent binary");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{stdout}");
    assert!(
        stdout.contains("static parameters: 1 (p [m/s])"),
        "{stdout}"
    );
    assert!(stdout.contains("NLP: 62 variables"), "{stdout}");
    assert!(stdout.contains(", 40 constraints"), "{stdout}");
}
