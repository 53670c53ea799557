"""Exercises of lesson 03 (Lemmas 2 and 3): both sides, a gap in closed form, equality."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ... import inequalities
from ._template import RTOL, Hint, Mark, call, exercise, function, number


@exercise("03.1", "both sides of Lemma 2", max_score=2)
def check_jensen_sides(f: inequalities.VectorFunction, gamma: float, X: ArrayLike | None,
                       lhs: Any, rhs: Any, t: float = 0.0) -> Mark:
    """Exercise 03.1: both sides of Lemma 2, eq. (1), for ``z = f`` on ``[t - gamma, t]``.

    A point for each side.

    Examples
    --------
    >>> import lessonlib as ll
    >>> f = ll.inequalities.affine_function([0.0], [2.0])
    >>> check_jensen_sides(f, 0.5, None, 1.0, 1.0).evidence["score"]
    0
    """
    ref = inequalities.jensen(f, gamma, X, t)
    left, right = number(lhs, "left-hand side"), number(rhs, "right-hand side")
    scale = max(1.0, abs(ref.lhs), abs(ref.rhs))
    ok_l, ok_r = abs(left - ref.lhs) <= RTOL * scale, abs(right - ref.rhs) <= RTOL * scale
    if ok_l and ok_r:
        return Mark(2, "and the gap, right minus left, is >= 0.", [left, right])
    hints = []
    if not ok_l:
        hints.append("the left-hand side is wrong: minus gamma times a non-negative integral"
                     if left > 0 else "the left-hand side is wrong: is the factor gamma there?"
                     if min(abs(left * gamma - ref.lhs), abs(left / gamma - ref.lhs))
                     <= RTOL * scale else "the left-hand side is wrong: integrate "
                     "zdot^T X zdot over [t - gamma, t]")
    if not ok_r:
        hints.append("the right-hand side has the wrong sign" if ref.rhs and abs(right + ref.rhs)
                     <= RTOL * scale else "the right-hand side is wrong: the quadratic form of "
                     "[[-X, X], [X, -X]] in (z(t), z(t - gamma))")
    return Mark(int(ok_l) + int(ok_r), "; ".join(hints))


@exercise("03.2", "the gap of Lemma 3 for an affine z", max_score=2)
def check_split_gap_formula(formula: Any) -> Mark:
    """Exercise 03.2: a closed form ``gap(h1, h2, tau, v, Y)`` of Lemma 3's gap when ``zdot = v``.

    Compared with the quadrature of :func:`lessonlib.inequalities.split_bound` on random
    cases, both ends ``tau = h1``, ``tau = h2`` among them; any equivalent form passes. A point
    for a formula right up to a positive constant factor.

    Examples
    --------
    >>> check_split_gap_formula(lambda *a: 0).evidence["score"]
    0
    """
    gap = function(formula, "function gap(h1, h2, tau, v, Y)")
    rng = np.random.default_rng(32)
    got, ref = [], []
    for trial in range(8):
        n = int(rng.integers(1, 4))
        h1 = float(rng.uniform(0, 1))
        h2 = h1 + float(rng.uniform(0.2, 2))
        tau = {0: h1, 1: h2}.get(trial, float(rng.uniform(h1, h2)))
        v, c = rng.standard_normal((2, n))
        Y = inequalities.random_spd(n, seed=trial)
        ref.append(inequalities.split_bound(inequalities.affine_function(c, v), h1, h2, tau, Y).gap)
        got.append(number(call(gap, h1, h2, tau, v, Y), "formula's value"))
    if all(abs(g - r) <= 1e-8 * max(1.0, abs(r)) for g, r in zip(got, ref, strict=True)):
        return Mark(2, "it matches the quadrature on 8 cases, both ends included.", formula)
    ratios = [g / r for g, r in zip(got[2:], ref[2:], strict=True)]
    if (max(abs(got[0]), abs(got[1])) <= 1e-8 and ratios[0] > 1e-6
            and np.ptp(ratios) <= 1e-8 * abs(ratios[0])):
        return Mark(1, "right shape, wrong constant factor: expand (h2 - h1)^2 - (tau - h1)^2 "
                    "- (h2 - tau)^2")
    return Mark(0, "wrong: write zeta^T M zeta with a = (tau - h1) v and b = (h2 - tau) v, and "
                "the integral side with zdot = v")


@exercise("03.3", "equality in Lemma 2", max_score=1)
def check_jensen_equality(z: Any, zdot: Any = None, gamma: float = 1.0) -> Mark:
    """Exercise 03.3: a non-constant ``z`` for which Lemma 2 is an equality on ``[-gamma, 0]``.

    ``z`` is a :class:`lessonlib.inequalities.VectorFunction`, or a function of one number
    with ``zdot`` its derivative.

    Examples
    --------
    >>> check_jensen_equality(lambda s: [s ** 2], lambda s: [2 * s]).status
    'not yet'
    """
    if z is None:
        raise Hint("no answer yet: replace None by your function z (and its zdot)")
    try:
        f = z if isinstance(z, inequalities.VectorFunction) else \
            inequalities.from_callables(z, zdot)
        s, h = np.linspace(-gamma, 0.0, 41), 1e-5 * max(1.0, gamma)
        zs, ds, fd = f(s), f.derivative(s), (f(s + h) - f(s - h)) / (2 * h)
        bound = inequalities.jensen(f, gamma, None, 0.0)
    except Exception as exc:
        raise Hint(f"your z and zdot could not be evaluated as functions of s ({exc})") from None
    if np.abs(fd - ds).max() > 1e-4 * max(1.0, float(np.abs(ds).max())):
        return Mark(0, "wrong: your zdot is not the derivative of your z")
    if np.ptp(zs, axis=0).max() <= 1e-12 * max(1.0, float(np.abs(zs).max())):
        return Mark(0, "wrong: a constant z makes both sides zero; find a non-constant one")
    if abs(bound.gap) <= 1e-9 * max(1.0, abs(bound.lhs)):
        return Mark(1, "both sides agree: the equality case of Cauchy-Schwarz.", None)
    return Mark(0, "wrong: the sides differ; when is Cauchy-Schwarz, (int zdot)^2 <= gamma "
                "int zdot^2, an equality?")


@exercise("03.4", "where Lemma 3 loses most", max_score=1)
def check_widest_gap_delay(h1: float, h2: float, tau: Any) -> Mark:
    """Exercise 03.4: the ``tau`` in ``[h1, h2]`` at which Lemma 3's gap is largest (affine z).

    Examples
    --------
    >>> check_widest_gap_delay(0.0, 1.0, 1.0).status
    'not yet'
    """
    if not 0 <= h1 < h2:
        raise ValueError(f"need 0 <= h1 < h2; got h1 = {h1}, h2 = {h2}")
    x = number(tau, "delay tau")
    if not h1 <= x <= h2:
        raise Hint(f"tau must lie in [h1, h2] = [{h1:g}, {h2:g}]")
    if abs(x - (h1 + h2) / 2) <= 1e-6 * h2:
        return Mark(1, "right: as a function of tau the gap is largest there.", x)
    if x in (h1, h2):
        return Mark(0, "wrong: at an end of [h1, h2] one piece is empty and Lemma 3 is exact")
    return Mark(0, "wrong: write the gap of exercise 03.2 as a function of tau and find its "
                "maximum")
