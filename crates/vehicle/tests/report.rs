//! The condition report (what `ascent vehicle --h --v --alpha --phi [--weight]` prints).

use ascent_vehicle::{condition_report, condition_report_json, state_rates, VehicleParameters};

#[test]
fn report_is_consistent_with_the_equations_and_serializes() {
    let p = VehicleParameters::default();
    let (h, v, alpha, phi) = (60_000.0, 10_000.0, 0.05, 1.0);
    let r = condition_report(&p, h, v, alpha, phi, 0.0, None).unwrap();
    assert_eq!(r.weight_lb, 300_000.0);
    // Eqs. (1)-(3) hold between the reported numbers.
    assert!((r.t_x_lb - (r.thrust_lb + r.x_plume_lb + r.x_turn_lb)).abs() < 1e-6 * r.t_x_lb.abs());
    assert!((r.t_z_lb - (r.z_plume_lb + r.z_turn_lb)).abs() < 1e-6 * r.t_z_lb.abs());
    let l_avail = r.lift_lb + r.t_x_lb * alpha.sin() - r.t_z_lb * alpha.cos();
    assert!((r.lift_available_lb - l_avail).abs() < 1e-6 * l_avail.abs());
    let th_inst = r.t_x_lb * alpha.cos() + r.t_z_lb * alpha.sin();
    assert!((r.thrust_installed_lb - th_inst).abs() < 1e-6 * th_inst.abs());
    assert!((r.isp_s.unwrap() - th_inst / r.fuel_flow_lb_per_s).abs() < 1e-9 * r.isp_s.unwrap());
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
