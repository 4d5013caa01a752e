//! The built-in vehicle's state rates (h-dot, V-dot, gamma-dot, W-dot; Eqs. 4-7) and their
//! exact derivatives, which the exact-Hessian SQP on the SSTO problems uses: the whole 4 x 6
//! Jacobian in (h, V, gamma, W, alpha, phi) by dual numbers and all 4 x 21 second
//! derivatives by hyper-dual numbers, against Richardson-extrapolated central differences of
//! the f64 rates (and of the exact first derivatives), at 12 points across the envelope: low
//! and high dynamic pressure, the combustor-entry pressure limit, phi near 0 and inside the
//! burned-fraction blend at 1, the thermal-choking cap at low speed, the surfaces' shock /
//! expansion blends, the atmosphere's layer boundary, climbing and descending flight.

use ascent_vehicle::{state_rates, VehicleParameters};
use num_dual::{Dual64, DualNum, HyperDual64};

const NAMES: [&str; 6] = ["h", "V", "gamma", "W", "alpha", "phi"];
/// Typical magnitudes (ft, ft/s, rad, lb, rad, 1): the absolute error floor of each input.
const SCALE: [f64; 6] = [1_000.0, 100.0, 0.01, 1_000.0, 0.01, 0.01];
/// Central-difference steps (the same units).
const STEP: [f64; 6] = [2.0, 0.2, 2e-5, 2.0, 2e-5, 2e-5];

fn rates<D: DualNum<Primitive = f64> + Copy>(p: &VehicleParameters, x: [D; 6]) -> [D; 4] {
    let (r, _) = state_rates(p, [x[0], x[1], x[2], x[3]], [x[4], x[5]])
        .unwrap_or_else(|e| panic!("a valid point: {e}"));
    [
        r.altitude_rate,
        r.velocity_rate,
        r.flight_path_angle_rate,
        r.weight_rate,
    ]
}

/// Richardson's extrapolation of the central difference of `f` along input `j` at `x`:
/// (4 D(h/2) - D(h)) / 3, error O(h^4).
fn central_difference(f: &dyn Fn([f64; 6]) -> [f64; 4], x: [f64; 6], j: usize) -> [f64; 4] {
    let d = |h: f64| {
        let (mut up, mut dn) = (x, x);
        up[j] += h;
        dn[j] -= h;
        let (a, b) = (f(up), f(dn));
        [0, 1, 2, 3].map(|k| (a[k] - b[k]) / (2.0 * h))
    };
    let (coarse, fine) = (d(STEP[j]), d(0.5 * STEP[j]));
    [0, 1, 2, 3].map(|k| (4.0 * fine[k] - coarse[k]) / 3.0)
}

/// Agreement to 1e-7 relative, with a floor of 1e-10 of the entry's typical magnitude: the
/// differences agree with the exact values to about 1e-9 (measured: the largest error is 2x
/// a 1e-9 / 1e-12 tolerance), and an exact value off by 1e-4 relative fails at every entry.
fn assert_close(what: &str, exact: f64, difference: f64, magnitude: f64, x: [f64; 6]) {
    let tol = 1e-7 * exact.abs().max(difference.abs()) + 1e-10 * magnitude;
    assert!(
        (exact - difference).abs() <= tol,
        "{what} at (h, V, gamma, W, alpha, phi) = {x:?}: exact {exact:e}, central difference {difference:e}"
    );
}

fn check_point(p: &VehicleParameters, x: [f64; 6]) {
    let value = |x: [f64; 6]| rates(p, x);
    let r0 = value(x);
    // first derivatives: the 4 x 6 Jacobian
    let first = |x: [f64; 6], i: usize| -> [f64; 4] {
        let mut xd = x.map(Dual64::from);
        xd[i] = Dual64::new(x[i], 1.0);
        rates(p, xd).map(|r| r.eps)
    };
    for j in 0..6 {
        let exact = first(x, j);
        let difference = central_difference(&value, x, j);
        for k in 0..4 {
            assert_close(
                &format!("d rate{k} / d {}", NAMES[j]),
                exact[k],
                difference[k],
                r0[k].abs().max(1.0) / SCALE[j],
                x,
            );
        }
    }
    // second derivatives: the 21 pairs i <= j, against differences of the exact first
    // derivative along j
    for i in 0..6 {
        for j in i..6 {
            let mut xh = x.map(HyperDual64::from);
            xh[i].eps1 = 1.0;
            xh[j].eps2 = 1.0;
            let exact = rates(p, xh).map(|r| r.eps1eps2);
            let difference = central_difference(&|y| first(y, i), x, j);
            let slope = first(x, i);
            for k in 0..4 {
                assert_close(
                    &format!("d2 rate{k} / d {} d {}", NAMES[i], NAMES[j]),
                    exact[k],
                    difference[k],
                    slope[k].abs().max(r0[k].abs() / SCALE[i]).max(1e-12) / SCALE[j],
                    x,
                );
            }
        }
    }
}

/// The default vehicle with the throttle range widened to phi = 2 (the rich side of the
/// burned-fraction blend inside the validity range), as in derivatives.rs.
fn rich() -> VehicleParameters {
    VehicleParameters {
        max_equivalence_ratio: 2.0,
        ..VehicleParameters::default()
    }
}

#[test]
fn jacobian_and_hessian_of_the_state_rates_across_the_envelope() {
    let p = rich();
    let tau_u = p.geometry().upper_surface_angle_rad;
    let points = [
        // low speed, the thermal-choking cap active
        [20_000.0, 5_000.0, 0.0, 300_000.0, 0.1, 1.5],
        [38_000.0, 5_800.0, 0.05, 290_000.0, 0.0, 0.5],
        // inside the combustor-entry pressure limit blend, and far above it (high q)
        [35_000.0, 10_000.0, 0.02, 250_000.0, 0.0, 1.0],
        [25_000.0, 18_000.0, -0.02, 200_000.0, 0.05, 1.2],
        // low dynamic pressure, climbing steeply
        [160_000.0, 8_000.0, 0.1, 150_000.0, 0.15, 0.3],
        // phi near 0 at high speed
        [115_000.0, 24_500.0, 0.01, 130_000.0, 0.02, 0.05],
        // phi inside the burned-fraction blend; the nacelle's and the upper surface's blends
        [60_000.0, 10_000.0, 0.0, 220_000.0, 0.005, 1.02],
        [60_000.0, 10_000.0, 0.0, 220_000.0, tau_u - 0.005, 0.98],
        // the atmosphere's layer boundary (36,089 ft), steep climb
        [36_100.0, 7_000.0, 0.3, 280_000.0, 0.05, 0.7],
        // mid-envelope, descending and climbing
        [80_000.0, 12_000.0, 0.02, 200_000.0, 0.04, 0.9],
        [140_000.0, 20_000.0, -0.1, 140_000.0, 0.08, 0.98],
        [100_000.0, 15_000.0, 0.5, 180_000.0, -0.05, 1.6],
    ];
    for x in points {
        check_point(&p, x);
    }
}
