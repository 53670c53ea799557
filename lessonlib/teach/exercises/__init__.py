"""The lessons' exercises: one module per lesson, every check a scored Verdict.

``ll.teach.exercises.lesson01.check_laplacian(my_laplacian)`` returns a
:class:`lessonlib.verdict.Verdict` (subject ``"Exercise 01.1: ..."``, status ``"correct"`` or
``"not yet"``, a sentence naming the kind of mistake, never the answer). A lesson holds an
exercise as: a Markdown question; a code cell tagged ``answer`` (``my_x = None``); cells tagged
``solution`` (left out of the student edition); an untagged cell calling the check. A cell
tagged ``slip`` shows what a common mistake gets back. :func:`catalogue` lists them all.
"""

from __future__ import annotations

import importlib
from typing import Any

from ._template import REGISTRY, Check

LESSONS = tuple(f"lesson{k:02d}" for k in range(8))
"""One module per lesson."""


def catalogue() -> list[Check]:
    """Return every exercise of the course, in order.

    Examples
    --------
    >>> from lessonlib.teach import exercises
    >>> first = exercises.catalogue()[0]
    >>> first.number, first.max_score
    ('00.1', 2)
    """
    for name in LESSONS:
        importlib.import_module(f".{name}", __name__)
    return sorted(REGISTRY.values(), key=lambda e: tuple(int(p) for p in e.number.split(".")))


def __getattr__(name: str) -> Any:
    if name in (*LESSONS, "functional"):
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
