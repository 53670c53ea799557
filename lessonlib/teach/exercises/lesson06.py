"""Exercises of lesson 06 (beyond the paper): forms that certify, full or I kron X, a refutation."""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

from ... import examples, lmi, theorem1
from ...beyond import roots
from ._template import Hint, Mark, exercise, matrix, number


@lru_cache(maxsize=1)
def box() -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
    """Return the box ``taubar`` that the printed LMI certifies, and the two points shown in it.

    The LMI: full matrices, mu = 0, along ``d`` of :func:`lessonlib.examples.v4_counterexample`;
    the points: ``tau_3 = 0`` and ``tau_3 = taubar_3 / 10``, both unstable.
    """
    system, d, _ = examples.v4_counterexample()
    taubar = lmi.max_delay(system, 0.0, d, "paper", "full", tol=1e-4) * d
    return taubar, tuple(taubar * np.array([1.0, 1.0, f, 1.0]) for f in (0.0, 0.1))


@exercise("06.1", "the forms that certify the box", max_score=2)
def check_forms_certifying(forms: Any) -> list:
    """Check the forms ``(variant, structure)`` certifying :func:`box`: a point less per error.

    Examples
    --------
    >>> check_forms_certifying([("sound", "full")]).status
    'not yet'
    """
    if forms is None:
        raise Hint("no answer yet: replace None by a list of (variant, structure) pairs")
    try:
        given = sorted({(str(v), str(s)) for v, s in forms})
    except Exception:
        raise Hint("give a list of pairs such as [('paper', 'kron')]") from None
    if set(given) - set(theorem1.FORMS):
        raise Hint(f"{sorted(set(given) - set(theorem1.FORMS))} are not forms of Theorem 1; "
                   f"they are {list(theorem1.FORMS)}")
    return [list(f) for f in given]


@check_forms_certifying.scores
def _score_forms(data: list) -> Mark:
    system, given = examples.v4_counterexample()[0], {tuple(f) for f in data}
    truth = {f for f in theorem1.FORMS if lmi.check(system, box()[0], 0.0, *f).feasible}
    if given == truth:
        return Mark(2, "exactly those forms certify it.")
    extra, missing = given - truth, truth - given
    hint = " and ".join(([f"{len(extra)} of your forms do not certify it"] if extra else [])
                        + ([f"{len(missing)} that do are missing"] if missing else []))
    if any(v == "sound" for v, _ in extra):
        hint += "; a sound form never certifies a box that holds an unstable delay"
    return Mark(max(0, 2 - len(extra) - len(missing)), hint)


@exercise("06.2", "what full matrices buy", max_score=2)
def check_structure_gain(ratio: Any) -> float:
    """Check the ratio of the repaired example's uniform bounds, full over kron (2 %).

    Examples
    --------
    >>> check_structure_gain(1.0).status
    'not yet'
    """
    return number(ratio, "ratio full / kron")


@check_structure_gain.scores
def _score_ratio(q: float) -> Mark:
    ex = examples.repaired()
    kron, full = (lmi.max_delay(ex, ex.mu, structure=s, tol=2e-4) for s in ("kron", "full"))
    if abs(q - full / kron) <= 0.02 * full / kron:
        return Mark(2, "the two bounds' ratio: what one matrix per relative state buys.")
    if abs(q - kron / full) <= 0.02 * kron / full:
        return Mark(0, "wrong: that is kron / full; full matrices include I kron X, so they "
                    "certify at least as much")
    return Mark(0, "wrong: compute both bounds with lmi.max_delay and divide")


@exercise("06.3", "another unstable delay in the certified box", max_score=2)
def check_unstable_in_box(tau: Any) -> list:
    """Unstable constant delays in :func:`box`, other than (or 1e-3 away from) the two shown.

    Examples
    --------
    >>> check_unstable_in_box([0.0] * 4).sentence.split(":")[0]
    'wrong'
    """
    t = np.asarray(matrix(tau, (4,), "delays (one per edge, r = 4)"))
    taubar = box()[0]
    if np.any(t < 0) or np.any(t > taubar * (1 + 1e-12)):
        raise Hint("the point must lie in the box 0 <= tau_k <= taubar_k")
    return t.tolist()


@check_unstable_in_box.scores
def _score_unstable(t: list) -> Mark:
    taubar, shown = box()
    if any(np.abs(np.array(t) - p).max() <= 1e-3 * taubar.max() for p in shown):
        return Mark(0, "wrong: that point (or one next to it) is shown above; find another")
    sigma = roots.spectral_abscissa(examples.v4_counterexample()[0], t)
    if sigma <= 0:
        return Mark(0, "wrong: these delays are stable; which delay lowers the margin?")
    return Mark(2, "inside the certified box, and unstable: the LMI as printed certifies an "
                "unstable delay.")
