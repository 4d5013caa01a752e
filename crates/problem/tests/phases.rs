//! Multi-phase problem files: the compiled problem solves to the analytic optimum of a
//! bang-bang problem with a state jump and a phase-only path constraint, and every kind of
//! bad phase input gives one error naming the field and the fix.

mod common;

use std::path::Path;

use ascent_problem::{compile_problem, parse_problem_file, CompiledProblem, InputError};
use ascent_shooting::{solve, FinalTime, OcpModel, OcpSolution};
use ascent_sqp::SqpStatus;

/// The double integrator from rest at x = 0 to rest at x = 1: u = a (a constant) in the
/// first phase, then u = -1; at the link v drops by `loss`. Its minimum time has the closed
/// form of `two_phase_minimum_time`.
const TWO_PHASE: &str = r#"{
  "model": {
    "constants": {"a": 1, "loss": 0.5},
    "states": [{"name": "x", "unit": "m"}, {"name": "v", "unit": "m/s"}],
    "controls": [{"name": "u", "unit": "m/s^2", "lower": -1, "upper": 1}],
    "dynamics": {"x": "v", "v": "u"}
  },
  "initial": {"x": 0, "v": 0},
  "final": {"x": 1, "v": 0},
  "time_unit": "s",
  "objective": {"minimize": "tf"},
  "transcription": {"intervals": 6},
  "phases": [
    {
      "name": "accelerate",
      "duration": {"lower": 0.1, "upper": 5, "guess": 1},
      "intervals": 8,
      "dynamics": {"v": "a"},
      "controls": {"u": {"lower": 0, "upper": 0}},
      "link": {"jump": {"v": "-loss"}}
    },
    {
      "name": "brake",
      "duration": {"lower": 0.1, "upper": 5, "guess": 1},
      "controls": {"u": {"lower": -1, "upper": -1}},
      "path_constraints": [{"name": "braking speed", "expr": "v", "lower": -0.01, "unit": "m/s"}]
    }
  ]
}"#;

fn compile(text: &str) -> Result<CompiledProblem, InputError> {
    let file = parse_problem_file(text)?;
    compile_problem(&file, Path::new("."))
}

/// Compiles and solves `text`, which must end Converged.
fn solve_converged(text: &str) -> OcpSolution {
    common::solve_converged(&compile(text).unwrap())
}

/// With acceleration a, then braking at 1 after losing `loss` of speed:
/// `(a D1)^2 / (2 a) + (a D1 - loss)^2 / 2 = 1` and `tf = D1 + a D1 - loss`.
fn two_phase_minimum_time(a: f64, loss: f64) -> (f64, f64) {
    // a (1 + a) / 2 D1^2 - a loss D1 + loss^2 / 2 - 1 = 0
    let (qa, qb, qc) = (a * (1.0 + a) / 2.0, -a * loss, loss * loss / 2.0 - 1.0);
    let d1 = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    (d1, d1 + a * d1 - loss)
}

#[test]
fn a_two_phase_file_reaches_the_analytic_minimum_time_with_its_constants_and_jump() {
    for (a, loss) in [(1.0, 0.5), (2.0, 0.25)] {
        let text = TWO_PHASE
            .replace("\"a\": 1", &format!("\"a\": {a}"))
            .replace("\"loss\": 0.5", &format!("\"loss\": {loss}"));
        let compiled = compile(&text).unwrap();
        let p = &compiled.problem;
        assert_eq!(p.phases.len(), 2);
        assert_eq!(p.phases[0].intervals, 8);
        // the second phase takes transcription.intervals
        assert_eq!(p.phases[1].intervals, 6);
        // the problem's path rows: the second phase's own constraint only
        assert_eq!(p.model.path_dim(), 1);
        assert!(matches!(p.final_time, FinalTime::Free { .. }));
        let solution = solve(p, &compiled.guess, &compiled.options, None).unwrap();
        assert_eq!(
            solution.status,
            SqpStatus::Converged,
            "{}",
            solution.message
        );
        let (d1, tf) = two_phase_minimum_time(a, loss);
        // RK4 integrates the quadratic arcs exactly: what is left is the solver's tolerance
        // (1e-8 on the scaled KKT conditions)
        assert!(
            (solution.final_time - tf).abs() < 1e-8,
            "tf {} vs {tf}",
            solution.final_time
        );
        assert!((solution.phases[0].times.1 - d1).abs() < 1e-8);
        // the jump: the second phase starts loss slower than the first ends
        let (end, start) = (solution.phases[0].nodes.1, solution.phases[1].nodes.0);
        let drop = solution.states[end][1] - solution.states[start][1];
        assert!((drop - loss).abs() < 1e-8, "drop {drop}");
        // the phase-only path constraint is not enforced in the first phase (its rows there
        // are 0 with infinite bounds) and holds in the second
        let values = compiled
            .problem
            .model
            .phases
            .iter()
            .map(|m| {
                let mut out = [0.0];
                m.path_constraints(0.0, &[0.0, -3.0], &[0.0], &[], &mut out);
                out[0]
            })
            .collect::<Vec<_>>();
        assert_eq!(values, [0.0, -3.0]);
    }
}

