//! Regression validation of the energy-state vs full-dynamic comparison: re-runs both methods
//! on both problems and fails when a key number drifts from validation/baselines/ssto.json
//! beyond its stated tolerance (ascent_compare::tolerance).
//!
//! The test only checks. Regenerate the baselines on purpose with
//! `ascent compare --write-baselines validation/baselines/ssto.json` and commit the file with
//! the reason.

use ascent_compare::{
    calibration_score, energy_state_polyline, run_comparison, write_outputs, Baselines,
    CompareOptions,
};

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
            dir,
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
    for p in &comparison.problems {
        let (file, path) = match p.problem.name() {
            "min-fuel" => ("fig6-min-fuel-trajectories.svg", &run.energy_state.min_fuel),
            _ => ("fig8-min-time-trajectories.svg", &run.energy_state.min_time),
        };
        let full = p.reported_solve().expect("a reported solution");
        let refined = p.refined.as_ref().expect("a refined solution");
        figure_draws_its_series(
            &a.3.join(file),
            &energy_state_polyline(path),
            &full.trajectory.velocity_altitude(),
            &refined.solve.trajectory.velocity_altitude(),
        );
        if p.problem.name() == "min-fuel" {
            let t = &full.trajectory;
            time_histories_draw_their_series(
                &a.3.join("fig7-min-fuel-time-histories.svg"),
                &t.time,
                &[
                    ("altitude h (ft)", &t.altitude),
                    ("velocity V (ft/s)", &t.velocity),
                    ("flight-path angle (deg)", &degrees(&t.flight_path_angle)),
                    ("angle of attack (deg)", &degrees(&full.alpha_rad)),
                    ("fuel equivalence ratio phi", &full.phi),
                    ("weight W (lb)", &t.weight),
                ],
            );
        }
    }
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

/// One `<polyline>` of an SVG file: stroke colour, stroke width and points (px).
type Polyline = (String, String, Vec<(f64, f64)>);

/// The `<polyline>` elements of an SVG file.
fn polylines(svg: &str) -> Vec<Polyline> {
    let attribute = |element: &str, name: &str| -> String {
        let key = format!(" {name}=\"");
        element
            .find(&key)
            .map(|i| {
                let rest = &element[i + key.len()..];
                rest[..rest.find('"').unwrap()].to_string()
            })
            .unwrap_or_default()
    };
    svg.split("<polyline")
        .skip(1)
        .map(|e| {
            let element = &e[..e.find("/>").unwrap()];
            let points = attribute(element, "points")
                .split_whitespace()
                .map(|xy| {
                    let (x, y) = xy.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect();
            (
                attribute(element, "stroke"),
                attribute(element, "stroke-width"),
                points,
            )
        })
        .collect()
}

/// The axis map of a figure from its tick labels: (data per px, data at px 0) for x and y,
/// fitted by least squares to the labels' positions (x labels share a baseline, y labels
/// are right-aligned at the axis).
fn axis_maps(svg: &str) -> ((f64, f64), (f64, f64)) {
    let mut x_ticks = Vec::new();
    let mut y_ticks = Vec::new();
    for t in svg.split("<text").skip(1) {
        let head = &t[..t.find('>').unwrap()];
        let body = t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()].trim();
        let Ok(value) = body.replace(',', "").parse::<f64>() else {
            continue;
        };
        let number = |name: &str| -> f64 {
            let key = format!(" {name}=\"");
            let rest = &head[head.find(&key).unwrap() + key.len()..];
            rest[..rest.find('"').unwrap()].parse().unwrap()
        };
        if head.contains("text-anchor=\"end\"") {
            y_ticks.push((number("y"), value));
        } else if head.contains("text-anchor=\"middle\"") {
            x_ticks.push((number("x"), value));
        }
    }
    let fit = |ticks: &[(f64, f64)]| -> (f64, f64) {
        assert!(ticks.len() >= 3, "tick labels {ticks:?}");
        let n = ticks.len() as f64;
        let (sp, sv) = ticks
            .iter()
            .fold((0.0, 0.0), |(a, b), (p, v)| (a + p, b + v));
        let (mp, mv) = (sp / n, sv / n);
        let slope = ticks.iter().map(|(p, v)| (p - mp) * (v - mv)).sum::<f64>()
            / ticks.iter().map(|(p, _)| (p - mp).powi(2)).sum::<f64>();
        (slope, mv - slope * mp)
    };
    (fit(&x_ticks), fit(&y_ticks))
}

/// An altitude-velocity figure (Fig. 6 / Fig. 8 analog) draws the series it names: the
/// energy-state path as one blue line through every point of `energy_state` (V ft/s, h ft),
/// in order, and the full solution dashed, every drawn point on the line through the
/// samples `full`, in order, to its end (every other dash is drawn), and the refined-mesh
/// solution `refined` as one pink line through every one of its samples, in order. Points
/// are compared in pixels, to 1.5 px (the SVG's coordinates are whole pixels).
fn figure_draws_its_series(
    file: &std::path::Path,
    energy_state: &[(f64, f64)],
    full: &[(f64, f64)],
    refined: &[(f64, f64)],
) {
    let svg = std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let ((sx, x0), (sy, y0)) = axis_maps(&svg);
    let px = |(v, h): (f64, f64)| ((v - x0) / sx, (h - y0) / sy);
    let near = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() <= 1.5 && (a.1 - b.1).abs() <= 1.5;
    let lines = polylines(&svg);
    // a line drawn through every point of `series`, in order, in colour `stroke`
    let line_through = |stroke: String, width: &str, series: &[(f64, f64)], what: &str| {
        let line = lines
            .iter()
            .filter(|(s, w, _)| *s == stroke && w == width)
            .map(|(_, _, p)| p)
            .max_by_key(|p| p.len())
            .unwrap_or_else(|| panic!("{}: no {what} line", file.display()));
        assert_eq!(
            line.len(),
            series.len(),
            "{}: {what} points",
            file.display()
        );
        for (drawn, &point) in line.iter().zip(series) {
            assert!(
                near(*drawn, px(point)),
                "{}: {what} point {point:?} drawn at {drawn:?}, expected {:?}",
                file.display(),
                px(point)
            );
        }
    };
    let (blue, pink) = (
        ascent_energy_state::PATH_BLUE,
        ascent_energy_state::REFINED_SOLUTION_PINK,
    );
    let hex = |r: u8, g: u8, b: u8| format!("#{r:02X}{g:02X}{b:02X}");
    line_through(
        hex(blue.0, blue.1, blue.2),
        "3",
        energy_state,
        "energy-state",
    );
    line_through(hex(pink.0, pink.1, pink.2), "2", refined, "refined-mesh");
    let dashes: Vec<&(f64, f64)> = lines
        .iter()
        .filter(|(stroke, width, p)| stroke == "#000000" && width == "3" && p.len() >= 3)
        .flat_map(|(_, _, p)| p)
        .collect();
    // each drawn point on the polyline through the samples (the dashes resample it), the
    // segments taken in order
    let on_segment = |p: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let length = dx * dx + dy * dy;
        let s = if length > 0.0 {
            (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / length).clamp(0.0, 1.0)
        } else {
            0.0
        };
        near(p, (a.0 + s * dx, a.1 + s * dy))
    };
    let mut next = 0;
    for drawn in &dashes {
        let k = (next..full.len() - 1)
            .find(|&k| on_segment(**drawn, px(full[k]), px(full[k + 1])))
            .unwrap_or_else(|| {
                panic!(
                    "{}: a full-solution point drawn at {drawn:?} is on no segment of the samples from {next} on",
                    file.display()
                )
            });
        next = k;
    }
    // four points per segment, every other dash of 12 drawn: about two per sample
    assert!(
        dashes.len() * 10 >= full.len() * 15,
        "{}: {} points drawn for {} full-solution samples",
        file.display(),
        dashes.len(),
        full.len()
    );
    assert!(
        next + 20 >= full.len(),
        "{}: the dashes end at sample {next} of {}",
        file.display(),
        full.len()
    );
    assert!(
        near(*dashes[0], px(full[0])),
        "{}: the dashes start at the launch point",
        file.display()
    );
}

