"""Lesson 02's checks: right answers pass, typical slips get partial credit and a hint."""

import numpy as np
import pytest

from lessonlib import graphs, lemma1
from lessonlib.examples import A_PAPER, B_PAPER
from lessonlib.teach.exercises import lesson02

G = np.array([[0.0, 0.0, 1.0, 0.0], [2.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 1.0],
              [0.0, 0.0, 0.5, 0.0]])


def score(v):
    return v.evidence["score"]


def test_relative_states():
    x = np.array([[1.0, 2.0], [0.5, -1.0], [3.0, 0.25]])
    z = lemma1.to_relative(x)
    assert lesson02.check_relative_states(x, z).status == "correct"
    v = lesson02.check_relative_states(x, -z)
    assert score(v) == 1 and "sign is reversed" in v.sentence
    assert "agent 1" in lesson02.check_relative_states(x, x[:-1] - x[1:]).sentence
    assert "shape (2, 2)" in lesson02.check_relative_states(x, z.T[:1]).sentence


def test_reduced_laplacians():
    Lbar = lemma1.reduced_laplacians(graphs.edge_laplacians(G))
    assert lesson02.check_reduced_laplacians(G, Lbar).status == "correct"
    assert "sign of W" in lesson02.check_reduced_laplacians(G, -Lbar).sentence
    assert "transposes" in lesson02.check_reduced_laplacians(G, np.swapaxes(Lbar, 1, 2)).sentence
    U = lemma1.U(4)
    assert "W is not U^T" in lesson02.check_reduced_laplacians(
        G, U @ graphs.edge_laplacians(G) @ U.T).sentence
    one = Lbar.copy()
    one[3, 1, 1] = 7.0
    v = lesson02.check_reduced_laplacians(G, one)
    assert score(v) == 1 and "Lbar_4 differs at entry (2, 2)" in v.sentence


def test_trace_and_determinant_accept_equivalent_forms():
    def tr(lam, k1, k2):
        return -1 - lam * k1

    def det(lam, k1, k2):
        return -lam * (k1 + k2)

    assert lesson02.check_mode_trace_and_determinant(A_PAPER, B_PAPER, tr, det).holds
    expanded = lesson02.check_mode_trace_and_determinant(
        A_PAPER, B_PAPER, lambda lam, a, b: -(1 + a * lam),
        lambda lam, a, b: (-2 - lam * a) * 1 - (2 - lam * b) * (-1))
    assert expanded.holds
    v = lesson02.check_mode_trace_and_determinant(A_PAPER, B_PAPER, tr,
                                                  lambda lam, k1, k2: lam * (k1 + k2))
    assert score(v) == 1 and "determinant" in v.sentence and "trace" not in v.sentence
    assert "raised" in lesson02.check_mode_trace_and_determinant(
        A_PAPER, B_PAPER, lambda *a: 1 / 0, det).sentence
    with pytest.raises(ValueError, match="shape"):
        lesson02.check_mode_trace_and_determinant(np.eye(3), B_PAPER, tr, det)


def test_consensus_gain_against_the_closed_form():
    # trace -1 - lambda k1, det -lambda (k1 + k2): for lambda = (3 -/+ sqrt 5)/2 both modes
    # are Hurwitz iff k1 > -2/(3 + sqrt 5) and k1 + k2 < 0
    adj = graphs.paper_graph()
    edge = -2 / (3 + np.sqrt(5))
    assert lesson02.check_consensus_gain(A_PAPER, B_PAPER, adj, [[edge + 0.01, -1.0]]).holds
    v = lesson02.check_consensus_gain(A_PAPER, B_PAPER, adj, [[edge - 0.01, -1.0]])
    assert score(v) == 1 and "1 of 2 modes" in v.sentence
    assert score(lesson02.check_consensus_gain(A_PAPER, B_PAPER, adj, [[0.0, 0.1]])) == 0
    assert "shape (1, 2)" in lesson02.check_consensus_gain(A_PAPER, B_PAPER, adj,
                                                           [1.0, 2.0, 3.0]).sentence
    with pytest.raises(ValueError, match="spanning"):
        lesson02.check_consensus_gain(A_PAPER, B_PAPER, graphs.from_edges([(2, 1)], 3,
                                                                          one_based=True), None)


def test_without_spanning_tree_hurwitz_agents_agree_whatever_the_gain():
    # A Hurwitz: every x_i -> 0, so consensus holds on any graph (the extra zero eigenvalue of
    # Lbar has the mode A itself); "no gain works" is only true when A is not Hurwitz
    no_tree = graphs.from_edges([(2, 1)], 3, one_based=True)
    assert lesson02.check_consensus_gain([[-1.0]], [[1.0]], no_tree, [[0.5]]).holds


def test_lqr_scale():
    tree = graphs.from_edges([(2, 1), (3, 1), (3, 2), (4, 2)], 4, weights=[0.8, 0.5, 0.7, 2.5],
                             one_based=True)
    assert lesson02.check_lqr_scale(tree, 0.625).status == "correct"
    assert "fastest" in lesson02.check_lqr_scale(tree, 0.2).sentence
    assert "too large" in lesson02.check_lqr_scale(tree, 1.0).sentence
    assert "positive" in lesson02.check_lqr_scale(tree, -0.625).sentence
    with pytest.raises(ValueError, match="real"):
        lesson02.check_lqr_scale(graphs.directed_ring(3), 1.0)
