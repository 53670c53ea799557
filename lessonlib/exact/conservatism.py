r"""How conservative is Theorem 1? Its certified bounds beside the exact constant-delay limit.

Theorem 1 certifies every delay with ``0 <= tau_k(t) <= taubar_k`` and ``tau_k'(t) <= mu_k``,
constant delays included. So along any ray ``taubar = alpha d`` its largest certified
scale ``lmi.max_delay`` can never exceed the exact stability limit for constant delays
``spectrum.delay_margin`` (``docs/theory.md``, "What Theorem 1 can be compared with"). The ratio
``bound / exact`` in ``[0, 1]`` measures the conservatism; a ratio above 1 is a
counterexample to the form of the theorem that produced it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .. import lmi
from .._arrays import as_system, integer
from .._cost import Cost, Progress
from .._format import html_table, num, text_table
from ..system import MultiAgentSystem
from ..theorem1 import STRUCTURES, VARIANTS, check_options
from ..verdict import Verdict
from . import spectrum
from .crossings import DelayMargin, ray_direction

#: A bound counts as exceeding the exact limit when ``bound > exact * (1 + EXCEED_RTOL)``.
EXCEED_RTOL = 1e-6


@dataclass(frozen=True)
class RayComparison:
    """One ray ``taubar = alpha d``: the exact margin and each form of Theorem 1's bound.

    Attributes
    ----------
    direction : tuple of float
        The ray ``d`` (as given; not normalised).
    exact : DelayMargin
        ``spectrum.delay_margin(system, d)``: the exact limit for constant delays.
    bounds : dict
        ``(variant, structure) -> lmi.max_delay(system, mu, d, variant, structure, tol)``:
        a certified scale (:class:`lessonlib.lmi.CertifiedBound`), within ``tol`` below the
        LMI's own boundary, or a lower bound of it when ``.decided`` is False.
    """

    direction: tuple[float, ...]
    exact: DelayMargin
    bounds: dict[tuple[str, str], float]

    def ratio(self, variant: str, structure: str) -> float:
        """``bound / exact`` (``nan`` when the exact margin is 0 or infinite)."""
        e = float(self.exact)
        if e == 0 or math.isinf(e):
            return math.nan
        return self.bounds[(variant, structure)] / e

    def exceeds(self, variant: str, structure: str) -> bool:
        """Whether the certified bound lies beyond the exact limit (a counterexample)."""
        return self.bounds[(variant, structure)] > float(self.exact) * (1 + EXCEED_RTOL)


@dataclass(frozen=True)
class Comparison:
    """Theorem 1's bounds beside the exact limits, one row per ray (text and HTML tables)."""

    rays: tuple[RayComparison, ...]
    forms: tuple[tuple[str, str], ...]
    mu: tuple[float, ...]
    tol: float

    @property
    def counterexamples(self) -> list[tuple[RayComparison, str, str]]:
        """Every ``(ray, variant, structure)`` whose bound exceeds the exact limit."""
        return [(ray, v, s) for ray in self.rays for v, s in self.forms if ray.exceeds(v, s)]

    def _header(self) -> list[str]:
        return ["direction d", "exact"] + [f"{v}/{s} (ratio)" for v, s in self.forms]

    def _rows(self) -> list[list[str]]:
        rows = []
        for ray in self.rays:
            cells = [", ".join(num(x, 3) for x in ray.direction), num(float(ray.exact), 5)]
            for v, s in self.forms:
                b, q = ray.bounds[(v, s)], ray.ratio(v, s)
                flag = " EXCEEDS" if ray.exceeds(v, s) else ""
                if not getattr(b, "decided", True):
                    flag += " (lower bound: solver stopped)"
                if getattr(b, "capped", False):
                    flag += " (alpha_max certified)"
                cells.append(f"{num(b, 5)} ({'-' if math.isnan(q) else num(q, 3)}){flag}")
            rows.append(cells)
        return rows

    def _caption(self) -> str:
        bad = len(self.counterexamples)
        return (f"Theorem 1 (mu = {list(self.mu)}, tol {num(self.tol)}) along "
                f"{len(self.rays)} rays against the exact constant-delay limit: "
                + (f"{bad} bound(s) EXCEED the exact limit" if bad else
                   "no bound exceeds the exact limit"))

    def __str__(self) -> str:
        return self._caption() + "\n" + text_table(self._header(), self._rows())

    def __repr__(self) -> str:
        return str(self)

    def _repr_html_(self) -> str:
        return html_table(self._header(), self._rows(), self._caption())


