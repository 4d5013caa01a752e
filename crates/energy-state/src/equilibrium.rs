//! Vertical equilibrium, Eq. (9): the angle of attack at which the available lift equals the
//! required lift, and the energy-state quantities at that angle (E-dot, W_f-dot, dE/dW_f).

use crate::error::{require_finite, EnergyStateError};
use crate::model::{required_lift, EnergyStateModel};
use ascent_vehicle::constants::G0;
use num_dual::Dual64;
use serde::Serialize;

/// Outcome of the angle-of-attack search for a required lift.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum AlphaSolution {
    /// The root (rad).
    Root(f64),
    /// Available lift exceeds the required lift even at alpha_min (too much dynamic pressure
    /// for the alpha range).
    LiftExceedsRequiredAtAlphaMin,
    /// Available lift is below the required lift even at alpha_max (too little dynamic
    /// pressure).
    LiftBelowRequiredAtAlphaMax,
}

/// Number of sub-intervals scanned for a sign change before Newton's method (the first
/// increasing crossing from alpha_min is taken).
const ALPHA_SCAN_INTERVALS: usize = 3;

/// Solves L_avail(alpha) = `required` (lb) for alpha in the model's range at (h ft, V ft/s,
/// phi): scan of the residual for the lowest bracket with a sign change, then Newton's method
/// with the exact derivative (Dual64), safeguarded by bisection, to |d alpha| <= 1e-14 rad.
pub fn solve_alpha_for_lift<M: EnergyStateModel>(
    model: &M,
    h: f64,
    v: f64,
    phi: f64,
    required: f64,
) -> Result<AlphaSolution, EnergyStateError> {
    let (a_lo, a_hi) = model.alpha_range();
    let eval = |a: f64| -> Result<(f64, f64), EnergyStateError> {
        let f = model.forces(
            Dual64::from(h),
            Dual64::from(v),
            Dual64::new(a, 1.0),
            Dual64::from(phi),
        )?;
        Ok((f.lift_available.re - required, f.lift_available.eps))
    };
    let n = ALPHA_SCAN_INTERVALS;
    let mut prev = (a_lo, eval(a_lo)?);
    if prev.1 .0 > 0.0 {
        return Ok(AlphaSolution::LiftExceedsRequiredAtAlphaMin);
    }
    if prev.1 .0 == 0.0 {
        return Ok(AlphaSolution::Root(a_lo));
    }
    let mut bracket = None;
    for i in 1..=n {
        let a = a_lo + (a_hi - a_lo) * i as f64 / n as f64;
        let r = eval(a)?;
        if r.0 >= 0.0 {
            bracket = Some((prev, (a, r)));
            break;
        }
        prev = (a, r);
    }
    let Some(((mut lo, (flo, dlo)), (mut hi, (fhi, dhi)))) = bracket else {
        return Ok(AlphaSolution::LiftBelowRequiredAtAlphaMax);
    };
    if fhi == 0.0 {
        return Ok(AlphaSolution::Root(hi));
    }
    // Start from the better end's Newton step (falls back to the secant).
    let mut x = if flo.abs() < fhi.abs() {
        lo - flo / dlo
    } else {
        hi - fhi / dhi
    };
    if !(x > lo && x < hi) {
        x = lo - flo * (hi - lo) / (fhi - flo);
    }
    for _ in 0..100 {
        let (f, df) = eval(x)?;
        if f == 0.0 {
            return Ok(AlphaSolution::Root(x));
        }
        if f < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - f / df;
        let next = if newton.is_finite() && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        let step = (next - x).abs();
        x = next;
        if step <= 1e-14 || hi - lo <= 1e-14 {
            break;
        }
    }
    Ok(AlphaSolution::Root(x))
}

