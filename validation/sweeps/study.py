"""Where does the energy-state method hold? The energy-state estimate against the
full-dynamic solution over a grid of engine size (cowl lip height, ft) and mission final
speed (ft/s), for both of the paper's problems (docs/sweeps.md, validation/sweeps/README.md).

    python validation/sweeps/study.py [--engine local|ray] [--jobs 2] [--report-only]

Writes validation/sweeps/study.json (every case: the full-dynamic and energy-state fuel (lb)
and time (s), statuses, differences), study.md (the report's section) and
energy-state-difference.svg; the full-dynamic result files go to target/sweeps/.
Needs the package (pip install ./crates/python) and, for --engine ray, ray.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import ascent

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
COWL = "/model/parameters/cowl_lip_height_ft"
SPEED = "/final/V"
# engine size: the cowl lip height sets the captured air (docs/vehicle-model.md, "Inlet");
# the built-in vehicle has 5 ft
COWL_LIP_FT = [3.5, 4.0, 4.5, 5.0, 5.5, 6.0, 6.5]
# mission: the final speed at 200,000 ft (the paper's mission: 25,000 ft/s)
FINAL_SPEED_FT_PER_S = [22000.0, 22500.0, 23000.0, 23500.0, 24000.0, 24500.0, 25000.0, 25500.0]
HOLDS = 0.25  # the and the report's threshold: within 25 %


def energy_state_case(analysis: dict, vehicle: dict, cowl: float, speed: float) -> dict:
    a = json.loads(json.dumps(analysis))
    a["vehicle"] = dict(vehicle, cowl_lip_height_ft=cowl)
    a["mission"]["final_velocity_ft_per_s"] = speed
    try:
        r = ascent.energy_state(a)
    except ascent.ProblemError as e:
        return {"status": "Failed", "message": str(e)}
    return {
        "status": "Complete",
        "min_fuel": {"fuel_lb": r["min_fuel"]["fuel_lb"], "time_s": r["min_fuel"]["time_s"], "status": r["min_fuel"]["status"]},
        "min_time": {"fuel_lb": r["min_time"]["fuel_lb"], "time_s": r["min_time"]["time_s"], "status": r["min_time"]["status"]},
    }


def full_numbers(case: ascent.Case, initial_weight: float) -> dict:
    out = {"status": case.status, "iterations": case.total_iterations, "warm_start": case.warm_start}
    if case.result is not None and case.converged:
        w = case.result.states["W"]
        out["fuel_lb"] = initial_weight - float(w[-1])
        out["time_s"] = case.result.final_time
    return out


def relative(es: float | None, full: float | None) -> float | None:
    if es is None or full is None or full == 0:
        return None
    return (es - full) / full


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--engine", default="local", choices=["local", "ray"])
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--out", default=str(HERE))
    ap.add_argument("--report-only", action="store_true", help="rewrite study.md and the figure from study.json, no solves")
    args = ap.parse_args()
    out = Path(args.out)
    if args.report_only:
        study = json.loads((out / "study.json").read_text())
        figure(out / "energy-state-difference.svg", study)
        (out / "study.md").write_text(section(study))
        return 0
    if args.engine == "ray":
        import ray

        ray.init(num_cpus=args.jobs, include_dashboard=False)
    grid = {COWL: COWL_LIP_FT, SPEED: FINAL_SPEED_FT_PER_S}
    full = {}
    seconds = {}
    for problem in ("min-fuel", "min-time"):
        clock = time.perf_counter()
        full[problem] = ascent.sweep(
            ROOT / f"problems/ssto-{problem}.json",
            grid=grid,
            engine=args.engine,
            jobs=args.jobs,
            out_dir=ROOT / "target" / "sweeps" / problem,
        )
        seconds[problem] = time.perf_counter() - clock
    analysis = json.loads((ROOT / "problems/ssto-energy-state.json").read_text())
    vehicle = ascent.bundle(ROOT / "problems/ssto-min-fuel.json")["model"]["parameters"]
    initial_weight = analysis["mission"]["initial_weight_lb"]
    clock = time.perf_counter()
    # the grid's order: pointers sorted (/final/V before /model/...), the last fastest
    points = [(c, v) for v in FINAL_SPEED_FT_PER_S for c in COWL_LIP_FT]
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        es = list(pool.map(lambda p: energy_state_case(analysis, vehicle, *p), points))
    seconds["energy-state"] = time.perf_counter() - clock
    cases = []
    for k, (cowl, speed) in enumerate(points):
        row = {"cowl_lip_height_ft": cowl, "final_speed_ft_per_s": speed, "energy_state": es[k]}
        for problem, key in (("min-fuel", "min_fuel"), ("min-time", "min_time")):
            c = full[problem][k]
            assert c.overrides == {COWL: cowl, SPEED: speed}
            f = full_numbers(c, initial_weight)
            e = es[k].get(key, {})
            f["energy_state_fuel_lb"] = e.get("fuel_lb")
            f["energy_state_time_s"] = e.get("time_s")
            f["fuel_difference"] = relative(e.get("fuel_lb"), f.get("fuel_lb"))
            f["time_difference"] = relative(e.get("time_s"), f.get("time_s"))
            row[key] = f
        cases.append(row)
    study = {
        "description": "energy-state (ES) against full-dynamic (FD) solutions; differences are (ES - FD) / FD",
        "units": {"cowl_lip_height_ft": "ft", "final_speed_ft_per_s": "ft/s", "fuel_lb": "lb", "time_s": "s", "difference": "dimensionless"},
        "grid": {"cowl_lip_height_ft": COWL_LIP_FT, "final_speed_ft_per_s": FINAL_SPEED_FT_PER_S},
        "engine": args.engine,
        "full_solves": {p: len(full[p]) for p in full},
        "converged": {p: full[p].converged for p in full},
        "sqp_iterations": {p: full[p].total_iterations for p in full},
        "cases": cases,
    }
    out.mkdir(parents=True, exist_ok=True)
    (out / "study.json").write_text(json.dumps(study, indent=1) + "\n")
    figure(out / "energy-state-difference.svg", study)
    (out / "study.md").write_text(section(study))
    print(
        f"study: {sum(study['full_solves'].values())} full solves "
        f"({study['converged']} converged; {seconds['min-fuel']:.0f} s + {seconds['min-time']:.0f} s), "
        f"{len(points)} energy-state analyses ({seconds['energy-state']:.0f} s); written to {out}",
        file=sys.stderr,
    )
    return 0


def share(cases, key, field) -> tuple[int, int]:
    values = [c[key][field] for c in cases if c[key][field] is not None]
    return sum(abs(v) <= HOLDS for v in values), len(values)


def section(study: dict) -> str:
    """The report's section: what the grid shows, in numbers."""
    cases = study["cases"]
    lines = []
    n_fd = sum(study["full_solves"].values())
    lines.append(
        f"{n_fd} full-dynamic solves ({study['full_solves']['min-fuel']} minimum fuel, "
        f"{study['full_solves']['min-time']} minimum time; {study['converged']['min-fuel']} and "
        f"{study['converged']['min-time']} converged, warm-started from the nearest solved case) and "
        f"{len(cases)} energy-state analyses over the cowl lip height (engine size) "
        f"{COWL_LIP_FT[0]}-{COWL_LIP_FT[-1]} ft and the final speed "
        f"{FINAL_SPEED_FT_PER_S[0]:,.0f}-{FINAL_SPEED_FT_PER_S[-1]:,.0f} ft/s at 200,000 ft "
        f"(`python validation/sweeps/study.py`; data in `sweeps/study.json`). "
        f"Differences are (energy state - full dynamic) / full dynamic.\n"
    )
    lines.append("| problem, quantity | within 25 % | range of the difference | at the paper's mission (5 ft, 25,000 ft/s) |")
    lines.append("|---|---|---|---|")
    for key, name in (("min_fuel", "minimum fuel"), ("min_time", "minimum time")):
        for field, q in (("fuel_difference", "fuel"), ("time_difference", "time")):
            held, total = share(cases, key, field)
            values = [c[key][field] for c in cases if c[key][field] is not None]
            rng = f"{100 * min(values):+.0f} % to {100 * max(values):+.0f} %" if values else "-"
            here = [c[key][field] for c in cases if c["cowl_lip_height_ft"] == 5.0 and c["final_speed_ft_per_s"] == 25000.0]
            here_text = "-" if not here or here[0] is None else f"{100 * here[0]:+.1f} %"
            lines.append(f"| {name}, {q} | {held} of {total} | {rng} | {here_text} |")
    lines.append("")
    lines.append(trend_text(cases))
    lines.append("\n![energy-state against full-dynamic differences](sweeps/energy-state-difference.svg)\n")
    return "\n".join(lines)


