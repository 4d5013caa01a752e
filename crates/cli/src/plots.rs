//! SVG plots of a result: every state and every control against time, one panel each, and
//! the mesh with its error estimate.

use std::path::Path;

use ascent_energy_state::{
    tick_label, CONDITIONS_GREEN, ENVELOPE_RED, FULL_SOLUTION_BLACK, NODES_ORANGE, PATH_BLUE,
};
use ascent_problem::{display_factor, NamedUnit, ResultFile};
use plotters::prelude::*;

type PlotResult = Result<(), Box<dyn std::error::Error>>;

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-9 * lo.abs().max(1.0));
    (lo - pad, hi + pad)
}

/// The label of a time axis: `t [s]`, or a note where the problem file states no unit.
fn time_axis(unit: &str) -> String {
    if unit.is_empty() {
        "t (unit not stated: set time_unit in the problem file)".into()
    } else {
        format!("t [{unit}]")
    }
}

/// The unit a variable is drawn in (its `display_unit`, else its unit) and the factor from
/// its unit to that one.
fn shown_unit(var: &NamedUnit) -> (&str, f64) {
    match &var.display_unit {
        Some(d) => (d, display_factor(&var.unit, d).unwrap_or(1.0)),
        None => (&var.unit, 1.0),
    }
}

const DENSE_LABEL: &str = "dense re-integration from the node states";
const NODES_LABEL: &str = "nodes (the NLP's values)";
const PHASE_LABEL: &str = "phase boundary";

/// The times where one phase ends and the next begins (empty for one phase).
fn phase_boundaries(r: &ResultFile) -> Vec<f64> {
    r.phases.iter().skip(1).map(|p| p.start_time).collect()
}

/// One panel per variable: the dense trajectory as a line, the node values as dots, the
/// phase boundaries (times) as dashed lines, with a legend in the first panel.
fn panels(
    path: &Path,
    title: &str,
    time_unit: &str,
    variables: &[NamedUnit],
    dense: &[(f64, Vec<f64>)],
    nodes: &[(f64, Vec<f64>)],
    boundaries: &[f64],
) -> PlotResult {
    let n = variables.len().max(1);
    let root = SVGBackend::new(path, (900, 260 * n as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let areas = root.split_evenly((n, 1));
    for (i, (area, var)) in areas.iter().zip(variables).enumerate() {
        let (unit, factor) = shown_unit(var);
        let pick = |s: &[(f64, Vec<f64>)]| -> Vec<(f64, f64)> {
            s.iter()
                .filter_map(|(t, v)| v.get(i).map(|x| (*t, factor * *x)))
                .filter(|(t, x)| t.is_finite() && x.is_finite())
                .collect()
        };
        let (line, dots) = (pick(dense), pick(nodes));
        let (t0, t1) = range(line.iter().chain(&dots).map(|p| p.0));
        let (y0, y1) = range(line.iter().chain(&dots).map(|p| p.1));
        let caption = if i == 0 {
            format!("{title}: {}", var.name)
        } else {
            var.name.clone()
        };
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(80)
            .build_cartesian_2d(t0..t1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc(time_axis(time_unit))
            .y_desc(format!("{} [{unit}]", var.name))
            .x_label_formatter(&|v| tick_label(*v))
            .y_label_formatter(&|v| tick_label(*v))
            .draw()?;
        let line = chart.draw_series(LineSeries::new(line, PATH_BLUE.stroke_width(2)))?;
        if i == 0 {
            line.label(DENSE_LABEL).legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], PATH_BLUE.stroke_width(2))
            });
        }
        for (b, &t) in boundaries.iter().enumerate() {
            let style = BLACK.mix(0.5).stroke_width(1);
            let line = chart.draw_series(DashedLineSeries::new([(t, y0), (t, y1)], 6, 4, style))?;
            if i == 0 && b == 0 {
                line.label(PHASE_LABEL)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
            }
        }
        let dots = chart.draw_series(
            dots.into_iter()
                .map(|p| Circle::new(p, 2, NODES_ORANGE.filled())),
        )?;
        if i == 0 {
            dots.label(NODES_LABEL)
                .legend(|(x, y)| Circle::new((x + 9, y), 3, NODES_ORANGE.filled()));
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()?;
        }
    }
    root.present()?;
    Ok(())
}

