"""Exercises of lesson 00 (start here): read a Laplacian and a hypothesis report."""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import examples, hypotheses
from ._template import Mark, close, exercise, matrix, names

#: The Laplacian of exercise 00.1: a weighted directed ring.
GIVEN_LAPLACIAN = np.array([[1.0, -1.0, 0.0], [0.0, 2.0, -2.0], [-0.5, 0.0, 0.5]])


@exercise("00.1", "the adjacency matrix behind a Laplacian", max_score=2)
def check_adjacency_from_laplacian(adjacency: Any) -> list:
    """Exercise 00.1: the weighted adjacency ``[a_ij]`` behind :data:`GIVEN_LAPLACIAN`.

    Examples
    --------
    >>> check_adjacency_from_laplacian(GIVEN_LAPLACIAN).status
    'not yet'
    """
    return matrix(adjacency, GIVEN_LAPLACIAN.shape, "adjacency matrix")


@check_adjacency_from_laplacian.scores
def _score_adjacency(data: list) -> Mark:
    A, expected = np.array(data), np.diag(np.diag(GIVEN_LAPLACIAN)) - GIVEN_LAPLACIAN
    if close(A, expected):
        return Mark(2, "off the diagonal a_ij = -l_ij, and the diagonal of A is zero.")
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
def check_failed_hypotheses(keys: Any) -> list[str]:
    """Check the keys of :func:`lessonlib.hypotheses.report` failing for the alternative reading.

    :func:`lessonlib.examples.paper_alternative`: two points less one per name too many or
    missing.

    Examples
    --------
    >>> check_failed_hypotheses(["stabilizable"]).status
    'not yet'
    """
    return names(keys, list(hypotheses.report(examples.paper_alternative())), "hypothesis names")


@check_failed_hypotheses.scores
def _score_failed(data: list[str]) -> Mark:
    expected, given = set(hypotheses.report(examples.paper_alternative()).failed), set(data)
    extra, missing = given - expected, expected - given
    if not extra and not missing:
        return Mark(2, "those are exactly the ones that fail.")
    parts = ([f"{sorted(extra)} hold(s) here: read its row again"] if extra else []) + (
        [f"{len(missing)} more fail(s): read every row"] if missing else [])
    return Mark(max(0, 2 - len(extra) - len(missing)), "; ".join(parts))
