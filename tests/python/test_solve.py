"""ascent.solve / check / vehicle / load_result against the CLI and known optima."""

import json
import math
import re

import numpy as np
import pytest

import ascent
from conftest import result_value, run_cli, without_wall_clock

# The brachistochrone's closed-form optimum, tf = sqrt(pi / g) s for x_f = 1 ft
# (validation/reference/benchmark-optima.md).
BRACHISTOCHRONE_TF = 0.312480130708665
# Goddard rocket, maximal final height 1.01283 (COPS 3.0, Dolan, More & Munson 2004).
GODDARD_HEIGHT = 1.01283


@pytest.mark.parametrize(
    "problem, args",
    [
        ("problems/benchmarks/goddard.json", {}),
        ("problems/benchmarks/brachistochrone.json", {"intervals": 30, "max_iterations": 50}),
        ("problems/examples/static-parameter.json", {}),
        ("problems/benchmarks/goddard-three-phase.json", {}),
        # phases on two models: the built-in vehicle, then user-model coast and burn
        ("problems/examples/ssto-scramjet-rocket.json", {}),
    ],
)
def test_a_python_solve_writes_the_cli_result_bit_for_bit(root, ascent_bin, tmp_path, problem, args):
    flags = []
    if "intervals" in args:
        flags += ["--intervals", args["intervals"]]
    if "max_iterations" in args:
        flags += ["--max-iterations", args["max_iterations"]]
    cli = tmp_path / "cli.json"
    p = run_cli(ascent_bin, "solve", problem, "-o", cli, *flags)
    assert p.returncode == 0, p.stderr
    r = ascent.solve(root / problem, **args)
    py = tmp_path / "py.json"
    r.save(py)
    assert without_wall_clock(py.read_text()) == without_wall_clock(cli.read_text())
    assert without_wall_clock(r.to_json()) == without_wall_clock(cli.read_text())


def test_the_result_holds_numpy_arrays_by_name_with_units(root):
    r = ascent.solve(str(root / "problems/benchmarks/brachistochrone.json"))
    assert r.converged and r.status == "Converged"
    assert abs(r.objective / BRACHISTOCHRONE_TF - 1) < 1e-3
    assert r.final_time == r.objective
    assert r.times.shape == (51,) and r.states["x"].shape == (51,)
    assert set(r.states) == {"x", "y", "v"} and set(r.controls) == {"theta"}
    assert r.units == {"x": "ft", "y": "ft", "v": "ft/s", "theta": "rad"}
    assert r.times[0] == 0 and r.times[-1] == r.final_time
    assert r.time_unit == "s"  # the file's time_unit
    # boundary values: start at rest at the origin, end at x = 1 ft
    assert r.states["x"][0] == 0 and abs(r.states["x"][-1] - 1) < 1e-8
    # energy: v^2 = 2 g y along the whole dense trajectory (the dynamics' first integral)
    d = r.dense
    assert d.times.size > r.times.size
    assert np.max(np.abs(d.states["v"] ** 2 - 2 * 32.174 * d.states["y"])) < 1e-6
    assert r.to_dict()["nodes"]["times"] == list(r.times)


def test_a_dict_or_json_text_solves_like_the_file(root):
    path = root / "problems/benchmarks/goddard.json"
    data = json.loads(path.read_text())
    from_file = ascent.solve(path)
    from_dict = ascent.solve(data)
    from_text = ascent.solve(json.dumps(data))
    assert abs(from_file.objective / GODDARD_HEIGHT - 1) < 1e-4
    for r in (from_dict, from_text):
        a, b = r.to_dict(), from_file.to_dict()
        a.pop("solve_seconds"), b.pop("solve_seconds")
        assert a == b


def test_a_solve_that_does_not_converge_returns_its_result(root, ascent_bin, tmp_path):
    r = ascent.solve(root / "problems/benchmarks/goddard.json", max_iterations=2)
    assert r.converged is False and r.status == "MaxIterations" and r.iterations == 2
    cli = tmp_path / "cli.json"
    p = run_cli(ascent_bin, "solve", "problems/benchmarks/goddard.json", "-o", cli, "--max-iterations", 2)
    assert p.returncode != 0
    assert result_value(cli)["status"] == "MaxIterations"
    py = r.to_dict()
    py.pop("solve_seconds")
    assert py == result_value(cli)


def test_a_warm_start_from_a_result_matches_the_cli_guess(root, ascent_bin, tmp_path):
    problem = root / "problems/benchmarks/brachistochrone.json"
    coarse = ascent.solve(problem, intervals=20)
    coarse.save(tmp_path / "coarse.json")
    fine = ascent.solve(problem, intervals=80, guess=coarse)
    fine_from_file = ascent.solve(problem, intervals=80, guess=tmp_path / "coarse.json")
    cli = tmp_path / "fine.json"
    p = run_cli(ascent_bin, "solve", problem, "-o", cli, "--intervals", 80, "--guess", tmp_path / "coarse.json")
    assert p.returncode == 0, p.stderr
    expected = result_value(cli)
    got = fine_from_file.to_dict()
    got.pop("solve_seconds")
    assert got == expected
    assert fine.converged and fine.iterations < ascent.solve(problem, intervals=80).iterations
    # refining the grid moves the optimum toward the closed form
    assert abs(fine.objective - BRACHISTOCHRONE_TF) < abs(coarse.objective - BRACHISTOCHRONE_TF)


