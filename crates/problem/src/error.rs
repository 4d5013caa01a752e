//! Input errors: the JSON field path and what is wrong, with the fix.

use std::fmt;

/// Bad input in a problem file: `path` names the JSON field (e.g. `model.dynamics.v`,
/// `model.states[2].lower`), `message` says what is wrong and what to do.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputError {
    /// JSON field path (empty for the whole file).
    pub path: String,
    /// What is wrong and how to fix it.
    pub message: String,
}

impl InputError {
    /// An error at `path`.
    pub fn new(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.path.is_empty() {
            f.write_str(&self.message)
        } else {
            write!(f, "{}: {}", self.path, self.message)
        }
    }
}

impl std::error::Error for InputError {}

/// Inserts " at column N" after the first clause of `message` (before the first "; ").
pub(crate) fn with_column(message: &str, column: usize) -> String {
    match message.split_once("; ") {
        Some((head, tail)) => format!("{head} at column {column}; {tail}"),
        None => format!("{message} at column {column}"),
    }
}
