//! Exact derivatives of an interval's end state by forward-mode differentiation of the
//! discretization (the frozen step sequence replayed on dual numbers).
//!
//! The differentiated inputs are `z = (x0, p, length)`, `nz = nx + np + 1`: the initial state,
//! the parameters (a shooting interval's controls) and the interval length (start time fixed).
//! For a free final time with a time-dependent right-hand side, scale time into the dynamics
//! (`dx/dtau = T f(tau T, x, p)`, T a parameter) so that T enters as a parameter.

use num_dual::{Dual2_64, Dual64, HyperDual64};

use crate::dense_matrix::DenseMatrix;
use crate::error::{IntegrationError, IntegrationErrorKind};
use crate::integrate::{check_inputs, integrate, Integration};
use crate::method::Method;
use crate::step_sequence::StepSequence;
use crate::system::{OdeSystem, Scalar};

/// End state and first derivatives of one interval.
#[derive(Clone, Debug, PartialEq)]
pub struct FirstOrderSensitivity {
    /// State at the end of the interval.
    pub x_end: Vec<f64>,
    /// `nx x nz` Jacobian of `x_end` with respect to `(x0, p, length)`.
    pub jacobian: DenseMatrix,
}

/// End state, first derivatives and the Hessian of a weighted sum of end-state components.
#[derive(Clone, Debug, PartialEq)]
pub struct SecondOrderSensitivity {
    /// State at the end of the interval.
    pub x_end: Vec<f64>,
    /// `nx x nz` Jacobian of `x_end` with respect to `(x0, p, length)`.
    pub jacobian: DenseMatrix,
    /// `nz x nz` symmetric Hessian of `sum_k w_k x_end_k` with respect to `(x0, p, length)`.
    pub weighted_hessian: DenseMatrix,
}

/// End state with first and second derivatives along one direction of `(x0, p, length)`.
#[derive(Clone, Debug, PartialEq)]
pub struct DirectionalSensitivity {
    /// State at the end of the interval.
    pub x_end: Vec<f64>,
    /// `J v`, first derivative of the end state along the direction v.
    pub first: Vec<f64>,
    /// `v' (d^2 x_end_k / dz^2) v` for each component k.
    pub second: Vec<f64>,
}

/// Seeds `(x0, p, length)` as dual numbers built by `seed(index, value)`.
fn seeded<D: Scalar>(
    x0: &[f64],
    p: &[f64],
    length: f64,
    seed: impl Fn(usize, f64) -> D,
) -> (Vec<D>, Vec<D>, D) {
    let nx = x0.len();
    let xs = x0.iter().enumerate().map(|(i, &v)| seed(i, v)).collect();
    let ps = p
        .iter()
        .enumerate()
        .map(|(i, &v)| seed(nx + i, v))
        .collect();
    let len = seed(nx + p.len(), length);
    (xs, ps, len)
}

/// Fails with `NonFinite` at the interval end when a derivative is NaN or infinite.
fn check_finite(values: &[f64], t_end: f64, x_end: &[f64]) -> Result<(), IntegrationError> {
    if values.iter().all(|v| v.is_finite()) {
        return Ok(());
    }
    Err(IntegrationError::new(
        IntegrationErrorKind::NonFinite,
        t_end,
        x_end.to_vec(),
    ))
}

fn check_selection(selected: &[bool], nz: usize) -> Result<(), IntegrationError> {
    if selected.len() == nz {
        Ok(())
    } else {
        Err(IntegrationError::invalid(format!(
            "selection has {} entries, expected nx + np + 1 = {nz}",
            selected.len()
        )))
    }
}

impl StepSequence {
    /// End state and Jacobian with respect to `(x0, p, length)`, one `Dual64` pass per column.
    pub fn first_order<S: OdeSystem>(
        &self,
        system: &S,
        t0: f64,
        length: f64,
        x0: &[f64],
        p: &[f64],
    ) -> Result<FirstOrderSensitivity, IntegrationError> {
        let all = vec![true; x0.len() + p.len() + 1];
        self.first_order_selected(system, t0, length, x0, p, &all)
    }

    /// Like [`first_order`](Self::first_order), differentiating only the inputs whose entry
    /// in `selected` (length `nz`) is true; the other Jacobian columns are zero. Saves one
    /// pass per input left out (a fixed interval length, a quadrature's zero start value).
    pub fn first_order_selected<S: OdeSystem>(
        &self,
        system: &S,
        t0: f64,
        length: f64,
        x0: &[f64],
        p: &[f64],
        selected: &[bool],
    ) -> Result<FirstOrderSensitivity, IntegrationError> {
        check_inputs(system, t0, length, x0, p)?;
        let nx = x0.len();
        let nz = nx + p.len() + 1;
        check_selection(selected, nz)?;
        let mut jacobian = DenseMatrix::zeros(nx, nz);
        let mut x_end = Vec::new();
        for j in (0..nz).filter(|&j| selected[j]) {
            let (xs, ps, len) = seeded(x0, p, length, |i, v| {
                Dual64::new(v, if i == j { 1.0 } else { 0.0 })
            });
            let end = self.propagate(system, t0, len, &xs, &ps)?;
            for (i, e) in end.iter().enumerate() {
                jacobian.set(i, j, e.eps);
            }
            x_end = end.iter().map(|e| e.re).collect();
        }
        if x_end.is_empty() {
            x_end = self.propagate(system, t0, length, x0, p)?;
        }
        check_finite(&jacobian.data, t0 + length, &x_end)?;
        Ok(FirstOrderSensitivity { x_end, jacobian })
    }

