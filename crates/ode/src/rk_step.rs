//! One explicit Runge-Kutta step, generic over the scalar.
//!
//! Time inside an interval is `t = t0 + length * s`, with `s` in [0, 1] the fraction of the
//! interval; a step covers the fraction `sigma`, so its size is `h = length * sigma`. The value
//! pass and every derivative pass compute times and steps by this same expression, which makes
//! the derivative passes differentiate exactly the map the value pass computed.

use crate::system::{OdeSystem, RhsError, Scalar};
use crate::tableau::ButcherTableau;

/// Buffers for the stages of one step (no allocation per step).
pub(crate) struct StageBuffers<D> {
    /// Stage derivatives k_i, stage-major (`stages * nx`).
    pub k: Vec<D>,
    /// Scratch for the state at which a stage is evaluated.
    pub stage_state: Vec<D>,
}

impl<D: Scalar> StageBuffers<D> {
    pub fn new(tableau: &ButcherTableau, nx: usize) -> Self {
        Self {
            k: vec![D::zero(); tableau.stages() * nx],
            stage_state: vec![D::zero(); nx],
        }
    }
}

/// Position of a step inside its interval.
#[derive(Clone, Copy, Debug)]
pub(crate) struct StepPosition {
    /// Fraction of the interval at the start of the step.
    pub s: f64,
    /// Fraction of the interval the step covers.
    pub sigma: f64,
}

/// Interval data shared by all steps.
pub(crate) struct IntervalData<'a, D> {
    pub t0: f64,
    pub length: D,
    /// The length carries no derivatives (not a differentiated input): steps are then
    /// scaled by its value, `k * h.re()`, which gives the same numbers as the product rule
    /// with a constant, `h * k`, without its derivative terms.
    pub fixed_length: bool,
    pub p: &'a [D],
}

impl<D: Scalar> IntervalData<'_, D> {
    /// `h * k` for a step of size `h`.
    #[inline]
    fn step_times(&self, h: D, k: D) -> D {
        if self.fixed_length {
            k * h.re()
        } else {
            h * k
        }
    }
}

impl<D: Scalar> IntervalData<'_, D> {
    /// Time at fraction `s` of the interval.
    pub fn time_at(&self, s: f64) -> D {
        self.length * s + self.t0
    }
}

/// Evaluates stages `first..last` of `tableau` for a step from `x`. Stage 0 must already be in
/// `buf.k[0..nx]` when `first` is 1 (first-same-as-last reuse).
pub(crate) fn evaluate_stages<S: OdeSystem, D: Scalar>(
    system: &S,
    tableau: &ButcherTableau,
    interval: &IntervalData<'_, D>,
    position: StepPosition,
    x: &[D],
    stages: std::ops::Range<usize>,
    buf: &mut StageBuffers<D>,
) -> Result<(), RhsError> {
    let nx = x.len();
    let h = interval.length * position.sigma;
    for i in stages {
        let row = tableau.a_row(i);
        for (m, xs) in buf.stage_state.iter_mut().enumerate() {
            let mut acc = D::zero();
            for (j, &aij) in row.iter().enumerate() {
                if aij != 0.0 {
                    acc += buf.k[j * nx + m] * aij;
                }
            }
            *xs = x[m] + interval.step_times(h, acc);
        }
        let t = interval.time_at(position.s + tableau.c[i] * position.sigma);
        let k_i = &mut buf.k[i * nx..(i + 1) * nx];
        system.rhs(t, &buf.stage_state, interval.p, k_i)?;
    }
    Ok(())
}

/// Writes the step's new state `x + h * sum b_i k_i` into `x_new`.
pub(crate) fn combine_solution<D: Scalar>(
    tableau: &ButcherTableau,
    interval: &IntervalData<'_, D>,
    position: StepPosition,
    x: &[D],
    buf: &StageBuffers<D>,
    x_new: &mut [D],
) {
    let nx = x.len();
    let h = interval.length * position.sigma;
    for m in 0..nx {
        let mut acc = D::zero();
        for (j, &bj) in tableau.b[..tableau.solution_stages()].iter().enumerate() {
            if bj != 0.0 {
                acc += buf.k[j * nx + m] * bj;
            }
        }
        x_new[m] = x[m] + interval.step_times(h, acc);
    }
}

/// True when every value part is finite.
pub(crate) fn all_finite<D: Scalar>(x: &[D]) -> bool {
    x.iter().all(|v| v.re().is_finite())
}

/// Value parts of a state.
pub(crate) fn values<D: Scalar>(x: &[D]) -> Vec<f64> {
    x.iter().map(|v| v.re()).collect()
}
