//! Energy-state minimum-fuel and minimum-time paths: the optimal locus at each energy level,
//! the constant-energy zooms at the ends, and the integrals of Eqs. (10) and (11).

use crate::equilibrium::{equilibrium_point, EquilibriumPoint};
use crate::error::EnergyStateError;
use crate::mission::{EnergyStateOptions, Mission, WeightMode};
use crate::model::EnergyStateModel;
use crate::optimum::{best_at_energy, PathObjective};
use rayon::prelude::*;
use serde::Serialize;

/// One row of a path on the optimal locus (units in the names).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PathRow {
    pub energy_height_ft: f64,
    pub altitude_ft: f64,
    pub velocity_ft_per_s: f64,
    pub alpha_rad: f64,
    pub phi: f64,
    /// E-dot at the equilibrium weight (ft/s).
    pub energy_rate_ft_per_s: f64,
    /// dE/dW_f (ft/lb).
    pub energy_per_fuel_ft_per_lb: f64,
    pub fuel_flow_lb_per_s: f64,
    /// (Th_installed - D)/W at the equilibrium weight (g).
    pub axial_acceleration_g: f64,
    pub dynamic_pressure_psf: f64,
    /// Weight in Eq. (9) and Eq. (4) at this row (W0, or the current weight) (lb).
    pub equilibrium_weight_lb: f64,
    /// Vehicle weight W_initial - fuel burned so far (lb).
    pub weight_lb: f64,
    /// Cumulative time from the initial condition, Eq. (10) (s).
    pub time_s: f64,
    /// Cumulative fuel from the initial condition, Eq. (11) (lb).
    pub fuel_lb: f64,
}

impl PathRow {
    fn from_point(p: &EquilibriumPoint) -> Self {
        PathRow {
            energy_height_ft: p.energy_height_ft,
            altitude_ft: p.altitude_ft,
            velocity_ft_per_s: p.velocity_ft_per_s,
            alpha_rad: p.alpha_rad,
            phi: p.phi,
            energy_rate_ft_per_s: p.energy_rate_ft_per_s,
            energy_per_fuel_ft_per_lb: p.energy_per_fuel_ft_per_lb,
            fuel_flow_lb_per_s: p.fuel_flow_lb_per_s,
            axial_acceleration_g: p.axial_acceleration_g,
            dynamic_pressure_psf: p.dynamic_pressure_psf,
            equilibrium_weight_lb: p.weight_lb,
            weight_lb: f64::NAN,
            time_s: 0.0,
            fuel_lb: 0.0,
        }
    }
}

/// A constant-energy zoom (zero time and fuel in the energy-state approximation).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ZoomSegment {
    pub energy_height_ft: f64,
    pub from_altitude_ft: f64,
    pub from_velocity_ft_per_s: f64,
    pub to_altitude_ft: f64,
    pub to_velocity_ft_per_s: f64,
}

/// Whether the path reached the final energy.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum PathStatus {
    Complete,
    /// The optimal locus could not be continued; the rows so far are kept.
    Incomplete {
        reason: String,
    },
}

/// An energy-state path: initial zoom, optimal locus, final zoom, and its totals.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EnergyStatePath {
    pub objective: PathObjective,
    pub weight_mode: WeightMode,
    pub status: PathStatus,
    pub initial_zoom: ZoomSegment,
    /// Rows on the optimal locus at ascending energy (E0 ... Ef).
    pub rows: Vec<PathRow>,
    /// Zoom from the last row to the final condition (absent if incomplete).
    pub final_zoom: Option<ZoomSegment>,
    /// Fuel burned, Eq. (11) (lb).
    pub fuel_lb: f64,
    /// Flight time, Eq. (10) (s).
    pub time_s: f64,
    /// Initial weight minus fuel (lb).
    pub final_weight_lb: f64,
}

/// A change of the optimal altitude between neighbouring energy levels larger than this many
/// altitude scan steps is a branch switch of the locus (a constant-energy jump).
const JUMP_ALTITUDE_STEPS: f64 = 2.0;
/// Energy bracket (ft) to which a branch switch is located by bisection.
const JUMP_ENERGY_TOLERANCE_FT: f64 = 10.0;

fn is_jump(a: &EquilibriumPoint, b: &EquilibriumPoint, jump_ft: f64) -> bool {
    (b.altitude_ft - a.altitude_ft).abs() > jump_ft
}

