"""Committed notebooks carry no outputs, no widget state, and the python3 kernelspec.

The one exception: a cell marked ``# NBVAL_CHECK_OUTPUT`` keeps its reference printout
(plain stdout text, with an execution count), because nbval compares a cell's output only
when the notebook stores one.
"""

import json
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).parents[1] / "notebooks").rglob("*.ipynb"))
NOTEBOOKS = [p for p in NOTEBOOKS if ".ipynb_checkpoints" not in p.parts]
CHECK_MARK = "# NBVAL_CHECK_OUTPUT"


def test_there_are_lessons():
    assert NOTEBOOKS, "no notebooks found under notebooks/"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_is_clean(path):
    nb = json.loads(path.read_text())
    assert nb["metadata"]["kernelspec"]["name"] == "python3"
    assert "widgets" not in nb["metadata"], "strip widget state before committing"
    for i, cell in enumerate(nb["cells"]):
        if cell["cell_type"] != "code":
            continue
        if CHECK_MARK in "".join(cell["source"]):
            outputs = cell.get("outputs", [])
            assert outputs and cell.get("execution_count") is not None, (
                f"cell {i} is marked {CHECK_MARK} but stores no reference output, so nbval "
                "would not compare it")
            assert all(o["output_type"] == "stream" and o["name"] == "stdout"
                       for o in outputs), f"cell {i}: reference outputs must be plain printouts"
        else:
            assert not cell.get("outputs"), f"cell {i} has outputs"
            assert cell.get("execution_count") is None, f"cell {i} has an execution count"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_name_has_a_two_digit_prefix_and_no_spaces(path):
    assert path.name[:2].isdigit() and path.name[2] == "_" and " " not in path.name
