//! A frozen step sequence and its replay on any scalar type.

use crate::error::{IntegrationError, IntegrationErrorKind};
use crate::rk_step::{
    all_finite, combine_solution, evaluate_stages, values, IntervalData, StageBuffers, StepPosition,
};
use crate::system::{OdeSystem, Scalar};
use crate::tableau::ButcherTableau;

/// The steps of one integrated interval, as fractions of the interval length, with the
/// tableau that took them. Replaying it on dual numbers differentiates exactly the map the
/// value pass computed (internal numerical differentiation, Bock 1981): the step sequence does
/// not depend on the differentiated inputs, except through the interval length, which scales
/// every step.
#[derive(Clone, Debug, PartialEq)]
pub struct StepSequence {
    /// The Runge-Kutta tableau.
    pub tableau: &'static ButcherTableau,
    /// Step fractions sigma_i (each step is `h_i = sigma_i * length`), summing to 1.
    pub fractions: Vec<f64>,
}

impl StepSequence {
    /// `steps` equal steps (fixed-step methods).
    pub fn uniform(tableau: &'static ButcherTableau, steps: usize) -> Self {
        let sigma = 1.0 / steps as f64;
        Self {
            tableau,
            fractions: vec![sigma; steps],
        }
    }

    /// Number of steps.
    pub fn len(&self) -> usize {
        self.fractions.len()
    }

    /// True when there are no steps (zero-length interval).
    pub fn is_empty(&self) -> bool {
        self.fractions.is_empty()
    }

    /// Start fractions of the steps followed by 1 (step boundaries in [0, 1]).
    pub fn boundaries(&self) -> Vec<f64> {
        let mut s = 0.0;
        let mut out = Vec::with_capacity(self.fractions.len() + 1);
        out.push(0.0);
        for (i, &sigma) in self.fractions.iter().enumerate() {
            s = if i + 1 == self.fractions.len() {
                1.0
            } else {
                s + sigma
            };
            out.push(s);
        }
        out
    }

    /// Replays the steps from `x0` with parameters `p` over `[t0, t0 + length]` and returns
    /// the end state. Generic over the scalar: `f64` for values, dual numbers for derivatives
    /// with respect to whatever `x0`, `p` and `length` carry.
    pub fn propagate<S: OdeSystem, D: Scalar>(
        &self,
        system: &S,
        t0: f64,
        length: D,
        x0: &[D],
        p: &[D],
    ) -> Result<Vec<D>, IntegrationError> {
        let interval = IntervalData {
            t0,
            length,
            fixed_length: false,
            p,
        };
        self.end_state(system, &interval, x0)
    }

    /// As [`Self::propagate`] for a length that is not differentiated: the derivative passes
    /// then scale each step by the length's value instead of applying the product rule to a
    /// constant (the same numbers, fewer operations; a fixed final time).
    pub fn propagate_fixed_length<S: OdeSystem, D: Scalar>(
        &self,
        system: &S,
        t0: f64,
        length: f64,
        x0: &[D],
        p: &[D],
    ) -> Result<Vec<D>, IntegrationError> {
        let interval = IntervalData {
            t0,
            length: D::from(length),
            fixed_length: true,
            p,
        };
        self.end_state(system, &interval, x0)
    }

    /// The state at the end of the steps from `x0`.
    fn end_state<S: OdeSystem, D: Scalar>(
        &self,
        system: &S,
        interval: &IntervalData<'_, D>,
        x0: &[D],
    ) -> Result<Vec<D>, IntegrationError> {
        let mut x = x0.to_vec();
        self.replay(system, interval, &mut x, |_, _| {})?;
        Ok(x)
    }

    /// Replays the steps in place on `x`, calling `at_step_end(s, x)` after each step with the
    /// interval fraction `s` reached.
    pub fn propagate_with<S: OdeSystem, D: Scalar>(
        &self,
        system: &S,
        t0: f64,
        length: D,
        x: &mut [D],
        p: &[D],
        at_step_end: impl FnMut(f64, &[D]),
    ) -> Result<(), IntegrationError> {
        let interval = IntervalData {
            t0,
            length,
            fixed_length: false,
            p,
        };
        self.replay(system, &interval, x, at_step_end)
    }

    fn replay<S: OdeSystem, D: Scalar>(
        &self,
        system: &S,
        interval: &IntervalData<'_, D>,
        x: &mut [D],
        mut at_step_end: impl FnMut(f64, &[D]),
    ) -> Result<(), IntegrationError> {
        let tableau = self.tableau;
        let nx = x.len();
        let mut buf = StageBuffers::new(tableau, nx);
        let mut x_new = vec![D::zero(); nx];
        let boundaries = self.boundaries();
        for (i, &sigma) in self.fractions.iter().enumerate() {
            let position = StepPosition {
                s: boundaries[i],
                sigma,
            };
            let fail = |kind, x: &[D]| {
                IntegrationError::new(kind, interval.time_at(position.s).re(), values(x))
            };
            evaluate_stages(
                system,
                tableau,
                interval,
                position,
                x,
                0..tableau.solution_stages(),
                &mut buf,
            )
            .map_err(|e| fail(IntegrationErrorKind::Rhs(e.0), x))?;
            if !all_finite(&buf.k) {
                return Err(fail(IntegrationErrorKind::NonFinite, x));
            }
            combine_solution(tableau, interval, position, x, &buf, &mut x_new);
            if !all_finite(&x_new) {
                return Err(fail(IntegrationErrorKind::NonFinite, x));
            }
            x.copy_from_slice(&x_new);
            at_step_end(boundaries[i + 1], x);
        }
        Ok(())
    }
}
