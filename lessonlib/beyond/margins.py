r"""Exact delay margins for constant delays: where the roots of eq. (7) reach the imaginary axis.

Stability is lost where a root reaches ``s = i omega != 0``: ``e^{-i omega tau}`` solves a quadratic
eigenproblem (Chen, Gu & Nett 1995) per Laplacian mode for a uniform delay; along ``tau = alpha d``,
``i omega`` is an eigenvalue of ``M(phi) = A0 + sum_k A_k e^{-i phi d_k}``, ``phi = omega alpha``.
"""

from __future__ import annotations

import math
from collections import namedtuple
from fractions import Fraction
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike
from scipy.optimize import minimize_scalar

from .. import _guard
from .._format import cnum, num
from .._validate import finite_scalar, per_edge
from ..dde import LinearDDE
from . import roots as rt

#: ``det(A0 + z A1) = 0``, ``||z| - 1| <= _Z_TOL``, ``z != 1``: an ``omega -> 0`` limit, and so
#: is a solution within ``_OMEGA_RES (||A0|| + ||A1||)`` of ``omega = 0`` next to it (an error
#: ``e`` in ``|z|`` moves it to ``omega ~ sqrt(e)``); a touch: ``|Re ds/dalpha| <= _RATE_TOL |ds/
#: dalpha|``; roots counted at ``alpha (1 +- _STEP)``; touches sought above ``_TOUCH_OMEGA rho``.
_Z_TOL, _OMEGA_RES, _RATE_TOL = 1e-10, 1e-5, 1e-6
_STEP, _TOUCH_OMEGA, _SWEEP_BATCH = 1e-3, 1e-3, 256
_CROSSES, _TOUCHES, _NEVER, _CAPPED, _UNSTABLE = "crosses", "touches", "stable for every delay", \
    "no crossing below alpha_max", "unstable without delay"


class DelayMargin(float):
    """A delay margin (a float): every ``alpha`` in ``[0, float(m))`` is stable (consensus).

    Attributes
    ----------
    kind, omega, rate, reason : str, float, float, str
        "crosses", "touches" (stable again just past), "stable for every delay", "no crossing
        below alpha_max" or "unstable without delay"; ``i omega``, ``Re ds/dalpha``; evidence.

    Examples
    --------
    >>> m = DelayMargin(1.5, "crosses", omega=1.0, rate=0.3, reason="a root crosses at 1j")
    >>> float(m), m.kind, m.capped
    (1.5, 'crosses', False)
    """

    def __new__(cls, value: float, kind: str, omega: float = math.nan, rate: float = math.nan,
                reason: str = "") -> DelayMargin:
        """Wrap ``value`` with its kind and evidence."""
        out = super().__new__(cls, value)
        out.kind, out.omega, out.rate, out.reason = kind, float(omega), float(rate), reason
        return out

    @property
    def capped(self) -> bool:
        """True when no crossing was found below ``alpha_max`` (the value): a lower bound."""
        return self.kind == _CAPPED

    def __repr__(self) -> str:
        return f"DelayMargin({float(self)!r}, {self.kind}: {self.reason})"


_Crossing = namedtuple("_Crossing", "omega tau0 rate kind")  # i omega at tau0 + 2 pi j / |omega|


def _rate(A0: np.ndarray, Ak: np.ndarray, d: np.ndarray, alpha: float, omega: float) -> tuple:
    """Return ``Re ds/dalpha`` and ``|ds/dalpha|`` at ``i omega`` (implicit function theorem)."""
    s, eye = 1j * omega, np.eye(A0.shape[0])
    E = np.exp(-s * alpha * d)
    U, S, Vh = np.linalg.svd(s * eye - A0 - rt._combine(E, Ak))
    m = max(1, int(np.sum(S <= 1e-8 * S[0])))
    V, W = Vh[-m:].conj().T, U[:, -m:].conj().T
    try:
        ds = np.linalg.eigvals(-np.linalg.solve(W @ (eye + rt._combine(alpha * d * E, Ak)) @ V,
                                                W @ rt._combine(s * d * E, Ak) @ V))
    except np.linalg.LinAlgError:
        return math.nan, math.nan
    top = ds[int(np.argmax(ds.real))]
    return float(top.real), float(abs(top))


