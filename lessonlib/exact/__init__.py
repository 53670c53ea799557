"""Theorem 1's bounds beside the exact limits (to move into :mod:`lessonlib.beyond`).

``conservatism``  Theorem 1's certified bounds beside the exact limits
``regions``       certified and exact regions in a 2-D slice of delay space

The exact oracle itself is :mod:`lessonlib.beyond.roots` and :mod:`lessonlib.beyond.margins`.
"""

from __future__ import annotations

import importlib
from typing import Any

_SUBMODULES = ('conservatism', 'regions')


def __getattr__(name: str) -> Any:
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_SUBMODULES))
