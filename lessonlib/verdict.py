"""One result type for every yes/no question lessonlib answers: a verdict, its evidence, a sentence.

A bound certified (Theorem 1), a hypothesis, a simulated trend, delays stable, a student's
answer: each is a :class:`Verdict`: the word (``status``), whether it is good news (``holds``:
``True``, ``False``, or ``None``: undecided), the numbers (``evidence``) and a sentence.
``proven=False`` marks a "yes" on an unproven criterion (the LMI as printed, whose V_4 step
has a gap): never shown as a plain tick. For example:

>>> v = Verdict("converging", True, "the error falls by 1e-6 over 10 s", {"rate": -1.4})
>>> bool(v), str(v)
(True, '✔ converging: the error falls by 1e-6 over 10 s')
>>> Verdict("undecided", None, "simulate longer").mark
'?'
"""

from __future__ import annotations

import html
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

#: MIME type of a verdict's machine-readable form in a notebook's outputs (read by the grader
#: and by the tests that look at executed lessons).
MIME = "application/vnd.lessonlib.verdict+json"
#: Colour and mark of each kind of verdict: never colour alone (the mark and the word stay).
_STYLES = {
    "yes": ("#1b7837", "✔"),
    "unproven": ("#6a3d9a", "✔?"),
    "no": ("#b2182b", "✘"),
    "undecided": ("#8c510a", "?"),
}


@dataclass(frozen=True)
class Verdict:
    """A verdict with its evidence and a sentence.

    Attributes
    ----------
    status : str
        The answer in one or two words (``"certified"``, ``"holds"``, ``"converging"``,
        ``"stable"``, ``"correct"``, ``"not certified"``, ``"undecided"``, ...).
    holds : bool or None
        ``True`` for a yes, ``False`` for a no, ``None`` when it could not be decided
        (a solver stopped by a limit, roots too close to the imaginary axis, a run too short).
    sentence : str
        What was found, with the numbers, in plain words.
    evidence : mapping
        The numbers behind the verdict, by name.
    proven : bool
        ``False`` when a yes rests on an unproven criterion (shown as "✔?", not "✔").
    subject : str
        What was judged (a hypothesis's name, an exercise's title); may be empty.

    Examples
    --------
    A yes of the LMI as printed rests on the unproven V_4 step: it is shown as "✔?":

    >>> v = Verdict("certified", True, "margin 0.02", proven=False, subject="Theorem 1")
    >>> bool(v), v.kind, str(v)
    (True, 'unproven', 'Theorem 1: ✔? certified: margin 0.02')
    >>> Verdict("undecided", None, "the solver stopped").kind
    'undecided'
    """

    status: str
    holds: bool | None
    sentence: str = ""
    evidence: Mapping[str, Any] = field(default_factory=dict)
    proven: bool = True
    subject: str = ""

    def __bool__(self) -> bool:
        return self.holds is True

    @property
    def kind(self) -> str:
        """``"yes"``, ``"unproven"``, ``"no"`` or ``"undecided"`` (a key of ``_STYLES``)."""
        if self.holds is None:
            return "undecided"
        if self.holds:
            return "yes" if self.proven else "unproven"
        return "no"

    @property
    def mark(self) -> str:
        """The symbol shown before the status (never colour alone)."""
        return _STYLES[self.kind][1]

    def __str__(self) -> str:
        head = f"{self.subject}: " if self.subject else ""
        tail = f": {self.sentence}" if self.sentence else ""
        return f"{head}{self.mark} {self.status}{tail}"

    def to_json(self) -> dict[str, Any]:
        """Return the verdict as JSON-ready data (numbers as floats, the rest as text)."""
        def plain(value: Any) -> Any:
            if isinstance(value, (bool, int, float, str)) or value is None:
                return value
            if isinstance(value, (list, tuple)):
                return [plain(v) for v in value]
            try:
                return float(value)
            except (TypeError, ValueError):
                return str(value)

        return {"status": self.status, "holds": self.holds, "sentence": self.sentence,
                "proven": self.proven, "subject": self.subject,
                **{str(k): plain(v) for k, v in self.evidence.items()}}

    def _repr_mimebundle_(self, include: Any = None, exclude: Any = None) -> dict[str, Any]:
        return {"text/plain": str(self), "text/html": self._repr_html_(), MIME: self.to_json()}

    def _repr_html_(self) -> str:
        colour, mark = _STYLES[self.kind]
        head = f"<b>{html.escape(self.subject)}</b>: " if self.subject else ""
        tail = f": {html.escape(self.sentence)}" if self.sentence else ""
        return (f"<div style='border-left:4px solid {colour};padding:2px 8px'>{head}"
                f"<span style='color:{colour};font-weight:bold'>{html.escape(mark)} "
                f"{html.escape(self.status)}</span>{tail}</div>")
