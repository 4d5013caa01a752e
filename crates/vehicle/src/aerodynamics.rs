//! External aerodynamics: surface pressure by shock-expansion theory and turbulent skin
//! friction by the reference-temperature method.

use crate::atmosphere::{viscosity, AIR_GAMMA};
use crate::blend::smoothstep7;
use crate::error::VehicleError;
use crate::oblique_shock::oblique_shock;
use crate::prandtl_meyer::prandtl_meyer_turn;
use num_dual::DualNum;

/// Surface-to-freestream pressure ratio p/p_inf on a flat panel turning a supersonic stream of
/// Mach `mach` by `deflection` (rad, positive = into the flow, compression).
///
/// Oblique shock for deflection >= `blend`, Prandtl-Meyer expansion for deflection <= -`blend`,
/// and in between the two analytic branches (shock continued to small negative deflection,
/// isentropic compression to small positive) mixed by a C3 smoothstep. The branches agree to
/// second order in the deflection at zero, so the blend changes p by O(blend^3).
pub fn surface_pressure_ratio<D: DualNum<Primitive = f64> + Copy>(
    mach: D,
    deflection: D,
    blend: f64,
) -> Result<D, VehicleError> {
    let d = deflection.re();
    if d >= blend {
        return Ok(oblique_shock(mach, deflection, AIR_GAMMA)?.pressure_ratio);
    }
    if d <= -blend {
        return Ok(prandtl_meyer_turn(mach, deflection, AIR_GAMMA)?.1);
    }
    let shock = oblique_shock(mach, deflection, AIR_GAMMA)?.pressure_ratio;
    let isentropic = prandtl_meyer_turn(mach, deflection, AIR_GAMMA)?.1;
    let s = smoothstep7((deflection + blend) / (2.0 * blend));
    Ok(isentropic + (shock - isentropic) * s)
}

/// Reynolds number (based on reference conditions) where transition starts, and ends one decade
/// higher: C_f is laminar below 10^6, turbulent above 10^7, blended in log10(Re*) between.
pub const TRANSITION_LOG10_REYNOLDS: f64 = 6.0;

/// Mean skin-friction coefficient over a plate of length `length` (ft) at Eckert's reference
/// temperature T*/T = 1 + 0.032 M^2 + 0.58 (T_w/T - 1) (rho* = rho T/T*, mu* by Sutherland's
/// law): laminar Blasius 1.328 Re*^(-1/2), turbulent Prandtl 0.074 Re*^(-1/5), blended by a C3
/// smoothstep in log10(Re*) from 10^6 to 10^7.
pub fn skin_friction_coefficient<D: DualNum<Primitive = f64> + Copy>(
    density: D,
    temperature: D,
    velocity: D,
    mach: D,
    wall_temperature: f64,
    length: f64,
) -> D {
    let t_star =
        temperature * ((mach * mach * 0.032) + 1.0) + (-temperature + wall_temperature) * 0.58;
    let rho_star = density * temperature / t_star;
    let reynolds = rho_star * velocity * length / viscosity(t_star);
    let laminar = reynolds.powf(-0.5) * 1.328;
    let turbulent = reynolds.powf(-0.2) * 0.074;
    let s = smoothstep7(reynolds.log10() - TRANSITION_LOG10_REYNOLDS);
    laminar + (turbulent - laminar) * s
}
