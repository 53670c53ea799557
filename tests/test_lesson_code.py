"""A lesson's cell and the library function it teaches are one text."""

import inspect
from pathlib import Path

from lessonlib import theorem1

LESSONS = Path(__file__).resolve().parents[1] / "lessons"


def cells(path):
    """The code cells of a jupytext percent-format lesson."""
    out, current = [], None
    for line in path.read_text().splitlines(keepends=True):
        if line.startswith("# %%"):
            if current is not None:
                out.append("".join(current))
            current = [] if "[markdown]" not in line else None
        elif current is not None:
            current.append(line)
    if current is not None:
        out.append("".join(current))
    return out


def test_lesson_04_writes_the_lmi_that_lessonlib_solves():
    source = inspect.getsource(theorem1.model)
    shown = [c for c in cells(LESSONS / "04_theorem1_lmi.py") if c.startswith("def model(")]
    assert len(shown) == 1, "lesson 04 shows theorem1.model in one cell"
    assert shown[0].strip() == source.strip()
