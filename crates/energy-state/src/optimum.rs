//! The energy-state optimum at one energy level: over altitude (global scan, then golden-section
//! refinement) and, for minimum fuel, over the throttle.

use crate::equilibrium::{equilibrium_point, velocity_at, EquilibriumPoint};
use crate::model::EnergyStateModel;
use crate::search::{even_grid, golden_section_max};
use serde::{Deserialize, Serialize};

/// Which energy-state problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PathObjective {
    /// Maximize dE/dW_f at each E (Eq. 11), over altitude and throttle.
    MinimumFuel,
    /// Maximize E-dot at each E (Eq. 10), over altitude, throttle at its maximum.
    MinimumTime,
}

/// Search settings for the optimum over (h, phi) at a given energy height.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SearchOptions {
    /// Spacing of the global altitude scan (ft).
    pub altitude_step_ft: f64,
    /// Width of the final golden-section bracket in altitude (ft).
    pub altitude_tolerance_ft: f64,
    /// Throttle values scanned for the minimum-fuel throttle (clipped to the model's range;
    /// the maximum throttle is always added).
    pub phi_grid: Vec<f64>,
    /// Width of the final golden-section bracket in throttle.
    pub phi_tolerance: f64,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            altitude_step_ft: 5_000.0,
            altitude_tolerance_ft: 2.0,
            phi_grid: vec![0.1, 0.2, 0.35, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0],
            phi_tolerance: 1e-3,
        }
    }
}

impl SearchOptions {
    /// The throttle grid within the model's range, ascending, with phi_max included.
    pub fn throttle_grid<M: EnergyStateModel>(&self, model: &M) -> Vec<f64> {
        let (lo, hi) = model.phi_range();
        let mut g: Vec<f64> = self
            .phi_grid
            .iter()
            .copied()
            .filter(|&p| p > lo && p < hi)
            .collect();
        g.push(hi);
        g.sort_by(f64::total_cmp);
        g.dedup();
        g
    }
}

/// Objective value of a point (larger is better); `-inf` outside the envelope (E-dot <= 0
/// for minimum fuel).
pub fn objective_value(objective: PathObjective, p: &EquilibriumPoint) -> f64 {
    match objective {
        PathObjective::MinimumFuel => {
            if p.energy_rate_ft_per_s > 0.0 && p.energy_per_fuel_ft_per_lb.is_finite() {
                p.energy_per_fuel_ft_per_lb
            } else {
                f64::NEG_INFINITY
            }
        }
        PathObjective::MinimumTime => p.energy_rate_ft_per_s,
    }
}

fn value(objective: PathObjective, p: &Option<EquilibriumPoint>) -> f64 {
    p.as_ref()
        .map_or(f64::NEG_INFINITY, |p| objective_value(objective, p))
}

/// Equilibrium at (h, V, phi, W), `None` if none exists or the model rejects the condition.
fn level<M: EnergyStateModel>(
    model: &M,
    h: f64,
    v: f64,
    phi: f64,
    w: f64,
) -> Option<EquilibriumPoint> {
    equilibrium_point(model, h, v, phi, w).ok()?.ok()
}

/// Best throttle at (h ft, V ft/s, W lb) for `objective` (minimum time: phi_max; minimum fuel:
/// scan of the throttle grid, refined by golden section when `refine`).
pub fn best_at_altitude<M: EnergyStateModel>(
    model: &M,
    objective: PathObjective,
    h: f64,
    v: f64,
    w: f64,
    options: &SearchOptions,
    refine: bool,
) -> Option<EquilibriumPoint> {
    let (_, phi_max) = model.phi_range();
    match objective {
        PathObjective::MinimumTime => level(model, h, v, phi_max, w),
        PathObjective::MinimumFuel => {
            let grid = options.throttle_grid(model);
            let pts: Vec<Option<EquilibriumPoint>> =
                grid.iter().map(|&phi| level(model, h, v, phi, w)).collect();
            let best = argmax(pts.iter().map(|p| value(objective, p)))?;
            let mut best_pt = pts[best];
            if refine && grid.len() > 1 {
                let lo = grid[best.saturating_sub(1)];
                let hi = grid[(best + 1).min(grid.len() - 1)];
                let mut found: Option<EquilibriumPoint> = None;
                let mut f = |phi: f64| {
                    let p = level(model, h, v, phi, w);
                    let val = value(objective, &p);
                    if val > value(objective, &found) {
                        found = p;
                    }
                    val
                };
                golden_section_max(&mut f, lo, hi, options.phi_tolerance);
                if value(objective, &found) > value(objective, &best_pt) {
                    best_pt = found;
                }
            }
            best_pt
        }
    }
}

fn argmax(values: impl Iterator<Item = f64>) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, v) in values.enumerate() {
        if v.is_finite() && best.is_none_or(|(_, b)| v > b) {
            best = Some((i, v));
        }
    }
    best.map(|b| b.0)
}

/// The optimum at energy height `e` (ft) and weight `w` (lb) over altitude in
/// [`h_floor`, `h_ceiling`] (ft): a scan on `altitude_step_ft` spacing (throttle on its grid),
/// then golden-section refinement between the neighbours of the best scan point (throttle
/// refined too). `None` if no altitude has a feasible point.
pub fn best_at_energy<M: EnergyStateModel>(
    model: &M,
    objective: PathObjective,
    e: f64,
    w: f64,
    h_floor: f64,
    h_ceiling: f64,
    options: &SearchOptions,
) -> Option<EquilibriumPoint> {
    let top = h_ceiling.min(e - 1.0);
    if top < h_floor {
        return None;
    }
    let grid = even_grid(h_floor, top, options.altitude_step_ft);
    let at = |h: f64, refine: bool| {
        velocity_at(e, h).and_then(|v| best_at_altitude(model, objective, h, v, w, options, refine))
    };
    let scan: Vec<Option<EquilibriumPoint>> = grid.iter().map(|&h| at(h, false)).collect();
    let best = argmax(scan.iter().map(|p| value(objective, p)))?;
    let mut best_pt = at(grid[best], true);
    if grid.len() > 1 {
        let lo = grid[best.saturating_sub(1)];
        let hi = grid[(best + 1).min(grid.len() - 1)];
        let mut found: Option<EquilibriumPoint> = None;
        let mut f = |h: f64| {
            let p = at(h, true);
            let val = value(objective, &p);
            if val > value(objective, &found) {
                found = p;
            }
            val
        };
        golden_section_max(&mut f, lo, hi, options.altitude_tolerance_ft);
        if value(objective, &found) > value(objective, &best_pt) {
            best_pt = found;
        }
    }
    best_pt.filter(|p| value(objective, &Some(*p)).is_finite())
}