/// The Fig. 7 analog draws each named history as one black line of one point per sample, in
/// its own panel, in order: its pixels are an affine image of (time, value) (least squares,
/// every point within 1.5 px; time to the right, values up), and the panel's label is there.
fn time_histories_draw_their_series(
    file: &std::path::Path,
    time: &[f64],
    series: &[(&str, &[f64])],
) {
    let svg = std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let lines: Vec<Polyline> = polylines(&svg)
        .into_iter()
        .filter(|(stroke, width, p)| stroke == "#000000" && width == "2" && p.len() > 10)
        .collect();
    assert!(
        lines.len() >= series.len(),
        "{}: {} history lines",
        file.display(),
        lines.len()
    );
    // least-squares affine fit of pixels to data; the largest residual and the slope
    let fit = |data: &[f64], pixels: &[f64]| -> (f64, f64) {
        let n = data.len() as f64;
        let (md, mp) = (data.iter().sum::<f64>() / n, pixels.iter().sum::<f64>() / n);
        let var: f64 = data.iter().map(|d| (d - md).powi(2)).sum();
        let slope = data
            .iter()
            .zip(pixels)
            .map(|(d, p)| (d - md) * (p - mp))
            .sum::<f64>()
            / var;
        let worst = data
            .iter()
            .zip(pixels)
            .map(|(d, p)| (mp + slope * (d - md) - p).abs())
            .fold(0.0, f64::max);
        (worst, slope)
    };
    for ((label, values), (_, _, points)) in series.iter().zip(&lines) {
        assert!(svg.contains(label), "{}: no panel {label}", file.display());
        assert_eq!(
            points.len(),
            time.len(),
            "{}: {label} points",
            file.display()
        );
        let xs: Vec<f64> = points.iter().map(|p| p.0).collect();
        let ys: Vec<f64> = points.iter().map(|p| p.1).collect();
        let (x_residual, x_slope) = fit(time, &xs);
        let (y_residual, y_slope) = fit(values, &ys);
        assert!(
            x_slope > 0.0 && x_residual <= 1.5,
            "{}: {label}: time axis off by {x_residual} px",
            file.display()
        );
        assert!(
            y_slope < 0.0 && y_residual <= 1.5,
            "{}: {label}: values off by {y_residual} px",
            file.display()
        );
    }
}

/// Angles (rad) in degrees.
fn degrees(radians: &[f64]) -> Vec<f64> {
    radians.iter().map(|a| a.to_degrees()).collect()
}
