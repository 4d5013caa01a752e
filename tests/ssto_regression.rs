//! Regression validation of the energy-state vs full-dynamic comparison: re-runs both methods
//! on both problems and fails when a key number drifts from validation/baselines/ssto.json
//! beyond its stated tolerance (ascent_compare::tolerance).
//!
//! Regenerate the baselines on purpose with
//! `ASCENT_WRITE_BASELINES=1 cargo test --profile release-test -p ascent-tests --test ssto_regression`
//! (or `ascent compare --write-baselines`), and commit the file with the reason.

use ascent_compare::{run_comparison, Baselines, CompareOptions};

const BASELINE_FILE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../validation/baselines/ssto.json"
);
const PROBLEM_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../problems");

#[test]
fn energy_state_and_full_dynamic_results_match_the_baselines() {
    let comparison = run_comparison(&CompareOptions::new(PROBLEM_DIR))
        .expect("comparison runs")
        .comparison;
    let current = Baselines::from_comparison(
        &comparison,
        "ASCENT_WRITE_BASELINES=1 cargo test --profile release-test -p ascent-tests --test ssto_regression",
    );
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
    if std::env::var_os("ASCENT_WRITE_BASELINES").is_some() {
        let text = serde_json::to_string_pretty(&current).unwrap();
        std::fs::write(BASELINE_FILE, text + "\n").expect("write baselines");
        eprintln!("wrote {BASELINE_FILE}");
        return;
    }
    let text = std::fs::read_to_string(BASELINE_FILE)
        .expect("validation/baselines/ssto.json (create it with ASCENT_WRITE_BASELINES=1)");
    let baseline: Baselines = serde_json::from_str(&text).expect("baseline file parses");
    let drifts = baseline.drifts(&current);
    assert!(
        drifts.is_empty(),
        "drift from the baselines:\n{}",
        drifts.join("\n")
    );
}
