//! Output paths checked before the work starts, so that a long solve never ends in an
//! output that cannot be written: a file's folder is created if missing and must be
//! writable, a file path must not be a folder, a folder path must not be a file, and an
//! existing read-only file is not replaced (unless `--force`).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// The folder a file path writes into (`.` for a bare file name).
fn folder_of(file: &Path) -> PathBuf {
    match file.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Creates `dir` if missing and checks that a file can be created in it (by creating and
/// removing an empty probe file).
fn writable_folder(dir: &Path, what: &str) -> Result<(), String> {
    if dir.exists() && !dir.is_dir() {
        return Err(format!(
            "{what} {} is a file, not a folder: give a folder path",
            dir.display()
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| {
        format!(
            "cannot create the folder {} for the {what}: {e}",
            dir.display()
        )
    })?;
    let probe = dir.join(format!(".ascent-write-probe-{}", std::process::id()));
    std::fs::File::create(&probe)
        .and_then(|_| std::fs::remove_file(&probe))
        .map_err(|e| {
            format!(
                "the folder {} of the {what} is not writable: {e}",
                dir.display()
            )
        })
}

/// `--force`: existing read-only output files are replaced (keeping their permissions).
static FORCE: AtomicBool = AtomicBool::new(false);

/// Sets `--force` for this run.
pub fn set_force(force: bool) {
    FORCE.store(force, Ordering::Relaxed);
}

/// Checks an output file path (`what` names it in the message, e.g. "result file").
pub fn check_file(path: &Path, what: &str) -> Result<(), String> {
    if path.is_dir() {
        return Err(format!(
            "the {what} {} is a folder: give a file path, e.g. {}",
            path.display(),
            path.join("result.json").display()
        ));
    }
    if let Ok(meta) = std::fs::metadata(path) {
        if meta.permissions().readonly() && !FORCE.load(Ordering::Relaxed) {
            return Err(format!(
                "the {what} {} exists and is read-only: it is not replaced; choose another \
                 path, make it writable, or give --force to replace it (it stays read-only)",
                path.display()
            ));
        }
    }
    writable_folder(&folder_of(path), what)
}

/// Checks an output folder path (created if missing).
pub fn check_folder(path: &Path, what: &str) -> Result<(), String> {
    writable_folder(path, what)
}
