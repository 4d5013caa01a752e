//! Choice of integration method and its options.

use crate::tableau::{ButcherTableau, DOP853, DOPRI5, RK4};

/// Step-size control of the adaptive methods.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveOptions {
    /// Relative tolerance on each state component.
    pub rtol: f64,
    /// Absolute tolerance on each state component (state units).
    pub atol: f64,
    /// First trial step (time units); `None` picks one from the right-hand side (Hairer's rule).
    pub initial_step: Option<f64>,
    /// Smallest step allowed before failing with `StepSizeUnderflow` (time units).
    pub min_step: f64,
    /// Largest step allowed (time units); `f64::INFINITY` for no limit.
    pub max_step: f64,
    /// Most steps (accepted plus rejected) before failing with `TooManySteps`.
    pub max_steps: usize,
}

impl Default for AdaptiveOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-8,
            atol: 1e-10,
            initial_step: None,
            min_step: 1e-14,
            max_step: f64::INFINITY,
            max_steps: 100_000,
        }
    }
}

/// An integration method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Classical RK4 with `steps` equal steps over the interval.
    Rk4 {
        /// Number of equal steps (at least 1).
        steps: usize,
    },
    /// Dormand-Prince 5(4) with error control.
    Dopri5(AdaptiveOptions),
    /// DOP853 (order 8) with error control, for reference solutions.
    Dop853(AdaptiveOptions),
}

impl Method {
    /// The tableau the method steps with.
    pub fn tableau(&self) -> &'static ButcherTableau {
        match self {
            Method::Rk4 { .. } => &RK4,
            Method::Dopri5(_) => &DOPRI5,
            Method::Dop853(_) => &DOP853,
        }
    }
}
