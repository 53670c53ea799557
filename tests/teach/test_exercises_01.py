"""Lesson 01's checks: right answers pass, typical slips get partial credit and a hint."""

import numpy as np
import pytest

from lessonlib import graphs
from lessonlib.teach.exercises import lesson01

# agent 1 listens to 3; agent 2 to 1 (weight 2) and 4; agent 3 to 4; agent 4 to 3 (weight 1/2)
G = np.array([[0.0, 0.0, 1.0, 0.0], [2.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 1.0],
              [0.0, 0.0, 0.5, 0.0]])
EDGES = [(1, 3), (2, 1), (2, 4), (3, 4), (4, 3)]


def score(v):
    return v.evidence["score"]


def test_laplacian():
    L = graphs.laplacian(G)
    assert np.allclose(np.diag(L), [1, 3, 1, 0.5])
    right = lesson01.check_laplacian(G, L)
    assert right.status == "correct" and right.evidence["answer_text"]
    assert "reversed" in lesson01.check_laplacian(G, -L).sentence
    assert "transpose" in lesson01.check_laplacian(G, L.T).sentence
    one_row = L.copy()
    one_row[1] = [-1, 2, 0, -1]                      # unweighted in-degree: sums to zero
    v = lesson01.check_laplacian(G, one_row)
    assert score(v) == 1 and "entry (2, 1)" in v.sentence
    unbalanced = L.copy()
    unbalanced[1, 1] = 2
    v = lesson01.check_laplacian(G, unbalanced)
    assert score(v) == 1 and "row(s) 2 do not sum to zero" in v.sentence


@pytest.mark.parametrize("answer, hint", [
    (None, "no answer yet"),
    ([[1, 2], [3]], "could not be read"),
    (np.eye(3), "shape (3, 3), but it should have shape (4, 4)"),
    ([[np.nan] * 4] * 4, "NaN"),
])
def test_unusable_answers_get_a_hint_not_an_exception(answer, hint):
    v = lesson01.check_laplacian(G, answer)
    assert v.status == "not yet" and hint in v.sentence


def test_bad_exercise_data_is_an_error():
    with pytest.raises(ValueError, match="self-loops"):
        lesson01.check_laplacian([[1.0, 0.0], [0.0, 0.0]], None)


def test_procedure1_edges():
    assert [(i + 1, j + 1) for i, j in graphs.procedure1_edges(G)] == EDGES
    assert lesson01.check_procedure1_edges(G, EDGES).status == "correct"
    v = lesson01.check_procedure1_edges(G, sorted(EDGES, key=lambda e: e[1]))
    assert score(v) == 1 and "order" in v.sentence and str(EDGES) not in v.sentence
    v = lesson01.check_procedure1_edges(G, [(j, i) for i, j in EDGES])
    assert score(v) == 0 and "direction is reversed" in v.sentence
    v = lesson01.check_procedure1_edges(G, [(1, 3), (2, 1), (4, 2), (3, 4), (4, 3)])
    assert "(4, 2) is not an edge" in v.sentence and "reverse" in v.sentence
    assert "4 edges" in lesson01.check_procedure1_edges(G, EDGES[:4]).sentence
    assert "pairs" in lesson01.check_procedure1_edges(G, [1, 2, 3]).sentence
    assert "numbered 1..4" in lesson01.check_procedure1_edges(G, [(0, 2)]).sentence


def test_edge_laplacian():
    Lk = graphs.edge_laplacians(G)
    assert lesson01.check_edge_laplacian(G, 3, Lk[2]).status == "correct"
    assert "another edge" in lesson01.check_edge_laplacian(G, 3, Lk[1]).sentence
    assert "alone" in lesson01.check_edge_laplacian(G, 3, -Lk[2]).sentence
    with pytest.raises(ValueError, match="edge number"):
        lesson01.check_edge_laplacian(G, 6, Lk[0])


def test_roots():
    assert lesson01.check_roots(G, [4, 3]).status == "correct"
    v = lesson01.check_roots(G, [1, 3, 4])
    assert score(v) == 1 and "agent 1 is not a root" in v.sentence and "3, 4" in v.sentence
    v = lesson01.check_roots(G, [3])
    assert score(v) == 1 and "1 more" in v.sentence
    assert lesson01.check_roots(graphs.undirected_ring(4), [1, 2, 3, 4]).holds
    no_tree = graphs.from_edges([(2, 1), (3, 4)], 4, one_based=True)
    assert lesson01.check_roots(no_tree, []).holds
    assert "numbered 1..4" in lesson01.check_roots(G, [0]).sentence
