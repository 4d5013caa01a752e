//! Characteristic times (Eq. 12, Table 1 conventions) and weights (Eq. 13), checked against
//! exact values and against the vehicle crate's state rates.

use ascent_energy_state::*;
use ascent_vehicle::{state_rates, VehicleParameters};

/// Table 1's flight-path-angle range, 1.57 - (-1.57) rad (the paper's rounded values, not pi).
const PAPER_GAMMA_RANGE: f64 = 1.57 + 1.57;

#[test]
fn altitude_time_constant_is_dh_over_v_exactly() {
    let p = VehicleParameters::default();
    let r = StateRanges::paper();
    assert_eq!(r.altitude_ft, 180_000.0);
    let c = characteristic_times(&p, 20_000.0, 5_000.0, 0.0, 1.0, 150_000.0, &r).unwrap();
    assert_eq!(c.t_altitude_s, 36.0); // the paper's 36 s at 5,000 ft/s
    for v in [10_000.0, 15_000.0, 25_000.0] {
        let c = characteristic_times(&p, 100_000.0, v, 0.02, 1.0, 150_000.0, &r).unwrap();
        assert_eq!(c.t_altitude_s, 180_000.0 / v);
    }
}

#[test]
fn table1_ranges_match_the_paper() {
    let r = StateRanges::paper();
    assert_eq!(r.energy_ft, 9.5e6);
    assert_eq!(r.weight_lb, 250_000.0);
    assert!((r.flight_path_angle_rad - PAPER_GAMMA_RANGE).abs() < 1e-12);
}

#[test]
fn energy_gamma_weight_times_from_the_vehicle_state_rates_and_eq13() {
    let p = VehicleParameters::default();
    let r = StateRanges::paper();
    let w0 = 150_000.0;
    for (h, v, a, phi) in [
        (60_000.0, 10_000.0, 0.05, 1.0),
        (140_000.0, 20_000.0, -0.05, 0.8),
    ] {
        let c = characteristic_times(&p, h, v, a, phi, w0, &r).unwrap();
        let (rates, _) = state_rates(&p, [h, v, 0.0, w0], [a, phi]).unwrap();
        let rel = |x: f64, y: f64| ((x - y) / y).abs();
        assert!(rel(c.t_energy_s, 9.5e6 / rates.energy_rate.abs()) < 1e-12);
        assert!(
            rel(
                c.t_flight_path_angle_s,
                PAPER_GAMMA_RANGE / rates.flight_path_angle_rate.abs()
            ) < 1e-9
        );
        assert!(rel(c.t_weight_s, 250_000.0 / -rates.weight_rate) < 1e-12);
        // Eq. (13): w_i = t_i W_f-dot = (t_i / t_W) dW.
        assert!(rel(c.w_energy_lb, c.t_energy_s / c.t_weight_s * 250_000.0) < 1e-12);
        assert!(rel(c.w_altitude_lb, c.t_altitude_s / c.t_weight_s * 250_000.0) < 1e-12);
        assert!(rel(c.w_weight_lb, 250_000.0) < 1e-12);
    }
}

#[test]
fn tables_cover_the_papers_13_points_and_25_rows() {
    let p = VehicleParameters::default();
    let t = time_scale_analysis(&p, 150_000.0, 1.0).unwrap();
    assert_eq!(t.points.len(), 13);
    assert_eq!(t.points.iter().map(|p| p.rows.len()).sum::<usize>(), 25);
    // The paper's own Table 3 has point 7 as the only point with t_W < t_E.
    assert_eq!(
        t.conclusions.paper_points_weight_faster_than_energy_minima,
        vec![7]
    );
    for pt in &t.points {
        let m = pt.minima.expect("minima at every paper point");
        assert_eq!(m.t_altitude_s, 180_000.0 / pt.velocity_ft_per_s);
    }
    let text = time_scale_table_text(&t);
    assert!(text.contains("Table 3"));
    let e = time_scale_analysis(&p, 150_000.0, 3.0).unwrap_err();
    assert!(
        matches!(e, EnergyStateError::InvalidInput { ref field, .. } if field == "time_scale_phi")
    );
}
