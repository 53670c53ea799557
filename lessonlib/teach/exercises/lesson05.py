"""Exercises of lesson 05 (the numerical example): roots, margins, the Hermite interpolant."""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import examples, lmi
from ...beyond import margins, roots
from ...dde import LinearDDE
from ._template import Hint, Mark, cases_mark, exercise, matrix, number, outputs

#: Exercise 05.1: x' = A x + B x(t - TAU).
A, B, TAU = -0.5, -2.0, 0.8
#: Exercise 05.2: x' = -GAIN x(t - tau).
_GAIN = 2.5
#: Exercise 05.5: the ray of the delays, tau = alpha RAY, for the repaired gain.
_RAY = (1.0, 1.0, 0.0)


@exercise("05.1", "the rightmost root by Lambert W", max_score=2)
def check_rightmost_root(root: Any) -> list[float]:
    """Check the rightmost root of ``s - A - B exp(-s TAU) = 0``: a point for another root.

    Examples
    --------
    >>> check_rightmost_root(0.0).status
    'not yet'
    """
    return number(root, "root s", complex_ok=True)


@check_rightmost_root.scores
def _score_root(data: list[float]) -> Mark:
    s = complex(*data)
    rightmost = roots.rightmost_roots(LinearDDE([[A]], [[[B]]]), TAU, k=2)[0]
    if min(abs(s - rightmost), abs(s - rightmost.conjugate())) <= 1e-8 * max(1.0, abs(s)):
        return Mark(2, "the principal branch of Lambert W gives the rightmost root.")
    with np.errstate(all="ignore"):  # a huge answer overflows: it is then simply wrong
        residual = abs(s - A - B * np.exp(-s * TAU))
    if residual <= 1e-8 * max(1.0, abs(s)):
        return Mark(1, "a characteristic root, but not the rightmost one: which branch of "
                    "Lambert W did you take?")
    return Mark(0, "wrong: s - a - b e^(-s tau) is not 0 there; solve (s - a) tau e^((s - a) tau) "
                "= b tau e^(-a tau) for s")


@exercise("05.2", "the delay margin of x' = -b x(t - tau)", max_score=1)
def check_scalar_delay_margin(margin: Any) -> float:
    """Check the delay margin of ``x' = -GAIN x(t - tau)``, to a relative 1e-4.

    Examples
    --------
    >>> check_scalar_delay_margin(np.pi / 2).status
    'not yet'
    """
    return number(margin, "delay margin")


@check_scalar_delay_margin.scores
def _score_margin(m: float) -> Mark:
    exact = float(margins.delay_margin(LinearDDE([[0.0]], [[[-_GAIN]]])))
    if abs(m - exact) <= 1e-4 * exact:
        return Mark(1, "rescaling time by b turns x' = -b x(t - tau) into x' = -x(t - b tau).")
    if abs(m - np.pi / 2) <= 1e-4:
        return Mark(0, "wrong: that is the margin for b = 1; what does the substitution "
                    "t = s / b do to the delay?")
    return Mark(0, "wrong: at the margin a root s = i omega sits on the imaginary axis; solve "
                "i omega = -b e^(-i omega tau) for |omega| and the smallest tau")


def _hermite(u: float, x0: Any, x1: Any, d0: Any, d1: Any, h: float) -> np.ndarray:
    return ((1 + 2 * u) * (1 - u) ** 2 * np.asarray(x0) + u ** 2 * (3 - 2 * u) * np.asarray(x1)
            + h * (u * (1 - u) ** 2 * np.asarray(d0) - u ** 2 * (1 - u) * np.asarray(d1)))


def _hermite_cases() -> list[tuple]:
    rng, out = np.random.default_rng(53), []
    for _ in range(8):
        n, h = int(rng.integers(1, 4)), float(rng.uniform(0.01, 2.0))
        out.append((float(rng.uniform(0, 1)), *rng.standard_normal((4, n)), h))
    return out


