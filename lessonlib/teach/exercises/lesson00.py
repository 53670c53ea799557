"""Exercises of lesson 00 (start here): read a Laplacian and a hypothesis report."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ... import graphs, hypotheses
from ...system import MultiAgentSystem
from ._template import Mark, close, exercise, matrix, names


@exercise("00.1", "the adjacency matrix behind a Laplacian", max_score=2)
def check_adjacency_from_laplacian(L: ArrayLike, adjacency: Any) -> Mark:
    """Exercise 00.1: recover the weighted adjacency ``[a_ij]`` from ``L = D - A``.

    Examples
    --------
    >>> check_adjacency_from_laplacian([[1, -1], [0, 0]], [[0, 0], [1, 0]]).sentence
    'wrong: that is the transpose; row i of L describes whom agent i listens to (0/2 points)'
    """
    Lm = np.asarray(L, dtype=float)
    expected = graphs.validate_adjacency(np.diag(np.diag(Lm)) - Lm)
    if not np.allclose(graphs.laplacian(expected), Lm):
        raise ValueError("L is not a Laplacian: its rows do not sum to zero")
    A = matrix(adjacency, expected.shape, "adjacency matrix")
    if close(A, expected):
        return Mark(2, "off the diagonal a_ij = -l_ij, and the diagonal of A is zero.", A)
    if np.any(np.diag(A) != 0):
        return Mark(0, "wrong: the diagonal of an adjacency matrix is zero (no agent listens "
                    "to itself); the diagonal of L holds the in-degrees")
    if np.any(A < 0):
        return Mark(0, "wrong: weights are never negative; mind the sign in L = D - A")
    if close(A.T, expected):
        return Mark(0, "wrong: that is the transpose; row i of L describes whom agent i "
                    "listens to")
    return Mark(0, "wrong: some entries differ from -l_ij")


@exercise("00.2", "the hypotheses that fail for the alternative reading", max_score=2)
def check_failed_hypotheses(system: MultiAgentSystem, keys: Any) -> Mark:
    """Exercise 00.2: the keys of :func:`lessonlib.hypotheses.report` that fail.

    Two points, less one per name too many or missing.

    Examples
    --------
    >>> import lessonlib as ll
    >>> check_failed_hypotheses(ll.examples.paper(), ["stabilizable"]).status
    'not yet'
    """
    report = hypotheses.report(system)
    expected, given = set(report.failed), names(keys, list(report), "hypothesis names")
    extra, missing = given - expected, expected - given
    if not extra and not missing:
        return Mark(2, "those are exactly the ones that fail.", sorted(given))
    parts = ([f"{sorted(extra)} hold(s) here: read its row again"] if extra else []) + (
        [f"{len(missing)} more fail(s): read every row"] if missing else [])
    return Mark(max(0, 2 - len(extra) - len(missing)), "; ".join(parts))
