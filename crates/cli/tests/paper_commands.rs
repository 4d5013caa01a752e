//! The paper's commands through the binary: `vehicle`, `energy-state`, and the argument
//! checks of `compare` (the full comparison runs in tests/ssto_regression.rs).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

fn ascent(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args(args)
        .current_dir(repo(""))
        .output()
        .expect("run the ascent binary")
}

/// `ascent vehicle` at three points of validation/reference/vehicle-points.json (the SSTO
/// start, the inlet pressure limit, phi = 0): every number of its JSON report equals the
/// independent CasADi port's (validation/peers/casadi/hypersonic_vehicle.py) to 1e-9
/// relative, the energy height also Eq. (8) with g0 = 32.174049 ft/s^2, and a negative angle
/// of attack is accepted as a value.
#[test]
fn vehicle_condition_report_matches_the_independent_port() {
    let reference: Value = serde_json::from_str(
        &std::fs::read_to_string(repo("validation/reference/vehicle-points.json")).unwrap(),
    )
    .unwrap();
    for label in ["SSTO start", "inlet pressure limit", "phi 0.0"] {
        let point = reference["points"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["label"] == label)
            .unwrap_or_else(|| panic!("no reference point {label}"));
        let input = |k: &str| point["inputs"][k].as_f64().unwrap().to_string();
        let (h, v) = (input("h_ft"), input("v_ft_per_s"));
        let o = ascent(&[
            "vehicle",
            "--h",
            &h,
            "--v",
            &v,
            "--alpha",
            &input("alpha_rad"),
            "--phi",
            &input("phi"),
            "--gamma",
            &input("gamma_rad"),
            "--weight",
            &input("weight_lb"),
        ]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{label}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let r: Value = serde_json::from_slice(&o.stdout).unwrap();
        for (key, theirs) in point["values"].as_object().unwrap() {
            let theirs = theirs.as_f64().unwrap();
            let mine = r[key]
                .as_f64()
                .unwrap_or_else(|| panic!("{label}: {key} missing"));
            let scale = mine.abs().max(theirs.abs()).max(1e-12);
            assert!(
                (mine - theirs).abs() <= 1e-9 * scale,
                "{label}: {key} = {mine}, the port {theirs}"
            );
        }
        let g0 = 32.174049;
        let (h, v): (f64, f64) = (h.parse().unwrap(), v.parse().unwrap());
        let e = r["energy_height_ft"].as_f64().unwrap();
        assert!(
            (e - (h + v * v / (2.0 * g0))).abs() <= 1e-9 * e,
            "{label}: E = {e}"
        );
    }
    let o = ascent(&[
        "vehicle", "--h", "60000", "--v", "10000", "--alpha", "-0.05", "--phi", "1",
    ]);
    assert_eq!(o.status.code(), Some(0));
}

#[test]
fn vehicle_needs_no_file_and_works_from_any_directory() {
    // the built-in vehicle is compiled in: from a directory with no problems/ folder the
    // report equals the one of the shipped parameter file, bit for bit
    let elsewhere = std::env::temp_dir().join(format!("ascent-cwd-{}", std::process::id()));
    std::fs::create_dir_all(&elsewhere).unwrap();
    let condition = [
        "vehicle", "--h", "100000", "--v", "15000", "--alpha", "0.03", "--phi", "0.8",
    ];
    let built_in = Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args(condition)
        .current_dir(&elsewhere)
        .output()
        .unwrap();
    assert_eq!(
        built_in.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&built_in.stderr)
    );
    let file = repo("problems/vehicles/generic-hypersonic.json");
    let mut with_file: Vec<&str> = condition.to_vec();
    with_file.extend(["--vehicle", file.to_str().unwrap()]);
    let from_file = ascent(&with_file);
    assert_eq!(from_file.status.code(), Some(0));
    assert_eq!(built_in.stdout, from_file.stdout);
}

