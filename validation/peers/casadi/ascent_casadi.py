#!/usr/bin/env python3
"""The peer of `ascent` on exactly the same transcription: CasADi + IPOPT.

Reads an ascent problem file with a user (expression) model (docs/problem-format.md) or the
built-in generic hypersonic vehicle (`"builtin": "generic-hypersonic-vehicle"`, written in
CasADi in hypersonic_vehicle.py, checked against `ascent vehicle` by check_vehicle.py) and
builds the same direct multiple-shooting NLP that ascent builds (crates/problem/src/convert.rs,
crates/shooting/src/*.rs): N intervals on the uniform normalized grid tau_k = k / N, RK4 with
the file's number of steps on each interval in sigma in [0, 1] with
dx/dsigma = T dtau f(T (tau_k + sigma dtau), x, u(sigma)), the running cost as a quadrature
state, piecewise-constant (N values) or piecewise-linear (N + 1 values) controls, path
constraints at nodes 0..N-1 (constant) or 0..N (linear) and, with transcription.path_at_substeps,
at the interior RK4 step ends of every interval, boundary constraints, bounds, static
parameters (model.static_parameters), the file's scaling and the same initial guess (linear,
simulate or result). It solves the NLP with IPOPT
(exact Hessian by CasADi's algorithmic differentiation) and prints the objective as ascent
reports it, the iterations and the median solver wall time over --repeat solves.

Differences in form, not in the optimum: a free final time and each static parameter are one
NLP variable here; ascent keeps one copy per node chained by T_k - T_{k+1} = 0 and
p_k - p_{k+1} = 0 (same optimum, same KKT point).

Usage: ascent_casadi.py PROBLEM.json [--intervals N] [--repeat K] [--json] [--expand auto|yes|no]
                        [--max-iter N] [--no-validity] [--jit] [--jit-flags FLAGS]
                        [--guess-result R.json [--result-parameters]] [--write-result R.json]
                        [--ipopt OPT=VALUE]
"""

import argparse
import json
import math
import statistics
import sys
import os
import time

import casadi as ca

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import hypersonic_vehicle  # noqa: E402

# The built-in model of crates/problem/src/user_model.rs.
VEHICLE_MODEL = "generic-hypersonic-vehicle"
VEHICLE_STATES = ["h", "V", "gamma", "W"]
VEHICLE_CONTROLS = ["alpha", "phi"]
# IPOPT iteration limit for the built-in vehicle problems: their solver block
# (max_iterations 500, nonmonotone_memory 4) is tuned for ascent's SQP.
VEHICLE_MAX_ITER = 3000
# C compiler flags of --jit.
DEFAULT_JIT_FLAGS = ["-O2"]

FUNCTIONS1 = {
    "sin": ca.sin, "cos": ca.cos, "tan": ca.tan, "asin": ca.asin, "acos": ca.acos,
    "atan": ca.atan, "exp": ca.exp, "log": ca.log, "sqrt": ca.sqrt, "abs": ca.fabs,
    "tanh": ca.tanh,
}
FUNCTIONS1_FLOAT = {
    "sin": math.sin, "cos": math.cos, "tan": math.tan, "asin": math.asin, "acos": math.acos,
    "atan": math.atan, "exp": math.exp, "log": math.log, "sqrt": math.sqrt, "abs": abs,
    "tanh": math.tanh,
}


class InputError(Exception):
    pass


# ----------------------------------------------------------------------------------------
# Expression language (crates/problem/src/expression.rs):
#   sum := product (('+'|'-') product)*; product := unary (('*'|'/') unary)*
#   unary := ('-'|'+') unary | power; power := primary ('^' unary)?
#   primary := number | name | name '(' expr (',' expr)* ')' | '(' expr ')'
# Trees: ('num', v) ('name', s) ('call', s, [args]) ('neg', a) ('bin', op, a, b)


def lex(text):
    tokens, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if c.isspace():
            i += 1
        elif c.isdigit() or (c == "." and i + 1 < n and text[i + 1].isdigit()):
            s = i
            while i < n and (text[i].isdigit() or text[i] == "."):
                i += 1
            if i < n and text[i] in "eE":
                j = i + 1
                if j < n and text[j] in "+-":
                    j += 1
                if j < n and text[j].isdigit():
                    i = j
                    while i < n and text[i].isdigit():
                        i += 1
            tokens.append(("num", float(text[s:i])))
        elif c.isalpha() or c == "_":
            s = i
            while i < n and (text[i].isalnum() or text[i] == "_"):
                i += 1
            tokens.append(("name", text[s:i]))
        elif c in "+-*/^(),":
            tokens.append(("op", c))
            i += 1
        else:
            raise InputError(f"unexpected character {c!r} in {text!r}")
    tokens.append(("end", None))
    return tokens


def parse(text):
    tokens = lex(text)
    pos = [0]

    def peek():
        return tokens[pos[0]]

    def take():
        t = tokens[pos[0]]
        pos[0] += 1
        return t

    def expect(op):
        t = take()
        if t != ("op", op):
            raise InputError(f"expected {op!r} in {text!r}, found {t}")

    def sum_():
        a = product()
        while peek() in (("op", "+"), ("op", "-")):
            op = take()[1]
            a = ("bin", op, a, product())
        return a

    def product():
        a = unary()
        while peek() in (("op", "*"), ("op", "/")):
            op = take()[1]
            a = ("bin", op, a, unary())
        return a

    def unary():
        if peek() == ("op", "-"):
            take()
            return ("neg", unary())
        if peek() == ("op", "+"):
            take()
            return unary()
        return power()

    def power():
        a = primary()
        if peek() == ("op", "^"):
            take()
            return ("bin", "^", a, unary())
        return a

    def primary():
        t = take()
        if t[0] == "num":
            return ("num", t[1])
        if t[0] == "name":
            if peek() == ("op", "("):
                take()
                args = [sum_()]
                while peek() == ("op", ","):
                    take()
                    args.append(sum_())
                expect(")")
                return ("call", t[1], args)
            return ("name", t[1])
        if t == ("op", "("):
            e = sum_()
            expect(")")
            return e
        raise InputError(f"unexpected {t} in {text!r}")

    e = sum_()
    if peek()[0] != "end":
        raise InputError(f"unexpected {peek()} after the expression {text!r}")
    return e


