"""Shared fixtures of the Python package's tests (run by tests/run)."""

import json
import os
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def ascent_bin() -> str:
    """The `ascent` binary the Rust tests built (tests/run sets ASCENT_BIN)."""
    path = os.environ.get("ASCENT_BIN", str(ROOT / "target" / "release-test" / "ascent"))
    if not os.access(path, os.X_OK):
        pytest.fail(f"no ascent binary at {path}: run tests/run (it builds it) or set ASCENT_BIN")
    return path


def run_cli(ascent_bin, *args, cwd=ROOT):
    return subprocess.run([ascent_bin, *map(str, args)], cwd=cwd, capture_output=True, text=True)


def without_wall_clock(text: str) -> str:
    """A result file's text with its wall-clock seconds blanked (the only field that may
    differ between two runs of the same solve)."""
    return re.sub(r'"solve_seconds": [^,\n]+', '"solve_seconds": 0', text)


def result_value(path) -> dict:
    with open(path, encoding="utf-8") as f:
        v = json.load(f)
    v.pop("solve_seconds", None)
    return v
