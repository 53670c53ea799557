"""The exercise template, written once: read the answer, judge it, return a scored Verdict.

A check is a function decorated with :func:`exercise`; it reads the answer with the readers
below (which raise :class:`Hint` when it cannot be judged yet) and returns a :class:`Mark`.
The decorator makes that a :class:`lessonlib.verdict.Verdict` with the subject
``"Exercise NN.k: title"``, the status ``"correct"`` or ``"not yet"`` and the evidence
``{"exercise", "score", "max_score", "answer"}`` (``answer``, JSON-ready, for full marks only)
that the grader reads. A bad *answer* never raises: it scores 0 with a sentence that says
what kind of mistake it is, never the expected value and never "higher" or "lower".

An exercise that asks for a function is run on cases the page does not show (seeded random
graphs, states, systems), with the library functions it asks the student to write replaced
by stand-ins that raise: an answer that only calls them scores 0 and is told so.

Partial credit, one policy for every exercise (``docs/grading.md``): full points when every
case (or every part) is right; otherwise the part of the points the check names (half, or a
point per part), and 0 for a wrong answer, a recognised mistake or an answer that calls what
it should write.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...verdict import Verdict

#: Relative tolerance for answers that are computed (matrices, values of a formula).
RTOL = 1e-6
_CALLED = "lessonlib: called a function that this exercise asks you to write"


class Hint(Exception):
    """Raised by a reader or a check when an answer cannot be judged; the message says why."""


@dataclass(frozen=True)
class Mark:
    """Points earned, a sentence (never the expected answer) and the answer, for full marks."""

    score: float
    sentence: str
    answer: Any = None


@dataclass(frozen=True)
class Exercise:
    """One exercise of the course: its number ``"NN.k"``, title, points and check."""

    number: str
    title: str
    max_score: int
    check: Callable[..., Verdict]

    @property
    def lesson(self) -> str:
        """The two-digit lesson number, e.g. ``"04"``."""
        return self.number.split(".")[0]


#: Every exercise, by number.
REGISTRY: dict[str, Exercise] = {}


def exercise(number: str, title: str, max_score: int = 1
             ) -> Callable[[Callable[..., Mark]], Callable[..., Verdict]]:
    """Turn a check returning a :class:`Mark` into one returning a scored Verdict.

    Examples
    --------
    >>> @exercise("99.1", "a positive number", max_score=2)
    ... def check_positive(answer):
    ...     x = number(answer, "number")
    ...     return Mark(2, "it is positive.", x) if x > 0 else Mark(0, "it is not positive")
    >>> v = check_positive(0.5)
    >>> v.status, v.evidence["score"], v.evidence["answer"]
    ('correct', 2, 0.5)
    >>> check_positive(None).sentence
    'no answer yet: replace None by your number (0/2 points)'
    >>> REGISTRY.pop("99.1").max_score
    2
    """
    subject = f"Exercise {number}: {title}"

    def wrap(check: Callable[..., Mark]) -> Callable[..., Verdict]:
        @functools.wraps(check)
        def judged(*args: Any, **kwargs: Any) -> Verdict:
            try:
                mark = check(*args, **kwargs)
            except Hint as hint:
                mark = Mark(0, str(hint))
            score = min(max(mark.score, 0), max_score)
            score = int(score) if float(score).is_integer() else float(score)
            correct = score == max_score
            points = f"{score}/{max_score} point{'s' if max_score > 1 else ''}"
            sentence = f"{mark.sentence.rstrip()} ({points})" if mark.sentence else points
            evidence = {"exercise": number, "score": score, "max_score": max_score,
                        "answer": _plain(mark.answer) if correct else None}
            return Verdict("correct" if correct else "not yet", correct, sentence, evidence,
                           subject=subject)

        judged.exercise = Exercise(number, title, max_score, judged)  # type: ignore[attr-defined]
        REGISTRY[number] = judged.exercise  # type: ignore[attr-defined]
        return judged

    return wrap


def _plain(answer: Any) -> Any:
    """The answer as JSON-ready data (numbers, lists, text), or None (a function)."""
    if answer is None or callable(answer):
        return None
    if isinstance(answer, (str, bool, int, float)):
        return answer
    if isinstance(answer, (set, frozenset, list, tuple)) and all(
            isinstance(v, (str, tuple)) for v in answer):
        return sorted(str(v) for v in answer) if isinstance(answer, (set, frozenset)) else \
            [list(v) if isinstance(v, tuple) else v for v in answer]
    arr = np.asarray(answer)
    if np.iscomplexobj(arr):
        return [arr.real.tolist(), arr.imag.tolist()]
    return arr.astype(float).tolist() if arr.dtype != object else None


# ------------------------------------------------------------------------ readers
def matrix(answer: Any, shape: tuple[int, ...], what: str) -> np.ndarray:
    """Read ``answer`` as a finite real array of ``shape``, or raise :class:`Hint`."""
    if answer is None:
        raise Hint(f"no answer yet: replace None by your {what}")
    try:
        arr = np.asarray(answer, dtype=float)
    except Exception:
        raise Hint(f"your {what} could not be read as an array of numbers") from None
    if arr.shape != tuple(shape):
        raise Hint(f"your {what} has shape {arr.shape}; it should have shape {tuple(shape)}")
    if not np.all(np.isfinite(arr)):
        raise Hint(f"your {what} contains NaN or infinity")
    return arr


def number(answer: Any, what: str, *, complex_ok: bool = False) -> float | complex:
    """Read ``answer`` as one finite number (complex if ``complex_ok``), or raise :class:`Hint`."""
    if answer is None:
        raise Hint(f"no answer yet: replace None by your {what}")
    try:
        x: float | complex = complex(answer) if complex_ok else float(answer)
    except Exception:
        raise Hint(f"your {what} should be a single number") from None
    if not np.isfinite(x):
        raise Hint(f"your {what} is not finite")
    return x


def labels(answer: Any, what: str) -> list[int]:
    """Read ``answer`` as a list of whole numbers (agent or edge labels), or raise :class:`Hint`."""
    if answer is None:
        raise Hint(f"no answer yet: replace None by your {what}")
    try:
        if isinstance(answer, (str, bytes)):
            raise TypeError
        values = [float(v) for v in answer]
    except Exception:
        raise Hint(f"your {what} should be a list of numbers") from None
    if any(not v.is_integer() for v in values):
        raise Hint(f"your {what} should hold whole numbers")
    return [int(v) for v in values]


def names(answer: Any, allowed: Sequence[str], what: str) -> set[str]:
    """Read ``answer`` as a set of names from ``allowed``, or raise :class:`Hint`."""
    if answer is None:
        raise Hint(f"no answer yet: replace None by a list of {what}")
    if isinstance(answer, str):
        raise Hint(f"give a list of {what}, e.g. [{allowed[0]!r}], not a single string")
    try:
        given = {str(v) for v in answer}
    except Exception:
        raise Hint(f"give a list of {what}") from None
    unknown = sorted(given - set(allowed))
    if unknown:
        raise Hint(f"{unknown} are not {what}; they are {list(allowed)}")
    return given


def function(answer: Any, what: str) -> Callable[..., Any]:
    """Read ``answer`` as a callable (``def`` or ``lambda``), or raise :class:`Hint`."""
    if answer is None:
        raise Hint(f"no answer yet: replace None by your {what}")
    if not callable(answer):
        raise Hint(f"give your {what} as a function (with def or lambda)")
    return answer


# ------------------------------------------------------------------ running the answer
def _stand_in(*args: Any, **kwargs: Any) -> Any:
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


def call(fun: Callable[..., Any], *args: Any,
         replaces: Sequence[Callable[..., Any]] = ()) -> Any:
    """Call the student's function; its exceptions become a :class:`Hint` with their message.

    ``replaces``: the library functions the exercise asks the student to write; calling one
    scores 0 with a sentence naming it.
    """
    try:
        with np.errstate(all="ignore"), replaced(replaces):
            return fun(*args)
    except Hint:
        raise
    except RuntimeError as exc:
        if str(exc) != _CALLED:
            raise Hint(f"your function raised RuntimeError: {exc}") from None
        named = ", ".join(f"{f.__module__}.{f.__name__}" for f in replaces)
        raise Hint(f"your function calls {named}, which this exercise asks you to write "
                   "yourself") from None
    except Exception as exc:
        raise Hint(f"your function raised {type(exc).__name__}: {exc}") from None


def close(a: Any, b: Any, rtol: float = RTOL) -> bool:
    """Whether ``a`` and ``b`` agree to ``rtol`` relative to the size of ``b`` (at least 1)."""
    try:
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    except Exception:
        return False
    if a.shape != b.shape or not np.all(np.isfinite(a)):
        return False
    return bool(np.abs(a - b).max(initial=0.0) <= rtol * max(1.0, np.abs(b).max(initial=0.0)))


def on_cases(answer: Any, what: str, cases: Sequence[tuple], expected: Callable[..., Any],
             mistakes: dict[str, Callable[..., Any]] | None = None,
             replaces: Sequence[Callable[..., Any]] = (), same: Callable = close
             ) -> tuple[int, str]:
    """Run the student's function on every case beside the library's answer.

    Returns how many cases are right and, when one is not, a sentence naming the first
    recognised mistake (``mistakes``: name -> the wrong answer it gives for a case).
    """
    fun = function(answer, what)
    right, why = 0, ""
    for case in cases:
        got, want = call(fun, *case, replaces=replaces), expected(*case)
        if same(got, want):
            right += 1
        elif not why:
            why = next((name for name, wrong in (mistakes or {}).items()
                        if same(got, wrong(*case))), "")
    return right, why


def share(max_score: int, right: int, total: int) -> int:
    """The policy for function answers: all cases right, full points; half of them, half."""
    if right == total:
        return max_score
    return max_score // 2 if 2 * right >= total and right > 0 else 0
