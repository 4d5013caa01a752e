//! Prandtl-Meyer expansion (and isentropic compression) of a perfect gas, NACA 1135.

use crate::blend::smooth_min;
use crate::error::VehicleError;
use crate::implicit::{bracketed_root, lift_root};
use crate::isentropic::total_pressure_ratio;
use num_dual::DualNum;

/// Prandtl-Meyer function nu(M) (rad):
/// sqrt((g+1)/(g-1)) atan(sqrt((g-1)/(g+1) (M^2-1))) - atan(sqrt(M^2-1)).
pub fn prandtl_meyer_angle<D: DualNum<Primitive = f64> + Copy>(mach: D, gamma: f64) -> D {
    let k = ((gamma + 1.0) / (gamma - 1.0)).sqrt();
    let x = (mach * mach - 1.0).sqrt();
    (x / k).atan() * k - x.atan()
}

/// d nu / dM = sqrt(M^2 - 1) / (M (1 + (g-1)/2 M^2)).
fn d_prandtl_meyer<D: DualNum<Primitive = f64> + Copy>(mach: D, gamma: f64) -> D {
    (mach * mach - 1.0).sqrt() / (mach * (mach * mach * (0.5 * (gamma - 1.0)) + 1.0))
}

/// nu_max = (sqrt((g+1)/(g-1)) - 1) pi/2: expansion to vacuum.
pub fn max_prandtl_meyer_angle(gamma: f64) -> f64 {
    (((gamma + 1.0) / (gamma - 1.0)).sqrt() - 1.0) * std::f64::consts::FRAC_PI_2
}

/// Margin (rad) below nu_max to which nu is smoothly limited (about Mach 500 for gamma = 1.4),
/// so that a large expansion at high Mach number tends smoothly to near-vacuum instead of
/// having no solution.
pub const VACUUM_MARGIN: f64 = 0.01;

/// Isentropic turn of a supersonic stream by `deflection` (rad; negative = expansion, positive
/// = isentropic compression). Returns (downstream Mach, p2/p1).
pub fn prandtl_meyer_turn<D: DualNum<Primitive = f64> + Copy>(
    mach: D,
    deflection: D,
    gamma: f64,
) -> Result<(D, D), VehicleError> {
    let nu_cap = max_prandtl_meyer_angle(gamma) - VACUUM_MARGIN;
    let nu2 = smooth_min(
        prandtl_meyer_angle(mach, gamma) - deflection,
        D::from(nu_cap),
        0.5 * VACUUM_MARGIN,
    );
    let target = nu2.re();
    if target.is_nan() || target <= 0.0 {
        return Err(VehicleError::no_solution(
            "Prandtl-Meyer compression",
            format!(
                "turn {:.4} rad at Mach {:.3} would make the flow subsonic",
                deflection.re(),
                mach.re()
            ),
        ));
    }
    let r = |m: f64| {
        (
            prandtl_meyer_angle(m, gamma) - target,
            d_prandtl_meyer(m, gamma),
        )
    };
    let m0 = bracketed_root(r, 1.0 + 1e-12, 1e5).ok_or_else(|| {
        VehicleError::no_solution("Prandtl-Meyer turn", "no Mach number for this angle")
    })?;
    let m2 = lift_root(m0, |m: D| {
        (
            prandtl_meyer_angle(m, gamma) - nu2,
            d_prandtl_meyer(m, gamma),
        )
    });
    let p_ratio = total_pressure_ratio(mach, gamma) / total_pressure_ratio(m2, gamma);
    Ok((m2, p_ratio))
}
