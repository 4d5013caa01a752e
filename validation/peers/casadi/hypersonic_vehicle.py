#!/usr/bin/env python3
"""The generic hypersonic vehicle of ascent (crates/vehicle, docs/vehicle-model.md) in CasADi.

`state_rates(params, x, u)` gives dh/dt (ft/s), dV/dt (ft/s^2), dgamma/dt (rad/s) and dW/dt
(lb/s) for the state x = (h ft, V ft/s, gamma rad, W lb) and control u = (alpha rad, phi -),
exactly as `ascent_vehicle::state_rates` (the built-in model of a problem file,
crates/problem/src/user_model.rs). Every expression is written in the order of the Rust source
(crates/vehicle/src/*.rs), so the values agree to rounding. The functions work on CasADi SX or
MX symbols and on numbers (DM).

Branches on values (atmosphere layers and their blend bands, the shock / Prandtl-Meyer blend,
smoothsteps, the series of r ln r / (r - 1), softplus) are `if_else` on the same conditions
as the Rust `.re()` tests. Both sides of an `if_else` are evaluated (and differentiated), so
every branch is evaluated at an input clamped to where it is used (or a harmless stand-in):
the unused side then stays finite and contributes exactly zero to values and derivatives.

Implicit relations (the weak oblique-shock angle, the Prandtl-Meyer inverse, the supersonic
area-Mach inverse) follow crates/vehicle/src/implicit.rs. ascent finds the root in f64 and
lifts it to its dual scalar by two Newton steps. Here: a fixed number of unrolled Newton
iterations in SX from an explicit start (value only), then the value is frozen (its
derivative set to zero by `floor` quantization to 2^-k, k chosen so that the quantization is
at the last bits of the root: `freeze`), then the same two Newton steps as `lift_root`, on
the same residuals, with derivatives. Since the frozen start is the root to 1e-13 relative
or better, the two steps make first and second derivatives exact (to rounding), as in ascent.
The iteration counts were chosen by `python3 hypersonic_vehicle.py --roots`, which checks the
residuals on dense grids over and beyond the ranges the model uses.

Outside the model's validity range (crates/vehicle/src/forces.rs check_condition,
equations_of_motion.rs check_state, atmosphere.rs, Mach >= mach_min), ascent's model returns
an error, which makes its SQP reject the trial point. With `validity_nan=True` (default) the
rates are NaN there, which makes IPOPT cut its step back the same way.

Units: ft, lb, s, rad, R (Rankine), slug, psf.
"""

import json
import math
import sys

import casadi as ca

# crates/vehicle/src/constants.rs
G0 = 32.174049
MU_EARTH = 1.407644e16
EARTH_RADIUS = 20_925_646.0
FT_LBF_PER_BTU = 778.169
# crates/vehicle/src/atmosphere.rs
AIR_GAS_CONSTANT = 1716.56
AIR_GAMMA = 1.4
GEOPOTENTIAL_RADIUS = 20_855_531.0
MAX_ALTITUDE = 282_152.0
BOUNDARY_BLEND_FT = 500.0
LAYERS = [
    (0.0, 518.67, -0.00356616, 2116.2166),
    (36_089.24, 389.97, 0.0, 472.6805),
    (65_616.80, 389.97, 0.00054864, 114.3454),
    (104_986.88, 411.57, 0.00153619, 18.12895),
    (154_199.48, 487.17, 0.0, 2.316326),
    (167_322.83, 487.17, -0.00153619, 1.398047),
    (232_939.63, 386.37, -0.00109728, 0.0826324),
]
# crates/vehicle/src/aerodynamics.rs, prandtl_meyer.rs
TRANSITION_LOG10_REYNOLDS = 6.0
VACUUM_MARGIN = 0.01

# crates/vehicle/src/parameters.rs (Default)
DEFAULT_PARAMETERS = {
    "name": "generic hypersonic scramjet vehicle",
    "gross_weight_lb": 300_000.0,
    "length_ft": 150.0,
    "width_ft": 42.0,
    "forebody_length_ft": 70.5,
    "forebody_angle_rad": 0.12,
    "engine_length_ft": 30.0,
    "afterbody_angle_rad": 0.30,
    "cowl_lip_height_ft": 5.0,
    "diffuser_area_ratio": 0.5,
    "diffuser_pressure_recovery": 0.85,
    "nozzle_area_ratio": 2.5,
    "combustion_efficiency_max": 0.95,
    "combustion_pressure_scale_psf": 40.0,
    "max_combustor_entry_pressure_psf": 10_000.0,
    "combustor_pressure_limit_blend": 1.0,
    "capture_density_exponent": 0.25,
    "capture_reference_density_slug_per_ft3": 3e-4,
    "stoichiometric_fuel_air_ratio": 0.0292,
    "fuel_heating_value_btu_per_lb": 51_571.0,
    "min_combustor_exit_mach": 1.2,
    "choking_blend_width": 0.01,
    "max_equivalence_ratio": 1.0,
    "equivalence_blend_width": 0.05,
    "wall_temperature_r": 2_000.0,
    "alpha_min_rad": -0.10,
    "alpha_max_rad": 0.25,
    "mach_min": 4.5,
    "velocity_max_ft_per_s": 30_000.0,
    "shock_expansion_blend_rad": 0.01,
    "capture_blend_ft": 0.05,
}


