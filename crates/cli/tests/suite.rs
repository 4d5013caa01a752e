//! The benchmark suite on the solver's defaults: every problem of problems/benchmarks/ is run
//! through the `ascent` binary as a user would run it (the files set no solver option but
//! `max_iterations`) and must end Converged (exit code 0)
//! - at the optimum of the identical NLP found by CasADi + IPOPT at `tol = 1e-12`
//!   (validation/reference/same-nlp-optima-tight.json, made by
//!   validation/peers/casadi/run_suite.py), to 1e-7 relative;
//! - within the file's discretization error of the published optimum
//!   (validation/reference/benchmark-optima.md, suite-a.md, suite-b.md);
//! - in the SQP iteration count pinned here (deterministic; IPOPT's count on its defaults,
//!   validation/reference/same-nlp-optima.json, is in the comment).
//!
//! Alp rider and dynamic soaring, where ascent and IPOPT reach different local optima of the
//! same NLP, are held to ascent's optimum as IPOPT confirms it; the examples and the SSTO
//! problems have their own tests below.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

/// One suite problem: file stem, pinned SQP iterations, published optimum and the relative
/// distance from it allowed at the file's N (the discretization error, measured, with a
/// margin), and where the published value comes from.
struct Case {
    name: &'static str,
    iterations: u64,
    published: f64,
    published_tolerance: f64,
}

#[rustfmt::skip]
const CASES: &[Case] = &[
    // analytic sqrt(pi / g); N = 50 piecewise-constant: 4.1e-5 (IPOPT 14 iterations)
    Case { name: "brachistochrone", iterations: 5, published: 0.312480130708665, published_tolerance: 1e-4 },
    // analytic 4/(9 L), L = 1/9; linear controls: 3.1e-5 (IPOPT 11)
    Case { name: "bryson-denham", iterations: 1, published: 4.0, published_tolerance: 1e-4 },
    // COPS 3.0; 1.0e-5 (IPOPT 14)
    Case { name: "catalyst-mixing", iterations: 8, published: -0.048055, published_tolerance: 3e-5 },
    // Betts Example 6.13; 3.7e-3 at N = 50 (IPOPT 25)
    Case { name: "free-flying-robot", iterations: 13, published: 7.910, published_tolerance: 5e-3 },
    // COPS 3.0; 6.5e-6 (IPOPT 26)
    Case { name: "goddard", iterations: 10, published: 1.01283, published_tolerance: 2e-5 },
    // COPS 3.0, three phases (full thrust, singular arc, coast; validation/reference/
    // benchmark-optima.md); 6.8e-6 at 10/30/10 intervals (IPOPT 25)
    Case { name: "goddard-three-phase", iterations: 16, published: 1.01283, published_tolerance: 2e-5 },
    // Betts Example 6.15, four phases with mass drops (validation/reference/delta-iii-launch.md);
    // 7.3e-5 at 15/15/20/50 intervals, 1.8e-5 at twice as many (IPOPT 124)
    Case { name: "delta-iii-launch", iterations: 60, published: 7529.712, published_tolerance: 1e-4 },
    // COPS 3.0; 7.9e-6 at N = 50, linear controls (IPOPT 348); its constant-slope guess makes
    // the linearized end conditions inconsistent: the elastic step's true violation decides
    Case { name: "hanging-chain", iterations: 53, published: 5.06852, published_tolerance: 2e-5 },
    // COPS 3.0; 3.5e-6 (IPOPT 19)
    Case { name: "hang-glider", iterations: 41, published: 1248.03, published_tolerance: 1e-5 },
    // Rao & Mease / PSOPT; 2.9e-4 (IPOPT 10)
    Case { name: "hypersensitive", iterations: 10, published: 1.3308, published_tolerance: 5e-4 },
    // COPS 3.0 (19 copies of the model, 3 static parameters); 7.8e-6 (IPOPT 9)
    Case { name: "gas-oil-cracking", iterations: 26, published: 5.2366e-3, published_tolerance: 2e-5 },
    // Bryson & Ho, PSOPT lts; 3.5e-11 (IPOPT 10)
    Case { name: "linear-tangent-steering", iterations: 6, published: 0.554570879, published_tolerance: 1e-8 },
    // Sager, mintoc.de (relaxed); 4.3e-4 at N = 60 (IPOPT 17)
    Case { name: "lotka-volterra-fishing", iterations: 5, published: 1.34408, published_tolerance: 1e-3 },
    // GPOPS-II 320.25 s (PSOPT 321.11 s); 3.2e-3 (IPOPT 20)
    Case { name: "min-time-to-climb", iterations: 14, published: 320.25, published_tolerance: 5e-3 },
    // analytic 2 sqrt(17) (GPOPS-II/PROPT form); 2.2e-6 (IPOPT 12)
    Case { name: "moonlander", iterations: 5, published: 8.246211251235321, published_tolerance: 1e-5 },
    // Bryson & Ho; 6.5e-5 (IPOPT 16)
    Case { name: "orbit-raising", iterations: 12, published: 1.5252777, published_tolerance: 2e-4 },
    // Maurer & Augustin, PSOPT; 3.3e-4 (IPOPT 22)
    Case { name: "rayleigh-mixed", iterations: 12, published: 44.8044, published_tolerance: 1e-3 },
    // COPS 3.0; 2.6e-4 at N = 50 (IPOPT 21)
    Case { name: "robot-arm", iterations: 10, published: 9.14101, published_tolerance: 5e-4 },
    // Betts Example 6.2 (q <= 70 BTU/ft^2/s at the nodes); 2.2e-3 (IPOPT 33)
    Case { name: "shuttle-reentry-heating", iterations: 12, published: 0.534516, published_tolerance: 5e-3 },
    // Betts Example 6.1; 5.2e-5 (IPOPT 27)
    Case { name: "shuttle-reentry", iterations: 11, published: 0.595876, published_tolerance: 2e-4 },
    // Ledzewicz & Schaettler, GPOPS-II; 5.1e-5 (IPOPT 19)
    Case { name: "tumor-anti-angiogenesis", iterations: 15, published: 7571.6712, published_tolerance: 2e-4 },
    // PROPT Case Study 6.1; 5.9e-5 (IPOPT 14)
    Case { name: "van-der-pol", iterations: 4, published: 2.867259538, published_tolerance: 2e-4 },
];