def compare(
    system: MultiAgentSystem, directions: Iterable[ArrayLike] | None = None, mu: ArrayLike = 0.0,
    variants: Sequence[str] = VARIANTS, structures: Sequence[str] = STRUCTURES,
    tol: float = 1e-3, *, allow_large: bool = False, progress: Progress | None = None,
) -> Comparison:
    """Return Theorem 1's bound (each variant and structure) beside the exact limit per ray.

    Parameters
    ----------
    system : MultiAgentSystem
    directions : iterable of array_like, shape (r,), optional
        Rays ``d`` (used as given); default the single ray of one uniform delay.
    mu : float or array_like
        Delay-rate bounds passed to ``lmi.max_delay``; ``0`` compares like with like
        (constant delays satisfy every ``mu >= 0``, so any ``mu`` gives a valid comparison).
    variants, structures : sequence of str
        Forms of Theorem 1 (``theorem1.VARIANTS``, ``theorem1.STRUCTURES``).
    tol : float
        Absolute tolerance of the LMI bisection.
    allow_large, progress
        Every margin and search is estimated first (:mod:`lessonlib._cost`); above the
        default limits the comparison is refused with the estimate unless ``allow_large``;
        ``progress(fraction, text)`` after each bound (a long allowed run prints its
        progress by default).

    Returns
    -------
    Comparison
    """
    system = as_system(system)
    dirs = [None] if directions is None else list(directions)
    if not dirs:
        raise ValueError("directions is empty: give at least one ray d")
    forms = tuple((v, s) for v in variants for s in structures)
    for v, s in forms:
        check_options(v, s)
    mu_arr = lmi.validate_mu(system, mu)
    tol, _ = lmi._limits(tol, 1.0)
    dds = [ray_direction(system.relative_system, d) for d in dirs]
    checks = lmi._search_checks(100.0, tol)
    seconds = sum(spectrum.margin_cost(system, dd).seconds for dd in dds)
    seconds += len(dds) * sum(lmi.lmi_cost(system, v, s, checks).seconds for v, s in forms)
    cost = Cost("compare", seconds, f"{len(dds)} rays, each an exact margin and {len(forms)} "
                f"searches of about {checks} LMI checks")
    cost.check(allow_large)
    tell = cost.reporter(progress)
    rays, done = [], 0
    for dd in dds:
        exact = spectrum.delay_margin(system, dd, allow_large=True)
        bounds = {}
        for v, s in forms:
            bounds[(v, s)] = lmi.max_delay(system, mu_arr, dd, v, s, tol=tol, allow_large=True)
            done += 1
            if tell is not None:
                tell(done / (len(dds) * len(forms)), f"{v}/{s} along ray {len(rays) + 1}")
        rays.append(RayComparison(tuple(float(x) for x in dd), exact, bounds))
    return Comparison(tuple(rays), forms, tuple(float(x) for x in mu_arr), float(tol))


@dataclass(frozen=True)
class BoxCheck:
    """The least stable constant delay vector on a grid of the box ``0 <= tau_k <= taubar_k``.

    Theorem 1 at ``taubar`` claims consensus for every delay in the box, so in particular
    for every constant ``tau`` there; an unstable ``tau`` refutes the claim. ``tau`` and
    ``abscissa`` are the grid point with the largest spectral abscissa; ``worst`` is the
    verdict that decides the box (the first unstable point, else a marginal one, else the
    least stable point).
    """

    taubar: tuple[float, ...]
    tau: tuple[float, ...]
    abscissa: float
    points: int
    worst: Verdict | None = None

    @property
    def verdict(self) -> Verdict:
        """The box as a :class:`~lessonlib.verdict.Verdict`: stable, unstable or marginal."""
        if self.worst is None:
            holds = True if self.abscissa < 0 else False
            return Verdict(spectrum.STABLE if holds else spectrum.UNSTABLE, holds)
        point = tuple(round(t, 6) for t in self.worst.evidence["delays"])
        where = f"at the grid point tau = {point}"
        sentence = {True: f"every grid point of the box is stable (least stable {where}: "
                          f"{self.worst.sentence})",
                    False: f"unstable {where}: {self.worst.sentence}",
                    None: f"marginal {where}: {self.worst.sentence}"}[self.worst.holds]
        return Verdict(self.worst.status, self.worst.holds, sentence,
                       {**self.worst.evidence, "points": self.points}, subject="the box")

    @property
    def stable(self) -> bool:
        """True only when every grid point of the box is certainly stable."""
        return self.verdict.holds is True


def worst_in_box(system: MultiAgentSystem, taubar: ArrayLike, points: int = 2, *,
                 allow_large: bool = False, progress: Progress | None = None) -> BoxCheck:
    """Return the largest spectral abscissa over a grid of constant delays in ``[0, taubar]``.

    ``points`` values per delay, ``linspace(0, taubar_k, points)`` (2: the ``2^r`` corners).
    Theorem 1 certifies the whole box, not only the ray through ``taubar``; the corners,
    where some delays are 0 and others at their bound, are where the paper's V4 step
    (it needs ``tau_j(t) >= taubar_j``, ``docs/errata.md`` E6) is furthest from true.
    The ``points ** r`` root computations are estimated first (``allow_large=True`` lifts
    the default limits; ``progress(fraction, text)`` as it goes).
    """
    system = as_system(system)
    tb = spectrum.constant_delays(system, taubar, "taubar")
    points = integer("points", points, minimum=2)
    total = points ** len(tb)
    each = spectrum.roots_cost(system, tb, name="taubar", allow_large=allow_large)
    count = f"{total:,}" if total < 10**12 else f"{float(total):.3g}"
    cost = Cost("worst_in_box", each.seconds * float(total), f"{count} grid points "
                f"({points} per delay, {len(tb)} delays), each {each.detail}", each.nbytes)
    cost.check(allow_large)
    axes = [np.linspace(0.0, t, points) for t in tb]
    tell = cost.reporter(progress)
    best_tau, best = tb, -math.inf
    deciding, rank = None, -1  # the first unstable point, else a marginal one, else the worst
    for i, tau in enumerate(itertools.product(*axes)):
        if tell is not None and i % max(1, total // 100) == 0:
            tell(i / total, f"point {i} of {total}")
        roots = spectrum.characteristic_roots(system, np.array(tau), 1, allow_large=True)
        v = roots.verdict
        order = {False: 2, None: 1, True: 0}[v.holds]
        if roots.abscissa > best:
            best_tau, best = np.array(tau), roots.abscissa
        if order > rank or (order == rank == 0 and roots.abscissa >= best):
            deciding, rank = v, order
    return BoxCheck(tuple(map(float, tb)), tuple(map(float, best_tau)), float(best), points,
                    deciding)