def load_parameters(source=None):
    """Parameters from a JSON file path or a dict (missing fields take the defaults; an unknown
    field is an error, as serde's deny_unknown_fields). Validation is left to `ascent check`."""
    p = dict(DEFAULT_PARAMETERS)
    if source is None:
        return p
    if isinstance(source, str):
        with open(source) as fh:
            source = json.load(fh)
    for k, v in source.items():
        if k not in DEFAULT_PARAMETERS:
            raise ValueError(f"vehicle parameters: unknown field '{k}'; remove it or correct its spelling")
        p[k] = v if k == "name" else float(v)
    return p


def geometry(p):
    """DerivedGeometry: afterbody length (ft), upper-surface angle (rad), reference area (ft^2)."""
    la = p["length_ft"] - p["forebody_length_ft"] - p["engine_length_ft"]
    tan_u = (la * math.tan(p["afterbody_angle_rad"])
             - p["forebody_length_ft"] * math.tan(p["forebody_angle_rad"])) / p["length_ft"]
    return la, math.atan(tan_u), p["length_ft"] * p["width_ft"]


# ----------------------------------------------------------------------------------------
# blend.rs


def softplus(x):
    """ln(1 + e^x): x + ln_1p(e^-x) for x > 0, ln_1p(e^x) otherwise (blend.rs). Each side is
    evaluated at x clamped to [-1, inf) or (-inf, 1], the identity where it is used, so the
    unused side cannot overflow. (max(x, 0) + ln_1p(e^-|x|) has the same values but a zero
    second derivative at x = 0, where |x| has its kink.)"""
    xa = ca.fmax(x, -1.0)
    xb = ca.fmin(x, 1.0)
    return ca.if_else(x > 0.0, xa + ca.log1p(ca.exp(-xa)), ca.log1p(ca.exp(xb)))


def smooth_min(a, b, w):
    return b - softplus((b - a) / w) * w


def smoothstep7(t):
    t2 = t * t
    t4 = t2 * t2
    poly = t4 * (t * (t * (t * -20.0 + 70.0) - 84.0) + 35.0)
    return ca.if_else(t <= 0.0, 0.0, ca.if_else(t >= 1.0, 1.0, poly))


def r_ln_r_over_r_minus_1(r):
    x = r - 1.0
    small = ca.fabs(x) < 1e-3
    series = 1.0 + x * (0.5 + x * (-1.0 / 6.0 + x * (1.0 / 12.0 - x / 20.0)))
    rs = ca.if_else(small, 2.0, r)  # stand-in where the closed form is not used (0/0 at r = 1)
    closed = rs * ca.log(rs) / (rs - 1.0)
    return ca.if_else(small, series, closed)


# ----------------------------------------------------------------------------------------
# implicit.rs: frozen start + two Newton steps


# False: differentiate through every Newton iteration instead (a reference for the
# derivative check in check_vehicle.py; same values, slower derivatives).
FROZEN_START = True


def freeze(x, bits):
    """The value of x (> 0) with zero derivative: floor(x 2^bits) / 2^bits. With bits chosen
    so that x 2^bits stays below 2^53, the quantization is within the last few bits of x
    (and if x 2^bits exceeds 2^52, floor leaves it unchanged)."""
    if not FROZEN_START:
        return x
    s = float(2 ** bits)
    return ca.floor(x * s) / s


def lift_root(x0, residual):
    """Two Newton steps from x0 on residual(x) -> (r, dr/dx), as implicit.rs lift_root."""
    x = x0
    for _ in range(2):
        f, df = residual(x)
        x = x - f / df
    return x


# Unrolled (value-only) Newton iterations before freezing; see `check_roots`.
SHOCK_ITERATIONS = 5
PRANDTL_MEYER_ITERATIONS = 3
AREA_MACH_ITERATIONS = 6


# ----------------------------------------------------------------------------------------
# isentropic.rs


def isentropic_t0_over_t(mach, g):
    return mach * mach * (0.5 * (g - 1.0)) + 1.0


def isentropic_p0_over_p(mach, g):
    return isentropic_t0_over_t(mach, g) ** (g / (g - 1.0))


def ln_area_ratio(mach, g):
    e = (g + 1.0) / (2.0 * (g - 1.0))
    return ca.log(isentropic_t0_over_t(mach, g) * (2.0 / (g + 1.0))) * e - ca.log(mach)


def d_ln_area_ratio(mach, g):
    return (mach * mach - 1.0) / (mach * isentropic_t0_over_t(mach, g))


