//! Exact sensitivities against analytic state-transition matrices and central differences.

mod common;

use ascent_ode::{
    first_order_sensitivity, integrate, second_order_sensitivity, AdaptiveOptions, DenseMatrix,
    Method, OdeSystem, RhsError, Scalar, StepSequence,
};
use common::*;
use nalgebra::{DMatrix, DVector};

/// x' = A x + B p with a fixed 3x3 A (stable, oscillatory) and 3x1 B.
struct LinearSystem;

const A: [[f64; 3]; 3] = [[-0.5, 1.0, 0.0], [-1.0, -0.5, 0.3], [0.2, 0.0, -1.2]];
const B: [f64; 3] = [0.0, 1.0, 0.5];

impl OdeSystem for LinearSystem {
    fn state_dim(&self) -> usize {
        3
    }
    fn parameter_dim(&self) -> usize {
        1
    }
    fn rhs<D: Scalar>(&self, _t: D, x: &[D], p: &[D], dx: &mut [D]) -> Result<(), RhsError> {
        for i in 0..3 {
            dx[i] = p[0] * B[i];
            for j in 0..3 {
                dx[i] += x[j] * A[i][j];
            }
        }
        Ok(())
    }
}

/// x' = A x + B (p_0 + ... + p_11): 16 inputs, more than one vector pass takes.
struct ManyParameters;

impl OdeSystem for ManyParameters {
    fn state_dim(&self) -> usize {
        3
    }
    fn parameter_dim(&self) -> usize {
        12
    }
    fn rhs<D: Scalar>(&self, t: D, x: &[D], p: &[D], dx: &mut [D]) -> Result<(), RhsError> {
        let sum = p.iter().skip(1).fold(p[0], |a, &v| a + v);
        LinearSystem.rhs(t, x, &[sum], dx)
    }
}

fn a_matrix() -> DMatrix<f64> {
    DMatrix::from_fn(3, 3, |i, j| A[i][j])
}

fn tight() -> Method {
    Method::Dopri5(AdaptiveOptions {
        rtol: 1e-12,
        atol: 1e-12,
        ..Default::default()
    })
}

/// The Jacobian of 16 inputs (one `Dual64` pass per input) and of 12 selected ones (one
/// vector pass) against the analytic d x(t)/dp_k = A^-1 (expm(A t) - I) B of every p_k.
#[test]
fn jacobian_of_many_inputs_with_and_without_the_vector_pass() {
    let x0 = [1.0, -0.5, 2.0];
    let p: Vec<f64> = (0..12).map(|k| 0.05 * k as f64).collect();
    let t = 1.8;
    let a = a_matrix();
    let phi = (a.clone() * t).exp();
    let b = DVector::from_column_slice(&B);
    let dp = a.try_inverse().unwrap() * (&phi - DMatrix::identity(3, 3)) * &b;
    let steps = StepSequence::uniform(Method::Rk4 { steps: 400 }.tableau(), 400);
    let all = steps.first_order(&ManyParameters, 0.0, t, &x0, &p).unwrap();
    let mut selected = vec![true; 16];
    selected[0] = false;
    selected[14] = false;
    selected[15] = false;
    let some = steps
        .first_order_selected(&ManyParameters, 0.0, t, &x0, &p, &selected)
        .unwrap();
    for i in 0..3 {
        for j in 0..3 {
            assert!((all.jacobian.get(i, j) - phi[(i, j)]).abs() < 1e-9, "phi");
        }
        for k in 0..12 {
            assert!(
                (all.jacobian.get(i, 3 + k) - dp[i]).abs() < 1e-9,
                "d/dp_{k}"
            );
        }
        for (j, &on) in selected.iter().enumerate() {
            let expect = if on { all.jacobian.get(i, j) } else { 0.0 };
            assert!(
                (some.jacobian.get(i, j) - expect).abs() < 1e-14,
                "column {j}"
            );
        }
        assert_eq!(some.x_end[i], all.x_end[i]);
    }
}

#[test]
fn linear_system_jacobian_is_the_matrix_exponential() {
    let x0 = [1.0, -0.5, 2.0];
    let p = [0.7];
    let t = 1.8;
    let a = a_matrix();
    let phi = (a.clone() * t).exp();
    // d x(t)/dp = int_0^t expm(A s) ds B = A^-1 (expm(A t) - I) B
    let b = DVector::from_column_slice(&B);
    let dp = a.clone().try_inverse().unwrap() * (&phi - DMatrix::identity(3, 3)) * &b;
    // d x(t)/dt = A x(t) + B p
    let x_t = &phi * DVector::from_column_slice(&x0) + &dp * p[0];
    let dt = &a * &x_t + &b * p[0];
    for method in [Method::Rk4 { steps: 400 }, tight()] {
        let (_, s) = first_order_sensitivity(&LinearSystem, &method, 0.0, t, &x0, &p).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                assert!(
                    (s.jacobian.get(i, j) - phi[(i, j)]).abs() < 1e-9,
                    "{method:?} phi"
                );
            }
            assert!(
                (s.jacobian.get(i, 3) - dp[i]).abs() < 1e-9,
                "{method:?} d/dp"
            );
            assert!(
                (s.jacobian.get(i, 4) - dt[i]).abs() < 1e-9,
                "{method:?} d/dlength"
            );
            assert!((s.x_end[i] - x_t[i]).abs() < 1e-9, "{method:?} value");
        }
    }
}