def _kind(rate: float, size: float) -> str:  # nan: a touch (the counts decide)
    return _TOUCHES if not abs(rate) > _RATE_TOL * size else _CROSSES if rate > 0 else "returns"


def _polish(A0: np.ndarray, Ak: np.ndarray, d: np.ndarray, omega: float, phi: float,
            scale: float) -> tuple[float, float, bool]:
    """Run Newton on ``det(i omega I - M(phi)) = 0`` in ``(omega, phi)``; a root if it converged."""
    eye = np.eye(A0.shape[0])
    for _ in range(60):
        E = np.exp(-1j * phi * d)
        try:  # d log det / d omega and / d phi
            a_w, a_p = np.trace(np.linalg.solve(1j * omega * eye - A0 - rt._combine(E, Ak),
                                                np.stack([1j * eye, rt._combine(1j * d * E, Ak)])),
                                axis1=1, axis2=2)
            dw, dp = np.linalg.solve([[a_w.real, a_p.real], [a_w.imag, a_p.imag]], [-1.0, 0.0])
        except np.linalg.LinAlgError:
            break
        if not (abs(dw) <= 0.1 * max(1, abs(omega)) and abs(dp) <= 0.1 * max(1, abs(phi))):
            break  # diverging, or nan
        omega, phi = omega + dw, phi + dp
        if abs(dw) <= 1e-15 * max(1.0, abs(omega)) and abs(dp) <= 1e-15 * max(1.0, abs(phi)):
            break
    omega, phi = float(omega), float(phi)
    X = 1j * omega * eye - A0 - rt._combine(np.exp(-1j * phi * d), Ak)  # singular, to 1e-8 scale
    return omega, phi, bool(np.linalg.svd(X, compute_uv=False)[-1] <= 1e-8 * scale)


def _at_axis(make: Any, alpha: float, after: float, omega: float, rate: float, size: float,
             unit: float, where: str) -> DelayMargin:
    """Return the margin of a root on the axis: "crosses" if roots are unstable just past."""
    step = min(_STEP, 0.5 * (after / alpha - 1.0)) if math.isfinite(after) else _STEP
    before, past = (rt._count_right_of(make(alpha * (1 + x * step)), 0.0) for x in (-1, 1)) \
        if step > 1e-8 else (None, None)
    if before not in (0, None):
        raise RuntimeError(f"{before} roots have Re s > 0 just before alpha = {alpha:.6g}, "
                           f"where the first root reaches the axis: a crossing was missed")
    kind = _kind(rate, size) if past is None else (_CROSSES if past > 0 else _TOUCHES)
    what = {_CROSSES: f"crosses the imaginary axis ({past} roots with Re s > 0 just past)",
            _TOUCHES: f"touches the imaginary axis and turns back (Re ds/dalpha = {num(rate, 2)};"
                      " stable again just past)"}.get(kind, "returns")
    if past is None:
        what += " (the roots just past could not be counted: direction from Re ds/dalpha)"
    return DelayMargin(alpha / unit, kind, abs(omega), rate * unit,
                       f"{where}the root {num(abs(omega), 6)}j {what}")


def _modes(system: rt._Dde) -> list[tuple[complex, np.ndarray, np.ndarray]]:
    """Return ``(lambda_i, A, -lambda_i BK)`` per distinct eigenvalue of ``Lbar``, ``Im >= 0``."""
    if isinstance(system, LinearDDE):
        return [(1.0 + 0j, system.A0, system.Ak.sum(axis=0))]
    out: list[tuple[complex, np.ndarray, np.ndarray]] = []
    for lam in np.linalg.eigvals(system.reduced_laplacian):
        if lam.imag >= 0 and all(abs(lam - o[0]) > 1e-12 * max(1.0, abs(lam)) for o in out):
            out.append((complex(lam), system.A, -(lam if lam.imag else lam.real) * system.BK))
    return out