/// Replaces `from` (which must occur) by `to` in the two-phase file and expects an error at
/// `path` whose message contains every `needle`.
fn expect(from: &str, to: &str, path: &str, needles: &[&str]) {
    assert!(TWO_PHASE.contains(from), "'{from}' not in the file");
    common::expect_field_error(compile(&TWO_PHASE.replacen(from, to, 1)), path, needles);
}

#[test]
fn bad_phase_input_names_the_field_and_the_fix() {
    expect(
        "\"name\": \"brake\"",
        "\"name\": \"accelerate\"",
        "phases[1].name",
        &["unique"],
    );
    expect(
        "\"dynamics\": {\"v\": \"a\"}",
        "\"dynamics\": {\"w\": \"a\"}",
        "phases[0].dynamics.w",
        &["not a state", "x, v"],
    );
    expect(
        "\"dynamics\": {\"v\": \"a\"}",
        "\"dynamics\": {\"v\": \"b\"}",
        "phases[0].dynamics.v",
        &["unknown name 'b'"],
    );
    expect(
        "\"intervals\": 8,",
        "\"intervals\": 8, \"constants\": {\"c\": 3},",
        "phases[0].constants.c",
        &["not a model constant", "a, loss"],
    );
    expect(
        "\"controls\": {\"u\": {\"lower\": 0, \"upper\": 0}}",
        "\"controls\": {\"w\": {\"lower\": 0, \"upper\": 0}}",
        "phases[0].controls.w",
        &["not a control"],
    );
    expect(
        "\"controls\": {\"u\": {\"lower\": 0, \"upper\": 0}}",
        "\"controls\": {\"u\": {\"lower\": 2, \"upper\": 3}}",
        "phases[0].controls.u",
        &["outside the bounds [-1, 1]"],
    );
    expect(
        "\"jump\": {\"v\": \"-loss\"}",
        "\"jump\": {\"v\": \"-u\"}",
        "phases[0].link.jump.v",
        &[
            "unknown name 'u'",
            "end state, the constants and the static parameters",
        ],
    );
    expect(
        "\"jump\": {\"v\": \"-loss\"}",
        "\"jump\": {\"v\": \"-loss * (1 + t)\"}",
        "phases[0].link.jump.v",
        &[
            "uses the time t at column 14",
            "end state, the constants and the static parameters",
        ],
    );
    expect(
        "\"jump\": {\"v\": \"-loss\"}",
        "\"jump\": {\"v\": \"-loss\"}, \"free\": [\"v\"]",
        "phases[0].link.jump.v",
        &["also in link.free"],
    );
    expect(
        "\"jump\": {\"v\": \"-loss\"}",
        "\"free\": [\"y\"]",
        "phases[0].link.free[0]",
        &["not a state"],
    );
    expect(
        "\"expr\": \"v\", \"lower\": -0.01",
        "\"expr\": \"v +\", \"lower\": -0.01",
        "phases[1].path_constraints[0].expr",
        &[],
    );
    expect(
        "\"path_constraints\": [",
        "\"link\": {\"free\": [\"x\"]}, \"path_constraints\": [",
        "phases[1].link",
        &["last phase has no next phase"],
    );
    expect(
        "\"duration\": {\"lower\": 0.1, \"upper\": 5, \"guess\": 1},\n      \"intervals\": 8",
        "\"duration\": {\"lower\": 0.1, \"upper\": 5, \"guess\": 7},\n      \"intervals\": 8",
        "phases[0].duration.guess",
        &["within [0.1, 5]"],
    );
    expect(
        "\"intervals\": 8",
        "\"intervals\": 0",
        "phases[0].intervals",
        &["at least 1"],
    );
    expect(
        "\"transcription\": {\"intervals\": 6}",
        "\"transcription\": {\"intervals\": 6, \"grid\": [0.5, 0.5]}",
        "transcription.grid",
        &["not used with phases", "phases[j].grid"],
    );
    expect(
        "\"intervals\": 8",
        "\"intervals\": 2, \"grid\": [0.5, 0.25]",
        "phases[0].grid",
        &["sums to 0.75", "must sum to 1"],
    );
    expect(
        "\"intervals\": 8",
        "\"intervals\": 2, \"grid\": [0.5, 0.25, 0.25]",
        "phases[0].grid",
        &["3 interval fractions but phases[0].intervals = 2"],
    );
    expect(
        "\"name\": \"brake\",",
        "\"name\": \"brake\", \"grid\": [1],",
        "phases[1].grid",
        &["1 interval fractions but transcription.intervals (phases[1] gives no intervals) = 6"],
    );
    expect(
        "\"intervals\": 8",
        "\"intervals\": 2, \"grid\": [1.5, -0.5]",
        "phases[0].grid[1]",
        &["must be > 0"],
    );
    // without phases the final time is required
    let one = r#"{"model": {"states": [{"name": "x", "unit": "m"}], "dynamics": {"x": "1"}},
                  "objective": {"minimize": "final(x)"}}"#;
    let e = compile(one).unwrap_err();
    assert_eq!(e.path, "final_time", "{e}");
}