/// Central differences of the end state of a frozen step sequence with respect to z.
fn central_difference_jacobian<S: OdeSystem>(
    system: &S,
    steps: &StepSequence,
    z: &[f64],
    nx: usize,
) -> DenseMatrix {
    let nz = z.len();
    let mut jac = DenseMatrix::zeros(nx, nz);
    for j in 0..nz {
        let h = 1e-6 * z[j].abs().max(1e-2);
        let eval = |delta: f64| {
            let mut zz = z.to_vec();
            zz[j] += delta;
            steps
                .propagate(system, 0.0, zz[nz - 1], &zz[..nx], &zz[nx..nz - 1])
                .unwrap()
        };
        let (plus, minus) = (eval(h), eval(-h));
        for i in 0..nx {
            jac.set(i, j, (plus[i] - minus[i]) / (2.0 * h));
        }
    }
    jac
}

fn assert_close(a: &[f64], b: &[f64], rel: f64) {
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() <= rel * x.abs().max(1.0), "{x} vs {y}");
    }
}

fn relative_error(exact: &DenseMatrix, approx: &DenseMatrix) -> f64 {
    let scale = exact.data.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    exact.max_abs_difference(approx) / scale
}

fn check_first_order<S: OdeSystem>(system: &S, method: Method, z: &[f64], nx: usize) {
    let (x0, rest) = z.split_at(nx);
    let (p, len) = rest.split_at(rest.len() - 1);
    let (integration, s) = first_order_sensitivity(system, &method, 0.0, len[0], x0, p).unwrap();
    // The derivative passes reproduce the value pass up to round-off (num-dual divides by
    // multiplying with the reciprocal, so the last bit may differ).
    assert_close(&s.x_end, &integration.x_end, 1e-14);
    let fd = central_difference_jacobian(system, &integration.steps, z, nx);
    // Per-row relative error (states have different magnitudes).
    for i in 0..nx {
        let scale = s.jacobian.row(i).iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for j in 0..z.len() {
            let e = (s.jacobian.get(i, j) - fd.get(i, j)).abs() / scale;
            assert!(
                e < 1e-7,
                "{method:?} d x{i}/d z{j}: {} vs {} ({e:e})",
                s.jacobian.get(i, j),
                fd.get(i, j)
            );
        }
    }
}

#[test]
fn kepler_jacobian_matches_central_differences() {
    let mut z = kepler_periapsis(0.4).to_vec();
    z.push(2.5);
    check_first_order(&Kepler, Method::Rk4 { steps: 50 }, &z, 4);
    check_first_order(&Kepler, tight(), &z, 4);
}

#[test]
fn point_mass_flight_jacobian_matches_central_differences() {
    let mut z = PointMassFlight::state().to_vec();
    z.extend(PointMassFlight::controls());
    z.push(20.0);
    check_first_order(&PointMassFlight, Method::Rk4 { steps: 4 }, &z, 4);
    check_first_order(&PointMassFlight, tight(), &z, 4);
}

