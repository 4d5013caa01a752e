//! The flight envelope in the (V, h) plane (the paper's Fig. 5) and the fields that its contour
//! plots use: energy height, the best E-dot and the best dE/dW_f in vertical equilibrium.

use crate::equilibrium::{equilibrium_point, AlphaSolution, EquilibriumPoint};
use crate::error::EnergyStateError;
use crate::mission::{EnergyStateOptions, Mission};
use crate::model::EnergyStateModel;
use crate::optimum::{best_at_altitude, PathObjective};
use crate::search::even_grid;
use rayon::prelude::*;
use serde::Serialize;

/// Why a grid cell has (or has no) equilibrium.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum CellStatus {
    /// Equilibrium exists for at least one throttle on the grid.
    Equilibrium,
    /// No alpha in the range gives equilibrium for any throttle (the reason at phi_max).
    NoEquilibrium(AlphaSolution),
    /// The vehicle model rejects the condition (message).
    OutsideModel(String),
}

/// One grid cell (units in the names; `None` where there is no equilibrium).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EnvelopeCell {
    pub altitude_ft: f64,
    pub velocity_ft_per_s: f64,
    pub energy_height_ft: f64,
    pub status: CellStatus,
    /// Largest E-dot over the throttle grid (ft/s) and where.
    pub max_energy_rate_ft_per_s: Option<f64>,
    pub phi_at_max_energy_rate: Option<f64>,
    pub alpha_at_max_energy_rate_rad: Option<f64>,
    /// Largest dE/dW_f over the throttle (refined) with E-dot > 0 (ft/lb) and where.
    pub max_energy_per_fuel_ft_per_lb: Option<f64>,
    pub phi_at_max_energy_per_fuel: Option<f64>,
    pub alpha_at_max_energy_per_fuel_rad: Option<f64>,
    /// Inside the envelope: equilibrium exists and the best E-dot is >= 0.
    pub in_envelope: bool,
}

/// The envelope grid, `cells[i][j]` at altitude `altitudes_ft[i]`, speed `velocities_ft_per_s[j]`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EnvelopeGrid {
    pub weight_lb: f64,
    pub velocities_ft_per_s: Vec<f64>,
    pub altitudes_ft: Vec<f64>,
    pub cells: Vec<Vec<EnvelopeCell>>,
}

impl EnvelopeGrid {
    /// A field over the grid, `[altitude][velocity]`.
    pub fn field(&self, f: impl Fn(&EnvelopeCell) -> Option<f64>) -> Vec<Vec<Option<f64>>> {
        self.cells
            .iter()
            .map(|row| row.iter().map(&f).collect())
            .collect()
    }
}

fn cell<M: EnergyStateModel>(
    model: &M,
    h: f64,
    v: f64,
    w: f64,
    options: &EnergyStateOptions,
) -> EnvelopeCell {
    let grid = options.search.throttle_grid(model);
    let mut best_rate: Option<EquilibriumPoint> = None;
    let mut last_reason = None;
    let mut last_error = None;
    for &phi in &grid {
        match equilibrium_point(model, h, v, phi, w) {
            Ok(Ok(p)) => {
                if best_rate.is_none_or(|b| p.energy_rate_ft_per_s > b.energy_rate_ft_per_s) {
                    best_rate = Some(p);
                }
            }
            Ok(Err(reason)) => last_reason = Some(reason),
            Err(e) => last_error = Some(e.to_string()),
        }
    }
    let status = match (best_rate, last_reason, last_error) {
        (Some(_), _, _) => CellStatus::Equilibrium,
        (None, Some(r), _) => CellStatus::NoEquilibrium(r),
        (None, None, Some(e)) => CellStatus::OutsideModel(e),
        (None, None, None) => CellStatus::OutsideModel("empty throttle grid".into()),
    };
    let fuel = best_rate
        .and_then(|_| {
            best_at_altitude(
                model,
                PathObjective::MinimumFuel,
                h,
                v,
                w,
                &options.search,
                true,
            )
        })
        .filter(|p| p.energy_rate_ft_per_s > 0.0);
    EnvelopeCell {
        altitude_ft: h,
        velocity_ft_per_s: v,
        energy_height_ft: ascent_vehicle::energy_height(h, v),
        status,
        max_energy_rate_ft_per_s: best_rate.map(|p| p.energy_rate_ft_per_s),
        phi_at_max_energy_rate: best_rate.map(|p| p.phi),
        alpha_at_max_energy_rate_rad: best_rate.map(|p| p.alpha_rad),
        max_energy_per_fuel_ft_per_lb: fuel.map(|p| p.energy_per_fuel_ft_per_lb),
        phi_at_max_energy_per_fuel: fuel.map(|p| p.phi),
        alpha_at_max_energy_per_fuel_rad: fuel.map(|p| p.alpha_rad),
        in_envelope: best_rate.is_some_and(|p| p.energy_rate_ft_per_s >= 0.0),
    }
}