/// Locates the energy of a branch switch between the optima `a` (lower energy) and `b` by
/// bisection: the optimum at the midpoint is assigned to the side whose altitude it is closer
/// to. Returns the optima just below and just above the switch (energies within
/// [`JUMP_ENERGY_TOLERANCE_FT`]).
fn split_jump(
    optimum: &dyn Fn(f64) -> Option<EquilibriumPoint>,
    a: &EquilibriumPoint,
    b: &EquilibriumPoint,
    jump_ft: f64,
) -> Option<(EquilibriumPoint, EquilibriumPoint)> {
    let (mut lo, mut hi) = (*a, *b);
    while hi.energy_height_ft - lo.energy_height_ft > JUMP_ENERGY_TOLERANCE_FT {
        let mid = 0.5 * (lo.energy_height_ft + hi.energy_height_ft);
        let m = optimum(mid)?;
        if (m.altitude_ft - lo.altitude_ft).abs() <= (m.altitude_ft - hi.altitude_ft).abs() {
            lo = m;
        } else {
            hi = m;
        }
    }
    (is_jump(&lo, &hi, jump_ft)
        && lo.energy_height_ft > a.energy_height_ft
        && hi.energy_height_ft < b.energy_height_ft)
        .then_some((lo, hi))
}

/// Energy levels E0 ... Ef, `n` equal intervals.
pub fn energy_levels(mission: &Mission, n: usize) -> Vec<f64> {
    let (e0, ef) = (mission.initial_energy_ft(), mission.final_energy_ft());
    (0..=n)
        .map(|i| {
            if i == n {
                ef
            } else {
                e0 + (ef - e0) * i as f64 / n as f64
            }
        })
        .collect()
}

fn rate_of(objective: PathObjective, p: &EquilibriumPoint) -> Option<(f64, f64)> {
    // (dt/dE, dW_f/dE); the path needs E-dot > 0.
    let _ = objective;
    (p.energy_rate_ft_per_s > 0.0).then(|| {
        (
            1.0 / p.energy_rate_ft_per_s,
            p.fuel_flow_lb_per_s / p.energy_rate_ft_per_s,
        )
    })
}

