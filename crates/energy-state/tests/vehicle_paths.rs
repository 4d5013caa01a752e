//! Energy-state paths of the scramjet vehicle: fuel and time integrals against a brute-force
//! fine-grid computation, the initial guess, determinism, and the whole analysis with plots.

use ascent_energy_state::*;
use ascent_vehicle::constants::G0;
use ascent_vehicle::VehicleParameters;
use rayon::prelude::*;

/// Brute force: at each of `n` + 1 energy levels, every altitude on a `dh` grid and every
/// throttle on a `dphi` grid (no refinement); the best point by the objective; trapezoidal
/// integrals of dt/dE = 1/E-dot and dW_f/dE = W_f-dot/E-dot.
fn brute_force(
    p: &VehicleParameters,
    mission: &Mission,
    objective: PathObjective,
    n: usize,
    dh: f64,
    dphi: f64,
) -> (f64, f64) {
    let w = mission.energy_state_weight_lb;
    let levels = energy_levels(mission, n);
    let phis: Vec<f64> = match objective {
        PathObjective::MinimumTime => vec![p.max_equivalence_ratio],
        PathObjective::MinimumFuel => (1..=(p.max_equivalence_ratio / dphi).round() as usize)
            .map(|k| k as f64 * dphi)
            .collect(),
    };
    let rates: Vec<(f64, f64)> = levels
        .par_iter()
        .map(|&e| {
            let mut best: Option<EquilibriumPoint> = None;
            let mut h = mission.altitude_floor_ft;
            while h <= mission.altitude_ceiling_ft {
                let v = (2.0 * G0 * (e - h)).sqrt();
                for &phi in &phis {
                    if let Ok(Ok(pt)) = equilibrium_point(p, h, v, phi, w) {
                        if pt.energy_rate_ft_per_s > 0.0
                            && best.is_none_or(|b| {
                                objective_value(objective, &pt) > objective_value(objective, &b)
                            })
                        {
                            best = Some(pt);
                        }
                    }
                }
                h += dh;
            }
            let b = best.expect("a feasible point at every level");
            (
                1.0 / b.energy_rate_ft_per_s,
                b.fuel_flow_lb_per_s / b.energy_rate_ft_per_s,
            )
        })
        .collect();
    let (mut t, mut f) = (0.0, 0.0);
    for i in 1..levels.len() {
        let de = levels[i] - levels[i - 1];
        t += 0.5 * de * (rates[i].0 + rates[i - 1].0);
        f += 0.5 * de * (rates[i].1 + rates[i - 1].1);
    }
    (t, f)
}

#[test]
fn min_fuel_and_min_time_integrals_match_a_brute_force_fine_grid() {
    let p = VehicleParameters::default();
    let mission = Mission::default();
    let options = EnergyStateOptions::default();
    for (objective, n, dh, dphi) in [
        (PathObjective::MinimumTime, 480, 500.0, 0.0f64),
        // 320 levels (was 160): with the inlet's combustor-pressure limit the min-fuel path's
        // first branch (E-dot ~200,000 ft/s) switches to the high-altitude branch (E-dot
        // ~9,400 ft/s) near E = 3.2e6 ft; the brute force's trapezoid straddles that switch
        // (measured time difference 1.2% at 160 levels, 0.9% at 320; fuel 0.3% at both).
        (PathObjective::MinimumFuel, 320, 2_000.0, 0.05),
    ] {
        let path = energy_state_path(&p, &mission, objective, &options).unwrap();
        assert_eq!(path.status, PathStatus::Complete);
        let (t, f) = brute_force(&p, &mission, objective, n, dh, dphi.max(0.05));
        println!(
            "{objective:?}: method fuel {:.0} lb time {:.2} s; brute force fuel {f:.0} lb time {t:.2} s",
            path.fuel_lb, path.time_s
        );
        assert!(
            ((path.fuel_lb - f) / f).abs() < 0.01,
            "{objective:?} fuel {} vs {f}",
            path.fuel_lb
        );
        // The time is not what the min-fuel path optimizes: near the flat maximum of dE/dW_f
        // the fuel is second-order and the time first-order sensitive to the point picked
        // (measured: the brute force's time moves 1,051 -> 1,054 s from 2,000 to 1,000 ft
        // steps while its fuel moves towards the method's, 139,942 -> 139,883 lb against
        // 139,818 lb), so the min-fuel time is checked to 2%.
        let time_tolerance = match objective {
            PathObjective::MinimumTime => 0.01,
            PathObjective::MinimumFuel => 0.02,
        };
        assert!(
            ((path.time_s - t) / t).abs() < time_tolerance,
            "{objective:?} time {} vs {t}",
            path.time_s
        );
        // The cumulative columns end at the totals and grow monotonically.
        let last = path.rows.last().unwrap();
        assert_eq!((last.fuel_lb, last.time_s), (path.fuel_lb, path.time_s));
        assert!(path
            .rows
            .windows(2)
            .all(|w| w[1].time_s > w[0].time_s && w[1].fuel_lb > w[0].fuel_lb));
    }
}

