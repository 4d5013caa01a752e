//! Oblique shock, Prandtl-Meyer, isentropic and Rayleigh relations against NACA 1135 (Ames
//! Research Staff, 1953) tabulated values, and against independent forms of the same relations.

use ascent_vehicle::isentropic::{ln_area_ratio, supersonic_mach_from_ln_area_ratio};
use ascent_vehicle::oblique_shock::{max_deflection, oblique_shock};
use ascent_vehicle::prandtl_meyer::{prandtl_meyer_angle, prandtl_meyer_turn};
use ascent_vehicle::rayleigh;
use num_dual::{Dual64, HyperDual64};

const G: f64 = 1.4;

fn deg(x: f64) -> f64 {
    x.to_degrees()
}

#[test]
fn oblique_shock_naca_1135_values() {
    // (M1, deflection deg) -> (beta deg, p2/p1, M2): NACA 1135 chart/table values.
    let cases = [
        (2.0, 10.0, 39.31, 1.7066, 1.6405),
        (3.0, 20.0, 37.76, 3.7713, 1.9941),
    ];
    for (m, d, beta, pr, m2) in cases {
        let s = oblique_shock(m, f64::to_radians(d), G).unwrap();
        assert!(
            (deg(s.shock_angle) - beta).abs() < 0.02,
            "beta at M={m}, d={d}: {}",
            deg(s.shock_angle)
        );
        assert!(
            (s.pressure_ratio - pr).abs() / pr < 1e-3,
            "p2/p1 at M={m}, d={d}: {}",
            s.pressure_ratio
        );
        assert!(
            (s.mach - m2).abs() / m2 < 1e-3,
            "M2 at M={m}, d={d}: {}",
            s.mach
        );
    }
    // Maximum deflection (NACA 1135): 22.97 deg at M = 2, 34.07 deg at M = 3.
    assert!((deg(max_deflection(2.0, G)) - 22.97).abs() < 0.01);
    assert!((deg(max_deflection(3.0, G)) - 34.07).abs() < 0.01);
}

#[test]
fn oblique_shock_matches_the_naca_cubic() {
    // Weak root of the NACA 1135 cubic in x = sin^2(beta) (validation/reference/vehicle-model-sources.md).
    for m in [1.8, 3.0, 6.0, 12.0, 25.0] {
        for d in [0.02, 0.1, 0.2, 0.3] {
            if d >= max_deflection(m, G) {
                continue;
            }
            let (s2, m2) = (f64::sin(d).powi(2), m * m);
            let b = -(m2 + 2.0) / m2 - G * s2;
            let c = (2.0 * m2 + 1.0) / (m2 * m2) + ((G + 1.0).powi(2) / 4.0 + (G - 1.0) / m2) * s2;
            let dd = -f64::cos(d).powi(2) / (m2 * m2);
            // Trigonometric solution of the cubic: three real roots; the weak shock is the middle one.
            let p = c - b * b / 3.0;
            let q = 2.0 * b.powi(3) / 27.0 - b * c / 3.0 + dd;
            let r = 2.0 * (-p / 3.0).sqrt();
            let phi = (3.0 * q / (p * r)).acos() / 3.0;
            let mut roots: Vec<f64> = (0..3)
                .map(|k| r * (phi - 2.0 * std::f64::consts::PI * k as f64 / 3.0).cos() - b / 3.0)
                .collect();
            roots.sort_by(|a, b| a.partial_cmp(b).unwrap());
            let beta_cubic = roots[1].sqrt().asin();
            let beta = oblique_shock(m, d, G).unwrap().shock_angle;
            assert!(
                (beta - beta_cubic).abs() < 1e-9,
                "M={m} d={d}: {beta} vs cubic {beta_cubic}"
            );
        }
    }
}

#[test]
fn oblique_shock_derivatives_are_exact() {
    // d(p2/p1)/d(delta) and second derivative by AD against central differences.
    for (m, d) in [(3.0, 0.15), (10.0, 0.05), (20.0, 0.25)] {
        let h = 1e-5;
        let f = |x: f64| oblique_shock(m, x, G).unwrap().pressure_ratio;
        let ad = oblique_shock(HyperDual64::from(m), HyperDual64::new(d, 1.0, 1.0, 0.0), G)
            .unwrap()
            .pressure_ratio;
        let fd1 = (f(d + h) - f(d - h)) / (2.0 * h);
        let fd2 = (f(d + h) - 2.0 * f(d) + f(d - h)) / (h * h);
        assert!(
            (ad.eps1 - fd1).abs() < 1e-6 * fd1.abs(),
            "first derivative M={m}"
        );
        assert!(
            (ad.eps1eps2 - fd2).abs() < 1e-3 * fd2.abs(),
            "second derivative M={m}: {} vs {fd2}",
            ad.eps1eps2
        );
        let adm = oblique_shock(Dual64::new(m, 1.0), Dual64::from(d), G)
            .unwrap()
            .mach;
        let g = |x: f64| oblique_shock(x, d, G).unwrap().mach;
        let fdm = (g(m + 1e-6) - g(m - 1e-6)) / 2e-6;
        assert!((adm.eps - fdm).abs() < 1e-6 * fdm.abs());
    }
}

