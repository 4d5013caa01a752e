//! A problem file with every file it refers to inlined, so that it can be solved where
//! those files are not (a Ray worker, another machine): `ascent.bundle` and the sweeps.

use std::path::Path;

use ascent_vehicle::VehicleParameters;
use serde_json::Value;

use crate::convert::parse_problem_value;
use crate::error::InputError;

/// The keys of a result file that a `result` guess uses (the rest is dropped when bundled).
const GUESS_KEYS: [&str; 4] = ["states", "controls", "nodes", "static_parameters"];

/// Reads the problem file at `path` and returns it as one self-contained JSON object:
/// - `model.parameters` given as a vehicle file becomes the full parameter object (every
///   parameter, defaults included), and a built-in model without `parameters` gets the
///   built-in vehicle's parameters, so that a sweep can address any of them by JSON Pointer
///   (`/model/parameters/cowl_lip_height_ft`);
/// - `guess.file` becomes `guess.result`, the parts of that result a guess uses;
/// - a file without `name` gets its file stem, the name the CLI gives it.
///
/// The bundle solves to the same result as the file, bit for bit.
pub fn bundle_problem(path: &Path) -> Result<Value, InputError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError::new("", format!("cannot read the problem file: {e}")))?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    // the file's own errors first, with their field paths
    crate::convert::parse_problem_file(text)?;
    let mut value: Value = serde_json::from_str(text)
        .map_err(|e| InputError::new("", format!("invalid JSON: {e}")))?;
    let base = path.parent().unwrap_or(Path::new(""));
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    bundle_value(&mut value, base, &stem)?;
    Ok(value)
}

/// Inlines the files that `value` (a problem) refers to, relative to `base`; gives it the
/// name `name` if it has none. See [`bundle_problem`].
pub fn bundle_value(value: &mut Value, base: &Path, name: &str) -> Result<(), InputError> {
    let Value::Object(top) = value else {
        return Err(InputError::new("", "a problem is a JSON object"));
    };
    if top
        .get("name")
        .and_then(Value::as_str)
        .is_none_or(str::is_empty)
        && !name.is_empty()
    {
        top.insert("name".into(), Value::String(name.into()));
    }
    if let Some(Value::Object(model)) = top.get_mut("model") {
        if model.contains_key("builtin") {
            let vehicle = match model.get("parameters") {
                None => Some(VehicleParameters::default()),
                Some(Value::String(file)) => Some(
                    VehicleParameters::from_json_file(base.join(file))
                        .map_err(|e| InputError::new("model.parameters", format!("{file}: {e}")))?,
                ),
                Some(_) => None,
            };
            if let Some(v) = vehicle {
                let object = serde_json::to_value(&v)
                    .map_err(|e| InputError::new("model.parameters", e.to_string()))?;
                model.insert("parameters".into(), object);
            }
        }
    }
    if let Some(Value::Object(guess)) = top.get_mut("guess") {
        if let Some(Value::String(file)) = guess.get("file") {
            let path = base.join(file);
            let text = std::fs::read_to_string(&path).map_err(|e| {
                InputError::new("guess.file", format!("cannot read {}: {e}", path.display()))
            })?;
            let result: Value = serde_json::from_str(&text).map_err(|e| {
                InputError::new(
                    "guess.file",
                    format!("{} is not a result file: {e}", path.display()),
                )
            })?;
            guess.remove("file");
            guess.insert("result".into(), guess_part(&result));
        }
    }
    // the bundle must still be a valid problem
    parse_problem_value(value.clone())?;
    Ok(())
}

/// The parts of a result (the content of a result file) that a `result` guess uses.
pub fn guess_part(result: &Value) -> Value {
    let mut part = serde_json::Map::new();
    if let Value::Object(r) = result {
        for key in GUESS_KEYS {
            if let Some(v) = r.get(key) {
                part.insert(key.into(), v.clone());
            }
        }
    }
    Value::Object(part)
}
