//! Inverse-square gravity of a spherical Earth.

use crate::constants::{EARTH_RADIUS, MU_EARTH};
use num_dual::DualNum;

/// Distance from Earth's centre R = R_E + h (ft) for geometric altitude `h` (ft).
pub fn radius<D: DualNum<Primitive = f64> + Copy>(h: D) -> D {
    h + EARTH_RADIUS
}

/// Gravitational acceleration g = mu / R^2 (ft/s^2) at geometric altitude `h` (ft).
pub fn gravity<D: DualNum<Primitive = f64> + Copy>(h: D) -> D {
    radius(h).powi(-2) * MU_EARTH
}
