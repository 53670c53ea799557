r"""Frequency domain: where characteristic roots cross the imaginary axis as delays grow.

For constant delays a retarded system that is stable without delay loses stability only
when a root ``s = i omega`` reaches the imaginary axis (``s = 0`` is excluded: ``Delta(0)``
does not depend on the delays). Two exact routes to those crossings:

* :func:`ray_crossings`, for delays ``tau = alpha d`` along any ray: with the phase
  ``phi = omega alpha``, ``i omega`` is a root exactly when it is an eigenvalue of
  ``M(phi) = A0 + sum_k A_k exp(-i phi d_k)``. So a sweep over ``phi`` of the eigenvalues of
  this small ``d x d`` matrix finds every crossing ``(phi, omega)``, ``alpha = phi / omega``.
  Because ``|omega| <= rho = ||A0|| + sum_k ||A_k||`` (norms in ``Delta(i omega) v = 0``),
  every crossing with ``alpha <= a`` has ``phi <= a rho``: the sweep stops at
  ``alpha_best * rho``, and when the ``d_k`` are commensurate ``M(phi)`` is periodic, so a
  period without crossings proves stability for every ``alpha``.
* :func:`single_delay_crossings` (Chen, Gu & Nett, Systems & Control Letters 26, 1995), for
  one delay ``x' = A0 x + A1 x(t - tau)``: if ``i omega`` is an eigenvalue of
  ``A0 + z A1`` with ``|z| = 1`` (``z = exp(-i omega tau)``), then ``-i omega`` is one of
  ``conj(A0) + conj(A1) / z``, so ``z`` is a unit-modulus eigenvalue of the quadratic
  eigenvalue problem ``(z^2 (A1 kron I) + z (A0 kron I + I kron conj A0) + I kron conj A1) w = 0``
  (size ``d^2``). No sweep at all. :func:`uniform_delay_margin` applies it per Laplacian
  mode: for one uniform delay the relative-state system decouples into
  ``x' = A x - lambda_i BK x(t - tau)``, ``lambda_i`` the eigenvalues of ``Lbar``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike

from .._arrays import as_system, norm2
from .._cost import Cost, eig_seconds
from .._format import cnum, num
from ..dde import LinearDDE
from ..system import MultiAgentSystem

TWO_PI = 2.0 * math.pi


class DelayMargin(float):
    """A delay margin (a float: ``math.inf`` when stability is never lost) and how it was found.

    Attributes
    ----------
    omega : float
        Frequency ``omega`` of the root ``i omega`` on the imaginary axis at the margin
        (``nan`` when there is none).
    reason : str
        One sentence: where stability is lost, or why the margin is 0 or infinite.
    alpha_max : float
        End of the search range (``inf`` when the result holds for every scale).
    """

    omega: float
    reason: str
    alpha_max: float

    def __new__(cls, value: float, omega: float = math.nan, reason: str = "",
                alpha_max: float = math.inf) -> DelayMargin:
        """Wrap ``value`` with where and why it was found."""
        obj = super().__new__(cls, value)
        obj.omega, obj.reason, obj.alpha_max = float(omega), reason, float(alpha_max)
        return obj

    def __repr__(self) -> str:
        return f"DelayMargin({float(self)!r}: {self.reason})"

    def __str__(self) -> str:
        return f"{num(float(self), 6)} ({self.reason})"


# ------------------------------------------------------------------- helpers
def as_dde(system: MultiAgentSystem | LinearDDE, *, allow_large: bool = False) -> LinearDDE:
    """Return the delay equation of ``system``: its relative-state system (Lemma 1) or itself.

    ``system`` is a :class:`MultiAgentSystem` (or an :class:`lessonlib.examples.Example`,
    whose ``.system`` is used) or a :class:`~lessonlib.dde.LinearDDE`. The relative-state
    system holds one dense ``(N-1)n x (N-1)n`` matrix per edge: its memory is estimated
    before it is built (``allow_large=True`` lifts the default limit).
    """
    if not isinstance(system, LinearDDE):
        try:
            system = as_system(system)
        except ValueError:
            raise ValueError(f"system must be a lessonlib.MultiAgentSystem (or an "
                             f"examples.Example, whose .system is used) or a "
                             f"lessonlib.dde.LinearDDE; got {type(system).__name__}") from None
    if isinstance(system, MultiAgentSystem):
        if system.N < 2:
            raise ValueError("a single agent has no relative state (N = 1): nothing to analyse")
        d = (system.N - 1) * system.n
        if "relative_system" not in system.__dict__:
            Cost("the relative-state system", 8.0 * system.r * d * d / 1e9 * 4,
                 f"{system.r} dense {d} x {d} matrices, one per edge (Lemma 1)",
                 8.0 * (system.r + 3) * d * d).check(allow_large)
        return system.relative_system
    if isinstance(system, LinearDDE):
        if system.d == 0:
            raise ValueError("the delay equation has an empty state (d = 0)")
    return system


def _zero_delay(H: np.ndarray) -> tuple[bool, float]:
    ev = np.linalg.eigvals(H)
    a = float(ev.real.max())
    scale = max(1.0, float(np.linalg.norm(H, 2)))
    return a < -1e-12 * scale, a


def ray_direction(dde: LinearDDE, direction: ArrayLike | None) -> np.ndarray:
    """Return the ray ``d`` (default all ones), checked: finite, ``d_k >= 0``, some ``d_k > 0``."""
    from .._arrays import per_edge

    d = np.ones(dde.r) if direction is None else per_edge("direction", direction, dde.r)
    if np.any(d < 0):
        k = int(np.flatnonzero(d < 0)[0])
        raise ValueError(f"direction must be non-negative; d_{k + 1} = {d[k]:g}")
    if not np.any(d > 0):
        raise ValueError(f"direction must have a positive entry; got {d.tolist()}")
    return d


def _positive_alpha_max(alpha_max: object) -> float:
    """Return ``alpha_max`` as a positive finite float, or raise ``ValueError`` naming it."""
    try:
        a = float(alpha_max)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"alpha_max must be a positive finite number; got {alpha_max!r}") \
            from None
    if not (math.isfinite(a) and a > 0):
        raise ValueError(f"alpha_max must be a positive finite number; got {alpha_max!r}")
    return a


def _period(d: np.ndarray, max_den: int = 64) -> float:
    """Return the common period in ``phi`` of ``exp(-i phi d_k)`` (``inf``: incommensurate)."""
    base = float(d.min())
    if float(d.max()) > 1e12 * base:  # the ratios are not resolved as fractions (and x / base
        return math.inf               # could overflow): a period as long as incommensurate
    fr = [Fraction(float(x / base)).limit_denominator(max_den) for x in d]
    if any(abs(float(f) - x / base) > 1e-12 * (x / base) for f, x in zip(fr, d, strict=True)):
        return math.inf
    Q = math.lcm(*(f.denominator for f in fr))
    G = math.gcd(*(f.numerator * (Q // f.denominator) for f in fr))
    return TWO_PI / (base * G / Q)


# ---------------------------------------------------------------- ray sweep
@dataclass(frozen=True)
class RayCrossing:
    """A root ``i omega`` on the imaginary axis at delays ``alpha d`` (``omega > 0``)."""

    alpha: float
    omega: float
    phi: float


@dataclass(frozen=True, eq=False)
class _Ray:
    A0: np.ndarray
    Ak: np.ndarray
    d: np.ndarray

    def M(self, phi: np.ndarray) -> np.ndarray:
        E = np.exp(-1j * np.multiply.outer(phi, self.d))
        return self.A0 + np.einsum("pk,kab->pab", E, self.Ak)

    def dM(self, phi: np.ndarray) -> np.ndarray:
        E = -1j * self.d * np.exp(-1j * np.multiply.outer(phi, self.d))
        return np.einsum("pk,kab->pab", E, self.Ak)

    def counts(self, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Eigenvalues with ``Re > 0`` and the smallest ``|Re|`` at each ``phi``."""
        ev = np.linalg.eigvals(self.M(np.atleast_1d(phi)))
        return (ev.real > 0).sum(axis=1), np.abs(ev.real).min(axis=1)


