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
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from . import lemma1
from ._arrays import as_system, positive_scalar, real_array
from ._cost import Cost, Progress
from ._format import num
from ._steps import method_of_steps
from ._steps.method_of_steps import Coupling, Solution, choose_dt
from .dde import LinearDDE
from .delays import DelayProfile, as_profiles, evaluate
from .system import MultiAgentSystem
from .verdict import Verdict

#: Default size cap: stop when the consensus error exceeds ``SIZE_CAP * max(1, max |x0|)``.
SIZE_CAP = 1e10
#: Stop when ``max |x|`` exceeds ``GROWTH_GUARD * max(1, max |x0|)`` whatever the consensus
#: error does: unstable agents (A not Hurwitz) may agree while their common motion grows,
#: and this keeps the run far from floating-point overflow (about 1e308).
GROWTH_GUARD = 1e100
#: A fixed step for interactive demos on the paper's 3-agent examples (sliders): over 20 s,
#: with the delays of Figure 1, sinusoidal delays or none, on all three readings of
#: :mod:`lessonlib.examples`, the error is at most ``1e-6 max(1, max |x|)`` (measured:
#: <= 5.3e-7, against dt = 1e-3) and a run takes about 20 ms (``benchmarks/simulation.py``).
DEMO_DT = 0.015
#: Verdict: fraction of the observed run (at its end) whose error envelope is fitted.
TAIL = 1.0 / 3.0
#: Verdict: number of windows of the tail; the envelope is the maximum of ``e`` in each.
WINDOWS = 8
#: Verdict: the envelope must change by at least this factor over the tail to decide.
DECIDE_FACTOR = 2.0
#: Verdict: errors below ``FLOOR * max_i |x_i(t)|`` are rounding noise. ``x_1 - x_(i+1)`` is
#: computed from states of size ``|x(t)|``, so it cannot be resolved below a few dozen
#: ``eps |x(t)|`` (measured: 2 to 50 eps on the benchmark problems, unstable agents
#: included); 1e-11 is about 45000 eps.
FLOOR = 1e-11

History = Callable[[float], ArrayLike]


