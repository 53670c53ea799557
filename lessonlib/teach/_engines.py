"""Theorem 1's compiled LMIs for one demo: each form compiled once, the next ones ahead of time.

A demo that solves Theorem 1 on every move keeps its own :class:`lessonlib.lmi.Theorem1`
per (system, variant, structure): compiling one (cvxpy's canonicalisation) costs several
moves' worth of time, so the first switch to another form would stall. :meth:`Engines.prepare`
compiles the forms a student is likely to try next in one background thread; asking for a
form that is still being compiled waits for it, which is never longer than compiling it
then. The demo's own engines are never shared with a background job of another module
(:func:`lessonlib.lmi.region` uses :func:`lessonlib.lmi.compiled`), so two threads never
solve with one compiled problem.
"""

from __future__ import annotations

import re
import threading
from collections.abc import Iterable
from concurrent.futures import Future, ThreadPoolExecutor

from .. import lmi
from ..system import MultiAgentSystem


class Engines:
    """Compiled Theorem 1 LMIs by (system, variant, structure), some compiled in the background.

    Examples
    --------
    >>> import lessonlib as ll
    >>> engines = Engines()
    >>> system = ll.examples.repaired().system
    >>> engines.get(system, "sound", "kron") is engines.get(system, "sound", "kron")
    True
    """

    def __init__(self) -> None:
        self._futures: dict[tuple[MultiAgentSystem, str, str], Future] = {}
        self._lock = threading.Lock()
        self._pool: ThreadPoolExecutor | None = None

    def _future(self, key: tuple[MultiAgentSystem, str, str], background: bool) -> Future:
        with self._lock:
            future = self._futures.get(key)
            if future is not None:
                return future
            if background:
                if self._pool is None:
                    self._pool = ThreadPoolExecutor(1, thread_name_prefix="lessonlib-lmi")
                future = self._pool.submit(lmi.Theorem1, *key)
            else:
                future = Future()
            self._futures[key] = future
        if not background:
            try:
                future.set_result(lmi.Theorem1(*key))
            except BaseException as exc:
                future.set_exception(exc)
                with self._lock:
                    del self._futures[key]  # a failed compile is tried again next time
        return future

    def get(self, system: MultiAgentSystem, variant: str, structure: str) -> lmi.Theorem1:
        """Return the compiled LMI (compiling it now, or waiting for the background compile)."""
        return self._future((system, variant, structure), background=False).result()

    def ready(self, system: MultiAgentSystem, variant: str, structure: str) -> bool:
        """Whether this form is compiled already (asking for it will not wait)."""
        future = self._futures.get((system, variant, structure))
        return future is not None and future.done()

    def prepare(self, forms: Iterable[tuple[MultiAgentSystem, str, str]]) -> None:
        """Compile these forms in the background thread, in order (those not asked for yet)."""
        for key in forms:
            self._future(tuple(key), background=True)


def solver_status(result: lmi.LMIResult) -> str:
    """Return the solver's own status word of an undecided check (``"MaxTime"``), if known.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> solver_status(SimpleNamespace(status="unknown: the solver stopped with status "
    ...                                      "MaxIterations (it hit its limit)"))
    'MaxIterations'
    """
    word = getattr(result, "solver", "")
    if not word:
        match = re.search(r"with status (\w+)", result.status)
        word = match.group(1) if match else "no answer"
    return word
