//! SVG plots of an analysis (plotters, SVG backend, built-in font metrics):
//! - `envelope-min-fuel.svg`: the envelope (E-dot = 0 boundary), lines of constant energy,
//!   contours of dE/dW_f and the minimum-fuel path with its zooms (paper's Figs. 5 and 6);
//! - `envelope-min-time.svg`: the envelope, contours of E-dot and the minimum-time path (Fig. 8);
//! - `min-fuel-time-histories.svg`, `min-time-time-histories.svg`: h, V, alpha, phi, W and
//!   axial acceleration against the energy-state time (Fig. 7);
//! - `min-fuel-initial-guess.svg`: the full-dynamic initial guess (h, V, gamma, alpha).

use crate::analysis::EnergyStateResult;
use crate::envelope::{contour_segments, EnvelopeGrid};

use crate::error::EnergyStateError;
use crate::initial_guess::InitialGuess;
use crate::path::EnergyStatePath;
use ascent_vehicle::constants::G0;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

use crate::figure_style::{
    envelope_boundary, tick_label, CONDITIONS_GREEN, CONSTANT_ENERGY_GREY, CONTOUR_SHADES,
    ENVELOPE_RED, PATH_BLUE,
};

type PlotResult<T> = Result<T, Box<dyn std::error::Error>>;

