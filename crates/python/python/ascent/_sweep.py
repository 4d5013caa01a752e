"""Parameter sweeps: local threads or one Ray task per case (docs/sweeps.md)."""

from __future__ import annotations

import json
import os
import sys
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

from . import _native
from ._api import Interrupted, Problem, _interruptible
from ._result import PathLike, Result

_ENGINES = ("local", "ray")


class Case:
    """One case of a sweep and how its solve went.

    Attributes:
        index: position in the sweep (the ``cases``, then the grid's product).
        name: ``case-0007``; its result file is ``<name>.result.json`` in the output folder.
        overrides: JSON Pointer -> value set in the base problem.
        status: the SQP status (Converged, MaxIterations, ...), BadInput when the case's
            problem is invalid (``message`` says why), NotRun when the sweep was
            interrupted before it started.
        converged: True only for status Converged.
        iterations: SQP iterations of the kept solve.
        total_iterations: with a retry, those of the warm-started attempt too.
        objective: the objective as the problem states it; None without a result.
        final_time: final time (model time unit); None without a result.
        warm_start: the name of the case whose solution it started from; None from the
            base problem's guess.
        retried: the warm-started attempt did not converge and the case was solved again
            from the base guess (``first_status`` is the first attempt's status).
        message: the solver's or the input error's message.
        wall_seconds: wall-clock time of the case (s), with a retry both attempts.
        result: the ``Result`` (None for BadInput and NotRun).
    """

    def __init__(self, outcome: Dict[str, Any], overrides: Dict[str, Any]):
        self.index: int = outcome["case"]
        self.name: str = outcome["name"]
        self.overrides = overrides
        self.status: str = outcome["status"]
        self.converged: bool = outcome["converged"]
        self.iterations: int = outcome["iterations"]
        self.total_iterations: int = outcome["total_iterations"]
        self.objective: Optional[float] = outcome["objective"]
        self.final_time: Optional[float] = outcome["final_time"]
        self.warm_start: Optional[str] = outcome["warm_start"]
        self.retried: bool = outcome["retried"]
        self.first_status: Optional[str] = outcome["first_status"]
        self.message: str = outcome["message"]
        self.wall_seconds: float = outcome["wall_seconds"]
        text = outcome.get("result")
        self.result: Optional[Result] = Result(json.loads(text)) if text else None

    def __repr__(self) -> str:
        obj = "None" if self.objective is None else f"{self.objective:.10g}"
        return f"Case({self.name}, {self.overrides}, status={self.status!r}, objective={obj})"


class SweepResult(Sequence[Case]):
    """The cases of a sweep (of one shard), in sweep order.

    Attributes:
        name: the sweep's name.
        cases: the ``Case`` list (also by indexing and iteration).
        summary_csv: the text of ``summary.csv``.
        out_dir: the folder the result files and summary.csv were written to, or None.
    """

    def __init__(self, name: str, cases: List[Case], summary_csv: str, out_dir: Optional[str]):
        self.name = name
        self.cases = cases
        self.summary_csv = summary_csv
        self.out_dir = out_dir

    def __len__(self) -> int:
        return len(self.cases)

    def __getitem__(self, i):  # type: ignore[override]
        return self.cases[i]

    def __iter__(self) -> Iterator[Case]:
        return iter(self.cases)

    @property
    def converged(self) -> int:
        """How many cases converged."""
        return sum(c.converged for c in self.cases)

    @property
    def total_iterations(self) -> int:
        """SQP iterations of all cases, retries included."""
        return sum(c.total_iterations for c in self.cases)

    def __repr__(self) -> str:
        return f"SweepResult({self.name!r}, {len(self.cases)} cases, {self.converged} converged)"


def _plan_from_args(
    base: Problem,
    cases: Optional[Sequence[Mapping[str, Any]]],
    grid: Optional[Mapping[str, Sequence[Any]]],
    warm_start: str,
    name: Optional[str],
) -> Dict[str, Any]:
    if isinstance(base, dict):
        base_value: Any = base
        base_dir = os.getcwd()
    elif isinstance(base, str) and base.lstrip().startswith("{"):
        base_value = json.loads(base)
        base_dir = os.getcwd()
    elif isinstance(base, (str, os.PathLike)):
        path = os.path.abspath(os.fspath(base))
        base_value, base_dir = os.path.basename(path), os.path.dirname(path)
    else:
        raise TypeError(f"base must be a problem dict, JSON text or path, not {type(base).__name__}")
    sweep: Dict[str, Any] = {"base": base_value, "warm_start": warm_start}
    if name:
        sweep["name"] = name
    if cases:
        sweep["cases"] = [dict(c) for c in cases]
    if grid:
        sweep["grid"] = {k: list(v) for k, v in grid.items()}
    return json.loads(_native.sweep_plan(json.dumps(sweep, allow_nan=False), base_dir))


