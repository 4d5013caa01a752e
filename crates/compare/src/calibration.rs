//! The vehicle's calibration targets: what the paper states about its results (the eight
//! headline numbers, the trajectory shapes, the signs of the energy-state vs full-dynamic
//! differences, the envelope points and Table 3's orderings), each measured on a comparison
//! run and marked met or unmet. The targets and their tolerances: docs/vehicle-model.md,
//! "Calibration".

use ascent_energy_state::{equilibrium_point, paper_data, EnergyStateResult};
use ascent_vehicle::{aero_propulsive_forces, VehicleParameters};
use serde::Serialize;

use crate::comparison::{Comparison, FullSolve, ProblemKind};

/// Share of the final energy height the paper's minimum-fuel zoom gains: from about
/// 145,000 ft and 24,600 ft/s to 200,000 ft and 25,000 ft/s (-).
pub const PAPER_ZOOM_ENERGY_SHARE: f64 = 0.036;

/// One calibration target, measured.
#[derive(Clone, Debug, Serialize)]
pub struct CalibrationTarget {
    /// Short name (`min-fuel full fuel`, ...).
    pub name: String,
    /// What the paper says, with the tolerance, as text.
    pub goal: String,
    /// The measured value (units in `unit`); NaN when it could not be measured.
    pub measured: f64,
    /// Unit of `measured`.
    pub unit: String,
    /// Whether the target is met.
    pub met: bool,
    /// Distance from the target in units of its tolerance (0 when met; grows with the miss).
    pub shortfall: f64,
}

/// All targets of one run, with the count met and a score (sum of squared shortfalls; 0 when
/// every target is met).
#[derive(Clone, Debug, Serialize)]
pub struct CalibrationScore {
    pub targets: Vec<CalibrationTarget>,
    pub met: usize,
    pub total: usize,
    pub score: f64,
}

/// Relative tolerance on the paper's eight headline numbers.
pub const HEADLINE_TOLERANCE: f64 = 0.15;
/// Largest axial acceleration allowed along the full solutions (g).
pub const PEAK_AXIAL_ACCELERATION_G: f64 = 8.0;

fn within(name: &str, measured: f64, paper: f64, tolerance: f64, unit: &str) -> CalibrationTarget {
    let rel = (measured - paper) / paper;
    let shortfall = if measured.is_finite() {
        (rel.abs() / tolerance - 1.0).max(0.0)
    } else {
        10.0
    };
    CalibrationTarget {
        name: name.to_string(),
        goal: format!("{paper} {unit} +-{:.0}%", 100.0 * tolerance),
        measured,
        unit: unit.to_string(),
        met: measured.is_finite() && rel.abs() <= tolerance,
        shortfall,
    }
}

fn at_most(name: &str, measured: f64, limit: f64, scale: f64, unit: &str) -> CalibrationTarget {
    let shortfall = if measured.is_finite() {
        ((measured - limit) / scale).max(0.0)
    } else {
        10.0
    };
    CalibrationTarget {
        name: name.to_string(),
        goal: format!("<= {limit} {unit}"),
        measured,
        unit: unit.to_string(),
        met: measured.is_finite() && measured <= limit,
        shortfall,
    }
}

fn holds(name: &str, goal: &str, measured: f64, unit: &str, ok: bool) -> CalibrationTarget {
    CalibrationTarget {
        name: name.to_string(),
        goal: goal.to_string(),
        measured,
        unit: unit.to_string(),
        met: ok,
        shortfall: if ok { 0.0 } else { 1.0 },
    }
}

/// Peak axial acceleration (Th_installed - D)/W (g) along the dense trajectory of `full`.
pub fn peak_axial_acceleration_g(full: &FullSolve, vehicle: &VehicleParameters) -> f64 {
    let t = &full.trajectory;
    let mut peak = f64::NEG_INFINITY;
    for i in 0..t.time.len() {
        if let Ok(f) = aero_propulsive_forces(
            vehicle,
            t.altitude[i],
            t.velocity[i],
            full.alpha_rad[i],
            full.phi[i],
        ) {
            peak = peak.max((f.thrust_installed - f.drag) / t.weight[i]);
        }
    }
    peak
}

/// The start of the terminal zoom measured with the paper's yardstick: the last sample at
/// which the energy height is still (1 - 0.036) of its final value, as (altitude ft, speed
/// ft/s, altitude gained from there to the end ft).
pub fn zoom_start(full: &FullSolve) -> (f64, f64, f64) {
    let t = &full.trajectory;
    let e = t.energy();
    let n = e.len();
    let threshold = (1.0 - PAPER_ZOOM_ENERGY_SHARE) * e[n - 1];
    let i = e.iter().rposition(|&x| x <= threshold).unwrap_or(0);
    (
        t.altitude[i],
        t.velocity[i],
        t.altitude[n - 1] - t.altitude[i],
    )
}