#[test]
fn a_jump_in_the_end_state_is_applied_exactly() {
    // the link keeps a fraction 1 - f of the speed: v+ = v- - f v-. With u = 1, then -1:
    // D1^2 / 2 + ((1 - f) D1)^2 / 2 = 1, so D1 = sqrt(2 / (1 + (1 - f)^2)) and
    // tf = (2 - f) D1
    let f: f64 = 0.5;
    let text = TWO_PHASE.replace(
        "\"jump\": {\"v\": \"-loss\"}",
        "\"jump\": {\"v\": \"-loss * v\"}",
    );
    let solution = solve_converged(&text);
    let d1 = (2.0 / (1.0 + (1.0 - f) * (1.0 - f))).sqrt();
    let tf = (2.0 - f) * d1;
    assert!(
        (solution.final_time - tf).abs() < 1e-8,
        "tf {} vs {tf}",
        solution.final_time
    );
    let (end, start) = (solution.phases[0].nodes.1, solution.phases[1].nodes.0);
    let (before, after) = (solution.states[end][1], solution.states[start][1]);
    assert!(
        (after - (1.0 - f) * before).abs() < 1e-12,
        "{before} -> {after}"
    );
}

#[test]
fn the_objective_and_boundary_constraints_see_every_phase_s_end_states_and_times() {
    // x' = u, |u| <= 1, x(0) = 0, tf = 2; maximize 3 x(t_1) - x(tf) with the switch t_1
    // fixed at 0.6 by a boundary constraint tf(0) = 0.6: u = 1 then u = -1, so x(t_1) = 0.6,
    // x(tf) = 0.6 - 1.4 and the optimum is 3 (0.6) + 0.8 = 2.6
    let text = r#"{
      "model": {
        "states": [{"name": "x", "unit": "m"}],
        "controls": [{"name": "u", "unit": "m/s", "lower": -1, "upper": 1}],
        "dynamics": {"x": "u"}
      },
      "initial": {"x": 0},
      "final_time": 2,
      "objective": {"maximize": "3 * final(x, 0) - final(x)"},
      "boundary_constraints": [{"name": "switch", "expr": "tf(0)", "lower": 0.6, "upper": 0.6}],
      "transcription": {"intervals": 4},
      "phases": [
        {"name": "up", "duration": {"lower": 0.1, "upper": 1.9, "guess": 1}},
        {"name": "down", "duration": {"lower": 0.1, "upper": 1.9, "guess": 1}}
      ]
    }"#;
    let solution = solve_converged(text);
    // maximized: the NLP minimizes the negated objective
    assert!(
        (-solution.objective - 2.6).abs() < 1e-8,
        "{}",
        solution.objective
    );
    assert!((solution.phases[0].times.1 - 0.6).abs() < 1e-9);
    let end_up = solution.states[solution.phases[0].nodes.1][0];
    assert!((end_up - 0.6).abs() < 1e-8, "x(t_1) = {end_up}");
    // a phase index out of range, not an integer or not a phase's name is an error at its
    // expression, which lists the names
    for (expr, index) in [
        ("final(x, 2)", "from 0 to 1"),
        ("tf(0.5)", "from 0 to 1"),
        ("final(x, sideways)", "or a phase's name (up, down)"),
    ] {
        let bad = text.replace("3 * final(x, 0) - final(x)", expr);
        let e = compile(&bad).unwrap_err();
        assert_eq!(e.path, "objective.maximize", "{e}");
        assert!(e.message.contains(index), "{e}");
    }
    // the phases by name: the same problem and optimum
    let named = text
        .replace(
            "3 * final(x, 0) - final(x)",
            "3 * final(x, up) - final(x, down)",
        )
        .replace("\"expr\": \"tf(0)\"", "\"expr\": \"tf(up)\"");
    assert!(named.contains("tf(up)") && named.contains("final(x, down)"));
    let compiled = compile(&named).unwrap();
    let by_name = solve(&compiled.problem, &compiled.guess, &compiled.options, None).unwrap();
    assert_eq!(by_name.status, SqpStatus::Converged);
    assert_eq!(by_name.objective, solution.objective);
}

