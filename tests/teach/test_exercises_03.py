"""Lesson 03's checks: right answers pass, typical slips get partial credit and a hint."""

import numpy as np

from lessonlib import inequalities
from lessonlib.teach.exercises import lesson03


def score(v):
    return v.evidence["score"]


def test_jensen_sides():
    f = inequalities.from_callables(lambda s: [np.sin(s), s], lambda s: [np.cos(s), 1.0])
    ref = inequalities.jensen(f, 1.5)
    assert lesson03.check_jensen_sides(f, 1.5, None, ref.lhs, ref.rhs).status == "correct"
    v = lesson03.check_jensen_sides(f, 1.5, None, ref.lhs / 1.5, -ref.rhs)
    assert score(v) == 0 and "factor gamma" in v.sentence and "wrong sign" in v.sentence
    v = lesson03.check_jensen_sides(f, 1.5, None, -ref.lhs, ref.rhs)
    assert score(v) == 1 and "cannot be positive" in v.sentence
    for text in (f"{ref.lhs:.4g}", f"{ref.rhs:.4g}"):
        assert text not in v.sentence
    assert "no answer yet" in lesson03.check_jensen_sides(f, 1.5, None, None, 1.0).sentence


def test_split_gap_formula_accepts_equivalent_forms_and_scores_a_factor():
    def right(h1, h2, tau, v, Y):
        return 2 * (tau - h1) * (h2 - tau) * (v @ Y @ v)

    def expanded(h1, h2, tau, v, Y):
        return ((h2 - h1) ** 2 - (tau - h1) ** 2 - (h2 - tau) ** 2) * float(v.T @ Y @ v)

    assert lesson03.check_split_gap_formula(right).holds
    assert lesson03.check_split_gap_formula(expanded).holds
    half = lesson03.check_split_gap_formula(lambda h1, h2, tau, v, Y: (tau - h1) * (h2 - tau)
                                            * (v @ Y @ v))
    assert score(half) == 1 and "constant factor" in half.sentence
    ends = lesson03.check_split_gap_formula(lambda h1, h2, tau, v, Y: (h2 - h1) ** 2 * (v @ Y @ v))
    assert score(ends) == 0 and "at tau = h1" in ends.sentence
    assert "raised" in lesson03.check_split_gap_formula(lambda h1, h2, tau, v, Y: 1 / 0).sentence
    assert "function" in lesson03.check_split_gap_formula(3.0).sentence


def test_jensen_equality():
    assert lesson03.check_jensen_equality(lambda s: [2 * s + 1, -s], lambda s: [2.0, -1.0]).holds
    assert lesson03.check_jensen_equality(inequalities.random_function("affine", 3, 1)).holds
    assert "constant" in lesson03.check_jensen_equality(lambda s: [1.0], lambda s: [0.0]).sentence
    v = lesson03.check_jensen_equality(lambda s: s**2, lambda s: 2 * s)
    assert not v.holds and "25%" in v.sentence and "Cauchy-Schwarz" in v.sentence
    assert "not the derivative" in lesson03.check_jensen_equality(lambda s: s**2,
                                                                  lambda s: s).sentence


def test_widest_gap_delay_is_the_maximum_of_the_closed_form():
    h1, h2 = 0.3, 1.1
    taus = np.linspace(h1, h2, 801)
    best = taus[np.argmax(2 * (taus - h1) * (h2 - taus))]
    assert lesson03.check_widest_gap_delay(h1, h2, best).holds
    assert "smallest" in lesson03.check_widest_gap_delay(h1, h2, h1).sentence
    assert "[0.3, 1.1]" in lesson03.check_widest_gap_delay(h1, h2, 2.0).sentence
    assert not lesson03.check_widest_gap_delay(h1, h2, 0.5).holds
