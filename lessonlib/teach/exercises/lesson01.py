"""Exercises of lesson 01: write the Laplacian, Procedure 1, the L_k and the roots yourself.

Each answer is a function, run on seeded random weighted digraphs the lesson does not show,
beside lessonlib's; the lessonlib function it replaces raises while it runs.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import graphs
from ._template import Mark, exercise, on_cases, share


def _graphs(seed: int, tree: bool = True) -> list[tuple[np.ndarray]]:
    """Six seeded weighted digraphs of 2 to 6 agents (``tree=False``: two without a spanning
    tree, four with one whose roots are not agent 1 alone)."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(6):
        N = int(rng.integers(3, 7)) if not tree else int(rng.integers(2, 7))
        adj = graphs.random_digraph(N, 0.15, seed=seed + k, weights=(0.5, 3.0))
        if not tree:
            perm = rng.permutation(N)  # relabel: the root is anywhere
            adj = adj[np.ix_(perm, perm)]
            if k >= 4:  # cut every edge into one agent's component: no spanning tree
                adj[:, perm[0]] = 0.0
                adj[perm[0], :] = 0.0
        out.append((adj,))
    return out


def _pairs_equal(got: Any, want: list) -> bool:
    try:
        return [tuple(int(v) for v in e) for e in got] == [tuple(e) for e in want]
    except Exception:
        return False


@exercise("01.1", "write L = D - A", max_score=2)
def check_laplacian(laplacian: Any) -> Mark:
    """Exercise 01.1: ``laplacian(adjacency)`` returns ``L = D - A``, D the in-degrees.

    Examples
    --------
    >>> import numpy as np
    >>> check_laplacian(lambda A: A - np.diag(A.sum(axis=1))).sentence
    'wrong on 6 of 6 random weighted digraphs: the signs are reversed (0/2 points)'
    """
    cases = _graphs(101)
    right, why = on_cases(laplacian, "laplacian(adjacency)", cases, graphs.laplacian, {
        "the signs are reversed": lambda A: -graphs.laplacian(A),
        "the out-degrees (column sums) are on the diagonal":
            lambda A: np.diag(A.sum(axis=0)) - A,
        "that is the transpose of L": lambda A: graphs.laplacian(A).T,
    }, replaces=[graphs.laplacian])
    if right == len(cases):
        return Mark(2, f"right on all {len(cases)} random weighted digraphs.", laplacian)
    return Mark(share(2, right, len(cases)), f"wrong on {len(cases) - right} of {len(cases)} "
                f"random weighted digraphs" + (f": {why}" if why else ""))


@exercise("01.2", "write Procedure 1", max_score=2)
def check_procedure1(procedure1: Any) -> Mark:
    """Exercise 01.2: ``procedure1(adjacency)``: the edges ``(i, j)``, 1-based, in order.

    Examples
    --------
    >>> check_procedure1(lambda A: [(1, 1)]).status
    'not yet'
    """
    cases = _graphs(202)

    def paper(A: np.ndarray) -> list[tuple[int, int]]:
        return [(i + 1, j + 1) for i, j in graphs.procedure1_edges(A)]

    right, why = on_cases(procedure1, "procedure1(adjacency)", cases, paper, {
        "the pairs are 0-based; the paper numbers agents from 1":
            lambda A: graphs.procedure1_edges(A),
        "each pair is written (j, i), as an arrow; Procedure 1 writes (listener, neighbour)":
            lambda A: [(j, i) for i, j in paper(A)],
        "the edges are in column order; Procedure 1 goes listener by listener":
            lambda A: sorted(paper(A), key=lambda e: (e[1], e[0])),
    }, replaces=[graphs.procedure1_edges], same=_pairs_equal)
    if right == len(cases):
        return Mark(2, f"right on all {len(cases)} random digraphs.", procedure1)
    return Mark(share(2, right, len(cases)), f"wrong on {len(cases) - right} of {len(cases)} "
                "random digraphs" + (f": {why}" if why else ""))


@exercise("01.3", "write the per-edge Laplacians L_k", max_score=2)
def check_edge_laplacians(edge_laplacians: Any) -> Mark:
    """Exercise 01.3: ``edge_laplacians(adjacency)``: the stack ``L_k``, shape ``(r, N, N)``.

    Examples
    --------
    >>> import numpy as np
    >>> check_edge_laplacians(lambda A: np.zeros((1, len(A), len(A)))).status
    'not yet'
    """
    cases = _graphs(303)
    right, why = on_cases(edge_laplacians, "edge_laplacians(adjacency)", cases,
                          graphs.edge_laplacians, {
        "the signs are reversed": lambda A: -graphs.edge_laplacians(A),
        "each L_k is transposed": lambda A: np.swapaxes(graphs.edge_laplacians(A), 1, 2),
    }, replaces=[graphs.edge_laplacians])
    if right == len(cases):
        return Mark(2, f"right on all {len(cases)} random digraphs; they sum to L.",
                    edge_laplacians)
    return Mark(share(2, right, len(cases)), f"wrong on {len(cases) - right} of {len(cases)} "
                "random digraphs" + (f": {why}" if why else ""))


@exercise("01.4", "write the search for roots", max_score=2)
def check_roots(roots: Any) -> Mark:
    """Exercise 01.4: ``roots(adjacency)``: the agents (1-based) whose state reaches everyone.

    Examples
    --------
    >>> import lessonlib as ll
    >>> check_roots(lambda A: [r + 1 for r in ll.graphs.roots(A)]).status  # it must not call it
    'not yet'
    """
    cases = _graphs(404, tree=False)

    def paper(A: np.ndarray) -> list[int]:
        return [r + 1 for r in graphs.roots(A)]

    def same(got: Any, want: list[int]) -> bool:
        try:
            return sorted(int(v) for v in got) == want
        except Exception:
            return False

    right, why = on_cases(roots, "roots(adjacency)", cases, paper, {
        "the labels are 0-based; agents are numbered from 1": lambda A: graphs.roots(A),
        "those agents are reached by everyone: information flows from j to i when a_ij > 0":
            lambda A: [r + 1 for r in graphs.roots(np.asarray(A).T)],
    }, replaces=[graphs.roots, graphs.has_spanning_tree, graphs.is_strongly_connected],
        same=same)
    if right == len(cases):
        return Mark(2, f"right on all {len(cases)} random digraphs, with and without a "
                    "spanning tree.", roots)
    return Mark(share(2, right, len(cases)), f"wrong on {len(cases) - right} of {len(cases)} "
                "random digraphs" + (f": {why}" if why else ""))
