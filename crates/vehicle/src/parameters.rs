//! Vehicle parameters: geometry, engine constants, weights and the model's validity range,
//! loaded from JSON (problems/vehicles/*.json) with defaults for every field.

use crate::error::VehicleError;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// All parameters of the generic scramjet vehicle. Every field has a default (the values of
/// problems/vehicles/generic-hypersonic.json); units are in the field names and doc comments.
/// Sources and reasons for each value: docs/vehicle-model.md, "Parameters".
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VehicleParameters {
    /// Free-text name of the vehicle.
    pub name: String,
    /// Gross weight at scramjet ignition (lb); the initial weight of the ascent.
    pub gross_weight_lb: f64,
    /// Vehicle length, nose to tail (ft).
    pub length_ft: f64,
    /// Effective width (ft): every per-unit-width force of the 2-D model is multiplied by it.
    pub width_ft: f64,
    /// Axial length of the lower forebody ramp, nose to inlet (ft).
    pub forebody_length_ft: f64,
    /// Lower forebody ramp angle tau_1 to the body x axis (rad).
    pub forebody_angle_rad: f64,
    /// Axial length of the engine module, inlet to nozzle exit (ft).
    pub engine_length_ft: f64,
    /// Afterbody (external nozzle) surface angle tau_2 to the body x axis (rad).
    pub afterbody_angle_rad: f64,
    /// Cowl-lip height: distance from the end of the forebody ramp down to the cowl lip (ft).
    pub cowl_lip_height_ft: f64,
    /// Diffuser exit-to-entrance flow area ratio A2/A1 (< 1).
    pub diffuser_area_ratio: f64,
    /// Diffuser total-pressure recovery p02/p01 (0..1].
    pub diffuser_pressure_recovery: f64,
    /// Internal nozzle exit-to-combustor area ratio Ae/A2 (> 1).
    pub nozzle_area_ratio: f64,
    /// Combustion efficiency at high combustor pressure (0..1].
    pub combustion_efficiency_max: f64,
    /// Combustor-entrance pressure scale p_c (psf) of the efficiency law
    /// eta_c = eta_max (1 - exp(-p2/p_c)).
    pub combustion_pressure_scale_psf: f64,
    /// Design maximum combustor-entry static pressure p2_max (psf): above it the
    /// variable-geometry inlet spills air so that p2 stays near p2_max.
    pub max_combustor_entry_pressure_psf: f64,
    /// Blend width w (dimensionless, in ln p) of the smooth limit
    /// ln p2 = smooth_min(ln p2_geom, ln p2_max, w); p2 = p2_geom (1 + (p2_geom/p2_max)^(1/w))^(-w).
    pub combustor_pressure_limit_blend: f64,
    /// Exponent n (-) of the inlet's density schedule: the scheduled inlet passes the fraction
    /// (1 + rho_inf/rho_ref)^(-n) of the geometric capture (spilling the rest), so captured air
    /// grows like rho_inf^(1 - n) where rho_inf >> rho_ref. 0 switches the schedule off.
    pub capture_density_exponent: f64,
    /// Reference freestream density rho_ref (slug/ft^3) of the inlet's density schedule.
    pub capture_reference_density_slug_per_ft3: f64,
    /// Stoichiometric hydrogen/air mass ratio f_st.
    pub stoichiometric_fuel_air_ratio: f64,
    /// Hydrogen lower heating value h_PR (BTU/lb).
    pub fuel_heating_value_btu_per_lb: f64,
    /// Lowest combustor exit Mach number allowed by the thermal-choking cap.
    pub min_combustor_exit_mach: f64,
    /// Blend width of the smooth thermal-choking cap on the Rayleigh parameter chi.
    pub choking_blend_width: f64,
    /// Largest fuel equivalence ratio phi (throttle); fuel beyond phi = 1 does not burn.
    pub max_equivalence_ratio: f64,
    /// Blend width in phi of the smooth min(phi, 1) giving the burned fraction.
    pub equivalence_blend_width: f64,
    /// Wall temperature for skin friction (R).
    pub wall_temperature_r: f64,
    /// Smallest angle of attack of the model's validity range (rad).
    pub alpha_min_rad: f64,
    /// Largest angle of attack of the model's validity range (rad).
    pub alpha_max_rad: f64,
    /// Smallest flight Mach number of the validity range.
    pub mach_min: f64,
    /// Largest flight velocity of the validity range (ft/s).
    pub velocity_max_ft_per_s: f64,
    /// Half-width (rad) of the blend between shock and Prandtl-Meyer pressure around zero
    /// deflection.
    pub shock_expansion_blend_rad: f64,
    /// Blend width (ft) of the smooth min between geometric and spillage-limited capture height.
    pub capture_blend_ft: f64,
}