/// Altitude against speed (the vehicle problems' trajectory plot): the dense trajectory as a
/// line, the nodes as dots.
fn altitude_velocity(path: &Path, title: &str, r: &ResultFile, h: usize, v: usize) -> PlotResult {
    let ((v_unit, v_factor), (h_unit, h_factor)) =
        (shown_unit(&r.states[v]), shown_unit(&r.states[h]));
    let pick = |s: &[Vec<f64>]| -> Vec<(f64, f64)> {
        s.iter()
            .map(|x| (v_factor * x[v], h_factor * x[h]))
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .collect()
    };
    let (line, dots) = (pick(&r.dense.states), pick(&r.nodes.states));
    let (x0, x1) = range(line.iter().chain(&dots).map(|p| p.0));
    let (y0, y1) = range(line.iter().chain(&dots).map(|p| p.1));
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{title}: altitude vs velocity"), ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(format!("{} [{v_unit}]", r.states[v].name))
        .y_desc(format!("{} [{h_unit}]", r.states[h].name))
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .draw()?;
    chart
        .draw_series(LineSeries::new(line, PATH_BLUE.stroke_width(2)))?
        .label(DENSE_LABEL)
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], PATH_BLUE.stroke_width(2)));
    chart
        .draw_series(
            dots.into_iter()
                .map(|p| Circle::new(p, 2, NODES_ORANGE.filled())),
        )?
        .label(NODES_LABEL)
        .legend(|(x, y)| Circle::new((x + 9, y), 3, NODES_ORANGE.filled()));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

