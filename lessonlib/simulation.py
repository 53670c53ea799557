"""What the agents do: the delayed network of eq. (6), simulated to fourth order.

:func:`simulate` integrates eq. (6) for agent 1 and Lemma 1's ``z_i = x_1 - x_{i+1}`` (eqs. (7),
(23)), so the consensus error is resolved to rounding even when the states grow;
:func:`simulate_dde` takes any :class:`lessonlib.dde.LinearDDE`. Both step by
:func:`method_of_steps` on a grid through the breakpoints, so the order stays 4 (the step
chosen, shortened or iterated: ``.notes`` says which; ``docs/methods.md``, section 2).
"""

from __future__ import annotations

import math
from collections import namedtuple
from collections.abc import Callable, Sequence
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from . import _guard
from ._format import num
from ._validate import as_system, finite_scalar, real_array
from .dde import LinearDDE
from .delays import Profile, _evaluate, _profiles
from .system import MultiAgentSystem
from .verdict import Verdict

#: The slider demos' fixed step: error below ``1e-6 max(1, max |x|)`` over 20 s on
#: :mod:`lessonlib.examples` (``benchmarks/simulation.py``), as for the default step.
DEMO_DT = 0.015
_DT_FACTOR = 0.15  #: The default step is ``DT_FACTOR / rho``, ``rho`` a bound on the rates.
#: A run stops when ``max |state|`` passes ``SIZE_CAP max(1, max |x0|)``, or overflows.
_SIZE_CAP = 1e200
#: Jumps of ``x^(m)``, ``m <= MAX_ORDER``, go on the grid (at most MAX_BREAKPOINTS); a step
#: reading its own interval iterates up to MAX_SWEEPS times; zero delays on at most DENSE
#: states fold into the undelayed matrix.
MAX_ORDER, MAX_BREAKPOINTS, MAX_SWEEPS, DENSE = 3, 50_000, 60, 32
#: The verdict judges the last TAIL of a run in at most WINDOWS windows, decides on a change by
#: DECIDE_FACTOR, and counts the peaks and troughs of the error that stand out by DEPTH.
TAIL, WINDOWS, DECIDE_FACTOR, DEPTH = 0.5, 8, 2.0, 1.5
# term ``q`` adds ``M[q] x_j[q](t - tau_k[q](t))`` to block ``i[q]``; sorted by ``i``.
_Terms = namedtuple("_Terms", "i j k M")


