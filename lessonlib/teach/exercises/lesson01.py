"""Exercises of lesson 01 (graphs and Laplacians): L, Procedure 1, one L_k, the roots.

Agents and edges are numbered from 1 in every answer and message, as in the paper.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ... import graphs
from ..._format import agents
from ._template import Hint, Mark, close, exercise, first_difference, labels, matrix, set_score


@exercise("01.1", "the Laplacian of a weighted digraph", max_score=2)
def check_laplacian(adjacency: ArrayLike, L: Any) -> Mark:
    """Exercise 01.1: the Laplacian ``L = D - A`` (``D`` the in-degrees) of a weighted graph.

    Full marks for ``L``; 1 point when a single row is wrong (the idea is right).

    Examples
    --------
    >>> adj = [[0, 0], [2, 0]]
    >>> check_laplacian(adj, [[0, 0], [-2, 2]]).status
    'correct'
    >>> check_laplacian(adj, [[0, 0], [2, -2]]).sentence.split(":")[0]
    'the signs are reversed'
    """
    adj = graphs.validate_adjacency(adjacency)
    expected = graphs.laplacian(adj)
    M = matrix(L, expected.shape, "Laplacian")
    if close(M, expected):
        return Mark(2, "every row sums to zero and the diagonal holds the in-degrees.", M)
    if close(M, -expected):
        return Mark(0, "the signs are reversed: L = D - A has the in-degrees (non-negative) on "
                    "its diagonal")
    if close(M, np.diag(adj.sum(axis=0)) - adj.T) or close(M.T, expected):
        return Mark(0, "you have the transpose (or the out-degrees): row i of L belongs to "
                    "agent i and the agents it listens to, row i of the adjacency")
    rows = [i for i in range(M.shape[0]) if not close(M[i], expected[i])]
    unbalanced = [i for i in range(M.shape[0]) if not np.isclose(M[i].sum(), 0)]
    why = (f"row(s) {agents(unbalanced)} do not sum to zero, as every row of a Laplacian does"
           if unbalanced else f"entry {first_difference(M, expected)} (row, column, 1-based) "
           "differs")
    return Mark(1 if len(rows) == 1 else 0, why)


def _pairs(answer: Any, N: int) -> list[tuple[int, int]]:
    if answer is None:
        raise Hint("no answer yet: replace None by a list of pairs (i, j)")
    try:
        given = [tuple(labels(e, "edge")) for e in answer]
    except (Hint, TypeError):
        raise Hint("give a list of pairs of agent numbers, like [(2, 1), ...]") from None
    if any(len(e) != 2 for e in given):
        raise Hint("every edge is a pair (i, j): agent i listens to agent j")
    bad = sorted({v for e in given for v in e if not 1 <= v <= N})
    if bad:
        raise Hint(f"{bad} are not agents: they are numbered 1..{N}")
    return given  # type: ignore[return-value]


@exercise("01.2", "the edges in the order of Procedure 1", max_score=2)
def check_procedure1_edges(adjacency: ArrayLike, edges: Any) -> Mark:
    """Exercise 01.2: the edges ``(i, j)`` ("i listens to j"), 1-based, in Procedure 1's order.

    Full marks for the list; 1 point for the right edges in another order.

    Examples
    --------
    >>> adj = [[0, 1, 0], [0, 0, 0], [1, 1, 0]]
    >>> check_procedure1_edges(adj, [(1, 2), (3, 1), (3, 2)]).status
    'correct'
    >>> check_procedure1_edges(adj, [(3, 1), (1, 2), (3, 2)]).evidence["score"]
    1
    """
    adj = graphs.validate_adjacency(adjacency)
    expected = [(i + 1, j + 1) for i, j in graphs.procedure1_edges(adj)]
    given = _pairs(edges, adj.shape[0])
    if given == expected:
        return Mark(2, f"r = {len(expected)} edges, numbered k = 1..r.", given)
    if sorted(given) == sorted(expected):
        return Mark(1, "the edges are right but not in Procedure 1's order: the outer loop "
                    "runs over the listener i = 1..N, the inner one over its neighbours j in "
                    "increasing order")
    if set(given) == {(j, i) for i, j in expected}:
        return Mark(0, "the direction is reversed: (i, j) means that agent i listens to agent "
                    "j, i.e. a_ij > 0 in row i")
    wrong = [e for e in given if e not in expected]
    if wrong:
        return Mark(0, f"{wrong[0]} is not an edge of this graph"
                    + (" (though the reverse is)" if wrong[0][::-1] in expected else ""))
    return Mark(0, f"you listed {len(given)} edges; count the nonzero a_ij again")


@exercise("01.3", "one per-edge Laplacian", max_score=1)
def check_edge_laplacian(adjacency: ArrayLike, k: int, Lk: Any) -> Mark:
    """Exercise 01.3: the per-edge Laplacian ``L_k`` of edge ``k`` (1-based, Procedure 1).

    Examples
    --------
    >>> adj = [[0, 1, 0], [0, 0, 0], [1, 1, 0]]
    >>> check_edge_laplacian(adj, 2, [[0, 0, 0], [0, 0, 0], [-1, 0, 1]]).status
    'correct'
    """
    adj = graphs.validate_adjacency(adjacency)
    stack = graphs.edge_laplacians(adj)
    if not 1 <= int(k) <= stack.shape[0]:
        raise ValueError(f"k must be an edge number 1..{stack.shape[0]}; got {k}")
    expected = stack[int(k) - 1]
    got = matrix(Lk, expected.shape, f"L_{k}")
    if close(got, expected):
        return Mark(1, "one nonzero row, that of the listener, summing to zero.", got)
    other = [m + 1 for m in range(stack.shape[0]) if close(got, stack[m])]
    if other:
        return Mark(0, f"that is the L_k of another edge: number the edges with Procedure 1 "
                    f"and take edge {k}")
    if close(got, -expected) or close(got.T, expected):
        return Mark(0, "right edge, but L_k is the Laplacian of the graph with that edge "
                    "alone: +a_ij at (i, i) and -a_ij at (i, j)")
    return Mark(0, f"entry {first_difference(got, expected)} (row, column, 1-based) differs")


@exercise("01.4", "the roots of a digraph", max_score=2)
def check_roots(adjacency: ArrayLike, roots: Any) -> Mark:
    """Exercise 01.4: the roots (agents whose state reaches every agent), 1-based.

    Two points, less one for each agent too many or missing (never below 0).

    Examples
    --------
    >>> adj = [[0, 1], [0, 0]]   # agent 1 listens to agent 2: agent 2 is the root
    >>> check_roots(adj, [2]).status, check_roots(adj, [1]).evidence["score"]
    ('correct', 0)
    """
    adj = graphs.validate_adjacency(adjacency)
    N = adj.shape[0]
    expected = {r + 1 for r in graphs.roots(adj)}
    given = set(labels(roots, "list of roots"))
    bad = sorted(v for v in given if not 1 <= v <= N)
    if bad:
        raise Hint(f"{bad} are not agents: they are numbered 1..{N}")
    if given == expected:
        tail = ("no agent reaches every other, so the graph has no directed spanning tree"
                if not expected else "a directed spanning tree can grow from any of them")
        return Mark(2, tail + ".", sorted(given))
    score, extra, missing = set_score(given, expected, 2)
    parts = []
    for v in extra[:1]:
        missed = np.flatnonzero(~graphs.reachable_from(adj, v - 1))
        parts.append(f"agent {v} is not a root: its state never reaches agent(s) "
                     f"{agents(missed)} (follow the arrows j -> i, the direction in which "
                     "information flows)")
    if missing:
        parts.append(f"{len(missing)} more agent(s) reach every other one")
    return Mark(score, "; ".join(parts))