def paper_differences() -> dict:
    """The paper's own (ES - NLP) / NLP at its mission (validation/reference/)."""
    paper = json.loads((ROOT / "validation/reference/paper-reported-results.json").read_text())["results"]
    out = {}
    for key in ("min_fuel", "min_time"):
        es, fd = paper[key]["energy_state"], paper[key]["nlp"]
        out[key] = {
            "fuel_difference": relative(es["fuel_burned"], fd["fuel_burned"]),
            "time_difference": relative(es["time"], fd["time"]),
        }
    return out


def speeds_text(speeds: list[float]) -> str:
    """Consecutive grid speeds as ranges: '24,500-25,500 ft/s'."""
    if not speeds:
        return "none"
    runs, start, prev = [], speeds[0], speeds[0]
    for v in speeds[1:]:
        if FINAL_SPEED_FT_PER_S.index(v) != FINAL_SPEED_FT_PER_S.index(prev) + 1:
            runs.append((start, prev))
            start = v
        prev = v
    runs.append((start, prev))
    return ", ".join(f"{a:,.0f}" if a == b else f"{a:,.0f}-{b:,.0f}" for a, b in runs) + " ft/s"


def sign(cases, key, field) -> str:
    values = [c[key][field] for c in cases if c[key][field] is not None]
    if values and max(values) < 0:
        return "below the full solution at every grid point"
    if values and min(values) > 0:
        return "above the full solution at every grid point"
    return "above it at some grid points and below at others"


