//! `ascent vehicle --h FT --v FT_PER_S --alpha RAD --phi X [--weight LB]`: every force,
//! coefficient, fuel flow, Isp and state rate of the vehicle at one condition, as JSON.

use std::path::Path;

use ascent_vehicle::{condition_report, condition_report_json, VehicleParameters};

use crate::exit_code;

/// The condition (units: ft, ft/s, rad, -, rad, lb).
pub struct Condition {
    pub h: f64,
    pub v: f64,
    pub alpha: f64,
    pub phi: f64,
    pub gamma: f64,
    pub weight: Option<f64>,
}

/// Reports the condition for the vehicle of `vehicle_file`, or the built-in vehicle (the
/// compiled-in defaults, equal to problems/vehicles/generic-hypersonic.json) without one.
pub fn run(vehicle_file: Option<&Path>, c: &Condition) -> u8 {
    let vehicle = match vehicle_file.map(VehicleParameters::from_json_file) {
        None => VehicleParameters::default(),
        Some(Ok(v)) => v,
        Some(Err(e)) => {
            eprintln!(
                "error: --vehicle {}: {e}",
                vehicle_file.unwrap_or(Path::new("")).display()
            );
            return exit_code::BAD_INPUT;
        }
    };
    match condition_report(&vehicle, c.h, c.v, c.alpha, c.phi, c.gamma, c.weight) {
        Ok(report) => {
            println!("{}", condition_report_json(&report));
            exit_code::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            exit_code::BAD_INPUT
        }
    }
}
