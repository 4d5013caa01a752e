//! `ascent sweep` (docs/sweeps.md) through the binary: a grid of brachistochrones whose
//! optima are known in closed form, warm starts, a failing case kept as data, shards whose
//! union is the unsharded sweep bit for bit, and bad sweep input refused before any work.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::{json, Value};

mod common;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(test: &str) -> PathBuf {
    common::fresh_scratch("sweep", test)
}

fn ascent_sweep(sweep: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ascent"))
        .arg("sweep")
        .arg(sweep)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .expect("run the ascent binary")
}

fn write_sweep(dir: &Path, sweep: &Value) -> PathBuf {
    let path = dir.join("test.sweep.json");
    std::fs::write(&path, serde_json::to_string_pretty(sweep).unwrap()).unwrap();
    path
}

fn base() -> String {
    root()
        .join("problems/benchmarks/brachistochrone.json")
        .display()
        .to_string()
}

/// The result files of a sweep folder by case name, with the wall-clock fields removed
/// (everything else must match bit for bit).
fn results(dir: &Path) -> BTreeMap<String, Value> {
    let mut all = BTreeMap::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if let Some(case) = name.strip_suffix(".result.json") {
            let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
            v.as_object_mut().unwrap().remove("solve_seconds");
            all.insert(case.to_string(), v);
        }
    }
    all
}

/// summary.csv rows as column -> value maps.
fn summary(dir: &Path) -> Vec<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(dir.join("summary.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            let cells: Vec<&str> = split_csv(l);
            header
                .iter()
                .cloned()
                .zip(cells.iter().map(|c| c.to_string()))
                .collect()
        })
        .collect()
}

/// Splits a CSV line whose quoted cells hold no escaped quotes.
fn split_csv(line: &str) -> Vec<&str> {
    let mut cells = Vec::new();
    let (mut start, mut quoted) = (0, false);
    for (i, c) in line.char_indices() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => {
                cells.push(line[start..i].trim_matches('"'));
                start = i + 1;
            }
            _ => {}
        }
    }
    cells.push(line[start..].trim_matches('"'));
    cells
}