def trend_text(cases) -> str:
    """Where it holds, per quantity: the paper's own difference at its mission, the grid points
    within 25 % (final speeds per cowl lip height) and the differences at the grid's corners."""
    paper = paper_differences()
    parts = []
    quantities = (
        ("min_fuel", "fuel_difference", "minimum-fuel fuel"),
        ("min_fuel", "time_difference", "minimum-fuel time"),
        ("min_time", "fuel_difference", "minimum-time fuel"),
        ("min_time", "time_difference", "minimum-time time"),
    )
    lo_c, hi_c = COWL_LIP_FT[0], COWL_LIP_FT[-1]
    lo_v, hi_v = FINAL_SPEED_FT_PER_S[0], FINAL_SPEED_FT_PER_S[-1]

    def at(key, field, cowl, speed):
        v = [c[key][field] for c in cases if c["cowl_lip_height_ft"] == cowl and c["final_speed_ft_per_s"] == speed]
        return "-" if not v or v[0] is None else f"{100 * v[0]:+.0f} %"

    for key, field, what in quantities:
        held = []
        for cowl in COWL_LIP_FT:
            speeds = [
                c["final_speed_ft_per_s"]
                for c in cases
                if c["cowl_lip_height_ft"] == cowl and c[key][field] is not None and abs(c[key][field]) <= HOLDS
            ]
            if speeds:
                held.append(f"{cowl:g} ft: {speeds_text(sorted(speeds))}")
        where = "at " + "; ".join(held) if held else "at no grid point"
        corners = (
            f"{at(key, field, lo_c, lo_v)} at ({lo_c:g} ft, {lo_v:,.0f} ft/s), {at(key, field, lo_c, hi_v)} at "
            f"({lo_c:g} ft, {hi_v:,.0f} ft/s), {at(key, field, hi_c, lo_v)} at ({hi_c:g} ft, {lo_v:,.0f} ft/s), "
            f"{at(key, field, hi_c, hi_v)} at ({hi_c:g} ft, {hi_v:,.0f} ft/s)"
        )
        parts.append(
            f"- {what[0].upper() + what[1:]} (the paper's own difference at its mission: "
            f"{100 * paper[key][field]:+.0f} %): {sign(cases, key, field)}; within 25 % {where}. Corners: {corners}."
        )
    return "Where the estimate is within 25 % of the full solution, per quantity:\n\n" + "\n".join(parts)


def color(v: float | None) -> str:
    if v is None:
        return "#cccccc"
    t = max(-1.0, min(1.0, v / 0.5))  # saturates at +-50 %
    if t >= 0:
        r, g, b = 255, int(255 * (1 - t)), int(255 * (1 - t))
    else:
        r, g, b = int(255 * (1 + t)), int(255 * (1 + t)), 255
    return f"#{r:02x}{g:02x}{b:02x}"