def _unstable_at_zero(system: rt._Dde) -> DelayMargin | None:
    H = [m[1] + m[2] for m in _modes(system)]
    a0 = float(np.concatenate([np.linalg.eigvals(h) for h in H]).real.max()) / max(
        1.0, max(float(np.linalg.norm(h, 2)) for h in H))
    return None if a0 < -1e-12 else DelayMargin(
        0.0, _UNSTABLE, reason=f"spectral abscissa {num(a0)} (relative) >= 0 at zero delay")


def _single(A0: np.ndarray, A1: np.ndarray) -> tuple[list[_Crossing], list[complex]]:
    """Return every crossing of ``x' = A0 x + A1 x(t - tau)`` and the ``omega -> 0`` limits."""
    real, scale = np.isrealobj(A0 + A1), float(np.linalg.norm(A0, 2) + np.linalg.norm(A1, 2))
    if not np.any(A1):
        return [], []
    z0 = scipy.linalg.eig(A0, -A1, right=False)
    limits = [complex(z) for z in z0[np.isfinite(z0)] if abs(abs(z) - 1) <= _Z_TOL < abs(z - 1)]
    n, eye = A0.shape[0], np.eye(A0.shape[0])
    Z, I2 = np.zeros((n * n, n * n)), np.eye(n * n)
    Q1 = np.kron(A0, eye) + np.kron(eye, A0.conj())  # z^2 (A1 kron I) + z Q1 + I kron conj A1
    a, b = scipy.linalg.eig(np.block([[Z, I2], [-np.kron(eye, A1.conj()), -Q1]]),
                            np.block([[I2, Z], [Z, np.kron(A1, eye)]]), right=False,
                            homogeneous_eigvals=True)
    z = a[np.abs(b) > 1e-12 * np.abs(a)] / b[np.abs(b) > 1e-12 * np.abs(a)]
    out: list[_Crossing] = []
    for zz in z[np.abs(np.abs(z) - 1.0) < 1e-4] / np.abs(z[np.abs(np.abs(z) - 1.0) < 1e-4]):
        for lam in np.linalg.eigvals(A0 + zz * A1):
            if abs(lam.real) > 1e-4 * scale:
                continue
            omega, theta, root = _polish(A0, A1[None], np.ones(1), lam.imag, -np.angle(zz), scale)
            if not root or (
                    abs(omega) <= _OMEGA_RES * scale and any(  # an omega -> 0 limit, rounded
                        abs(np.exp(-1j * theta) - y) <= 1e-4 for y in limits)) or (
                    abs(omega) <= 1e-14 * scale or (real and omega < 0)):
                continue  # omega = 0 is no root (z = 1 there); -omega mirrors omega
            tau0 = (theta / omega) % (2 * math.pi / abs(omega))
            if all(abs(c.omega - omega) > 1e-6 * scale or abs(c.tau0 - tau0) > 1e-6 * (
                    2 * math.pi / abs(c.omega)) for c in out):  # a touch is found to ~sqrt(eps)
                rate, size = _rate(A0, A1[None], np.ones(1), tau0, omega)
                out.append(_Crossing(float(omega), float(tau0), rate, _kind(rate, size)))
    return sorted(out, key=lambda c: c.tau0), limits


def _mode_seconds(system: rt._Dde) -> tuple[str, float]:
    n, count = (system.d, 1) if isinstance(system, LinearDDE) else (system.n, system.N - 1)
    return (f"the uniform delay margin of {count} Laplacian modes of {n} states",
            count * (30 * (2 * n * n) ** 3 / _guard.FLOPS + 2e-3) + rt._eig_seconds(count))