def sweep(
    base: Problem,
    cases: Optional[Sequence[Mapping[str, Any]]] = None,
    *,
    grid: Optional[Mapping[str, Sequence[Any]]] = None,
    engine: str = "local",
    out_dir: Optional[PathLike] = None,
    warm_start: str = "nearest",
    jobs: Optional[int] = None,
    shard: Optional[Tuple[int, int]] = None,
    name: Optional[str] = None,
    progress: bool = True,
) -> SweepResult:
    """Solves a base problem under many overrides (docs/sweeps.md).

    Args:
        base: the base problem: a dict, JSON text or a problem file's path. It is bundled
            (vehicle parameters and guess files inlined) so each case is self-contained.
        cases: a list of ``{"/json/pointer": value, ...}``, e.g.
            ``[{"/final/V/value": 24000.0}, {"/model/parameters/cowl_lip_height_ft": 3.5}]``.
        grid: ``{"/json/pointer": [values], ...}``: the Cartesian product (pointers in
            sorted order, the last varying fastest), after ``cases``.
        engine: ``"local"`` (threads in this process) or ``"ray"`` (one Ray task per case,
            ``num_cpus=1``; call ``ray.init()`` or ``ray.init(address=...)`` first, or it
            starts a local cluster).
        out_dir: folder for ``<case>.result.json`` (written as each case finishes) and
            ``summary.csv``; nothing is written if None.
        warm_start: ``"nearest"``: each case starts from the solution of its nearest solved
            neighbour (by the overrides' relative distance); ``"none"``: every case from the
            base problem's guess. A warm-started case that does not converge is retried from
            the base guess.
        jobs: local threads (default: the machine's cores); ignored by ``"ray"``.
        shard: ``(k, m)``: only the k-th of m contiguous parts of the warm-start order
            (1-based), as ``ascent sweep --shard k/m``; the union of the shards is the
            whole sweep, bit for bit.
        name: the sweep's name (default: the base problem's).
        progress: a line per finished case on stderr.

    Returns:
        A ``SweepResult``; failed cases are in it with their status, never dropped.

    Raises:
        ProblemError: a bad sweep (``.path`` names the case and pointer).
        Interrupted: Ctrl-C; ``.result`` holds the cases done, the rest NotRun.
    """
    plan = _plan_from_args(base, cases, grid, warm_start, name)
    return _run(plan, engine, out_dir, jobs, shard, progress)


def sweep_file(
    path: PathLike,
    *,
    engine: str = "local",
    out_dir: Optional[PathLike] = None,
    jobs: Optional[int] = None,
    shard: Optional[Tuple[int, int]] = None,
    progress: bool = True,
) -> SweepResult:
    """Runs a sweep file (the file ``ascent sweep`` reads; docs/sweeps.md) on either engine."""
    plan = json.loads(_native.sweep_plan_file(os.fspath(path)))
    return _run(plan, engine, out_dir, jobs, shard, progress)


def _run(
    plan: Dict[str, Any],
    engine: str,
    out_dir: Optional[PathLike],
    jobs: Optional[int],
    shard: Optional[Tuple[int, int]],
    progress: bool,
) -> SweepResult:
    if engine not in _ENGINES:
        raise ValueError(f"engine must be one of {_ENGINES}, not {engine!r}")
    if shard is not None:
        k, m = shard
        if not (isinstance(k, int) and isinstance(m, int) and m >= 1 and 1 <= k <= m):
            raise ValueError(f"shard must be (k, m) with 1 <= k <= m, not {shard!r}")
    if jobs is not None and (not isinstance(jobs, int) or jobs < 1):
        raise ValueError(f"jobs must be a positive integer, not {jobs!r}")
    out = os.fspath(out_dir) if out_dir is not None else None
    plan_text = json.dumps(plan)
    if engine == "local":
        n = jobs or os.cpu_count() or 1
        text, interrupted = _interruptible(
            lambda: _native.run_sweep_local(plan_text, n, out, shard, progress)
        )
        outcomes = json.loads(text)
    else:
        from ._ray_engine import run_ray

        outcomes, interrupted = run_ray(plan, plan_text, out, shard, progress)
    summary = _native.sweep_summary(plan_text, json.dumps(outcomes))
    if out is not None and engine == "ray":
        _native.write_file(os.path.join(out, "summary.csv"), summary)
    by_index = {c["index"]: c for c in plan["cases"]}
    result = SweepResult(
        plan["name"],
        [Case(o, by_index[o["case"]]["overrides"]) for o in outcomes],
        summary,
        out,
    )
    if progress:
        print(
            f"sweep {plan['name']}: {result.converged} of {len(result)} cases converged, "
            f"{result.total_iterations} SQP iterations"
            + (f"; results and summary.csv in {out}" if out else ""),
            file=sys.stderr,
        )
    if interrupted:
        raise Interrupted(result)
    return result
