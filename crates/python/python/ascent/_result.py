"""Solve results: the content of the result file ``ascent solve`` writes (docs/python.md)."""

from __future__ import annotations

import copy
import json
import os
from typing import Any, Dict, List, Optional, Union

import numpy as np

from . import _native

PathLike = Union[str, "os.PathLike[str]"]


class Trajectory:
    """Samples of a trajectory.

    Attributes:
        times: sample times, shape (K,), in the model's time unit (s for the SSTO problems).
        states: state name -> values at the times, shape (K,), each in its unit
            (``Result.units``).
        controls: control name -> values at the times, shape (K,).
        state_matrix: all states, shape (K, number of states), in the problem's order.
        control_matrix: all controls, shape (K, number of controls).
        definitions: definition name -> values at the times, shape (K,), each in its unit
            (``Result.units``); empty without definitions.
        path_constraints: path constraint name -> its expression's values at the times,
            shape (K,), in its unit; empty without path constraints.
        Values that are not finite (``null`` in the file) are NaN.
    """

    def __init__(
        self,
        samples: Dict[str, Any],
        state_names: List[str],
        control_names: List[str],
        definition_names: Optional[List[str]] = None,
        path_names: Optional[List[str]] = None,
    ):
        self.times = np.array(samples["times"], dtype=float)
        k = len(self.times)
        self.state_matrix = np.array(samples["states"], dtype=float).reshape(k, len(state_names))
        self.control_matrix = np.array(samples["controls"], dtype=float).reshape(k, len(control_names))
        self.states = {n: self.state_matrix[:, i].copy() for i, n in enumerate(state_names)}
        self.controls = {n: self.control_matrix[:, i].copy() for i, n in enumerate(control_names)}

        def columns(key: str, names: Optional[List[str]]) -> Dict[str, np.ndarray]:
            rows = samples.get(key) or []
            if not names or not rows:
                return {}
            m = np.array(rows, dtype=float).reshape(k, len(names))
            return {n: m[:, i].copy() for i, n in enumerate(names)}

        self.definitions = columns("definitions", definition_names)
        self.path_constraints = columns("path_constraints", path_names)

    def __repr__(self) -> str:
        return f"Trajectory({len(self.times)} samples, states {list(self.states)}, controls {list(self.controls)})"


def _slice(samples: Dict[str, Any], first: int, last: int) -> Dict[str, Any]:
    """The samples ``first..=last`` of a result file's ``nodes`` or ``dense`` section."""
    return {k: (v[first : last + 1] if isinstance(v, list) else v) for k, v in samples.items()}


class Phase:
    """One phase of a multi-phase result (``Result.phases``).

    Attributes:
        name: the phase's name in the problem file.
        start_time, end_time, duration: in the result's ``time_unit``.
        nodes: the phase's own nodes (``Trajectory``; its first node and the previous
            phase's last node share a time, and a state jump shows between them).
        dense: the phase's samples of the dense re-integration (``Trajectory``).
        grid: the phase's interval lengths as fractions of its duration (dimensionless,
            summing to 1; a problem file's ``phases[j].grid`` accepts them).
        states, controls: the names of the states and controls the phase has (the problem
            file's ``phases[j].uses``); the others are held (states) or fixed (controls)
            in the phase.
    """

    def __init__(self, row: Dict[str, Any], data: Dict[str, Any], names: List[List[str]]):
        self.name: str = row["name"]
        self.start_time: float = row["start_time"]
        self.end_time: float = row["end_time"]
        self.duration: float = row["duration"]
        self.nodes = Trajectory(_slice(data["nodes"], row["first_node"], row["last_node"]), *names)
        self.dense = Trajectory(_slice(data["dense"], row["first_sample"], row["last_sample"]), *names)
        self.grid: List[float] = list(row.get("grid", []))
        self.states: List[str] = list(row.get("states", names[0]))
        self.controls: List[str] = list(row.get("controls", names[1]))

    def __repr__(self) -> str:
        return f"Phase({self.name!r}, t = {self.start_time:.6g} to {self.end_time:.6g})"


