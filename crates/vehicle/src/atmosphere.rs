//! US Standard Atmosphere 1976, 0 to 86 km (282,152 ft) geometric altitude, English units.
//!
//! Geometric altitude z is converted to geopotential altitude H = r0 z / (r0 + z); in each of
//! the seven layers T = T_b + L_b (H - H_b) and p follows the hydrostatic equation:
//! p = p_b (T_b / T)^(g0 / (R L_b)) (gradient layer) or p = p_b exp(-g0 (H - H_b) / (R T_b))
//! (isothermal layer). rho = p / (R T), a = sqrt(gamma R T).
//!
//! The standard's temperature has corners at the layer boundaries. So that the model is smooth
//! where an optimizer walks, each layer's formulas are continued analytically a little past its
//! boundaries and the two neighbouring layers are blended with a C3 smoothstep over
//! `BOUNDARY_BLEND_FT` either side of each boundary (changes T by at most 0.2 R, p by < 0.002%).
//! Outside these bands the values are the standard's exactly.

use crate::blend::smoothstep7;
use crate::constants::G0;
use crate::error::{require_finite, VehicleError};
use num_dual::DualNum;

/// Gas constant of air R (ft lbf / (slug R)), US76.
pub const AIR_GAS_CONSTANT: f64 = 1716.56;
/// Ratio of specific heats of air.
pub const AIR_GAMMA: f64 = 1.4;
/// Earth radius r0 used for geopotential altitude (ft), US76 (6,356.766 km).
pub const GEOPOTENTIAL_RADIUS: f64 = 20_855_531.0;
/// Highest geometric altitude of the model (ft): 86 km, top of the seven layers.
pub const MAX_ALTITUDE: f64 = 282_152.0;
/// Half-width (ft, geopotential) of the smoothing band at each layer boundary.
pub const BOUNDARY_BLEND_FT: f64 = 500.0;

/// Layer bases: geopotential altitude (ft), temperature (R), lapse rate (R/ft), pressure (psf).
const LAYERS: [(f64, f64, f64, f64); 7] = [
    (0.0, 518.67, -0.00356616, 2116.2166),
    (36_089.24, 389.97, 0.0, 472.6805),
    (65_616.80, 389.97, 0.00054864, 114.3454),
    (104_986.88, 411.57, 0.00153619, 18.12895),
    (154_199.48, 487.17, 0.0, 2.316326),
    (167_322.83, 487.17, -0.00153619, 1.398047),
    (232_939.63, 386.37, -0.00109728, 0.0826324),
];

/// Atmospheric state at one altitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Atmosphere<D> {
    /// Temperature T (R).
    pub temperature: D,
    /// Pressure p (lbf/ft^2).
    pub pressure: D,
    /// Density rho (slug/ft^3).
    pub density: D,
    /// Speed of sound a (ft/s).
    pub speed_of_sound: D,
}

/// Geopotential altitude H (ft) of geometric altitude `z` (ft).
pub fn geopotential_altitude<D: DualNum<Primitive = f64> + Copy>(z: D) -> D {
    z * GEOPOTENTIAL_RADIUS / (z + GEOPOTENTIAL_RADIUS)
}

/// Temperature (R) and ln(pressure) of layer `i`'s formulas (continued past its bounds) at H.
fn layer_state<D: DualNum<Primitive = f64> + Copy>(i: usize, big_h: D) -> (D, D) {
    let (hb, tb, lapse, pb) = LAYERS[i];
    let dh = big_h - hb;
    if lapse == 0.0 {
        let t = D::from(tb);
        (t, dh * (-G0 / (AIR_GAS_CONSTANT * tb)) + pb.ln())
    } else {
        let t = dh * lapse + tb;
        (
            t,
            (t / tb).ln() * (-G0 / (AIR_GAS_CONSTANT * lapse)) + pb.ln(),
        )
    }
}

/// US Standard Atmosphere 1976 at geometric altitude `h` (ft), 0 <= h <= 282,152 ft.
pub fn us76<D: DualNum<Primitive = f64> + Copy>(h: D) -> Result<Atmosphere<D>, VehicleError> {
    let z = h.re();
    require_finite("h", z)?;
    if !(0.0..=MAX_ALTITUDE).contains(&z) {
        return Err(VehicleError::input(
            "h",
            z,
            format!("altitude must be within 0..={MAX_ALTITUDE} ft (US76 seven-layer range)"),
        ));
    }
    let big_h = geopotential_altitude(h);
    let hr = big_h.re();
    let layer = LAYERS.iter().rposition(|l| l.0 <= hr).unwrap_or(0);
    let (mut t, mut lnp) = layer_state(layer, big_h);
    // Blend with the neighbouring layer inside the band around the nearest boundary.
    let lower_boundary = LAYERS[layer].0;
    let upper_boundary = LAYERS.get(layer + 1).map(|l| l.0);
    let blend_with = |lo: usize, hi: usize, boundary: f64, t0: D, l0: D| -> (D, D) {
        let (t_lo, l_lo) = if lo == layer {
            (t0, l0)
        } else {
            layer_state(lo, big_h)
        };
        let (t_hi, l_hi) = if hi == layer {
            (t0, l0)
        } else {
            layer_state(hi, big_h)
        };
        let s = smoothstep7((big_h - (boundary - BOUNDARY_BLEND_FT)) / (2.0 * BOUNDARY_BLEND_FT));
        (t_lo + (t_hi - t_lo) * s, l_lo + (l_hi - l_lo) * s)
    };
    if layer > 0 && hr < lower_boundary + BOUNDARY_BLEND_FT {
        (t, lnp) = blend_with(layer - 1, layer, lower_boundary, t, lnp);
    } else if let Some(ub) = upper_boundary {
        if hr > ub - BOUNDARY_BLEND_FT {
            (t, lnp) = blend_with(layer, layer + 1, ub, t, lnp);
        }
    }
    let p = lnp.exp();
    Ok(Atmosphere {
        temperature: t,
        pressure: p,
        density: p / (t * AIR_GAS_CONSTANT),
        speed_of_sound: (t * (AIR_GAMMA * AIR_GAS_CONSTANT)).sqrt(),
    })
}

/// Dynamic viscosity of air mu (slug/(ft s)) by Sutherland's law (US76 constants:
/// beta = 2.269e-8 slug/(ft s R^0.5) [1.458e-6 kg/(m s K^0.5)], S = 198.72 R).
pub fn viscosity<D: DualNum<Primitive = f64> + Copy>(temperature: D) -> D {
    temperature.powf(1.5) * 2.2696e-8 / (temperature + 198.72)
}