#[test]
fn vehicle_outside_its_validity_is_bad_input() {
    let o = ascent(&[
        "vehicle", "--h", "60000", "--v", "10000", "--alpha", "0.6", "--phi", "1",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("alpha"), "{err}");
}

#[test]
fn energy_state_analysis_writes_its_result() {
    let dir = std::env::temp_dir().join(format!("ascent-es-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("es.json");
    let o = ascent(&[
        "energy-state",
        "problems/ssto-energy-state.json",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let fuel = r["min_fuel"]["fuel_lb"].as_f64().unwrap();
    let w = r["min_fuel"]["final_weight_lb"].as_f64().unwrap();
    assert!(
        (fuel + w - 300_000.0).abs() < 1e-6,
        "fuel {fuel} + final weight {w}"
    );
    assert_eq!(r["time_scale"]["points"].as_array().unwrap().len(), 13);
}

#[test]
fn energy_state_bad_file_is_bad_input() {
    let dir = std::env::temp_dir().join(format!("ascent-es-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("bad.json");
    std::fs::write(&p, r#"{"vehicle": "missing.json", "mision": {}}"#).unwrap();
    let o = ascent(&["energy-state", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("mision"));
}

/// `compare` on copies of the SSTO files limited to 2 SQP iterations: no full-dynamic solve
/// converges, so the exit code is 9, and the report, comparison.json and the figures are
/// written all the same, saying so.
#[test]
fn compare_without_a_converged_solution_exits_with_code_9_and_writes_its_outputs() {
    let dir = std::env::temp_dir().join(format!("ascent-compare-9-{}", std::process::id()));
    let problems = dir.join("problems");
    std::fs::create_dir_all(problems.join("vehicles")).unwrap();
    std::fs::copy(
        repo("problems/vehicles/generic-hypersonic.json"),
        problems.join("vehicles/generic-hypersonic.json"),
    )
    .unwrap();
    for name in ["ssto-min-fuel", "ssto-min-time"] {
        let mut p: Value = serde_json::from_str(
            &std::fs::read_to_string(repo(&format!("problems/{name}.json"))).unwrap(),
        )
        .unwrap();
        p["solver"]["max_iterations"] = Value::from(2);
        std::fs::write(problems.join(format!("{name}.json")), p.to_string()).unwrap();
    }
    let out = dir.join("out");
    let report = out.join("REPORT.md");
    let o = ascent(&[
        "compare",
        "--problems",
        "min-time",
        "--problem-dir",
        problems.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(9),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let c: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("comparison.json")).unwrap())
            .unwrap();
    let p = &c["problems"][0];
    assert!(p["reported"].is_null());
    for f in p["full"].as_array().unwrap() {
        assert_eq!(f["status"], "MaxIterations");
        assert_eq!(f["iterations"], 2);
    }
    let text = std::fs::read_to_string(&report).unwrap();
    assert!(
        text.contains("min-time: no converged full-dynamic solution"),
        "{text}"
    );
    assert!(out.join("min-time-time-histories.svg").exists());
}

#[test]
fn compare_rejects_an_unknown_problem() {
    let o = ascent(&["compare", "--problems", "min-fuel,max-range"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("max-range"));
}

#[test]
fn bench_prints_a_table_and_rejects_bad_interval_lists() {
    let o = ascent(&[
        "bench",
        "problems/benchmarks/brachistochrone.json",
        "--intervals",
        "10,20",
        "--repeat",
        "1",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let out = String::from_utf8_lossy(&o.stdout);
    let rows: Vec<&str> = out
        .lines()
        .filter(|l| l.starts_with("| brachistochrone"))
        .collect();
    assert_eq!(rows.len(), 2, "{out}");
    assert!(rows.iter().all(|r| r.contains("Converged")), "{out}");
    let o = ascent(&[
        "bench",
        "problems/benchmarks/brachistochrone.json",
        "--intervals",
        "10,x",
    ]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn vehicle_problem_plots_include_altitude_against_velocity() {
    // a 5-interval, 3-iteration run is enough to write the plots
    let dir = std::env::temp_dir().join(format!("ascent-ssto-plots-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(repo("problems/ssto-min-fuel.json"))
        .unwrap()
        .replace("\"intervals\": 50", "\"intervals\": 5")
        .replace("\"max_iterations\": 500", "\"max_iterations\": 3")
        .replace(
            "\"vehicles/generic-hypersonic.json\"",
            &format!("{:?}", repo("problems/vehicles/generic-hypersonic.json")),
        );
    let p = dir.join("short.json");
    std::fs::write(&p, text).unwrap();
    let plots = dir.join("plots");
    let o = ascent(&[
        "solve",
        p.to_str().unwrap(),
        "-o",
        dir.join("r.json").to_str().unwrap(),
        "--plots",
        plots.to_str().unwrap(),
    ]);
    assert!(
        matches!(o.status.code(), Some(0) | Some(3..=8)),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for f in ["states.svg", "controls.svg", "altitude-velocity.svg"] {
        let svg = std::fs::read_to_string(plots.join(f)).unwrap_or_else(|_| panic!("{f} written"));
        assert!(svg.contains("<svg"), "{f}");
    }
}

#[test]
fn compare_runs_from_any_directory_on_its_compiled_in_problem_files() {
    // from a directory with no problems/ folder, compare uses the copies of the repository's
    // files compiled into the binary: its results equal those of the files, bit for bit
    let elsewhere = std::env::temp_dir().join(format!("ascent-compare-cwd-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&elsewhere);
    std::fs::create_dir_all(&elsewhere).unwrap();
    let embedded = Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args([
            "compare",
            "--problems",
            "min-time",
            "--out",
            "out",
            "--report",
            "out/REPORT.md",
        ])
        .current_dir(&elsewhere)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&embedded.stderr);
    assert_eq!(embedded.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("the problem files compiled into the binary"),
        "{stderr}"
    );
    let from_files = elsewhere.join("from-files");
    let files = ascent(&[
        "compare",
        "--problems",
        "min-time",
        "--problem-dir",
        "problems",
        "--out",
        from_files.to_str().unwrap(),
        "--report",
        from_files.join("REPORT.md").to_str().unwrap(),
    ]);
    assert_eq!(files.status.code(), Some(0));
    let read = |p: PathBuf| std::fs::read_to_string(p).unwrap();
    assert_eq!(
        read(elsewhere.join("out/comparison.json")),
        read(from_files.join("comparison.json"))
    );
}
