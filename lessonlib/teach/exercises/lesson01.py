"""Exercises of lesson 01: write the Laplacian, Procedure 1, the L_k and the roots yourself."""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import graphs
from ._template import cases_mark, exercise, outputs


def _graphs(seed: int, tree: bool = True) -> list[tuple[np.ndarray]]:
    """Six seeded weighted digraphs (``tree=False``: relabelled, the last two without a tree)."""
    rng, out = np.random.default_rng(seed), []
    for k in range(6):
        N = int(rng.integers(2 if tree else 3, 7))
        adj = graphs.random_digraph(N, 0.15, seed=seed + k, weights=(0.5, 3.0))
        if not tree:
            perm = rng.permutation(N)
            adj = adj[np.ix_(perm, perm)]
            if k >= 4:  # isolate one agent: no spanning tree
                adj[:, perm[0]] = adj[perm[0], :] = 0.0
        out.append((adj,))
    return out


def _same_list(got: Any, want: list) -> bool:
    try:
        return [tuple(int(v) for v in np.atleast_1d(e)) for e in got] == \
            [tuple(np.atleast_1d(e)) for e in want]
    except Exception:
        return False


def _same_set(got: Any, want: list[int]) -> bool:
    try:
        return sorted(int(v) for v in got) == want
    except Exception:
        return False


@exercise("01.1", "write L = D - A", max_score=2, value=False)
def check_laplacian(laplacian: Any) -> list:
    """``laplacian(adjacency)``, D the in-degrees: run on six random weighted digraphs.

    Examples
    --------
    >>> check_laplacian(lambda A: A - np.diag(A.sum(axis=1))).sentence
    'wrong on 6 of 6 random weighted digraphs: the signs are reversed (0/2 points)'
    """
    return outputs(laplacian, "laplacian(adjacency)", _graphs(101), [graphs.laplacian])


check_laplacian.scores(lambda data: cases_mark(
    data, _graphs(101), graphs.laplacian, 2, "random weighted digraphs", {
        "the signs are reversed": lambda A: -graphs.laplacian(A),
        "the out-degrees (column sums) are on the diagonal": lambda A: np.diag(A.sum(axis=0)) - A,
        "that is the transpose of L": lambda A: graphs.laplacian(A).T}))


def _edges(A: np.ndarray) -> list[tuple[int, int]]:
    return [(i + 1, j + 1) for i, j in graphs.procedure1_edges(A)]


@exercise("01.2", "write Procedure 1", max_score=2, value=False)
def check_procedure1(procedure1: Any) -> list:
    """``procedure1(adjacency)``, the edges ``(i, j)`` 1-based in order: six random digraphs.

    Examples
    --------
    >>> check_procedure1(lambda A: [(1, 1)]).status
    'not yet'
    """
    return outputs(procedure1, "procedure1(adjacency)", _graphs(202), [graphs.procedure1_edges])


check_procedure1.scores(lambda data: cases_mark(data, _graphs(202), _edges, 2, "random digraphs", {
    "the pairs are 0-based; the paper numbers agents from 1": graphs.procedure1_edges,
    "each pair is written (j, i), as an arrow; Procedure 1 writes (listener, neighbour)":
        lambda A: [(j, i) for i, j in _edges(A)],
    "the edges are in column order; Procedure 1 goes listener by listener":
        lambda A: sorted(_edges(A), key=lambda e: (e[1], e[0]))}, same=_same_list))


@exercise("01.3", "write the per-edge Laplacians L_k", max_score=2, value=False)
def check_edge_laplacians(edge_laplacians: Any) -> list:
    """``edge_laplacians(adjacency)``, the stack ``L_k`` ``(r, N, N)``: six random digraphs.

    Examples
    --------
    >>> check_edge_laplacians(lambda A: np.zeros((1, len(A), len(A)))).status
    'not yet'
    """
    return outputs(edge_laplacians, "edge_laplacians(adjacency)", _graphs(303),
                   [graphs.edge_laplacians])


check_edge_laplacians.scores(lambda data: cases_mark(
    data, _graphs(303), graphs.edge_laplacians, 2, "random digraphs", {
        "the signs are reversed": lambda A: -graphs.edge_laplacians(A),
        "each L_k is transposed": lambda A: np.swapaxes(graphs.edge_laplacians(A), 1, 2)}))


def _roots(A: np.ndarray) -> list[int]:
    return [r + 1 for r in graphs.roots(A)]


@exercise("01.4", "write the search for roots", max_score=2, value=False)
def check_roots(roots: Any) -> list:
    """``roots(adjacency)``, the agents (1-based) that reach everyone: six random digraphs.

    Examples
    --------
    >>> check_roots(graphs.roots).sentence.split(",")[0]
    'your function calls lessonlib.graphs.roots'
    """
    return outputs(roots, "roots(adjacency)", _graphs(404, tree=False),
                   [graphs.roots, graphs.has_spanning_tree, graphs.is_strongly_connected])


check_roots.scores(lambda data: cases_mark(data, _graphs(404, tree=False), _roots, 2,
                                           "random digraphs, with and without a spanning tree", {
        "the labels are 0-based; agents are numbered from 1": graphs.roots,
        "those agents are reached by everyone: information flows from j to i when a_ij > 0":
            lambda A: _roots(np.asarray(A).T)}, same=_same_set))
