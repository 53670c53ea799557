#!/usr/bin/env python3
"""Build the lesson notebooks from their text sources, deterministically.

    python3 tools/build_notebooks.py            write notebooks/*.ipynb from tools/notebooks_src/
    python3 tools/build_notebooks.py --check    exit 1 if a committed notebook differs

A source is a Python file in the "percent" format: ``# %% [markdown]`` starts a Markdown
cell (its lines are comments, ``# `` is stripped) and ``# %%`` a code cell. A code cell
marked ``# NBVAL_CHECK_OUTPUT`` is followed by ``# %% [output]``, the printout nbval
compares it with (nbval compares only cells that carry outputs and an execution count).
Sources are plain text, so they diff and review well, and ruff checks their code. The
notebooks are written with no other outputs, no widget state, the ``python3`` kernelspec
and cell ids ``c00, c01, ...`` (tests/test_notebook_hygiene.py checks this). Files under
``solutions/`` go to ``notebooks/solutions/``. Needs only the standard library.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "tools" / "notebooks_src"
OUT = ROOT / "notebooks"
CHECK_MARK = "# NBVAL_CHECK_OUTPUT"
METADATA = {
    "kernelspec": {"display_name": "Python 3 (ipykernel)", "language": "python",
                   "name": "python3"},
    "language_info": {"name": "python"},
}


def _lines(text: str) -> list[str]:
    lines = text.strip("\n").split("\n")
    return [line + "\n" for line in lines[:-1]] + [lines[-1]]


def _uncomment(body: list[str]) -> list[str]:
    return [line[2:] if line.startswith("# ") else line.lstrip("#") for line in body]


def parse(text: str) -> list[dict]:
    """Return the cells of a percent-format source."""
    cells: list[tuple[str, list[str]]] = []
    for line in text.split("\n"):
        if line.startswith("# %%"):
            kind = ("markdown" if "[markdown]" in line else "output" if "[output]" in line
                    else "code")
            cells.append((kind, []))
        elif cells:
            cells[-1][1].append(line)
    out: list[dict] = []
    for kind, body in cells:
        if kind == "output":
            cell = out[-1] if out else {}
            if cell.get("cell_type") != "code" or CHECK_MARK not in "".join(cell["source"]):
                raise ValueError(f"an [output] block must follow a code cell marked {CHECK_MARK}")
            printed = "\n".join(_uncomment(body)).strip("\n").split("\n")
            cell["outputs"] = [{"name": "stdout", "output_type": "stream",
                                "text": [line + "\n" for line in printed]}]
            cell["execution_count"] = 1
            continue
        lines = _uncomment(body) if kind == "markdown" else body
        cell = {"cell_type": kind, "id": f"c{len(out):02d}", "metadata": {},
                "source": _lines("\n".join(lines))}
        if kind == "code":
            cell.update(execution_count=None, outputs=[])
        out.append(cell)
    return out


def notebook(source: Path) -> str:
    """Return the notebook JSON built from ``source``."""
    nb = {"cells": parse(source.read_text()), "metadata": METADATA, "nbformat": 4,
          "nbformat_minor": 5}
    return json.dumps(nb, indent=1, ensure_ascii=False) + "\n"


def targets() -> dict[Path, Path]:
    """Map every source to the notebook it builds."""
    return {src: OUT / src.relative_to(SRC).with_suffix(".ipynb")
            for src in sorted(SRC.rglob("[0-9][0-9]_*.py"))}


def main() -> int:
    """Write (or with ``--check`` compare) every notebook; return the exit code."""
    check = "--check" in sys.argv[1:]
    stale = []
    for src, dst in targets().items():
        text = notebook(src)
        if check:
            if not dst.exists() or dst.read_text() != text:
                stale.append(dst)
        else:
            dst.parent.mkdir(parents=True, exist_ok=True)
            dst.write_text(text)
            print(f"wrote {dst.relative_to(ROOT)}")
    for dst in stale:
        print(f"out of date: {dst.relative_to(ROOT)} (run python3 tools/build_notebooks.py)")
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
