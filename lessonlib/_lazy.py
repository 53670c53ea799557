"""Submodules that load on first use (PEP 562): ``import lessonlib`` stays fast."""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable
from typing import Any


def lazy(package: str, names: tuple[str, ...]) -> tuple[Callable[[str], Any], Callable[[], list]]:
    """Return a package's ``__getattr__`` and ``__dir__`` that import ``names`` when asked."""
    def __getattr__(name: str) -> Any:
        if name in names:
            return importlib.import_module(f".{name}", package)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(names))

    return __getattr__, __dir__
