//! Settings that take the place of a problem file's for one solve: `ascent solve
//! --intervals ...` and the keyword arguments of the Python `ascent.solve`.

use std::collections::BTreeMap;
use std::path::PathBuf;

use crate::format::{GuessMethod, ProblemFile, RefinementSpec};

/// Replacements for problem-file settings; `None` keeps the file's.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SolveOverrides {
    /// Shooting intervals N (replaces transcription.intervals and clears transcription.grid).
    pub intervals: Option<usize>,
    /// Mesh refinement tolerance (dimensionless); sets transcription.refinement.tolerance,
    /// with the file's limits or the defaults (2000 intervals, 10 meshes).
    pub refine: Option<f64>,
    /// SQP iteration limit (replaces solver.max_iterations).
    pub max_iterations: Option<usize>,
    /// Tolerance on the constraint violation, stationarity and complementarity (replaces
    /// solver.tolerance).
    pub tolerance: Option<f64>,
    /// Log detail 0-2 (replaces solver.verbosity).
    pub verbosity: Option<u8>,
    /// A result file to start from (guess method `result`; an absolute path, or relative to
    /// the problem's base directory).
    pub guess_file: Option<PathBuf>,
    /// A result to start from, given as its content (guess method `result`, `guess.result`).
    pub guess_result: Option<serde_json::Value>,
}

impl SolveOverrides {
    /// Applies the overrides to a parsed problem file (before it is compiled, so that every
    /// check of the file applies to them too).
    pub fn apply(&self, file: &mut ProblemFile) {
        if let Some(n) = self.intervals {
            file.transcription.intervals = n;
            // a grid of the file's intervals does not fit: the given N is uniform
            file.transcription.grid.clear();
            for phase in file.phases.iter_mut().filter(|p| p.intervals.is_none()) {
                phase.grid.clear();
            }
        }
        if let Some(t) = self.refine {
            let intervals = file.transcription.intervals;
            let r = file.transcription.refinement.get_or_insert(RefinementSpec {
                tolerance: t,
                max_intervals: 2000.max(intervals),
                max_meshes: 10,
                linear_controls: true,
            });
            r.tolerance = t;
        }
        if let Some(n) = self.max_iterations {
            file.solver.max_iterations = n;
        }
        if let Some(t) = self.tolerance {
            file.solver.tolerance = t;
        }
        if let Some(v) = self.verbosity {
            file.solver.verbosity = v;
        }
        if let Some(path) = &self.guess_file {
            file.guess.method = GuessMethod::Result;
            file.guess.file = Some(path.display().to_string());
            file.guess.result = None;
        }
        if let Some(result) = &self.guess_result {
            file.guess.method = GuessMethod::Result;
            file.guess.file = None;
            file.guess.result = Some(result.clone());
        }
    }

    /// The problem-file keys [`apply`](Self::apply) replaces, as `section.key` (the names of
    /// [`CompiledProblem::options_set`](crate::CompiledProblem::options_set)).
    pub fn replaced_keys(&self) -> Vec<&'static str> {
        let mut keys = Vec::new();
        if self.intervals.is_some() {
            keys.extend(["transcription.intervals", "transcription.grid"]);
        }
        if self.refine.is_some() {
            keys.push("transcription.refinement");
        }
        if self.max_iterations.is_some() {
            keys.push("solver.max_iterations");
        }
        if self.tolerance.is_some() {
            keys.push("solver.tolerance");
        }
        if self.verbosity.is_some() {
            keys.push("solver.verbosity");
        }
        keys
    }

    /// The overrides as option name -> value text, as the result file records them
    /// (`overrides`).
    pub fn recorded(&self) -> BTreeMap<String, String> {
        let mut m = BTreeMap::new();
        if let Some(n) = self.intervals {
            m.insert("intervals".into(), n.to_string());
        }
        if let Some(n) = self.max_iterations {
            m.insert("max-iterations".into(), n.to_string());
        }
        if let Some(t) = self.refine {
            m.insert("refine".into(), format!("{t:e}"));
        }
        if let Some(t) = self.tolerance {
            m.insert("tolerance".into(), format!("{t:e}"));
        }
        if let Some(g) = &self.guess_file {
            m.insert("guess".into(), g.display().to_string());
        }
        if self.guess_result.is_some() {
            m.insert("guess".into(), "a result given inline".into());
        }
        if let Some(v) = self.verbosity {
            m.insert("verbosity".into(), v.to_string());
        }
        m
    }
}
