//! Writing the comparison: `comparison.json`, the figures, and `REPORT.md`, a report a reader
//! can follow without running anything.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use ascent_energy_state::{time_scale_table_text, write_plots, EnergyStateResult};
use ascent_vehicle::{aero_propulsive_forces, VehicleParameters};

use crate::calibration::{
    calibration_score, zoom_start, CalibrationScore, PAPER_ZOOM_ENERGY_SHARE,
};
use crate::comparison::{Comparison, ProblemComparison, ProblemKind};
use crate::figures::{
    altitude_velocity_figure, energy_state_polyline, time_history_figure, HistoryPanel,
};

/// Files written by [`write_outputs`].
#[derive(Clone, Debug, Default)]
pub struct WrittenFiles {
    pub files: Vec<PathBuf>,
}

/// Writes `comparison.json`, the figures into `figure_dir`, and the report to `report_file`
/// (figures linked relative to the report).
pub fn write_outputs(
    comparison: &Comparison,
    es: &EnergyStateResult,
    vehicle: &VehicleParameters,
    figure_dir: &Path,
    report_file: &Path,
    command: &str,
) -> Result<WrittenFiles, String> {
    std::fs::create_dir_all(figure_dir)
        .map_err(|e| format!("cannot create {}: {e}", figure_dir.display()))?;
    let mut out = WrittenFiles::default();
    let json = serde_json::to_string_pretty(comparison).map_err(|e| e.to_string())?;
    let json_file = figure_dir.join("comparison.json");
    write_atomically(&json_file, &json)?;
    out.files.push(json_file);
    let es_files = write_plots(es, figure_dir).map_err(|e| format!("energy-state plots: {e}"))?;
    out.files.extend(es_files.iter().cloned());
    let mut figures: Vec<(String, PathBuf)> = Vec::new();
    let mut peaks: Vec<(ProblemKind, f64)> = Vec::new();
    for p in &comparison.problems {
        let Some(full) = p.reported_solve() else {
            continue;
        };
        let panels = history_panels(full, vehicle);
        let peak = panels[AXIAL_ACCELERATION_PANEL]
            .values
            .iter()
            .copied()
            .filter(|a| a.is_finite())
            .fold(f64::NEG_INFINITY, f64::max);
        peaks.push((p.problem, peak));
        let (path, name, fig) = match p.problem {
            ProblemKind::MinFuel => (&es.min_fuel, "fig6-min-fuel-trajectories.svg", "Fig. 6"),
            ProblemKind::MinTime => (&es.min_time, "fig8-min-time-trajectories.svg", "Fig. 8"),
        };
        let file = figure_dir.join(name);
        let refined_label = p.refined.as_ref().map(|r| {
            format!(
                "full-dynamic solution, refined mesh ({} intervals, tolerance {:e})",
                r.intervals, r.tolerance
            )
        });
        altitude_velocity_figure(
            &file,
            &format!(
                "{fig} analog: {} trajectories (energy-state solid, full-dynamic dashed, refined mesh thin)",
                p.problem.name()
            ),
            &es.envelope,
            &energy_state_polyline(path),
            &full.trajectory,
            p.refined
                .as_ref()
                .zip(refined_label.as_deref())
                .map(|(r, label)| (&r.solve.trajectory, label)),
        )
        .map_err(|e| format!("{}: {e}", file.display()))?;
        figures.push((
            format!("{fig} analog: {} trajectories", p.problem.name()),
            file.clone(),
        ));
        out.files.push(file);
        if p.problem == ProblemKind::MinFuel {
            let file = figure_dir.join("fig7-min-fuel-time-histories.svg");
            time_history_figure(
                &file,
                "Fig. 7 analog: time histories along the full-dynamic minimum-fuel solution",
                &full.trajectory.time,
                &panels,
            )
            .map_err(|e| format!("{}: {e}", file.display()))?;
            figures.push((
                "Fig. 7 analog: time histories along the minimum-fuel solution".into(),
                file.clone(),
            ));
            out.files.push(file);
        }
    }
    let report = report_markdown(
        comparison,
        es,
        &figures,
        &es_files,
        report_file,
        command,
        &RunMeasures {
            peak_acceleration_g: peaks,
            calibration: calibration_score(comparison, es, vehicle),
            timings_link: relative_path(report_file, &figure_dir.join("timings.md")),
        },
    );
    write_atomically(report_file, &report)?;
    out.files.push(report_file.to_path_buf());
    let timings_file = figure_dir.join("timings.md");
    write_atomically(&timings_file, &timings_markdown(comparison, command))?;
    out.files.push(timings_file);
    Ok(out)
}

