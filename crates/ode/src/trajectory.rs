//! Dense output: the state sampled at requested times inside an interval.
//!
//! The interval is integrated with the chosen method; between accepted steps the state is
//! interpolated by the cubic Hermite polynomial through the step-end states and their
//! derivatives (local error O(h^4), the same order as RK4; for plots and path-constraint
//! checks, take steps fine enough for the purpose).

use crate::error::IntegrationError;
use crate::integrate::integrate;
use crate::method::Method;
use crate::system::OdeSystem;

/// States at sample times.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// Sample times (system time unit), as requested.
    pub times: Vec<f64>,
    /// `states[i]` is the state at `times[i]`.
    pub states: Vec<Vec<f64>>,
}

/// Integrates over `[t0, t0 + length]` and samples the state at `times` (each inside the
/// interval, in any order).
pub fn sample_trajectory<S: OdeSystem>(
    system: &S,
    method: &Method,
    t0: f64,
    length: f64,
    x0: &[f64],
    p: &[f64],
    times: &[f64],
) -> Result<Trajectory, IntegrationError> {
    let (lo, hi) = if length >= 0.0 {
        (t0, t0 + length)
    } else {
        (t0 + length, t0)
    };
    let tol = 1e-12 * (1.0 + lo.abs().max(hi.abs()));
    if let Some(&t) = times.iter().find(|&&t| !(t >= lo - tol && t <= hi + tol)) {
        return Err(IntegrationError::invalid(format!(
            "sample time {t} lies outside the interval [{lo}, {hi}]"
        )));
    }
    let integration = integrate(system, method, t0, length, x0, p)?;
    let nx = x0.len();
    // Step-end fractions, states and derivatives.
    let mut fractions = vec![0.0];
    let mut states = vec![x0.to_vec()];
    let mut x = x0.to_vec();
    integration
        .steps
        .propagate_with(system, t0, length, &mut x, p, |s, xs| {
            fractions.push(s);
            states.push(xs.to_vec());
        })?;
    let mut slopes = Vec::with_capacity(states.len());
    for (s, xs) in fractions.iter().zip(&states) {
        let mut f = vec![0.0; nx];
        system.rhs(t0 + length * s, xs, p, &mut f).map_err(|e| {
            IntegrationError::new(
                crate::error::IntegrationErrorKind::Rhs(e.0),
                t0 + length * s,
                xs.clone(),
            )
        })?;
        slopes.push(f);
    }
    let samples = times
        .iter()
        .map(|&t| {
            let s = if length == 0.0 {
                0.0
            } else {
                ((t - t0) / length).clamp(0.0, 1.0)
            };
            hermite(&fractions, &states, &slopes, length, s)
        })
        .collect();
    Ok(Trajectory {
        times: times.to_vec(),
        states: samples,
    })
}

/// Cubic Hermite interpolation at interval fraction `s`.
fn hermite(
    fractions: &[f64],
    states: &[Vec<f64>],
    slopes: &[Vec<f64>],
    length: f64,
    s: f64,
) -> Vec<f64> {
    if fractions.len() == 1 {
        return states[0].clone();
    }
    let i = match fractions.iter().rposition(|&f| f <= s) {
        Some(i) if i + 1 < fractions.len() => i,
        _ => fractions.len() - 2,
    };
    let h = (fractions[i + 1] - fractions[i]) * length;
    let theta = (s - fractions[i]) / (fractions[i + 1] - fractions[i]);
    let (t2, t3) = (theta * theta, theta * theta * theta);
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = t3 - 2.0 * t2 + theta;
    let h01 = -2.0 * t3 + 3.0 * t2;
    let h11 = t3 - t2;
    (0..states[i].len())
        .map(|m| {
            h00 * states[i][m]
                + h10 * h * slopes[i][m]
                + h01 * states[i + 1][m]
                + h11 * h * slopes[i + 1][m]
        })
        .collect()
}
