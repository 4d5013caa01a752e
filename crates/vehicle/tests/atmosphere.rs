//! US Standard Atmosphere 1976 against the standard's tabulated values, the hydrostatic
//! equation, and smoothness at the layer boundaries.

use ascent_vehicle::atmosphere::{geopotential_altitude, AIR_GAS_CONSTANT, GEOPOTENTIAL_RADIUS};
use ascent_vehicle::constants::G0;
use ascent_vehicle::{gravity, us76, VehicleError};
use num_dual::Dual64;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn tabulated_values() {
    // (h ft, T R, p psf, rho slug/ft^3, a ft/s) from the US76 tables (English edition),
    // validation/reference/vehicle-model-sources.md.
    let sea = us76(0.0f64).unwrap();
    assert!((sea.temperature - 518.67).abs() < 1e-9);
    assert!(rel(sea.pressure, 2116.2166) < 1e-9);
    assert!(
        rel(sea.density, 2.376892e-3) < 1e-4,
        "rho0 = {}",
        sea.density
    );
    assert!(
        rel(sea.speed_of_sound, 1116.45) < 1e-4,
        "a0 = {}",
        sea.speed_of_sound
    );

    let a = us76(38_000.0f64).unwrap();
    assert!((a.temperature - 389.97).abs() < 1e-9);
    assert!(rel(a.pressure, 432.64) < 1e-4, "p(38k) = {}", a.pressure);
    assert!(rel(a.density, 6.4630e-4) < 2e-4, "rho(38k) = {}", a.density);
    assert!(
        (a.speed_of_sound - 968.1).abs() < 0.1,
        "a(38k) = {}",
        a.speed_of_sound
    );

    let b = us76(200_000.0f64).unwrap();
    assert!(
        (b.temperature - 439.89).abs() < 0.01,
        "T(200k) = {}",
        b.temperature
    );
    assert!(rel(b.pressure, 0.40231) < 5e-4, "p(200k) = {}", b.pressure);
    assert!(rel(b.density, 5.328e-7) < 1e-3, "rho(200k) = {}", b.density);
}

#[test]
fn layer_base_pressures_are_reproduced() {
    // The base pressures of the tabulated layers follow from integrating the lower layers, so
    // evaluating just outside the blend band and extrapolating checks the layer chaining: at
    // 2,000 ft (geopotential) above each base the isothermal / gradient formulas of the base
    // must match the standard's base values used by the table.
    let bases = [
        (36_089.24, 389.97, 472.6805),
        (65_616.80, 389.97, 114.3454),
        (154_199.48, 487.17, 2.316326),
    ];
    for (hb, tb, pb) in bases {
        let big_h: f64 = hb + 2_000.0;
        let z = GEOPOTENTIAL_RADIUS * big_h / (GEOPOTENTIAL_RADIUS - big_h);
        let atm = us76(z).unwrap();
        let lapse = (atm.temperature - tb) / 2_000.0;
        let expected_p = if lapse.abs() < 1e-12 {
            pb * (-G0 * 2_000.0 / (AIR_GAS_CONSTANT * tb)).exp()
        } else {
            pb * (atm.temperature / tb).powf(-G0 / (AIR_GAS_CONSTANT * lapse))
        };
        assert!(
            rel(atm.pressure, expected_p) < 1e-9,
            "H = {big_h}: {} vs {expected_p}",
            atm.pressure
        );
    }
}

#[test]
fn hydrostatic_equation_holds_exactly() {
    // dp/dz = -rho g0 (dH/dz), with dH/dz = (r0 / (r0 + z))^2, everywhere (also in the blend
    // bands, up to the blend's small effect on T: checked away from them here).
    for z in [
        5_000.0, 30_000.0, 50_000.0, 90_000.0, 130_000.0, 160_000.0, 200_000.0, 260_000.0,
    ] {
        let atm = us76(Dual64::new(z, 1.0)).unwrap();
        let dh_dz = (GEOPOTENTIAL_RADIUS / (GEOPOTENTIAL_RADIUS + z)).powi(2);
        let expected = -atm.density.re * G0 * dh_dz;
        assert!(
            rel(atm.pressure.eps, expected) < 1e-10,
            "z = {z}: {} vs {expected}",
            atm.pressure.eps
        );
    }
}

