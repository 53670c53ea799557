"""Exact (rational) verification of Theorem 1's certificates: pivots, the LMI, wrong ones."""

import dataclasses
from fractions import Fraction

import numpy as np
import pytest

from lessonlib import exact, examples, lmi, theorem1


def test_pivots_of_the_hilbert_matrix_are_positive_and_exact():
    H = [[Fraction(1, i + j + 1) for j in range(6)] for i in range(6)]
    D = exact.pivots(H)
    assert len(D) == 6 and all(p > 0 for p in D)
    assert np.prod([float(p) for p in D]) == pytest.approx(np.linalg.det(np.array(H, float)))


def test_pivots_give_the_inertia():
    M = [[2, 1, 0], [1, -1, 1], [0, 1, 3]]      # eigenvalues: one negative, two positive
    assert (np.linalg.eigvalsh(np.array(M, float)) < 0).sum() == 1
    D = exact.pivots(M)
    assert D == [2, Fraction(-3, 2), Fraction(11, 3)] and sum(p < 0 for p in D) == 1


def test_pivots_refuse_a_matrix_that_is_not_symmetric_and_square():
    for bad in ([[1, 2]], [[1, 2], [3, 4]], [1, 2]):
        with pytest.raises(ValueError, match="symmetric square"):
            exact.pivots(bad)


def test_pivots_stop_at_a_zero_pivot_and_see_below_rounding():
    assert exact.pivots([[0, 1], [1, 0]]) == [0]
    a, b = 1.0 + 2.0 ** -52, 1.0 + 2.0 ** -51   # in floats the second pivot b - a^2 is 0
    assert b - a * a == 0.0
    assert exact.pivots([[1.0, a], [a, b]])[1] == -Fraction(1, 2 ** 104)


@pytest.fixture(scope="module")
def lesson06():
    system, d, _ = examples.v4_counterexample()
    taubar = lmi.max_delay(system, 0.0, d, "paper", "full", tol=1e-4) * d
    return lmi.check(system, taubar, 0.0, "paper", "full")


def test_the_lesson06_certificate_holds_exactly(lesson06):
    assert lesson06.feasible and lesson06.margin < 1e-7          # a margin near rounding
    verdict = exact.verify_exactly(lesson06)
    pivots = verdict.evidence["pivots"]
    assert verdict.holds and verdict.evidence["failed"] == [] and not verdict.proven
    assert list(pivots)[:3] == ["-(Pi + xi^T Gamma xi)", "P", "Q1"]
    assert pivots["-(Pi + xi^T Gamma xi)"][:2] == (36, None) and len(pivots) == 1 + 1 + 4 + 4 + 6
    assert "✔? holds in exact arithmetic" in str(verdict)
    assert "S12..S34 > 0" in str(verdict)


def test_the_rational_lmi_is_theorem1s(lesson06):
    X = {k: exact._rational(M) for k, M in lesson06.certificate.items()}
    tb = [Fraction(t) for t in lesson06.taubar]
    for variant in theorem1.VARIANTS:
        C = exact._compact_lmi(lesson06.system, X, tb, [Fraction(0)] * 4, variant)
        B = theorem1.blocks(lesson06.system, lesson06.certificate, lesson06.taubar, 0.0,
                            variant).compact
        assert np.abs(C.astype(float) - B).max() <= 1e-14 * np.abs(B).max()


def test_a_sound_certificate_holds_exactly():
    ex = examples.repaired()
    verdict = exact.verify_exactly(lmi.check(ex, 0.15, ex.mu, "sound", "full"))
    assert verdict.holds and verdict.proven and verdict.evidence["pivots"]["P"][0] == 4


def test_a_wrong_certificate_fails_and_is_named(lesson06):
    P = lesson06.certificate["P"]
    shift = np.linalg.eigvalsh(P)[1]                    # P - shift I has a negative eigenvalue
    wrong = dict(lesson06.certificate, P=P - shift * np.eye(len(P)))
    verdict = exact.verify_exactly(dataclasses.replace(lesson06, certificate=wrong))
    assert verdict.holds is False and "P" in verdict.evidence["failed"]
    assert "✘ fails in exact arithmetic: not definite: " in str(verdict) and "P (pivot" in str(
        verdict)
    longer = dataclasses.replace(lesson06, taubar=tuple(1.1 * t for t in lesson06.taubar))
    assert exact.verify_exactly(longer).evidence["failed"] == ["-(Pi + xi^T Gamma xi)"]


def test_bad_arguments_are_refused(lesson06):
    ex = examples.repaired()
    with pytest.raises(ValueError, match="not feasible"):
        exact.verify_exactly(lmi.check(ex, 0.5, ex.mu))
    with pytest.raises(ValueError, match=r"answer of lessonlib\.lmi\.check"):
        exact.verify_exactly(lesson06.certificate)
    with pytest.raises(ValueError, match="Theorem 1's forms"):
        exact.verify_exactly(dataclasses.replace(lesson06, form="Wirtinger(1)/full"))
    with pytest.raises(ValueError, match="certificate of Theorem 1"):
        exact.verify_exactly(dataclasses.replace(lesson06, certificate={"P": np.eye(4)}))