def _polish(ray: _Ray, omega: float, phi: float) -> tuple[float, float]:
    """Newton on ``det(i omega I - M(phi)) = 0`` in the two real unknowns ``(omega, phi)``."""
    n = ray.A0.shape[0]
    for _ in range(8):
        X = 1j * omega * np.eye(n) - ray.M(np.array([phi]))[0]
        try:
            Y = np.linalg.solve(X, np.stack([1j * np.eye(n), -ray.dM(np.array([phi]))[0]]))
        except np.linalg.LinAlgError:
            break
        a_w, a_p = np.trace(Y, axis1=1, axis2=2)  # d log det / d omega, d phi
        J = np.array([[a_w.real, a_p.real], [a_w.imag, a_p.imag]])
        try:
            dw, dp = np.linalg.solve(J, [-1.0, 0.0])
        except np.linalg.LinAlgError:
            break
        if not (np.isfinite(dw) and np.isfinite(dp)) or abs(dw) > 0.1 * max(1, abs(omega)):
            break
        omega, phi = omega + dw, phi + dp
        if abs(dw) <= 1e-15 * max(1.0, abs(omega)) and abs(dp) <= 1e-15 * max(1.0, phi):
            break
    return omega, phi


def _locate(ray: _Ray, a: float, b: float, ca: int, tol: float) -> list[tuple[float, float]]:
    """Points of ``[a, b]`` where the count of unstable eigenvalues of ``M(phi)`` jumps.

    At each jump narrowed to ``tol``, every eigenvalue that may be on the imaginary axis is
    reported as ``(omega, phi)``: at least as many as the count jumped by (several modes
    can cross at one ``phi``, e.g. ``M(phi) = -Lbar e^{-i phi}`` for single integrators
    under one uniform delay), plus any other with ``|Re| <= 1e-9 max(1, |eigenvalue|)``.
    """
    out: list[tuple[float, float]] = []
    cb = int(ray.counts(np.array([b]))[0][0])
    stack = [(a, b, ca, cb)]
    while stack:
        lo, hi, c_lo, c_hi = stack.pop()
        if hi - lo <= tol:
            mid = 0.5 * (lo + hi)
            ev = np.linalg.eigvals(ray.M(np.array([mid]))[0])
            order = np.argsort(np.abs(ev.real))
            on_axis = np.abs(ev.real) <= 1e-9 * np.maximum(1.0, np.abs(ev))
            take = max(abs(c_hi - c_lo), int(on_axis.sum()))
            out.extend((float(ev[j].imag), mid) for j in order[:take])
            continue
        grid = np.linspace(lo, hi, 9)
        c, _ = ray.counts(grid[1:-1])
        c = np.concatenate([[c_lo], c, [c_hi]])
        for i in np.flatnonzero(np.diff(c)):
            stack.append((grid[i], grid[i + 1], int(c[i]), int(c[i + 1])))
    return out


