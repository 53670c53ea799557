"""The method of steps: classical RK4 with a cubic-Hermite history, for linear delay equations.

The equation is written in blocks (an agent's state, for the network)::

    x_p'(t) = A x_p(t) + sum_{terms t with dst[t] = p} M[t] x_{src[t]}(t - tau_{delay[t]}(t))

which covers eq. (6) (block = agent, two terms per edge
``k = (i, j)``: ``-a_ij BK x_i`` and ``+a_ij BK x_j``, both at ``t - tau_k``) and any
:class:`lessonlib.dde.LinearDDE` (one block, ``M[k] = A_k``). See :class:`Coupling`.

Method (``docs/methods.md``, section 2):

* The step grid contains every breakpoint (:mod:`lessonlib._steps.breakpoints`) and otherwise
  steps of at most ``dt``.
* Within a step ``[t_n, t_n + h]`` the delayed values at the RK4 stage times ``t_n``,
  ``t_n + h/2`` and ``t_n + h`` come from the cubic Hermite interpolant of the stored
  ``x`` and ``x'`` (one-sided derivatives: ``x'(t_n+)`` and ``x'(t_{n+1}-)``), or from
  the past for arguments ``<= 0``. With those values known, classical RK4 on the linear
  ODE ``x' = A x + g(t)`` is exactly the linear map
  ``x_{n+1} = P(hA) x_n + Q_1 g(t_n) + Q_2 g(t_n + h/2) + (h/6) g(t_n + h)``
  (:func:`rk4_maps`).
* Every step whose delayed arguments all lie before ``t_b`` can be advanced as soon as
  ``x`` is known up to ``t_b``: consecutive such steps form a *block*. The delayed terms
  of a whole block are evaluated at once, vectorised over stages and terms, and only
  the one-matrix recurrence above runs step by step.
* A step with a delayed argument inside itself (a delay shorter than the step) is
  solved by fixed-point iteration on its end value (the Hermite interpolant of the step
  itself supplies those values).
* Edges with a delay that is identically zero are folded into the undelayed matrix
  when the state is small (``d <= DENSE_LIMIT``); otherwise they go through the iteration.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..delays import DelayProfile, evaluate
from .breakpoints import Breakpoints, find_breakpoints

#: Largest state dimension for which zero-delay terms are folded into a dense matrix.
DENSE_LIMIT = 32
#: Default step: ``dt = DT_FACTOR / rho`` with ``rho`` the coupling scale of :func:`choose_dt`.
DT_FACTOR = 0.15
#: At most this many default steps per delay time scale (``timescale / DT_TIMESCALE``).
DT_TIMESCALE = 8.0
#: A step longer than the smallest delay is shortened to it when that costs at most this factor.
SHORTEN_MAX = 4.0
#: Fixed-point iterations allowed for a step that contains its own delayed arguments.
MAX_ITER = 50

Past = Callable[[np.ndarray], np.ndarray]
#: ``measure(X)`` for states ``X`` of shape ``(L, P, nb)``: the size the cap applies to, ``(L,)``.
Measure = Callable[[np.ndarray], np.ndarray]
#: ``progress(fraction, text)``: called after each chunk of steps (a long run shows progress).
Progress = Callable[[float, str], None]


@dataclass(frozen=True)
class Coupling:
    """A linear delay equation in block form (see the module docstring).

    Term ``t`` adds ``coef[t] * mats[mat[t]] @ x_{src[t]}(t - tau_{delay[t]}(t))`` to block
    ``dst[t]``. Terms that share a matrix (all edges of the network share ``BK``) are summed
    with their scalar weights before the matrix is applied once.

    Parameters
    ----------
    A : numpy.ndarray, shape (nb, nb)
        The undelayed dynamics of each block (``x' = (I_P kron A) x + ...``).
    blocks : int
        Number of blocks ``P``.
    src, dst, delay, mat : numpy.ndarray of int, shape (T,)
        For each term: the block it reads, the block it writes, its delay index and its
        matrix index.
    coef : numpy.ndarray, shape (T,)
        Scalar weight of each term.
    mats : numpy.ndarray, shape (G, nb, nb)
        The distinct matrices.
    """

    A: np.ndarray
    blocks: int
    src: np.ndarray
    dst: np.ndarray
    delay: np.ndarray
    coef: np.ndarray
    mat: np.ndarray
    mats: np.ndarray

    @property
    def nb(self) -> int:
        """Size of a block."""
        return self.A.shape[0]

    @property
    def d(self) -> int:
        """Dimension of the whole state."""
        return self.blocks * self.nb

    def term_matrix(self, t: int) -> np.ndarray:
        """Return the matrix ``coef[t] * mats[mat[t]]`` of term ``t``."""
        return self.coef[t] * self.mats[self.mat[t]]

    def scale(self) -> float:
        """Return ``rho = ||A||_2 + max_p sum_{dst[t] = p} ||M_t||_2``, a bound on the rates."""
        if self.src.size == 0:
            return float(np.linalg.norm(self.A, 2))
        norms = np.abs(self.coef) * np.linalg.norm(self.mats, ord=2, axis=(1, 2))[self.mat]
        into = np.bincount(self.dst, weights=norms, minlength=self.blocks)
        return float(np.linalg.norm(self.A, 2) + into.max())

    @classmethod
    def from_matrices(cls, A0: np.ndarray, Ak: np.ndarray) -> Coupling:
        """Return the one-block form of ``x' = A0 x + sum_k Ak[k] x(t - tau_k)``."""
        Ak = np.asarray(Ak, dtype=float)
        keep = np.flatnonzero([np.any(Ak[k] != 0) for k in range(Ak.shape[0])])
        zeros = np.zeros(keep.size, dtype=int)
        return cls(np.asarray(A0, dtype=float), 1, zeros, zeros.copy(), keep,
                   np.ones(keep.size), np.arange(keep.size), Ak[keep])


def rk4_maps(A: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return ``P, Q1, Q2`` of classical RK4 on ``x' = A x + g(t)`` for each step ``h``.

    With ``k1 = A x + g1``, ``k2 = A(x + h k1/2) + g2``, ``k3 = A(x + h k2/2) + g2``,
    ``k4 = A(x + h k3) + g4`` (``g2`` is ``g`` at the midpoint, used by both middle stages)
    and ``x+ = x + h (k1 + 2 k2 + 2 k3 + k4)/6``, expanding gives
    ``x+ = P x + Q1 g1 + Q2 g2 + (h/6) g4`` with (``H = hA``)::

        P  = I + H + H^2/2 + H^3/6 + H^4/24
        Q1 = h/6 (I + H + H^2/2 + H^3/4)
        Q2 = h/6 (4I + 2H + H^2/2)

    Returns arrays of shape ``(len(h), s, s)``.
    """
    h = np.asarray(h, dtype=float).reshape(-1, 1, 1)
    eye = np.eye(A.shape[0])
    H = h * A
    H2 = H @ H
    H3 = H2 @ H
    P = eye + H + H2 / 2 + H3 / 6 + (H3 @ H) / 24
    Q1 = h / 6 * (eye + H + H2 / 2 + H3 / 4)
    Q2 = h / 6 * (4 * eye + 2 * H + H2 / 2)
    return P, Q1, Q2


def choose_dt(coupling: Coupling, profiles: Sequence[DelayProfile], t_end: float) -> float:
    """Return the default step ``min(DT_FACTOR / rho, timescale / DT_TIMESCALE, t_end / 10)``.

    ``rho`` is :meth:`Coupling.scale` and ``timescale`` the shortest time scale of the
    delays in use. RK4's error per unit time scales like ``(h rho)^4``; the benchmark
    (``benchmarks/simulation.py``) prints the errors this choice gives.
    """
    used = {int(k) for k in coupling.delay}
    rho = coupling.scale()
    dt = DT_FACTOR / rho if rho > 0 else math.inf
    ts = [profiles[k].timescale for k in used]
    if ts:
        dt = min(dt, min(ts) / DT_TIMESCALE)
    return float(min(dt, t_end / 10))


@dataclass
class Solution:
    """What :func:`integrate` returns (the front ends wrap it).

    ``X`` holds the state, ``right`` and ``left`` the right and left derivatives at the grid
    points (they differ only where ``x'`` jumps), all of shape ``(len(t), P, nb)``.
    """

    t: np.ndarray
    X: np.ndarray
    right: np.ndarray
    left: np.ndarray
    dt: float
    breakpoints: Breakpoints
    notes: list[str] = field(default_factory=list)
    stopped: bool = False
    iterated_steps: int = 0
    unconverged_steps: int = 0
    #: Why the run ended before ``t_end``: ``"size cap"`` (the measured size exceeded the cap),
    #: ``"growth guard"`` (``max |x|`` passed the guard against overflow) or ``"not finite"``
    #: (the state overflowed; the points from the first non-finite one on are dropped).
    stop_reason: str = ""


def build_grid(breaks: np.ndarray, t_end: float, dt: float) -> tuple[np.ndarray, np.ndarray,
                                                                       np.ndarray]:
    """Return the grid through ``0``, the breakpoints and ``t_end`` with steps ``<= dt``.

    Breakpoints closer than ``1e-10 max(1, t_end)`` are merged. Returns the grid ``t``, the
    interval index of each step and the step ``h`` of each interval (each interval between
    consecutive breakpoints is cut into equal steps).
    """
    pts = np.concatenate(([0.0], np.asarray(breaks, dtype=float), [t_end]))
    pts = np.unique(pts)
    gap = 1e-10 * max(1.0, t_end)
    keep = np.concatenate(([True], np.diff(pts) > gap))
    pts = pts[keep]
    if pts[-1] != t_end:  # the last kept point may be within gap of t_end
        pts[-1] = t_end
    lengths = np.diff(pts)
    m = np.maximum(1, np.ceil(lengths / dt - 1e-9)).astype(int)
    h = lengths / m
    iv = np.repeat(np.arange(m.size), m)
    first = np.concatenate(([0], np.cumsum(m)[:-1]))
    pos = np.arange(iv.size) - first[iv]
    t = np.concatenate((pts[iv] + pos * h[iv], [t_end]))
    return t, iv, h


@dataclass
class _Chunk:
    """Everything about steps c0..c1-1 that does not depend on the solution."""

    c0: int
    segments: list[tuple[int, int, bool]]  # (b, e, iterate): blocks and self-reading steps
    j: np.ndarray  # (L, 3, rd) interval of each delayed argument
    w: np.ndarray  # (4, L, 3, rd) Hermite weights of X[j], X[j+1], right[j], left[j+1]
    g_past: np.ndarray | None  # (L, 3, P, nb) contribution of the past, if any


class _Integrator:
    """State of one integration; see :func:`integrate`."""

    def __init__(self, coupling: Coupling, profiles: Sequence[DelayProfile], X0: np.ndarray,
                 t: np.ndarray, iv: np.ndarray, h: np.ndarray, past: Past | None,
                 size_cap: float, notes: list[str], measure: Measure | None = None,
                 guard: float = math.inf, progress: Progress | None = None) -> None:
        self.coupling = coupling
        self.t = t
        self.interval = iv  # the interval between breakpoints of each step
        self.step = h  # the step length of each interval
        self.past = past
        self.size_cap = size_cap
        self.measure = measure  # the size a run is judged by (default max |x|)
        self.guard = guard  # a max |x| beyond which the run stops (growth guard)
        self.progress = progress
        self.reason = ""  # which limit stopped the run, if one did
        P, nb, r = coupling.blocks, coupling.nb, len(profiles)
        self.P, self.nb = P, nb
        self.n_steps = t.size - 1

        # zero-delay terms folded into a dense undelayed matrix when the state is small
        zero_edge = np.array([p.is_zero for p in profiles], dtype=bool)
        zero_term = zero_edge[coupling.delay] if coupling.delay.size else np.zeros(0, bool)
        if zero_term.any() and coupling.d <= DENSE_LIMIT:
            Au = np.kron(np.eye(P), coupling.A)
            for tt in np.flatnonzero(zero_term):
                d_, s_ = coupling.dst[tt], coupling.src[tt]
                Au[d_ * nb:(d_ + 1) * nb, s_ * nb:(s_ + 1) * nb] += coupling.term_matrix(tt)
            self.layout = (1, coupling.d)
            live = np.flatnonzero(~zero_term)
        else:
            Au = coupling.A
            self.layout = (P, nb)
            live = np.arange(coupling.delay.size)
            if zero_term.any():
                notes.append("zero delays on a large state are handled by iterating each step")
        self.undelayed_T = np.ascontiguousarray(Au.T)
        self.undelayed = Au

        # live terms grouped by matrix, then by the block they write (segmented sums)
        order = live[np.lexsort((coupling.dst[live], coupling.mat[live]))]
        self.edges = np.unique(coupling.delay[order])  # delays read by the live terms
        col = np.full(r, -1)
        col[self.edges] = np.arange(self.edges.size)
        self.n_read = self.edges.size  # how many delays the live terms read
        # per live term: its delay's column among the delays read, its source block, weight
        self.term_delay = col[coupling.delay[order]]
        self.term_source = coupling.src[order]
        self.term_weight = coupling.coef[order]
        self.groups = []
        mats = coupling.mat[order]
        for gm in np.unique(mats):
            g0, g1 = np.searchsorted(mats, gm), np.searchsorted(mats, gm, side="right")
            udst, starts = np.unique(coupling.dst[order][g0:g1], return_index=True)
            self.groups.append((g0, g1, starts, udst, np.ascontiguousarray(coupling.mats[gm].T)))

        self.profiles = tuple(profiles)
        self.used = [profiles[k] for k in self.edges]  # the delays the terms read

        # RK4 maps x+ = P x + Q1 g1 + Q2 g2 + (h/6) g4 of every interval, transposed
        maps = rk4_maps(Au, h)
        self.map_x, self.map_g1, self.map_g2 = (np.ascontiguousarray(M.transpose(0, 2, 1))
                                                for M in maps)

        n1 = self.n_steps + 1
        self.X = np.zeros((n1, P, nb))
        self.right = np.zeros((n1, P, nb))  # right derivatives x'(t_n+)
        self.left = np.zeros((n1, P, nb))  # left derivatives x'(t_n-): they differ at jumps
        self.X[0] = X0
        self.x_start = X0
        self.iterated = 0
        self.unconverged = 0

    # ----------------------------------------------------------- per-chunk setup
    def _args(self, c0: int, c1: int) -> np.ndarray:
        """Delayed arguments ``s = t - tau(t)`` at the three stages of steps c0..c1-1.

        Stage 0 uses ``tau(t_n)``, stage 1 ``tau(t_n + h/2)``, stage 2 the left limit
        ``tau(t_{n+1}-)`` (the step integrates the piece of the solution inside it).
        """
        t, h = self.t, self.step[self.interval[c0:c1]]
        t0, t2 = t[c0:c1], t[c0 + 1:c1 + 1]
        t1 = t0 + h / 2
        S = np.empty((c1 - c0, 3, self.n_read))
        if self.n_read:
            S[:, 0] = t0[:, None] - evaluate(self.used, t0)
            S[:, 1] = t1[:, None] - evaluate(self.used, t1)
            S[:, 2] = t2[:, None] - evaluate(self.used, t2, left=True)
        return S

    def _prepare(self, c0: int, c1: int) -> _Chunk:
        """Cut steps c0..c1-1 into blocks and self-reading steps; precompute the lookups."""
        t = self.t
        L = c1 - c0
        S = self._args(c0, c1)
        if self.n_read:
            need = np.maximum.accumulate(S[:, 1:, :].max(axis=(1, 2)))
        else:
            need = np.full(L, -np.inf)
        segments = []
        hi = np.empty((L, 3), dtype=int)
        n = c0
        while n < c1:
            limit = t[n] + 1e-12 * max(1.0, abs(t[n]))
            if need[n - c0] > limit:  # reads its own interval: iterate
                segments.append((n, n + 1, True))
                hi[n - c0] = (n, n + 1, n + 1)
                n += 1
            else:
                e = min(c1, c0 + int(np.searchsorted(need, limit, side="right")))
                segments.append((n, e, False))
                hi[n - c0:e - c0] = n
                n = e
        j = np.searchsorted(t, S, side="left") - 1
        np.minimum(j, hi[:, :, None] - 1, out=j)
        np.maximum(j, 0, out=j)
        hj = t[j + 1] - t[j]
        with np.errstate(over="ignore", invalid="ignore"):  # arguments in the past: zeroed below
            th = (S - t[j]) / hj
            th2 = th * th
            th3 = th2 * th
            w = np.empty((4, *S.shape))
            w[0] = 2 * th3 - 3 * th2 + 1  # X[j]
            w[1] = 1 - w[0]  # X[j+1]
            w[2] = (th3 - 2 * th2 + th) * hj  # right[j]
            w[3] = (th3 - th2) * hj  # left[j+1]
        before = S < 0
        before[:, 2] |= S[:, 2] <= 0
        g_past = None
        if before.any():
            w[:, before] = 0.0
            rows = before.any(axis=2)
            g_past = np.zeros((L, 3, self.P, self.nb))
            g_past[rows] = self._past_terms(S[rows], before[rows])
        return _Chunk(c0, segments, j, w, g_past)

    def _past_terms(self, s: np.ndarray, before: np.ndarray) -> np.ndarray:
        """Return the delayed terms' share from arguments in the past, shape (R, P, nb)."""
        c, q = self.term_delay, self.term_source
        mask = before[:, c]
        xd = np.zeros((s.shape[0], c.size, self.nb))
        blocks = np.broadcast_to(q, mask.shape)[mask]
        if self.past is None:
            xd[mask] = self.x_start[blocks]
        else:
            times, inv = np.unique(s[:, c][mask], return_inverse=True)
            xd[mask] = self.past(times)[inv.ravel(), blocks]
        return self._reduce(xd * self.term_weight[:, None])

    # --------------------------------------------------------------- the terms
    def _reduce(self, xd: np.ndarray) -> np.ndarray:
        """``g_p = sum_{dst[t] = p} mats[mat[t]] xd_t`` for weighted values ``xd`` (R, T, nb)."""
        g = np.zeros((xd.shape[0], self.P, self.nb))
        for g0, g1, starts, udst, matT in self.groups:
            red = np.add.reduceat(xd[:, g0:g1], starts, axis=1)
            g[:, udst] += red @ matT
        return g

    def _gather(self, j: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Delayed terms from the stored solution for lookups ``j`` (R, rd), weights (4, R, rd)."""
        c = self.term_delay
        base = j[:, c] * self.P + self.term_source
        X2 = self.X.reshape(-1, self.nb)
        coef = self.term_weight
        xd = (w[0][:, c] * coef)[..., None] * np.take(X2, base, axis=0)
        xd += (w[1][:, c] * coef)[..., None] * np.take(X2, base + self.P, axis=0)
        right, left = self.right.reshape(-1, self.nb), self.left.reshape(-1, self.nb)
        xd += (w[2][:, c] * coef)[..., None] * np.take(right, base, axis=0)
        xd += (w[3][:, c] * coef)[..., None] * np.take(left, base + self.P, axis=0)
        return self._reduce(xd)

    def _terms(self, ch: _Chunk, rows: slice, stages: slice) -> np.ndarray:
        """Delayed terms at the given steps and stages, shape (steps, stages, P, nb)."""
        j = ch.j[rows, stages]
        shape = j.shape[:2]
        if self.n_read == 0:
            return np.zeros((*shape, self.P, self.nb))
        g = self._gather(j.reshape(-1, self.n_read),
                         ch.w[:, rows, stages].reshape(4, -1, self.n_read))
        g = g.reshape(*shape, self.P, self.nb)
        if ch.g_past is not None:
            g += ch.g_past[rows, stages]
        return g

    # -------------------------------------------------------------------- steps
    def _block(self, ch: _Chunk, b: int, e: int) -> None:
        """Advance steps b..e-1, whose delayed arguments all lie at or before ``t_b``."""
        L = e - b
        Pu, su = self.layout
        rows = slice(b - ch.c0, e - ch.c0)
        g = self._terms(ch, rows, slice(0, 3)).reshape(L, 3, Pu, su)
        ivs = self.interval[b:e]
        map_x = self.map_x[ivs]
        C = (g[:, 0] @ self.map_g1[ivs] + g[:, 1] @ self.map_g2[ivs]
             + g[:, 2] * (self.step[ivs] / 6)[:, None, None])
        X = self.X.reshape(-1, Pu, su)
        for i in range(L):
            n = b + i
            np.matmul(X[n], map_x[i], out=X[n + 1])
            X[n + 1] += C[i]
        right = self.right.reshape(-1, Pu, su)
        left = self.left.reshape(-1, Pu, su)
        right[b:e] = X[b:e] @ self.undelayed_T + g[:, 0]
        left[b + 1:e + 1] = X[b + 1:e + 1] @ self.undelayed_T + g[:, 2]

    def _iterate(self, ch: _Chunk, n: int) -> None:
        """Advance step n, which reads its own interval: fixed-point iteration on ``x_{n+1}``."""
        self.iterated += 1
        Pu, su = self.layout
        X = self.X.reshape(-1, Pu, su)
        right = self.right.reshape(-1, Pu, su)
        left = self.left.reshape(-1, Pu, su)
        i = self.interval[n]
        map_x, map_g1, map_g2 = self.map_x[i:i + 1], self.map_g1[i:i + 1], self.map_g2[i:i + 1]
        h = self.step[i]
        row = slice(n - ch.c0, n - ch.c0 + 1)
        g0 = self._terms(ch, row, slice(0, 1)).reshape(Pu, su)
        right[n] = X[n] @ self.undelayed_T + g0
        X[n + 1] = X[n] + h * right[n]  # predictor
        left[n + 1] = right[n]
        base = X[n] @ map_x[0] + g0 @ map_g1[0]
        for _ in range(MAX_ITER):
            g12 = self._terms(ch, row, slice(1, 3)).reshape(2, Pu, su)
            new = base + g12[0] @ map_g2[0] + g12[1] * (h / 6)
            delta = float(np.abs(new - X[n + 1]).max())
            X[n + 1] = new
            left[n + 1] = new @ self.undelayed_T + g12[1]
            if delta <= 1e-14 * float(np.abs(new).max()) or delta == 0.0:
                break
        else:
            self.unconverged += 1

    def _exceeds(self, a: int, e: int) -> int | None:
        """Index of the last point to keep when a point in a..e breaks a limit, else None.

        A point that is not finite is dropped (the run ends at the point before it); a
        point whose measure exceeds the size cap, or whose ``max |x|`` passes the growth
        guard, is kept as the last point. :attr:`reason` says which limit.
        """
        X = self.X[a:e + 1]
        big = np.abs(X).reshape(e + 1 - a, -1).max(axis=1)
        finite = np.isfinite(big)
        size = big if self.measure is None else self.measure(X)
        over_cap = ~(size <= self.size_cap) & finite
        over_guard = big > self.guard
        broken = np.flatnonzero(~finite | over_cap | over_guard)
        if broken.size == 0:
            return None
        i = int(broken[0])
        if not finite[i]:
            self.reason = "not finite"
            return a + i - 1
        self.reason = "size cap" if over_cap[i] else "growth guard"
        return a + i

    def run(self) -> int:
        """Integrate to the end or to a limit; return the index of the last point to keep."""
        n_steps = self.n_steps
        chunk = int(np.clip(200_000 // max(1, 3 * self.n_read), 16, 4096))
        su = self.layout[1]
        chunk = max(1, min(chunk, 2_000_000 // (3 * su * su)))
        c0 = 0
        while c0 < n_steps:
            c1 = min(n_steps, c0 + chunk)
            ch = self._prepare(c0, c1)
            for b, e, iterate in ch.segments:
                with np.errstate(over="ignore", invalid="ignore"):  # overflow is detected below
                    if iterate:
                        self._iterate(ch, b)
                    else:
                        self._block(ch, b, e)
                stop = self._exceeds(b + 1, e)
                if stop is not None:
                    return stop
            c0 = c1
            if self.progress is not None:
                self.progress(c1 / n_steps, f"t = {self.t[c1]:.4g} of {self.t[-1]:.4g}")
        return n_steps


def integrate(
    coupling: Coupling,
    profiles: Sequence[DelayProfile],
    X0: np.ndarray,
    t_end: float,
    dt: float | None = None,
    past: Past | None = None,
    start_orders: np.ndarray | None = None,
    size_cap: float = math.inf,
    track_breakpoints: bool = True,
    measure: Measure | None = None,
    guard: float = math.inf,
    progress: Progress | None = None,
) -> Solution:
    """Integrate a :class:`Coupling` from ``t = 0`` to ``t_end`` (inputs already validated).

    Parameters
    ----------
    coupling : Coupling
        The equation.
    profiles : sequence of DelayProfile
        One per delay index, with ``rate_bound < 1``.
    X0 : numpy.ndarray, shape (P, nb)
        The state at ``t = 0``.
    t_end : float
        End time (``> 0``).
    dt : float, optional
        Largest step; :func:`choose_dt` when omitted. A step longer than the smallest
        positive delay is shortened to it when that at most multiplies the work by
        :data:`SHORTEN_MAX`; otherwise the steps that read their own interval iterate.
    past : callable, optional
        ``past(times)`` for an array of times ``<= 0`` returns shape ``(len, P, nb)``;
        the past is constant ``X0`` when omitted.
    start_orders : numpy.ndarray of int, shape (P,), optional
        Lowest derivative of each block that jumps at ``t = 0`` (``1`` by default; ``0``
        where the past does not end at ``X0``).
    size_cap : float
        Stop when ``measure(x)`` (default ``max |x|``) exceeds it (a diverging run is a
        result, not a crash).
    track_breakpoints : bool
        Put the breakpoints on the grid (default). ``False`` shows what they are for: with
        time-varying delays the observed order then falls to about 2.
    measure : callable, optional
        What the size cap limits (the network's consensus error, say); ``max |x|`` by default.
    guard : float
        Stop when ``max |x|`` exceeds it, whatever ``measure`` says (far below overflow).
        A state that overflows anyway is cut before its first non-finite point.
    progress : callable, optional
        ``progress(fraction, text)``, called after each chunk of steps.
    """
    notes: list[str] = []
    if dt is None:
        dt = choose_dt(coupling, profiles, t_end)
        notes.append(f"dt = {dt:.3g} chosen automatically")
    used = sorted({int(k) for k in coupling.delay})
    positive = [profiles[k].tau_min for k in used if profiles[k].tau_min > 0]
    vanishing = [k + 1 for k in used if profiles[k].tau_min <= 0 and not profiles[k].is_zero]
    if positive and dt > min(positive):
        tau_lo = min(positive)
        if dt <= SHORTEN_MAX * tau_lo:
            notes.append(f"dt = {dt:.3g} is longer than the smallest delay {tau_lo:.3g}: "
                         f"shortened to {tau_lo:.3g}")
            dt = tau_lo
        else:
            notes.append(f"dt = {dt:.3g} is longer than the smallest delay {tau_lo:.3g}: steps "
                         "that read their own interval are solved by iteration")
    if vanishing:
        notes.append(f"delays {vanishing} reach zero: steps that read their own interval are "
                     "solved by iteration")
    if start_orders is None:
        start_orders = np.ones(coupling.blocks, dtype=int)
    if track_breakpoints:
        bps = find_breakpoints(profiles, coupling.src, coupling.dst, coupling.delay,
                               start_orders, t_end)
    else:
        bps = Breakpoints(np.zeros(0), {}, False)
        notes.append("breakpoints not tracked: the order of accuracy drops below 4")
    if bps.truncated:
        notes.append(f"breakpoint tracking stopped at {bps.times.size} breakpoints; the order "
                     "of accuracy may drop below 4")
    if any(p.estimated for p in profiles):
        notes.append("kinks of sampled delay callables are unknown and not on the grid")
    t, iv, h = build_grid(bps.times, t_end, dt)
    run = _Integrator(coupling, profiles, X0, t, iv, h, past, size_cap, notes, measure, guard,
                      progress)
    last = run.run()
    stopped = last < t.size - 1
    if stopped:
        size = float(np.abs(run.X[last]).max())
        what = "max |x|" if measure is None else "the measured size"
        value = size if measure is None else float(measure(run.X[last:last + 1])[0])
        if run.reason == "size cap":
            notes.append(f"stopped at t = {t[last]:.4g} of {t_end:.4g}: {what} = {value:.3g} "
                         f"exceeded the size cap {size_cap:.3g} (a diverging run)")
        elif run.reason == "growth guard":
            notes.append(f"stopped at t = {t[last]:.4g} of {t_end:.4g}: max |x| = {size:.3g} "
                         f"passed the growth guard {guard:.3g} (floating-point overflow ahead)")
        else:
            notes.append(f"stopped at t = {t[last]:.4g} of {t_end:.4g}: the state overflowed "
                         "to inf or NaN just after (the points from there on are dropped)")
    if run.iterated:
        notes.append(f"{run.iterated} of {t.size - 1} steps iterated (delay shorter than the "
                     "step)")
    if run.unconverged:
        notes.append(f"{run.unconverged} iterated steps did not converge in {MAX_ITER} "
                     "iterations: reduce dt")
    k = last + 1
    return Solution(t[:k], run.X[:k], run.right[:k], run.left[:k], float(dt), bps,
                    notes, stopped, run.iterated, run.unconverged,
                    run.reason if stopped else "")
