//! What the CLI's integration tests share: a fresh scratch folder and a run of the binary.
#![allow(dead_code)] // each test binary uses its own part

use std::path::PathBuf;
use std::process::{Command, Output};

/// The folder `ascent-GROUP-PID-TEST` in the system's temporary folder, created if missing
/// (tests of one binary run in parallel: two that share a name share the folder).
pub fn scratch(group: &str, test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ascent-{group}-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// [`scratch`] emptied first, for a test that needs a folder with nothing in it.
pub fn fresh_scratch(group: &str, test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ascent-{group}-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `ascent ARGS...` run to its end, with its exit status and output.
pub fn ascent(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args(args)
        .output()
        .expect("run the ascent binary")
}