#: Eigenvalue problems of ``M(phi)`` solved together in one sweep step.
SWEEP_BATCH = 256


def sweep_cost(system: MultiAgentSystem | LinearDDE, direction: ArrayLike | None = None,
               alpha_max: float | None = None) -> Cost:
    """Return the estimated cost of :func:`ray_crossings` (an upper bound: it may stop early).

    Raises ``ValueError`` naming ``alpha_max`` when the sweep would never end: an infinite
    ``alpha_max`` along a ray whose delays are not commensurate (no period to sweep).

    Examples
    --------
    >>> import math, lessonlib as ll
    >>> dde = ll.dde.LinearDDE([[-2.0]], [[[0.5]], [[0.5]]])
    >>> sweep_cost(dde, [1.0, 2.0], math.inf).large  # commensurate: one period
    False
    """
    dde = as_dde(system)
    d = ray_direction(dde, direction)
    if alpha_max is None:
        amax = default_alpha_max(dde, d)
    else:
        try:
            amax = float(alpha_max)
        except (TypeError, ValueError):
            raise ValueError(f"alpha_max must be a positive number; got {alpha_max!r}") \
                from None
        if not amax > 0:
            raise ValueError(f"alpha_max must be positive; got {alpha_max!r}")
    live = (d > 0) & np.array([bool(np.any(a)) for a in dde.Ak])
    if not live.any():
        return Cost("ray_crossings", 0.0, "no delayed term along this ray")
    rho = float(np.linalg.norm(dde.A0, 2) + sum(norm2(a) for a in dde.Ak))
    period = _period(d[live])
    phi_end = min(amax * rho, period)
    if not math.isfinite(phi_end):
        raise ValueError("alpha_max = inf needs a ray whose delays are commensurate (then one "
                         "period of the phases settles every alpha); along this ray "
                         f"{d[live].tolist()} there is no period, so the sweep would never end: "
                         "give a finite alpha_max")
    h = (math.pi / 32) / float(d[live].max())
    points = math.ceil(phi_end / h)
    # measured: a sweep on a 182-state ring took 1.65x the eigenvalue count alone (the jumps
    # are then narrowed and polished): counted twice
    seconds = 2 * points * eig_seconds(dde.d) + points / SWEEP_BATCH * 1e-3
    return Cost("ray_crossings", seconds, f"a sweep of {points} phases, each the eigenvalues "
                f"of a {dde.d} x {dde.d} matrix", 8.0 * SWEEP_BATCH * dde.d ** 2 * 2)


