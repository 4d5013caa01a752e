#!/usr/bin/env python3
"""Point-by-point check of the CasADi vehicle (hypersonic_vehicle.py) against `ascent vehicle`.

1. Values: on a deterministic grid over the SSTO flight envelope (h 20,000-260,000 ft,
   V 4,000-30,000 ft/s, alpha -0.1..0.25 rad, phi 0..2, gamma -0.3..0.5 rad,
   W 50,000-300,000 lb: random points, those with phi above the vehicle file's
   max_equivalence_ratio testing only the validity; plus points placed in every blend of the
   model at phi <= max_equivalence_ratio, and three outside the validity range), runs
   `ascent vehicle --h --v --alpha --phi --gamma --weight` and compares every quantity of its
   JSON report (forces, coefficients, engine states, fuel flow, Isp, state rates) with the
   CasADi function: the maximum relative difference |a - b| / max(|a|, |b|) per quantity.
   Points where ascent refuses the condition (outside the model's validity, e.g. Mach < 4.5)
   must be exactly the points where the port returns NaN.
2. First derivatives: the CasADi Jacobian of the four state rates in (h, V, gamma, W, alpha,
   phi) against central differences of `ascent vehicle` values, at a few points.
3. Second derivatives: the Hessians of the four rates from the port (frozen root start + two
   Newton steps, as ascent's lift_root) against the port differentiated through every Newton
   iteration (no frozen start), and against central differences of the port's Jacobian.

Exits 1 if a value differs by more than --tol (1e-9), if the validity differs, or if a
derivative check fails (first derivatives vs differences 1e-7; Hessians 1e-9 between the two
differentiations, 1e-6 vs differences). Exits 2 if the ascent binary is missing.

--write-points FILE writes the port's values (not ascent's) of every report quantity at a
fixed subset of the grid (the first 4 valid random points and WRITE_POINTS below; only points
where both evaluate) to FILE as JSON, and exits without running the checks.

Usage: check_vehicle.py [--ascent PATH] [--vehicle FILE] [--random N] [--tol T] [--write-points FILE]
Build the binary first: cargo build --release -p ascent-cli
"""

import argparse
import datetime
import json
import math
import os
import platform
import shlex
import subprocess
import sys
import time

import casadi as ca
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
sys.path.insert(0, HERE)
import hypersonic_vehicle as hv  # noqa: E402

INPUTS = ["h", "V", "gamma", "W", "alpha", "phi"]
RATES = ["altitude_rate_ft_per_s", "velocity_rate_ft_per_s2", "flight_path_angle_rate_rad_per_s",
         "weight_rate_lb_per_s"]


def run_ascent(binary, vehicle, z):
    """`ascent vehicle` at z = (h, V, gamma, W, alpha, phi): the report dict, or None if the
    model refuses the condition (exit 2 with an error naming the input). vehicle None: the
    built-in vehicle (no --vehicle). Retries for a while
    if the binary is missing or busy (it may be being rebuilt)."""
    h, v, gamma, w, alpha, phi = (repr(float(a)) for a in z)
    cmd = [binary, "vehicle", "--h", h, "--v", v, "--alpha", alpha, "--phi", phi,
           "--gamma", gamma, "--weight", w] + (["--vehicle", vehicle] if vehicle else [])
    for attempt in range(60):
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
        except (FileNotFoundError, PermissionError, OSError):
            time.sleep(2.0)
            continue
        if p.returncode == 0:
            return json.loads(p.stdout)
        if "outside the model's validity" in p.stderr or "no solution" in p.stderr.lower():
            return None
        time.sleep(2.0)
    raise RuntimeError(f"`{' '.join(cmd)}` failed: {p.stderr.strip()[-400:]}")


GRID_SEED = 20251214


