//! Speed of one force evaluation (f64 and with first and second derivatives).
use ascent_vehicle::{aero_propulsive_forces, VehicleParameters};
use criterion::{criterion_group, criterion_main, Criterion};
use num_dual::{Dual64, HyperDual64};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let p = VehicleParameters::default();
    c.bench_function("forces_f64", |b| {
        b.iter(|| {
            aero_propulsive_forces(&p, black_box(60_000.0), 10_000.0, 0.03, 1.0)
                .unwrap()
                .lift_available
        })
    });
    c.bench_function("forces_dual64", |b| {
        b.iter(|| {
            aero_propulsive_forces(
                &p,
                Dual64::from(black_box(60_000.0)),
                Dual64::from(10_000.0),
                Dual64::new(0.03, 1.0),
                Dual64::from(1.0),
            )
            .unwrap()
            .lift_available
        })
    });
    c.bench_function("forces_hyperdual64", |b| {
        b.iter(|| {
            aero_propulsive_forces(
                &p,
                HyperDual64::from(black_box(60_000.0)),
                HyperDual64::new(10_000.0, 1.0, 0.0, 0.0),
                HyperDual64::new(0.03, 0.0, 1.0, 0.0),
                HyperDual64::from(1.0),
            )
            .unwrap()
            .lift_available
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