@exercise("05.3", "the cubic Hermite interpolant", max_score=2, value=False)
def check_hermite(hermite: Any) -> list:
    """``hermite(u, x0, x1, d0, d1, h)``, the cubic Hermite interpolant: eight random steps.

    Examples
    --------
    >>> check_hermite(lambda u, x0, x1, d0, d1, h: (1 - u) * x0 + u * x1).status
    'not yet'
    """
    return outputs(hermite, "hermite(u, x0, x1, d0, d1, h)", _hermite_cases())


check_hermite.scores(lambda data: cases_mark(data, _hermite_cases(), _hermite, 2, "random steps", {
    "that is the straight line between the end values: the slopes are missing":
        lambda u, x0, x1, d0, d1, h: (1 - u) * x0 + u * x1,
    "the slopes need the factor h (they are per unit time; u is per step)":
        lambda u, x0, x1, d0, d1, h: _hermite(u, x0, x1, d0, d1, 1.0)}))


@exercise("05.4", "how fast the disagreement grows", max_score=1)
def check_growth_time(seconds: Any) -> float:
    """Check the seconds in which the alternative reading's disagreement grows tenfold (2 %).

    Examples
    --------
    >>> check_growth_time(1.0).status
    'not yet'
    """
    return number(seconds, "time in seconds")


@check_growth_time.scores
def _score_growth(t: float) -> Mark:
    ex = examples.paper_alternative()
    root = roots.rightmost_roots(ex, ex.sim_delays, k=1)[0]
    if abs(t - np.log(10.0) / root.real) <= 0.02 * np.log(10.0) / root.real:
        return Mark(1, "the real part of the rightmost root sets the growth, the imaginary part "
                    "only the period.")
    if abs(t - np.log(10.0) / abs(root.imag)) <= 0.02 * t:
        return Mark(0, "wrong: that uses the imaginary part of the root, which sets the period")
    if abs(t - 1.0 / root.real) <= 0.02 / root.real:
        return Mark(0, "wrong: 1 / sigma is the time for a factor e, not 10")
    return Mark(0, "wrong: the amplitude of exp(s t), s = sigma + i omega, is exp(sigma t)")


@exercise("05.5", "the exact margin along a ray", max_score=2)
def check_exact_margin(alpha: Any) -> float:
    """Check the largest stable ``alpha`` along ``tau = alpha RAY`` (repaired gain), within 2 %.

    Examples
    --------
    >>> check_exact_margin(0.1).evidence["score"]
    0
    """
    a = number(alpha, "scale alpha")
    if a <= 0:
        raise Hint("the scale alpha is positive")
    return a


@check_exact_margin.scores
def _score_exact_margin(a: float) -> Mark:
    exact = float(margins.delay_margin(examples.repaired(), _RAY))
    if abs(a - exact) <= 0.02 * exact:
        return Mark(2, "there a pair of roots reaches the imaginary axis.")
    uniform = float(margins.delay_margin(examples.repaired()))
    if abs(a - uniform) <= 0.02 * uniform:
        return Mark(0, "wrong: that is the limit of one uniform delay; here agent 3 hears agent "
                    "2 without delay")
    return Mark(0, "wrong: find where a pair of characteristic roots reaches the imaginary axis "
                "along this ray")


@exercise("05.6", "stable, yet not certified", max_score=2)
def check_stable_but_not_certified(tau: Any) -> list:
    """Constant delays of the repaired gain, stable yet not certified by Theorem 1 (sound, full).

    Examples
    --------
    >>> check_stable_but_not_certified([0.05] * 3).evidence["score"]
    0
    """
    t = matrix(tau, (3,), "delays (one per edge, three edges)")
    if min(t) < 0:
        raise Hint("delays are not negative")
    return t


@check_stable_but_not_certified.scores
def _score_gap(t: list) -> Mark:
    ex = examples.repaired()
    at = roots.characteristic_roots(ex, t, 1).verdict
    if not at.holds:
        return Mark(0, "wrong: these constant delays are not stable (or marginal): no theorem "
                    "could certify them")
    if lmi.check(ex, t, ex.mu, "sound", "full").feasible:
        return Mark(0, "wrong: Theorem 1 certifies these delays; the gap lies beyond its bound")
    return Mark(2, "stable, and not certified: a point of the gap between a sufficient "
                "condition and the truth.")