# ---------------------------------------------------------------------------- verdict
def consensus_verdict(t: ArrayLike, error: ArrayLike, stopped: bool | str = False,
                      tail: float = TAIL, *, size: ArrayLike | None = None) -> Verdict:
    """Classify a consensus error ``e(t)`` as converging, diverging or undecided.

    Parameters
    ----------
    t, error : array_like, 1-D
        The times and the consensus error ``e(t) = max_i ||z_i(t)||`` (Lemma 1).
    stopped : bool or str
        Why the run ended early: ``False``/``""`` (it did not), ``True`` or ``"size cap"``
        (the error passed the size cap), ``"growth guard"`` or ``"not finite"`` (the
        agents' own size grew too large, which says nothing about their agreement).
    tail : float
        Fraction of the observed run that is fitted, in ``(0, 1]``.
    size : array_like, 1-D, optional
        ``max_i |x_i(t)|``, the size of the states the error was computed from: errors
        below ``FLOOR * size(t)`` are rounding noise. Without it the floor is
        ``FLOOR * max e`` (a bare error curve).

    Returns
    -------
    lessonlib.verdict.Verdict
        Status ``"converging"`` (holds True), ``"diverging"`` (False) or ``"undecided"``
        (None), a sentence with the numbers, and evidence ``rate`` (the fitted exponential
        rate of the envelope, 1 / time unit, NaN when nothing was fitted), ``factor``,
        ``window``, ``floor_reached_at`` (NaN if never), ``final_error``, ``stopped``.

    Notes
    -----
    The *observed* run ends at the last time the error is above the rounding floor. The
    last ``tail`` fraction of it is cut into :data:`WINDOWS` windows, the envelope is
    ``max e`` in each, and ``log(envelope)`` is fitted by a straight line (least squares),
    whose slope is the rate ``alpha``. Over the window of length ``T`` the envelope changes
    by ``exp(alpha T)``: at least :data:`DECIDE_FACTOR` up is "diverging", at least that
    factor down is "converging", anything else "undecided" (simulate longer). When the
    error reached the floor before the end, the fit is what it did before (with unstable
    agents the floor grows with ``|x(t)|``: an error that decayed into it is converging,
    one that grew but more slowly than the agents is diverging). An error that
    overflowed to ``inf`` is diverging; NaN is undecided (the computation broke down). A
    run stopped at the size cap is diverging unless its envelope was not growing
    (undecided).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 10.0, 201)
    >>> v = consensus_verdict(t, np.exp(-t))
    >>> v.status, round(v.evidence["rate"], 2)
    ('converging', -1.0)
    >>> consensus_verdict(t, np.where(t < 9, np.exp(t), np.inf)).status
    'diverging'
    """
    t = np.asarray(t, dtype=float)
    e = np.asarray(error, dtype=float)
    if t.ndim != 1 or e.shape != t.shape or t.size < 2:
        raise ValueError(f"t and error must be 1-D of the same length >= 2; got {t.shape} and "
                         f"{e.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.diff(t) > 0)):
        raise ValueError("t must be finite and increasing")
    if not 0 < tail <= 1:
        raise ValueError(f"tail must lie in (0, 1]; got {tail!r}")
    if isinstance(stopped, str):
        reason = stopped
    else:
        reason = "size cap" if stopped else ""
    base = {"rate": math.nan, "factor": math.nan, "window": (math.nan, math.nan),
            "floor_reached_at": math.nan, "final_error": float(e[-1]), "stopped": reason}

    def verdict(status: str, sentence: str, **more: Any) -> Verdict:
        holds = {"converging": True, "diverging": False, "undecided": None}[status]
        return Verdict(status, holds, sentence, {**base, **more}, subject="consensus error")

    bad = np.flatnonzero(~np.isfinite(e))
    if bad.size:
        i = int(bad[0])
        if e[i] == np.inf:
            return verdict("diverging", f"the consensus error overflowed to inf at t = "
                           f"{num(t[i])}")
        return verdict("undecided", f"the consensus error is NaN from t = {num(t[i])} on: the "
                       "computation broke down (an overflow?), so nothing can be concluded")
    if np.any(e < 0):
        raise ValueError("error must be non-negative (a norm)")
    emax = float(e.max())
    if emax == 0:
        return verdict("converging", "the agents start and stay in consensus (e = 0)")
    if size is None:
        floor = np.full(t.size, FLOOR * emax)
        floor_text = f"{num(FLOOR * emax)} (1e-11 of the largest error)"
    else:
        sz = np.asarray(size, dtype=float)
        if sz.shape != t.shape:
            raise ValueError(f"size must have the shape of t {t.shape}; got {sz.shape}")
        floor = FLOOR * np.where(np.isfinite(sz), sz, np.inf)
        floor_text = f"{num(FLOOR)} max_i |x_i(t)|"
    above = np.flatnonzero(e > floor)
    if above.size == 0:
        return verdict("converging", f"the error stays at the rounding floor (below "
                       f"{floor_text}) over the whole run", floor_reached_at=float(t[0]))
    last = int(above[-1])
    buried = last < t.size - 1
    t_obs = float(t[last])
    if last == 0:  # only the initial error is above the floor
        return verdict("converging", f"the error fell to the rounding floor (below "
                       f"{floor_text}) at once and stays there", floor_reached_at=float(t[1]))
    t0 = t_obs - tail * (t_obs - t[0])
    edges = np.linspace(t0, t_obs, WINDOWS + 1)
    inside = (t >= t0) & (t <= t_obs) & (e > floor)
    which = np.clip(np.searchsorted(edges, t[inside], side="right") - 1, 0, WINDOWS - 1)
    env = np.full(WINDOWS, np.nan)
    np.fmax.at(env, which, e[inside])
    centres = 0.5 * (edges[1:] + edges[:-1])
    ok = np.isfinite(env)
    span = t_obs - t0
    rate = float(np.polyfit(centres[ok], np.log(env[ok]), 1)[0]) if ok.sum() >= 3 else math.nan
    factor = math.exp(rate * span) if math.isfinite(rate) else math.nan
    fit = {"rate": rate, "factor": factor, "window": (float(t0), t_obs)}
    change = (f"the error envelope changes by a factor {num(factor, 3)} over "
              f"t in [{num(t0)}, {num(t_obs)}] (rate {num(rate)})")
    if buried:
        fit["floor_reached_at"] = float(t[last + 1])
        change += (f", then it stays below the rounding floor {floor_text} from t = "
                   f"{num(t[last + 1])} to the end (t = {num(t[-1])})")
    if reason == "size cap":
        if math.isfinite(rate) and rate <= 0:
            return verdict("undecided", f"the run passed the size cap at t = {num(t[-1])} but "
                           f"{change}: not growing, so nothing is decided", **fit)
        return verdict("diverging", f"the error grew past the size cap at t = {num(t[-1])} "
                       f"(max error {num(emax)}; rate {num(rate)})", **fit)
    stop_note = ("" if not reason else
                 f" (the run stopped at t = {num(t[-1])}: the agents' states grew too large)")
    if not math.isfinite(rate):
        if buried and e[last] <= emax / DECIDE_FACTOR:
            return verdict("converging", f"the error fell from {num(emax)} to the rounding "
                           f"floor (below {floor_text}) by t = {num(t[last + 1])}" + stop_note,
                           **fit)
        return verdict("undecided", "too few windows above the rounding floor to fit a rate"
                       + stop_note, **fit)
    if factor >= DECIDE_FACTOR:
        return verdict("diverging", change + stop_note, **fit)
    if factor <= 1.0 / DECIDE_FACTOR:
        return verdict("converging", change + stop_note, **fit)
    return verdict("undecided", change + f", less than {num(DECIDE_FACTOR)}x either way: "
                   "simulate longer" + stop_note, **fit)


def consensus_error(x: ArrayLike) -> np.ndarray:
    """``e = max_i ||x_1 - x_(i+1)||_2`` for states of shape ``(..., N, n)``, without overflow.

    Each norm is scaled by its largest entry first, so states near the largest float do
    not overflow to ``inf`` when squared. ``N = 1`` gives zeros.

    Examples
    --------
    >>> import numpy as np
    >>> consensus_error(np.array([[[0.0, 0.0], [3.0, 4.0]], [[1e300, 0.0], [0.0, 0.0]]]))
    array([5.e+000, 1.e+300])
    """
    z = lemma1.to_relative(x) if np.shape(x)[-2] > 1 else np.zeros((*np.shape(x)[:-2], 1, 1))
    big = np.abs(z).max(axis=-1, keepdims=True)
    safe = np.where(big > 0, big, 1.0)
    with np.errstate(invalid="ignore", over="ignore"):
        norms = big[..., 0] * np.sqrt(((z / safe) ** 2).sum(axis=-1))
    return norms.max(axis=-1)


def _resolved_error(X: np.ndarray) -> np.ndarray:
    """Return the consensus error where it is above the rounding floor, else 0 (for the cap).

    Below ``FLOOR max |x|`` the error is noise that grows with the agents' size; with
    unstable agents that agree it would otherwise reach any absolute cap.
    """
    e = consensus_error(X)
    size = np.abs(X).reshape(X.shape[0], -1).max(axis=1)
    return np.where(e > FLOOR * size, e, 0.0)


# -------------------------------------------------------------------------- results
class _Run:
    """Common part of the trajectories: the grid, the dense output and the notes."""

    def __init__(self, sol: Solution, profiles: tuple[DelayProfile, ...], shape: tuple[int, ...],
                 rerun: Callable[..., _Run]) -> None:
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
        """True when the run ended before ``t_end`` (``.stop_reason`` and ``.notes`` say why)."""
        return self._sol.stopped

    @property
    def stop_reason(self) -> str:
        """``""``, ``"size cap"``, ``"growth guard"`` or ``"not finite"`` (see ``.notes``)."""
        return self._sol.stop_reason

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

    def estimate_error(self, *, allow_large: bool = False) -> float:
        """Estimate the largest error of ``x`` on the grid by re-running at ``dt / 2``.

        Returns ``max |x_dt - x_{dt/2}| * 16 / 15`` over the grid (Richardson's estimate for
        a fourth-order method). Costs about twice the original run; like every simulation it
        estimates that first (``allow_large=True`` lifts the default limits).
        """
        fine = self._rerun(self.dt / 2, allow_large)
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
                 profiles: tuple[DelayProfile, ...], rerun: Callable[..., _Run]) -> None:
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
        e = consensus_error(self._sol.X)
        e.flags.writeable = False
        return e

    @cached_property
    def size(self) -> np.ndarray:
        """``max_i |x_i(t)|`` (largest entry of any agent's state), shape ``(len(t),)``."""
        out = np.abs(self._sol.X).reshape(self.t.size, -1).max(axis=1)
        out.flags.writeable = False
        return out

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
        """Classify the consensus error: see :func:`consensus_verdict`.

        The rounding floor is relative to the agents' own size ``max_i |x_i(t)|``, so
        unstable agents whose relative state converges are "converging".
        """
        if self.t.size < 2:
            return Verdict("undecided", None, f"the run stopped at its first step "
                           f"({'; '.join(self.notes)})", {"rate": math.nan,
                                                            "stopped": self.stop_reason},
                           subject="consensus error")
        return consensus_verdict(self.t, self.consensus_error, self.stop_reason, tail,
                                 size=self.size)

    def __repr__(self) -> str:
        t1 = num(self.t[-1])
        end = f"stopped at t = {t1}" if self.stopped else f"t in [0, {t1}]"
        return (f"Trajectory(N={self.system.N}, n={self.system.n}, {end}, {self.t.size - 1} steps,"
                f" dt = {num(self.dt, 3)}, final consensus error {num(self.consensus_error[-1])})")


