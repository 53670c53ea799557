"""Beyond the paper: what lessonlib adds to Bhusal & Subbarao's Theorem 1.

=============  ==================================================================
``roots``      characteristic roots of the delayed network (constant delays)
``margins``    exact delay margins and stability regions for constant delays
``compare``    Theorem 1's certified bounds beside the exact ones
``hierarchy``  sharper certificates as forms of :mod:`lessonlib.lmi`: ``Wirtinger(N)``
               (time-varying delays) and ``Legendre(N)`` (constant delays)
``design``     a consensus gain designed for delay (the descriptor method)
=============  ==================================================================

The paper's modules never import this package; it imports them. Submodules load on first
use (PEP 562), so ``import lessonlib.beyond`` is cheap.
"""

from __future__ import annotations

import importlib
from typing import Any

_SUBMODULES = ("compare", "design", "hierarchy", "margins", "roots")


def __getattr__(name: str) -> Any:
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'lessonlib.beyond' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_SUBMODULES))