def grid(n_random, p):
    """(h, V, gamma, W, alpha, phi) points: random over the envelope, then placed ones. The
    placed points meant to be valid have phi <= max_equivalence_ratio of the parameters p
    (ascent refuses phi above it): a point's nominal phi is capped there. None of the blends
    they target depends on phi except the burned fraction smooth_min(phi, 1): the upper-surface
    shock-expansion blend and the Prandtl-Meyer vacuum cap are aerodynamic, and the choking
    cap is active at phi = 1 (choking_margin -0.89 at the calibrated vehicle)."""
    phi_max = float(p["max_equivalence_ratio"])

    def cap(phi):
        return min(phi, phi_max)

    rng = np.random.default_rng(GRID_SEED)
    lo = np.array([20_000.0, 4_000.0, -0.3, 50_000.0, -0.10, 0.0])
    hi = np.array([260_000.0, 30_000.0, 0.5, 300_000.0, 0.25, 2.0])
    pts = [tuple(lo + (hi - lo) * rng.random(6)) for _ in range(n_random)]
    named = []
    # The mission start and end conditions of the SSTO problems.
    named.append(("SSTO start", (38_000.0, 5_800.0, 0.0, 300_000.0, 0.03, cap(0.6))))
    named.append(("SSTO end", (200_000.0, 25_000.0, 0.0, 130_000.0, 0.03, cap(1.0))))
    # Atmosphere: inside each layer-boundary blend band (geopotential H_b - 250 and + 250).
    for j in range(1, len(hv.LAYERS)):
        for dh in (-250.0, 250.0):
            big_h = hv.LAYERS[j][0] + dh
            z = hv.GEOPOTENTIAL_RADIUS * big_h / (hv.GEOPOTENTIAL_RADIUS - big_h)
            if 20_000.0 <= z <= 260_000.0:
                named.append((f"US76 band {j} {dh:+.0f} ft", (z, 14_000.0, 0.05, 150_000.0, 0.04, cap(1.0))))
    # Shock / Prandtl-Meyer blend of the cowl (deflection alpha) and the upper surface
    # (deflection tau_u - alpha), and both branches either side.
    tau_u = hv.geometry(p)[1]
    for a in (-0.0099, -0.004, 0.0, 0.006, 0.0099, -0.02, 0.02):
        named.append((f"cowl blend alpha {a}", (80_000.0, 9_000.0, 0.02, 200_000.0, a, cap(0.8))))
    for da in (-0.0099, -0.003, 0.0, 0.005, 0.0099):
        named.append((f"upper blend alpha tau_u{da:+}", (120_000.0, 16_000.0, 0.01, 180_000.0, tau_u + da, cap(1.2))))
    # Burned fraction smooth_min(phi, 1, 0.05): phi = 0 (no Isp), inside the blend below 1 (0.9,
    # 0.97), at the kink 1, and above it (1.04, 2: fuel beyond stoichiometric not burned) where
    # max_equivalence_ratio allows (not at the calibrated vehicle's 1).
    for ph in sorted({cap(ph) for ph in (0.0, 0.9, 0.97, 1.0, 1.04, 2.0)}):
        named.append((f"phi {ph}", (90_000.0, 11_000.0, 0.0, 160_000.0, 0.06, ph)))
    # Inlet pressure limit active (low altitude, high q), choking cap (low Mach), transitional
    # and laminar skin friction, near-vacuum Prandtl-Meyer cap (high Mach, large expansion).
    named.append(("inlet pressure limit", (25_000.0, 9_000.0, 0.1, 250_000.0, 0.05, cap(1.0))))
    named.append(("choking cap", (40_000.0, 5_500.0, 0.0, 300_000.0, 0.02, cap(1.5))))
    named.append(("transitional Re", (100_000.0, 15_000.0, 0.0, 150_000.0, 0.03, cap(1.0))))
    named.append(("laminar Re", (160_000.0, 25_000.0, 0.0, 150_000.0, 0.03, cap(1.0))))
    named.append(("vacuum cap", (250_000.0, 29_900.0, 0.4, 60_000.0, 0.25, cap(2.0))))
    # Corners of the box (phi: 0 and max_equivalence_ratio).
    named.append(("low corner", (20_000.0, 6_000.0, -0.3, 50_000.0, -0.1, 0.0)))
    named.append(("high corner", (260_000.0, 30_000.0, 0.5, 300_000.0, 0.25, cap(2.0))))
    # Outside the validity range: Mach < 4.5, alpha and phi beyond their limits.
    named.append(("invalid: Mach < 4.5", (100_000.0, 4_000.0, 0.0, 150_000.0, 0.03, cap(1.0))))
    named.append(("invalid: alpha > alpha_max", (100_000.0, 10_000.0, 0.0, 150_000.0, 0.26, cap(1.0))))
    named.append(("invalid: phi > max_equivalence_ratio",
                  (100_000.0, 10_000.0, 0.0, 150_000.0, 0.03, phi_max + 0.1)))
    return [(f"random {i}", z) for i, z in enumerate(pts)] + named


