"""ascent.sweep: the closed-form optima over a grid, serial = threads = Ray = CLI bit for
bit, failing cases kept as data, shards union to the whole, bad sweeps refused."""

import csv
import io
import json
import math

import pytest

import ascent
from conftest import result_value, run_cli

GRID = {"/final/x": [0.5, 1.0, 2.0], "/model/constants/g/value": [32.174, 5.32]}


def _exact_tf(case) -> float:
    """tf = sqrt(pi x_f / g) (brachistochrone with free final y; Bryson & Ho 2.7)."""
    return math.sqrt(math.pi * case.overrides["/final/x"] / case.overrides["/model/constants/g/value"])


def _results(sweep):
    """Case name -> result dict without its wall-clock seconds."""
    out = {}
    for c in sweep:
        d = c.result.to_dict() if c.result else None
        if d:
            d.pop("solve_seconds")
        out[c.name] = (c.status, d)
    return out


@pytest.fixture(scope="module")
def base(root):
    return root / "problems/benchmarks/brachistochrone.json"


@pytest.fixture(scope="module")
def serial(base):
    return ascent.sweep(base, grid=GRID, jobs=1, progress=False)


def test_a_grid_sweep_reaches_the_closed_form_optima(serial):
    assert len(serial) == 6 and serial.converged == 6
    for c in serial:
        assert abs(c.objective / _exact_tf(c) - 1) < 1e-3, c
    # the grid's order: pointers sorted, the last varying fastest
    assert [c.overrides["/model/constants/g/value"] for c in serial] == [32.174, 5.32] * 3
    assert sum(c.warm_start is not None for c in serial) == 5


def test_warm_starts_take_fewer_iterations_than_the_base_guess(base, serial):
    cold = ascent.sweep(base, grid=GRID, warm_start="none", progress=False)
    assert all(c.warm_start is None for c in cold)
    assert serial.total_iterations < cold.total_iterations
    for w, c in zip(serial, cold):
        assert abs(w.objective - c.objective) < 1e-6


def test_threads_and_the_cli_give_the_serial_results_bit_for_bit(root, ascent_bin, base, serial, tmp_path):
    threads = ascent.sweep(base, grid=GRID, jobs=2, out_dir=tmp_path / "py", progress=False)
    assert _results(threads) == _results(serial)
    cli_out = tmp_path / "cli"
    p = run_cli(ascent_bin, "sweep", "problems/sweeps/brachistochrone.sweep.json", "--out", cli_out, "--jobs", 2)
    assert p.returncode == 0, p.stderr
    for c in serial:
        py_file = result_value(tmp_path / "py" / f"{c.name}.result.json")
        assert py_file == result_value(cli_out / f"{c.name}.result.json")
    rows = list(csv.DictReader(io.StringIO((tmp_path / "py" / "summary.csv").read_text())))
    cli_rows = list(csv.DictReader(io.StringIO((cli_out / "summary.csv").read_text())))
    for a, b in zip(rows, cli_rows):
        a.pop("wall_seconds"), b.pop("wall_seconds")
        assert a == b
    from_file = ascent.sweep_file(root / "problems/sweeps/brachistochrone.sweep.json", progress=False)
    assert _results(from_file) == _results(serial)


def test_a_local_ray_cluster_gives_the_serial_results_bit_for_bit(base, serial, tmp_path):
    import ray

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    try:
        r = ascent.sweep(base, grid=GRID, engine="ray", out_dir=tmp_path / "ray", progress=False)
        assert _results(r) == _results(serial)
        written = sorted(p.name for p in (tmp_path / "ray").iterdir())
        assert written == sorted([f"{c.name}.result.json" for c in serial] + ["summary.csv"])
        local = ascent.sweep(base, grid=GRID, out_dir=tmp_path / "local", progress=False)
        strip = lambda t: [row[:-2] for row in csv.reader(io.StringIO(t))]  # noqa: E731
        assert strip((tmp_path / "ray" / "summary.csv").read_text()) == strip(local.summary_csv)
        shard = ascent.sweep(base, grid=GRID, engine="ray", shard=(2, 3), progress=False)
        assert _results(shard) == {k: v for k, v in _results(serial).items() if k in {c.name for c in shard}}
    finally:
        ray.shutdown()


def test_a_failing_case_comes_back_as_data(base, tmp_path):
    cases = [{}, {"/solver/max_iterations": 2}, {"/transcription/intervals": 0}, {"/final/x": 1.5}]
    r = ascent.sweep(base, cases, warm_start="none", out_dir=tmp_path, progress=False)
    assert [c.status for c in r] == ["Converged", "MaxIterations", "BadInput", "Converged"]
    assert r[1].converged is False and r[1].result is not None and r[1].result.iterations == 2
    assert r[2].result is None and "transcription.intervals" in r[2].message
    assert (tmp_path / "case-0001.result.json").exists() and not (tmp_path / "case-0002.result.json").exists()
    rows = list(csv.DictReader(io.StringIO((tmp_path / "summary.csv").read_text())))
    assert [row["status"] for row in rows] == ["Converged", "MaxIterations", "BadInput", "Converged"]
    # a warm-started case that fails is retried from the base guess and says so
    warm = ascent.sweep(base, [{}, {"/solver/max_iterations": 3, "/final/x": 1.01}], progress=False)
    assert warm[1].warm_start == "case-0000"


def test_the_shards_union_to_the_whole_sweep(base, serial):
    union = {}
    for k in (1, 2, 3):
        part = ascent.sweep(base, grid=GRID, shard=(k, 3), progress=False)
        for name, v in _results(part).items():
            assert name not in union
            union[name] = v
    assert union == _results(serial)


def test_a_bad_sweep_raises_with_the_case_and_pointer(base):
    with pytest.raises(ascent.ProblemError) as e:
        ascent.sweep(base, [{"/final/x": 2.0}, {"/model/nothing/here": 1}], progress=False)
    assert e.value.path == "cases[1]./model/nothing/here"
    with pytest.raises(ascent.ProblemError, match="has no cases"):
        ascent.sweep(base, progress=False)
    with pytest.raises(ValueError, match="engine"):
        ascent.sweep(base, [{}], engine="dask", progress=False)
    with pytest.raises(ValueError, match="shard"):
        ascent.sweep(base, [{}], shard=(4, 3), progress=False)


def test_a_bundle_is_self_contained_and_solves_the_same(root, tmp_path):
    b = ascent.bundle(root / "problems/ssto-min-fuel.json")
    assert "parameters" in b["model"] and "file" not in b.get("guess", {})
    text = json.dumps(b)
    assert "generic-hypersonic.json" not in text
    # checked from another directory: nothing relative is left to resolve
    import os

    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        c = ascent.check(b)
    finally:
        os.chdir(cwd)
    assert c["name"] == "ssto-min-fuel" and c["variables"] == ascent.check(root / "problems/ssto-min-fuel.json")["variables"]