/// The wall-clock times of a run, which differ from run to run and so stay out of REPORT.md
/// and comparison.json.
fn timings_markdown(comparison: &Comparison, command: &str) -> String {
    let mut r = String::new();
    let _ = writeln!(r, "# Wall-clock times of `{command}`\n");
    let _ = writeln!(r, "Generated with REPORT.md; they differ from run to run (machine load), which is why REPORT.md and comparison.json hold none.\n");
    let _ = writeln!(
        r,
        "Energy-state analysis: {:.2} s.\n",
        comparison.energy_state_seconds
    );
    let _ = writeln!(r, "| problem | solve | SQP iterations | seconds |");
    let _ = writeln!(r, "|---|---|---|---|");
    for p in &comparison.problems {
        for f in &p.full {
            let _ = writeln!(
                r,
                "| {} | from the {} guess | {} | {:.2} |",
                p.problem.name(),
                f.guess,
                f.iterations,
                f.solve_seconds
            );
        }
        if let Some(x) = &p.refined {
            for (i, m) in x.meshes.iter().enumerate() {
                let _ = writeln!(
                    r,
                    "| {} | refinement mesh {} ({} intervals) | {} | {:.2} |",
                    p.problem.name(),
                    i + 1,
                    m.intervals,
                    m.iterations,
                    m.solve_seconds
                );
            }
            let _ = writeln!(
                r,
                "| {} | refinement, whole (with the estimates and warm starts) | {} | {:.2} |",
                p.problem.name(),
                x.meshes.iter().map(|m| m.iterations).sum::<usize>(),
                x.total_seconds
            );
        }
    }
    r
}

/// [`ascent_problem::write_atomically`] (keeps an existing file's mode, owner and group) with
/// the file named in the error.
fn write_atomically(file: &Path, text: &str) -> Result<(), String> {
    ascent_problem::write_atomically(file, text.as_bytes())
        .map_err(|e| format!("cannot write {}: {e}", file.display()))
}

/// Index of the axial-acceleration panel in [`history_panels`].
const AXIAL_ACCELERATION_PANEL: usize = 6;

/// h, V, gamma, alpha (deg), phi, W, axial acceleration and fuel flow along a full solution.
fn history_panels(
    full: &crate::comparison::FullSolve,
    vehicle: &VehicleParameters,
) -> Vec<HistoryPanel> {
    let t = &full.trajectory;
    let mut accel = Vec::new();
    let mut fuel_flow = Vec::new();
    for i in 0..t.time.len() {
        match aero_propulsive_forces(
            vehicle,
            t.altitude[i],
            t.velocity[i],
            full.alpha_rad[i],
            full.phi[i],
        ) {
            Ok(f) => {
                accel.push((f.thrust_installed - f.drag) / t.weight[i]);
                fuel_flow.push(f.fuel_flow);
            }
            Err(_) => {
                accel.push(f64::NAN);
                fuel_flow.push(f64::NAN);
            }
        }
    }
    let panel = |label: &str, values: Vec<f64>| HistoryPanel {
        label: label.to_string(),
        values,
    };
    vec![
        panel("altitude h (ft)", t.altitude.clone()),
        panel("velocity V (ft/s)", t.velocity.clone()),
        // in degrees, as the paper and the SSTO files' display_unit give them
        panel("flight-path angle (deg)", degrees(&t.flight_path_angle)),
        panel("angle of attack (deg)", degrees(&full.alpha_rad)),
        panel("fuel equivalence ratio phi", full.phi.clone()),
        panel("weight W (lb)", t.weight.clone()),
        panel("axial acceleration (Th_inst - D)/W (g)", accel),
        panel("fuel flow (lb/s)", fuel_flow),
    ]
}

