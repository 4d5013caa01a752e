//! Time-scale analysis: the characteristic times t_i = dx_i / x_i-dot of Eq. (12) with the
//! state ranges of Table 1, the characteristic weights w_i = t_i W_f-dot of Eq. (13), the rows
//! of Table 2 (at the paper's angles of attack) and the minima of Table 3 (over the alpha
//! range) at the paper's 13 envelope points, and the check of the paper's conclusions.

use crate::equilibrium::{equilibrium_point, point_at_alpha};
use crate::error::EnergyStateError;
use crate::model::{flight_path_angle_rate, EnergyStateModel};
use crate::paper::{paper_data, PaperTimeRow};
use serde::Serialize;

/// State ranges dx_i of Table 1 (units in the names).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StateRanges {
    pub energy_ft: f64,
    pub altitude_ft: f64,
    pub flight_path_angle_rad: f64,
    pub weight_lb: f64,
}

impl StateRanges {
    /// Table 1 of the paper: E 5e5-1e7 ft, h 20,000-200,000 ft, gamma -1.57-1.57 rad,
    /// W 50,000-300,000 lb (read from the reference data).
    pub fn paper() -> Self {
        let r = paper_data().ranges;
        StateRanges {
            energy_ft: r[0].1 - r[0].0,
            altitude_ft: r[1].1 - r[1].0,
            flight_path_angle_rad: r[2].1 - r[2].0,
            weight_lb: r[3].1 - r[3].0,
        }
    }
}

/// Characteristic times (s) and weights (lb) at one (h, V, alpha, phi), Table 1 conventions:
/// E-dot = (V/W0)(Th_installed - D), h-dot = V (sin gamma = 1), gamma-dot from Eq. (6) with
/// cos gamma = 1 at W0, W-dot = -W_f-dot. Rates of either sign use |x-dot|.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CharacteristicTimes {
    pub alpha_rad: f64,
    pub phi: f64,
    pub energy_rate_ft_per_s: f64,
    pub flight_path_angle_rate_rad_per_s: f64,
    pub fuel_flow_lb_per_s: f64,
    pub t_energy_s: f64,
    pub t_altitude_s: f64,
    pub t_flight_path_angle_s: f64,
    pub t_weight_s: f64,
    /// w_i = t_i W_f-dot (Eq. 13) (lb).
    pub w_energy_lb: f64,
    pub w_altitude_lb: f64,
    pub w_flight_path_angle_lb: f64,
    pub w_weight_lb: f64,
}

impl CharacteristicTimes {
    /// min(t_E, t_W) / max(t_h, t_gamma): how much faster h and gamma are than E and W.
    pub fn separation_ratio(&self) -> f64 {
        self.t_energy_s.min(self.t_weight_s) / self.t_altitude_s.max(self.t_flight_path_angle_s)
    }
}

/// Characteristic times at altitude `h` (ft), speed `v` (ft/s), `alpha` (rad), `phi`, weight
/// `w0` (lb) with the state ranges `ranges`.
pub fn characteristic_times<M: EnergyStateModel>(
    model: &M,
    h: f64,
    v: f64,
    alpha: f64,
    phi: f64,
    w0: f64,
    ranges: &StateRanges,
) -> Result<CharacteristicTimes, EnergyStateError> {
    let p = point_at_alpha(model, h, v, alpha, phi, w0)?;
    let gamma_rate = flight_path_angle_rate(model, h, v, 0.0, w0, p.lift_available_lb);
    let wf = p.fuel_flow_lb_per_s;
    let t_e = ranges.energy_ft / p.energy_rate_ft_per_s.abs();
    let t_h = ranges.altitude_ft / v;
    let t_g = ranges.flight_path_angle_rad / gamma_rate.abs();
    let t_w = ranges.weight_lb / wf;
    Ok(CharacteristicTimes {
        alpha_rad: alpha,
        phi,
        energy_rate_ft_per_s: p.energy_rate_ft_per_s,
        flight_path_angle_rate_rad_per_s: gamma_rate,
        fuel_flow_lb_per_s: wf,
        t_energy_s: t_e,
        t_altitude_s: t_h,
        t_flight_path_angle_s: t_g,
        t_weight_s: t_w,
        w_energy_lb: t_e * wf,
        w_altitude_lb: t_h * wf,
        w_flight_path_angle_lb: t_g * wf,
        w_weight_lb: t_w * wf,
    })
}

/// A Table 2 row computed at the paper's angle of attack (clamped into the model's range).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TimeScaleRow {
    pub paper: PaperTimeRow,
    /// The paper's alpha was outside the model's alpha range and was clamped to it.
    pub alpha_clamped: bool,
    pub computed: Option<CharacteristicTimes>,
    /// Why `computed` is missing.
    pub error: Option<String>,
}

