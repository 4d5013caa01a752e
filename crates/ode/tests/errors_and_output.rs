//! Failures are errors naming the time and the state; dense output matches exact solutions.

mod common;

use ascent_ode::{
    integrate, sample_trajectory, AdaptiveOptions, IntegrationErrorKind, Method, OdeSystem,
    RhsError, Scalar,
};
use common::*;

/// x' = x^2 from x(0) = 1: x = 1/(1 - t), singular at t = 1.
struct FiniteTimeBlowUp;

impl OdeSystem for FiniteTimeBlowUp {
    fn state_dim(&self) -> usize {
        1
    }
    fn parameter_dim(&self) -> usize {
        0
    }
    fn rhs<D: Scalar>(&self, _t: D, x: &[D], _p: &[D], dx: &mut [D]) -> Result<(), RhsError> {
        dx[0] = x[0] * x[0];
        Ok(())
    }
}

/// x' = -1 + 0 * sqrt(x) from x(0) = 1: finite until x < 0 (t = 1), where sqrt gives NaN.
struct SqrtOfNegative;

impl OdeSystem for SqrtOfNegative {
    fn state_dim(&self) -> usize {
        1
    }
    fn parameter_dim(&self) -> usize {
        0
    }
    fn rhs<D: Scalar>(&self, _t: D, x: &[D], _p: &[D], dx: &mut [D]) -> Result<(), RhsError> {
        dx[0] = D::from(-1.0) + x[0].sqrt() * 0.0;
        Ok(())
    }
}

/// A right-hand side that refuses states above a limit.
struct Guarded;

impl OdeSystem for Guarded {
    fn state_dim(&self) -> usize {
        1
    }
    fn parameter_dim(&self) -> usize {
        0
    }
    fn rhs<D: Scalar>(&self, _t: D, x: &[D], _p: &[D], dx: &mut [D]) -> Result<(), RhsError> {
        if x[0].re() > 2.0 {
            return Err(RhsError(format!(
                "x = {} above the model limit 2",
                x[0].re()
            )));
        }
        dx[0] = D::from(1.0);
        Ok(())
    }
}

#[test]
fn blow_up_reports_step_underflow_or_step_limit_near_the_singularity() {
    let m = Method::Dopri5(AdaptiveOptions {
        rtol: 1e-8,
        atol: 1e-8,
        ..Default::default()
    });
    let err = integrate(&FiniteTimeBlowUp, &m, 0.0, 2.0, &[1.0], &[]).unwrap_err();
    assert!(
        matches!(
            err.kind,
            IntegrationErrorKind::StepSizeUnderflow { .. }
                | IntegrationErrorKind::TooManySteps { .. }
                | IntegrationErrorKind::NonFinite
        ),
        "{err}"
    );
    assert!((err.time - 1.0).abs() < 1e-2, "failed at t = {}", err.time);
    assert!(err.state[0] > 100.0, "state at failure {:?}", err.state);
    assert!(err.to_string().contains("at t = "));
}

#[test]
fn step_limit_is_reported() {
    let m = Method::Dopri5(AdaptiveOptions {
        rtol: 1e-10,
        atol: 1e-10,
        max_steps: 20,
        ..Default::default()
    });
    let x0 = kepler_periapsis(0.5);
    let err = integrate(&Kepler, &m, 0.0, 20.0, &x0, &[]).unwrap_err();
    assert_eq!(
        err.kind,
        IntegrationErrorKind::TooManySteps { max_steps: 20 }
    );
    assert!(err.time > 0.0 && err.time < 20.0);
}

#[test]
fn nan_in_the_right_hand_side_is_reported_with_time() {
    let err = integrate(
        &SqrtOfNegative,
        &Method::Rk4 { steps: 10 },
        0.0,
        2.0,
        &[1.0],
        &[],
    )
    .unwrap_err();
    assert_eq!(err.kind, IntegrationErrorKind::NonFinite);
    assert!(err.time >= 0.8 && err.time <= 1.2, "t = {}", err.time);
}

#[test]
fn rhs_errors_are_passed_on_with_time_and_state() {
    let err = integrate(&Guarded, &Method::Rk4 { steps: 10 }, 0.0, 3.0, &[0.0], &[]).unwrap_err();
    match &err.kind {
        IntegrationErrorKind::Rhs(m) => assert!(m.contains("model limit")),
        other => panic!("unexpected {other:?}"),
    }
    assert!(err.time >= 1.5 && err.time <= 2.1, "t = {}", err.time);
}

#[test]
fn malformed_calls_are_invalid_input() {
    let m = Method::Rk4 { steps: 4 };
    for (x0, p, len) in [
        (vec![1.0, 2.0], vec![], 1.0),
        (vec![f64::NAN], vec![], 1.0),
        (vec![1.0], vec![0.0], 1.0),
        (vec![1.0], vec![], f64::INFINITY),
    ] {
        let err = integrate(&LinearDecay, &m, 0.0, len, &x0, &p).unwrap_err();
        assert!(
            matches!(err.kind, IntegrationErrorKind::InvalidInput(_)),
            "{err}"
        );
    }
    let bad = Method::Dopri5(AdaptiveOptions {
        rtol: -1.0,
        ..Default::default()
    });
    let err = integrate(&LinearDecay, &bad, 0.0, 1.0, &[1.0], &[]).unwrap_err();
    assert!(err.to_string().contains("rtol"));
    let err = integrate(
        &LinearDecay,
        &Method::Rk4 { steps: 0 },
        0.0,
        1.0,
        &[1.0],
        &[],
    );
    assert!(err.is_err());
}

#[test]
fn zero_length_interval_is_the_identity() {
    let m = Method::Dopri5(AdaptiveOptions::default());
    let out = integrate(&LinearDecay, &m, 3.0, 0.0, &[1.5], &[]).unwrap();
    assert_eq!(out.x_end, vec![1.5]);
    assert!(out.steps.is_empty());
}

#[test]
fn dense_trajectory_matches_the_exact_oscillation() {
    let omega: f64 = 2.0;
    let times: Vec<f64> = (0..=40).map(|i| i as f64 * 0.1).collect();
    let m = Method::Dopri5(AdaptiveOptions {
        rtol: 1e-10,
        atol: 1e-10,
        ..Default::default()
    });
    let traj = sample_trajectory(
        &HarmonicOscillator,
        &m,
        0.0,
        4.0,
        &[1.0, 0.0],
        &[omega],
        &times,
    )
    .unwrap();
    let worst = traj
        .times
        .iter()
        .zip(&traj.states)
        .map(|(t, x)| (x[0] - (omega * t).cos()).abs())
        .fold(0.0, f64::max);
    // Hermite interpolation between steps of a 1e-10 integration.
    assert!(worst < 1e-5, "worst dense-output error {worst}");
    let rk4 = sample_trajectory(
        &HarmonicOscillator,
        &Method::Rk4 { steps: 400 },
        0.0,
        4.0,
        &[1.0, 0.0],
        &[omega],
        &times,
    )
    .unwrap();
    let worst = rk4
        .times
        .iter()
        .zip(&rk4.states)
        .map(|(t, x)| (x[0] - (omega * t).cos()).abs())
        .fold(0.0, f64::max);
    // RK4 global error with h = 0.01, omega = 2 over 4 s: about h^4 omega^5 t / 120 = 1e-8.
    assert!(worst < 5e-8, "RK4 dense error {worst}");
    assert!(sample_trajectory(&LinearDecay, &m, 0.0, 1.0, &[1.0], &[], &[1.5]).is_err());
}
