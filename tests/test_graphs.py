"""Graphs, Laplacians and Procedure 1 against hand-computed values and networkx."""

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from property_budget import cases

from lessonlib import graphs


def test_paper_graph_laplacian_and_edge_order():
    adj = graphs.paper_graph()
    np.testing.assert_array_equal(graphs.laplacian(adj), [[0, 0, 0], [-1, 2, -1], [0, -1, 1]])
    # Procedure 1: i = 1..N, neighbours j of i in increasing order (paper's 1-based labels)
    assert graphs.procedure1_edges(adj) == [(1, 0), (1, 2), (2, 1)]
    Lk = graphs.edge_laplacians(adj)
    np.testing.assert_array_equal(Lk[0], [[0, 0, 0], [-1, 1, 0], [0, 0, 0]])
    np.testing.assert_array_equal(Lk[1], [[0, 0, 0], [0, 1, -1], [0, 0, 0]])
    np.testing.assert_array_equal(Lk[2], [[0, 0, 0], [0, 0, 0], [0, -1, 1]])


def test_paper_graph_spectrum_is_three_plus_minus_sqrt5_over_2():
    lam = graphs.laplacian_spectrum(graphs.paper_graph())
    np.testing.assert_allclose(lam, [0, (3 - np.sqrt(5)) / 2, (3 + np.sqrt(5)) / 2], atol=1e-14)


def test_paper_graph_connectivity():
    adj = graphs.paper_graph()
    assert graphs.roots(adj) == [0]
    assert graphs.has_spanning_tree(adj)
    assert not graphs.is_strongly_connected(adj)


def test_procedure1_order_on_a_weighted_graph():
    adj = graphs.from_edges([(3, 1), (1, 2), (3, 2), (2, 3)], 3, weights=[2, 3, 4, 5],
                            one_based=True)
    assert graphs.procedure1_edges(adj) == [(0, 1), (1, 2), (2, 0), (2, 1)]
    Lk = graphs.edge_laplacians(adj)
    assert Lk[2][2, 2] == 2 and Lk[2][2, 0] == -2
    np.testing.assert_array_equal(Lk.sum(axis=0), graphs.laplacian(adj))


@pytest.mark.parametrize(
    "builder, N, L",
    [
        (lambda N: graphs.path(N), 3, [[0, 0, 0], [-1, 1, 0], [0, -1, 1]]),
        (lambda N: graphs.path(N, directed=False), 3, [[1, -1, 0], [-1, 2, -1], [0, -1, 1]]),
        (graphs.ring, 3, [[1, 0, -1], [-1, 1, 0], [0, -1, 1]]),
        (lambda N: graphs.ring(N, directed=False), 3, [[2, -1, -1], [-1, 2, -1], [-1, -1, 2]]),
        (graphs.star, 3, [[0, 0, 0], [-1, 1, 0], [-1, 0, 1]]),
        (graphs.complete, 3, [[2, -1, -1], [-1, 2, -1], [-1, -1, 2]]),
    ],
)
def test_families_laplacians(builder, N, L):
    np.testing.assert_array_equal(graphs.laplacian(builder(N)), L)


@pytest.mark.parametrize(
    "adj, eigs",
    [
        # undirected path: 2 - 2 cos(pi k / N); ring: 2 - 2 cos(2 pi k / N);
        # complete: 0 and N (N - 1 times); undirected star: 0, 1 (N - 2 times), N
        (graphs.path(5, directed=False), 2 - 2 * np.cos(np.pi * np.arange(5) / 5)),
        (graphs.ring(6, directed=False), 2 - 2 * np.cos(2 * np.pi * np.arange(6) / 6)),
        (graphs.complete(4), [0, 4, 4, 4]),
        (graphs.star(4, directed=False), [0, 1, 1, 4]),
    ],
)
def test_closed_form_spectra(adj, eigs):
    np.testing.assert_allclose(graphs.laplacian_spectrum(adj), np.sort(eigs), atol=1e-12)


def test_directed_ring_spectrum_is_complex():
    lam = graphs.laplacian_spectrum(graphs.ring(5))
    expected = 1 - np.exp(2j * np.pi * np.arange(5) / 5)
    assert np.iscomplexobj(lam)
    np.testing.assert_allclose(np.sort_complex(lam), np.sort_complex(expected), atol=1e-12)