/// Computes the energy-state path for `objective` on `model` (docs/energy-state.md,
/// "Optimal paths"). Invalid mission or options are errors; a locus that cannot be continued
/// gives a path with [`PathStatus::Incomplete`] and the rows computed so far.
pub fn energy_state_path<M: EnergyStateModel>(
    model: &M,
    mission: &Mission,
    objective: PathObjective,
    options: &EnergyStateOptions,
) -> Result<EnergyStatePath, EnergyStateError> {
    mission.validate()?;
    options.validate()?;
    let levels = energy_levels(mission, options.energy_levels);
    let (floor, ceiling) = (mission.altitude_floor_ft, mission.altitude_ceiling_ft);
    let search = &options.search;
    let jump = JUMP_ALTITUDE_STEPS * search.altitude_step_ft;
    let optimum = |e: f64, w: f64| best_at_energy(model, objective, e, w, floor, ceiling, search);
    let w_init = mission.initial_weight_lb;
    let mut rows: Vec<PathRow> = Vec::with_capacity(levels.len());
    let mut status = PathStatus::Complete;
    let fail = |e: f64| {
        PathStatus::Incomplete {
        reason: format!(
            "no feasible equilibrium point with E-dot > 0 at E = {e:.0} ft between {floor} and {ceiling} ft"
        ),
    }
    };
    match options.weight_mode {
        WeightMode::Fixed => {
            let w0 = mission.energy_state_weight_lb;
            let pts: Vec<Option<EquilibriumPoint>> =
                levels.par_iter().map(|&e| optimum(e, w0)).collect();
            // Split the energy step at every branch switch of the locus.
            let mut seq: Vec<(f64, Option<EquilibriumPoint>)> = Vec::with_capacity(pts.len() + 4);
            for (e, p) in levels.iter().zip(pts) {
                if let (Some((_, Some(a))), Some(b)) = (seq.last(), p.as_ref()) {
                    if is_jump(a, b, jump) {
                        if let Some((lo, hi)) = split_jump(&|e| optimum(e, w0), a, b, jump) {
                            seq.push((lo.energy_height_ft, Some(lo)));
                            seq.push((hi.energy_height_ft, Some(hi)));
                        }
                    }
                }
                seq.push((*e, p));
            }
            let (mut t, mut fuel) = (0.0, 0.0);
            let mut prev: Option<(f64, (f64, f64))> = None;
            for (e, p) in seq.iter() {
                let Some((p, r)) = p.and_then(|p| rate_of(objective, &p).map(|r| (p, r))) else {
                    status = fail(*e);
                    break;
                };
                if let Some((e_prev, r_prev)) = prev {
                    let de = e - e_prev;
                    t += 0.5 * de * (r.0 + r_prev.0);
                    fuel += 0.5 * de * (r.1 + r_prev.1);
                }
                let mut row = PathRow::from_point(&p);
                row.time_s = t;
                row.fuel_lb = fuel;
                row.weight_lb = w_init - fuel;
                rows.push(row);
                prev = Some((*e, r));
            }
        }
        WeightMode::Updated => {
            // Heun: predict the weight at the next level with the current rate, optimize
            // there, correct the weight with the mean rate, re-evaluate at the corrected weight.
            let (mut t, mut fuel) = (0.0, 0.0);
            let mut current: Option<(EquilibriumPoint, (f64, f64))> = None;
            let mut queue: std::collections::VecDeque<f64> = levels.iter().copied().collect();
            while let Some(e) = queue.pop_front() {
                if let Some((p_prev, r_prev)) = current {
                    // A branch switch before e: insert the energies on both sides of it.
                    let e_prev = p_prev.energy_height_ft;
                    let w_at = |x: f64| p_prev.weight_lb - (x - e_prev) * r_prev.1;
                    if let Some(b) = optimum(e, w_at(e)) {
                        if is_jump(&p_prev, &b, jump) && e - e_prev > JUMP_ENERGY_TOLERANCE_FT {
                            if let Some((lo, hi)) =
                                split_jump(&|x| optimum(x, w_at(x)), &p_prev, &b, jump)
                            {
                                queue.push_front(e);
                                queue.push_front(hi.energy_height_ft);
                                queue.push_front(lo.energy_height_ft);
                                continue;
                            }
                        }
                    }
                }
                let next = if let Some((p_prev, r_prev)) = current {
                    let de = e - p_prev.energy_height_ft;
                    let w_pred = p_prev.weight_lb - de * r_prev.1;
                    let pred =
                        optimum(e, w_pred).and_then(|p| rate_of(objective, &p).map(|r| (p, r)));
                    pred.map(|(p, r)| {
                        let w_corr = p_prev.weight_lb - 0.5 * de * (r.1 + r_prev.1);
                        let corrected = equilibrium_point(
                            model,
                            p.altitude_ft,
                            p.velocity_ft_per_s,
                            p.phi,
                            w_corr,
                        )
                        .ok()
                        .and_then(|q| q.ok())
                        .and_then(|q| rate_of(objective, &q).map(|rq| (q, rq)));
                        let (q, rq) = corrected.unwrap_or((p, r));
                        t += 0.5 * de * (rq.0 + r_prev.0);
                        fuel += 0.5 * de * (rq.1 + r_prev.1);
                        (q, rq)
                    })
                } else {
                    optimum(e, w_init).and_then(|p| rate_of(objective, &p).map(|r| (p, r)))
                };
                let Some((p, r)) = next else {
                    status = fail(e);
                    break;
                };
                let mut row = PathRow::from_point(&p);
                row.time_s = t;
                row.fuel_lb = fuel;
                row.weight_lb = w_init - fuel;
                rows.push(row);
                current = Some((p, r));
            }
        }
    }
    let e0 = levels[0];
    let first = rows.first();
    let initial_zoom = ZoomSegment {
        energy_height_ft: e0,
        from_altitude_ft: mission.initial_altitude_ft,
        from_velocity_ft_per_s: mission.initial_velocity_ft_per_s,
        to_altitude_ft: first.map_or(mission.initial_altitude_ft, |r| r.altitude_ft),
        to_velocity_ft_per_s: first
            .map_or(mission.initial_velocity_ft_per_s, |r| r.velocity_ft_per_s),
    };
    let final_zoom = match (&status, rows.last()) {
        (PathStatus::Complete, Some(last)) => Some(ZoomSegment {
            energy_height_ft: last.energy_height_ft,
            from_altitude_ft: last.altitude_ft,
            from_velocity_ft_per_s: last.velocity_ft_per_s,
            to_altitude_ft: mission.final_altitude_ft,
            to_velocity_ft_per_s: mission.final_velocity_ft_per_s,
        }),
        _ => None,
    };
    let (time_s, fuel_lb) = rows.last().map_or((0.0, 0.0), |r| (r.time_s, r.fuel_lb));
    Ok(EnergyStatePath {
        objective,
        weight_mode: options.weight_mode,
        status,
        initial_zoom,
        rows,
        final_zoom,
        fuel_lb,
        time_s,
        final_weight_lb: w_init - fuel_lb,
    })
}