/// Measures every target on a comparison run of both problems.
pub fn calibration_score(
    comparison: &Comparison,
    energy_state: &EnergyStateResult,
    vehicle: &VehicleParameters,
) -> CalibrationScore {
    let paper = paper_data();
    let mut targets = Vec::new();
    let problem = |k: ProblemKind| comparison.problems.iter().find(|p| p.problem == k);
    let nan = f64::NAN;
    for kind in [ProblemKind::MinFuel, ProblemKind::MinTime] {
        let name = kind.name();
        let (es_paper, full_paper) = match kind {
            ProblemKind::MinFuel => (paper.energy_state_min_fuel, paper.nlp_min_fuel),
            ProblemKind::MinTime => (paper.energy_state_min_time, paper.nlp_min_time),
        };
        let p = problem(kind);
        let full = p.and_then(|p| p.reported_solve());
        let es = p.map_or((nan, nan), |p| {
            (p.energy_state_fuel_lb, p.energy_state_time_s)
        });
        let fs = full.map_or((nan, nan), |f| (f.fuel_lb, f.time_s));
        let tol = HEADLINE_TOLERANCE;
        targets.push(within(
            &format!("{name} energy-state fuel"),
            es.0,
            es_paper.0,
            tol,
            "lb",
        ));
        targets.push(within(
            &format!("{name} energy-state time"),
            es.1,
            es_paper.1,
            tol,
            "s",
        ));
        targets.push(within(
            &format!("{name} full fuel"),
            fs.0,
            full_paper.0,
            tol,
            "lb",
        ));
        targets.push(within(
            &format!("{name} full time"),
            fs.1,
            full_paper.1,
            tol,
            "s",
        ));
        let converged = p.map_or(0, |p| p.full.iter().filter(|f| f.converged).count());
        let solves = p.map_or(0, |p| p.full.len());
        targets.push(holds(
            &format!("{name} full solves converged"),
            "from the energy-state guess and from the file's guess",
            converged as f64,
            &format!("of {solves}"),
            solves > 0 && converged == solves,
        ));
        let peak = full.map_or(nan, |f| peak_axial_acceleration_g(f, vehicle));
        targets.push(at_most(
            &format!("{name} full peak axial acceleration"),
            peak,
            PEAK_AXIAL_ACCELERATION_G,
            4.0,
            "g",
        ));
        let (zh, zv, zgain) = full.map_or((nan, nan, nan), zoom_start);
        match kind {
            ProblemKind::MinFuel => {
                targets.push(within(
                    "min-fuel zoom start altitude",
                    zh,
                    145_000.0,
                    0.15,
                    "ft",
                ));
                targets.push(within(
                    "min-fuel zoom start speed",
                    zv,
                    24_600.0,
                    0.05,
                    "ft/s",
                ));
                let initial = p
                    .and_then(|p| p.findings.as_ref())
                    .map(|f| f.initial_segment);
                let ok = initial.is_some_and(|s| s.energy_change >= s.altitude_change);
                targets.push(holds(
                    "min-fuel no initial zoom",
                    "over the first 60 s the energy height gains at least the altitude gained",
                    initial.map_or(nan, |s| s.altitude_change),
                    "ft altitude change",
                    ok,
                ));
                targets.push(holds(
                    "min-fuel full burns more than the energy-state path",
                    "paper: 200,000 lb against 160,000 lb",
                    fs.0 - es.0,
                    "lb",
                    fs.0 > es.0,
                ));
            }
            ProblemKind::MinTime => {
                let lowest = p
                    .and_then(|p| p.findings.as_ref())
                    .map_or(nan, |f| f.lowest_altitude_ft);
                let floor = energy_state.mission.altitude_floor_ft;
                targets.push(at_most(
                    "min-time lowest altitude",
                    lowest,
                    floor + 1_000.0,
                    10_000.0,
                    "ft",
                ));
                let leave = p
                    .and_then(|p| p.findings.as_ref())
                    .map_or(nan, |f| f.speed_leaving_lowest_altitude_ft_per_s);
                targets.push(within(
                    "min-time speed leaving the floor",
                    leave,
                    15_000.0,
                    0.20,
                    "ft/s",
                ));
                targets.push(holds(
                    "min-time terminal zoom",
                    "over the last 3.6% of the energy height it climbs >= 27,500 ft (half the paper's min-fuel zoom)",
                    zgain,
                    "ft",
                    zgain >= 27_500.0,
                ));
                targets.push(holds(
                    "min-time full faster than the energy-state path",
                    "paper: 349 s against 764 s",
                    fs.1 - es.1,
                    "s",
                    fs.1 < es.1,
                ));
            }
        }
    }
    // envelope: the paper's 13 points have E-dot >= 0 in level flight at W0, best throttle
    let w0 = energy_state.time_scale.weight_lb;
    let inside = paper_envelope_points()
        .iter()
        .filter(|&&(h, v)| best_level_energy_rate(vehicle, h, v, w0) >= 0.0)
        .count();
    targets.push(holds(
        "envelope points inside",
        "the paper's 13 points have E-dot >= 0 (level, W0, best throttle)",
        inside as f64,
        "of 13",
        inside == 13,
    ));
    // Table 3: the weight slower than the energy everywhere except point 7
    let c = &energy_state.time_scale.conclusions;
    let agree = (1..=13)
        .filter(|k| {
            c.points_weight_faster_than_energy_minima.contains(k)
                == c.paper_points_weight_faster_than_energy_minima.contains(k)
        })
        .count();
    targets.push(holds(
        "Table 3: t_W > t_E except at point 7",
        "the 13 points classified as the paper's Table 3",
        agree as f64,
        "of 13",
        agree == 13,
    ));
    let met = targets.iter().filter(|t| t.met).count();
    let score = targets.iter().map(|t| t.shortfall * t.shortfall).sum();
    CalibrationScore {
        total: targets.len(),
        met,
        score,
        targets,
    }
}