@given(st.integers(2, 9), st.floats(0, 1), st.integers(0, 10_000))
@settings(max_examples=cases(60), deadline=None)
def test_random_digraph_has_spanning_tree_rooted_at_agent_1(N, p, seed):
    adj = graphs.random_digraph(N, p, seed)
    assert 0 in graphs.roots(adj)
    assert np.all(np.diag(adj) == 0)
    np.testing.assert_array_equal(graphs.random_digraph(N, p, seed), adj)  # seeded


@given(st.integers(1, 7), st.integers(0, 10_000), st.floats(0.0, 0.6))
@settings(max_examples=cases(80), deadline=None)
def test_connectivity_agrees_with_networkx(N, seed, p):
    rng = np.random.default_rng(seed)
    adj = ((rng.random((N, N)) < p) & ~np.eye(N, dtype=bool)).astype(float)
    G = nx.from_numpy_array(adj.T, create_using=nx.DiGraph)  # edge j -> i: information flow
    assert graphs.is_strongly_connected(adj) == nx.is_strongly_connected(G)
    nx_roots = [v for v in G if len(nx.descendants(G, v)) == N - 1]
    assert graphs.roots(adj) == nx_roots
    # a spanning tree exists iff zero is a simple Laplacian eigenvalue
    lam = np.linalg.eigvals(graphs.laplacian(adj))
    assert graphs.has_spanning_tree(adj) == (np.sum(np.abs(lam) < 1e-9) == 1)


@given(st.integers(1, 7), st.integers(0, 10_000))
@settings(max_examples=cases(50), deadline=None)
def test_edge_laplacians_sum_to_laplacian(N, seed):
    adj = graphs.random_digraph(N, 0.4, seed) * np.random.default_rng(seed).uniform(0.5, 2, (N, N))
    Lk = graphs.edge_laplacians(adj)
    np.testing.assert_allclose(Lk.sum(axis=0), graphs.laplacian(adj), atol=1e-15)
    np.testing.assert_allclose(Lk @ np.ones(N), 0, atol=1e-15)  # zero row sums
    assert len(graphs.procedure1_edges(adj)) == np.count_nonzero(adj)


@pytest.mark.parametrize(
    "adj, message",
    [
        (np.ones((2, 3)), "square"),
        ([[0, -1], [1, 0]], ">= 0"),
        ([[1, 1], [1, 0]], "self-loop"),
        ([[0, np.nan], [1, 0]], "finite"),
        ([["a", "b"], ["c", "d"]], "numeric"),
        (np.zeros((0, 0)), "square"),
    ],
)
def test_bad_adjacency(adj, message):
    with pytest.raises(ValueError, match=message):
        graphs.validate_adjacency(adj)


def test_bad_builders():
    with pytest.raises(ValueError, match=r"outside 1\.\.3"):
        graphs.from_edges([(0, 1)], 3, one_based=True)
    with pytest.raises(ValueError, match="listed twice"):
        graphs.from_edges([(1, 0), (1, 0)])
    with pytest.raises(ValueError, match="must be >= 2"):
        graphs.ring(1)
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        graphs.random_digraph(4, p=1.5)
    with pytest.raises(ValueError, match="weights"):
        graphs.from_edges([(1, 0)], weights=[1, 2])
    with pytest.raises(ValueError, match="pair"):
        graphs.from_edges([(1, 0, 2)])
    with pytest.raises(ValueError, match="edges must be a list of pairs"):  # was a TypeError
        graphs.from_edges(None, 3)
    with pytest.raises(ValueError, match=r"weights \(low, high\) must be finite"):
        graphs.random_digraph(4, weights=(np.nan, 1.0))  # was numpy's OverflowError


def test_random_digraph_weights():
    adj = graphs.random_digraph(5, 0.5, seed=3, weights=(0.5, 2.0))
    w = adj[adj > 0]
    assert w.min() >= 0.5 and w.max() <= 2.0 and len(set(w)) > 1


def test_an_edge_of_weight_zero_is_refused_not_dropped():
    """from_edges once returned an empty graph for weight 0 (found by benchmarks/sweep.py)."""
    with pytest.raises(ValueError, match="weight must be > 0; got 0"):
        graphs.from_edges([(1, 0)], 2, [0.0])
