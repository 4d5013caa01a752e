//! The line-search filter of Waechter & Biegler (2005, 2006; IPOPT's globalization), in its
//! SQP form: a trial point is accepted when it sufficiently reduces the constraint violation
//! theta or the objective phi relative to the current iterate, and is not dominated by the
//! pairs (theta, phi) stored in the filter. Near feasibility, when the step is a descent
//! direction for phi (the switching condition), an Armijo decrease of phi is asked instead
//! and the filter is not augmented (an "f-type" step).
//!
//! Constants are IPOPT's defaults (Waechter & Biegler 2006, Sect. 2.3 and 3.9).

/// Margin on theta when a pair enters the filter or a trial is compared with the current
/// iterate (gamma_theta).
const GAMMA_THETA: f64 = 1e-5;
/// Margin on phi, relative to theta (gamma_phi).
const GAMMA_PHI: f64 = 1e-8;
/// Switching-condition constants delta, s_theta, s_phi.
const SWITCH_DELTA: f64 = 1.0;
const SWITCH_S_THETA: f64 = 1.1;
const SWITCH_S_PHI: f64 = 2.3;
/// Safety factor of the smallest step length (gamma_alpha).
const GAMMA_ALPHA: f64 = 0.05;
/// theta_max = THETA_MAX_FACTOR * max(1, theta_0); theta_min = THETA_MIN_FACTOR * max(1, theta_0).
/// IPOPT uses 1e4 for theta_max. Here the QP steps on regularized stages can be long (|d| of
/// several hundred scaled units on orbit raising), and a trial may not leave the violation
/// level max(1, theta_0) of the start. Measured over the benchmark files at three N each and
/// the SSTO files at N = 50 and 100 (SQP iterations summed): 1e4 -> 1037, 2 -> 878, 1 -> 841,
/// the merit line search 936 (docs/sqp.md).
const THETA_MAX_FACTOR: f64 = 1.0;
const THETA_MIN_FACTOR: f64 = 1e-4;

/// How a trial point was judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Acceptance {
    /// Armijo decrease of phi under the switching condition: the filter is not augmented.
    FType,
    /// Sufficient decrease of theta or phi: the current iterate enters the filter.
    ThetaType,
    /// Dominated by the filter or not sufficiently better than the current iterate.
    Rejected,
}

/// The filter: forbidden pairs (theta, phi), each already shifted by its margins.
#[derive(Debug, Clone)]
pub(crate) struct Filter {
    entries: Vec<(f64, f64)>,
    theta_max: f64,
    theta_min: f64,
    armijo: f64,
}

impl Filter {
    /// An empty filter for a solve whose first iterate has violation `theta0`; `armijo` is
    /// the Armijo constant eta_phi of the f-type steps.
    pub(crate) fn new(theta0: f64, armijo: f64) -> Self {
        let scale = theta0.max(1.0);
        Filter {
            entries: Vec::new(),
            theta_max: THETA_MAX_FACTOR * scale,
            theta_min: THETA_MIN_FACTOR * scale,
            armijo,
        }
    }

