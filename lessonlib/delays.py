"""Delay profiles tau_k(t), one per edge, with the bounds that Theorem 1 asks about.

Theorem 1 certifies consensus for every delay with ``0 <= tau_k(t) <= taubar_k`` and
``tau_k'(t) <= mu_k < 1``. Each profile knows its bounds exactly: ``taubar`` (sup tau),
``tau_min`` (inf tau) and ``rate_bound`` (sup tau'; a jump down does not count).
:func:`fits` checks one delay per edge against ``(taubar_k, mu_k)`` and shows a table. The
simulation also asks a profile for its kinks and for :meth:`Profile.arrival`, the time
``xi`` with ``xi - tau(xi) = b``, where a kink of the solution at ``b`` reappears. A new kind
of delay subclasses :class:`Profile`; a plain callable is refused (its bounds are unknown).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ._format import html_table, num, text_table
from ._validate import finite_scalar, per_edge

#: Slack allowed when a profile's bound is compared with ``taubar`` or ``mu``.
_BOUND_TOL = 1e-12


def _out(t: ArrayLike, values: Any) -> float | np.ndarray:
    """Return a float for a scalar ``t``, an array of the shape of ``t`` otherwise."""
    values = np.broadcast_to(np.asarray(values, dtype=float), np.shape(t))
    return float(values) if np.ndim(t) == 0 else values.copy()


class Profile:
    """A delay ``tau(t)`` of ``t >= 0`` with its exact bounds: the base of every profile.

    A subclass sets ``taubar``, ``tau_min``, ``rate_bound`` and ``timescale`` (how fast tau
    changes) and defines ``__call__`` and ``derivative``, vectorised over arrays; one with
    kinks overrides :meth:`kinks`, and :meth:`left` if ``tau`` jumps.

    Examples
    --------
    >>> tau = Sinusoidal(0.2, 0.05, 0.5)
    >>> xi = tau.arrival([1.0])[0]  # when t - tau(t) reaches 1
    >>> isinstance(tau, Profile), round(float(xi - tau(xi)), 12)
    (True, 1.0)
    """

    taubar: float
    tau_min: float
    rate_bound: float
    timescale: float = math.inf

    def __call__(self, t: ArrayLike) -> float | np.ndarray:  # noqa: D102 # pragma: no cover
        raise NotImplementedError

    derivative = __call__  # tau'(t), the right derivative where it jumps

    def left(self, t: ArrayLike) -> float | np.ndarray:
        """Return the left limit ``tau(t-)``: ``tau(t)`` unless ``tau`` jumps at ``t``."""
        return self(t)

    def kinks(self, t_end: float) -> tuple[np.ndarray, np.ndarray]:
        """Return the times in ``(0, t_end)`` where ``tau`` (order 0) or ``tau'`` (1) jumps."""
        return np.zeros(0), np.zeros(0, dtype=int)

    def arrival(self, b: ArrayLike) -> np.ndarray:
        """Return the first ``xi`` with ``xi - tau(xi) >= b``: Newton, kept in a bracket."""
        b = np.atleast_1d(np.asarray(b, dtype=float))
        lo, hi = b + self.tau_min, b + self.taubar
        x = (lo + hi) / 2
        for _ in range(100):
            g = x - np.asarray(self(x)) - b
            done = np.abs(g) <= 2e-15 * np.maximum(1.0, np.abs(x))
            lo, hi = np.where(g < 0, x, lo), np.where(g >= 0, x, hi)
            if np.all(done | (hi - lo <= 2e-15 * np.maximum(1.0, np.abs(hi)))):
                break
            with np.errstate(divide="ignore", invalid="ignore"):
                newton = x - g / (1.0 - np.asarray(self.derivative(x)))
            x = np.where(done, x, np.where((newton > lo) & (newton < hi), newton, (lo + hi) / 2))
        return np.where(done, x, hi)


@dataclass(frozen=True)
class Constant(Profile):
    """A constant delay ``tau(t) = value >= 0`` (zero is allowed: the edge is undelayed).

    Examples
    --------
    >>> tau = Constant(0.25)
    >>> tau(3.0), tau.taubar, tau.rate_bound, tau.arrival([1.0]).tolist()
    (0.25, 0.25, 0.0, [1.25])
    """

    value: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "value", finite_scalar("a constant delay", self.value))
        if self.value < 0:
            raise ValueError(f"a delay must be >= 0; got the constant {self.value:g}")

    taubar = tau_min = property(lambda self: self.value)
    rate_bound = property(lambda self: 0.0)

    def __call__(self, t: ArrayLike) -> float | np.ndarray:  # noqa: D102
        return _out(t, self.value)

    def derivative(self, t: ArrayLike) -> float | np.ndarray:  # noqa: D102
        return _out(t, 0.0)

    def arrival(self, b: ArrayLike) -> np.ndarray:
        """Return ``b + value`` (exact)."""
        return np.atleast_1d(np.asarray(b, dtype=float)) + self.value