def supersonic_mach_from_ln_area_ratio(ln_ratio, g):
    """Supersonic M with ln(A/A*)(M) = ln_ratio (> 0). Start: the larger of the expansions
    near M = 1 (ln A/A* ~ 2 (M - 1)^2 / (g + 1)) and for M >> 1
    (A/A* ~ M^(2e - 1) ((g - 1)/(g + 1))^e), then Newton in ln M."""
    e = (g + 1.0) / (2.0 * (g - 1.0))
    t = ca.fmax(ln_ratio, 1e-6)
    near_one = 1.0 + ca.sqrt(t * (0.5 * (g + 1.0)))
    far = ca.exp((t - e * math.log((g - 1.0) / (g + 1.0))) / (2.0 * e - 1.0))
    y = ca.log(ca.fmin(near_one, far))
    for _ in range(AREA_MACH_ITERATIONS):
        m = ca.exp(y)
        y = y - (ln_area_ratio(m, g) - t) / ((m * m - 1.0) / isentropic_t0_over_t(m, g))
    m0 = freeze(ca.exp(y), 46)
    return lift_root(m0, lambda m: (ln_area_ratio(m, g) - ln_ratio, d_ln_area_ratio(m, g)))


# ----------------------------------------------------------------------------------------
# rayleigh.rs


def rayleigh_t0_over_t0star(mach, g):
    m2 = mach * mach
    den = m2 * g + 1.0
    return m2 * (2.0 * (g + 1.0)) * (m2 * (0.5 * (g - 1.0)) + 1.0) / (den * den)


def choking_parameter(k, h0, g):
    kg = k * g
    return h0 * (2.0 * (g * g - 1.0)) / (kg * kg)


def supersonic_exit_velocity(k, chi, g):
    return k * (g / (g + 1.0)) * (ca.sqrt(-chi + 1.0) + 1.0)


# ----------------------------------------------------------------------------------------
# oblique_shock.rs


def tan_deflection(mach, beta, g):
    m2 = mach * mach
    s, c = ca.sin(beta), ca.cos(beta)
    num = (m2 * s * c - c / s) * 2.0
    dnum = (m2 * (c * c - s * s) + 1.0 / (s * s)) * 2.0
    den = m2 * ((c * c - s * s) + g) + 2.0
    dden = m2 * s * c * -4.0
    return num / den, (dnum * den - num * dden) / (den * den)


def max_deflection(mach, g):
    """Maximum deflection (rad) of an attached oblique shock at Mach `mach` (for the
    detachment test of oblique_shock.rs)."""
    m2 = mach * mach
    root = ca.sqrt((g + 1.0) * (1.0 + 0.5 * (g - 1.0) * m2 + (g + 1.0) * m2 * m2 / 16.0))
    s2 = ((g + 1.0) * m2 / 4.0 - 1.0 + root) / (g * m2)
    return ca.atan(tan_deflection(mach, ca.asin(ca.sqrt(s2)), g)[0])


def oblique_shock(mach, deflection, g):
    """Weak oblique shock: (beta, p2/p1, rho2/rho1, T2/T1, M2). Start: small-disturbance
    theory beta = c delta + sqrt((c delta)^2 + mu^2), c = (g + 1)/4, mu the Mach angle; then
    Newton on the theta-beta-M relation in tan(delta) (as ascent's residual)."""
    tan_d = ca.tan(deflection)
    mu = ca.asin(1.0 / mach)
    cd = 0.25 * (g + 1.0) * deflection
    beta = cd + ca.sqrt(cd * cd + mu * mu)
    for _ in range(SHOCK_ITERATIONS):
        t, dt = tan_deflection(mach, beta, g)
        beta = beta - (t - tan_d) / dt
    beta0 = freeze(beta, 50)

    def residual(b):
        t, dt = tan_deflection(mach, b, g)
        return t - tan_d, dt

    beta = lift_root(beta0, residual)
    sb = mach * ca.sin(beta)
    mn1_sq = sb * sb
    pressure_ratio = (mn1_sq * (2.0 * g) - (g - 1.0)) / (g + 1.0)
    density_ratio = mn1_sq * (g + 1.0) / (mn1_sq * (g - 1.0) + 2.0)
    temperature_ratio = pressure_ratio / density_ratio
    mn2_sq = (mn1_sq * (0.5 * (g - 1.0)) + 1.0) / (mn1_sq * g - 0.5 * (g - 1.0))
    mach2 = ca.sqrt(mn2_sq) / ca.sin(beta - deflection)
    return beta, pressure_ratio, density_ratio, temperature_ratio, mach2


# ----------------------------------------------------------------------------------------
# prandtl_meyer.rs


def prandtl_meyer_angle(mach, g):
    k = math.sqrt((g + 1.0) / (g - 1.0))
    x = ca.sqrt(mach * mach - 1.0)
    return ca.atan(x / k) * k - ca.atan(x)


def d_prandtl_meyer(mach, g):
    return ca.sqrt(mach * mach - 1.0) / (mach * (mach * mach * (0.5 * (g - 1.0)) + 1.0))


def max_prandtl_meyer_angle(g):
    return (math.sqrt((g + 1.0) / (g - 1.0)) - 1.0) * (math.pi / 2.0)