    /// Number of stored pairs.
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.entries.len()
    }

    /// True when (theta, phi) is not dominated by a stored pair and theta <= theta_max.
    pub(crate) fn admits(&self, theta: f64, phi: f64) -> bool {
        theta.is_finite()
            && phi.is_finite()
            && theta <= self.theta_max
            && self.entries.iter().all(|&(t, p)| theta < t || phi < p)
    }

    /// Adds the current iterate (theta, phi) with its margins and drops the pairs it dominates.
    pub(crate) fn augment(&mut self, theta: f64, phi: f64) {
        let t = (1.0 - GAMMA_THETA) * theta;
        let p = phi - GAMMA_PHI * theta;
        self.entries.retain(|&(tj, pj)| tj < t || pj < p);
        self.entries.push((t, p));
    }

    /// Drops the pairs that would reject (theta, phi): used after a fallback step taken by
    /// the merit line search, so that the filter does not block the new iterate.
    pub(crate) fn release(&mut self, theta: f64, phi: f64) {
        self.entries.retain(|&(tj, pj)| theta < tj || phi < pj);
    }

    /// The switching condition at step length `alpha` for the directional derivative
    /// `slope` = grad phi' d at an iterate of violation `theta`.
    fn switching(slope: f64, alpha: f64, theta: f64) -> bool {
        slope < 0.0
            && alpha * (-slope).powf(SWITCH_S_PHI) > SWITCH_DELTA * theta.powf(SWITCH_S_THETA)
    }

    /// Judges the trial (theta_t, phi_t) at step length `alpha` from the iterate
    /// (theta, phi) whose step has objective slope `slope`.
    pub(crate) fn judge(
        &self,
        (theta, phi): (f64, f64),
        slope: f64,
        alpha: f64,
        (theta_t, phi_t): (f64, f64),
    ) -> Acceptance {
        if !self.admits(theta_t, phi_t) {
            return Acceptance::Rejected;
        }
        let slack = 1e-14 * phi.abs().max(1.0);
        if theta <= self.theta_min && Self::switching(slope, alpha, theta) {
            if phi_t <= phi + self.armijo * alpha * slope + slack {
                Acceptance::FType
            } else {
                Acceptance::Rejected
            }
        } else if theta_t <= (1.0 - GAMMA_THETA) * theta || phi_t <= phi - GAMMA_PHI * theta + slack
        {
            Acceptance::ThetaType
        } else {
            Acceptance::Rejected
        }
    }

    /// The smallest step length worth trying from an iterate of violation `theta` with
    /// objective slope `slope` (Waechter & Biegler 2006, Eq. (23)); below it the filter
    /// search gives up.
    pub(crate) fn min_step(&self, theta: f64, slope: f64) -> f64 {
        let bound = if slope < 0.0 {
            let mut b = GAMMA_THETA.min(GAMMA_PHI * theta / -slope);
            if theta <= self.theta_min {
                b = b.min(SWITCH_DELTA * theta.powf(SWITCH_S_THETA) / (-slope).powf(SWITCH_S_PHI));
            }
            b
        } else {
            GAMMA_THETA
        };
        GAMMA_ALPHA * bound
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dominated_pairs_are_rejected_and_others_admitted() {
        // theta_0 = 3: theta_max = 3
        let mut f = Filter::new(3.0, 1e-4);
        f.augment(1.0, 5.0);
        // stored pair: (1 - 1e-5, 5 - 1e-8)
        assert!(!f.admits(1.0, 5.0));
        assert!(!f.admits(2.0, 6.0));
        assert!(
            f.admits(0.5, 6.0),
            "less violation admits a larger objective"
        );
        assert!(
            f.admits(2.0, 4.0),
            "a lower objective admits more violation"
        );
        assert!(
            !f.admits(3.5, -1e9),
            "theta above theta_max = max(1, theta_0)"
        );
    }

    #[test]
    fn augmenting_drops_dominated_pairs() {
        let mut f = Filter::new(5.0, 1e-4);
        f.augment(2.0, 5.0);
        f.augment(3.0, 1.0);
        assert_eq!(f.len(), 2);
        // (1, 0) dominates both: it replaces them
        f.augment(1.0, 0.0);
        assert_eq!(f.len(), 1);
    }

    #[test]
    fn near_feasible_descent_steps_need_armijo_decrease() {
        let f = Filter::new(1.0, 1e-4);
        // theta = 0 <= theta_min, slope -1: switching condition holds
        let current = (0.0, 10.0);
        assert_eq!(f.judge(current, -1.0, 1.0, (0.0, 9.0)), Acceptance::FType);
        // an increase of phi with theta still 0 fails Armijo
        assert_eq!(
            f.judge(current, -1.0, 1.0, (0.0, 10.5)),
            Acceptance::Rejected
        );
        // far from feasibility the theta/phi margins decide
        let infeasible = (0.5, 10.0);
        assert_eq!(
            f.judge(infeasible, -1.0, 1.0, (0.1, 10.5)),
            Acceptance::ThetaType
        );
        assert_eq!(
            f.judge(infeasible, -1.0, 1.0, (0.6, 10.5)),
            Acceptance::Rejected
        );
    }

    /// alpha_min of Waechter & Biegler (2006), Eq. (23), with IPOPT's published defaults
    /// (alpha_min_frac 0.05, gamma_theta 1e-5, gamma_phi 1e-8, delta 1, s_theta 1.1,
    /// s_phi 2.3), worked by hand: theta_0 = 1 gives theta_min = 1e-4.
    #[test]
    fn min_step_is_the_published_alpha_min() {
        let f = Filter::new(1.0, 1e-4);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b;
        // an uphill direction: 0.05 * 1e-5
        assert!(close(f.min_step(1.0, 1.0), 5e-7));
        // theta above theta_min: 0.05 * min(1e-5, 1e-8 * 1e-2 / 1)
        assert!(close(f.min_step(1e-2, -1.0), 5e-12));
        // theta below theta_min: 0.05 * min(1e-5, 1e-8 * 1e-6, 1e-6^1.1 / 1)
        assert!(close(f.min_step(1e-6, -1.0), 5e-16));
        // a nearly flat descent: 0.05 * min(1e-5, 1e-8 * 1e-6 / 1e-9, 1e-6^1.1 / 1e-9^2.3)
        assert!(close(f.min_step(1e-6, -1e-9), 5e-7));
    }
}
