//! Regression validation of the energy-state vs full-dynamic comparison: re-runs both methods
//! on both problems and fails when a key number drifts from validation/baselines/ssto.json
//! beyond its stated tolerance (ascent_compare::tolerance).
//!
//! The test only checks. Regenerate the baselines on purpose with
//! `ascent compare --write-baselines validation/baselines/ssto.json` and commit the file with
//! the reason.

use ascent_compare::{calibration_score, run_comparison, write_outputs, Baselines, CompareOptions};

const BASELINE_FILE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../validation/baselines/ssto.json"
);
const PROBLEM_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../problems");

#[test]
fn energy_state_and_full_dynamic_results_match_the_baselines() {
    let run = run_comparison(&CompareOptions::new(PROBLEM_DIR)).expect("comparison runs");
    let comparison = &run.comparison;
    let current = Baselines::from_comparison(comparison, "this test's run");
    for p in &comparison.problems {
        for f in &p.full {
            eprintln!(
                "{} from {}: {} in {} iterations, {:.1} s; fuel {:.0} lb, time {:.1} s, re-integration deviation {:.1e}",
                p.problem.name(), f.guess, f.status, f.iterations, f.solve_seconds, f.fuel_lb, f.time_s, f.reintegration_deviation
            );
            if p.problem.name() == "min-time" {
                // phi sits at its upper bound on 49 of 50 intervals; the stage-wise recursion
                // that carries the active constraints keeps the final QPs exact-Hessian ones,
                // so the solve converges to the tolerance (it ended at the acceptable level
                // after a linear tail before)
                assert_eq!(f.status, "Converged", "min-time from {}", f.guess);
            }
            if f.converged {
                // a converged solution satisfies its constraints and its re-integration
                assert!(
                    f.max_continuity_defect < 1e-6,
                    "{}: defect {}",
                    p.problem.name(),
                    f.max_continuity_defect
                );
                assert!(f.max_constraint_violation < 1e-6);
            }
        }
    }
    // both guesses solved for both problems: the energy-state-seeded solve first
    for p in &comparison.problems {
        let guesses: Vec<&str> = p.full.iter().map(|f| f.guess.as_str()).collect();
        assert_eq!(
            guesses,
            ["energy-state", "file (linear)"],
            "{}",
            p.problem.name()
        );
    }
    // the reported solutions refined to the comparison's tolerance: met, and the finer
    // control parameterization finds at least as good an objective, within the N = 50
    // grid's discretization error (< 1%)
    for p in &comparison.problems {
        let reported = p.reported_solve().expect("a reported solution");
        let refined = p.refined.as_ref().expect("a refined solution");
        assert!(
            refined.tolerance_met,
            "{}: {}",
            p.problem.name(),
            refined.message
        );
        assert!(refined.intervals > 50);
        let (before, after) = match p.problem.name() {
            "min-fuel" => (reported.fuel_lb, refined.solve.fuel_lb),
            _ => (reported.time_s, refined.solve.time_s),
        };
        eprintln!(
            "{} refined: {} intervals, {after} against {before}",
            p.problem.name(),
            refined.intervals
        );
        assert!(
            after <= before * (1.0 + 1e-9),
            "{}: {after} > {before}",
            p.problem.name()
        );
        assert!(
            after > 0.99 * before,
            "{}: {after} against {before}",
            p.problem.name()
        );
        assert!(refined.solve.max_continuity_defect < 1e-6);
    }
    let text = std::fs::read_to_string(BASELINE_FILE)
        .expect("validation/baselines/ssto.json (write it with ascent compare --write-baselines)");
    let baseline: Baselines = serde_json::from_str(&text).expect("baseline file parses");
    let drifts = baseline.drifts(&current);
    assert!(
        drifts.is_empty(),
        "drift from the baselines:\n{}",
        drifts.join("\n")
    );
    // the paper's targets (docs/vehicle-model.md, "Calibration"): every target the committed
    // calibration meets stays met; the four it misses are named there with their numbers
    let score = calibration_score(comparison, &run.energy_state, &run.vehicle);
    let unmet: Vec<&str> = score
        .targets
        .iter()
        .filter(|t| !t.met)
        .map(|t| t.name.as_str())
        .collect();
    for t in &score.targets {
        eprintln!(
            "target {}: {} {} (goal {}) {}",
            t.name,
            t.measured,
            t.unit,
            t.goal,
            if t.met { "met" } else { "NOT met" }
        );
    }
    assert_eq!(
        unmet, UNMET_CALIBRATION_TARGETS,
        "calibration targets not met"
    );
    // REPORT.md and comparison.json do not depend on the run's wall-clock times (they go to
    // timings.md): with every time changed, both files are the same byte for byte
    let write = |comparison: &ascent_compare::Comparison, dir: &str| {
        let dir = std::env::temp_dir().join(format!("ascent-report-{}-{dir}", std::process::id()));
        let report = dir.join("REPORT.md");
        write_outputs(
            comparison,
            &run.energy_state,
            &run.vehicle,
            &dir,
            &report,
            "test",
        )
        .expect("outputs written");
        let read = |name: &str| std::fs::read_to_string(dir.join(name)).unwrap();
        (
            read("REPORT.md"),
            read("comparison.json"),
            read("timings.md"),
        )
    };
    let mut slower = comparison.clone();
    slower.energy_state_seconds += 1.0;
    for p in &mut slower.problems {
        for f in &mut p.full {
            f.solve_seconds = 2.0 * f.solve_seconds + 1.0;
        }
        if let Some(x) = &mut p.refined {
            x.total_seconds += 1.0;
            x.meshes.iter_mut().for_each(|m| m.solve_seconds += 1.0);
        }
    }
    let (a, b) = (write(comparison, "run"), write(&slower, "slower"));
    report_holds_the_runs_numbers(&a.0, comparison);
    assert_eq!(a.0, b.0, "REPORT.md depends on the timings");
    assert_eq!(a.1, b.1, "comparison.json depends on the timings");
    assert_ne!(a.2, b.2, "timings.md holds the timings");
    assert!(a.0.contains("timings.md"));
}