def uniform_delay_margin(system: rt._System) -> DelayMargin:
    r"""Return the exact margin for one uniform constant delay, Laplacian mode by mode.

    Eq. (7) is then one ``x' = A x - lambda_i BK x(t - tau)`` per eigenvalue of ``Lbar``.

    Examples
    --------
    >>> import math, lessonlib as ll  # pi / (2 lambda_max(L)), Olfati-Saber & Murray 2004
    >>> s = ll.MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], ll.graphs.path(3, directed=False))
    >>> m = uniform_delay_margin(s)
    >>> round(m / (math.pi / 6), 12), m.kind
    (1.0, 'crosses')
    """
    system = rt._dde(system)
    _guard.check(*_mode_seconds(system))
    if (zero := _unstable_at_zero(system)) is not None:
        return zero
    solved = [(lam, A0, A1, *_single(A0, A1)) for lam, A0, A1 in _modes(system)]
    events = [(c, lam, A0, A1) for lam, A0, A1, found, _ in solved for c in found]
    limits = [z for *_, lim in solved for z in lim]
    if not events:
        why = (f"; only omega -> 0 limits: s = 0 is a root of A0 + z A1 at z = "
               f"{', '.join(cnum(z, 4) for z in limits[:3])} (|z| = 1 to {_Z_TOL:g}), which "
               "roots approach only as tau -> inf" if limits else "")
        return DelayMargin(math.inf, _NEVER, reason="no mode has a root on the imaginary axis at "
                           f"any delay (Chen-Gu-Nett: no unit-modulus solution at omega > 0{why})")
    c, lam, A0, A1 = min(events, key=lambda e: e[0].tau0)
    after = min([e[0].tau0 for e in events if e[0].tau0 > c.tau0] +
                [c.tau0 + 2 * math.pi / abs(c.omega)])
    where = "" if isinstance(system, LinearDDE) else f"mode lambda = {cnum(lam)}: "
    return _at_axis(lambda t: rt._Problem.build(A0, [A1], [t]), c.tau0, after, c.omega, c.rate,
                    1.0, 1.0, where)