def is_num(v):
    return isinstance(v, float)


def evaluate(e, env, tables):
    """CasADi value of tree e; constants stay Python floats (folded, as ascent folds them)."""
    kind = e[0]
    if kind == "num":
        return e[1]
    if kind == "name":
        if e[1] not in env:
            raise InputError(f"unknown name {e[1]!r}")
        v = env[e[1]]
        return v() if callable(v) else v
    if kind == "neg":
        a = evaluate(e[1], env, tables)
        return -a
    if kind == "bin":
        op = e[1]
        a = evaluate(e[2], env, tables)
        b = evaluate(e[3], env, tables)
        if op == "+":
            return a + b
        if op == "-":
            return a - b
        if op == "*":
            return a * b
        if op == "/":
            return a / b
        # '^': integer constant exponent -> integer power, 0.5 -> sqrt, real constant ->
        # real power, otherwise exp(b log a) (crates/problem/src/tape.rs).
        if is_num(a) and is_num(b):
            return a ** b
        if is_num(b):
            if b == 0.5:
                return ca.sqrt(a)
            if b == 2.0:
                return a * a
            if b == -1.0:
                return 1.0 / a
            return a ** b
        return ca.exp(b * ca.log(a))
    if kind == "call":
        name, args = e[1], e[2]
        if name in ("initial", "final", "integral"):
            key = f"{name}({args[0][1]})" if name != "integral" else None
            if key is None or key not in env:
                raise InputError(f"{name}(...) is not available here")
            return env[key]
        vals = [evaluate(a, env, tables) for a in args]
        if name in FUNCTIONS1:
            if is_num(vals[0]):
                return float(FUNCTIONS1_FLOAT[name](vals[0]))
            return FUNCTIONS1[name](vals[0])
        if name == "atan2":
            if is_num(vals[0]) and is_num(vals[1]):
                return math.atan2(vals[0], vals[1])
            return ca.atan2(vals[0], vals[1])
        if name == "min":
            if is_num(vals[0]) and is_num(vals[1]):
                return min(vals)
            return ca.fmin(vals[0], vals[1])
        if name == "max":
            if is_num(vals[0]) and is_num(vals[1]):
                return max(vals)
            return ca.fmax(vals[0], vals[1])
        if name in tables:
            return tables[name](*vals)
        raise InputError(f"unknown function {name!r}")
    raise InputError(f"bad tree {e}")


# ----------------------------------------------------------------------------------------
# Tables (crates/problem/src/table.rs): per-cell cubic coefficients in local coordinates,
# the same cell search and the same linear continuation outside the breakpoints, written as
# CasADi symbols (cell selection by 0/1 indicators, whose derivatives are zero).


def natural_cells(x, f):
    n = len(x)
    h = [x[i + 1] - x[i] for i in range(n - 1)]
    m = [0.0] * n
    if n > 2:
        k = n - 2
        diag = [2.0 * (h[i] + h[i + 1]) for i in range(k)]
        rhs = [6.0 * ((f[i + 2] - f[i + 1]) / h[i + 1] - (f[i + 1] - f[i]) / h[i]) for i in range(k)]
        for i in range(1, k):
            w = h[i] / diag[i - 1]
            diag[i] -= w * h[i]
            rhs[i] -= w * rhs[i - 1]
        m[k] = rhs[k - 1] / diag[k - 1]
        for i in range(k - 2, -1, -1):
            m[i + 1] = (rhs[i] - h[i + 1] * m[i + 2]) / diag[i]
    cells = []
    for i in range(n - 1):
        c1 = (f[i + 1] - f[i]) / h[i] - h[i] * (2.0 * m[i] + m[i + 1]) / 6.0
        cells.append([f[i], c1, m[i] / 2.0, (m[i + 1] - m[i]) / (6.0 * h[i])])
    return cells


def monotone_cells(x, f):
    n = len(x)
    h = [x[i + 1] - x[i] for i in range(n - 1)]
    delta = [(f[i + 1] - f[i]) / h[i] for i in range(n - 1)]
    slope = [0.0] * n
    slope[0] = delta[0]
    slope[n - 1] = delta[n - 2]
    for i in range(1, n - 1):
        slope[i] = 0.0 if delta[i - 1] * delta[i] <= 0.0 else (delta[i - 1] + delta[i]) / 2.0
    for i in range(n - 1):
        if delta[i] == 0.0:
            slope[i] = slope[i + 1] = 0.0
            continue
        a, b = slope[i] / delta[i], slope[i + 1] / delta[i]
        r = a * a + b * b
        if r > 9.0:
            t = 3.0 / math.sqrt(r)
            slope[i] = t * a * delta[i]
            slope[i + 1] = t * b * delta[i]
    return [[f[i], slope[i], (3.0 * delta[i] - 2.0 * slope[i] - slope[i + 1]) / h[i],
             (slope[i] + slope[i + 1] - 2.0 * delta[i]) / (h[i] * h[i])] for i in range(n - 1)]


def linear_cells(x, f):
    return [[f[i], (f[i + 1] - f[i]) / (x[i + 1] - x[i]), 0.0, 0.0] for i in range(len(x) - 1)]


CELLS = {"natural": natural_cells, "monotone": monotone_cells, "linear": linear_cells}


def indicators(grid, v):
    """0/1 symbols selecting the cell of v as ascent's `locate` does (below: cell 0, above:
    the last cell, v = x_last: the last cell) and the side (-1 below, +1 above, 0 inside)."""
    n = len(grid)
    ind = []
    for i in range(n - 1):
        lo = 1 if i == 0 else (v >= grid[i])
        hi = 1 if i == n - 2 else (v < grid[i + 1])
        ind.append(lo * hi)
    return ind


