"""Delay profiles tau_k(t): one per edge, with the bounds that Theorem 1 asks about.

Theorem 1 certifies consensus for every delay with ``0 <= tau_k(t) <= taubar_k`` and
``tau_k'(t) <= mu_k < 1`` (Section III of the paper, the assumption before Procedure 1).
Each profile here knows its own bounds exactly:

==========================  ====================  ===============  =====================
profile                     ``tau(t)``            ``taubar``       ``rate_bound``
==========================  ====================  ===============  =====================
:class:`Constant`           ``c``                 ``c``            ``0``
:class:`Sinusoidal`         ``m + a sin(wt + p)`` ``m + |a|``      ``|a| w``, w = 2 pi f
:class:`Sawtooth`           rises at ``rate``,    ``high``         ``rate``
                            drops ``high -> low``
:class:`RandomPiecewiseLinear`  seeded random     max of knots     max knot slope
                            walk, ``|slope| <= max_rate``
:class:`Sampled`            any callable          **estimated**    **estimated**
==========================  ====================  ===============  =====================

``rate_bound`` is ``sup_t tau'(t)`` (the quantity Theorem 1 bounds by ``mu``; a drop of the
sawtooth has ``tau' = -inf`` and does not count). :meth:`DelayProfile.fits` compares a profile
with ``(taubar_k, mu_k)`` and gives the reason for its verdict; :func:`fits` does it for all
edges and renders a table. Plain floats become :class:`Constant`; plain callables become
:class:`Sampled`, whose bounds are estimated on a grid and say so.

The simulation (:mod:`lessonlib.simulation`) also uses three things each profile provides:
``left(t)`` (the left limit, different from ``tau(t)`` only at a sawtooth drop), ``kinks``
(where ``tau`` or ``tau'`` jumps, so those times can be put on the step grid) and
``arrival(b)``, the solution ``xi`` of ``xi - tau(xi) = b`` (when the delayed argument
``t - tau(t)`` reaches ``b``), which is how a discontinuity at ``b`` propagates.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ._validate import finite_scalar
from ._format import html_table, num, text_table

#: Slack allowed when comparing a profile's bound with ``taubar`` or ``mu``.
BOUND_TOL = 1e-12


def _out(t: ArrayLike, values: np.ndarray) -> float | np.ndarray:
    """Return a float for a scalar ``t`` and an array otherwise."""
    return float(values) if np.ndim(t) == 0 else values




@dataclass(frozen=True)
class Fit:
    """Whether a delay profile sits inside Theorem 1's bounds, and why (truthy when it does).

    Examples
    --------
    >>> fit = Constant(0.25).fits(taubar=0.2, mu=0.7)
    >>> bool(fit), str(fit)
    (False, 'REFUSED: sup tau = 0.25 exceeds taubar = 0.2')
    """

    holds: bool
    reason: str

    def __bool__(self) -> bool:
        return self.holds

    def __str__(self) -> str:
        return f"{'fits' if self.holds else 'REFUSED'}: {self.reason}"


class DelayProfile:
    """Base class of the delay profiles: a function ``tau(t)`` of ``t >= 0`` and its bounds.

    Subclasses set ``taubar`` (``sup tau``), ``tau_min`` (``inf tau``), ``rate_bound``
    (``sup tau'``) and ``timescale`` (the time over which ``tau`` changes appreciably;
    ``inf`` for a constant), and implement ``__call__`` and ``derivative``, both vectorised
    over numpy arrays.

    Examples
    --------
    Every profile answers the two questions of Theorem 1, ``sup tau`` and ``sup tau'``:

    >>> profiles = [Constant(0.25), Sinusoidal(0.2, 0.05, 0.5), Sawtooth(0.1, 0.25, 0.5)]
    >>> all(isinstance(p, DelayProfile) for p in profiles)
    True
    >>> [(round(p.taubar, 4), round(p.rate_bound, 4)) for p in profiles]
    [(0.25, 0.0), (0.25, 0.1571), (0.25, 0.5)]
    """

    #: True when the bounds are estimates from sampling rather than exact.
    estimated: bool = False

    taubar: float
    tau_min: float
    rate_bound: float
    timescale: float

    def __call__(self, t: ArrayLike) -> float | np.ndarray:  # pragma: no cover - abstract
        """Return ``tau(t)`` (right-continuous), vectorised."""
        raise NotImplementedError

    def derivative(self, t: ArrayLike) -> float | np.ndarray:  # pragma: no cover - abstract
        """Return ``tau'(t)`` (right derivative where ``tau'`` jumps), vectorised."""
        raise NotImplementedError

    def left(self, t: ArrayLike) -> float | np.ndarray:
        """Return the left limit ``tau(t-)``; equal to ``tau(t)`` where ``tau`` is continuous."""
        return self(t)

    def kinks(self, t0: float, t1: float) -> tuple[np.ndarray, np.ndarray]:
        """Return the times in ``(t0, t1]`` where ``tau`` jumps or has a kink, and what jumps.

        Returns
        -------
        times : numpy.ndarray
        orders : numpy.ndarray of int
            ``0`` where ``tau`` itself jumps, ``1`` where only ``tau'`` jumps.
        """
        return np.zeros(0), np.zeros(0, dtype=int)

    @property
    def is_zero(self) -> bool:
        """True when ``tau`` is identically zero (the edge is then undelayed)."""
        return False

    def arrival(self, b: ArrayLike) -> np.ndarray:
        """Return the smallest ``xi >= b`` with ``xi - tau(xi) >= b``, for each ``b``.

        ``t - tau(t)`` is increasing when ``tau' < 1``, so ``xi`` solves
        ``xi - tau(xi) = b`` when ``t - tau(t)`` is continuous there, and is the jump time
        when ``t - tau(t)`` jumps over ``b``. Generic method: Newton's method on
        ``g(xi) = xi - tau(xi) - b`` (``g' = 1 - tau' > 0``), safeguarded by bisection on
        the bracket ``[b + tau_min, b + taubar]``.
        """
        b = np.atleast_1d(np.asarray(b, dtype=float))
        lo = b + self.tau_min  # g(lo) <= 0
        hi = b + self.taubar  # g(hi) >= 0
        x = lo.copy()
        tol = 4e-15 * np.maximum(1.0, np.abs(b + self.taubar))
        for _ in range(200):
            g = x - np.asarray(self(x)) - b
            lo = np.where(g < 0, x, lo)
            hi = np.where(g >= 0, x, hi)
            if np.all((np.abs(g) <= tol) | (hi - lo <= tol)):
                break
            slope = 1.0 - np.asarray(self.derivative(x))
            with np.errstate(divide="ignore", invalid="ignore"):
                newton = x - g / slope
            inside = np.isfinite(newton) & (newton > lo) & (newton < hi)
            x = np.where(inside, newton, 0.5 * (lo + hi))
        g = x - np.asarray(self(x)) - b
        return np.where(np.abs(g) <= tol, x, hi)

    # ------------------------------------------------------------------ Theorem 1
    def fits(self, taubar: float, mu: float) -> Fit:
        """Check ``0 <= tau(t) <= taubar`` and ``tau'(t) <= mu < 1`` (Theorem 1's hypotheses).

        Parameters
        ----------
        taubar : float
            The delay bound ``taubar_k`` of the edge.
        mu : float
            The delay-rate bound ``mu_k`` of the edge.

        Returns
        -------
        Fit
            Truthy when the profile fits, with a sentence giving the numbers either way.
            For a :class:`Sampled` profile the sentence says that the bounds are estimates.
        """
        taubar = finite_scalar("taubar", taubar)
        mu = finite_scalar("mu", mu)
        problems = []
        if mu >= 1:
            problems.append(f"mu = {num(mu)} is not < 1, which Theorem 1 requires")
        if self.tau_min < -BOUND_TOL:
            problems.append(f"the delay goes negative (min {num(self.tau_min)})")
        if self.taubar > taubar + BOUND_TOL * max(1.0, taubar):
            problems.append(f"sup tau = {num(self.taubar)} exceeds taubar = {num(taubar)}")
        if self.rate_bound > mu + BOUND_TOL:
            problems.append(f"sup tau' = {num(self.rate_bound)} exceeds mu = {num(mu)}")
        note = " (bounds estimated by sampling, not proven)" if self.estimated else ""
        if problems:
            return Fit(False, "; ".join(problems) + note)
        return Fit(True, f"0 <= {num(self.tau_min)} <= tau(t) <= {num(self.taubar)} <= taubar = "
                         f"{num(taubar)} and tau'(t) <= {num(self.rate_bound)} <= mu = {num(mu)}"
                         + note)

    def describe(self) -> str:
        """One line: what the profile is and its bounds."""
        est = " (estimated)" if self.estimated else ""
        return (f"{self!r}: tau in [{num(self.tau_min)}, {num(self.taubar)}], "
                f"tau' <= {num(self.rate_bound)}{est}")


# ---------------------------------------------------------------------------- profiles
@dataclass(frozen=True)
class Constant(DelayProfile):
    """A constant delay ``tau(t) = value >= 0`` (zero is allowed: the edge is undelayed).

    Examples
    --------
    The delay of edge 1 in the paper's Figure 1 against its claimed bound:

    >>> tau = Constant(0.25)
    >>> tau(3.0), tau.taubar, tau.rate_bound, Constant(0.0).is_zero
    (0.25, 0.25, 0.0, True)
    >>> print(tau.fits(taubar=0.29, mu=0.7))
    fits: 0 <= 0.25 <= tau(t) <= 0.25 <= taubar = 0.29 and tau'(t) <= 0 <= mu = 0.7
    """

    value: float

    def __post_init__(self) -> None:
        v = finite_scalar("a constant delay", self.value)
        if v < 0:
            raise ValueError(f"a delay must be >= 0; got the constant {v}")
        object.__setattr__(self, "value", v)

    @property
    def taubar(self) -> float:  # type: ignore[override]
        """``sup tau = value``."""
        return self.value

    @property
    def tau_min(self) -> float:  # type: ignore[override]
        """``inf tau = value``."""
        return self.value

    @property
    def rate_bound(self) -> float:  # type: ignore[override]
        """``sup tau' = 0``."""
        return 0.0

    @property
    def timescale(self) -> float:  # type: ignore[override]
        """``inf``: a constant never changes."""
        return math.inf

    @property
    def is_zero(self) -> bool:
        """True for ``Constant(0)``."""
        return self.value == 0.0

    def __call__(self, t: ArrayLike) -> float | np.ndarray:
        """Return ``value`` at every ``t``."""
        return _out(t, np.full(np.shape(t), self.value))

    def derivative(self, t: ArrayLike) -> float | np.ndarray:
        """Return ``0`` at every ``t``."""
        return _out(t, np.zeros(np.shape(t)))

    def arrival(self, b: ArrayLike) -> np.ndarray:
        """Return ``b + value`` (exact)."""
        return np.atleast_1d(np.asarray(b, dtype=float)) + self.value


