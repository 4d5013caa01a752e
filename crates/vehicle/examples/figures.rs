//! Writes the vehicle figures (SVG) to validation/figures/:
//! - fig2-propulsive-coefficients.svg: C_Tx, C_Tz vs alpha at V = 10,000 ft/s, 100,000 and
//!   60,000 ft (phi = 1) — the analog of the paper's Fig. 2;
//! - fig3-specific-impulse.svg: Isp vs alpha at V = 10,000 ft/s, 60,000 and 100,000 ft (Fig. 3);
//! - fig4-state-rates.svg: E-dot, h-dot, gamma-dot, W-dot vs alpha at 60,000 ft, 10,000 ft/s with
//!   the paper's Table 1 conventions (W0 = 150,000 lb, sin gamma = 1 for h-dot, cos gamma = 1
//!   for gamma-dot, phi = 1) — Fig. 4;
//! - fig5-flight-envelope.svg: the E-dot >= 0 envelope in vertical equilibrium at W0 = 150,000 lb
//!   (best throttle) with the paper's 13 envelope points — Fig. 5.
//!
//! Run: `cargo run --release -p ascent-vehicle --example figures [-- parameters.json]`.
//! Text uses plotters' built-in naive font metrics (no system font files).

use ascent_vehicle::constants::G0;
use ascent_vehicle::{
    aero_propulsive_forces, condition_report, equilibrium_angle_of_attack, gravity,
    VehicleParameters,
};
use plotters::prelude::*;
use std::path::PathBuf;

type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;

const COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

fn alphas(p: &VehicleParameters) -> Vec<f64> {
    let n = 70;
    (0..=n)
        .map(|i| p.alpha_min_rad + (p.alpha_max_rad - p.alpha_min_rad) * i as f64 / n as f64)
        .collect()
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let pad = 0.05 * (hi - lo).max(1e-12);
    (lo - pad, hi + pad)
}

