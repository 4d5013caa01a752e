//! Conversion of an energy-state path into an initial guess for the full-dynamic solver: time
//! histories of the states (h, V, gamma, W) and controls (alpha, phi) at ascending times.
//!
//! Constant-energy zooms take zero time in the energy-state approximation; here each zoom (the
//! initial and final ones, and any jump of the optimal locus between two energy levels that
//! would need a steeper flight-path angle than allowed) gets a finite duration
//! T = max(1.5 |dh| / (V_min sin gamma_max), sqrt(6 |dh| / (V_min gamma-dot_cap))) with the
//! altitude following h = h_a + dh (3 tau^2 - 2 tau^3), tau = (t - t_a)/T, so gamma starts and
//! ends at zero and peaks near gamma_max; gamma-dot_cap is the flight-path-angle rate of Eq. (6)
//! available at the zoom's start (alpha_max for a pull-up, alpha_min for a push-over), at
//! least 0.002 rad/s. Details: docs/energy-state.md, "Initial guess".

use crate::equilibrium::{solve_alpha_for_lift, AlphaSolution};
use crate::error::EnergyStateError;
use crate::mission::{EnergyStateOptions, Mission};
use crate::model::{flight_path_angle_rate, required_lift, EnergyStateModel};
use crate::path::EnergyStatePath;
use ascent_vehicle::constants::G0;
use serde::Serialize;

/// Which part of the path a guess sample belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum GuessSegment {
    InitialZoom,
    OptimalPath,
    /// A jump of the optimal locus between two energy levels, flown as a zoom.
    LocusJump,
    FinalZoom,
}

/// Time histories at ascending times (units in the names).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InitialGuess {
    pub time_s: Vec<f64>,
    pub altitude_ft: Vec<f64>,
    pub velocity_ft_per_s: Vec<f64>,
    pub flight_path_angle_rad: Vec<f64>,
    pub weight_lb: Vec<f64>,
    pub alpha_rad: Vec<f64>,
    pub phi: Vec<f64>,
    pub segment: Vec<GuessSegment>,
}