/// Computes the envelope grid between the mission's altitude floor and ceiling and over the
/// options' velocity range, at the weight W0 of the mission.
pub fn flight_envelope<M: EnergyStateModel>(
    model: &M,
    mission: &Mission,
    options: &EnergyStateOptions,
) -> Result<EnvelopeGrid, EnergyStateError> {
    mission.validate()?;
    options.validate()?;
    let o = &options.envelope;
    let velocities = even_grid(
        o.velocity_min_ft_per_s,
        o.velocity_max_ft_per_s,
        o.velocity_step_ft_per_s,
    );
    let altitudes = even_grid(
        mission.altitude_floor_ft,
        mission.altitude_ceiling_ft,
        o.altitude_step_ft,
    );
    let w = mission.energy_state_weight_lb;
    let cells = altitudes
        .par_iter()
        .map(|&h| {
            velocities
                .iter()
                .map(|&v| cell(model, h, v, w, options))
                .collect()
        })
        .collect();
    Ok(EnvelopeGrid {
        weight_lb: w,
        velocities_ft_per_s: velocities,
        altitudes_ft: altitudes,
        cells,
    })
}

/// Line segments of the contour `field = level` by marching squares on the grid
/// (x = velocities, y = altitudes, `field[i][j]` at (x[j], y[i])); cells with a missing corner
/// are skipped. Each segment is ((x0, y0), (x1, y1)).
pub fn contour_segments(
    x: &[f64],
    y: &[f64],
    field: &[Vec<Option<f64>>],
    level: f64,
) -> Vec<((f64, f64), (f64, f64))> {
    let mut out = Vec::new();
    for i in 0..y.len().saturating_sub(1) {
        for j in 0..x.len().saturating_sub(1) {
            let corners = [
                (x[j], y[i], field[i][j]),
                (x[j + 1], y[i], field[i][j + 1]),
                (x[j + 1], y[i + 1], field[i + 1][j + 1]),
                (x[j], y[i + 1], field[i + 1][j]),
            ];
            if corners.iter().any(|c| c.2.is_none_or(|v| !v.is_finite())) {
                continue;
            }
            let mut crossings = Vec::with_capacity(4);
            for k in 0..4 {
                let (xa, ya, va) = corners[k];
                let (xb, yb, vb) = corners[(k + 1) % 4];
                let (va, vb) = (va.unwrap() - level, vb.unwrap() - level);
                if (va < 0.0) != (vb < 0.0) {
                    let t = va / (va - vb);
                    crossings.push((xa + t * (xb - xa), ya + t * (yb - ya)));
                }
            }
            match crossings.len() {
                2 => out.push((crossings[0], crossings[1])),
                4 => {
                    out.push((crossings[0], crossings[1]));
                    out.push((crossings[2], crossings[3]));
                }
                _ => {}
            }
        }
    }
    out
}
