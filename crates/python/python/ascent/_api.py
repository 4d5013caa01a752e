"""solve, check, energy_state, vehicle and bundle (docs/python.md)."""

from __future__ import annotations

import json
import os
import sys
import threading
from typing import Any, Callable, Dict, Optional, Tuple, TypeVar, Union

from . import _native
from ._result import PathLike, Result

Problem = Union[Dict[str, Any], str, "os.PathLike[str]"]
Guess = Union[Result, Dict[str, Any], str, "os.PathLike[str]"]
T = TypeVar("T")


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a solve or sweep: the solver stopped at its next iteration.

    Attributes:
        result: what the interrupted call had: a ``Result`` with status Interrupted for
            ``solve``, a ``SweepResult`` (cases not started have status NotRun) for
            ``sweep``; its files are written as they would have been.
    """

    def __init__(self, result: Any) -> None:
        super().__init__("interrupted; the work done so far is in .result")
        self.result = result


def _problem_arg(problem: Problem) -> Tuple[str, bool, str]:
    """(JSON text or path, is a path, directory relative paths resolve from)."""
    if isinstance(problem, dict):
        return json.dumps(problem, allow_nan=False), False, os.getcwd()
    if isinstance(problem, os.PathLike):
        return os.fspath(problem), True, ""
    if isinstance(problem, str):
        if problem.lstrip().startswith("{"):
            return problem, False, os.getcwd()
        return problem, True, ""
    raise TypeError(
        f"problem must be a dict, a JSON string or a path to a problem file, not {type(problem).__name__}"
    )


def _interruptible(call: Callable[[], T]) -> Tuple[T, bool]:
    """Runs ``call`` on a thread; Ctrl-C asks the solver to stop and waits for what it has."""
    box: Dict[str, Any] = {}

    def target() -> None:
        try:
            box["value"] = call()
        except BaseException as e:  # re-raised on the calling thread
            box["error"] = e

    if threading.current_thread() is not threading.main_thread():
        return call(), False
    _native.clear_interrupt()
    worker = threading.Thread(target=target, name="ascent-solve", daemon=True)
    worker.start()
    interrupted = False
    while worker.is_alive():
        try:
            worker.join(0.1)
        except KeyboardInterrupt:
            if not interrupted:
                print("ascent: interrupt: stopping at the next iteration (the work is kept)", file=sys.stderr)
            _native.request_interrupt()
            interrupted = True
    _native.clear_interrupt()
    if "error" in box:
        raise box["error"]
    return box["value"], interrupted


def solve(
    problem: Problem,
    *,
    intervals: Optional[int] = None,
    max_iterations: Optional[int] = None,
    tolerance: Optional[float] = None,
    guess: Optional[Guess] = None,
    refine: Optional[float] = None,
    verbosity: int = 0,
) -> Result:
    """Solves an optimal control problem, as ``ascent solve`` does.

    Args:
        problem: a problem file's content as a dict, its JSON text, or its path
            (docs/problem-format.md). Relative paths inside a dict or JSON text (vehicle
            file, tables, guess file) resolve from the current directory; inside a file,
            from the file's directory.
        intervals: shooting intervals N over the file's ``transcription.intervals``
            (``--intervals``).
        max_iterations: SQP iteration limit (``--max-iterations``).
        tolerance: KKT tolerance, dimensionless (``--tolerance``).
        guess: start from a solution: a ``Result``, a result file's dict, or a result
            file's path (``--guess``).
        refine: mesh refinement until every interval's error estimate is at most this
            (``--refine``; docs/shooting.md).
        verbosity: 0 silent, 1 the iteration log on stderr, 2 with QP details.

    Returns:
        The ``Result``; a solve that does not converge returns its result with
        ``converged == False`` and the reason in ``status`` and ``message``.

    Raises:
        ProblemError: bad input (``.path`` names the field, ``str(e)`` is the CLI's message).
        Interrupted: Ctrl-C; ``.result`` holds the result so far.
    """
    text, is_path, base_dir = _problem_arg(problem)
    options: Dict[str, Any] = {
        "intervals": intervals,
        "max_iterations": max_iterations,
        "tolerance": tolerance,
        "refine": refine,
        "verbosity": verbosity,
    }
    if isinstance(guess, Result):
        options["guess_result"] = guess.to_dict()
    elif isinstance(guess, dict):
        options["guess_result"] = guess
    elif guess is not None:
        options["guess_file"] = os.fspath(guess)
    for key in ("intervals", "max_iterations"):
        v = options[key]
        if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < 1):
            raise ValueError(f"{key} must be a positive integer, not {v!r}")
    for key in ("tolerance", "refine"):
        v = options[key]
        if v is not None and not (isinstance(v, (int, float)) and v > 0):
            raise ValueError(f"{key} must be a positive number, not {v!r}")
    opts = json.dumps(options, allow_nan=False)
    out, interrupted = _interruptible(lambda: _native.solve(text, is_path, base_dir, opts))
    result = Result(json.loads(out))
    if interrupted:
        raise Interrupted(result)
    return result


def check(problem: Problem) -> Dict[str, Any]:
    """Validates a problem without solving it, as ``ascent check`` does.

    Returns:
        name, states and controls (with units), static_parameters, definitions, tables,
        path_constraints, boundary_constraints, sense, running_cost, final_time, intervals,
        variables and constraints of the NLP, and warnings (non-smooth terms).

    Raises:
        ProblemError: bad input, with the field path.
    """
    text, is_path, base_dir = _problem_arg(problem)
    return json.loads(_native.check(text, is_path, base_dir))


def energy_state(analysis: Union[Dict[str, Any], str, "os.PathLike[str]"]) -> Dict[str, Any]:
    """The energy-state analysis (docs/energy-state.md), as ``ascent energy-state`` does.

    Args:
        analysis: an analysis file's content (``{"vehicle", "mission", "options"}``, e.g.
            problems/ssto-energy-state.json) as a dict, JSON text or path.

    Returns:
        The analysis result as the CLI writes it (envelope, paths for minimum fuel and
        minimum time, their fuel in lb and times in s).
    """
    text, is_path, base_dir = _problem_arg(analysis)
    out, _ = _interruptible(lambda: _native.energy_state(text, is_path, base_dir))
    return json.loads(out)


def vehicle(
    *,
    h: float,
    V: float,
    alpha: float,
    phi: float,
    gamma: float = 0.0,
    weight: Optional[float] = None,
    parameters: Union[None, Dict[str, Any], str, "os.PathLike[str]"] = None,
) -> Dict[str, Any]:
    """Every force, coefficient, fuel flow, Isp and state rate of the generic hypersonic
    vehicle at one condition, as ``ascent vehicle`` prints them.

    Args:
        h: altitude (ft). V: speed (ft/s). alpha: angle of attack (rad).
        phi: fuel equivalence ratio (dimensionless). gamma: flight-path angle (rad).
        weight: weight (lb); the parameters' gross weight if None.
        parameters: vehicle parameters (docs/vehicle-model.md) as a dict or a file path;
            the built-in vehicle (problems/vehicles/generic-hypersonic.json) if None.

    Returns:
        A dict whose keys carry their units (``thrust_lb``, ``isp_s``, ``mach``, ...).
    """
    if parameters is None:
        ptext, is_path = "", False
    elif isinstance(parameters, dict):
        ptext, is_path = json.dumps(parameters, allow_nan=False), False
    else:
        ptext, is_path = os.fspath(parameters), True
    return json.loads(
        _native.vehicle(float(h), float(V), float(alpha), float(phi), float(gamma), weight, ptext, is_path)
    )


def bundle(path: PathLike) -> Dict[str, Any]:
    """A problem file with everything it refers to inlined (vehicle parameters, guess
    results): a self-contained dict that solves to the same result bit for bit anywhere,
    with no file system (what a sweep sends to Ray workers)."""
    return json.loads(_native.bundle(os.fspath(path)))