impl InitialGuess {
    /// States [h, V, gamma, W] and controls [alpha, phi] at time `t` (s), linear
    /// interpolation, clamped to the time range.
    pub fn sample(&self, t: f64) -> ([f64; 4], [f64; 2]) {
        let n = self.time_s.len();
        let k = match self.time_s.iter().position(|&x| x > t) {
            Some(0) => 0,
            Some(k) => k - 1,
            None => n.saturating_sub(2),
        };
        let k1 = (k + 1).min(n - 1);
        let (t0, t1) = (self.time_s[k], self.time_s[k1]);
        let s = if t1 > t0 {
            ((t - t0) / (t1 - t0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let lerp = |v: &Vec<f64>| v[k] + s * (v[k1] - v[k]);
        (
            [
                lerp(&self.altitude_ft),
                lerp(&self.velocity_ft_per_s),
                lerp(&self.flight_path_angle_rad),
                lerp(&self.weight_lb),
            ],
            [lerp(&self.alpha_rad), lerp(&self.phi)],
        )
    }

    /// The guess at `n` >= 2 equally spaced times over its duration (e.g. shooting nodes).
    pub fn resample(&self, n: usize) -> InitialGuess {
        let n = n.max(2);
        let t_end = *self.time_s.last().unwrap_or(&0.0);
        let mut g = InitialGuess {
            time_s: Vec::new(),
            altitude_ft: Vec::new(),
            velocity_ft_per_s: Vec::new(),
            flight_path_angle_rad: Vec::new(),
            weight_lb: Vec::new(),
            alpha_rad: Vec::new(),
            phi: Vec::new(),
            segment: Vec::new(),
        };
        for i in 0..n {
            let t = t_end * i as f64 / (n - 1) as f64;
            let (x, u) = self.sample(t);
            let k = self
                .time_s
                .iter()
                .position(|&x| x >= t)
                .unwrap_or(self.time_s.len() - 1);
            g.time_s.push(t);
            g.altitude_ft.push(x[0]);
            g.velocity_ft_per_s.push(x[1]);
            g.flight_path_angle_rad.push(x[2]);
            g.weight_lb.push(x[3]);
            g.alpha_rad.push(u[0]);
            g.phi.push(u[1]);
            g.segment.push(self.segment[k]);
        }
        g
    }
}

struct Knot {
    t: f64,
    h: f64,
    v: f64,
    w: f64,
    phi: f64,
    alpha: f64,
    segment: GuessSegment,
}

/// Smallest flight-path-angle rate capability used for a zoom duration (rad/s).
const MIN_GAMMA_RATE_CAPABILITY: f64 = 0.002;

/// Where a zoom starts (units in the names).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ZoomStart {
    pub altitude_ft: f64,
    pub velocity_ft_per_s: f64,
    pub weight_lb: f64,
    pub phi: f64,
}

/// Duration (s) of a zoom of height change `dh` (ft) from `start`, slowest speed `v_min`
/// (ft/s), largest flight-path angle `max_flight_path_angle` (rad).
pub fn zoom_duration<M: EnergyStateModel>(
    model: &M,
    start: &ZoomStart,
    v_min: f64,
    dh: f64,
    max_flight_path_angle: f64,
) -> f64 {
    let (h, v, w, phi) = (
        start.altitude_ft,
        start.velocity_ft_per_s,
        start.weight_lb,
        start.phi,
    );
    if dh == 0.0 {
        return 0.0;
    }
    let (a_lo, a_hi) = model.alpha_range();
    let alpha = if dh > 0.0 { a_hi } else { a_lo };
    let cap = model
        .forces(h, v, alpha, phi)
        .map(|f| flight_path_angle_rate(model, h, v, 0.0, w, f.lift_available).abs())
        .unwrap_or(MIN_GAMMA_RATE_CAPABILITY)
        .max(MIN_GAMMA_RATE_CAPABILITY);
    let t_angle = 1.5 * dh.abs() / (v_min * max_flight_path_angle.sin());
    let t_rate = (6.0 * dh.abs() / (v_min * cap)).sqrt();
    t_angle.max(t_rate)
}

/// Builds the initial guess from `path` (see the module documentation).
pub fn initial_guess<M: EnergyStateModel>(
    model: &M,
    path: &EnergyStatePath,
    mission: &Mission,
    options: &EnergyStateOptions,
) -> Result<InitialGuess, EnergyStateError> {
    options.validate()?;
    let first = path.rows.first().ok_or_else(|| {
        EnergyStateError::infeasible("initial guess", "the path has no rows on the optimal locus")
    })?;
    let gmax = options.zoom_max_flight_path_angle_rad;
    let nz = options.zoom_samples;
    let mut knots = vec![Knot {
        t: 0.0,
        h: mission.initial_altitude_ft,
        v: mission.initial_velocity_ft_per_s,
        w: mission.initial_weight_lb,
        phi: first.phi,
        alpha: first.alpha_rad,
        segment: GuessSegment::InitialZoom,
    }];
    // A zoom (constant E when e_a == e_b) from the last knot to (e_b, h_b) lasting at least
    // `t_min`, sampled on the smoothstep profile.
    let zoom = |knots: &mut Vec<Knot>,
                e_b: f64,
                h_b: f64,
                w_b: f64,
                phi_b: f64,
                alpha_b: f64,
                t_min: f64,
                segment: GuessSegment| {
        let a = knots.last().unwrap();
        let (t_a, h_a, v_a, w_a, phi_a, alpha_a) = (a.t, a.h, a.v, a.w, a.phi, a.alpha);
        let e_a = ascent_vehicle::energy_height(h_a, v_a);
        let dh = h_b - h_a;
        let v_b = (2.0 * G0 * (e_b - h_b)).max(0.0).sqrt();
        let start = ZoomStart {
            altitude_ft: h_a,
            velocity_ft_per_s: v_a,
            weight_lb: w_a,
            phi: phi_a,
        };
        let dur = zoom_duration(model, &start, v_a.min(v_b), dh, gmax).max(t_min);
        if dur <= 0.0 {
            return;
        }
        for k in 1..=nz {
            let tau = k as f64 / nz as f64;
            let s = tau * tau * (3.0 - 2.0 * tau);
            let h = h_a + dh * s;
            let e = e_a + (e_b - e_a) * tau;
            knots.push(Knot {
                t: t_a + dur * tau,
                h,
                v: (2.0 * G0 * (e - h)).max(1.0).sqrt(),
                w: w_a + (w_b - w_a) * tau,
                phi: phi_a + (phi_b - phi_a) * tau,
                alpha: alpha_a + (alpha_b - alpha_a) * tau,
                segment,
            });
        }
    };
    zoom(
        &mut knots,
        first.energy_height_ft,
        first.altitude_ft,
        mission.initial_weight_lb,
        first.phi,
        first.alpha_rad,
        0.0,
        GuessSegment::InitialZoom,
    );
    for pair in path.rows.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let dt = b.time_s - a.time_s;
        let dh = b.altitude_ft - a.altitude_ft;
        let v_mean = 0.5 * (a.velocity_ft_per_s + b.velocity_ft_per_s);
        if dh.abs() > 0.5 * gmax.sin() * v_mean * dt {
            zoom(
                &mut knots,
                b.energy_height_ft,
                b.altitude_ft,
                b.weight_lb,
                b.phi,
                b.alpha_rad,
                dt,
                GuessSegment::LocusJump,
            );
        } else {
            let t = knots.last().unwrap().t + dt;
            knots.push(Knot {
                t,
                h: b.altitude_ft,
                v: b.velocity_ft_per_s,
                w: b.weight_lb,
                phi: b.phi,
                alpha: b.alpha_rad,
                segment: GuessSegment::OptimalPath,
            });
        }
    }
    if let Some(z) = &path.final_zoom {
        let last = path.rows.last().unwrap();
        zoom(
            &mut knots,
            z.energy_height_ft,
            z.to_altitude_ft,
            last.weight_lb,
            last.phi,
            last.alpha_rad,
            0.0,
            GuessSegment::FinalZoom,
        );
    }
    // Keep strictly ascending times.
    let mut kept: Vec<Knot> = Vec::with_capacity(knots.len());
    for k in knots {
        if kept.last().is_none_or(|l| k.t > l.t) {
            kept.push(k);
        }
    }
    let n = kept.len();
    let deriv = |f: &dyn Fn(&Knot) -> f64, i: usize| -> f64 {
        if n < 2 {
            return 0.0;
        }
        let (i0, i1) = if i == 0 {
            (0, 1)
        } else if i == n - 1 {
            (n - 2, n - 1)
        } else {
            (i - 1, i + 1)
        };
        (f(&kept[i1]) - f(&kept[i0])) / (kept[i1].t - kept[i0].t)
    };
    let gamma: Vec<f64> = (0..n)
        .map(|i| {
            (deriv(&|k: &Knot| k.h, i) / kept[i].v)
                .clamp(-0.99, 0.99)
                .asin()
        })
        .collect();
    let mut g = InitialGuess {
        time_s: Vec::with_capacity(n),
        altitude_ft: Vec::with_capacity(n),
        velocity_ft_per_s: Vec::with_capacity(n),
        flight_path_angle_rad: gamma.clone(),
        weight_lb: Vec::with_capacity(n),
        alpha_rad: Vec::with_capacity(n),
        phi: Vec::with_capacity(n),
        segment: Vec::with_capacity(n),
    };
    let (a_lo, a_hi) = model.alpha_range();
    for i in 0..n {
        let k = &kept[i];
        let gamma_rate = if n < 2 {
            0.0
        } else {
            let (i0, i1) = if i == 0 {
                (0, 1)
            } else if i == n - 1 {
                (n - 2, n - 1)
            } else {
                (i - 1, i + 1)
            };
            (gamma[i1] - gamma[i0]) / (kept[i1].t - kept[i0].t)
        };
        let need = required_lift(model, k.h, k.v, gamma[i], gamma_rate, k.w);
        let alpha = match solve_alpha_for_lift(model, k.h, k.v, k.phi, need) {
            Ok(AlphaSolution::Root(a)) => a,
            Ok(AlphaSolution::LiftExceedsRequiredAtAlphaMin) => a_lo,
            Ok(AlphaSolution::LiftBelowRequiredAtAlphaMax) => a_hi,
            Err(_) => k.alpha,
        };
        g.time_s.push(k.t);
        g.altitude_ft.push(k.h);
        g.velocity_ft_per_s.push(k.v);
        g.weight_lb.push(k.w);
        g.alpha_rad.push(alpha);
        g.phi.push(k.phi);
        g.segment.push(k.segment);
    }
    Ok(g)
}
