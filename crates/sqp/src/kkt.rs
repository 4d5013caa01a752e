//! Scaled KKT errors (IPOPT-style scaling of the dual quantities).

use crate::merit::violation_max;
use crate::problem::{is_finite_bound, NlpStructure};
use crate::result::KktErrors;

/// Multiplier scaling threshold s_max of the stationarity and complementarity errors.
pub(crate) const MULTIPLIER_SCALE_MAX: f64 = 100.0;

/// KKT errors at (x, lambda, nu) given g = grad f(x), c = c(x) and the Jacobian values.
#[allow(clippy::too_many_arguments)]
pub(crate) fn kkt_errors(
    structure: &NlpStructure,
    x: &[f64],
    gradient: &[f64],
    constraints: &[f64],
    jacobian: &[f64],
    multipliers: &[f64],
    bound_multipliers: &[f64],
) -> KktErrors {
    let n = structure.variables;
    let m = structure.constraints();
    let mut residual: Vec<f64> = gradient
        .iter()
        .zip(bound_multipliers)
        .map(|(g, nu)| g + nu)
        .collect();
    for (k, &(i, j)) in structure.jacobian_pattern.iter().enumerate() {
        residual[j] += jacobian[k] * multipliers[i];
    }
    let norm1: f64 = multipliers
        .iter()
        .chain(bound_multipliers)
        .map(|v| v.abs())
        .sum();
    let count = (n + m).max(1) as f64;
    let scale = (MULTIPLIER_SCALE_MAX.max(norm1 / count)) / MULTIPLIER_SCALE_MAX;
    let stationarity = residual.iter().fold(0.0f64, |a, r| a.max(r.abs())) / scale;

    let mut complementarity = 0.0f64;
    let mut pair = |value: f64, lower: f64, upper: f64, mult: f64| {
        if lower == upper {
            return;
        }
        let term = if mult > 0.0 {
            if is_finite_bound(upper) {
                mult * (upper - value).abs()
            } else {
                mult
            }
        } else if mult < 0.0 {
            if is_finite_bound(lower) {
                -mult * (value - lower).abs()
            } else {
                -mult
            }
        } else {
            0.0
        };
        complementarity = complementarity.max(term);
    };
    for i in 0..m {
        pair(
            constraints[i],
            structure.constraint_lower[i],
            structure.constraint_upper[i],
            multipliers[i],
        );
    }
    for j in 0..n {
        pair(
            x[j],
            structure.variable_lower[j],
            structure.variable_upper[j],
            bound_multipliers[j],
        );
    }
    KktErrors {
        primal_infeasibility: violation_max(structure, constraints),
        stationarity,
        complementarity: complementarity / scale,
    }
}
