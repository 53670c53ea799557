"""Exercises of lesson 00 (start here): reading a Laplacian and a hypothesis report."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ... import graphs, hypotheses
from ...system import MultiAgentSystem
from ._template import Mark, close, exercise, first_difference, matrix, names, set_score


@exercise("00.1", "the adjacency matrix behind a Laplacian", max_score=2)
def check_adjacency_from_laplacian(L: ArrayLike, adjacency: Any) -> Mark:
    """Exercise 00.1: recover the weighted adjacency matrix ``[a_ij]`` from ``L = D - A``.

    Full marks for the adjacency matrix; 1 point for its transpose (the weights are right,
    the direction "i listens to j" is not).

    Examples
    --------
    >>> L = [[1, -1], [0, 0]]
    >>> check_adjacency_from_laplacian(L, [[0, 1], [0, 0]]).status
    'correct'
    >>> check_adjacency_from_laplacian(L, [[0, 0], [1, 0]]).evidence["score"]
    1
    """
    Lm = np.asarray(L, dtype=float)
    if Lm.ndim != 2 or Lm.shape[0] != Lm.shape[1]:
        raise ValueError(f"L must be a square N x N matrix; got shape {Lm.shape}")
    expected = graphs.validate_adjacency(np.diag(np.diag(Lm)) - Lm)
    if not np.allclose(graphs.laplacian(expected), Lm):
        raise ValueError("L is not a Laplacian: its rows do not sum to zero")
    A = matrix(adjacency, expected.shape, "adjacency matrix")
    if close(A, expected):
        return Mark(2, "off the diagonal a_ij = -l_ij, and the diagonal of A is zero.", A)
    if np.any(np.diag(A) != 0):
        return Mark(0, "the diagonal of an adjacency matrix is zero (an agent does not listen "
                    "to itself); the diagonal of L holds the in-degrees D")
    if np.any(A < 0):
        return Mark(0, "weights a_ij are never negative: mind the sign of the off-diagonal "
                    "entries of L = D - A")
    if close(A.T, expected):
        return Mark(1, "the weights are right but you have the transpose: row i of L "
                    "describes the agents that agent i listens to")
    return Mark(0, f"entry {first_difference(A, expected)} (row, column, 1-based) differs")


@exercise("00.2", "the hypotheses that fail for the alternative reading", max_score=2)
def check_failed_hypotheses(system: MultiAgentSystem, keys: Any) -> Mark:
    """Exercise 00.2: name the hypotheses (keys of :func:`lessonlib.hypotheses.report`) that fail.

    Two points, less one for each name too many or missing (never below 0).

    Examples
    --------
    >>> import lessonlib as ll
    >>> s = ll.examples.paper().system
    >>> check_failed_hypotheses(s, ["stabilizable"]).status
    'not yet'
    """
    report = hypotheses.report(system)
    expected = set(report.failed)
    given = names(keys, list(report), "hypothesis names")
    score, holding, missing = set_score(given, expected, 2)
    if not holding and not missing:
        return Mark(2, "those are exactly the ones that fail.", sorted(given))
    parts = []
    if holding:
        parts.append(f"{holding} hold(s) for this system: read its detail in the report")
    if missing:
        parts.append(f"{len(missing)} more hypothesis(es) fail(s): look at every row")
    return Mark(score, "; ".join(parts))