#[test]
fn initial_guess_is_node_ready_and_consistent_with_the_path() {
    let p = VehicleParameters::default();
    let mission = Mission::default();
    let options = EnergyStateOptions::default();
    let path = energy_state_path(&p, &mission, PathObjective::MinimumFuel, &options).unwrap();
    let g = initial_guess(&p, &path, &mission, &options).unwrap();
    let n = g.time_s.len();
    assert!(
        g.time_s.windows(2).all(|w| w[1] > w[0]),
        "times ascend strictly"
    );
    assert_eq!(
        (g.altitude_ft[0], g.velocity_ft_per_s[0]),
        (38_000.0, 5_800.0)
    );
    assert!((g.altitude_ft[n - 1] - 200_000.0).abs() < 1e-6);
    assert!((g.velocity_ft_per_s[n - 1] - 25_000.0).abs() < 1e-3);
    assert_eq!(g.weight_lb[0], 300_000.0);
    assert!((g.weight_lb[n - 1] - path.final_weight_lb).abs() < 1e-6);
    assert!(g.weight_lb.windows(2).all(|w| w[1] <= w[0]));
    // gamma = asin(dh/dt / V) (central differences of the guess itself).
    for i in 1..n - 1 {
        let hdot =
            (g.altitude_ft[i + 1] - g.altitude_ft[i - 1]) / (g.time_s[i + 1] - g.time_s[i - 1]);
        let want = (hdot / g.velocity_ft_per_s[i]).clamp(-0.99, 0.99).asin();
        assert!((g.flight_path_angle_rad[i] - want).abs() < 1e-12);
    }
    // Zooms take finite time, flight-path angle stays near the allowed maximum.
    let zoom_time = |s: GuessSegment| {
        let idx: Vec<usize> = (0..n).filter(|&i| g.segment[i] == s).collect();
        g.time_s[*idx.last().unwrap()] - g.time_s[idx[0].saturating_sub(1)]
    };
    assert!(zoom_time(GuessSegment::InitialZoom) > 1.0);
    assert!(zoom_time(GuessSegment::FinalZoom) > 1.0);
    let gmax = g
        .flight_path_angle_rad
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(
        gmax < 1.2 * options.zoom_max_flight_path_angle_rad,
        "peak |gamma| {gmax}"
    );
    // Controls inside their ranges; total duration = ES time plus the zoom durations.
    assert!(g.alpha_rad.iter().all(|a| (-0.1..=0.25).contains(a)));
    assert!(g.phi.iter().all(|f| (0.0..=2.0).contains(f)));
    assert!(g.time_s[n - 1] >= path.time_s);
    let nodes = g.resample(50);
    assert_eq!(nodes.time_s.len(), 50);
    assert_eq!(nodes.altitude_ft[0], 38_000.0);
}

#[test]
fn analysis_is_deterministic_and_writes_the_plots() {
    let p = VehicleParameters::default();
    let mission = Mission::default();
    let options = EnergyStateOptions {
        energy_levels: 40,
        envelope: EnvelopeOptions {
            velocity_step_ft_per_s: 1_000.0,
            altitude_step_ft: 10_000.0,
            ..EnvelopeOptions::default()
        },
        ..EnergyStateOptions::default()
    };
    let a = energy_state_analysis(&p, &mission, &options).unwrap();
    let b = energy_state_analysis(&p, &mission, &options).unwrap();
    let (ja, jb) = (
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap(),
    );
    assert_eq!(ja, jb, "same input, same output");
    // The envelope contains the paper's 13 points' neighbourhood and excludes the orbit point.
    let cell = |h: f64, v: f64| {
        let d = |c: &&EnvelopeCell| {
            ((c.altitude_ft - h) / 1e4).powi(2) + ((c.velocity_ft_per_s - v) / 1e3).powi(2)
        };
        a.envelope
            .cells
            .iter()
            .flatten()
            .min_by(|x, y| d(x).total_cmp(&d(y)))
            .unwrap()
    };
    assert!(cell(100_000.0, 15_500.0).in_envelope);
    assert!(!cell(200_000.0, 25_500.0).in_envelope);
    assert_eq!(a.min_fuel_vs_paper.paper_energy_state_fuel_lb, 160_000.0);
    assert_eq!(a.min_time_vs_paper.paper_energy_state_time_s, 764.0);
    let dir =
        std::env::temp_dir().join(format!("ascent-energy-state-plots-{}", std::process::id()));
    let files = write_plots(&a, &dir).unwrap();
    assert_eq!(files.len(), 5);
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        assert!(
            text.contains("<svg") && text.contains("polyline"),
            "{}",
            f.display()
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn invalid_mission_and_options_name_the_field() {
    let p = VehicleParameters::default();
    let bad = Mission {
        initial_velocity_ft_per_s: f64::NAN,
        ..Mission::default()
    };
    let e = energy_state_path(
        &p,
        &bad,
        PathObjective::MinimumFuel,
        &EnergyStateOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("initial_velocity_ft_per_s"), "{e}");
    let descent = Mission {
        final_velocity_ft_per_s: 1_000.0,
        ..Mission::default()
    };
    assert!(energy_state_path(
        &p,
        &descent,
        PathObjective::MinimumTime,
        &EnergyStateOptions::default()
    )
    .is_err());
    let o = EnergyStateOptions {
        energy_levels: 1,
        ..EnergyStateOptions::default()
    };
    let e = energy_state_path(&p, &Mission::default(), PathObjective::MinimumTime, &o).unwrap_err();
    assert!(e.to_string().contains("energy_levels"), "{e}");
}
