//! `ascent energy-state PROBLEM.json`: the energy-state analysis of a vehicle and mission.
//!
//! The file (docs/cli.md): `{"vehicle": "<path relative to the file>" or {inline parameters},
//! "mission": {...}, "options": {...}}`; `mission` and `options` are optional (the paper's
//! mission and the default options).

use std::path::{Path, PathBuf};

use ascent_energy_state::{
    energy_state_analysis, time_scale_table_text, write_plots, EnergyStateOptions, Mission,
};
use ascent_vehicle::VehicleParameters;
use serde::Deserialize;

use crate::exit_code;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EnergyStateFile {
    vehicle: serde_json::Value,
    #[serde(default)]
    mission: Mission,
    #[serde(default)]
    options: EnergyStateOptions,
}

fn load(problem: &Path) -> Result<(VehicleParameters, Mission, EnergyStateOptions), String> {
    let text = std::fs::read_to_string(problem)
        .map_err(|e| format!("cannot read {}: {e}", problem.display()))?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let file: EnergyStateFile = serde_json::from_str(text).map_err(|e| {
        let looks_like_a_problem = serde_json::from_str::<serde_json::Value>(text)
            .ok()
            .is_some_and(|v| v.get("model").is_some());
        if looks_like_a_problem {
            format!(
                "{}: this is an optimal control problem file (it has \"model\"); `ascent energy-state` reads an analysis file {{\"vehicle\", \"mission\", \"options\"}} (docs/cli.md); solve this one with `ascent solve {}`",
                problem.display(),
                problem.display()
            )
        } else {
            format!("{}: {e}", problem.display())
        }
    })?;
    let vehicle = match &file.vehicle {
        serde_json::Value::String(path) => {
            let base = problem.parent().unwrap_or(Path::new("."));
            VehicleParameters::from_json_file(base.join(path))
                .map_err(|e| format!("vehicle: {e}"))?
        }
        value @ serde_json::Value::Object(_) => {
            let v: VehicleParameters =
                serde_json::from_value(value.clone()).map_err(|e| format!("vehicle: {e}"))?;
            v.validate().map_err(|e| format!("vehicle: {e}"))?;
            v
        }
        _ => {
            return Err(
                "vehicle: give a parameter file path (string) or the parameters (object)".into(),
            )
        }
    };
    Ok((vehicle, file.mission, file.options))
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
    let result = match energy_state_analysis(&vehicle, &mission, &options) {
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
    let tmp = output.with_extension("tmp");
    if let Err(e) = std::fs::write(&tmp, text).and_then(|_| std::fs::rename(&tmp, &output)) {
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