class Result:
    """The result of a solve: what ``ascent solve`` writes to its result file.

    A solve that does not converge still returns its result, with ``converged == False`` and
    ``status`` saying why (MaxIterations, LineSearchFailed, LocallyInfeasible, ...).

    Attributes:
        problem: the problem's name.
        status: SQP status: Converged, AcceptableLevel, MaxIterations, LineSearchFailed,
            LocallyInfeasible, QpFailed, EvaluationError or Interrupted.
        converged: True only for status Converged.
        message: why the solver stopped.
        sense: ``"minimize"`` or ``"maximize"``.
        objective: the objective as the problem states it (the maximized value for
            ``maximize``), in the unit of the objective's expression; None if not finite.
        final_time: final time, in ``time_unit``.
        time_unit: unit of every time (final time, sample times), from the problem file's
            ``time_unit`` (``"s"`` for the built-in vehicle; ``""`` when not stated).
        iterations: SQP iterations.
        solve_seconds: wall-clock seconds of the solve (s).
        static_parameters: name -> optimal value, in the unit of its declaration.
        units: state, control, static parameter, definition and path constraint name -> unit.
        nodes: the trajectory at the N + 1 shooting nodes (``Trajectory``).
        dense: the optimal controls re-integrated on a fine grid (``Trajectory``).
        times, states, controls: shortcuts for ``nodes.times``, ``nodes.states``,
            ``nodes.controls``.
        path_multipliers: path constraint name -> its multiplier at each node where it is
            enforced (N, or N + 1 with piecewise-linear controls), scaled like the costates:
            > 0 at an active upper bound, < 0 at an active lower bound.
        violations: max_continuity_defect, max_constraint_violation, dense_deviation,
            stationarity, complementarity (dimensionless, in the solver's scaling).
        history: one dict per SQP iteration (docs/sqp.md, "Iteration log").
        mesh: the grid and per-interval error estimates (None if not written).
        phases: a multi-phase problem's phases in time order (``Phase``: name, times and
            the phase's ``nodes`` and ``dense`` samples); ``[]`` for one phase.
        path: the file it was loaded from or saved to, else None.
    """

    def __init__(self, data: Dict[str, Any], path: Optional[str] = None):
        self._data = data
        self.path = path
        d = data
        self.problem: str = d["problem"]
        self.status: str = d["status"]
        self.converged: bool = d["converged"]
        self.message: str = d["message"]
        self.sense: str = d["sense"]
        self.objective: Optional[float] = d["objective"]
        self.final_time: float = d["final_time"]
        self.time_unit: str = d.get("time_unit", "")
        self.iterations: int = d["iterations"]
        self.solve_seconds: float = d["solve_seconds"]
        self.static_parameters: Dict[str, Optional[float]] = dict(d.get("static_parameters", {}))
        names = lambda key: [s["name"] for s in d.get(key, [])]  # noqa: E731
        self.units: Dict[str, str] = {
            s["name"]: s["unit"]
            for key in ("states", "controls", "static_parameter_units", "definitions", "path_constraints")
            for s in d.get(key, [])
        }
        extra = (names("definitions"), names("path_constraints"))
        self.nodes = Trajectory(d["nodes"], names("states"), names("controls"), *extra)
        self.dense = Trajectory(d["dense"], names("states"), names("controls"), *extra)
        self.times = self.nodes.times
        self.states = self.nodes.states
        self.controls = self.nodes.controls
        pm = np.array(d["multipliers"].get("path_constraints") or [], dtype=float)
        self.path_multipliers: Dict[str, np.ndarray] = (
            {n: pm[:, i].copy() for i, n in enumerate(extra[1])} if pm.size else {}
        )
        self.violations: Dict[str, Optional[float]] = dict(d["violations"])
        self.history: List[Dict[str, Any]] = d["history"]
        self.mesh: Optional[Dict[str, Any]] = d.get("mesh")
        all_names = [names("states"), names("controls"), *extra]
        self.phases: List[Phase] = [Phase(row, d, all_names) for row in d.get("phases", [])]

    def to_dict(self) -> Dict[str, Any]:
        """The result file's content as a dict (a copy)."""
        return copy.deepcopy(self._data)

    def to_json(self) -> str:
        """The result file's text, exactly as ``ascent solve`` writes it."""
        return _native.result_text(json.dumps(self._data))

    def save(self, path: PathLike) -> None:
        """Writes the result file (atomically, as the CLI does); ``ascent solve --guess`` and
        ``ascent.solve(guess=...)`` read it back."""
        path = os.fspath(path)
        _native.save_result(path, json.dumps(self._data))
        self.path = path

    def __repr__(self) -> str:
        obj = "None" if self.objective is None else f"{self.objective:.10g}"
        return (
            f"Result(problem={self.problem!r}, status={self.status!r}, objective={obj}, "
            f"final_time={self.final_time:.6g}, iterations={self.iterations})"
        )


def load_result(path: PathLike) -> Result:
    """Reads a result file written by ``ascent solve``, ``ascent sweep`` or ``Result.save``.

    Raises:
        ProblemError: the file is not a result file.
        OSError: the file cannot be read.
    """
    path = os.fspath(path)
    with open(path, encoding="utf-8") as f:
        text = f.read()
    _native.validate_result(text, path)
    return Result(json.loads(text), path)
