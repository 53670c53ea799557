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

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .. import lmi, theorem1
from .._arrays import as_system, integer
from .._cost import Cost, Progress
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
    decided : dict
        ``(variant, structure) -> booleans``: False on a ray where a stopped solver left a
        larger certified radius undecided (the radius is then a certified lower bound).
    """

    k1: int
    k2: int
    angles: np.ndarray
    exact: np.ndarray
    certified: dict[tuple, np.ndarray]
    mu: tuple[float, ...]
    decided: dict[tuple[str, str], np.ndarray] | None = None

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
    forms: Sequence[tuple] | None = None, tol: float = 5e-3, *,
    allow_large: bool = False, progress: Progress | None = None,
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
    allow_large, progress
        The rays are estimated first (a margin and a search per form on each): above the
        default limits of :mod:`lessonlib._cost` the call is refused with the estimate
        unless ``allow_large``; ``progress(fraction, text)`` after each ray.

    Examples
    --------
    >>> import lessonlib as ll
    >>> s = ll.examples.repaired().system
    >>> reg = slice_regions(s, 0.0, 0, 2, n_rays=2, forms=[("legendre", "kron", 0)], tol=0.05)
    >>> bool(np.all(reg.certified[("legendre", "kron", 0)] <= reg.exact))
    True
    """
    system = as_system(system)
    n_rays = integer("n_rays", n_rays, minimum=2)
    k1, k2 = lmi._slice_edges(k1, k2, system.r)
    forms = list(theorem1.FORMS) if forms is None else [tuple(f) for f in forms]
    for form in forms:
        if len(form) not in (2, 3):
            raise ValueError(f"a form is (variant, structure) or (variant, structure, order); "
                             f"got {form!r}")
        lmi.check_form(*form)
    m = lmi.validate_mu(system, mu)
    tol, _ = lmi._limits(tol, 1.0)
    angles = np.linspace(0.0, np.pi / 2, int(n_rays))
    dirs = []
    for th in angles:
        d = np.zeros(system.r)
        d[k1], d[k2] = np.cos(th), np.sin(th)
        dirs.append(d)
    checks = lmi._search_checks(100.0, tol)
    seconds = sum(spectrum.margin_cost(system, d).seconds for d in dirs)
    seconds += sum(lmi.search_cost(system, *f, tol=tol, rays=n_rays).seconds for f in forms)
    cost = Cost("slice_regions", seconds, f"{n_rays} rays, each an exact margin and "
                f"{len(forms)} searches of about {checks} LMI checks")
    cost.check(allow_large)
    tell = cost.reporter(progress)
    exact = np.empty(n_rays)
    bounds: dict[tuple, list[lmi.CertifiedBound]] = {f: [] for f in forms}
    for i, d in enumerate(dirs):
        exact[i] = float(spectrum.delay_margin(system, d, allow_large=True))
        for f in forms:  # a Legendre order after the orders below it (its search climbs)
            bounds[f].append(lmi.max_delay(system, m, d, f[0], f[1], tol=tol,
                                           order=f[2] if len(f) == 3 else None,
                                           allow_large=True))
        if tell is not None:
            tell((i + 1) / n_rays, f"ray {i + 1} of {n_rays}")
    certified = {f: np.array([float(b) for b in bs]) for f, bs in bounds.items()}
    decided = {f: np.array([b.decided for b in bs]) for f, bs in bounds.items()}
    return SliceRegions(k1, k2, angles, exact, certified, tuple(float(x) for x in m), decided)


__all__ = ["SliceRegions", "slice_regions"]