class DDETrajectory(_Run):
    """A simulated :class:`lessonlib.dde.LinearDDE`: ``.t``, ``.x`` of shape (len(t), d)."""

    def __init__(self, dde: LinearDDE, sol: Solution, profiles: tuple[DelayProfile, ...],
                 rerun: Callable[..., _Run]) -> None:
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
         size_cap: float | None, track: bool, measure: Any = None,
         progress: Any = None) -> Solution:
    past_user, jump, past_max = _past(history, X0.reshape(shape), shape)
    P, nb = coupling.blocks, coupling.nb
    past = None if past_user is None else (lambda ts: past_user(ts).reshape(ts.size, P, nb))
    scale = max(1.0, float(np.abs(X0).max()), past_max)
    if size_cap is None:
        size_cap = SIZE_CAP * scale
    else:
        size_cap = positive_scalar("size_cap", size_cap)
    if jump.size != P:  # one block holding the whole state
        jump = np.array([bool(jump.any())])
    sol = method_of_steps.integrate(coupling, profiles, X0.reshape(P, nb), t_end, dt, past,
                    np.where(jump, 0, 1), size_cap, track, measure=measure,
                    guard=GROWTH_GUARD * scale, progress=progress)
    if jump.any():
        sol.notes.append("the history does not end at x0: the solution jumps at t = 0")
    return sol


