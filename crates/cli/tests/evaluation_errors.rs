//! Evaluation errors name their cause (docs/cli.md, "Evaluation errors"): a model value that
//! is not finite is reported with the expression's path in the file, the first definition
//! that is not finite there, the shooting interval, the time and the states and controls by
//! name with their values; `check` finds it at the guess before any solve; a result file of
//! a point never evaluated has null, not 0, for what was never computed.

use std::path::PathBuf;

use serde_json::Value;

mod common;
use common::ascent;

fn scratch(test: &str) -> PathBuf {
    common::scratch("evaluation", test)
}

/// A rocket-like model whose definition `q` is `definition`, a path constraint `path`; at
/// the guess h = 1, v = 0, m = 1 (the initial state) and u = 0.5 (the control bounds' middle).
fn problem(definition: &str, path: &str) -> String {
    format!(
        r#"{{
  "model": {{
    "states": [{{"name": "h", "unit": "m"}}, {{"name": "v", "unit": "m/s"}}, {{"name": "m", "unit": "kg"}}],
    "controls": [{{"name": "u", "unit": "N", "lower": 0, "upper": 1}}],
    "definitions": [{{"name": "g", "expr": "9.81"}}, {{"name": "q", "expr": "{definition}"}}],
    "dynamics": {{"h": "v", "v": "u / m + q - g", "m": "-0.01 * u"}}
  }},
  "path_constraints": [{{"name": "load", "expr": "{path}", "upper": 10}}],
  "initial": {{"h": 1, "v": 0, "m": 1}}, "final": {{"h": 2}},
  "final_time": 1,
  "objective": {{"minimize": "integral(u^2)"}},
  "transcription": {{"intervals": 5}}
}}"#
    )
}

fn write(dir: &std::path::Path, text: &str) -> String {
    let p = dir.join("problem.json");
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// Division by zero, a zero divisor spelt `m - m` and the square root of a negative number
/// in a definition: each solve ends EvaluationError (exit code 8) with a message naming the
/// dynamics expression that used it, the definition, the interval, the time and the point.
#[test]
fn a_non_finite_definition_is_named_with_the_point_where_it_failed() {
    for (k, (expr, value)) in [
        ("1 / 0", "inf"),
        ("h / (m - m)", "inf"),
        ("sqrt(h - 2)", "NaN"),
    ]
    .into_iter()
    .enumerate()
    {
        let dir = scratch(&format!("definition-{k}"));
        let p = write(&dir, &problem(expr, "u"));
        let out = dir.join("result.json");
        let o = ascent(&["solve", &p, "-o", out.to_str().unwrap(), "-q"]);
        assert_eq!(o.status.code(), Some(8), "{expr}");
        let r: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        assert_eq!(r["status"], "EvaluationError");
        let m = r["message"].as_str().unwrap();
        for part in [
            "shooting interval 0 (t = 0 to 0.2)",
            &format!("model.dynamics.v = {value}"),
            &format!("model.definitions[1] 'q' = {value}"),
            "t = 0, h = 1, v = 0, m = 1",
            "controls u = 0.5",
        ] {
            assert!(m.contains(part), "{expr}: '{part}' not in: {m}");
        }
        // nothing was evaluated at a finite point: the measures are null, not 0
        let v = &r["violations"];
        for key in [
            "max_continuity_defect",
            "max_constraint_violation",
            "stationarity",
            "complementarity",
        ] {
            assert!(v[key].is_null(), "{expr}: {key} = {}", v[key]);
        }
    }
}

/// A path constraint that is not finite at the guess names its file path and name, the node
/// and the point.
#[test]
fn a_non_finite_path_constraint_is_named_with_its_node() {
    let dir = scratch("path");
    let p = write(&dir, &problem("0", "u / (h - 1)"));
    let out = dir.join("result.json");
    let o = ascent(&["solve", &p, "-o", out.to_str().unwrap(), "-q"]);
    assert_eq!(o.status.code(), Some(8));
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let m = r["message"].as_str().unwrap();
    assert!(
        m.contains("path_constraints[0] 'load' at node 0 (t = 0, h = 1, v = 0, m = 1; controls u = 0.5) is inf"),
        "{m}"
    );
}

/// `check` evaluates the model, constraints and objective at the guess: the same message,
/// exit code 8, before any solve; a file that is finite there passes with exit code 0.
#[test]
fn check_finds_a_non_finite_value_at_the_guess() {
    let dir = scratch("check");
    let p = write(&dir, &problem("sqrt(h - 2)", "u"));
    let o = ascent(&["check", &p]);
    assert_eq!(o.status.code(), Some(8));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(&p), "{err}");
    assert!(err.contains("at the initial guess"), "{err}");
    assert!(err.contains("model.definitions[1] 'q' = NaN"), "{err}");
    assert!(err.contains("t = 0, h = 1, v = 0, m = 1"), "{err}");

    let p = write(&dir, &problem("sqrt(h + 2)", "u"));
    let o = ascent(&["check", &p]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stdout)
        .contains("at the guess: the model, constraints and objective are finite"));
}

/// A user-model phase after a phase on the built-in vehicle names its own expression: the
/// coast of problems/examples/ssto-scramjet-rocket.json with dW/dt = sqrt(-W) (NaN for
/// every weight) is reported as `phases[1].dynamics.W = NaN` on the coast's first interval,
/// by `check` at the guess and by `solve`, not as the vehicle's rates (finite there).
#[test]
fn a_user_phase_after_the_vehicle_names_its_own_expression() {
    let dir = scratch("phase");
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let example = root.join("problems/examples/ssto-scramjet-rocket.json");
    let mut p: Value = serde_json::from_str(&std::fs::read_to_string(example).unwrap()).unwrap();
    assert_eq!(p["phases"][1]["name"], "coast");
    p["phases"][1]["dynamics"]["W"] = "sqrt(-W)".into();
    let vehicle = root.join("problems/vehicles/generic-hypersonic.json");
    p["phases"][0]["parameters"] = vehicle.to_str().unwrap().into();
    p.as_object_mut().unwrap().remove("$schema");
    let file = write(&dir, &p.to_string());
    let o = ascent(&["check", &file]);
    assert_eq!(o.status.code(), Some(8));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("phases[1].dynamics.W = NaN"), "{err}");
    assert!(!err.contains("the dynamics are not finite"), "{err}");

    let out = dir.join("result.json");
    let o = ascent(&["solve", &file, "-o", out.to_str().unwrap(), "-q"]);
    assert_eq!(o.status.code(), Some(8));
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let m = r["message"].as_str().unwrap();
    assert!(m.contains("phases[1].dynamics.W = NaN"), "{m}");
}
