//! The inlet's density schedule (docs/vehicle-model.md, "Propulsion", step 3b): the captured
//! fraction is (1 + rho/rho_ref)^(-n) (pressure limit out of the way), so the captured air
//! grows like density^(1 - n) far above rho_ref and like density well below it; n = 0 is the
//! fixed inlet exactly; derivatives stay exact; invalid values name the field.

use ascent_vehicle::{aero_propulsive_forces, us76, VehicleError, VehicleParameters};
use num_dual::{Dual64, HyperDual64};

const V: f64 = 15_000.0;
const ALPHA: f64 = 0.02;
const PHI: f64 = 1.0;

/// The schedule alone: exponent `n`, reference density `rho_ref`, no pressure limit.
fn scheduled(n: f64, rho_ref: f64) -> VehicleParameters {
    VehicleParameters {
        max_combustor_entry_pressure_psf: 1e12,
        combustor_pressure_limit_blend: 0.1,
        capture_density_exponent: n,
        capture_reference_density_slug_per_ft3: rho_ref,
        ..VehicleParameters::default()
    }
}

fn air(p: &VehicleParameters, h: f64) -> f64 {
    aero_propulsive_forces(p, h, V, ALPHA, PHI)
        .unwrap()
        .engine
        .air_mass_flow
}

#[test]
fn captured_fraction_is_the_stated_power_of_density() {
    let fixed = scheduled(0.0, 1e-4);
    for (n, rho_ref) in [(0.3, 1e-4), (0.6, 3e-5)] {
        let p = scheduled(n, rho_ref);
        for h in [20_000.0, 60_000.0, 100_000.0, 150_000.0] {
            let rho = us76(h).unwrap().density;
            let expected = (1.0 + rho / rho_ref).powf(-n);
            let s = air(&p, h) / air(&fixed, h);
            assert!(
                (s / expected - 1.0).abs() < 1e-12,
                "n {n}, rho_ref {rho_ref}, h {h}: fraction {s}, law {expected}"
            );
        }
    }
}

#[test]
fn captured_air_grows_like_density_to_the_one_minus_n() {
    let n = 0.4;
    // far above rho_ref: growth exponent -> 1 - n
    let p = scheduled(n, 1e-7);
    let fixed = scheduled(0.0, 1e-7);
    let (h1, h2) = (30_000.0, 60_000.0);
    let (r1, r2) = (us76(h1).unwrap().density, us76(h2).unwrap().density);
    let exponent = |q: &VehicleParameters| (air(q, h1) / air(q, h2)).ln() / (r1 / r2).ln();
    let (e, e_fixed) = (exponent(&p), exponent(&fixed));
    println!("flow ~ rho^{e:.4} (fixed inlet rho^{e_fixed:.4})");
    assert!(
        (e - e_fixed - (-n)).abs() < 1e-3,
        "exponent {e} vs fixed {e_fixed} - {n}"
    );
    // far below rho_ref: the fixed inlet within 0.1%
    let p = scheduled(n, 1.0);
    let r = air(&p, 150_000.0) / air(&fixed, 150_000.0);
    assert!((r - 1.0).abs() < 1e-3, "below rho_ref: fraction {r}");
}

#[test]
fn exponent_zero_is_the_fixed_inlet_bit_for_bit() {
    let a = scheduled(0.0, 1e-4);
    let b = scheduled(0.0, 5e-3);
    for h in [25_000.0, 120_000.0] {
        let fa = aero_propulsive_forces(&a, h, V, ALPHA, PHI).unwrap();
        let fb = aero_propulsive_forces(&b, h, V, ALPHA, PHI).unwrap();
        assert_eq!(fa.thrust_installed.to_bits(), fb.thrust_installed.to_bits());
        assert_eq!(fa.fuel_flow.to_bits(), fb.fuel_flow.to_bits());
    }
}

#[test]
fn derivatives_through_the_schedule_match_differences() {
    let p = scheduled(0.5, 1e-4);
    let (h0, v0, a0) = (60_000.0, 10_000.0, 0.03);
    let first_h = |h: f64| -> f64 {
        aero_propulsive_forces(
            &p,
            Dual64::new(h, 1.0),
            Dual64::from(v0),
            Dual64::from(a0),
            Dual64::from(PHI),
        )
        .unwrap()
        .thrust_installed
        .eps
    };
    let value = |h: f64| {
        aero_propulsive_forces(&p, h, v0, a0, PHI)
            .unwrap()
            .thrust_installed
    };
    let dh = 1.0;
    let fd = (value(h0 + dh) - value(h0 - dh)) / (2.0 * dh);
    let ad = first_h(h0);
    assert!((ad - fd).abs() <= 1e-6 * fd.abs(), "dT/dh: AD {ad} FD {fd}");
    let hd = aero_propulsive_forces(
        &p,
        HyperDual64::new(h0, 1.0, 1.0, 0.0),
        HyperDual64::from(v0),
        HyperDual64::from(a0),
        HyperDual64::from(PHI),
    )
    .unwrap()
    .thrust_installed
    .eps1eps2;
    let fd2 = (first_h(h0 + dh) - first_h(h0 - dh)) / (2.0 * dh);
    assert!(
        (hd - fd2).abs() <= 1e-4 * fd2.abs(),
        "d2T/dh2: AD {hd} FD {fd2}"
    );
}

#[test]
fn invalid_schedule_parameters_name_the_field() {
    for (json, field) in [
        (
            r#"{"capture_density_exponent": -0.1}"#,
            "capture_density_exponent",
        ),
        (
            r#"{"capture_density_exponent": 1.0}"#,
            "capture_density_exponent",
        ),
        (
            r#"{"capture_reference_density_slug_per_ft3": 0.0}"#,
            "capture_reference_density_slug_per_ft3",
        ),
    ] {
        match VehicleParameters::from_json_str(json) {
            Err(VehicleError::InvalidParameter { field: f, .. }) => assert_eq!(f, field, "{json}"),
            other => panic!("{json}: expected an error naming {field}, got {other:?}"),
        }
    }
}
