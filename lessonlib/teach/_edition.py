"""The student edition of a lesson: its notebook without the cells tagged ``solution``.

Plain JSON (no nbformat), so that the wheel's build (``setup.py``) and ``python -m lessonlib
lessons DIR`` share it; ``tools/classroom.py`` builds the classroom edition on it.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

SOLUTION_TAG = "solution"


def student_copy(notebook: dict[str, Any], lesson: str) -> dict[str, Any]:
    """Return ``notebook`` without ``solution`` cells, outputs, widget state or pairing.

    The cell ids stay (the grader finds the ``answer`` cells by them) and the metadata
    records ``lesson``.

    Examples
    --------
    >>> nb = {"cells": [{"cell_type": "code", "source": "x = None", "metadata": {},
    ...                  "outputs": [], "execution_count": 1},
    ...                 {"cell_type": "code", "source": "x = 3", "outputs": [],
    ...                  "metadata": {"tags": ["solution"]}, "execution_count": 2}],
    ...       "metadata": {"jupytext": {}}, "nbformat": 4, "nbformat_minor": 5}
    >>> out = student_copy(nb, "01_demo")
    >>> [c["source"] for c in out["cells"]], out["metadata"], out["cells"][0]["execution_count"]
    (['x = None'], {'lessonlib': {'lesson': '01_demo'}}, None)
    """
    out = json.loads(json.dumps(notebook))  # a deep copy of plain data
    out["cells"] = [c for c in out["cells"]
                    if SOLUTION_TAG not in c.get("metadata", {}).get("tags", [])]
    for cell in out["cells"]:
        if cell["cell_type"] == "code":
            cell["outputs"], cell["execution_count"] = [], None
        cell.get("metadata", {}).pop("execution", None)
    for key in ("widgets", "jupytext"):
        out["metadata"].pop(key, None)
    out["metadata"]["lessonlib"] = {"lesson": lesson}
    return out


def write_edition(source: Path, out: Path) -> list[Path]:
    """Write the student copy of every ``NN_*.ipynb`` of ``source`` (and ``dashboards/``)."""
    written = []
    for path in [*sorted(source.glob("[0-9][0-9]_*.ipynb")),
                 *sorted((source / "dashboards").glob("*.ipynb"))]:
        dest = out / path.relative_to(source)
        dest.parent.mkdir(parents=True, exist_ok=True)
        copy = student_copy(json.loads(path.read_text(encoding="utf-8")), path.stem)
        dest.write_text(json.dumps(copy, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
        written.append(dest)
    return written