def select(ind, values):
    s = 0
    for w, c in zip(ind, values):
        s = s + w * c
    return s


def cubic(c, d, h, v, first, last):
    """The cell polynomial at local d; linear continuation below `first` / above `last`."""
    inside = ((c[3] * d + c[2]) * d + c[1]) * d + c[0]
    below = c[0] + c[1] * d
    value_h = c[0] + c[1] * h + c[2] * (h * h) + c[3] * (h * h * h)
    slope_h = c[1] + c[2] * (2.0 * h) + c[3] * (3.0 * h * h)
    above = value_h + slope_h * (d - h)
    return ca.if_else(v < first, below, ca.if_else(v > last, above, inside))


def table_1d(spec):
    kind = spec.get("interpolation", "natural")
    x = [float(a) for a in spec["x"]]
    cells = CELLS[kind](x, [float(a) for a in spec["values"]])

    def f(v):
        ind = indicators(x, v)
        c = [select(ind, [cell[a] for cell in cells]) for a in range(4)]
        xl = select(ind, x[:-1])
        h = select(ind, [x[i + 1] - x[i] for i in range(len(x) - 1)])
        return cubic(c, v - xl, h, v, x[0], x[-1])

    return f


def table_2d(spec):
    kind = spec.get("interpolation", "bicubic")
    kind1 = {"bicubic": "natural", "bilinear": "linear"}[kind]
    x = [float(a) for a in spec["x"]]
    y = [float(a) for a in spec["y"]]
    f = [[float(a) for a in row] for row in spec["values"]]
    nx, ny = len(x), len(y)
    rows = [CELLS[kind1](y, row) for row in f]
    cells = [[[0.0] * 4 for _ in range(4)] for _ in range((nx - 1) * (ny - 1))]
    for j in range(ny - 1):
        for b in range(4):
            column = [rows[i][j][b] for i in range(nx)]
            for i, c in enumerate(CELLS[kind1](x, column)):
                for a in range(4):
                    cells[i * (ny - 1) + j][a][b] = c[a]

    def fn(u, v):
        ix, jy = indicators(x, u), indicators(y, v)
        coef = [[0] * 4 for _ in range(4)]
        for a in range(4):
            for b in range(4):
                coef[a][b] = select(ix, [select(jy, [cells[i * (ny - 1) + j][a][b] for j in range(ny - 1)])
                                         for i in range(nx - 1)])
        yl = select(jy, y[:-1])
        hy = select(jy, [y[j + 1] - y[j] for j in range(ny - 1)])
        xl = select(ix, x[:-1])
        hx = select(ix, [x[i + 1] - x[i] for i in range(nx - 1)])
        a = [cubic(coef[k], v - yl, hy, v, y[0], y[-1]) for k in range(4)]
        return cubic(a, u - xl, hx, u, x[0], x[-1])

    return fn


# ----------------------------------------------------------------------------------------
# The problem (crates/problem/src/convert.rs)


def const_value(c):
    return float(c["value"] if isinstance(c, dict) else c)


def finite_mid(lo, hi):
    if math.isfinite(lo) and math.isfinite(hi):
        return 0.5 * (lo + hi)
    return None


def default_scale(spec):
    lo = float(spec.get("lower", -math.inf))
    hi = float(spec.get("upper", math.inf))
    if "scale" in spec:
        return float(spec["scale"])
    if finite_mid(lo, hi) is not None and max(abs(lo), abs(hi)) > 0:
        return max(abs(lo), abs(hi))
    return 1.0


def condition_bounds(conditions, names):
    lo = [-math.inf] * len(names)
    hi = [math.inf] * len(names)
    for name, c in conditions.items():
        i = names.index(name)
        if isinstance(c, (int, float)):
            lo[i] = hi[i] = float(c)
        elif c == "free":
            pass
        else:
            lo[i] = float(c.get("lower", -math.inf))
            hi[i] = float(c.get("upper", math.inf))
    return lo, hi


def split_objective(e, sign, consts_env, tables):
    """(mayer terms, integrand terms) with sign applied, as ascent's split_objective."""
    out = []

    def terms(e, s):
        if e[0] == "bin" and e[1] == "+":
            terms(e[2], s)
            terms(e[3], s)
        elif e[0] == "bin" and e[1] == "-":
            terms(e[2], s)
            terms(e[3], -s)
        elif e[0] == "neg":
            terms(e[1], -s)
        else:
            out.append((s, e))

    def calls_integral(e):
        if e[0] == "call":
            return e[1] == "integral" or any(calls_integral(a) for a in e[2])
        if e[0] == "neg":
            return calls_integral(e[1])
        if e[0] == "bin":
            return calls_integral(e[2]) or calls_integral(e[3])
        return False

    def integrand(e):
        if e[0] == "call" and e[1] == "integral" and len(e[2]) == 1:
            return e[2][0]
        return None

    def constant(e):
        v = evaluate(e, consts_env, tables)
        if not is_num(v):
            raise InputError("the factor of integral(...) must be a constant")
        return v

    terms(e, sign)
    mayer, running = [], []
    for s, term in out:
        if not calls_integral(term):
            mayer.append(("bin", "*", ("num", s), term))
            continue
        found = None
        if term[0] == "call":
            i = integrand(term)
            found = (1.0, i) if i is not None else None
        elif term[0] == "bin" and term[1] == "*" and not calls_integral(term[3]) and integrand(term[2]):
            found = (constant(term[3]), integrand(term[2]))
        elif term[0] == "bin" and term[1] == "*" and not calls_integral(term[2]) and integrand(term[3]):
            found = (constant(term[2]), integrand(term[3]))
        elif term[0] == "bin" and term[1] == "/" and not calls_integral(term[3]) and integrand(term[2]):
            found = (1.0 / constant(term[3]), integrand(term[2]))
        if found is None:
            raise InputError("integral(...) must be a term of the objective, optionally times a constant")
        running.append(("bin", "*", ("num", s * found[0]), found[1]))
    return mayer, running


