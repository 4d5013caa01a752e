//! Output paths are checked before the work starts: a missing folder is created, a folder
//! given for a file, a file given for a folder and a read-only result are refused with exit
//! code 1 and a message naming the path, before any solve (no iteration log).

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::ascent;

fn problem() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/benchmarks/brachistochrone.json")
}

fn scratch(test: &str) -> PathBuf {
    common::fresh_scratch("out", test)
}

/// Exit code 1, the message names `path` and contains `needle`, and no solve ran.
fn refused(o: &Output, path: &Path, needle: &str) {
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains(&path.display().to_string()), "{stderr}");
    assert!(stderr.contains(needle), "{stderr}");
    assert!(
        !stderr.contains("iter "),
        "no solve before the check: {stderr}"
    );
}

#[test]
fn a_missing_result_folder_is_created() {
    let dir = scratch("missing");
    let out = dir.join("a/b/result.json");
    let o = ascent(&[
        "solve",
        problem().to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0));
    assert!(out.is_file());
}

#[test]
fn a_folder_given_as_the_result_file_is_refused_before_the_solve() {
    let dir = scratch("folder");
    let o = ascent(&[
        "solve",
        problem().to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
    ]);
    refused(&o, &dir, "is a folder: give a file path");
}

#[test]
fn a_file_given_as_the_plot_folder_is_refused_before_the_solve() {
    let dir = scratch("plots");
    let file = dir.join("plots");
    std::fs::write(&file, "not a folder").unwrap();
    let out = dir.join("result.json");
    let o = ascent(&[
        "solve",
        problem().to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--plots",
        file.to_str().unwrap(),
    ]);
    refused(&o, &file, "is a file, not a folder");
    assert!(!out.exists());
}

#[test]
fn a_read_only_result_file_is_not_replaced() {
    let dir = scratch("read-only");
    let out = dir.join("result.json");
    std::fs::write(&out, "keep me").unwrap();
    let mut permissions = std::fs::metadata(&out).unwrap().permissions();
    permissions.set_readonly(true);
    std::fs::set_permissions(&out, permissions).unwrap();
    let o = ascent(&[
        "solve",
        problem().to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    refused(&o, &out, "read-only: it is not replaced");
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "keep me");
    // --force replaces it, and it stays read-only
    let o = ascent(&[
        "solve",
        problem().to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--force",
        "-q",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("\"status\": \"Converged\""));
    assert!(std::fs::metadata(&out).unwrap().permissions().readonly());
}

#[cfg(unix)]
#[test]
fn a_replaced_result_file_keeps_its_mode_owner_and_group() {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    let dir = scratch("keep-mode");
    let out = dir.join("result.json");
    std::fs::write(&out, "old").unwrap();
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o640)).unwrap();
    // another owner, where this process may give the file away (as root, e.g. in CI)
    let other = std::os::unix::fs::chown(&out, Some(4242), Some(4343)).is_ok();
    let before = std::fs::metadata(&out).unwrap();
    let o = ascent(&[
        "solve",
        problem().to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let after = std::fs::metadata(&out).unwrap();
    assert!(std::fs::read_to_string(&out).unwrap().contains("Converged"));
    assert_eq!(after.mode() & 0o7777, 0o640);
    assert_eq!((after.uid(), after.gid()), (before.uid(), before.gid()));
    if other {
        assert_eq!((after.uid(), after.gid()), (4242, 4343));
    }
}

#[test]
fn compare_and_energy_state_check_their_outputs_first() {
    let dir = scratch("commands");
    let file = dir.join("taken");
    std::fs::write(&file, "a file").unwrap();
    let problems = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems");
    let o = ascent(&[
        "compare",
        "--problem-dir",
        problems.to_str().unwrap(),
        "--out",
        file.to_str().unwrap(),
        "--report",
        dir.join("REPORT.md").to_str().unwrap(),
    ]);
    refused(&o, &file, "is a file, not a folder");
    let o = ascent(&[
        "energy-state",
        problems.join("ssto-energy-state.json").to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
    ]);
    refused(&o, &dir, "is a folder: give a file path");
}
