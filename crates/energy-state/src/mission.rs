//! The mission of the energy-state analysis (initial and final conditions, weights, altitude
//! bounds) and the options of every step.

use crate::error::{require_finite, EnergyStateError};
use crate::optimum::SearchOptions;
use serde::{Deserialize, Serialize};

/// Initial and final conditions and the weights (units in the names). Defaults: the paper's
/// mission (validation/reference/paper-reported-results.json, "mission").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Mission {
    pub initial_altitude_ft: f64,
    pub initial_velocity_ft_per_s: f64,
    /// Weight at the initial condition (lb); with [`WeightMode::Updated`] it starts the weight
    /// history, with [`WeightMode::Fixed`] it only sets the reported weights.
    pub initial_weight_lb: f64,
    pub final_altitude_ft: f64,
    pub final_velocity_ft_per_s: f64,
    /// The constant weight W0 of Eq. (9) and Table 1 (lb); the paper uses 150,000 lb.
    pub energy_state_weight_lb: f64,
    /// Lowest altitude of the paths and of the envelope (ft); the paper's 20,000 ft.
    pub altitude_floor_ft: f64,
    /// Highest altitude of the paths and of the envelope (ft); the paper's 200,000 ft.
    pub altitude_ceiling_ft: f64,
}

impl Default for Mission {
    fn default() -> Self {
        Mission {
            initial_altitude_ft: 38_000.0,
            initial_velocity_ft_per_s: 5_800.0,
            initial_weight_lb: 300_000.0,
            final_altitude_ft: 200_000.0,
            final_velocity_ft_per_s: 25_000.0,
            energy_state_weight_lb: 150_000.0,
            altitude_floor_ft: 20_000.0,
            altitude_ceiling_ft: 200_000.0,
        }
    }
}

impl Mission {
    /// Initial energy height E0 (ft).
    pub fn initial_energy_ft(&self) -> f64 {
        ascent_vehicle::energy_height(self.initial_altitude_ft, self.initial_velocity_ft_per_s)
    }
    /// Final energy height Ef (ft).
    pub fn final_energy_ft(&self) -> f64 {
        ascent_vehicle::energy_height(self.final_altitude_ft, self.final_velocity_ft_per_s)
    }

    /// Checks every field; the error names the field and the fix.
    pub fn validate(&self) -> Result<(), EnergyStateError> {
        let fields = [
            ("initial_altitude_ft", self.initial_altitude_ft),
            ("initial_velocity_ft_per_s", self.initial_velocity_ft_per_s),
            ("initial_weight_lb", self.initial_weight_lb),
            ("final_altitude_ft", self.final_altitude_ft),
            ("final_velocity_ft_per_s", self.final_velocity_ft_per_s),
            ("energy_state_weight_lb", self.energy_state_weight_lb),
            ("altitude_floor_ft", self.altitude_floor_ft),
            ("altitude_ceiling_ft", self.altitude_ceiling_ft),
        ];
        for (name, v) in fields {
            require_finite(name, v)?;
        }
        for (name, v) in [
            ("initial_velocity_ft_per_s", self.initial_velocity_ft_per_s),
            ("final_velocity_ft_per_s", self.final_velocity_ft_per_s),
            ("initial_weight_lb", self.initial_weight_lb),
            ("energy_state_weight_lb", self.energy_state_weight_lb),
        ] {
            if v <= 0.0 {
                return Err(EnergyStateError::input(name, v, "must be positive"));
            }
        }
        if self.altitude_ceiling_ft <= self.altitude_floor_ft {
            return Err(EnergyStateError::input(
                "altitude_ceiling_ft",
                self.altitude_ceiling_ft,
                format!(
                    "must exceed altitude_floor_ft = {} ft",
                    self.altitude_floor_ft
                ),
            ));
        }
        if self.final_energy_ft() <= self.initial_energy_ft() {
            return Err(EnergyStateError::input(
                "final_velocity_ft_per_s",
                self.final_velocity_ft_per_s,
                format!(
                    "the final energy height {:.0} ft must exceed the initial {:.0} ft (an ascent)",
                    self.final_energy_ft(),
                    self.initial_energy_ft()
                ),
            ));
        }
        Ok(())
    }
}

/// Which weight enters Eq. (9) and Eq. (4) along the paths.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum WeightMode {
    /// The constant W0 = `energy_state_weight_lb` (the paper's choice).
    Fixed,
    /// The current weight W = W_initial - fuel burned, integrated along the path (Heun).
    Updated,
}

