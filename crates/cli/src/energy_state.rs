//! `ascent energy-state PROBLEM.json`: the energy-state analysis of a vehicle and mission.
//!
//! The file (docs/cli.md): `{"vehicle": "<path relative to the file>" or {inline parameters},
//! "mission": {...}, "options": {...}}`; `mission` and `options` are optional (the paper's
//! mission and the default options).

use std::path::{Path, PathBuf};

use ascent_energy_state::{
    analysis_from_file, energy_state_analysis_reporting, time_scale_table_text, write_plots,
    EnergyStateOptions, Mission, ANALYSIS_STAGES,
};
use ascent_vehicle::VehicleParameters;

use crate::exit_code;
use crate::progress::Progress;

fn load(problem: &Path) -> Result<(VehicleParameters, Mission, EnergyStateOptions), String> {
    analysis_from_file(problem).map_err(|e| format!("{}: {e}", problem.display()))
}

pub fn run(problem: &Path, output: Option<PathBuf>, plots: Option<PathBuf>) -> u8 {
    let (vehicle, mission, options) = match load(problem) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("error: {e}");
            return exit_code::BAD_INPUT;
        }
    };
    let output = output.unwrap_or_else(|| {
        PathBuf::from(format!(
            "{}.energy-state.json",
            problem
                .file_stem()
                .map(|s| s.to_string_lossy())
                .unwrap_or_default()
        ))
    });
    let checked =
        crate::output_paths::check_file(&output, "energy-state result file").and_then(|_| {
            plots.as_deref().map_or(Ok(()), |d| {
                crate::output_paths::check_folder(d, "plot folder")
            })
        });
    if let Err(e) = checked {
        eprintln!("error: {e}");
        return exit_code::OUTPUT_ERROR;
    }
    eprintln!(
        "energy-state analysis of {} ({}): the flight envelope, the time-scale tables and both paths",
        vehicle.name,
        problem.display()
    );
    let progress = Progress::new(ANALYSIS_STAGES.len(), "energy-state").ticking();
    let mut started = 0;
    let analysis = energy_state_analysis_reporting(&vehicle, &mission, &options, &mut |stage| {
        if started > 0 {
            progress.advance();
        }
        started += 1;
        progress.step(stage);
    });
    drop(progress);
    let result = match analysis {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return exit_code::BAD_INPUT;
        }
    };
    eprintln!("{}", time_scale_table_text(&result.time_scale));
    for (name, p) in [
        ("minimum fuel", &result.min_fuel),
        ("minimum time", &result.min_time),
    ] {
        eprintln!(
            "{name}: {:?}, fuel {:.0} lb, time {:.1} s, final weight {:.0} lb",
            p.status, p.fuel_lb, p.time_s, p.final_weight_lb
        );
    }
    let text = match serde_json::to_string_pretty(&result) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: {e}");
            return exit_code::OUTPUT_ERROR;
        }
    };
    if let Err(e) = ascent_problem::write_atomically(&output, text.as_bytes()) {
        eprintln!("error: cannot write {}: {e}", output.display());
        return exit_code::OUTPUT_ERROR;
    }
    eprintln!("wrote {}", output.display());
    if let Some(dir) = plots {
        match write_plots(&result, &dir) {
            Ok(files) => files
                .iter()
                .for_each(|f| eprintln!("wrote {}", f.display())),
            Err(e) => {
                eprintln!("error: {e}");
                return exit_code::OUTPUT_ERROR;
            }
        }
    }
    exit_code::SUCCESS
}