def method_of_steps(A: np.ndarray, C: Any, j: np.ndarray, k: np.ndarray, s: np.ndarray,
                    t: np.ndarray, X: np.ndarray, R: np.ndarray, L: np.ndarray,
                    past: Callable[[np.ndarray, np.ndarray], Any],
                    blocks: Sequence[tuple[int, int, bool]], cap: float = math.inf) -> int:
    """Integrate ``x_p'(t) = A x_p(t) + sum_{q: i_q = p} M_q x_{j_q}(t - tau_{k_q}(t))`` by RK4.

    Blocks ``x_p``: ``x_1, z_1, ..., z_{N-1}`` (eq. (6)), each with dynamics ``A``; lookup
    ``q`` reads block ``j[q]`` through delay ``k[q]``; sparse ``C`` puts each ``M`` at block
    (its ``i``, its lookup). ``s[m - b0, :, k]``: ``t - tau_k(t)`` at ``t_m``, ``t_m + h/2``,
    ``t_{m+1}``. ``X``, ``R``, ``L`` (``x``, ``x'(t_m+)``, ``x'(t_m-)``; ``(len(t), P, n)``)
    are filled in place; ``past(times, p)``: block ``p[q]`` at ``times[q] <= 0``. ``blocks``:
    ``(b, e, False)`` reads ``x`` only up to ``t_b``; ``(b, b + 1, True)`` reads itself,
    iterated. Returns the last point computed (early if ``max |x|`` passed ``cap``).

    Examples
    --------
    ``x' = -x(t - 1)`` with ``x = 1`` in the past is ``x = 1 - t`` on ``[0, 1]``:

    >>> t = np.linspace(0.0, 1.0, 11)
    >>> s = np.stack([t[:-1], (t[:-1] + t[1:]) / 2, t[1:]], axis=1)[..., None] - 1.0
    >>> X, R, L, one = np.ones((11, 1, 1)), np.zeros((11, 1, 1)), np.zeros((11, 1, 1)), [0]
    >>> method_of_steps(np.zeros((1, 1)), -np.eye(1), one, one, s, t, X, R, L,
    ...                 lambda times, p: np.ones((times.size, 1)), [(0, 10, False)])
    10
    >>> bool(np.allclose(X[:, 0, 0], 1 - t))
    True
    """
    P, n = X.shape[1:]
    b0, e0 = blocks[0][0], blocks[-1][1]  # the steps advanced by this call

    def rk4(x, g0, g1, g2, h):  # one RK4 step of x' = x A^T + g(t); g0, g1, g2 at t, t+h/2, t+h
        k1 = x @ A.T + g0
        k2 = (x + h / 2 * k1) @ A.T + g1
        k3 = (x + h / 2 * k2) @ A.T + g1
        k4 = (x + h * k3) @ A.T + g2
        return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    # RK4 is linear in x and in the three g's: x_{m+1} = x_m F0 + g0 F1 + g1 F2 + g2 F3, with
    # each F the RK4 step of the identity in its slot and 0 in the others, for each step length
    hs, kind = np.unique(t[b0 + 1:e0 + 1] - t[b0:e0], return_inverse=True)
    one, nil, hs = np.eye(n), np.zeros((n, n)), hs[:, None, None]
    F = [rk4(*(one if q == slot else nil for q in range(4)), hs) for slot in range(4)]
    # where each term reads: t - tau_k(t) lies in [t_m, t_{m+1}], at theta in [0, 1]
    m = np.clip(np.searchsorted(t, s) - 1, 0, t.size - 2)
    hm = t[m + 1] - t[m]
    th = (s - t[m]) / hm
    w = [c[..., k, None] for c in ((1 + 2 * th) * (1 - th) ** 2, th**2 * (3 - 2 * th),
                                   th * (1 - th) ** 2 * hm, -(th**2) * (1 - th) * hm)]
    at = m[..., k] * P + j  # the row of X.reshape(-1, n) holding x_j(t_m), per term
    before = s[..., k] < 0  # in the past; the last stage, t_{m+1}-, sees x(0-) at s = 0
    before[:, 2] |= s[:, 2, k] == 0
    for b, e, reads_itself in blocks:
        r = slice(b - b0, e - b0)
        X[b + 1:e + 1] = X[b]  # a first guess, for a step that reads itself
        for _ in range(MAX_SWEEPS if reads_itself else 1):
            near = [Y.reshape(-1, n).take(at[r] + shift, axis=0)  # the cubic Hermite
                    for Y, shift in ((X, 0), (X, P), (R, 0), (L, P))]  # interpolant's data
            xd = w[0][r] * near[0] + w[1][r] * near[1] + w[2][r] * near[2] + w[3][r] * near[3]
            if before[r].any():
                xd[before[r]] = past(s[r][..., k][before[r]],
                                     np.broadcast_to(j, xd.shape[:-1])[before[r]])
            # g_p(t), the delayed terms into block p, at the three stages of each step
            g = (C @ xd.reshape(3 * (e - b), -1).T).T.reshape(e - b, 3, P, n)
            c = g[:, 0] @ F[1][kind[r]] + g[:, 1] @ F[2][kind[r]] + g[:, 2] @ F[3][kind[r]]
            guess = X[e].copy()
            for step in range(b, e):  # the one loop over steps
                X[step + 1] = X[step] @ F[0][kind[step - b0]] + c[step - b]
            R[b:e] = X[b:e] @ A.T + g[:, 0]
            L[b + 1:e + 1] = X[b + 1:e + 1] @ A.T + g[:, 2]
            if not reads_itself or np.abs(X[e] - guess).max() <= 1e-15 * np.abs(X[e]).max():
                break  # a step that reads itself stops when its sweeps agree
        if not np.abs(X[e]).max() <= cap:  # diverged: stop, the run is an answer
            return e
    return e0


def _network_terms(system: MultiAgentSystem) -> tuple[_Terms, _Terms]:
    """Eq. (6) in the blocks ``(x_1, z_1, ..., z_{N-1})``, ``z_p = x_1 - x_{p+1}`` (eq. (23)).

    Edge ``(i, j)`` adds ``a BK (x_j - x_i) = a BK (z_i - z_j)`` (``z_0 = 0``) to agent ``i``:
    into ``z_i`` if ``i > 0``; into ``x_1``, and so into every ``z``, if ``i = 0``.
    """
    (i, j), a, N = np.array(system.edges, dtype=int).reshape(-1, 2).T, system.edge_weights, system.N
    k, lead = np.arange(system.r), i == 0
    both = ~lead & (j != 0)
    dst = np.concatenate((np.tile(np.arange(N), lead.sum()), i[~lead], i[both]))
    src = np.concatenate((np.repeat(j[lead], N), i[~lead], j[both]))
    kk = np.concatenate((np.repeat(k[lead], N), k[~lead], k[both]))
    coef = np.concatenate((-np.repeat(a[lead], N), -a[~lead], a[both]))
    order, agents = np.argsort(dst, kind="stable"), np.append(i, i)  # and eq. (6)'s own terms:
    return (_Terms(dst[order], src[order], kk[order], coef[order, None, None] * system.BK),
            _Terms(agents, np.append(j, i), np.append(k, k), None))  # they carry the kinks


