//! `model.static_parameters`: names usable in every expression (checked against hand-written
//! values and derivatives), the example files solved to their known optima, the result file
//! and a result guess carrying the parameters, and every kind of bad input naming its field.

use std::path::{Path, PathBuf};

use ascent_problem::{
    compile_problem, load_problem, parse_problem_file, write_result, CompiledProblem, InputError,
    ResultFile,
};
use ascent_shooting::{solve, InitialGuess, OcpModel};
use num_dual::{first_derivative, Dual64};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/examples")
}

fn compile(text: &str) -> Result<CompiledProblem, InputError> {
    let file = parse_problem_file(text)?;
    compile_problem(&file, Path::new("."))
}

/// Uses the parameters a (m) and b (1) in the dynamics, a definition, the Mayer term, the
/// integrand, a path and a boundary constraint.
const EVERYWHERE: &str = r#"{
  "model": {
    "constants": {"c": 3},
    "states": [{"name": "x", "unit": "m"}],
    "controls": [{"name": "u", "unit": "m/s"}],
    "static_parameters": [
      {"name": "a", "unit": "m", "lower": -2, "upper": 4, "guess": 0.5},
      {"name": "b", "unit": "1", "lower": 0.1}
    ],
    "definitions": [{"name": "d", "expr": "a * u + b * t"}],
    "dynamics": {"x": "d - b * x"}
  },
  "initial": {"x": 0},
  "final_time": 2,
  "objective": {"minimize": "a^2 * final(x) + b * tf + integral(u^2 + a * x)"},
  "path_constraints": [{"expr": "x - a * b", "upper": 10}],
  "boundary_constraints": [{"expr": "final(x) + initial(x) * b - a", "lower": 0, "upper": 0}]
}"#;

#[test]
fn parameters_are_usable_in_every_expression() {
    let p = compile(EVERYWHERE).unwrap();
    let m = &p.problem.model;
    assert_eq!(m.parameter_dim(), 2);
    assert_eq!(p.parameters[0].name, "a");
    assert_eq!(p.parameters[1].unit, "1");
    let (t, x, u, a, b): (f64, f64, f64, f64, f64) = (0.3, 0.7, -0.4, 1.3, 0.6);
    let mut dx = [0.0f64];
    m.dynamics(t, &[x], &[u], &[a, b], &mut dx).unwrap();
    assert!((dx[0] - (a * u + b * t - b * x)).abs() < 1e-15, "{dx:?}");
    let l = m.running_cost(t, &[x], &[u], &[a, b]);
    assert!((l - (u * u + a * x)).abs() < 1e-15, "{l}");
    let (x0, xf, tf): (f64, f64, f64) = (0.2, 0.9, 2.0);
    let mayer = m.mayer_cost(&[x0], &[xf], tf, &[a, b]);
    assert!((mayer - (a * a * xf + b * tf)).abs() < 1e-15, "{mayer}");
    let mut c = [0.0f64];
    m.path_constraints(t, &[x], &[u], &[a, b], &mut c);
    assert!((c[0] - (x - a * b)).abs() < 1e-15);
    m.boundary_constraints(&[x0], &[xf], tf, &[a, b], &mut c);
    assert!((c[0] - (xf + x0 * b - a)).abs() < 1e-15);
    // exact derivatives with respect to a parameter (Dual64 against the closed form)
    let (_, d) = first_derivative(
        |z: Dual64| {
            let mut dx = [Dual64::from(0.0)];
            m.dynamics(
                Dual64::from(t),
                &[Dual64::from(x)],
                &[Dual64::from(u)],
                &[Dual64::from(a), z],
                &mut dx,
            )
            .unwrap();
            dx[0]
        },
        b,
    );
    assert!((d - (t - x)).abs() < 1e-15, "d/db = {d}");
    let (_, d) = first_derivative(
        |z: Dual64| {
            m.mayer_cost(
                &[Dual64::from(x0)],
                &[Dual64::from(xf)],
                Dual64::from(tf),
                &[z, Dual64::from(b)],
            )
        },
        a,
    );
    assert!((d - 2.0 * a * xf).abs() < 1e-15, "d/da = {d}");
    // bounds, scales (default max(|lower|, |upper|) with both bounds finite, else 1), guess
    let bounds = &p.problem.bounds.parameter;
    assert_eq!(bounds.lower, vec![-2.0, 0.1]);
    assert_eq!(bounds.upper, vec![4.0, f64::INFINITY]);
    assert_eq!(p.problem.scaling.parameter, vec![4.0, 1.0]);
    // a given guess, and the default for b: 0 clipped into [0.1, inf)
    assert_eq!(p.guess.parameters(), &[0.5, 0.1]);
}

