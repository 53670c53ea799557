"""Lesson 06's checks: the forms that certify a box, what full matrices buy, the V_4 gap."""

import numpy as np
import pytest

from lessonlib import examples, lmi
from lessonlib.exact import spectrum
from lessonlib.teach.exercises import lesson06


def score(v):
    return v.evidence["score"]


@pytest.fixture(scope="module")
def counterexample():
    s, d, _ = examples.v4_counterexample()
    return s, lmi.max_delay(s, 0.0, d, "paper", "full", tol=1e-4) * d


def test_forms_certifying(counterexample):
    s, taubar = counterexample
    assert lesson06.check_forms_certifying(s, taubar, 0.0, [("paper", "full")]).holds
    wrong = lesson06.check_forms_certifying(s, taubar, 0.0, [("paper", "full"), ("sound", "full")])
    assert score(wrong) == 1 and "sound form never certifies" in wrong.sentence
    assert score(lesson06.check_forms_certifying(s, taubar, 0.0, [])) == 1
    unknown = lesson06.check_forms_certifying(s, taubar, 0.0, [("nope", "kron")])
    assert "not forms" in unknown.sentence


def test_structure_gain():
    ex = examples.repaired()
    q = (lmi.max_delay(ex.system, ex.mu, variant="sound", structure="full", tol=1e-4)
         / lmi.max_delay(ex.system, ex.mu, variant="sound", structure="kron", tol=1e-4))
    assert q > 1
    assert lesson06.check_structure_gain(ex.system, ex.mu, q).status == "correct"
    assert score(lesson06.check_structure_gain(ex.system, ex.mu, 1.06 * q)) == 1
    high = lesson06.check_structure_gain(ex.system, ex.mu, 1.3 * q)
    assert score(high) == 0 and "too high" in high.sentence
    assert "too low" in lesson06.check_structure_gain(ex.system, ex.mu, 1.0).sentence
    assert ">= 1" in lesson06.check_structure_gain(ex.system, ex.mu, 0.5).sentence


def test_unstable_in_box(counterexample):
    s, taubar = counterexample
    half = taubar * [1.0, 1.0, 0.5, 1.0]
    assert spectrum.spectral_abscissa(s, half) > 0
    assert lesson06.check_unstable_in_box(s, taubar, half).status == "correct"
    corner = taubar * [1.0, 1.0, 0.0, 1.0]
    assert "shown above" in lesson06.check_unstable_in_box(s, taubar, corner, [corner]).sentence
    assert "stable" in lesson06.check_unstable_in_box(s, taubar, taubar).sentence
    assert "outside" in lesson06.check_unstable_in_box(s, taubar, 2 * taubar).sentence
    assert np.all(half <= taubar)
