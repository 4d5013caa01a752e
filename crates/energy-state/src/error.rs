//! Errors of the energy-state analysis. Every variant names the offending field or quantity and
//! says how to fix it.

use ascent_vehicle::VehicleError;
use std::fmt;

/// Why an energy-state computation failed.
#[derive(Clone, Debug, PartialEq)]
pub enum EnergyStateError {
    /// A mission or option field is NaN, out of range or inconsistent.
    InvalidInput {
        field: String,
        value: f64,
        message: String,
    },
    /// The vehicle model rejected a condition or its parameters.
    Vehicle(VehicleError),
    /// No feasible point exists where one is needed (e.g. the envelope does not reach an
    /// energy level of the mission).
    Infeasible { what: String, message: String },
    /// Writing an output file failed.
    Output { path: String, message: String },
}

impl EnergyStateError {
    pub(crate) fn input(field: &str, value: f64, message: impl Into<String>) -> Self {
        EnergyStateError::InvalidInput {
            field: field.to_string(),
            value,
            message: message.into(),
        }
    }
    pub(crate) fn infeasible(what: &str, message: impl Into<String>) -> Self {
        EnergyStateError::Infeasible {
            what: what.to_string(),
            message: message.into(),
        }
    }
}

impl From<VehicleError> for EnergyStateError {
    fn from(e: VehicleError) -> Self {
        EnergyStateError::Vehicle(e)
    }
}

impl fmt::Display for EnergyStateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EnergyStateError::InvalidInput {
                field,
                value,
                message,
            } => write!(f, "invalid `{field}` = {value}: {message}"),
            EnergyStateError::Vehicle(e) => write!(f, "vehicle model: {e}"),
            EnergyStateError::Infeasible { what, message } => {
                write!(f, "{what} is infeasible: {message}")
            }
            EnergyStateError::Output { path, message } => {
                write!(f, "writing {path} failed: {message}")
            }
        }
    }
}

impl std::error::Error for EnergyStateError {}

/// Checks that `value` is finite, naming `field` otherwise.
pub(crate) fn require_finite(field: &str, value: f64) -> Result<(), EnergyStateError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(EnergyStateError::input(
            field,
            value,
            "must be a finite number (got NaN or infinity)",
        ))
    }
}