#[test]
fn smooth_across_layer_boundaries() {
    // Derivatives of T and rho by AD agree with central differences inside and at the edges of
    // the blend bands, and dT/dz changes continuously through each boundary.
    for hb in [
        36_089.24, 65_616.80, 104_986.88, 154_199.48, 167_322.83, 232_939.63,
    ] {
        for offset in [-500.0, -250.0, 0.0, 250.0, 500.0] {
            let big_h: f64 = hb + offset;
            let z = GEOPOTENTIAL_RADIUS * big_h / (GEOPOTENTIAL_RADIUS - big_h);
            let ad = us76(Dual64::new(z, 1.0)).unwrap();
            let step = 0.5;
            let up = us76(z + step).unwrap();
            let dn = us76(z - step).unwrap();
            let fd_t = (up.temperature - dn.temperature) / (2.0 * step);
            let fd_rho = (up.density - dn.density) / (2.0 * step);
            assert!(
                (ad.temperature.eps - fd_t).abs() < 1e-8,
                "dT/dz at H = {big_h}: {} vs {fd_t}",
                ad.temperature.eps
            );
            assert!(
                (ad.density.eps - fd_rho).abs() < 1e-6 * fd_rho.abs() + 1e-16,
                "drho/dz at H = {big_h}"
            );
        }
        // Within the band T stays within 0.25 R of the standard's piecewise-linear profile.
        let z_of = |big_h: f64| GEOPOTENTIAL_RADIUS * big_h / (GEOPOTENTIAL_RADIUS - big_h);
        for i in -10..=10 {
            let big_h = hb + 50.0 * i as f64;
            let t = us76(z_of(big_h)).unwrap().temperature;
            let t_standard = standard_temperature(big_h);
            assert!(
                (t - t_standard).abs() < 0.25,
                "T at H = {big_h}: {t} vs {t_standard}"
            );
        }
    }
}

/// The standard's piecewise-linear temperature (R) at geopotential altitude H (ft).
fn standard_temperature(big_h: f64) -> f64 {
    let bases = [
        (0.0, 518.67, -0.00356616),
        (36_089.24, 389.97, 0.0),
        (65_616.80, 389.97, 0.00054864),
        (104_986.88, 411.57, 0.00153619),
        (154_199.48, 487.17, 0.0),
        (167_322.83, 487.17, -0.00153619),
        (232_939.63, 386.37, -0.00109728),
    ];
    let (hb, tb, l) = bases.iter().rev().find(|b| b.0 <= big_h).copied().unwrap();
    tb + l * (big_h - hb)
}

#[test]
fn geopotential_and_gravity() {
    let z: f64 = 100_000.0;
    assert!((geopotential_altitude(z) - 99_522.8).abs() < 0.5);
    // g = mu/R^2: at the surface 32.147 ft/s^2 (equatorial radius), inverse square with h.
    assert!((gravity(0.0f64) - 32.147).abs() < 1e-3);
    let ratio = gravity(200_000.0f64) / gravity(0.0f64);
    let expected = (20_925_646.0f64 / 21_125_646.0).powi(2);
    assert!((ratio - expected).abs() < 1e-14);
}

#[test]
fn out_of_range_altitudes_are_errors() {
    for h in [-1.0, 300_000.0, f64::NAN, f64::INFINITY] {
        match us76(h) {
            Err(VehicleError::InputOutOfRange { input, .. }) => assert_eq!(input, "h"),
            other => panic!("expected an altitude error for {h}, got {other:?}"),
        }
    }
}