def _period(d: np.ndarray, max_den: int = 64) -> float:
    """Return the common period in ``phi`` of ``exp(-i phi d_k)`` (``inf``: incommensurate)."""
    base = float(d.min())
    if float(d.max()) > 1e12 * base:
        return math.inf
    fr = [Fraction(float(x / base)).limit_denominator(max_den) for x in d]
    if any(abs(float(f) - x / base) > 1e-12 * (x / base) for f, x in zip(fr, d, strict=True)):
        return math.inf
    Q = math.lcm(*(f.denominator for f in fr))
    return 2 * math.pi / (base * math.gcd(*(f.numerator * (Q // f.denominator) for f in fr)) / Q)


def _eig(p: rt._Problem, phi: np.ndarray) -> np.ndarray:
    return np.linalg.eigvals(p.A0 + rt._combine(np.exp(-1j * np.outer(phi, p.tau)), p.Ak))


def _q1(ev: np.ndarray) -> np.ndarray:  # eigenvalues in the open first quadrant
    return ((ev.real > 0) & (ev.imag > 0)).sum(axis=-1)


def _locate(p: rt._Problem, lo: float, hi: float, c_lo: int, c_hi: int, scale: float) -> list:
    """Narrow each jump of :func:`_q1` in ``[lo, hi]`` 4096 times: Newton's starts (that many)."""
    out, stack, speed = [], [(lo, hi, c_lo, c_hi)], float(p.norms[1] @ p.tau)
    while stack:
        a, b, ca, cb = stack.pop()
        if b - a <= (hi - lo) / 4000:
            ev = sorted(_eig(p, np.array([0.5 * (a + b)]))[0], key=lambda e: abs(e.real))
            ev = [e for e in ev if e.imag > _OMEGA_RES * scale]
            near = max(abs(cb - ca), sum(abs(e.real) <= 10 * (b - a) * speed for e in ev))
            out += [(e.imag, 0.5 * (a + b)) for e in ev[:near] if abs(e.real) <= 1e-2 * scale]
            continue
        grid = np.linspace(a, b, 9)
        c = np.concatenate([[ca], _q1(_eig(p, grid[1:-1])), [cb]])
        stack += [(grid[i], grid[i + 1], int(c[i]), int(c[i + 1]))
                  for i in np.flatnonzero(np.diff(c))]
    return out


def _touches(p: rt._Problem, grid: np.ndarray, ev: np.ndarray, scale: float) -> list:
    """Find minima 0 of ``|Re|`` of the upper eigenvalues of ``M(phi)``: roots touching the axis."""
    low, out = _TOUCH_OMEGA * scale, []

    def gap(e: np.ndarray) -> np.ndarray:
        return np.where(e.imag > low, np.abs(e.real), np.inf)

    up = gap(ev).min(axis=1)
    for i in range(1, grid.size - 1):
        g0, g1, g2 = up[i - 1:i + 2]
        if not (np.all(np.isfinite(up[i - 1:i + 2])) and g1 < min(g0, g2)) or \
                g1 - (g2 - g0) ** 2 / (8 * (g0 - 2 * g1 + g2)) > 0.25 * g1:
            continue  # no minimum, or the parabola through the three points stays clear of 0
        best = minimize_scalar(lambda x: float(gap(_eig(p, np.array([x]))[0]).min()),
                               bounds=(grid[i - 1], grid[i + 1]), method="bounded",
                               options={"xatol": 1e-12 * max(1.0, grid[i])})
        if best.fun <= 1e-9 * scale:
            e = _eig(p, np.array([best.x]))[0]
            out.append((float(e[np.argmin(gap(e))].imag), float(best.x)))
    return out


def _sweep(p: rt._Problem, phi_end: float) -> list[tuple[float, float, float]]:
    """Return crossings, touches ``(alpha, omega, phi)``, ``0 < phi <= phi_end`` (pi/32 steps)."""
    h, scale, rho = math.pi / 32 / float(p.tau.max()), max(1.0, p.rho), p.rho
    found, best, start, c_prev = [], math.inf, 0.0, int(_q1(_eig(p, np.zeros(1)))[0])
    while start < phi_end and start <= best * rho:  # phi = omega alpha <= rho alpha
        grid = np.minimum(start + h * np.arange(-1, _SWEEP_BATCH + 1), phi_end)
        ev = _eig(p, grid)  # one point before start: a touch there has neighbours both sides
        c = _q1(ev)
        c[1] = c_prev
        hits = [x for i in np.flatnonzero(np.diff(c[1:])) + 1 for x in
                _locate(p, grid[i], grid[i + 1], int(c[i]), int(c[i + 1]), scale)]
        for omega, phi in hits + _touches(p, grid, ev, scale):
            omega, phi, root = _polish(p.A0, p.Ak, p.tau, omega, phi, scale)
            if root and omega > _OMEGA_RES * scale and phi > 0 and all(
                    abs(phi - f[2]) > 1e-6 * max(1.0, phi) or abs(omega - f[1]) > 1e-6 * scale
                    for f in found):
                found.append((phi / omega, omega, phi))
                best = min(best, phi / omega)
        c_prev, start = int(c[-1]), float(grid[-1])
    return sorted(found)


def _sweep_plan(system: rt._Dde, d: np.ndarray, alpha_max: float | None) -> tuple:
    """Return the period, the sweep's end, ``rho`` (a bound), seconds, bytes and a description."""
    dim, rho = rt._dim(system), max(rt._rho_bound(system, d), 1e-300)
    period = _period(np.unique(d[d > 0]))
    phi_end = min(period, 100.0 if alpha_max is None else alpha_max * rho)
    phi_end = period if alpha_max is None and math.isfinite(period) else phi_end
    seconds = 1.3 * phi_end * 32 / math.pi * (15 * dim ** 3 / _guard.FLOPS + 1e-5)
    return (period, phi_end, rho, seconds + 2 * rt._count_seconds(dim, rho, phi_end / rho),
            16.0 * (_SWEEP_BATCH + len(set(d)) + 2) * dim ** 2,
            f"delay_margin along this ray: a sweep of {phi_end * 32 / math.pi:.3g} phases, "
            f"each the eigenvalues of a {dim} x {dim} matrix, then two counts of the roots")


def _along(system: rt._Dde, d: np.ndarray, unit: float, alpha_max: float | None) -> DelayMargin:
    if (zero := _unstable_at_zero(system)) is not None:
        return zero
    period, phi_end, rho, seconds, nbytes, what = _sweep_plan(system, d, alpha_max)
    _guard.check(what, seconds, nbytes)
    p = rt._problem(system, d)  # one term per distinct d_k: the d_k play the delays
    found = _sweep(p, phi_end) if p.tau.size else []
    if not found or (phi_end < period and found[0][0] > phi_end / rho):
        if phi_end >= period or not p.tau.size:
            return DelayMargin(math.inf, _NEVER, reason=f"one full period (phi up to "
                               f"{num(period, 6)}) swept: no eigenvalue of M(phi) reaches the "
                               "imaginary axis at omega > 0, so no root does at any alpha")
        return DelayMargin(phi_end / rho / unit, _CAPPED, reason="no root reaches the imaginary "
                           f"axis for alpha <= {num(phi_end / rho / unit, 6)} (the sweep's end)")
    alpha, omega, _ = found[0]
    _guard.check("two counts of the roots at the margin", 2 * rt._count_seconds(p.d, p.rho, alpha))
    rate, size = _rate(p.A0, p.Ak, p.tau, alpha, omega)
    after = min([x[0] for x in found[1:]] + [math.inf])
    return _at_axis(lambda a: rt._problem(system, a * d), alpha, after, omega, rate, size,
                    unit, "")


def _ray(system: rt._System, direction: ArrayLike | None, alpha_max: Any, method: str) -> tuple:
    """Check :func:`delay_margin`'s arguments: system, ray, ``max d``, ``alpha_max``, by modes."""
    system = rt._dde(system)
    d = np.ones(system.r) if direction is None else per_edge("direction", direction, system.r)
    if system.r and not np.any(d > 0):  # no edge: no delay, the modes' answer
        raise ValueError(f"direction must have a positive entry; got {d.tolist()}")
    unit = float(d.max()) if system.r else 1.0
    if alpha_max is not None:
        alpha_max = finite_scalar("alpha_max", alpha_max, minimum=0.0)
        if not math.isfinite(alpha_max * unit):
            raise ValueError(f"alpha_max * max(direction) = {alpha_max:g} * {unit:g} overflows")
    if method not in ("auto", "modes", "sweep"):
        raise ValueError(f"method must be 'auto', 'modes' or 'sweep'; got {method!r}")
    uniform = bool(np.all(d == unit))
    if method == "modes" and not uniform:
        raise ValueError(f"method='modes' needs a uniform direction (every d_k equal); got "
                         f"{d.tolist()}")
    return (system, d / unit, unit, None if alpha_max is None else alpha_max * unit,
            (method != "sweep" or not system.r) and uniform)


def _margin_seconds(system: rt._System, direction=None, alpha_max=None, method="auto") -> tuple:
    system, d, _, alpha_max, modes = _ray(system, direction, alpha_max, method)
    return (_mode_seconds(system)[1], 0.0) if modes else _sweep_plan(system, d, alpha_max)[3:5]


def delay_margin(system: rt._System, direction: ArrayLike | None = None, *,
                 alpha_max: float | None = None, method: str = "auto") -> DelayMargin:
    r"""Return the exact delay margin along ``tau = alpha d`` for constant delays.

    ``inf {alpha >= 0 : a root of eq. (7) has Re s >= 0}`` bounds Theorem 1's ``lmi.max_delay``;
    the sweep (steps ``pi / 32``) misses a root in and out of ``Re s > 0`` within one step.

    Parameters
    ----------
    system : MultiAgentSystem, examples.Example or LinearDDE
    direction : array_like, shape (r,), optional
        The ray ``d >= 0``, Procedure 1 order, in its own units; default ones (uniform).
    alpha_max : float, optional
        The sweep's end (default: one period of a commensurate ray, else ``100 / (rho max_k
        d_k)``); modes ignore it.
    method : {"auto", "modes", "sweep"}
        Modes (:func:`uniform_delay_margin`, uniform rays, ``"auto"``'s choice) or the sweep.

    Examples
    --------
    >>> from lessonlib.dde import LinearDDE  # x' = -x(t - tau): pi / 2 (Hayes 1950)
    >>> m = delay_margin(LinearDDE([[0.0]], [[[-1.0]]]))
    >>> round(m, 12), m.kind, round(m.omega, 12)
    (1.570796326795, 'crosses', 1.0)
    """
    system, d, unit, alpha_max, modes = _ray(system, direction, alpha_max, method)
    if modes:
        m = uniform_delay_margin(system)
        return DelayMargin(float(m) / unit, m.kind, m.omega, m.rate * unit, m.reason)
    return _along(system, d, unit, alpha_max)
