"""The committed notebooks are exactly what tools/build_notebooks.py makes of their sources."""

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
_spec = importlib.util.spec_from_file_location("build_notebooks",
                                               ROOT / "tools" / "build_notebooks.py")
build = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(build)
TARGETS = build.targets()


@pytest.mark.parametrize("source", list(TARGETS), ids=lambda p: str(p.relative_to(build.SRC)))
def test_notebook_matches_its_source(source):
    target = TARGETS[source]
    assert target.exists(), f"{target} is missing: run python3 tools/build_notebooks.py"
    assert target.read_text() == build.notebook(source), (
        f"{target.name} differs from {source.name}: edit the source, then run "
        "python3 tools/build_notebooks.py")


def test_every_notebook_has_a_source():
    notebooks = {p for p in (ROOT / "notebooks").rglob("*.ipynb")
                 if ".ipynb_checkpoints" not in p.parts}
    assert notebooks == set(TARGETS.values())


def test_every_lesson_has_its_solutions():
    lessons = {p.name for p in (ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb")}
    solutions = {p.name for p in (ROOT / "notebooks" / "solutions").glob("*.ipynb")}
    assert solutions <= lessons
    # every lesson has its worked solutions
    assert lessons == solutions


def test_parse_cells_kinds_ids_and_text():
    cells = build.parse("# %% [markdown]\n# # Title\n#\n# text\n\n# %%\nx = 1\n\nx\n")
    assert [c["cell_type"] for c in cells] == ["markdown", "code"]
    assert [c["id"] for c in cells] == ["c00", "c01"]
    assert "".join(cells[0]["source"]) == "# Title\n\ntext"
    assert "".join(cells[1]["source"]) == "x = 1\n\nx"
    assert cells[1]["outputs"] == [] and cells[1]["execution_count"] is None


def test_output_block_becomes_the_reference_printout_of_a_marked_cell():
    cells = build.parse("# %%\n# NBVAL_CHECK_OUTPUT\nprint(1)\n\n# %% [output]\n# 1\n# 2\n\n"
                        "# %% [markdown]\n# after\n")
    assert [c["id"] for c in cells] == ["c00", "c01"]
    assert cells[0]["execution_count"] == 1
    assert cells[0]["outputs"] == [{"name": "stdout", "output_type": "stream",
                                    "text": ["1\n", "2\n"]}]


def test_output_block_after_an_unmarked_cell_is_refused():
    with pytest.raises(ValueError, match="NBVAL_CHECK_OUTPUT"):
        build.parse("# %%\nprint(1)\n# %% [output]\n# 1\n")
