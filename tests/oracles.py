"""Test oracles: code only the tests and benchmarks need, moved out of lessonlib.

* :class:`Sawtooth` and :class:`RandomPiecewiseLinear`, two delay profiles (subclasses of
  :class:`lessonlib.delays.Profile`) that exercise the simulation's jumps and kinks;
* :func:`agent_derivatives`, the closed loop agent by agent (eq. (5)), against the Kronecker
  form of eq. (6);
* :func:`verify_lemma1`, ``(U kron I)`` times eq. (6) against eq. (7) on random states.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from lessonlib import _guard
from lessonlib._validate import as_system, finite_scalar, frozen, integer, real_array
from lessonlib.delays import Profile, _out
from lessonlib.protocol import control_inputs
from lessonlib.system import MultiAgentSystem


@dataclass(frozen=True)
class Sawtooth(Profile):
    """A delay that rises from ``low`` at slope ``rate`` to ``high``, then drops back to ``low``.

    ``tau(t) = low + rate ((t + offset) mod P)``, period ``P = (high - low) / rate``;
    right-continuous: ``low`` at a drop, ``high`` the left limit there.

    Examples
    --------
    >>> tau = Sawtooth(low=0.1, high=0.25, rate=0.5)
    >>> tau.period, tau.taubar, tau.rate_bound, round(tau(0.15), 6), tau.left(0.3), tau(0.3)
    (0.3, 0.25, 0.5, 0.175, 0.25, 0.1)
    >>> [round(float(t), 6) for t in tau.kinks(1.0)[0]]
    [0.3, 0.6, 0.9]
    """

    low: float
    high: float
    rate: float
    offset: float = 0.0

    def __post_init__(self) -> None:
        for name in ("low", "high", "rate", "offset"):
            object.__setattr__(self, name, finite_scalar(f"Sawtooth {name}", getattr(self, name)))
        if self.low < 0 or not self.high > self.low or not self.rate > 0:
            raise ValueError(f"Sawtooth needs 0 <= low < high and rate > 0; got {self}")

    taubar = property(lambda self: self.high)
    tau_min = property(lambda self: self.low)
    rate_bound = property(lambda self: self.rate)
    period = timescale = property(lambda self: (self.high - self.low) / self.rate)

    def _phase(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        u = (np.asarray(t, dtype=float) + self.offset) / self.period
        frac = u - np.floor(u)
        drop = (frac < 1e-10) | (frac > 1 - 1e-10)  # at a drop, to rounding
        return np.where(drop, 0.0, frac), drop

    def __call__(self, t: ArrayLike) -> float | np.ndarray:
        return _out(t, self.low + (self.high - self.low) * self._phase(t)[0])

    def left(self, t: ArrayLike) -> float | np.ndarray:
        """Return ``tau(t-)``: ``high`` at a drop."""
        return _out(t, np.where(self._phase(t)[1], self.high, self(t)))

    def derivative(self, t: ArrayLike) -> float | np.ndarray:
        """Return ``rate`` (the right derivative, also at a drop)."""
        return _out(t, self.rate)

    def kinks(self, t_end: float) -> tuple[np.ndarray, np.ndarray]:
        """Return the drops in ``(0, t_end)`` (order 0: ``tau`` jumps)."""
        m = np.arange(math.floor(self.offset / self.period),
                      math.ceil((t_end + self.offset) / self.period) + 1)
        times = m * self.period - self.offset
        times = times[(times > 0) & (times < t_end)]
        return times, np.zeros(times.size, dtype=int)

    def arrival(self, b: ArrayLike) -> np.ndarray:
        """Return ``xi``: from the drop ``t_m``, ``t - tau(t) = (1 - rate) t + rate t_m - low``."""
        b = np.atleast_1d(np.asarray(b, dtype=float))
        tm = np.floor((b + self.low + self.offset) / self.period) * self.period - self.offset
        xi = (b + self.low - self.rate * tm) / (1.0 - self.rate)
        return np.where(b <= tm + self.period - self.high, xi, tm + self.period)


@dataclass(frozen=True)
class RandomPiecewiseLinear(Profile):
    """A seeded random piecewise-linear delay in ``[low, high]`` with ``|tau'| <= max_rate``.

    Knots every ``segment`` on ``[0, horizon]``: the first value uniform in ``[low, high]``,
    each next one moved by ``U(-1, 1) max_rate segment`` and clipped to ``[low, high]``; after
    ``horizon`` the delay stays put. The bounds are the knots' (exact). Very many knots are
    refused by size (``with lessonlib.no_limits():`` lifts the limit).

    Examples
    --------
    >>> tau = RandomPiecewiseLinear(low=0.1, high=0.3, max_rate=0.5, segment=0.7, seed=0)
    >>> 0.1 <= tau.tau_min <= tau.taubar <= 0.3, tau.rate_bound <= 0.5, tau.knots[0][:2].tolist()
    (True, True, [0.0, 0.7])
    """

    low: float
    high: float
    max_rate: float
    segment: float = 1.0
    seed: int = 0
    horizon: float = 100.0
    knots: tuple[np.ndarray, np.ndarray] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("low", "high", "max_rate", "segment", "horizon"):
            value = finite_scalar(f"RandomPiecewiseLinear {name}", getattr(self, name))
            object.__setattr__(self, name, value)
        if (not 0 <= self.low <= self.high or self.max_rate < 0 or self.segment <= 0
                or self.horizon <= 0):
            raise ValueError("RandomPiecewiseLinear needs 0 <= low <= high, max_rate >= 0, "
                             f"segment > 0 and horizon > 0; got {self}")
        n = math.ceil(self.horizon / self.segment)
        _guard.check(f"RandomPiecewiseLinear(horizon={self.horizon:g}, segment={self.segment:g})"
                     f", {n:.3g} segments,", seconds=1e-6 * n, nbytes=40.0 * n)
        rng = np.random.default_rng(self.seed)
        v = [float(rng.uniform(self.low, self.high))]
        for step in (rng.uniform(-1.0, 1.0, n) * self.max_rate * self.segment).tolist():
            v.append(min(self.high, max(self.low, v[-1] + step)))  # clipping shortens a move
        object.__setattr__(self, "knots", (frozen(np.arange(n + 1) * self.segment), frozen(v)))

    taubar = property(lambda self: float(self.knots[1].max()))
    tau_min = property(lambda self: float(self.knots[1].min()))
    rate_bound = property(lambda self: max(0.0, float(self._slopes.max(initial=0.0))))
    timescale = property(lambda self: self.segment)
    _slopes = property(lambda self: np.diff(self.knots[1]) / self.segment)

    def __call__(self, t: ArrayLike) -> float | np.ndarray:
        return _out(t, np.interp(np.asarray(t, dtype=float), *self.knots))

    def derivative(self, t: ArrayLike) -> float | np.ndarray:
        """Return the slope of the segment holding ``t`` (the right derivative at a knot)."""
        idx = np.searchsorted(self.knots[0], np.asarray(t, dtype=float), side="right")
        return _out(t, np.concatenate(([0.0], self._slopes, [0.0]))[idx])

    def kinks(self, t_end: float) -> tuple[np.ndarray, np.ndarray]:
        """Return the knots in ``(0, t_end)`` where the slope changes (order 1)."""
        times = self.knots[0][1:][np.diff(np.append(self._slopes, 0.0)) != 0]
        return times[times < t_end], np.ones(np.count_nonzero(times < t_end), dtype=int)

    def arrival(self, b: ArrayLike) -> np.ndarray:
        """Return ``xi`` exactly: ``t - tau(t)`` is piecewise linear, increasing if ``tau' < 1``."""
        b = np.atleast_1d(np.asarray(b, dtype=float))
        t, v = self.knots
        return np.where(b > t[-1] - v[-1], b + v[-1], np.interp(b, t - v, t))