def _cli_error(ascent_bin, tmp_path, problem: dict) -> str:
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(problem))
    p = run_cli(ascent_bin, "check", path)
    assert p.returncode == 2
    return p.stderr


def _without_location(text: str) -> str:
    """A file's parse errors also name the line and column, which a dict does not have."""
    return re.sub(r" at line \d+ column \d+", "", text)


@pytest.mark.parametrize(
    "edit, field",
    [
        (lambda p: p["model"]["dynamics"].update(v="g * cos(thetta)"), "model.dynamics.v"),
        (lambda p: p["final"].update(z=1), "final.z"),
        (lambda p: p["transcription"].update(intervals=0), "transcription.intervals"),
        (lambda p: p["model"]["states"][0].pop("name"), "model.states[0]"),
    ],
)
def test_bad_input_raises_problem_error_with_the_field_and_the_cli_message(root, ascent_bin, tmp_path, edit, field):
    problem = json.loads((root / "problems/benchmarks/brachistochrone.json").read_text())
    edit(problem)
    with pytest.raises(ascent.ProblemError) as e:
        ascent.check(problem)
    assert e.value.path.startswith(field), (e.value.path, str(e.value))
    assert e.value.message and e.value.message in _without_location(_cli_error(ascent_bin, tmp_path, problem))
    with pytest.raises(ascent.ProblemError) as e2:
        ascent.solve(problem)
    assert str(e2.value) == str(e.value)
    path = tmp_path / "bad.json"
    with pytest.raises(ascent.ProblemError) as e3:
        ascent.solve(path)
    assert e3.value.file == str(path) and str(e3.value) in _cli_error(ascent_bin, tmp_path, problem)


def test_bad_arguments_and_files_raise_clear_errors(root, tmp_path):
    with pytest.raises(ascent.ProblemError, match="cannot read the problem file"):
        ascent.solve(tmp_path / "missing.json")
    with pytest.raises(ValueError, match="intervals must be a positive integer"):
        ascent.solve(root / "problems/benchmarks/goddard.json", intervals=0)
    with pytest.raises(TypeError, match="problem must be"):
        ascent.solve(42)
    (tmp_path / "not-a-result.json").write_text('{"status": 1}')
    with pytest.raises(ascent.ProblemError, match="not a result file"):
        ascent.load_result(tmp_path / "not-a-result.json")
    with pytest.raises(ascent.ProblemError, match="guess"):
        ascent.solve(root / "problems/benchmarks/goddard.json", guess=tmp_path / "not-a-result.json")


def test_load_result_reads_what_the_cli_writes(root, ascent_bin, tmp_path):
    cli = tmp_path / "r.json"
    assert run_cli(ascent_bin, "solve", "problems/benchmarks/brachistochrone.json", "-o", cli).returncode == 0
    r = ascent.load_result(cli)
    assert r.path == str(cli) and r.status == "Converged"
    assert list(r.times) == json.loads(cli.read_text())["nodes"]["times"]
    r.save(tmp_path / "again.json")
    assert (tmp_path / "again.json").read_text() == cli.read_text()


def test_check_reports_the_nlp_size_the_cli_reports(root, ascent_bin):
    c = ascent.check(root / "problems/benchmarks/brachistochrone.json")
    assert [s["name"] for s in c["states"]] == ["x", "y", "v"]
    assert c["intervals"] == 50 and c["sense"] == "minimize"
    out = run_cli(ascent_bin, "check", "problems/benchmarks/brachistochrone.json").stdout
    assert f"{c['variables']} variables" in out and f"{c['constraints']} constraints" in out


def test_vehicle_matches_the_cli_and_its_own_balance(ascent_bin):
    v = ascent.vehicle(h=60000, V=10000, alpha=0.02, phi=1)
    p = run_cli(ascent_bin, "vehicle", "--h", 60000, "--v", 10000, "--alpha", 0.02, "--phi", 1)
    assert p.returncode == 0, p.stderr
    assert v == json.loads(p.stdout)
    # the fuel flow and Isp are consistent: Isp = installed thrust / fuel flow (s)
    assert math.isclose(v["isp_s"], v["thrust_installed_lb"] / v["fuel_flow_lb_per_s"], rel_tol=1e-12)
    with pytest.raises(ascent.ProblemError):
        ascent.vehicle(h=60000, V=10000, alpha=0.02, phi=1, parameters={"no_such_parameter": 1})


