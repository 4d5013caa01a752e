//! Figures a report can use (docs/cli.md, "Figures"): tick labels formatted, time axes with
//! their unit, a legend for the dense line and the node dots and for every line drawn, one
//! colour per meaning in every figure.

use std::path::{Path, PathBuf};

mod common;
use common::{ascent, scratch};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The text of every `<text>` element of an SVG file.
fn texts(svg: &Path) -> Vec<String> {
    let s = std::fs::read_to_string(svg).unwrap_or_else(|e| panic!("{}: {e}", svg.display()));
    s.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

/// A number as `tick_label` writes it: no `-0`, no `.0` ending, commas from 10,000 on.
fn assert_tick_labels(svg: &Path) {
    for t in texts(svg) {
        let plain = t.replace(',', "");
        if plain.parse::<f64>().is_err() {
            continue;
        }
        assert!(
            !t.ends_with(".0") && t != "-0",
            "{}: tick label {t:?}",
            svg.display()
        );
        if let Ok(v) = plain.parse::<f64>() {
            if v.abs() >= 1e4 && v.abs() < 1e7 && v.fract() == 0.0 {
                assert!(
                    t.contains(','),
                    "{}: {t:?} without separators",
                    svg.display()
                );
            }
        }
    }
}

/// `ascent solve PROBLEM -o DIR/r.json --plots DIR/plots EXTRA...`: it must succeed (exit
/// code 0); returns the result file's content.
fn solve_with_plots(problem: &Path, dir: &Path, extra: &[&str]) -> serde_json::Value {
    let (out, plots) = (dir.join("r.json"), dir.join("plots"));
    let mut args = vec![
        "solve",
        problem.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--plots",
        plots.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = ascent(&args);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap()
}

#[test]
fn solve_plots_have_units_on_the_time_axis_and_a_legend_for_line_and_dots() {
    let dir = scratch("figures", "solve");
    let problem = root().join("problems/benchmarks/brachistochrone.json");
    let result = solve_with_plots(&problem, &dir, &["--refine", "1e-6"]);
    assert_eq!(
        result["time_unit"], "s",
        "the file's time_unit is in the result"
    );
    for name in ["states.svg", "controls.svg", "mesh.svg"] {
        let svg = dir.join("plots").join(name);
        let t = texts(&svg);
        assert!(t.iter().any(|x| x == "t [s]"), "{name}: {t:?}");
        assert_tick_labels(&svg);
    }
    for name in ["states.svg", "controls.svg"] {
        let t = texts(&dir.join("plots").join(name));
        assert!(
            t.iter()
                .any(|x| x == "dense re-integration from the node states")
                && t.iter().any(
                    |x| x == "nodes (the NLP&apos;s values)" || x == "nodes (the NLP's values)"
                ),
            "{name}: {t:?}"
        );
    }
}

#[test]
fn a_file_without_a_time_unit_gets_an_axis_that_says_so() {
    let dir = scratch("figures", "no-unit");
    let text =
        std::fs::read_to_string(root().join("problems/benchmarks/bryson-denham.json")).unwrap();
    let mut file: serde_json::Value = serde_json::from_str(&text).unwrap();
    file.as_object_mut().unwrap().remove("time_unit");
    let p = dir.join("p.json");
    std::fs::write(&p, file.to_string()).unwrap();
    solve_with_plots(&p, &dir, &[]);
    let t = texts(&dir.join("plots/states.svg"));
    assert!(
        t.iter()
            .any(|x| x == "t (unit not stated: set time_unit in the problem file)"),
        "{t:?}"
    );
}

#[test]
fn energy_state_figures_use_the_shared_colours_and_name_every_line() {
    let dir = scratch("figures", "energy-state");
    let out = ascent(&[
        "energy-state",
        root()
            .join("problems/ssto-energy-state.json")
            .to_str()
            .unwrap(),
        "-o",
        dir.join("es.json").to_str().unwrap(),
        "--plots",
        dir.join("plots").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0));
    let svg = dir.join("plots/envelope-min-fuel.svg");
    let t = texts(&svg);
    for label in [
        "constant energy height E = h + V^2/(2 g0), every 1e6 ft",
        "flight envelope boundary (best E-dot = 0)",
        "energy-state path (with constant-energy zooms)",
        "initial and final conditions",
    ] {
        assert!(t.iter().any(|x| x == label), "{label}: {t:?}");
    }
    assert!(t.iter().any(|x| x == "V [ft/s]") && t.iter().any(|x| x == "h [ft]"));
    assert_tick_labels(&svg);
    // the envelope red and the path blue, as in the comparison's figures (figure_style.rs)
    let s = std::fs::read_to_string(&svg).unwrap().to_uppercase();
    assert!(s.contains("#D62728") && s.contains("#1F77B4"), "colours");
    for name in [
        "min-fuel-time-histories.svg",
        "min-time-time-histories.svg",
        "min-fuel-initial-guess.svg",
    ] {
        assert_tick_labels(&dir.join("plots").join(name));
    }
}

#[test]
fn a_display_unit_draws_radians_in_degrees_and_a_wrong_one_is_bad_input() {
    let dir = scratch("figures", "display-unit");
    let text =
        std::fs::read_to_string(root().join("problems/benchmarks/brachistochrone.json")).unwrap();
    let mut file: serde_json::Value = serde_json::from_str(&text).unwrap();
    file["model"]["controls"][0]["display_unit"] = "deg".into();
    let p = dir.join("p.json");
    std::fs::write(&p, file.to_string()).unwrap();
    let result = solve_with_plots(&p, &dir, &[]);
    assert_eq!(result["controls"][0]["unit"], "rad");
    assert_eq!(result["controls"][0]["display_unit"], "deg");
    // the result keeps radians: theta runs from 0 to about pi/2 (the optimal slide ends
    // near horizontal), so in degrees the axis reaches beyond 50
    let theta_max = result["nodes"]["controls"]
        .as_array()
        .unwrap()
        .iter()
        .map(|u| u[0].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert!(theta_max < 2.0, "radians in the result: {theta_max}");
    let t = texts(&dir.join("plots/controls.svg"));
    assert!(t.iter().any(|x| x == "theta [deg]"), "{t:?}");
    let largest_tick = t
        .iter()
        .filter_map(|x| x.replace(',', "").parse::<f64>().ok())
        .fold(0.0, f64::max);
    assert!(
        largest_tick > 50.0 && largest_tick < 200.0,
        "ticks in degrees: {largest_tick}"
    );

    file["model"]["controls"][0]["display_unit"] = "ft".into();
    std::fs::write(&p, file.to_string()).unwrap();
    let out = ascent(&["check", p.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("model.controls[0].display_unit: cannot show 'rad' in 'ft'; 'rad' can be shown in 'deg'"),
        "{stderr}"
    );
}