impl Default for VehicleParameters {
    fn default() -> Self {
        VehicleParameters {
            name: "generic hypersonic scramjet vehicle".to_string(),
            gross_weight_lb: 300_000.0,
            length_ft: 150.0,
            width_ft: 42.0,
            forebody_length_ft: 70.5,
            forebody_angle_rad: 0.12,
            engine_length_ft: 30.0,
            afterbody_angle_rad: 0.30,
            cowl_lip_height_ft: 5.0,
            diffuser_area_ratio: 0.5,
            diffuser_pressure_recovery: 0.85,
            nozzle_area_ratio: 2.5,
            combustion_efficiency_max: 0.95,
            combustion_pressure_scale_psf: 40.0,
            max_combustor_entry_pressure_psf: 10_000.0,
            combustor_pressure_limit_blend: 1.0,
            capture_density_exponent: 0.25,
            capture_reference_density_slug_per_ft3: 3e-4,
            stoichiometric_fuel_air_ratio: 0.0292,
            fuel_heating_value_btu_per_lb: 51_571.0,
            min_combustor_exit_mach: 1.2,
            choking_blend_width: 0.01,
            max_equivalence_ratio: 1.0,
            equivalence_blend_width: 0.05,
            wall_temperature_r: 2_000.0,
            alpha_min_rad: -0.10,
            alpha_max_rad: 0.25,
            mach_min: 4.5,
            velocity_max_ft_per_s: 30_000.0,
            shock_expansion_blend_rad: 0.01,
            capture_blend_ft: 0.05,
        }
    }
}

/// Geometry derived from the parameters (ft, rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DerivedGeometry {
    /// Axial afterbody length L_a = L - L_f - L_n (ft).
    pub afterbody_length_ft: f64,
    /// Upper-surface angle tau_u closing the profile at the tail (rad, positive = surface
    /// rising aft): tan tau_u = (L_a tan tau_2 - L_f tan tau_1) / L.
    pub upper_surface_angle_rad: f64,
    /// Reference area S = L * width (ft^2) for all coefficients.
    pub reference_area_ft2: f64,
}

impl VehicleParameters {
    /// Parses and validates parameters from JSON text (missing fields take defaults).
    pub fn from_json_str(text: &str) -> Result<Self, VehicleError> {
        let p: VehicleParameters =
            serde_json::from_str(text).map_err(|e| VehicleError::ParameterFile {
                path: "<string>".to_string(),
                message: e.to_string(),
            })?;
        p.validate()?;
        Ok(p)
    }

    /// Reads, parses and validates a JSON parameter file.
    pub fn from_json_file(path: impl AsRef<Path>) -> Result<Self, VehicleError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| VehicleError::ParameterFile {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_json_str(&text).map_err(|e| match e {
            VehicleError::ParameterFile { message, .. } => VehicleError::ParameterFile {
                path: path.display().to_string(),
                message,
            },
            other => other,
        })
    }

    /// Geometry derived from the parameters.
    pub fn geometry(&self) -> DerivedGeometry {
        let la = self.length_ft - self.forebody_length_ft - self.engine_length_ft;
        let tan_u = (la * self.afterbody_angle_rad.tan()
            - self.forebody_length_ft * self.forebody_angle_rad.tan())
            / self.length_ft;
        DerivedGeometry {
            afterbody_length_ft: la,
            upper_surface_angle_rad: tan_u.atan(),
            reference_area_ft2: self.length_ft * self.width_ft,
        }
    }

