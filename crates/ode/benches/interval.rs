//! One RK4 interval (4 steps) of a 4-state, 2-control point-mass flight model: values only,
//! with first derivatives (7 directions: 4 states, 2 controls, the length), and with the
//! weighted second derivatives (28 hyper-dual passes). These set the floor of one SQP
//! iteration of a multiple-shooting transcription.
//!
//! The `second_order_vector_*` benches time one replay of the same interval on a vector
//! second-order dual number seeded with all 7 inputs (value, gradient and Hessian in one
//! pass): num-dual's `Dual2SVec64<7>` against the crate's `SecondOrderDual7` (plain arrays,
//! packed Hessian triangle).

#[path = "../tests/common/mod.rs"]
mod common;

use ascent_ode::{Method, Scalar, SecondOrderDual7, StepSequence};
use common::PointMassFlight;
use criterion::{criterion_group, criterion_main, Criterion};
use num_dual::Dual2SVec64;
use std::hint::black_box;

/// The interval's inputs `(x0, u, length)` seeded as the 7 differentiated inputs, in the
/// order of `StepSequence::second_order` (states, controls, length).
fn seeded<D: Scalar>(
    x0: &[f64; 4],
    u: &[f64; 2],
    length: f64,
    seed: impl Fn(f64, usize) -> D,
) -> (Vec<D>, Vec<D>, D) {
    let xs = (0..4).map(|i| seed(x0[i], i)).collect();
    let us = (0..2).map(|i| seed(u[i], 4 + i)).collect();
    (xs, us, seed(length, 6))
}

fn interval(c: &mut Criterion) {
    let x0 = PointMassFlight::state();
    let u = PointMassFlight::controls();
    let steps = StepSequence::uniform(Method::Rk4 { steps: 4 }.tableau(), 4);
    let length = 5.0;
    let weights = [1e-4, 1e-2, 1.0, 1e-3];
    let mut group = c.benchmark_group("rk4_4_steps_point_mass");
    group.bench_function("values", |b| {
        b.iter(|| {
            steps
                .propagate(&PointMassFlight, 0.0, black_box(length), &x0, &u)
                .unwrap()
        })
    });
    group.bench_function("first_derivatives_7_directions", |b| {
        b.iter(|| {
            steps
                .first_order(&PointMassFlight, 0.0, black_box(length), &x0, &u)
                .unwrap()
        })
    });
    group.bench_function("second_derivatives_weighted_hessian", |b| {
        b.iter(|| {
            steps
                .second_order(&PointMassFlight, 0.0, black_box(length), &x0, &u, &weights)
                .unwrap()
        })
    });
    let (xs, us, len) = seeded(&x0, &u, length, |v, i| {
        Dual2SVec64::<7>::from_re(v).derivative(i)
    });
    group.bench_function("second_order_vector_num_dual_dual2svec64_7", |b| {
        b.iter(|| {
            steps
                .propagate(&PointMassFlight, 0.0, black_box(len), &xs, &us)
                .unwrap()
        })
    });
    let (xs, us, len) = seeded(&x0, &u, length, SecondOrderDual7::variable);
    group.bench_function("second_order_vector_second_order_dual_7", |b| {
        b.iter(|| {
            steps
                .propagate(&PointMassFlight, 0.0, black_box(len), &xs, &us)
                .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, interval);
criterion_main!(benches);
