"""One guard for the computations that can run for minutes.

LMI searches and regions, the roots of large networks and long simulations estimate their
cost before they start; above :data:`LIMIT_SECONDS` or :data:`LIMIT_BYTES` they raise
:class:`TooLarge`, which says the estimate and how to go on (``with lessonlib.no_limits():``).
Nothing else in lessonlib carries a cost option.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager

#: Estimated seconds and bytes above which a computation is refused.
LIMIT_SECONDS, LIMIT_BYTES = 60.0, 2e9
#: Rough speed of this kind of dense linear algebra on a laptop core (floating point per s).
FLOPS = 2e9

_lifted = threading.local()


class TooLarge(ValueError):
    """A computation refused because its estimated cost is above the limits."""


@contextmanager
def no_limits() -> Iterator[None]:
    """Lift the limits of :func:`check` inside the ``with`` block (this thread only).

    Examples
    --------
    >>> import lessonlib as ll
    >>> with ll.no_limits():
    ...     check("a big search", seconds=1e4)
    >>> check("a big search", seconds=1e4)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    lessonlib._guard.TooLarge: a big search is estimated at 1e+04 s ...
    """
    depth = getattr(_lifted, "depth", 0)
    _lifted.depth = depth + 1
    try:
        yield
    finally:
        _lifted.depth = depth


def check(what: str, seconds: float, nbytes: float = 0.0) -> None:
    """Raise :class:`TooLarge` when ``what`` is estimated above the limits (unless lifted)."""
    if getattr(_lifted, "depth", 0) or (seconds <= LIMIT_SECONDS and nbytes <= LIMIT_BYTES):
        return
    raise TooLarge(f"{what} is estimated at {seconds:.2g} s and {nbytes / 1e9:.2g} GB, above "
                   f"the limits of {LIMIT_SECONDS:g} s and {LIMIT_BYTES / 1e9:g} GB; make it "
                   "smaller, or run it inside `with lessonlib.no_limits():`")
