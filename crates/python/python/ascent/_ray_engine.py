"""The Ray engine: one task per case (``num_cpus=1``), a case's warm start passed as the
object its parent's task returns, results written as they finish (docs/sweeps.md)."""

from __future__ import annotations

import json
import sys
from typing import Any, Dict, List, Optional, Tuple

from . import _native

_task = None


def _solve_case(case_text: str, base_dir: str, start_text: Optional[str]) -> Tuple[str, str]:
    """The task: one case from its parent's start (JSON text, ``null`` for none)."""
    from ascent import _native as native  # imported in the worker process

    return native.run_case(case_text, base_dir, start_text)


def _remote():
    global _task
    if _task is None:
        import ray

        # one solver thread per task: the case's solve is serial (transcription.parallel is
        # off in sweeps), so one CPU per task is what it uses
        _task = ray.remote(num_cpus=1, num_returns=2, max_retries=0)(_solve_case)
    return _task


def _missing(case: Dict[str, Any], status: str, message: str) -> Dict[str, Any]:
    return {
        "case": case["index"],
        "name": case["name"],
        "status": status,
        "converged": False,
        "iterations": 0,
        "total_iterations": 0,
        "objective": None,
        "final_time": None,
        "warm_start": None,
        "retried": False,
        "first_status": None,
        "message": message,
        "wall_seconds": 0.0,
        "result": None,
    }


def run_ray(
    plan: Dict[str, Any],
    plan_text: str,
    out: Optional[str],
    shard: Optional[Tuple[int, int]],
    progress: bool,
) -> Tuple[List[Dict[str, Any]], bool]:
    """Runs the plan's cases (of one shard) as Ray tasks; returns (outcomes of the shard's
    cases in sweep order, whether it was interrupted)."""
    import ray

    if not ray.is_initialized():
        ray.init()
    members, solves = json.loads(_native.shard_cases(plan_text, shard))
    is_member = set(members)
    if out is not None:
        import os

        os.makedirs(out, exist_ok=True)
    task = _remote()
    cases = plan["cases"]
    base_dir = plan["base_dir"]
    starts: Dict[int, Any] = {}
    pending: Dict[Any, int] = {}
    for i in solves:  # the warm-start tree's order: a parent's task is submitted first
        parent = cases[i]["parent"]
        start = starts.get(parent) if parent is not None else None
        outcome_ref, start_ref = task.remote(json.dumps(cases[i]), base_dir, start)
        starts[i] = start_ref
        pending[outcome_ref] = i
    outcomes: Dict[int, Dict[str, Any]] = {}
    interrupted = False
    total = len(solves)
    try:
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                i = pending.pop(ref)
                try:
                    text = ray.get(ref)
                    outcome = json.loads(text)
                except Exception as e:  # a worker that died: the case is reported, not dropped
                    outcome = _missing(cases[i], "WorkerError", f"the Ray task failed: {e}")
                    text = None
                outcomes[i] = outcome
                if out is not None and i in is_member and text is not None:
                    _native.write_case_result(out, text)
                if progress:
                    _progress(len(outcomes), total, outcome, i in is_member)
    except KeyboardInterrupt:
        interrupted = True
        print("ascent: interrupt: cancelling the cases not finished (finished ones are kept)", file=sys.stderr)
        for ref in pending:
            ray.cancel(ref, force=True)
    result = []
    for i in members:
        if i in outcomes:
            result.append(outcomes[i])
        else:
            result.append(_missing(cases[i], "NotRun", "the sweep was interrupted before this case finished"))
    return result, interrupted


def _progress(done: int, total: int, o: Dict[str, Any], member: bool) -> None:
    obj = "-" if o["objective"] is None else f"{o['objective']:.10f}"
    print(
        f"[{done}/{total}] {o['name']}{'' if member else ' (warm start for this shard)'}: "
        f"{o['status']}, {o['iterations']} iterations, objective {obj}, {o['wall_seconds']:.2f} s"
        + (f", from {o['warm_start']}" if o["warm_start"] else "")
        + (", retried from the base guess" if o["retried"] else ""),
        file=sys.stderr,
    )
