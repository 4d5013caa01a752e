//! Isentropic flow of a perfect gas (NACA 1135 relations).

use crate::error::VehicleError;
use crate::implicit::{bracketed_root, lift_root};
use num_dual::DualNum;

/// T0/T = 1 + (gamma - 1)/2 M^2.
pub fn total_temperature_ratio<D: DualNum<Primitive = f64> + Copy>(mach: D, gamma: f64) -> D {
    mach * mach * (0.5 * (gamma - 1.0)) + 1.0
}

/// p0/p = (T0/T)^(gamma/(gamma - 1)).
pub fn total_pressure_ratio<D: DualNum<Primitive = f64> + Copy>(mach: D, gamma: f64) -> D {
    total_temperature_ratio(mach, gamma).powf(gamma / (gamma - 1.0))
}

/// ln(A/A*) = -ln M + (gamma + 1)/(2 (gamma - 1)) ln[(2/(gamma + 1)) (1 + (gamma - 1)/2 M^2)].
pub fn ln_area_ratio<D: DualNum<Primitive = f64> + Copy>(mach: D, gamma: f64) -> D {
    let e = (gamma + 1.0) / (2.0 * (gamma - 1.0));
    (total_temperature_ratio(mach, gamma) * (2.0 / (gamma + 1.0))).ln() * e - mach.ln()
}

/// d ln(A/A*) / dM = (M^2 - 1) / (M (1 + (gamma - 1)/2 M^2)).
fn d_ln_area_ratio<D: DualNum<Primitive = f64> + Copy>(mach: D, gamma: f64) -> D {
    (mach * mach - 1.0) / (mach * total_temperature_ratio(mach, gamma))
}

/// Supersonic Mach number with ln(A/A*) = `ln_ratio` (A/A* >= 1). Errors if A/A* < 1 (the
/// stream would choke: `what` names the station).
pub fn supersonic_mach_from_ln_area_ratio<D: DualNum<Primitive = f64> + Copy>(
    ln_ratio: D,
    gamma: f64,
    what: &str,
) -> Result<D, VehicleError> {
    let target = ln_ratio.re();
    if !target.is_finite() || target <= 1e-6 {
        return Err(VehicleError::no_solution(
            what,
            format!(
                "supersonic flow needs A/A* > 1, got A/A* = {:.6} (the duct chokes/unstarts)",
                target.exp()
            ),
        ));
    }
    let r = |m: f64| (ln_area_ratio(m, gamma) - target, d_ln_area_ratio(m, gamma));
    let m0 = bracketed_root(r, 1.0 + 1e-9, 1e4)
        .ok_or_else(|| VehicleError::no_solution(what, "area ratio beyond Mach 10,000"))?;
    Ok(lift_root(m0, |m: D| {
        (
            ln_area_ratio(m, gamma) - ln_ratio,
            d_ln_area_ratio(m, gamma),
        )
    }))
}
