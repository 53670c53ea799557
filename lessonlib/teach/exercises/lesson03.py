"""Exercises of lesson 03 (Lemmas 2 and 3): both sides, a gap in closed form, equality."""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import inequalities as iq
from ._template import Hint, Mark, exercise, function, number, said

#: The function, interval and matrix of exercise 03.1.
W, GAMMA, X = iq.random_function("damped oscillation", n=2, seed=3), 0.8, iq.random_spd(2, seed=4)
#: The interval of exercise 03.4.
H1, H2 = 0.3, 1.1


@exercise("03.1", "both sides of Lemma 2", max_score=2)
def check_jensen_sides(lhs: Any, rhs: Any) -> list[float]:
    """Both sides of Lemma 2 for :data:`W` on ``[-GAMMA, 0]`` with :data:`X`: a point each.

    Examples
    --------
    >>> check_jensen_sides(1.0, 1.0).evidence["score"]
    0
    """
    return [number(lhs, "left-hand side"), number(rhs, "right-hand side")]


@check_jensen_sides.scores
def _score_sides(data: list[float]) -> Mark:
    (left, right), ref = data, iq.jensen(W, GAMMA, X, 0.0)
    scale = max(1.0, abs(ref.lhs), abs(ref.rhs))

    def near(a: float, b: float) -> bool:
        return abs(a - b) <= 1e-6 * scale

    ok_l, ok_r = near(left, ref.lhs), near(right, ref.rhs)
    if ok_l and ok_r:
        return Mark(2, "and the gap, right minus left, is >= 0.")
    hints = [] if ok_l else ["the left-hand side is wrong: " + (
        "minus gamma times a non-negative integral" if left > 0 else "is the factor gamma there?"
        if near(left * GAMMA, ref.lhs) or near(left / GAMMA, ref.lhs) else
        "integrate zdot^T X zdot over [t - gamma, t]")]
    if not ok_r:
        hints.append("the right-hand side has the wrong sign" if near(-right, ref.rhs) else
                     "the right-hand side is wrong: the quadratic form of [[-X, X], [X, -X]] in "
                     "(z(t), z(t - gamma))")
    return Mark(int(ok_l) + int(ok_r), "; ".join(hints))


def _gap_cases() -> list[tuple]:
    """Eight (h1, h2, tau, v, Y), both ends tau = h1 and tau = h2 first."""
    rng, out = np.random.default_rng(32), []
    for trial in range(8):
        n = int(rng.integers(1, 4))
        h1 = float(rng.uniform(0, 1))
        h2 = h1 + float(rng.uniform(0.2, 2))
        tau = {0: h1, 1: h2}.get(trial, float(rng.uniform(h1, h2)))
        out.append((h1, h2, tau, rng.standard_normal(n), iq.random_spd(n, seed=trial)))
    return out


@exercise("03.2", "the gap of Lemma 3 for an affine z", max_score=2, value=False)
def check_split_gap_formula(formula: Any) -> list[float]:
    """Check Lemma 3's gap in closed form for ``zdot = v``, on 8 random cases.

    A point if right up to a positive factor.

    Examples
    --------
    >>> check_split_gap_formula(lambda *a: 0).evidence["score"]
    0
    """
    gap, out = function(formula, "function gap(h1, h2, tau, v, Y)"), []
    for case in _gap_cases():
        try:
            value = gap(*case)
        except Exception as exc:
            raise Hint(f"your function raised {type(exc).__name__}: {said(exc)}") from None
        out.append(number(value, "formula's value"))
    return out


@check_split_gap_formula.scores
def _score_gap(got: list[float]) -> Mark:
    ref = [iq.split_bound(iq.affine_function(np.zeros_like(v), v), h1, h2, tau, Y).gap
           for h1, h2, tau, v, Y in _gap_cases()]
    if all(abs(g - r) <= 1e-8 * max(1.0, abs(r)) for g, r in zip(got, ref, strict=True)):
        return Mark(2, "it matches the quadrature on 8 cases, both ends included.")
    ratios = [g / r for g, r in zip(got[2:], ref[2:], strict=True)]
    if (max(abs(got[0]), abs(got[1])) <= 1e-8 and ratios[0] > 1e-6
            and np.ptp(ratios) <= 1e-8 * ratios[0]):
        return Mark(1, "right shape, wrong constant factor: expand (h2 - h1)^2 - (tau - h1)^2 "
                    "- (h2 - tau)^2")
    return Mark(0, "wrong: write zeta^T M zeta with a = (tau - h1) v and b = (h2 - tau) v, and "
                "the integral side with zdot = v")


@exercise("03.3", "equality in Lemma 2", max_score=1, value=False)
def check_jensen_equality(z: Any, zdot: Any = None) -> dict:
    """Check a non-constant ``z`` (VectorFunction, or ``z`` and ``zdot``): Lemma 2 equal.

    Examples
    --------
    >>> check_jensen_equality(lambda s: [s ** 2], lambda s: [2 * s]).status
    'not yet'
    """
    if z is None:
        raise Hint("no answer yet: replace None by your function z (and its zdot)")
    try:
        f = z if isinstance(z, iq.VectorFunction) else iq.from_callables(z, zdot)
        s, h = np.linspace(-1.0, 0.0, 41), 1e-5
        return {"z": f(s).tolist(), "zdot": f.derivative(s).tolist(),
                "difference": ((f(s + h) - f(s - h)) / (2 * h)).tolist(),
                "sides": [iq.jensen(f, 1.0).lhs, iq.jensen(f, 1.0).rhs]}
    except Exception as exc:
        raise Hint("your z and zdot could not be evaluated as functions of s "
                   f"({said(exc)})") from None


@check_jensen_equality.scores
def _score_equality(data: dict) -> Mark:
    zs, ds, fd = (np.array(data[k]) for k in ("z", "zdot", "difference"))
    lhs, rhs = data["sides"]
    if np.abs(fd - ds).max() > 1e-4 * max(1.0, float(np.abs(ds).max())):
        return Mark(0, "wrong: your zdot is not the derivative of your z")
    if np.ptp(zs, axis=0).max() <= 1e-12 * max(1.0, float(np.abs(zs).max())):
        return Mark(0, "wrong: a constant z makes both sides zero; find a non-constant one")
    if abs(rhs - lhs) <= 1e-9 * max(1.0, abs(lhs)):
        return Mark(1, "both sides agree: the equality case of Cauchy-Schwarz.")
    return Mark(0, "wrong: the sides differ; when is Cauchy-Schwarz, (int zdot)^2 <= gamma "
                "int zdot^2, an equality?")


@exercise("03.4", "where Lemma 3 loses most", max_score=1)
def check_widest_gap_delay(tau: Any) -> float:
    """Check the ``tau`` in ``[H1, H2]`` of Lemma 3's largest gap (affine z), to 1e-6 H2.

    Examples
    --------
    >>> check_widest_gap_delay(H2).status
    'not yet'
    """
    x = number(tau, "delay tau")
    if not H1 <= x <= H2:
        raise Hint(f"tau must lie in [h1, h2] = [{H1:g}, {H2:g}]")
    return x


@check_widest_gap_delay.scores
def _score_widest(x: float) -> Mark:
    if abs(x - (H1 + H2) / 2) <= 1e-6 * H2:
        return Mark(1, "right: as a function of tau the gap is largest there.")
    if x in (H1, H2):
        return Mark(0, "wrong: at an end of [h1, h2] one piece is empty and Lemma 3 is exact")
    return Mark(0, "wrong: write the gap of exercise 03.2 as a function of tau and find its "
                "maximum")
