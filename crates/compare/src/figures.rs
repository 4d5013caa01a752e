//! SVG figures of the comparison: the paper's Fig. 6 and Fig. 8 analogs (altitude vs speed
//! with lines of constant energy, dE/dWf contours, the envelope boundary, the energy-state
//! path solid and the full solution dashed) and the Fig. 7 analog (time histories along the
//! minimum-fuel full solution).

use std::path::Path;

use ascent_energy_state::{
    contour_segments, envelope_boundary, tick_label, EnergyStatePath, EnvelopeGrid,
    CONSTANT_ENERGY_GREY, CONTOUR_SHADES, ENVELOPE_RED, FULL_SOLUTION_BLACK, PATH_BLUE,
    REFINED_SOLUTION_PINK,
};
use ascent_vehicle::constants::G0;
use plotters::prelude::*;

use crate::trajectory_features::AscentSamples;

type PlotResult = Result<(), Box<dyn std::error::Error>>;

/// Altitude (ft) and speed (ft/s) of an energy-state path, with its zooms as straight
/// constant-energy arcs.
pub fn energy_state_polyline(path: &EnergyStatePath) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> = Vec::new();
    let z = &path.initial_zoom;
    pts.extend(zoom_arc(
        z.from_altitude_ft,
        z.to_altitude_ft,
        z.energy_height_ft,
    ));
    for r in &path.rows {
        pts.push((r.velocity_ft_per_s, r.altitude_ft));
    }
    if let Some(z) = &path.final_zoom {
        pts.extend(zoom_arc(
            z.from_altitude_ft,
            z.to_altitude_ft,
            z.energy_height_ft,
        ));
    }
    pts
}

fn zoom_arc(h0: f64, h1: f64, e: f64) -> Vec<(f64, f64)> {
    (0..=20)
        .map(|i| {
            let h = h0 + (h1 - h0) * i as f64 / 20.0;
            (((e - h) * 2.0 * G0).max(0.0).sqrt(), h)
        })
        .collect()
}

