//! The condition report (what `ascent vehicle --h --v --alpha --phi [--weight]` prints).

use ascent_vehicle::{condition_report, condition_report_json, state_rates, VehicleParameters};

/// validation/reference/vehicle-points.json: the independent CasADi port of the vehicle
/// (validation/peers/casadi/hypersonic_vehicle.py) evaluated at 30 points across the
/// envelope (every blend of the model, phi = 0 and 1, the inlet pressure limit, the choking
/// cap), with every quantity of the report.
const VEHICLE_POINTS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../validation/reference/vehicle-points.json"
);

/// Every quantity of the condition report at every reference point equals the CasADi port's
/// value to 1e-9 relative (|a - b| <= 1e-9 max(|a|, |b|, 1e-12); measured 6.5e-13); a
/// quantity the port leaves out (Isp and energy per fuel at phi = 0) is null here.
#[test]
fn report_matches_the_independent_port_at_the_reference_points() {
    let p = VehicleParameters::default();
    let reference: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(VEHICLE_POINTS).unwrap()).unwrap();
    let points = reference["points"].as_array().unwrap();
    assert!(points.len() >= 30);
    let mut compared = 0;
    for point in points {
        let input = |k: &str| point["inputs"][k].as_f64().unwrap();
        let r = condition_report(
            &p,
            input("h_ft"),
            input("v_ft_per_s"),
            input("alpha_rad"),
            input("phi"),
            input("gamma_rad"),
            Some(input("weight_lb")),
        )
        .unwrap_or_else(|e| panic!("{}: {e}", point["label"]));
        let ours: serde_json::Value = serde_json::from_str(&condition_report_json(&r)).unwrap();
        let values = point["values"].as_object().unwrap();
        assert!(
            values.len() >= 45,
            "{}: {} values",
            point["label"],
            values.len()
        );
        for (key, theirs) in values {
            let theirs = theirs.as_f64().unwrap();
            let mine = ours[key]
                .as_f64()
                .unwrap_or_else(|| panic!("{}: the report has no number {key}", point["label"]));
            let scale = mine.abs().max(theirs.abs()).max(1e-12);
            assert!(
                (mine - theirs).abs() <= 1e-9 * scale,
                "{}: {key} = {mine}, the port {theirs}",
                point["label"]
            );
            compared += 1;
        }
        for key in ["isp_s", "energy_per_fuel_ft_per_lb"] {
            if !values.contains_key(key) {
                assert!(ours[key].is_null(), "{}: {key} is not null", point["label"]);
            }
        }
    }
    assert!(compared >= 30 * 45);
}

#[test]
fn report_serializes_and_agrees_with_the_state_rates() {
    let p = VehicleParameters::default();
    let (h, v, alpha, phi) = (60_000.0, 10_000.0, 0.05, 1.0);
    let r = condition_report(&p, h, v, alpha, phi, 0.0, None).unwrap();
    assert_eq!(r.weight_lb, 300_000.0);
    let (rates, _) = state_rates(&p, [h, v, 0.0, 300_000.0], [alpha, phi]).unwrap();
    assert_eq!(r.energy_rate_ft_per_s, rates.energy_rate);
    let json = condition_report_json(&r);
    let parsed: serde_json::Value = serde_json::from_str(&json).unwrap();
    for key in [
        "lift_lb",
        "x_turn_lb",
        "z_plume_lb",
        "c_tz",
        "isp_s",
        "fuel_flow_lb_per_s",
        "choking_margin",
        "energy_rate_ft_per_s",
    ] {
        assert!(
            parsed.get(key).is_some_and(|x| x.is_number()),
            "{key} missing in {json}"
        );
    }
    // Same input, same output, bit for bit.
    assert_eq!(
        json,
        condition_report_json(&condition_report(&p, h, v, alpha, phi, 0.0, None).unwrap())
    );
    // phi = 0: no Isp.
    assert!(condition_report(&p, h, v, alpha, 0.0, 0.0, None)
        .unwrap()
        .isp_s
        .is_none());
    assert!(condition_report(&p, h, v, alpha, phi, 0.0, Some(-1.0)).is_err());
}
