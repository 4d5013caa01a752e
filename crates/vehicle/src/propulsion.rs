//! The scramjet: forebody-shock capture, the variable-geometry inlet's smooth combustor-entry
//! pressure limit (air spillage), inlet turning, diffuser, constant-area hydrogen
//! combustor (Rayleigh flow with a smooth thermal-choking cap), isentropic internal nozzle and
//! the afterbody plume (Chavez-Schmidt pressure law). Equations: docs/vehicle-model.md.

use crate::atmosphere::{AIR_GAMMA as G, AIR_GAS_CONSTANT as R};
use crate::blend::{r_ln_r_over_r_minus_1, smooth_min};
use crate::constants::{FT_LBF_PER_BTU, G0};
use crate::error::VehicleError;
use crate::isentropic::{
    ln_area_ratio, supersonic_mach_from_ln_area_ratio, total_pressure_ratio,
    total_temperature_ratio,
};
use crate::oblique_shock::ObliqueShock;
use crate::parameters::VehicleParameters;
use crate::rayleigh;
use num_dual::DualNum;

/// Freestream seen by the engine.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Freestream<D> {
    pub pressure: D,
    pub density: D,
    pub temperature: D,
    pub velocity: D,
}

/// Engine forces (body axes, x forward, z down; lb) and internal states.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Engine<D> {
    pub thrust: D,
    pub x_turn: D,
    pub z_turn: D,
    pub x_plume: D,
    pub z_plume: D,
    pub fuel_flow: D,
    pub capture_height: D,
    pub captured_fraction: D,
    pub air_mass_flow: D,
    pub inlet_mach: D,
    pub combustor_entry_mach: D,
    pub combustor_entry_pressure: D,
    pub combustor_entry_temperature: D,
    pub combustor_exit_mach: D,
    pub combustor_exit_temperature: D,
    pub combustion_efficiency: D,
    pub choking_parameter_unlimited: D,
    pub choking_parameter: D,
    pub choking_limit: f64,
    pub burned_fraction: D,
    pub nozzle_exit_mach: D,
    pub nozzle_exit_pressure: D,
    pub nozzle_exit_velocity: D,
}

