"""Root enclosures in interval arithmetic, against the Lambert W function and known counts."""

import numpy as np
import pytest
from scipy.special import lambertw

from lessonlib import exact, examples, lmi
from lessonlib.beyond import roots
from lessonlib.beyond.enclosure import enclose_root
from lessonlib.dde import LinearDDE

SCALAR = LinearDDE([[1.0]], [[[-2.0]]])        # x' = x - 2 x(t - tau)


@pytest.mark.parametrize("branch", [0, 1, 2])
def test_the_enclosure_holds_the_lambert_w_root(branch):
    tau = 0.7                                   # s = a + W_k(b tau e^{-a tau}) / tau
    exact = complex(1.0 + lambertw(-2.0 * tau * np.exp(-tau), branch) / tau)
    guess = exact + 3e-9 * (1 - 2j)             # off the root: the square must still hold it
    enc = enclose_root(SCALAR, tau, guess)
    ev = enc.evidence
    assert enc.holds and ev["winding"] == 1 and ev["radius"] <= 1.01e-8 * abs(guess)
    assert abs((exact - guess).real) < ev["radius"] > abs((exact - guess).imag)
    assert ev["right_half_plane"] == (branch == 0) == ev["unstable"]  # W_0's root: Re s > 0


def test_a_square_without_a_root_is_not_certified():
    root = complex(1.0 + lambertw(-2.0 * np.exp(-1.0)))
    enc = enclose_root(SCALAR, 1.0, root + 0.05, radius=0.01)
    assert enc.holds is False and enc.evidence["winding"] == 0 and not enc.evidence["unstable"]
    assert enc.status == "0 roots" and "winds 0 times" in str(enc)


def test_a_double_root_counts_twice():           # x' = -x(t - 1/e): -e is a double root
    enc = enclose_root(LinearDDE([[0.0]], [[[-1.0]]]), np.exp(-1.0), -np.e, radius=1e-3)
    assert enc.evidence["winding"] == 2 and enc.holds is False


def test_a_budget_too_small_is_undecided():
    root = complex(1.0 + lambertw(-2.0 * np.exp(-1.0)))
    enc = enclose_root(SCALAR, 1.0, root, radius=1e-3, max_boxes=3)
    assert enc.holds is None and enc.evidence["winding"] is None and enc.status == "undecided"


def test_the_lesson06_corner_is_unstable():
    system, _, corner = examples.v4_counterexample()
    tau = 0.1566 * corner
    enc = enclose_root(system, tau, roots.rightmost_roots(system, tau, k=1)[0])
    assert enc.holds and enc.evidence["unstable"]
    assert enc.evidence["centre"].real - enc.evidence["radius"] > 0
    assert "Re s > 0 on all of it" in str(enc)


def test_the_robust_counterexample_is_a_proof():
    system, taubar, tau = examples.v4_counterexample_robust()
    res = lmi.check(system, taubar, 0.0, "paper", "full")
    assert res.margin > 1e-4 and exact.verify_exactly(res).holds       # far above rounding
    assert not lmi.check(system, taubar, 0.0, "sound", "full").feasible
    assert np.all(tau <= taubar)
    enc = enclose_root(system, tau, roots.rightmost_roots(system, tau, k=1)[0])
    assert enc.holds and enc.evidence["unstable"]


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="guess"):
        enclose_root(SCALAR, 1.0, complex("nan"))
    with pytest.raises(ValueError, match="radius"):
        enclose_root(SCALAR, 1.0, 1j, radius=0.0)
    with pytest.raises(ValueError, match="tau"):
        enclose_root(SCALAR, [1.0, 2.0], 1j)
    with pytest.raises(ValueError, match="max_boxes"):
        enclose_root(SCALAR, 1.0, 1j, max_boxes=0)


@pytest.mark.parametrize("guess", ["a", None, [1, 2]])
def test_a_guess_that_is_no_number_is_refused_by_name(guess):
    with pytest.raises(ValueError, match="guess must be a finite complex number"):
        enclose_root(LinearDDE([[1.0]], [[[-2.0]]]), 1.0, guess)