def ray_crossings(
    system: MultiAgentSystem | LinearDDE, direction: ArrayLike | None = None,
    alpha_max: float | None = None, *, first_only: bool = True, allow_large: bool = False,
) -> tuple[list[RayCrossing], float, bool]:
    r"""Return the imaginary-axis crossings along ``tau = alpha d``, ``0 < alpha <= alpha_max``.

    Parameters
    ----------
    system : MultiAgentSystem or LinearDDE
        The relative-state system (Lemma 1) of a multi-agent system, or a delay equation.
    direction : array_like, shape (r,), optional
        The ray ``d`` (default all ones: one uniform delay), used as given.
    alpha_max : float, optional
        End of the search (default :func:`default_alpha_max`).
    first_only : bool
        Stop once no crossing with a smaller ``alpha`` than the best found can remain.
    allow_large : bool
        The sweep is estimated first (:func:`sweep_cost`); above the default limits of
        :mod:`lessonlib._cost` it is refused with the estimate unless this is True. An
        infinite ``alpha_max`` is accepted only when the delays are commensurate.

    Returns
    -------
    crossings : list of RayCrossing
        Sorted by ``alpha``; only the first when ``first_only``.
    searched : float
        The ``alpha`` up to which the list is complete.
    exhaustive : bool
        True when ``M(phi)`` is periodic and a whole period was swept, so the list is
        complete for every ``alpha`` (and empty means stable for every scale).

    Notes
    -----
    The ``phi`` grid has steps of ``pi / 32`` in the fastest phase ``phi max_k d_k``; an
    interval where the number of eigenvalues of ``M(phi)`` with ``Re > 0`` changes is
    subdivided until ``1e-14`` wide, then ``(omega, phi)`` is polished by Newton's method.
    A root that touches the axis and returns between two grid points is not seen.
    """
    dde = as_dde(system)
    d = ray_direction(dde, direction)
    sweep_cost(dde, d, alpha_max).check(allow_large)
    amax = default_alpha_max(dde, d) if alpha_max is None else float(alpha_max)
    A0 = dde.A0 + dde.Ak[d == 0].sum(axis=0)
    live = (d > 0) & np.array([bool(np.any(a)) for a in dde.Ak])
    if not live.any():
        return [], math.inf, True
    A0 = A0 + dde.Ak[(d > 0) & ~live].sum(axis=0)
    ray = _Ray(A0, dde.Ak[live], d[live])
    rho = float(np.linalg.norm(A0, 2) + sum(norm2(a) for a in ray.Ak))
    period = _period(ray.d)
    phi_end = min(amax * rho, period)
    h = (math.pi / 32) / float(ray.d.max())
    found: list[RayCrossing] = []
    best = math.inf
    c_prev = int(ray.counts(np.array([0.0]))[0][0])
    start = 0.0
    while start < phi_end and start <= best * rho:  # phi_end is finite (sweep_cost)
        grid = np.minimum(start + h * np.arange(1, SWEEP_BATCH + 1), phi_end)
        c, _ = ray.counts(grid)
        left = np.concatenate([[start], grid[:-1]])
        cl = np.concatenate([[c_prev], c[:-1]])
        for i in np.flatnonzero(c != cl):
            if left[i] > best * rho:
                break
            for omega, phi in _locate(ray, left[i], grid[i], int(cl[i]), 1e-14 * max(1, grid[i])):
                if omega <= 1e-12 * rho:
                    continue  # omega < 0: alpha < 0; omega = 0 is not a root
                omega, phi = _polish(ray, omega, phi)
                found.append(RayCrossing(phi / omega, omega, phi))
                best = min(best, phi / omega)
        c_prev, start = int(c[-1]), float(grid[-1])
        if first_only and found and start > best * rho:
            break
    found.sort(key=lambda x: x.alpha)
    found = [x for x in found if x.alpha <= amax]
    exhaustive = phi_end >= period
    searched = math.inf if exhaustive else (start / rho if not found else amax)
    if first_only:
        found = found[:1]
    return found, min(searched, amax) if not exhaustive else math.inf, exhaustive