/// Energy-state quantities at a vertical-equilibrium condition (units in the names).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EquilibriumPoint {
    pub altitude_ft: f64,
    pub velocity_ft_per_s: f64,
    /// E = h + V^2/(2 g0) (ft).
    pub energy_height_ft: f64,
    /// Angle of attack solving Eq. (9) (rad).
    pub alpha_rad: f64,
    /// Throttle (fuel equivalence ratio).
    pub phi: f64,
    /// Weight used in Eq. (9) and Eq. (4) (lb).
    pub weight_lb: f64,
    pub lift_available_lb: f64,
    pub thrust_installed_lb: f64,
    pub drag_lb: f64,
    pub fuel_flow_lb_per_s: f64,
    /// E-dot = (Th_installed - D) V / W (ft/s), Eq. (4).
    pub energy_rate_ft_per_s: f64,
    /// dE/dW_f = E-dot / W_f-dot (ft/lb), Eq. (11)'s integrand inverse; at zero fuel flow
    /// +/- infinity by the sign of E-dot.
    pub energy_per_fuel_ft_per_lb: f64,
    /// (Th_installed - D)/W (g).
    pub axial_acceleration_g: f64,
    pub dynamic_pressure_psf: f64,
    /// Eq. (9) residual L_avail - required lift (lb) at the computed alpha.
    pub equilibrium_residual_lb: f64,
}

/// Checks (h, V, phi, W) are finite and W > 0.
fn check_inputs(h: f64, v: f64, phi: f64, weight: f64) -> Result<(), EnergyStateError> {
    require_finite("h", h)?;
    require_finite("V", v)?;
    require_finite("phi", phi)?;
    require_finite("W", weight)?;
    if weight <= 0.0 {
        return Err(EnergyStateError::input(
            "W",
            weight,
            "weight must be positive (lb)",
        ));
    }
    if v <= 0.0 {
        return Err(EnergyStateError::input(
            "V",
            v,
            "speed must be positive (ft/s)",
        ));
    }
    Ok(())
}

/// Evaluates the energy-state quantities at (h, V, alpha, phi, W) (no equilibrium imposed).
pub fn point_at_alpha<M: EnergyStateModel>(
    model: &M,
    h: f64,
    v: f64,
    alpha: f64,
    phi: f64,
    weight: f64,
) -> Result<EquilibriumPoint, EnergyStateError> {
    check_inputs(h, v, phi, weight)?;
    let f = model.forces(h, v, alpha, phi)?;
    let excess = f.thrust_installed - f.drag;
    let e_dot = excess * v / weight;
    let per_fuel = if f.fuel_flow > 0.0 {
        e_dot / f.fuel_flow
    } else if e_dot >= 0.0 {
        f64::INFINITY
    } else {
        f64::NEG_INFINITY
    };
    Ok(EquilibriumPoint {
        altitude_ft: h,
        velocity_ft_per_s: v,
        energy_height_ft: ascent_vehicle::energy_height(h, v),
        alpha_rad: alpha,
        phi,
        weight_lb: weight,
        lift_available_lb: f.lift_available,
        thrust_installed_lb: f.thrust_installed,
        drag_lb: f.drag,
        fuel_flow_lb_per_s: f.fuel_flow,
        energy_rate_ft_per_s: e_dot,
        energy_per_fuel_ft_per_lb: per_fuel,
        axial_acceleration_g: excess / weight,
        dynamic_pressure_psf: f.dynamic_pressure,
        equilibrium_residual_lb: f.lift_available - required_lift(model, h, v, 0.0, 0.0, weight),
    })
}

/// Vertical equilibrium (Eq. 9, gamma = 0, gamma-dot = 0) at (h ft, V ft/s, phi, W lb):
/// `Ok(Err(reason))` when no alpha in the range gives equilibrium.
pub fn equilibrium_point<M: EnergyStateModel>(
    model: &M,
    h: f64,
    v: f64,
    phi: f64,
    weight: f64,
) -> Result<Result<EquilibriumPoint, AlphaSolution>, EnergyStateError> {
    check_inputs(h, v, phi, weight)?;
    let required = required_lift(model, h, v, 0.0, 0.0, weight);
    match solve_alpha_for_lift(model, h, v, phi, required)? {
        AlphaSolution::Root(alpha) => Ok(Ok(point_at_alpha(model, h, v, alpha, phi, weight)?)),
        other => Ok(Err(other)),
    }
}

/// Velocity V = sqrt(2 g0 (E - h)) (ft/s) at energy height `e` (ft) and altitude `h` (ft), or
/// `None` if h >= E.
pub fn velocity_at(e: f64, h: f64) -> Option<f64> {
    (e > h).then(|| (2.0 * G0 * (e - h)).sqrt())
}