/// Minimum characteristic times over the alpha range (Table 3), and where they occur (rad).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MinimumTimes {
    pub t_energy_s: f64,
    pub alpha_energy_rad: f64,
    pub t_altitude_s: f64,
    pub t_flight_path_angle_s: f64,
    pub alpha_flight_path_angle_rad: f64,
    pub t_weight_s: f64,
    pub alpha_weight_rad: f64,
    /// Largest separation ratio min(t_E, t_W)/max(t_h, t_gamma) over alpha, and its alpha.
    pub best_separation_ratio: f64,
    pub alpha_best_separation_rad: f64,
}

/// Everything at one of the paper's envelope points.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TimeScalePoint {
    pub point: usize,
    pub altitude_ft: f64,
    pub velocity_ft_per_s: f64,
    /// Table 2 rows at the paper's alphas.
    pub rows: Vec<TimeScaleRow>,
    /// At the vertical-equilibrium alpha (W0, the table phi), if it exists.
    pub equilibrium: Option<CharacteristicTimes>,
    /// Minima over the alpha range (Table 3), if any alpha is valid.
    pub minima: Option<MinimumTimes>,
    /// The paper's Table 3 row.
    pub paper_minima: Option<PaperTimeRow>,
    /// The paper's best separation ratio over its Table 2 rows at this point.
    pub paper_best_separation_ratio: f64,
}

/// The paper's conclusions checked for this vehicle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TimeScaleConclusions {
    /// Smallest (over points) of the best separation ratio over alpha, this vehicle.
    pub min_best_separation_ratio: f64,
    /// The same from the paper's Table 2 rows.
    pub paper_min_best_separation_ratio: f64,
    /// Points where no alpha gives a separation of at least 10 (one order of magnitude).
    pub points_without_tenfold_separation: Vec<usize>,
    /// The same from the paper's Table 2 rows (best of its rows at each point).
    pub paper_points_without_tenfold_separation: Vec<usize>,
    /// Points where no alpha gives a separation of at least 3.
    pub points_without_threefold_separation: Vec<usize>,
    /// Points where the minimum t_W < minimum t_E (Table 3); the paper: only point 7.
    pub points_weight_faster_than_energy_minima: Vec<usize>,
    /// The same from the paper's Table 3.
    pub paper_points_weight_faster_than_energy_minima: Vec<usize>,
    /// Points where t_W < t_E at the vertical-equilibrium alpha.
    pub points_weight_faster_than_energy_at_equilibrium: Vec<usize>,
    /// Plain-text statements of which conclusions hold.
    pub statements: Vec<String>,
}

/// The whole time-scale analysis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TimeScaleAnalysis {
    pub ranges: StateRanges,
    pub weight_lb: f64,
    pub phi: f64,
    pub points: Vec<TimeScalePoint>,
    pub conclusions: TimeScaleConclusions,
}

/// Number of alpha samples over the model's range for the minima of Table 3.
const ALPHA_SAMPLES: usize = 141;

/// Runs the time-scale analysis at the paper's 13 points with weight `w0` (lb) and throttle
/// `phi`.
pub fn time_scale_analysis<M: EnergyStateModel>(
    model: &M,
    w0: f64,
    phi: f64,
) -> Result<TimeScaleAnalysis, EnergyStateError> {
    crate::error::require_finite("time_scale_phi", phi)?;
    let (plo, phi_hi) = model.phi_range();
    if !(plo..=phi_hi).contains(&phi) {
        return Err(EnergyStateError::input(
            "time_scale_phi",
            phi,
            format!("must be within the model's throttle range [{plo}, {phi_hi}]"),
        ));
    }
    let paper = paper_data();
    let ranges = StateRanges::paper();
    let (a_lo, a_hi) = model.alpha_range();
    let mut points = Vec::new();
    for k in 1..=13 {
        let prow: Vec<PaperTimeRow> = paper
            .table2
            .iter()
            .filter(|r| r.point == k)
            .copied()
            .collect();
        let Some(first) = prow.first() else { continue };
        let (h, v) = (first.altitude_ft, first.velocity_ft_per_s);
        let rows = prow
            .iter()
            .map(|r| {
                let alpha = r.alpha_rad.clamp(a_lo, a_hi);
                let c = characteristic_times(model, h, v, alpha, phi, w0, &ranges);
                TimeScaleRow {
                    paper: *r,
                    alpha_clamped: alpha != r.alpha_rad,
                    error: c.as_ref().err().map(|e| e.to_string()),
                    computed: c.ok(),
                }
            })
            .collect();
        let equilibrium = match equilibrium_point(model, h, v, phi, w0) {
            Ok(Ok(p)) => characteristic_times(model, h, v, p.alpha_rad, phi, w0, &ranges).ok(),
            _ => None,
        };
        let sweep: Vec<CharacteristicTimes> = (0..ALPHA_SAMPLES)
            .filter_map(|i| {
                let a = a_lo + (a_hi - a_lo) * i as f64 / (ALPHA_SAMPLES - 1) as f64;
                characteristic_times(model, h, v, a, phi, w0, &ranges).ok()
            })
            .collect();
        let minima = (!sweep.is_empty()).then(|| {
            let min_by = |f: &dyn Fn(&CharacteristicTimes) -> f64| {
                sweep.iter().fold((f64::INFINITY, f64::NAN), |acc, c| {
                    if f(c) < acc.0 {
                        (f(c), c.alpha_rad)
                    } else {
                        acc
                    }
                })
            };
            let e = min_by(&|c| c.t_energy_s);
            let g = min_by(&|c| c.t_flight_path_angle_s);
            let w = min_by(&|c| c.t_weight_s);
            let s = min_by(&|c| -c.separation_ratio());
            MinimumTimes {
                t_energy_s: e.0,
                alpha_energy_rad: e.1,
                t_altitude_s: ranges.altitude_ft / v,
                t_flight_path_angle_s: g.0,
                alpha_flight_path_angle_rad: g.1,
                t_weight_s: w.0,
                alpha_weight_rad: w.1,
                best_separation_ratio: -s.0,
                alpha_best_separation_rad: s.1,
            }
        });
        let paper_best_separation_ratio = prow
            .iter()
            .map(|r| r.t_energy_s.min(r.t_weight_s) / r.t_altitude_s.max(r.t_flight_path_angle_s))
            .fold(0.0, f64::max);
        points.push(TimeScalePoint {
            point: k,
            altitude_ft: h,
            velocity_ft_per_s: v,
            rows,
            equilibrium,
            minima,
            paper_minima: paper.table3.iter().find(|r| r.point == k).copied(),
            paper_best_separation_ratio,
        });
    }
    let conclusions = conclusions(&points);
    Ok(TimeScaleAnalysis {
        ranges,
        weight_lb: w0,
        phi,
        points,
        conclusions,
    })
}