#[test]
fn prandtl_meyer_naca_1135_values() {
    for (m, nu) in [(2.0, 26.380), (3.0, 49.757), (5.0, 76.920)] {
        assert!(
            (deg(prandtl_meyer_angle(m, G)) - nu).abs() < 1e-3,
            "nu({m})"
        );
    }
    // Expanding Mach 2 by 23.377 deg gives nu = 49.757 deg, i.e. Mach 3, and
    // p3/p2 = (p0/p at M=2) / (p0/p at M=3) = 7.8244 / 36.733.
    let (m2, pr) = prandtl_meyer_turn(2.0, -f64::to_radians(49.757 - 26.380), G).unwrap();
    assert!((m2 - 3.0).abs() < 1e-4, "M = {m2}");
    assert!((pr - 7.8244 / 36.733).abs() < 1e-4, "p ratio = {pr}");
}

#[test]
fn isentropic_area_ratio_naca_1135() {
    for (m, a) in [(2.0f64, 1.6875), (3.0, 4.2346), (5.0, 25.000)] {
        let ar: f64 = ln_area_ratio(m, G).exp();
        assert!((ar - a).abs() / a < 1e-4, "A/A*({m}) = {ar}");
        let back = supersonic_mach_from_ln_area_ratio(f64::ln(a), G, "test").unwrap();
        assert!((back - m).abs() < 1e-3, "inverse at {m}: {back}");
    }
    assert!(supersonic_mach_from_ln_area_ratio(f64::ln(0.9), G, "test duct").is_err());
}

#[test]
fn rayleigh_naca_1135_values() {
    // (M, T0/T0*, p/p*, T/T*, p0/p0*)
    let cases = [
        (0.5f64, 0.69136, 1.77778, 0.79012, 1.11405),
        (2.0, 0.79339, 0.36364, 0.52893, 1.50310),
        (3.0, 0.65398, 0.17647, 0.28028, 3.42445),
    ];
    for (m, t0, p, t, p0) in cases {
        assert!(
            (rayleigh::total_temperature_ratio(m, G) - t0).abs() < 1e-5,
            "T0/T0* at {m}"
        );
        assert!(
            (rayleigh::pressure_ratio(m, G) - p).abs() < 1e-5,
            "p/p* at {m}"
        );
        assert!(
            (rayleigh::temperature_ratio(m, G) - t).abs() < 1e-5,
            "T/T* at {m}"
        );
        assert!(
            (rayleigh::total_pressure_ratio(m, G) - p0).abs() < 1e-4,
            "p0/p0* at {m}"
        );
    }
}

#[test]
fn combustor_closed_form_is_rayleigh_flow() {
    // Heat added to a Mach 3 stream (no mass addition): the closed-form exit state must satisfy
    // T0/T0*(M_exit) = chi and the Rayleigh pressure relation p2/p1 = (1 + g M1^2)/(1 + g M2^2).
    let r = 1716.56;
    let cp = G * r / (G - 1.0);
    let (m1, t1, p1) = (3.0f64, 1000.0f64, 500.0f64);
    let v1 = m1 * (G * r * t1).sqrt();
    let rho1 = p1 / (r * t1);
    let g = rho1 * v1;
    let k = (p1 + g * v1) / g;
    for heat_fraction in [0.0, 0.2, 0.4] {
        let h01 = cp * t1 + 0.5 * v1 * v1;
        let h0 = h01 * (1.0 + heat_fraction);
        let chi = rayleigh::choking_parameter(k, h0, G);
        let v2 = rayleigh::supersonic_exit_velocity(k, chi, G);
        let p2 = g * (k - v2);
        let t2 = p2 / (g / v2 * r);
        let m2 = v2 / (G * r * t2).sqrt();
        assert!((rayleigh::total_temperature_ratio(m2, G) - chi).abs() < 1e-12);
        let expected = (1.0 + G * m1 * m1) / (1.0 + G * m2 * m2);
        assert!((p2 / p1 - expected).abs() < 1e-12 * expected);
        if heat_fraction == 0.0 {
            assert!(
                (m2 - m1).abs() < 1e-9,
                "no heat must leave the state unchanged"
            );
        }
    }
}
