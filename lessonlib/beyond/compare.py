r"""How conservative is each LMI form? Its certified bounds beside the exact constant-delay limit.

Theorem 1 (and every form beyond it) certifies constant delays ``0 <= tau_k <= taubar_k`` too,
so along a ray ``taubar = alpha d`` a sound form's largest certified scale (``lmi.max_delay``)
never exceeds the exact constant-delay limit (:func:`lessonlib.beyond.margins.delay_margin`):
a bound above it is a counterexample to the form that certified it (lesson 06).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from .. import _guard, lmi, theorem1
from .._format import html_table, num, text_table
from .._validate import as_system, finite_scalar, integer, per_edge, slice_edges
from ..system import MultiAgentSystem
from . import margins

#: A bound counts as exceeding the exact limit when ``bound > exact * (1 + EXCEED_RTOL)``.
_EXCEED_RTOL = 1e-6


def _forms(forms: Sequence[Any] | None) -> list[tuple[Any, str]]:
    """``(variant, structure)`` pairs (a variant a name or a form object); default Theorem 1's."""
    out = list(theorem1.FORMS) if forms is None else [tuple(f) for f in forms]
    for f in out:
        if len(f) != 2:
            raise ValueError(f"a form is (variant, structure); got {f!r}")
        lmi.as_form(f[0])
    return out


def form_name(form: tuple[Any, str]) -> str:
    """``"sound/kron"``, ``"legendre N=1/full"``: a form's label in tables and figures.

    Examples
    --------
    >>> form_name(("paper", "full"))
    'paper/full'
    """
    return f"{lmi.as_form(form[0]).name}/{form[1]}"


class _Ray(NamedTuple):
    """One ray of a :class:`_Comparison`: its direction, the exact limit, each form's bound."""

    direction: tuple[float, ...]
    exact: margins.DelayMargin
    bounds: dict[str, float]


@dataclass(frozen=True)
class _Comparison:
    """Each form's bound beside the exact limit, one :class:`_Ray` per row (text and HTML)."""

    rays: tuple[_Ray, ...]
    mu: tuple[float, ...]

    @property
    def counterexamples(self) -> list[tuple[tuple[float, ...], str]]:
        """Every ``(direction, form)`` whose bound exceeds the exact limit."""
        return [(d, name) for d, exact, bounds in self.rays for name, b in bounds.items()
                if b > float(exact) * (1 + _EXCEED_RTOL)]

    def _rows(self) -> list[list[str]]:
        rows = []
        for d, exact, bounds in self.rays:
            cells = [", ".join(num(x, 3) for x in d), f"{num(float(exact), 5)} ({exact.kind})"]
            for b in bounds.values():
                ratio = b / float(exact) if 0 < float(exact) < math.inf else math.nan
                cells.append(f"{num(b, 5)}" + ("" if math.isnan(ratio) else f" ({ratio:.0%})")
                             + (" EXCEEDS" if b > float(exact) * (1 + _EXCEED_RTOL) else ""))
            rows.append(cells)
        return rows

    def _table(self) -> tuple[list[str], list[list[str]], str]:
        header = ["direction d", "exact limit", *self.rays[0].bounds]
        bad = len(self.counterexamples)
        caption = (f"largest certified scale along each ray (mu = {list(self.mu)}) beside the "
                   "exact constant-delay limit: " + (f"{bad} EXCEED it" if bad else
                                                    "none exceeds it"))
        return header, self._rows(), caption

    def __repr__(self) -> str:
        header, rows, caption = self._table()
        return caption + "\n" + text_table(header, rows)

    def _repr_html_(self) -> str:
        header, rows, caption = self._table()
        return html_table(header, rows, caption)


