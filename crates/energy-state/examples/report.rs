//! Runs the energy-state analysis of the default vehicle and the paper's mission, prints the
//! time-scale tables next to the paper's and the fuel/time of both paths in both weight modes,
//! and writes the result JSON and the SVG plots.
//!
//! Run: `cargo run --release -p ascent-energy-state --example report [-- OUT_DIR [vehicle.json]]`
//! (default OUT_DIR: validation/figures/energy-state).

use ascent_energy_state::*;
use ascent_vehicle::VehicleParameters;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = args.get(1).map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../validation/figures/energy-state"
        ))
    });
    let vehicle = match args.get(2) {
        Some(p) => VehicleParameters::from_json_file(p)?,
        None => VehicleParameters::default(),
    };
    let mission = Mission::default();
    let mut options = EnergyStateOptions::default();
    let t = std::time::Instant::now();
    let result = energy_state_analysis(&vehicle, &mission, &options)?;
    eprintln!("analysis in {:.1} s", t.elapsed().as_secs_f64());
    println!("{}", time_scale_table_text(&result.time_scale));
    for (name, p) in [
        ("min fuel", &result.min_fuel),
        ("min time", &result.min_time),
    ] {
        println!(
            "{name} (W0 fixed {} lb): fuel {:.0} lb, time {:.1} s, {:?}",
            mission.energy_state_weight_lb, p.fuel_lb, p.time_s, p.status
        );
        for r in p.rows.iter().step_by(12).chain(p.rows.last()) {
            println!(
                "   E {:>9.0} h {:>7.0} V {:>6.0} alpha {:+.4} phi {:.3} E-dot {:>9.0} dE/dWf {:>6.1} q {:>7.0} accel {:>5.2} g t {:>6.1} fuel {:>7.0}",
                r.energy_height_ft, r.altitude_ft, r.velocity_ft_per_s, r.alpha_rad, r.phi,
                r.energy_rate_ft_per_s, r.energy_per_fuel_ft_per_lb, r.dynamic_pressure_psf,
                r.axial_acceleration_g, r.time_s, r.fuel_lb
            );
        }
    }
    options.weight_mode = WeightMode::Updated;
    for obj in [PathObjective::MinimumFuel, PathObjective::MinimumTime] {
        let p = energy_state_path(&vehicle, &mission, obj, &options)?;
        println!(
            "{obj:?} (weight updated from {} lb): fuel {:.0} lb, time {:.1} s",
            mission.initial_weight_lb, p.fuel_lb, p.time_s
        );
    }
    println!(
        "paper energy-state: min fuel {:?}, min time {:?} (fuel lb, time s)",
        paper_data().energy_state_min_fuel,
        paper_data().energy_state_min_time
    );
    std::fs::create_dir_all(&out)?;
    std::fs::write(
        out.join("energy-state.json"),
        serde_json::to_string_pretty(&result)?,
    )?;
    for f in write_plots(&result, &out)? {
        println!("wrote {}", f.display());
    }
    Ok(())
}