    /// End state, Jacobian and the Hessian of `sum_k weights_k x_end_k` with respect to
    /// `(x0, p, length)`: one `HyperDual64` pass per pair (a <= b) of inputs.
    pub fn second_order<S: OdeSystem>(
        &self,
        system: &S,
        t0: f64,
        length: f64,
        x0: &[f64],
        p: &[f64],
        weights: &[f64],
    ) -> Result<SecondOrderSensitivity, IntegrationError> {
        let all = vec![true; x0.len() + p.len() + 1];
        self.second_order_selected(system, t0, length, x0, p, weights, &all)
    }

    /// Like [`second_order`](Self::second_order), differentiating only the selected inputs
    /// (rows and columns of the others are zero): `m (m + 1)/2` passes for `m` selected.
    #[allow(clippy::too_many_arguments)]
    pub fn second_order_selected<S: OdeSystem>(
        &self,
        system: &S,
        t0: f64,
        length: f64,
        x0: &[f64],
        p: &[f64],
        weights: &[f64],
        selected: &[bool],
    ) -> Result<SecondOrderSensitivity, IntegrationError> {
        check_inputs(system, t0, length, x0, p)?;
        let nx = x0.len();
        if weights.len() != nx {
            return Err(IntegrationError::invalid(format!(
                "{} weights for {nx} states",
                weights.len()
            )));
        }
        let nz = nx + p.len() + 1;
        check_selection(selected, nz)?;
        let inputs: Vec<usize> = (0..nz).filter(|&j| selected[j]).collect();
        let mut jacobian = DenseMatrix::zeros(nx, nz);
        let mut hessian = DenseMatrix::zeros(nz, nz);
        let mut x_end = Vec::new();
        for (ia, &a) in inputs.iter().enumerate() {
            for &b in &inputs[ia..] {
                let (xs, ps, len) = seeded(x0, p, length, |i, v| {
                    let e1 = if i == a { 1.0 } else { 0.0 };
                    let e2 = if i == b { 1.0 } else { 0.0 };
                    HyperDual64::new(v, e1, e2, 0.0)
                });
                let end = self.propagate(system, t0, len, &xs, &ps)?;
                let mut h = 0.0;
                for (k, e) in end.iter().enumerate() {
                    h += weights[k] * e.eps1eps2;
                    if a == b {
                        jacobian.set(k, a, e.eps1);
                    }
                }
                x_end = end.iter().map(|e| e.re).collect();
                hessian.set(a, b, h);
                hessian.set(b, a, h);
            }
        }
        if x_end.is_empty() {
            x_end = self.propagate(system, t0, length, x0, p)?;
        }
        check_finite(&jacobian.data, t0 + length, &x_end)?;
        check_finite(&hessian.data, t0 + length, &x_end)?;
        Ok(SecondOrderSensitivity {
            x_end,
            jacobian,
            weighted_hessian: hessian,
        })
    }

    /// End state with first and second derivatives along `direction` (length `nz`), one
    /// `Dual2_64` pass.
    pub fn directional<S: OdeSystem>(
        &self,
        system: &S,
        t0: f64,
        length: f64,
        x0: &[f64],
        p: &[f64],
        direction: &[f64],
    ) -> Result<DirectionalSensitivity, IntegrationError> {
        check_inputs(system, t0, length, x0, p)?;
        let nz = x0.len() + p.len() + 1;
        if direction.len() != nz {
            return Err(IntegrationError::invalid(format!(
                "direction has {} components, expected nx + np + 1 = {nz}",
                direction.len()
            )));
        }
        let (xs, ps, len) = seeded(x0, p, length, |i, v| Dual2_64::new(v, direction[i], 0.0));
        let end = self.propagate(system, t0, len, &xs, &ps)?;
        Ok(DirectionalSensitivity {
            x_end: end.iter().map(|e| e.re).collect(),
            first: end.iter().map(|e| e.v1).collect(),
            second: end.iter().map(|e| e.v2).collect(),
        })
    }
}

/// Integrates the interval (choosing the steps) and returns the step sequence with the
/// first-order sensitivities of the map those steps define.
pub fn first_order_sensitivity<S: OdeSystem>(
    system: &S,
    method: &Method,
    t0: f64,
    length: f64,
    x0: &[f64],
    p: &[f64],
) -> Result<(Integration, FirstOrderSensitivity), IntegrationError> {
    let integration = integrate(system, method, t0, length, x0, p)?;
    let sensitivity = integration.steps.first_order(system, t0, length, x0, p)?;
    Ok((integration, sensitivity))
}

/// Integrates the interval and returns the step sequence with the second-order
/// sensitivities (Jacobian and weighted Hessian) of the map those steps define.
pub fn second_order_sensitivity<S: OdeSystem>(
    system: &S,
    method: &Method,
    t0: f64,
    length: f64,
    x0: &[f64],
    p: &[f64],
    weights: &[f64],
) -> Result<(Integration, SecondOrderSensitivity), IntegrationError> {
    let integration = integrate(system, method, t0, length, x0, p)?;
    let sensitivity = integration
        .steps
        .second_order(system, t0, length, x0, p, weights)?;
    Ok((integration, sensitivity))
}
