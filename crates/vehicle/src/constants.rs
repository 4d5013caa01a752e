//! Physical constants (English units) with their sources (docs/vehicle-model.md, "Constants").

/// Standard gravity g0 (ft/s^2), US Standard Atmosphere 1976; used in E = h + V^2/(2 g0), in
/// weight = mass * g0, in Isp and in the fuel weight flow.
pub const G0: f64 = 32.174049;
/// Earth's gravitational parameter mu (ft^3/s^2): 3.986004418e14 m^3/s^2 (WGS-84) in ft.
pub const MU_EARTH: f64 = 1.407644e16;
/// Earth radius R_E (ft): WGS-84 equatorial radius 6,378,137 m; R = R_E + h in Eqs. (6), (9).
pub const EARTH_RADIUS: f64 = 20_925_646.0;
/// Mechanical equivalent of heat (ft lbf per BTU).
pub const FT_LBF_PER_BTU: f64 = 778.169;
