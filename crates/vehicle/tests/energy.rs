//! Equations of motion: energy consistency, vertical equilibrium and input validation.

use ascent_vehicle::constants::G0;
use ascent_vehicle::{
    aero_propulsive_forces, energy_height, equilibrium_angle_of_attack, rates_from_forces,
    state_rates, velocity_from_energy_height, VehicleError, VehicleParameters,
};

#[test]
fn energy_is_conserved_without_thrust_and_drag() {
    // With Th_installed and D removed, E = h + V^2/(2 g0) is conserved: the gravity terms of
    // h-dot and V-dot cancel in the chain-rule rate h-dot + V V-dot / g0.
    let p = VehicleParameters::default();
    for (h, v, gamma) in [
        (40_000.0, 6_000.0, 0.3),
        (120_000.0, 18_000.0, -0.2),
        (160_000.0, 24_000.0, 0.05),
    ] {
        let mut f = aero_propulsive_forces(&p, h, v, 0.05, 1.0).unwrap();
        f.thrust_installed = 0.0;
        f.drag = 0.0;
        let r = rates_from_forces(h, v, gamma, 200_000.0, &f);
        let chain = r.altitude_rate + v * r.velocity_rate / G0;
        assert!(
            chain.abs() < 1e-9 * r.altitude_rate.abs().max(1.0),
            "chain-rule E-dot = {chain}"
        );
    }
}

#[test]
fn energy_rate_matches_the_integrated_states() {
    // For arbitrary conditions d/dt E(h, V) from h-dot and V-dot equals Eq. (4).
    let p = VehicleParameters::default();
    for (h, v, gamma, w, alpha, phi) in [
        (38_000.0, 5_800.0, 0.0, 300_000.0, 0.0, 0.4),
        (90_000.0, 14_000.0, 0.1, 180_000.0, 0.1, 0.9),
    ] {
        let (r, _) = state_rates(&p, [h, v, gamma, w], [alpha, phi]).unwrap();
        let chain = r.altitude_rate + v * r.velocity_rate / G0;
        assert!(
            (chain - r.energy_rate).abs() < 1e-9 * r.energy_rate.abs(),
            "{chain} vs {}",
            r.energy_rate
        );
    }
    let e = energy_height(38_000.0f64, 5_800.0);
    assert!((e - 560_782.0).abs() < 1.0, "E0 = {e}");
    assert!((velocity_from_energy_height(e, 38_000.0).unwrap() - 5_800.0).abs() < 1e-9);
    assert!(velocity_from_energy_height(1_000.0, 2_000.0).is_err());
}

#[test]
fn vertical_equilibrium_gives_zero_flight_path_rate() {
    let p = VehicleParameters::default();
    for (h, v) in [(60_000.0, 10_000.0), (120_000.0, 20_000.0)] {
        let alpha = equilibrium_angle_of_attack(&p, h, v, 1.0, 150_000.0)
            .unwrap()
            .expect("equilibrium exists");
        let (r, _) = state_rates(&p, [h, v, 0.0, 150_000.0], [alpha, 1.0]).unwrap();
        assert!(
            r.flight_path_angle_rate.abs() < 1e-12,
            "gamma-dot = {}",
            r.flight_path_angle_rate
        );
    }
}

#[test]
fn invalid_inputs_are_errors_naming_the_input() {
    let p = VehicleParameters::default();
    let cases: [(&str, [f64; 4], [f64; 2]); 7] = [
        ("h", [f64::NAN, 10_000.0, 0.0, 1e5], [0.0, 1.0]),
        ("V", [60_000.0, -1.0, 0.0, 1e5], [0.0, 1.0]),
        ("V", [60_000.0, 3_000.0, 0.0, 1e5], [0.0, 1.0]),
        ("alpha", [60_000.0, 10_000.0, 0.0, 1e5], [0.4, 1.0]),
        ("phi", [60_000.0, 10_000.0, 0.0, 1e5], [0.0, -0.1]),
        ("gamma", [60_000.0, 10_000.0, f64::NAN, 1e5], [0.0, 1.0]),
        ("W", [60_000.0, 10_000.0, 0.0, -5.0], [0.0, 1.0]),
    ];
    for (name, x, u) in cases {
        match state_rates(&p, x, u) {
            Err(VehicleError::InputOutOfRange { input, .. }) => assert_eq!(input, name),
            other => panic!("expected an error naming {name}, got {other:?}"),
        }
    }
}

#[test]
fn no_failures_inside_the_validity_range() {
    // Every condition inside the stated validity range evaluates (no detached shock, unstart or
    // NaN): 0..280,000 ft, Mach >= mach_min up to 30,000 ft/s, the alpha range, 0 <= phi <= max.
    let p = VehicleParameters::default();
    let mut evaluated = 0;
    for ih in 0..=14 {
        let h = ih as f64 * 20_000.0;
        for iv in 0..=13 {
            let v = 4_000.0 + iv as f64 * 2_000.0;
            for ia in 0..=7 {
                let alpha = p.alpha_min_rad + (p.alpha_max_rad - p.alpha_min_rad) * ia as f64 / 7.0;
                for phi in [0.0, 0.5, 1.0, p.max_equivalence_ratio] {
                    match aero_propulsive_forces(&p, h, v, alpha, phi) {
                        Ok(f) => {
                            evaluated += 1;
                            assert!(f.lift_available.is_finite() && f.thrust_installed.is_finite());
                        }
                        Err(VehicleError::InputOutOfRange { input, .. }) => {
                            assert_eq!(input, "V", "h={h} V={v}")
                        }
                        Err(e) => panic!("h={h} V={v} alpha={alpha} phi={phi}: {e}"),
                    }
                }
            }
        }
    }
    assert!(evaluated > 5_000, "{evaluated}");
}