@dataclass(frozen=True)
class Sinusoidal(DelayProfile):
    """``tau(t) = mean + amplitude sin(2 pi frequency t + phase)``.

    Parameters
    ----------
    mean, amplitude : float
        ``mean >= |amplitude|`` keeps the delay non-negative.
    frequency : float
        In cycles per unit time (Hz when t is in seconds), ``>= 0``.
    phase : float
        In radians.

    Notes
    -----
    ``taubar = mean + |amplitude|``; ``rate_bound = 2 pi frequency |amplitude|`` (exact).

    Examples
    --------
    >>> tau = Sinusoidal(mean=0.2, amplitude=0.05, frequency=0.5)
    >>> round(tau.taubar, 6), round(tau.tau_min, 6), round(tau.rate_bound, 6)  # 2 pi 0.5 0.05
    (0.25, 0.15, 0.15708)
    >>> round(tau(0.5), 6), round(tau.derivative(0.0), 6)
    (0.25, 0.15708)
    >>> bool(tau.fits(taubar=0.29, mu=0.7)), bool(tau.fits(taubar=0.29, mu=0.1))
    (True, False)
    """

    mean: float
    amplitude: float
    frequency: float
    phase: float = 0.0

    def __post_init__(self) -> None:
        for name in ("mean", "amplitude", "frequency", "phase"):
            object.__setattr__(self, name, finite_scalar(f"Sinusoidal {name}", getattr(self, name)))
        if self.frequency < 0:
            raise ValueError(f"Sinusoidal frequency must be >= 0; got {self.frequency}")
        if self.mean < abs(self.amplitude):
            raise ValueError(
                f"Sinusoidal delay goes negative: mean {self.mean} < |amplitude| "
                f"{abs(self.amplitude)} (a delay must be >= 0)"
            )

    @property
    def _omega(self) -> float:
        return 2.0 * math.pi * self.frequency

    @property
    def taubar(self) -> float:  # type: ignore[override]
        """``mean + |amplitude|``."""
        return self.mean + abs(self.amplitude)

    @property
    def tau_min(self) -> float:  # type: ignore[override]
        """``mean - |amplitude|``."""
        return self.mean - abs(self.amplitude)

    @property
    def rate_bound(self) -> float:  # type: ignore[override]
        """``2 pi frequency |amplitude|``."""
        return self._omega * abs(self.amplitude)

    @property
    def timescale(self) -> float:  # type: ignore[override]
        """``1 / (2 pi frequency)`` (``inf`` when nothing varies)."""
        w = self._omega
        return math.inf if w == 0 or self.amplitude == 0 else 1.0 / w

    @property
    def is_zero(self) -> bool:
        """True when mean and amplitude are both zero."""
        return self.mean == 0.0

    def __call__(self, t: ArrayLike) -> float | np.ndarray:
        """Return ``mean + amplitude sin(2 pi frequency t + phase)``."""
        t_ = np.asarray(t, dtype=float)
        return _out(t, self.mean + self.amplitude * np.sin(self._omega * t_ + self.phase))

    def derivative(self, t: ArrayLike) -> float | np.ndarray:
        """Return ``2 pi frequency amplitude cos(2 pi frequency t + phase)``."""
        t_ = np.asarray(t, dtype=float)
        w = self._omega
        return _out(t, w * self.amplitude * np.cos(w * t_ + self.phase))