# -------------------------------------------------------------------------- the cost
#: Measured costs of the method of steps (``benchmarks/limits.py``): seconds per step, per
#: block of steps advanced together (one delayed-term lookup) and per state in a block.
STEP_SECONDS, BLOCK_SECONDS, STATE_SECONDS = 20e-6, 150e-6, 1.5e-6


def _cost(coupling: Coupling, profiles: tuple[DelayProfile, ...], t_end: float,
          dt: float | None, what: str) -> Cost:
    """Estimate a run from its step count, its blocks and its state size (before any work)."""
    step = choose_dt(coupling, profiles, t_end) if dt is None else dt
    used = sorted({int(k) for k in coupling.delay})
    positive = [profiles[k].tau_min for k in used if profiles[k].tau_min > 0]
    vanishing = any(profiles[k].tau_min <= 0 and not profiles[k].is_zero for k in used)
    tau_lo = min(positive) if positive else math.inf
    if step > tau_lo and step <= method_of_steps.SHORTEN_MAX * tau_lo:
        step = tau_lo
    steps = t_end / step
    if not math.isfinite(steps) or steps > 1e15:
        return Cost(what, math.inf, f"more than 1e15 steps of dt = {step:.3g} over t in [0, "
                    f"{t_end:g}] (t_end)", math.inf)
    steps = math.ceil(steps)
    ratio = tau_lo / step
    per_block = (1 if vanishing else max(1, math.floor(min(ratio, 1e15))) if positive
                 else steps)
    blocks = math.ceil(steps / per_block)
    states = coupling.d
    # beyond about 1e4 states the per-state cost grows with the size (memory traffic; measured
    # 1.3 us per state at 2e3 states, 6 us at 4e4)
    per_state = STATE_SECONDS * max(1.0, states / 1e4)
    seconds = steps * STEP_SECONDS + blocks * (BLOCK_SECONDS + per_state * states)
    if step > tau_lo or vanishing:  # steps that read their own interval iterate
        seconds *= 4
    nbytes = 3.0 * (steps + 1) * states * 8  # the state and its two derivatives on the grid
    return Cost(what, seconds, f"{steps:.3g} steps of dt = {step:.3g} over t in [0, "
                f"{t_end:g}] for {states} states", nbytes)


