"""Run one piece of work in a forked child with a time limit and a memory limit.

Used by ``limits.py`` and ``sweep.py``: a case that hangs, exhausts memory or aborts the
process (cvxpy's compiler can) must not take the script down with it.
"""

from __future__ import annotations

import os
import pickle
import resource
import select
import signal
from collections.abc import Callable

TIMEOUT, CRASHED = "timeout", "crashed"
"""What :func:`in_child` returns instead of a result when the child did not answer."""


def in_child(work: Callable[[], object], timeout: float, memory_bytes: int) -> object:
    """Return ``work()`` computed in a forked child, or :data:`TIMEOUT` or :data:`CRASHED`.

    The child runs under ``RLIMIT_AS = memory_bytes`` and is killed after ``timeout``
    seconds; ``work`` handles its own exceptions (an exception escaping it counts as a
    crash). The result travels back pickled through a pipe.
    """
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child
        os.close(r)
        try:
            resource.setrlimit(resource.RLIMIT_AS, (memory_bytes, memory_bytes))
            out = pickle.dumps(work())
        except BaseException:
            out = b""
        with os.fdopen(w, "wb") as fh:
            fh.write(out)
        os._exit(0)
    os.close(w)
    ready, _, _ = select.select([r], [], [], timeout)
    if not ready:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        os.close(r)
        return TIMEOUT
    with os.fdopen(r, "rb") as fh:
        data = fh.read()
    os.waitpid(pid, 0)
    return pickle.loads(data) if data else CRASHED