#[test]
fn a_general_linkage_is_a_free_link_with_a_boundary_constraint_in_phase_values() {
    // the two-phase file with a = 1 (u = 1, then u = -1), but the speed lost at the link
    // grows with the first phase's duration D: v(t_1+) = v(t_1-) - D / 4, written as a
    // linkage on phase values (the link leaves v free; a boundary constraint in
    // initial(v, 1), final(v, 0) and tf(0) joins it). Then v(t_1-) = D, v(t_1+) = 3 D / 4,
    // the braking lasts 3 D / 4 and x(tf) = D^2 / 2 + (3 D / 4)^2 / 2 = 25 D^2 / 32 = 1:
    // D = 4 sqrt(2) / 5 and tf = 7 D / 4 = 7 sqrt(2) / 5
    let text = TWO_PHASE
        .replace(
            "\"link\": {\"jump\": {\"v\": \"-loss\"}}",
            "\"link\": {\"free\": [\"v\"]}",
        )
        .replace(
            "\"objective\": {\"minimize\": \"tf\"},",
            "\"objective\": {\"minimize\": \"tf\"},
  \"boundary_constraints\": [{\"name\": \"speed loss\", \"expr\": \"initial(v, 1) - final(v, 0) + tf(0) / 4\", \"lower\": 0, \"upper\": 0, \"unit\": \"m/s\"}],",
        );
    assert!(text.contains("speed loss") && text.contains("\"free\": [\"v\"]"));
    let solution = solve_converged(&text);
    let d = 4.0 * 2f64.sqrt() / 5.0;
    assert!(
        (solution.final_time - 7.0 * d / 4.0).abs() < 1e-8,
        "tf {} against {}",
        solution.final_time,
        7.0 * d / 4.0
    );
    assert!((solution.phases[0].times.1 - d).abs() < 1e-8);
    let (end, start) = (solution.phases[0].nodes.1, solution.phases[1].nodes.0);
    let (before, after) = (solution.states[end][1], solution.states[start][1]);
    assert!((before - d).abs() < 1e-8, "{before}");
    assert!((after - 0.75 * d).abs() < 1e-8, "{after}");
}

