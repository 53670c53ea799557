"""Cost estimates before long computations: run, or refuse with the estimate and the option.

One convention for every public computation whose cost grows with the problem (the
simulation, the exact roots and margins, the LMI checks and searches, the sweeps over grids):
before starting it estimates its time (and memory, where that is what runs out) from the
sizes it is given, and

* runs, when the estimate is within :data:`BUDGET` seconds and :data:`MEMORY_BUDGET` bytes;
* otherwise refuses with a ``ValueError`` that states the sizes, the estimate, the limit and
  the keyword that allows it: ``allow_large=True``.

An allowed run estimated to take more than :data:`PROGRESS_AFTER` seconds prints a line of
progress now and then (plain text: it shows in a notebook cell and in a terminal alike);
every such function also takes ``progress=callback``, called as ``callback(fraction, text)``,
so a teaching layer can show a bar instead. A few limits are hard (cvxpy's 32-bit index of
a parametrized problem, beyond which its compiler aborts the process): no keyword lifts them
and the message says what to change instead.

The estimates are rough (a factor of two or three either way) and rest on the machine
speeds measured by ``benchmarks/limits.py``, which also prints, for each computation, the
largest problem it accepts by default and its time there.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass

#: Estimated seconds above which a computation refuses unless ``allow_large=True``.
BUDGET = 60.0
#: Estimated bytes of memory above which a computation refuses unless ``allow_large=True``.
MEMORY_BUDGET = 2.0 * 2**30
#: Allowed runs estimated longer than this print their progress (unless given a callback).
PROGRESS_AFTER = 10.0
#: Dense linear algebra speed assumed by the estimates, flop/s (``benchmarks/limits.py``).
FLOPS = 1e9

Progress = Callable[[float, str], None]


def duration(seconds: float) -> str:
    """Format a duration for a message: ``"0.4 s"``, ``"12 min"``, ``"3.1 h"``."""
    if seconds < 120:
        return f"{seconds:.2g} s"
    if seconds < 7200:
        return f"{seconds / 60:.3g} min"
    return f"{seconds / 3600:.3g} h"


def size(nbytes: float) -> str:
    """Format a memory size: ``"350 MB"``, ``"4.2 GB"``."""
    if nbytes < 2**30:
        return f"{nbytes / 2**20:.3g} MB"
    return f"{nbytes / 2**30:.3g} GB"


@dataclass(frozen=True)
class Cost:
    """The estimated cost of one call: what, how long, how much memory, and from which sizes.

    Attributes
    ----------
    what : str
        The computation (its public name).
    seconds : float
        Estimated time.
    nbytes : float
        Estimated peak memory of its large arrays (0 when negligible).
    detail : str
        The sizes the estimate rests on, in words.
    """

    what: str
    seconds: float
    detail: str
    nbytes: float = 0.0

    def __add__(self, other: Cost) -> Cost:
        return Cost(self.what, self.seconds + other.seconds, self.detail,
                    max(self.nbytes, other.nbytes))

    def times(self, count: float, detail: str) -> Cost:
        """Return the cost of ``count`` such calls, described by ``detail``."""
        return Cost(self.what, self.seconds * count, f"{detail}; each {self.detail}",
                    self.nbytes)

    @property
    def large(self) -> bool:
        """Whether the estimate is above the default limits."""
        return self.seconds > BUDGET or self.nbytes > MEMORY_BUDGET

    def check(self, allow_large: bool) -> None:
        """Return if the call may run; else raise ``ValueError`` with the estimate.

        Raises
        ------
        ValueError
            When the estimate exceeds :data:`BUDGET` or :data:`MEMORY_BUDGET` and
            ``allow_large`` is False.
        """
        if allow_large or not self.large:
            return
        over = []
        if self.seconds > BUDGET:
            over.append(f"about {duration(self.seconds)}, above the default limit of "
                        f"{duration(BUDGET)}")
        if self.nbytes > MEMORY_BUDGET:
            over.append(f"about {size(self.nbytes)} of memory, above the default limit of "
                        f"{size(MEMORY_BUDGET)}")
        raise ValueError(f"{self.what}: {self.detail}: estimated {' and '.join(over)}. Pass "
                         "allow_large=True to run it anyway (a long run prints its progress), "
                         "or make the problem smaller")

    def reporter(self, progress: Progress | None) -> Progress | None:
        """Return the progress callback to use: the caller's, or a printer for a long run."""
        if progress is not None:
            return progress
        if self.seconds < PROGRESS_AFTER:
            return None
        return Printer(self.what, self.seconds)


class Printer:
    """Print ``what: 40% (text), about 3 min left`` at most every few seconds (to stdout)."""

    EVERY = 5.0

    def __init__(self, what: str, estimate: float) -> None:
        self.what, self.estimate = what, estimate
        self.start = time.perf_counter()
        self.last = -self.EVERY
        print(f"{what}: estimated {duration(estimate)}; progress follows", flush=True)

    def __call__(self, fraction: float, text: str = "") -> None:
        now = time.perf_counter() - self.start
        if now - self.last < self.EVERY and fraction < 1:
            return
        self.last = now
        left = now * (1 - fraction) / fraction if fraction > 0 else self.estimate
        tail = f" ({text})" if text else ""
        end = "done" if fraction >= 1 else f"about {duration(left)} left"
        print(f"{self.what}: {100 * fraction:.0f}%{tail}, {end}", file=sys.stdout, flush=True)


def eig_seconds(m: float) -> float:
    """Estimated time of the eigenvalues of a dense nonsymmetric ``m x m`` matrix (10 m^3)."""
    return 10.0 * float(m) ** 3 / FLOPS


#: cvxpy compiles a parametrized (DPP) problem into a tensor indexed by 32-bit integers:
#: rows x (variables + 1) x (parameter entries + 1) beyond this and its C++ compiler aborts
#: the whole process (std::bad_alloc), measured on Theorem 1's LMI (benchmarks/limits.py).
CVXPY_INDEX_LIMIT = 2**31 - 1
