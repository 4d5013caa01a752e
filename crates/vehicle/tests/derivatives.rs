//! Exact derivatives (num-dual) of every force and state rate against central differences over
//! a grid of the envelope, including points inside the smooth blends; and second derivatives.

use ascent_vehicle::{aero_propulsive_forces, state_rates, Forces, VehicleParameters};
use num_dual::{Dual64, HyperDual64};

fn outputs<D: num_dual::DualNum<Primitive = f64> + Copy>(f: &Forces<D>) -> [(&'static str, D); 13] {
    [
        ("lift", f.lift),
        ("drag", f.drag),
        ("thrust", f.thrust),
        ("x_turn", f.x_turn),
        ("z_turn", f.z_turn),
        ("x_plume", f.x_plume),
        ("z_plume", f.z_plume),
        ("t_x", f.t_x),
        ("t_z", f.t_z),
        ("lift_available", f.lift_available),
        ("thrust_installed", f.thrust_installed),
        ("fuel_flow", f.fuel_flow),
        ("combustor_exit_mach", f.engine.combustor_exit_mach),
    ]
}

/// Input scales (ft, ft/s, rad, -) used for steps and for the absolute error floor.
const SCALE: [f64; 4] = [1_000.0, 100.0, 0.01, 0.01];
const STEP: [f64; 4] = [0.5, 0.02, 2e-6, 2e-6];

fn check_point(p: &VehicleParameters, x: [f64; 4]) {
    let eval = |x: [f64; 4]| aero_propulsive_forces(p, x[0], x[1], x[2], x[3]).unwrap();
    for dir in 0..4 {
        let mut xd = x.map(Dual64::from);
        xd[dir] = Dual64::new(x[dir], 1.0);
        let ad = aero_propulsive_forces(p, xd[0], xd[1], xd[2], xd[3]).unwrap();
        let mut up = x;
        let mut dn = x;
        up[dir] += STEP[dir];
        dn[dir] -= STEP[dir];
        let (fu, fd) = (eval(up), eval(dn));
        for ((name, a), ((_, u), (_, d))) in outputs(&ad)
            .iter()
            .zip(outputs(&fu).iter().zip(outputs(&fd).iter()))
        {
            let fdiff = (u - d) / (2.0 * STEP[dir]);
            let magnitude = a.re.abs().max(u.abs());
            let tol = 2e-5 * a.eps.abs().max(fdiff.abs()) + 1e-7 * magnitude / SCALE[dir];
            assert!(
                (a.eps - fdiff).abs() <= tol,
                "d{name}/d{} at h={}, V={}, alpha={}, phi={}: AD {} vs FD {fdiff}",
                ["h", "V", "alpha", "phi"][dir],
                x[0],
                x[1],
                x[2],
                x[3],
                a.eps
            );
        }
    }
}

/// The default vehicle with the throttle range widened to phi = 2, so that the rich side of
/// the burned-fraction blend (and phi > 1 generally) is inside the validity range.
fn rich() -> VehicleParameters {
    VehicleParameters {
        max_equivalence_ratio: 2.0,
        ..VehicleParameters::default()
    }
}

#[test]
fn first_derivatives_over_the_envelope() {
    let p = rich();
    for h in [25_000.0, 70_000.0, 115_000.0, 160_000.0] {
        for v in [6_000.0, 12_000.0, 18_000.0, 24_500.0] {
            for alpha in [-0.07, 0.0, 0.08, 0.2] {
                for phi in [0.3, 0.97, 1.6] {
                    check_point(&p, [h, v, alpha, phi]);
                }
            }
        }
    }
}

#[test]
fn first_derivatives_inside_the_blends() {
    let p = rich();
    let tau_u = p.geometry().upper_surface_angle_rad;
    // Upper surface (tau_u - alpha = +-0.005) and nacelle (alpha = +-0.005) inside the
    // shock/expansion blend; phi near 1 inside the burned-fraction blend; layer boundary
    // 36,089 ft in the atmosphere blend; low speed where the thermal-choking cap is active.
    for x in [
        [60_000.0, 10_000.0, tau_u - 0.005, 1.0],
        [60_000.0, 10_000.0, tau_u + 0.005, 1.0],
        [60_000.0, 10_000.0, 0.005, 1.02],
        [60_000.0, 10_000.0, -0.005, 0.98],
        [36_100.0, 7_000.0, 0.05, 0.7],
        [38_000.0, 5_800.0, 0.0, 0.5],
        [20_000.0, 5_000.0, 0.1, 1.5],
        // Inside the inlet's combustor-entry pressure limit blend (p2_geom near p2_max) and
        // far above it.
        [35_000.0, 10_000.0, 0.0, 1.0],
        [25_000.0, 18_000.0, 0.05, 1.2],
    ] {
        check_point(&p, x);
    }
}

#[test]
fn second_derivatives_of_state_rates() {
    // Mixed second derivatives of the state rates by hyper-dual numbers against central
    // differences of the first derivatives (what an exact-Hessian SQP uses).
    let p = VehicleParameters::default();
    let state = [80_000.0, 12_000.0, 0.02, 200_000.0];
    let control = [0.04, 0.9];
    // variable index: 0 h, 1 V, 4 alpha, 5 phi
    let pairs = [(0usize, 4usize), (1, 5), (4, 4), (5, 5), (4, 5), (0, 1)];
    let steps = [1.0, 0.05, 0.0, 0.0, 1e-5, 1e-5];
    for (i, j) in pairs {
        let build = |shift: f64| {
            let mut x = [
                state[0], state[1], state[2], state[3], control[0], control[1],
            ];
            x[j] += shift;
            x
        };
        let first = |x: [f64; 6]| -> [f64; 5] {
            let mut xd = x.map(Dual64::from);
            xd[i] = Dual64::new(x[i], 1.0);
            let (r, _) = state_rates(&p, [xd[0], xd[1], xd[2], xd[3]], [xd[4], xd[5]]).unwrap();
            [
                r.altitude_rate.eps,
                r.velocity_rate.eps,
                r.flight_path_angle_rate.eps,
                r.weight_rate.eps,
                r.energy_rate.eps,
            ]
        };
        let x0 = build(0.0);
        let mut xh = x0.map(HyperDual64::from);
        xh[i].eps1 = 1.0;
        xh[j].eps2 = 1.0;
        let (r, _) = state_rates(&p, [xh[0], xh[1], xh[2], xh[3]], [xh[4], xh[5]]).unwrap();
        let ad = [
            r.altitude_rate,
            r.velocity_rate,
            r.flight_path_angle_rate,
            r.weight_rate,
            r.energy_rate,
        ];
        let hstep = steps[j];
        let (up, dn) = (first(build(hstep)), first(build(-hstep)));
        for k in 0..5 {
            let fd = (up[k] - dn[k]) / (2.0 * hstep);
            let tol = 1e-4 * ad[k].eps1eps2.abs().max(fd.abs())
                + 1e-9 * ad[k].eps1.abs().max(1e-12) / (SCALE_ALL[j]);
            assert!(
                (ad[k].eps1eps2 - fd).abs() <= tol,
                "d2 rate{k}/d{i}d{j}: AD {} vs FD {fd}",
                ad[k].eps1eps2
            );
        }
    }
}

const SCALE_ALL: [f64; 6] = [1_000.0, 100.0, 0.01, 1_000.0, 0.01, 0.01];