def prandtl_meyer_inverse(nu, g):
    """M with nu(M) = nu (0 < nu < nu_max). Start: Hall's approximation (for g = 1.4,
    I. M. Hall, Aeronautical J. 79, 1975), then Newton in M."""
    y = (ca.fmax(nu, 1e-6) / max_prandtl_meyer_angle(g)) ** (2.0 / 3.0)
    m = (1.0 + y * (1.3604 + y * (0.0962 - 0.5127 * y))) / (1.0 - y * (0.6722 + 0.3278 * y))
    for _ in range(PRANDTL_MEYER_ITERATIONS):
        m = m - (prandtl_meyer_angle(m, g) - nu) / d_prandtl_meyer(m, g)
    return m


def prandtl_meyer_turn(mach, deflection, g):
    """Isentropic turn by `deflection` (negative = expansion): (M2, p2/p1)."""
    nu_cap = max_prandtl_meyer_angle(g) - VACUUM_MARGIN
    nu2 = smooth_min(prandtl_meyer_angle(mach, g) - deflection, nu_cap, 0.5 * VACUUM_MARGIN)
    m0 = freeze(prandtl_meyer_inverse(nu2, g), 43)
    m2 = lift_root(m0, lambda m: (prandtl_meyer_angle(m, g) - nu2, d_prandtl_meyer(m, g)))
    p_ratio = isentropic_p0_over_p(mach, g) / isentropic_p0_over_p(m2, g)
    return m2, p_ratio


# ----------------------------------------------------------------------------------------
# aerodynamics.rs


def surface_pressure_ratio(mach, deflection, blend):
    """Oblique shock for deflection >= blend, Prandtl-Meyer for <= -blend, smoothstep between.
    The shock is evaluated at max(deflection, -2 blend) and the turn at min(deflection,
    2 blend): equal to deflection (with derivative 1) wherever each is used."""
    shock = oblique_shock(mach, ca.fmax(deflection, -2.0 * blend), AIR_GAMMA)[1]
    isentropic = prandtl_meyer_turn(mach, ca.fmin(deflection, 2.0 * blend), AIR_GAMMA)[1]
    s = smoothstep7((deflection + blend) / (2.0 * blend))
    mixed = isentropic + (shock - isentropic) * s
    return ca.if_else(deflection >= blend, shock, ca.if_else(deflection <= -blend, isentropic, mixed))


def viscosity(temperature):
    return temperature ** 1.5 * 2.2696e-8 / (temperature + 198.72)


def skin_friction_coefficient(density, temperature, velocity, mach, wall_temperature, length):
    t_star = temperature * ((mach * mach * 0.032) + 1.0) + (-temperature + wall_temperature) * 0.58
    rho_star = density * temperature / t_star
    reynolds = rho_star * velocity * length / viscosity(t_star)
    laminar = reynolds ** -0.5 * 1.328
    turbulent = reynolds ** -0.2 * 0.074
    s = smoothstep7(ca.log10(reynolds) - TRANSITION_LOG10_REYNOLDS)
    return laminar + (turbulent - laminar) * s


# ----------------------------------------------------------------------------------------
# atmosphere.rs, gravity.rs


def _layer_state(i, big_h):
    hb, tb, lapse, pb = LAYERS[i]
    # Each layer's formulas are used within BOUNDARY_BLEND_FT of its bounds; evaluate them at
    # H clamped to a little more than that, so that an unused layer stays finite (layer 0's
    # temperature would be negative above 145,000 ft).
    lo = hb - 2.0 * BOUNDARY_BLEND_FT
    hi = LAYERS[i + 1][0] + 2.0 * BOUNDARY_BLEND_FT if i + 1 < len(LAYERS) else None
    hh = ca.fmax(big_h, lo)
    if hi is not None:
        hh = ca.fmin(hh, hi)
    dh = hh - hb
    if lapse == 0.0:
        return tb + 0.0 * dh, dh * (-G0 / (AIR_GAS_CONSTANT * tb)) + math.log(pb)
    t = dh * lapse + tb
    return t, ca.log(t / tb) * (-G0 / (AIR_GAS_CONSTANT * lapse)) + math.log(pb)


def us76(h):
    """(T R, p psf, rho slug/ft^3, a ft/s) at geometric altitude h (ft)."""
    big_h = h * GEOPOTENTIAL_RADIUS / (h + GEOPOTENTIAL_RADIUS)
    states = [_layer_state(i, big_h) for i in range(len(LAYERS))]
    t, lnp = states[0]
    for j in range(1, len(LAYERS)):
        boundary = LAYERS[j][0]
        s = smoothstep7((big_h - (boundary - BOUNDARY_BLEND_FT)) / (2.0 * BOUNDARY_BLEND_FT))
        (t_lo, l_lo), (t_hi, l_hi) = states[j - 1], states[j]
        # Band (boundary - 500, boundary + 500): blend of layers j - 1 and j (Rust: the
        # upper-band test of layer j - 1 and the lower-band test of layer j); above it,
        # layer j alone.
        in_band = big_h > boundary - BOUNDARY_BLEND_FT
        t = ca.if_else(in_band, t_lo + (t_hi - t_lo) * s, t)
        lnp = ca.if_else(in_band, l_lo + (l_hi - l_lo) * s, lnp)
        above = big_h >= boundary + BOUNDARY_BLEND_FT
        t = ca.if_else(above, t_hi, t)
        lnp = ca.if_else(above, l_hi, lnp)
    p = ca.exp(lnp)
    return t, p, p / (t * AIR_GAS_CONSTANT), ca.sqrt(t * (AIR_GAMMA * AIR_GAS_CONSTANT))


