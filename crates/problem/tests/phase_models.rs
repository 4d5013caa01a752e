//! Phases on different models: a user-model phase in a problem on the built-in vehicle, and
//! a phase on the built-in vehicle in a user-model problem. A phase that holds the state
//! (every rate 0, fixed duration) after the vehicle's minimum-time ascent must give the
//! one-phase optimum of problems/ssto-min-time.json plus the hold's duration, with the same
//! trajectory; each phase evaluates its own model's rates. Phases with their own states
//! and controls (`phases[j].uses`) hold the others and fix them. Bad input names the field
//! and the fix.

mod common;

use std::path::{Path, PathBuf};

use ascent_problem::{compile_problem, parse_problem_file, CompiledProblem, InputError};
use ascent_shooting::{solve, OcpModel, OcpSolution};
use ascent_sqp::SqpStatus;
use serde_json::{json, Value};

/// Duration of the hold phase (s).
const HOLD: f64 = 5.0;

fn problems_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems")
}

fn min_time() -> Value {
    let text = std::fs::read_to_string(problems_dir().join("ssto-min-time.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn compile(file: &Value) -> Result<CompiledProblem, InputError> {
    let file = parse_problem_file(&file.to_string())?;
    compile_problem(&file, &problems_dir())
}

fn solve_converged(file: &Value) -> OcpSolution {
    common::solve_converged(&compile(file).unwrap())
}

/// Every rate 0: the expressions of a phase that holds the vehicle's state.
fn hold_dynamics() -> Value {
    json!({"h": "0", "V": "0", "gamma": "0", "W": "0"})
}

/// The minimum-time ascent (50 intervals, its free duration) then the hold, on the file's
/// model (`ascent`, `hold`: the phases' extra keys).
fn with_hold(mut file: Value, ascent: Value, hold: Value) -> Value {
    let mut phases = vec![
        json!({"name": "ascent", "duration": file["final_time"].clone(), "intervals": 50}),
        json!({"name": "hold", "duration": HOLD, "intervals": 2}),
    ];
    for (phase, extra) in phases.iter_mut().zip([ascent, hold]) {
        for (k, v) in extra.as_object().unwrap() {
            phase[k] = v.clone();
        }
    }
    file["phases"] = Value::Array(phases);
    file.as_object_mut().unwrap().remove("final_time");
    file
}

/// The one-phase file's model as a user model with the hold's rates.
fn user_model(mut file: Value) -> Value {
    let model = file["model"].as_object_mut().unwrap();
    model.remove("builtin");
    model.remove("parameters");
    model.insert("dynamics".into(), hold_dynamics());
    file
}

fn final_weight(s: &OcpSolution) -> f64 {
    s.states.last().unwrap()[3]
}

/// Largest relative change of a state over the last phase.
fn held(s: &OcpSolution) -> f64 {
    let start = &s.states[s.phases[1].nodes.0];
    let end = s.states.last().unwrap();
    (start.iter().zip(end))
        .map(|(a, b)| (a - b).abs() / a.abs().max(1.0))
        .fold(0.0, f64::max)
}

#[test]
fn a_hold_phase_on_another_model_keeps_the_one_phase_optimum() {
    let one = solve_converged(&min_time());
    let (w, tf) = (final_weight(&one), one.final_time);

    // the problem on the vehicle, the hold phase a user model of its own dynamics
    let user_hold = with_hold(min_time(), json!({}), json!({"dynamics": hold_dynamics()}));
    // a user-model problem (the hold's rates), the ascent on the built-in vehicle
    let vehicle_ascent = with_hold(
        user_model(min_time()),
        json!({"builtin": "generic-hypersonic-vehicle", "parameters": "vehicles/generic-hypersonic.json"}),
        json!({}),
    );
    // a hold of free duration: minimum time shortens it to nothing (before the elastic QP
    // kept the phase-time rows hard, its steps reached negative durations and failed)
    let free_hold = with_hold(
        min_time(),
        json!({}),
        json!({"dynamics": hold_dynamics(), "duration": {"lower": 0, "upper": 10, "guess": HOLD}}),
    );
    let mut solutions = Vec::new();
    for (what, file, hold) in [
        ("user-model hold", &user_hold, HOLD),
        ("vehicle ascent", &vehicle_ascent, HOLD),
        ("free hold", &free_hold, 0.0),
    ] {
        let two = solve_converged(file);
        let (w2, tf2) = (final_weight(&two), two.final_time);
        assert!(
            ((w2 - w) / w).abs() < 1e-7,
            "{what}: final weight {w2} lb against the one-phase {w} lb"
        );
        assert!(
            (tf2 - tf - hold).abs() < 1e-8 * tf,
            "{what}: final time {tf2} s against the one-phase {tf} s + {hold} s"
        );
        // the hold holds: the ascent's end state is the final state
        assert!(
            held(&two) < 1e-8,
            "{what}: the hold moved the state by {}",
            held(&two)
        );
        solutions.push(two);
    }
    // the two files state one NLP: the same iterates bit for bit
    assert_eq!(solutions[0].iterations, solutions[1].iterations);
    assert_eq!(solutions[0].states, solutions[1].states);

    // each phase runs on its own model: the vehicle's rates in the ascent, 0 in the hold
    let (x, u) = ([100000.0, 15000.0, 0.05, 200000.0], [0.03, 0.5]);
    for file in [&user_hold, &vehicle_ascent] {
        let model = compile(file).unwrap().problem.model;
        let rates = |phase| {
            let mut out = [0.0; 4];
            model
                .phase_dynamics_and_running_cost(phase, 0.0, &x, &u, &[], &mut out)
                .unwrap();
            out
        };
        let vehicle = rates(0);
        assert!(vehicle.iter().all(|r| *r != 0.0), "{vehicle:?}");
        assert_eq!(rates(1), [0.0; 4]);
    }
}

/// The one-phase file written as one entry of `phases` states the same NLP plus a
/// redundant duration row; with the end time's copies bounded by the duration and their
/// chain rows elastic, as a one-phase final time's are, the solver takes the same path: the
/// same iterations and the same optimum. A hold phase after it adds a few iterations.
#[test]
fn one_phase_in_phases_takes_the_one_phase_path() {
    let one = solve_converged(&min_time());
    let mut single = with_hold(min_time(), json!({}), json!({}));
    single["phases"].as_array_mut().unwrap().truncate(1);
    let single = solve_converged(&single);
    assert_eq!(single.iterations, one.iterations);
    assert!((single.final_time - one.final_time).abs() < 1e-10 * one.final_time);
    // the hold's iterations (SQP iteration counts are deterministic): before the chain rows
    // were elastic 124 for a 5 s hold, 184 for a 0.001 s hold
    for (hold, iterations) in [(HOLD, 32), (0.001, 35)] {
        let mut file = with_hold(min_time(), json!({}), json!({"dynamics": hold_dynamics()}));
        file["phases"][1]["duration"] = json!(hold);
        let two = solve_converged(&file);
        assert_eq!(two.iterations, iterations, "a {hold} s hold");
        assert!((two.final_time - one.final_time - hold).abs() < 1e-8 * one.final_time);
    }
}

fn expect(file: Value, path: &str, needles: &[&str]) {
    common::expect_field_error(compile(&file), path, needles);
}

#[test]
fn bad_phase_models_name_the_field_and_the_fix() {
    // a user-model phase on the vehicle's states needs every rate
    expect(
        with_hold(min_time(), json!({}), json!({"dynamics": {"h": "0"}})),
        "phases[1].dynamics",
        &["every state", "add V, gamma, W"],
    );
    // a phase cannot be on the vehicle and have dynamics
    expect(
        with_hold(
            user_model(min_time()),
            json!({"builtin": "generic-hypersonic-vehicle", "dynamics": {"h": "1"}}),
            json!({}),
        ),
        "phases[0].dynamics",
        &["remove phases[j].dynamics"],
    );
    // vehicle parameters belong to a phase on the vehicle
    expect(
        with_hold(
            user_model(min_time()),
            json!({"parameters": "vehicles/generic-hypersonic.json"}),
            json!({}),
        ),
        "phases[0].parameters",
        &["phases[j].builtin"],
    );
    expect(
        with_hold(
            user_model(min_time()),
            json!({"builtin": "generic-hypersonic-vehicle", "parameters": "vehicles/none.json"}),
            json!({}),
        ),
        "phases[0].parameters",
        &["vehicles/none.json"],
    );
    expect(
        with_hold(
            user_model(min_time()),
            json!({"builtin": "rocket"}),
            json!({}),
        ),
        "phases[0].builtin",
        &["unknown built-in model 'rocket'"],
    );
    // the vehicle's states are required of a user model with a vehicle phase
    let mut renamed = user_model(min_time());
    renamed["model"]["states"][0]["name"] = json!("altitude");
    renamed["model"]["dynamics"] = json!({"altitude": "0", "V": "0", "gamma": "0", "W": "0"});
    renamed["initial"] = json!({"altitude": 38000, "V": 5800, "W": 300000});
    renamed["final"] = json!({"altitude": 200000, "V": 25000});
    renamed["guess"] = json!({});
    expect(
        with_hold(
            renamed,
            json!({"builtin": "generic-hypersonic-vehicle"}),
            json!({}),
        ),
        "phases[0].builtin",
        &["model.states", "\"h\", \"V\", \"gamma\", \"W\""],
    );
    // the vehicle runs in seconds
    let mut minutes = user_model(min_time());
    minutes["time_unit"] = json!("min");
    expect(
        with_hold(
            minutes,
            json!({"builtin": "generic-hypersonic-vehicle"}),
            json!({}),
        ),
        "time_unit",
        &["phases[0] runs on the built-in vehicle", "\"s\""],
    );
}

/// problems/examples/ssto-scramjet-rocket.json: the vehicle's scramjet climb, then a coast
/// and a rocket burn as user-model phases (no air, inverse-square gravity). On the coast
/// the specific energy V^2/2 - mu/r and the angular momentum r V cos(gamma) are constant
/// (a Kepler arc); over the burn, nearly along the velocity at gamma ~ 0, the speed gain
/// is the rocket equation's Isp g0 ln(W0/Wf) less small steering and gravity losses.
#[test]
fn the_scramjet_rocket_example_coasts_on_a_kepler_arc_and_burns_by_the_rocket_equation() {
    let dir = problems_dir().join("examples");
    let text = std::fs::read_to_string(dir.join("ssto-scramjet-rocket.json")).unwrap();
    let file = parse_problem_file(&text).unwrap();
    let compiled = compile_problem(&file, &dir).unwrap();
    let json: Value = serde_json::from_str(&text).unwrap();
    let value = |name: &str| json["model"]["constants"][name]["value"].as_f64().unwrap();
    let (mu, r_e, isp, g0) = (value("mu"), value("R_E"), value("Isp"), value("g0"));
    let s = solve(&compiled.problem, &compiled.guess, &compiled.options, None).unwrap();
    assert_eq!(s.status, SqpStatus::Converged, "{}", s.message);
    let names: Vec<&str> = s.phases.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["scramjet", "coast", "burn"]);

    // the coast: Kepler invariants at every node
    let (first, last) = s.phases[1].nodes;
    let invariants = |x: &[f64]| {
        let r = r_e + x[0];
        (x[1] * x[1] / 2.0 - mu / r, r * x[1] * x[2].cos())
    };
    let (e0, h0) = invariants(&s.states[first]);
    for x in &s.states[first..=last] {
        let (e, h) = invariants(x);
        assert!(((e - e0) / e0).abs() < 1e-10, "energy {e} against {e0}");
        assert!(
            ((h - h0) / h0).abs() < 1e-10,
            "angular momentum {h} against {h0}"
        );
    }
    assert!(s.phases[1].times.1 - s.phases[1].times.0 > 1.0, "no coast");

    // the burn: the rocket equation
    let (first, last) = s.phases[2].nodes;
    let (start, end) = (&s.states[first], &s.states[last]);
    let ideal = isp * g0 * (start[3] / end[3]).ln();
    let gain = end[1] - start[1];
    assert!(
        gain < ideal && gain > (1.0 - 1e-3) * ideal,
        "speed gain {gain} ft/s against the rocket equation's {ideal} ft/s"
    );
    // the orbit: circular at the final altitude
    let r = r_e + end[0];
    assert!((end[1] - (mu / r).sqrt()).abs() < 1e-6 * end[1]);

    // dv, a state of the burn only: held at its initial 0 through the scramjet climb (on
    // the vehicle, whose model has four states) and the coast, then the integral of the
    // thrust acceleration g0 T / W, which is g0 Isp ln(W0/Wf) exactly
    let dv = 4;
    for x in &s.states[..=s.phases[1].nodes.1] {
        assert!(x[dv].abs() < 1e-6, "dv = {} ft/s before the burn", x[dv]);
    }
    assert!(
        (end[dv] - start[dv] - ideal).abs() < 1e-9 * ideal,
        "dv gained {} ft/s in the burn against g0 Isp ln(W0/Wf) = {ideal} ft/s",
        end[dv] - start[dv]
    );
    // the coast has no controls (both fixed at 0), the burn only alpha (phi fixed at 0)
    let (first, last) = s.phases[1].nodes;
    assert!(s.controls[first..last].iter().all(|u| u == &[0.0, 0.0]));
    let (first, last) = s.phases[2].nodes;
    assert!(s.controls[first..last].iter().all(|u| u[1] == 0.0));
    assert!(s.controls[first..last].iter().any(|u| u[0] != 0.0));
    // the result says which states and controls each phase has
    let result = ascent_problem::ResultFile::new(&compiled, &s);
    let uses: Vec<(Vec<String>, Vec<String>)> = (result.phases.iter())
        .map(|p| (p.states.clone(), p.controls.clone()))
        .collect();
    let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    assert_eq!(
        uses,
        [
            (names(&["h", "V", "gamma", "W"]), names(&["alpha", "phi"])),
            (names(&["h", "V", "gamma", "W"]), names(&[])),
            (names(&["h", "V", "gamma", "W", "dv"]), names(&["alpha"])),
        ]
    );
}

/// problems/examples/ssto-scramjet-rocket.json with `edit` applied, compiled.
fn edited_example(edit: impl FnOnce(&mut Value)) -> Result<CompiledProblem, InputError> {
    let dir = problems_dir().join("examples");
    let text = std::fs::read_to_string(dir.join("ssto-scramjet-rocket.json")).unwrap();
    let mut json: Value = serde_json::from_str(&text).unwrap();
    edit(&mut json);
    let file = parse_problem_file(&json.to_string())?;
    compile_problem(&file, &dir)
}

#[test]
fn bad_phase_uses_name_the_field_and_the_fix() {
    type Edit = Box<dyn FnOnce(&mut Value)>;
    let cases: Vec<(Edit, &str, Vec<&str>)> = vec![
        (
            Box::new(|f| f["phases"][1]["uses"]["states"] = json!(["h", "V", "q"])),
            "phases[1].uses.states[2]",
            vec!["'q' is not one of the model's states", "h, V, gamma, W, dv"],
        ),
        (
            Box::new(|f| f["phases"][2]["uses"]["controls"] = json!(["alpha", "alpha"])),
            "phases[2].uses.controls[1]",
            vec!["listed twice"],
        ),
        (
            Box::new(|f| f["phases"][0]["uses"] = json!({"controls": ["alpha"]})),
            "phases[0].uses",
            vec!["on the built-in vehicle", "remove uses"],
        ),
        // the coast does not have dv: no rate, no bound
        (
            Box::new(|f| f["phases"][1]["dynamics"]["dv"] = json!("1")),
            "phases[1].dynamics.dv",
            vec!["state 'dv' is not in phase 'coast'"],
        ),
        (
            Box::new(|f| f["phases"][1]["states"] = json!({"dv": {"upper": 1}})),
            "phases[1].states.dv",
            vec!["state 'dv' is not in phase 'coast'"],
        ),
        (
            Box::new(|f| f["phases"][1]["controls"] = json!({"phi": {"lower": 0, "upper": 0}})),
            "phases[1].controls.phi",
            vec!["control 'phi' is not in phase 'coast'"],
        ),
        // an expression of the coast on a control it does not have
        (
            Box::new(|f| f["phases"][1]["dynamics"]["V"] = json!("-g * sin(gamma) + alpha")),
            "phases[1].dynamics.V",
            vec!["'alpha' is not in phases[1] 'coast'", "uses"],
        ),
        // a path constraint of every phase on a control the coast does not have
        (
            Box::new(|f| {
                f["path_constraints"] = json!([{"expr": "alpha", "upper": 0.2}]);
            }),
            "path_constraints[0].expr",
            vec!["'alpha' is not in phases[1] 'coast'"],
        ),
        // the burn has dv, whose rate is then missing
        (
            Box::new(|f| {
                f["model"]["dynamics"].as_object_mut().unwrap().remove("dv");
            }),
            "phases[2].dynamics",
            vec!["add dv", "uses.states"],
        ),
    ];
    for (edit, path, needles) in cases {
        common::expect_field_error(edited_example(edit), path, &needles);
    }
    // a state no phase has a rate for but that no phase has either needs none
    let held = edited_example(|f| {
        f["model"]["dynamics"].as_object_mut().unwrap().remove("dv");
        f["phases"][2]["uses"]["states"] = json!(["h", "V", "gamma", "W"]);
    });
    assert!(held.is_ok(), "{:?}", held.err());
}
