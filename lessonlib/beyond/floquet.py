r"""Time-varying delays: Floquet multipliers of periodic delays, and a falsifier.

Constant delays are admissible profiles, so the exact constant-delay limit (:mod:`.margins`)
bounds the true time-varying limit from above only. For delays ``tau_k(t)`` of period ``T``,
eq. (7) has a monodromy operator ``U``: the history ``z`` on ``[-H, 0]`` to the history one
period later; consensus holds for these delays exactly when every multiplier (eigenvalue of
``U``) has modulus below 1 (Floquet theory for delay equations: Hale & Verduyn Lunel 1993,
ch. 8). :func:`floquet` discretises ``U`` by piecewise Chebyshev collocation (the
pseudospectral method of Breda, Maset & Vermiglio 2012): a mesh that repeats every period and
breaks at every knot of the delays, where the solution has kinks, so each piece is smooth; the
error estimate is the change of ``rho`` when the degree is raised (converged when it is small).
:func:`destabilize` searches admissible delays for one under which consensus fails, and
:func:`falsified_delay` scales a ray up to the first such delay: certified <= true limit <=
falsified <= constant-delay exact (lesson 07).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg
import scipy.optimize
import scipy.sparse.linalg
from numpy.typing import ArrayLike

from .. import _guard
from .._format import cnum, num
from .._validate import finite_scalar, per_edge
from ..dde import LinearDDE
from ..delays import Constant, PiecewiseLinear, Profile, _evaluate, _profiles
from . import margins as mg
from . import roots as rt

#: The collocation degrees tried per piece, and the relative change of ``rho`` that ends them.
_DEGREES, _RTOL = (6, 10, 16, 24, 36), 1e-9
#: The most knots per period the second generation of propagated kinks may bring the mesh to.
_MAX_KNOTS = 40


def _relative(system: rt._System) -> LinearDDE:
    """Eq. (7) of a network (Lemma 1), or the LinearDDE itself."""
    dde = rt._dde(system)
    return dde if isinstance(dde, LinearDDE) else dde.relative_system


@dataclass(frozen=True)
class Multipliers:
    """The Floquet multipliers of eq. (7) under ``period``-periodic delays, largest first.

    Attributes
    ----------
    values : ndarray
        The largest multipliers (eigenvalues of the monodromy operator) by modulus.
    period : float
        The period ``T`` of the delays.
    rho : float
        The spectral radius ``|values[0]|``: consensus for these delays iff ``rho < 1``.
    error : float
        The change of ``rho`` at the last raise of the collocation degree.
    converged : bool
        Whether that change is below ``1e-9 max(1, rho)``.
    """

    values: np.ndarray
    period: float
    error: float
    converged: bool
    degree: int

    rho = property(lambda self: float(abs(self.values[0])))
    growth_rate = property(lambda self: math.log(self.rho) / self.period if self.rho > 0
                           else -math.inf, doc="``log(rho) / T``: growth per unit time.")

    @property
    def stable(self) -> bool | None:
        """``rho < 1`` beyond the error (True), above it (False), or too close to 1 (None)."""
        if abs(self.rho - 1.0) <= max(self.error, 1e-12):
            return None
        return self.rho < 1.0

    def __repr__(self) -> str:
        word = {True: "stable", False: "unstable", None: "undecided"}[self.stable]
        return (f"Floquet multipliers over T = {num(self.period)}: rho = {self.rho:.10g} "
                f"(error {self.error:.1g}{'' if self.converged else ', NOT converged'}): {word}; "
                f"largest {', '.join(cnum(v) for v in self.values[:3])}")


def _chebyshev(m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Chebyshev-Lobatto nodes on [0, 1] (ascending), barycentric weights, differentiation."""
    x = (1 - np.cos(np.pi * np.arange(m + 1) / m)) / 2
    w = (-1.0) ** np.arange(m + 1)
    w[[0, -1]] /= 2
    diff = x[:, None] - x[None, :] + np.eye(m + 1)
    D = (w[None, :] / w[:, None]) / diff
    np.fill_diagonal(D, 0.0)
    np.fill_diagonal(D, -D.sum(axis=1))
    return x, w, D


