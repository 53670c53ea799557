"""Lesson 00's checks: right answers pass, typical slips get partial credit and a hint."""

import numpy as np
import pytest

from lessonlib import examples, graphs
from lessonlib.teach.exercises import lesson00

RING = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 2.0], [0.5, 0.0, 0.0]])


def score(v):
    return v.evidence["score"]


def test_adjacency_from_laplacian():
    L = graphs.laplacian(RING)
    assert lesson00.check_adjacency_from_laplacian(L, RING).status == "correct"
    transposed = lesson00.check_adjacency_from_laplacian(L, RING.T)
    assert score(transposed) == 1 and "transpose" in transposed.sentence
    negative = lesson00.check_adjacency_from_laplacian(L, -RING)
    assert score(negative) == 0 and "negative" in negative.sentence
    assert "diagonal" in lesson00.check_adjacency_from_laplacian(L, L).sentence
    for v in (transposed, negative):
        assert "0.5" not in v.sentence and "2.0" not in v.sentence   # no weight given away
    with pytest.raises(ValueError, match="not a Laplacian"):
        lesson00.check_adjacency_from_laplacian([[1.0, 0.0], [0.0, 0.0]], None)


def test_failed_hypotheses_of_both_readings():
    printed = examples.paper().system
    right = ["feedback_hurwitz", "strongly_connected", "zero_delay_consensus", "common_lyapunov"]
    assert lesson00.check_failed_hypotheses(printed, right).status == "correct"
    assert lesson00.check_failed_hypotheses(printed, reversed(right)).holds  # any order
    two_missing = lesson00.check_failed_hypotheses(printed, right[:2])
    assert score(two_missing) == 0 and "2 more" in two_missing.sentence
    assert not any(k in two_missing.sentence for k in right[2:])          # not named
    alt = examples.paper_alternative().system
    assert lesson00.check_failed_hypotheses(alt, ["common_lyapunov", "strongly_connected"]).holds
    extra = lesson00.check_failed_hypotheses(alt, ["common_lyapunov", "strongly_connected",
                                                   "stabilizable"])
    assert score(extra) == 1 and "stabilizable" in extra.sentence and "hold" in extra.sentence
    assert "not hypothesis names" in lesson00.check_failed_hypotheses(alt, ["hurwitz"]).sentence
