//! The energy-state analysis file: `{"vehicle": "<file>" or {...}, "mission": {...},
//! "options": {...}}` (docs/cli.md); `mission` and `options` are optional.

use std::path::Path;

use ascent_vehicle::VehicleParameters;
use serde::Deserialize;

use crate::mission::{EnergyStateOptions, Mission};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AnalysisFile {
    vehicle: serde_json::Value,
    #[serde(default)]
    mission: Mission,
    #[serde(default)]
    options: EnergyStateOptions,
}

/// What an analysis file states: the vehicle, the mission and the options.
pub type AnalysisInput = (VehicleParameters, Mission, EnergyStateOptions);

/// Reads an analysis given as JSON; a vehicle file path in it is relative to `base`.
/// Errors say what is wrong and how to fix it (without the file's name: the caller names it).
pub fn analysis_from_value(value: serde_json::Value, base: &Path) -> Result<AnalysisInput, String> {
    let looks_like_a_problem = value.get("model").is_some();
    let file: AnalysisFile = serde_json::from_value(value).map_err(|e| {
        if looks_like_a_problem {
            "this is an optimal control problem (it has \"model\"); the energy-state analysis reads {\"vehicle\", \"mission\", \"options\"} (docs/cli.md); solve this one with `ascent solve`".to_string()
        } else {
            e.to_string()
        }
    })?;
    let vehicle = match &file.vehicle {
        serde_json::Value::String(path) => VehicleParameters::from_json_file(base.join(path))
            .map_err(|e| format!("vehicle: {e}"))?,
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

/// Reads an analysis file (its vehicle file path relative to its directory).
pub fn analysis_from_file(path: &Path) -> Result<AnalysisInput, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read the file: {e}"))?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let value: serde_json::Value = serde_json::from_str(text)
        .map_err(|e| format!("invalid JSON: {e}; fix the syntax there"))?;
    analysis_from_value(value, path.parent().unwrap_or(Path::new(".")))
}