/// The paper's targets the calibrated vehicle does not meet (docs/vehicle-model.md,
/// "Calibration").
const UNMET_CALIBRATION_TARGETS: [&str; 4] = [
    "min-fuel zoom start altitude",
    "min-time energy-state time",
    "envelope points inside",
    "Table 3: t_W > t_E except at point 7",
];

const PAPER_RESULTS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../validation/reference/paper-reported-results.json"
);

/// The report's "Fuel and time" table holds this run's numbers (energy-state path and
/// reported full solution, rounded as printed) and the paper's, read here from
/// validation/reference/paper-reported-results.json, with the differences computed from
/// them.
fn report_holds_the_runs_numbers(report: &str, comparison: &ascent_compare::Comparison) {
    let paper: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(PAPER_RESULTS).unwrap()).unwrap();
    let table: Vec<Vec<&str>> = report
        .split("## Fuel and time")
        .nth(1)
        .expect("a Fuel and time section")
        .lines()
        .skip_while(|l| !l.starts_with("| problem"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.trim_matches('|').split('|').map(str::trim).collect())
        .collect();
    assert_eq!(table.len(), 2 * comparison.problems.len(), "{table:?}");
    for p in &comparison.problems {
        let key = match p.problem.name() {
            "min-fuel" => "min_fuel",
            _ => "min_time",
        };
        let full = p.reported_solve().expect("a reported solution");
        for (method, paper_key, fuel, time) in [
            (
                "energy state",
                "energy_state",
                p.energy_state_fuel_lb,
                p.energy_state_time_s,
            ),
            ("full dynamic", "nlp", full.fuel_lb, full.time_s),
        ] {
            let row = table
                .iter()
                .find(|r| r[0] == p.problem.name() && r[1] == method)
                .unwrap_or_else(|| panic!("{} {method}: no row in {table:?}", p.problem.name()));
            let paper_fuel = paper["results"][key][paper_key]["fuel_burned"]
                .as_f64()
                .unwrap();
            let paper_time = paper["results"][key][paper_key]["time"].as_f64().unwrap();
            let number = |s: &str| s.trim_end_matches('%').parse::<f64>().unwrap();
            assert_eq!(number(row[2]), fuel.round(), "{row:?}");
            assert_eq!(number(row[3]), time.round(), "{row:?}");
            assert_eq!(number(row[4]), paper_fuel, "{row:?}");
            assert_eq!(number(row[5]), paper_time, "{row:?}");
            let percent = |a: f64, b: f64| (1000.0 * (a / b - 1.0) * 100.0).round() / 1000.0;
            assert!(
                (number(row[6]) - percent(fuel, paper_fuel)).abs() <= 0.05,
                "{row:?}"
            );
            assert!(
                (number(row[7]) - percent(time, paper_time)).abs() <= 0.05,
                "{row:?}"
            );
        }
    }
}
