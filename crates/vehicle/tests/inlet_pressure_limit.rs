//! The variable-geometry inlet's smooth combustor-entry pressure limit (docs/vehicle-model.md,
//! "Propulsion", step 3a): captured mass flow saturates far above the limit, is unchanged well
//! below it, p2 never exceeds p2_max, derivatives stay exact through the blend, and invalid
//! limit parameters name the field.

use ascent_vehicle::{aero_propulsive_forces, us76, Forces, VehicleError, VehicleParameters};
use num_dual::{Dual64, HyperDual64};

const V: f64 = 15_000.0;
const ALPHA: f64 = 0.02;
const PHI: f64 = 1.0;

/// A sharp limit at 5,000 psf (blend 0.1), the density schedule off: the limit alone.
fn limited() -> VehicleParameters {
    VehicleParameters {
        max_combustor_entry_pressure_psf: 5_000.0,
        combustor_pressure_limit_blend: 0.1,
        capture_density_exponent: 0.0,
        ..VehicleParameters::default()
    }
}

fn unlimited() -> VehicleParameters {
    VehicleParameters {
        max_combustor_entry_pressure_psf: 1e12,
        ..limited()
    }
}

fn forces(p: &VehicleParameters, h: f64) -> Forces<f64> {
    aero_propulsive_forces(p, h, V, ALPHA, PHI).unwrap()
}