def sum_trees(trees):
    if not trees:
        return None
    acc = trees[0]
    for t in trees[1:]:
        acc = ("bin", "+", acc, t)
    return acc


def builtin_vehicle(m, path):
    """The vehicle parameters of a built-in model (convert.rs builtin_vehicle), or None."""
    if "builtin" not in m:
        return None
    if m["builtin"] != VEHICLE_MODEL:
        raise InputError(f"model.builtin: unknown built-in model '{m['builtin']}'; the built-in model is '{VEHICLE_MODEL}'")
    if [s["name"] for s in m["states"]] != VEHICLE_STATES:
        raise InputError(f"model.states: the built-in vehicle's states are {VEHICLE_STATES}, in this order")
    if [c["name"] for c in m.get("controls", [])] != VEHICLE_CONTROLS:
        raise InputError(f"model.controls: the built-in vehicle's controls are {VEHICLE_CONTROLS}, in this order")
    if m.get("dynamics"):
        raise InputError("model.dynamics: the built-in vehicle brings its own equations of motion")
    params = m.get("parameters")
    if isinstance(params, str):  # a file relative to the problem file
        params = os.path.join(os.path.dirname(os.path.abspath(path)), params)
    try:
        return hypersonic_vehicle.load_parameters(params)
    except (OSError, ValueError) as e:
        raise InputError(f"model.parameters: {e}")


