//! `ascent solve` overrides (docs/cli.md): `--intervals`, `--max-iterations`, `--tolerance`,
//! `--guess RESULT.json`, `--verbosity` / `--quiet`, driven through the binary; each is
//! applied, recorded in the result file, and a bad value is refused before any work.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

mod common;

/// The brachistochrone's published optimum (final time, s; docs/benchmarks, suite.rs).
const BRACHISTOCHRONE_OPTIMUM: f64 = 0.312480130708665;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(test: &str) -> PathBuf {
    common::scratch("overrides", test)
}

fn ascent_solve(problem: &str, out: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ascent"))
        .arg("solve")
        .arg(root().join(problem))
        .arg("-o")
        .arg(out)
        .args(extra)
        .output()
        .expect("run the ascent binary")
}

fn read(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn a_warm_start_on_a_finer_grid_converges_closer_to_the_published_optimum() {
    let d = scratch("warm");
    let coarse = d.join("n50.json");
    let o = ascent_solve("problems/benchmarks/brachistochrone.json", &coarse, &["-q"]);
    assert_eq!(o.status.code(), Some(0));
    let r50 = read(&coarse);
    let fine = d.join("n200.json");
    let o = ascent_solve(
        "problems/benchmarks/brachistochrone.json",
        &fine,
        &["--intervals", "200", "--guess", coarse.to_str().unwrap()],
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let r200 = read(&fine);
    assert_eq!(r200["status"], "Converged");
    assert_eq!(r200["nodes"]["times"].as_array().unwrap().len(), 201);
    assert_eq!(r200["overrides"]["intervals"], "200");
    assert_eq!(
        r200["overrides"]["guess"],
        coarse.to_str().unwrap(),
        "the guess file is recorded as given"
    );
    // piecewise-constant controls: the error in the optimum falls like 1/N^2 (16x from 50
    // to 200 intervals); at least 8x is asserted
    let e50 = (r50["objective"].as_f64().unwrap() - BRACHISTOCHRONE_OPTIMUM).abs();
    let e200 = (r200["objective"].as_f64().unwrap() - BRACHISTOCHRONE_OPTIMUM).abs();
    assert!(
        e200 < e50 / 8.0,
        "errors {e50:e} (N = 50) and {e200:e} (N = 200)"
    );
    // the warm start needs fewer iterations than the file's own guess at N = 200
    let cold = d.join("cold.json");
    let o = ascent_solve(
        "problems/benchmarks/brachistochrone.json",
        &cold,
        &["-q", "--intervals", "200"],
    );
    assert_eq!(o.status.code(), Some(0));
    let rc = read(&cold);
    assert!(
        r200["iterations"].as_u64() < rc["iterations"].as_u64(),
        "warm {} vs cold {} iterations",
        r200["iterations"],
        rc["iterations"]
    );
    let (a, b) = (
        r200["objective"].as_f64().unwrap(),
        rc["objective"].as_f64().unwrap(),
    );
    assert!((a - b).abs() <= 1e-8 * b, "warm {a} vs cold {b}");
}

#[test]
fn iteration_limit_tolerance_and_quiet_are_applied_and_recorded() {
    let d = scratch("limits");
    let out = d.join("r.json");
    let o = ascent_solve(
        "problems/benchmarks/goddard.json",
        &out,
        &["--max-iterations", "2", "--tolerance", "1e-10", "--quiet"],
    );
    assert_eq!(o.status.code(), Some(4), "MaxIterations has exit code 4");
    let r = read(&out);
    assert_eq!(r["status"], "MaxIterations");
    assert_eq!(r["iterations"], 2);
    assert_eq!(r["overrides"]["max-iterations"], "2");
    assert_eq!(r["overrides"]["tolerance"], "1e-10");
    assert_eq!(r["overrides"]["verbosity"], "0");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !stderr.contains("inf_pr"),
        "--quiet: no iteration log, got {stderr}"
    );
    // without overrides the result records none
    let plain = d.join("plain.json");
    let o = ascent_solve("problems/benchmarks/brachistochrone.json", &plain, &[]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(read(&plain)["overrides"], serde_json::json!({}));
    assert!(String::from_utf8_lossy(&o.stderr).contains("inf_pr"));
}

#[test]
fn bad_override_values_are_refused_before_any_work() {
    let d = scratch("bad");
    let out = d.join("r.json");
    let missing = d.join("no-such-result.json");
    for (args, needle) in [
        (vec!["--intervals", "0"], "--intervals"),
        (vec!["--tolerance", "0"], "positive"),
        (vec!["--tolerance=-1e-8"], "positive"),
        (vec!["--verbosity", "3"], "--verbosity"),
        (
            vec!["--guess", missing.to_str().unwrap()],
            "no-such-result.json",
        ),
    ] {
        let o = ascent_solve("problems/benchmarks/brachistochrone.json", &out, &args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(!out.exists(), "{args:?}: no result for refused input");
    }
}

#[test]
fn the_log_header_lists_the_options_set_and_the_log_prints_numbers_as_ipopt_does() {
    let d = scratch("header");
    let out = ascent_solve(
        "problems/benchmarks/goddard.json",
        &d.join("r.json"),
        &["--intervals", "60"],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    // the file sets max_iterations; the command line sets the intervals
    assert!(
        lines[0]
            .contains("60 intervals, piecewise-constant controls, RK4 with 4 steps per interval")
            && lines[0].contains("the log's objective column is -objective / 1e0"),
        "{}",
        lines[0]
    );
    assert_eq!(
        lines[1],
        "options other than the defaults: solver.max_iterations = 300, --intervals 60"
    );
    assert!(
        lines[2].starts_with("NLP: 304 variables, 240 constraints"),
        "{}",
        lines[2]
    );
    // every iteration line: objective with 8 digits, the rest with 2, signed 2-digit exponents
    let scientific = |s: &str, digits: usize| {
        let (mantissa, exponent) = s.split_once('e').unwrap_or(("", ""));
        let (whole, fraction) = mantissa
            .trim_start_matches('-')
            .split_once('.')
            .unwrap_or(("", ""));
        whole.len() == 1
            && fraction.len() == digits
            && (exponent.starts_with('+') || exponent.starts_with('-'))
            && exponent.len() == 3
    };
    let iterations: Vec<&&str> = lines
        .iter()
        .filter(|l| l.trim_start().starts_with(char::is_numeric) && !l.contains(':'))
        .collect();
    assert!(iterations.len() > 3, "{stderr}");
    for l in iterations {
        let cols: Vec<&str> = l.split_whitespace().collect();
        assert!(scientific(cols[1], 8), "{l}");
        assert!(cols[2..5].iter().all(|c| scientific(c, 2)), "{l}");
    }
    // the defaults alone: "none"
    let text =
        std::fs::read_to_string(root().join("problems/benchmarks/brachistochrone.json")).unwrap();
    let mut file: Value = serde_json::from_str(&text).unwrap();
    let top = file.as_object_mut().unwrap();
    top.remove("solver");
    top.insert("transcription".into(), serde_json::json!({"intervals": 50}));
    let p = d.join("defaults.json");
    std::fs::write(&p, file.to_string()).unwrap();
    let plain = ascent_solve(p.to_str().unwrap(), &d.join("b.json"), &[]);
    let stderr = String::from_utf8_lossy(&plain.stderr);
    assert_eq!(plain.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("\noptions other than the defaults: none\n"),
        "{stderr}"
    );
}
