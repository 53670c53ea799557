"""Lesson 07's checks: the Bessel-Legendre bounds, the unknowns per order, the designed margin."""

import numpy as np
import pytest
from scipy.integrate import quad

from lessonlib import examples
from lessonlib.exact.crossings import uniform_delay_margin
from lessonlib.teach.exercises import lesson07


def score(v):
    return v.evidence["score"]


def reference_bounds(f, h, order):
    """The bounds from scipy's adaptive quadrature and numpy's Legendre series (independent)."""
    def L(j, u):
        return np.polynomial.legendre.legval(1 + 2 * u / h, np.eye(j + 1)[j])

    omegas = [quad(lambda u, j=j: L(j, u) * f(u), -h, 0.0, epsabs=1e-13)[0]
              for j in range(order + 1)]
    return np.cumsum([(2 * j + 1) * om ** 2 / h for j, om in enumerate(omegas)])


def test_bessel_legendre_bounds_against_an_independent_quadrature():
    f, h = np.cos, 1.5
    right = reference_bounds(f, h, 2)
    v = lesson07.check_bessel_legendre_bounds(f, h, right)
    assert v.holds and score(v) == 2
    # Jensen's bound is (x(0) - x(-h))^2 / h: with x = sin, (sin 0 - sin(-h))^2 / h
    assert right[0] == pytest.approx(np.sin(h) ** 2 / h, rel=1e-12)
    partial = lesson07.check_bessel_legendre_bounds(f, h, [right[0], right[1], 2 * right[2]])
    assert score(partial) == 0 and "exceeds the integral" in partial.sentence
    one = lesson07.check_bessel_legendre_bounds(f, h, [right[0], right[1], right[1] * 1.0001])
    assert score(one) == 1 and "order 2" in one.sentence
    down = lesson07.check_bessel_legendre_bounds(f, h, right[::-1])
    assert score(down) == 0 and "decrease" in down.sentence
    slip = lesson07.check_bessel_legendre_bounds(f, h, np.cumsum(np.diff(np.r_[0, right])
                                                                 / [1, 3, 5]))
    assert score(slip) == 0 and "Jensen's bound is right" in slip.sentence
    assert score(lesson07.check_bessel_legendre_bounds(f, h, "many")) == 0


def test_a_polynomial_of_degree_N_makes_order_N_an_equality():
    v = lesson07.check_bessel_legendre_bounds(lambda u: 3 * u ** 2 - u, 1.0,
                                              reference_bounds(lambda u: 3 * u ** 2 - u, 1.0, 2))
    assert v.holds
    integral = quad(lambda u: (3 * u ** 2 - u) ** 2, -1.0, 0.0)[0]
    assert reference_bounds(lambda u: 3 * u ** 2 - u, 1.0, 2)[2] == pytest.approx(integral)


def test_unknowns_per_order_follow_the_functional():
    s = examples.repaired().system
    d, r = (s.N - 1) * s.n, s.r

    def full(N):
        side = (1 + r * N) * d
        return side * (side + 1) // 2 + 2 * r * d * (d + 1) // 2

    def kron(N):
        side = (1 + r * N) * s.n
        return side * (side + 1) // 2 + 2 * r * s.n * (s.n + 1) // 2

    assert lesson07.check_unknowns(s, full).holds
    assert lesson07.check_unknowns(s, kron, structure="kron").holds
    assert score(lesson07.check_unknowns(s, kron)) == 0          # kron's count for full
    jensen_only = lesson07.check_unknowns(s, lambda N: full(0) if N == 0 else full(N) + 1)
    assert score(jensen_only) == 1
    broken = lesson07.check_unknowns(s, lambda N: 1 / 0)
    assert score(broken) == 0 and "ZeroDivisionError" in broken.sentence
    assert score(lesson07.check_unknowns(s, 42)) == 0


def test_designed_margin_is_judged_against_the_roots():
    s = examples.repaired().system
    exact = float(uniform_delay_margin(s)[0])
    assert lesson07.check_designed_margin(s, exact * 1.004).holds
    assert score(lesson07.check_designed_margin(s, exact * 1.015)) == 1
    low = lesson07.check_designed_margin(s, exact * 0.9)
    assert score(low) == 0 and "too low" in low.sentence
