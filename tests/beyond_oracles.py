"""Exact constant-delay oracles that only the tests and benchmarks use (not lessonlib's API).

* :func:`stable_region`: the spectral abscissa of eq. (7) on a grid of two delays;
* :func:`worst_in_box`: the least stable constant delays on a grid of ``0 <= tau_k <= taubar_k``;
* :func:`single_delay_crossings`: every imaginary-axis root of one delayed term (Chen, Gu &
  Nett 1995), as :func:`lessonlib.beyond.margins.uniform_delay_margin` finds them per mode;
* :func:`roots_seconds`: the estimated cost of :func:`lessonlib.beyond.roots.characteristic_roots`.

Tests import it as ``import beyond_oracles`` (tests/ is on sys.path: tests/conftest.py);
benchmarks put ``ROOT / "tests"`` on sys.path first.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
from numpy.typing import ArrayLike

from lessonlib import _guard
from lessonlib._format import num
from lessonlib._validate import as_system, integer, per_edge, real_array, slice_edges
from lessonlib.beyond import margins
from lessonlib.beyond import roots as rt
from lessonlib.system import MultiAgentSystem
from lessonlib.verdict import Verdict


class StableRegion(SimpleNamespace):
    """What :func:`stable_region` returns (``abscissa[j, i]`` at ``(tau1[i], tau2[j])``)."""

    def __str__(self) -> str:
        return (f"exact stable region in (tau_{self.k1 + 1}, tau_{self.k2 + 1}) on a "
                f"{self.tau1.size} x {self.tau2.size} grid up to ({num(self.tau1.max())}, "
                f"{num(self.tau2.max())}): {100 * self.fraction:.1f}% of points stable")


def stable_region(system, k1: int, k2: int, tau1: ArrayLike, tau2: ArrayLike,
                  others: ArrayLike = 0.0) -> StableRegion:
    """Return the spectral abscissa of eq. (7) on the grid ``tau1 x tau2`` of edges ``k1, k2``.

    ``k1``, ``k2``: 0-based, Procedure 1 order (as ``lmi.region``). The result has ``abscissa``
    (``[j, i]`` at ``(tau1[i], tau2[j])``), ``tolerance``, ``stable``, ``marginal``, ``fraction``.
    """
    system = rt._dde(system)
    k1, k2 = slice_edges(k1, k2, system.r)
    grids = [np.atleast_1d(real_array(name, t)) for name, t in (("tau1", tau1), ("tau2", tau2))]
    for name, t in zip(("tau1", "tau2"), grids, strict=True):
        if t.ndim != 1 or t.size == 0 or np.any(t < 0):
            raise ValueError(f"{name} must be a non-empty 1-D array of delays >= 0")
    tau = per_edge("others", others, system.r)
    tau[k1], tau[k2] = grids[0].max(), grids[1].max()
    _, seconds, nbytes = rt._estimate(system, tau, 1)
    _guard.check(f"stable_region on {grids[0].size * grids[1].size} grid points",
                 seconds * grids[0].size * grids[1].size, nbytes)
    out = np.empty((2, grids[1].size, grids[0].size))
    for j, b in enumerate(grids[1]):
        for i, a in enumerate(grids[0]):
            tau[k1], tau[k2] = a, b
            roots = rt._roots(system, tau, 1)
            out[:, j, i] = roots.abscissa, roots.tolerance
    stable = out[0] < -out[1]
    return StableRegion(k1=k1, k2=k2, tau1=grids[0], tau2=grids[1], others=tau, abscissa=out[0],
                        tolerance=out[1], stable=stable, marginal=np.abs(out[0]) <= out[1],
                        fraction=float(stable.mean()))


def roots_seconds(system, delays: ArrayLike, k: int = 6) -> tuple[float, float]:
    """Return the seconds and bytes :func:`lessonlib.beyond.roots.characteristic_roots` expects."""
    system = rt._dde(system)
    return rt._estimate(system, per_edge("delays", delays, system.r),
                        integer("k", k, minimum=1))[1:]


@dataclass(frozen=True)
class BoxCheck:
    """The least stable constant delays on a grid of the box ``0 <= tau_k <= taubar_k``.

    A form certifying ``taubar`` claims every delay of the box, so one unstable grid point
    refutes it. ``verdict`` is the deciding point's (the first unstable one, else a
    marginal one, else the least stable).
    """

    taubar: tuple[float, ...]
    tau: tuple[float, ...]
    abscissa: float
    points: int
    verdict: Verdict


def worst_in_box(system: MultiAgentSystem, taubar: ArrayLike, points: int = 2) -> BoxCheck:
    """Return the least stable of ``points ** r`` constant delays on a grid of the box.

    ``points = 2``: the ``2^r`` corners, where some delays are 0 and others at their bound
    (where the paper's V_4 step is furthest from true, ``docs/errata.md`` E6).
    """
    system = as_system(system)
    tb = per_edge("taubar", taubar, system.r)
    points = integer("points", points, minimum=2)
    _guard.check(f"{points ** len(tb)} grid points of the box",
                 points ** len(tb) * roots_seconds(system, tb, 1)[0])
    worst, deciding, rank = (tb, -math.inf), None, -1
    for tau in itertools.product(*(np.linspace(0.0, t, points) for t in tb)):
        found = rt.characteristic_roots(system, np.array(tau), 1)
        order = {False: 2, None: 1, True: 0}[found.verdict.holds]
        if found.abscissa > worst[1]:
            worst = (np.array(tau), found.abscissa)
        if order > rank or (order == rank == 0 and found.abscissa >= worst[1]):
            deciding, rank = found.verdict, order
    return BoxCheck(tuple(map(float, tb)), tuple(map(float, worst[0])), float(worst[1]),
                    points, deciding)


def single_delay_crossings(A0: ArrayLike, A1: ArrayLike) -> list:
    r"""Return every imaginary-axis root of ``det(s I - A0 - A1 e^{-s tau}) = 0`` over ``tau >= 0``.

    Chen, Gu & Nett (1995); by ``tau0``, each with ``omega`` (real data: ``> 0``), ``tau0`` (a root
    at ``tau0 + 2 pi j / |omega|``), ``rate = Re ds/dtau`` and ``kind``: "crosses", "touches"...
    """
    A0, A1 = np.atleast_2d(np.asarray(A0)), np.atleast_2d(np.asarray(A1))
    if A0.ndim != 2 or A0.shape != A1.shape or A0.shape[0] != A0.shape[1]:
        raise ValueError(f"A0 and A1 must be square of one size; got {A0.shape} and {A1.shape}")
    for name, M in (("A0", A0), ("A1", A1)):
        if not (np.issubdtype(M.dtype, np.number) and np.all(np.isfinite(M))):
            raise ValueError(f"{name} must be a finite numeric matrix")
    return margins._single(A0, A1)[0]