def radius(h):
    return h + EARTH_RADIUS


def gravity(h):
    r = radius(h)
    return 1.0 / (r * r) * MU_EARTH


# ----------------------------------------------------------------------------------------
# propulsion.rs


def engine(p, pressure, density, temperature, velocity, shock, alpha, phi):
    G, R = AIR_GAMMA, AIR_GAS_CONSTANT
    cp = G * R / (G - 1.0)
    b = p["width_ft"]
    lf = p["forebody_length_ft"]
    tau1 = p["forebody_angle_rad"]
    tau2 = p["afterbody_angle_rad"]
    la = geometry(p)[0]
    _, s_pr, s_rho, s_t, s_m = shock

    p1 = pressure * s_pr
    t1 = temperature * s_t
    rho1 = density * s_rho
    m1 = s_m
    v1 = m1 * ca.sqrt(t1 * (G * R))

    sa, ca_ = ca.sin(alpha), ca.cos(alpha)
    h_geom = sa * lf + ca_ * (lf * math.tan(tau1) + p["cowl_lip_height_ft"])
    h_spill = rho1 * v1 / (density * velocity) * (p["cowl_lip_height_ft"] * math.cos(tau1))
    h_cap = smooth_min(h_geom, h_spill, p["capture_blend_ft"])
    m_geom = density * velocity * h_cap * b
    a1_geom = m_geom / (rho1 * v1)

    t0 = t1 * isentropic_t0_over_t(m1, G)
    p01 = p1 * isentropic_p0_over_p(m1, G)
    p02_geom = p01 * p["diffuser_pressure_recovery"]
    ln_a2 = ln_area_ratio(m1, G) + math.log(p["diffuser_area_ratio"] * p["diffuser_pressure_recovery"])
    m2 = supersonic_mach_from_ln_area_ratio(ln_a2, G)
    t2 = t0 / isentropic_t0_over_t(m2, G)
    p2_geom = p02_geom / isentropic_p0_over_p(m2, G)

    ln_p2_geom = ca.log(p2_geom)
    # density schedule of the inlet (docs/vehicle-model.md, Propulsion, step 3b)
    ln_density_fraction = -p["capture_density_exponent"] * ca.log(
        1.0 + density / p["capture_reference_density_slug_per_ft3"])
    ln_p2 = smooth_min(ln_p2_geom + ln_density_fraction, math.log(p["max_combustor_entry_pressure_psf"]),
                       p["combustor_pressure_limit_blend"])
    captured_fraction = ca.exp(ln_p2 - ln_p2_geom)
    p2 = p2_geom * captured_fraction
    m_air = m_geom * captured_fraction
    a1 = m_air / (rho1 * v1)

    f1 = m_air * v1 + (p1 - pressure) * a1
    x_turn = f1 * (1.0 - math.cos(tau1))
    z_turn = f1 * math.sin(tau1)

    rho2 = p2 / (t2 * R)
    v2 = m2 * ca.sqrt(t2 * (G * R))
    a2 = a1_geom * p["diffuser_area_ratio"]

    fst = p["stoichiometric_fuel_air_ratio"]
    f = phi * fst
    burned = smooth_min(phi, 1.0, p["equivalence_blend_width"])
    eta_c = (-ca.exp(-p2 / p["combustion_pressure_scale_psf"]) + 1.0) * p["combustion_efficiency_max"]
    h_pr = p["fuel_heating_value_btu_per_lb"] * FT_LBF_PER_BTU * G0
    h02 = t0 * cp
    h03_unlimited = h02 + eta_c * burned * fst * h_pr / (f + 1.0)
    g3 = rho2 * v2 * (f + 1.0)
    impulse = p2 + rho2 * v2 * v2
    k = impulse / g3
    chi_limit = float(rayleigh_t0_over_t0star(p["min_combustor_exit_mach"], G))
    chi_unlimited = choking_parameter(k, h03_unlimited, G)
    chi = smooth_min(chi_unlimited, chi_limit, p["choking_blend_width"])
    kg = k * G
    h03 = chi * (kg * kg) / (2.0 * (G * G - 1.0))
    v3 = supersonic_exit_velocity(k, chi, G)
    p3 = g3 * (k - v3)
    rho3 = g3 / v3
    t3 = p3 / (rho3 * R)
    m3 = v3 / ca.sqrt(t3 * (G * R))

    t03 = h03 / cp
    p03 = p3 * isentropic_p0_over_p(m3, G)
    ln_ae = ln_area_ratio(m3, G) + math.log(p["nozzle_area_ratio"])
    me = supersonic_mach_from_ln_area_ratio(ln_ae, G)
    te = t03 / isentropic_t0_over_t(me, G)
    pe = p03 / isentropic_p0_over_p(me, G)
    ve = me * ca.sqrt(te * (G * R))
    ae = a2 * p["nozzle_area_ratio"]
    m_exit = m_air * (f + 1.0)

    thrust = m_exit * ve + (pe - pressure) * ae - f1

    ratio = pe / pressure
    surface = la / math.cos(tau2)
    plume = pressure * (r_ln_r_over_r_minus_1(ratio) - 1.0) * (surface * b)
    x_plume = plume * math.sin(tau2)
    z_plume = -plume * math.cos(tau2)

    return {
        "thrust": thrust, "x_turn": x_turn, "z_turn": z_turn, "x_plume": x_plume,
        "z_plume": z_plume, "fuel_flow": m_air * f * G0, "capture_height": h_cap,
        "captured_fraction": captured_fraction, "air_mass_flow": m_air, "inlet_mach": m1,
        "combustor_entry_mach": m2, "combustor_entry_pressure": p2,
        "combustor_entry_temperature": t2, "combustor_exit_mach": m3,
        "combustor_exit_temperature": t3, "combustion_efficiency": eta_c,
        "burned_fraction": burned, "choking_parameter_requested": chi_unlimited,
        "choking_parameter": chi, "choking_margin": -chi_unlimited + chi_limit,
        "nozzle_exit_mach": me, "nozzle_exit_pressure": pe, "nozzle_exit_velocity": ve,
        # for the validity test (ascent's NoSolution errors)
        "_chi": chi, "_ln_a2": ln_a2, "_ln_ae": ln_ae,
    }