def iso_segments(values, level):
    """Marching squares on the cell centres: segments (in cell-index coordinates) where the
    linear interpolation of `values` crosses `level`."""
    segs = []
    rows, cols = len(values), len(values[0])
    for i in range(rows - 1):
        for j in range(cols - 1):
            corners = [(i, j), (i, j + 1), (i + 1, j + 1), (i + 1, j)]
            vals = [values[a][b] for a, b in corners]
            if any(v is None for v in vals):
                continue
            pts = []
            for k in range(4):
                (a0, b0), (a1, b1) = corners[k], corners[(k + 1) % 4]
                v0, v1 = vals[k], vals[(k + 1) % 4]
                if (v0 - level) * (v1 - level) < 0:
                    s = (level - v0) / (v1 - v0)
                    pts.append((a0 + s * (a1 - a0), b0 + s * (b1 - b0)))
            if len(pts) == 2:
                segs.append(pts)
            elif len(pts) == 4:
                segs.extend([[pts[0], pts[1]], [pts[2], pts[3]]])
    return segs


def figure(path: Path, study: dict) -> None:
    """Two panels: the minimum-fuel problem's fuel difference and the minimum-time problem's
    time difference over the grid, with the +-25 % lines."""
    cases = study["cases"]
    cw, ch, left, top, gap = 56, 34, 80, 60, 90
    cols, rows = len(FINAL_SPEED_FT_PER_S), len(COWL_LIP_FT)
    pw = cols * cw
    width = left + 2 * pw + gap + 40
    height = top + rows * ch + 90
    svg = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif" font-size="11">',
        f'<rect width="{width}" height="{height}" fill="white"/>',
        f'<text x="{width / 2}" y="20" text-anchor="middle" font-size="14">Energy-state against full-dynamic: (ES - FD) / FD in %, lines at +-25 %</text>',
    ]
    panels = [("min_fuel", "fuel_difference", "minimum fuel: fuel"), ("min_time", "time_difference", "minimum time: time")]
    for p, (key, field, title) in enumerate(panels):
        x0 = left + p * (pw + gap)
        svg.append(f'<text x="{x0 + pw / 2}" y="{top - 12}" text-anchor="middle" font-size="12">{title}</text>')
        values = [[None] * cols for _ in range(rows)]
        for c in cases:
            i = rows - 1 - COWL_LIP_FT.index(c["cowl_lip_height_ft"])
            j = FINAL_SPEED_FT_PER_S.index(c["final_speed_ft_per_s"])
            v = c[key][field]
            values[i][j] = v
            x, y = x0 + j * cw, top + i * ch
            svg.append(f'<rect x="{x}" y="{y}" width="{cw}" height="{ch}" fill="{color(v)}" stroke="white"/>')
            label = "failed" if v is None else f"{100 * v:+.0f}"
            svg.append(f'<text x="{x + cw / 2}" y="{y + ch / 2 + 4}" text-anchor="middle">{label}</text>')
        for level in (-HOLDS, HOLDS):
            for (a0, b0), (a1, b1) in iso_segments(values, level):
                xa, ya = x0 + (b0 + 0.5) * cw, top + (a0 + 0.5) * ch
                xb, yb = x0 + (b1 + 0.5) * cw, top + (a1 + 0.5) * ch
                svg.append(f'<line x1="{xa:.1f}" y1="{ya:.1f}" x2="{xb:.1f}" y2="{yb:.1f}" stroke="black" stroke-width="2"/>')
        for j, v in enumerate(FINAL_SPEED_FT_PER_S):
            svg.append(f'<text x="{x0 + (j + 0.5) * cw}" y="{top + rows * ch + 16}" text-anchor="middle">{v / 1000:g}</text>')
        svg.append(f'<text x="{x0 + pw / 2}" y="{top + rows * ch + 36}" text-anchor="middle">final speed (1000 ft/s)</text>')
        for i, c in enumerate(reversed(COWL_LIP_FT)):
            svg.append(f'<text x="{x0 - 8}" y="{top + (i + 0.5) * ch + 4}" text-anchor="end">{c:g}</text>')
        svg.append(
            f'<text x="{x0 - 40}" y="{top + rows * ch / 2}" text-anchor="middle" '
            f'transform="rotate(-90 {x0 - 40} {top + rows * ch / 2})">cowl lip height (ft)</text>'
        )
    svg.append(f'<text x="{left}" y="{height - 18}">blue: the energy-state estimate below the full-dynamic solution; red: above; grey: no converged full-dynamic solution</text>')
    svg.append("</svg>")
    path.write_text("\n".join(svg) + "\n")


if __name__ == "__main__":
    sys.exit(main())
