"""Exercises of lesson 06 (beyond the paper): the forms of Theorem 1 and the V_4 gap."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ... import lmi, theorem1
from ...exact import spectrum
from ...system import MultiAgentSystem
from ._template import Hint, Mark, exercise, matrix, number, set_score


@exercise("06.1", "the forms that certify the box", max_score=2)
def check_forms_certifying(system: MultiAgentSystem, taubar: ArrayLike, mu: ArrayLike,
                           forms: Any) -> Mark:
    """Exercise 06.1: the ``(variant, structure)`` forms of Theorem 1 that certify ``taubar``.

    Two points, less one for each form too many or missing (never below 0).

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> check_forms_certifying(ex.system, 0.05, ex.mu, list(ll.theorem1.FORMS)).status
    'correct'
    """
    m = lmi.validate_mu(system, mu)
    tb = lmi.validate_taubar(system, taubar)
    if forms is None:
        raise Hint("no answer yet: replace None by a list of (variant, structure) pairs")
    try:
        given = {(str(v), str(s)) for v, s in forms}
    except (TypeError, ValueError):
        raise Hint("give a list of pairs such as [('paper', 'kron')]") from None
    unknown = given - set(theorem1.FORMS)
    if unknown:
        raise Hint(f"{sorted(unknown)} are not forms of Theorem 1; the variants are "
                   f"{list(theorem1.VARIANTS)}, the structures {list(theorem1.STRUCTURES)}")
    truth = {f for f in theorem1.FORMS if lmi.check(system, tb, m, *f).feasible}
    if given == truth:
        return Mark(2, "exactly those forms certify it.", sorted(given))
    score, extra, missing = set_score(given, truth, 2)
    parts = []
    if extra:
        parts.append(f"{len(extra)} of your forms do not certify it")
    if missing:
        parts.append(f"{len(missing)} form(s) that certify it are missing")
    hint = " and ".join(parts)
    if any(v == "sound" for v, _ in extra):
        hint += "; a sound form never certifies a box that holds an unstable delay"
    return Mark(score, hint)


@exercise("06.2", "what full matrices buy", max_score=2)
def check_structure_gain(system: MultiAgentSystem, mu: ArrayLike, ratio: Any,
                         variant: str = "sound", within: float = 0.02) -> Mark:
    """Exercise 06.2: the ratio ``max_delay(full) / max_delay(kron)`` of the uniform bounds.

    Full marks within ``within`` of the true ratio, 1 point within ``5 within``. The kron
    bound is bisected; the full one is only checked at ``(1 -+ tol) ratio * kron``.

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> check_structure_gain(ex.system, ex.mu, 0.5).sentence.split(":")[0]
    'full matrices include I kron X as a special case, so they certify at least as much'
    """
    m = lmi.validate_mu(system, mu)
    q = number(ratio, "ratio full / kron")
    if q < 1:
        return Mark(0, "full matrices include I kron X as a special case, so they certify at "
                    "least as much: the ratio is >= 1")
    kron_ = lmi.max_delay(system, m, variant=variant, structure="kron", tol=within / 20)
    if kron_ == 0:
        raise ValueError("the I kron X structure certifies nothing here: no ratio exists")

    def full_certifies(x: float) -> bool:
        return lmi.check(system, x * kron_, m, variant, "full").feasible

    for score, tol in ((2, within), (1, 5 * within)):
        if full_certifies(q / (1 + tol)) and not full_certifies(q * (1 + tol)):
            return Mark(score, f"within {tol:.0%} of the ratio of the two bounds." if score == 2
                        else f"within {tol:.0%}, not yet within {within:.0%}: compute both "
                        "bounds with lmi.max_delay", q if score == 2 else None)
    return Mark(0, "too " + ("high" if not full_certifies(q) else "low")
                + ": compute both bounds with lmi.max_delay")


@exercise("06.3", "another unstable delay in the certified box", max_score=2)
def check_unstable_in_box(system: MultiAgentSystem, taubar: ArrayLike, tau: Any,
                          shown: ArrayLike = ()) -> Mark:
    """Exercise 06.3: constant delays ``0 <= tau <= taubar`` (a certified box) that are unstable.

    ``shown`` lists points the lesson already showed; they earn nothing.

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> check_unstable_in_box(ex.system, [0.2] * 3, [0.1] * 3).sentence.split(":")[0]
    'these delays are stable'
    """
    tb = lmi.validate_taubar(system, taubar)
    t = matrix(tau, (system.r,), f"delays (one per edge, r = {system.r})")
    slack = 1e-12 * max(1.0, float(tb.max()))
    if np.any(t < -slack) or np.any(t > tb + slack):
        k = int(np.flatnonzero((t < -slack) | (t > tb + slack))[0])
        raise Hint(f"tau_{k + 1} is outside [0, taubar_{k + 1}]: the point must lie in the box")
    for p in np.atleast_2d(np.asarray(shown, dtype=float)) if np.size(shown) else ():
        if np.allclose(t, p, rtol=1e-9, atol=1e-12):
            return Mark(0, "that point is shown above; find another one")
    sigma = spectrum.spectral_abscissa(system, t)
    if sigma <= 0:
        return Mark(0, f"these delays are stable: the rightmost root has Re s = {sigma:.3g} "
                    "< 0; move along an edge whose delay lowers the margin")
    return Mark(2, f"inside the certified box, and the rightmost root has Re s = {sigma:.3g} "
                "> 0: the LMI as printed certifies an unstable delay.", t)
