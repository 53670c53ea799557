r"""Exact delay margins for constant delays: where the roots of eq. (7) reach the imaginary axis.

A system stable without delay loses stability, as the constant delays ``tau = alpha d`` grow,
only when a characteristic root reaches the imaginary axis at some ``s = i omega``,
``omega != 0`` (``s = 0`` cannot: ``Delta(0) = -(A0 + sum_k A_k)`` does not depend on the
delays). Two exact routes find those points (``docs/methods.md``, section 3):

* one delay, ``x' = A0 x + A1 x(t - tau)`` (Chen, Gu & Nett 1995): ``i omega`` is a root with
  ``z = e^{-i omega tau}`` exactly when ``z`` is a unit-modulus eigenvalue of a quadratic
  eigenvalue problem of size ``d^2``: no sweep. For one uniform delay eq. (7) splits into one
  such equation per Laplacian mode, ``x' = A x - lambda_i BK x(t - tau)``
  (:func:`uniform_delay_margin`);
* any ray: with the phase ``phi = omega alpha``, ``i omega`` is a root exactly when it is an
  eigenvalue of ``M(phi) = A0 + sum_k A_k e^{-i phi d_k}``; a sweep over ``phi`` (one period
  when the ``d_k`` are commensurate) finds every crossing.

A margin is only ever (a) a root found on the axis, with the roots just past it counted
(argument principle: "crosses" when some are unstable, "touches" when none are), (b) "stable
for every delay" with the proof, or (c) "no crossing below alpha_max", a finite number
flagged ``capped``: infinity is never claimed without (b).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike
from scipy.optimize import minimize_scalar

from .. import _guard
from .._format import cnum, num
from .._validate import finite_scalar, integer, per_edge, real_array
from ..dde import LinearDDE
from ..system import MultiAgentSystem
from . import roots as rt

TWO_PI = 2.0 * math.pi
#: ``|z| = 1`` to within this counts as on the unit circle for ``det(A0 + z A1) = 0``.
Z_TOL = 1e-10
#: A solution ``i omega`` with ``|omega|`` below this (times ``||A0|| + ||A1||``) next to such a
#: ``z`` is the ``omega -> 0`` limit: an error ``e`` in ``|z|`` moves a double solution of
#: ``|z(omega)| = 1`` to ``omega ~ sqrt(e)`` (``|z(omega)|`` is even in ``omega`` for real data).
OMEGA_RES = math.sqrt(Z_TOL)
#: ``|Re ds/dalpha|`` below this times ``|ds/dalpha|``: the root touches the axis.
RATE_TOL = 1e-6
#: The sweep looks for touches at frequencies above this times ``rho`` (below, an eigenvalue
#: of ``M(phi)`` passing near 0 would look like one).
TOUCH_OMEGA = 1e-3
#: The roots just past a crossing are counted at ``alpha (1 +- STEP)``.
STEP = 1e-3
#: Eigenvalue problems of ``M(phi)`` solved together in one sweep step.
SWEEP_BATCH = 256
#: The kinds of :class:`DelayMargin`.
CROSSES, TOUCHES, NEVER, CAPPED, UNSTABLE = (
    "crosses", "touches", "stable for every delay", "no crossing below alpha_max",
    "unstable without delay")


class DelayMargin(float):
    """A delay margin (a float) and what it is: a crossing, a touch, or a proof.

    ``float(m)`` is the largest ``alpha*`` such that every ``alpha`` in ``[0, alpha*)`` is
    stable (consensus), except when ``capped``: then only ``[0, alpha_max]`` was searched.

    Attributes
    ----------
    kind : str
        ``"crosses"`` (a root reaches ``i omega`` and the roots just past are unstable),
        ``"touches"`` (it turns back: just past is stable again), ``"stable for every
        delay"`` (the value is ``inf``, proven), ``"no crossing below alpha_max"`` (the value
        is ``alpha_max``) or ``"unstable without delay"`` (0).
    omega : float
        Frequency of the root ``i omega`` at the margin (``nan`` when there is none).
    rate : float
        ``Re ds/dalpha`` of that root, from the implicit function theorem on
        ``det Delta(s, alpha) = 0`` (``nan`` when there is none).
    reason : str
        One sentence with the evidence.

    Examples
    --------
    >>> m = DelayMargin(1.5, CROSSES, omega=1.0, rate=0.3, reason="a root crosses at 1j")
    >>> float(m), m.kind, m.capped
    (1.5, 'crosses', False)
    """

    kind: str
    omega: float
    rate: float
    reason: str

    def __new__(cls, value: float, kind: str, omega: float = math.nan, rate: float = math.nan,
                reason: str = "") -> DelayMargin:
        """Wrap ``value`` with its kind and evidence."""
        out = super().__new__(cls, value)
        out.kind, out.omega, out.rate, out.reason = kind, float(omega), float(rate), reason
        return out

    @property
    def capped(self) -> bool:
        """True when no crossing was found below ``alpha_max`` (the value): a lower bound."""
        return self.kind == CAPPED

    def __repr__(self) -> str:
        return f"DelayMargin({float(self)!r}, {self.kind}: {self.reason})"

    def __str__(self) -> str:
        return f"{num(float(self), 6)} ({self.kind}: {self.reason})"


@dataclass(frozen=True)
class Crossing:
    """A root ``i omega`` of ``x' = A0 x + A1 x(t - tau)`` at ``tau = tau0 + 2 pi j / |omega|``.

    ``rate`` is ``Re ds/dtau`` at ``tau0``; its sign is the same for every ``j`` (it depends on
    ``omega`` and ``z`` only), so ``kind`` is ``"crosses"`` (rightwards), ``"touches"`` (zero
    to within its accuracy) or ``"returns"`` (leftwards).

    Examples
    --------
    >>> c = single_delay_crossings([[0.0]], [[-1.0]])[0]  # x' = -x(t - tau)
    >>> round(c.omega, 12), round(c.tau0, 12), c.kind, round(c.period, 6)
    (1.0, 1.570796326795, 'crosses', 6.283185)
    """

    omega: float
    tau0: float
    rate: float
    kind: str

    @property
    def period(self) -> float:
        """``2 pi / |omega|``: the root returns to ``i omega`` at this spacing in ``tau``."""
        return TWO_PI / abs(self.omega)


# ------------------------------------------------------------------------- helpers
def _rate(A0: np.ndarray, Ak: np.ndarray, d: np.ndarray, alpha: float, omega: float
          ) -> tuple[float, float]:
    """``Re ds/dalpha`` and ``|ds/dalpha|`` at the root ``i omega`` of ``Delta(s, alpha d)``.

    ``ds/dalpha = -(w^H Delta_alpha v) / (w^H Delta_s v)`` with null vectors ``v``, ``w``; for
    a semisimple multiple root, the eigenvalues of that pencil on the null spaces.
    """
    s = 1j * omega
    E = np.exp(-s * alpha * d)
    D = s * np.eye(A0.shape[0]) - A0 - rt._combine(E, Ak)
    Ds = np.eye(A0.shape[0]) + rt._combine(alpha * d * E, Ak)
    Da = rt._combine(s * d * E, Ak)
    U, S, Vh = np.linalg.svd(D)
    m = max(1, int(np.sum(S <= 1e-8 * S[0])))
    V, W = Vh[-m:].conj().T, U[:, -m:]
    try:
        ds = np.linalg.eigvals(-np.linalg.solve(W.conj().T @ Ds @ V, W.conj().T @ Da @ V))
    except np.linalg.LinAlgError:
        return math.nan, math.nan
    top = ds[int(np.argmax(ds.real))]
    return float(top.real), float(abs(top))


def _kind(rate: float, size: float) -> str:
    if not math.isfinite(rate) or abs(rate) <= RATE_TOL * size:
        return TOUCHES
    return CROSSES if rate > 0 else "returns"


def _polish(A0: np.ndarray, Ak: np.ndarray, d: np.ndarray, omega: float, phi: float
            ) -> tuple[float, float]:
    """Newton on ``det(i omega I - A0 - sum_k A_k e^{-i phi d_k}) = 0`` in ``(omega, phi)``.

    Quadratic at a simple solution; at an ``m``-fold one (repeated Laplacian eigenvalues) the
    error shrinks by ``(m - 1) / m`` a step, hence up to 60 steps (each one ``d x d`` solve).
    """
    eye = np.eye(A0.shape[0])
    for _ in range(60):
        E = np.exp(-1j * phi * d)
        X = 1j * omega * eye - A0 - rt._combine(E, Ak)
        try:  # d log det / d omega and / d phi
            a_w, a_p = np.trace(np.linalg.solve(X, np.stack(
                [1j * eye, rt._combine(1j * d * E, Ak)])), axis1=1, axis2=2)
            dw, dp = np.linalg.solve([[a_w.real, a_p.real], [a_w.imag, a_p.imag]], [-1.0, 0.0])
        except np.linalg.LinAlgError:
            break
        if not (np.isfinite(dw) and np.isfinite(dp)) or abs(dw) > 0.1 * max(1, abs(omega)) \
                or abs(dp) > 0.1 * max(1, abs(phi)):
            break
        omega, phi = omega + dw, phi + dp
        if abs(dw) <= 1e-15 * max(1.0, abs(omega)) and abs(dp) <= 1e-15 * max(1.0, abs(phi)):
            break
    return float(omega), float(phi)


def _count_after(make: Any, alpha: float, after: float) -> tuple[int | None, int | None]:
    """Roots with ``Re s > 0`` just before and just past ``alpha`` (argument principle)."""
    step = min(STEP, 0.5 * (after / alpha - 1.0)) if math.isfinite(after) else STEP
    if step < 1e-8:  # the next event is too close to tell the two apart
        return None, None
    return (rt._count_right_of(make(alpha * (1 - step)), 0.0),
            rt._count_right_of(make(alpha * (1 + step)), 0.0))


def _at_axis(alpha: float, omega: float, rate: float, size: float, counts: tuple,
             unit: float, where: str, nxt: str) -> DelayMargin:
    """Return the margin of a root on the axis, its kind decided by the roots just past."""
    before, after = counts
    if before not in (0, None):
        raise RuntimeError(f"{before} roots have Re s > 0 just before alpha = {alpha:.6g}, "
                           f"where the first root reaches the axis: a crossing was missed")
    kind = _kind(rate, size) if after is None else (CROSSES if after > 0 else TOUCHES)
    what = {CROSSES: f"crosses the imaginary axis ({after} roots with Re s > 0 just past)",
            TOUCHES: "touches the imaginary axis and turns back (Re ds/dalpha = "
                     f"{num(rate, 2)}; stable again just past{nxt})"}.get(kind, "returns")
    if after is None:
        what += " (the roots just past could not be counted: direction from Re ds/dalpha)"
    return DelayMargin(alpha / unit, kind, abs(omega), rate * unit,
                       f"{where}the root {num(abs(omega), 6)}j {what}")


def _delay_free(system: MultiAgentSystem | LinearDDE) -> float:
    """Spectral abscissa at zero delay, relative (``>= -1e-12``: not stable without delay)."""
    H = [m[1] + m[2] for m in _modes(system)]
    ev = np.concatenate([np.linalg.eigvals(h) for h in H])
    return float(ev.real.max()) / max(1.0, max(float(np.linalg.norm(h, 2)) for h in H))


def _modes(system: MultiAgentSystem | LinearDDE) -> list[tuple[complex, np.ndarray, np.ndarray]]:
    """One uniform delay: ``(lambda_i, A, -lambda_i BK)`` per distinct eigenvalue of ``Lbar``."""
    if isinstance(system, LinearDDE):
        return [(1.0 + 0j, system.A0, system.Ak.sum(axis=0))]
    out: list[tuple[complex, np.ndarray, np.ndarray]] = []
    for lam in np.linalg.eigvals(system.reduced_laplacian):  # lambda and conj(lambda): one
        if lam.imag >= 0 and all(abs(lam - o[0]) > 1e-12 * max(1.0, abs(lam)) for o in out):
            out.append((complex(lam), system.A, -lam * system.BK if lam.imag else
                        -lam.real * system.BK))
    return out


# ---------------------------------------------------- one delay: Chen, Gu & Nett 1995
def _unit_solutions(A0: np.ndarray, A1: np.ndarray) -> list[tuple[float, float]]:
    """``(omega, theta)`` with ``i omega`` an eigenvalue of ``A0 + A1 e^{-i theta}`` (polished).

    If ``i omega`` is one of ``A0 + z A1``, ``|z| = 1``, then ``-i omega`` is one of
    ``conj(A0) + conj(A1) / z``: ``z`` is an eigenvalue of ``z^2 (A1 kron I) + z (A0 kron I +
    I kron conj A0) + I kron conj A1``, linearised as a ``2 d^2`` generalised eigenproblem.
    """
    n, eye = A0.shape[0], np.eye(A0.shape[0])
    nn = n * n
    Q0, Q1 = np.kron(eye, A1.conj()), np.kron(A0, eye) + np.kron(eye, A0.conj())
    AA = np.block([[np.zeros((nn, nn)), np.eye(nn)], [-Q0, -Q1]])
    BB = np.block([[np.eye(nn), np.zeros((nn, nn))], [np.zeros((nn, nn)), np.kron(A1, eye)]])
    a, b = scipy.linalg.eig(AA, BB, right=False, homogeneous_eigvals=True)
    keep = np.abs(b) > 1e-12 * np.abs(a)
    z = a[keep] / b[keep]
    scale = float(np.linalg.norm(A0, 2) + np.linalg.norm(A1, 2))
    out: list[tuple[float, float]] = []
    for zz in z[np.abs(np.abs(z) - 1.0) < 1e-4]:
        zz = zz / abs(zz)
        for lam in np.linalg.eigvals(A0 + zz * A1):
            if abs(lam.real) > 1e-4 * scale:
                continue
            omega, theta = _polish(A0, A1[None], np.ones(1), float(lam.imag),
                                   float(-np.angle(zz)))
            sv = np.linalg.svd(1j * omega * eye - A0 - A1 * np.exp(-1j * theta), compute_uv=False)
            if np.isfinite(omega) and sv[-1] <= 1e-8 * scale:
                out.append((omega, theta))
    return out


def _single(A0: Any, A1: Any) -> tuple[list[Crossing], list[complex]]:
    """Every crossing of ``x' = A0 x + A1 x(t - tau)``, and the ``omega -> 0`` limits.

    A limit is a ``z != 1``, ``|z| = 1``, with ``det(A0 + z A1) = 0``: ``s = 0`` is a root of
    the frozen equation, reached by no finite delay (``e^{-0 tau} = 1``), only approached by
    roots as ``tau -> inf``; the solutions found next to it are it, moved by rounding.
    """
    A0, A1 = np.atleast_2d(np.asarray(A0)), np.atleast_2d(np.asarray(A1))
    real = not (np.iscomplexobj(A0) or np.iscomplexobj(A1))
    scale = float(np.linalg.norm(A0, 2) + np.linalg.norm(A1, 2))
    z0 = scipy.linalg.eig(A0, -A1, right=False) if np.any(A1) else np.zeros(0)
    limits = [complex(z) for z in z0[np.isfinite(z0)] if abs(abs(z) - 1) <= Z_TOL and
              abs(z - 1) > Z_TOL]
    out: list[Crossing] = []
    for omega, theta in _unit_solutions(A0, A1) if np.any(A1) else []:
        z = np.exp(-1j * theta)
        if abs(omega) <= OMEGA_RES * scale and any(abs(z - zl) <= 1e-4 for zl in limits):
            continue
        if abs(omega) <= 1e-14 * scale or (real and omega < 0):
            continue  # omega = 0 is no root (z = 1 there); -omega is the mirror of omega
        tau0 = (theta / omega) % (TWO_PI / abs(omega))
        if any(abs(c.omega - omega) <= 1e-6 * scale and abs(c.tau0 - tau0) <= 1e-6 * c.period
               for c in out):  # the same solution found twice (a touch: to ~sqrt(eps))
            continue
        rate, size = _rate(A0, A1[None], np.ones(1), tau0, omega)
        out.append(Crossing(float(omega), float(tau0), rate, _kind(rate, size)))
    return sorted(out, key=lambda c: c.tau0), limits


def single_delay_crossings(A0: ArrayLike, A1: ArrayLike) -> list[Crossing]:
    r"""Return every imaginary-axis root of ``det(s I - A0 - A1 e^{-s tau}) = 0``, ``tau >= 0``.

    Chen, Gu & Nett (1995): the unit-modulus eigenvalues ``z`` of a quadratic eigenvalue
    problem (size ``d^2``), then the imaginary eigenvalues ``i omega`` of ``A0 + z A1``,
    polished by Newton's method; ``omega tau = -arg z (mod 2 pi)``. ``A0``, ``A1`` may be complex
    (one Laplacian mode with a complex eigenvalue). ``omega -> 0`` limits (``s = 0`` a root of
    ``A0 + z A1`` at some ``|z| = 1``, ``z != 1``: approached only as ``tau -> inf``) are not
    crossings and are not returned.

    Returns
    -------
    list of Crossing
        By ``tau0``; for real data only ``omega > 0`` (``-omega`` gives the same delays).
        Empty when no root reaches the axis at any delay.

    Examples
    --------
    ``x' = -x - x(t - tau)`` (Hayes 1950: ``a = b < 0``) is stable for every delay; its
    roots approach ``s = 0`` as ``tau`` grows, but never reach the axis:

    >>> single_delay_crossings([[-1.0]], [[-1.0]])
    []
    """
    A0 = np.atleast_2d(np.asarray(A0))
    A1 = np.atleast_2d(np.asarray(A1))
    if A0.ndim != 2 or A0.shape != A1.shape or A0.shape[0] != A0.shape[1]:
        raise ValueError(f"A0 and A1 must be square of one size; got {A0.shape} and {A1.shape}")
    for name, M in (("A0", A0), ("A1", A1)):
        if not (np.issubdtype(M.dtype, np.number) and np.all(np.isfinite(M))):
            raise ValueError(f"{name} must be a finite numeric matrix")
    return _single(A0, A1)[0]


# ------------------------------------------------------ one uniform delay, per mode
def _mode_seconds(n: int, count: int) -> float:
    return count * (30 * (2 * n * n) ** 3 / _guard.FLOPS + 2e-3) + rt._eig_seconds(count)


def uniform_delay_margin(system: Any) -> DelayMargin:
    r"""Return the exact margin for one uniform constant delay, Laplacian mode by mode.

    With ``tau_k = tau`` for every edge, eq. (7) is similar to a block-triangular system with
    one block ``x' = A x - lambda_i BK x(t - tau)`` per eigenvalue ``lambda_i`` of ``Lbar``
    (Jordan form), and each block's crossings come from :func:`single_delay_crossings`
    (Chen, Gu & Nett 1995). The first root on the axis over all modes is the margin, its
    kind decided by counting the roots of that mode just past it. For a ``LinearDDE`` the
    one delay multiplies ``sum_k A_k``. No relative system is built.

    Examples
    --------
    Single integrators on an undirected graph: ``pi / (2 lambda_max(L))`` (Olfati-Saber &
    Murray 2004), here ``lambda_max = 3`` on the path of three agents:

    >>> import math, lessonlib as ll
    >>> s = ll.MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], ll.graphs.path(3, directed=False))
    >>> m = uniform_delay_margin(s)
    >>> round(m / (math.pi / 6), 12), m.kind
    (1.0, 'crosses')
    """
    system = rt._dde(system)
    n, count = (system.d, 1) if isinstance(system, LinearDDE) else (system.n, system.N - 1)
    _guard.check(f"the uniform delay margin of {count} Laplacian modes of {n} states",
                 _mode_seconds(n, count))
    return _uniform(system)


def _uniform(system: MultiAgentSystem | LinearDDE) -> DelayMargin:
    if (a0 := _delay_free(system)) >= -1e-12:
        return DelayMargin(0.0, UNSTABLE, reason=f"spectral abscissa {num(a0)} (relative) "
                           ">= 0 at zero delay")
    events, limits = [], []
    for lam, A0, A1 in _modes(system):
        found, lim = _single(A0, A1)
        events += [(c, lam, A0, A1) for c in found]
        limits += lim
    if not events:
        why = (f"; only omega -> 0 limits: s = 0 is a root of A + z A1 at |z| = 1, z = "
               f"{', '.join(cnum(z, 4) for z in limits[:3])} != 1, approached only as tau -> "
               "inf" if limits else "")
        return DelayMargin(math.inf, NEVER, reason="no mode has a root on the imaginary axis at "
                           f"any delay (Chen-Gu-Nett: no unit-modulus solution{why})")
    c, lam, A0, A1 = min(events, key=lambda e: e[0].tau0)
    later = [e[0].tau0 for e in events if e[0].kind == CROSSES and e[0].tau0 > c.tau0]
    later += [c.tau0 + c.period]
    counts = _count_after(lambda t: rt._Problem.build(A0, [A1], [t]), c.tau0, min(later))
    nxt = (f"; the first crossing is at tau = {num(min(later[:-1]), 6)}" if later[:-1] else
           "; no mode crosses at any delay")
    where = "" if isinstance(system, LinearDDE) else f"mode lambda = {cnum(lam)}: "
    return _at_axis(c.tau0, c.omega, c.rate, 1.0, counts, 1.0, where, nxt)


# ------------------------------------------------------------------ the ray sweep
def _period(d: np.ndarray, max_den: int = 64) -> float:
    """Return the common period in ``phi`` of ``exp(-i phi d_k)`` (``inf``: incommensurate)."""
    base = float(d.min())
    if float(d.max()) > 1e12 * base:
        return math.inf
    fr = [Fraction(float(x / base)).limit_denominator(max_den) for x in d]
    if any(abs(float(f) - x / base) > 1e-12 * (x / base) for f, x in zip(fr, d, strict=True)):
        return math.inf
    Q = math.lcm(*(f.denominator for f in fr))
    return TWO_PI / (base * math.gcd(*(f.numerator * (Q // f.denominator) for f in fr)) / Q)


def _eig(p: rt._Problem, phi: np.ndarray) -> np.ndarray:
    return np.linalg.eigvals(p.A0 + rt._combine(np.exp(-1j * np.multiply.outer(phi, p.tau)),
                                                p.Ak))


def _q1(ev: np.ndarray) -> np.ndarray:
    """Eigenvalues in the open first quadrant: the count changes where one crosses ``i R+``."""
    return ((ev.real > 0) & (ev.imag > 0)).sum(axis=-1)


def _locate(p: rt._Problem, lo: float, hi: float, c_lo: int, c_hi: int, scale: float
            ) -> list[tuple[float, float]]:
    """Narrow each jump of :func:`_q1` in ``[lo, hi]`` 4096 times; start points for Newton.

    At least as many eigenvalues as the count jumped by, and every one that may reach the
    axis within the interval (``|Re| <= 10 w sum_k d_k ||A_k||``, ``w`` its width; several
    modes can cross at one ``phi``), each with ``Im > 0`` beyond the ``omega -> 0`` limit.
    """
    out, stack, speed = [], [(lo, hi, c_lo, c_hi)], float(p.norms[1] @ p.tau)
    while stack:
        a, b, ca, cb = stack.pop()
        if b - a <= (hi - lo) / 4000:
            ev = _eig(p, np.array([0.5 * (a + b)]))[0]
            ev = ev[ev.imag > OMEGA_RES * scale]
            ev = ev[np.argsort(np.abs(ev.real))]
            near = max(abs(cb - ca), int(np.sum(np.abs(ev.real) <= 10 * (b - a) * speed)))
            out += [(float(e.imag), 0.5 * (a + b)) for e in ev[:near]
                    if abs(e.real) <= 1e-2 * scale]
            continue
        grid = np.linspace(a, b, 9)
        c = np.concatenate([[ca], _q1(_eig(p, grid[1:-1])), [cb]])
        stack += [(grid[i], grid[i + 1], int(c[i]), int(c[i + 1]))
                  for i in np.flatnonzero(np.diff(c))]
    return out


def _touches(p: rt._Problem, grid: np.ndarray, ev: np.ndarray, scale: float
             ) -> list[tuple[float, float]]:
    """Find where ``|Re|`` of an upper eigenvalue of ``M(phi)`` has a minimum at 0.

    Such a tangency of the spectrum with ``i R+`` is a root touching the axis (no count
    changes); grid minima whose parabola comes near 0 are refined by Brent's method.
    """
    low = TOUCH_OMEGA * scale
    up = np.where(ev.imag > low, np.abs(ev.real), np.inf).min(axis=1)
    out = []
    for i in range(1, grid.size - 1):
        g0, g1, g2 = up[i - 1:i + 2]
        if not (np.all(np.isfinite(up[i - 1:i + 2])) and g1 < g0 and g1 < g2):
            continue
        curve = g0 - 2 * g1 + g2
        if g1 - (g2 - g0) ** 2 / (8 * curve) > 0.25 * g1:
            continue  # the parabola through the three points stays clear of 0

        def f(x: float) -> float:
            e = _eig(p, np.array([x]))[0]
            return float(np.min(np.abs(e.real[e.imag > low]), initial=np.inf))

        best = minimize_scalar(f, bounds=(grid[i - 1], grid[i + 1]), method="bounded",
                               options={"xatol": 1e-12 * max(1.0, grid[i])})
        if best.fun <= 1e-9 * scale:
            e = _eig(p, np.array([best.x]))[0]
            out.append((float(e[np.argmin(np.where(e.imag > low, np.abs(e.real), np.inf))].imag),
                        float(best.x)))
    return out


def _sweep(p: rt._Problem, phi_end: float) -> list[tuple[float, float, float]]:
    """Return the crossings and touches ``(alpha, omega, phi)``, ``0 < phi <= phi_end``, sorted.

    Steps of ``pi / 32`` in the fastest phase; stops once no smaller ``alpha`` can remain
    (a crossing with ``alpha <= a`` has ``phi = omega alpha <= rho a``). Each point found is
    polished by Newton's method and kept if ``i omega`` is then an eigenvalue of ``M(phi)``.
    """
    h, scale, rho = math.pi / 32 / float(p.tau.max()), max(1.0, p.rho), p.rho
    found: list[tuple[float, float, float]] = []
    best, start, c_prev = math.inf, 0.0, int(_q1(_eig(p, np.zeros(1)))[0])
    while start < phi_end and start <= best * rho:
        grid = np.minimum(start + h * np.arange(-1, SWEEP_BATCH + 1), phi_end)
        ev = _eig(p, grid)  # one point before start: a touch there has neighbours both sides
        c = _q1(ev)
        c[1] = c_prev
        hits = [x for i in np.flatnonzero(np.diff(c[1:])) + 1 for x in
                _locate(p, grid[i], grid[i + 1], int(c[i]), int(c[i + 1]), scale)]
        for omega, phi in hits + _touches(p, grid, ev, scale):
            omega, phi = _polish(p.A0, p.Ak, p.tau, omega, phi)
            X = 1j * omega * np.eye(p.d) - p.A0 - rt._combine(np.exp(-1j * phi * p.tau), p.Ak)
            if (omega > OMEGA_RES * scale and phi > 0 and np.linalg.svd(X, compute_uv=False)[-1]
                    <= 1e-8 * scale and all(abs(phi - f[2]) > 1e-6 * max(1.0, phi) or
                                            abs(omega - f[1]) > 1e-6 * scale for f in found)):
                found.append((phi / omega, omega, phi))
                best = min(best, phi / omega)
        c_prev, start = int(c[-1]), float(grid[-1])
    return sorted(found)


def _sweep_plan(system: MultiAgentSystem | LinearDDE, d: np.ndarray, alpha_max: float | None
                ) -> tuple[float, float, float, float, str]:
    """Return the period, the end of the sweep, ``rho``, the seconds and a description.

    Nothing is built: ``rho`` is :func:`lessonlib.beyond.roots._rho_bound`. The sweep covers
    one period of commensurate ``d_k`` unless ``rho alpha_max`` is shorter (or, without a
    period, ``rho alpha_max``, default 100).
    """
    dim = system.d if isinstance(system, LinearDDE) else (system.N - 1) * system.n
    rho = max(rt._rho_bound(system, d), 1e-300)
    period = _period(np.unique(d[d > 0]))
    phi_end = min(period, 100.0 if alpha_max is None else alpha_max * rho)
    if alpha_max is None and math.isfinite(period):
        phi_end = period
    phases = phi_end * 32 / math.pi
    seconds = 1.3 * phases * (15 * dim ** 3 / _guard.FLOPS + 1e-5) + 2 * rt._count_seconds(
        dim, rho, phi_end / rho)
    return period, phi_end, rho, seconds, (
        f"delay_margin along this ray: a sweep of {phases:.3g} phases, each the eigenvalues of a "
        f"{dim} x {dim} matrix, then two counts of the roots")


def _along(system: MultiAgentSystem | LinearDDE, d: np.ndarray, unit: float,
           alpha_max: float | None) -> DelayMargin:
    """Return the margin along the ray ``d`` (``max d = 1``) from the sweep."""
    period, phi_end, rho, seconds, what = _sweep_plan(system, d, alpha_max)
    dim = system.d if isinstance(system, LinearDDE) else (system.N - 1) * system.n
    _guard.check(what, seconds, 16.0 * (SWEEP_BATCH + len(set(d)) + 2) * dim ** 2)
    p = rt._problem(system, d)  # one term per distinct d_k: the d_k play the delays
    if not p.tau.size:
        return DelayMargin(math.inf, NEVER, reason="no delayed term along this ray")
    found = _sweep(p, phi_end)
    if not found or (phi_end < period and found[0][0] > phi_end / rho):
        if phi_end >= period:
            return DelayMargin(math.inf, NEVER, reason=f"one full period (phi up to "
                               f"{num(period, 6)}) swept: no eigenvalue of M(phi) reaches the "
                               "imaginary axis at omega > 0, so no root does at any alpha")
        a = phi_end / rho
        return DelayMargin(a / unit, CAPPED, reason=f"no root reaches the imaginary axis for "
                           f"alpha <= {num(a / unit, 6)} (the sweep's end, alpha_max)")
    alpha, omega, _ = found[0]
    _guard.check("two counts of the roots at the margin", 2 * rt._count_seconds(
        p.d, p.rho, alpha))
    rate, size = _rate(p.A0, p.Ak, p.tau, alpha, omega)
    after = min([x[0] for x in found[1:]] + [math.inf])
    counts = _count_after(lambda a: rt._problem(system, a * d), alpha, after)
    return _at_axis(alpha, omega, rate, size, counts, unit, "", "")


def _direction(system: MultiAgentSystem | LinearDDE, direction: ArrayLike | None) -> np.ndarray:
    d = np.ones(system.r) if direction is None else per_edge("direction", direction, system.r)
    if not np.any(d > 0):
        raise ValueError(f"direction must have a positive entry; got {d.tolist()}")
    return d


def margin_seconds(system: Any, direction: ArrayLike | None = None,
                   alpha_max: float | None = None, method: str = "auto") -> tuple[float, float]:
    """Return the estimated seconds and bytes of :func:`delay_margin` (cheap: nothing built).

    The modes: one ``2 n^2`` generalised eigenvalue problem each. The sweep: its phases times
    one ``d x d`` eigenvalue problem, and two counts of the roots at the margin (estimated at
    ``alpha = phi_end / rho``; checked again at the margin found).

    Examples
    --------
    >>> import lessonlib as ll
    >>> seconds, nbytes = margin_seconds(ll.examples.repaired(), [1.0, 0.5, 0.2])
    >>> seconds < 5
    True
    """
    system = rt._dde(system)
    d = _direction(system, direction)
    if method != "sweep" and np.all(d == d[0]):
        n, count = (system.d, 1) if isinstance(system, LinearDDE) else (system.n, system.N - 1)
        return _mode_seconds(n, count), 0.0
    dim = system.d if isinstance(system, LinearDDE) else (system.N - 1) * system.n
    return (_sweep_plan(system, d / d.max(), None if alpha_max is None else
                        alpha_max * d.max())[3], 16.0 * (SWEEP_BATCH + len(set(d)) + 2) * dim ** 2)


def delay_margin(system: Any, direction: ArrayLike | None = None, *,
                 alpha_max: float | None = None, method: str = "auto") -> DelayMargin:
    r"""Return the exact delay margin along ``tau = alpha d`` for constant delays.

    The margin is ``alpha* = inf {alpha >= 0 : some root of eq. (7)'s det Delta(s) has
    Re s >= 0 at tau = alpha d}``: every ``alpha d`` with ``alpha < alpha*`` gives consensus.
    ``lmi.max_delay`` along the same ray can never exceed it.

    Parameters
    ----------
    system : MultiAgentSystem, examples.Example or LinearDDE
        The multi-agent system (its relative-state system) or a delay equation.
    direction : array_like, shape (r,), optional
        The ray ``d >= 0`` in Procedure 1 order, in its own units (``2 d`` halves the margin);
        default all ones: one uniform delay ``alpha``.
    alpha_max : float, optional
        End of the sweep along a ray whose ``d_k`` are not commensurate (default
        ``100 / (rho max_k d_k)``, ``rho = ||A0|| + sum_k ||A_k||``); a commensurate ray is
        swept over one whole period unless ``alpha_max`` is given and shorter. Not used by
        the modes, which are exact for every delay.
    method : {"auto", "modes", "sweep"}
        ``"modes"``: one uniform delay, mode by mode (:func:`uniform_delay_margin`), exact for
        every delay; ``"sweep"``: the phase sweep along the ray; ``"auto"`` takes the modes for
        a uniform direction.

    Returns
    -------
    DelayMargin
        A float with ``.kind``, ``.omega``, ``.rate`` and ``.reason``; ``inf`` only with a
        proof (``kind == "stable for every delay"``), ``alpha_max`` flagged ``.capped`` when
        no crossing was found before it, 0 when not stable without delay.

    Notes
    -----
    A root on the axis is confirmed by argument-principle counts just before (none may be
    unstable) and just past it (some unstable: "crosses"; none: "touches").
    The sweep sees a crossing where the number of eigenvalues of ``M(phi)`` in the open first
    quadrant changes, and a touch where an eigenvalue's ``|Re|`` has a minimum at 0; a root
    that enters and leaves the right half-plane within one step (``pi / 32``) is not seen.

    Examples
    --------
    ``x' = -x(t - tau)`` loses stability at ``tau = pi / 2`` (Hayes 1950):

    >>> import math
    >>> from lessonlib.dde import LinearDDE
    >>> m = delay_margin(LinearDDE([[0.0]], [[[-1.0]]]))
    >>> round(m / (math.pi / 2), 12), m.kind, round(m.omega, 12)
    (1.0, 'crosses', 1.0)
    """
    system = rt._dde(system)
    d = _direction(system, direction)
    unit = float(d.max())
    if alpha_max is not None:
        alpha_max = finite_scalar("alpha_max", alpha_max, minimum=0.0)
        if not math.isfinite(alpha_max * unit):
            raise ValueError(f"alpha_max * max(direction) = {alpha_max:g} * {unit:g} overflows")
    if method not in ("auto", "modes", "sweep"):
        raise ValueError(f"method must be 'auto', 'modes' or 'sweep'; got {method!r}")
    uniform = bool(np.all(d == d[0]))
    if method == "modes" and not uniform:
        raise ValueError(f"method='modes' needs a uniform direction (every d_k equal); got "
                         f"{d.tolist()}")
    if (a0 := _delay_free(system)) >= -1e-12:
        return DelayMargin(0.0, UNSTABLE, reason=f"spectral abscissa {num(a0)} (relative) >= 0 "
                           "at zero delay")
    if method == "modes" or (method == "auto" and uniform):
        m = uniform_delay_margin(system)
        return DelayMargin(float(m) / unit, m.kind, m.omega, m.rate * unit, m.reason)
    return _along(system, d / unit, unit, None if alpha_max is None else alpha_max * unit)


# ------------------------------------------------------------ the 2-D stable region
@dataclass(frozen=True)
class StableRegion:
    """Exact stability of constant delays on a grid of a 2-D slice ``(tau_k1, tau_k2)``.

    Attributes
    ----------
    k1, k2 : int
        The two 0-based edges (Procedure 1 order) that vary, as in ``lmi.region``.
    tau1, tau2 : numpy.ndarray
        Grid values of ``tau_k1`` (x axis) and ``tau_k2`` (y axis).
    others : numpy.ndarray
        The delays of every edge, with ``k1`` and ``k2`` at the last grid point.
    abscissa, tolerance : numpy.ndarray, shape (len(tau2), len(tau1))
        Spectral abscissa at ``(tau1[i], tau2[j])`` in ``[j, i]`` (``contour(tau1, tau2,
        abscissa, levels=[0])`` draws the exact boundary) and its accuracy.

    Examples
    --------
    >>> from lessonlib.dde import LinearDDE
    >>> R = stable_region(LinearDDE([[0.0]], [[[-1.0]], [[-1.0]]]), 0, 1, [0.1, 1.0], [0.1])
    >>> R.stable.tolist(), R.fraction
    ([[True, False]], 0.5)
    """

    k1: int
    k2: int
    tau1: np.ndarray
    tau2: np.ndarray
    others: np.ndarray
    abscissa: np.ndarray
    tolerance: np.ndarray

    @property
    def stable(self) -> np.ndarray:
        """Boolean grid: certainly stable, ``abscissa < -tolerance`` (consensus)."""
        return self.abscissa < -self.tolerance

    @property
    def marginal(self) -> np.ndarray:
        """Boolean grid: a root on the axis to within its accuracy (undecidable)."""
        return np.abs(self.abscissa) <= self.tolerance

    @property
    def fraction(self) -> float:
        """Share of the grid points that are stable."""
        return float(self.stable.mean())

    def __str__(self) -> str:
        return (f"exact stable region in (tau_{self.k1 + 1}, tau_{self.k2 + 1}) on a "
                f"{self.tau1.size} x {self.tau2.size} grid up to ({num(self.tau1.max())}, "
                f"{num(self.tau2.max())}): {100 * self.fraction:.1f}% of points stable")


def stable_region(system: Any, k1: int, k2: int, tau1: ArrayLike, tau2: ArrayLike,
                  others: ArrayLike = 0.0) -> StableRegion:
    """Return the spectral abscissa of eq. (7) on the grid ``tau1 x tau2`` of edges ``k1, k2``.

    Parameters
    ----------
    system : MultiAgentSystem, examples.Example or LinearDDE
        As in :func:`lessonlib.beyond.roots.characteristic_roots`.
    k1, k2 : int
        The two delays that vary, 0-based in Procedure 1 order, as in ``lmi.region``.
    tau1, tau2 : array_like, 1-D
        Grid values ``>= 0`` of ``tau_k1`` and ``tau_k2``.
    others : float or array_like, shape (r,)
        The other delays, held fixed (entries ``k1`` and ``k2`` are ignored).

    Returns
    -------
    StableRegion
        Its ``.stable`` is the exact stable set on the grid, to overlay on ``lmi.region``.
        The grid is estimated first (points times the roots at its largest delays).

    Examples
    --------
    >>> import lessonlib as ll
    >>> R = stable_region(ll.examples.repaired(), 0, 1, [0.0, 0.3], [0.0, 0.3])
    >>> bool(R.stable.all())
    True
    """
    system = rt._dde(system)
    k1, k2 = (integer(name, k, 0, system.r - 1) for name, k in (("k1", k1), ("k2", k2)))
    if k1 == k2:
        raise ValueError(f"k1 and k2 must be two different edges; got {k1} twice")
    grids = []
    for name, t in (("tau1", tau1), ("tau2", tau2)):
        t = np.atleast_1d(real_array(name, t))
        if t.ndim != 1 or t.size == 0 or np.any(t < 0):
            raise ValueError(f"{name} must be a non-empty 1-D array of delays >= 0")
        grids.append(t)
    tau = rt._delays(system, others, "others").copy()
    tau[k1], tau[k2] = grids[0].max(), grids[1].max()
    seconds, nbytes, _ = rt._estimate(system, tau, 1)
    _guard.check(f"stable_region on {grids[0].size * grids[1].size} grid points",
                 seconds * grids[0].size * grids[1].size, nbytes)
    out = np.empty((2, grids[1].size, grids[0].size))
    for j, b in enumerate(grids[1]):
        for i, a in enumerate(grids[0]):
            tau[k1], tau[k2] = a, b
            roots = rt.characteristic_roots(system, tau, 1)
            out[:, j, i] = roots.abscissa, roots.tolerance
    return StableRegion(k1, k2, grids[0], grids[1], tau, out[0], out[1])


__all__ = ["Crossing", "DelayMargin", "StableRegion", "delay_margin", "margin_seconds",
           "single_delay_crossings", "stable_region", "uniform_delay_margin"]