/// Altitude (ft) whose US76 density is twice that at `h` (bisection, 1e-6 ft).
fn altitude_of_double_density(h: f64) -> f64 {
    let target = 2.0 * us76(h).unwrap().density;
    let (mut lo, mut hi) = (0.0, h);
    while hi - lo > 1e-6 {
        let mid = 0.5 * (lo + hi);
        if us76(mid).unwrap().density > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn captured_flow_saturates_far_above_the_limit_and_is_unchanged_below() {
    let p = limited();
    let free = unlimited();
    let p2_max = p.max_combustor_entry_pressure_psf;

    // Far below the limit (100,000 ft: p2 about 700 psf; doubled density about 1,400 psf).
    let h1 = 100_000.0;
    let h2 = altitude_of_double_density(h1);
    let (a1, a2) = (forces(&p, h1), forces(&p, h2));
    let (u1, u2) = (forces(&free, h1), forces(&free, h2));
    assert!(u2.engine.combustor_entry_pressure < 0.4 * p2_max);
    for (a, u) in [(&a1, &u1), (&a2, &u2)] {
        let r = a.engine.air_mass_flow / u.engine.air_mass_flow;
        assert!((r - 1.0).abs() < 0.01, "below the limit: flow ratio {r}");
    }
    let growth = a2.engine.air_mass_flow / a1.engine.air_mass_flow;
    let growth_free = u2.engine.air_mass_flow / u1.engine.air_mass_flow;
    println!("below: doubling density raises the captured flow {growth:.4}x (fixed inlet {growth_free:.4}x)");
    assert!((growth / growth_free - 1.0).abs() < 0.01);
    assert!(
        (growth_free - 2.0).abs() < 0.1,
        "fixed inlet: flow ~ density"
    );

    // Far above the limit (30,000 ft: p2_geom about 3 p2_max; doubled density about 6 p2_max).
    let h1 = 30_000.0;
    let h2 = altitude_of_double_density(h1);
    let (a1, a2) = (forces(&p, h1), forces(&p, h2));
    let (u1, u2) = (forces(&free, h1), forces(&free, h2));
    assert!(u1.engine.combustor_entry_pressure > 2.5 * p2_max);
    let growth = a2.engine.air_mass_flow / a1.engine.air_mass_flow;
    let growth_free = u2.engine.air_mass_flow / u1.engine.air_mass_flow;
    println!(
        "above: doubling density ({h1} -> {h2:.0} ft) raises the captured flow {growth:.4}x \
         (fixed inlet {growth_free:.4}x); captured fractions {:.3}, {:.3}; fuel flow {:.0} -> {:.0} lb/s",
        a1.engine.captured_fraction, a2.engine.captured_fraction, a1.fuel_flow, a2.fuel_flow
    );
    assert!(growth < 1.15, "captured flow must saturate, grew {growth}x");
    for a in [&a1, &a2] {
        let p2 = a.engine.combustor_entry_pressure;
        assert!(
            (p2 / p2_max - 1.0).abs() < 0.01,
            "p2 {p2} psf, limit {p2_max}"
        );
    }
}

#[test]
fn combustor_entry_pressure_never_exceeds_the_limit() {
    let p = limited();
    let free = unlimited();
    let mut above = 0;
    for h in [0.0, 20_000.0, 40_000.0, 60_000.0, 90_000.0] {
        for v in [6_000.0, 10_000.0, 15_000.0, 20_000.0, 25_000.0] {
            for alpha in [-0.08, 0.0, 0.1, 0.25] {
                let f = aero_propulsive_forces(&p, h, v, alpha, PHI).unwrap();
                let u = aero_propulsive_forces(&free, h, v, alpha, PHI).unwrap();
                let (p2, p2_geom) = (
                    f.engine.combustor_entry_pressure,
                    u.engine.combustor_entry_pressure,
                );
                assert!(p2 <= p.max_combustor_entry_pressure_psf * (1.0 + 1e-12));
                assert!(p2 <= p2_geom * (1.0 + 1e-12));
                let s = f.engine.captured_fraction;
                assert!((s - p2 / p2_geom).abs() < 1e-9 && s > 0.0 && s <= 1.0 + 1e-12);
                if p2_geom > p.max_combustor_entry_pressure_psf {
                    above += 1;
                }
            }
        }
    }
    assert!(
        above > 20,
        "the grid must reach above the limit ({above} points)"
    );
}

/// Second derivative d2(installed thrust)/dh dalpha and d2/dh2 by hyper-dual numbers against
/// central differences of the exact first derivatives, inside the pressure-limit blend.
#[test]
fn second_derivatives_are_exact_inside_the_limit_blend() {
    let p = limited();
    // p2_geom is close to p2_max here (captured fraction near 2^-0.1 = 0.93).
    let (h0, v0, a0) = (35_000.0, 10_000.0, 0.0);
    let s = aero_propulsive_forces(&p, h0, v0, a0, PHI)
        .unwrap()
        .engine
        .captured_fraction;
    assert!(
        s > 0.5 && s < 0.99,
        "captured fraction {s}: not in the blend"
    );
    let first_h = |h: f64, alpha: f64| -> f64 {
        let f = aero_propulsive_forces(
            &p,
            Dual64::new(h, 1.0),
            Dual64::from(v0),
            Dual64::from(alpha),
            Dual64::from(PHI),
        )
        .unwrap();
        f.thrust_installed.eps
    };
    let hd = |h1: f64, h2: f64, a1: f64, a2: f64| -> HyperDual64 {
        aero_propulsive_forces(
            &p,
            HyperDual64::new(h0, h1, h2, 0.0),
            HyperDual64::from(v0),
            HyperDual64::new(a0, a1, a2, 0.0),
            HyperDual64::from(PHI),
        )
        .unwrap()
        .thrust_installed
    };
    let d_hh = hd(1.0, 1.0, 0.0, 0.0).eps1eps2;
    let d_ha = hd(1.0, 0.0, 0.0, 1.0).eps1eps2;
    let (dh, da) = (1.0, 1e-5);
    let fd_hh = (first_h(h0 + dh, a0) - first_h(h0 - dh, a0)) / (2.0 * dh);
    let fd_ha = (first_h(h0, a0 + da) - first_h(h0, a0 - da)) / (2.0 * da);
    for (ad, fd, name) in [(d_hh, fd_hh, "d2T/dh2"), (d_ha, fd_ha, "d2T/dh dalpha")] {
        assert!(
            (ad - fd).abs() <= 1e-4 * fd.abs().max(1e-12) + 1e-9,
            "{name}: AD {ad} vs FD {fd}"
        );
    }
}

#[test]
fn invalid_limit_parameters_name_the_field() {
    for (json, field) in [
        (
            r#"{"max_combustor_entry_pressure_psf": -5.0}"#,
            "max_combustor_entry_pressure_psf",
        ),
        (
            r#"{"max_combustor_entry_pressure_psf": 0.0}"#,
            "max_combustor_entry_pressure_psf",
        ),
        (
            r#"{"combustor_pressure_limit_blend": 1.5}"#,
            "combustor_pressure_limit_blend",
        ),
        (
            r#"{"combustor_pressure_limit_blend": 0.0}"#,
            "combustor_pressure_limit_blend",
        ),
    ] {
        match VehicleParameters::from_json_str(json) {
            Err(VehicleError::InvalidParameter { field: f, .. }) => assert_eq!(f, field, "{json}"),
            other => panic!("{json}: expected an error naming {field}, got {other:?}"),
        }
    }
}
