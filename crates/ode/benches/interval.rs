//! One RK4 interval (4 steps) of a 4-state, 2-control point-mass flight model: values only,
//! with first derivatives (7 directions: 4 states, 2 controls, the length), and with the
//! weighted second derivatives (28 hyper-dual passes). These set the floor of one SQP
//! iteration of a multiple-shooting transcription.

#[path = "../tests/common/mod.rs"]
mod common;

use ascent_ode::{Method, StepSequence};
use common::PointMassFlight;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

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
    group.finish();
}

criterion_group!(benches, interval);
criterion_main!(benches);
