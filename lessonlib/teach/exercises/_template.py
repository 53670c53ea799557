"""The exercise template, written once: read the answer, judge it, return a scored Verdict.

A check is a plain function decorated with :func:`exercise`. It reads the student's answer
with the readers below (:func:`matrix`, :func:`number`, :func:`function`, ...), which raise
:class:`Hint` when the answer cannot be judged yet (``None``, a ragged list, a wrong
shape), and it returns a :class:`Mark`: the points earned, a sentence with a hint (never
the expected answer) and, for full marks, the answer it accepted. The decorator turns that
into a :class:`lessonlib.verdict.Verdict`:

* ``subject`` ``"Exercise NN.k: title"``, ``status`` ``"correct"`` or ``"not yet"``,
  ``holds`` True only for full marks;
* ``sentence`` the hint followed by ``(s/m points)``;
* ``evidence`` ``{"exercise": "NN.k", "score": s, "max_score": m, "answer_text": [...]}``,
  where ``answer_text`` holds a few textual renderings of the accepted answer (for full
  marks only): the tests look for them in what the lesson prints *before* the exercise
  (``tests/notebook_outputs.py``), so that an answer is never on the page already.

Bad *exercise data* (an adjacency matrix with a self-loop) raise ``ValueError`` as anywhere
in lessonlib; a bad *answer* never raises: it scores 0 with a sentence that says what to
fix, so a student edition (the lessons without their solution cells) runs to the end.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...verdict import Verdict

#: Relative tolerance for answers that are computed (matrices, values of a formula).
RTOL = 1e-6


class Hint(Exception):
    """Raised by a reader or a check when an answer cannot be judged; the message says why."""


@dataclass(frozen=True)
class Mark:
    """What a check found: the points earned, a sentence, and the answer it accepted.

    Attributes
    ----------
    score : float
        Points earned, between 0 and the exercise's ``max_score``.
    sentence : str
        What is right or wrong, with a hint; never the expected answer.
    answer : object, optional
        The submitted answer, given only with full marks; rendered into ``answer_text``.
    """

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


#: Every exercise, by number, in the order their modules define them.
REGISTRY: dict[str, Exercise] = {}


def exercise(number: str, title: str, max_score: int = 1
             ) -> Callable[[Callable[..., Mark]], Callable[..., Verdict]]:
    """Turn a check that returns a :class:`Mark` into one that returns a scored Verdict.

    Parameters
    ----------
    number : str
        ``"NN.k"``: lesson ``NN``, exercise ``k``.
    title : str
        A few words, shown after the number.
    max_score : int
        Points for a complete answer (partial credit is a smaller :attr:`Mark.score`).

    Examples
    --------
    >>> @exercise("99.1", "a positive number", max_score=2)
    ... def check_positive(answer):
    ...     x = number(answer, "number")
    ...     return Mark(2, "it is positive.", x) if x > 0 else Mark(0, "it is not positive")
    >>> v = check_positive(0.5)
    >>> v.status, v.evidence["score"], v.evidence["answer_text"]
    ('correct', 2, ['0.50', '0.500', '0.5000'])
    >>> check_positive(None).sentence
    'no answer yet: replace None by your number (0/2 points)'
    >>> REGISTRY.pop("99.1").max_score
    2
    """
    if not (len(number) >= 4 and number[:2].isdigit() and number[2] == "."
            and number[3:].isdigit()):
        raise ValueError(f"an exercise number looks like '04.2'; got {number!r}")
    if not isinstance(max_score, int) or max_score < 1:
        raise ValueError(f"max_score must be a positive integer; got {max_score!r}")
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
            sentence = mark.sentence.rstrip()
            points = f"{score}/{max_score} point{'s' if max_score > 1 else ''}"
            sentence = f"{sentence} ({points})" if sentence else points
            evidence = {"exercise": number, "score": score, "max_score": max_score,
                        "answer_text": renderings(mark.answer) if correct else []}
            return Verdict("correct" if correct else "not yet", correct, sentence, evidence,
                           subject=subject)

        judged.exercise = Exercise(number, title, max_score, judged)  # type: ignore[attr-defined]
        if number in REGISTRY and REGISTRY[number].check.__qualname__ != judged.__qualname__:
            raise ValueError(f"exercise {number} is defined twice")
        REGISTRY[number] = judged.exercise  # type: ignore[attr-defined]
        return judged

    return wrap


# --------------------------------------------------------------------- renderings
def renderings(answer: Any) -> list[str]:
    r"""Return a few ways a lesson could have printed ``answer`` (for the no-copying test).

    Numbers give 2, 3 and 4 significant digits (trailing zeros kept, so that ``0.60`` says
    two digits); integer and float arrays their list and
    numpy forms (and, for up to three numbers, each number's forms); pairs (edges) their
    list form; names their sorted list. Functions, booleans and one-digit integers give
    nothing: they cannot be copied from a page, or would be found everywhere.

    Examples
    --------
    >>> renderings(0.36912)
    ['0.37', '0.369', '0.3691']
    >>> renderings([(2, 1), (3, 2)])
    ['[(2, 1), (3, 2)]', '(2, 1), (3, 2)']
    >>> renderings([[0, 0], [-1, 1]])
    ['[[0, 0], [-1, 1]]', '[[ 0  0]\n [-1  1]]', '[[ 0.  0.]\n [-1.  1.]]']
    >>> renderings(print), renderings(3)
    ([], [])
    """
    try:
        return _renderings(answer)
    except Exception:  # an answer that renders oddly must never cost a correct verdict
        return []


def _renderings(answer: Any) -> list[str]:
    if answer is None or callable(answer) or isinstance(answer, (bool, np.bool_)):
        return []
    if isinstance(answer, str):
        return [answer] if len(answer) > 2 else []
    if isinstance(answer, (complex, np.complexfloating)):
        z = complex(answer)
        return _unique([f"{z.real:.{d}g}{z.imag:+.{d}g}j" for d in (2, 3, 4)]) if z.imag \
            else renderings(z.real)
    if isinstance(answer, (int, float, np.integer, np.floating)):
        return _number_texts(float(answer))
    if isinstance(answer, (set, frozenset)):
        answer = sorted(answer)
    seq = list(answer) if isinstance(answer, (list, tuple)) else None
    if seq and all(isinstance(v, str) for v in seq):
        names = sorted(seq)
        return [str(names), ", ".join(names)]
    if seq and all(isinstance(v, tuple) for v in seq):
        def plain(x: Any) -> Any:
            if isinstance(x, (int, float, np.integer, np.floating)):
                return int(x) if float(x).is_integer() else float(x)
            return x

        text = str([tuple(plain(x) for x in v) for v in seq])
        return [text, text[1:-1]]
    try:
        arr = np.asarray(answer, dtype=float)
    except (TypeError, ValueError):
        return []
    if arr.ndim == 0:
        return _number_texts(float(arr))
    if arr.size == 0:
        return []
    out = []
    if np.all(arr == np.round(arr)):
        ints = arr.astype(int)
        out += [str(ints.tolist()), str(ints)]
    else:
        out.append(str(np.round(arr, 3).tolist()))
    out.append(str(arr) if np.all(arr == np.round(arr)) else np.array2string(arr, precision=3))
    if arr.ndim == 1 and arr.size <= 3:  # a few numbers: each could be copied on its own
        out += [text for v in arr for text in _number_texts(float(v))]
    return _unique(out)


def _number_texts(x: float) -> list[str]:
    """``x`` with 2, 3 and 4 significant digits, trailing zeros kept (``0.60``: 2 digits)."""
    if not math.isfinite(x):
        return []
    if x == round(x) and abs(x) < 10:
        return []
    return _unique([f"{x:#.{d}g}".rstrip(".") for d in (2, 3, 4)])


def _unique(texts: Sequence[str]) -> list[str]:
    return list(dict.fromkeys(texts))


# ------------------------------------------------------------------------ readers
def matrix(answer: Any, shape: tuple[int, ...], what: str) -> np.ndarray:
    """Read ``answer`` as a finite real array of ``shape``, or raise :class:`Hint`."""
    if answer is None:
        raise Hint(f"no answer yet: replace None by your {what}")
    try:
        arr = np.asarray(answer, dtype=float)
    except (TypeError, ValueError):
        raise Hint(f"your {what} could not be read as an array of numbers (a ragged list, "
                   "or text?)") from None
    if arr.shape != tuple(shape):
        raise Hint(f"your {what} has shape {arr.shape}, but it should have shape "
                   f"{tuple(shape)}")
    if not np.all(np.isfinite(arr)):
        raise Hint(f"your {what} contains NaN or infinity")
    return arr


def number(answer: Any, what: str, *, complex_ok: bool = False) -> float | complex:
    """Read ``answer`` as one finite number (complex if ``complex_ok``), or raise :class:`Hint`."""
    if answer is None:
        raise Hint(f"no answer yet: replace None by your {what}")
    try:
        x: float | complex = complex(answer) if complex_ok else float(answer)
    except (TypeError, ValueError):
        raise Hint(f"your {what} should be a single number; got {type(answer).__name__}") \
            from None
    if not np.isfinite(x):
        raise Hint(f"your {what} is not finite")
    return x


def labels(answer: Any, what: str) -> list[int]:
    """Read ``answer`` as a list of integers (agent or edge numbers), or raise :class:`Hint`."""
    if answer is None:
        raise Hint(f"no answer yet: replace None by your {what}")
    if isinstance(answer, (str, bytes)):
        raise Hint(f"your {what} should be a list of numbers, not text")
    try:
        values = [float(v) for v in answer]
    except (TypeError, ValueError):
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
    except TypeError:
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
        raise Hint(f"give your {what} as a function (with def or lambda); got "
                   f"{type(answer).__name__}")
    return answer


def call(fun: Callable[..., Any], *args: Any) -> Any:
    """Call the student's function; an exception becomes a :class:`Hint` with its message."""
    try:
        with np.errstate(all="raise"):
            return fun(*args)
    except Hint:
        raise
    except Exception as exc:
        raise Hint(f"your function raised {type(exc).__name__}: {exc}") from None


# ------------------------------------------------------------------------ comparing
def close(a: Any, b: Any, rtol: float = RTOL) -> bool:
    """Whether ``a`` and ``b`` agree to ``rtol`` relative to the size of ``b`` (at least 1)."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        return False
    scale = max(1.0, float(np.abs(b).max(initial=0.0)))
    return bool(np.abs(a - b).max(initial=0.0) <= rtol * scale)


def set_score(given: set, expected: set, max_score: int) -> tuple[int, list, list]:
    """Score a set-valued answer: ``max_score`` less one per item too many or missing.

    Returns ``(score, extra, missing)`` (never below 0; ``extra`` and ``missing`` sorted).

    Examples
    --------
    >>> set_score({1, 3}, {1, 2}, 2)
    (0, [3], [2])
    """
    extra, missing = sorted(given - expected), sorted(expected - given)
    return max(0, max_score - len(extra) - len(missing)), extra, missing


def first_difference(a: np.ndarray, b: np.ndarray) -> str:
    """Return the 1-based index ``(i, j, ...)`` where ``a`` and ``b`` differ most."""
    idx = np.unravel_index(int(np.argmax(np.abs(a - b))), a.shape)
    return "(" + ", ".join(str(int(i) + 1) for i in idx) + ")"