def default_alpha_max(dde: LinearDDE, d: np.ndarray) -> float:
    r"""Default end of a search along ``tau = alpha d``: largest delay ``100 / rho``.

    ``rho = ||A0|| + sum_k ||A_k||`` bounds the frequency of any root on the imaginary axis,
    so the largest delay then spans at least ``100 / (2 pi)``, about 16, periods of the
    fastest possible oscillation at the stability boundary.
    """
    rho = float(np.linalg.norm(dde.A0, 2) + sum(norm2(a) for a in dde.Ak))
    return 100.0 / (max(rho, 1e-300) * float(d.max()))


# ----------------------------------------------------- one delay: Chen, Gu & Nett
@dataclass(frozen=True)
class Crossing:
    """A root ``i omega`` of ``x' = A0 x + A1 x(t - tau)`` at ``tau = tau0 + 2 pi j / |omega|``."""

    omega: float
    tau0: float

    @property
    def period(self) -> float:
        """``2 pi / |omega|``: the root returns to ``i omega`` at this spacing in ``tau``."""
        return TWO_PI / abs(self.omega)


def single_delay_crossings(A0: ArrayLike, A1: ArrayLike) -> list[Crossing]:
    r"""Return every imaginary-axis root of ``det(s I - A0 - A1 e^{-s tau}) = 0`` over ``tau >= 0``.

    Chen, Gu & Nett (1995): the unit-modulus eigenvalues ``z`` of the quadratic eigenvalue
    problem ``z^2 (A1 kron I) + z (A0 kron I + I kron conj A0) + I kron conj A1``, linearised
    as a ``2 d^2`` generalised eigenvalue problem, then the imaginary eigenvalues
    ``i omega`` of ``A0 + z A1``, polished by Newton's method on
    ``det(i omega I - A0 - A1 e^{-i theta}) = 0``; ``omega tau = theta (mod 2 pi)``.
    ``A0`` and ``A1`` may be complex (one Laplacian mode with a complex eigenvalue).

    Returns
    -------
    list of Crossing
        One per distinct ``(omega, tau0)``, ``tau0 in [0, 2 pi / |omega|)``; for real data
        only ``omega > 0`` (the ``-omega`` twin gives the same delays). Empty when no root
        can reach the imaginary axis, i.e. stability does not depend on the delay.
    """
    A0 = np.atleast_2d(np.asarray(A0, dtype=complex))
    A1 = np.atleast_2d(np.asarray(A1, dtype=complex))
    n = A0.shape[0]
    if A0.shape != (n, n) or A1.shape != (n, n):
        raise ValueError(f"A0 and A1 must be square of one size; got {A0.shape} and {A1.shape}")
    if not (np.all(np.isfinite(A0)) and np.all(np.isfinite(A1))):
        raise ValueError("A0 and A1 must be finite")
    if not np.any(A1):
        return []
    real = not (np.any(A0.imag) or np.any(A1.imag))
    eye = np.eye(n)
    Q2 = np.kron(A1, eye)
    Q1 = np.kron(A0, eye) + np.kron(eye, A0.conj())
    Q0 = np.kron(eye, A1.conj())
    nn = n * n
    Z, Iq = np.zeros((nn, nn)), np.eye(nn)
    AA = np.block([[Z, Iq], [-Q0, -Q1]])
    BB = np.block([[Iq, Z], [Z, Q2]])
    alpha, beta = scipy.linalg.eig(AA, BB, right=False, homogeneous_eigvals=True)
    scale = max(1.0, float(np.linalg.norm(A0, 2) + np.linalg.norm(A1, 2)))
    keep = (np.abs(beta) > 1e-12 * np.abs(alpha)) & (np.abs(alpha) + np.abs(beta) > 1e-14)
    z = alpha[keep] / beta[keep]
    z = z[np.abs(np.abs(z) - 1.0) < 1e-4]
    out: list[Crossing] = []
    for zz in z / np.abs(z):
        for lam in np.linalg.eigvals(A0 + zz * A1):
            if abs(lam.real) > 1e-4 * scale:
                continue
            omega, theta = _polish_single(A0, A1, float(lam.imag), float(-np.angle(zz)))
            res = abs(np.linalg.det(1j * omega * eye - A0 - A1 * np.exp(-1j * theta)))
            if not (np.isfinite(omega) and res <= 1e-8 * scale ** n):
                continue
            if abs(omega) <= 1e-10 * scale or (real and omega < 0):
                continue
            tau0 = (theta / omega) % (TWO_PI / abs(omega))
            if any(abs(c.omega - omega) <= 1e-9 * scale and
                   abs(c.tau0 - tau0) <= 1e-9 * c.period for c in out):
                continue
            out.append(Crossing(float(omega), float(tau0)))
    return sorted(out, key=lambda c: c.tau0)


