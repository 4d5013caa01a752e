//! Convergence orders and conservation on problems with exact solutions.

mod common;

use ascent_ode::tableau::{DOP853, DOPRI5, RK4};
use ascent_ode::{integrate, AdaptiveOptions, Method, StepSequence};
use common::*;
use std::f64::consts::PI;

/// Global error at the end for `steps` equal steps of `tableau` on each problem.
fn error_linear_decay(tableau: &'static ascent_ode::tableau::ButcherTableau, steps: usize) -> f64 {
    let seq = StepSequence::uniform(tableau, steps);
    let x = seq.propagate(&LinearDecay, 0.0, 2.0, &[1.0], &[]).unwrap();
    (x[0] - (-2.0f64).exp()).abs()
}

fn error_oscillator(tableau: &'static ascent_ode::tableau::ButcherTableau, steps: usize) -> f64 {
    let omega: f64 = 1.3;
    let t: f64 = 5.0;
    let seq = StepSequence::uniform(tableau, steps);
    let x = seq
        .propagate(&HarmonicOscillator, 0.0, t, &[1.0, 0.0], &[omega])
        .unwrap();
    let exact = [(omega * t).cos(), -omega * (omega * t).sin()];
    (x[0] - exact[0]).hypot(x[1] - exact[1])
}

fn error_kepler(tableau: &'static ascent_ode::tableau::ButcherTableau, steps: usize) -> f64 {
    let x0 = kepler_periapsis(0.3);
    let seq = StepSequence::uniform(tableau, steps);
    let x = seq.propagate(&Kepler, 0.0, 2.0 * PI, &x0, &[]).unwrap();
    x.iter()
        .zip(&x0)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn measured_order(
    tableau: &'static ascent_ode::tableau::ButcherTableau,
    steps: &[usize],
    error: fn(&'static ascent_ode::tableau::ButcherTableau, usize) -> f64,
) -> f64 {
    let h: Vec<f64> = steps.iter().map(|&n| 1.0 / n as f64).collect();
    let e: Vec<f64> = steps.iter().map(|&n| error(tableau, n)).collect();
    log_log_slope(&h, &e)
}

#[test]
fn rk4_is_fourth_order() {
    let steps = [10, 20, 40, 80];
    for (name, f) in [
        ("decay", error_linear_decay as fn(_, _) -> f64),
        ("oscillator", error_oscillator),
    ] {
        let p = measured_order(&RK4, &steps, f);
        assert!((p - 4.0).abs() < 0.3, "RK4 order on {name}: {p}");
    }
    let p = measured_order(&RK4, &[200, 400, 800, 1600], error_kepler);
    assert!((p - 4.0).abs() < 0.3, "RK4 order on Kepler: {p}");
}

#[test]
fn dopri5_is_fifth_order() {
    let steps = [8, 16, 32, 64];
    for (name, f) in [
        ("decay", error_linear_decay as fn(_, _) -> f64),
        ("oscillator", error_oscillator),
    ] {
        let p = measured_order(&DOPRI5, &steps, f);
        assert!((p - 5.0).abs() < 0.3, "DOPRI5 order on {name}: {p}");
    }
    let p = measured_order(&DOPRI5, &[100, 200, 400, 800], error_kepler);
    assert!((p - 5.0).abs() < 0.3, "DOPRI5 order on Kepler: {p}");
}

#[test]
fn dop853_is_eighth_order() {
    // Few steps so the error stays well above round-off.
    let p = measured_order(&DOP853, &[4, 6, 8, 11], error_oscillator);
    assert!((p - 8.0).abs() < 0.5, "DOP853 order on oscillator: {p}");
    let p = measured_order(&DOP853, &[60, 80, 110, 150], error_kepler);
    assert!((p - 8.0).abs() < 0.5, "DOP853 order on Kepler: {p}");
}

#[test]
fn kepler_period_at_tight_tolerance_returns_and_conserves_energy() {
    let x0 = kepler_periapsis(0.5);
    let energy0 = kepler_energy(&x0);
    for method in [
        Method::Dop853(AdaptiveOptions {
            rtol: 1e-13,
            atol: 1e-13,
            ..Default::default()
        }),
        Method::Dopri5(AdaptiveOptions {
            rtol: 1e-12,
            atol: 1e-12,
            ..Default::default()
        }),
    ] {
        let out = integrate(&Kepler, &method, 0.0, 2.0 * PI, &x0, &[]).unwrap();
        let back = out
            .x_end
            .iter()
            .zip(&x0)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let drift = ((kepler_energy(&out.x_end) - energy0) / energy0).abs();
        assert!(back < 1e-8, "{method:?}: returns within {back}");
        assert!(drift < 1e-9, "{method:?}: energy drift {drift}");
    }
}

#[test]
fn adaptive_step_counts_follow_the_tolerance() {
    // Accepted steps of an order-q error estimate grow like tol^(-1/q).
    let x0 = kepler_periapsis(0.5);
    let tolerances = [1e-6, 1e-7, 1e-8, 1e-9, 1e-10];
    for (make, q) in [
        (Method::Dopri5 as fn(AdaptiveOptions) -> Method, 5.0),
        (Method::Dop853, 8.0),
    ] {
        let steps: Vec<f64> = tolerances
            .iter()
            .map(|&tol| {
                let m = make(AdaptiveOptions {
                    rtol: tol,
                    atol: tol,
                    ..Default::default()
                });
                integrate(&Kepler, &m, 0.0, 2.0 * PI, &x0, &[])
                    .unwrap()
                    .statistics
                    .accepted as f64
            })
            .collect();
        let slope = log_log_slope(&tolerances, &steps);
        assert!(
            (slope + 1.0 / q).abs() < 0.05,
            "order {q}: steps {steps:?}, slope {slope} vs {}",
            -1.0 / q
        );
    }
}

#[test]
fn adaptive_error_meets_tolerance_on_decay() {
    for tol in [1e-6, 1e-9] {
        let m = Method::Dopri5(AdaptiveOptions {
            rtol: tol,
            atol: tol,
            ..Default::default()
        });
        let out = integrate(&LinearDecay, &m, 0.0, 5.0, &[1.0], &[]).unwrap();
        let err = (out.x_end[0] - (-5.0f64).exp()).abs();
        assert!(err < 10.0 * tol, "tol {tol}: error {err}");
        let steps_sum: f64 = out.steps.fractions.iter().sum();
        assert!((steps_sum - 1.0).abs() < 1e-12);
    }
}

#[test]
fn backward_integration_inverts_forward() {
    let m = Method::Dop853(AdaptiveOptions {
        rtol: 1e-12,
        atol: 1e-12,
        ..Default::default()
    });
    let x0 = kepler_periapsis(0.2);
    let fwd = integrate(&Kepler, &m, 0.0, 1.7, &x0, &[]).unwrap();
    let back = integrate(&Kepler, &m, 1.7, -1.7, &fwd.x_end, &[]).unwrap();
    for (a, b) in back.x_end.iter().zip(&x0) {
        assert!((a - b).abs() < 1e-9);
    }
}
