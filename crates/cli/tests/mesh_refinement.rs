//! `ascent solve --refine TOL` and `transcription.refinement` through the binary: published
//! optima reached from the file's N, the mesh history and per-interval errors in the result
//! file, the exit code (11) of a refinement stopped at its limits, and a result's grid reused as
//! a problem file's `transcription.grid`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

mod common;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(test: &str) -> PathBuf {
    common::scratch("refine", test)
}

fn ascent_solve(problem: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ascent"))
        .arg("solve")
        .arg(problem)
        .arg("-o")
        .arg(out)
        .arg("-q")
        .args(extra)
        .output()
        .expect("run the ascent binary")
}

/// The run ended with exit code 0 (its stderr is the message otherwise).
fn expect_success(o: &Output) {
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn read(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn number(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// `--refine 1e-6` from the file's N = 50 reaches the published optimum to 1e-5 relative
/// (orbit raising: r(tf) = 1.5252777, Bryson & Ho; Van der Pol: 2.867259538, PROPT case
/// study 6.1; shuttle reentry: 34.1412 deg and, with the heating limit, 30.6255 deg, Betts
/// Examples 6.1 and 6.2; Rayleigh with the mixed constraint: 44.8044, Maurer & Augustin),
/// every interval within the tolerance, the history in the result file. The shuttle's
/// smooth piecewise-constant controls go on piecewise linear after the first mesh (before,
/// the refinement stopped at 2000 intervals with the heating limit 1.5e-3 above its bound
/// between nodes); orbit raising's thrust angle wraps by 2 pi (a jump) and stays constant.
#[test]
fn refine_reaches_published_optima() {
    let d = scratch("published");
    let degrees = std::f64::consts::PI / 180.0;
    for (name, published, file_controls, controls) in [
        ("orbit-raising", 1.5252777, "constant", "constant"),
        ("van-der-pol", 2.867259538, "linear", "linear"),
        ("shuttle-reentry", 34.1412 * degrees, "constant", "linear"),
        (
            "shuttle-reentry-heating",
            30.6255 * degrees,
            "constant",
            "linear",
        ),
        ("rayleigh-mixed", 44.8044, "linear", "linear"),
    ] {
        let out = d.join(format!("{name}.json"));
        let file = root().join(format!("problems/benchmarks/{name}.json"));
        let o = ascent_solve(&file, &out, &["--refine", "1e-6"]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(stdout.contains("mesh refinement:"), "{stdout}");
        let r = read(&out);
        let objective = number(&r["objective"]);
        let relative = (objective - published).abs() / published;
        assert!(relative < 1e-5, "{name}: {objective} against {published}");
        assert_eq!(r["overrides"]["refine"], "1e-6");
        let mesh = &r["mesh"];
        let refinement = &mesh["refinement"];
        assert_eq!(refinement["tolerance_met"], true, "{name}: {refinement}");
        let meshes = refinement["meshes"].as_array().unwrap();
        assert_eq!(meshes[0]["intervals"], 50);
        assert!(meshes.len() >= 2);
        assert_eq!(meshes[0]["controls"][0], file_controls, "{name}");
        assert_eq!(meshes.last().unwrap()["controls"][0], controls, "{name}");
        assert_eq!(mesh["controls"], serde_json::json!([controls]), "{name}");
        let errors = mesh["interval_errors"].as_array().unwrap();
        let n = errors.len();
        assert_eq!(meshes.last().unwrap()["intervals"], n);
        assert_eq!(r["nodes"]["times"].as_array().unwrap().len(), n + 1);
        assert_eq!(mesh["grid"].as_array().unwrap().len(), n);
        for e in errors {
            for measure in ["integration", "control", "path"] {
                assert!(number(&e[measure]) <= 1e-6, "{name}: {e}");
            }
        }
        assert!(number(&mesh["max_error"]) <= 1e-6);
    }
}

/// A refinement stopped by `max_meshes` before its tolerance exits with code 11 and still
/// writes the last mesh's result, which says so.
#[test]
fn a_refinement_stopped_at_its_limit_exits_11_and_keeps_its_result() {
    let d = scratch("limit");
    let text = std::fs::read_to_string(root().join("problems/benchmarks/brachistochrone.json"))
        .unwrap()
        .replace(
            "\"transcription\": { \"intervals\": 50 }",
            "\"transcription\": { \"intervals\": 50, \"refinement\": { \"tolerance\": 1e-12, \"max_meshes\": 2 } }",
        );
    assert!(text.contains("max_meshes"));
    let file = d.join("brachistochrone.json");
    std::fs::write(&file, text).unwrap();
    let out = d.join("result.json");
    let o = ascent_solve(&file, &out, &[]);
    assert_eq!(
        o.status.code(),
        Some(11),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let r = read(&out);
    assert_eq!(r["status"], "Converged");
    let refinement = &r["mesh"]["refinement"];
    assert_eq!(refinement["tolerance_met"], false);
    assert_eq!(refinement["meshes"].as_array().unwrap().len(), 2);
    assert!(refinement["message"]
        .as_str()
        .unwrap()
        .contains("max_meshes = 2"));
}

/// The refined grid of a result, given back as `transcription.grid`, is solved from the
/// file's own guess to the same optimum; the uniform grid of the same N is less accurate.
#[test]
fn a_result_grid_is_a_problem_files_grid() {
    let d = scratch("grid");
    let file = root().join("problems/benchmarks/van-der-pol.json");
    let refined = d.join("refined.json");
    let o = ascent_solve(&file, &refined, &["--refine", "1e-6"]);
    assert_eq!(o.status.code(), Some(0));
    let r = read(&refined);
    let grid = r["mesh"]["grid"].clone();
    let n = grid.as_array().unwrap().len();
    let mut problem: Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    problem["transcription"]["intervals"] = n.into();
    problem["transcription"]["grid"] = grid;
    problem["transcription"]["controls"] = r["mesh"]["controls"][0].clone();
    problem["$schema"] = "../docs/problem.schema.json".into();
    let given = d.join("given-grid.json");
    std::fs::write(&given, serde_json::to_string(&problem).unwrap()).unwrap();
    let out = d.join("given.json");
    let o = ascent_solve(&given, &out, &[]);
    expect_success(&o);
    let again = read(&out);
    let (a, b) = (number(&r["objective"]), number(&again["objective"]));
    assert!((a - b).abs() / a < 1e-8, "{a} against {b}");
    assert!(number(&again["mesh"]["max_error"]) <= 1e-6);
    let uniform = d.join("uniform.json");
    let o = ascent_solve(&file, &uniform, &["--intervals", &n.to_string()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(number(&read(&uniform)["mesh"]["max_error"]) > 1e-6);
}

/// `--plots` draws the final mesh: one dot per interval for its length and one per measure
/// for its error (plus the three legend dots), the tolerance line and its label.
#[test]
fn the_mesh_plot_draws_every_interval_and_the_tolerance() {
    let d = scratch("plot");
    let file = root().join("problems/benchmarks/van-der-pol.json");
    let out = d.join("result.json");
    let plots = d.join("plots");
    let o = ascent_solve(
        &file,
        &out,
        &["--refine", "1e-6", "--plots", plots.to_str().unwrap()],
    );
    expect_success(&o);
    let n = read(&out)["mesh"]["interval_errors"]
        .as_array()
        .unwrap()
        .len();
    let svg = std::fs::read_to_string(plots.join("mesh.svg")).unwrap();
    assert!(svg.starts_with("<svg"));
    assert_eq!(svg.matches("<circle").count(), 4 * n + 3);
    assert!(svg.contains(&format!("mesh of {n} intervals")));
    for label in ["integration", "control", "path", "tolerance 1e-6"] {
        assert!(svg.contains(label), "{label} not in the plot");
    }
}

/// The brachistochrone of problems/benchmarks/brachistochrone.json in two phases, split
/// where x = 0.5 ft (an event at a time the optimizer chooses), 20 intervals each.
fn two_phase_brachistochrone() -> Value {
    let file = root().join("problems/benchmarks/brachistochrone.json");
    let mut p: Value = serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
    let o = p.as_object_mut().unwrap();
    o.remove("final");
    o.remove("final_time");
    o.remove("$schema");
    o.insert("transcription".into(), serde_json::json!({"intervals": 20}));
    o.insert(
        "phases".into(),
        serde_json::json!([
            {"name": "first half", "duration": {"lower": 0.001, "upper": 5, "guess": 0.25},
             "final": {"x": 0.5}},
            {"name": "second half", "duration": {"lower": 0.001, "upper": 5, "guess": 0.25},
             "final": {"x": 1}}
        ]),
    );
    p
}

/// Mesh refinement of a multi-phase problem refines each phase's grid: the two-phase
/// brachistochrone from 20 + 20 intervals reaches the analytic minimum time sqrt(pi / g)
/// (0.312480130708665 s; measured 1.3e-7 relative) with every interval within 1e-6, each
/// mesh after the first warm-started (at most 3 SQP iterations), and each phase's final grid
/// in the result; given back as the phases' `grid`, it is solved from the file's guess to
/// the same optimum. The phases keep their piecewise-constant controls here
/// (`linear_controls: false`); allowed to switch, both go on piecewise linear after the
/// first mesh and meet the tolerance on the same 20 + 20 intervals, 1e-9 from sqrt(pi / g).
#[test]
fn refinement_refines_every_phase() {
    let d = scratch("phases");
    let exact = (std::f64::consts::PI / 32.174f64).sqrt();
    let switching = d.join("switching.json");
    std::fs::write(&switching, two_phase_brachistochrone().to_string()).unwrap();
    let out = d.join("switched.json");
    expect_success(&ascent_solve(&switching, &out, &["--refine", "1e-6"]));
    let r = read(&out);
    assert_eq!(
        r["mesh"]["controls"],
        serde_json::json!(["linear", "linear"])
    );
    let meshes = r["mesh"]["refinement"]["meshes"].as_array().unwrap();
    assert_eq!(meshes.len(), 2, "{}", r["mesh"]["refinement"]);
    assert_eq!(meshes[1]["intervals"], 40);
    let objective = number(&r["objective"]);
    assert!((objective - exact).abs() / exact < 1e-9, "{objective}");

    let file = d.join("two-phase.json");
    let mut constant = two_phase_brachistochrone();
    constant["transcription"]["refinement"] =
        serde_json::json!({"tolerance": 1e-6, "linear_controls": false});
    std::fs::write(&file, constant.to_string()).unwrap();
    let out = d.join("refined.json");
    let plots = d.join("plots");
    let o = ascent_solve(
        &file,
        &out,
        &["--refine", "1e-6", "--plots", plots.to_str().unwrap()],
    );
    expect_success(&o);
    let r = read(&out);
    let objective = number(&r["objective"]);
    assert!(
        (objective - exact).abs() / exact < 1e-6,
        "{objective} against {exact}"
    );
    let refinement = &r["mesh"]["refinement"];
    assert_eq!(refinement["tolerance_met"], true, "{refinement}");
    let meshes = refinement["meshes"].as_array().unwrap();
    assert_eq!(meshes[0]["intervals"], 40);
    assert!(meshes.len() >= 3, "{refinement}");
    for m in &meshes[1..] {
        assert!(number(&m["iterations"]) <= 3.0, "not warm-started: {m}");
    }
    assert!(number(&r["mesh"]["max_error"]) <= 1e-6);
    let phases = r["phases"].as_array().unwrap();
    let mut total = 0;
    let mut problem = two_phase_brachistochrone();
    for (j, phase) in phases.iter().enumerate() {
        let grid = phase["grid"].as_array().unwrap();
        let n = grid.len();
        assert_eq!(
            number(&phase["last_node"]) - number(&phase["first_node"]),
            n as f64
        );
        let sum: f64 = grid.iter().map(number).sum();
        assert!((sum - 1.0).abs() < 1e-12, "phase {j}: {sum}");
        total += n;
        problem["phases"][j]["intervals"] = n.into();
        problem["phases"][j]["grid"] = phase["grid"].clone();
    }
    assert_eq!(meshes.last().unwrap()["intervals"], total);
    // the mesh plot draws the shooting intervals (not the link) and the phase boundary
    let svg = std::fs::read_to_string(plots.join("mesh.svg")).unwrap();
    assert_eq!(svg.matches("<circle").count(), 4 * total + 3);
    assert!(svg.contains(&format!("mesh of {total} intervals")));
    assert!(svg.contains("phase boundary"));
    let given = d.join("given-grids.json");
    std::fs::write(&given, problem.to_string()).unwrap();
    let again_out = d.join("given.json");
    let o = ascent_solve(&given, &again_out, &[]);
    expect_success(&o);
    let again = number(&read(&again_out)["objective"]);
    // the same NLP, solved from another start: each solve stops within the KKT tolerances
    // (violation 1e-8), which leaves the objectives up to about 1e-7 apart (measured 1.7e-7
    // with one solve stopping at a violation of 9.3e-9), far below the 1e-6 of the refinement
    assert!(
        (again - objective).abs() / objective < 1e-6,
        "{again} against {objective}"
    );
}

/// Delta III (Betts 6.15, four phases with mass drops) refined to 1e-6 from its 100 intervals
/// reaches Betts' 7529.712 kg to 5e-6 relative (measured 1.3e-6 at 627 intervals), where the
/// file's uniform 100 intervals are 7.3e-5 below.
#[test]
fn delta_iii_refined_reaches_betts_optimum() {
    let d = scratch("delta-iii");
    let file = root().join("problems/benchmarks/delta-iii-launch.json");
    let out = d.join("refined.json");
    let o = ascent_solve(&file, &out, &["--refine", "1e-6"]);
    expect_success(&o);
    let r = read(&out);
    let betts = 7529.712;
    let objective = number(&r["objective"]);
    assert!(
        (objective - betts).abs() / betts < 5e-6,
        "{objective} against {betts}"
    );
    let meshes = r["mesh"]["refinement"]["meshes"].as_array().unwrap();
    let first = number(&meshes[0]["objective"]);
    assert!((first - betts).abs() / betts > 5e-5, "{first}");
    assert_eq!(r["mesh"]["refinement"]["tolerance_met"], true);
    assert_eq!(r["phases"].as_array().unwrap().len(), 4);
}

/// Phases of two control parameterizations refined together: minimize
/// `integral((u - sin 3t)^2)` with `x' = u` from x = 0 to x = 1 over [0, 2], piecewise-constant
/// controls in the first phase, linear in the second. The optimum is u = sin 3t + c with
/// c = (1 - (1 - cos 6) / 3) / 2, objective 2 c^2.
#[test]
fn refinement_refines_phases_of_either_control_parameterization() {
    let d = scratch("mixed-controls");
    let file = d.join("track.json");
    let problem = serde_json::json!({
        "model": {"states": [{"name": "x", "unit": "1"}],
                  "controls": [{"name": "u", "unit": "1", "lower": -5, "upper": 5}],
                  "dynamics": {"x": "u"}},
        "initial": {"x": 0}, "final": {"x": 1}, "time_unit": "1",
        "objective": {"minimize": "integral((u - sin(3 * t))^2)"},
        "transcription": {"intervals": 4},
        "phases": [
            {"name": "constant", "duration": 1},
            {"name": "linear", "duration": 1, "transcription": {"controls": "linear"}}
        ]
    });
    std::fs::write(&file, problem.to_string()).unwrap();
    let out = d.join("result.json");
    let o = ascent_solve(&file, &out, &["--refine", "1e-6"]);
    expect_success(&o);
    let r = read(&out);
    let c = (1.0 - (1.0 - 6f64.cos()) / 3.0) / 2.0;
    let exact = 2.0 * c * c;
    let objective = number(&r["objective"]);
    assert!(
        ((objective - exact) / exact).abs() < 1e-5,
        "{objective} against the closed form {exact}"
    );
    assert_eq!(
        r["mesh"]["refinement"]["tolerance_met"], true,
        "{}",
        r["mesh"]
    );
    // both phases were refined
    for p in r["phases"].as_array().unwrap() {
        assert!(p["grid"].as_array().unwrap().len() > 4, "{}", p["name"]);
    }
}

/// Where the integration error is what the tolerance needs, the refinement raises the RK4
/// steps rather than splitting every interval: a clock c + i s = e^(i w t), w = 20 rad per
/// unit time, integrated with one RK4 step per interval on 10 intervals (w h = 2: the
/// integration estimate 0.24, the control's 0), drives y' = u + c from 0 to 1 at t = 1; the
/// minimum of integral(u^2) is (1 - sin(w) / w)^2 = 0.910789148 (u constant). The file's
/// grid is 9.2e-2 off; refined to 1e-6, the steps go 1 -> 8 after the first mesh and the
/// objective ends 2.3e-7 from the closed form with every interval within the tolerance.
#[test]
fn refinement_raises_the_rk4_steps_where_the_integration_error_rules() {
    let d = scratch("steps");
    let problem = serde_json::json!({
        "name": "fast-clock",
        "model": {
            "constants": {"w": 20},
            "states": [{"name": "c", "unit": "1"}, {"name": "s", "unit": "1"},
                       {"name": "y", "unit": "1"}],
            "controls": [{"name": "u", "unit": "1"}],
            "dynamics": {"c": "-w * s", "s": "w * c", "y": "u + c"}
        },
        "initial": {"c": 1, "s": 0, "y": 0},
        "final": {"y": 1},
        "time_unit": "1",
        "final_time": 1,
        "objective": {"minimize": "integral(u^2)"},
        "transcription": {"intervals": 10, "steps": 1}
    });
    let file = d.join("clock.json");
    std::fs::write(&file, problem.to_string()).unwrap();
    let exact = (1.0 - 20f64.sin() / 20.0).powi(2);
    let coarse = d.join("coarse.json");
    expect_success(&ascent_solve(&file, &coarse, &[]));
    let j = number(&read(&coarse)["objective"]);
    assert!((j - exact).abs() / exact > 1e-2, "{j}");
    let out = d.join("refined.json");
    expect_success(&ascent_solve(&file, &out, &["--refine", "1e-6"]));
    let r = read(&out);
    let j = number(&r["objective"]);
    assert!((j - exact).abs() / exact < 1e-6, "{j} against {exact}");
    let refinement = &r["mesh"]["refinement"];
    assert_eq!(refinement["tolerance_met"], true, "{refinement}");
    let meshes = refinement["meshes"].as_array().unwrap();
    assert_eq!(meshes[0]["steps"], serde_json::json!([1]));
    assert_eq!(meshes[1]["steps"], serde_json::json!([8]));
    assert_eq!(meshes[1]["controls"], serde_json::json!(["constant"]));
}
