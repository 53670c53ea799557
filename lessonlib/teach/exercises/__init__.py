"""The lessons' exercises: one module per lesson, every check a scored Verdict.

``lessonlib.teach.exercises.lesson04.check_derivative_of_V2(my_dV2)`` returns a
:class:`lessonlib.verdict.Verdict` with the subject ``"Exercise 04.1: ..."``, the status
``"correct"`` or ``"not yet"``, a sentence with a hint (never the answer) and the evidence
``{"exercise", "score", "max_score", "answer_text"}`` that the grader and the tests read
(the template: :mod:`lessonlib.teach.exercises._template`).

How a lesson holds an exercise (the cell tags the student edition and the grader rely on):
a Markdown cell with the question; a code cell tagged ``answer`` (``my_x = None``: what the
student edits); one or more cells tagged ``solution`` (the worked answer, code and the
reasoning in Markdown), which the student edition leaves out; then an untagged cell that
calls the check and displays its verdict. A cell tagged ``slip`` shows what a common
mistake gets back.

Modules: :mod:`.lesson00` ... :mod:`.lesson07`; :mod:`.functional` evaluates Theorem 1's
Lyapunov-Krasovskii functional on functions (lesson 04 and its checks).
:func:`catalogue` lists every exercise with its points.
"""

from __future__ import annotations

import importlib
from typing import Any

from ._template import REGISTRY, Exercise

#: One module per lesson.
LESSONS = ("lesson00", "lesson01", "lesson02", "lesson03", "lesson04", "lesson05", "lesson06",
           "lesson07")
_SUBMODULES = (*LESSONS, "functional")


def catalogue() -> list[Exercise]:
    """Return every exercise of the course (number, title, points, check), in order.

    Examples
    --------
    >>> from lessonlib.teach import exercises
    >>> first = exercises.catalogue()[0]
    >>> first.number, first.max_score > 0
    ('00.1', True)
    """
    for name in LESSONS:
        importlib.import_module(f".{name}", __name__)
    return sorted(REGISTRY.values(), key=lambda e: tuple(int(p) for p in e.number.split(".")))


def __getattr__(name: str) -> Any:
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_SUBMODULES))
