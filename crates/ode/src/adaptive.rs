//! Adaptive step-size control for the embedded pairs (Hairer, Norsett & Wanner 1993,
//! Sect. II.4): scaled RMS error norm, step factor `safety * err^(-1/q)` limited to
//! [0.2, 10] (no growth right after a rejection), Hairer's initial-step rule.

use crate::error::{IntegrationError, IntegrationErrorKind};
use crate::method::AdaptiveOptions;
use crate::rk_step::{
    all_finite, combine_solution, evaluate_stages, IntervalData, StageBuffers, StepPosition,
};
use crate::step_sequence::StepSequence;
use crate::system::OdeSystem;
use crate::tableau::{ButcherTableau, ErrorEstimator};

const SAFETY: f64 = 0.9;
const FACTOR_MIN: f64 = 0.2;
const FACTOR_MAX: f64 = 10.0;

/// Counts of an adaptive integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepStatistics {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand side evaluations.
    pub rhs_evaluations: usize,
}

/// Integrates `x` in place over `[t0, t0 + length]` with error control and returns the
/// accepted step sequence.
pub(crate) fn integrate_adaptive<S: OdeSystem>(
    system: &S,
    tableau: &'static ButcherTableau,
    options: &AdaptiveOptions,
    t0: f64,
    length: f64,
    x: &mut [f64],
    p: &[f64],
) -> Result<(StepSequence, StepStatistics), IntegrationError> {
    validate(options)?;
    let nx = x.len();
    let mut stats = StepStatistics::default();
    let mut sequence = StepSequence {
        tableau,
        fractions: Vec::new(),
    };
    if length == 0.0 {
        return Ok((sequence, stats));
    }
    let interval = IntervalData {
        t0,
        length,
        fixed_length: false,
        p,
    };
    let span = length.abs();
    let exponent = error_exponent(tableau);
    let mut buf = StageBuffers::new(tableau, nx);
    let mut x_new = vec![0.0; nx];
    let fail = |kind, s: f64, x: &[f64]| IntegrationError::new(kind, t0 + length * s, x.to_vec());

    let mut s = 0.0;
    rhs_at(system, &interval, s, x, &mut buf.k[..nx]).map_err(|k| fail(k, s, x))?;
    stats.rhs_evaluations += 1;
    let mut sigma = match options.initial_step {
        Some(h) => h.abs() / span,
        None => {
            let (h, evals) = initial_step(system, &interval, x, &buf.k[..nx], options, exponent)
                .map_err(|k| fail(k, s, x))?;
            stats.rhs_evaluations += evals;
            h / span
        }
    };
    sigma = sigma.min(options.max_step / span);
    let mut just_rejected = false;
    loop {
        if stats.accepted + stats.rejected >= options.max_steps {
            let max_steps = options.max_steps;
            return Err(fail(IntegrationErrorKind::TooManySteps { max_steps }, s, x));
        }
        let last = s + sigma * (1.0 + 1e-12) >= 1.0;
        if last {
            sigma = 1.0 - s;
        }
        let position = StepPosition { s, sigma };
        let stages = 1..tableau.solution_stages();
        evaluate_stages(system, tableau, &interval, position, x, stages, &mut buf)
            .map_err(|e| fail(IntegrationErrorKind::Rhs(e.0), s, x))?;
        combine_solution(tableau, &interval, position, x, &buf, &mut x_new);
        stats.rhs_evaluations += tableau.solution_stages() - 1;
        let err = if all_finite(&x_new) && all_finite(&buf.k) {
            if tableau.fsal {
                let k_last = (tableau.stages() - 1) * nx;
                let s_new = s + sigma;
                rhs_at(
                    system,
                    &interval,
                    s_new,
                    &x_new,
                    &mut buf.k[k_last..k_last + nx],
                )
                .map_err(|k| fail(k, s, x))?;
                stats.rhs_evaluations += 1;
            }
            error_norm(tableau, length * sigma, x, &x_new, &buf.k, options)
        } else {
            f64::INFINITY
        };
        if err <= 1.0 {
            stats.accepted += 1;
            sequence.fractions.push(sigma);
            s = if last { 1.0 } else { s + sigma };
            x.copy_from_slice(&x_new);
            if last {
                return Ok((sequence, stats));
            }
            if tableau.fsal {
                let k_last = (tableau.stages() - 1) * nx;
                buf.k.copy_within(k_last..k_last + nx, 0);
            } else {
                rhs_at(system, &interval, s, x, &mut buf.k[..nx]).map_err(|k| fail(k, s, x))?;
                stats.rhs_evaluations += 1;
            }
            let grow_limit = if just_rejected { 1.0 } else { FACTOR_MAX };
            let factor = (SAFETY * err.powf(-exponent)).clamp(FACTOR_MIN, grow_limit);
            sigma = (sigma * factor).min(options.max_step / span);
            just_rejected = false;
        } else {
            stats.rejected += 1;
            let factor = if err.is_finite() {
                (SAFETY * err.powf(-exponent)).clamp(FACTOR_MIN, 1.0)
            } else {
                FACTOR_MIN
            };
            sigma *= factor;
            just_rejected = true;
            if sigma * span < options.min_step {
                let step = sigma * span;
                return Err(fail(IntegrationErrorKind::StepSizeUnderflow { step }, s, x));
            }
        }
    }
}