def compare(system: MultiAgentSystem, directions: Iterable[ArrayLike] | None = None,
            mu: ArrayLike = 0.0, forms: Sequence[Any] | None = None, tol: float = 1e-3
            ) -> _Comparison:
    """Return each form's largest certified scale beside the exact limit, ray by ray.

    ``directions`` are rays ``d`` (default one uniform bound); ``forms`` are ``(variant,
    structure)`` pairs (default the four of Theorem 1); ``mu`` the LMI's rate bounds (0
    compares like with like).

    Examples
    --------
    >>> import lessonlib as ll
    >>> table = compare(ll.examples.repaired(), forms=[("sound", "kron")], tol=1e-2)
    >>> table.counterexamples, round(float(table.rays[0].exact), 3)
    ([], 0.369)
    """
    system, tol = as_system(system), finite_scalar("tol", tol, minimum=0.0)
    dirs = [np.ones(system.r)] if directions is None else [
        per_edge("direction", d, system.r) for d in directions]
    if not dirs:
        raise ValueError("directions is empty: give at least one ray d")
    pairs = _forms(forms)
    _guard.check(f"comparing {len(pairs)} forms on {len(dirs)} rays", sum(
        margins._margin_seconds(system, d)[0] for d in dirs) + len(dirs) * sum(
        lmi._search_checks(100.0, tol) * lmi._check_seconds(system, lmi.as_form(v), s)[0]
        for v, s in pairs))
    rays = [({form_name((v, s)): lmi.max_delay(system, mu, d, v, s, tol) for v, s in pairs}, d)
            for d in dirs]  # every bound first, then the exact limits
    return _Comparison(tuple(_Ray(tuple(map(float, d)), margins.delay_margin(system, d), b)
                             for b, d in rays), tuple(map(float, per_edge("mu", mu, system.r))))


@dataclass(frozen=True)
class _SliceRegions:
    """Certified regions of several forms inside the exact stable region, in one 2-D slice.

    ``certified``: form name -> :class:`lessonlib.lmi._Region` on the rays ``angles``;
    ``exact_radii``: the exact limit on those same rays (to compare); ``exact``: the exact
    region's boundary ``(x, y)`` from ``len(exact[0])`` rays (to draw), found as ``method``
    says; ``k1``, ``k2`` the slice's 0-based edges, the other bounds 0.
    """

    k1: int
    k2: int
    angles: np.ndarray
    exact_radii: np.ndarray
    exact: tuple[np.ndarray, np.ndarray]
    certified: dict[str, lmi._Region]
    method: str

    def area_ratio(self, name: str) -> float:
        """Return a form's certified area over the exact area (polygons; nan if unbounded)."""
        def area(r: np.ndarray) -> float:
            x, y = np.append(r * np.cos(self.angles), 0), np.append(r * np.sin(self.angles), 0)
            return 0.5 * abs(float(x @ np.roll(y, -1) - y @ np.roll(x, -1)))

        if not np.all(np.isfinite(self.exact_radii)):
            return math.nan
        return area(np.array(self.certified[name].radii, dtype=float)) / area(self.exact_radii)


def slice_regions(system: MultiAgentSystem, mu: ArrayLike, k1: int = 0, k2: int = 1,
                  n_rays: int = 9, forms: Sequence[Any] | None = None, tol: float = 5e-3,
                  exact_rays: int = 64) -> _SliceRegions:
    """Return each form's certified region and the exact stable region in the slice ``(k1, k2)``.

    The LMI forms are searched on ``n_rays`` rays, the exact boundary (the delay margin) on
    ``exact_rays`` (64 and 128 differ by under 1e-3 of the radius on the 3-agent examples).

    Examples
    --------
    >>> import lessonlib as ll
    >>> reg = slice_regions(ll.examples.repaired(), 0.0, 0, 2, n_rays=2,
    ...                     forms=[("sound", "kron")], tol=0.05, exact_rays=8)
    >>> bool(np.all(np.array(reg.certified["sound/kron"].radii) <= reg.exact_radii))
    True
    """
    system = as_system(system)
    k1, k2 = slice_edges(k1, k2, system.r)
    n_rays, exact_rays = integer("n_rays", n_rays, 2), integer("exact_rays", exact_rays, 2)
    pairs = _forms(forms)

    def ray(theta: float) -> np.ndarray:
        d = np.zeros(system.r)
        d[k1], d[k2] = np.cos(theta), np.sin(theta)
        return d

    sample = np.linspace(0.0, np.pi / 2, min(exact_rays, 5))  # the cost of a few rays
    _guard.check(f"the exact region on {exact_rays} rays", sum(
        margins._margin_seconds(system, ray(q))[0] for q in sample) * exact_rays / len(sample))
    fine = np.linspace(0.0, np.pi / 2, exact_rays)
    certified = {form_name((v, s)): lmi.region(system, mu, k1, k2, n_rays, v, s, tol)
                 for v, s in pairs}
    angles = np.linspace(0.0, np.pi / 2, n_rays)
    radii = np.array([float(margins.delay_margin(system, ray(q))) for q in fine])
    on_rays = np.array([float(margins.delay_margin(system, ray(q))) for q in angles])
    return _SliceRegions(k1, k2, angles, on_rays, (radii * np.cos(fine), radii * np.sin(fine)),
                        certified, f"the exact boundary: the delay margin on {exact_rays} rays")