# ----------------------------------------------------------------------------------------
# forces.rs, equations_of_motion.rs


def aero_propulsive_forces(p, h, v, alpha, phi):
    """Every force and coefficient of forces.rs (a dict of expressions)."""
    t_inf, p_inf, rho, a = us76(h)
    mach = v / a
    q = rho * v * v * 0.5
    la, tau_u, s_ref = geometry(p)
    b = p["width_ft"]
    tau1 = p["forebody_angle_rad"]
    tau2 = p["afterbody_angle_rad"]
    blend = p["shock_expansion_blend_rad"]

    shock = oblique_shock(mach, alpha + tau1, AIR_GAMMA)
    fore_area = p["forebody_length_ft"] / math.cos(tau1) * b
    fore_gauge = p_inf * (shock[1] - 1.0) * fore_area
    fx = -fore_gauge * math.sin(tau1)
    fz = -fore_gauge * math.cos(tau1)

    nacelle_area = p["engine_length_ft"] * b
    nacelle_ratio = surface_pressure_ratio(mach, alpha, blend)
    fz = fz - p_inf * (nacelle_ratio - 1.0) * nacelle_area

    upper_area = p["length_ft"] / math.cos(tau_u) * b
    upper_ratio = surface_pressure_ratio(mach, -alpha + tau_u, blend)
    upper_gauge = p_inf * (upper_ratio - 1.0) * upper_area
    fx = fx - upper_gauge * math.sin(tau_u)
    fz = fz + upper_gauge * math.cos(tau_u)

    cf = skin_friction_coefficient(rho, t_inf, v, mach, p["wall_temperature_r"], p["length_ft"])
    aft_area = la / math.cos(tau2) * b
    tau_f = cf * q
    fx = fx - tau_f * (fore_area * math.cos(tau1) + nacelle_area + aft_area * math.cos(tau2)
                       + upper_area * math.cos(tau_u))
    fz = fz + tau_f * (fore_area * math.sin(tau1) - aft_area * math.sin(tau2)
                       - upper_area * math.sin(tau_u))

    e = engine(p, p_inf, rho, t_inf, v, shock, alpha, phi)

    sa, ca_ = ca.sin(alpha), ca.cos(alpha)
    lift = fx * sa - fz * ca_
    drag = -(fx * ca_ + fz * sa)
    t_x = e["thrust"] + e["x_plume"] + e["x_turn"]
    t_z = e["z_plume"] + e["z_turn"]
    lift_available = lift + t_x * sa - t_z * ca_
    thrust_installed = t_x * ca_ + t_z * sa
    qs = q * s_ref
    out = {
        "lift": lift, "drag": drag, "t_x": t_x, "t_z": t_z, "lift_available": lift_available,
        "thrust_installed": thrust_installed, "isp": thrust_installed / e["fuel_flow"],
        "c_l": lift / qs, "c_d": drag / qs, "c_tx": t_x / qs, "c_tz": t_z / qs,
        "dynamic_pressure": q, "mach": mach, "temperature": t_inf, "pressure": p_inf,
        "density": rho, "_shock_deflection": alpha + tau1,
        "_max_deflection": max_deflection(mach, AIR_GAMMA),
    }
    out.update(e)
    return out