/// The paper's 13 envelope points (h ft, V ft/s), Fig. 5 and Table 2.
pub fn paper_envelope_points() -> Vec<(f64, f64)> {
    let mut points: Vec<(f64, f64)> = Vec::new();
    for row in paper_data().table3 {
        points.push((row.altitude_ft, row.velocity_ft_per_s));
    }
    points
}

/// Best E-dot (ft/s) in level flight (Eq. 9) at (h, V) and weight `w` over nine throttle
/// settings from 0.25 of the largest to the largest; -infinity where no level flight exists.
pub fn best_level_energy_rate(vehicle: &VehicleParameters, h: f64, v: f64, w: f64) -> f64 {
    let phi_max = vehicle.max_equivalence_ratio;
    (1..=8)
        .map(|k| phi_max * k as f64 / 8.0)
        .filter_map(|phi| match equilibrium_point(vehicle, h, v, phi, w) {
            Ok(Ok(p)) => Some(p.energy_rate_ft_per_s),
            _ => None,
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory_features::AscentSamples;
    use ascent_vehicle::{constants::G0, energy_height};

    fn solve_along(h: &[f64], v: &[f64]) -> FullSolve {
        let n = h.len();
        FullSolve {
            guess: "test".into(),
            status: "Converged".into(),
            message: String::new(),
            converged: true,
            iterations: 0,
            solve_seconds: 0.0,
            fuel_lb: 0.0,
            time_s: 0.0,
            final_weight_lb: 0.0,
            reintegration_deviation: 0.0,
            max_continuity_defect: 0.0,
            max_constraint_violation: 0.0,
            trajectory: AscentSamples {
                time: (0..n).map(|i| i as f64).collect(),
                altitude: h.to_vec(),
                velocity: v.to_vec(),
                flight_path_angle: vec![0.0; n],
                weight: vec![1e5; n],
            },
            alpha_rad: vec![0.0; n],
            phi: vec![0.0; n],
        }
    }

    #[test]
    fn the_papers_zoom_starts_where_its_yardstick_says() {
        // the paper's own zoom: 145,000 ft and 24,600 ft/s to 200,000 ft and 25,000 ft/s gains
        // 3.6% of the final energy height
        let share = 1.0 - energy_height(145_000.0, 24_600.0) / energy_height(200_000.0, 25_000.0);
        assert!((share - PAPER_ZOOM_ENERGY_SHARE).abs() < 1e-3, "{share}");
        // a path at 100,000 ft accelerating to 24,000 ft/s, then a straight climb to orbit:
        // the zoom starts at the last sample with E <= 0.964 E_final
        let ef = energy_height(200_000.0, 25_000.0);
        let v_at = |h: f64, e: f64| (2.0 * G0 * (e - h)).sqrt();
        let h = [100_000.0, 100_000.0, 120_000.0, 160_000.0, 200_000.0];
        let v = [
            20_000.0,
            24_000.0,
            v_at(120_000.0, 0.95 * ef),
            v_at(160_000.0, 0.98 * ef),
            25_000.0,
        ];
        let (zh, zv, gain) = zoom_start(&solve_along(&h, &v));
        assert_eq!((zh, zv, gain), (120_000.0, v[2], 80_000.0));
    }

    #[test]
    fn tolerances_count_shortfalls_in_units_of_the_tolerance() {
        let t = within("x", 115.0, 100.0, 0.1, "s");
        assert!(!t.met);
        assert!((t.shortfall - 0.5).abs() < 1e-12);
        let t = within("x", 109.0, 100.0, 0.1, "s");
        assert!(t.met && t.shortfall == 0.0);
        let t = at_most("g", 10.0, 8.0, 4.0, "g");
        assert!(!t.met && (t.shortfall - 0.5).abs() < 1e-12);
        assert!(!within("x", f64::NAN, 1.0, 0.1, "s").met);
    }
}