/// Relative distance allowed from the same-NLP IPOPT optimum.
const SAME_NLP_TOLERANCE: f64 = 1e-7;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The same-NLP optima by file path relative to the repository root.
fn same_nlp_optima() -> Vec<(String, f64)> {
    let path = root().join("validation/reference/same-nlp-optima-tight.json");
    let text = std::fs::read_to_string(&path).expect("the same-NLP reference file");
    let file: Value = serde_json::from_str(&text).unwrap();
    assert!(
        file["ipopt_options"]
            .as_array()
            .unwrap()
            .contains(&Value::from("tol=1e-12")),
        "the reference run is IPOPT at tol = 1e-12"
    );
    file["results"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["success"] == true)
        .map(|r| {
            (
                r["file"].as_str().unwrap().to_string(),
                r["objective"].as_f64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn every_suite_problem_converges_on_the_defaults_to_its_same_nlp_optimum() {
    let optima = same_nlp_optima();
    let mut failures = Vec::new();
    for case in CASES {
        let file = format!("problems/benchmarks/{}.json", case.name);
        let text = std::fs::read_to_string(root().join(&file)).unwrap();
        let problem: Value = serde_json::from_str(&text).unwrap();
        let solver = problem["solver"].as_object().cloned().unwrap_or_default();
        assert!(
            solver.keys().all(|k| k == "max_iterations"),
            "{file} sets solver options beyond max_iterations: {solver:?}"
        );
        let (code, r) = solve(&file, case.name);
        let objective = r["objective"].as_f64().unwrap();
        let reference = optima
            .iter()
            .find(|(f, _)| *f == file)
            .unwrap_or_else(|| panic!("no same-NLP optimum for {file}"))
            .1;
        let same_nlp = (objective - reference).abs() / reference.abs();
        let published = (objective - case.published).abs() / case.published.abs();
        let iterations = r["iterations"].as_u64().unwrap();
        println!(
            "{:26} {} {:3} iterations, {objective:.12e}: {same_nlp:.1e} from IPOPT, {published:.1e} from the published {}",
            case.name, r["status"], iterations, case.published
        );
        if code != Some(0) || r["status"] != "Converged" {
            failures.push(format!("{}: {} (exit {:?})", case.name, r["status"], code));
        }
        if same_nlp > SAME_NLP_TOLERANCE {
            failures.push(format!(
                "{}: {objective} is {same_nlp:.1e} from the same-NLP optimum {reference}",
                case.name
            ));
        }
        if published > case.published_tolerance {
            failures.push(format!(
                "{}: {objective} is {published:.1e} from the published {} (allowed {:.0e})",
                case.name, case.published, case.published_tolerance
            ));
        }
        if iterations != case.iterations {
            failures.push(format!(
                "{}: {iterations} SQP iterations, pinned {}",
                case.name, case.iterations
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Newton's local convergence on free-final-time problems: the final-time copy of the first
/// node is a free direction of the stage-wise convexification's initial stage, so the QP is
/// the exact-Hessian QP only if that direction keeps its exact curvature. Over the last three
/// iterates (whole steps) the stationarity must fall superlinearly, each at most the previous
/// one to the power 1.5 or to the rounding level 1e-10 (with the curvature clipped there
/// hang glider's fell by a constant factor of about 7 per iteration, 3.7e-5, 5.2e-6, 7.4e-7:
/// linear convergence).
#[test]
fn free_final_time_problems_end_with_superlinear_convergence() {
    for name in ["hang-glider", "shuttle-reentry", "min-time-to-climb"] {
        let file = format!("problems/benchmarks/{name}.json");
        let (code, r) = solve(&file, &format!("order-{name}"));
        assert_eq!(code, Some(0), "{name}");
        let history = r["history"].as_array().unwrap();
        let tail: Vec<f64> = history[history.len() - 3..]
            .iter()
            .map(|h| {
                assert_eq!(
                    h["step_length"], 1.0,
                    "{name}: a shortened step in the tail"
                );
                h["stationarity"].as_f64().unwrap()
            })
            .collect();
        for w in tail.windows(2) {
            assert!(
                w[1] <= w[0].powf(1.5).max(1e-10),
                "{name}: stationarity {:.2e} -> {:.2e} is not superlinear ({tail:?})",
                w[0],
                w[1]
            );
        }
    }
}

/// Both SSTO problems (the built-in, calibrated vehicle) on the defaults: Converged, to 1e-7,
/// at the local optimum of the identical NLP that CasADi + IPOPT finds
/// (validation/reference/same-nlp-optima-ssto.json: minimum time confirmed by IPOPT at
/// `tol = 1e-12` started from ascent's solution; minimum fuel IPOPT on its defaults from the
/// file's guess, ascent's point a strict local minimum by the peer's second-order check), in
/// the pinned SQP iterations (IPOPT on its defaults from the file's guess: 52 and 48).
#[test]
fn both_ssto_problems_converge_on_the_defaults_to_their_same_nlp_optima() {
    let path = root().join("validation/reference/same-nlp-optima-ssto.json");
    let reference: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    for (name, iterations) in [("ssto-min-fuel", 98), ("ssto-min-time", 28)] {
        let file = format!("problems/{name}.json");
        let entry = optimum_entry(&reference, &file);
        let optimum = entry["objective"].as_f64().unwrap();
        let (code, r) = solve(&file, name);
        assert_eq!(code, Some(0), "{name}");
        assert_eq!(r["status"], "Converged", "{name}");
        let objective = r["objective"].as_f64().unwrap();
        let distance = (objective - optimum).abs() / optimum.abs();
        assert!(
            distance <= SAME_NLP_TOLERANCE,
            "{name}: {objective} is {distance:.1e} from the same-NLP optimum {optimum}"
        );
        assert_eq!(r["iterations"], iterations, "{name}");
        if name == "ssto-min-fuel" {
            // the final time is not the objective: the fuel is flat in it near the optimum,
            // and IPOPT stops at its default tolerance, so it agrees to the measured 3.6e-6
            // (the objectives to 1.6e-8)
            let tf = r["final_time"].as_f64().unwrap();
            let reference = entry["final_time"].as_f64().unwrap();
            let distance = (tf - reference).abs() / reference;
            assert!(
                distance <= 1e-5,
                "{name}: final time {tf} s is {distance:.1e} from {reference} s"
            );
        }
    }
}

/// The minimum-fuel SSTO with an engine-off zoom phase (problems/ssto-min-fuel-zoom.json):
/// the optimizer shortens the zoom to nothing, so the two-phase solution is a one-phase
/// trajectory, at a local optimum of the one-phase NLP confirmed by IPOPT: not the one the
/// one-phase file reaches from its guess (111,183.27 lb) but the other one, 111,163.61 lb
/// (`other_local_optima` in validation/reference/same-nlp-optima-ssto.json), reached through a
/// different NLP (two phases, 60 intervals, free switch).
#[test]
fn the_ssto_zoom_phase_shrinks_to_nothing_and_the_optimum_is_the_one_phase_optimum() {
    let path = root().join("validation/reference/same-nlp-optima-ssto.json");
    let reference: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let one_phase = entry_in(
        &reference["other_local_optima"],
        "problems/ssto-min-fuel.json",
    )["objective"]
        .as_f64()
        .unwrap();
    let (code, r) = solve("problems/ssto-min-fuel-zoom.json", "ssto-zoom");
    assert_eq!(code, Some(0));
    assert_eq!(r["status"], "Converged");
    let objective = r["objective"].as_f64().unwrap();
    let distance = (objective - one_phase).abs() / one_phase;
    assert!(
        distance <= SAME_NLP_TOLERANCE,
        "{objective} lb is {distance:.1e} from the one-phase local optimum {one_phase} lb"
    );
    let phases = r["phases"].as_array().unwrap();
    assert_eq!(phases.len(), 2);
    assert_eq!(phases[1]["name"], "zoom");
    let zoom = phases[1]["duration"].as_f64().unwrap();
    assert!(zoom.abs() < 1e-6, "the zoom lasts {zoom} s");
    assert_eq!(r["iterations"], 60);
}

/// The entry of `file` in a same-NLP reference file.
fn optimum_entry<'a>(reference: &'a Value, file: &str) -> &'a Value {
    entry_in(&reference["results"], file)
}

/// The entry of `file` in a list of a reference file (`results`, `other_local_optima`).
fn entry_in<'a>(list: &'a Value, file: &str) -> &'a Value {
    list.as_array()
        .unwrap()
        .iter()
        .find(|r| r["file"] == file)
        .unwrap_or_else(|| panic!("no same-NLP optimum for {file}"))
}

/// Runs `ascent solve` on `file` (relative to the repository) and returns the exit code and
/// the result file.
fn solve(file: &str, scratch: &str) -> (Option<i32>, Value) {
    let dir = std::env::temp_dir().join(format!("ascent-suite-{scratch}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("result.json");
    let o = Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args(["solve", root().join(file).to_str().unwrap(), "-o"])
        .arg(&out)
        .output()
        .expect("run the ascent binary");
    let r = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    (o.status.code(), r)
}

/// The two suite files where ascent and IPOPT, each from the file's guess, reach different
/// local optima of the identical NLP: ascent's point is confirmed a local optimum by IPOPT
/// started there (`tol = 1e-12`, no bound relaxation, a warm-start barrier; it stays within
/// 1e-10) and by the peer's second-order check (validation/peers/casadi/check_point.py), both
/// in validation/reference/same-nlp-optima-local.json. IPOPT's optima from the file's guess
/// are lower: alp rider 2879.6040 (0.14% below ascent's 2883.5410; Betts' published 2030.86
/// needs a finer grid than N = 100, validation/reference/suite-b.md), dynamic soaring
/// 0.0636500 (0.098% below 0.0637126).
#[test]
fn alp_rider_and_dynamic_soaring_converge_to_a_confirmed_local_optimum_of_the_same_nlp() {
    let path = root().join("validation/reference/same-nlp-optima-local.json");
    let reference: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    for (name, iterations) in [("alp-rider", 104), ("dynamic-soaring", 28)] {
        let file = format!("problems/benchmarks/{name}.json");
        let optimum = optimum_entry(&reference, &file)["objective"]
            .as_f64()
            .unwrap();
        let (code, r) = solve(&file, name);
        assert_eq!(code, Some(0), "{name}: {}", r["message"]);
        assert_eq!(r["status"], "Converged", "{name}");
        let objective = r["objective"].as_f64().unwrap();
        let distance = (objective - optimum).abs() / optimum.abs();
        assert!(
            distance <= SAME_NLP_TOLERANCE,
            "{name}: {objective} is {distance:.1e} from the confirmed local optimum {optimum}"
        );
        assert_eq!(r["iterations"], iterations, "{name}");
    }
}

/// The two example files with static parameters, at the same-NLP optimum (IPOPT,
/// `tol = 1e-12`): static-parameter's objective (analytic 1/2) and parameter-estimation's
/// estimated rate k (analytic 0.7 1/h; its objective, a sum of squared residuals of exact
/// data, is zero to rounding, so the parameter is what is compared).
#[test]
fn the_static_parameter_examples_reach_their_same_nlp_optima() {
    let path = root().join("validation/reference/same-nlp-optima-tight.json");
    let reference: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let close = |a: f64, b: f64| (a - b).abs() <= SAME_NLP_TOLERANCE * b.abs();
    let file = "problems/examples/static-parameter.json";
    let entry = optimum_entry(&reference, file);
    let (code, r) = solve(file, "static-parameter");
    assert_eq!(code, Some(0));
    let objective = r["objective"].as_f64().unwrap();
    let optimum = entry["objective"].as_f64().unwrap();
    assert!(close(objective, optimum), "{objective} vs {optimum}");
    let p = r["static_parameters"]["p"].as_f64().unwrap();
    assert!(
        close(p, entry["static_parameters"]["p"].as_f64().unwrap()),
        "p = {p}"
    );
    let file = "problems/examples/parameter-estimation.json";
    let entry = optimum_entry(&reference, file);
    let (code, r) = solve(file, "parameter-estimation");
    assert_eq!(code, Some(0));
    let k = r["static_parameters"]["k"].as_f64().unwrap();
    let optimum = entry["static_parameters"]["k"].as_f64().unwrap();
    assert!(close(k, optimum), "k = {k} 1/h vs {optimum} 1/h");
}