# The grid points whose port values --write-points writes (labels of grid()), in this order,
# after the first WRITE_RANDOM valid random points.
WRITE_RANDOM = 4
WRITE_POINTS = (
    "SSTO start", "SSTO end",
    "US76 band 1 -250 ft", "US76 band 2 +250 ft", "US76 band 3 -250 ft", "US76 band 4 +250 ft",
    "US76 band 5 -250 ft", "US76 band 6 +250 ft",
    "cowl blend alpha -0.02", "cowl blend alpha -0.0099", "cowl blend alpha 0.0",
    "cowl blend alpha 0.0099", "cowl blend alpha 0.02",
    "upper blend alpha tau_u-0.0099", "upper blend alpha tau_u+0.0", "upper blend alpha tau_u+0.0099",
    "phi 0.0", "phi 0.97", "phi 1.0",
    "inlet pressure limit", "choking cap", "transitional Re", "laminar Re", "vacuum cap",
    "low corner", "high corner",
)
# The input echoes of the `ascent vehicle` report (not computed by the port).
REPORT_INPUTS = ("altitude_ft", "velocity_ft_per_s", "alpha_rad", "phi", "weight_lb", "flight_path_angle_rad")


def write_points(path, binary, vehicle, p, points):
    """The port's report values at the WRITE_POINTS subset of `points`, as a JSON file."""
    report_fn, _ = hv.report_function(p, validity_nan=False)
    rates_fn = hv.rates_function(p, validity_nan=True)
    fields = list(hv.REPORT_FIELDS.keys())
    by_label = dict(points)
    # The phi sweep's labels depend on max_equivalence_ratio (a file below 1 has no "phi 1.0").
    missing = [l for l in WRITE_POINTS if l not in by_label and not l.startswith("phi ")]
    if missing:
        raise SystemExit(f"error: --write-points: not in the grid: {missing}")
    chosen = ([(l, z) for l, z in points if l.startswith("random")]
              + [(l, by_label[l]) for l in WRITE_POINTS if l in by_label])
    out_points, worst, builtin_same, omitted, randoms = [], (0.0, None), 0, set(), 0
    for label, z in chosen:
        if label.startswith("random") and randoms == WRITE_RANDOM:
            continue
        ref = run_ascent(binary, vehicle, z)
        x, u = list(z[:4]), list(z[4:])
        if ref is None or not np.all(np.isfinite(np.array(rates_fn(x, u)))):
            continue  # only points where both evaluate
        randoms += label.startswith("random")
        extra = set(ref) - set(fields) - set(REPORT_INPUTS)
        if extra:
            raise SystemExit(f"error: `ascent vehicle` reports fields the port does not compute: {sorted(extra)}")
        builtin_same += run_ascent(binary, None, z) == ref
        _, rep = report_fn(x, u)
        values = {}
        for k, b in zip(fields, np.array(rep).ravel()):
            b = float(b)
            if ref[k] is None or not math.isfinite(b):  # Isp, E-dot/W_f-dot at phi = 0
                omitted.add(k)
                continue
            values[k] = b
            d = abs(ref[k] - b)
            rel = 0.0 if d == 0.0 else d / max(abs(ref[k]), abs(b))
            if rel > worst[0]:
                worst = (rel, f"{k} at {label}")
        h, v, gamma, w, alpha, phi = (float(c) for c in z)
        out_points.append({"label": label,
                           "inputs": {"h_ft": h, "v_ft_per_s": v, "alpha_rad": alpha, "phi": phi,
                                      "gamma_rad": gamma, "weight_lb": w},
                           "values": values})
    rel_vehicle = os.path.relpath(os.path.abspath(vehicle), ROOT)
    default_file = os.path.abspath(vehicle) == os.path.join(ROOT, "problems", "vehicles", "generic-hypersonic.json")
    n = len(out_points)
    description = (
        "Values of the CasADi port of the built-in generic hypersonic vehicle "
        "(validation/peers/casadi/hypersonic_vehicle.py, report_function), not ascent's, at "
        f"{n} points of check_vehicle.py's grid (random points with the fixed seed {GRID_SEED}): the first {WRITE_RANDOM} valid random "
        "points and placed ones (the SSTO start and end, inside the six US76 blend bands, across the "
        "cowl's and the upper surface's shock-expansion blends, phi = 0, 0.97 (inside the blend of the "
        "burned fraction smooth_min(phi, 1)) and 1, the inlet pressure limit, the choking cap, "
        "transitional and laminar skin friction, the Prandtl-Meyer vacuum cap, the corners of the "
        "box; their phi at most the file's max_equivalence_ratio); each point's label is its name in "
        "check_vehicle.py. "
        "Only points where both `ascent vehicle` and the port evaluate (inside the model's validity "
        "range). inputs: the `ascent vehicle` flags --h --v --alpha --phi --gamma --weight. values: "
        "keyed by the field names of the `ascent vehicle` JSON report, every field except the input "
        "echoes" + (f" and, where ascent reports null (phi = 0), {', '.join(sorted(omitted))}" if omitted else "")
        + f". At these points the values differ from `ascent vehicle --vehicle {rel_vehicle}` "
        f"(the binary named by --ascent) by at most {worst[0]:.1e} relative ({worst[1]}). "
        + (("vehicle: the parameter file given to the port and to `ascent vehicle --vehicle`. "
            "`ascent vehicle` without --vehicle uses the compiled-in defaults "
            "(VehicleParameters::default() in crates/vehicle/src/parameters.rs), which are identical "
            "to this file (asserted by the test parameter_file_equals_the_defaults in "
            "crates/vehicle/tests/parameters.rs); its report without --vehicle is identical to the "
            f"one with it at {builtin_same} of the {n} points.")
           if default_file else
           ("vehicle: the parameter file given to the port and to `ascent vehicle --vehicle`; "
            "`ascent vehicle` without --vehicle uses the built-in defaults "
            "(problems/vehicles/generic-hypersonic.json), not this file.")))
    argv = [os.path.relpath(os.path.abspath(sys.argv[0]), os.getcwd())] + sys.argv[1:]
    doc = {
        "description": description,
        "python_version": platform.python_version(),
        "casadi_version": ca.__version__,
        "command": " ".join(shlex.quote(x) for x in ["python3"] + argv),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "vehicle": rel_vehicle,
        "points": out_points,
    }
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    os.replace(tmp, path)
    print(f"wrote {n} points ({len(fields) - len(omitted)}-{len(fields)} values each) to {path}; "
          f"max relative difference to ascent {worst[0]:.2e} ({worst[1]}); "
          f"ascent without --vehicle identical at {builtin_same} of {n}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ascent", default=os.path.join(ROOT, "target", "release", "ascent"))
    ap.add_argument("--vehicle", default=os.path.join(ROOT, "problems", "vehicles", "generic-hypersonic.json"))
    ap.add_argument("--random", type=int, default=60, help="random points (plus about 40 placed ones)")
    ap.add_argument("--tol", type=float, default=1e-9, help="largest allowed relative difference of a value")
    ap.add_argument("--write-points", metavar="FILE",
                    help="write the port's values at about 30 fixed valid grid points to FILE (JSON) and exit")
    a = ap.parse_args()
    if not os.path.exists(a.ascent):
        print(f"error: {a.ascent} not found; build it with `cargo build --release -p ascent-cli`", file=sys.stderr)
        sys.exit(2)
    newest = max(os.path.getmtime(os.path.join(d, f))
                 for d in (os.path.join(ROOT, "crates", "vehicle", "src"), os.path.join(ROOT, "crates", "cli", "src"))
                 for f in os.listdir(d))
    if os.path.getmtime(a.ascent) < newest:
        print(f"warning: {a.ascent} is older than crates/vehicle or crates/cli sources; "
              "rebuild with `cargo build --release -p ascent-cli`", file=sys.stderr)

    p = hv.load_parameters(a.vehicle)
    report_fn, names = hv.report_function(p, validity_nan=False)
    rates_fn = hv.rates_function(p, validity_nan=True)
    fields = list(hv.REPORT_FIELDS.keys())
    failures = []

    # ---- 1. values ----
    points = grid(a.random, p)
    if a.write_points:
        write_points(a.write_points, a.ascent, a.vehicle, p, points)
        return
    worst = {k: (0.0, None) for k in fields}
    valid_points, invalid_points = 0, 0
    for label, z in points:
        ref = run_ascent(a.ascent, a.vehicle, z)
        x, u = list(z[:4]), list(z[4:])
        mine_valid = bool(np.all(np.isfinite(np.array(rates_fn(x, u)))))
        if (ref is not None) != mine_valid:
            failures.append(f"validity differs at {label} {z}: ascent {'evaluates' if ref else 'refuses'}, "
                            f"port {'evaluates' if mine_valid else 'returns NaN'}")
            continue
        if ref is None:
            invalid_points += 1
            continue
        valid_points += 1
        _, rep = report_fn(x, u)
        rep = np.array(rep).ravel()
        for k, b in zip(fields, rep):
            av = ref[k]
            if av is None:  # Isp and E-dot/W_f-dot at phi = 0
                continue
            d = abs(av - b)
            rel = 0.0 if d == 0.0 else d / max(abs(av), abs(b))
            if not math.isfinite(rel) or rel > worst[k][0]:
                worst[k] = (rel, label)
    print(f"Values: {valid_points} points inside the validity range, {invalid_points} outside "
          f"(refused by ascent, NaN in the port), {len(points)} in all.")
    print(f"{'quantity (ascent vehicle field)':40s} {'max rel. diff':>13s}  at")
    for k in fields:
        rel, where = worst[k]
        flag = "" if rel <= a.tol else "   <-- exceeds tolerance"
        print(f"{k:40s} {rel:13.2e}  {where or '-'}{flag}")
        if not rel <= a.tol:
            failures.append(f"{k}: relative difference {rel:.2e} at {where}")
    overall = max(v[0] for v in worst.values())
    rate_worst = max(worst[k][0] for k in RATES)
    print(f"max over all quantities {overall:.2e}; over the four state rates {rate_worst:.2e}")

    # ---- 2. first derivatives vs central differences of ascent ----
    zs = ca.SX.sym("z", 6)
    jac_fn = ca.Function("rates_jacobian", [zs], [ca.jacobian(hv.state_rates(p, zs[:4], zs[4:], validity_nan=False), zs)])
    # Central differences with Richardson extrapolation, (4 D(d/2) - D(d)) / 3 (error O(d^4)):
    # plain central differences are off by up to 5e-8 relative at d = 1e-5 (the choking cap
    # makes the third derivatives in alpha large), and the 1,000 ft US76 blend bands make
    # those in h large.
    steps = [1.0, 0.1, 1e-5, 1.0, 1e-5, 1e-5]

    def richardson(f, d):
        return (4.0 * (f(0.5 * d) - f(-0.5 * d)) / d - (f(d) - f(-d)) / (2.0 * d)) / 3.0

    fd_points = [("SSTO start", (38_000.0, 5_800.0, 0.0, 300_000.0, 0.03, 0.6)),
                 ("upper blend", (120_000.0, 16_000.0, 0.01, 180_000.0, hv.geometry(p)[1] + 0.003, 0.9)),
                 ("high, fast", (180_000.0, 24_000.0, 0.05, 140_000.0, 0.08, 0.95))]
    typical = np.array([1e5, 1e4, 0.1, 1e5, 0.1, 1.0])  # h ft, V ft/s, gamma rad, W lb, alpha rad, phi
    worst_fd = (0.0, None)
    print("\nFirst derivatives: CasADi Jacobian vs central differences of `ascent vehicle` "
          f"(Richardson, steps {dict(zip(INPUTS, steps))}); difference relative to "
          "max(|AD|, |FD|, s / typical size of the input), s = the largest partial of that rate "
          f"times its input's typical size {dict(zip(INPUTS, typical.tolist()))}:")
    for label, z in fd_points:
        jac = np.array(jac_fn(list(z)))
        row_scale = np.max(np.abs(jac) * typical[None, :], axis=1)
        for j, name in enumerate(INPUTS):
            shifted = {}
            for k in (-1.0, -0.5, 0.5, 1.0):
                zk = list(z)
                zk[j] += k * steps[j]
                shifted[k] = run_ascent(a.ascent, a.vehicle, zk)
            for i, rate in enumerate(RATES):
                fd = richardson(lambda dz: shifted[dz / steps[j]][rate], steps[j])
                ad = jac[i, j]
                d = abs(fd - ad)
                rel = 0.0 if d == 0.0 else d / max(abs(fd), abs(ad), row_scale[i] / typical[j])
                if rel > worst_fd[0]:
                    worst_fd = (rel, f"d {rate} / d {name} at {label} (AD {ad:.12e}, FD {fd:.12e})")
        print(f"  {label}: d(rates)/d{INPUTS} checked")
    print(f"  max relative difference {worst_fd[0]:.2e} ({worst_fd[1]})")
    if worst_fd[0] > 1e-7:
        failures.append(f"first derivative vs central difference {worst_fd[0]:.2e}: {worst_fd[1]}")
    # One derivative printed in full: d(V-dot)/d(alpha) at the SSTO start.
    z = fd_points[0][1]

    def vdot(dz):
        zk = list(z)
        zk[4] += dz
        return run_ascent(a.ascent, a.vehicle, zk)[RATES[1]]

    fd = richardson(vdot, steps[4])
    print(f"  e.g. dVdot/dalpha at the SSTO start: CasADi {float(jac_fn(list(z))[1, 4]):.12e}, "
          f"ascent central difference {fd:.12e} ft/s^2/rad")

    # ---- 3. second derivatives ----
    def hessians(frozen):
        hv.FROZEN_START = frozen
        zz = ca.SX.sym("z", 6)
        r = hv.state_rates(p, zz[:4], zz[4:], validity_nan=False)
        hv.FROZEN_START = True
        return ca.Function("rates_hessians", [zz], [ca.vertcat(*[ca.reshape(ca.hessian(r[i], zz)[0], 36, 1) for i in range(4)])])

    h_frozen, h_full = hessians(True), hessians(False)
    worst_h, worst_hfd = (0.0, None), (0.0, None)
    for label, z in points:
        x, u = list(z[:4]), list(z[4:])
        if not np.all(np.isfinite(np.array(rates_fn(x, u)))):
            continue
        a1 = np.array(h_frozen(list(z))).reshape(4, 36)
        a2 = np.array(h_full(list(z))).reshape(4, 36)
        for i in range(4):
            scale = max(np.max(np.abs(a1[i])), 1e-300)
            rel = float(np.max(np.abs(a1[i] - a2[i]))) / scale
            if rel > worst_h[0]:
                worst_h = (rel, f"{RATES[i]} at {label}")
    # Hessian vs central differences of the Jacobian (port), relative to each Hessian's
    # largest entry after scaling the inputs by their typical size, at every valid point.
    for label, z in points:
        if not np.all(np.isfinite(np.array(rates_fn(list(z[:4]), list(z[4:]))))):
            continue
        hz = np.array(h_frozen(list(z))).reshape(4, 6, 6)
        fdh = np.zeros((4, 6, 6))
        for j in range(6):
            def jac_at(dz):
                zk = np.array(z, float)
                zk[j] += dz
                return np.array(jac_fn(list(zk)))
            fdh[:, :, j] = richardson(jac_at, steps[j])
        for i in range(4):
            s = np.outer(typical, typical)
            scale = max(np.max(np.abs(hz[i] * s)), 1e-300)
            rel = float(np.max(np.abs((hz[i] - fdh[i]) * s))) / scale
            if rel > worst_hfd[0]:
                worst_hfd = (rel, f"{RATES[i]} at {label}")
    print("\nSecond derivatives (Hessians of the four rates in the six inputs):")
    print(f"  frozen start + 2 Newton steps vs differentiating every iteration: max {worst_h[0]:.2e} "
          f"of the largest entry ({worst_h[1]})")
    print(f"  vs central differences (Richardson) of the Jacobian, Hessian scaled by the typical "
          f"sizes: max {worst_hfd[0]:.2e} "
          f"({worst_hfd[1]})")
    if worst_h[0] > 1e-9:
        failures.append(f"Hessian frozen vs full differentiation {worst_h[0]:.2e}: {worst_h[1]}")
    if worst_hfd[0] > 1e-6:
        failures.append(f"Hessian vs differences {worst_hfd[0]:.2e}: {worst_hfd[1]}")

    if failures:
        print("\nFAILED:")
        for f in failures:
            print("  " + f)
        sys.exit(1)
    print("\nOK: the CasADi vehicle agrees with `ascent vehicle`.")


if __name__ == "__main__":
    main()
