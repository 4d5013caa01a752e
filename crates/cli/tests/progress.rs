//! Progress (docs/cli.md, "Progress"): a bar on stderr only when stderr is a terminal, the
//! log lines as they happen either way, and `check`'s size and memory estimate. The terminal
//! is util-linux's `script`, which runs the binary on a pseudo-terminal and copies what it
//! draws.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::{ascent, scratch};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn path_text(p: &Path) -> String {
    p.to_str().expect("a UTF-8 path").to_string()
}

/// What the binary draws on a terminal (stdout and stderr together), and its exit code.
fn on_a_terminal(args: &[String]) -> (i32, String) {
    let command = std::iter::once(env!("CARGO_BIN_EXE_ascent").to_string())
        .chain(args.iter().cloned())
        .map(|a| format!("'{a}'"))
        .collect::<Vec<_>>()
        .join(" ");
    let out = Command::new("script")
        .args(["-q", "-e", "-c", &command, "/dev/null"])
        .env("TERM", "xterm")
        .output()
        .expect("util-linux's script runs the binary on a pseudo-terminal");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}

/// No bar, no carriage return, no escape sequence.
fn assert_plain(stderr: &str) {
    assert!(
        !stderr.contains('\r') && !stderr.contains('\u{1b}'),
        "a bar was drawn off a terminal:\n{stderr:?}"
    );
}

#[test]
fn energy_state_draws_a_bar_of_its_five_stages_only_on_a_terminal() {
    let dir = scratch("progress", "energy-state");
    let problem = path_text(&root().join("problems/ssto-energy-state.json"));
    let out = path_text(&dir.join("es.json"));
    let plain = ascent(&["energy-state", &problem, "-o", &out]);
    assert_eq!(plain.status.code(), Some(0));
    let stderr = String::from_utf8_lossy(&plain.stderr);
    assert_plain(&stderr);
    assert!(
        stderr.contains("minimum fuel: Complete") && stderr.contains("minimum time: Complete"),
        "{stderr}"
    );

    let (code, drawn) = on_a_terminal(&["energy-state".into(), problem, "-o".into(), out]);
    assert_eq!(code, 0, "{drawn}");
    assert!(drawn.contains("energy-state ["), "{drawn}");
    assert!(drawn.contains("/5"), "five stages: {drawn}");
    assert!(drawn.contains("flight envelope"), "{drawn}");
    // the results are printed after the bar is cleared
    assert!(drawn.contains("minimum time: Complete"), "{drawn}");
}

#[test]
fn a_sweep_counts_its_solves_on_a_terminal_and_prints_each_case_as_it_ends() {
    let dir = scratch("progress", "sweep");
    let sweep = path_text(&root().join("problems/sweeps/brachistochrone.sweep.json"));
    let plain = ascent(&[
        "sweep",
        &sweep,
        "--out",
        &path_text(&dir.join("plain")),
        "--jobs",
        "1",
    ]);
    assert_eq!(plain.status.code(), Some(0));
    let stderr = String::from_utf8_lossy(&plain.stderr);
    assert_plain(&stderr);
    for k in 1..=6 {
        assert!(stderr.contains(&format!("[{k}/6] case-")), "{stderr}");
    }

    let (code, drawn) = on_a_terminal(&[
        "sweep".into(),
        sweep,
        "--out".into(),
        path_text(&dir.join("drawn")),
        "--jobs".into(),
        "1".into(),
    ]);
    assert_eq!(code, 0, "{drawn}");
    assert!(drawn.contains("sweep ["), "{drawn}");
    assert!(drawn.contains("/6"), "{drawn}");
    assert!(drawn.contains("[6/6] case-"), "{drawn}");
}

#[test]
fn a_refined_solve_shows_a_bar_over_its_meshes_on_a_terminal() {
    let dir = scratch("progress", "refine");
    let problem = path_text(&root().join("problems/benchmarks/brachistochrone.json"));
    let out = path_text(&dir.join("r.json"));
    let args = ["solve", &problem, "-o", &out, "--refine", "1e-6"];
    let plain = ascent(&args);
    let stderr = String::from_utf8_lossy(&plain.stderr);
    assert_eq!(plain.status.code(), Some(0), "{stderr}");
    assert_plain(&stderr);
    assert!(stderr.contains("mesh 1: "), "{stderr}");

    let (code, drawn) = on_a_terminal(&args.map(String::from));
    assert_eq!(code, 0, "{drawn}");
    assert!(drawn.contains("mesh refinement ["), "{drawn}");
    assert!(
        drawn.contains("/10"),
        "at most 10 meshes by default: {drawn}"
    );
    // the iteration log goes above the bar, whole lines
    assert!(drawn.contains("mesh 1: "), "{drawn}");
    assert!(drawn.contains("SQP status: Converged"), "{drawn}");
}

#[test]
fn check_states_the_nlp_size_and_warns_when_a_solve_needs_gigabytes() {
    let dir = scratch("progress", "check");
    let text = std::fs::read_to_string(root().join("problems/benchmarks/goddard.json")).unwrap();
    let mut file: serde_json::Value = serde_json::from_str(&text).unwrap();
    for (n, warned) in [(50, false), (100_000, true)] {
        file["transcription"]["intervals"] = n.into();
        let p = dir.join(format!("goddard-{n}.json"));
        std::fs::write(&p, file.to_string()).unwrap();
        let out = ascent(&["check", &path_text(&p)]);
        let stdout = String::from_utf8_lossy(&out.stdout);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{stderr}");
        // Goddard: N + 1 nodes of 3 states and a copy of the free final time, N thrusts
        assert!(
            stdout.contains(&format!("NLP: {} variables", 5 * n + 4)),
            "{stdout}"
        );
        assert!(stdout.contains("memory of a solve: about "), "{stdout}");
        assert_eq!(
            stderr.contains("warning:") && stderr.contains("of memory"),
            warned,
            "N = {n}: {stderr}"
        );
    }
}
