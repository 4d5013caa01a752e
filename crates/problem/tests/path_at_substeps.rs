//! The `transcription.path_at_substeps` key: the Bryson-Denham problem (x <= 1/9 as a path
//! constraint; published optimum J = 4 / (9 l) = 4, Bryson and Ho 1975, section 3.11) holds
//! the constraint at every RK4 sub-step point with the key, and an adaptive integrator with the
//! key is rejected naming the field.

use std::path::Path;

use ascent_problem::{compile_problem, parse_problem_file};
use ascent_shooting::{solve, ControlParameterization};
use ascent_sqp::SqpStatus;

const L: f64 = 1.0 / 9.0;

fn file(transcription: &str) -> String {
    format!(
        r#"{{
  "name": "bryson-denham-path",
  "model": {{
    "states": [{{ "name": "x", "unit": "1" }}, {{ "name": "v", "unit": "1" }}],
    "controls": [{{ "name": "u", "unit": "1" }}],
    "dynamics": {{ "x": "v", "v": "u" }}
  }},
  "initial": {{ "x": 0, "v": 1 }},
  "final": {{ "x": 0, "v": -1 }},
  "final_time": 1,
  "path_constraints": [{{ "expr": "x", "upper": 0.1111111111111111 }}],
  "objective": {{ "minimize": "0.5 * integral(u^2)" }},
  "solver": {{ "dense_samples_per_interval": 4 }},
  "transcription": {transcription}
}}"#
    )
}

/// The largest x of the dense re-integration (its samples include the nodes and, with 4
/// samples per interval, the RK4 sub-step points).
fn largest_x(sol: &ascent_shooting::OcpSolution) -> f64 {
    sol.dense
        .states
        .iter()
        .map(|s| s[0])
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Objective and the largest x of the dense re-integration at the nodes and sub-step points.
fn solve_file(transcription: &str) -> (f64, f64) {
    let parsed = parse_problem_file(&file(transcription)).unwrap();
    let compiled = compile_problem(&parsed, Path::new(".")).unwrap();
    let t = &compiled.options.transcription;
    assert_eq!(t.controls, ControlParameterization::PiecewiseLinear);
    let sol = solve(&compiled.problem, &compiled.guess, &compiled.options, None).unwrap();
    assert_eq!(sol.status, SqpStatus::Converged, "{}", sol.message);
    assert_eq!(sol.dense.times.len(), 10 * 4 + 1);
    let max_x = largest_x(&sol);
    (sol.objective, max_x)
}

#[test]
fn path_at_substeps_key_enforces_the_constraint_between_nodes() {
    let base = r#"{ "intervals": 10, "controls": "linear", "steps": 4"#;
    let parsed = parse_problem_file(&file(&format!("{base} }}"))).unwrap();
    assert!(!parsed.transcription.path_at_substeps, "default is false");
    let (j_nodes, max_nodes) = solve_file(&format!("{base}, \"path_at_substeps\": false }}"));
    let (j_sub, max_sub) = solve_file(&format!("{base}, \"path_at_substeps\": true }}"));
    eprintln!("nodes only: J {j_nodes:.8}, max x {max_nodes:.8}; sub-steps: J {j_sub:.8}, max x {max_sub:.8}");
    assert!(max_nodes > L + 1e-6, "max x {max_nodes}");
    assert!(max_sub <= L + 1e-6, "max x {max_sub}");
    assert!(j_sub >= j_nodes - 1e-9);
    for j in [j_nodes, j_sub] {
        assert!((j - 4.0).abs() < 2e-2, "objective {j} vs 4");
    }
}

#[test]
fn path_at_substeps_needs_rk4() {
    let parsed = parse_problem_file(&file(
        r#"{ "integrator": "dopri5", "path_at_substeps": true }"#,
    ))
    .unwrap();
    let e = compile_problem(&parsed, Path::new(".")).err().unwrap();
    assert_eq!(e.path, "transcription.path_at_substeps", "{e}");
    assert!(e.message.contains("rk4"), "{e}");
    let parsed = parse_problem_file(&file(r#"{ "path_at_substeps": "yes" }"#));
    assert!(parsed.is_err(), "a non-boolean value must be rejected");
}

/// With phases the key holds in every phase: Bryson-Denham in two phases of 5 intervals
/// (0.5 each, joined continuously) with piecewise-constant controls is the one-phase NLP of
/// 10 intervals with one node duplicated, and reaches its optimum with x <= 1/9 at every
/// node and sub-step point.
#[test]
fn path_at_substeps_holds_in_every_phase() {
    let transcription =
        r#"{ "intervals": 10, "controls": "constant", "steps": 4, "path_at_substeps": true }"#;
    let one = file(transcription);
    let phased = one.replace("\"final_time\": 1,", "").replace(
        "\"transcription\":",
        r#""phases": [{"name": "first half", "duration": 0.5, "intervals": 5},
                      {"name": "second half", "duration": 0.5, "intervals": 5}],
  "transcription":"#,
    );
    assert!(phased.contains("phases") && !phased.contains("final_time"));
    let mut results = Vec::new();
    for text in [&one, &phased] {
        let parsed = parse_problem_file(text).unwrap();
        let compiled = compile_problem(&parsed, Path::new(".")).unwrap();
        let sol = solve(&compiled.problem, &compiled.guess, &compiled.options, None).unwrap();
        assert_eq!(sol.status, SqpStatus::Converged, "{}", sol.message);
        let max_x = largest_x(&sol);
        assert!(max_x <= L + 1e-6, "max x {max_x}");
        results.push(sol.objective);
    }
    assert!(
        (results[0] - results[1]).abs() < 1e-7,
        "one phase {} against two {}",
        results[0],
        results[1]
    );
    // without the key the two-phase solution overshoots between nodes
    let parsed = parse_problem_file(
        &phased.replace("\"path_at_substeps\": true", "\"path_at_substeps\": false"),
    )
    .unwrap();
    let compiled = compile_problem(&parsed, Path::new(".")).unwrap();
    let sol = solve(&compiled.problem, &compiled.guess, &compiled.options, None).unwrap();
    let max_x = largest_x(&sol);
    assert!(max_x > L + 1e-6, "max x {max_x}");
}