def agent_derivatives(
    system: MultiAgentSystem, x: ArrayLike, x_delayed: ArrayLike, *, printed_sign: bool = False
) -> np.ndarray:
    """Return ``x_i'(t) = A x_i(t) + B u_i(t)`` for every agent, shape ``(N, n)`` (eq. (5)).

    ``x`` has shape ``(N, n)``; ``x_delayed`` and ``printed_sign`` are as in
    :func:`control_inputs`. Flattened, the result equals
    ``system.global_system.rhs(x.ravel(), x_delayed.reshape(r, -1))`` (eq. (6)).

    Examples
    --------
    Agent by agent (eq. (5)) against the Kronecker form (eq. (6)), for random states:

    >>> import numpy as np
    >>> from lessonlib import examples
    >>> s = examples.repaired().system
    >>> rng = np.random.default_rng(0)
    >>> x, x_delayed = rng.normal(size=(s.N, s.n)), rng.normal(size=(s.r, s.N, s.n))
    >>> long_way = agent_derivatives(s, x, x_delayed)
    >>> kron = s.global_system.rhs(x.ravel(), x_delayed.reshape(s.r, -1))
    >>> long_way.shape, bool(np.allclose(long_way.ravel(), kron))
    ((3, 2), True)
    """
    system = as_system(system)
    x_ = real_array("x", x)
    if x_.shape != (system.N, system.n):
        raise ValueError(f"x must hold each agent's state, shape (N, n) = "
                         f"{(system.N, system.n)}; got {x_.shape}")
    u = control_inputs(system, x_delayed, printed_sign=printed_sign)
    return x_ @ system.A.T + u @ system.B.T


@dataclass(frozen=True)
class Lemma1Check:
    """Eq. (7) against ``(U kron I)`` times eq. (6) on random states: the largest residual.

    Examples
    --------
    >>> Lemma1Check(residual=3e-16, trials=5).holds
    True
    """

    residual: float
    trials: int

    @property
    def holds(self) -> bool:
        """The residual is at rounding level (``<= 1e-12`` of the right-hand side)."""
        return self.residual <= 1e-12


def verify_lemma1(system: MultiAgentSystem, trials: int = 5, seed: int = 0) -> Lemma1Check:
    """Compare ``(U kron I) x'`` (eq. (6)) with ``z'`` (eq. (7)) on random states.

    Examples
    --------
    Eq. (7) needs nothing of the gain or the graph:

    >>> from lessonlib import examples, graphs
    >>> verify_lemma1(examples.paper()).holds
    True
    >>> verify_lemma1(examples.repaired().system.replace(adjacency=graphs.ring(4))).holds
    True
    """
    system = as_system(system)
    trials = integer("trials", trials, minimum=1)
    rng = np.random.default_rng(seed)
    g, rel = system.global_system, system.relative_system
    _guard.check(f"{trials} trials of Lemma 1", trials * (1e-4 + 8.0 * (g.r + 2) * g.d ** 2
                                                          / _guard.FLOPS))  # 64 us on 3 agents
    Ukron = np.kron(system.U, np.eye(system.n))
    worst = scale = 0.0
    for _ in range(trials):
        x, xd = rng.standard_normal(g.d), rng.standard_normal((g.r, g.d))
        lhs, rhs = Ukron @ g.rhs(x, xd), rel.rhs(Ukron @ x, xd @ Ukron.T)
        worst = max(worst, float(np.abs(lhs - rhs).max(initial=0.0)))
        scale = max(scale, float(np.abs(rhs).max(initial=0.0)))
    return Lemma1Check(worst / scale if scale > 0 else worst, trials)