/// Fig. 6 / Fig. 8 analog: the energy-state path `energy_state` (V ft/s, h ft) solid, the
/// full solution `full` dashed and, when given, the same solution on a refined mesh
/// (`refined`: its samples and its legend entry) as a thin line.
pub fn altitude_velocity_figure(
    file: &Path,
    title: &str,
    envelope: &EnvelopeGrid,
    energy_state: &[(f64, f64)],
    full: &AscentSamples,
    refined: Option<(&AscentSamples, &str)>,
) -> PlotResult {
    let root = SVGBackend::new(file, (900, 640)).into_drawing_area();
    root.fill(&WHITE)?;
    let (vmin, vmax) = (4_000.0, 26_000.0);
    let (hmin, hmax) = (0.0, 220_000.0);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(vmin..vmax, hmin..hmax)?;
    chart
        .configure_mesh()
        .x_desc("velocity V [ft/s]")
        .y_desc("altitude h [ft]")
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .light_line_style(WHITE)
        .draw()?;
    // lines of constant energy height, E = h + V^2/(2 g0)
    for e in (1..=10).map(|i| i as f64 * 1.0e6) {
        let pts: Vec<(f64, f64)> = (0..=60)
            .map(|i| vmin + (vmax - vmin) * i as f64 / 60.0)
            .map(|v| (v, e - v * v / (2.0 * G0)))
            .filter(|&(_, h)| (hmin..=hmax).contains(&h))
            .collect();
        let s = chart.draw_series(LineSeries::new(pts, CONSTANT_ENERGY_GREY.stroke_width(1)))?;
        if e == 1.0e6 {
            s.label("constant energy height E = h + V^2/(2 g0), every 1e6 ft")
                .legend(|(px, py)| {
                    PathElement::new(vec![(px, py), (px + 18, py)], CONSTANT_ENERGY_GREY)
                });
        }
    }
    let x = &envelope.velocities_ft_per_s;
    let y = &envelope.altitudes_ft;
    // dE/dWf contours (ft/lb)
    let field = envelope.field(|c| c.max_energy_per_fuel_ft_per_lb);
    let finite: Vec<f64> = field.iter().flatten().flatten().copied().collect();
    if let Some(top) = finite.iter().copied().reduce(f64::max) {
        for (i, level) in [0.2, 0.4, 0.6, 0.8].iter().map(|f| f * top).enumerate() {
            let color = CONTOUR_SHADES[i % CONTOUR_SHADES.len()];
            for (a, b) in contour_segments(x, y, &field, level) {
                chart.draw_series(LineSeries::new(
                    vec![a, b],
                    ShapeStyle::from(&color).stroke_width(1),
                ))?;
            }
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(vmin, hmin), (vmin, hmin)],
                    color,
                )))?
                .label(format!("dE/dWf = {level:.0} ft/lb"))
                .legend(move |(px, py)| PathElement::new(vec![(px, py), (px + 18, py)], color));
        }
    }
    // envelope boundary: drawn as every figure draws it (the best E-dot = 0 contour)
    for (a, b) in envelope_boundary(envelope) {
        chart.draw_series(LineSeries::new(vec![a, b], ENVELOPE_RED.stroke_width(2)))?;
    }
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(vmin, hmin), (vmin, hmin)],
            ENVELOPE_RED,
        )))?
        .label("flight envelope boundary (best E-dot = 0)")
        .legend(|(px, py)| {
            PathElement::new(vec![(px, py), (px + 18, py)], ENVELOPE_RED.stroke_width(2))
        });
    chart
        .draw_series(LineSeries::new(
            energy_state.to_vec(),
            PATH_BLUE.stroke_width(3),
        ))?
        .label("energy-state path")
        .legend(|(px, py)| {
            PathElement::new(vec![(px, py), (px + 18, py)], PATH_BLUE.stroke_width(3))
        });
    let full_pts = full.velocity_altitude();
    let dashes = dashed(&full_pts, 12);
    for d in &dashes {
        chart.draw_series(LineSeries::new(
            d.clone(),
            FULL_SOLUTION_BLACK.stroke_width(3),
        ))?;
    }
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(vmin, hmin), (vmin, hmin)],
            FULL_SOLUTION_BLACK,
        )))?
        .label("full-dynamic solution (dashed)")
        .legend(|(px, py)| {
            PathElement::new(
                vec![(px, py), (px + 8, py)],
                FULL_SOLUTION_BLACK.stroke_width(3),
            )
        });
    if let Some((samples, label)) = refined {
        let points = samples.velocity_altitude();
        chart
            .draw_series(LineSeries::new(
                points,
                REFINED_SOLUTION_PINK.stroke_width(2),
            ))?
            .label(label)
            .legend(|(px, py)| {
                PathElement::new(
                    vec![(px, py), (px + 18, py)],
                    REFINED_SOLUTION_PINK.stroke_width(2),
                )
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

/// Splits a polyline into dashes of about `every` points, every other one kept.
fn dashed(points: &[(f64, f64)], every: usize) -> Vec<Vec<(f64, f64)>> {
    // resample densely so that dashes have even length in data units
    let mut dense = Vec::new();
    for w in points.windows(2) {
        for i in 0..4 {
            let s = i as f64 / 4.0;
            dense.push((
                w[0].0 + (w[1].0 - w[0].0) * s,
                w[0].1 + (w[1].1 - w[0].1) * s,
            ));
        }
    }
    if let Some(&last) = points.last() {
        dense.push(last);
    }
    dense.chunks(every).step_by(2).map(|c| c.to_vec()).collect()
}

/// One panel of the time-history figure.
pub struct HistoryPanel {
    /// Quantity and unit, e.g. "h (ft)".
    pub label: String,
    /// Values at the sample times.
    pub values: Vec<f64>,
}

/// Fig. 7 analog: a grid of time histories.
pub fn time_history_figure(
    file: &Path,
    title: &str,
    time: &[f64],
    panels: &[HistoryPanel],
) -> PlotResult {
    let root = SVGBackend::new(file, (1000, 1100)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, body) = root.split_vertically(36);
    top.draw(&Text::new(title.to_string(), (20, 10), ("sans-serif", 18)))?;
    let cells = body.split_evenly((panels.len().div_ceil(2), 2));
    let t_end = time.last().copied().unwrap_or(1.0);
    for (panel, area) in panels.iter().zip(cells.iter()) {
        let (lo, hi) = panel
            .values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let pad = ((hi - lo) * 0.08).max(1e-9 * hi.abs().max(1.0));
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..t_end, (lo - pad)..(hi + pad))?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(panel.label.as_str())
            .x_label_formatter(&|v| tick_label(*v))
            .y_label_formatter(&|v| tick_label(*v))
            .light_line_style(WHITE)
            .draw()?;
        // the full-dynamic solution's colour, as in the altitude-velocity figures
        chart.draw_series(LineSeries::new(
            time.iter().copied().zip(panel.values.iter().copied()),
            FULL_SOLUTION_BLACK.stroke_width(2),
        ))?;
    }
    root.present()?;
    Ok(())
}
