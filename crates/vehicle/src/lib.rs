//! Generic air-breathing hypersonic vehicle of Schmidt & Hermann (JGCD 1998): the physics
//! behind Eqs. (1)-(9) of the paper, in the Chavez-Schmidt class of analytical
//! aero-propulsive models. Everything is generic over the scalar
//! (`D: num_dual::DualNum<Primitive = f64> + Copy`), so one implementation gives values and
//! exact derivatives, and smooth in (h, V, alpha, phi) over the validity range.
//!
//! - [`us76`]: US Standard Atmosphere 1976 (T, p, rho, a), [`gravity`]: mu / R^2.
//! - [`aero_propulsive_forces`]: L, D, Th, X/Z_turn, X/Z_plume, T_x, T_z, L_avail,
//!   Th_installed, W_f-dot, Isp, coefficients and engine diagnostics ([`Forces`]).
//! - [`state_rates`]: Eqs. (4)-(7); [`energy_height`]: Eq. (8);
//!   [`vertical_equilibrium_residual`]: Eq. (9); [`equilibrium_angle_of_attack`] solves it.
//! - [`condition_report`]: every quantity at a condition, serializable to JSON.
//! - [`VehicleParameters`]: geometry and engine constants, from JSON with defaults.
//!
//! Units: ft, lb, s, rad, R, slug. Model equations and sources: docs/vehicle-model.md.

pub mod aerodynamics;
pub mod atmosphere;
mod blend;
pub mod constants;
mod equations_of_motion;
mod equilibrium;
mod error;
mod forces;
pub mod gravity;
mod implicit;
pub mod isentropic;
pub mod oblique_shock;
mod parameters;
pub mod prandtl_meyer;
mod propulsion;
pub mod rayleigh;
mod report;

pub use atmosphere::{us76, Atmosphere};
pub use equations_of_motion::{
    energy_height, equilibrium_residual_from_forces, rates_from_forces, state_rates,
    velocity_from_energy_height, vertical_equilibrium_residual, StateRates,
};
pub use equilibrium::equilibrium_angle_of_attack;
pub use error::VehicleError;
pub use forces::{aero_propulsive_forces, check_condition, EngineDiagnostics, Forces};
pub use gravity::gravity;
pub use parameters::{DerivedGeometry, VehicleParameters};
pub use report::{condition_report, condition_report_json, ConditionReport};
