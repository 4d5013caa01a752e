//! The whole energy-state analysis of a vehicle and mission in one serializable result (what
//! `ascent energy-state PROBLEM.json` writes).

use crate::envelope::{flight_envelope, EnvelopeGrid};
use crate::error::EnergyStateError;
use crate::initial_guess::{initial_guess, InitialGuess};
use crate::mission::{EnergyStateOptions, Mission};
use crate::model::EnergyStateModel;
use crate::optimum::PathObjective;
use crate::paper::paper_data;
use crate::path::{energy_state_path, EnergyStatePath};
use crate::time_scale::{time_scale_analysis, TimeScaleAnalysis};
use ascent_vehicle::VehicleParameters;
use serde::Serialize;

/// Fuel (lb) and time (s) of one problem next to the paper's.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct OutcomeComparison {
    pub fuel_lb: f64,
    pub time_s: f64,
    pub paper_energy_state_fuel_lb: f64,
    pub paper_energy_state_time_s: f64,
    pub paper_full_dynamic_fuel_lb: f64,
    pub paper_full_dynamic_time_s: f64,
}

/// The analysis result (units in the field names of the parts).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EnergyStateResult {
    pub vehicle_name: String,
    pub mission: Mission,
    pub options: EnergyStateOptions,
    pub envelope: EnvelopeGrid,
    pub time_scale: TimeScaleAnalysis,
    pub min_fuel: EnergyStatePath,
    pub min_time: EnergyStatePath,
    pub min_fuel_guess: InitialGuess,
    pub min_time_guess: InitialGuess,
    pub min_fuel_vs_paper: OutcomeComparison,
    pub min_time_vs_paper: OutcomeComparison,
}

/// The stages of an analysis in the order they run, as named to the `stage` callback of
/// [`energy_state_analysis_reporting`].
pub const ANALYSIS_STAGES: [&str; 5] = [
    "flight envelope",
    "time-scale tables",
    "minimum-fuel path",
    "minimum-time path",
    "initial guesses",
];

/// Runs the analysis for the scramjet vehicle `vehicle` (validated first).
pub fn energy_state_analysis(
    vehicle: &VehicleParameters,
    mission: &Mission,
    options: &EnergyStateOptions,
) -> Result<EnergyStateResult, EnergyStateError> {
    energy_state_analysis_reporting(vehicle, mission, options, &mut |_| {})
}

/// [`energy_state_analysis`], calling `stage` with each of [`ANALYSIS_STAGES`] as it starts
/// (a command's progress).
pub fn energy_state_analysis_reporting(
    vehicle: &VehicleParameters,
    mission: &Mission,
    options: &EnergyStateOptions,
    stage: &mut dyn FnMut(&str),
) -> Result<EnergyStateResult, EnergyStateError> {
    vehicle.validate()?;
    analyze_reporting(vehicle, &vehicle.name, mission, options, stage)
}

/// Runs the analysis for any [`EnergyStateModel`].
pub fn analyze<M: EnergyStateModel>(
    model: &M,
    name: &str,
    mission: &Mission,
    options: &EnergyStateOptions,
) -> Result<EnergyStateResult, EnergyStateError> {
    analyze_reporting(model, name, mission, options, &mut |_| {})
}