class Problem:
    """Everything the NLP needs, read from a problem file."""

    def __init__(self, path, intervals=None, validity=True):
        with open(path) as fh:
            d = json.load(fh)
        m = d["model"]
        self.vehicle = builtin_vehicle(m, path)
        self.base = os.path.dirname(os.path.abspath(path))
        self.units = ([s.get("unit", "") for s in m["states"]], [c.get("unit", "") for c in m.get("controls", [])])
        self.name = d.get("name") or path.rsplit("/", 1)[-1].rsplit(".", 1)[0]
        self.states = [s["name"] for s in m["states"]]
        self.controls = [c["name"] for c in m.get("controls", [])]
        nx, nu = len(self.states), len(self.controls)
        self.nx, self.nu = nx, nu
        self.x_lo = [float(s.get("lower", -math.inf)) for s in m["states"]]
        self.x_hi = [float(s.get("upper", math.inf)) for s in m["states"]]
        self.u_lo = [float(s.get("lower", -math.inf)) for s in m.get("controls", [])]
        self.u_hi = [float(s.get("upper", math.inf)) for s in m.get("controls", [])]
        self.x_scale = [default_scale(s) for s in m["states"]]
        self.u_scale = [default_scale(s) for s in m.get("controls", [])]
        # Static parameters (convert.rs): one NLP variable each here (ascent: one copy per
        # node, chained by equality rows; the same optimum), scaled by its scale, bounded.
        sp = m.get("static_parameters", [])
        if sp and self.vehicle is not None:
            raise InputError("model.static_parameters: not accepted with the built-in vehicle (as in ascent)")
        self.params = [q["name"] for q in sp]
        self.param_units = [q.get("unit", "") for q in sp]
        self.np = len(sp)
        self.p_lo = [float(q.get("lower", -math.inf)) for q in sp]
        self.p_hi = [float(q.get("upper", math.inf)) for q in sp]
        self.p_scale = [default_scale(q) for q in sp]
        self.p_guess_given = [float(q["guess"]) if "guess" in q else None for q in sp]
        self.x0_lo, self.x0_hi = condition_bounds(d.get("initial", {}), self.states)
        self.xf_lo, self.xf_hi = condition_bounds(d.get("final", {}), self.states)
        ft = d["final_time"]
        if isinstance(ft, dict):
            self.free_time = True
            self.tf_lo, self.tf_hi, self.tf_guess = float(ft["lower"]), float(ft["upper"]), float(ft["guess"])
        else:
            self.free_time = False
            self.tf_lo = self.tf_hi = self.tf_guess = float(ft)
        tr = d.get("transcription", {})
        self.N = int(intervals or tr.get("intervals", 50))
        self.linear_controls = tr.get("controls", "constant") == "linear"
        # Path constraints also at the interior RK4 step ends (convert.rs, transcription.rs
        # PathAtSubsteps); refused for an adaptive integrator, as ascent refuses it.
        self.path_at_substeps = bool(tr.get("path_at_substeps", False))
        if self.path_at_substeps and tr.get("integrator", "rk4") != "rk4":
            raise InputError("transcription.path_at_substeps: = true needs the fixed-step integrator "
                             "(its step ends are the sub-step points); use \"integrator\": \"rk4\" "
                             "or set path_at_substeps to false")
        if tr.get("integrator", "rk4") != "rk4":
            raise InputError("only the rk4 integrator is transcribed here")
        self.steps = int(tr.get("steps", 4))
        so = d.get("solver", {})
        self.max_iterations = int(so.get("max_iterations", 200))
        if self.vehicle is not None:
            self.max_iterations = VEHICLE_MAX_ITER
        self.tolerance = float(so.get("tolerance", 1e-8))
        self.acceptable_tolerance = float(so.get("acceptable_tolerance", 1e-6))
        self.acceptable_iterations = int(so.get("acceptable_iterations", 15))
        self.objective_scale = float(d["objective"].get("scale", 1.0))

        # Symbols and tables.
        self.tables = {}
        for t in m.get("tables", []):
            self.tables[t["name"]] = table_2d(t) if "y" in t else table_1d(t)
        consts = {k: const_value(v) for k, v in m.get("constants", {}).items()}
        consts["pi"] = math.pi
        self.consts = consts
        t = ca.SX.sym("t")
        x = ca.SX.sym("x", nx)
        u = ca.SX.sym("u", nu)
        pp = ca.SX.sym("p", self.np)
        env = dict(consts)
        env["t"] = t
        for i, q in enumerate(self.params):
            env[q] = pp[i]
        for i, s in enumerate(self.states):
            env[s] = x[i]
        for i, c in enumerate(self.controls):
            env[c] = u[i]
        for df in m.get("definitions", []):
            env[df["name"]] = evaluate(parse(df["expr"]), env, self.tables)
        point = lambda text: evaluate(parse(text), env, self.tables)
        if self.vehicle is not None:
            # user_model.rs: state_rates(vehicle, [h, V, gamma, W], [alpha, phi]); NaN where
            # ascent's model returns an error (validity=True), so that IPOPT cuts back its
            # step where ascent's SQP rejects the trial point.
            f = hypersonic_vehicle.state_rates(self.vehicle, x, u, validity_nan=validity)
        else:
            f = ca.vertcat(*[point(m["dynamics"][s]) for s in self.states])
        obj = d["objective"]
        self.maximize = "maximize" in obj
        sign = -1.0 if self.maximize else 1.0
        mayer, running = split_objective(parse(obj["maximize" if self.maximize else "minimize"]),
                                         sign, dict(consts), self.tables)
        rt = sum_trees(running)
        self.has_running = rt is not None
        L = evaluate(rt, env, self.tables) if self.has_running else 0.0
        self.rhs = ca.Function("rhs", [t, x, u, pp], [f, L])
        path = d.get("path_constraints", [])
        self.path_lo = [float(c.get("lower", -math.inf)) for c in path]
        self.path_hi = [float(c.get("upper", math.inf)) for c in path]
        self.path_scale = [float(c.get("scale", 1.0)) for c in path]
        self.path_fn = ca.Function("path", [t, x, u, pp], [ca.vertcat(*[point(c["expr"]) for c in path])]) \
            if path else None
        # Endpoint functions of (x(0), x(tf), tf).
        x0 = ca.SX.sym("x0", nx)
        xf = ca.SX.sym("xf", nx)
        tf = ca.SX.sym("tf")
        eenv = dict(consts)
        eenv["tf"] = tf
        for i, q in enumerate(self.params):
            eenv[q] = pp[i]
        for i, s in enumerate(self.states):
            eenv[f"initial({s})"] = x0[i]
            eenv[f"final({s})"] = xf[i]
        mt = sum_trees(mayer)
        mayer_value = evaluate(mt, eenv, self.tables) if mt is not None else 0.0
        bnd = d.get("boundary_constraints", [])
        self.bnd_lo = [float(c.get("lower", -math.inf)) for c in bnd]
        self.bnd_hi = [float(c.get("upper", math.inf)) for c in bnd]
        self.bnd_scale = [float(c.get("scale", 1.0)) for c in bnd]
        self.mayer_fn = ca.Function("mayer", [x0, xf, tf, pp], [mayer_value])
        self.bnd_fn = ca.Function("boundary", [x0, xf, tf, pp],
                                  [ca.vertcat(*[evaluate(parse(c["expr"]), eenv, self.tables) for c in bnd])]) \
            if bnd else None
        self.guess_spec = d.get("guess", {})

    # -- the interval integrator (crates/shooting/src/shooting_interval.rs) --
    def interval_function(self, step_ends=False):
        """RK4 over the interval: the end state, or (step_ends=True) the states after steps
        1..steps-1 (the interior sub-step points of path_at_substeps), one column each."""
        nx, nu = self.nx, self.nu
        naug = nx + (1 if self.has_running else 0)
        xa = ca.SX.sym("xa", naug)
        q = ca.SX.sym("q", nu)
        q1 = ca.SX.sym("q1", nu)
        T = ca.SX.sym("T")
        tau0 = ca.SX.sym("tau0")
        pp = ca.SX.sym("p", self.np)
        dtau = 1.0 / self.N

        def g(sigma, z):
            uu = q + (q1 - q) * sigma if self.linear_controls else q
            tt = T * (sigma * dtau + tau0)
            rate = T * dtau
            fx, L = self.rhs(tt, z[:nx], uu, pp)
            out = fx * rate
            if self.has_running:
                out = ca.vertcat(out, L * rate)
            return out

        h = 1.0 / self.steps
        z = xa
        ends = []
        for i in range(self.steps):
            s = i * h
            k1 = g(s, z)
            k2 = g(s + 0.5 * h, z + (0.5 * h) * k1)
            k3 = g(s + 0.5 * h, z + (0.5 * h) * k2)
            k4 = g(s + h, z + h * k3)
            z = z + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            if i + 1 < self.steps:
                ends.append(z[:nx])
        if step_ends:
            return ca.Function("interval_step_ends", [xa, q, q1, T, tau0, pp],
                               [ca.horzcat(*ends) if ends else ca.SX.zeros(nx, 0)])
        return ca.Function("interval", [xa, q, q1, T, tau0, pp], [z])

    # -- the initial guess (convert.rs initial_guess, shooting/src/guess.rs) --
    def param_guess(self, from_result=None):
        """Static parameter guesses (convert.rs): the entry's `guess`, else the value in the
        result file of a `result` guess, else the middle of finite bounds, else 0 clipped
        into the bounds."""
        out = []
        for i, q in enumerate(self.params):
            v = self.p_guess_given[i]
            if v is None and from_result is not None and q in from_result:
                v = float(from_result[q])
            if v is None:
                v = finite_mid(self.p_lo[i], self.p_hi[i])
            if v is None:
                v = min(max(0.0, self.p_lo[i]), self.p_hi[i])
            out.append(v)
        return out

    def guess_nodes(self, F):
        """(node states, node controls, tf, static parameters), N + 1 of each of the first
        two, clipped as guess.rs does."""
        g = self.guess_spec
        method = g.get("method", "linear")
        nx, nu, N = self.nx, self.nu, self.N
        if method == "result":
            return self.trajectory_guess(os.path.join(self.base, g["file"]))
        pg = self.param_guess()
        gi, gf, gc = g.get("initial", {}), g.get("final", {}), g.get("controls", {})
        controls = []
        for i, c in enumerate(self.controls):
            lo, hi = self.u_lo[i], self.u_hi[i]
            if c in gc:
                controls.append(float(gc[c]))
            else:
                mid = finite_mid(lo, hi)
                controls.append(mid if mid is not None else min(max(0.0, lo), hi))
        x0 = []
        for i, s in enumerate(self.states):
            lo, hi = max(self.x_lo[i], self.x0_lo[i]), min(self.x_hi[i], self.x0_hi[i])
            v = gi.get(s, finite_mid(lo, hi))
            if v is None:
                raise InputError(f"guess.initial.{s} is needed")
            x0.append(float(v))
        tau = [k / N for k in range(N + 1)]
        tf = self.tf_guess
        if method == "linear":
            xf = []
            for i, s in enumerate(self.states):
                lo, hi = max(self.x_lo[i], self.xf_lo[i]), min(self.x_hi[i], self.xf_hi[i])
                if s in gf:
                    xf.append(float(gf[s]))
                else:
                    mid = finite_mid(lo, hi)
                    xf.append(mid if mid is not None else min(max(x0[i], lo), hi))
            states = [[a + (b - a) * t for a, b in zip(x0, xf)] for t in tau]
        elif method == "simulate":
            states = [x0]
            cur = list(x0)
            for k in range(N):
                cur = self.clip_state(k, cur)
                xa = cur + ([0.0] if self.has_running else [])
                end = F(xa, controls, controls, tf, tau[k], pg)
                cur = [float(end[i]) for i in range(nx)]
                states.append(cur)
        else:
            raise InputError(f"guess method {method!r} is not supported by the peer")
        return self.clip_guess(states, [controls] * (N + 1), tf) + (pg,)

    def clip_guess(self, states, controls, tf):
        states = [self.clip_state(k, s) for k, s in enumerate(states)]
        controls = [[min(max(v, self.u_lo[i]), self.u_hi[i]) for i, v in enumerate(u)] for u in controls]
        tf = min(max(tf, self.tf_lo), self.tf_hi)
        return states, controls, tf

    def trajectory_guess(self, path):
        """The `result` guess method (convert.rs, guess.rs InitialGuess::Trajectory): the
        nodes of a result file (of `ascent solve`, or written by --write-result), picked by
        state and control name, interpolated linearly in normalized time t / t_last onto
        tau_k = k / N; a free final time takes the file's last time."""
        with open(path) as fh:
            r = json.load(fh)
        si = [[s["name"] for s in r["states"]].index(n) for n in self.states]
        ci = [[c["name"] for c in r["controls"]].index(n) for n in self.controls]
        times = r["nodes"]["times"]
        xs = [[x[i] for i in si] for x in r["nodes"]["states"]]
        us = [[u[i] for i in ci] for u in r["nodes"]["controls"]]
        grid = [(t - times[0]) / (times[-1] - times[0]) for t in times]

        def interpolate(values, s):
            if s <= grid[0]:
                return list(values[0])
            i = next((j for j, gj in enumerate(grid) if gj > s), len(grid))
            if i >= len(grid):
                return list(values[-1])
            w = (s - grid[i - 1]) / (grid[i] - grid[i - 1])
            return [a + (b - a) * w for a, b in zip(values[i - 1], values[i])]

        tau = [k / self.N for k in range(self.N + 1)]
        tf = times[-1] - times[0] if self.free_time else self.tf_guess
        pg = self.param_guess(r.get("static_parameters") or {})
        return self.clip_guess([interpolate(xs, t) for t in tau], [interpolate(us, t) for t in tau], tf) + (pg,)

    def node_bounds(self, k):
        lo, hi = list(self.x_lo), list(self.x_hi)
        if k == 0:
            lo = [max(a, b) for a, b in zip(lo, self.x0_lo)]
            hi = [min(a, b) for a, b in zip(hi, self.x0_hi)]
        if k == self.N:
            lo = [max(a, b) for a, b in zip(lo, self.xf_lo)]
            hi = [min(a, b) for a, b in zip(hi, self.xf_hi)]
        return lo, hi

    def clip_state(self, k, x):
        lo, hi = self.node_bounds(k)
        return [min(max(v, a), b) for v, a, b in zip(x, lo, hi)]