/// Angles (rad) in degrees.
fn degrees(radians: &[f64]) -> Vec<f64> {
    radians.iter().map(|a| a.to_degrees()).collect()
}

/// Change of the kinetic part V^2/(2 g0) of the energy height over the climb (ft).
fn energy_kinetic_change(c: &crate::trajectory_features::FinalClimb) -> f64 {
    c.energy_change_ft() - c.altitude_gain
}

fn relative(a: f64, b: f64) -> String {
    format!("{:+.1}%", 100.0 * (a - b) / b)
}

fn relative_path(from: &Path, to: &Path) -> String {
    let base = from.parent().unwrap_or(Path::new(""));
    to.strip_prefix(base)
        .map(|p| p.display().to_string())
        .unwrap_or_else(|_| to.display().to_string())
}

fn results_table(r: &mut String, problems: &[ProblemComparison]) {
    let _ = writeln!(r, "| problem | method | fuel burned (lb) | flight time (s) | paper fuel (lb) | paper time (s) | fuel vs paper | time vs paper |");
    let _ = writeln!(r, "|---|---|---|---|---|---|---|---|");
    for p in problems {
        let _ = writeln!(
            r,
            "| {} | energy state | {:.0} | {:.0} | {:.0} | {:.0} | {} | {} |",
            p.problem.name(),
            p.energy_state_fuel_lb,
            p.energy_state_time_s,
            p.paper_energy_state_fuel_lb,
            p.paper_energy_state_time_s,
            relative(p.energy_state_fuel_lb, p.paper_energy_state_fuel_lb),
            relative(p.energy_state_time_s, p.paper_energy_state_time_s),
        );
        match p.reported_solve() {
            Some(f) => {
                let _ = writeln!(
                    r,
                    "| {} | full dynamic | {:.0} | {:.0} | {:.0} | {:.0} | {} | {} |",
                    p.problem.name(),
                    f.fuel_lb,
                    f.time_s,
                    p.paper_full_fuel_lb,
                    p.paper_full_time_s,
                    relative(f.fuel_lb, p.paper_full_fuel_lb),
                    relative(f.time_s, p.paper_full_time_s),
                );
            }
            None => {
                let _ = writeln!(
                    r,
                    "| {} | full dynamic | not converged | | {:.0} | {:.0} | | |",
                    p.problem.name(),
                    p.paper_full_fuel_lb,
                    p.paper_full_time_s
                );
            }
        }
    }
    let _ = writeln!(r);
    let _ = writeln!(
        r,
        "Difference between the two methods (full dynamic relative to energy state):"
    );
    let _ = writeln!(r);
    let _ = writeln!(
        r,
        "| problem | fuel, this project | fuel, paper | time, this project | time, paper |"
    );
    let _ = writeln!(r, "|---|---|---|---|---|");
    for p in problems {
        if let Some(f) = p.reported_solve() {
            let _ = writeln!(
                r,
                "| {} | {} | {} | {} | {} |",
                p.problem.name(),
                relative(f.fuel_lb, p.energy_state_fuel_lb),
                relative(p.paper_full_fuel_lb, p.paper_energy_state_fuel_lb),
                relative(f.time_s, p.energy_state_time_s),
                relative(p.paper_full_time_s, p.paper_energy_state_time_s),
            );
        }
    }
    let _ = writeln!(r);
}

