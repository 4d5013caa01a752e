//! Error messages a user reads (docs/cli.md): every error names the file, a file given to the
//! wrong command is told which command reads it, a byte-order mark is accepted.

use std::path::{Path, PathBuf};

mod common;
use common::ascent;

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

fn scratch(test: &str) -> PathBuf {
    common::scratch("messages", test)
}

#[test]
fn a_file_given_to_the_wrong_command_is_told_which_command_reads_it() {
    let analysis = repo("problems/ssto-energy-state.json");
    let problem = repo("problems/benchmarks/goddard.json");
    let d = scratch("wrong");
    let out = d.join("out.json");
    let solve = [
        "solve",
        analysis.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ];
    let check = ["check", analysis.to_str().unwrap()];
    for (command, args) in [("solve", &solve[..]), ("check", &check[..])] {
        let o = ascent(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{command}: {err}");
        assert!(err.contains("ascent energy-state"), "{command}: {err}");
        assert!(err.contains("ssto-energy-state.json"), "{command}: {err}");
    }
    let o = ascent(&[
        "energy-state",
        problem.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("ascent solve"), "{err}");
    assert!(err.contains("goddard.json"), "{err}");
    assert!(!out.exists());
}

#[test]
fn errors_in_a_problem_file_name_the_file_and_the_field() {
    let d = scratch("names");
    let bad = d.join("bad-power.json");
    let text = std::fs::read_to_string(repo("problems/benchmarks/brachistochrone.json"))
        .unwrap()
        .replacen("\"dynamics\": {", "\"dynamics\": {\"zz\": \"1\", ", 1);
    std::fs::write(&bad, text).unwrap();
    for command in ["check", "solve", "bench"] {
        let o = ascent(&[command, bad.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{command}: {err}");
        assert!(err.contains("bad-power.json"), "{command}: {err}");
        assert!(err.contains("model.dynamics"), "{command}: {err}");
    }
}

#[test]
fn a_problem_file_with_a_byte_order_mark_solves() {
    let d = scratch("bom");
    let file = d.join("bom.json");
    let text = std::fs::read_to_string(repo("problems/benchmarks/brachistochrone.json"))
        .unwrap()
        .replace("\"$schema\": \"../../docs/problem.schema.json\",", "");
    std::fs::write(&file, format!("\u{feff}{text}")).unwrap();
    let out = d.join("r.json");
    let o = ascent(&[
        "solve",
        file.to_str().unwrap(),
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
}

/// `check` on phases of different models names each phase's model, its own integrator and
/// the states and controls it has.
#[test]
fn check_names_each_phase_s_model_and_integrator() {
    let example = repo("problems/examples/ssto-scramjet-rocket.json");
    let text = std::fs::read_to_string(&example).unwrap();
    let d = scratch("phase-models");
    let file = d.join("rocket.json");
    // the burn on RK4 with 2 steps
    std::fs::write(
        &file,
        text.replacen(
            "\"name\": \"burn\",",
            "\"name\": \"burn\", \"transcription\": {\"steps\": 2},",
            1,
        )
        .replace(
            "../vehicles/",
            &format!("{}/", repo("problems/vehicles").display()),
        ),
    )
    .unwrap();
    let o = ascent(&["check", file.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for line in [
        "phase 0 'scramjet': on the built-in vehicle, 50 intervals",
        "phase 1 'coast': on its user-model dynamics, 20 intervals",
        "burn: 10 intervals, RK4 with 2 steps per interval",
        // what each phase has, what it holds and fixes
        "    states h, V, gamma, W (held: dv); controls alpha, phi\n",
        "    states h, V, gamma, W (held: dv); controls none (fixed: alpha = 0, phi = 0)\n",
        "    states h, V, gamma, W, dv; controls alpha (fixed: phi = 0)\n",
    ] {
        assert!(stdout.contains(line), "'{line}' not in:\n{stdout}");
    }
}
