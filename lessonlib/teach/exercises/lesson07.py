"""Exercises of lesson 07 (closing the gap): the Bessel-Legendre bounds, their price, a design.

The references are lessonlib's own computations, never the formula the student is asked
for: the bounds by Gauss-Legendre quadrature
(:func:`lessonlib.hierarchy.legendre.bessel_legendre_bounds`), the unknowns by counting the
variables of the cvxpy model (:func:`lessonlib.lmi.form_model`), the margin from the
characteristic roots (:func:`lessonlib.exact.crossings.uniform_delay_margin`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ... import lmi
from ...exact.crossings import uniform_delay_margin
from ...hierarchy import legendre
from ...system import MultiAgentSystem
from ._template import Hint, Mark, call, exercise, function, matrix, number

#: Relative tolerance on the bounds of exercise 07.1 (they are integrals of a smooth function).
BOUND_RTOL = 1e-4


@exercise("07.1", "the Bessel-Legendre bounds of a function", max_score=2)
def check_bessel_legendre_bounds(derivative: Callable[[np.ndarray], Any], h: float,
                                 bounds: Any) -> Mark:
    """Exercise 07.1: the lower bounds of orders 0, 1, 2 of ``int_{-h}^0 x'(u)^2 du``.

    Two points for the three bounds within :data:`BOUND_RTOL`; one point for Jensen's and
    Wirtinger's (orders 0 and 1) with a wrong order 2.

    Examples
    --------
    >>> check_bessel_legendre_bounds(lambda u: 1 + 2 * u, 1.0, [0.0, 1 / 3, 1 / 3]).status
    'correct'
    >>> check_bessel_legendre_bounds(lambda u: 1 + 2 * u, 1.0, None).sentence
    'no answer yet: replace None by your three bounds (orders 0, 1, 2) (0/2 points)'
    """
    if not (np.isfinite(h) and h > 0):
        raise ValueError(f"h must be a positive number; got {h!r}")
    given = matrix(bounds, (3,), "three bounds (orders 0, 1, 2)")
    integral, expected = legendre.bessel_legendre_bounds(derivative, h, 2)
    scale = max(abs(integral), 1e-300)
    right = np.abs(given - expected) <= BOUND_RTOL * scale
    if right.all():
        return Mark(2, "each order adds one more Legendre coefficient of x', so the bounds "
                    "rise towards the integral.", given)
    if np.any(np.diff(given) < -BOUND_RTOL * scale):
        return Mark(0, "your bounds decrease with the order, but each order adds a "
                    "non-negative term (2j+1) Omega_j^2 / h to the one before")
    if np.any(given > integral + BOUND_RTOL * scale):
        return Mark(0, "a bound exceeds the integral of x'^2 itself: a lower bound cannot")
    if right[:2].all():
        return Mark(1, "Jensen's and Wirtinger's bounds are right; order 2 adds "
                    "5 Omega_2^2 / h with Omega_2 the integral of L_2(u) x'(u), "
                    "L_2(u) = P_2(1 + 2u/h)")
    if right[0]:
        return Mark(0, "Jensen's bound is right; the next ones need the Legendre polynomials "
                    "shifted to [-h, 0] and the weights 2j + 1")
    return Mark(0, "start from Jensen's bound (x(0) - x(-h))^2 / h, i.e. Omega_0^2 / h")


@exercise("07.2", "the price of an order", max_score=2)
def check_unknowns(system: MultiAgentSystem, unknowns: Any, structure: str = "full",
                   orders: tuple[int, ...] = (0, 1, 2, 3, 4)) -> Mark:
    """Exercise 07.2: a function ``N -> the number of scalar unknowns`` of the order-N form.

    The reference counts the variables of the cvxpy model of ``variant="legendre"`` with
    ``structure`` (symmetric matrices counted once per pair of entries) for each of
    ``orders``. Two points for all of them; one point for order 0 (Jensen's functional) only.

    Examples
    --------
    >>> import lessonlib as ll
    >>> s = ll.examples.repaired().system
    >>> check_unknowns(s, lambda N: 0, orders=(0, 1)).sentence.split(":")[0]
    'order 0 has 70 unknowns, not 0'
    """
    f = function(unknowns, "function of the order N")
    expected = {N: lmi.form_model(system, "legendre", structure, N).n_scalars for N in orders}
    given = {}
    for N in orders:
        value = call(f, N)
        try:
            given[N] = float(value)
        except (TypeError, ValueError):
            raise Hint(f"your function returned {type(value).__name__} at N = {N}, not a "
                       "number") from None
    wrong = [N for N in orders if given[N] != expected[N]]
    if not wrong:
        return Mark(2, "P acts on 1 + r N blocks, S_k and R_k on one each: the count grows "
                    "like the square of N, the solver's work much faster.")
    first = min(orders)
    if first not in wrong:
        return Mark(1, f"right at N = {first}, wrong at N = {wrong[0]}: which blocks does "
                    "the state zeta of V_N hold, and how many per edge?")
    return Mark(0, f"order {first} has {expected[first]} unknowns, not {given[first]:g}: "
                "count P, S_k, R_k of V_N with the structure's size of a block")


@exercise("07.3", "the designed gain's true margin", max_score=2)
def check_designed_margin(system: MultiAgentSystem, margin: Any) -> Mark:
    """Exercise 07.3: the exact uniform delay limit (constant delays) of ``system``.

    Two points within 0.5 %, one within 2 %; the reference is the per-mode crossing
    computation of :func:`lessonlib.exact.crossings.uniform_delay_margin`.

    Examples
    --------
    >>> import lessonlib as ll
    >>> s = ll.examples.repaired().system
    >>> check_designed_margin(s, 1.0).sentence.split(":")[0]
    'too high'
    """
    m = number(margin, "exact delay limit")
    exact = float(uniform_delay_margin(system)[0])
    if not np.isfinite(exact):
        raise ValueError("this network is stable for every uniform delay: no limit exists")
    error = abs(m - exact) / exact
    if error <= 0.005:
        return Mark(2, "a certificate is only ever a lower bound of this number.", m)
    if error <= 0.02:
        return Mark(1, "within 2 %, not yet within 0.5 %: compute the limit, do not read it "
                    "off a plot")
    return Mark(0, "too " + ("high" if m > exact else "low") + ": the limit comes from the "
                "characteristic roots (lesson 05), not from any LMI")


__all__ = ["BOUND_RTOL", "check_bessel_legendre_bounds", "check_designed_margin",
           "check_unknowns"]