fn analyze_reporting<M: EnergyStateModel>(
    model: &M,
    name: &str,
    mission: &Mission,
    options: &EnergyStateOptions,
    stage: &mut dyn FnMut(&str),
) -> Result<EnergyStateResult, EnergyStateError> {
    mission.validate()?;
    options.validate()?;
    stage(ANALYSIS_STAGES[0]);
    let envelope = flight_envelope(model, mission, options)?;
    stage(ANALYSIS_STAGES[1]);
    let time_scale = time_scale_analysis(
        model,
        mission.energy_state_weight_lb,
        options.time_scale_phi,
    )?;
    stage(ANALYSIS_STAGES[2]);
    let min_fuel = energy_state_path(model, mission, PathObjective::MinimumFuel, options)?;
    stage(ANALYSIS_STAGES[3]);
    let min_time = energy_state_path(model, mission, PathObjective::MinimumTime, options)?;
    stage(ANALYSIS_STAGES[4]);
    let min_fuel_guess = initial_guess(model, &min_fuel, mission, options)?;
    let min_time_guess = initial_guess(model, &min_time, mission, options)?;
    let paper = paper_data();
    let cmp = |p: &EnergyStatePath, es: (f64, f64), nlp: (f64, f64)| OutcomeComparison {
        fuel_lb: p.fuel_lb,
        time_s: p.time_s,
        paper_energy_state_fuel_lb: es.0,
        paper_energy_state_time_s: es.1,
        paper_full_dynamic_fuel_lb: nlp.0,
        paper_full_dynamic_time_s: nlp.1,
    };
    Ok(EnergyStateResult {
        vehicle_name: name.to_string(),
        mission: mission.clone(),
        options: options.clone(),
        min_fuel_guess,
        min_time_guess,
        min_fuel_vs_paper: cmp(&min_fuel, paper.energy_state_min_fuel, paper.nlp_min_fuel),
        min_time_vs_paper: cmp(&min_time, paper.energy_state_min_time, paper.nlp_min_time),
        envelope,
        time_scale,
        min_fuel,
        min_time,
    })
}

/// The time-scale tables as plain text, this vehicle next to the paper (Tables 2 and 3).
pub fn time_scale_table_text(t: &TimeScaleAnalysis) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Table 2 (phi = {}, W0 = {} lb): computed | paper   (t in s, alpha in rad; * = paper alpha clamped to the model range)",
        t.phi, t.weight_lb
    );
    let _ = writeln!(
        s,
        "pt       h      V |   alpha    t_E   t_h  t_gam    t_W |   alpha    t_E   t_h  t_gam    t_W"
    );
    for p in &t.points {
        for r in &p.rows {
            let computed = r
                .computed
                .map_or("   (no value: outside the model)".to_string(), |c| {
                    format!(
                        "{:>+7.3}{} {:>6.0} {:>5.0} {:>6.0} {:>6.0}",
                        c.alpha_rad,
                        if r.alpha_clamped { "*" } else { " " },
                        c.t_energy_s,
                        c.t_altitude_s,
                        c.t_flight_path_angle_s,
                        c.t_weight_s
                    )
                });
            let _ = writeln!(
                s,
                "{:>2} {:>7.0} {:>6.0} | {computed} | {:>+7.3} {:>6.0} {:>5.0} {:>6.0} {:>6.0}",
                p.point,
                p.altitude_ft,
                p.velocity_ft_per_s,
                r.paper.alpha_rad,
                r.paper.t_energy_s,
                r.paper.t_altitude_s,
                r.paper.t_flight_path_angle_s,
                r.paper.t_weight_s
            );
        }
        if let Some(e) = p.equilibrium {
            let _ = writeln!(
                s,
                "{:>2}   (vertical equilibrium) | {:>+7.3}  {:>6.0} {:>5.0} {:>6} {:>6.0} |",
                p.point, e.alpha_rad, e.t_energy_s, e.t_altitude_s, "inf", e.t_weight_s
            );
        }
    }
    let _ = writeln!(s, "\nTable 3 minima over alpha: computed | paper; best separation min(t_E,t_W)/max(t_h,t_gam): computed | paper");
    let _ = writeln!(
        s,
        "pt       h      V |    t_E   t_h  t_gam    t_W |    t_E   t_h  t_gam    t_W | sep  | sep"
    );
    for p in &t.points {
        if let (Some(m), Some(pm)) = (p.minima, p.paper_minima) {
            let _ = writeln!(
                s,
                "{:>2} {:>7.0} {:>6.0} | {:>6.0} {:>5.0} {:>6.1} {:>6.0} | {:>6.0} {:>5.0} {:>6.0} {:>6.0} | {:>4.1} | {:>4.1}",
                p.point,
                p.altitude_ft,
                p.velocity_ft_per_s,
                m.t_energy_s,
                m.t_altitude_s,
                m.t_flight_path_angle_s,
                m.t_weight_s,
                pm.t_energy_s,
                pm.t_altitude_s,
                pm.t_flight_path_angle_s,
                pm.t_weight_s,
                m.best_separation_ratio,
                p.paper_best_separation_ratio
            );
        }
    }
    let _ = writeln!(s);
    for st in &t.conclusions.statements {
        let _ = writeln!(s, "- {st}");
    }
    s
}
