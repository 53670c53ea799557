"""Lemma 1: identities on the paper's graph and, property-based, on random digraphs."""

import numpy as np
import oracles
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from property_budget import cases

from lessonlib import MultiAgentSystem, examples, graphs, lemma1


def random_system(N, n, m, seed, p=0.3, root=0):
    rng = np.random.default_rng(seed)
    adj = graphs.random_digraph(N, p, seed) * rng.uniform(0.5, 2.0, (N, N))
    if root:  # move the root from agent 1 to agent root + 1
        perm = np.arange(N)
        perm[[0, root]] = perm[[root, 0]]
        adj = adj[np.ix_(perm, perm)]
    return MultiAgentSystem(rng.standard_normal((n, n)), rng.standard_normal((n, m)),
                            rng.standard_normal((m, n)), adj)


def test_U_W_and_reduced_laplacians_of_the_paper():
    s = examples.paper().system
    np.testing.assert_array_equal(s.reduced_laplacians,
                                  [[[1, 0], [0, 0]], [[1, -1], [0, 0]], [[0, 0], [-1, 1]]])
    ev = np.sort(np.linalg.eigvals(s.reduced_laplacian).real)
    np.testing.assert_allclose(ev, [(3 - np.sqrt(5)) / 2, (3 + np.sqrt(5)) / 2], atol=1e-14)


def test_to_and_from_relative():
    x = np.arange(12.0).reshape(2, 3, 2)  # 2 times, 3 agents, n = 2
    z = lemma1.to_relative(x)
    np.testing.assert_array_equal(z[:, 0], x[:, 0] - x[:, 1])
    np.testing.assert_array_equal(z[:, 1], x[:, 0] - x[:, 2])
    U = lemma1.U(3)
    np.testing.assert_allclose(z[1].ravel(), np.kron(U, np.eye(2)) @ x[1].ravel())
    # x = 1 kron x_1 + (W kron I) z: the paper's x = (W kron I) z holds only when x_1 = 0
    W = np.kron(lemma1.W(3), np.eye(2))
    np.testing.assert_allclose(np.tile(x[1, 0], 3) + W @ z[1].ravel(), x[1].ravel())
    assert not np.allclose(W @ z[1].ravel(), x[1].ravel())


@given(st.integers(2, 7), st.integers(1, 3), st.integers(1, 2), st.integers(0, 10_000))
@settings(max_examples=cases(60), deadline=None)
def test_lemma1_on_random_digraphs(N, n, m, seed):
    s = random_system(N, n, m, seed)
    check = oracles.verify_lemma1(s, trials=3, seed=seed)
    assert check.holds, check
    # Lbar_k = U L_k W and they sum to U L W
    Lbar = s.reduced_laplacians.sum(axis=0)
    np.testing.assert_allclose(Lbar, s.U @ s.laplacian @ s.W, atol=1e-13)
    # eig(Lbar) = eig(L) without one zero: compare characteristic polynomials
    np.testing.assert_allclose(np.poly(s.laplacian)[:-1], np.poly(s.reduced_laplacian), atol=1e-8)


@given(st.integers(2, 6), st.integers(1, 3), st.integers(0, 10_000))
@settings(max_examples=cases(40), deadline=None)
def test_mode_decomposition_on_random_digraphs(N, n, seed):
    s = random_system(N, n, 1, seed)
    modes = lemma1.modes(s)
    assert modes.mismatch < 1e-8
    assert len(modes.laplacian_eigenvalues) == N - 1


@pytest.mark.parametrize("root", [1, 2])
def test_lemma1_does_not_need_agent_1_to_be_a_root(root):
    s = random_system(4, 2, 1, seed=7, p=0.0, root=root)  # a tree: one root
    assert 0 not in graphs.roots(s.adjacency)
    assert graphs.has_spanning_tree(s.adjacency)
    assert oracles.verify_lemma1(s).holds
    lam_L = np.sort_complex(np.linalg.eigvals(s.laplacian))
    lam_Lbar = np.sort_complex(np.linalg.eigvals(s.reduced_laplacian))
    assert np.min(np.abs(lam_Lbar)) > 1e-6  # nonsingular: z -> 0 is still consensus
    np.testing.assert_allclose(np.sort_complex(np.append(lam_Lbar, 0)), lam_L, atol=1e-9)


def test_lemma1_detects_a_wrong_reduction():
    s = examples.paper().system
    wrong = s.relative_system.Ak.copy()
    wrong[0] *= 1.01
    # the same comparison verify_lemma1 makes, with one A_k perturbed
    rng = np.random.default_rng(0)
    Ukron = np.kron(s.U, np.eye(s.n))
    x, xd = rng.standard_normal(6), rng.standard_normal((3, 6))
    lhs = Ukron @ s.global_system.rhs(x, xd)
    rhs = s.relative_system.A0 @ Ukron @ x + np.einsum("kab,kb->a", wrong, xd @ Ukron.T)
    assert np.abs(lhs - rhs).max() > 1e-3
