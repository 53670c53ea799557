r"""Exact stability for constant delays: the characteristic roots of the relative-state system.

For constant delays ``tau_k`` the relative-state system of Lemma 1, eq. (7),

    z'(t) = (I_{N-1} kron A) z(t) - sum_k (Lbar_k kron BK) z(t - tau_k),

is exponentially stable exactly when every root of its characteristic equation

    det Delta(s) = 0,   Delta(s) = s I - A0 - sum_k A_k exp(-s tau_k),
    A0 = I_{N-1} kron A,  A_k = -(Lbar_k kron BK),

has a negative real part; this is consensus of the agents (Lemma 1). Theorem 1 only gives
sufficient delay bounds; this module gives the truth it can be measured against
(``docs/theory.md``, "What Theorem 1 can be compared with").

Every function accepts a :class:`~lessonlib.MultiAgentSystem` (its ``relative_system`` is
used) or a plain :class:`~lessonlib.dde.LinearDDE` such as ``x' = -x(t - 1)``.

========================================  ==================================================
paper / textbook                          here
========================================  ==================================================
roots of ``det Delta(s)``                 :func:`rightmost_roots`, :func:`characteristic_roots`
spectral abscissa ``max Re s``            :func:`spectral_abscissa`
delay margin along ``taubar = a d``       :func:`delay_margin` (see :mod:`.crossings`)
exact stable set in a 2-D slice           :func:`stable_region`
one uniform delay, mode by mode           :func:`.crossings.uniform_delay_margin`
Theorem 1's bound beside the exact limit  :func:`lessonlib.exact.conservatism.compare`
========================================  ==================================================

How the roots are computed and checked (``docs/methods.md``, section 3):

1. Spectral collocation of the infinitesimal generator (Breda, Maset & Vermiglio 2005) on
   ``M + 1`` Chebyshev nodes gives estimates (:mod:`lessonlib.exact._collocation`).
2. Each estimate is polished by Newton's method on ``[Delta(s) v = 0, c^H v = 1]``.
   Estimates closer than ``1e-2 max(1, |s|)`` form a cluster; when Newton does not
   separate its members into distinct simple roots, it is a multiple root (repeated
   Laplacian eigenvalues make these: Newton is singular there and converges slowly on a
   defective one), reported at the cluster's centroid, which is far more accurate than
   its members, and repeated with its multiplicity.
3. Two counts by the argument principle, independent of the collocation, certify the
   answer: the number of roots to the right of a line ``Re s = sigma`` placed in the gap
   below the reported roots equals the number reported (none is missed, none is
   spurious), and each multiple root's disc holds exactly its multiplicity.
4. If a check fails, ``M`` grows by half and everything is redone; the number of nodes
   that passed is reported.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from .._arrays import per_edge, real_array
from .._format import cnum, html_table, num, text_table
from ..dde import LinearDDE
from ..system import MultiAgentSystem
from . import _collocation as col
from . import _rootfinding as rf
from . import crossings as cr
from .crossings import DelayMargin, as_dde

#: First number of Chebyshev intervals tried, and the largest before giving up.
NODES_START, NODES_MAX = 12, 400
#: Largest collocation matrix, ``(M + 1) d``, before giving up (its eigenvalues cost ~d^3).
MATRIX_MAX = 2400
#: When fewer than ``k`` roots can be certified, refinements of ``M`` tried before the
#: certified rightmost ones are returned with ``complete=False``.
PARTIAL_RETRIES = 3


# ------------------------------------------------------------------ input handling
def constant_delays(dde: LinearDDE, delays: ArrayLike) -> np.ndarray:
    """Return one constant delay ``tau_k >= 0`` per delayed term (a scalar means all equal)."""
    tau = per_edge("delays", delays, dde.r)
    neg = np.flatnonzero(tau < 0)
    if neg.size:
        raise ValueError(
            f"delays must be non-negative; tau_{neg[0] + 1} = {tau[neg[0]]:g} (1-based edge index)"
        )
    return tau


def _check_k(k: int) -> int:
    if isinstance(k, bool) or int(k) != k or k < 1:
        raise ValueError(f"k must be a positive integer (how many roots); got {k!r}")
    return int(k)


# ---------------------------------------------------------------------- the roots
@dataclass(frozen=True)
class CharacteristicRoots:
    """Rightmost characteristic roots for constant delays, with the checks they passed.

    Attributes
    ----------
    roots : numpy.ndarray
        Complex roots sorted by decreasing real part (then decreasing imaginary part), a
        root of multiplicity ``m`` repeated ``m`` times, both members of each conjugate
        pair present. At least ``k`` of them: a conjugate pair or a multiple root is never
        cut in two, and ties in the real part are all kept. Fewer when the equation has no
        delayed term (``d`` eigenvalues) or when ``complete`` is False.
    delays : numpy.ndarray
        The constant delays, one per delayed term.
    nodes : int
        Chebyshev intervals ``M`` of the collocation that passed every check (0 when the
        equation has no delayed term and the roots are matrix eigenvalues).
    residual : float
        Largest relative residual ``||Delta(s) v|| / (bound on ||Delta(s)|| * ||v||)`` of
        the Newton-polished simple roots.
    multiple : tuple of (complex, int, float)
        Each multiple root: its value, multiplicity and the radius of the disc in which the
        argument principle counted exactly that many roots (an error bound).
    sigma : float
        The line ``Re s = sigma`` of the count check (``-inf`` without delays).
    counted : int
        Roots with ``Re s > sigma`` according to the argument principle; equals the number
        of reported roots to the right of ``sigma``.
    complete : bool
        False when fewer than ``k`` roots could be polished and certified (typically very
        small delays, whose delay-induced roots lie far out at ``Re s ~ -log(1/tau)/tau``):
        the roots returned are still certified to be the rightmost ones, so the abscissa
        and the stability verdict are right.
    """

    roots: np.ndarray
    delays: np.ndarray
    nodes: int
    residual: float
    multiple: tuple[tuple[complex, int, float], ...] = field(default=())
    sigma: float = -math.inf
    counted: int = 0
    complete: bool = True

    @property
    def abscissa(self) -> float:
        """Spectral abscissa ``max Re s`` (negative: exponentially stable)."""
        return float(self.roots.real.max())

    @property
    def stable(self) -> bool:
        """Whether every root has a negative real part."""
        return self.abscissa < 0

    def _rows(self) -> list[list[str]]:
        mult = {}
        for value, m, _ in self.multiple:
            mult[complex(value)] = m
        rows, seen = [], 0
        while seen < self.roots.size:
            z = self.roots[seen]
            m = next((mm for v, mm in mult.items() if abs(v - z) <= 1e-12 * max(1, abs(z))), 1)
            rows.append([cnum(z, 8), num(z.real, 6), str(m)])
            seen += m
        return rows

    def __str__(self) -> str:
        head = (f"{self.roots.size} rightmost roots, delays {np.round(self.delays, 6).tolist()}, "
                f"spectral abscissa {num(self.abscissa, 6)} "
                f"({'stable' if self.stable else 'NOT stable'}); M = {self.nodes}, "
                f"{self.counted} roots right of Re s = {num(self.sigma, 4)} (argument principle)")
        if not self.complete:
            head += "; fewer roots than asked could be certified (the rest lie far left)"
        return head + "\n" + text_table(["root", "Re", "multiplicity"], self._rows())

    def __repr__(self) -> str:
        return str(self)

    def _repr_html_(self) -> str:
        cap = (f"Rightmost characteristic roots; spectral abscissa {num(self.abscissa, 6)} "
               f"({'stable' if self.stable else 'not stable'})")
        return html_table(["root", "Re", "multiplicity"], self._rows(), cap)


def characteristic_roots(
    system: MultiAgentSystem | LinearDDE, delays: ArrayLike, k: int = 6, *,
    nodes: int | None = None,
) -> CharacteristicRoots:
    r"""Return the ``k`` rightmost roots of ``det(s I - A0 - sum_k A_k e^{-s tau_k})``, checked.

    Parameters
    ----------
    system : MultiAgentSystem or LinearDDE
        A multi-agent system (its relative-state system, Lemma 1, eq. (7)) or a
        delay equation ``x' = A0 x + sum_k A_k x(t - tau_k)``.
    delays : float or array_like, shape (r,)
        Constant delays ``tau_k >= 0`` in Procedure 1 order; a scalar is one uniform delay.
    k : int
        How many roots (see :class:`CharacteristicRoots` for ties and multiplicities).
    nodes : int, optional
        Use exactly this many Chebyshev intervals ``M`` instead of choosing them; the
        checks still run and a failure raises.

    Returns
    -------
    CharacteristicRoots

    Raises
    ------
    ValueError
        For a wrong system type, a wrong number of delays, a negative delay or a bad ``k``.
    RuntimeError
        If not even the rightmost roots can be certified (argument-principle counts
        disagree) with :data:`NODES_MAX` intervals or a matrix of size :data:`MATRIX_MAX`.
    """
    dde = as_dde(system)
    tau = constant_delays(dde, delays)
    k = _check_k(k)
    p = col.Problem.build(dde.A0, dde.Ak, tau)
    if p.tau.size == 0:  # no delayed term: a matrix's eigenvalues
        ev = np.linalg.eigvals(p.A0).astype(complex)
        ev = ev[np.lexsort((-ev.imag, -ev.real))]
        take = rf.take(ev, np.ones(ev.size, dtype=int), k)
        return CharacteristicRoots(ev[:take], tau, 0, 0.0)
    M = NODES_START if nodes is None else int(nodes)
    if M < 2:
        raise ValueError(f"nodes must be an integer >= 2; got {nodes!r}")
    why, partial, retries = "", None, 0
    top = max(NODES_START, min(NODES_MAX, MATRIX_MAX // p.d))
    while True:
        out = rf.attempt(p, M, k)
        if not isinstance(out, str):
            found = CharacteristicRoots(out.roots, tau, M, out.residual, out.multiple,
                                        out.sigma, out.counted, out.complete)
            if out.complete:
                return found
            if partial is None or found.roots.size > partial.roots.size:
                partial = found
            retries += 1
            if retries >= PARTIAL_RETRIES:
                return partial
        else:
            why = out
        if nodes is not None or M >= top:
            break
        M = min(top, math.ceil(1.5 * M))
    if partial is not None:
        return partial
    raise RuntimeError(
        f"could not certify the rightmost roots for delays {tau.tolist()} with M = {M} "
        f"Chebyshev intervals: {why}"
    )


def rightmost_roots(
    system: MultiAgentSystem | LinearDDE, delays: ArrayLike, k: int = 6
) -> np.ndarray:
    """Return the ``k`` rightmost characteristic roots for constant delays (checked).

    The roots of ``det(s I - A0 - sum_k A_k e^{-s tau_k})`` sorted by decreasing real part,
    with multiplicity, both members of each conjugate pair listed; see
    :func:`characteristic_roots` for the method, the checks and the details returned.
    """
    return characteristic_roots(system, delays, k).roots


def spectral_abscissa(system: MultiAgentSystem | LinearDDE, delays: ArrayLike) -> float:
    """Return ``max Re s`` over the characteristic roots for constant delays.

    Negative exactly when the relative-state system is exponentially stable, i.e. the agents
    reach consensus (Lemma 1), for these constant delays.
    """
    return characteristic_roots(system, delays, 1).abscissa


# --------------------------------------------------------------- the delay margin
#: Points of the spectral check of a margin: the abscissa must be negative at these
#: fractions of the margin (a crossing the frequency sweep missed would show here).
MARGIN_CHECKS = (0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0 - 1e-6)


def delay_margin(
    system: MultiAgentSystem | LinearDDE, direction: ArrayLike | None = None, *,
    alpha_max: float | None = None,
) -> DelayMargin:
    r"""Return the exact delay margin along ``tau = alpha d`` for constant delays.

    The margin is ``alpha* = inf {alpha >= 0 : some root of det Delta(s) has Re s >= 0 at
    tau = alpha d}`` for the relative-state system, eq. (7): every constant
    delay vector ``alpha d`` with ``0 <= alpha < alpha*`` gives consensus, and
    ``alpha* d`` does not. Compare ``lmi.max_delay``, whose bound along the same ray can
    never exceed it (``docs/theory.md``, "What Theorem 1 can be compared with").

    Parameters
    ----------
    system : MultiAgentSystem or LinearDDE
        The multi-agent system (its relative-state system is used) or a delay equation.
    direction : array_like, shape (r,), optional
        The ray ``d``, ``d_k >= 0`` in Procedure 1 order, used as given (not normalised),
        as in ``lmi.max_delay``; default all ones, i.e. one uniform delay ``alpha``.
    alpha_max : float, optional
        End of the search. Default :func:`lessonlib.exact.crossings.default_alpha_max`:
        ``100 / (rho max_k d_k)``, ``rho = ||A0|| + sum_k ||A_k||`` the bound on the
        frequency of any root on the imaginary axis.

    Returns
    -------
    DelayMargin
        A float with ``.omega`` (the root ``i omega`` at the margin), ``.reason`` and
        ``.alpha_max``. It is ``0`` when the system is not stable without delay, and
        ``inf`` when no root reaches the imaginary axis for ``alpha <= alpha_max``
        (``.alpha_max`` says how far that was checked; ``inf`` there means for every
        ``alpha``, proved by sweeping one period of commensurate delays).

    Notes
    -----
    Two steps, so that each checks the other. (1) The frequency sweep of
    :func:`lessonlib.exact.crossings.ray_crossings` finds the first ``alpha`` at which
    ``i omega`` is a root (roots of a retarded equation move continuously with ``alpha``
    and ``s = 0`` does not depend on the delays, so stability is lost exactly there).
    (2) The spectral abscissa from collocation (:func:`spectral_abscissa`) must be
    negative at :data:`MARGIN_CHECKS` fractions of that ``alpha`` and close to zero at it;
    if one is not, the sweep missed a crossing (one where the number of roots in the
    right half-plane does not change), and the margin is instead the first zero of the
    abscissa, bracketed on a finer grid and found by ``brentq``; ``.reason`` says so.
    A root that touches the axis and returns between two checked points is not seen.
    """
    dde = as_dde(system)
    d = cr.ray_direction(dde, direction)
    H = dde.delay_free_matrix
    a0 = float(np.linalg.eigvals(H).real.max())
    scale = max(1.0, float(np.linalg.norm(H, 2)))
    if a0 >= -1e-12 * scale:
        return DelayMargin(0.0, math.nan, f"not stable without delay (spectral abscissa "
                           f"{num(a0)} >= 0)", 0.0)
    amax = cr.default_alpha_max(dde, d) if alpha_max is None else float(alpha_max)
    if not (math.isfinite(amax) and amax > 0):
        raise ValueError(f"alpha_max must be a positive finite number; got {alpha_max!r}")
    found, searched, exhaustive = cr.ray_crossings(dde, d, amax)
    top = found[0].alpha if found else (amax if math.isinf(searched) else searched)
    prev = 0.0
    for f in MARGIN_CHECKS if found else np.linspace(0.1, 1.0, 10):
        if spectral_abscissa(dde, f * top * d) >= 0:  # the sweep missed a crossing
            alpha = _first_sign_change(dde, d, prev, f * top)
            roots = characteristic_roots(dde, alpha * d, 1).roots
            return DelayMargin(alpha, float(abs(roots[0].imag)), "spectral abscissa reaches 0 "
                               "(found by collocation; the frequency sweep missed it)", amax)
        prev = f * top
    if not found:
        where = "any alpha (one full period of the commensurate delays swept)" if exhaustive \
            else f"alpha <= {num(top, 6)}"
        return DelayMargin(math.inf, math.nan, f"no root reaches the imaginary axis for {where}",
                           math.inf if exhaustive else top)
    c = found[0]
    roots = characteristic_roots(dde, c.alpha * d, 2)
    near = np.abs(roots.roots - 1j * c.omega).min()
    if near > 1e-6 * max(1.0, c.omega):
        raise RuntimeError(
            f"the frequency sweep puts a root at {c.omega:.6g}j for alpha = {c.alpha:.6g}, "
            f"but the rightmost roots there are {roots.roots.tolist()}"
        )
    return DelayMargin(c.alpha, c.omega, f"roots {num(c.omega, 6)}j cross the imaginary axis",
                       amax)


def _first_sign_change(dde: LinearDDE, d: np.ndarray, lo: float, hi: float) -> float:
    """First ``alpha`` in ``(lo, hi]`` with spectral abscissa 0 (abscissa < 0 at ``lo``)."""
    f = lambda a: spectral_abscissa(dde, a * d)  # noqa: E731
    grid = np.linspace(lo, hi, 17)
    for a, b in itertools.pairwise(grid):
        if f(b) >= 0:
            return float(brentq(f, a, b, xtol=1e-14 * max(1.0, b)))
    return float(hi)  # unreachable: f(hi) >= 0


# ------------------------------------------------------------- the 2-D stable region
@dataclass(frozen=True)
class StableRegion:
    """Exact stability of constant delays on a grid of a 2-D slice ``(tau_k1, tau_k2)``.

    Attributes
    ----------
    k1, k2 : int
        The two 0-based delay indices (Procedure 1 order) that vary, as in ``lmi.region``.
    tau1, tau2 : numpy.ndarray
        Grid values of ``tau_k1`` (x axis) and ``tau_k2`` (y axis).
    base : numpy.ndarray
        The delays of the other edges (entries ``k1`` and ``k2`` are ignored).
    abscissa : numpy.ndarray, shape (len(tau2), len(tau1))
        Spectral abscissa at each grid point, ``abscissa[j, i]`` at ``(tau1[i], tau2[j])``
        (the layout of ``matplotlib``'s ``contour(tau1, tau2, abscissa, levels=[0])``,
        whose zero level is the exact boundary).
    """

    k1: int
    k2: int
    tau1: np.ndarray
    tau2: np.ndarray
    base: np.ndarray
    abscissa: np.ndarray

    @property
    def stable(self) -> np.ndarray:
        """Boolean grid: ``abscissa < 0`` (consensus for these constant delays)."""
        return self.abscissa < 0

    @property
    def fraction(self) -> float:
        """Share of grid points that are stable."""
        return float(self.stable.mean())

    def __str__(self) -> str:
        k1, k2 = self.k1, self.k2
        return (f"exact stable region in (tau_{k1 + 1}, tau_{k2 + 1}) on a "
                f"{self.tau1.size} x {self.tau2.size} grid over [0, {num(self.tau1[-1])}] x "
                f"[0, {num(self.tau2[-1])}]: {100 * self.fraction:.1f}% of points stable")


def stable_region(
    system: MultiAgentSystem | LinearDDE, tau1: ArrayLike, tau2: ArrayLike,
    k1: int = 0, k2: int = 1, base: ArrayLike = 0.0,
) -> StableRegion:
    """Return the spectral abscissa on the grid ``tau1 x tau2`` of delays ``(k1, k2)``.

    Parameters
    ----------
    system : MultiAgentSystem or LinearDDE
        As in :func:`characteristic_roots`.
    tau1, tau2 : array_like, 1-D
        Non-negative grid values of ``tau_k1`` and ``tau_k2``.
    k1, k2 : int
        The two delays that vary, 0-based in Procedure 1 order (``k1 != k2``), as in
        ``lmi.region``, whose certified boundary ``(x, y)`` can be drawn on the same axes.
    base : float or array_like, shape (r,)
        The other delays, held fixed (a scalar: all equal).

    Returns
    -------
    StableRegion
        With the abscissa grid; ``.stable`` is the exact stable set on the grid, ready to
        overlay on the LMI's certified region.
    """
    dde = as_dde(system)
    t1 = np.atleast_1d(real_array("tau1", tau1))
    t2 = np.atleast_1d(real_array("tau2", tau2))
    for name, t in (("tau1", t1), ("tau2", t2)):
        if t.ndim != 1 or t.size == 0 or np.any(t < 0):
            raise ValueError(f"{name} must be a non-empty 1-D array of delays >= 0; got "
                             f"shape {t.shape}, min {t.min() if t.size else 'n/a'}")
    ok = all(isinstance(k, (int, np.integer)) and not isinstance(k, bool) for k in (k1, k2))
    if not ok or k1 == k2 or not (0 <= k1 < dde.r and 0 <= k2 < dde.r):
        raise ValueError(f"k1 and k2 must be two different 0-based delay indices < r = {dde.r}; "
                         f"got {k1!r}, {k2!r}")
    k1, k2 = int(k1), int(k2)
    tau = constant_delays(dde, base).copy()
    out = np.empty((t2.size, t1.size))
    for j, b in enumerate(t2):
        for i, a in enumerate(t1):
            tau[k1], tau[k2] = a, b
            out[j, i] = spectral_abscissa(dde, tau)
    return StableRegion(k1, k2, t1, t2, tau, out)
