"""Theorem 1's compiled LMIs for one demo: each form compiled once, the next ones while idle.

A demo that solves Theorem 1 on every move keeps its own :class:`lessonlib.lmi.Theorem1`
per (system, variant, structure): compiling one (cvxpy's canonicalisation) costs several
moves' worth of time, so the first switch to another form would stall. The forms a student
is likely to try next are *queued* (:meth:`Engines.prepare`) and built one at a time when
the demo is idle (:meth:`Engines.work_one`, called by :meth:`lessonlib.teach.demo.Demo.idle_work`
a moment after a move made in the page), or all at once in a background thread
(:meth:`Engines.work_all`). Asking for a form that another thread is building waits for it,
which is never longer than building it then. The demo's own engines are never shared with
a background job of another module (:func:`lessonlib.lmi.region` uses
:func:`lessonlib.lmi.compiled`), so two threads never solve with one compiled problem.
"""

from __future__ import annotations

import re
import threading
from collections.abc import Callable, Iterable
from concurrent.futures import Future
from typing import Any

from .. import hypotheses, lmi
from ..system import MultiAgentSystem


class Engines:
    """Compiled Theorem 1 LMIs and hypothesis reports, each built once, some ahead of time.

    The reports (:func:`lessonlib.hypotheses.report`, which solves a common-Lyapunov LMI)
    say why a form certifies nothing; the demos show them beside Theorem 1's verdict.

    Examples
    --------
    >>> import lessonlib as ll
    >>> engines = Engines()
    >>> system = ll.examples.repaired().system
    >>> engines.get(system, "sound", "kron") is engines.get(system, "sound", "kron")
    True
    >>> engines.prepare([(system, "paper", "kron")])
    >>> engines.ready(system, "paper", "kron"), engines.work_one(), engines.work_one()
    (False, True, False)
    >>> engines.ready(system, "paper", "kron")
    True
    """

    def __init__(self) -> None:
        self._futures: dict[tuple, Future] = {}
        self._queue: list[tuple[tuple, Callable[[], Any]]] = []
        self._lock = threading.Lock()

    def _build(self, key: tuple, build: Callable[[], Any]) -> Future:
        """Return the future of ``key``, building it in this thread if nobody has started."""
        with self._lock:
            future = self._futures.get(key)
            if future is not None:
                return future
            future = self._futures[key] = Future()
        try:
            future.set_result(build())
        except BaseException as exc:
            future.set_exception(exc)
            with self._lock:
                del self._futures[key]  # a failed build is tried again next time
        return future

    @staticmethod
    def _form(system: MultiAgentSystem, variant: str, structure: str
              ) -> tuple[tuple, Callable[[], Any]]:
        return (system, variant, structure), lambda: lmi.Theorem1(system, variant, structure)

    @staticmethod
    def _report(system: MultiAgentSystem) -> tuple[tuple, Callable[[], Any]]:
        return ("report", system), lambda: hypotheses.report(system)

    def get(self, system: MultiAgentSystem, variant: str, structure: str) -> lmi.Theorem1:
        """Return the compiled LMI (compiling it now, or waiting for another thread's compile)."""
        return self._build(*self._form(system, variant, structure)).result()

    def report(self, system: MultiAgentSystem) -> hypotheses.HypothesisReport:
        """Return the system's hypothesis report (computed once)."""
        return self._build(*self._report(system)).result()

    def ready(self, system: MultiAgentSystem, variant: str, structure: str) -> bool:
        """Whether this form is compiled already (asking for it will not wait)."""
        future = self._futures.get((system, variant, structure))
        return future is not None and future.done()

    def prepare(self, forms: Iterable[tuple[MultiAgentSystem, str, str]] = (),
                reports: Iterable[MultiAgentSystem] = (), *, first: bool = False) -> None:
        """Queue these forms, then these reports, to be built ahead, in order.

        ``first`` puts them before what is queued already (the latest choice matters most).
        """
        items = [self._form(*form) for form in forms] + [self._report(s) for s in reports]
        with self._lock:
            new = [item for item in items if item[0] not in self._futures]
            keys = {key for key, _ in new}
            rest = [item for item in self._queue if item[0] not in keys]
            self._queue = new + rest if first else rest + new

    def work_one(self) -> bool:
        """Build the next queued item in this thread; False when there was nothing to build."""
        with self._lock:
            while self._queue:
                key, build = self._queue.pop(0)
                if key not in self._futures:
                    break
            else:
                return False
        self._build(key, build)  # a failure is raised when the item is asked for
        return True

    def work_all(self) -> threading.Thread:
        """Build every queued item in a background thread (started and returned)."""
        thread = threading.Thread(target=lambda: [None for _ in iter(self.work_one, False)],
                                  name="lessonlib-lmi", daemon=True)
        thread.start()
        return thread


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
