//! Aero-propulsive forces of the vehicle at a flight condition: Eqs. (1)-(3) of the paper.

use crate::aerodynamics::{skin_friction_coefficient, surface_pressure_ratio};
use crate::atmosphere::{us76, AIR_GAMMA};
use crate::error::{require_finite, VehicleError};
use crate::oblique_shock::oblique_shock;
use crate::parameters::VehicleParameters;
use crate::propulsion::{engine, Freestream};
use num_dual::DualNum;

/// Engine diagnostics at a condition (for reports and as constraint candidates).
#[derive(Clone, Copy, Debug)]
pub struct EngineDiagnostics<D> {
    /// Captured freestream stream-tube height (ft).
    pub capture_height: D,
    /// Fraction of the geometric capture kept by the variable-geometry inlet (1 below the
    /// combustor-entry pressure limit, p2_max / p2_geom far above it; dimensionless).
    pub captured_fraction: D,
    /// Captured air mass flow (slug/s).
    pub air_mass_flow: D,
    /// Mach number behind the forebody shock (inlet entrance).
    pub inlet_mach: D,
    /// Combustor entrance Mach number M2.
    pub combustor_entry_mach: D,
    /// Combustor entrance static pressure p2 (psf).
    pub combustor_entry_pressure: D,
    /// Combustor entrance static temperature T2 (R).
    pub combustor_entry_temperature: D,
    /// Combustor exit Mach number M3.
    pub combustor_exit_mach: D,
    /// Combustor exit static temperature T3 (R).
    pub combustor_exit_temperature: D,
    /// Combustion efficiency eta_c(p2).
    pub combustion_efficiency: D,
    /// Burned fraction of stoichiometric fuel, smooth min(phi, 1).
    pub burned_fraction: D,
    /// Rayleigh parameter chi the requested fuel would give (1 = thermal choking).
    pub choking_parameter_requested: D,
    /// Rayleigh parameter after the smooth thermal-choking cap.
    pub choking_parameter: D,
    /// Choking margin chi_limit - chi_requested (positive: the cap is not active).
    pub choking_margin: D,
    /// Nozzle exit Mach number.
    pub nozzle_exit_mach: D,
    /// Nozzle exit pressure (psf).
    pub nozzle_exit_pressure: D,
    /// Nozzle exit velocity (ft/s).
    pub nozzle_exit_velocity: D,
}

/// All forces and coefficients at one condition. Body axes: x forward along the body
/// reference line, z down; L up, normal to V; D opposite V. Forces in lb.
#[derive(Clone, Copy, Debug)]
pub struct Forces<D> {
    /// Aerodynamic lift L (lb).
    pub lift: D,
    /// Aerodynamic drag D (lb), including skin friction.
    pub drag: D,
    /// Engine thrust Th along body x (lb).
    pub thrust: D,
    /// Inlet turning force X_turn (body x, lb).
    pub x_turn: D,
    /// Inlet turning force Z_turn (body z, down positive, lb).
    pub z_turn: D,
    /// Afterbody plume force X_plume (body x, lb).
    pub x_plume: D,
    /// Afterbody plume force Z_plume (body z, down positive, lb).
    pub z_plume: D,
    /// T_x = Th + X_plume + X_turn (lb), Eq. (1).
    pub t_x: D,
    /// T_z = Z_plume + Z_turn (lb), Eq. (1).
    pub t_z: D,
    /// L_avail = L + T_x sin(alpha) - T_z cos(alpha) (lb), Eq. (2).
    pub lift_available: D,
    /// Th_installed = T_x cos(alpha) + T_z sin(alpha) (lb), Eq. (3).
    pub thrust_installed: D,
    /// Fuel weight flow W_f-dot (lb/s).
    pub fuel_flow: D,
    /// Specific impulse Th_installed / W_f-dot (s); `None` when phi = 0.
    pub isp: Option<D>,
    /// C_L = L / (q S).
    pub c_l: D,
    /// C_D = D / (q S).
    pub c_d: D,
    /// C_Tx = T_x / (q S).
    pub c_tx: D,
    /// C_Tz = T_z / (q S).
    pub c_tz: D,
    /// Dynamic pressure q (psf).
    pub dynamic_pressure: D,
    /// Flight Mach number.
    pub mach: D,
    /// Engine diagnostics.
    pub engine: EngineDiagnostics<D>,
}