fn solved(name: &str) -> (CompiledProblem, ascent_shooting::OcpSolution) {
    let mut p = load_problem(&examples().join(name)).unwrap();
    p.options.sqp.verbosity = 0;
    let sol = solve(&p.problem, &p.guess, &p.options, None).unwrap();
    eprintln!(
        "{name}: {:?}, objective {:.15e}, parameters {:?}, {} iterations",
        sol.status, sol.objective, sol.parameters, sol.iterations
    );
    (p, sol)
}

#[test]
fn the_static_parameter_example_reaches_the_analytic_optimum() {
    let (p, sol) = solved("static-parameter.json");
    assert_eq!(sol.status, ascent_sqp::SqpStatus::Converged);
    assert_eq!(p.options.transcription.intervals, 20);
    // J(p) = p^2 + (1 - p)^2: p* = 1/2, J* = 1/2
    assert!(
        (sol.parameters[0] - 0.5).abs() < 1e-6,
        "p* = {:?}",
        sol.parameters
    );
    assert!((sol.objective - 0.5).abs() < 1e-6, "J* = {}", sol.objective);
}

#[test]
fn the_parameter_estimation_example_recovers_the_rate() {
    let (p, sol) = solved("parameter-estimation.json");
    assert_eq!(sol.status, ascent_sqp::SqpStatus::Converged);
    assert_eq!(p.problem.model.control_dim(), 0);
    assert!(
        (sol.parameters[0] - 0.7).abs() < 1e-6,
        "k* = {:?}",
        sol.parameters
    );
}

