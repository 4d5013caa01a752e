//! The solver statuses that end a solve without convergence, each driven by a small
//! constructed problem through the binary: the documented exit code (docs/cli.md), the status
//! and message in the result file, and the result file written all the same.

use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;

/// Solves `text` as a problem file; returns the exit code and the result file.
fn solve(test: &str, text: &str) -> (i32, Value) {
    let dir: PathBuf =
        std::env::temp_dir().join(format!("ascent-exit-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("problem.json");
    std::fs::write(&p, text).unwrap();
    let out = dir.join("result.json");
    let o = Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args(["solve", p.to_str().unwrap(), "-o", out.to_str().unwrap()])
        .output()
        .unwrap();
    let r: Value = serde_json::from_str(
        &std::fs::read_to_string(&out).expect("the result file is written whatever the status"),
    )
    .unwrap();
    assert_eq!(r["converged"], false, "{test}");
    (o.status.code().unwrap(), r)
}

/// x' = u with |u| <= 0.1 cannot take x from 0 to 1 in unit time: the least violation is
/// 0.9 (u = 0.1 throughout), where the elastic QP cannot reduce it further.
#[test]
fn an_unreachable_final_state_is_locally_infeasible_with_exit_code_6() {
    let (code, r) = solve(
        "infeasible",
        r#"{
          "model": {
            "states": [{"name": "x", "unit": "m"}],
            "controls": [{"name": "u", "unit": "m/s", "lower": -0.1, "upper": 0.1}],
            "dynamics": {"x": "u"}
          },
          "initial": {"x": 0}, "final": {"x": 1}, "final_time": 1,
          "objective": {"minimize": "integral(u^2)"},
          "transcription": {"intervals": 10}
        }"#,
    );
    assert_eq!(code, 6);
    assert_eq!(r["status"], "LocallyInfeasible");
    assert!(r["message"]
        .as_str()
        .unwrap()
        .contains("locally infeasible"));
    // the point of least violation: every control at its upper bound (the final node holds
    // its fixed value 1; the continuity defects carry the violation)
    for u in r["nodes"]["controls"].as_array().unwrap() {
        let u = u[0].as_f64().unwrap();
        assert!((u - 0.1).abs() < 1e-6, "u = {u}");
    }
    assert!(r["violations"]["max_continuity_defect"].as_f64().unwrap() > 1e-2);
}

/// sqrt(x - 2) at the guess x = 1: the first evaluation is not finite.
#[test]
fn a_non_finite_model_value_is_an_evaluation_error_with_exit_code_8() {
    let (code, r) = solve(
        "evaluation",
        r#"{
          "model": {
            "states": [{"name": "x", "unit": "1"}],
            "controls": [{"name": "u", "unit": "1"}],
            "dynamics": {"x": "u + sqrt(x - 2)"}
          },
          "initial": {"x": 1}, "final": {"x": 2}, "final_time": 1,
          "objective": {"minimize": "integral(u^2)"},
          "transcription": {"intervals": 5}
        }"#,
    );
    assert_eq!(code, 8);
    assert_eq!(r["status"], "EvaluationError");
    assert!(
        r["message"]
            .as_str()
            .unwrap()
            .contains("model.dynamics.x = NaN at t = 0, x = 1"),
        "{}",
        r["message"]
    );
}

/// x' = 1e150 u: a Jacobian entry of 1e150 next to entries of order 1. Clarabel's interior
/// point cannot make progress on the first QP (the plain one and, x being infeasible, the
/// elastic one) at full accuracy or at either relaxed tolerance, so the solve stops at the
/// guess with status QpFailed, whose message names every attempt.
#[test]
fn a_qp_that_clarabel_cannot_solve_is_qp_failed_with_exit_code_7() {
    let (code, r) = solve(
        "qp-failed",
        r#"{
          "model": {
            "states": [{"name": "x", "unit": "1"}],
            "controls": [{"name": "u", "unit": "1", "lower": -1, "upper": 1}],
            "dynamics": {"x": "1e150 * u"}
          },
          "initial": {"x": 0}, "final": {"x": 1}, "final_time": 1,
          "objective": {"minimize": "integral(u^2)"},
          "transcription": {"intervals": 3}
        }"#,
    );
    assert_eq!(code, 7);
    assert_eq!(r["status"], "QpFailed");
    let message = r["message"].as_str().unwrap();
    for attempt in [
        "Clarabel returned",
        "relaxed tolerance 1e-9",
        "relaxed tolerance 1e-6",
    ] {
        assert!(message.contains(attempt), "{attempt}: {message}");
    }
    assert_eq!(r["iterations"], 0);
}

/// A tolerance below what double precision reaches (1e-20) with the acceptable level at
/// 1e-6 for 3 iterates: the solve stops at the acceptable level.
#[test]
fn an_unreachable_tolerance_stops_at_the_acceptable_level_with_exit_code_3() {
    let (code, r) = solve(
        "acceptable",
        r#"{
          "model": {
            "states": [{"name": "x", "unit": "1"}],
            "controls": [{"name": "u", "unit": "1"}],
            "dynamics": {"x": "-x^3 + u"}
          },
          "initial": {"x": 1.5}, "final": {"x": 1}, "final_time": 5,
          "objective": {"minimize": "integral(0.5 * (x^2 + u^2))"},
          "transcription": {"intervals": 20},
          "solver": {"tolerance": 1e-20, "acceptable_tolerance": 1e-6, "acceptable_iterations": 3}
        }"#,
    );
    assert_eq!(code, 3);
    assert_eq!(r["status"], "AcceptableLevel");
    assert!(r["message"].as_str().unwrap().contains("acceptable level"));
    let v = &r["violations"];
    assert!(v["max_continuity_defect"].as_f64().unwrap() < 1e-6);
    assert!(v["stationarity"].as_f64().unwrap() < 1e-6);
}

/// SIGINT during a solve (gas-oil cracking: about 2 s per SQP iteration): the solve stops at
/// the start of its next iteration, writes its result with status Interrupted and the
/// current iterate, and exits with code 10.
#[cfg(unix)]
#[test]
fn an_interrupt_stops_the_solve_writes_the_result_and_exits_with_code_10() {
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    let dir = std::env::temp_dir().join(format!("ascent-exit-{}-interrupt", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("result.json");
    let problem = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../problems/benchmarks/gas-oil-cracking.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args([
            "solve",
            problem.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    // wait for the log line of iteration 1, then interrupt
    let mut log = BufReader::new(child.stderr.take().unwrap()).lines();
    let mut seen = Vec::new();
    for line in log.by_ref() {
        let line = line.unwrap();
        let first = line.split_whitespace().next().map(str::to_string);
        seen.push(line);
        if first.as_deref() == Some("1") {
            break;
        }
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    seen.extend(log.map(|l| l.unwrap()));
    let status = child.wait().unwrap();
    let log = seen.join("\n");
    assert_eq!(status.code(), Some(10), "{log}");
    assert!(
        log.contains("interrupt: stopping after the current iteration"),
        "{log}"
    );
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(r["status"], "Interrupted");
    assert_eq!(r["converged"], false);
    let iterations = r["iterations"].as_u64().unwrap();
    assert!((1..=3).contains(&iterations), "{iterations} iterations");
    assert_eq!(
        r["history"].as_array().unwrap().len() as u64,
        iterations + 1
    );
}
