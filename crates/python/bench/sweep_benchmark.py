"""Benchmarks of the Python package (docs/performance.md, "Python and sweeps"): not tests.

    python crates/python/bench/sweep_benchmark.py [--ascent target/release/ascent] [--repeat 5]

1. A Python solve's overhead over the same solve in the CLI, on the SSTO minimum-fuel
   problem: wall time of `ascent.solve(path)` + `Result.save` against the `ascent solve -o`
   process (median of --repeat runs each).
2. A 64-case sweep of the SSTO minimum-fuel problem (8 final speeds x 8 cowl lip heights):
   total SQP iterations with warm starts ("nearest") against every case from the file's
   guess ("none"); wall time of `ascent sweep --jobs 2` against a local 2-CPU Ray cluster
   (engine="ray") on the same sweep.
Prints a table and writes target/bench/python-sweeps.json.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import ascent

ROOT = Path(__file__).resolve().parents[3]
PROBLEM = ROOT / "problems/ssto-min-fuel.json"
GRID = {
    "/final/V": [22000.0, 22500.0, 23000.0, 23500.0, 24000.0, 24500.0, 25000.0, 25500.0],
    "/model/parameters/cowl_lip_height_ft": [3.5, 4.0, 4.5, 5.0, 5.5, 6.0, 6.5, 7.0],
}


def python_overhead(cli: str, repeat: int) -> dict:
    cli_times, py_times = [], []
    with tempfile.TemporaryDirectory() as d:
        for _ in range(repeat):
            t = time.perf_counter()
            subprocess.run([cli, "solve", str(PROBLEM), "-o", f"{d}/cli.json", "-q"], check=True)
            cli_times.append(time.perf_counter() - t)
            t = time.perf_counter()
            ascent.solve(PROBLEM).save(f"{d}/py.json")
            py_times.append(time.perf_counter() - t)
    c, p = statistics.median(cli_times), statistics.median(py_times)
    return {"cli_seconds": c, "python_seconds": p, "overhead": p / c - 1, "repeat": repeat}


def sweeps(cli: str) -> dict:
    out = {}
    for warm in ("nearest", "none"):
        t = time.perf_counter()
        s = ascent.sweep(PROBLEM, grid=GRID, warm_start=warm, jobs=2, progress=False)
        out[warm] = {
            "cases": len(s),
            "converged": s.converged,
            "sqp_iterations": s.total_iterations,
            "retried": sum(c.retried for c in s),
            "wall_seconds_python_jobs_2": time.perf_counter() - t,
        }
    sweep_file = {"name": "ssto-min-fuel-64", "base": str(PROBLEM), "grid": GRID}
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "ssto.sweep.json"
        path.write_text(json.dumps(sweep_file))
        t = time.perf_counter()
        p = subprocess.run([cli, "sweep", str(path), "--jobs", "2", "--out", f"{d}/cli", "-q"], capture_output=True, text=True)
        out["cli_jobs_2_seconds"] = time.perf_counter() - t
        out["cli_exit_code"] = p.returncode
        import ray

        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
        try:
            t = time.perf_counter()
            r = ascent.sweep(PROBLEM, grid=GRID, engine="ray", out_dir=f"{d}/ray", progress=False)
            out["ray_2_cpus_seconds"] = time.perf_counter() - t
            out["ray_converged"] = r.converged
        finally:
            ray.shutdown()
    out["ray_over_cli"] = out["ray_2_cpus_seconds"] / out["cli_jobs_2_seconds"] - 1
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ascent", default=str(ROOT / "target/release/ascent"))
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    o = python_overhead(args.ascent, args.repeat)
    print(f"SSTO min-fuel solve: CLI {o['cli_seconds']:.3f} s, Python {o['python_seconds']:.3f} s, overhead {100 * o['overhead']:+.1f} % (median of {o['repeat']})")
    s = sweeps(args.ascent)
    for warm in ("nearest", "none"):
        w = s[warm]
        print(f"64-case sweep, warm_start {warm}: {w['converged']}/{w['cases']} converged, {w['sqp_iterations']} SQP iterations, {w['retried']} retried, {w['wall_seconds_python_jobs_2']:.1f} s (2 threads)")
    print(f"64-case sweep wall time: ascent sweep --jobs 2 {s['cli_jobs_2_seconds']:.1f} s, Ray 2 CPUs {s['ray_2_cpus_seconds']:.1f} s ({100 * s['ray_over_cli']:+.1f} %)")
    out = ROOT / "target/bench/python-sweeps.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"solve": o, "sweep": s}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