/// Envelope and contour grid in the (V, h) plane (units in the names).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvelopeOptions {
    pub velocity_min_ft_per_s: f64,
    pub velocity_max_ft_per_s: f64,
    pub velocity_step_ft_per_s: f64,
    pub altitude_step_ft: f64,
}

impl Default for EnvelopeOptions {
    fn default() -> Self {
        EnvelopeOptions {
            velocity_min_ft_per_s: 4_500.0,
            velocity_max_ft_per_s: 26_000.0,
            velocity_step_ft_per_s: 500.0,
            altitude_step_ft: 5_000.0,
        }
    }
}

/// Options of the whole analysis. Every field has a default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnergyStateOptions {
    /// Number of energy intervals between E0 and Ef (the path has `energy_levels + 1` rows).
    pub energy_levels: usize,
    /// Weight used along the paths.
    pub weight_mode: WeightMode,
    /// Altitude and throttle search.
    pub search: SearchOptions,
    /// Envelope grid.
    pub envelope: EnvelopeOptions,
    /// Throttle at which the time-scale tables (Tables 2 and 3) are evaluated; the paper does
    /// not state it, stoichiometric (1) by default.
    pub time_scale_phi: f64,
    /// Largest flight-path angle (rad) of a zoom in the full-dynamic initial guess.
    pub zoom_max_flight_path_angle_rad: f64,
    /// Samples per zoom segment in the initial guess.
    pub zoom_samples: usize,
}

impl Default for EnergyStateOptions {
    fn default() -> Self {
        EnergyStateOptions {
            energy_levels: 120,
            weight_mode: WeightMode::Fixed,
            search: SearchOptions::default(),
            envelope: EnvelopeOptions::default(),
            time_scale_phi: 1.0,
            zoom_max_flight_path_angle_rad: 0.35,
            zoom_samples: 12,
        }
    }
}

impl EnergyStateOptions {
    /// Checks every field; the error names the field and the fix.
    pub fn validate(&self) -> Result<(), EnergyStateError> {
        if self.energy_levels < 2 {
            return Err(EnergyStateError::input(
                "energy_levels",
                self.energy_levels as f64,
                "need at least 2 energy intervals",
            ));
        }
        let s = &self.search;
        let e = &self.envelope;
        for (name, v) in [
            ("search.altitude_step_ft", s.altitude_step_ft),
            ("search.altitude_tolerance_ft", s.altitude_tolerance_ft),
            ("search.phi_tolerance", s.phi_tolerance),
            ("envelope.velocity_step_ft_per_s", e.velocity_step_ft_per_s),
            ("envelope.altitude_step_ft", e.altitude_step_ft),
            ("envelope.velocity_min_ft_per_s", e.velocity_min_ft_per_s),
            (
                "zoom_max_flight_path_angle_rad",
                self.zoom_max_flight_path_angle_rad,
            ),
        ] {
            require_finite(name, v)?;
            if v <= 0.0 {
                return Err(EnergyStateError::input(name, v, "must be positive"));
            }
        }
        require_finite("envelope.velocity_max_ft_per_s", e.velocity_max_ft_per_s)?;
        if e.velocity_max_ft_per_s <= e.velocity_min_ft_per_s {
            return Err(EnergyStateError::input(
                "envelope.velocity_max_ft_per_s",
                e.velocity_max_ft_per_s,
                "must exceed envelope.velocity_min_ft_per_s",
            ));
        }
        if self.zoom_max_flight_path_angle_rad >= std::f64::consts::FRAC_PI_2 {
            return Err(EnergyStateError::input(
                "zoom_max_flight_path_angle_rad",
                self.zoom_max_flight_path_angle_rad,
                "must be below pi/2",
            ));
        }
        require_finite("time_scale_phi", self.time_scale_phi)?;
        if self.search.phi_grid.iter().any(|p| !p.is_finite()) {
            return Err(EnergyStateError::input(
                "search.phi_grid",
                f64::NAN,
                "every throttle value must be finite",
            ));
        }
        if self.zoom_samples < 2 {
            return Err(EnergyStateError::input(
                "zoom_samples",
                self.zoom_samples as f64,
                "need at least 2 samples per zoom",
            ));
        }
        Ok(())
    }
}