def _polish_single(A0: np.ndarray, A1: np.ndarray, omega: float, theta: float
                   ) -> tuple[float, float]:
    ray = _Ray(A0, A1[None], np.ones(1))
    return _polish(ray, omega, theta)


# ------------------------------------------------------- uniform delay, per mode
@dataclass(frozen=True)
class ModeMargin:
    """One Laplacian mode ``x' = A x - lambda BK x(t - tau)`` and its first crossing."""

    lam: complex
    tau: float
    omega: float


def uniform_delay_margin(system: MultiAgentSystem | LinearDDE, *, allow_large: bool = False
                         ) -> tuple[DelayMargin, list[ModeMargin]]:
    r"""Return the exact margin for one uniform constant delay, mode by mode, and the modes.

    For a :class:`MultiAgentSystem`, ``tau_k = tau`` for every edge turns the relative-state
    system into ``x' = A x - lambda_i BK x(t - tau)`` for each eigenvalue ``lambda_i`` of
    ``Lbar`` (Jordan form of ``Lbar``; the spectrum is the union over modes), and the margin
    is the smallest first crossing :func:`single_delay_crossings` finds over the modes. For
    a :class:`~lessonlib.dde.LinearDDE` the single delay multiplies ``sum_k A_k``.
    The margin is 0 when some mode is not stable without delay, and infinite (for every
    delay, exactly) when no mode has a crossing. Like every costly computation it is
    estimated first (``allow_large=True`` lifts the default limits of :mod:`lessonlib._cost`).
    """
    if isinstance(system, LinearDDE):
        dde = as_dde(system)
        modes_n, count = dde.d, 1
    else:  # the modes need Lbar only, not the per-edge matrices of the relative system
        try:
            system = as_system(system)
        except ValueError:
            as_dde(system)  # the message that names every accepted type
            raise
        if system.N < 2:
            raise ValueError("a single agent has no relative state (N = 1): nothing to analyse")
        modes_n, count = system.n, system.N - 1
    Cost("uniform_delay_margin", eig_seconds(count) + count * 30 * eig_seconds(2 * modes_n ** 2),
         f"{count} Laplacian modes, each a {2 * modes_n ** 2} generalised eigenvalue problem"
         ).check(allow_large)
    if not isinstance(system, LinearDDE):
        system = as_system(system)
        lams = np.linalg.eigvals(system.reduced_laplacian)
        modes = [(complex(lam), system.A, -lam * system.BK) for lam in lams]
    else:
        modes = [(complex(1.0), dde.A0, dde.Ak.sum(axis=0))]
    out: list[ModeMargin] = []
    for lam, A0, A1 in modes:
        H = A0 + A1
        ok, a = _zero_delay(H)
        if not ok:
            m = DelayMargin(0.0, math.nan, f"mode lambda = {cnum(lam)} is not stable without "
                            f"delay (spectral abscissa {num(a)})")
            return m, [ModeMargin(lam, 0.0, math.nan)]
        cr = single_delay_crossings(A0, A1)
        first = min(cr, key=lambda c: c.tau0) if cr else None
        out.append(ModeMargin(lam, first.tau0 if first else math.inf,
                              first.omega if first else math.nan))
    worst = min(out, key=lambda mm: mm.tau)
    if math.isinf(worst.tau):
        return DelayMargin(math.inf, math.nan, "no mode has a root on the imaginary axis for any "
                           "delay: stable for every uniform delay"), out
    return DelayMargin(worst.tau, worst.omega, f"mode lambda = {cnum(worst.lam)} crosses at "
                       f"s = {num(worst.omega)}j"), out