/// Checks the flight condition and control against the model's validity range.
pub fn check_condition(
    p: &VehicleParameters,
    h: f64,
    v: f64,
    alpha: f64,
    phi: f64,
) -> Result<(), VehicleError> {
    require_finite("h", h)?;
    require_finite("V", v)?;
    require_finite("alpha", alpha)?;
    require_finite("phi", phi)?;
    if !(v > 0.0 && v <= p.velocity_max_ft_per_s) {
        return Err(VehicleError::input(
            "V",
            v,
            format!(
                "velocity must be in (0, {}] ft/s (velocity_max_ft_per_s)",
                p.velocity_max_ft_per_s
            ),
        ));
    }
    if !(p.alpha_min_rad..=p.alpha_max_rad).contains(&alpha) {
        return Err(VehicleError::input(
            "alpha",
            alpha,
            format!(
                "angle of attack must be within [{}, {}] rad (alpha_min_rad, alpha_max_rad)",
                p.alpha_min_rad, p.alpha_max_rad
            ),
        ));
    }
    if !(0.0..=p.max_equivalence_ratio).contains(&phi) {
        return Err(VehicleError::input(
            "phi",
            phi,
            format!(
                "equivalence ratio must be within [0, {}] (max_equivalence_ratio)",
                p.max_equivalence_ratio
            ),
        ));
    }
    Ok(())
}

