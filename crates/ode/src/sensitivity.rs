//! Exact derivatives of an interval's end state by forward-mode differentiation of the
//! discretization (the frozen step sequence replayed on dual numbers).
//!
//! The differentiated inputs are `z = (x0, p, length)`, `nz = nx + np + 1`: the initial state,
//! the parameters (a shooting interval's controls) and the interval length (start time fixed).
//! For a free final time with a time-dependent right-hand side, scale time into the dynamics
//! (`dx/dtau = T f(tau T, x, p)`, T a parameter) so that T enters as a parameter.

use num_dual::{Dual2_64, Dual64, DualSVec64, HyperDual64};

use crate::second_order_dual::SecondOrderDual;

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

/// End state, first derivatives and the Hessian of every end-state component: the
/// second-order sensitivity before it is weighted.
#[derive(Clone, Debug, PartialEq)]
pub struct SecondOrderTensor {
    /// State at the end of the interval.
    pub x_end: Vec<f64>,
    /// `nx x nz` Jacobian of `x_end` with respect to `(x0, p, length)`.
    pub jacobian: DenseMatrix,
    /// `nx` symmetric `nz x nz` Hessians, `d^2 x_end_k / dz^2`.
    pub hessians: Vec<DenseMatrix>,
}

impl SecondOrderTensor {
    /// The Hessian of `sum_k weights_k x_end_k` (`weights` of length nx).
    pub fn weighted_hessian(&self, weights: &[f64]) -> DenseMatrix {
        let nz = self.jacobian.cols;
        let mut h = DenseMatrix::zeros(nz, nz);
        for (w, hk) in weights.iter().zip(&self.hessians) {
            if *w != 0.0 {
                for (v, e) in h.data.iter_mut().zip(&hk.data) {
                    *v += w * e;
                }
            }
        }
        h
    }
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

/// Largest number of selected inputs differentiated by one vector second-order pass.
pub const MAX_VECTOR_INPUTS: usize = 12;

/// The inputs of one pass over the selected inputs (first or second order).
#[derive(Clone, Copy)]
struct PassArgs<'a> {
    t0: f64,
    length: f64,
    x0: &'a [f64],
    p: &'a [f64],
    inputs: &'a [usize],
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

/// Checks the inputs of an integration and a selection of the columns `(x0, p, length)`
/// (one flag per column); the indices of the selected columns.
fn selected_inputs<S: OdeSystem>(
    system: &S,
    t0: f64,
    length: f64,
    x0: &[f64],
    p: &[f64],
    selected: &[bool],
) -> Result<Vec<usize>, IntegrationError> {
    check_inputs(system, t0, length, x0, p)?;
    let nz = x0.len() + p.len() + 1;
    if selected.len() != nz {
        return Err(IntegrationError::invalid(format!(
            "selection has {} entries, expected nx + np + 1 = {nz}",
            selected.len()
        )));
    }
    Ok((0..nz).filter(|&j| selected[j]).collect())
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
        let inputs = selected_inputs(system, t0, length, x0, p, selected)?;
        let nx = x0.len();
        let nz = nx + p.len() + 1;
        let args = PassArgs {
            t0,
            length,
            x0,
            p,
            inputs: &inputs,
        };
        macro_rules! vector_pass {
            ($($m:literal)*) => {
                match inputs.len() {
                    $($m => Some(self.first_order_vector::<S, $m>(system, &args)?),)*
                    _ => None,
                }
            };
        }
        if let Some(s) = vector_pass!(1 2 3 4 5 6 7 8 9 10 11 12) {
            check_finite(&s.jacobian.data, t0 + length, &s.x_end)?;
            return Ok(s);
        }
        let mut jacobian = DenseMatrix::zeros(nx, nz);
        let mut x_end = Vec::new();
        for &j in &inputs {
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

    /// Replays the steps on seeded inputs; when the length is not among the selected inputs
    /// it is passed as a fixed value ([`StepSequence::propagate_fixed_length`]).
    fn propagate_seeded<S: OdeSystem, D: Scalar>(
        &self,
        system: &S,
        a: &PassArgs<'_>,
        length: D,
        xs: &[D],
        ps: &[D],
    ) -> Result<Vec<D>, IntegrationError> {
        if a.inputs.contains(&(a.x0.len() + a.p.len())) {
            self.propagate(system, a.t0, length, xs, ps)
        } else {
            self.propagate_fixed_length(system, a.t0, a.length, xs, ps)
        }
    }

    /// The first-order pass on num-dual's [`DualSVec64<M>`], `M` = number of selected
    /// inputs (`a.inputs`, their indices in `(x0, p, length)`): one pass for the whole
    /// Jacobian instead of one [`Dual64`] pass per input.
    fn first_order_vector<S: OdeSystem, const M: usize>(
        &self,
        system: &S,
        a: &PassArgs<'_>,
    ) -> Result<FirstOrderSensitivity, IntegrationError> {
        let nx = a.x0.len();
        let nz = nx + a.p.len() + 1;
        let (xs, ps, len) = seeded(a.x0, a.p, a.length, |i, v| {
            let x = DualSVec64::<M>::from_re(v);
            match a.inputs.iter().position(|&j| j == i) {
                Some(d) => x.derivative(d),
                None => x,
            }
        });
        let end = self.propagate_seeded(system, a, len, &xs, &ps)?;
        let mut jacobian = DenseMatrix::zeros(nx, nz);
        for (k, e) in end.iter().enumerate() {
            if let Some(g) = e.eps.0.as_ref() {
                for (d, &j) in a.inputs.iter().enumerate() {
                    jacobian.set(k, j, g[d]);
                }
            }
        }
        Ok(FirstOrderSensitivity {
            x_end: end.iter().map(|e| e.re).collect(),
            jacobian,
        })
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
    /// (rows and columns of the others are zero). For up to [`MAX_VECTOR_INPUTS`] selected
    /// inputs, one pass of [`SecondOrderDual`]; beyond that `m (m + 1)/2` `HyperDual64`
    /// passes (see [`second_order_tensor_selected`](Self::second_order_tensor_selected)).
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
        let nx = x0.len();
        if weights.len() != nx {
            return Err(IntegrationError::invalid(format!(
                "{} weights for {nx} states",
                weights.len()
            )));
        }
        let tensor = self.second_order_tensor_selected(system, t0, length, x0, p, selected)?;
        let weighted_hessian = tensor.weighted_hessian(weights);
        Ok(SecondOrderSensitivity {
            x_end: tensor.x_end,
            jacobian: tensor.jacobian,
            weighted_hessian,
        })
    }

    /// End state, Jacobian and the Hessian of every end-state component with respect to the
    /// selected inputs of `(x0, p, length)` (rows and columns of the others are zero). For up
    /// to [`MAX_VECTOR_INPUTS`] selected inputs, one pass of a vector second-order dual number
    /// ([`SecondOrderDual`]: value, gradient and packed Hessian of every operation at once);
    /// beyond that `m (m + 1)/2` `HyperDual64` passes. Both give the same derivatives to rounding.
    pub fn second_order_tensor_selected<S: OdeSystem>(
        &self,
        system: &S,
        t0: f64,
        length: f64,
        x0: &[f64],
        p: &[f64],
        selected: &[bool],
    ) -> Result<SecondOrderTensor, IntegrationError> {
        let inputs = selected_inputs(system, t0, length, x0, p, selected)?;
        let args = PassArgs {
            t0,
            length,
            x0,
            p,
            inputs: &inputs,
        };
        macro_rules! vector_pass {
            ($($m:literal $l:literal)*) => {
                match inputs.len() {
                    $($m => self.second_order_vector::<S, $m, $l>(system, &args),)*
                    _ => self.second_order_hyperdual(system, &args),
                }
            };
        }
        let tensor = vector_pass!(1 1 2 3 3 6 4 10 5 15 6 21 7 28 8 36 9 45 10 55 11 66 12 78)?;
        check_finite(&tensor.jacobian.data, t0 + length, &tensor.x_end)?;
        for h in &tensor.hessians {
            check_finite(&h.data, t0 + length, &tensor.x_end)?;
        }
        Ok(tensor)
    }

    /// The second-order pass on [`SecondOrderDual<M, L>`], `M` = number of selected inputs,
    /// `L = M (M + 1)/2`.
    fn second_order_vector<S: OdeSystem, const M: usize, const L: usize>(
        &self,
        system: &S,
        a: &PassArgs<'_>,
    ) -> Result<SecondOrderTensor, IntegrationError> {
        let nx = a.x0.len();
        let nz = nx + a.p.len() + 1;
        let (xs, ps, len) = seeded(a.x0, a.p, a.length, |i, v| {
            match a.inputs.iter().position(|&j| j == i) {
                Some(d) => SecondOrderDual::<M, L>::variable(v, d),
                None => SecondOrderDual::<M, L>::constant(v),
            }
        });
        let end = self.propagate_seeded(system, a, len, &xs, &ps)?;
        let mut jacobian = DenseMatrix::zeros(nx, nz);
        let mut hessians = vec![DenseMatrix::zeros(nz, nz); nx];
        for (k, e) in end.iter().enumerate() {
            for (da, &ja) in a.inputs.iter().enumerate() {
                jacobian.set(k, ja, e.gradient[da]);
                for (db, &jb) in a.inputs.iter().enumerate().skip(da) {
                    let v = e.hessian[SecondOrderDual::<M, L>::packed_index(da, db)];
                    hessians[k].set(ja, jb, v);
                    hessians[k].set(jb, ja, v);
                }
            }
        }
        Ok(SecondOrderTensor {
            x_end: end.iter().map(|e| e.re).collect(),
            jacobian,
            hessians,
        })
    }

    /// The second-order pass as one `HyperDual64` replay per pair (a <= b) of inputs.
    fn second_order_hyperdual<S: OdeSystem>(
        &self,
        system: &S,
        args: &PassArgs<'_>,
    ) -> Result<SecondOrderTensor, IntegrationError> {
        let PassArgs {
            t0,
            length,
            x0,
            p,
            inputs,
        } = *args;
        let nx = x0.len();
        let nz = nx + p.len() + 1;
        let mut jacobian = DenseMatrix::zeros(nx, nz);
        let mut hessians = vec![DenseMatrix::zeros(nz, nz); nx];
        let mut x_end = Vec::new();
        for (ia, &a) in inputs.iter().enumerate() {
            for &b in &inputs[ia..] {
                let (xs, ps, len) = seeded(x0, p, length, |i, v| {
                    let e1 = if i == a { 1.0 } else { 0.0 };
                    let e2 = if i == b { 1.0 } else { 0.0 };
                    HyperDual64::new(v, e1, e2, 0.0)
                });
                let end = self.propagate(system, t0, len, &xs, &ps)?;
                for (k, e) in end.iter().enumerate() {
                    hessians[k].set(a, b, e.eps1eps2);
                    hessians[k].set(b, a, e.eps1eps2);
                    if a == b {
                        jacobian.set(k, a, e.eps1);
                    }
                }
                x_end = end.iter().map(|e| e.re).collect();
            }
        }
        if x_end.is_empty() {
            x_end = self.propagate(system, t0, length, x0, p)?;
        }
        Ok(SecondOrderTensor {
            x_end,
            jacobian,
            hessians,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::RhsError;

    /// A nonlinear system with 3 states and 2 parameters (every input enters the Hessian).
    struct Nonlinear;

    impl OdeSystem for Nonlinear {
        fn state_dim(&self) -> usize {
            3
        }
        fn parameter_dim(&self) -> usize {
            2
        }
        fn rhs<D: Scalar>(&self, t: D, x: &[D], p: &[D], dxdt: &mut [D]) -> Result<(), RhsError> {
            dxdt[0] = x[1] * p[0].cos() + t * x[2];
            dxdt[1] = -(x[0] * x[0]).sin() * p[1] + x[2].exp() * 0.1;
            dxdt[2] = (x[0] * x[1] + p[0] * p[1]).tanh() - x[2].sqrt();
            Ok(())
        }
    }

    #[test]
    fn vector_pass_equals_hyperdual_passes() {
        let steps = StepSequence::uniform(Method::Rk4 { steps: 3 }.tableau(), 3);
        let (x0, p) = ([0.3, -0.7, 1.2], [0.4, 1.1]);
        let weights = [0.7, -1.3, 2.1];
        // all 6 inputs, and a selection without the second state and the length
        for inputs in [vec![0, 1, 2, 3, 4, 5], vec![0, 2, 3, 4]] {
            let args = PassArgs {
                t0: 0.2,
                length: 0.8,
                x0: &x0,
                p: &p,
                inputs: &inputs,
            };
            let reference = steps.second_order_hyperdual(&Nonlinear, &args).unwrap();
            let reference = SecondOrderSensitivity {
                weighted_hessian: reference.weighted_hessian(&weights),
                x_end: reference.x_end,
                jacobian: reference.jacobian,
            };
            let vector = match inputs.len() {
                6 => steps.second_order_vector::<_, 6, 21>(&Nonlinear, &args),
                _ => steps.second_order_vector::<_, 4, 10>(&Nonlinear, &args),
            }
            .unwrap();
            let vector = SecondOrderSensitivity {
                weighted_hessian: vector.weighted_hessian(&weights),
                x_end: vector.x_end,
                jacobian: vector.jacobian,
            };
            // the vector pass computes values exactly as the f64 pass does
            let plain = steps.propagate(&Nonlinear, 0.2, 0.8, &x0, &p).unwrap();
            assert_eq!(vector.x_end, plain);
            for (a, b) in vector.x_end.iter().zip(&reference.x_end) {
                assert!((a - b).abs() <= 1e-14 * (1.0 + b.abs()), "value {a} vs {b}");
            }
            let scale = reference
                .weighted_hessian
                .data
                .iter()
                .fold(0.0, |m: f64, v| m.max(v.abs()));
            assert!(scale > 0.1, "the test Hessian is not trivial: {scale}");
            for (a, b) in vector.jacobian.data.iter().zip(&reference.jacobian.data) {
                assert!(
                    (a - b).abs() <= 1e-13 * (1.0 + b.abs()),
                    "Jacobian {a} vs {b}"
                );
            }
            for (a, b) in vector
                .weighted_hessian
                .data
                .iter()
                .zip(&reference.weighted_hessian.data)
            {
                assert!((a - b).abs() <= 1e-12 * scale, "Hessian {a} vs {b}");
            }
        }
    }
}