def _fold(A: np.ndarray, terms: _Terms, P: int, zero: np.ndarray) -> tuple[np.ndarray, _Terms]:
    """Write the state as one block and add the zero-delay terms to its undelayed matrix."""
    nb, r = A.shape[0], zero.size
    A1, Mk = np.kron(np.eye(P), A), np.zeros((r, P * nb, P * nb))
    for i, j, k, M in zip(*terms, strict=True):
        (A1[None] if zero[k] else Mk[k:k + 1])[:, i * nb:(i + 1) * nb, j * nb:(j + 1) * nb] += M
    keep = np.flatnonzero(~zero & np.any(Mk != 0, axis=(1, 2)))
    return A1, _Terms(np.zeros(keep.size, int), np.zeros(keep.size, int), keep, Mk[keep])


def _breakpoints(profiles: Sequence[Profile], terms: _Terms, start: np.ndarray,
                 t_end: float) -> tuple[np.ndarray, bool]:
    """Return the times in ``(0, t_end)`` where ``x'``, ``x''`` or ``x'''`` of a block jumps.

    A jump of ``x^(m)`` of block ``j`` at ``b`` makes ``x^(m+1)`` of block ``i`` jump when
    ``xi - tau_k(xi) = b``, for each term ``(i, j, k)``; so do the kinks of ``tau_k``. At
    ``t = 0`` ``x^(start[p])`` jumps (``x'``; ``x`` if the history ends off ``x0``).
    """
    i, j, k = terms.i, terms.j, terms.k
    lowest: dict[tuple[int, float], int] = {}

    def add(blocks: Any, times: Any, orders: Any) -> list[tuple[int, float, int]]:
        new = []
        for p, b, o in zip(np.asarray(blocks).tolist(), np.asarray(times).tolist(),
                           np.asarray(orders).tolist(), strict=True):
            if o <= MAX_ORDER and b < t_end and lowest.get((p, round(b, 12)), 9) > o:
                lowest[(p, round(b, 12))] = o
                new.append((p, b, o))
        return new

    front = add(np.arange(start.size), np.zeros(start.size), start)
    for kk in np.unique(k):
        times, orders = profiles[kk].kinks(t_end)
        dst = np.unique(i[k == kk])
        front += add(np.repeat(dst, times.size), np.tile(times, dst.size),
                     np.tile(orders + 1, dst.size))
    while front and len(lowest) <= MAX_BREAKPOINTS:
        p, b, o = (np.array(v) for v in zip(*front, strict=True))
        p, b, o = p[o < MAX_ORDER], b[o < MAX_ORDER], o[o < MAX_ORDER]
        front = []
        for kk in np.unique(k):
            q = np.flatnonzero(k == kk)
            pt, qt = np.nonzero(p[:, None] == j[q][None, :])
            if pt.size:
                u, inv = np.unique(b[pt], return_inverse=True)
                front += add(i[q][qt], profiles[kk].arrival(u)[inv], o[pt] + 1)
    times = np.unique([b for _, b in lowest])
    return times[times > 0], len(lowest) > MAX_BREAKPOINTS


def _grid(breaks: np.ndarray, t_end: float, dt: float) -> np.ndarray:
    """Return the grid through 0, the breakpoints and ``t_end``, equal steps ``<= dt`` between."""
    pts = np.unique(np.concatenate(([0.0], breaks, [t_end])))
    pts = pts[np.concatenate(([True], np.diff(pts) > 1e-10 * max(1.0, t_end)))]
    pts[-1] = t_end
    m = np.maximum(1, np.ceil(np.diff(pts) / dt - 1e-9)).astype(int)
    iv = np.repeat(np.arange(m.size), m)
    pos = np.arange(iv.size) - np.repeat(np.cumsum(m) - m, m)
    return np.append(pts[iv] + pos * (np.diff(pts) / m)[iv], t_end)


