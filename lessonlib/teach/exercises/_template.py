"""The exercise template, written once: read an answer into data, score the data, a Verdict.

``read`` runs where the student's code runs and turns the answer into JSON-ready data (for a
function, its outputs on unseen cases, while the library functions it replaces raise);
``score`` needs only that data, so a grader scores it in its own process. With
``LESSONLIB_GRADING`` set a check only displays the data (:data:`ANSWER_MIME`). A bad answer
scores 0 with the kind of mistake, never the expected value or a direction, and never raises.
The scoring policy is in ``docs/grading.md``.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...verdict import Verdict

#: Relative tolerance for answers that are computed (matrices, values of a formula).
RTOL = 1e-6
#: MIME type of an answer read for the grader (``LESSONLIB_GRADING`` set).
ANSWER_MIME = "application/vnd.lessonlib.answer+json"
_CALLED = "lessonlib: called a function that this exercise asks you to write"


class Hint(Exception):
    """Raised when an answer cannot be judged (yet); the message says why."""


@dataclass(frozen=True)
class Mark:
    """Points earned and a sentence (never the expected answer)."""

    score: float
    sentence: str


class Check:
    """One exercise: ``check(*answers)`` reads and scores; ``read`` and ``verdict`` apart."""

    def __init__(self, number: str, title: str, max_score: int, read: Callable[..., Any],
                 value: bool) -> None:
        self.number, self.title, self.max_score, self.value = number, title, max_score, value
        self._read, self._score = read, None
        self.__doc__, self.__name__ = read.__doc__, read.__name__

    def scores(self, score: Callable[[Any], Mark]) -> Callable[[Any], Mark]:
        """Decorate the scoring half: data -> :class:`Mark`."""
        self._score = score
        return score

    def read(self, *answers: Any) -> Any:
        """Return the answer as JSON-ready data (``{"hint": ...}`` when it cannot be judged)."""
        try:
            return self._read(*answers)
        except Hint as hint:
            return {"hint": str(hint)}

    def verdict(self, data: Any) -> Verdict:
        """Score data read by :meth:`read` (here, or in a grader's process)."""
        try:
            mark = Mark(0, data["hint"]) if isinstance(data, dict) and "hint" in data else \
                self._score(data)
        except Exception as exc:  # data a student forged, or a slip in the data
            mark = Mark(0, f"this answer could not be scored ({type(exc).__name__})")
        score = min(max(mark.score, 0), self.max_score)
        score = int(score) if float(score).is_integer() else float(score)
        correct = score == self.max_score
        points = f"{score}/{self.max_score} point{'s' if self.max_score > 1 else ''}"
        evidence = {"exercise": self.number, "score": score, "max_score": self.max_score,
                    "answer": data if correct and self.value else None}
        return Verdict("correct" if correct else "not yet", correct,
                       f"{mark.sentence.rstrip()} ({points})" if mark.sentence else points,
                       evidence, subject=f"Exercise {self.number}: {self.title}")

    def __call__(self, *answers: Any) -> Any:
        data = self.read(*answers)
        if os.environ.get("LESSONLIB_GRADING"):
            return _Answer(self.number, data)
        return self.verdict(data)


class _Answer:
    """What a check cell shows while grading: the data, for the grader to score."""

    def __init__(self, number: str, data: Any) -> None:
        self.number, self.data = number, data

    def _repr_mimebundle_(self, include: Any = None, exclude: Any = None) -> dict:
        return {"text/plain": f"answer to {self.number} recorded",
                ANSWER_MIME: {"exercise": self.number, "data": self.data}}


#: Every exercise, by number.
REGISTRY: dict[str, Check] = {}


def exercise(number: str, title: str, max_score: int = 1, value: bool = True
             ) -> Callable[[Callable[..., Any]], Check]:
    """Make a reading function (answers -> data) a :class:`Check`; add its ``scores`` half.

    ``value``: the answer is a value (shown in the evidence for full marks), not a function.

    Examples
    --------
    >>> @exercise("99.1", "a positive number", max_score=2)
    ... def check_positive(answer):
    ...     return number(answer, "number")
    >>> @check_positive.scores
    ... def _(x):
    ...     return Mark(2, "it is positive.") if x > 0 else Mark(0, "wrong: not positive")
    >>> check_positive(0.5).status, check_positive(-1).sentence
    ('correct', 'wrong: not positive (0/2 points)')
    >>> check_positive(None).sentence, REGISTRY.pop("99.1").max_score
    ('no answer yet: replace None by your number (0/2 points)', 2)
    """
    def wrap(read: Callable[..., Any]) -> Check:
        REGISTRY[number] = Check(number, title, max_score, read, value)
        # doctest finds functions, not Check objects: point it at the reading function
        vars(sys.modules[read.__module__]).setdefault("__test__", {})[read.__name__] = read
        return REGISTRY[number]

    return wrap


# ------------------------------------------------------------------------ readers
def _given(answer: Any, what: str) -> None:
    if answer is None:
        raise Hint(f"no answer yet: replace None by {what}")


def matrix(answer: Any, shape: tuple[int, ...], what: str) -> list:
    """Read ``answer`` as a finite real array of ``shape`` (as nested lists), or raise Hint."""
    _given(answer, f"your {what}")
    try:
        arr = np.asarray(answer, dtype=float)
    except Exception:
        raise Hint(f"your {what} could not be read as an array of numbers") from None
    if arr.shape != tuple(shape):
        raise Hint(f"your {what} has shape {arr.shape}; it should have shape {tuple(shape)}")
    if not np.all(np.isfinite(arr)):
        raise Hint(f"your {what} contains NaN or infinity")
    return arr.tolist()


def number(answer: Any, what: str, *, complex_ok: bool = False) -> float | list[float]:
    """Read one finite number (``[re, im]`` when ``complex_ok``), or raise :class:`Hint`."""
    _given(answer, f"your {what}")
    try:
        x = complex(answer) if complex_ok else float(answer)
    except Exception:
        raise Hint(f"your {what} should be a single number") from None
    if not np.isfinite(x):
        raise Hint(f"your {what} is not finite")
    return [x.real, x.imag] if complex_ok else x


def names(answer: Any, allowed: Sequence[str], what: str) -> list[str]:
    """Read a list of names from ``allowed`` (sorted), or raise :class:`Hint`."""
    _given(answer, f"a list of {what}")
    if isinstance(answer, str):
        raise Hint(f"give a list of {what}, e.g. [{allowed[0]!r}], not a single string")
    try:
        given = {str(v) for v in answer}
    except Exception:
        raise Hint(f"give a list of {what}") from None
    if given - set(allowed):
        raise Hint(f"{sorted(given - set(allowed))} are not {what}; they are {list(allowed)}")
    return sorted(given)


def function(answer: Any, what: str) -> Callable[..., Any]:
    """Read ``answer`` as a callable (``def`` or ``lambda``), or raise :class:`Hint`."""
    _given(answer, f"your {what}")
    if not callable(answer):
        raise Hint(f"give your {what} as a function (with def or lambda)")
    return answer


# ------------------------------------------------------------------ running the answer
def _stand_in(*args: Any, **kwargs: Any) -> Any:  # runs as the library function: no globals
    raise RuntimeError("lessonlib: called a function that this exercise asks you to write")


@contextmanager
def replaced(functions: Sequence[Callable[..., Any]]) -> Iterator[None]:
    """Make each library function raise while the block runs (every alias included)."""
    saved = [f.__code__ for f in functions]
    try:
        for f in functions:
            f.__code__ = _stand_in.__code__
        yield
    finally:
        for f, code in zip(functions, saved, strict=True):
            f.__code__ = code


def _plain(value: Any) -> Any:
    """Return a function's output as JSON-ready data: numbers, nested lists, or an error."""
    try:
        arr = np.asarray(value)
        if arr.dtype == object:
            return [_plain(v) for v in value]
        if np.iscomplexobj(arr):
            return {"complex": [arr.real.tolist(), arr.imag.tolist()]}
        return arr.astype(float).tolist()
    except Exception:
        return {"error": f"it returned {type(value).__name__}, not numbers"}


def outputs(answer: Any, what: str, cases: Sequence[tuple],
            replaces: Sequence[Callable[..., Any]] = ()) -> list:
    """Run the student's function on every case: the outputs, or ``{"error": ...}`` each."""
    fun = function(answer, what)
    out = []
    for case in cases:
        try:
            with np.errstate(all="ignore"), replaced(replaces):
                out.append(_plain(fun(*case)))
        except RuntimeError as exc:
            if said(exc) != _CALLED:
                raise Hint(f"your function raised RuntimeError: {said(exc)}") from None
            named = ", ".join(f"{f.__module__}.{f.__name__}" for f in replaces)
            raise Hint(f"your function calls {named}, which this exercise asks you to write "
                       "yourself") from None
        except Exception as exc:
            out.append({"error": f"{type(exc).__name__}: {said(exc)}"})
    return out


def said(exc: BaseException) -> str:
    try:  # an answer's exception may carry a __str__ that raises
        return str(exc)[:300]
    except Exception:
        return "(its message could not be read)"


def close(a: Any, b: Any, rtol: float = RTOL) -> bool:
    """Whether ``a`` and ``b`` agree to ``rtol`` relative to the size of ``b`` (at least 1)."""
    try:
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    except Exception:
        return False
    if a.shape != b.shape or not np.all(np.isfinite(a)):
        return False
    return bool(np.abs(a - b).max(initial=0.0) <= rtol * max(1.0, np.abs(b).max(initial=0.0)))


def cases_mark(data: list, cases: Sequence[tuple], expected: Callable[..., Any],
               max_score: int, what: str, mistakes: dict[str, Callable[..., Any]] | None = None,
               same: Callable[[Any, Any], bool] = close) -> Mark:
    """Score a function's outputs: all cases right, full; half of them, half; else 0.

    The first wrong case is compared with each recognised mistake (name -> the wrong answer
    it gives), to say which it is.
    """
    if len(data) != len(cases):
        raise ValueError("one output per case")
    right, why = 0, ""
    for got, case in zip(data, cases, strict=True):
        if same(got, expected(*case)):
            right += 1
        elif not why:
            why = next((name for name, wrong in (mistakes or {}).items()
                        if same(got, wrong(*case))),
                       got["error"] if isinstance(got, dict) and "error" in got else "")
    if right == len(cases):
        return Mark(max_score, f"right on all {len(cases)} {what}.")
    share = max_score // 2 if 2 * right >= len(cases) and right > 0 else 0
    return Mark(share, f"wrong on {len(cases) - right} of {len(cases)} {what}"
                + (f": {why}" if why else ""))
