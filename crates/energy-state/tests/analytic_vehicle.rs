//! The energy-state method on the analytic vehicle (exponential atmosphere, flat Earth,
//! parabolic drag polar C_D = C_D0 + K C_L^2, constant thrust T and Isp) against its
//! hand-derived optimum (docs/energy-state.md, "Analytic test vehicle"):
//!
//! with phi = 1 optimal, u = V^2, D0 = a u, D_i = b / u, a = rho S C_D0 / 2, b = 2 K W^2/(rho S),
//! d/dh [V (1 - D/T)] = 0 at constant E gives (u/H + 2 g0)(D0 - D_i) = g0 (T - D0 - D_i), i.e.
//! the cubic (a/H) u^3 + 3 g0 a u^2 - (b/H + g0 T) u - g0 b = 0; the same for max E-dot.

use ascent_energy_state::*;
use ascent_vehicle::constants::G0;

const W: f64 = 150_000.0;

/// The positive root u of the optimality cubic at altitude h (bisection; the cubic is
/// negative at u = 0 and grows without bound).
fn optimal_u(a: &AnalyticVehicle, h: f64, w: f64) -> f64 {
    let rho = a.density(h);
    let s = a.reference_area_ft2;
    let hh = a.scale_height_ft;
    let ca = 0.5 * rho * s * a.zero_lift_drag_coefficient;
    let cb = 2.0 * a.induced_drag_factor * w * w / (rho * s);
    let t = a.max_thrust_lb;
    let f = |u: f64| ca / hh * u * u * u + 3.0 * G0 * ca * u * u - (cb / hh + G0 * t) * u - G0 * cb;
    let (mut lo, mut hi) = (1.0, 1.0e10);
    assert!(f(lo) < 0.0 && f(hi) > 0.0);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if f(m) < 0.0 {
            lo = m
        } else {
            hi = m
        }
    }
    0.5 * (lo + hi)
}

/// The stationarity residual G(h) = (u/H + 2 g0)(D0 - D_i) - g0 (T - D0 - D_i) at fixed E.
fn stationarity(a: &AnalyticVehicle, e: f64, h: f64, w: f64) -> f64 {
    let u = 2.0 * G0 * (e - h);
    let q = 0.5 * a.density(h) * u;
    let d0 = q * a.reference_area_ft2 * a.zero_lift_drag_coefficient;
    let di = a.induced_drag_factor * w * w / (q * a.reference_area_ft2);
    (u / a.scale_height_ft + 2.0 * G0) * (d0 - di) - G0 * (a.max_thrust_lb - d0 - di)
}