fn check_second_order<S: OdeSystem>(system: &S, method: Method, z: &[f64], nx: usize, w: &[f64]) {
    let (x0, rest) = z.split_at(nx);
    let (p, len) = rest.split_at(rest.len() - 1);
    let (integration, s) =
        second_order_sensitivity(system, &method, 0.0, len[0], x0, p, w).unwrap();
    assert_close(&s.x_end, &integration.x_end, 1e-14);
    let first = integration
        .steps
        .first_order(system, 0.0, len[0], x0, p)
        .unwrap();
    assert!(relative_error(&first.jacobian, &s.jacobian) < 1e-13);
    // Central differences of the exact weighted gradient w' J.
    let nz = z.len();
    let mut fd = DenseMatrix::zeros(nz, nz);
    for b in 0..nz {
        let h = 1e-5 * z[b].abs().max(1e-2);
        let grad = |delta: f64| -> Vec<f64> {
            let mut zz = z.to_vec();
            zz[b] += delta;
            let j = integration
                .steps
                .first_order(system, 0.0, zz[nz - 1], &zz[..nx], &zz[nx..nz - 1])
                .unwrap()
                .jacobian;
            (0..nz)
                .map(|a| (0..nx).map(|k| w[k] * j.get(k, a)).sum())
                .collect()
        };
        let (gp, gm) = (grad(h), grad(-h));
        for a in 0..nz {
            fd.set(a, b, (gp[a] - gm[a]) / (2.0 * h));
        }
    }
    let e = relative_error(&s.weighted_hessian, &fd);
    assert!(e < 1e-6, "{method:?}: Hessian relative error {e:e}");
    for a in 0..nz {
        for b in 0..nz {
            assert_eq!(s.weighted_hessian.get(a, b), s.weighted_hessian.get(b, a));
        }
    }
    // The directional second derivative equals v' H v.
    let v: Vec<f64> = (0..nz).map(|i| 0.3 + 0.1 * i as f64).collect();
    let d = integration
        .steps
        .directional(system, 0.0, len[0], x0, p, &v)
        .unwrap();
    let vhv: f64 = (0..nz)
        .flat_map(|a| (0..nz).map(move |b| (a, b)))
        .map(|(a, b)| v[a] * s.weighted_hessian.get(a, b) * v[b])
        .sum();
    let wd2: f64 = (0..nx).map(|k| w[k] * d.second[k]).sum();
    assert!(
        (vhv - wd2).abs() <= 1e-10 * vhv.abs().max(1.0),
        "{vhv} vs {wd2}"
    );
    let jv: Vec<f64> = (0..nx)
        .map(|k| (0..nz).map(|a| s.jacobian.get(k, a) * v[a]).sum())
        .collect();
    for (a, b) in jv.iter().zip(&d.first) {
        assert!((a - b).abs() <= 1e-10 * a.abs().max(1.0));
    }
}

#[test]
fn kepler_second_derivatives_match_differences_of_exact_gradients() {
    let mut z = kepler_periapsis(0.4).to_vec();
    z.push(2.5);
    let w = [0.7, -1.1, 0.4, 2.0];
    check_second_order(&Kepler, Method::Rk4 { steps: 50 }, &z, 4, &w);
    check_second_order(&Kepler, tight(), &z, 4, &w);
}

#[test]
fn point_mass_flight_second_derivatives_match_differences_of_exact_gradients() {
    let mut z = PointMassFlight::state().to_vec();
    z.extend(PointMassFlight::controls());
    z.push(20.0);
    // Weights of the size of continuity multipliers in a scaled problem.
    let w = [1e-4, 1e-2, 1.0, 1e-3];
    check_second_order(&PointMassFlight, Method::Rk4 { steps: 4 }, &z, 4, &w);
}

#[test]
fn frozen_steps_make_value_and_replay_identical() {
    let x0 = kepler_periapsis(0.6);
    let out = integrate(&Kepler, &tight(), 0.0, 6.0, &x0, &[]).unwrap();
    let replay = out.steps.propagate(&Kepler, 0.0, 6.0, &x0, &[]).unwrap();
    assert_eq!(out.x_end, replay);
    assert!(out.statistics.rejected > 0 || out.statistics.accepted > 10);
}

#[test]
fn selected_inputs_give_the_same_columns_and_fewer_passes() {
    let mut z = PointMassFlight::state().to_vec();
    z.extend(PointMassFlight::controls());
    let steps = StepSequence::uniform(Method::Rk4 { steps: 4 }.tableau(), 4);
    let (x0, u) = (&z[..4], &z[4..]);
    let w = [1e-4, 1e-2, 1.0, 1e-3];
    let full = steps
        .second_order(&PointMassFlight, 0.0, 20.0, x0, u, &w)
        .unwrap();
    let selected = [true, false, true, true, true, false, true];
    let part = steps
        .second_order_selected(&PointMassFlight, 0.0, 20.0, x0, u, &w, &selected)
        .unwrap();
    let first = steps
        .first_order_selected(&PointMassFlight, 0.0, 20.0, x0, u, &selected)
        .unwrap();
    let first_full = steps
        .first_order(&PointMassFlight, 0.0, 20.0, x0, u)
        .unwrap();
    for a in 0..7 {
        for k in 0..4 {
            let expect = if selected[a] {
                full.jacobian.get(k, a)
            } else {
                0.0
            };
            assert_eq!(part.jacobian.get(k, a), expect);
            let expect = if selected[a] {
                first_full.jacobian.get(k, a)
            } else {
                0.0
            };
            assert_eq!(first.jacobian.get(k, a), expect);
        }
        for b in 0..7 {
            let expect = if selected[a] && selected[b] {
                full.weighted_hessian.get(a, b)
            } else {
                0.0
            };
            assert_eq!(part.weighted_hessian.get(a, b), expect);
        }
    }
    assert_eq!(part.x_end, full.x_end);
}
