//! Integration errors: each names the time and the state where it happened.

use std::fmt;

/// What went wrong in an integration.
#[derive(Clone, Debug, PartialEq)]
pub enum IntegrationErrorKind {
    /// A state, stage derivative or sensitivity became NaN or infinite.
    NonFinite,
    /// The adaptive step size fell below `h_min` (the problem is stiff or singular here).
    StepSizeUnderflow {
        /// The rejected step size (s, or the system's time unit).
        step: f64,
    },
    /// More than `max_steps` steps were needed.
    TooManySteps {
        /// The limit that was reached.
        max_steps: usize,
    },
    /// The right-hand side reported an error.
    Rhs(String),
    /// The call itself was malformed (dimensions, tolerances, non-finite inputs).
    InvalidInput(String),
}

/// An integration failure at time `time` with state `state` (value parts only).
#[derive(Clone, Debug, PartialEq)]
pub struct IntegrationError {
    /// What happened.
    pub kind: IntegrationErrorKind,
    /// The time of the last good state (system time unit).
    pub time: f64,
    /// The last good state.
    pub state: Vec<f64>,
}

impl IntegrationError {
    pub(crate) fn new(kind: IntegrationErrorKind, time: f64, state: Vec<f64>) -> Self {
        Self { kind, time, state }
    }

    pub(crate) fn invalid(message: impl Into<String>) -> Self {
        Self::new(
            IntegrationErrorKind::InvalidInput(message.into()),
            f64::NAN,
            Vec::new(),
        )
    }
}

impl fmt::Display for IntegrationErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IntegrationErrorKind::InvalidInput(m) => write!(f, "invalid integration input: {m}"),
            IntegrationErrorKind::NonFinite => write!(f, "non-finite state or derivative"),
            IntegrationErrorKind::StepSizeUnderflow { step } => {
                write!(f, "step size {step:e} fell below the minimum step size")
            }
            IntegrationErrorKind::TooManySteps { max_steps } => {
                write!(f, "more than {max_steps} steps needed")
            }
            IntegrationErrorKind::Rhs(m) => write!(f, "right-hand side failed: {m}"),
        }
    }
}

impl fmt::Display for IntegrationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.kind)?;
        if matches!(self.kind, IntegrationErrorKind::InvalidInput(_)) {
            return Ok(());
        }
        write!(f, " at t = {} with state {:?}", self.time, self.state)
    }
}

impl std::error::Error for IntegrationError {}