fn solves_table(r: &mut String, problems: &[ProblemComparison]) {
    let _ = writeln!(r, "| problem | initial guess | status | SQP iterations | fuel (lb) | time (s) | re-integration deviation | continuity defect |");
    let _ = writeln!(r, "|---|---|---|---|---|---|---|---|");
    for p in problems {
        for f in &p.full {
            let _ = writeln!(
                r,
                "| {} | {} | {} | {} | {:.0} | {:.1} | {:.1e} | {:.1e} |",
                p.problem.name(),
                f.guess,
                f.status,
                f.iterations,
                f.fuel_lb,
                f.time_s,
                f.reintegration_deviation,
                f.max_continuity_defect
            );
        }
    }
    let _ = writeln!(r);
}

fn refinement_section(r: &mut String, problems: &[ProblemComparison]) {
    let refined: Vec<_> = problems
        .iter()
        .filter_map(|p| Some((p, p.reported_solve()?, p.refined.as_ref()?)))
        .collect();
    if refined.is_empty() {
        return;
    }
    let _ = writeln!(r, "## Mesh refinement\n");
    let _ = writeln!(r, "The comparison keeps the paper's 50 nodes. Each reported solution is also refined (docs/shooting.md, \"Error estimate and mesh refinement\"), started from its own nodes, until every interval's error estimate is at most {:e}: the state effect of the integration and of the control parameterization, and the altitude floor between nodes, over the state scales (10 ft, 1 ft/s, 1e-5 rad, 10 lb at 1e-4). Where the controls are smooth and piecewise-linear controls are predicted to need fewer intervals, the refinement goes on with them (docs/shooting.md, \"The control parameterization\"). The Fig. 6 and Fig. 8 analogs draw the refined solutions as thin pink lines beside the 50-node ones.\n", refined[0].2.tolerance);
    let _ = writeln!(
        r,
        "| problem | grid | intervals | fuel (lb) | time (s) | largest error | SQP iterations |"
    );
    let _ = writeln!(r, "|---|---|---|---|---|---|---|");
    for (p, reported, x) in &refined {
        let first = x.meshes.first();
        let _ = writeln!(
            r,
            "| {} | uniform (reported, {}) | {} | {:.0} | {:.1} | {:.1e} | {} |",
            p.problem.name(),
            reported.guess,
            first.map_or(0, |m| m.intervals),
            reported.fuel_lb,
            reported.time_s,
            first.map_or(f64::NAN, |m| m.max_error),
            reported.iterations,
        );
        let iterations: usize = x.meshes.iter().map(|m| m.iterations).sum();
        let (shortest, longest) = x
            .interval_lengths_s
            .iter()
            .fold((f64::INFINITY, 0.0_f64), |(a, b), h| (a.min(*h), b.max(*h)));
        let _ = writeln!(
            r,
            "| {} | refined, {} meshes, intervals {:.2}-{:.1} s{} | {} | {:.0} | {:.1} | {:.1e} | {} |",
            p.problem.name(),
            x.meshes.len(),
            shortest,
            longest,
            if x.tolerance_met { "" } else { " (tolerance not met)" },
            x.intervals,
            x.solve.fuel_lb,
            x.solve.time_s,
            x.meshes.last().map_or(f64::NAN, |m| m.max_error),
            iterations,
        );
    }
    let _ = writeln!(r);
    for (p, reported, x) in &refined {
        let _ = writeln!(
            r,
            "- {}: refinement changes the fuel by {:+.0} lb ({:+.2}%) and the time by {:+.2} s ({:+.2}%); {}. Meshes: {}.",
            p.problem.name(),
            x.solve.fuel_lb - reported.fuel_lb,
            100.0 * (x.solve.fuel_lb - reported.fuel_lb) / reported.fuel_lb,
            x.solve.time_s - reported.time_s,
            100.0 * (x.solve.time_s - reported.time_s) / reported.time_s,
            x.message,
            x.meshes
                .iter()
                .map(|m| format!("{} intervals, {} controls, {} iterations, largest error {:.1e}", m.intervals, m.controls, m.iterations, m.max_error))
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    let _ = writeln!(r);
}

fn findings(r: &mut String, problems: &[ProblemComparison]) {
    for p in problems {
        let Some(fd) = &p.findings else {
            let _ = writeln!(
                r,
                "- {}: no converged full-dynamic solution, so its features are not measured.",
                p.problem.name()
            );
            continue;
        };
        let c = &fd.final_climb;
        let zoom = c.energy_per_altitude.abs() < 0.5;
        match p.problem {
            ProblemKind::MinFuel => {
                let kinetic_share = -(energy_kinetic_change(c)) / c.altitude_gain;
                let _ = writeln!(
                    r,
                    "- Minimum fuel, terminal climb: the final climb starts at h = {:.0} ft, V = {:.0} ft/s (t = {:.0} s) and gains {:.0} ft; the energy height changes by {:.1}% of its final value over it; kinetic energy pays for {:.0}% of the altitude gained. Paper: a zoom at nearly constant energy from about 145,000 ft and 24,600 ft/s. {}",
                    c.start_altitude,
                    c.start_velocity,
                    c.start_time,
                    c.altitude_gain,
                    100.0 * c.relative_energy_change,
                    100.0 * kinetic_share.max(0.0),
                    if zoom {
                        "This holds for this vehicle."
                    } else {
                        "This holds only in part for this vehicle: the engine keeps thrusting and pays for most of the altitude, so it is a powered climb rather than a constant-energy zoom."
                    }
                );
                if let Some(full) = p.reported_solve() {
                    let (zh, zv, gain) = zoom_start(full);
                    let _ = writeln!(
                        r,
                        "- Minimum fuel, zoom measured with the paper's own zoom as yardstick (from about 145,000 ft and 24,600 ft/s to orbit it gains {:.1}% of the final energy height and climbs 55,000 ft): over the last {:.1}% of its energy height this solution starts at h = {zh:.0} ft, V = {zv:.0} ft/s and climbs {gain:.0} ft.",
                        100.0 * PAPER_ZOOM_ENERGY_SHARE,
                        100.0 * PAPER_ZOOM_ENERGY_SHARE
                    );
                }
                let s = &fd.initial_segment;
                let _ = writeln!(
                    r,
                    "- Minimum fuel, start: over the first {:.0} s the altitude changes by {:.0} ft while the energy height changes by {:.0} ft. Paper: no initial zoom in the full solution. {}",
                    s.window,
                    s.altitude_change,
                    s.energy_change,
                    if s.energy_change.abs() > 0.5 * s.altitude_change.abs() { "This holds: the early climb is paid for by the engine (no constant-energy zoom)." } else { "This does not hold: the start is close to a constant-energy zoom." }
                );
            }
            ProblemKind::MinTime => {
                let floor = 20_000.0;
                let reaches_floor = fd.lowest_altitude_ft <= floor + 2_000.0;
                let _ = writeln!(
                    r,
                    "- Minimum time: the lowest altitude is {:.0} ft (floor {floor:.0} ft); the solution leaves it at V = {:.0} ft/s; the final climb starts at h = {:.0} ft, V = {:.0} ft/s and the energy height changes by {:.1}% of its final value over it. Paper: rapid descent to the 20,000 ft floor, acceleration to about 15,000 ft/s, steep climb, terminal zoom. {}",
                    fd.lowest_altitude_ft,
                    fd.speed_leaving_lowest_altitude_ft_per_s,
                    c.start_altitude,
                    c.start_velocity,
                    100.0 * c.relative_energy_change,
                    if reaches_floor {
                        "The descent to the floor holds."
                    } else {
                        "This does not hold for this vehicle: it never descends to the floor (docs/vehicle-model.md, \"Calibration\")."
                    }
                );
            }
        }
    }
    let _ = writeln!(r);
}

/// What the report measures on the run besides the comparison itself.
struct RunMeasures {
    /// Peak axial acceleration (g) along each problem's reported full solution.
    peak_acceleration_g: Vec<(ProblemKind, f64)>,
    /// The calibration targets.
    calibration: CalibrationScore,
    /// Link from the report to the run's timings file.
    timings_link: String,
}

/// The calibration targets (docs/vehicle-model.md, "Calibration"), measured on this run.
fn calibration_section(r: &mut String, c: &CalibrationScore) {
    let _ = writeln!(r, "## Calibration targets\n");
    let _ = writeln!(
        r,
        "What the paper states about its results, measured on this run (`ascent_compare::calibration_score`; the targets and the calibration search: docs/vehicle-model.md, \"Calibration\"). {} of {} met.\n",
        c.met, c.total
    );
    let _ = writeln!(r, "| target | paper, with tolerance | this run | met |");
    let _ = writeln!(r, "|---|---|---|---|");
    for t in &c.targets {
        let value = if !t.measured.is_finite() {
            "-".to_string()
        } else if t.measured.abs() >= 100.0 || t.measured.fract() == 0.0 {
            format!("{:.0} {}", t.measured, t.unit)
        } else {
            format!("{:.2} {}", t.measured, t.unit)
        };
        let _ = writeln!(
            r,
            "| {} | {} | {} | {} |",
            t.name,
            t.goal,
            value,
            if t.met { "yes" } else { "**no**" }
        );
    }
    let _ = writeln!(r);
}

fn zoom_section(r: &mut String, z: &crate::comparison::ZoomComparison) {
    let (h, v) = crate::comparison::PAPER_ZOOM_START;
    let _ = writeln!(r, "## Minimum fuel with an engine-off zoom phase\n");
    let _ = writeln!(r, "`problems/{}` splits the minimum-fuel ascent into a powered phase (50 intervals) and an engine-off zoom (phi = 0, 10 intervals) that ends at the target, the switch and the zoom's duration (0 s allowed) chosen by the optimizer (docs/problem-format.md \"Phases\"). Solved from the file's guess:\n", crate::comparison::ZOOM_PROBLEM_FILE);
    let s = &z.solve;
    let _ = writeln!(
        r,
        "| problem | status | SQP iterations | final weight (lb) | time (s) | zoom starts at (s) | zoom duration (s) | zoom start h (ft) | zoom start V (ft/s) |"
    );
    let _ = writeln!(r, "|---|---|---|---|---|---|---|---|---|");
    let _ = writeln!(
        r,
        "| powered + zoom | {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.0} | {:.0} |",
        s.status,
        s.iterations,
        s.final_weight_lb,
        s.time_s,
        z.zoom_start_time_s,
        z.zoom_duration_s.max(0.0),
        z.zoom_start_altitude_ft,
        z.zoom_start_velocity_ft_per_s
    );
    if let Some(w) = z.one_phase_final_weight_lb {
        let _ = writeln!(r, "| one phase (file guess) | | | {w:.1} | | | | | |");
    }
    let _ = writeln!(r);
    if let Some(w) = z.one_phase_final_weight_lb {
        let relative = (s.final_weight_lb - w) / w;
        let outcome = if relative.abs() <= 1e-6 {
            "the two-phase optimum is the one-phase one"
        } else {
            "the two-phase solution is a one-phase trajectory at another local optimum than the one-phase solve from the file's guess"
        };
        let _ = writeln!(
            r,
            "- The optimizer shortens the engine-off zoom to {:.1} s: with this vehicle a coast costs more fuel than it saves, and {outcome} ({:+.1} lb, {relative:+.1e} relative).",
            z.zoom_duration_s.max(0.0),
            s.final_weight_lb - w,
        );
    }
    let forced = match z.paper_start_final_weight_lb {
        Some(w) => format!(
            "it converges at a final weight of {w:.1} lb ({:+.1} lb against the free switch)",
            w - s.final_weight_lb
        ),
        None => format!(
            "the solver ends {}: {}",
            z.paper_start_status, z.paper_start_message
        ),
    };
    let _ = writeln!(r, "- With the zoom made to start at the paper's point (h = {h:.0} ft, V = {v:.0} ft/s, `phases[0].final`), {forced}. An engine-off zoom loses speed while it climbs, and the paper's zoom gains speed (24,600 to 25,000 ft/s) and 3.6% of the final energy height: it is powered, and the engine-off phase cannot reproduce it.\n");
}

fn report_markdown(
    comparison: &Comparison,
    es: &EnergyStateResult,
    figures: &[(String, PathBuf)],
    es_files: &[PathBuf],
    report_file: &Path,
    command: &str,
    measured: &RunMeasures,
) -> String {
    let (peak_acceleration_g, calibration) = (&measured.peak_acceleration_g, &measured.calibration);
    let mut r = String::new();
    let _ = writeln!(
        r,
        "# Energy-state vs full-dynamic ascents of the generic scramjet vehicle\n"
    );
    let _ = writeln!(r, "Generated by `{command}`; do not edit by hand. Reproduces the comparison of Schmidt & Hermann (JGCD 1998, Figs. 6-8) with this project's vehicle `{}` (docs/vehicle-model.md), the energy-state method (docs/energy-state.md) and multiple shooting ({}) with the SQP solver (docs/shooting.md, docs/sqp.md), problems `problems/ssto-min-fuel.json` and `problems/ssto-min-time.json`. Paper values: validation/reference/paper-reported-results.json.\n", comparison.vehicle_name, comparison.transcription);
    let _ = writeln!(r, "Mission: h = 38,000 ft, V = 5,800 ft/s, W = 300,000 lb to h = 200,000 ft, V = 25,000 ft/s; flight-path angles free; free final time; h >= 20,000 ft at every node; energy-state weight W0 = 150,000 lb.\n");
    let _ = writeln!(r, "## Fuel and time\n");
    results_table(&mut r, &comparison.problems);
    let _ = writeln!(r, "## Full-dynamic solves\n");
    let _ = writeln!(r, "Each problem is solved from the energy-state path as initial guess and from the problem file's own guess (states linear in time from the initial to the final condition, alpha = 0.03 rad, phi = 0.6). The reported solution is the converged one with the better objective. The re-integration deviation is the largest difference between a node state and the DOPRI5 re-integration (rtol = atol = 1e-10) of the optimal controls over the interval before it, started from the previous node, divided by the state scales (h 1e5 ft, V 1e4 ft/s, gamma 0.1 rad, W 1e5 lb): the integration error of the transcription's RK4 steps. Wall-clock times differ from run to run and are in [{}]({}), so this report is the same on every run of the same code.\n", measured.timings_link, measured.timings_link);
    solves_table(&mut r, &comparison.problems);
    for p in &comparison.problems {
        let converged: Vec<_> = p.full.iter().filter(|f| f.converged).collect();
        if converged.len() >= 2 {
            let (a, b) = (converged[0], converged[1]);
            let _ = writeln!(
                r,
                "- {}: the solves from the {} and the {} guess end {:.2}% apart in fuel and {:.1}% in time.",
                p.problem.name(),
                a.guess,
                b.guess,
                100.0 * (a.fuel_lb - b.fuel_lb).abs() / b.fuel_lb,
                100.0 * (a.time_s - b.time_s).abs() / b.time_s
            );
        } else {
            let _ = writeln!(
                r,
                "- {}: {} of {} solves converged.",
                p.problem.name(),
                converged.len(),
                p.full.len()
            );
        }
    }
    let _ = writeln!(r);
    refinement_section(&mut r, &comparison.problems);
    if let Some(z) = &comparison.zoom {
        zoom_section(&mut r, z);
    }
    let _ = writeln!(r, "## The paper's findings, measured\n");
    findings(&mut r, &comparison.problems);
    calibration_section(&mut r, calibration);
    let _ = writeln!(r, "## Time-scale analysis (Tables 2-3 analogs)\n");
    let _ = writeln!(
        r,
        "```text\n{}\n```\n",
        time_scale_table_text(&es.time_scale)
    );
    let c = &es.time_scale.conclusions;
    let _ = writeln!(r, "- Smallest best separation ratio over the 13 points: {:.1} (paper's Table 2: {:.1}); points without a tenfold separation: {:?} (paper: {:?}).", c.min_best_separation_ratio, c.paper_min_best_separation_ratio, c.points_without_tenfold_separation, c.paper_points_without_tenfold_separation);
    let _ = writeln!(r, "- Points where the weight is faster than the energy (minimum times, Table 3): {:?} (paper: {:?}).\n", c.points_weight_faster_than_energy_minima, c.paper_points_weight_faster_than_energy_minima);
    let _ = writeln!(r, "## Figures\n");
    for (caption, file) in figures {
        let _ = writeln!(
            r,
            "### {caption}\n\n![{caption}]({})\n",
            relative_path(report_file, file)
        );
    }
    for file in es_files {
        let name = file
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        let _ = writeln!(
            r,
            "### Energy-state figure `{name}`\n\n![{name}]({})\n",
            relative_path(report_file, file)
        );
    }
    // the sweep study (validation/sweeps/study.py) writes its section next to the report
    let study = report_file
        .parent()
        .map(|d| d.join("sweeps").join("study.md"))
        .and_then(|p| std::fs::read_to_string(p).ok());
    if let Some(study) = study {
        let _ = writeln!(
            r,
            "## Over engine sizes and missions: where the energy-state method holds\n\n{}\n",
            study.trim_end()
        );
    }
    let _ = writeln!(r, "## Why the numbers differ from the paper\n");
    let _ = writeln!(r, "The paper's vehicle data (its Ref. 6) is not public; this vehicle is the project's own model of the same class (docs/vehicle-model.md), calibrated to what the paper states (300,000 lb, 150 ft, propulsive coefficients, Isp levels, about 5 g at the start, the envelope points). The absolute fuel and time therefore differ; what is compared is the agreement between the two methods and the qualitative shape of the trajectories. The differences per problem are in the tables above, with signs.\n");
    let _ = writeln!(r, "Measured reasons:\n");
    for (kind, peak) in peak_acceleration_g.iter() {
        let _ = writeln!(r, "- The full-dynamic {} solution reaches an axial acceleration (Th_installed - D)/W of {peak:.1} g (the paper: about 5 g at the lower speeds). This vehicle's thrust still grows with air density below the combustor-pressure limit, so fast accelerations at low altitude are cheap; the flight times are correspondingly shorter than the paper's.", kind.name());
    }
    let carried = es.mission.initial_weight_lb - 50_000.0;
    if es.min_time.fuel_lb > carried {
        let _ = writeln!(r, "- The energy-state minimum-time path burns {:.0} lb at the fixed weight W0 = {:.0} lb of Eq. (9), more than the {carried:.0} lb the vehicle carries above the 50,000 lb lower weight bound of the full-dynamic problems (Table 1's range); the full-dynamic solution is limited by that bound and burns exactly {carried:.0} lb.", es.min_time.fuel_lb, es.mission.energy_state_weight_lb);
    }
    let c = &es.time_scale.conclusions;
    let _ = writeln!(r, "- Time-scale separation (the energy-state method's premise): the envelope points where no angle of attack separates t_h and t_gamma tenfold from t_E and t_W are {:?} for this vehicle and {:?} in the paper's own Table 2 rows; where the separation is weak the energy-state path is a poorer approximation of the full solution.", c.points_without_tenfold_separation, c.paper_points_without_tenfold_separation);
    r
}