@dataclass(frozen=True)
class Sinusoidal(Profile):
    """``tau(t) = mean + amplitude sin(2 pi frequency t + phase)``, with ``mean >= |amplitude|``.

    ``frequency`` is in cycles per unit time, ``phase`` in radians. ``taubar = mean + |a|``,
    ``tau_min = mean - |a|``, ``rate_bound = 2 pi frequency |a|`` (exact).

    Examples
    --------
    >>> tau = Sinusoidal(mean=0.2, amplitude=0.05, frequency=0.5)
    >>> round(tau.tau_min, 6), round(tau(0.5), 6), round(tau.derivative(0.0), 6)
    (0.15, 0.25, 0.15708)
    """

    mean: float
    amplitude: float
    frequency: float
    phase: float = 0.0

    def __post_init__(self) -> None:
        for name in ("mean", "amplitude", "frequency", "phase"):
            object.__setattr__(self, name, finite_scalar(f"Sinusoidal {name}", getattr(self, name)))
        if self.frequency < 0 or self.mean < abs(self.amplitude):
            raise ValueError(f"Sinusoidal needs frequency >= 0 and mean >= |amplitude| (else the "
                             f"delay goes negative); got {self}")

    taubar = property(lambda self: self.mean + abs(self.amplitude))
    tau_min = property(lambda self: self.mean - abs(self.amplitude))
    rate_bound = property(lambda self: 2 * math.pi * self.frequency * abs(self.amplitude))
    timescale = property(lambda self: 1 / (2 * math.pi * self.frequency)
                         if self.rate_bound > 0 else math.inf)

    def __call__(self, t: ArrayLike) -> float | np.ndarray:  # noqa: D102
        w = 2 * math.pi * self.frequency
        return _out(t, self.mean + self.amplitude * np.sin(w * np.asarray(t, float) + self.phase))

    def derivative(self, t: ArrayLike) -> float | np.ndarray:
        """Return ``2 pi frequency amplitude cos(2 pi frequency t + phase)``."""
        w = 2 * math.pi * self.frequency
        return _out(t, w * self.amplitude * np.cos(w * np.asarray(t, float) + self.phase))