    /// Checks every parameter; the error names the field and the valid range.
    pub fn validate(&self) -> Result<(), VehicleError> {
        let fields: [(&str, f64); 28] = [
            ("gross_weight_lb", self.gross_weight_lb),
            ("length_ft", self.length_ft),
            ("width_ft", self.width_ft),
            ("forebody_length_ft", self.forebody_length_ft),
            ("forebody_angle_rad", self.forebody_angle_rad),
            ("engine_length_ft", self.engine_length_ft),
            ("afterbody_angle_rad", self.afterbody_angle_rad),
            ("cowl_lip_height_ft", self.cowl_lip_height_ft),
            ("diffuser_area_ratio", self.diffuser_area_ratio),
            (
                "diffuser_pressure_recovery",
                self.diffuser_pressure_recovery,
            ),
            ("nozzle_area_ratio", self.nozzle_area_ratio),
            ("combustion_efficiency_max", self.combustion_efficiency_max),
            (
                "combustion_pressure_scale_psf",
                self.combustion_pressure_scale_psf,
            ),
            (
                "max_combustor_entry_pressure_psf",
                self.max_combustor_entry_pressure_psf,
            ),
            (
                "combustor_pressure_limit_blend",
                self.combustor_pressure_limit_blend,
            ),
            (
                "capture_reference_density_slug_per_ft3",
                self.capture_reference_density_slug_per_ft3,
            ),
            (
                "stoichiometric_fuel_air_ratio",
                self.stoichiometric_fuel_air_ratio,
            ),
            (
                "fuel_heating_value_btu_per_lb",
                self.fuel_heating_value_btu_per_lb,
            ),
            ("min_combustor_exit_mach", self.min_combustor_exit_mach),
            ("choking_blend_width", self.choking_blend_width),
            ("max_equivalence_ratio", self.max_equivalence_ratio),
            ("equivalence_blend_width", self.equivalence_blend_width),
            ("wall_temperature_r", self.wall_temperature_r),
            ("alpha_max_rad", self.alpha_max_rad),
            ("mach_min", self.mach_min),
            ("velocity_max_ft_per_s", self.velocity_max_ft_per_s),
            ("shock_expansion_blend_rad", self.shock_expansion_blend_rad),
            ("capture_blend_ft", self.capture_blend_ft),
        ];
        for (field, value) in fields {
            if !value.is_finite() || value <= 0.0 {
                return Err(VehicleError::param(
                    field,
                    format!("must be a positive finite number, got {value}"),
                ));
            }
        }
        if !self.alpha_min_rad.is_finite() {
            return Err(VehicleError::param("alpha_min_rad", "must be finite"));
        }
        let check = |ok: bool, field: &str, msg: String| {
            if ok {
                Ok(())
            } else {
                Err(VehicleError::param(field, msg))
            }
        };
        check(
            self.forebody_length_ft + self.engine_length_ft < self.length_ft,
            "forebody_length_ft",
            format!(
                "forebody_length_ft + engine_length_ft ({}) must be less than length_ft ({}) to leave an afterbody",
                self.forebody_length_ft + self.engine_length_ft,
                self.length_ft
            ),
        )?;
        check(
            self.forebody_angle_rad < 0.5,
            "forebody_angle_rad",
            "must be below 0.5 rad".into(),
        )?;
        check(
            self.afterbody_angle_rad < 0.8,
            "afterbody_angle_rad",
            "must be below 0.8 rad".into(),
        )?;
        let tau_u = self.geometry().upper_surface_angle_rad;
        check(
            tau_u.abs() < 0.3,
            "afterbody_angle_rad",
            format!("gives an upper-surface angle of {tau_u:.3} rad; choose tau_2 so that |tau_u| < 0.3"),
        )?;
        check(
            self.diffuser_area_ratio < 1.0,
            "diffuser_area_ratio",
            "must be in (0, 1)".into(),
        )?;
        check(
            self.diffuser_pressure_recovery <= 1.0,
            "diffuser_pressure_recovery",
            "must be in (0, 1]".into(),
        )?;
        check(
            self.nozzle_area_ratio > 1.0,
            "nozzle_area_ratio",
            "must exceed 1".into(),
        )?;
        check(
            self.combustion_efficiency_max <= 1.0,
            "combustion_efficiency_max",
            "must be in (0, 1]".into(),
        )?;
        check(
            self.combustor_pressure_limit_blend <= 1.0,
            "combustor_pressure_limit_blend",
            "must be in (0, 1] (width in ln p2 of the smooth pressure limit)".into(),
        )?;
        check(
            self.capture_density_exponent.is_finite()
                && (0.0..1.0).contains(&self.capture_density_exponent),
            "capture_density_exponent",
            format!(
                "must be in [0, 1) (captured air grows like density^(1 - n)), got {}",
                self.capture_density_exponent
            ),
        )?;
        check(
            self.stoichiometric_fuel_air_ratio < 0.2,
            "stoichiometric_fuel_air_ratio",
            "must be in (0, 0.2)".into(),
        )?;
        check(
            self.min_combustor_exit_mach > 1.01 && self.min_combustor_exit_mach < 5.0,
            "min_combustor_exit_mach",
            "must be in (1.01, 5)".into(),
        )?;
        check(
            self.choking_blend_width < 0.1,
            "choking_blend_width",
            "must be in (0, 0.1)".into(),
        )?;
        check(
            self.max_equivalence_ratio <= 5.0,
            "max_equivalence_ratio",
            "must be in (0, 5]".into(),
        )?;
        check(
            self.equivalence_blend_width < 0.5,
            "equivalence_blend_width",
            "must be in (0, 0.5)".into(),
        )?;
        check(
            self.alpha_min_rad < self.alpha_max_rad,
            "alpha_min_rad",
            format!("must be below alpha_max_rad ({})", self.alpha_max_rad),
        )?;
        check(
            self.alpha_min_rad + self.forebody_angle_rad >= 2.0 * self.shock_expansion_blend_rad - 1e-12,
            "alpha_min_rad",
            format!(
                "the forebody must compress (alpha + forebody_angle_rad >= 2 shock_expansion_blend_rad): raise alpha_min_rad to at least {:.4}",
                2.0 * self.shock_expansion_blend_rad - self.forebody_angle_rad
            ),
        )?;
        check(
            self.alpha_max_rad + self.forebody_angle_rad < 0.6,
            "alpha_max_rad",
            "alpha_max_rad + forebody_angle_rad must stay below 0.6 rad (attached forebody shock)"
                .into(),
        )?;
        check(
            self.mach_min > 1.5,
            "mach_min",
            "must exceed 1.5 (supersonic model)".into(),
        )?;
        check(
            self.shock_expansion_blend_rad < 0.05,
            "shock_expansion_blend_rad",
            "must be in (0, 0.05)".into(),
        )?;
        Ok(())
    }
}
