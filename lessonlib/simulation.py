"""What the agents actually do: the delayed network, simulated to fourth order.

:func:`simulate` integrates eq. (6) in lessonlib's sign convention::

    x'(t) = (I_N kron A) x(t) - sum_k (L_k kron BK) x(t - tau_k(t))

with one delay ``tau_k(t)`` per edge ``k = (i, j)`` in Procedure 1 order. Since
``(L_k kron BK) x = a_ij e_i kron BK (x_i - x_j)``, edge ``k`` adds
``a_ij BK (x_j - x_i)(t - tau_k(t))`` to agent ``i`` alone: the simulation stores the
agents' states, not a dense ``Nn x Nn`` product per edge, so memory grows like
``steps * N * n``. :func:`simulate_dde` integrates any :class:`lessonlib.dde.LinearDDE`
(for instance ``system.relative_system``, eq. (7)) with the same method
(:mod:`lessonlib._steps.method_of_steps`: classical RK4, cubic-Hermite history, breakpoints on the
grid so the order stays 4 with time-varying delays).

Accuracy: ``dt=None`` takes the step of :func:`lessonlib._steps.method_of_steps.choose_dt`
(``0.15 / rho`` at most), which kept the error below ``1e-6 max(1, max |x|)`` on every
problem of ``benchmarks/simulation.py``;
:data:`DEMO_DT` is a fixed, cheaper step for the 3-agent examples (slider demos), and
:meth:`Trajectory.estimate_error` measures the error of any run (Richardson, one rerun).

The result carries the consensus error ``e(t) = max_i ||x_1(t) - x_{i+1}(t)||_2`` (the
largest Lemma 1 relative state, eq. (23)) and :meth:`Trajectory.verdict`, which reads
the trend of ``e`` on the tail of the run (see :func:`consensus_verdict`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from . import lemma1
from ._arrays import positive_scalar, real_array
from ._format import num
from ._steps.method_of_steps import Coupling, Solution, integrate
from .dde import LinearDDE
from .delays import DelayProfile, as_profiles, evaluate
from .system import MultiAgentSystem

#: Default size cap: stop when ``max |x|`` exceeds ``SIZE_CAP * max(1, max |x0|)``.
SIZE_CAP = 1e10
#: A fixed step for interactive demos on the paper's 3-agent examples (sliders): over 20 s,
#: with the delays of Figure 1, sinusoidal delays or none, on all three readings of
#: :mod:`lessonlib.examples`, the error is at most ``1e-6 max(1, max |x|)`` (measured:
#: <= 5.3e-7, against dt = 1e-3) and a run takes about 20 ms (``benchmarks/simulation.py``).
DEMO_DT = 0.015
#: Verdict: fraction of the run (at the end) whose error envelope is fitted.
TAIL = 1.0 / 3.0
#: Verdict: number of windows of the tail; the envelope is the maximum of ``e`` in each.
WINDOWS = 8
#: Verdict: the envelope must change by at least this factor over the tail to decide.
DECIDE_FACTOR = 2.0
#: Verdict: errors below ``FLOOR * max e`` count as rounding noise (consensus reached).
FLOOR = 1e-12

History = Callable[[float], ArrayLike]


# ---------------------------------------------------------------------------- verdict
@dataclass(frozen=True)
class Verdict:
    """How the consensus error behaves at the end of a run.

    Attributes
    ----------
    status : str
        ``"converging"``, ``"diverging"`` or ``"undecided"``.
    rate : float
        Fitted exponential rate ``alpha`` of the error envelope, ``e ~ exp(alpha t)``
        (1 / time unit); NaN when there was nothing to fit.
    reason : str
        A sentence with the numbers behind the status.
    """

    status: str
    rate: float
    reason: str

    def __str__(self) -> str:
        return f"{self.status} (rate {num(self.rate)} per unit time): {self.reason}"


def consensus_verdict(t: ArrayLike, error: ArrayLike, stopped: bool = False,
                      tail: float = TAIL) -> Verdict:
    """Classify a consensus error ``e(t)`` as converging, diverging or undecided.

    The tail (the last ``tail`` fraction of the run) is cut into :data:`WINDOWS` windows;
    the envelope is ``max e`` in each, and ``log(envelope)`` is fitted by a straight line
    (least squares), whose slope is the rate ``alpha``. Over the tail of length ``T`` the
    envelope changes by ``exp(alpha T)``: at least :data:`DECIDE_FACTOR` up is
    "diverging", at least that factor down is "converging", anything else "undecided"
    (simulate longer). Errors below ``FLOOR * max e`` are rounding noise: a tail entirely
    at that floor is "converging". A run stopped at the size cap is "diverging".
    """
    t = np.asarray(t, dtype=float)
    e = np.asarray(error, dtype=float)
    if t.ndim != 1 or e.shape != t.shape or t.size < 2:
        raise ValueError(f"t and error must be 1-D of the same length >= 2; got {t.shape} and "
                         f"{e.shape}")
    emax = float(e.max())
    if emax == 0:
        return Verdict("converging", math.nan, "the agents start and stay in consensus (e = 0)")
    t0 = t[-1] - tail * (t[-1] - t[0])
    edges = np.linspace(t0, t[-1], WINDOWS + 1)
    which = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, WINDOWS - 1)
    inside = t >= t0
    env = np.full(WINDOWS, np.nan)
    np.fmax.at(env, which[inside], e[inside])
    centres = 0.5 * (edges[1:] + edges[:-1])
    floor = FLOOR * emax
    ok = np.isfinite(env) & (env > floor)
    span = t[-1] - t0
    if not ok.any():
        return Verdict("converging", math.nan,
                       f"the error is at the rounding floor (below {num(floor)}) on the last "
                       f"{num(span)} time units")
    if ok.sum() < 3:
        rate = math.nan
    else:
        rate = float(np.polyfit(centres[ok], np.log(env[ok]), 1)[0])
    if stopped:
        return Verdict("diverging", rate, f"the run grew past the size cap at t = {num(t[-1])} "
                                          f"(max error {num(emax)})")
    if not math.isfinite(rate):
        return Verdict("undecided", rate, "too few windows above the rounding floor to fit a rate")
    factor = math.exp(rate * span)
    change = (f"the error envelope changes by a factor {num(factor, 3)} over the last "
              f"{num(span)} time units (rate {num(rate)})")
    if factor >= DECIDE_FACTOR:
        return Verdict("diverging", rate, change)
    if factor <= 1.0 / DECIDE_FACTOR:
        return Verdict("converging", rate, change)
    return Verdict("undecided", rate, change + f", less than {num(DECIDE_FACTOR)}x either way: "
                                              "simulate longer")


# -------------------------------------------------------------------------- results
class _Run:
    """Common part of the trajectories: the grid, the dense output and the notes."""

    def __init__(self, sol: Solution, profiles: tuple[DelayProfile, ...], shape: tuple[int, ...],
                 rerun: Callable[[float], _Run]) -> None:
        self._sol = sol
        self._shape = shape
        self._rerun = rerun
        self.profiles = profiles
        for name in ("t", "X", "right", "left"):
            getattr(sol, name).flags.writeable = False

    @property
    def t(self) -> np.ndarray:
        """Grid times, from 0 to ``t_end`` (to the stop time if the run hit the size cap)."""
        return self._sol.t

    @cached_property
    def delays(self) -> np.ndarray:
        """``tau_k(t)`` evaluated on the grid, shape ``(len(t), r)`` (computed when first asked)."""
        tau = evaluate(self.profiles, self.t)
        tau.flags.writeable = False
        return tau

    @property
    def dt(self) -> float:
        """The largest step used (after any shortening)."""
        return self._sol.dt

    @property
    def notes(self) -> tuple[str, ...]:
        """What the integrator decided (step choice, iteration, stop at the cap...)."""
        return tuple(self._sol.notes)

    @property
    def stopped(self) -> bool:
        """True when the run stopped at the size cap before ``t_end``."""
        return self._sol.stopped

    @property
    def breakpoints(self) -> np.ndarray:
        """The breakpoint times put on the grid."""
        return self._sol.breakpoints.times

    @property
    def iterated_steps(self) -> int:
        """Number of steps solved by iteration (a delay shorter than the step)."""
        return self._sol.iterated_steps

    def _dense(self, times: ArrayLike) -> np.ndarray:
        """Cubic-Hermite dense output of the stored state at ``times``."""
        s = np.asarray(times, dtype=float)
        t = self._sol.t
        if s.size and (not np.all(np.isfinite(s)) or s.min() < 0 or s.max() > t[-1]):
            raise ValueError(f"times must lie in [0, {t[-1]:g}] (the simulated interval); got "
                             f"[{s.min():g}, {s.max():g}]")
        flat = s.ravel()
        j = np.clip(np.searchsorted(t, flat, side="left") - 1, 0, max(t.size - 2, 0))
        h = t[j + 1] - t[j] if t.size > 1 else np.ones_like(flat)
        th = ((flat - t[j]) / h)[:, None, None]
        X, FR, FL = self._sol.X, self._sol.right, self._sol.left
        out = ((2 * th**3 - 3 * th**2 + 1) * X[j] + (-2 * th**3 + 3 * th**2) * X[j + 1]
               + (th**3 - 2 * th**2 + th) * h[:, None, None] * FR[j]
               + (th**3 - th**2) * h[:, None, None] * FL[j + 1])
        return out.reshape(*s.shape, *self._shape)

    def estimate_error(self) -> float:
        """Estimate the largest error of ``x`` on the grid by re-running at ``dt / 2``.

        Returns ``max |x_dt - x_{dt/2}| * 16 / 15`` over the grid (Richardson's estimate for
        a fourth-order method). Costs about twice the original run.
        """
        fine = self._rerun(self.dt / 2)
        tmax = min(self.t[-1], fine.t[-1])
        ts = self.t[self.t <= tmax]
        return float(np.abs(self._dense(ts) - fine._dense(ts)).max()) * 16 / 15


class Trajectory(_Run):
    """A simulated network: agent states, relative states, delays, consensus error, verdict.

    Attributes
    ----------
    system : MultiAgentSystem
        What was simulated.
    profiles : tuple of DelayProfile
        ``tau_k``, one per edge (Procedure 1 order).
    """

    def __init__(self, system: MultiAgentSystem, sol: Solution,
                 profiles: tuple[DelayProfile, ...], rerun: Callable[[float], _Run]) -> None:
        super().__init__(sol, profiles, (system.N, system.n), rerun)
        self.system = system

    @property
    def x(self) -> np.ndarray:
        """Agent states ``x_i(t)``, shape ``(len(t), N, n)``."""
        return self._sol.X

    @cached_property
    def z(self) -> np.ndarray:
        """Lemma 1 relative states ``z_i = x_1 - x_{i+1}``, shape ``(len(t), N-1, n)``."""
        z = lemma1.to_relative(self._sol.X)
        z.flags.writeable = False
        return z

    @cached_property
    def consensus_error(self) -> np.ndarray:
        """``e(t) = max_i ||z_i(t)||_2 = max_i ||x_1(t) - x_{i+1}(t)||_2``, shape ``(len(t),)``."""
        if self.system.N == 1:
            e = np.zeros(self.t.size)
        else:
            e = np.sqrt((self.z ** 2).sum(axis=2)).max(axis=1)
        e.flags.writeable = False
        return e

    @property
    def edges(self) -> list[tuple[int, int]]:
        """Edges ``(i, j)`` (0-based, Procedure 1 order), one per column of :attr:`delays`."""
        return self.system.edges

    def at(self, times: ArrayLike) -> np.ndarray:
        """Return ``x`` at any ``times`` in the simulated interval (cubic-Hermite dense output).

        The shape is ``times.shape + (N, n)``; the interpolation error is of the same order
        (``h^4``) as the integration error.
        """
        return self._dense(times)

    def verdict(self, tail: float = TAIL) -> Verdict:
        """Classify the consensus error: see :func:`consensus_verdict`."""
        return consensus_verdict(self.t, self.consensus_error, self.stopped, tail)

    def __repr__(self) -> str:
        t1 = num(self.t[-1])
        end = f"stopped at t = {t1}" if self.stopped else f"t in [0, {t1}]"
        return (f"Trajectory(N={self.system.N}, n={self.system.n}, {end}, {self.t.size - 1} steps,"
                f" dt = {num(self.dt, 3)}, final consensus error {num(self.consensus_error[-1])})")


class DDETrajectory(_Run):
    """A simulated :class:`lessonlib.dde.LinearDDE`: ``.t``, ``.x`` of shape (len(t), d)."""

    def __init__(self, dde: LinearDDE, sol: Solution, profiles: tuple[DelayProfile, ...],
                 rerun: Callable[[float], _Run]) -> None:
        super().__init__(sol, profiles, (dde.d,), rerun)
        self.dde = dde

    @cached_property
    def x(self) -> np.ndarray:
        """The state, shape ``(len(t), d)``."""
        x = self._sol.X.reshape(self.t.size, -1)
        x.flags.writeable = False
        return x

    def at(self, times: ArrayLike) -> np.ndarray:
        """Return ``x`` at any ``times`` in the simulated interval (cubic-Hermite dense output)."""
        return self._dense(times)

    def __repr__(self) -> str:
        return (f"DDETrajectory(d={self.dde.d}, t in [0, {num(self.t[-1])}], "
                f"{self.t.size - 1} steps)")


# ------------------------------------------------------------------------- validation
def _profiles(delays: Any, r: int, t_end: float, labels: Sequence[str]) -> tuple[DelayProfile,
                                                                                  ...]:
    profiles = as_profiles(delays, r, t_end, labels)
    for label, p in zip(labels, profiles, strict=True):
        if p.tau_min < 0:
            raise ValueError(f"{label}: the delay is negative (min {p.tau_min:g})")
        if p.rate_bound >= 1:
            est = " (estimated by sampling)" if p.estimated else ""
            raise ValueError(f"{label}: sup tau'(t) = {p.rate_bound:g}{est} reaches 1; the method "
                             "of steps and Theorem 1 both need tau'(t) < 1")
    return profiles


def _past(history: History | None, x0: np.ndarray, shape: tuple[int, ...]) -> tuple[
        Callable[[np.ndarray], np.ndarray] | None, np.ndarray, float]:
    """Wrap ``history`` as a vectorised ``past(times) -> (len, *shape)``; check it at t = 0, -1.

    Returns the wrapper, the blocks (rows of ``x0``) whose past does not end at ``x0``, and
    the largest value of the past seen by the probe.
    """
    if history is None:
        return None, np.zeros(shape[0], dtype=bool), 0.0
    if not callable(history):
        raise ValueError(f"history must be a callable of t <= 0 returning shape {shape}; got "
                         f"{type(history).__name__}")

    def one(s: float) -> np.ndarray:
        try:
            v = np.asarray(history(s), dtype=float)
        except Exception as exc:
            raise ValueError(f"history({s:g}) failed: {exc}") from None
        if v.shape != shape:
            raise ValueError(f"history(t) must return shape {shape} (like x0); got {v.shape} "
                             f"at t = {s:g}")
        if not np.all(np.isfinite(v)):
            raise ValueError(f"history({s:g}) is not finite")
        return v

    probe = np.array([-1.0, -0.5, 0.0])
    ref = np.array([one(float(s)) for s in probe])
    vectorised = False
    try:
        v = np.asarray(history(probe), dtype=float)
        vectorised = v.shape == (probe.size, *shape) and bool(
            np.allclose(v, ref, rtol=1e-12, atol=0))
    except Exception:
        vectorised = False

    def past(times: np.ndarray) -> np.ndarray:
        if vectorised:
            out = np.asarray(history(times), dtype=float)
            if out.shape == (times.size, *shape) and np.all(np.isfinite(out)):
                return out
        return np.array([one(float(s)) for s in times]).reshape(times.size, *shape)

    jump = np.any(np.abs(ref[-1] - x0) > 1e-12 * max(1.0, float(np.abs(x0).max())),
                  axis=tuple(range(1, len(shape))))
    return past, np.atleast_1d(jump), float(np.abs(ref).max())


def _state(name: str, value: ArrayLike, shape: tuple[int, ...], what: str) -> np.ndarray:
    arr = real_array(name, value)
    if arr.shape != shape:
        if arr.size == int(np.prod(shape)) and arr.ndim == 1:
            arr = arr.reshape(shape)
        else:
            raise ValueError(f"{name} must have shape {shape} ({what}); got {arr.shape}")
    return arr


def _run(coupling: Coupling, profiles: tuple[DelayProfile, ...], X0: np.ndarray, t_end: float,
         dt: float | None, history: History | None, shape: tuple[int, ...],
         size_cap: float | None, track: bool) -> Solution:
    past_user, jump, past_max = _past(history, X0.reshape(shape), shape)
    P, nb = coupling.blocks, coupling.nb
    past = None if past_user is None else (lambda ts: past_user(ts).reshape(ts.size, P, nb))
    if size_cap is None:
        size_cap = SIZE_CAP * max(1.0, float(np.abs(X0).max()), past_max)
    else:
        size_cap = positive_scalar("size_cap", size_cap)
    if jump.size != P:  # one block holding the whole state
        jump = np.array([bool(jump.any())])
    sol = integrate(coupling, profiles, X0.reshape(P, nb), t_end, dt, past,
                    np.where(jump, 0, 1), size_cap, track)
    if jump.any():
        sol.notes.append("the history does not end at x0: the solution jumps at t = 0")
    return sol


# ---------------------------------------------------------------------------- the API
def network_coupling(system: MultiAgentSystem) -> Coupling:
    """Return eq. (6) in block form: two terms per edge ``k = (i, j)``.

    ``-(L_k kron BK) x(t - tau_k)`` has block row ``i`` only:
    ``-a_ij BK x_i(t - tau_k) + a_ij BK x_j(t - tau_k)``.
    """
    edges = np.array(system.edges, dtype=int).reshape(-1, 2)
    a = np.asarray(system.edge_weights, dtype=float)
    r = edges.shape[0]
    src = np.concatenate((edges[:, 0], edges[:, 1]))
    dst = np.concatenate((edges[:, 0], edges[:, 0]))
    delay = np.concatenate((np.arange(r), np.arange(r)))
    coef = np.concatenate((-a, a))
    return Coupling(np.asarray(system.A, dtype=float), system.N, src, dst, delay, coef,
                    np.zeros(2 * r, dtype=int), np.asarray(system.BK, dtype=float)[None])


def simulate(
    system: MultiAgentSystem,
    delays: Sequence[Any],
    x0: ArrayLike,
    t_end: float,
    dt: float | None = None,
    history: History | None = None,
    *,
    size_cap: float | None = None,
    track_breakpoints: bool = True,
) -> Trajectory:
    """Simulate the network ``x' = (I kron A) x - sum_k (L_k kron BK) x(t - tau_k(t))``.

    Parameters
    ----------
    system : MultiAgentSystem
        Agents, gain and graph.
    delays : sequence
        One delay per edge in Procedure 1 order (``system.edges``): numbers (constant
        delays, zero allowed), :class:`lessonlib.delays.DelayProfile` objects or callables
        ``tau(t)`` (their bounds are then estimated by sampling on ``[0, t_end]``).
    x0 : array_like, shape (N, n)
        The agents' states at ``t = 0``.
    t_end : float
        End time, ``> 0``; the grid ends exactly there.
    dt : float, optional
        Largest step. By default :func:`lessonlib._steps.method_of_steps.choose_dt`
        (``0.15 / rho``, ``rho`` a bound on the coupling's rates): on the benchmark problems
        it gives errors of at most ``1e-6 max |x|`` (``benchmarks/simulation.py`` prints
        them); :meth:`Trajectory.estimate_error` checks a particular run, and
        :data:`DEMO_DT` is a cheaper fixed step for the 3-agent examples. A ``dt`` longer
        than the smallest delay is shortened to it, or, when that would multiply the work
        by more than 4, the steps that read their own interval are solved by iteration;
        ``.notes`` says which.
    history : callable, optional
        ``history(t)`` for ``t <= 0``, returning shape (N, n); the past is constant ``x0``
        when omitted.
    size_cap : float, optional
        Stop cleanly when ``max |x|`` exceeds it (default ``1e10 max(1, max |x0|)``): the
        trajectory then ends early, ``.stopped`` is True and ``.notes`` says so.
    track_breakpoints : bool, optional
        Put the breakpoints (where the solution's first three derivatives jump) on the
        grid, which keeps the order 4 (default). ``False`` is for showing why: with
        time-varying delays the observed order then falls to about 2.

    Returns
    -------
    Trajectory

    Raises
    ------
    ValueError
        For the wrong number of delays, a negative delay, a delay whose rate reaches 1,
        ``x0`` of the wrong shape, non-finite values, ``t_end <= 0`` or ``dt <= 0``, or a
        history of the wrong shape.
    """
    if not isinstance(system, MultiAgentSystem):
        raise ValueError(f"system must be a MultiAgentSystem; got {type(system).__name__} "
                         "(use simulate_dde for a LinearDDE)")
    t_end = positive_scalar("t_end", t_end)
    dt_ = None if dt is None else positive_scalar("dt", dt)
    labels = [f"delay of edge k = {k + 1} (agent {i + 1} listens to agent {j + 1})"
              for k, (i, j) in enumerate(system.edges)]
    profiles = _profiles(delays, system.r, t_end, labels)
    shape = (system.N, system.n)
    X0 = _state("x0", x0, shape, "one row per agent, N x n")
    coupling = network_coupling(system)

    def rerun(step: float | None) -> Trajectory:
        sol = _run(coupling, profiles, X0, t_end, step, history, shape, size_cap,
                   track_breakpoints)
        return Trajectory(system, sol, profiles, rerun)

    return rerun(dt_)


def simulate_dde(
    dde: LinearDDE,
    delays: Sequence[Any],
    x0: ArrayLike,
    t_end: float,
    dt: float | None = None,
    history: History | None = None,
    *,
    size_cap: float | None = None,
    track_breakpoints: bool = True,
) -> DDETrajectory:
    """Simulate ``x'(t) = A0 x(t) + sum_k Ak[k] x(t - tau_k(t))`` (any LinearDDE).

    Same method, parameters and checks as :func:`simulate`, with ``x0`` of shape ``(d,)``
    and ``history(t)`` returning shape ``(d,)``. The state is one block: every delayed term
    reads the whole state. Use it for ``system.relative_system`` (Lemma 1) or for test
    equations such as ``x' = -x(t - 1)``.
    """
    if not isinstance(dde, LinearDDE):
        raise ValueError(f"dde must be a LinearDDE; got {type(dde).__name__}")
    t_end = positive_scalar("t_end", t_end)
    dt_ = None if dt is None else positive_scalar("dt", dt)
    profiles = _profiles(delays, dde.r, t_end, [f"delay {k + 1}" for k in range(dde.r)])
    X0 = _state("x0", x0, (dde.d,), "the state at t = 0")
    coupling = Coupling.from_matrices(dde.A0, dde.Ak)

    def rerun(step: float | None) -> DDETrajectory:
        sol = _run(coupling, profiles, X0, t_end, step, history, (dde.d,), size_cap,
                   track_breakpoints)
        return DDETrajectory(dde, sol, profiles, rerun)

    return rerun(dt_)