@dataclass(frozen=True, eq=False)
class PiecewiseLinear(Profile):
    """A ``period``-periodic delay, linear on each piece, that may jump between pieces.

    On ``[knots[i], knots[i+1])`` (``knots[0] = 0``, the last piece ends at ``period``) tau
    goes linearly from ``start[i]`` to ``end[i]``; where ``end[i] != start[i+1]`` it jumps
    (right-continuous). A slope of 1 holds the delayed time ``t - tau(t)`` still; a jump down
    is allowed by ``tau' <= mu`` (Theorem 1), a jump up is not (``rate_bound`` is then inf).
    The falsifier of :mod:`lessonlib.beyond.floquet` returns these.

    Examples
    --------
    >>> tau = PiecewiseLinear(knots=[0.0, 1.0], start=[0.0, 0.5], end=[0.5, 0.5], period=2.0)
    >>> tau(0.5), tau(1.5), tau(2.5), tau.left(2.0), tau.taubar, tau.rate_bound
    (0.25, 0.5, 0.25, 0.5, 0.5, 0.5)
    >>> tau.kinks(4.0)[0].tolist(), tau.kinks(4.0)[1].tolist()  # 0: tau jumps, 1: tau' jumps
    ([1.0, 2.0, 3.0], [1, 0, 1])
    """

    knots: ArrayLike
    start: ArrayLike
    end: ArrayLike
    period: float

    def __post_init__(self) -> None:
        period = finite_scalar("PiecewiseLinear period", self.period)
        arrays = [np.array(getattr(self, name), dtype=float).ravel()
                  for name in ("knots", "start", "end")]
        knots, start, end = arrays
        if not period > 0 or len({a.size for a in arrays}) != 1 or not knots.size:
            raise ValueError("PiecewiseLinear needs period > 0 and as many knots, start and end "
                             f"values (at least one); got {[a.size for a in arrays]}")
        lengths = np.diff(np.append(knots, period))
        if knots[0] != 0 or np.any(lengths <= 0) or not np.all(np.isfinite(arrays)):
            raise ValueError("PiecewiseLinear knots must rise from 0 to below the period")
        if min(start.min(), end.min()) < 0:
            raise ValueError("a delay must be >= 0; PiecewiseLinear got a negative value")
        for name, value in zip(("knots", "start", "end", "period"), (*arrays, period), strict=True):
            object.__setattr__(self, name, value)
        object.__setattr__(self, "_slope", (end - start) / lengths)
        scale = 1e-12 * max(1.0, start.max(), end.max())  # a jump, beyond rounding
        object.__setattr__(self, "_jumps", np.abs(np.roll(start, -1) - end) > scale)

    taubar = property(lambda self: float(max(self.start.max(), self.end.max())))
    tau_min = property(lambda self: float(min(self.start.min(), self.end.min())))
    rate_bound = property(lambda self: math.inf if np.any(self._jumps & (np.roll(
        self.start, -1) > self.end)) else float(max(self._slope.max(), 0.0)))
    timescale = property(lambda self: float(np.diff(np.append(self.knots, self.period)).min()))

    def _piece(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        u = np.mod(np.asarray(t, dtype=float), self.period)
        tol = 1e-10 * self.period                         # a knot, to rounding, is a knot
        u = np.where(u >= self.period - tol, 0.0, u)
        i = np.clip(np.searchsorted(self.knots, u + tol, side="right") - 1, 0, self.knots.size - 1)
        return i, np.maximum(u - self.knots[i], 0.0)

    def __call__(self, t: ArrayLike) -> float | np.ndarray:  # noqa: D102
        i, du = self._piece(t)
        return _out(t, self.start[i] + self._slope[i] * du)

    def derivative(self, t: ArrayLike) -> float | np.ndarray:  # noqa: D102
        return _out(t, self._slope[self._piece(t)[0]])

    def left(self, t: ArrayLike) -> float | np.ndarray:
        """Return ``tau(t-)``: the previous piece's end value at a knot."""
        i, du = self._piece(t)
        at_knot = du <= 1e-10 * self.period
        return _out(t, np.where(at_knot, self.end[i - 1], self.start[i] + self._slope[i] * du))

    def arrival(self, b: ArrayLike) -> np.ndarray:
        """Return the first ``xi`` with ``xi - tau(xi) >= b``, exactly: piece by piece."""
        b = np.atleast_1d(np.asarray(b, dtype=float))
        lengths = np.diff(np.append(self.knots, self.period))
        first = np.floor(b.min() / self.period) - 1
        copies = np.arange(first, np.floor((b.max() + self.taubar) / self.period) + 2)
        t0 = (copies[:, None] * self.period + self.knots[None, :]).ravel()  # every piece's start
        g0 = t0 - np.tile(self.start, copies.size)          # t - tau(t) at its start ...
        g1 = t0 + np.tile(lengths - self.end, copies.size)  # ... and at its end
        slope = np.tile(self._slope, copies.size)
        with np.errstate(divide="ignore", invalid="ignore"):
            inside = t0 + (b[:, None] - g0) / (1.0 - slope)
        xi = np.where(g0 >= b[:, None], t0, np.where((g1 >= b[:, None]) & (slope < 1), inside,
                                                     np.inf))
        return xi.min(axis=1)

    def kinks(self, t_end: float) -> tuple[np.ndarray, np.ndarray]:
        """Return the knots in ``(0, t_end)`` where tau jumps (order 0) or bends (order 1)."""
        bends = self._jumps | (np.roll(self._slope, -1) != self._slope)
        reps = np.arange(math.ceil(t_end / self.period) + 1)[:, None] * self.period
        times = (reps + np.roll(self.knots, -1) + np.where(np.arange(self.knots.size) ==
                 self.knots.size - 1, self.period, 0.0))[:, bends].ravel()
        orders = np.broadcast_to(np.where(self._jumps[bends], 0, 1), (reps.size, bends.sum()))
        keep = (times > 0) & (times < t_end)
        return times[keep], orders.ravel()[keep].astype(int)


def _profiles(delays: Any, r: int | None = None) -> tuple[Profile, ...]:
    """Return one profile per edge (a number is a :class:`Constant`), or raise naming the entry."""
    one = isinstance(delays, (str, bytes)) or not isinstance(delays, (Sequence, np.ndarray))
    if one or (r is not None and len(delays) != r):
        got = f"a single {type(delays).__name__}" if one else len(delays)
        raise ValueError(f"delays needs one delay per edge ({'' if r is None else f'r = {r}, '}"
                         f"in Procedure 1 order); got {got}")
    out = []
    for k, d in enumerate(delays):
        if callable(d) and not isinstance(d, Profile):
            raise ValueError(f"delays[{k}] is a plain callable: its bounds and kinks are unknown; "
                             "use a profile of lessonlib.delays or subclass delays.Profile")
        try:
            out.append(d if isinstance(d, Profile) else Constant(d))
        except ValueError as exc:
            raise ValueError(f"delays[{k}]: {exc}") from None
    return tuple(out)


def _evaluate(profiles: Sequence[Profile], t: ArrayLike, left: bool = False) -> np.ndarray:
    """Return ``tau_k(t)`` (left limits if asked), shape ``t.shape + (r,)``; name a failing one."""
    t = np.asarray(t, dtype=float)
    out = np.empty((*t.shape, len(profiles)))
    sines = [k for k, p in enumerate(profiles) if type(p) is Sinusoidal]  # all in one go
    if sines:
        m, a, w, ph = np.array([[p.mean, p.amplitude, 2 * math.pi * p.frequency, p.phase]
                                for p in (profiles[k] for k in sines)]).T
        out[..., sines] = m + a * np.sin(w * t[..., None] + ph)
    for k, p in enumerate(profiles):
        try:
            if type(p) is not Sinusoidal:
                out[..., k] = p.left(t) if left else p(t)
        except Exception as exc:
            raise ValueError(f"delays[{k}]: tau_{k + 1}(t) of {p!r} failed: "
                             f"{type(exc).__name__}: {exc}") from exc
    return out


@dataclass(frozen=True)
class _Fits:
    """Each edge's delay against Theorem 1's ``(taubar_k, mu_k)``, shown as a table.

    ``reasons[k]`` is empty when edge ``k + 1`` fits and says what fails otherwise.

    Examples
    --------
    >>> report = fits([0.25, Sinusoidal(0.15, 0.05, 3.0), 0.16], 0.18, (0.7, 0.8, 0.9))
    >>> report.holds, report.edges, report.reasons[1]
    (False, (False, False, True), "sup tau = 0.2 > taubar = 0.18; sup tau' = 0.9425 > mu = 0.8")
    """

    profiles: tuple[Profile, ...]
    taubar: tuple[float, ...]
    mu: tuple[float, ...]
    reasons: tuple[str, ...]

    edges = property(lambda self: tuple(not why for why in self.reasons),
                     doc="Whether each edge's delay fits its bounds.")
    holds = property(lambda self: all(self.edges), doc="Whether every edge's delay fits.")
    __bool__ = holds.fget  # type: ignore[assignment]

    def _rows(self) -> list[list[str]]:
        return [[str(k + 1), repr(p), num(tb), num(m), "NO" if why else "yes",
                 why or f"{num(p.tau_min)} <= tau <= {num(p.taubar)}, tau' <= {num(p.rate_bound)}"]
                for k, (p, tb, m, why) in enumerate(zip(self.profiles, self.taubar, self.mu,
                                                        self.reasons, strict=True))]

    _HEAD = ("k", "tau_k(t)", "taubar_k", "mu_k", "fits", "why")

    def __str__(self) -> str:
        return text_table(self._HEAD, self._rows())

    __repr__ = __str__

    def _repr_html_(self) -> str:
        return html_table(self._HEAD, self._rows(), "Delays against Theorem 1's bounds")


def fits(delays: Sequence[Any], taubar: ArrayLike, mu: ArrayLike) -> _Fits:
    """Check ``0 <= tau_k(t) <= taubar_k`` and ``tau_k'(t) <= mu_k < 1`` for every edge.

    Parameters
    ----------
    delays : sequence
        One delay per edge in Procedure 1 order: numbers (constant delays) or profiles.
    taubar, mu : array_like
        Theorem 1's bounds, one per edge (a number applies to every edge).

    Examples
    --------
    The delays of the paper's Figure 1 against the bounds it claims:

    >>> from lessonlib import examples
    >>> report = fits(examples.SIM_DELAYS, examples.CLAIMED_TAUBAR, examples.MU_PAPER)
    >>> report.holds, str(report).splitlines()[0].split()
    (True, ['k', 'tau_k(t)', 'taubar_k', 'mu_k', 'fits', 'why'])
    """
    profiles = _profiles(delays)
    tb, mu_ = per_edge("taubar", taubar, len(profiles)), per_edge("mu", mu, len(profiles))
    reasons = ["; ".join(why for bad, why in (
        (m >= 1, f"mu = {num(m)} is not < 1 (Theorem 1 needs mu_k < 1)"),
        (p.tau_min < -_BOUND_TOL, f"tau goes negative (inf tau = {num(p.tau_min)})"),
        (p.taubar > t + _BOUND_TOL * max(1.0, t), f"sup tau = {num(p.taubar)} > taubar = {num(t)}"),
        (p.rate_bound > m + _BOUND_TOL, f"sup tau' = {num(p.rate_bound)} > mu = {num(m)}"),
    ) if bad) for p, t, m in zip(profiles, tb, mu_, strict=True)]
    return _Fits(profiles, tuple(map(float, tb)), tuple(map(float, mu_)), tuple(reasons))
