//! Test systems with known solutions, shared by the tests and the benchmark.
#![allow(dead_code)]

use ascent_ode::{OdeSystem, RhsError, Scalar};

/// x' = -x, exact solution x0 exp(-t).
pub struct LinearDecay;

impl OdeSystem for LinearDecay {
    fn state_dim(&self) -> usize {
        1
    }
    fn parameter_dim(&self) -> usize {
        0
    }
    fn rhs<D: Scalar>(&self, _t: D, x: &[D], _p: &[D], dx: &mut [D]) -> Result<(), RhsError> {
        dx[0] = -x[0];
        Ok(())
    }
}

/// x'' = -omega^2 x as (x, v); omega is the parameter. Exact: x = cos(omega t) for x0 = 1, v0 = 0.
pub struct HarmonicOscillator;

impl OdeSystem for HarmonicOscillator {
    fn state_dim(&self) -> usize {
        2
    }
    fn parameter_dim(&self) -> usize {
        1
    }
    fn rhs<D: Scalar>(&self, _t: D, x: &[D], p: &[D], dx: &mut [D]) -> Result<(), RhsError> {
        dx[0] = x[1];
        dx[1] = -p[0] * p[0] * x[0];
        Ok(())
    }
}

/// Planar Kepler problem (x, y, vx, vy) with gravitational parameter mu = 1.
pub struct Kepler;

impl OdeSystem for Kepler {
    fn state_dim(&self) -> usize {
        4
    }
    fn parameter_dim(&self) -> usize {
        0
    }
    fn rhs<D: Scalar>(&self, _t: D, x: &[D], _p: &[D], dx: &mut [D]) -> Result<(), RhsError> {
        let r2 = x[0] * x[0] + x[1] * x[1];
        let r3 = r2 * r2.sqrt();
        dx[0] = x[2];
        dx[1] = x[3];
        dx[2] = -x[0] / r3;
        dx[3] = -x[1] / r3;
        Ok(())
    }
}

/// Kepler orbit with eccentricity `e`, semi-major axis 1, started at periapsis:
/// state (1 - e, 0, 0, sqrt((1 + e)/(1 - e))), period 2 pi.
pub fn kepler_periapsis(e: f64) -> [f64; 4] {
    [1.0 - e, 0.0, 0.0, ((1.0 + e) / (1.0 - e)).sqrt()]
}

/// Specific orbital energy v^2/2 - 1/r.
pub fn kepler_energy(x: &[f64]) -> f64 {
    0.5 * (x[2] * x[2] + x[3] * x[3]) - 1.0 / (x[0] * x[0] + x[1] * x[1]).sqrt()
}

/// Point-mass flight in a vertical plane over a flat Earth, exponential atmosphere:
/// states (h ft, V ft/s, gamma rad, m slug), controls (alpha rad, thrust lbf).
pub struct PointMassFlight;

impl PointMassFlight {
    pub const G: f64 = 32.174;
    pub const RHO0: f64 = 0.002377;
    pub const SCALE_HEIGHT: f64 = 23_800.0;
    pub const AREA: f64 = 530.0;
    pub const CL_ALPHA: f64 = 3.44;
    pub const CD0: f64 = 0.013;
    pub const K: f64 = 0.54;
    pub const ISP: f64 = 1600.0;

    /// A climbing condition: h = 20,000 ft, V = 800 ft/s, gamma = 0.1, m = 1,300 slug;
    /// alpha = 0.05 rad, thrust = 15,000 lbf.
    pub fn state() -> [f64; 4] {
        [20_000.0, 800.0, 0.1, 1_300.0]
    }
    pub fn controls() -> [f64; 2] {
        [0.05, 15_000.0]
    }
}

impl OdeSystem for PointMassFlight {
    fn state_dim(&self) -> usize {
        4
    }
    fn parameter_dim(&self) -> usize {
        2
    }
    fn rhs<D: Scalar>(&self, _t: D, x: &[D], u: &[D], dx: &mut [D]) -> Result<(), RhsError> {
        let (h, v, gamma, m) = (x[0], x[1], x[2], x[3]);
        let (alpha, thrust) = (u[0], u[1]);
        let rho = (h * (-1.0 / Self::SCALE_HEIGHT)).exp() * Self::RHO0;
        let qs = rho * v * v * (0.5 * Self::AREA);
        let cl = alpha * Self::CL_ALPHA;
        let lift = qs * cl;
        let drag = qs * (cl * cl * Self::K + Self::CD0);
        let (sa, ca) = alpha.sin_cos();
        let (sg, cg) = gamma.sin_cos();
        dx[0] = v * sg;
        dx[1] = (thrust * ca - drag) / m - sg * Self::G;
        dx[2] = ((thrust * sa + lift) / m - cg * Self::G) / v;
        dx[3] = -thrust / (Self::G * Self::ISP);
        Ok(())
    }
}

/// Least-squares slope of log(err) against log(x).
pub fn log_log_slope(x: &[f64], err: &[f64]) -> f64 {
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = err.iter().map(|v| v.ln()).collect();
    let n = lx.len() as f64;
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}