/// Draws named series on one chart area.
fn line_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (x0, x1) = range(series.iter().flat_map(|s| s.1.iter().map(|p| p.0)));
    let (y0, y1) = range(series.iter().flat_map(|s| s.1.iter().map(|p| p.1)));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()?;
    for (i, (name, pts)) in series.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))?
            .label(name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

fn fig2(p: &VehicleParameters, dir: &std::path::Path) -> Result<()> {
    let path = dir.join("fig2-propulsive-coefficients.svg");
    let root = SVGBackend::new(&path, (800, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut series = Vec::new();
    for h in [100_000.0, 60_000.0] {
        let f: Vec<_> = alphas(p)
            .into_iter()
            .map(|a| (a, aero_propulsive_forces(p, h, 10_000.0, a, 1.0)))
            .collect();
        let ok = |g: fn(&ascent_vehicle::Forces<f64>) -> f64| -> Vec<(f64, f64)> {
            f.iter()
                .filter_map(|(a, r)| r.as_ref().ok().map(|r| (*a, g(r))))
                .collect()
        };
        series.push((format!("C_Tx, {} ft", h as i64), ok(|r| r.c_tx)));
        series.push((format!("C_Tz, {} ft", h as i64), ok(|r| r.c_tz)));
    }
    line_chart(
        &root,
        "Propulsive force coefficients, V = 10,000 ft/s, phi = 1",
        "alpha (rad)",
        "coefficient (on q S)",
        &series,
    )?;
    root.present()?;
    Ok(())
}

fn fig3(p: &VehicleParameters, dir: &std::path::Path) -> Result<()> {
    let path = dir.join("fig3-specific-impulse.svg");
    let root = SVGBackend::new(&path, (800, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let series: Vec<_> = [60_000.0, 100_000.0]
        .iter()
        .map(|&h| {
            let pts = alphas(p)
                .into_iter()
                .filter_map(|a| {
                    aero_propulsive_forces(p, h, 10_000.0, a, 1.0)
                        .ok()
                        .and_then(|f| f.isp)
                        .map(|i| (a, i))
                })
                .collect();
            (format!("{} ft", h as i64), pts)
        })
        .collect();
    line_chart(
        &root,
        "Specific impulse, V = 10,000 ft/s, phi = 1",
        "alpha (rad)",
        "Isp (s)",
        &series,
    )?;
    root.present()?;
    Ok(())
}

fn fig4(p: &VehicleParameters, dir: &std::path::Path) -> Result<()> {
    let path = dir.join("fig4-state-rates.svg");
    let root = SVGBackend::new(&path, (1000, 760)).into_drawing_area();
    root.fill(&WHITE)?;
    let (h, v, w0) = (60_000.0, 10_000.0, 150_000.0);
    let g = gravity(h);
    let r = ascent_vehicle::gravity::radius(h);
    let mut e_dot = Vec::new();
    let mut h_dot = Vec::new();
    let mut gamma_dot = Vec::new();
    let mut w_dot = Vec::new();
    for a in alphas(p) {
        if let Ok(f) = aero_propulsive_forces(p, h, v, a, 1.0) {
            e_dot.push((a, (f.thrust_installed - f.drag) * v / w0));
            h_dot.push((a, v));
            gamma_dot.push((a, (f.lift_available * G0 / w0 - g) / v + v / r));
            w_dot.push((a, -f.fuel_flow));
        }
    }
    let areas = root.split_evenly((2, 2));
    line_chart(
        &areas[0],
        "E-dot (W0 = 150,000 lb)",
        "alpha (rad)",
        "ft/s",
        &[("E-dot".into(), e_dot)],
    )?;
    line_chart(
        &areas[1],
        "h-dot (sin gamma = 1)",
        "alpha (rad)",
        "ft/s",
        &[("h-dot".into(), h_dot)],
    )?;
    line_chart(
        &areas[2],
        "gamma-dot (cos gamma = 1)",
        "alpha (rad)",
        "rad/s",
        &[("gamma-dot".into(), gamma_dot)],
    )?;
    line_chart(
        &areas[3],
        "W-dot (phi = 1)",
        "alpha (rad)",
        "lb/s",
        &[("W-dot".into(), w_dot)],
    )?;
    root.present()?;
    Ok(())
}

fn best_energy_rate(p: &VehicleParameters, h: f64, v: f64) -> Option<f64> {
    [0.25, 0.5, 0.75, 1.0, 1.5, 2.0]
        .iter()
        .filter_map(|&phi| {
            let a = equilibrium_angle_of_attack(p, h, v, phi, 150_000.0).ok()??;
            condition_report(p, h, v, a, phi, 0.0, Some(150_000.0))
                .ok()
                .map(|r| r.energy_rate_ft_per_s)
        })
        .reduce(f64::max)
}

fn fig5(p: &VehicleParameters, dir: &std::path::Path) -> Result<()> {
    let path = dir.join("fig5-flight-envelope.svg");
    let root = SVGBackend::new(&path, (800, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    // Upper boundary: for each V the highest altitude (500 ft resolution) with E-dot >= 0.
    let mut boundary = Vec::new();
    let mut v = 5_000.0;
    while v <= 27_000.0 {
        let mut top = None;
        let mut h = 20_000.0;
        while h <= 220_000.0 {
            if best_energy_rate(p, h, v).is_some_and(|e| e >= 0.0) {
                top = Some(h);
            } else if top.is_some() {
                break;
            }
            h += 2_500.0;
        }
        if let Some(h) = top {
            let mut lo = h;
            let mut hi = h + 2_500.0;
            while hi - lo > 500.0 {
                let mid = 0.5 * (lo + hi);
                if best_energy_rate(p, mid, v).is_some_and(|e| e >= 0.0) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            boundary.push((v, lo));
        }
        v += 500.0;
    }
    let points = [
        (5e3, 20e3),
        (5e3, 60e3),
        (5e3, 100e3),
        (10e3, 20e3),
        (10e3, 60e3),
        (10e3, 100e3),
        (15e3, 20e3),
        (15e3, 60e3),
        (15e3, 100e3),
        (15e3, 140e3),
        (20e3, 100e3),
        (20e3, 140e3),
        (25e3, 160e3),
    ];
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Flight envelope: E-dot >= 0 in vertical equilibrium, W0 = 150,000 lb",
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(4_000.0..27_000.0, 0.0..220_000.0)?;
    chart
        .configure_mesh()
        .x_desc("V (ft/s)")
        .y_desc("h (ft)")
        .draw()?;
    chart
        .draw_series(LineSeries::new(
            boundary.iter().copied(),
            COLORS[0].stroke_width(2),
        ))?
        .label("upper boundary (E-dot = 0, best phi)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], COLORS[0].stroke_width(2)));
    chart
        .draw_series(
            points
                .iter()
                .map(|&(v, h)| Circle::new((v, h), 5, COLORS[1].filled())),
        )?
        .label("the paper's 13 envelope points")
        .legend(|(x, y)| Circle::new((x + 10, y), 5, COLORS[1].filled()));
    chart
        .draw_series(std::iter::once(TriangleMarker::new(
            (25_000.0, 200_000.0),
            7,
            COLORS[2].filled(),
        )))?
        .label("orbit condition (200,000 ft, 25,000 ft/s)")
        .legend(|(x, y)| TriangleMarker::new((x + 10, y), 7, COLORS[2].filled()));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

fn main() -> Result<()> {
    let p = match std::env::args().nth(1) {
        Some(file) => VehicleParameters::from_json_file(file)?,
        None => VehicleParameters::default(),
    };
    let dir: PathBuf = [
        env!("CARGO_MANIFEST_DIR"),
        "..",
        "..",
        "validation",
        "figures",
    ]
    .iter()
    .collect();
    std::fs::create_dir_all(&dir)?;
    fig2(&p, &dir)?;
    fig3(&p, &dir)?;
    fig4(&p, &dir)?;
    fig5(&p, &dir)?;
    println!("figures written to {}", dir.display());
    Ok(())
}