def validity(p, h, v, gamma, weight, alpha, phi, f):
    """1 where ascent's model evaluates, 0 where it returns an error (check_condition, us76,
    mach_min, check_state, and the NoSolution checks that can fire: detached forebody shock,
    non-positive capture, choked diffuser/nozzle, non-positive Rayleigh parameter)."""
    conditions = [
        h >= 0.0, h <= MAX_ALTITUDE,
        v > 0.0, v <= p["velocity_max_ft_per_s"],
        alpha >= p["alpha_min_rad"], alpha <= p["alpha_max_rad"],
        phi >= 0.0, phi <= p["max_equivalence_ratio"],
        ca.fabs(gamma) < math.pi / 2.0, weight > 0.0,
        f["mach"] >= p["mach_min"],
        f["_shock_deflection"] < f["_max_deflection"],  # the forebody's is the largest deflection
        f["capture_height"] > 0.0, f["_chi"] > 0.0,
        f["_ln_a2"] > 1e-6, f["_ln_ae"] > 1e-6,
    ]
    ok = conditions[0]
    for c in conditions[1:]:
        ok = ca.logic_and(ok, c)
    return ok


def state_rates(p, x, u, validity_nan=True, forces=False):
    """[dh/dt, dV/dt, dgamma/dt, dW/dt] for x = [h, V, gamma, W], u = [alpha, phi]
    (equations_of_motion.rs rates_from_forces). With forces=True also the dict of forces."""
    h, v, gamma, weight = x[0], x[1], x[2], x[3]
    alpha, phi = u[0], u[1]
    f = aero_propulsive_forces(p, h, v, alpha, phi)
    sg, cg = ca.sin(gamma), ca.cos(gamma)
    excess = f["thrust_installed"] - f["drag"]
    rates = {
        "altitude_rate": v * sg,
        "velocity_rate": excess * G0 / weight - sg * G0,
        "flight_path_angle_rate": (f["lift_available"] * G0 / weight - gravity(h) * cg) / v
        + v * cg / radius(h),
        "weight_rate": -f["fuel_flow"],
        "energy_rate": excess * v / weight,
    }
    vec = ca.vertcat(rates["altitude_rate"], rates["velocity_rate"],
                     rates["flight_path_angle_rate"], rates["weight_rate"])
    if validity_nan:
        vec = ca.if_else(validity(p, h, v, gamma, weight, alpha, phi, f), vec, ca.DM.nan(4, 1))
    if forces:
        f = dict(f)
        f.update(rates)
        f["gravity"] = gravity(h)
        f["energy_height"] = h + v * v / (2.0 * G0)
        f["axial_acceleration_g"] = excess / weight
        f["energy_per_fuel"] = rates["energy_rate"] / f["fuel_flow"]
        f["vertical_equilibrium_residual"] = f["lift_available"] - weight / G0 * (
            gravity(h) - v * v / radius(h))
        return vec, f
    return vec


# The report fields of `ascent vehicle` (crates/vehicle/src/report.rs) and the port's names.
REPORT_FIELDS = {
    "mach": "mach", "dynamic_pressure_psf": "dynamic_pressure", "temperature_r": "temperature",
    "pressure_psf": "pressure", "density_slug_per_ft3": "density",
    "gravity_ft_per_s2": "gravity", "energy_height_ft": "energy_height", "lift_lb": "lift",
    "drag_lb": "drag", "thrust_lb": "thrust", "x_turn_lb": "x_turn", "z_turn_lb": "z_turn",
    "x_plume_lb": "x_plume", "z_plume_lb": "z_plume", "t_x_lb": "t_x", "t_z_lb": "t_z",
    "lift_available_lb": "lift_available", "thrust_installed_lb": "thrust_installed",
    "fuel_flow_lb_per_s": "fuel_flow", "isp_s": "isp", "c_l": "c_l", "c_d": "c_d",
    "c_tx": "c_tx", "c_tz": "c_tz", "axial_acceleration_g": "axial_acceleration_g",
    "vertical_equilibrium_residual_lb": "vertical_equilibrium_residual",
    "altitude_rate_ft_per_s": "altitude_rate", "velocity_rate_ft_per_s2": "velocity_rate",
    "flight_path_angle_rate_rad_per_s": "flight_path_angle_rate",
    "weight_rate_lb_per_s": "weight_rate", "energy_rate_ft_per_s": "energy_rate",
    "capture_height_ft": "capture_height", "captured_fraction": "captured_fraction",
    "air_mass_flow_slug_per_s": "air_mass_flow", "inlet_mach": "inlet_mach",
    "combustor_entry_mach": "combustor_entry_mach",
    "combustor_entry_pressure_psf": "combustor_entry_pressure",
    "combustor_entry_temperature_r": "combustor_entry_temperature",
    "combustor_exit_mach": "combustor_exit_mach",
    "combustor_exit_temperature_r": "combustor_exit_temperature",
    "combustion_efficiency": "combustion_efficiency", "burned_fraction": "burned_fraction",
    "choking_parameter": "choking_parameter", "choking_margin": "choking_margin",
    "nozzle_exit_mach": "nozzle_exit_mach", "nozzle_exit_pressure_psf": "nozzle_exit_pressure",
    "energy_per_fuel_ft_per_lb": "energy_per_fuel",
}


