//! A JSON-serializable report of every force, coefficient, engine quantity and state rate at
//! one condition (what `ascent vehicle --h --v --alpha --phi [--weight]` prints).

use crate::atmosphere::us76;
use crate::equations_of_motion::{energy_height, equilibrium_residual_from_forces, state_rates};
use crate::error::{require_finite, VehicleError};
use crate::gravity::gravity;
use crate::parameters::VehicleParameters;
use serde::Serialize;

/// Report at a condition; all values f64 in the units of the field names.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConditionReport {
    pub altitude_ft: f64,
    pub velocity_ft_per_s: f64,
    pub alpha_rad: f64,
    pub phi: f64,
    pub weight_lb: f64,
    /// Flight-path angle used for the state rates (rad).
    pub flight_path_angle_rad: f64,
    pub mach: f64,
    pub dynamic_pressure_psf: f64,
    pub temperature_r: f64,
    pub pressure_psf: f64,
    pub density_slug_per_ft3: f64,
    pub gravity_ft_per_s2: f64,
    pub energy_height_ft: f64,
    pub lift_lb: f64,
    pub drag_lb: f64,
    pub thrust_lb: f64,
    pub x_turn_lb: f64,
    pub z_turn_lb: f64,
    pub x_plume_lb: f64,
    pub z_plume_lb: f64,
    pub t_x_lb: f64,
    pub t_z_lb: f64,
    pub lift_available_lb: f64,
    pub thrust_installed_lb: f64,
    pub fuel_flow_lb_per_s: f64,
    /// Isp (s); null when phi = 0.
    pub isp_s: Option<f64>,
    pub c_l: f64,
    pub c_d: f64,
    pub c_tx: f64,
    pub c_tz: f64,
    /// (Th_installed - D) / W (g).
    pub axial_acceleration_g: f64,
    /// Eq. (9) residual L_avail - (W/g0)(g - V^2/R) (lb).
    pub vertical_equilibrium_residual_lb: f64,
    pub altitude_rate_ft_per_s: f64,
    pub velocity_rate_ft_per_s2: f64,
    pub flight_path_angle_rate_rad_per_s: f64,
    pub weight_rate_lb_per_s: f64,
    pub energy_rate_ft_per_s: f64,
    /// dE/dW_f = E-dot / W_f-dot (ft/lb); null when phi = 0.
    pub energy_per_fuel_ft_per_lb: Option<f64>,
    pub capture_height_ft: f64,
    /// Fraction of the geometric capture kept by the inlet's pressure limit (dimensionless).
    pub captured_fraction: f64,
    pub air_mass_flow_slug_per_s: f64,
    pub inlet_mach: f64,
    pub combustor_entry_mach: f64,
    pub combustor_entry_pressure_psf: f64,
    pub combustor_entry_temperature_r: f64,
    pub combustor_exit_mach: f64,
    pub combustor_exit_temperature_r: f64,
    pub combustion_efficiency: f64,
    pub burned_fraction: f64,
    pub choking_parameter: f64,
    pub choking_margin: f64,
    pub nozzle_exit_mach: f64,
    pub nozzle_exit_pressure_psf: f64,
}

/// Evaluates the model at altitude `h` (ft), speed `v` (ft/s), angle of attack `alpha` (rad),
/// throttle `phi`, flight-path angle `gamma` (rad) and weight `weight` (lb; the parameters'
/// gross weight if `None`).
pub fn condition_report(
    p: &VehicleParameters,
    h: f64,
    v: f64,
    alpha: f64,
    phi: f64,
    gamma: f64,
    weight: Option<f64>,
) -> Result<ConditionReport, VehicleError> {
    let weight = weight.unwrap_or(p.gross_weight_lb);
    require_finite("W", weight)?;
    if weight <= 0.0 {
        return Err(VehicleError::input(
            "W",
            weight,
            "weight must be positive (lb)",
        ));
    }
    let (rates, f) = state_rates(p, [h, v, gamma, weight], [alpha, phi])?;
    let atm = us76(h)?;
    let e = &f.engine;
    Ok(ConditionReport {
        altitude_ft: h,
        velocity_ft_per_s: v,
        alpha_rad: alpha,
        phi,
        weight_lb: weight,
        flight_path_angle_rad: gamma,
        mach: f.mach,
        dynamic_pressure_psf: f.dynamic_pressure,
        temperature_r: atm.temperature,
        pressure_psf: atm.pressure,
        density_slug_per_ft3: atm.density,
        gravity_ft_per_s2: gravity(h),
        energy_height_ft: energy_height(h, v),
        lift_lb: f.lift,
        drag_lb: f.drag,
        thrust_lb: f.thrust,
        x_turn_lb: f.x_turn,
        z_turn_lb: f.z_turn,
        x_plume_lb: f.x_plume,
        z_plume_lb: f.z_plume,
        t_x_lb: f.t_x,
        t_z_lb: f.t_z,
        lift_available_lb: f.lift_available,
        thrust_installed_lb: f.thrust_installed,
        fuel_flow_lb_per_s: f.fuel_flow,
        isp_s: f.isp,
        c_l: f.c_l,
        c_d: f.c_d,
        c_tx: f.c_tx,
        c_tz: f.c_tz,
        axial_acceleration_g: (f.thrust_installed - f.drag) / weight,
        vertical_equilibrium_residual_lb: equilibrium_residual_from_forces(h, v, weight, &f),
        altitude_rate_ft_per_s: rates.altitude_rate,
        velocity_rate_ft_per_s2: rates.velocity_rate,
        flight_path_angle_rate_rad_per_s: rates.flight_path_angle_rate,
        weight_rate_lb_per_s: rates.weight_rate,
        energy_rate_ft_per_s: rates.energy_rate,
        energy_per_fuel_ft_per_lb: (phi > 0.0).then(|| rates.energy_rate / f.fuel_flow),
        capture_height_ft: e.capture_height,
        captured_fraction: e.captured_fraction,
        air_mass_flow_slug_per_s: e.air_mass_flow,
        inlet_mach: e.inlet_mach,
        combustor_entry_mach: e.combustor_entry_mach,
        combustor_entry_pressure_psf: e.combustor_entry_pressure,
        combustor_entry_temperature_r: e.combustor_entry_temperature,
        combustor_exit_mach: e.combustor_exit_mach,
        combustor_exit_temperature_r: e.combustor_exit_temperature,
        combustion_efficiency: e.combustion_efficiency,
        burned_fraction: e.burned_fraction,
        choking_parameter: e.choking_parameter,
        choking_margin: e.choking_margin,
        nozzle_exit_mach: e.nozzle_exit_mach,
        nozzle_exit_pressure_psf: e.nozzle_exit_pressure,
    })
}

/// The report as pretty-printed JSON.
pub fn condition_report_json(report: &ConditionReport) -> String {
    serde_json::to_string_pretty(report).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
}