#: Fractions of a sawtooth period this close to a drop count as the drop itself.
_SNAP = 1e-10


@dataclass(frozen=True)
class Sawtooth(DelayProfile):
    """A delay that rises from ``low`` at slope ``rate`` to ``high``, then drops back to ``low``.

    ``tau(t) = low + rate * ((t + offset) mod P)`` with period ``P = (high - low) / rate``;
    the drops (at ``t = m P - offset``) are where ``tau`` jumps down, a standard test case
    for time-varying delays: ``tau' = rate`` between drops, so ``rate_bound = rate``.
    ``tau`` is right-continuous: it equals ``low`` at a drop.

    Examples
    --------
    From 0.1 up to 0.25 at slope 0.5, then back: period 0.3, ``tau' = 0.5`` between drops:

    >>> tau = Sawtooth(low=0.1, high=0.25, rate=0.5)
    >>> tau.period, tau.taubar, tau.rate_bound
    (0.3, 0.25, 0.5)
    >>> round(tau(0.15), 6), tau.left(0.3), tau(0.3)  # at the drop t = 0.3: high, then low
    (0.175, 0.25, 0.1)
    >>> [round(float(t), 6) for t in tau.kinks(0.0, 1.0)[0]]
    [0.3, 0.6, 0.9]
    >>> print(tau.fits(taubar=0.29, mu=0.4))
    REFUSED: sup tau' = 0.5 exceeds mu = 0.4
    """

    low: float
    high: float
    rate: float
    offset: float = 0.0

    def __post_init__(self) -> None:
        for name in ("low", "high", "rate", "offset"):
            object.__setattr__(self, name, finite_scalar(f"Sawtooth {name}", getattr(self, name)))
        if self.low < 0:
            raise ValueError(f"Sawtooth low must be >= 0 (a delay); got {self.low}")
        if not self.high > self.low:
            raise ValueError(f"Sawtooth needs high > low; got low {self.low}, high {self.high}"
                             " (use Constant for a constant delay)")
        if not self.rate > 0:
            raise ValueError(f"Sawtooth rate must be > 0; got {self.rate}")

    @property
    def period(self) -> float:
        """``P = (high - low) / rate``."""
        return (self.high - self.low) / self.rate

    @property
    def taubar(self) -> float:  # type: ignore[override]
        """``high`` (approached just before each drop)."""
        return self.high

    @property
    def tau_min(self) -> float:  # type: ignore[override]
        """``low``."""
        return self.low

    @property
    def rate_bound(self) -> float:  # type: ignore[override]
        """``rate``."""
        return self.rate

    @property
    def timescale(self) -> float:  # type: ignore[override]
        """The period."""
        return self.period

    def _phase(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Return the fraction of the period in [0, 1) and whether ``t`` is (within snap) a drop."""
        u = (np.asarray(t, dtype=float) + self.offset) / self.period
        frac = u - np.floor(u)
        at_drop = (frac < _SNAP) | (frac > 1.0 - _SNAP)
        return np.where(at_drop, 0.0, frac), at_drop

    def __call__(self, t: ArrayLike) -> float | np.ndarray:
        """Return ``low + (high - low) * fraction of the period`` (``low`` at a drop)."""
        frac, _ = self._phase(t)
        return _out(t, self.low + (self.high - self.low) * frac)

    def left(self, t: ArrayLike) -> float | np.ndarray:
        """Return ``tau(t-)``: ``high`` at a drop, ``tau(t)`` elsewhere."""
        frac, at_drop = self._phase(t)
        return _out(t, np.where(at_drop, self.high, self.low + (self.high - self.low) * frac))

    def derivative(self, t: ArrayLike) -> float | np.ndarray:
        """Return ``rate`` (the right derivative, also at the drops)."""
        return _out(t, np.full(np.shape(t), self.rate))

    def _drop(self, m: np.ndarray) -> np.ndarray:
        return m * self.period - self.offset

    def kinks(self, t0: float, t1: float) -> tuple[np.ndarray, np.ndarray]:
        """Return the drops in ``(t0, t1]`` (order 0: ``tau`` jumps)."""
        P = self.period
        m0 = math.floor((t0 + self.offset) / P) + 1
        m1 = math.floor((t1 + self.offset) / P)
        times = self._drop(np.arange(m0, m1 + 1, dtype=float))
        times = times[(times > t0) & (times <= t1)]
        return times, np.zeros(times.size, dtype=int)

    def arrival(self, b: ArrayLike) -> np.ndarray:
        """Return ``xi`` of ``xi - tau(xi) = b`` in closed form, or the next drop if it jumps over.

        On the tooth starting at drop ``t_m``, ``t - tau(t) = (1 - rate) t + rate t_m - low``
        rises from ``t_m - low`` to ``t_m + P - high`` and jumps to ``t_{m+1} - low``.
        """
        b = np.atleast_1d(np.asarray(b, dtype=float))
        P = self.period
        m = np.floor((b + self.low + self.offset) / P)
        tm = self._drop(m)
        inside = b <= tm + P - self.high
        xi = (b + self.low - self.rate * tm) / (1.0 - self.rate) if self.rate < 1 else tm + P
        return np.where(inside, xi, tm + P)


@dataclass(frozen=True)
class RandomPiecewiseLinear(DelayProfile):
    """A seeded random piecewise-linear delay in ``[low, high]`` with ``|tau'| <= max_rate``.

    Knots every ``segment`` time units on ``[0, horizon]``; the first value is uniform in
    ``[low, high]`` and each next one moves by ``U(-1, 1) * max_rate * segment``, clipped to
    ``[low, high]`` (clipping only shortens a move, so the slope bound holds). After
    ``horizon`` the delay stays at its last value. ``taubar``, ``tau_min`` and
    ``rate_bound`` are those of the realised knots (exact, and within the requested bounds).

    Examples
    --------
    >>> tau = RandomPiecewiseLinear(low=0.1, high=0.3, max_rate=0.5, segment=0.7, seed=0)
    >>> 0.1 <= tau.tau_min <= tau.taubar <= 0.3, tau.rate_bound <= 0.5
    (True, True)
    >>> tau.knots[0][:3].tolist()
    [0.0, 0.7, 1.4]
    """

    low: float
    high: float
    max_rate: float
    segment: float = 1.0
    seed: int = 0
    horizon: float = 100.0
    _t: np.ndarray = field(init=False, repr=False, compare=False)
    _v: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("low", "high", "max_rate", "segment", "horizon"):
            object.__setattr__(self, name, finite_scalar(f"RandomPiecewiseLinear {name}",
                                                   getattr(self, name)))
        if self.low < 0 or self.high < self.low:
            raise ValueError(f"RandomPiecewiseLinear needs 0 <= low <= high; got low {self.low},"
                             f" high {self.high}")
        if self.max_rate < 0 or self.segment <= 0 or self.horizon <= 0:
            raise ValueError("RandomPiecewiseLinear needs max_rate >= 0, segment > 0 and "
                             f"horizon > 0; got {self.max_rate}, {self.segment}, {self.horizon}")
        rng = np.random.default_rng(self.seed)
        n = math.ceil(self.horizon / self.segment)
        steps = rng.uniform(-1.0, 1.0, n) * self.max_rate * self.segment
        v = np.empty(n + 1)
        v[0] = rng.uniform(self.low, self.high)
        for j in range(n):
            v[j + 1] = min(self.high, max(self.low, v[j] + steps[j]))
        t = np.arange(n + 1) * self.segment
        for name, arr in (("_t", t), ("_v", v)):
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)

    @property
    def knots(self) -> tuple[np.ndarray, np.ndarray]:
        """The knot times and values ``(t_j, tau(t_j))``."""
        return self._t, self._v

    @property
    def taubar(self) -> float:  # type: ignore[override]
        """Largest knot value."""
        return float(self._v.max())

    @property
    def tau_min(self) -> float:  # type: ignore[override]
        """Smallest knot value."""
        return float(self._v.min())

    @property
    def _slopes(self) -> np.ndarray:
        return np.diff(self._v) / np.diff(self._t)

    @property
    def rate_bound(self) -> float:  # type: ignore[override]
        """Largest knot slope (at least 0: the delay is constant after ``horizon``)."""
        return max(0.0, float(self._slopes.max(initial=0.0)))

    @property
    def timescale(self) -> float:  # type: ignore[override]
        """The segment length."""
        return self.segment

    def __call__(self, t: ArrayLike) -> float | np.ndarray:
        """Return the linear interpolation of the knots (constant after ``horizon``)."""
        return _out(t, np.interp(np.asarray(t, dtype=float), self._t, self._v))

    def derivative(self, t: ArrayLike) -> float | np.ndarray:
        """Return the slope of the segment containing ``t`` (right derivative at knots)."""
        t_ = np.asarray(t, dtype=float)
        idx = np.searchsorted(self._t, t_, side="right") - 1
        slopes = np.concatenate(([0.0], self._slopes, [0.0]))
        return _out(t, slopes[np.clip(idx + 1, 0, slopes.size - 1)])

    def kinks(self, t0: float, t1: float) -> tuple[np.ndarray, np.ndarray]:
        """Return the knots in ``(t0, t1]`` where the slope changes (order 1: ``tau'`` jumps)."""
        slopes = np.concatenate((self._slopes, [0.0]))
        change = np.abs(np.diff(slopes)) > 0
        times = self._t[1:][change]
        times = times[(times > t0) & (times <= t1)]
        return times, np.ones(times.size, dtype=int)

    def arrival(self, b: ArrayLike) -> np.ndarray:
        """Return ``xi`` of ``xi - tau(xi) = b`` exactly: ``t - tau(t)`` is piecewise linear."""
        b = np.atleast_1d(np.asarray(b, dtype=float))
        g = self._t - self._v
        if np.any(np.diff(g) <= 0):  # tau' >= 1 somewhere: no monotone inverse
            return super().arrival(b)
        xi = np.interp(b, g, self._t)
        return np.where(b > g[-1], b + self._v[-1], xi)


class Sampled(DelayProfile):
    """A plain callable ``tau(t)``, with bounds and rate **estimated** by sampling.

    Parameters
    ----------
    func : callable
        ``tau(t)`` of a float ``t`` (vectorised over arrays if it can be; it is called point
        by point otherwise).
    t_end : float
        The bounds are estimated on ``[0, t_end]``.
    samples : int, optional
        Number of sample points (default ``max(2001, 200 t_end + 1)``, at most 200001).

    Notes
    -----
    ``taubar`` and ``tau_min`` are the extreme sampled values, ``rate_bound`` the largest
    difference quotient between neighbouring samples. They can miss narrow peaks, so
    :meth:`fits` says the verdict rests on estimates. Kinks are not known, so a simulation
    with such a delay tracks only the breakpoints that come from ``t = 0``.

    Examples
    --------
    >>> import numpy as np
    >>> tau = Sampled(lambda t: 0.2 + 0.05 * np.sin(t), t_end=20.0)
    >>> tau
    Sampled(<lambda>, estimated from 4001 samples on [0, 20])
    >>> tau.estimated, round(tau.taubar, 4), round(tau.rate_bound, 4)
    (True, 0.25, 0.05)
    >>> str(tau.fits(taubar=0.29, mu=0.7)).endswith("(bounds estimated by sampling, not proven)")
    True
    """

    estimated = True

    def __init__(self, func: Callable[[float], float], t_end: float,
                 samples: int | None = None) -> None:
        if not callable(func):
            raise ValueError(f"a delay must be a number, a DelayProfile or a callable; "
                             f"got {type(func).__name__}")
        t_end = finite_scalar("t_end", t_end)
        if t_end <= 0:
            raise ValueError(f"t_end must be > 0 to sample a delay; got {t_end}")
        n = samples if samples is not None else min(200_001, max(2001, int(200 * t_end) + 1))
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 3:
            raise ValueError(f"samples must be an integer >= 3; got {samples!r}")
        self._func = func
        self._t_end = t_end
        self._n = int(n)
        ts = np.linspace(0.0, t_end, int(n))
        vals = self(ts)
        slopes = np.diff(vals) / np.diff(ts)
        self._bounds = (float(vals.min()), float(vals.max()), float(max(0.0, slopes.max())))
        self.timescale = t_end / 100.0  # unknown: a conservative guess for the step size

    @property
    def func(self) -> Callable[[float], float]:
        """The wrapped callable."""
        return self._func

    @property
    def tau_min(self) -> float:  # type: ignore[override]
        """Smallest sampled value (an estimate)."""
        return self._bounds[0]

    @property
    def taubar(self) -> float:  # type: ignore[override]
        """Largest sampled value (an estimate)."""
        return self._bounds[1]

    @property
    def rate_bound(self) -> float:  # type: ignore[override]
        """Largest difference quotient of neighbouring samples (an estimate)."""
        return self._bounds[2]

    def __repr__(self) -> str:
        name = getattr(self._func, "__name__", type(self._func).__name__)
        return f"Sampled({name}, estimated from {self._n} samples on [0, {num(self._t_end)}])"

    def __call__(self, t: ArrayLike) -> float | np.ndarray:
        """Call the wrapped function (vectorised if it accepts arrays); check the values."""
        t_ = np.asarray(t, dtype=float)
        try:
            vals = np.asarray(self._func(t_), dtype=float)
            if vals.shape != t_.shape:
                raise ValueError
        except Exception:
            try:
                vals = np.array([float(self._func(float(s))) for s in t_.ravel()]).reshape(
                    t_.shape)
            except Exception as exc:  # the user's own error: shown, and chained as the cause
                raise ValueError(f"the delay callable {self!r} failed: "
                                 f"{type(exc).__name__}: {exc}") from exc
        if not np.all(np.isfinite(vals)):
            bad = t_.ravel()[~np.isfinite(vals.ravel())][0]
            raise ValueError(f"the delay callable returned a non-finite value at t = {bad:g}")
        if np.any(vals < 0):
            bad = np.flatnonzero(vals.ravel() < 0)[0]
            raise ValueError(f"the delay callable is negative at t = {t_.ravel()[bad]:g}: "
                             f"{vals.ravel()[bad]:g} (a delay must be >= 0)")
        return _out(t, vals)

    def derivative(self, t: ArrayLike) -> float | np.ndarray:
        """Central difference quotient with step ``1e-6 max(1, |t|)`` (one-sided at 0)."""
        t_ = np.asarray(t, dtype=float)
        h = 1e-6 * np.maximum(1.0, np.abs(t_))
        lo = np.maximum(t_ - h, 0.0)
        return _out(t, (np.asarray(self(t_ + h)) - np.asarray(self(lo))) / (t_ + h - lo))

    def arrival(self, b: ArrayLike) -> np.ndarray:
        """Solve ``xi - tau(xi) = b`` by bisection (the bounds are only estimates)."""
        b = np.atleast_1d(np.asarray(b, dtype=float))
        lo = b.copy()
        hi = b + self.taubar + 1e-9
        for _ in range(60):  # widen until g(hi) >= 0
            short = hi - np.asarray(self(hi)) - b < 0
            if not short.any():
                break
            hi = np.where(short, hi + 2 * (hi - b) + 1e-3, hi)
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            pos = mid - np.asarray(self(mid)) - b >= 0
            hi = np.where(pos, mid, hi)
            lo = np.where(pos, lo, mid)
            if np.all(hi - lo <= 4e-15 * np.maximum(1.0, np.abs(b))):
                break
        return hi


# ------------------------------------------------------------------ many at once
def evaluate(profiles: Sequence[DelayProfile], t: ArrayLike, left: bool = False) -> np.ndarray:
    """Return ``tau_k(t)`` for every profile at every time, shape ``(len(t), len(profiles))``.

    Constant and sinusoidal profiles are evaluated together in one numpy expression (a ring
    of hundreds of edges has hundreds of them); other profiles one by one, each distinct
    object once. ``left=True`` gives the left limits ``tau_k(t-)``.

    Examples
    --------
    One row per time, one column per edge (Procedure 1 order):

    >>> profiles = [Constant(0.1), Sinusoidal(0.2, 0.05, 0.5), Sawtooth(0.1, 0.25, 0.5)]
    >>> evaluate(profiles, [0.0, 0.3]).round(4).tolist()
    [[0.1, 0.2, 0.1], [0.1, 0.2405, 0.1]]
    >>> float(evaluate(profiles, [0.3], left=True)[0, 2])  # the sawtooth just before its drop
    0.25
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    out = np.empty((t.size, len(profiles)))
    const = [k for k, p in enumerate(profiles) if type(p) is Constant]
    if const:
        out[:, const] = np.array([profiles[k].value for k in const])
    sines = [k for k, p in enumerate(profiles) if type(p) is Sinusoidal]
    if sines:
        par = np.array([(p.mean, p.amplitude, p._omega, p.phase)
                        for p in (profiles[k] for k in sines)]).T
        out[:, sines] = par[0] + par[1] * np.sin(np.multiply.outer(t, par[2]) + par[3])
    seen: dict[int, list[int]] = {}
    for k, p in enumerate(profiles):
        if type(p) not in (Constant, Sinusoidal):
            seen.setdefault(id(p), []).append(k)
    for ks in seen.values():
        p = profiles[ks[0]]
        out[:, ks] = np.asarray(p.left(t) if left else p(t), dtype=float)[:, None]
    return out


# --------------------------------------------------------------------------- conversion
def as_profile(value: Any, t_end: float | None = None) -> DelayProfile:
    """Return ``value`` as a :class:`DelayProfile`.

    A profile is returned as it is, a real number becomes :class:`Constant`, and a callable
    becomes :class:`Sampled` on ``[0, t_end]`` (which is then required).

    Examples
    --------
    >>> as_profile(0.16)
    Constant(value=0.16)
    >>> type(as_profile(lambda t: 0.1, t_end=5.0)).__name__
    'Sampled'
    """
    if isinstance(value, DelayProfile):
        return value
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"a delay must be a number, a DelayProfile or a callable; got {value!r}")
    if isinstance(value, (int, float, np.integer, np.floating)):
        return Constant(float(value))
    if callable(value):
        if t_end is None:
            raise ValueError("a callable delay needs t_end (the interval on which its bounds "
                             "are estimated)")
        return Sampled(value, t_end)
    raise ValueError(f"a delay must be a number, a DelayProfile or a callable; "
                     f"got {type(value).__name__} {value!r}")


def as_profiles(delays: Any, r: int, t_end: float | None = None,
                labels: Sequence[str] | None = None) -> tuple[DelayProfile, ...]:
    """Return one :class:`DelayProfile` per edge, checking their number.

    Parameters
    ----------
    delays : sequence
        ``r`` entries (numbers, profiles or callables), in Procedure 1 order.
    r : int
        Number of edges.
    t_end : float, optional
        Sampling interval for callables.
    labels : sequence of str, optional
        A name per edge for the error messages.

    Examples
    --------
    >>> as_profiles([0.29, 0.18, Sawtooth(0.1, 0.25, 0.5)], r=3)
    (Constant(value=0.29), Constant(value=0.18), Sawtooth(low=0.1, high=0.25, rate=0.5, offset=0.0))
    >>> as_profiles([0.1, 0.1], r=3)
    Traceback (most recent call last):
    ...
    ValueError: delays needs one delay per edge (r = 3, in Procedure 1 order); got 2
    """
    if isinstance(delays, (DelayProfile, int, float, np.integer, np.floating)) or callable(delays):
        raise ValueError(f"delays needs one delay per edge (r = {r}, in Procedure 1 order); "
                         f"got a single {type(delays).__name__}")
    try:
        items = list(delays)
    except TypeError:
        raise ValueError(f"delays must be a sequence of r = {r} delays; got "
                         f"{type(delays).__name__}") from None
    if len(items) != r:
        raise ValueError(f"delays needs one delay per edge (r = {r}, in Procedure 1 order); "
                         f"got {len(items)}")
    out = []
    for k, item in enumerate(items):
        name = labels[k] if labels is not None else f"delay {k + 1}"
        try:
            out.append(as_profile(item, t_end))
        except ValueError as exc:
            raise ValueError(f"{name}: {exc}") from None
    return tuple(out)


# ---------------------------------------------------------------------- Theorem 1 table
@dataclass(frozen=True)
class BoundsReport:
    """Per-edge :class:`Fit` of the delays against ``(taubar_k, mu_k)``; truthy if all fit.

    Examples
    --------
    A sinusoidal delay on edge 2 that exceeds both of the paper's bounds for that edge:

    >>> report = fits([0.25, Sinusoidal(0.15, 0.05, 3.0), 0.16], (0.29, 0.18, 0.18),
    ...               (0.7, 0.8, 0.9))
    >>> bool(report), [bool(f) for f in report.fits]
    (False, [True, False, True])
    >>> print(report.fits[1])
    REFUSED: sup tau = 0.2 exceeds taubar = 0.18; sup tau' = 0.9425 exceeds mu = 0.8
    """

    profiles: tuple[DelayProfile, ...]
    taubar: tuple[float, ...]
    mu: tuple[float, ...]
    fits: tuple[Fit, ...]

    @property
    def holds(self) -> bool:
        """Whether every edge's delay fits its bounds."""
        return all(self.fits)

    def __bool__(self) -> bool:
        return self.holds

    def _rows(self) -> list[list[str]]:
        return [[str(k + 1), repr(p), num(tb), num(m), "yes" if f.holds else "NO", f.reason]
                for k, (p, tb, m, f) in enumerate(
                    zip(self.profiles, self.taubar, self.mu, self.fits, strict=True))]

    _HEADER = ("k", "tau_k(t)", "taubar_k", "mu_k", "fits", "why")

    def __str__(self) -> str:
        return text_table(self._HEADER, self._rows())

    def __repr__(self) -> str:
        return str(self)

    def _repr_html_(self) -> str:
        return html_table(self._HEADER, self._rows(), "Delays against Theorem 1's bounds")


def fits(delays: Any, taubar: ArrayLike, mu: ArrayLike, t_end: float | None = None) -> BoundsReport:
    """Check every edge's delay against Theorem 1's ``tau_k(t) <= taubar_k``, ``tau_k' <= mu_k``.

    Parameters
    ----------
    delays : sequence
        One delay per edge (numbers, profiles or callables), Procedure 1 order.
    taubar, mu : array_like, shape (r,)
        The bounds, one per edge.
    t_end : float, optional
        Sampling interval for callables.

    Examples
    --------
    The delays of the paper's Figure 1 against the bounds it claims from its LMI:

    >>> from lessonlib import examples
    >>> report = fits(examples.SIM_DELAYS, examples.CLAIMED_TAUBAR, examples.MU_PAPER)
    >>> report.holds
    True
    >>> print(report)  # doctest: +ELLIPSIS, +NORMALIZE_WHITESPACE
    k  tau_k(t)              taubar_k  mu_k  fits  why
    -  --------------------  --------  ----  ----  ---------------------------------------...
    """
    tb = np.atleast_1d(np.asarray(taubar, dtype=float))
    mu_ = np.atleast_1d(np.asarray(mu, dtype=float))
    if tb.ndim != 1 or mu_.shape != tb.shape:
        raise ValueError(f"taubar and mu need one value per edge each; got shapes {tb.shape} and "
                         f"{mu_.shape}")
    profiles = as_profiles(delays, tb.size, t_end)
    return BoundsReport(profiles, tuple(map(float, tb)), tuple(map(float, mu_)),
                        tuple(p.fits(t, m) for p, t, m in zip(profiles, tb, mu_, strict=True)))
