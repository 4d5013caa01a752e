//! Vertical equilibrium (Eq. 9): the residual at the computed alpha, checked with the vehicle
//! crate's own residual function; the analytic vehicle's closed-form alpha; no-solution reports.

use ascent_energy_state::*;
use ascent_vehicle::{vertical_equilibrium_residual, VehicleParameters};

#[test]
fn eq9_residual_below_1e_minus_8_relative_at_the_computed_alpha() {
    let p = VehicleParameters::default();
    let mut checked = 0;
    for h in [20_000.0, 60_000.0, 100_000.0, 140_000.0, 160_000.0] {
        for v in [5_000.0, 10_000.0, 15_000.0, 20_000.0, 25_000.0] {
            for phi in [0.3, 1.0, 2.0] {
                for w in [150_000.0, 300_000.0] {
                    let Ok(Ok(pt)) = equilibrium_point(&p, h, v, phi, w) else {
                        continue;
                    };
                    // Independent residual: ascent-vehicle's Eq. (9) at the returned alpha.
                    let r = vertical_equilibrium_residual(&p, h, v, pt.alpha_rad, phi, w).unwrap();
                    assert!(
                        (r / w).abs() < 1e-8,
                        "h={h} V={v} phi={phi} W={w}: residual {r} lb at alpha {}",
                        pt.alpha_rad
                    );
                    assert!((pt.equilibrium_residual_lb - r).abs() <= 1e-9 * w);
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 60, "only {checked} equilibrium points found");
}

#[test]
fn analytic_vehicle_alpha_is_the_closed_form() {
    // L = q S cl_alpha alpha = W (flat Earth) => alpha = W / (q S cl_alpha).
    let a = AnalyticVehicle::default();
    for (h, v, w) in [
        (100_000.0, 5_000.0, 150_000.0),
        (150_000.0, 12_000.0, 100_000.0),
    ] {
        let q = 0.5 * a.density(h) * v * v;
        let exact = w / (q * a.reference_area_ft2 * a.lift_curve_slope_per_rad);
        let pt = equilibrium_point(&a, h, v, 1.0, w).unwrap().unwrap();
        assert!(
            (pt.alpha_rad - exact).abs() < 1e-12,
            "{} vs {exact}",
            pt.alpha_rad
        );
    }
}

#[test]
fn no_equilibrium_is_reported_with_its_reason() {
    let p = VehicleParameters::default();
    // 200,000 ft at 5,000 ft/s: far too little dynamic pressure to carry 150,000 lb.
    let r = equilibrium_point(&p, 200_000.0, 5_000.0, 1.0, 150_000.0).unwrap();
    assert_eq!(r, Err(AlphaSolution::LiftBelowRequiredAtAlphaMax));
    // Analytic vehicle limited to positive alpha with a tiny weight: too much lift.
    let a = AnalyticVehicle {
        alpha_min_rad: 0.05,
        ..AnalyticVehicle::default()
    };
    let r = equilibrium_point(&a, 20_000.0, 10_000.0, 1.0, 1_000.0).unwrap();
    assert_eq!(r, Err(AlphaSolution::LiftExceedsRequiredAtAlphaMin));
}

#[test]
fn bad_inputs_are_errors_naming_the_field() {
    let p = VehicleParameters::default();
    let e = equilibrium_point(&p, f64::NAN, 10_000.0, 1.0, 150_000.0).unwrap_err();
    assert!(
        matches!(e, EnergyStateError::InvalidInput { ref field, .. } if field == "h"),
        "{e}"
    );
    let e = equilibrium_point(&p, 60_000.0, 10_000.0, 1.0, -5.0).unwrap_err();
    assert!(
        matches!(e, EnergyStateError::InvalidInput { ref field, .. } if field == "W"),
        "{e}"
    );
    // Outside the vehicle model (Mach < 4.5): the vehicle's error names V.
    let e = equilibrium_point(&p, 60_000.0, 3_000.0, 1.0, 150_000.0).unwrap_err();
    assert!(e.to_string().contains("`V`"), "{e}");
}