#[test]
fn an_integral_of_one_phase_runs_in_that_phase_only() {
    // x' = u, x(0) = 0, x(2) = 1, two phases of 1 s. Minimize the integral of u^2 over the
    // first phase plus twice that over the second: u = 2/3, then 1/3, J = 4/9 + 2/9 = 2/3
    // (piecewise-constant controls and RK4 are exact here). Without the second argument the
    // integral runs over the whole horizon: u = 1/2 and J = 1/2.
    let file = |objective: &str| {
        format!(
            r#"{{
      "model": {{
        "states": [{{"name": "x", "unit": "m"}}],
        "controls": [{{"name": "u", "unit": "m/s"}}],
        "dynamics": {{"x": "u"}}
      }},
      "initial": {{"x": 0}},
      "final": {{"x": 1}},
      "objective": {{"minimize": "{objective}"}},
      "transcription": {{"intervals": 4}},
      "phases": [
        {{"name": "cheap", "duration": 1}},
        {{"name": "dear", "duration": 1}}
      ]
    }}"#
        )
    };
    for (objective, optimum, first) in [
        (
            "integral(u^2, 0) + 2 * integral(u^2, 1)",
            2.0 / 3.0,
            2.0 / 3.0,
        ),
        (
            "integral(u^2, cheap) + integral(2 * u^2, dear)",
            2.0 / 3.0,
            2.0 / 3.0,
        ),
        ("integral(u^2) + integral(u^2, dear)", 2.0 / 3.0, 2.0 / 3.0),
        ("integral(u^2)", 0.5, 0.5),
    ] {
        let compiled = compile(&file(objective)).unwrap();
        let solution = solve(&compiled.problem, &compiled.guess, &compiled.options, None).unwrap();
        assert_eq!(
            solution.status,
            SqpStatus::Converged,
            "{objective}: {}",
            solution.message
        );
        assert!(
            (solution.objective - optimum).abs() < 1e-9,
            "{objective}: {} against {optimum}",
            solution.objective
        );
        let u = solution.controls[0][0];
        assert!((u - first).abs() < 1e-8, "{objective}: u = {u}");
    }
    for (objective, needle) in [
        ("integral(u^2, 2)", "from 0 to 1 or a phase's name"),
        ("integral(u^2, lunch)", "from 0 to 1 or a phase's name"),
    ] {
        let e = compile(&file(objective)).unwrap_err();
        assert_eq!(e.path, "objective.minimize", "{e}");
        assert!(e.message.contains(needle), "{e}");
    }
    // one phase: the phase argument is an error that says how to write the integral
    let one = file("integral(u^2, 0)");
    let start = one.find("\"phases\"").unwrap();
    let one = format!("{}\"final_time\": 2\n    }}", &one[..start]);
    let e = compile(&one).unwrap_err();
    assert_eq!(e.path, "objective.minimize", "{e}");
    assert!(e.message.contains("write integral(e)"), "{e}");
}

/// `x' = x` from x = 1 over two phases of fixed duration 1, one interval each, on the
/// integrators of `TA` and `TB` (each phase's `transcription`).
const GROWTH: &str = r#"{
  "model": {"states": [{"name": "x", "unit": "1"}], "dynamics": {"x": "x"}},
  "initial": {"x": 1},
  "time_unit": "1",
  "objective": {"minimize": "final(x)"},
  "transcription": {"intervals": 1, "steps": 4},
  "phases": [
    {"name": "a", "duration": 1, "transcription": TA},
    {"name": "b", "duration": 1, "transcription": TB}
  ]
}"#;

fn growth(a: &str, b: &str) -> String {
    GROWTH.replace("TA", a).replace("TB", b)
}

/// RK4 with `steps` equal steps multiplies x' = x over a unit time by R(1/steps)^steps,
/// R(h) = 1 + h + h^2/2 + h^3/6 + h^4/24 (its stability polynomial).
fn rk4_growth(steps: i32) -> f64 {
    let h = 1.0 / steps as f64;
    (1.0 + h + h * h / 2.0 + h.powi(3) / 6.0 + h.powi(4) / 24.0).powi(steps)
}

