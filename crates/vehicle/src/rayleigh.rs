//! Rayleigh flow (constant-area, frictionless duct with heat addition) of a perfect gas.
//!
//! The tabulated functions (NACA 1135) and the closed-form solution used by the combustor: with
//! mass flux G, stream impulse I = p + G V (per unit area) and total enthalpy H0 conserved between
//! stations, the exit velocity solves (gamma + 1) V^2 - 2 gamma k V + 2 (gamma - 1) H0 = 0 with
//! k = I / G, so V = gamma k (1 +/- sqrt(1 - chi)) / (gamma + 1) where
//! chi = 2 (gamma^2 - 1) H0 / (gamma k)^2. chi equals the Rayleigh function T0/T0*(M) of the exit
//! Mach number; chi = 1 is thermal choking (M = 1). Fuel added with no axial momentum only
//! changes G, so the same formula covers mass addition.

use num_dual::DualNum;

/// T0/T0* = 2 (g+1) M^2 (1 + (g-1)/2 M^2) / (1 + g M^2)^2.
pub fn total_temperature_ratio<D: DualNum<Primitive = f64> + Copy>(mach: D, gamma: f64) -> D {
    let m2 = mach * mach;
    m2 * (2.0 * (gamma + 1.0)) * (m2 * (0.5 * (gamma - 1.0)) + 1.0) / (m2 * gamma + 1.0).powi(2)
}

/// p/p* = (1 + g) / (1 + g M^2).
pub fn pressure_ratio<D: DualNum<Primitive = f64> + Copy>(mach: D, gamma: f64) -> D {
    (mach * mach * gamma + 1.0).recip() * (1.0 + gamma)
}

/// T/T* = M^2 (1 + g)^2 / (1 + g M^2)^2.
pub fn temperature_ratio<D: DualNum<Primitive = f64> + Copy>(mach: D, gamma: f64) -> D {
    (mach * (1.0 + gamma) / (mach * mach * gamma + 1.0)).powi(2)
}

/// p0/p0* = (p/p*) [(2 + (g-1) M^2)/(g+1)]^(g/(g-1)).
pub fn total_pressure_ratio<D: DualNum<Primitive = f64> + Copy>(mach: D, gamma: f64) -> D {
    pressure_ratio(mach, gamma)
        * ((mach * mach * (gamma - 1.0) + 2.0) / (gamma + 1.0)).powf(gamma / (gamma - 1.0))
}

/// Choking parameter chi = 2 (g^2 - 1) H0 / (g k)^2 for impulse-to-mass-flux ratio `k` (ft/s)
/// and total enthalpy `h0` (ft^2/s^2); chi < 1 is required for a solution.
pub fn choking_parameter<D: DualNum<Primitive = f64> + Copy>(k: D, h0: D, gamma: f64) -> D {
    h0 * (2.0 * (gamma * gamma - 1.0)) / (k * gamma).powi(2)
}

/// Supersonic exit velocity (ft/s) of the constant-area heat-addition problem with
/// impulse-to-mass-flux ratio `k` and choking parameter `chi` (< 1).
pub fn supersonic_exit_velocity<D: DualNum<Primitive = f64> + Copy>(k: D, chi: D, gamma: f64) -> D {
    k * (gamma / (gamma + 1.0)) * ((-chi + 1.0).sqrt() + 1.0)
}