def simulation_cost(system: MultiAgentSystem, delays: Sequence[Any], t_end: float,
                    dt: float | None = None) -> Cost:
    """Return the estimated cost of :func:`simulate` (time and memory), without running it.

    Examples
    --------
    >>> import lessonlib as ll
    >>> cost = simulation_cost(ll.examples.repaired(), [0.1] * 3, 1e5)
    >>> cost.large, "steps" in cost.detail
    (True, True)
    """
    system = as_system(system)
    t_end = positive_scalar("t_end", t_end)
    dt_ = None if dt is None else positive_scalar("dt", dt)
    profiles = _profiles(delays, system.r, t_end, [f"delay {k + 1}" for k in range(system.r)])
    return _cost(network_coupling(system), profiles, t_end, dt_, "simulate")


def _started(cost: Cost, allow_large: bool, progress: Progress | None) -> Progress | None:
    cost.check(allow_large)
    return cost.reporter(progress)


# ---------------------------------------------------------------------------- the API
def network_coupling(system: MultiAgentSystem) -> Coupling:
    """Return eq. (6) in block form: two terms per edge ``k = (i, j)``.

    ``-(L_k kron BK) x(t - tau_k)`` has block row ``i`` only:
    ``-a_ij BK x_i(t - tau_k) + a_ij BK x_j(t - tau_k)``.
    """
    system = as_system(system)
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
    allow_large: bool = False,
    progress: Progress | None = None,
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
        Stop cleanly when the consensus error ``max_i ||x_1 - x_(i+1)||`` exceeds it
        (default ``1e10 max(1, max |x0|)``): the trajectory then ends early, ``.stopped`` is
        True and ``.notes`` says so. The cap acts on the error, the quantity the verdict is
        about: unstable agents that agree may grow freely, up to
        ``GROWTH_GUARD max(1, max |x0|)`` (far below overflow), where the run also stops.
    track_breakpoints : bool, optional
        Put the breakpoints (where the solution's first three derivatives jump) on the
        grid, which keeps the order 4 (default). ``False`` is for showing why: with
        time-varying delays the observed order then falls to about 2.
    allow_large : bool, optional
        The run is estimated first (steps, state size, memory: :func:`simulation_cost`);
        above the default limits of :mod:`lessonlib._cost` it is refused with the estimate
        unless this is True.
    progress : callable, optional
        ``progress(fraction, text)`` after each chunk of steps; by default a run estimated
        longer than 10 s prints its progress.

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
    if isinstance(system, LinearDDE):
        raise ValueError("system must be a MultiAgentSystem; got a LinearDDE (use "
                         "simulate_dde for it)")
    system = as_system(system)
    t_end = positive_scalar("t_end", t_end)
    dt_ = None if dt is None else positive_scalar("dt", dt)
    labels = [f"delay of edge k = {k + 1} (agent {i + 1} listens to agent {j + 1})"
              for k, (i, j) in enumerate(system.edges)]
    profiles = _profiles(delays, system.r, t_end, labels)
    shape = (system.N, system.n)
    X0 = _state("x0", x0, shape, "one row per agent, N x n")
    coupling = network_coupling(system)

    def rerun(step: float | None, allow: bool = allow_large,
              report: Progress | None = None) -> Trajectory:
        tell = _started(_cost(coupling, profiles, t_end, step, "simulate"), allow, report)
        sol = _run(coupling, profiles, X0, t_end, step, history, shape, size_cap,
                   track_breakpoints, measure=_resolved_error, progress=tell)
        return Trajectory(system, sol, profiles, rerun)

    return rerun(dt_, allow_large, progress)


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
    allow_large: bool = False,
    progress: Progress | None = None,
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

    def rerun(step: float | None, allow: bool = allow_large,
              report: Progress | None = None) -> DDETrajectory:
        tell = _started(_cost(coupling, profiles, t_end, step, "simulate_dde"), allow, report)
        sol = _run(coupling, profiles, X0, t_end, step, history, (dde.d,), size_cap,
                   track_breakpoints, progress=tell)
        return DDETrajectory(dde, sol, profiles, rerun)

    return rerun(dt_, allow_large, progress)