def _interpolation(x: np.ndarray, w: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Rows of barycentric Lagrange weights at points ``u`` in [0, 1] (Berrut & Trefethen 2004)."""
    diff = u[:, None] - x[None, :]
    exact = np.abs(diff) < 1e-14
    diff[exact] = 1.0
    rows = w / diff
    rows /= rows.sum(axis=1, keepdims=True)
    hit = exact.any(axis=1)
    rows[hit] = exact[hit].astype(float)
    return rows


def _piece(dde: LinearDDE, profiles: tuple[Profile, ...], period: float) -> float:
    """Return the longest piece of the mesh (one rule for :func:`floquet` and the screen).

    No longer than the period, the solution's time scale (at least ``H``) or three of a
    smooth delay's own (a piecewise-linear one is cut at its knots).
    """
    scale = float(np.linalg.norm(dde.A0, 2) + np.linalg.norm(dde.Ak, 2, axis=(1, 2)).sum())
    H = max(p.taubar for p in profiles)
    smooth = [3 * p.timescale for p in profiles if not isinstance(p, PiecewiseLinear)]
    return min(period, max(H, 2.0 / scale) if scale > 0 else period, *smooth)


def _mesh(profiles: tuple[Profile, ...], period: float, piece: float, generations: int = 2
          ) -> np.ndarray:
    """Return piece boundaries on [0, T]: each knot of the delays, pieces at most ``piece``.

    A knot of a delay is a kink of the solution; where ``t - tau_k(t)`` reaches one, a kink
    of higher order follows (``generations`` of them): every one is a boundary (leaving out
    those of the first generation cost the falsifier's network delays three digits of rho),
    but the second generation only while the knots stay below :data:`_MAX_KNOTS`.
    """
    H, gap = max(p.taubar for p in profiles), 1e-9 * period  # a knot, to rounding
    new = np.zeros(0)
    for p in profiles:  # where some tau_k or its slope jumps, mod T (0 included if it is one)
        new = np.concatenate([new, np.mod(p.kinks(2 * period)[0], period)])
    kept = np.array([0.0, period])
    for generation in range(generations + 1 if new.size else 0):
        fresh = [b for b in np.unique(new) if np.abs(kept - b).min() >= gap]
        if generation > 1 and kept.size + len(fresh) > _MAX_KNOTS:
            break  # kinks of order 3 and up: smooth enough to lie inside a piece
        kept = np.unique(np.append(kept, fresh))
        if generation == generations:
            break
        b = (new[None, :] + period * np.arange(-math.ceil(H / period), 1)[:, None]).ravel()
        new = np.concatenate([np.mod(p.arrival(b), period) for p in profiles if p.taubar > 0])
    knots = np.unique(kept)
    out = [np.linspace(a, b, max(1, math.ceil((b - a) / piece)) + 1)[:-1]
           for a, b in itertools.pairwise(knots)]
    return np.append(np.concatenate(out), period)


def _monodromy(dde: LinearDDE, profiles: tuple[Profile, ...], period: float,
               bounds: np.ndarray, m: int) -> np.ndarray:
    """Return the collocation equations ``M_new x_new + M_old x_old = 0`` of one period.

    ``x_old``: the values at the nodes on ``[-J T, 0]``; ``x_new`` those on ``(0, T]``; the
    first ``kept`` entries of the next state are the last ``kept`` of ``x_old``.
    """
    d, K = dde.d, bounds.size - 1
    H = max(p.taubar for p in profiles)
    J = max(1, math.ceil(H / period - 1e-12))
    x, w, D = _chebyshev(m)
    starts = np.concatenate([bounds[:-1] + j * period for j in range(-J, 1)])  # every piece
    lengths = np.tile(np.diff(bounds), J + 1)
    times = np.append((starts[:, None] + lengths[:, None] * x[None, :-1]).ravel(), period)
    n_hist, n_all = J * K * m + 1, (J + 1) * K * m + 1
    rows = np.arange(n_hist, n_all)                      # the unknown nodes, on (0, T]
    piece = J * K + (rows - n_hist) // m                 # ... and the piece of each
    i = (rows - n_hist) % m + 1                          # ... its index in that piece
    cols = (piece * m)[:, None] + np.arange(m + 1)[None, :]
    Dm = np.zeros((rows.size, n_all))
    np.put_along_axis(Dm, cols, D[i] / lengths[piece][:, None], axis=1)
    # tau at a piece's right end is the left limit: the piece's own delay, extended
    tau = np.where((i == m)[:, None], _evaluate(profiles, times[rows], left=True),
                   _evaluate(profiles, times[rows]))
    M = np.kron(Dm, np.eye(d))
    M[:, n_hist * d:] -= np.kron(np.eye(rows.size), dde.A0)
    for k in range(dde.r):
        s = times[rows] - tau[:, k]
        q = np.clip(np.searchsorted(starts, s, side="right") - 1, 0, starts.size - 1)
        W = np.zeros((rows.size, n_all))
        np.put_along_axis(W, (q * m)[:, None] + np.arange(m + 1)[None, :],
                          _interpolation(x, w, np.clip((s - starts[q]) / lengths[q], 0, 1)), 1)
        M -= np.kron(W, dde.Ak[k])
    return M[:, n_hist * d:], M[:, :n_hist * d], (n_hist - K * m) * d


def _largest(M_new: np.ndarray, M_old: np.ndarray, kept: int, k: int = 12, tol: float = 0.0
             ) -> np.ndarray:
    """Return the ``k`` largest eigenvalues of ``U`` by modulus, largest first.

    ``U`` shifts the history nodes still in the window by a period and solves for the rest;
    dense when small, else by ARPACK on ``v -> U v`` from one LU of ``M_new``.
    """
    n = M_old.shape[1]
    if n <= 200:
        U = np.zeros((n, n))
        U[:kept, -kept:] = np.eye(kept)
        U[kept:] = -np.linalg.solve(M_new, M_old)             # the solution on (0, T]
        values = scipy.linalg.eigvals(U)
    else:
        lu = scipy.linalg.lu_factor(M_new)
        U = scipy.sparse.linalg.LinearOperator((n, n), dtype=float, matvec=lambda v: (
            np.concatenate([v[-kept:], -scipy.linalg.lu_solve(lu, M_old @ v)])))
        values = scipy.sparse.linalg.eigs(U, k=k, which="LM", tol=tol, return_eigenvectors=False)
    return values[np.argsort(-np.abs(values))][:k]


def floquet(system: rt._System, delays: Any, period: float) -> Multipliers:
    """Return the Floquet multipliers of eq. (7) for ``period``-periodic delays ``tau_k(t)``.

    Parameters
    ----------
    system : MultiAgentSystem, examples.Example or LinearDDE
        The network (its relative system, eq. (7), Lemma 1) or a delay equation.
    delays : sequence
        One delay per edge (numbers: constant delays; or profiles of :mod:`lessonlib.delays`),
        each of period ``period`` (a multiple of its own).
    period : float
        ``T > 0``.

    Examples
    --------
    ``x'(t) = -x(t - 1)``: the multipliers of a constant delay are ``e^{s T}`` of its roots,
    here ``s = W_0(-1)`` (Lambert W):

    >>> import numpy as np, scipy.special
    >>> from lessonlib.dde import LinearDDE
    >>> f = floquet(LinearDDE([[0.0]], [[[-1.0]]]), [1.0], period=2.0)
    >>> s = complex(scipy.special.lambertw(-1.0))
    >>> bool(abs(f.rho - abs(np.exp(2 * s))) < 1e-10), f.stable
    (True, True)
    """
    dde = _relative(system)
    profiles = _profiles(delays, dde.r)
    period = finite_scalar("period", period)
    if not period > 0:
        raise ValueError(f"period must be > 0; got {period:g}")
    t = np.linspace(0.0, period, 37)
    drift = np.abs(_evaluate(profiles, t + period) - _evaluate(profiles, t)).max(axis=0)
    for k, p in enumerate(profiles):
        if drift[k] > 1e-9 * max(1.0, p.taubar):
            raise ValueError(f"delays[{k}] ({p!r}) is not {num(period)}-periodic: tau(t + T) "
                             f"differs from tau(t) by {drift[k]:.3g}")
    H = max(p.taubar for p in profiles)
    bounds = _mesh(profiles, period, _piece(dde, profiles, period))

    J, K = max(1, math.ceil(H / period - 1e-12)), bounds.size - 1

    def cost(m: int) -> tuple[float, float]:  # seconds (LU, ARPACK or eigvals) and bytes
        new, old = K * m * dde.d, (J * K * m + 1) * dde.d
        return (30 * old ** 3 if old <= 200 else new ** 3 + 300 * new * old) / _guard.FLOPS, \
            24.0 * new * (new + old)

    (s0, _), (s1, b1) = cost(_DEGREES[0]), cost(_DEGREES[1])
    _guard.check(f"Floquet analysis ({(J * K * _DEGREES[1] + 1) * dde.d} collocation unknowns)",
                 seconds=s0 + s1, nbytes=b1)
    rho_before, values, m = math.nan, np.zeros(1), _DEGREES[0]
    for m in (m for m in _DEGREES if m <= _DEGREES[1] or (
            cost(m)[0] < _guard.LIMIT_SECONDS / 4 and cost(m)[1] < _guard.LIMIT_BYTES / 4)):
        values = _largest(*_monodromy(dde, profiles, period, bounds, m))
        rho, error = float(abs(values[0])), abs(float(abs(values[0])) - rho_before)
        if error <= _RTOL * max(1.0, rho):
            return Multipliers(values, period, error, True, m)
        rho_before = rho
    return Multipliers(values, period, error, False, m)


def _screen(dde: LinearDDE, profiles: tuple[Profile, ...], period: float, m: int = 8) -> float:
    """Return a quick ``rho`` (one degree, the delays' own knots): the falsifier's search."""
    bounds = _mesh(profiles, period, _piece(dde, profiles, period), generations=0)
    return float(abs(_largest(*_monodromy(dde, profiles, period, bounds, m), k=3, tol=1e-8)[0]))


def sawtooth(low: float, high: float, slope: float, period: float, phase: float = 0.0
             ) -> PiecewiseLinear:
    """Return the falsifier's periodic delay: up from ``low`` to ``high`` at ``slope``, held.

    ``phase`` in ``[0, 1)`` shifts it by ``phase * period``. ``slope < 1`` (the method of
    steps, and Theorem 1's ``mu_k < 1``); the rise must fit in the period.

    Examples
    --------
    >>> tau = sawtooth(0.0, 1.5, 0.999, period=2.5)
    >>> round(tau(0.75), 6), tau(2.0), tau(2.5), round(tau.rate_bound, 12)
    (0.74925, 1.5, 0.0, 0.999)
    """
    rise = (high - low) / slope if high > low else 0.0
    if not (0 <= low <= high and 0 < slope < 1 and rise < period):
        raise ValueError(f"a sawtooth needs 0 <= low <= high, 0 < slope < 1 and the rise "
                         f"(high - low) / slope = {rise:.3g} shorter than the period {period:.3g}")
    base = PiecewiseLinear([0.0, rise] if rise else [0.0], [low, high][:1 + bool(rise)],
                           [high, high][:1 + bool(rise)], period)
    if not phase:
        return base
    cuts = np.mod(np.array([rise, period]) - phase * period, period)
    knots = np.unique(np.append(cuts[cuts > 1e-12 * period], 0.0))
    ends = np.append(knots[1:], period)
    return PiecewiseLinear(knots, base(knots + phase * period), base.left(ends + phase * period),
                           period)


@dataclass(frozen=True)
class Falsification:
    """What :func:`destabilize` found: admissible delays under which consensus fails, or none.

    Attributes
    ----------
    found : bool
        Whether some admissible delay destabilises (with the evidence below).
    delays : tuple
        The destabilising profiles (usable by ``simulate``), or the most unstable tried.
    how : str
        ``"constant"`` (a corner of the box: the exact roots) or ``"periodic"`` (Floquet).
    rho, growth_rate : float
        The multiplier's modulus (``e^{s T}`` for a constant delay with ``T = 1``), and
        ``log(rho) / T``, the growth per unit time.
    evidence : Multipliers or CharacteristicRoots
        The certificate of growth: the converged multipliers or the exact roots.
    tried : int
        How many delays were judged.
    """

    found: bool
    delays: tuple
    how: str
    rho: float
    growth_rate: float
    evidence: Any
    tried: int

    def __repr__(self) -> str:
        head = "found: consensus fails" if self.found else "none found"
        return (f"{head} under {self.how} delays (rho = {self.rho:.6g}, growth rate "
                f"{self.growth_rate:.3g} per unit time; {self.tried} delays tried)")


def _corners(dde: LinearDDE, taubar: np.ndarray) -> tuple[float, np.ndarray, Any, int]:
    """Return the most unstable corner of the box ``0 <= tau_k <= taubar_k`` (exact roots)."""
    r = taubar.size
    picks = (np.array(np.meshgrid(*[[0, 1]] * r)).reshape(r, -1).T if r <= 6
             else np.vstack([np.ones(r), 1 - np.eye(r)]))
    best = (-math.inf, taubar, None)
    for pick in picks:
        tau = taubar * pick
        roots = rt.characteristic_roots(dde, tau)
        if roots.abscissa > best[0]:
            best = (roots.abscissa, tau, roots)
    return (*best, len(picks))


def destabilize(system: rt._System, taubar: ArrayLike, mu: ArrayLike | None = None, *,
                seed: int = 0) -> Falsification:
    """Search admissible delays (``0 <= tau_k(t) <= taubar_k``, ``tau_k' <= mu_k``) for growth.

    Two families: the corners of the box held constant (judged by the exact roots), and
    periodic sawtooth delays (:func:`sawtooth`: up at the largest slope the bounds allow,
    ``mu_k``, or just under 1 when ``mu`` is None; held at ``taubar_k``; dropped), over periods,
    floors and phases, refined by Nelder-Mead, judged by their converged Floquet multipliers.
    A search, not a proof: "none found" proves nothing; "found" comes with its certificate.

    Examples
    --------
    ``x'(t) = -x(t - tau(t))``: stable for every constant delay below pi / 2, yet for
    ``taubar = 1.55`` some delay destabilises (3/2 is the limit, Myshkis 1949, Yorke 1970):

    >>> from lessonlib.dde import LinearDDE
    >>> out = destabilize(LinearDDE([[0.0]], [[[-1.0]]]), [1.55])
    >>> out.found, out.how, out.rho > 1
    (True, 'periodic', True)
    """
    dde = _relative(system)
    taubar = per_edge("taubar", taubar, dde.r)
    slope = np.full(dde.r, 0.999) if mu is None else np.minimum(
        per_edge("mu", mu, dde.r, below=1.0), 0.999)
    rate, tau, roots, tried = _corners(dde, taubar)
    best = Falsification(rate > 0 and roots.stable is False, tuple(tau), "constant",
                         math.exp(rate), rate, roots, tried)
    if best.found or not taubar.any() or not slope.any():
        return best  # tau' <= 0 admits no periodic delay but the constant ones
    rng, H = np.random.default_rng(seed), float(taubar.max())

    def family(v: np.ndarray) -> tuple[tuple[Profile, ...], float] | None:
        period, low, phases = H * math.exp(v[0]), 1 / (1 + math.exp(-v[1])), np.mod(v[2:], 1)
        if not H / 2 <= period <= 50 * H or np.any(
                (1 - low) * taubar / np.where(slope > 0, slope, 1) >= period):
            return None  # the rise must fit; much faster delays average out, slower hold
        return tuple(sawtooth(low * t, t, s, period, ph) if s > 0 else Constant(t)
                     for t, s, ph in zip(taubar, slope, phases, strict=True)), period

    def cost(v: np.ndarray) -> float:
        got = family(v)
        return 1e3 if got is None else -math.log(max(_screen(dde, *got), 1e-300))

    starts = [np.concatenate([[math.log(p), lo], ph]) for p in np.geomspace(1.1, 12, 12)
              for lo in (-6.0, -1.0, 1.0) for ph in (np.zeros(dde.r), rng.random(dde.r))]
    v = min(starts, key=cost)
    simplex = v + np.vstack([np.zeros(v.size), 0.1 * np.eye(v.size)])  # steps of 0.1
    fit = scipy.optimize.minimize(cost, v, method="Nelder-Mead", options={
        "maxfev": 60, "xatol": 1e-4, "fatol": 1e-7, "initial_simplex": simplex})
    v = fit.x if fit.fun < cost(v) else v
    profiles, period = family(v)
    f = floquet(dde, profiles, period)
    tried += len(starts) + fit.nfev
    if f.rho > best.rho ** period or not best.found:
        best = Falsification(f.stable is False, profiles, "periodic", f.rho, f.growth_rate, f,
                             tried)
    return best


def falsified_delay(system: rt._System, mu: ArrayLike | None = None,
                    direction: ArrayLike | None = None, *, rtol: float = 0.01,
                    lower: float = 0.0) -> float:
    """Return the smallest ``alpha`` along ``taubar = alpha d`` found destabilising, to ``rtol``.

    The first scale at which :func:`destabilize` finds growth: an upper bound on the true
    time-varying limit.

    Bisects between ``lower`` (a scale known safe, e.g. a certified bound: the search starts
    there) and the exact constant-delay margin (a constant delay just past it destabilises;
    the answer when nothing below it is found); ``inf`` when that margin is (stable for every
    constant delay). Each step is one search: ``log2((margin - lower) / (rtol margin))``.

    Examples
    --------
    >>> from lessonlib.dde import LinearDDE
    >>> a = falsified_delay(LinearDDE([[0.0]], [[[-1.0]]]), rtol=0.02)
    >>> 1.5 < a < 1.56  # the truth is 3/2; constant delays alone give pi / 2
    True
    """
    dde = _relative(system)
    d = np.ones(dde.r) if direction is None else per_edge("direction", direction, dde.r)
    if not d.any():
        raise ValueError("direction must have a positive entry")
    rtol = finite_scalar("rtol", rtol)
    if not 1e-6 <= rtol < 1:
        raise ValueError(f"rtol must be in [1e-6, 1); got {rtol:g}")
    hi = float(mg.delay_margin(dde, d))  # a root on the axis: past it, a constant delay grows
    if not math.isfinite(hi):
        return math.inf
    lo = finite_scalar("lower", lower)
    if not 0 <= lo <= hi:
        raise ValueError(f"lower must be in [0, {hi:.6g}] (the constant-delay margin); "
                         f"got {lo:g}")
    while hi - lo > rtol * hi:
        mid = (lo + hi) / 2
        if destabilize(dde, mid * d, mu).found:
            hi = mid
        else:
            lo = mid
    return hi