/// The mesh: each interval's length and its error estimate (integration, control, path; with
/// the refinement's tolerance) against time, on logarithmic axes, one dot per interval at
/// its midpoint.
fn mesh(path: &Path, title: &str, r: &ResultFile) -> PlotResult {
    let Some(mesh) = &r.mesh else {
        return Ok(());
    };
    // the shooting intervals: a link between phases (the interval from a phase's last node)
    // is a jump at one time, not an interval of the mesh
    let links: Vec<usize> = r
        .phases
        .iter()
        .take(r.phases.len().saturating_sub(1))
        .map(|p| p.last_node)
        .collect();
    let rows: Vec<&ascent_problem::IntervalErrorRow> = mesh
        .interval_errors
        .iter()
        .enumerate()
        .filter(|(k, _)| !links.contains(k))
        .map(|(_, e)| e)
        .collect();
    if rows.is_empty() {
        return Ok(());
    }
    // zeros and nulls sit on the floor of the logarithmic axis
    const FLOOR: f64 = 1e-16;
    let mid = |e: &&ascent_problem::IntervalErrorRow| 0.5 * (e.start_time + e.end_time);
    let floor = |v: Option<f64>| v.unwrap_or(FLOOR).max(FLOOR);
    let t0 = rows[0].start_time;
    let t1 = rows[rows.len() - 1].end_time;
    let (t0, t1) = if t1 > t0 { (t0, t1) } else { (t0, t0 + 1.0) };
    let lengths: Vec<(f64, f64)> = rows
        .iter()
        .map(|e| (mid(e), (e.end_time - e.start_time).max(FLOOR)))
        .collect();
    let tolerance = mesh.refinement.as_ref().map(|x| x.tolerance);
    let series = [
        (
            "integration",
            PATH_BLUE,
            rows.iter()
                .map(|e| (mid(e), floor(e.integration)))
                .collect::<Vec<_>>(),
        ),
        (
            "control",
            NODES_ORANGE,
            rows.iter().map(|e| (mid(e), floor(e.control))).collect(),
        ),
        (
            "path",
            CONDITIONS_GREEN,
            rows.iter().map(|e| (mid(e), floor(e.path))).collect(),
        ),
    ];
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let areas = root.split_evenly((2, 1));
    let (h0, h1) = range(lengths.iter().map(|p| p.1));
    let mut chart = ChartBuilder::on(&areas[0])
        .caption(
            format!("{title}: mesh of {} intervals", rows.len()),
            ("sans-serif", 16),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(80)
        .build_cartesian_2d(t0..t1, (h0.max(FLOOR) * 0.8..h1 * 1.25).log_scale())?;
    chart
        .configure_mesh()
        .x_desc(time_axis(&r.time_unit))
        .y_desc(if r.time_unit.is_empty() {
            "interval length".to_string()
        } else {
            format!("interval length [{}]", r.time_unit)
        })
        .x_label_formatter(&|v| tick_label(*v))
        .draw()?;
    let boundaries = phase_boundaries(r);
    let dashed = BLACK.mix(0.5).stroke_width(1);
    for &t in &boundaries {
        chart.draw_series(DashedLineSeries::new(
            [(t, h0.max(FLOOR) * 0.8), (t, h1 * 1.25)],
            6,
            4,
            dashed,
        ))?;
    }
    chart.draw_series(
        lengths
            .into_iter()
            .map(|p| Circle::new(p, 2, FULL_SOLUTION_BLACK.filled())),
    )?;
    let all = series
        .iter()
        .flat_map(|(_, _, v)| v.iter().map(|p| p.1))
        .chain(tolerance);
    let (e0, e1) = all.fold((f64::INFINITY, 0.0_f64), |(a, b), v| (a.min(v), b.max(v)));
    let mut chart = ChartBuilder::on(&areas[1])
        .caption(
            "error estimate per interval (dimensionless)",
            ("sans-serif", 14),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(80)
        .build_cartesian_2d(t0..t1, (e0 * 0.5..e1 * 2.0).log_scale())?;
    chart
        .configure_mesh()
        .x_desc(time_axis(&r.time_unit))
        .y_desc("error (state scales)")
        .x_label_formatter(&|v| tick_label(*v))
        .draw()?;
    for (b, &t) in boundaries.iter().enumerate() {
        let line = chart.draw_series(DashedLineSeries::new(
            [(t, e0 * 0.5), (t, e1 * 2.0)],
            6,
            4,
            dashed,
        ))?;
        if b == 0 {
            line.label(PHASE_LABEL)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], dashed));
        }
    }
    for (name, color, points) in series {
        chart
            .draw_series(
                points
                    .into_iter()
                    .map(|p| Circle::new(p, 2, color.filled())),
            )?
            .label(name)
            .legend(move |(x, y)| Circle::new((x, y), 3, color.filled()));
    }
    if let Some(tol) = tolerance {
        chart
            .draw_series(LineSeries::new(
                vec![(t0, tol), (t1, tol)],
                ENVELOPE_RED.stroke_width(1),
            ))?
            .label(format!("tolerance {tol:e}"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 15, y)], ENVELOPE_RED));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

/// Writes `states.svg`, `controls.svg` and `mesh.svg` into `dir` (created if missing), and
/// `altitude-velocity.svg` when the problem has states named `h` and `V` (the vehicle).
pub fn write_plots(dir: &Path, r: &ResultFile) -> PlotResult {
    std::fs::create_dir_all(dir)?;
    let zip = |t: &[f64], v: &[Vec<f64>]| -> Vec<(f64, Vec<f64>)> {
        t.iter().copied().zip(v.iter().cloned()).collect()
    };
    let title = format!("{} ({})", r.problem, r.status);
    panels(
        &dir.join("states.svg"),
        &title,
        &r.time_unit,
        &r.states,
        &zip(&r.dense.times, &r.dense.states),
        &zip(&r.nodes.times, &r.nodes.states),
        &phase_boundaries(r),
    )?;
    if !r.controls.is_empty() {
        panels(
            &dir.join("controls.svg"),
            &title,
            &r.time_unit,
            &r.controls,
            &zip(&r.dense.times, &r.dense.controls),
            &zip(&r.nodes.times, &r.nodes.controls),
            &phase_boundaries(r),
        )?;
    }
    mesh(&dir.join("mesh.svg"), &title, r)?;
    let index = |name: &str| r.states.iter().position(|s| s.name == name);
    if let (Some(h), Some(v)) = (index("h"), index("V")) {
        altitude_velocity(&dir.join("altitude-velocity.svg"), &title, r, h, v)?;
    }
    Ok(())
}
