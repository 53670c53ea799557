"""The model object: shapes, names, immutability and every bad input."""

import numpy as np
import pytest

from lessonlib import MultiAgentSystem, examples, graphs

A = np.array([[-2.0, 2.0], [-1.0, 1.0]])
B = np.array([[1.0], [0.0]])
K = np.array([[-2.0, -0.5]])


def test_attributes_of_the_paper_system():
    s = MultiAgentSystem(A, B, K, graphs.paper_graph())
    assert (s.N, s.n, s.m, s.r) == (3, 2, 1, 3)
    assert s.edges == [(1, 0), (1, 2), (2, 1)]
    np.testing.assert_array_equal(s.U, [[1, -1, 0], [1, 0, -1]])
    np.testing.assert_array_equal(s.W, [[0, 0], [-1, 0], [0, -1]])
    np.testing.assert_array_equal(s.U @ s.W, np.eye(2))
    np.testing.assert_array_equal(s.edge_laplacians.sum(axis=0), s.laplacian)
    np.testing.assert_array_equal(s.reduced_laplacian, [[2, -1], [-1, 1]])
    np.testing.assert_array_equal(s.BK, B @ K)
    g = s.global_system
    assert g.A0.shape == (6, 6) and g.Ak.shape == (3, 6, 6)
    np.testing.assert_array_equal(g.Ak[0], -np.kron(s.edge_laplacians[0], B @ K))
    rel = s.relative_system
    assert rel.A0.shape == (4, 4) and rel.Ak.shape == (3, 4, 4)
    np.testing.assert_array_equal(rel.A0, np.kron(np.eye(2), A))
    np.testing.assert_array_equal(rel.Ak[2], -np.kron(s.reduced_laplacians[2], B @ K))


def test_one_dimensional_B_and_K_are_a_column_and_a_row():
    s = MultiAgentSystem(A, [1, 0], [-2, -0.5], graphs.paper_graph())
    np.testing.assert_array_equal(s.B, B)
    np.testing.assert_array_equal(s.K, K)


def test_immutable():
    s = examples.paper().system
    with pytest.raises(AttributeError, match="immutable"):
        s.K = K
    with pytest.raises(ValueError, match="read-only"):
        s.A[0, 0] = 5.0
    with pytest.raises(ValueError, match="read-only"):
        s.laplacian[0, 0] = 5.0
    t = s.replace(K=-K)
    np.testing.assert_array_equal(t.K, -K)
    np.testing.assert_array_equal(s.K, K)


def test_no_spanning_tree_is_accepted():
    adj = graphs.from_edges([(1, 0)], 3)  # agent 3 is isolated
    s = MultiAgentSystem(A, B, K, adj)
    assert s.r == 1


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(A=np.ones((2, 3))), r"A must be a square n x n matrix; got shape \(2, 3\)"),
        (dict(B=np.ones((3, 1))), r"B must have n = 2 rows .* got shape \(3, 1\)"),
        (dict(K=np.ones((2, 2))), r"K must be m x n = 1 x 2 .* got shape \(2, 2\)"),
        (dict(K=np.ones((1, 3))), r"K must be m x n = 1 x 2"),
        (dict(A=[[np.inf, 0], [0, 0]]), "A must be finite"),
        (dict(adjacency=np.ones((3, 2))), r"square N x N matrix; got shape \(3, 2\)"),
        (dict(adjacency=[[0, -1], [1, 0]]), ">= 0; a_12 = -1"),
        (dict(adjacency=[[0, 1], [1, 1]]), "a_22 = 1 is a self-loop"),
        (dict(adjacency=[[0, np.nan], [1, 0]]), "adjacency must be finite"),
        (dict(B=[[1j], [0]]), "B must be real"),
    ],
)
def test_bad_input(kwargs, message):
    args = dict(A=A, B=B, K=K, adjacency=graphs.paper_graph()) | kwargs
    with pytest.raises(ValueError, match=message):
        MultiAgentSystem(**args)


def test_replace_rejects_unknown_fields():
    with pytest.raises(ValueError, match="replace"):
        examples.paper().system.replace(L=np.eye(3))


def test_submodules_reachable_from_the_package():
    import lessonlib

    for name in ("graphs", "lemma1", "hypotheses", "examples", "dde", "theorem1", "lmi"):
        module = lessonlib
        for part in name.split("."):
            module = getattr(module, part)
        assert module.__name__ == f"lessonlib.{name}"
    with pytest.raises(AttributeError):
        lessonlib.no_such_module  # noqa: B018
