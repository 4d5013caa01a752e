//! Value integration of one interval with the chosen method.

use crate::adaptive::{integrate_adaptive, StepStatistics};
use crate::error::IntegrationError;
use crate::method::Method;
use crate::step_sequence::StepSequence;
use crate::system::OdeSystem;
use crate::tableau::RK4;

/// The end state of an interval and the steps that produced it.
#[derive(Clone, Debug, PartialEq)]
pub struct Integration {
    /// State at `t0 + length`.
    pub x_end: Vec<f64>,
    /// The accepted steps, reusable for exact derivatives of the same map.
    pub steps: StepSequence,
    /// Step and evaluation counts.
    pub statistics: StepStatistics,
}

/// Integrates `dx/dt = f(t, x, p)` from `x0` over `[t0, t0 + length]` (`length` may be
/// negative for backward integration, or zero).
pub fn integrate<S: OdeSystem>(
    system: &S,
    method: &Method,
    t0: f64,
    length: f64,
    x0: &[f64],
    p: &[f64],
) -> Result<Integration, IntegrationError> {
    check_inputs(system, t0, length, x0, p)?;
    match method {
        Method::Rk4 { steps } => {
            if *steps == 0 {
                return Err(IntegrationError::invalid("Rk4 needs steps >= 1"));
            }
            let sequence = StepSequence::uniform(&RK4, *steps);
            let x_end = sequence.propagate(system, t0, length, x0, p)?;
            let statistics = StepStatistics {
                accepted: *steps,
                rejected: 0,
                rhs_evaluations: 4 * steps,
            };
            Ok(Integration {
                x_end,
                steps: sequence,
                statistics,
            })
        }
        Method::Dopri5(options) | Method::Dop853(options) => {
            let mut x = x0.to_vec();
            let (steps, statistics) =
                integrate_adaptive(system, method.tableau(), options, t0, length, &mut x, p)?;
            Ok(Integration {
                x_end: x,
                steps,
                statistics,
            })
        }
    }
}

/// Checks dimensions and finiteness of the inputs of an interval.
pub(crate) fn check_inputs<S: OdeSystem>(
    system: &S,
    t0: f64,
    length: f64,
    x0: &[f64],
    p: &[f64],
) -> Result<(), IntegrationError> {
    if x0.len() != system.state_dim() {
        return Err(IntegrationError::invalid(format!(
            "initial state has {} components, the system has {} states",
            x0.len(),
            system.state_dim()
        )));
    }
    if p.len() != system.parameter_dim() {
        return Err(IntegrationError::invalid(format!(
            "parameter vector has {} components, the system has {} parameters",
            p.len(),
            system.parameter_dim()
        )));
    }
    if !t0.is_finite() || !length.is_finite() {
        return Err(IntegrationError::invalid(format!(
            "t0 = {t0} and length = {length} must be finite"
        )));
    }
    if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
        return Err(IntegrationError::invalid(format!(
            "initial state component {i} is {}",
            x0[i]
        )));
    }
    if let Some(i) = p.iter().position(|v| !v.is_finite()) {
        return Err(IntegrationError::invalid(format!(
            "parameter {i} is {}",
            p[i]
        )));
    }
    Ok(())
}
