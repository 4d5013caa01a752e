#!/usr/bin/env python3
"""Is a result file's point a local optimum of the peer's NLP? (second-order sufficient test)

Builds the peer's NLP of PROBLEM.json (ascent_casadi.py), takes the nodes and static
parameters of RESULT.json (e.g. `ascent solve PROBLEM.json -o RESULT.json`) as the point, and
prints: the objective there, the largest violation of the NLP's constraints, the active set
(equalities, and inequalities and bounds within --active of their bound), the least-squares
multipliers of the active constraints and the stationarity residual they leave, the active
inequalities whose multiplier has the wrong sign, the smallest active-inequality multiplier,
and the eigenvalues of the Lagrangian's Hessian reduced to the null space of the active
constraints' gradients. All in the NLP's scaled variables and rows. A residual at rounding
level, no wrong signs, independent active gradients, nonzero multipliers (strict
complementarity) and a positive-definite reduced Hessian make the point a strict local
minimum of the same NLP.

Usage: check_point.py PROBLEM.json RESULT.json [--active TOL]
"""

import argparse
import os
import sys

import casadi as ca
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ascent_casadi  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("problem")
    ap.add_argument("result")
    ap.add_argument("--active", type=float, default=1e-8,
                    help="an inequality or bound within this (scaled) distance is active (default 1e-8)")
    a = ap.parse_args()
    p = ascent_casadi.Problem(a.problem)
    p.guess_spec = {"method": "result", "file": os.path.abspath(a.result)}
    p.p_guess_given = [None] * p.np  # the result's static parameters, not the file's guess
    nlp, args = ascent_casadi.build_nlp(p)
    x = nlp["x"]
    w = np.array(args["x0"])
    lbg, ubg, lbx, ubx = (np.array(args[k], dtype=float) for k in ("lbg", "ubg", "lbx", "ubx"))
    fun = ca.Function("fun", [x], [nlp["f"], ca.gradient(nlp["f"], x), nlp["g"], ca.jacobian(nlp["g"], x)])
    f, grad, g, jac = (np.array(v.full()) for v in fun(w))
    grad, g = grad.ravel(), g.ravel()
    objective = float(f.item()) * p.objective_scale
    print(f"objective {(-objective if p.maximize else objective)!r} (as ascent reports it)")
    violation = np.maximum(np.maximum(lbg - g, g - ubg), 0.0)
    print(f"largest constraint violation {violation.max():.3e} (row {int(violation.argmax())} of {len(g)}, scaled)")

    columns, kinds = [], []  # kind: (sign, what); sign -1: at a lower bound, +1: upper, 0: equality
    for i in range(len(g)):
        if lbg[i] == ubg[i]:
            columns.append(jac[i]), kinds.append((0, f"row {i}"))
        elif abs(g[i] - lbg[i]) < a.active:
            columns.append(jac[i]), kinds.append((-1, f"row {i}"))
        elif abs(g[i] - ubg[i]) < a.active:
            columns.append(jac[i]), kinds.append((1, f"row {i}"))
    for i in range(len(w)):
        e = np.zeros(len(w))
        e[i] = 1.0
        if lbx[i] == ubx[i]:
            columns.append(e), kinds.append((0, f"variable {i}"))
        elif abs(w[i] - lbx[i]) < a.active:
            columns.append(e), kinds.append((-1, f"variable {i}"))
        elif abs(w[i] - ubx[i]) < a.active:
            columns.append(e), kinds.append((1, f"variable {i}"))
    A = np.array(columns).T
    lam = np.linalg.lstsq(A, -grad, rcond=None)[0]  # grad f + A lam = 0
    inequalities = [j for j, k in enumerate(kinds) if k[0] != 0]
    print(f"active: {len(kinds)} ({len(inequalities)} inequalities or bounds), "
          f"rank {np.linalg.matrix_rank(A)}, {len(w)} variables")
    print(f"stationarity residual {np.abs(grad + A @ lam).max():.3e} (largest |gradient| {np.abs(grad).max():.3e})")
    # at a lower bound the multiplier of grad f + A lam = 0 is <= 0, at an upper bound >= 0
    wrong = [(kinds[j][1], lam[j]) for j in inequalities if kinds[j][0] * lam[j] < -1e-10]
    print(f"wrong-sign multipliers: {len(wrong)}" + "".join(f"; {n}: {v:.3e}" for n, v in wrong[:10]))
    if inequalities:
        print(f"smallest active-inequality |multiplier| {min(abs(lam[j]) for j in inequalities):.3e}")
    lam_g = np.zeros(len(g))
    for j, (_, what) in enumerate(kinds):
        if what.startswith("row "):
            lam_g[int(what[4:])] = lam[j]
    mult = ca.MX.sym("lam", len(g))
    hess = ca.Function("lagrangian_hessian", [x, mult], [ca.hessian(nlp["f"] + ca.dot(mult, nlp["g"]), x)[0]])
    H = np.array(hess(w, lam_g).full())
    s, vt = np.linalg.svd(A.T)[1:]
    Z = vt[int((s > 1e-10 * s[0]).sum()):].T
    if Z.shape[1] == 0:
        print("null space of the active gradients: empty (a vertex)")
    else:
        ev = np.linalg.eigvalsh(Z.T @ H @ Z)
        print(f"reduced Hessian ({Z.shape[1]} directions): eigenvalues {ev.min():.3e} .. {ev.max():.3e}, "
              f"{int((ev <= 0).sum())} not positive")


if __name__ == "__main__":
    main()