fn conclusions(points: &[TimeScalePoint]) -> TimeScaleConclusions {
    let best = |p: &TimeScalePoint| p.minima.map_or(0.0, |m| m.best_separation_ratio);
    let min_best = points.iter().map(best).fold(f64::INFINITY, f64::min);
    let paper_min = points
        .iter()
        .map(|p| p.paper_best_separation_ratio)
        .fold(f64::INFINITY, f64::min);
    let below = |t: f64| {
        points
            .iter()
            .filter(|p| best(p) < t)
            .map(|p| p.point)
            .collect::<Vec<_>>()
    };
    let w_fast: Vec<usize> = points
        .iter()
        .filter(|p| p.minima.is_some_and(|m| m.t_weight_s < m.t_energy_s))
        .map(|p| p.point)
        .collect();
    let paper_w_fast: Vec<usize> = points
        .iter()
        .filter(|p| p.paper_minima.is_some_and(|m| m.t_weight_s < m.t_energy_s))
        .map(|p| p.point)
        .collect();
    let w_fast_eq: Vec<usize> = points
        .iter()
        .filter(|p| p.equilibrium.is_some_and(|c| c.t_weight_s < c.t_energy_s))
        .map(|p| p.point)
        .collect();
    let tenfold = below(10.0);
    let paper_tenfold: Vec<usize> = points
        .iter()
        .filter(|p| p.paper_best_separation_ratio < 10.0)
        .map(|p| p.point)
        .collect();
    let threefold = below(3.0);
    let mut statements = vec![
        format!(
            "separation min(t_E, t_W)/max(t_h, t_gamma), best over alpha, smallest over the 13 points: {min_best:.2} for this vehicle, {paper_min:.2} in the paper's Table 2 rows"
        ),
        if tenfold.is_empty() {
            "holds: at every point some alpha makes t_h and t_gamma at least 10x smaller than t_E and t_W".to_string()
        } else {
            format!("fails at points {tenfold:?}: no alpha gives a tenfold separation (the paper's own Table 2 rows fail it at points {paper_tenfold:?}, {paper_min:.1}x at their worst point)")
        },
        if threefold.is_empty() {
            "holds: at every point some alpha gives at least a threefold separation".to_string()
        } else {
            format!("fails at points {threefold:?}: no alpha gives even a threefold separation")
        },
    ];
    statements.push(if w_fast == vec![7] {
        "holds: minimum t_W > minimum t_E at every point except point 7 (as the paper's Table 3)"
            .to_string()
    } else {
        format!(
            "differs: minimum t_W < minimum t_E at points {w_fast:?} (the paper: {paper_w_fast:?})"
        )
    });
    statements.push(format!(
        "at the vertical-equilibrium alpha, t_W < t_E at points {w_fast_eq:?}"
    ));
    TimeScaleConclusions {
        min_best_separation_ratio: min_best,
        paper_min_best_separation_ratio: paper_min,
        points_without_tenfold_separation: tenfold,
        paper_points_without_tenfold_separation: paper_tenfold,
        points_without_threefold_separation: threefold,
        points_weight_faster_than_energy_minima: w_fast,
        paper_points_weight_faster_than_energy_minima: paper_w_fast,
        points_weight_faster_than_energy_at_equilibrium: w_fast_eq,
        statements,
    }
}