#[test]
fn a_grid_of_brachistochrones_reaches_the_closed_form_optima_with_fewer_iterations_warm() {
    // tf = sqrt(pi x_f / g) for a slide from rest to x = x_f with free y (Bryson & Ho 2.7)
    let sweep = root().join("problems/sweeps/brachistochrone.sweep.json");
    let d = scratch("grid");
    let warm = d.join("warm");
    let o = ascent_sweep(&sweep, &warm, &["--jobs", "2"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let rows = summary(&warm);
    assert_eq!(rows.len(), 6);
    let r = results(&warm);
    assert_eq!(r.len(), 6);
    for (k, (xf, g)) in [
        (0.5, 32.174),
        (0.5, 5.32),
        (1.0, 32.174),
        (1.0, 5.32),
        (2.0, 32.174),
        (2.0, 5.32),
    ]
    .into_iter()
    .enumerate()
    {
        let case = &r[&format!("case-{k:04}")];
        assert_eq!(case["status"], "Converged");
        let tf = case["objective"].as_f64().unwrap();
        let exact = (std::f64::consts::PI * xf / g).sqrt();
        assert!(
            (tf / exact - 1.0).abs() < 1e-3,
            "case {k}: {tf} against {exact}"
        );
        assert_eq!(case["overrides"]["/final/x"], json!(xf).to_string());
    }
    // the same sweep without warm starts: the same optima, more iterations in all
    let mut cold: Value = serde_json::from_str(&std::fs::read_to_string(&sweep).unwrap()).unwrap();
    cold["base"] = json!(base());
    cold["warm_start"] = json!("none");
    let cold_path = write_sweep(&d, &cold);
    let cold_out = d.join("cold");
    let o = ascent_sweep(&cold_path, &cold_out, &["--jobs", "2"]);
    assert_eq!(o.status.code(), Some(0));
    let iterations = |rows: &[BTreeMap<String, String>]| -> usize {
        rows.iter()
            .map(|r| r["total_iterations"].parse::<usize>().unwrap())
            .sum()
    };
    let cold_rows = summary(&cold_out);
    assert!(
        iterations(&rows) < iterations(&cold_rows),
        "warm {} against cold {}",
        iterations(&rows),
        iterations(&cold_rows)
    );
    assert!(cold_rows.iter().all(|r| r["warm_start"].is_empty()));
    assert!(rows.iter().filter(|r| !r["warm_start"].is_empty()).count() >= 5);
}

#[test]
fn the_union_of_the_shards_is_the_unsharded_sweep_bit_for_bit() {
    let d = scratch("shards");
    let sweep = root().join("problems/sweeps/brachistochrone.sweep.json");
    let whole = d.join("whole");
    assert_eq!(
        ascent_sweep(&sweep, &whole, &["--jobs", "1", "-q"])
            .status
            .code(),
        Some(0)
    );
    let parallel = d.join("parallel");
    assert_eq!(
        ascent_sweep(&sweep, &parallel, &["--jobs", "2", "-q"])
            .status
            .code(),
        Some(0)
    );
    let all = results(&whole);
    assert_eq!(all, results(&parallel), "serial and 2 threads differ");
    let mut union = BTreeMap::new();
    let mut rows = 0;
    for k in 1..=4 {
        let out = d.join(format!("shard-{k}"));
        let o = ascent_sweep(&sweep, &out, &["--shard", &format!("{k}/4"), "-q"]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let part = results(&out);
        rows += summary(&out).len();
        for (name, v) in part {
            assert!(
                union.insert(name.clone(), v).is_none(),
                "{name} in two shards"
            );
        }
    }
    assert_eq!(rows, 6);
    assert_eq!(union, all);
}

#[test]
fn a_failing_case_is_reported_and_the_others_are_solved() {
    let d = scratch("failing");
    let sweep = json!({
        "base": base(),
        "cases": [
            {},
            {"/solver/max_iterations": 2},
            {"/model/dynamics/v": "g * cos(theta) / 0"},
            {"/final/x": 1.5}
        ],
        "warm_start": "none"
    });
    let path = write_sweep(&d, &sweep);
    let out = d.join("out");
    let o = ascent_sweep(&path, &out, &[]);
    assert_eq!(
        o.status.code(),
        Some(12),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let rows = summary(&out);
    let status: Vec<&str> = rows.iter().map(|r| r["status"].as_str()).collect();
    assert_eq!(status[0], "Converged");
    assert_eq!(status[1], "MaxIterations");
    assert_ne!(status[2], "Converged");
    assert_eq!(status[3], "Converged");
    let r = results(&out);
    assert_eq!(r["case-0001"]["iterations"], 2);
    assert!(r.contains_key("case-0003"));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("2 of 4 cases converged"), "{stdout}");
}

#[test]
fn bad_sweep_input_names_the_case_and_the_pointer_before_any_work() {
    let d = scratch("bad");
    let cases = [
        (
            json!({"base": base(), "cases": [{"/final/x": 2.0}, {"/model/nothing/here": 1}]}),
            "cases[1]./model/nothing/here",
        ),
        (json!({"base": base()}), "has no cases"),
        (
            json!({"base": base(), "grid": {"/final/x": []}}),
            "grid./final/x",
        ),
        (
            json!({"base": "missing.json", "cases": [{}]}),
            "missing.json",
        ),
        (
            json!({"base": base(), "cases": [{}], "warm_start": "sideways"}),
            "warm_start",
        ),
    ];
    for (k, (sweep, expected)) in cases.into_iter().enumerate() {
        let path = write_sweep(&d, &sweep);
        let out = d.join(format!("out-{k}"));
        let o = ascent_sweep(&path, &out, &[]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "case {k}: {stderr}");
        assert!(
            stderr.contains("test.sweep.json") && stderr.contains(expected),
            "case {k}: {stderr}"
        );
        assert!(!out.join("summary.csv").exists());
    }
    let sweep = root().join("problems/sweeps/brachistochrone.sweep.json");
    let o = ascent_sweep(&sweep, &d.join("s"), &["--shard", "5/4"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--shard"));
}
