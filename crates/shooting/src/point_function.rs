//! Exact derivatives of the small point functions (Mayer term, boundary and path
//! constraints) by dual numbers.

use ascent_ode::{DenseMatrix, Scalar};
use num_dual::{Dual64, HyperDual64};

/// A vector function of a short input vector, generic over the scalar.
pub(crate) trait PointFunction {
    fn outputs(&self) -> usize;
    fn eval<D: Scalar>(&self, z: &[D], out: &mut [D]);
}

/// Values and the `outputs x inputs` Jacobian (one `Dual64` pass per input).
pub(crate) fn values_and_jacobian<F: PointFunction>(f: &F, z: &[f64]) -> (Vec<f64>, DenseMatrix) {
    let m = f.outputs();
    let mut jac = DenseMatrix::zeros(m, z.len());
    let mut values = vec![0.0; m];
    if z.is_empty() {
        f.eval(z, &mut values);
        return (values, jac);
    }
    let mut out = vec![Dual64::from_re(0.0); m];
    for j in 0..z.len() {
        let zd: Vec<Dual64> = z
            .iter()
            .enumerate()
            .map(|(i, &v)| Dual64::new(v, if i == j { 1.0 } else { 0.0 }))
            .collect();
        f.eval(&zd, &mut out);
        for (i, o) in out.iter().enumerate() {
            jac.set(i, j, o.eps);
            values[i] = o.re;
        }
    }
    (values, jac)
}

/// Hessian of `sum_i w_i f_i(z)` (one `HyperDual64` pass per input pair).
pub(crate) fn weighted_hessian<F: PointFunction>(f: &F, z: &[f64], w: &[f64]) -> DenseMatrix {
    let n = z.len();
    let mut h = DenseMatrix::zeros(n, n);
    if w.iter().all(|&v| v == 0.0) {
        return h;
    }
    let mut out = vec![HyperDual64::from_re(0.0); f.outputs()];
    for a in 0..n {
        for b in a..n {
            let zd: Vec<HyperDual64> = z
                .iter()
                .enumerate()
                .map(|(i, &v)| {
                    let e1 = if i == a { 1.0 } else { 0.0 };
                    let e2 = if i == b { 1.0 } else { 0.0 };
                    HyperDual64::new(v, e1, e2, 0.0)
                })
                .collect();
            f.eval(&zd, &mut out);
            let v: f64 = out.iter().zip(w).map(|(o, wi)| o.eps1eps2 * wi).sum();
            h.set(a, b, v);
            h.set(b, a, v);
        }
    }
    h
}