def _blocks(s: np.ndarray, t: np.ndarray, b0: int) -> list[tuple[int, int, bool]]:
    """Cut steps ``b0...`` into blocks that read only the past before them, or that iterate."""
    reach = np.maximum.accumulate(s[:, 1:].max(axis=(1, 2), initial=-np.inf))  # read by step <= m
    limit = t[b0:b0 + reach.size] + 1e-12 * max(1.0, t[-1])
    ends = np.minimum(np.searchsorted(reach, limit, side="right"), np.arange(reach.size) + 256)
    out, b = [], 0  # 256 steps at most: the size cap is checked after each block
    while b < reach.size:
        itself = bool(reach[b] > limit[b])
        out.append((b0 + b, b0 + (b + 1 if itself else int(ends[b])), itself))
        b = out[-1][1] - b0
    return out


# one equation with its checked inputs, solved at any step by _solve: y0, the blocks at t = 0
# (P, n); past(times), the blocks before (len, P, n), or None for constant; start, the lowest
# derivative of each block that jumps at t = 0; marks, the terms whose blocks carry the
# breakpoints (eq. (6)'s agents); rho, a bound on the rates
_Problem = namedtuple("_Problem", "A terms profiles y0 past start marks t_end rho what system",
                      defaults=[None])


def _step(pb: _Problem, terms: _Terms, dt: float | None, notes: list) -> tuple[float, bool]:
    """Return the step (shortened to the smallest delay?) and whether some steps iterate."""
    used = [pb.profiles[k] for k in np.unique(terms.k)]
    if dt is None:
        dt = min([_DT_FACTOR / pb.rho if pb.rho > 0 else math.inf, pb.t_end / 10]
                 + [p.timescale / 8 for p in used])
        notes.append(f"dt = {dt:.3g} chosen automatically")
    lo = min([p.tau_min for p in used if p.tau_min > 0], default=math.inf)
    if dt > lo:
        notes.append(f"dt = {dt:.3g} is longer than the smallest delay {lo:.3g}: " + (
            f"shortened to {lo:.3g}" if dt <= 4 * lo else "the steps that read their own "
            "interval are solved by iteration"))
        dt = lo if dt <= 4 * lo else dt
    if vanish := any(p.tau_min <= 0 for p in used):
        notes.append("a delay reaches 0: the steps that read their own interval iterate")
    return dt, dt > lo or vanish