def report_function(p, validity_nan=False):
    """ca.Function (x[4], u[2]) -> (rates[4], every REPORT_FIELDS quantity in that order)."""
    x = ca.SX.sym("x", 4)
    u = ca.SX.sym("u", 2)
    rates, f = state_rates(p, x, u, validity_nan=validity_nan, forces=True)
    names = list(REPORT_FIELDS.values())
    return ca.Function("vehicle_report", [x, u], [rates, ca.vertcat(*[f[n] for n in names])],
                       ["x", "u"], ["rates", "report"]), names


def rates_function(p, validity_nan=True):
    x = ca.SX.sym("x", 4)
    u = ca.SX.sym("u", 2)
    return ca.Function("vehicle_rates", [x, u], [state_rates(p, x, u, validity_nan)], ["x", "u"], ["rates"])


# ----------------------------------------------------------------------------------------
# Root checks: residual after the value-only iterations over dense grids.


def check_roots():
    """Worst relative error of each frozen start (before the two lifting steps) against a
    reference root from 40 iterations, on grids over and beyond what the model uses."""
    import numpy as np

    g = AIR_GAMMA
    worst = {}
    # Oblique shock: M 3-40, deflection -0.011 .. 0.45 rad (forebody alpha + tau_1 in
    # 0.02..0.37, cowl alpha and upper tau_u - alpha clamped to >= -0.01).
    m = ca.SX.sym("m")
    d = ca.SX.sym("d")
    mu = ca.asin(1.0 / m)
    cd = 0.25 * (g + 1.0) * d
    beta = cd + ca.sqrt(cd * cd + mu * mu)
    iters = []
    tan_d = ca.tan(d)
    for _ in range(40):
        t, dt = tan_deflection(m, beta, g)
        beta = beta - (t - tan_d) / dt
        iters.append(beta)
    fn = ca.Function("b", [m, d], [iters[SHOCK_ITERATIONS - 1], iters[-1]])
    ms, ds = np.meshgrid(np.linspace(3.0, 40.0, 300), np.linspace(-0.011, 0.45, 300))
    b_n, b_ref = fn(ms.ravel()[None, :], ds.ravel()[None, :])
    worst["oblique shock angle"] = float(np.max(np.abs(np.array(b_n - b_ref)) / np.array(b_ref)))
    # Prandtl-Meyer inverse: nu from nu(1.5) to nu_cap (Mach about 500).
    nu = ca.SX.sym("nu")
    y = (ca.fmax(nu, 1e-6) / max_prandtl_meyer_angle(g)) ** (2.0 / 3.0)
    mm = (1.0 + y * (1.3604 + y * (0.0962 - 0.5127 * y))) / (1.0 - y * (0.6722 + 0.3278 * y))
    iters = []
    for _ in range(40):
        mm = mm - (prandtl_meyer_angle(mm, g) - nu) / d_prandtl_meyer(mm, g)
        iters.append(mm)
    fn = ca.Function("pm", [nu], [iters[PRANDTL_MEYER_ITERATIONS - 1], iters[-1]])
    lo = float(prandtl_meyer_angle(ca.DM(1.5), g))
    nus = np.linspace(lo, max_prandtl_meyer_angle(g) - VACUUM_MARGIN, 20000)
    m_n, m_ref = fn(nus[None, :])
    worst["Prandtl-Meyer Mach"] = float(np.max(np.abs(np.array(m_n - m_ref)) / np.array(m_ref)))
    # Area-Mach inverse: ln(A/A*) from 0.01 (M about 1.1) to ln(A/A*)(M = 60).
    t = ca.SX.sym("t")
    e = (g + 1.0) / (2.0 * (g - 1.0))
    near_one = 1.0 + ca.sqrt(t * (0.5 * (g + 1.0)))
    far = ca.exp((t - e * math.log((g - 1.0) / (g + 1.0))) / (2.0 * e - 1.0))
    yy = ca.log(ca.fmin(near_one, far))
    iters = []
    for _ in range(40):
        mq = ca.exp(yy)
        yy = yy - (ln_area_ratio(mq, g) - t) / ((mq * mq - 1.0) / isentropic_t0_over_t(mq, g))
        iters.append(ca.exp(yy))
    fn = ca.Function("am", [t], [iters[AREA_MACH_ITERATIONS - 1], iters[-1]])
    ts = np.linspace(0.01, float(ln_area_ratio(ca.DM(60.0), g)), 20000)
    a_n, a_ref = fn(ts[None, :])
    worst["area-Mach Mach"] = float(np.max(np.abs(np.array(a_n - a_ref)) / np.array(a_ref)))
    return worst


if __name__ == "__main__":
    if "--roots" in sys.argv:
        for k, v in check_roots().items():
            print(f"{k}: worst relative error of the start before the lifting steps {v:.2e}")
    else:
        print(__doc__)
