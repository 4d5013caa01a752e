//! Errors of the vehicle model: invalid parameters and evaluation outside the model's validity.

use std::fmt;

/// Why a vehicle quantity could not be computed. Every variant names the offending field or
/// input and says what range is valid, so a caller can fix the input instead of getting NaN.
#[derive(Clone, Debug, PartialEq)]
pub enum VehicleError {
    /// A parameter of [`crate::VehicleParameters`] is invalid (`field`, the problem, the fix).
    InvalidParameter { field: String, message: String },
    /// A flight-condition or control input is NaN/infinite or outside the validity range.
    InputOutOfRange {
        input: String,
        value: f64,
        message: String,
    },
    /// A gas-dynamic relation has no solution at this condition (e.g. detached shock, inlet
    /// unstart), with a description of where.
    NoSolution { relation: String, message: String },
    /// The parameter file could not be read or parsed.
    ParameterFile { path: String, message: String },
}

impl VehicleError {
    pub(crate) fn param(field: &str, message: impl Into<String>) -> Self {
        VehicleError::InvalidParameter {
            field: field.to_string(),
            message: message.into(),
        }
    }
    pub(crate) fn input(input: &str, value: f64, message: impl Into<String>) -> Self {
        VehicleError::InputOutOfRange {
            input: input.to_string(),
            value,
            message: message.into(),
        }
    }
    pub(crate) fn no_solution(relation: &str, message: impl Into<String>) -> Self {
        VehicleError::NoSolution {
            relation: relation.to_string(),
            message: message.into(),
        }
    }
}

impl fmt::Display for VehicleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            VehicleError::InvalidParameter { field, message } => {
                write!(f, "invalid vehicle parameter `{field}`: {message}")
            }
            VehicleError::InputOutOfRange {
                input,
                value,
                message,
            } => {
                write!(
                    f,
                    "input `{input}` = {value} is outside the model's validity: {message}"
                )
            }
            VehicleError::NoSolution { relation, message } => {
                write!(f, "{relation} has no solution: {message}")
            }
            VehicleError::ParameterFile { path, message } => {
                write!(f, "vehicle parameter file {path}: {message}")
            }
        }
    }
}

impl std::error::Error for VehicleError {}

/// Checks that `value` is finite, naming `input` otherwise.
pub(crate) fn require_finite(input: &str, value: f64) -> Result<(), VehicleError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(VehicleError::input(
            input,
            value,
            "must be a finite number (got NaN or infinity)",
        ))
    }
}