def _solve(pb: _Problem, dt: float | None) -> dict[str, Any]:
    """Fold zero delays, choose the step, check the cost, lay the grid, and step."""
    A, terms, marks, (P, nb), notes = pb.A, pb.terms, pb.marks, pb.y0.shape, []
    zero = np.array([p.taubar == 0 for p in pb.profiles], dtype=bool)
    if zero[terms.k].any() and P * nb <= max(DENSE, nb):
        A, terms = _fold(A, terms, P, zero)
        marks = terms
    (dt, iterates), n, r = _step(pb, terms, dt, notes), A.shape[0], len(pb.profiles)
    reads, read = np.unique(np.stack((terms.j, terms.k)), axis=1, return_inverse=True)
    T = reads.shape[1]  # terms that read the same block through the same delay share a lookup
    jumps = [p for p in pb.profiles if type(p).left is not Profile.left]  # restart per jump
    steps = pb.t_end / dt + sum(pb.t_end / p.timescale for p in jumps)
    _guard.check(f"{pb.what} ({steps:.3g} steps of dt = {dt:.3g} for {pb.y0.size} states)",
                 seconds=steps * (2.5e-5 + 3e-7 * T * n) * (1 + 9 * iterates) + 1e-3 * r
                 + 1e-9 * n**3 * min(steps, 10 * r * r + 1), nbytes=24 * steps * (pb.y0.size + r))
    start = pb.start if n == nb else pb.start.min(keepdims=True)
    breaks, cut = _breakpoints(pb.profiles, marks, start, pb.t_end)
    if cut:
        notes.append(f"breakpoint tracking stopped at {MAX_BREAKPOINTS}: the order may drop")
    t = _grid(breaks, pb.t_end, dt)
    y0 = pb.y0.reshape(-1, n)
    past = ((lambda u, p: y0[p]) if pb.past is None else
            (lambda u, p: pb.past(u).reshape(u.size, *y0.shape)[np.arange(u.size), p]))
    from scipy.sparse import bsr_array  # slow to import: only when needed

    C = bsr_array((terms.M, read.ravel(), np.searchsorted(terms.i, np.arange(len(y0) + 1))),
                  shape=(y0.size, T * n)).tocsr()
    X, R, L = (np.zeros((t.size, *y0.shape)) for _ in range(3))
    X[0], cap, last, iterated = y0, _SIZE_CAP * max(1.0, float(np.abs(y0).max())), 0, 0
    width = max(1, 1_000_000 // (3 * T * (n + 6) + 4 * n * n + 3 * r))  # steps per call
    with np.errstate(over="ignore", invalid="ignore"):
        for b in range(0, t.size - 1, width):  # in chunks: the memory stays steps x N x n
            ts = t[b:b + width + 1]
            s = np.stack([at[:, None] - _evaluate(pb.profiles, at, left) for at, left in (
                (ts[:-1], False), ((ts[:-1] + ts[1:]) / 2, False), (ts[1:], True))], axis=1)
            blocks = _blocks(s[:, :, np.unique(terms.k)], t, b)
            iterated += sum(it for *_, it in blocks)
            last = method_of_steps(A, C, *reads, s, t, X, R, L, past, blocks, cap)
            if last < b + ts.size - 1:
                break
    keep = int(np.all(np.isfinite(X[:last + 1].reshape(last + 1, -1)), axis=1).cumprod().sum())
    stop = "" if keep == t.size else "overflow" if keep <= last else "size cap"
    if stop:
        notes.append(f"stopped at t = {t[keep - 1]:.4g} of {pb.t_end:g}: " + (
            "the state overflowed" if stop == "overflow" else f"max |x| passed {cap:.3g}"))
    X, R, L = (Y[:keep].reshape(keep, P, nb) for Y in (X, R, L))
    return {"t": t[:keep], "dt": dt, "notes": notes, "breakpoints": breaks, "stop_reason": stop,
            "stopped": bool(stop), "iterated": iterated, "_X": X, "_R": R, "_L": L}


class _DDETrajectory:
    """A simulated :class:`lessonlib.dde.LinearDDE`: ``.t`` and ``.x``, shape (len(t), d).

    Also ``.delays`` (``tau_k`` on ``.t``), ``.at(times)``, ``.notes``, ``.dt``,
    ``.breakpoints``, ``.iterated`` (the steps iterated), ``.stopped`` and ``.stop_reason``.

    Examples
    --------
    ``x' = -x(t - 1)`` with ``x = 1`` in the past: ``x(2) = -1/2`` (exact, to rounding):

    >>> run = simulate_dde(LinearDDE([[0.0]], [[[-1.0]]]), [1.0], [1.0], 3.0, dt=0.1)
    >>> run.x.shape, round(float(run.at(2.0)[0]), 10), run.stopped
    ((31, 1), -0.5, False)
    """

    def __init__(self, problem: _Problem, sol: dict[str, Any]) -> None:
        self._problem, self.profiles = problem, problem.profiles
        vars(self).update(sol)

    _x = staticmethod(lambda y: y.reshape(*y.shape[:-2], -1))  # the state from the blocks

    @cached_property
    def x(self) -> np.ndarray:
        """The state on the grid."""
        return self._x(self._X)

    @cached_property
    def delays(self) -> np.ndarray:
        """``tau_k(t)`` on the grid, shape (len(t), r)."""
        return _evaluate(self.profiles, self.t)

    def at(self, times: ArrayLike) -> np.ndarray:
        """Return the state at any ``times`` of the run (cubic-Hermite dense output, O(h^4))."""
        u, t = real_array("times", times), self.t
        if u.size and not (0 <= u.min() and u.max() <= t[-1]):
            raise ValueError(f"times must lie in [0, {t[-1]:g}], the simulated interval")
        m = np.clip(np.searchsorted(t, u.ravel()) - 1, 0, max(t.size - 2, 0))
        m1 = np.minimum(m + 1, t.size - 1)  # m1 = m: a run stopped at t = 0
        h = (t[m1] - t[m])[:, None, None]
        th = (u.ravel() - t[m])[:, None, None] / np.where(h > 0, h, 1.0)
        y = ((1 + 2 * th) * (1 - th) ** 2 * self._X[m] + th**2 * (3 - 2 * th) * self._X[m1]
             + th * (1 - th) ** 2 * h * self._R[m] - th**2 * (1 - th) * h * self._L[m1])
        return self._x(y).reshape(*u.shape, *self.x.shape[1:])

    def estimate_error(self) -> float:
        """Return Richardson's ``max |x_dt - x_{dt/2}| 16 / 15`` on the grid (a rerun at dt/2)."""
        fine = type(self)(self._problem, _solve(self._problem, self.dt / 2))
        ts = self.t[self.t <= fine.t[-1]]
        return float(np.abs(self.at(ts) - fine.at(ts)).max()) * 16 / 15

    def __repr__(self) -> str:
        return (f"{type(self).__name__}(t in [0, {num(self.t[-1])}], {self.t.size - 1} steps, "
                f"dt = {num(self.dt, 3)}{', stopped: ' * self.stopped}{self.stop_reason})")


def _relative(y: np.ndarray) -> np.ndarray:
    """``(x_1, x_1 - x_2, ..., x_1 - x_N)`` (eq. (23), ``x_1`` kept): its own inverse."""
    return np.concatenate((y[..., :1, :], y[..., :1, :] - y[..., 1:, :]), axis=-2)


class Trajectory(_DDETrajectory):
    """A simulated network: ``.x`` (len(t), N, n), ``.z``, ``.delays``, the consensus error.

    Examples
    --------
    The repaired example with the delays of the paper's Figure 1:

    >>> from lessonlib import examples
    >>> ex = examples.repaired()
    >>> tr = simulate(ex.system, ex.sim_delays, examples.X0, 20.0, dt=DEMO_DT)
    >>> tr.x.shape, tr.z.shape, tr.delays.shape  # z: Lemma 1's relative states, eq. (23)
    ((1335, 3, 2), (1335, 2, 2), (1335, 3))
    >>> tr.verdict().status, bool(tr.consensus_error[-1] < 1e-4 * tr.consensus_error[0])
    ('converging', True)
    """

    system = property(lambda self: self._problem.system, doc="The simulated system.")
    _x = staticmethod(_relative)

    @cached_property
    def z(self) -> np.ndarray:
        """Lemma 1's ``z_i = x_1 - x_{i+1}`` (eq. (23)), shape (len(t), N - 1, n)."""
        return self._X[:, 1:]

    @cached_property
    def consensus_error(self) -> np.ndarray:
        """``e(t) = max_i ||x_1(t) - x_{i+1}(t)||_2`` (0 for one agent), shape (len(t),)."""
        big = np.abs(self.z).max(axis=-1, keepdims=True, initial=0.0)
        norms = big[..., 0] * np.sqrt(((self.z / np.where(big > 0, big, 1)) ** 2).sum(-1))
        return norms.max(axis=-1, initial=0.0)

    def verdict(self) -> Verdict:
        """Judge the trend of ``e(t)``: converging, diverging or undecided (consensus_verdict)."""
        return consensus_verdict(self.t, self.consensus_error, self.stop_reason)


def consensus_verdict(t: ArrayLike, error: ArrayLike, stopped: str = "") -> Verdict:
    """Judge a consensus error ``e(t)``: "converging", "diverging" or "undecided".

    A line fitted to the log of the largest ``e`` in each window of the last :data:`TAIL` of
    the run (windows at least as long as the oscillation found, or :data:`WINDOWS` shorter
    ones under a stricter test) gives the rate; a change by less than :data:`DECIDE_FACTOR`, or
    a rate within two standard errors of 0, is "undecided"; a run that ``stopped`` early is
    never "converging" (``docs/methods.md``, "The verdict").

    Examples
    --------
    A slow decay under a slow oscillation, and an oscillation alone:

    >>> t = np.linspace(0.0, 200.0, 4001)
    >>> v = consensus_verdict(t, np.exp(-0.05 * t) * np.abs(np.cos(0.3 * t)))
    >>> v.status, round(v.evidence["rate"], 2)
    ('converging', -0.05)
    >>> consensus_verdict(t, 1 + 0.1 * np.sin(t)).status
    'undecided'
    """
    t, e = real_array("t", t), real_array("error", error)  # finite: runs stop before inf
    if t.ndim != 1 or e.shape != t.shape or t.size < 2 or not np.all(np.diff(t) > 0):
        raise ValueError(f"t, error must be 1-D, t increasing; got {t.shape}, {e.shape}")
    ev = {"rate": math.nan, "uncertainty": math.nan, "window": math.nan, "stopped": stopped}

    def say(status: str, sentence: str) -> Verdict:
        holds = {"converging": True, "diverging": False}.get(status)  # None: undecided
        return Verdict(status, holds, sentence, ev, subject="consensus error")

    if not e.max() > 0:
        return say("converging", "the agents start and stay in consensus (e = 0)")
    if e[-1] < 1e-250 * e.max() and not stopped:
        return say("converging", f"the error fell by more than 1e250, to {num(e[-1])}")
    from scipy.signal import find_peaks  # slow to import: only when needed

    log_e = np.log(np.maximum(e, 1e-300))
    found = [find_peaks(sign * log_e, prominence=math.log(DEPTH)) for sign in (1, -1)]
    turns = np.sort(np.concatenate([f[0] for f in found]))  # the peaks and troughs that count
    depth = float(np.concatenate([f[1]["prominences"] for f in found]).max(initial=0.0))
    period = 2 * float(np.diff(t[turns]).max()) if turns.size > 1 else 0.0
    t0 = t[-1] - TAIL * (t[-1] - t[0])
    tt, ee = t[t >= t0], log_e[t >= t0]
    span = tt[-1] - tt[0]
    m = min(WINDOWS, int(span / period)) if period else WINDOWS
    # windows shorter than the oscillation: it may bias the fit by its depth, so demand more
    margin, m = (0.0, m) if m >= 3 else (2 * depth, WINDOWS)
    which = np.clip(np.searchsorted(np.linspace(tt[0], tt[-1], m + 1), tt, "right") - 1, 0, m - 1)
    env = np.full(m, -np.inf)
    np.maximum.at(env, which, ee)
    centres = tt[0] + (np.arange(m) + 0.5) * span / m
    rate, icpt = np.polyfit(centres, env, 1)
    res = env - (rate * centres + icpt)
    se = math.sqrt(res @ res / (m - 2) / ((centres - centres.mean()) ** 2).sum())
    ev.update(rate=float(rate), uncertainty=se, window=span / m, oscillation=period,
              depth=math.exp(depth))
    change = (f"the largest error over windows of {num(span / m)} changes by a factor "
              f"{num(math.exp(rate * span), 3)} over t in [{num(t0)}, {num(t[-1])}] (rate "
              f"{num(rate)} +- {num(2 * se, 2)} per unit time)")
    decided = abs(rate) * span >= math.log(DECIDE_FACTOR) + margin and abs(rate) > 2 * se
    if stopped:
        grew = decided and rate > 0
        return say("diverging" if grew else "undecided", f"the run stopped early ({stopped}) at "
                   f"t = {num(t[-1])}; " + change + ("" if grew else ": not growing, undecided"))
    if not decided:
        return say("undecided", change + ": too little to decide either way" + (
            f" under an oscillation of period up to {num(period)} and depth a factor "
            f"{num(math.exp(depth), 3)}" if margin else "") + "; simulate longer")
    return say("converging" if rate < 0 else "diverging", change)


def _problem(delays: Any, labels: Sequence[str], x0: ArrayLike, shape: tuple[int, ...],
             t_end: float, dt: float | None, history: Any,
             to_blocks: Callable[[np.ndarray], np.ndarray], **model: Any
             ) -> tuple[_Problem, float | None]:
    """Check the delays, ``x0``, the history, ``t_end`` and ``dt``; pose them in the blocks."""
    profiles = _profiles(delays, len(labels))
    _evaluate(profiles, [0.0])  # a profile that raises says so here, named
    for label, p in zip(labels, profiles, strict=True):
        if p.tau_min < 0 or p.rate_bound >= 1:
            raise ValueError(f"{label}: the method of steps and Theorem 1 need tau >= 0 and sup "
                             f"tau'(t) < 1; got {p.tau_min:g} and {p.rate_bound:g}")
    x0 = real_array("x0", x0)
    if x0.shape != shape:
        raise ValueError(f"x0 must have shape {shape}; got {x0.shape}")
    t_end = finite_scalar("t_end", t_end, minimum=0)
    dt = None if dt is None else finite_scalar("dt", dt, minimum=0)
    y0, past = to_blocks(x0), None
    start = np.ones(len(y0), dtype=int)
    if history is not None:
        if not callable(history):
            raise ValueError(f"history must be a callable of t <= 0 returning shape {shape}")

        def one(u: float) -> np.ndarray:
            try:
                v = np.asarray(history(u), dtype=float)
            except Exception as exc:
                raise ValueError(f"history({u:g}) failed: {type(exc).__name__}: {exc}") from exc
            if v.shape != shape or not np.all(np.isfinite(v)):
                raise ValueError(f"history(t) must be finite, of shape {shape}; at {u:g}: {v}")
            return v

        def past(times: np.ndarray) -> np.ndarray:
            u, inv = np.unique(times, return_inverse=True)
            return to_blocks(np.array([one(float(v)) for v in u]))[inv.ravel()]

        jumps = np.abs(one(0.0) - x0).reshape(len(y0), -1) > 1e-12 * max(1, abs(x0).max())
        start = np.where(np.any(jumps, axis=1), 0, 1)
    return _Problem(profiles=profiles, y0=y0, past=past, start=start, t_end=t_end, **model), dt


def simulate(system: MultiAgentSystem, delays: Sequence[Any], x0: ArrayLike, t_end: float,
             dt: float | None = None, history: Callable[[float], ArrayLike] | None = None
             ) -> Trajectory:
    """Simulate the network, eq. (6): ``x' = (I kron A) x - sum_k (L_k kron BK) x(t - tau_k(t))``.

    Parameters
    ----------
    system : MultiAgentSystem
        Agents, gain and graph (an :class:`lessonlib.examples.Example` gives its ``.system``).
    delays : sequence
        One delay per edge in Procedure 1 order (``system.edges``): numbers (constant, zero
        allowed) or :mod:`lessonlib.delays` profiles, with ``tau' < 1``.
    x0, history : array_like, callable
        The agents' states at ``t = 0``, shape (N, n), and ``history(t)`` for ``t <= 0``
        (constant ``x0`` by default).
    t_end, dt : float
        The end time, ``> 0`` (the grid ends exactly there), and the largest step (by default
        ``DT_FACTOR / rho``, ``rho`` a bound on the rates).

    Examples
    --------
    The repaired gain reaches consensus with the delays of Figure 1; the gain as printed does
    not (not even without delay):

    >>> from lessonlib import examples
    >>> [simulate(ex, ex.sim_delays, examples.X0, 20.0, dt=DEMO_DT).verdict().status
    ...  for ex in (examples.repaired(), examples.paper())]
    ['converging', 'diverging']
    """
    system = as_system(system)
    terms, agents = _network_terms(system)
    rho = float(np.linalg.norm(system.A, 2) + 2 * np.linalg.norm(system.BK, 2)
                * system.adjacency.sum(axis=1).max())
    pb, dt = _problem(delays, [f"delay of edge k = {k + 1} (agent {i + 1} listens to agent "
                               f"{j + 1})" for k, (i, j) in enumerate(system.edges)],
                      x0, (system.N, system.n), t_end, dt, history, _relative, A=system.A,
                      terms=terms, marks=agents, rho=rho, what="simulate", system=system)
    return Trajectory(pb, _solve(pb, dt))


def simulate_dde(dde: LinearDDE, delays: Sequence[Any], x0: ArrayLike, t_end: float,
                 dt: float | None = None, history: Callable[[float], ArrayLike] | None = None
                 ) -> _DDETrajectory:
    """Simulate ``x'(t) = A0 x(t) + sum_k A_k x(t - tau_k(t))`` (any LinearDDE) like simulate.

    ``x0`` and ``history(t)`` have shape ``(d,)``: e.g. ``system.relative_system``, eq. (7).

    Examples
    --------
    Lemma 1 in a simulation: eq. (7) on its own gives the network's relative states:

    >>> from lessonlib import examples
    >>> ex = examples.repaired()
    >>> net = simulate(ex, ex.sim_delays, examples.X0, 10.0, dt=DEMO_DT)
    >>> rel = simulate_dde(ex.system.relative_system, ex.sim_delays, net.z[0].ravel(), 10.0,
    ...                    dt=DEMO_DT)
    >>> bool(np.allclose(rel.x, net.z.reshape(len(net.t), -1), rtol=0, atol=1e-12))
    True
    """
    if not isinstance(dde, LinearDDE):
        raise ValueError(f"dde must be a LinearDDE; got {type(dde).__name__}")
    terms = _Terms(np.zeros(dde.r, int), np.zeros(dde.r, int), np.arange(dde.r), dde.Ak)
    rho = np.linalg.norm(dde.A0, 2) + np.linalg.norm(dde.Ak, 2, axis=(1, 2)).sum()
    pb, dt = _problem(delays, [f"delay {k + 1}" for k in range(dde.r)], x0, (dde.d,), t_end, dt,
                      history, lambda x: x[..., None, :], A=dde.A0, terms=terms, marks=terms,
                      rho=float(rho), what="simulate_dde")
    return _DDETrajectory(pb, _solve(pb, dt))
