//! Point-mass equations of motion in a vertical plane over a spherical, non-rotating Earth,
//! Eqs. (4)-(9) of the paper.
//!
//! Which g enters where (docs/vehicle-model.md, "Equations of motion"):
//! - W is weight at standard gravity, W = m g0 (so fuel flow in lb/s is g0 times the mass flow).
//! - Energy height E = h + V^2 / (2 g0) (Eq. 8 with g = g0) and E-dot = (Th_inst - D) V / W
//!   (Eq. 4) hold exactly together, which fixes V-dot = g0 (Th_inst - D)/W - g0 sin(gamma).
//! - The flight-path equation (Eq. 6) uses the inverse-square g = mu / R^2 and R = R_E + h:
//!   gamma-dot = (g0 L_avail / W - g cos(gamma)) / V + (V / R) cos(gamma).
//! - Vertical equilibrium (Eq. 9) is gamma-dot = 0 at gamma = 0:
//!   L_avail = (W / g0) (g - V^2 / R).

use crate::constants::G0;
use crate::error::{require_finite, VehicleError};
use crate::forces::{aero_propulsive_forces, Forces};
use crate::gravity::{gravity, radius};
use crate::parameters::VehicleParameters;
use num_dual::DualNum;

/// Time derivatives of the state (h, V, gamma, W) and of the energy height E.
#[derive(Clone, Copy, Debug)]
pub struct StateRates<D> {
    /// h-dot = V sin(gamma) (ft/s), Eq. (5).
    pub altitude_rate: D,
    /// V-dot (ft/s^2).
    pub velocity_rate: D,
    /// gamma-dot (rad/s), Eq. (6).
    pub flight_path_angle_rate: D,
    /// W-dot = -W_f-dot (lb/s), Eq. (7).
    pub weight_rate: D,
    /// E-dot = (Th_installed - D) V / W (ft/s), Eq. (4); equals d/dt of [`energy_height`].
    pub energy_rate: D,
}

/// Energy height E = h + V^2 / (2 g0) (ft), Eq. (8), for altitude `h` (ft) and speed `v` (ft/s).
pub fn energy_height<D: DualNum<Primitive = f64> + Copy>(h: D, v: D) -> D {
    h + v * v / (2.0 * G0)
}

/// Speed V = sqrt(2 g0 (E - h)) (ft/s) at energy height `e` (ft) and altitude `h` (ft).
pub fn velocity_from_energy_height<D: DualNum<Primitive = f64> + Copy>(
    e: D,
    h: D,
) -> Result<D, VehicleError> {
    require_finite("E", e.re())?;
    require_finite("h", h.re())?;
    if e.re() <= h.re() {
        return Err(VehicleError::input(
            "E",
            e.re(),
            format!("energy height must exceed the altitude h = {} ft", h.re()),
        ));
    }
    Ok(((e - h) * (2.0 * G0)).sqrt())
}

/// Rates from forces already computed at (h, V, alpha, phi): `gamma` (rad), `weight` (lb).
pub fn rates_from_forces<D: DualNum<Primitive = f64> + Copy>(
    h: D,
    v: D,
    gamma: D,
    weight: D,
    f: &Forces<D>,
) -> StateRates<D> {
    let (sg, cg) = gamma.sin_cos();
    let excess = f.thrust_installed - f.drag;
    StateRates {
        altitude_rate: v * sg,
        velocity_rate: excess * G0 / weight - sg * G0,
        flight_path_angle_rate: (f.lift_available * G0 / weight - gravity(h) * cg) / v
            + v * cg / radius(h),
        weight_rate: -f.fuel_flow,
        energy_rate: excess * v / weight,
    }
}

fn check_state(gamma: f64, weight: f64) -> Result<(), VehicleError> {
    require_finite("gamma", gamma)?;
    require_finite("W", weight)?;
    if gamma.abs() >= std::f64::consts::FRAC_PI_2 {
        return Err(VehicleError::input(
            "gamma",
            gamma,
            "flight-path angle must be within (-pi/2, pi/2) rad",
        ));
    }
    if weight <= 0.0 {
        return Err(VehicleError::input(
            "W",
            weight,
            "weight must be positive (lb)",
        ));
    }
    Ok(())
}

/// State rates of Eqs. (4)-(7) for state `[h (ft), V (ft/s), gamma (rad), W (lb)]` and control
/// `[alpha (rad), phi]`; also returns the forces.
pub fn state_rates<D: DualNum<Primitive = f64> + Copy>(
    p: &VehicleParameters,
    state: [D; 4],
    control: [D; 2],
) -> Result<(StateRates<D>, Forces<D>), VehicleError> {
    let [h, v, gamma, weight] = state;
    let [alpha, phi] = control;
    check_state(gamma.re(), weight.re())?;
    let f = aero_propulsive_forces(p, h, v, alpha, phi)?;
    Ok((rates_from_forces(h, v, gamma, weight, &f), f))
}

/// Residual of vertical equilibrium, Eq. (9) (lb): L_avail - (W/g0)(g - V^2/R), zero exactly
/// when gamma-dot = 0 at gamma = 0. Positive: the vehicle would pull up.
pub fn vertical_equilibrium_residual<D: DualNum<Primitive = f64> + Copy>(
    p: &VehicleParameters,
    h: D,
    v: D,
    alpha: D,
    phi: D,
    weight: D,
) -> Result<D, VehicleError> {
    check_state(0.0, weight.re())?;
    let f = aero_propulsive_forces(p, h, v, alpha, phi)?;
    Ok(equilibrium_residual_from_forces(h, v, weight, &f))
}

/// Eq. (9) residual from already computed forces (lb).
pub fn equilibrium_residual_from_forces<D: DualNum<Primitive = f64> + Copy>(
    h: D,
    v: D,
    weight: D,
    f: &Forces<D>,
) -> D {
    f.lift_available - weight / G0 * (gravity(h) - v * v / radius(h))
}
