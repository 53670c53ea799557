"""Every public name of the paper-facing modules shows how to use it beside the paper.

Issue 13, "a library a student can read beside the paper": each public function and class
defined in these modules has a numpydoc ``Examples`` section with at least one ``>>>``
line, which the suite runs (``--doctest-modules`` in pyproject's addopts). Module
docstrings carry no ``Examples`` heading (the Sphinx site would get the label twice).
"""

from __future__ import annotations

import importlib
import inspect
import re

import pytest

MODULES = ["system", "graphs", "lemma1", "protocol", "hypotheses", "examples", "inequalities",
           "theorem1", "lmi", "exact", "delays", "simulation", "dde", "verdict", "beyond.roots",
           "beyond.margins", "beyond.compare", "beyond.enclosure"]

HEADING = re.compile(r"^(\w[\w ]*)\n-{3,}$", flags=re.M)


def sections(doc: str) -> dict[str, str]:
    """A numpydoc docstring's sections by heading (``Examples``: the text below it)."""
    found = list(HEADING.finditer(doc))
    return {m.group(1): doc[m.end():found[i + 1].start() if i + 1 < len(found) else len(doc)]
            for i, m in enumerate(found)}


def public(module) -> list[tuple[str, object]]:
    """The public functions and classes defined in ``module`` (its ``__all__`` if it has one)."""
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n in vars(module) if not n.startswith("_")]
    out, seen = [], set()
    for name in names:
        obj = getattr(module, name)
        defined_here = getattr(obj, "__module__", None) == module.__name__
        if (inspect.isclass(obj) or callable(obj)) and defined_here and id(obj) not in seen:
            seen.add(id(obj))  # lmi.Theorem1 is lmi.Engine under another name
            out.append((name, obj))
    return out


def has_examples(obj: object) -> bool:
    examples = sections(inspect.getdoc(obj) or "").get("Examples", "")
    return any(line.lstrip().startswith(">>>") for line in examples.splitlines())


@pytest.mark.parametrize("name", MODULES)
def test_every_public_name_has_an_examples_section(name):
    module = importlib.import_module(f"lessonlib.{name}")
    names = public(module)
    assert names, f"lessonlib.{name} defines no public function or class?"
    missing = [n for n, obj in names if not has_examples(obj)]
    assert not missing, (f"lessonlib.{name}: {len(missing)} of {len(names)} public names have "
                         f"no numpydoc Examples section with a >>> line: {', '.join(missing)}")


@pytest.mark.parametrize("name", MODULES)
def test_module_docstrings_have_no_examples_heading(name):
    doc = inspect.getdoc(importlib.import_module(f"lessonlib.{name}")) or ""
    assert "Examples" not in sections(doc), (
        f"lessonlib.{name}'s module docstring has an Examples heading: it duplicates a label "
        "in the Sphinx site; put the examples in the functions' and classes' docstrings")


def test_the_checker_sees_what_it_should():
    def documented():
        """Do nothing.

        Examples
        --------
        >>> 1 + 1
        2
        """

    def prose_only():
        """Do nothing.

        Examples
        --------
        Call it.

        Notes
        -----
        >>> 1  # under Notes, not Examples
        1
        """

    assert has_examples(documented) and not has_examples(prose_only)
    from lessonlib import lmi

    assert sum(obj is lmi.Engine for _, obj in public(lmi)) == 1
    assert "validate_mu" not in dict(public(lmi))  # re-exported from lessonlib._certify