#[test]
fn the_result_file_reports_the_parameters_and_a_result_guess_reuses_them() {
    let (p, sol) = solved("static-parameter.json");
    let result = ResultFile::new(&p, &sol);
    let value = result.static_parameters["p"].unwrap();
    assert_eq!(value, sol.parameters[0]);
    assert_eq!(result.static_parameter_units[0].unit, "m/s");
    assert_eq!(result.multipliers.parameter_costates.len(), 20);
    let dir = std::env::temp_dir().join(format!("ascent-problem-static-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    write_result(&dir.join("r.json"), &result).unwrap();
    let text = std::fs::read_to_string(dir.join("r.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["static_parameters"]["p"].as_f64(), Some(value));
    // a result guess takes the parameter from the result file when the file gives none
    let problem = std::fs::read_to_string(examples().join("static-parameter.json"))
        .unwrap()
        .replace(", \"guess\": 0 }", " }")
        .replace(
            "\"guess\": { \"controls\": { \"u\": 0 } }",
            "\"guess\": { \"method\": \"result\", \"file\": \"r.json\" }",
        );
    let q = compile_problem(&parse_problem_file(&problem).unwrap(), &dir).unwrap();
    let InitialGuess::Trajectory { parameters, .. } = &q.guess else {
        panic!("expected a trajectory guess, got {:?}", q.guess)
    };
    assert_eq!(parameters, &vec![value]);
    // an explicit guess wins
    let explicit = problem.replace("\"scale\": 1 }", "\"scale\": 1, \"guess\": 2 }");
    let q = compile_problem(&parse_problem_file(&explicit).unwrap(), &dir).unwrap();
    assert_eq!(q.guess.parameters(), &[2.0]);
}

/// Replaces `from` (which must occur) in EVERYWHERE by `to` and expects an error at `path`
/// whose message contains every needle.
fn expect(from: &str, to: &str, path: &str, needles: &[&str]) {
    assert!(EVERYWHERE.contains(from), "'{from}' not in the file");
    let e = compile(&EVERYWHERE.replacen(from, to, 1)).expect_err("bad input must fail");
    assert_eq!(e.path, path, "{e}");
    for n in needles {
        assert!(e.message.contains(n), "'{n}' not in: {e}");
    }
}

#[test]
fn bad_static_parameters_name_the_field_and_the_fix() {
    compile(EVERYWHERE).unwrap();
    expect(
        "\"lower\": 0.1",
        "\"lowr\": 0.1",
        "model.static_parameters[1].lowr",
        &["unknown field `lowr`", "remove the key"],
    );
    expect(
        "{\"name\": \"b\", \"unit\": \"1\",",
        "{\"name\": \"b\",",
        "model.static_parameters[1]",
        &["missing field `unit`"],
    );
    expect(
        "{\"name\": \"b\",",
        "{\"name\": \"a\",",
        "model.static_parameters[1].name",
        &["'a' is already defined at model.static_parameters[0].name"],
    );
    expect(
        "{\"name\": \"b\",",
        "{\"name\": \"x\",",
        "model.static_parameters[1].name",
        &["already defined at model.states[0].name"],
    );
    expect(
        "{\"name\": \"b\",",
        "{\"name\": \"c\",",
        "model.static_parameters[1].name",
        &["already defined at model.constants.c"],
    );
    expect(
        "[{\"name\": \"d\",",
        "[{\"name\": \"a\",",
        "model.definitions[0].name",
        &["already defined at model.static_parameters[0].name"],
    );
    expect(
        "{\"name\": \"b\",",
        "{\"name\": \"tf\",",
        "model.static_parameters[1].name",
        &["reserved"],
    );
    expect(
        "\"lower\": -2, \"upper\": 4",
        "\"lower\": 4, \"upper\": -2",
        "model.static_parameters[0]",
        &["lower bound 4 exceeds upper bound -2"],
    );
    expect(
        "\"guess\": 0.5",
        "\"guess\": 7",
        "model.static_parameters[0].guess",
        &["= 7 lies outside the bounds [-2, 4]", "'a'"],
    );
    expect(
        "\"lower\": 0.1",
        "\"lower\": 0.1, \"scale\": 0",
        "model.static_parameters[1].scale",
        &["> 0"],
    );
    expect(
        "\"lower\": 0.1",
        "\"lower\": \"small\"",
        "model.static_parameters[1].lower",
        &["invalid type"],
    );
    expect(
        "\"minimize\": \"a^2",
        "\"minimize\": \"final(a)^2",
        "objective.minimize",
        &["'a' is a static parameter", "write a instead of final(a)"],
    );
    expect(
        "\"x\": \"d - b * x\"",
        "\"x\": \"d - bb * x\"",
        "model.dynamics.x",
        &[
            "unknown name 'bb'",
            "defined names are t, x, u, a, b, d, c, pi",
        ],
    );
}

#[test]
fn nan_values_are_rejected_with_their_field() {
    for key in ["lower", "upper", "guess"] {
        let mut file = parse_problem_file(EVERYWHERE).unwrap();
        let spec = &mut file.model.static_parameters[0];
        match key {
            "lower" => spec.lower = Some(f64::NAN),
            "upper" => spec.upper = Some(f64::NAN),
            _ => spec.guess = Some(f64::NAN),
        }
        let e = compile_problem(&file, Path::new(".")).unwrap_err();
        assert_eq!(e.path, format!("model.static_parameters[0].{key}"), "{e}");
        assert!(e.message.contains("NaN"), "{e}");
    }
}

#[test]
fn the_builtin_vehicle_takes_no_static_parameters() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems");
    let text = std::fs::read_to_string(dir.join("ssto-min-fuel.json"))
        .unwrap()
        .replacen(
            "\"controls\": [",
            "\"static_parameters\": [{\"name\": \"k\", \"unit\": \"1\"}], \"controls\": [",
            1,
        );
    let file = parse_problem_file(&text).unwrap();
    let e = compile_problem(&file, &dir).unwrap_err();
    assert_eq!(e.path, "model.static_parameters");
    assert!(e.message.contains("takes no static parameters"), "{e}");
}
