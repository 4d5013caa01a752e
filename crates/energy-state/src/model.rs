//! The quantities the energy-state method needs from a vehicle at (h, V, alpha, phi), behind one
//! small trait so the same method runs on the scramjet vehicle of `ascent-vehicle` and on the
//! analytic test vehicle ([`crate::AnalyticVehicle`]).

use crate::error::EnergyStateError;
use ascent_vehicle::constants::G0;
use ascent_vehicle::VehicleParameters;
use num_dual::DualNum;

/// Forces at one condition (lb), generic over the scalar so the angle-of-attack root-find gets
/// exact derivatives.
#[derive(Clone, Copy, Debug)]
pub struct PointForces<D> {
    /// Total force normal to the velocity, L_avail of Eq. (2) (lb, up positive).
    pub lift_available: D,
    /// Installed thrust along the velocity, Th_installed of Eq. (3) (lb).
    pub thrust_installed: D,
    /// Aerodynamic drag D (lb).
    pub drag: D,
    /// Fuel weight flow W_f-dot (lb/s).
    pub fuel_flow: D,
    /// Dynamic pressure q (psf), for reports.
    pub dynamic_pressure: D,
}

/// What the energy-state method needs from a vehicle. Weight W is weight at standard gravity,
/// W = m g0; energy height is E = h + V^2/(2 g0) (Eq. 8) for every model.
pub trait EnergyStateModel: Sync {
    /// Angle-of-attack range (rad) over which equilibrium is sought and time constants swept.
    fn alpha_range(&self) -> (f64, f64);
    /// Throttle (fuel equivalence ratio) range (dimensionless).
    fn phi_range(&self) -> (f64, f64);
    /// Forces at altitude `h` (ft), speed `v` (ft/s), angle of attack `alpha` (rad), throttle
    /// `phi`; an error if the condition is outside the model's validity.
    fn forces<D: DualNum<Primitive = f64> + Copy>(
        &self,
        h: D,
        v: D,
        alpha: D,
        phi: D,
    ) -> Result<PointForces<D>, EnergyStateError>;
    /// Gravitational acceleration g(h) (ft/s^2) in the flight-path equation (6).
    fn gravity(&self, h: f64) -> f64;
    /// Distance from the Earth's centre R(h) (ft) for the centrifugal term V/R of Eq. (6);
    /// `f64::INFINITY` for a flat Earth.
    fn radius(&self, h: f64) -> f64;
}

impl EnergyStateModel for VehicleParameters {
    fn alpha_range(&self) -> (f64, f64) {
        (self.alpha_min_rad, self.alpha_max_rad)
    }
    fn phi_range(&self) -> (f64, f64) {
        (0.0, self.max_equivalence_ratio)
    }
    fn forces<D: DualNum<Primitive = f64> + Copy>(
        &self,
        h: D,
        v: D,
        alpha: D,
        phi: D,
    ) -> Result<PointForces<D>, EnergyStateError> {
        let f = ascent_vehicle::aero_propulsive_forces(self, h, v, alpha, phi)?;
        Ok(PointForces {
            lift_available: f.lift_available,
            thrust_installed: f.thrust_installed,
            drag: f.drag,
            fuel_flow: f.fuel_flow,
            dynamic_pressure: f.dynamic_pressure,
        })
    }
    fn gravity(&self, h: f64) -> f64 {
        ascent_vehicle::gravity(h)
    }
    fn radius(&self, h: f64) -> f64 {
        ascent_vehicle::gravity::radius(h)
    }
}

/// Lift (lb) that makes gamma-dot of Eq. (6) equal `gamma_rate` (rad/s) at flight-path angle
/// `gamma` (rad), weight `weight` (lb): (W/g0)(V gamma-dot + g cos(gamma) - V^2 cos(gamma)/R).
/// With gamma = gamma-dot = 0 this is the right side of Eq. (9), W g/g0 - m V^2/R.
pub fn required_lift<M: EnergyStateModel>(
    model: &M,
    h: f64,
    v: f64,
    gamma: f64,
    gamma_rate: f64,
    weight: f64,
) -> f64 {
    let cg = gamma.cos();
    weight / G0 * (v * gamma_rate + model.gravity(h) * cg - v * v * cg / model.radius(h))
}

/// gamma-dot of Eq. (6) (rad/s) for available lift `lift_available` (lb).
pub fn flight_path_angle_rate<M: EnergyStateModel>(
    model: &M,
    h: f64,
    v: f64,
    gamma: f64,
    weight: f64,
    lift_available: f64,
) -> f64 {
    let cg = gamma.cos();
    (lift_available * G0 / weight - model.gravity(h) * cg) / v + v * cg / model.radius(h)
}