/// Aero-propulsive forces at geometric altitude `h` (ft), velocity `v` (ft/s), angle of attack
/// `alpha` (rad) and fuel equivalence ratio `phi`, generic over the scalar for exact derivatives.
pub fn aero_propulsive_forces<D: DualNum<Primitive = f64> + Copy>(
    p: &VehicleParameters,
    h: D,
    v: D,
    alpha: D,
    phi: D,
) -> Result<Forces<D>, VehicleError> {
    check_condition(p, h.re(), v.re(), alpha.re(), phi.re())?;
    let atm = us76(h)?;
    let mach = v / atm.speed_of_sound;
    if mach.re() < p.mach_min {
        return Err(VehicleError::input(
            "V",
            v.re(),
            format!(
                "flight Mach {:.3} is below mach_min = {} of the model",
                mach.re(),
                p.mach_min
            ),
        ));
    }
    let q = atm.density * v * v * 0.5;
    let geo = p.geometry();
    let b = p.width_ft;
    let tau1 = p.forebody_angle_rad;
    let tau2 = p.afterbody_angle_rad;
    let tau_u = geo.upper_surface_angle_rad;
    let blend = p.shock_expansion_blend_rad;
    let p_inf = atm.pressure;

    // Forebody ramp: oblique shock at alpha + tau_1; pressure pushes aft and up.
    let shock = oblique_shock(mach, alpha + tau1, AIR_GAMMA)?;
    let fore_area = p.forebody_length_ft / tau1.cos() * b;
    let fore_gauge = p_inf * (shock.pressure_ratio - 1.0) * fore_area;
    let mut fx = -fore_gauge * tau1.sin();
    let mut fz = -fore_gauge * tau1.cos();

    // Cowl (engine nacelle) lower surface, parallel to body x: deflection alpha.
    let nacelle_area = p.engine_length_ft * b;
    let nacelle_ratio = surface_pressure_ratio(mach, alpha, blend)?;
    fz -= p_inf * (nacelle_ratio - 1.0) * nacelle_area;

    // Upper surface, nose to tail, rising aft at tau_u: deflection tau_u - alpha.
    let upper_area = p.length_ft / tau_u.cos() * b;
    let upper_ratio = surface_pressure_ratio(mach, -alpha + tau_u, blend)?;
    let upper_gauge = p_inf * (upper_ratio - 1.0) * upper_area;
    fx -= upper_gauge * tau_u.sin();
    fz += upper_gauge * tau_u.cos();

    // Skin friction on the four external surfaces, along each surface (aft).
    let cf = skin_friction_coefficient(
        atm.density,
        atm.temperature,
        v,
        mach,
        p.wall_temperature_r,
        p.length_ft,
    );
    let aft_area = geo.afterbody_length_ft / tau2.cos() * b;
    let tau_f = cf * q;
    fx -= tau_f
        * (fore_area * tau1.cos()
            + nacelle_area
            + aft_area * tau2.cos()
            + upper_area * tau_u.cos());
    fz += tau_f * (fore_area * tau1.sin() - aft_area * tau2.sin() - upper_area * tau_u.sin());

    // Engine.
    let fs = Freestream {
        pressure: p_inf,
        density: atm.density,
        temperature: atm.temperature,
        velocity: v,
    };
    let e = engine(p, &fs, &shock, alpha, phi)?;

    let (sa, ca) = alpha.sin_cos();
    let lift = fx * sa - fz * ca;
    let drag = -(fx * ca + fz * sa);
    let t_x = e.thrust + e.x_plume + e.x_turn;
    let t_z = e.z_plume + e.z_turn;
    let lift_available = lift + t_x * sa - t_z * ca;
    let thrust_installed = t_x * ca + t_z * sa;
    let qs = q * geo.reference_area_ft2;
    let isp = if phi.re() > 0.0 {
        Some(thrust_installed / e.fuel_flow)
    } else {
        None
    };
    let forces = Forces {
        lift,
        drag,
        thrust: e.thrust,
        x_turn: e.x_turn,
        z_turn: e.z_turn,
        x_plume: e.x_plume,
        z_plume: e.z_plume,
        t_x,
        t_z,
        lift_available,
        thrust_installed,
        fuel_flow: e.fuel_flow,
        isp,
        c_l: lift / qs,
        c_d: drag / qs,
        c_tx: t_x / qs,
        c_tz: t_z / qs,
        dynamic_pressure: q,
        mach,
        engine: EngineDiagnostics {
            capture_height: e.capture_height,
            captured_fraction: e.captured_fraction,
            air_mass_flow: e.air_mass_flow,
            inlet_mach: e.inlet_mach,
            combustor_entry_mach: e.combustor_entry_mach,
            combustor_entry_pressure: e.combustor_entry_pressure,
            combustor_entry_temperature: e.combustor_entry_temperature,
            combustor_exit_mach: e.combustor_exit_mach,
            combustor_exit_temperature: e.combustor_exit_temperature,
            combustion_efficiency: e.combustion_efficiency,
            burned_fraction: e.burned_fraction,
            choking_parameter_requested: e.choking_parameter_unlimited,
            choking_parameter: e.choking_parameter,
            choking_margin: -e.choking_parameter_unlimited + e.choking_limit,
            nozzle_exit_mach: e.nozzle_exit_mach,
            nozzle_exit_pressure: e.nozzle_exit_pressure,
            nozzle_exit_velocity: e.nozzle_exit_velocity,
        },
    };
    check_finite_forces(&forces)?;
    Ok(forces)
}

fn check_finite_forces<D: DualNum<Primitive = f64> + Copy>(
    f: &Forces<D>,
) -> Result<(), VehicleError> {
    let values = [
        ("lift", f.lift),
        ("drag", f.drag),
        ("thrust", f.thrust),
        ("lift_available", f.lift_available),
        ("thrust_installed", f.thrust_installed),
        ("fuel_flow", f.fuel_flow),
    ];
    for (name, value) in values {
        if !value.re().is_finite() {
            return Err(VehicleError::no_solution(
                "force model",
                format!("{name} evaluated to {}", value.re()),
            ));
        }
    }
    Ok(())
}
