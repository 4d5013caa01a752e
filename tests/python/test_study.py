"""The sweep study's own arithmetic (validation/sweeps/study.py): the +-25 % contour lines
and the report's grid ranges, against hand-computed values."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("study", ROOT / "validation/sweeps/study.py")
study = importlib.util.module_from_spec(spec)
spec.loader.exec_module(study)


def test_contour_of_a_linear_field_is_the_straight_line_where_it_crosses_the_level():
    # values[i][j] = 0.1 j: the level 0.25 lies at j = 2.5 in every row
    values = [[0.1 * j for j in range(5)] for _ in range(4)]
    segments = study.iso_segments(values, 0.25)
    assert len(segments) == 3  # one per pair of neighbouring rows
    for (a0, b0), (a1, b1) in segments:
        assert abs(b0 - 2.5) < 1e-12 and abs(b1 - 2.5) < 1e-12
        assert abs(a1 - a0) == 1


def test_cells_without_a_value_draw_no_contour():
    values = [[0.0, 1.0], [None, 1.0]]
    assert study.iso_segments(values, 0.5) == []


def test_relative_difference_and_speed_ranges():
    assert study.relative(75.0, 100.0) == -0.25
    assert study.relative(None, 100.0) is None
    v = study.FINAL_SPEED_FT_PER_S
    assert study.speeds_text([v[0], v[1], v[2], v[5]]) == "22,000-23,000, 24,500 ft/s"
    assert study.speeds_text([]) == "none"


def test_paper_differences_are_the_papers_numbers():
    d = study.paper_differences()
    assert abs(d["min_fuel"]["fuel_difference"] - (160000 - 200000) / 200000) < 1e-15
    assert abs(d["min_time"]["time_difference"] - (764 - 349) / 349) < 1e-15