fn out_err(path: &Path, e: impl std::fmt::Display) -> EnergyStateError {
    EnergyStateError::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes the SVG plots of `result` into `dir` (created if missing); returns the file paths.
pub fn write_plots(
    result: &EnergyStateResult,
    dir: &Path,
) -> Result<Vec<PathBuf>, EnergyStateError> {
    std::fs::create_dir_all(dir).map_err(|e| out_err(dir, e))?;
    let mut files = Vec::new();
    let mut run =
        |name: &str, f: &dyn Fn(&Path) -> PlotResult<()>| -> Result<(), EnergyStateError> {
            let p = dir.join(name);
            f(&p).map_err(|e| out_err(&p, e))?;
            files.push(p);
            Ok(())
        };
    run("envelope-min-fuel.svg", &|p| {
        envelope_plot(
            p,
            &result.envelope,
            &result.min_fuel,
            "Minimum-fuel energy-state path, contours of dE/dWf (ft/lb)",
            &|c| c.max_energy_per_fuel_ft_per_lb,
            "dE/dWf",
            false,
        )
    })?;
    run("envelope-min-time.svg", &|p| {
        envelope_plot(
            p,
            &result.envelope,
            &result.min_time,
            "Minimum-time energy-state path, contours of E-dot (ft/s)",
            &|c| c.max_energy_rate_ft_per_s.filter(|&x| x > 0.0),
            "E-dot",
            true,
        )
    })?;
    run("min-fuel-time-histories.svg", &|p| {
        time_histories(p, &result.min_fuel, "minimum fuel")
    })?;
    run("min-time-time-histories.svg", &|p| {
        time_histories(p, &result.min_time, "minimum time")
    })?;
    run("min-fuel-initial-guess.svg", &|p| {
        guess_plot(p, &result.min_fuel_guess, "minimum fuel")
    })?;
    Ok(files)
}

fn nice_levels(max: f64, n: usize) -> Vec<f64> {
    let raw = max / (n as f64 + 1.0);
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    (1..)
        .map(|k| k as f64 * step)
        .take_while(|l| *l < max)
        .collect()
}

/// Levels 1, 2, 5 x 10^k over three decades below `max`.
fn log_levels_125(max: f64) -> Vec<f64> {
    if max <= 0.0 {
        return Vec::new();
    }
    let top = max.log10().floor() as i32;
    let mut out = Vec::new();
    for k in (top - 3)..=top {
        for m in [1.0, 2.0, 5.0] {
            let l = m * 10f64.powi(k);
            if l < max {
                out.push(l);
            }
        }
    }
    out
}

fn envelope_plot(
    file: &Path,
    env: &EnvelopeGrid,
    path: &EnergyStatePath,
    title: &str,
    field: &dyn Fn(&crate::envelope::EnvelopeCell) -> Option<f64>,
    field_name: &str,
    log_levels: bool,
) -> PlotResult<()> {
    let root = SVGBackend::new(file, (1000, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let (x0, x1) = (
        env.velocities_ft_per_s[0],
        *env.velocities_ft_per_s.last().unwrap(),
    );
    let (y0, y1) = (
        env.altitudes_ft[0],
        *env.altitudes_ft.last().unwrap() + 5_000.0,
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_desc("V [ft/s]")
        .y_desc("h [ft]")
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .draw()?;
    // Lines of constant energy height.
    for k in 1..=10 {
        let e = k as f64 * 1.0e6;
        let pts: Vec<(f64, f64)> = (0..=60)
            .map(|i| y0 + (y1 - y0) * i as f64 / 60.0)
            .filter(|&h| h < e)
            .map(|h| ((2.0 * G0 * (e - h)).sqrt(), h))
            .filter(|&(v, _)| v >= x0 && v <= x1)
            .collect();
        let s = chart.draw_series(LineSeries::new(pts, CONSTANT_ENERGY_GREY.stroke_width(1)))?;
        if k == 1 {
            s.label("constant energy height E = h + V^2/(2 g0), every 1e6 ft")
                .legend(|(x, y)| {
                    PathElement::new(
                        vec![(x, y), (x + 20, y)],
                        CONSTANT_ENERGY_GREY.stroke_width(1),
                    )
                });
        }
    }
    // Contours of the field.
    let values = env.field(field);
    let max =
        values
            .iter()
            .flatten()
            .flatten()
            .fold(0.0f64, |m, &v| if v.is_finite() { m.max(v) } else { m });
    let levels = if log_levels {
        log_levels_125(max)
    } else {
        nice_levels(max, 8)
    };
    let description = if log_levels {
        format!("{field_name} contours (1-2-5 per decade)")
    } else {
        format!(
            "{field_name} contours (every {})",
            levels.first().copied().unwrap_or(0.0)
        )
    };
    let mut first = true;
    for level in levels {
        let segs = contour_segments(&env.velocities_ft_per_s, &env.altitudes_ft, &values, level);
        let s =
            chart
                .draw_series(segs.into_iter().map(|(a, b)| {
                    PathElement::new(vec![a, b], CONTOUR_SHADES[0].stroke_width(1))
                }))?;
        if first {
            s.label(description.clone()).legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], CONTOUR_SHADES[0].stroke_width(1))
            });
            first = false;
        }
    }
    // Envelope boundary: best E-dot = 0.
    chart
        .draw_series(
            envelope_boundary(env)
                .into_iter()
                .map(|(a, b)| PathElement::new(vec![a, b], ENVELOPE_RED.stroke_width(2))),
        )?
        .label("flight envelope boundary (best E-dot = 0)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], ENVELOPE_RED.stroke_width(2)));
    // The path and its zooms.
    let zoom_curve = |e: f64, ha: f64, hb: f64| -> Vec<(f64, f64)> {
        (0..=30)
            .map(|i| ha + (hb - ha) * i as f64 / 30.0)
            .map(|h| ((2.0 * G0 * (e - h)).max(0.0).sqrt(), h))
            .collect()
    };
    let z = &path.initial_zoom;
    let mut track = zoom_curve(z.energy_height_ft, z.from_altitude_ft, z.to_altitude_ft);
    track.extend(
        path.rows
            .iter()
            .map(|r| (r.velocity_ft_per_s, r.altitude_ft)),
    );
    if let Some(z) = &path.final_zoom {
        track.extend(zoom_curve(
            z.energy_height_ft,
            z.from_altitude_ft,
            z.to_altitude_ft,
        ));
    }
    chart
        .draw_series(LineSeries::new(track, PATH_BLUE.stroke_width(3)))?
        .label("energy-state path (with constant-energy zooms)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PATH_BLUE.stroke_width(3)));
    let ends = [
        (z.from_velocity_ft_per_s, z.from_altitude_ft),
        path.final_zoom.map_or((f64::NAN, f64::NAN), |z| {
            (z.to_velocity_ft_per_s, z.to_altitude_ft)
        }),
    ];
    chart
        .draw_series(
            ends.iter()
                .filter(|p| p.0.is_finite())
                .map(|&p| Circle::new(p, 6, CONDITIONS_GREEN.filled())),
        )?
        .label("initial and final conditions")
        .legend(|(x, y)| Circle::new((x + 10, y), 5, CONDITIONS_GREEN.filled()));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    x_label: &str,
    y_label: &str,
    pts: &[(f64, f64)],
    color: RGBColor,
) -> PlotResult<()>
where
    DB::ErrorType: 'static,
{
    let fin = pts.iter().filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in fin {
        x0 = x0.min(p.0);
        x1 = x1.max(p.0);
        y0 = y0.min(p.1);
        y1 = y1.max(p.1);
    }
    if x0 > x1 {
        return Ok(());
    }
    // Constant series get a band of +-5% (at least +-1) so the axis labels differ.
    let pad = if y1 - y0 > 1e-9 * y1.abs().max(1.0) {
        0.05 * (y1 - y0)
    } else {
        (0.05 * y1.abs()).max(1.0)
    };
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(75)
        .build_cartesian_2d(x0..x1.max(x0 + 1e-9), (y0 - pad)..(y1 + pad))?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .draw()?;
    chart.draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))?;
    Ok(())
}