#[test]
fn each_phase_integrates_on_its_own_integrator() {
    let e = std::f64::consts::E;
    let adaptive = r#"{"integrator": "dopri5", "rtol": 1e-12, "atol": 1e-14}"#;
    for (a, b, expected) in [
        ("{}", "{}", rk4_growth(4) * rk4_growth(4)),
        (r#"{"steps": 1}"#, "{}", rk4_growth(1) * rk4_growth(4)),
        (
            r#"{"steps": 1}"#,
            r#"{"steps": 3}"#,
            rk4_growth(1) * rk4_growth(3),
        ),
        (adaptive, r#"{"steps": 2}"#, e * rk4_growth(2)),
        (
            r#"{"integrator": "dop853", "rtol": 1e-12}"#,
            adaptive,
            e * e,
        ),
    ] {
        let s = solve_converged(&growth(a, b));
        let x = s.states.last().unwrap()[0];
        assert!(
            (x - expected).abs() < 1e-9 * expected,
            "{a} then {b}: x(2) = {x}, expected {expected}"
        );
    }
    // bad keys name the field
    for (a, path, needle) in [
        (
            r#"{"steps": 0}"#,
            "phases[0].transcription.steps",
            "at least 1 step",
        ),
        (
            r#"{"rtol": -1}"#,
            "phases[0].transcription.rtol",
            "must be > 0",
        ),
        (
            r#"{"intervals": 3}"#,
            "phases[0].transcription",
            "unknown field `intervals`",
        ),
    ] {
        let e = compile(&growth(a, "{}")).expect_err("bad input must fail");
        assert!(e.path.starts_with(path), "{e}");
        assert!(e.to_string().contains(needle), "{e}");
    }
    // path_at_substeps needs the same RK4 steps in every phase
    let text = growth("{}", adaptive)
        .replace(r#""steps": 4}"#, r#""steps": 4, "path_at_substeps": true}"#)
        .replace(
            r#""time_unit": "1","#,
            r#""time_unit": "1", "path_constraints": [{"expr": "x", "upper": 10}],"#,
        );
    let e = compile(&text).expect_err("path_at_substeps with dopri5");
    assert_eq!(e.path, "phases[1].transcription", "{e}");
    assert!(e.message.contains("same RK4 steps"), "{e}");
}

/// `x' = u` on two phases of duration 1 (2 intervals each), minimizing
/// `integral((u - t)^2)`: the optimal control u = t is met exactly by piecewise-linear
/// controls (objective 0) and by piecewise-constant ones to `h^3 / 12` per interval of
/// length h (the best constant on an interval of a linear function), here 1/96 each.
const TRACKING: &str = r#"{
  "model": {"states": [{"name": "x", "unit": "1"}],
            "controls": [{"name": "u", "unit": "1", "lower": -5, "upper": 5}],
            "dynamics": {"x": "u"}},
  "initial": {"x": 0},
  "time_unit": "1",
  "objective": {"minimize": "integral((u - t)^2)"},
  "transcription": {"intervals": 2, "controls": "constant"},
  "phases": [
    {"name": "a", "duration": 1, "transcription": TA},
    {"name": "b", "duration": 1, "transcription": TB}
  ]
}"#;

#[test]
fn each_phase_has_its_own_control_parameterization() {
    let linear = r#"{"controls": "linear"}"#;
    let interval = 0.5f64.powi(3) / 12.0;
    for (a, b, expected) in [
        ("{}", "{}", 4.0 * interval),
        (linear, "{}", 2.0 * interval),
        ("{}", linear, 2.0 * interval),
        (linear, linear, 0.0),
    ] {
        let s = solve_converged(&TRACKING.replace("TA", a).replace("TB", b));
        assert!(
            (s.objective - expected).abs() < 1e-9,
            "{a} then {b}: objective {}, expected {expected}",
            s.objective
        );
        // a linear phase's controls are u = t at its nodes
        if a == linear {
            let (first, last) = s.phases[0].nodes;
            for k in first..=last {
                assert!((s.controls[k][0] - s.node_times[k]).abs() < 1e-7);
            }
        }
    }
}
