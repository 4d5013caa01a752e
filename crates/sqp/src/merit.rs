//! Constraint violation measures and the l1 exact-penalty merit function
//! phi(x; mu) = f(x) + mu * sum_i dist(c_i(x), [c_L_i, c_U_i]).

use crate::problem::NlpStructure;

/// Distance of `value` to the interval [lower, upper] (0 inside).
pub(crate) fn interval_distance(value: f64, lower: f64, upper: f64) -> f64 {
    if value < lower {
        lower - value
    } else if value > upper {
        value - upper
    } else {
        0.0
    }
}

/// l1 norm of the constraint violation of the values `c`.
pub(crate) fn violation_l1(structure: &NlpStructure, c: &[f64]) -> f64 {
    c.iter()
        .zip(&structure.constraint_lower)
        .zip(&structure.constraint_upper)
        .map(|((&v, &l), &u)| interval_distance(v, l, u))
        .sum()
}

/// Max-norm of the constraint violation of the values `c`.
pub(crate) fn violation_max(structure: &NlpStructure, c: &[f64]) -> f64 {
    c.iter()
        .zip(&structure.constraint_lower)
        .zip(&structure.constraint_upper)
        .map(|((&v, &l), &u)| interval_distance(v, l, u))
        .fold(0.0, f64::max)
}

/// The l1 merit value f + mu * violation.
pub(crate) fn merit(objective: f64, penalty: f64, violation: f64) -> f64 {
    objective + penalty * violation
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_is_zero_inside_and_linear_outside() {
        assert_eq!(interval_distance(0.5, 0.0, 1.0), 0.0);
        assert_eq!(interval_distance(-2.0, 0.0, 1.0), 2.0);
        assert_eq!(interval_distance(3.0, 0.0, 1.0), 2.0);
        assert_eq!(
            interval_distance(3.0, f64::NEG_INFINITY, f64::INFINITY),
            0.0
        );
    }
}
