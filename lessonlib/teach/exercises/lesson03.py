"""Exercises of lesson 03 (Lemmas 2 and 3): both sides, the gap's closed form, equality."""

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

    One point for each side.

    Examples
    --------
    >>> import lessonlib as ll
    >>> f = ll.inequalities.affine_function([0.0], [2.0])     # z(s) = 2 s, zdot = 2
    >>> check_jensen_sides(f, 0.5, None, -1.0, -1.0).status   # -0.5 * 0.5 * 4 and -(1)^2
    'correct'
    """
    ref = inequalities.jensen(f, gamma, X, t)
    left, right = number(lhs, "left-hand side"), number(rhs, "right-hand side")
    scale = max(1.0, abs(ref.lhs), abs(ref.rhs))
    ok_l = abs(left - ref.lhs) <= RTOL * scale
    ok_r = abs(right - ref.rhs) <= RTOL * scale
    if ok_l and ok_r:
        return Mark(2, f"and the gap rhs - lhs = {right - left:.4g} is >= 0.", (left, right))
    hints = []
    if not ok_l:
        if left > 0:
            hints.append("the left-hand side is minus gamma times a non-negative integral, so "
                         "it cannot be positive")
        elif abs(left * gamma - ref.lhs) <= RTOL * scale or \
                abs(left / gamma - ref.lhs) <= RTOL * scale:
            hints.append("the left-hand side is off by a factor gamma: it is -gamma * integral")
        else:
            hints.append("the left-hand side is wrong: integrate zdot^T X zdot over "
                         "[t - gamma, t]")
    if not ok_r:
        if abs(right + ref.rhs) <= RTOL * scale and ref.rhs != 0:
            hints.append("the right-hand side has the wrong sign")
        else:
            hints.append("the right-hand side is wrong: it is the quadratic form of "
                         "[[-X, X], [X, -X]] in (z(t), z(t - gamma))")
    return Mark(int(ok_l) + int(ok_r), "; ".join(hints))


def _split_cases(trials: int, seed: int) -> list[tuple[float, float, float, np.ndarray,
                                                        np.ndarray, float]]:
    """Seeded cases (h1, h2, tau, v, Y, gap), the first two at tau = h1 and tau = h2."""
    rng = np.random.default_rng(seed)
    cases = []
    for trial in range(trials + 2):
        n = int(rng.integers(1, 4))
        h1 = float(rng.uniform(0, 1))
        h2 = h1 + float(rng.uniform(0.2, 2))
        tau = {0: h1, 1: h2}.get(trial, float(rng.uniform(h1, h2)))
        v, c = rng.standard_normal((2, n))
        Y = inequalities.random_spd(n, seed=trial)
        ref = inequalities.split_bound(inequalities.affine_function(c, v), h1, h2, tau, Y)
        cases.append((h1, h2, tau, v, Y, ref.gap))
    return cases


@exercise("03.2", "the gap of Lemma 3 for an affine z", max_score=2)
def check_split_gap_formula(formula: Any, trials: int = 6, seed: int = 0) -> Mark:
    """Exercise 03.2: a closed form ``gap(h1, h2, tau, v, Y)`` of Lemma 3's gap, ``zdot = v``.

    Compared with the gap that :func:`lessonlib.inequalities.split_bound` computes by
    quadrature, on seeded random cases and at both ends ``tau = h1``, ``tau = h2``; any
    equivalent form passes. One point for a formula right up to a constant factor.

    Examples
    --------
    >>> check_split_gap_formula(lambda h1, h2, tau, v, Y: 2 * (tau - h1) * (h2 - tau)
    ...                         * (v @ Y @ v)).status
    'correct'
    """
    gap = function(formula, "function gap(h1, h2, tau, v, Y)")
    cases = _split_cases(trials, seed)
    got = [number(call(gap, h1, h2, tau, v, Y), "formula's value")
           for h1, h2, tau, v, Y, _ in cases]
    ref = [c[-1] for c in cases]
    wrong = [i for i, (g, r) in enumerate(zip(got, ref, strict=True))
             if abs(g - r) > 1e-8 * max(1.0, abs(r))]
    if not wrong:
        return Mark(2, f"it matches the quadrature on {len(cases)} cases, including both "
                    "ends.")
    inner = [(g, r) for g, r in zip(got, ref, strict=True) if abs(r) > 1e-12]
    ratios = [g / r for g, r in inner]
    ends_zero = all(abs(got[i]) <= 1e-8 for i in (0, 1))
    if ends_zero and ratios and np.ptp(ratios) <= 1e-8 * max(1.0, abs(ratios[0])):
        return Mark(1, "right shape, wrong constant factor: expand (h2 - h1)^2 - (tau - h1)^2 "
                    "- (h2 - tau)^2")
    i = wrong[0]
    h1, h2, tau = cases[i][:3]
    where = ("at tau = h1" if i == 0 else "at tau = h2" if i == 1
             else "for tau strictly between h1 and h2")
    side = "too large" if got[i] > ref[i] else "too small"
    return Mark(0, f"your gap is {side} {where} (h1 = {h1:.3g}, h2 = {h2:.3g}, tau = "
                f"{tau:.3g}); write zeta^T M zeta with a = (tau - h1) v and b = (h2 - tau) v")


@exercise("03.3", "equality in Lemma 2", max_score=1)
def check_jensen_equality(z: Any, zdot: Any = None, gamma: float = 1.0,
                          X: ArrayLike | None = None) -> Mark:
    """Exercise 03.3: a non-constant ``z`` for which Lemma 2 is an equality on ``[-gamma, 0]``.

    ``z`` is a :class:`lessonlib.inequalities.VectorFunction`, or a plain function of one real
    number with ``zdot`` its derivative.

    Examples
    --------
    >>> check_jensen_equality(lambda s: [1 + 3 * s], lambda s: [3.0]).status
    'correct'
    """
    if z is None:
        raise Hint("no answer yet: replace None by your function z (and its zdot)")
    if isinstance(z, inequalities.VectorFunction):
        f = z
    else:
        if not (callable(z) and callable(zdot)):
            raise Hint("give z and zdot as functions of one number s")
        try:
            f = inequalities.from_callables(z, zdot)
        except Exception as exc:
            raise Hint(f"your z could not be evaluated: {exc}") from None
    s = np.linspace(-gamma, 0.0, 41)
    h = 1e-5 * max(1.0, gamma)
    try:
        zs, ds = f(s), f.derivative(s)
        fd = (f(s + h) - f(s - h)) / (2 * h)
        bound = inequalities.jensen(f, gamma, X, 0.0)
    except (ValueError, TypeError, ArithmeticError) as exc:
        raise Hint(f"your function could not be used: {exc}") from None
    if np.abs(fd - ds).max() > 1e-4 * max(1.0, float(np.abs(ds).max())):
        return Mark(0, "your zdot is not the derivative of your z")
    if np.ptp(zs, axis=0).max() <= 1e-12 * max(1.0, float(np.abs(zs).max())):
        return Mark(0, "a constant z makes both sides zero; find a non-constant one")
    if abs(bound.gap) <= 1e-9 * max(1.0, abs(bound.lhs)):
        return Mark(1, "both sides agree: Cauchy-Schwarz is an equality exactly when zdot is "
                    "constant.")
    return Mark(0, f"the right-hand side exceeds the left by {100 * bound.relative_gap:.3g}% "
                "of its size; when is the Cauchy-Schwarz inequality (int zdot)^2 <= "
                "gamma int zdot^2 an equality?")


@exercise("03.4", "where Lemma 3 loses most", max_score=1)
def check_widest_gap_delay(h1: float, h2: float, tau: Any) -> Mark:
    """Exercise 03.4: the ``tau`` in ``[h1, h2]`` at which Lemma 3's gap is largest (affine z).

    The gap ``2 (tau - h1)(h2 - tau) v^T Y v`` is largest at the midpoint.

    Examples
    --------
    >>> check_widest_gap_delay(0.0, 1.0, 0.5).status
    'correct'
    """
    if not 0 <= h1 < h2:
        raise ValueError(f"need 0 <= h1 < h2; got h1 = {h1}, h2 = {h2}")
    x = number(tau, "delay tau")
    if not h1 <= x <= h2:
        raise Hint(f"tau must lie in [h1, h2] = [{h1:g}, {h2:g}]")
    mid = (h1 + h2) / 2
    if abs(x - mid) <= 1e-6 * h2:
        return Mark(1, "the gap 2 (tau - h1)(h2 - tau) v'Yv is a parabola in tau, largest "
                    "halfway.", x)
    if x in (h1, h2):
        return Mark(0, "at an end of [h1, h2] one of the two pieces is empty and Lemma 3 is "
                    "exact: that is where the gap is smallest")
    return Mark(0, "not there: write the gap of exercise 03.2 as a function of tau and find "
                "its maximum")
