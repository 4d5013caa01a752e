#!/usr/bin/env python3
"""ascent against CasADi + IPOPT on the same transcription, side by side.

For each problem file, runs `ascent solve` (its result JSON gives the objective in full
precision, the SQP iterations and solve_seconds: the SQP's own total, transcription set-up
excluded) and the peer `ascent_casadi.py --json` (IPOPT's t_wall_total, NLP set-up
excluded) alternately --repeat times each, and prints a Markdown table of medians and the
ratio peer / ascent. Problems with the built-in vehicle model run too (the peer's CasADi
vehicle is hypersonic_vehicle.py). With --intervals N, the problem is copied to a temporary
file with transcription.intervals = N (and a vehicle parameter file path made absolute).
Each --ipopt OPTION=VALUE is passed to the peer (IPOPT's option, e.g. mu_strategy=adaptive)
and named in the table's problem column.

Usage: side_by_side.py [PROBLEMS...] [--repeat K] [--intervals N] [--ascent PATH]
                       [--ipopt OPTION=VALUE ...]
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))


def run_ascent(binary, problem, workdir):
    out = os.path.join(workdir, "ascent.result.json")
    p = subprocess.run([binary, "solve", problem, "-o", out], capture_output=True, text=True)
    if p.returncode not in (0, 3, 4):
        raise RuntimeError(f"ascent solve {problem} exited {p.returncode}: {p.stderr[-500:]}")
    with open(out) as fh:
        r = json.load(fh)
    return r["objective"], r["iterations"], r["solve_seconds"], r["status"]


def run_peer(problem, ipopt_options):
    extra = [a for o in ipopt_options for a in ("--ipopt", o)]
    p = subprocess.run([sys.executable, os.path.join(HERE, "ascent_casadi.py"), problem, "--json"] + extra,
                       capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"peer on {problem} exited {p.returncode}: {p.stderr[-500:]}")
    r = json.loads(p.stdout.strip().splitlines()[-1])
    return r["objective"], r["iterations"], r["median_solver_seconds"], r["status"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("problems", nargs="*")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--intervals", type=int, default=None)
    ap.add_argument("--ascent", default=os.path.join(ROOT, "target", "release", "ascent"))
    ap.add_argument("--ipopt", metavar="OPTION=VALUE", action="append", default=[],
                    help="IPOPT option for the peer (repeatable)")
    a = ap.parse_args()
    problems = a.problems
    if not problems:
        bench = os.path.join(ROOT, "problems", "benchmarks")
        problems = [os.path.join(bench, f) for f in sorted(os.listdir(bench)) if f.endswith(".json")]
    rows = []
    with tempfile.TemporaryDirectory() as workdir:
        for problem in problems:
            with open(problem) as fh:
                d = json.load(fh)
            if a.intervals:
                d.setdefault("transcription", {})["intervals"] = a.intervals
                params = d["model"].get("parameters")
                if isinstance(params, str):
                    d["model"]["parameters"] = os.path.join(os.path.dirname(os.path.abspath(problem)), params)
                problem = os.path.join(workdir, os.path.basename(problem))
                with open(problem, "w") as fh:
                    json.dump(d, fh)
            n = d.get("transcription", {}).get("intervals", 50)
            name = d.get("name") or os.path.splitext(os.path.basename(problem))[0]
            if a.ipopt:
                name += " (IPOPT " + ", ".join(a.ipopt) + ")"
            asc, peer = [], []
            for _ in range(a.repeat):
                asc.append(run_ascent(a.ascent, problem, workdir))
                peer.append(run_peer(problem, a.ipopt))
            # The objective, iterations and status are deterministic; report the last run's.
            fa, ia, _, sa = asc[-1]
            fp, ip, _, sp = peer[-1]
            ta = statistics.median(r[2] for r in asc)
            tp = statistics.median(r[2] for r in peer)
            rel = abs(fa - fp) / max(abs(fa), abs(fp), 1e-300)
            rows.append((name, n, fa, fp, rel, ia, ip, sa, sp, ta, tp, tp / ta))
            print(f"{name}: done", file=sys.stderr)
    print("| problem | N | objective ascent | objective CasADi + IPOPT | rel. difference | iterations ascent | "
          "iterations IPOPT | status ascent / IPOPT | median wall ascent (s) | median wall IPOPT (s) | ratio IPOPT / ascent |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for (name, n, fa, fp, rel, ia, ip, sa, sp, ta, tp, ratio) in rows:
        print(f"| {name} | {n} | {fa:.10g} | {fp:.10g} | {rel:.1e} | {ia} | {ip} | {sa} / {sp} | "
              f"{ta:.4f} | {tp:.4f} | {ratio:.3f} |")


if __name__ == "__main__":
    main()