/// Runs the engine for freestream `fs`, forebody shock `shock` (at deflection alpha + tau_1),
/// angle of attack `alpha` (rad) and equivalence ratio `phi`.
pub(crate) fn engine<D: DualNum<Primitive = f64> + Copy>(
    p: &VehicleParameters,
    fs: &Freestream<D>,
    shock: &ObliqueShock<D>,
    alpha: D,
    phi: D,
) -> Result<Engine<D>, VehicleError> {
    let cp = G * R / (G - 1.0);
    let b = p.width_ft;
    let lf = p.forebody_length_ft;
    let tau1 = p.forebody_angle_rad;
    let tau2 = p.afterbody_angle_rad;
    let la = p.geometry().afterbody_length_ft;

    // Station 1: behind the forebody shock, flow parallel to the ramp.
    let p1 = fs.pressure * shock.pressure_ratio;
    let t1 = fs.temperature * shock.temperature_ratio;
    let rho1 = fs.density * shock.density_ratio;
    let m1 = shock.mach;
    let v1 = m1 * (t1 * (G * R)).sqrt();

    // Capture: geometric stream-tube height (nose to cowl lip, normal to the freestream) and the
    // spillage-limited height (post-shock flow between ramp and lip), smoothly min'd.
    let (sa, ca) = alpha.sin_cos();
    let h_geom = sa * lf + ca * (lf * tau1.tan() + p.cowl_lip_height_ft);
    let h_spill = rho1 * v1 / (fs.density * fs.velocity) * (p.cowl_lip_height_ft * tau1.cos());
    let h_cap = smooth_min(h_geom, h_spill, p.capture_blend_ft);
    if h_cap.re() <= 0.0 {
        return Err(VehicleError::no_solution(
            "inlet capture",
            format!("capture height {} ft is not positive", h_cap.re()),
        ));
    }
    let m_geom = fs.density * fs.velocity * h_cap * b;
    let a1_geom = m_geom / (rho1 * v1);

    // Diffuser (fixed-geometry design point): A2 = eps_d A1 with total-pressure recovery pi_d.
    let t0 = t1 * total_temperature_ratio(m1, G);
    let p01 = p1 * total_pressure_ratio(m1, G);
    let p02_geom = p01 * p.diffuser_pressure_recovery;
    let ln_a2 = ln_area_ratio(m1, G) + (p.diffuser_area_ratio * p.diffuser_pressure_recovery).ln();
    let m2 = supersonic_mach_from_ln_area_ratio(ln_a2, G, "diffuser (inlet unstart)")?;
    let t2 = t0 / total_temperature_ratio(m2, G);
    let p2_geom = p02_geom / total_pressure_ratio(m2, G);

    // Variable-geometry inlet: above the design combustor-entry pressure p2_max the inlet spills
    // air (cowl translation) so that the combustor entry pressure is limited smoothly to p2_max:
    // ln p2 = smooth_min(ln p2_geom, ln p2_max, w). With the combustor area, M2 and T2 of the
    // design point kept, p2 and rho2 scale with the captured mass flow, so the captured fraction
    // is s = p2 / p2_geom (1 below the limit, p2_max / p2_geom far above it).
    // Density schedule of the inlet: it passes (1 + rho_inf/rho_ref)^(-n) of the geometric
    // flow, spilling the rest, before the pressure limit acts on what is left.
    let ln_p2_geom = p2_geom.ln();
    let ln_density_fraction = (fs.density / p.capture_reference_density_slug_per_ft3 + 1.0).ln()
        * (-p.capture_density_exponent);
    let ln_p2 = smooth_min(
        ln_p2_geom + ln_density_fraction,
        D::from(p.max_combustor_entry_pressure_psf.ln()),
        p.combustor_pressure_limit_blend,
    );
    let captured_fraction = (ln_p2 - ln_p2_geom).exp();
    let p2 = p2_geom * captured_fraction;
    let m_air = m_geom * captured_fraction;
    let a1 = m_air / (rho1 * v1);

    // Inlet turning of the captured stream thrust from the ramp direction to the engine axis.
    let f1 = m_air * v1 + (p1 - fs.pressure) * a1;
    let x_turn = f1 * (1.0 - tau1.cos());
    let z_turn = f1 * tau1.sin();

    let rho2 = p2 / (t2 * R);
    let v2 = m2 * (t2 * (G * R)).sqrt();
    let a2 = a1_geom * p.diffuser_area_ratio;

    // Combustor: constant area, fuel (no axial momentum) f = phi f_st, burned fraction
    // min(phi, 1) (smooth), efficiency eta_c(p2), heat q = eta_c f_b h_PR / (1 + f).
    let fst = p.stoichiometric_fuel_air_ratio;
    let f = phi * fst;
    let burned = smooth_min(phi, D::from(1.0), p.equivalence_blend_width);
    let eta_c =
        (-(-p2 / p.combustion_pressure_scale_psf).exp() + 1.0) * p.combustion_efficiency_max;
    let h_pr = p.fuel_heating_value_btu_per_lb * FT_LBF_PER_BTU * G0; // ft^2/s^2
    let h02 = t0 * cp;
    let h03_unlimited = h02 + eta_c * burned * fst * h_pr / (f + 1.0);
    let g3 = rho2 * v2 * (f + 1.0);
    let impulse = p2 + rho2 * v2 * v2;
    let k = impulse / g3;
    let chi_limit = rayleigh::total_temperature_ratio(p.min_combustor_exit_mach, G);
    let chi_unlimited = rayleigh::choking_parameter(k, h03_unlimited, G);
    let chi = smooth_min(chi_unlimited, D::from(chi_limit), p.choking_blend_width);
    if chi.re() <= 0.0 {
        return Err(VehicleError::no_solution(
            "combustor",
            "non-positive Rayleigh parameter",
        ));
    }
    let h03 = chi * (k * G).powi(2) / (2.0 * (G * G - 1.0));
    let v3 = rayleigh::supersonic_exit_velocity(k, chi, G);
    let p3 = g3 * (k - v3);
    let rho3 = g3 / v3;
    let t3 = p3 / (rho3 * R);
    let m3 = v3 / (t3 * (G * R)).sqrt();

    // Internal nozzle: isentropic, Ae = eps_n A2.
    let t03 = h03 / cp;
    let p03 = p3 * total_pressure_ratio(m3, G);
    let ln_ae = ln_area_ratio(m3, G) + p.nozzle_area_ratio.ln();
    let me = supersonic_mach_from_ln_area_ratio(ln_ae, G, "internal nozzle")?;
    let te = t03 / total_temperature_ratio(me, G);
    let pe = p03 / total_pressure_ratio(me, G);
    let ve = me * (te * (G * R)).sqrt();
    let ae = a2 * p.nozzle_area_ratio;
    let m_exit = m_air * (f + 1.0);

    // Engine thrust along the body axis: exit minus entrance stream thrust (gauge pressures).
    let thrust = m_exit * ve + (pe - fs.pressure) * ae - f1;

    // Afterbody plume: p(s) = pe / [1 + (s/L)(pe/p_inf - 1)] over the surface length L.
    let ratio = pe / fs.pressure;
    let surface = la / tau2.cos();
    let plume = fs.pressure * (r_ln_r_over_r_minus_1(ratio) - 1.0) * (surface * b);
    let x_plume = plume * tau2.sin();
    let z_plume = -plume * tau2.cos();

    Ok(Engine {
        thrust,
        x_turn,
        z_turn,
        x_plume,
        z_plume,
        fuel_flow: m_air * f * G0,
        capture_height: h_cap,
        captured_fraction,
        air_mass_flow: m_air,
        inlet_mach: m1,
        combustor_entry_mach: m2,
        combustor_entry_pressure: p2,
        combustor_entry_temperature: t2,
        combustor_exit_mach: m3,
        combustor_exit_temperature: t3,
        combustion_efficiency: eta_c,
        choking_parameter_unlimited: chi_unlimited,
        choking_parameter: chi,
        choking_limit: chi_limit,
        burned_fraction: burned,
        nozzle_exit_mach: me,
        nozzle_exit_pressure: pe,
        nozzle_exit_velocity: ve,
    })
}
