"""The teaching layer: demos, figures, exercises and the report.

The only part of lessonlib that imports ipywidgets or matplotlib; no mathematics of its own.

``demo``       the demo pattern: controls -> compute -> show -> one PNG
``demos``      the lessons' demos: ``graph_demo``, ``modes_demo``, ``inequality_demo``, ...
``plotting``   figures with alt text: ``graph_figure``, ``figure1``, ``regions_figure``, ...
``exercises``  the exercises' self-checks
``report``     ``python -m lessonlib reproduce``: the paper's claims beside computed numbers
"""

from __future__ import annotations

import importlib
from typing import Any

_SUBMODULES = ("demo", "demos", "exercises", "plotting", "report")


def __getattr__(name: str) -> Any:
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_SUBMODULES))
