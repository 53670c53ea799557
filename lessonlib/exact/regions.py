"""Certified regions of LMI forms beside the exact stable region, in a 2-D slice.

Along each ray ``taubar = alpha (cos theta e_k1 + sin theta e_k2)`` (the other bounds 0)
this records the exact limit for constant delays (:func:`lessonlib.exact.spectrum.delay_margin`)
and each form's largest certified scale (:func:`lessonlib.lmi.max_delay`). A form is
``(variant, structure)`` for Theorem 1 or ``(variant, structure, order)`` for the hierarchy
beyond it (:mod:`lessonlib.hierarchy`). Since every form covers constant delays, a sound
form's radius can never exceed the exact one (``docs/theory.md``, "What Theorem 1 can be
compared with"); lessons 06 and 07 draw them on one picture
(:func:`lessonlib.teach.plotting.regions_figure`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .. import lmi, theorem1
from ..system import MultiAgentSystem
from . import spectrum


@dataclass(frozen=True)
class SliceRegions:
    """Exact and certified radii along the rays of one slice ``(taubar_k1, taubar_k2)``.

    Attributes
    ----------
    k1, k2 : int
        The two 0-based edges of the slice (the others are 0).
    angles : numpy.ndarray
        Ray angles theta in ``[0, pi/2]``.
    exact : numpy.ndarray
        Exact limit along each ray (``inf`` where stability is never lost in the search).
    certified : dict
        ``form -> radii`` of each form's certified region; a form is ``(variant,
        structure)`` for Theorem 1, ``(variant, structure, order)`` for the hierarchy.
    mu : tuple of float
        The rate bounds used by the LMI.
    """

    k1: int
    k2: int
    angles: np.ndarray
    exact: np.ndarray
    certified: dict[tuple, np.ndarray]
    mu: tuple[float, ...]

    def points(self, radii: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Return the boundary points ``(x, y)`` of ``radii`` along the rays."""
        r = np.asarray(radii, dtype=float)
        return r * np.cos(self.angles), r * np.sin(self.angles)

    def area_ratio(self, form: tuple) -> float:
        """Area of a form's certified region over the exact region's (polygons via rays)."""

        def area(r: np.ndarray) -> float:
            x, y = self.points(r)
            x, y = np.append(x, 0.0), np.append(y, 0.0)
            return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))

        if not np.all(np.isfinite(self.exact)):
            return float("nan")
        return area(self.certified[form]) / area(self.exact)


def slice_regions(
    system: MultiAgentSystem, mu: ArrayLike, k1: int = 0, k2: int = 1, n_rays: int = 9,
    forms: Sequence[tuple] | None = None, tol: float = 5e-3,
    progress: Callable[[str], object] | None = None,
) -> SliceRegions:
    """Return the exact and certified radii along ``n_rays`` rays of the slice ``(k1, k2)``.

    Parameters
    ----------
    system : MultiAgentSystem
    mu : float or array_like
        Rate bounds for the LMI (constant delays satisfy any ``mu >= 0``).
    k1, k2 : int
        Two different 0-based edges.
    n_rays : int
        Rays from theta = 0 to pi/2, ``>= 2``.
    forms : sequence of tuples, optional
        ``(variant, structure)`` or ``(variant, structure, order)`` (:func:`lessonlib.lmi.check`);
        default every form of Theorem 1. A form of the hierarchy is searched after the
        orders below it on each ray, so list the orders from low to high.
    tol : float
        Absolute tolerance of each bisection.
    progress : callable, optional
        Called with a short sentence after each form (its time), e.g. ``print``.

    Examples
    --------
    >>> import lessonlib as ll
    >>> s = ll.examples.repaired().system
    >>> reg = slice_regions(s, 0.0, 0, 2, n_rays=2, forms=[("legendre", "kron", 0)], tol=0.05)
    >>> bool(np.all(reg.certified[("legendre", "kron", 0)] <= reg.exact))
    True
    """
    if int(n_rays) < 2:
        raise ValueError(f"n_rays must be at least 2; got {n_rays}")
    k1, k2 = int(k1), int(k2)
    if k1 == k2 or not (0 <= k1 < system.r and 0 <= k2 < system.r):
        raise ValueError(f"k1 and k2 must be two different edges in 0..{system.r - 1}; "
                         f"got {k1}, {k2}")
    forms = list(theorem1.FORMS) if forms is None else [tuple(f) for f in forms]
    for form in forms:
        if len(form) not in (2, 3):
            raise ValueError(f"a form is (variant, structure) or (variant, structure, order); "
                             f"got {form!r}")
        lmi.check_form(*form)
    m = lmi.validate_mu(system, mu)
    angles = np.linspace(0.0, np.pi / 2, int(n_rays))
    dirs = []
    for th in angles:
        d = np.zeros(system.r)
        d[k1], d[k2] = np.cos(th), np.sin(th)
        dirs.append(d)
    exact = np.array([float(spectrum.delay_margin(system, d)) for d in dirs])
    certified = {}
    for form in forms:
        start = time.perf_counter()
        order = form[2] if len(form) == 3 else None
        certified[form] = np.array([lmi.max_delay(system, m, d, form[0], form[1], tol=tol,
                                                  order=order) for d in dirs])
        if progress is not None:
            progress(f"{lmi.form_name(form[0], form[1], order)}: {len(dirs)} rays in "
                     f"{time.perf_counter() - start:.1f} s")
    return SliceRegions(k1, k2, angles, exact, certified, tuple(float(x) for x in m))


__all__ = ["SliceRegions", "slice_regions"]