fn validate(options: &AdaptiveOptions) -> Result<(), IntegrationError> {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !positive(options.rtol) || !positive(options.atol) {
        return Err(IntegrationError::invalid(format!(
            "rtol = {} and atol = {} must be finite and > 0",
            options.rtol, options.atol
        )));
    }
    let ordered = options.min_step >= 0.0 && options.max_step > options.min_step;
    if !ordered {
        return Err(IntegrationError::invalid(format!(
            "need 0 <= min_step < max_step, got min_step = {}, max_step = {}",
            options.min_step, options.max_step
        )));
    }
    if let Some(h) = options.initial_step {
        if !positive(h.abs()) {
            return Err(IntegrationError::invalid(format!(
                "initial_step = {h} must be finite and nonzero"
            )));
        }
    }
    Ok(())
}

fn error_exponent(tableau: &ButcherTableau) -> f64 {
    match tableau.error {
        ErrorEstimator::Embedded { order, .. } => 1.0 / order as f64,
        ErrorEstimator::Dop853 { .. } => 1.0 / 8.0,
        ErrorEstimator::None => 1.0 / (tableau.order + 1) as f64,
    }
}

fn rhs_at<S: OdeSystem>(
    system: &S,
    interval: &IntervalData<'_, f64>,
    s: f64,
    x: &[f64],
    out: &mut [f64],
) -> Result<(), IntegrationErrorKind> {
    system
        .rhs(interval.time_at(s), x, interval.p, out)
        .map_err(|e| IntegrationErrorKind::Rhs(e.0))?;
    if all_finite(out) {
        Ok(())
    } else {
        Err(IntegrationErrorKind::NonFinite)
    }
}

/// Error norm of a step of size `h` (1 means exactly at tolerance).
fn error_norm(
    tableau: &ButcherTableau,
    h: f64,
    x: &[f64],
    x_new: &[f64],
    k: &[f64],
    options: &AdaptiveOptions,
) -> f64 {
    let nx = x.len();
    let scale = |m: usize| options.atol + options.rtol * x[m].abs().max(x_new[m].abs());
    let weighted = |weights: &[f64], m: usize| -> f64 {
        weights
            .iter()
            .enumerate()
            .filter(|(_, w)| **w != 0.0)
            .map(|(j, w)| k[j * nx + m] * w)
            .sum::<f64>()
    };
    match tableau.error {
        ErrorEstimator::Embedded { weights, .. } => {
            let sum: f64 = (0..nx)
                .map(|m| (h * weighted(weights, m) / scale(m)).powi(2))
                .sum();
            (sum / nx as f64).sqrt()
        }
        ErrorEstimator::Dop853 { e5, e3 } => {
            let (mut n5, mut n3) = (0.0, 0.0);
            for m in 0..nx {
                n5 += (weighted(e5, m) / scale(m)).powi(2);
                n3 += (weighted(e3, m) / scale(m)).powi(2);
            }
            if n5 == 0.0 && n3 == 0.0 {
                return 0.0;
            }
            h.abs() * n5 / ((n5 + 0.01 * n3) * nx as f64).sqrt()
        }
        ErrorEstimator::None => 0.0,
    }
}

/// Hairer's starting step (HNW 1993, Sect. II.4): returns the step and the evaluations used.
fn initial_step<S: OdeSystem>(
    system: &S,
    interval: &IntervalData<'_, f64>,
    x: &[f64],
    f0: &[f64],
    options: &AdaptiveOptions,
    exponent: f64,
) -> Result<(f64, usize), IntegrationErrorKind> {
    let nx = x.len();
    let span = interval.length.abs();
    let scale: Vec<f64> = x
        .iter()
        .map(|v| options.atol + options.rtol * v.abs())
        .collect();
    let rms = |v: &[f64]| -> f64 {
        (v.iter()
            .zip(&scale)
            .map(|(a, s)| (a / s).powi(2))
            .sum::<f64>()
            / nx as f64)
            .sqrt()
    };
    let d0 = rms(x);
    let d1 = rms(f0);
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let h0 = h0.min(span);
    let direction = interval.length.signum();
    let x1: Vec<f64> = x
        .iter()
        .zip(f0)
        .map(|(a, f)| a + direction * h0 * f)
        .collect();
    let mut f1 = vec![0.0; nx];
    rhs_at(system, interval, h0 / span, &x1, &mut f1)?;
    let diff: Vec<f64> = f1.iter().zip(f0).map(|(a, b)| a - b).collect();
    let d2 = rms(&diff) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(exponent)
    };
    Ok(((100.0 * h0).min(h1).min(span), 1))
}
