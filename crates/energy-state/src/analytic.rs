//! A simple analytic vehicle with a hand-derivable energy-state optimum: exponential
//! atmosphere, flat Earth (g = g0, no centrifugal term), linear lift curve, parabolic drag
//! polar, thrust along the velocity proportional to the throttle, constant specific impulse.
//! Equations and the derivation of its optimum: docs/energy-state.md, "Analytic test vehicle".

use crate::error::EnergyStateError;
use crate::model::{EnergyStateModel, PointForces};
use ascent_vehicle::constants::G0;
use num_dual::DualNum;
use serde::{Deserialize, Serialize};

/// Parameters of the analytic vehicle (units in the names).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AnalyticVehicle {
    /// Sea-level density rho0 (slug/ft^3) of rho = rho0 exp(-h/H).
    pub sea_level_density_slug_per_ft3: f64,
    /// Density scale height H (ft).
    pub scale_height_ft: f64,
    /// Reference area S (ft^2).
    pub reference_area_ft2: f64,
    /// Lift-curve slope C_L = cl_alpha alpha (1/rad).
    pub lift_curve_slope_per_rad: f64,
    /// Zero-lift drag coefficient C_D0 of C_D = C_D0 + K C_L^2.
    pub zero_lift_drag_coefficient: f64,
    /// Induced-drag factor K.
    pub induced_drag_factor: f64,
    /// Thrust at full throttle T_max (lb), constant, along the velocity.
    pub max_thrust_lb: f64,
    /// Specific impulse Isp (s), constant: W_f-dot = phi T_max / Isp.
    pub specific_impulse_s: f64,
    /// Angle-of-attack range (rad).
    pub alpha_min_rad: f64,
    /// Angle-of-attack range (rad).
    pub alpha_max_rad: f64,
}

impl Default for AnalyticVehicle {
    fn default() -> Self {
        AnalyticVehicle {
            sea_level_density_slug_per_ft3: 2.376892e-3,
            scale_height_ft: 23_800.0,
            reference_area_ft2: 6_300.0,
            lift_curve_slope_per_rad: 1.0,
            zero_lift_drag_coefficient: 0.005,
            induced_drag_factor: 0.5,
            max_thrust_lb: 60_000.0,
            specific_impulse_s: 1_500.0,
            alpha_min_rad: -0.2,
            alpha_max_rad: 0.6,
        }
    }
}

impl AnalyticVehicle {
    /// Density rho(h) = rho0 exp(-h/H) (slug/ft^3).
    pub fn density(&self, h: f64) -> f64 {
        self.sea_level_density_slug_per_ft3 * (-h / self.scale_height_ft).exp()
    }
}

impl EnergyStateModel for AnalyticVehicle {
    fn alpha_range(&self) -> (f64, f64) {
        (self.alpha_min_rad, self.alpha_max_rad)
    }
    fn phi_range(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn forces<D: DualNum<Primitive = f64> + Copy>(
        &self,
        h: D,
        v: D,
        alpha: D,
        phi: D,
    ) -> Result<PointForces<D>, EnergyStateError> {
        for (name, x) in [
            ("h", h.re()),
            ("V", v.re()),
            ("alpha", alpha.re()),
            ("phi", phi.re()),
        ] {
            crate::error::require_finite(name, x)?;
        }
        if v.re() <= 0.0 {
            return Err(EnergyStateError::input(
                "V",
                v.re(),
                "speed must be positive (ft/s)",
            ));
        }
        if !(0.0..=1.0).contains(&phi.re()) {
            return Err(EnergyStateError::input(
                "phi",
                phi.re(),
                "throttle must be in [0, 1]",
            ));
        }
        let rho = (-h / self.scale_height_ft).exp() * self.sea_level_density_slug_per_ft3;
        let q = rho * v * v * 0.5;
        let qs = q * self.reference_area_ft2;
        let cl = alpha * self.lift_curve_slope_per_rad;
        let cd = cl * cl * self.induced_drag_factor + self.zero_lift_drag_coefficient;
        let thrust = phi * self.max_thrust_lb;
        Ok(PointForces {
            lift_available: qs * cl,
            thrust_installed: thrust,
            drag: qs * cd,
            fuel_flow: thrust / self.specific_impulse_s,
            dynamic_pressure: q,
        })
    }
    fn gravity(&self, _h: f64) -> f64 {
        G0
    }
    fn radius(&self, _h: f64) -> f64 {
        f64::INFINITY
    }
}