def build_nlp(p):
    """The scaled NLP: variables, objective, constraints, bounds and the starting point."""
    nx, nu, N = p.nx, p.nu, p.N
    F = p.interval_function()
    sx = ca.DM(p.x_scale)
    su = ca.DM(p.u_scale)
    st = p.tf_guess  # time scale: the final-time guess (or the fixed value)
    S = [ca.MX.sym(f"s{k}", nx) for k in range(N + 1)]
    ncontrol_nodes = N + 1 if p.linear_controls else N
    Q = [ca.MX.sym(f"q{k}", nu) for k in range(ncontrol_nodes)]
    w, lbw, ubw = [], [], []
    for k in range(N + 1):
        w.append(S[k])
        lo, hi = p.node_bounds(k)
        lbw += [a / s for a, s in zip(lo, p.x_scale)]
        ubw += [b / s for b, s in zip(hi, p.x_scale)]
        if k < ncontrol_nodes:
            w.append(Q[k])
            lbw += [a / s for a, s in zip(p.u_lo, p.u_scale)]
            ubw += [b / s for b, s in zip(p.u_hi, p.u_scale)]
    if p.free_time:
        Tv = ca.MX.sym("T")
        w.append(Tv)
        lbw.append(p.tf_lo / st)
        ubw.append(p.tf_hi / st)
        T = Tv * st
    else:
        T = p.tf_guess
    if p.np:
        Pv = ca.MX.sym("P", p.np)
        w.append(Pv)
        lbw += [a / s for a, s in zip(p.p_lo, p.p_scale)]
        ubw += [b / s for b, s in zip(p.p_hi, p.p_scale)]
        P = Pv * ca.DM(p.p_scale)
    else:
        P = ca.DM.zeros(0, 1)
    xs = [S[k] * sx for k in range(N + 1)]
    us = [Q[k] * su for k in range(ncontrol_nodes)]
    control_at = lambda k: us[k] if k < ncontrol_nodes else us[ncontrol_nodes - 1]

    g, lbg, ubg = [], [], []
    running = 0
    for k in range(N):
        xa = xs[k]
        if p.has_running:
            xa = ca.vertcat(xa, 0)
        q1 = control_at(k + 1) if p.linear_controls else control_at(k)
        end = F(xa, control_at(k), q1, T, k / N, P)
        g.append((end[:nx] - xs[k + 1]) / sx)
        lbg += [0.0] * nx
        ubg += [0.0] * nx
        if p.has_running:
            running = running + end[nx]
    if p.path_fn is not None:
        path_nodes = N + 1 if p.linear_controls else N
        for k in range(path_nodes):
            c = p.path_fn(T * (k / N), xs[k], control_at(k), P)
            g.append(c / ca.DM(p.path_scale))
            lbg += [a / s for a, s in zip(p.path_lo, p.path_scale)]
            ubg += [b / s for b, s in zip(p.path_hi, p.path_scale)]
        if p.path_fn is not None and p.path_at_substeps and p.steps > 1:
            # The interior step ends sigma_j = j / steps, j = 1..steps-1, of every interval
            # (transcription.rs PathAtSubsteps): the RK4 state after the interval's first j
            # steps from s_k, t = T (tau_k + sigma_j dtau), the control q_k (piecewise
            # linear: interpolated at sigma_j); the node rows' bounds and scales.
            E = p.interval_function(step_ends=True)
            for k in range(N):
                xa = xs[k]
                if p.has_running:
                    xa = ca.vertcat(xa, 0)
                q0 = control_at(k)
                q1 = control_at(k + 1) if p.linear_controls else q0
                ends = E(xa, q0, q1, T, k / N, P)
                for j in range(1, p.steps):
                    sigma = j / p.steps
                    u = q0 + (q1 - q0) * sigma if p.linear_controls else q0
                    c = p.path_fn(T * (sigma / N + k / N), ends[:, j - 1], u, P)
                    g.append(c / ca.DM(p.path_scale))
                    lbg += [a / s for a, s in zip(p.path_lo, p.path_scale)]
                    ubg += [b / s for b, s in zip(p.path_hi, p.path_scale)]
    if p.bnd_fn is not None:
        g.append(p.bnd_fn(xs[0], xs[N], T, P) / ca.DM(p.bnd_scale))
        lbg += [a / s for a, s in zip(p.bnd_lo, p.bnd_scale)]
        ubg += [b / s for b, s in zip(p.bnd_hi, p.bnd_scale)]
    J = p.mayer_fn(xs[0], xs[N], T, P) + running  # sign already applied (maximize: negated)
    nlp = {"x": ca.vertcat(*w), "f": J / p.objective_scale, "g": ca.vertcat(*g)}

    states, controls, tf, pg = p.guess_nodes(F)
    w0 = []
    for k in range(N + 1):
        w0 += [v / s for v, s in zip(states[k], p.x_scale)]
        if k < ncontrol_nodes:
            w0 += [v / s for v, s in zip(controls[k], p.u_scale)]
    if p.free_time:
        w0.append(tf / st)
    w0 += [v / s for v, s in zip(pg, p.p_scale)]
    return nlp, {"x0": w0, "lbx": lbw, "ubx": ubw, "lbg": lbg, "ubg": ubg}


