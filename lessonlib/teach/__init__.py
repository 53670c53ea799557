"""The teaching layer: demos, figures, exercises and the report.

This is the only part of lessonlib that imports ipywidgets or matplotlib; it holds no
mathematics of its own and only calls the modules below it.

``demo``          the demo pattern: controls -> compute -> show
``widgets``       one slider demo per lesson
``example_demo``  the numerical example's demo (lesson 05)
``hierarchy_demo`` the hierarchy closing the gap, order by order (lesson 07)
``plotting``      figures with the paper's notation
``exercises``     the exercises' self-checks
``report``        ``python -m lessonlib reproduce``: the paper's claims beside computed numbers
"""

from __future__ import annotations

import importlib
from typing import Any

_SUBMODULES = ('demo', 'example_demo', 'exercises', 'hierarchy_demo', 'plotting', 'report',
               'widgets')


def __getattr__(name: str) -> Any:
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_SUBMODULES))