/// Hand-derived optimal altitude at energy e: the root of the stationarity residual
/// (bisection between 20,000 and 200,000 ft).
fn optimal_h(a: &AnalyticVehicle, e: f64, w: f64) -> f64 {
    let (mut lo, mut hi) = (20_000.0, 200_000.0f64.min(e - 1.0));
    let glo = stationarity(a, e, lo, w);
    assert!(
        glo * stationarity(a, e, hi, w) < 0.0,
        "no interior optimum at E = {e}"
    );
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if (stationarity(a, e, m, w) < 0.0) == (glo < 0.0) {
            lo = m
        } else {
            hi = m
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn optimum_over_altitude_matches_the_hand_derived_cubic() {
    let a = AnalyticVehicle::default();
    let opts = SearchOptions::default();
    for h_star in [100_000.0, 140_000.0, 170_000.0] {
        let u = optimal_u(&a, h_star, W);
        let e = h_star + u / (2.0 * G0);
        for obj in [PathObjective::MinimumFuel, PathObjective::MinimumTime] {
            let p = best_at_energy(&a, obj, e, W, 20_000.0, 200_000.0, &opts).unwrap();
            assert!(
                (p.altitude_ft - h_star).abs() < 5.0,
                "{obj:?} at E = {e:.0}: h = {:.1}, hand-derived {h_star}",
                p.altitude_ft
            );
            assert_eq!(p.phi, 1.0);
            // Equilibrium: L = W (flat Earth).
            assert!((p.lift_available_lb - W).abs() < 1e-8 * W);
        }
    }
}

#[test]
fn min_fuel_path_and_fuel_integral_match_the_hand_derived_locus() {
    let a = AnalyticVehicle::default();
    let e0 = 110_000.0 + 4_000.0f64.powi(2) / (2.0 * G0);
    let ef = 170_000.0 + 15_000.0f64.powi(2) / (2.0 * G0);
    let mission = Mission {
        initial_altitude_ft: 110_000.0,
        initial_velocity_ft_per_s: 4_000.0,
        initial_weight_lb: W,
        final_altitude_ft: 170_000.0,
        final_velocity_ft_per_s: 15_000.0,
        energy_state_weight_lb: W,
        altitude_floor_ft: 20_000.0,
        altitude_ceiling_ft: 200_000.0,
    };
    let options = EnergyStateOptions {
        energy_levels: 100,
        ..EnergyStateOptions::default()
    };
    let path = energy_state_path(&a, &mission, PathObjective::MinimumFuel, &options).unwrap();
    assert_eq!(path.status, PathStatus::Complete);
    for r in &path.rows {
        let h = optimal_h(&a, r.energy_height_ft, W);
        assert!(
            (r.altitude_ft - h).abs() < 5.0,
            "E {}: {} vs {h}",
            r.energy_height_ft,
            r.altitude_ft
        );
    }
    // Fuel = int dE W T / (Isp (T - D) V) along the hand-derived locus, Simpson, 2,000 steps.
    let integrand = |e: f64| {
        let h = optimal_h(&a, e, W);
        let v = (2.0 * G0 * (e - h)).sqrt();
        let q = 0.5 * a.density(h) * v * v;
        let s = a.reference_area_ft2;
        let d = q * s * a.zero_lift_drag_coefficient + a.induced_drag_factor * W * W / (q * s);
        let t = a.max_thrust_lb;
        (
            W * t / (a.specific_impulse_s * (t - d) * v),
            W / ((t - d) * v),
        )
    };
    let n = 2_000;
    let (mut fuel, mut time) = (0.0, 0.0);
    for i in 0..=n {
        let e = e0 + (ef - e0) * i as f64 / n as f64;
        let c = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let (f, t) = integrand(e);
        fuel += c * f;
        time += c * t;
    }
    let de = (ef - e0) / n as f64 / 3.0;
    fuel *= de;
    time *= de;
    assert!(
        ((path.fuel_lb - fuel) / fuel).abs() < 1e-3,
        "fuel {} vs {fuel}",
        path.fuel_lb
    );
    assert!(
        ((path.time_s - time) / time).abs() < 1e-3,
        "time {} vs {time}",
        path.time_s
    );
    // Both ends lie off the locus: zooms at E0 and Ef.
    assert_eq!(path.initial_zoom.energy_height_ft, e0);
    assert!((path.initial_zoom.to_altitude_ft - optimal_h(&a, e0, W)).abs() < 5.0);
    assert!(path.final_zoom.unwrap().from_altitude_ft < 170_000.0 - 1_000.0);
}

/// Constant altitude (floor and ceiling 1 ft apart), no induced drag: D = a V^2 and the
/// integrals are closed form. Fixed weight: time = W/(g0 sqrt(a T)) [atanh(V sqrt(a/T))],
/// fuel = (T/Isp) time; updated weight: ln(W_i/W_f) = sqrt(T/a)/(g0 Isp) [atanh(V sqrt(a/T))].
#[test]
fn integrals_match_closed_forms_at_constant_altitude_in_both_weight_modes() {
    let a = AnalyticVehicle {
        induced_drag_factor: 0.0,
        ..AnalyticVehicle::default()
    };
    let h = 100_000.0;
    let (v0, vf) = (3_000.0, 9_000.0);
    let mission = Mission {
        initial_altitude_ft: h,
        initial_velocity_ft_per_s: v0,
        initial_weight_lb: 300_000.0,
        final_altitude_ft: h,
        final_velocity_ft_per_s: vf,
        energy_state_weight_lb: W,
        altitude_floor_ft: h,
        altitude_ceiling_ft: h + 1.0,
    };
    let t = a.max_thrust_lb;
    let isp = a.specific_impulse_s;
    let mut options = EnergyStateOptions {
        energy_levels: 400,
        ..EnergyStateOptions::default()
    };
    let fixed = energy_state_path(&a, &mission, PathObjective::MinimumFuel, &options).unwrap();
    assert_eq!(fixed.status, PathStatus::Complete);
    // The optimum is at the ceiling (less drag); use its altitude for the closed form.
    let h_used = fixed.rows[0].altitude_ft;
    assert!((h_used - (h + 1.0)).abs() < 1e-6);
    let ca = 0.5 * a.density(h_used) * a.reference_area_ft2 * a.zero_lift_drag_coefficient;
    let at = |v: f64| (v * (ca / t).sqrt()).atanh();
    let (v0u, vfu) = (
        (2.0 * G0 * (mission.initial_energy_ft() - h_used)).sqrt(),
        (2.0 * G0 * (mission.final_energy_ft() - h_used)).sqrt(),
    );
    let time = W / (G0 * (ca * t).sqrt()) * (at(vfu) - at(v0u));
    let fuel = t / isp * time;
    assert!(
        ((fixed.time_s - time) / time).abs() < 1e-4,
        "time {} vs {time}",
        fixed.time_s
    );
    assert!(
        ((fixed.fuel_lb - fuel) / fuel).abs() < 1e-4,
        "fuel {} vs {fuel}",
        fixed.fuel_lb
    );
    options.weight_mode = WeightMode::Updated;
    let upd = energy_state_path(&a, &mission, PathObjective::MinimumFuel, &options).unwrap();
    let ln_ratio = (t / ca).sqrt() / (G0 * isp) * (at(vfu) - at(v0u));
    let fuel_u = 300_000.0 * (1.0 - (-ln_ratio).exp());
    assert!(
        ((upd.fuel_lb - fuel_u) / fuel_u).abs() < 1e-4,
        "fuel {} vs {fuel_u}",
        upd.fuel_lb
    );
    assert!((upd.final_weight_lb - (300_000.0 - upd.fuel_lb)).abs() < 1e-6);
    // The equilibrium weight follows the burned fuel.
    let last = upd.rows.last().unwrap();
    assert!((last.equilibrium_weight_lb - last.weight_lb).abs() < 1e-6 * last.weight_lb);
}

#[test]
fn unreachable_energy_gives_an_incomplete_path_not_a_panic() {
    // Thrust below the minimum drag 2 W sqrt(K C_D0) = 15,000 lb: E-dot < 0 everywhere.
    let a = AnalyticVehicle {
        max_thrust_lb: 10_000.0,
        ..AnalyticVehicle::default()
    };
    let mission = Mission {
        initial_weight_lb: W,
        ..Mission::default()
    };
    let path = energy_state_path(
        &a,
        &mission,
        PathObjective::MinimumFuel,
        &EnergyStateOptions::default(),
    )
    .unwrap();
    assert!(matches!(path.status, PathStatus::Incomplete { .. }));
    assert!(path.rows.is_empty() && path.final_zoom.is_none());
    assert!(initial_guess(&a, &path, &mission, &EnergyStateOptions::default()).is_err());
}
