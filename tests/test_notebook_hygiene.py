"""Committed notebooks: no outputs, no widget state, the python3 kernel; no lesson timed."""

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").rglob("*.ipynb"))
NOTEBOOKS = [p for p in NOTEBOOKS if ".ipynb_checkpoints" not in p.parts]


def test_there_are_lessons():
    assert NOTEBOOKS, "no notebooks found under notebooks/"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_is_clean(path):
    nb = json.loads(path.read_text())
    assert nb["metadata"]["kernelspec"]["name"] == "python3"
    assert "widgets" not in nb["metadata"], "strip widget state before committing"
    for i, cell in enumerate(nb["cells"]):
        if cell["cell_type"] == "code":
            assert not cell.get("outputs"), f"cell {i} has outputs"
            assert cell.get("execution_count") is None, f"cell {i} has an execution count"


@pytest.mark.parametrize("path", [p for p in NOTEBOOKS if p.parent.name != "dashboards"],
                         ids=lambda p: p.name)
def test_notebook_name_has_a_two_digit_prefix_and_no_spaces(path):
    # the Voila dashboards (notebooks/dashboards/) are not lessons and have no place in the order
    assert path.name[:2].isdigit() and path.name[2] == "_" and " " not in path.name


WALL_CLOCK = re.compile(r"\b(perf_counter|monotonic|process_time|timeit|time\.time)\b"
                        r"|^\s*(import time|from time import)", re.M)


def test_the_wall_clock_regex_finds_timing():
    for timed in ("start = time.perf_counter()", "import time", "from timeit import timeit",
                  "t0 = time.time()", "%timeit f()"):
        assert WALL_CLOCK.search(timed), timed
    assert not WALL_CLOCK.search("res.solve_time  # Clarabel's own report")


@pytest.mark.parametrize("path", sorted(ROOT.glob("lessons/**/*.py")), ids=lambda p: p.name)
def test_no_lesson_times_itself(path):
    """A slow laptop, Binder or Pyodide must pass "Run All": speed is for benchmarks/."""
    found = [m.group(0) for m in WALL_CLOCK.finditer(path.read_text(encoding="utf-8"))]
    assert not found, f"{path.name} reads the wall clock: {found}"
