//! The sweep file: a base problem and the cases' overrides (docs/sweeps.md).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use serde_json::Value;

use crate::plan::WarmStart;

/// A sweep: `{"base": "problem.json" or {...}, "cases": [{"/pointer": value, ...}, ...],
/// "grid": {"/pointer": [values], ...}, "warm_start": "nearest" | "none"}`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Optional JSON Schema reference for editors (ignored).
    #[serde(rename = "$schema", default)]
    pub schema: Option<String>,
    /// Name of the sweep (default: the sweep file's stem).
    #[serde(default)]
    pub name: String,
    /// The base problem: a problem file path (relative to the sweep file) or a problem object.
    pub base: Value,
    /// Cases given one by one: each maps JSON Pointers into the base problem to new values.
    #[serde(default)]
    pub cases: Vec<BTreeMap<String, Value>>,
    /// Cases as the Cartesian product of each pointer's values (pointers in sorted order, the
    /// last one varying fastest), after the `cases`.
    #[serde(default)]
    pub grid: BTreeMap<String, Vec<Value>>,
    /// Where each case starts: `nearest` (default), from the solution of the nearest solved
    /// case; `none`, from the base problem's guess.
    #[serde(default)]
    pub warm_start: WarmStart,
}

/// Bad sweep input: the field path in the sweep (`cases[3]./final/V`, `grid./final/V`,
/// `base.model.states[0].scale`) and what is wrong, with the fix (the problem crate's
/// input error).
pub type SweepError = ascent_problem::InputError;

impl SweepFile {
    /// Reads a sweep file; returns it with its directory (the base of its relative paths).
    pub fn load(path: &Path) -> Result<(SweepFile, PathBuf), SweepError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| SweepError::new("", format!("cannot read the sweep file: {e}")))?;
        let value: Value = serde_json::from_str(text.strip_prefix('\u{feff}').unwrap_or(&text))
            .map_err(|e| SweepError::new("", format!("invalid JSON: {e}; fix the syntax there")))?;
        let mut file = SweepFile::from_value(value)?;
        if file.name.is_empty() {
            file.name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
        }
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok((file, dir))
    }

    /// A sweep given as JSON (a Python dict).
    pub fn from_value(value: Value) -> Result<SweepFile, SweepError> {
        let file: SweepFile = deserialize_with_path(value)?;
        if file.cases.is_empty() && file.grid.is_empty() {
            return Err(SweepError::new(
                "",
                "has no cases: give \"cases\" (a list of {\"/pointer\": value} objects) or \"grid\" ({\"/pointer\": [values]})",
            ));
        }
        for (pointer, values) in &file.grid {
            if values.is_empty() {
                return Err(SweepError::new(
                    format!("grid.{pointer}"),
                    "has no values; give at least one",
                ));
            }
        }
        Ok(file)
    }

    /// The cases' overrides: the `cases`, then the grid's product.
    pub fn expanded_cases(&self) -> Vec<BTreeMap<String, Value>> {
        let mut cases = self.cases.clone();
        if !self.grid.is_empty() {
            let axes: Vec<(&String, &Vec<Value>)> = self.grid.iter().collect();
            let total: usize = axes.iter().map(|(_, v)| v.len()).product();
            for mut k in 0..total {
                let mut case = BTreeMap::new();
                for (pointer, values) in axes.iter().rev() {
                    case.insert((*pointer).clone(), values[k % values.len()].clone());
                    k /= values.len();
                }
                cases.push(case);
            }
        }
        cases
    }
}

/// Deserializes with the field path of the first error (`warm_start`, `cases[2]`).
fn deserialize_with_path(value: Value) -> Result<SweepFile, SweepError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let mut message = e.inner().to_string();
        if message.starts_with("unknown field") {
            message.push_str("; remove the key or correct its spelling (docs/sweeps.md)");
        } else if message.starts_with("missing field") {
            message.push_str("; add it (docs/sweeps.md)");
        } else if message.starts_with("unknown variant") {
            message.push_str(" (docs/sweeps.md)");
        }
        SweepError::new(if path == "." { String::new() } else { path }, message)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn grid_is_the_product_with_the_last_pointer_fastest() {
        let f = SweepFile::from_value(json!({
            "base": "p.json",
            "cases": [{"/a": 0}],
            "grid": {"/b": [1, 2], "/c": ["x", "y", "z"]}
        }))
        .unwrap();
        let cases = f.expanded_cases();
        assert_eq!(cases.len(), 7);
        assert_eq!(cases[0], BTreeMap::from([("/a".to_string(), json!(0))]));
        assert_eq!(
            cases[2],
            BTreeMap::from([("/b".to_string(), json!(1)), ("/c".to_string(), json!("y"))])
        );
        assert_eq!(
            cases[4],
            BTreeMap::from([("/b".to_string(), json!(2)), ("/c".to_string(), json!("x"))])
        );
    }

    #[test]
    fn refuses_an_empty_sweep_and_unknown_keys() {
        assert!(SweepFile::from_value(json!({"base": "p.json"}))
            .unwrap_err()
            .message
            .contains("has no cases"));
        assert!(SweepFile::from_value(
            json!({"base": "p.json", "cases": [{}], "warmstart": "none"})
        )
        .unwrap_err()
        .message
        .contains("unknown field"));
        assert_eq!(
            SweepFile::from_value(json!({"base": "p.json", "grid": {"/x": []}}))
                .unwrap_err()
                .path,
            "grid./x"
        );
        let e = SweepFile::from_value(
            json!({"base": "p.json", "cases": [{}], "warm_start": "sideways"}),
        )
        .unwrap_err();
        assert_eq!(e.path, "warm_start");
        assert!(e.message.contains("expected `nearest` or `none`"), "{e}");
    }
}