fn time_histories(file: &Path, path: &EnergyStatePath, what: &str) -> PlotResult<()> {
    let root = SVGBackend::new(file, (1100, 900)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(
        &format!(
            "Time histories along the {what} energy-state path (fuel {:.0} lb, time {:.0} s; zooms take zero time)",
            path.fuel_lb, path.time_s
        ),
        ("sans-serif", 18),
    )?;
    let areas = root.split_evenly((3, 2));
    let col = |f: &dyn Fn(&crate::path::PathRow) -> f64| -> Vec<(f64, f64)> {
        path.rows.iter().map(|r| (r.time_s, f(r))).collect()
    };
    panel(
        &areas[0],
        "t [s]",
        "h [ft]",
        &col(&|r| r.altitude_ft),
        PATH_BLUE,
    )?;
    panel(
        &areas[1],
        "t [s]",
        "V [ft/s]",
        &col(&|r| r.velocity_ft_per_s),
        PATH_BLUE,
    )?;
    panel(
        &areas[2],
        "t [s]",
        "alpha [rad]",
        &col(&|r| r.alpha_rad),
        PATH_BLUE,
    )?;
    panel(&areas[3], "t [s]", "phi [1]", &col(&|r| r.phi), PATH_BLUE)?;
    panel(
        &areas[4],
        "t [s]",
        "W [lb]",
        &col(&|r| r.weight_lb),
        PATH_BLUE,
    )?;
    panel(
        &areas[5],
        "t [s]",
        "(T - D)/W [g]",
        &col(&|r| r.axial_acceleration_g),
        PATH_BLUE,
    )?;
    root.present()?;
    Ok(())
}

fn guess_plot(file: &Path, g: &InitialGuess, what: &str) -> PlotResult<()> {
    let root = SVGBackend::new(file, (1100, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(
        &format!("Full-dynamic initial guess from the {what} path (zooms given finite durations)"),
        ("sans-serif", 18),
    )?;
    let areas = root.split_evenly((2, 2));
    let zip = |v: &Vec<f64>| -> Vec<(f64, f64)> {
        g.time_s.iter().copied().zip(v.iter().copied()).collect()
    };
    panel(
        &areas[0],
        "t [s]",
        "h [ft]",
        &zip(&g.altitude_ft),
        PATH_BLUE,
    )?;
    panel(
        &areas[1],
        "t [s]",
        "V [ft/s]",
        &zip(&g.velocity_ft_per_s),
        PATH_BLUE,
    )?;
    panel(
        &areas[2],
        "t [s]",
        "gamma [rad]",
        &zip(&g.flight_path_angle_rad),
        PATH_BLUE,
    )?;
    panel(
        &areas[3],
        "t [s]",
        "alpha [rad]",
        &zip(&g.alpha_rad),
        PATH_BLUE,
    )?;
    root.present()?;
    Ok(())
}
