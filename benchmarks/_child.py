"""Run one piece of work in a forked child with a time limit and a memory limit.

Used by ``limits.py`` and ``sweep.py``: a case that hangs, exhausts memory or aborts the
process (cvxpy's compiler can) must not take the script down with it.

The memory limit is on the child's resident memory, watched from the parent, not an
address-space limit (``RLIMIT_AS``): cvxpy's C++ canonicalisation reserves far more address
space than it touches (34 GB of it for a 12-agent ring's LMI, 0.3 GB resident) and aborts
with ``std::bad_alloc`` under such a limit, which would measure the limit, not lessonlib.
"""

from __future__ import annotations

import os
import pickle
import select
import signal
import time
from collections.abc import Callable

TIMEOUT, CRASHED, MEMORY = "timeout", "crashed", "memory"
"""What :func:`in_child` returns instead of a result when the child did not answer."""
#: How often the parent looks at the child's resident memory (seconds).
POLL = 0.1


def resident(pid: int) -> int:
    """Return the resident memory of process ``pid`` in bytes (0 if it is gone)."""
    try:
        with open(f"/proc/{pid}/status") as fh:
            for line in fh:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def in_child(work: Callable[[], object], timeout: float, memory_bytes: int) -> object:
    """Return ``work()`` computed in a forked child, or :data:`TIMEOUT`, :data:`MEMORY`, ...

    The child is killed after ``timeout`` seconds (:data:`TIMEOUT`) or when its resident
    memory passes ``memory_bytes`` (:data:`MEMORY`); ``work`` handles its own exceptions (an
    exception escaping it, or an abort, is :data:`CRASHED`). The result travels back pickled
    through a pipe.
    """
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child
        os.close(r)
        try:
            out = pickle.dumps(work())
        except BaseException:
            out = b""
        with os.fdopen(w, "wb") as fh:
            fh.write(out)
        os._exit(0)
    os.close(w)
    deadline, ended = time.monotonic() + timeout, None
    while ended is None:
        ready, _, _ = select.select([r], [], [], min(POLL, max(0.0, deadline - time.monotonic())))
        if ready:
            break
        if resident(pid) > memory_bytes:
            ended = MEMORY
        elif time.monotonic() >= deadline:
            ended = TIMEOUT
    if ended is not None:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        os.close(r)
        return ended
    with os.fdopen(r, "rb") as fh:
        data = fh.read()
    os.waitpid(pid, 0)
    return pickle.loads(data) if data else CRASHED