def final_time_and_parameters(p, x):
    """(tf, {name: value}) from the NLP solution vector x (T and the parameters are last)."""
    x = [float(v) for v in x]
    T = x[len(x) - p.np - 1] * p.tf_guess if p.free_time else p.tf_guess
    base = len(x) - p.np
    return T, {q: x[base + i] * p.p_scale[i] for i, q in enumerate(p.params)}


def write_result(path, p, sol, stats, objective):
    """The IPOPT solution as a result file that ascent's `result` guess method reads
    (crates/problem/src/result.rs ResultTrajectory: states, controls, nodes), plus the
    objective and status."""
    x = [float(v) for v in sol["x"].full().ravel()]
    N, nx, nu = p.N, p.nx, p.nu
    ncontrol_nodes = N + 1 if p.linear_controls else N
    T, params = final_time_and_parameters(p, x)
    pos, states, controls = 0, [], []
    for k in range(N + 1):
        states.append([x[pos + i] * p.x_scale[i] for i in range(nx)])
        pos += nx
        if k < ncontrol_nodes:
            controls.append([x[pos + i] * p.u_scale[i] for i in range(nu)])
            pos += nu
    if not p.linear_controls:
        controls.append(list(controls[-1]))  # node N holds the last interval's control, as ascent writes it
    out = {
        "problem": p.name, "solver": "CasADi + IPOPT (validation/peers/casadi)",
        "status": stats["return_status"], "objective": objective, "final_time": T,
        "static_parameters": params,
        "static_parameter_units": [{"name": n, "unit": u} for n, u in zip(p.params, p.param_units)],
        "iterations": int(stats["iter_count"]),
        "states": [{"name": n, "unit": u} for n, u in zip(p.states, p.units[0])],
        "controls": [{"name": n, "unit": u} for n, u in zip(p.controls, p.units[1])],
        "nodes": {"times": [T * k / N for k in range(N + 1)], "states": states, "controls": controls},
    }
    with open(path, "w") as fh:
        json.dump(out, fh, indent=1)
        fh.write("\n")