def test_an_evaluation_error_names_its_expression_and_loads_back(tmp_path):
    # sqrt(x - 2) at the guess x = 1: the solve stops at the starting point, says which
    # expression at which point, and its result (null where nothing was evaluated) loads back
    problem = {
        "model": {
            "states": [{"name": "x", "unit": "1"}],
            "controls": [{"name": "u", "unit": "1"}],
            "definitions": [{"name": "r", "expr": "sqrt(x - 2)"}],
            "dynamics": {"x": "u + r"},
        },
        "initial": {"x": 1},
        "final": {"x": 2},
        "final_time": 1,
        "objective": {"minimize": "integral(u^2)"},
        "transcription": {"intervals": 5},
    }
    r = ascent.solve(problem)
    assert r.converged is False and r.status == "EvaluationError"
    assert "model.dynamics.x = NaN" in r.message
    assert "model.definitions[0] 'r' = NaN" in r.message
    assert "t = 0, x = 1" in r.message
    assert r.to_dict()["violations"]["max_continuity_defect"] is None
    r.save(tmp_path / "failed.json")
    back = ascent.load_result(tmp_path / "failed.json")
    assert back.status == "EvaluationError" and back.message == r.message


def test_a_multi_phase_result_has_its_phases_with_their_own_samples(root):
    # Goddard with its switching structure fixed by phases: full thrust T = 3.5, a singular
    # arc, a coast with T = 0 (problems/benchmarks/goddard-three-phase.json)
    r = ascent.solve(root / "problems/benchmarks/goddard-three-phase.json")
    assert r.converged
    assert abs(r.objective - GODDARD_HEIGHT) / GODDARD_HEIGHT < 1e-5
    assert [p.name for p in r.phases] == ["full thrust", "singular arc", "coast"]
    thrust, singular, coast = r.phases
    assert thrust.start_time == 0.0 and coast.end_time == r.final_time
    for a, b in zip(r.phases, r.phases[1:]):
        # consecutive phases meet at one time, each with its own boundary node
        assert a.end_time == b.start_time
        assert a.nodes.times[-1] == b.nodes.times[0]
        assert a.dense.times[-1] == pytest.approx(b.dense.times[0], rel=1e-14)
    assert [len(p.nodes.times) for p in r.phases] == [11, 31, 11]
    # each phase's uniform grid, as fractions of its duration
    assert [p.grid for p in r.phases] == [
        pytest.approx([0.1] * 10, rel=1e-12),
        pytest.approx([1 / 30] * 30, rel=1e-12),
        pytest.approx([0.1] * 10, rel=1e-12),
    ]
    assert sum(len(p.nodes.times) for p in r.phases) == len(r.times)
    assert sum(len(p.dense.times) for p in r.phases) == len(r.dense.times)
    # the phases' control bounds: the nodes with a control of their own (all but the last)
    assert np.all(thrust.nodes.controls["T"][:-1] == 3.5)
    assert np.all(coast.nodes.controls["T"][:-1] == 0.0)
    # on the singular arc the thrust is strictly between its bounds (ascent's optimum keeps
    # the arc's first interval at full thrust: the same switch time as one interval later,
    # a second local optimum of the same value, validation/reference/benchmark-optima.md)
    t = singular.nodes.controls["T"]
    assert t[0] == 3.5 and np.all((t[1:] > 0) & (t[1:] < 3.5))
    # the mass burns only while the engine runs (the dense re-integration's samples to
    # rounding; the nodes exactly)
    assert np.all(np.abs(np.diff(coast.dense.states["m"])) < 1e-15)
    assert np.all(np.diff(coast.nodes.states["m"]) == 0.0)
    assert np.all(np.diff(thrust.nodes.states["m"]) < 0.0)
    # every phase has every state and control of the model
    assert all(p.states == ["h", "v", "m"] and p.controls == ["T"] for p in r.phases)


def test_a_phase_names_the_states_and_controls_it_has(root):
    # problems/examples/ssto-scramjet-rocket.json: the coast has no controls, the burn only
    # alpha, and dv is a state of the burn only (one iteration is enough to see the phases)
    r = ascent.solve(root / "problems/examples/ssto-scramjet-rocket.json", max_iterations=1)
    assert [(p.name, p.states, p.controls) for p in r.phases] == [
        ("scramjet", ["h", "V", "gamma", "W"], ["alpha", "phi"]),
        ("coast", ["h", "V", "gamma", "W"], []),
        ("burn", ["h", "V", "gamma", "W", "dv"], ["alpha"]),
    ]
    scramjet, coast, burn = r.phases
    # a control a phase does not have is fixed at 0 (its nodes with a control: all but the last)
    assert np.all(coast.nodes.controls["alpha"][:-1] == 0.0)
    assert np.all(burn.nodes.controls["phi"][:-1] == 0.0)


def test_check_lists_the_phases(root):
    c = ascent.check(root / "problems/benchmarks/delta-iii-launch.json")
    assert [p["intervals"] for p in c["phases"]] == [15, 15, 20, 50]
    assert c["intervals"] == 100
    assert c["phases"][0]["duration"] == {"fixed": 75.2}
    assert c["phases"][3]["duration"]["upper"] == 700.0
    # each phase's states and controls (Delta III's phases have them all)
    assert all(len(p["states"]) == 7 and len(p["controls"]) == 3 for p in c["phases"])
    assert ascent.check(root / "problems/benchmarks/goddard.json")["phases"] == []
