"""Look at what each executed notebook shows, not only that it runs (a pytest plugin on nbval).

nbval runs every notebook cell as a test item and keeps the cell's outputs
(``item.test_outputs``). After the last cell of each notebook this plugin adds one more
item, ``<notebook>::what it shows``, which reads those outputs and fails when

* an output is a bare ``<Figure size ...>`` (or ``<Axes ...>``) text: a figure that a
  front-end would not draw;
* a cell tagged ``figure`` shows no ``image/png``;
* an image has no alternative text (the ``<img alt=...>`` of ``text/html``);
* a cell printed a traceback (a widget callback's error, which nbval itself does not see);
* a check of an exercise (a ``Verdict`` displayed with the ``application/vnd.lessonlib.
  verdict+json`` data of an exercise) says "not yet": the committed notebooks hold the
  worked solutions, so every check must pass, except in a cell tagged ``slip`` (one that
  shows what a common mistake gets back);
* an exercise's check has no cell tagged ``answer`` before it, or no cell tagged
  ``solution`` between that answer cell and the check (the student edition removes the
  solution cells, so the answer cell must be what the student edits);
* the answer is on the page already: one of the ``answer_text`` renderings of an accepted
  answer (its evidence) appears in an output of a cell *before* the exercise's ``answer``
  cell, so that the student could copy it instead of working it out.

Every rule is a function of the outputs (``problems``), so tests can try it on made-up
outputs (tests/test_notebook_outputs.py).
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterable

import pytest

BARE_REPR = re.compile(r"^<(Figure size|Axes|matplotlib\.\w+)[^>]*>$")
FEEDBACK_MIME = "application/vnd.lessonlib.verdict+json"
#: The outputs a reader sees (searched for answers printed before their exercise).
VISIBLE = ("text/plain", "text/html", "text/markdown", "text/latex")


def _texts(output: dict) -> list[str]:
    if output.get("output_type") == "stream":
        return [output.get("text", "")]
    data = output.get("data", {})
    return [str(data.get("text/plain", ""))]


def _verdict(output: dict) -> dict | None:
    verdict = output.get("data", {}).get(FEEDBACK_MIME)
    if isinstance(verdict, str):
        verdict = json.loads(verdict)
    return verdict if isinstance(verdict, dict) and verdict.get("exercise") else None


def _flat(text: str) -> str:
    """Whitespace-insensitive form: runs of white space become one, none after '[' or before ']'."""
    text = re.sub(r"\s+", " ", text)
    return re.sub(r"\s+\]", "]", re.sub(r"\[\s+", "[", text))


def shown_text(outputs: list[dict]) -> str:
    """Everything the outputs show as text (streams and the visible mime types), flattened."""
    parts = []
    for o in outputs:
        if o.get("output_type") == "stream":
            parts.append(str(o.get("text", "")))
        data = o.get("data", {})
        parts += [str(data[m]) if not isinstance(data[m], list) else "".join(data[m])
                  for m in VISIBLE if m in data]
    return _flat(re.sub(r"data:image/[a-z]+;base64,[A-Za-z0-9+/=]+", "", "\n".join(parts)))


NUMBER = re.compile(r"-?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def _digits(number: str) -> int:
    """Significant digits written in ``number`` (``"0.19"``: 2, ``"1.235"``: 4)."""
    mantissa = re.split(r"[eE]", number)[0].replace("-", "").replace(".", "")
    return max(1, len(mantissa.lstrip("0")))


def appears(needle: str, text: str) -> bool:
    """Whether ``needle`` is shown in ``text`` (flattened).

    A needle that is one number matches a number of the text that rounds to it at the
    needle's precision: ``0.37`` is found in ``0.3719`` (the student could copy that) but
    not in ``10.37``, ``-0.37`` or ``0.3751``. Any other needle is looked for as it is.
    """
    needle = _flat(needle).strip()
    if not needle:
        return False
    if NUMBER.fullmatch(needle):
        digits, target = _digits(needle), float(needle)
        form = f"{{:.{digits}g}}"
        return any(form.format(float(m.group())) == form.format(target)
                   for m in NUMBER.finditer(text))
    return needle in text


def answer_problems(cells: list[tuple[int, list[str], list[dict]]]) -> list[str]:
    """The exercise rules: each check has its answer and solution cells, no answer shown early."""
    found = []
    for pos, (index, tags, outputs) in enumerate(cells):
        for o in outputs:
            verdict = _verdict(o)
            if verdict is None or "slip" in tags:
                continue
            number = verdict["exercise"]
            answers = [p for p in range(pos) if "answer" in cells[p][1]]
            if not answers:
                found.append(f"cell {index}: the check of exercise {number!r} has no cell "
                             "tagged 'answer' before it")
                continue
            start = answers[-1]
            if not any("solution" in cells[p][1] for p in range(start + 1, pos)):
                found.append(f"cell {index}: exercise {number!r} has no cell tagged "
                             "'solution' between its answer cell and its check")
            if not verdict.get("holds"):
                continue
            for text in verdict.get("answer_text") or []:
                where = [cells[p][0] for p in range(start)
                         if appears(str(text), shown_text(cells[p][2]))]
                if where:
                    found.append(f"cell {index}: the answer of exercise {number!r} "
                                 f"({text!r}) is on the page before its answer cell "
                                 f"{cells[start][0]}: cell {where[0]} shows it")
    return found


def problems(cells: Iterable[tuple[int, list[str], list[dict]]]) -> list[str]:
    """Return what is wrong with the outputs of ``(index, tags, outputs)`` cells, in words."""
    cells = list(cells)
    found = []
    for index, tags, outputs in cells:
        images = [o for o in outputs if "image/png" in o.get("data", {})]
        for o in outputs:
            data = o.get("data", {})
            plain = str(data.get("text/plain", "")).strip()
            if BARE_REPR.match(plain) and "image/png" not in data:
                found.append(f"cell {index}: shows the text {plain!r} instead of a picture")
            if "image/png" in data:
                html = str(data.get("text/html", ""))
                if not re.search(r"alt=(\"[^\"]+\"|'[^']+')", html):
                    found.append(f"cell {index}: an image without alternative text")
            if o.get("output_type") == "stream" and "Traceback (most recent call last)" in \
                    o.get("text", ""):
                found.append(f"cell {index}: printed a traceback")
            if FEEDBACK_MIME in data:
                verdict = data[FEEDBACK_MIME]
                if isinstance(verdict, str):
                    verdict = json.loads(verdict)
                if verdict.get("exercise") and not verdict.get("holds") and "slip" not in tags:
                    found.append(f"cell {index}: the check of exercise "
                                 f"{verdict.get('exercise')!r} fails on the worked solution")
        if "figure" in tags and not images:
            found.append(f"cell {index}: tagged 'figure' but shows no image/png")
    return found + answer_problems(cells)


class WhatItShows(pytest.Item):
    """The extra item after a notebook's cells: checks their outputs with :func:`problems`."""

    def __init__(self, *, cells: list[pytest.Item], **kwargs) -> None:
        super().__init__(**kwargs)
        self.cells = cells

    def runtest(self) -> None:
        observed = []
        for item in self.cells:
            outputs = getattr(item, "test_outputs", None)
            if outputs is None:  # skipped or failed before running: nothing to judge
                continue
            tags = list(item.cell.get("metadata", {}).get("tags", []))
            observed.append((item.cell_num, tags, [dict(o) for o in outputs]))
        found = problems(observed)
        if found:
            raise AssertionError("\n".join(found))

    def reportinfo(self):
        return self.path, None, f"{self.parent.name}: what it shows"


def pytest_collection_modifyitems(session, config, items) -> None:
    """Append a :class:`WhatItShows` item after the last cell of each notebook."""
    out, current = [], []
    for item in items:
        if current and item.parent is not current[0].parent:
            out.append(_inspector(current))
            current = []
        if type(item).__name__ == "IPyNbCell":
            current.append(item)
        out.append(item)
    if current:
        out.append(_inspector(current))
    items[:] = out


def _inspector(cells: list[pytest.Item]) -> pytest.Item:
    return WhatItShows.from_parent(cells[0].parent, name="what it shows", cells=list(cells))
