"""Exercises of lesson 05 (the numerical example): characteristic roots and delay margins.

The exact answers come from :mod:`lessonlib.exact.spectrum` (collocation, Newton and the
argument principle), never from the formula the student is asked for.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ... import lmi
from ...dde import LinearDDE
from ...exact import crossings, spectrum
from ...system import MultiAgentSystem
from ._template import Hint, Mark, exercise, matrix, number


def _scalar(a: float, b: float) -> LinearDDE:
    return LinearDDE(np.array([[float(a)]]), np.array([[[float(b)]]]))


@exercise("05.1", "the rightmost root by Lambert W", max_score=2)
def check_rightmost_root(a: float, b: float, tau: float, root: Any) -> Mark:
    """Exercise 05.1: the rightmost root of ``s - a - b exp(-s tau) = 0``.

    That is the characteristic equation of ``x' = a x + b x(t - tau)``.

    Either member of the rightmost conjugate pair earns full marks; 1 point for another
    characteristic root (another branch of Lambert W).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.special import lambertw
    >>> check_rightmost_root(0.0, -1.0, 1.0, lambertw(-1.0)).status   # x' = -x(t - 1)
    'correct'
    """
    if not tau > 0:
        raise ValueError(f"tau must be positive; got {tau}")
    s = complex(number(root, "root s", complex_ok=True))
    roots = spectrum.rightmost_roots(_scalar(a, b), tau, k=8)
    residual = abs(s - a - b * np.exp(-s * tau))
    scale = max(1.0, abs(s))
    if min(abs(s - roots[0]), abs(s - np.conj(roots[0]))) <= 1e-8 * scale:
        return Mark(2, f"Re s = {s.real:.4g}: the branch k = 0 of Lambert W gives the rightmost "
                    "root (with its conjugate).", s)
    if residual <= 1e-8 * scale:
        return Mark(1, "a characteristic root, but not the rightmost one: which branch of "
                    "Lambert W did you take?")
    return Mark(0, f"s - a - b e^(-s tau) = {residual:.3g} at your s, not 0: solve (s - a) tau "
                "e^((s - a) tau) = b tau e^(-a tau) for s")


@exercise("05.2", "the delay margin of x' = -b x(t - tau)", max_score=1)
def check_scalar_delay_margin(b: float, margin: Any) -> Mark:
    """Exercise 05.2: the delay margin of ``x' = -b x(t - tau)``, ``b > 0``, within 1e-4.

    The reference is :func:`lessonlib.exact.spectrum.delay_margin` (a frequency sweep
    checked by collocation), not the closed form.

    Examples
    --------
    >>> import math
    >>> check_scalar_delay_margin(1.0, math.pi / 2).status
    'correct'
    """
    if not b > 0:
        raise ValueError(f"b must be positive; got {b}")
    m = number(margin, "delay margin")
    exact = float(spectrum.delay_margin(_scalar(0.0, -b)))
    if abs(m - exact) <= 1e-4 * exact:
        return Mark(1, "rescaling time by b turns x' = -b x(t - tau) into x' = -x(t - b tau).",
                    m)
    if abs(m - np.pi / 2) <= 1e-4:
        return Mark(0, "that is the margin for b = 1: what does the substitution t = s / b do "
                    "to the delay?")
    return Mark(0, "too " + ("long" if m > exact else "short")
                + ": at the margin a root s = i omega sits on the imaginary axis; solve "
                "i omega = -b e^(-i omega tau) for |omega| and the smallest tau")


@exercise("05.3", "how fast the disagreement grows", max_score=1)
def check_growth_time(system: MultiAgentSystem, delays: ArrayLike, factor: float,
                      seconds: Any) -> Mark:
    """Exercise 05.3: the time in which the oscillation's amplitude grows by ``factor``.

    For constant ``delays`` with a rightmost pair ``s = sigma +- i omega``, ``sigma > 0``, the
    amplitude grows like ``exp(sigma t)``: by ``factor`` in ``ln(factor) / sigma`` seconds.
    Correct within 2 %.

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.paper_alternative()
    >>> check_growth_time(ex.system, ex.sim_delays, 10.0, 1.0).status
    'not yet'
    """
    if not factor > 1:
        raise ValueError(f"the growth factor must exceed 1; got {factor}")
    sigma = spectrum.spectral_abscissa(system, delays)
    if sigma <= 0:
        raise ValueError("these delays are stable: nothing grows")
    t = number(seconds, "time in seconds")
    expected = np.log(factor) / sigma
    if abs(t - expected) <= 0.02 * expected:
        return Mark(1, "exp(sigma t) = factor: the real part of the rightmost root sets the "
                    "growth, the imaginary part only the period.", t)
    root = spectrum.rightmost_roots(system, delays, k=1)[0]
    if abs(root.imag) > 0 and abs(t - np.log(factor) / abs(root.imag)) <= 0.02 * t:
        return Mark(0, "that uses the imaginary part of the root, which sets the period of the "
                    "oscillation, not its growth")
    if abs(t - 1.0 / sigma) <= 0.02 / sigma:
        return Mark(0, "1 / sigma is the time for a factor e, not for the factor asked")
    return Mark(0, "too " + ("long" if t > expected else "short")
                + ": the amplitude of exp(s t) with s = sigma + i omega is exp(sigma t)")


@exercise("05.4", "the exact margin along a ray", max_score=2)
def check_exact_margin(system: MultiAgentSystem, direction: ArrayLike, alpha: Any,
                       within: float = 0.02) -> Mark:
    """Exercise 05.4: the largest ``alpha`` with ``tau = alpha d`` (constant delays) stable.

    Full marks when the characteristic roots at ``alpha d`` all have ``Re s < 0`` and some
    root at ``(1 + within) alpha d`` has ``Re s >= 0``; 1 point within ``4 within``.

    Examples
    --------
    >>> import lessonlib as ll
    >>> s = ll.examples.repaired().system
    >>> check_exact_margin(s, [1.0, 1.0, 1.0], 0.1).evidence["score"]
    0
    """
    if not 0 < within < 0.1:
        raise ValueError(f"within must lie in (0, 0.1); got {within}")
    d = crossings.ray_direction(crossings.as_dde(system), direction)
    a = number(alpha, "scale alpha")
    if a <= 0:
        raise Hint("the scale alpha is positive")
    at = spectrum.characteristic_roots(system, a * d, 1).verdict
    if at.holds is None:
        return Mark(0, f"at alpha = {a:.4g} a root lies on the imaginary axis to within the "
                    "accuracy of the roots (marginal: not exponentially stable as far as can "
                    "be told); go a little lower")
    if not at.holds:
        return Mark(0, f"at alpha = {a:.4g} some characteristic root has Re s >= 0: the agents "
                    "do not reach consensus there; go lower")
    if spectrum.spectral_abscissa(system, (1 + within) * a * d) >= 0:
        return Mark(2, f"stable at alpha = {a:.4g}, unstable at {1 + within:g} alpha.", a)
    if spectrum.spectral_abscissa(system, (1 + 4 * within) * a * d) >= 0:
        return Mark(1, f"stable at alpha = {a:.4g} and at {1 + within:g} alpha: close, go a "
                    "little higher")
    return Mark(0, f"alpha = {a:.4g} and {1 + 4 * within:g} alpha are both stable: go higher")


@exercise("05.5", "stable, yet not certified", max_score=2)
def check_stable_but_not_certified(system: MultiAgentSystem, tau: Any, mu: ArrayLike,
                                   variant: str = "sound", structure: str = "full") -> Mark:
    """Exercise 05.5: constant delays that give consensus although Theorem 1 cannot certify them.

    Full marks when the delays are exactly stable (all roots ``Re s < 0``) and
    :func:`lessonlib.lmi.check` with ``taubar = tau`` does not certify them: a point of the
    gap between Theorem 1's sufficient bound and the truth.

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> check_stable_but_not_certified(ex.system, [0.05] * 3, ex.mu).evidence["score"]
    0
    """
    m = lmi.validate_mu(system, mu)
    t = matrix(tau, (system.r,), f"delays (one per edge, r = {system.r})")
    if np.any(t < 0):
        raise Hint("delays are not negative")
    at = spectrum.characteristic_roots(system, t, 1).verdict
    if at.holds is None:
        return Mark(0, "these constant delays are marginal: a root lies on the imaginary axis "
                    "to within the accuracy of the roots; go lower")
    if not at.holds:
        return Mark(0, "these constant delays are not stable: a root has Re s >= 0, so no "
                    "theorem could certify them; go lower")
    if lmi.check(system, t, m, variant, structure).feasible:
        return Mark(0, "Theorem 1 certifies these delays: go further out, beyond its bound but "
                    "inside the exact limit")
    return Mark(2, f"the roots are all in Re s < 0, and Theorem 1 ({variant}, {structure}) does "
                "not certify these bounds.", t)
