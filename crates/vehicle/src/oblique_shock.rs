//! Oblique shock of a perfect gas (NACA 1135, weak solution), generic over the scalar.
//!
//! The shock angle beta solves the theta-beta-M relation
//! tan(delta) = 2 cot(beta) (M^2 sin^2 beta - 1) / (M^2 (gamma + cos 2 beta) + 2)
//! on the weak branch (beta between a little below the Mach angle and the angle of maximum
//! deflection); it is equivalent to the middle root of the NACA 1135 cubic in sin^2(beta). The
//! relation is analytic through delta = 0 (beta = Mach angle), which the shock-expansion blend
//! uses (a small negative delta gives the analytic continuation, beta below the Mach angle).

use crate::error::VehicleError;
use crate::implicit::{bracketed_root, lift_root};
use num_dual::DualNum;

/// State behind an oblique shock, as ratios to the upstream state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObliqueShock<D> {
    /// Shock angle beta (rad) from the upstream flow direction.
    pub shock_angle: D,
    /// p2/p1.
    pub pressure_ratio: D,
    /// rho2/rho1.
    pub density_ratio: D,
    /// T2/T1.
    pub temperature_ratio: D,
    /// Downstream Mach number M2.
    pub mach: D,
}

/// (tan delta(beta), d tan delta / d beta) of the theta-beta-M relation.
fn tan_deflection<D: DualNum<Primitive = f64> + Copy>(mach: D, beta: D, gamma: f64) -> (D, D) {
    let m2 = mach * mach;
    let (s, c) = beta.sin_cos();
    let num = (m2 * s * c - c / s) * 2.0;
    let dnum = (m2 * (c * c - s * s) + (s * s).recip()) * 2.0;
    let den = m2 * ((c * c - s * s) + gamma) + 2.0;
    let dden = m2 * s * c * -4.0;
    (num / den, (dnum * den - num * dden) / (den * den))
}

/// Shock angle of maximum deflection (rad) at Mach `mach`.
pub fn max_deflection_shock_angle(mach: f64, gamma: f64) -> f64 {
    let m2 = mach * mach;
    let root =
        ((gamma + 1.0) * (1.0 + 0.5 * (gamma - 1.0) * m2 + (gamma + 1.0) * m2 * m2 / 16.0)).sqrt();
    let s2 = ((gamma + 1.0) * m2 / 4.0 - 1.0 + root) / (gamma * m2);
    s2.sqrt().asin()
}

/// Maximum deflection (rad) for an attached oblique shock at Mach `mach`.
pub fn max_deflection(mach: f64, gamma: f64) -> f64 {
    tan_deflection(mach, max_deflection_shock_angle(mach, gamma), gamma)
        .0
        .atan()
}

/// Weak oblique shock at upstream Mach `mach` (> 1) turning the flow by `deflection` (rad,
/// positive = compression; values down to about -0.05 rad give the analytic continuation used by
/// the shock-expansion blend).
pub fn oblique_shock<D: DualNum<Primitive = f64> + Copy>(
    mach: D,
    deflection: D,
    gamma: f64,
) -> Result<ObliqueShock<D>, VehicleError> {
    let m = mach.re();
    let delta = deflection.re();
    if m.is_nan() || m <= 1.0 {
        return Err(VehicleError::no_solution(
            "oblique shock",
            format!("upstream Mach {m} must exceed 1"),
        ));
    }
    let beta_max = max_deflection_shock_angle(m, gamma);
    let delta_max = max_deflection(m, gamma);
    if delta >= delta_max {
        return Err(VehicleError::no_solution(
            "oblique shock",
            format!(
                "deflection {delta:.4} rad exceeds the maximum {delta_max:.4} rad at Mach {m:.3} (detached shock)"
            ),
        ));
    }
    let mu = (1.0 / m).asin();
    let tan_target = delta.tan();
    let r = |b: f64| {
        let (t, dt) = tan_deflection(m, b, gamma);
        (t - tan_target, dt)
    };
    let beta0 = bracketed_root(r, 0.5 * mu, beta_max).ok_or_else(|| {
        VehicleError::no_solution(
            "oblique shock",
            format!("no weak solution at Mach {m}, deflection {delta}"),
        )
    })?;
    let tan_d = deflection.tan();
    let beta = lift_root(beta0, |b: D| {
        let (t, dt) = tan_deflection(mach, b, gamma);
        (t - tan_d, dt)
    });
    let mn1_sq = (mach * beta.sin()).powi(2);
    let pressure_ratio = (mn1_sq * (2.0 * gamma) - (gamma - 1.0)) / (gamma + 1.0);
    let density_ratio = mn1_sq * (gamma + 1.0) / (mn1_sq * (gamma - 1.0) + 2.0);
    let temperature_ratio = pressure_ratio / density_ratio;
    let mn2_sq = (mn1_sq * (0.5 * (gamma - 1.0)) + 1.0) / (mn1_sq * gamma - 0.5 * (gamma - 1.0));
    let mach2 = mn2_sq.sqrt() / (beta - deflection).sin();
    Ok(ObliqueShock {
        shock_angle: beta,
        pressure_ratio,
        density_ratio,
        temperature_ratio,
        mach: mach2,
    })
}