def solve(path, intervals=None, repeat=1, expand="auto", max_iter=None, validity=True,
          guess_result=None, result_path=None, ipopt_options=None, jit=False, jit_flags=None,
          result_parameters=False):
    p = Problem(path, intervals, validity)
    if guess_result is not None:
        p.guess_spec = {"method": "result", "file": os.path.abspath(guess_result)}
        if result_parameters:
            # the result's static parameters even where the file gives a guess (ascent's
            # `result` method keeps the file's guess): the result's whole point
            p.p_guess_given = [None] * p.np
    if max_iter is not None:
        p.max_iterations = max_iter
    if expand == "auto":
        # Measured on this machine: expanding the whole NLP to SX is faster (about 2x) for
        # the table-free problems; with tables (min-time-to-climb) the MX graph of calls to
        # the SX interval function is faster (1.24 s against 1.80 s).
        # With --jit, not expanded: the generated C of the expanded NLP's Hessian is one
        # flat function per NLP (goddard, N = 50: 494 s of gcc -O2), while the MX graph
        # generates the interval function and its derivatives once (11.5 s).
        expand = not p.tables and p.vehicle is None and not jit
    else:
        expand = expand == "yes"
    nlp, args = build_nlp(p)
    opts = {
        "expand": expand,
        "print_time": False,
        "record_time": True,
        # NaN outside the vehicle's validity: IPOPT cuts its step back; no warning per cut.
        "show_eval_warnings": False,
        "ipopt": {
            "print_level": 0,
            "tol": p.tolerance,
            "acceptable_tol": p.acceptable_tolerance,
            "acceptable_iter": p.acceptable_iterations,
            "max_iter": p.max_iterations,
            "sb": "yes",
        },
    }
    opts["ipopt"].update(ipopt_options or {})
    if jit:
        # CasADi generates C for the NLP's functions and their derivatives and compiles
        # them with the system C compiler ("shell": cc/gcc through a shell, JIT_FLAGS).
        opts["jit"] = True
        opts["compiler"] = "shell"
        opts["jit_options"] = {"flags": list(jit_flags or DEFAULT_JIT_FLAGS), "verbose": False}
        opts["jit_cleanup"] = True
    setup_start = time.perf_counter()
    solver = ca.nlpsol("solver", "ipopt", nlp, opts)
    setup_seconds = time.perf_counter() - setup_start
    times, outer = [], []
    for _ in range(repeat):
        start = time.perf_counter()
        sol = solver(**args)
        outer.append(time.perf_counter() - start)
        stats = solver.stats()
        times.append(stats["t_wall_total"])
    f = float(sol["f"]) * p.objective_scale
    objective = -f if p.maximize else f
    final_time, params = final_time_and_parameters(p, sol["x"].full().ravel())
    if result_path is not None:
        write_result(result_path, p, sol, stats, objective)
    return {
        "problem": p.name,
        "intervals": p.N,
        "objective": objective,
        "iterations": int(stats["iter_count"]),
        "status": stats["return_status"],
        "success": bool(stats["success"]),
        "median_solver_seconds": statistics.median(times),
        "median_call_seconds": statistics.median(outer),
        "expand": expand,
        "jit": bool(jit),
        "setup_seconds": setup_seconds,
        "variables": int(nlp["x"].numel()),
        "constraints": int(nlp["g"].numel()),
        "final_time": final_time,
        "static_parameters": params,
        "max_iter": p.max_iterations,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("problem")
    ap.add_argument("--intervals", type=int, default=None, help="override transcription.intervals")
    ap.add_argument("--repeat", type=int, default=1, help="solves to take the median over")
    ap.add_argument("--json", action="store_true", help="print the result as one JSON line")
    ap.add_argument("--expand", choices=["auto", "yes", "no"], default="auto",
                    help="expand the NLP to SX (yes), keep MX calls of the SX interval function (no), "
                         "or auto: yes unless the model has tables, is the built-in vehicle or --jit is on")
    ap.add_argument("--max-iter", type=int, default=None,
                    help=f"IPOPT max_iter (default: solver.max_iterations of the file; {VEHICLE_MAX_ITER} for the built-in vehicle)")
    ap.add_argument("--no-validity", action="store_true",
                    help="built-in vehicle: evaluate the model outside its validity range instead of returning NaN there")
    ap.add_argument("--guess-result", metavar="RESULT.json", default=None,
                    help="start from the nodes of a result file (ascent's `result` guess method) instead of the file's guess")
    ap.add_argument("--result-parameters", action="store_true",
                    help="with --guess-result: start the static parameters at the result file's values, "
                         "also where the problem file gives a guess (ascent's result method keeps that guess)")
    ap.add_argument("--write-result", metavar="RESULT.json", default=None,
                    help="write the IPOPT solution's nodes as a result file (usable as ascent's `result` guess)")
    ap.add_argument("--ipopt", metavar="OPTION=VALUE", action="append", default=[],
                    help="extra IPOPT option (repeatable), e.g. --ipopt mu_strategy=adaptive")
    ap.add_argument("--jit", action="store_true",
                    help="JIT-compile the NLP functions and derivatives to C (nlpsol option jit, compiler shell)")
    ap.add_argument("--jit-flags", default=None,
                    help=f"C compiler flags for --jit, one string (default {' '.join(DEFAULT_JIT_FLAGS)})")
    a = ap.parse_args()
    extra = {}
    for item in a.ipopt:
        key, _, value = item.partition("=")
        for cast in (int, float):
            try:
                value = cast(value)
                break
            except ValueError:
                pass
        extra[key] = value
    try:
        r = solve(a.problem, a.intervals, max(1, a.repeat), expand=a.expand, max_iter=a.max_iter,
                  validity=not a.no_validity, guess_result=a.guess_result, result_path=a.write_result,
                  ipopt_options=extra, jit=a.jit, jit_flags=a.jit_flags.split() if a.jit_flags else None,
                  result_parameters=a.result_parameters)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)
    if a.json:
        print(json.dumps(r))
    else:
        print(f"{r['problem']}: N = {r['intervals']}, status {r['status']}, objective {r['objective']:.12g}, "
              f"final time {r['final_time']:.10g}, "
              + "".join(f"{k} = {v:.12g}, " for k, v in r["static_parameters"].items())
              + f"iterations {r['iterations']} (max_iter {r['max_iter']}), "
              f"median IPOPT wall time {r['median_solver_seconds']:.4f} s "
              f"(t_wall_total over {max(1, a.repeat)} solve(s)), set-up {r['setup_seconds']:.2f} s"
              + (" (JIT)" if r["jit"] else ""))


if __name__ == "__main__":
    main()
