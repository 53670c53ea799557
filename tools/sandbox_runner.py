"""Run one assembled notebook inside the grading sandbox and record each code cell's outputs.

    python sandbox_runner.py CONFIG_JSON  < notebook.ipynb     (the record goes to fd N)

``tools/grader.py`` copies this file beside its read-only copy of lessonlib and starts it,
once per submission, as the first process of a fresh sandbox (bubblewrap). It needs
nothing but nbclient, nbformat and the standard library. In order, it:

1. drops to the sandbox's user id when it starts as root (``uid``/``gid`` in the config:
   bubblewrap as root runs without a user namespace and keeps only CAP_SETUID and
   CAP_SETGID for this step), then sets the resource limits (``rlimits``), which the
   kernel and everything it starts inherit;
2. reads the notebook from its standard input (at most ``max_notebook_bytes``);
3. starts a kernel with nbclient and runs the code cells one by one, with a time limit per
   cell and per notebook: a cell that runs out of time is interrupted, every process the
   cell started is killed (in a sandbox with its own pid namespace), and if the kernel
   does not answer a probe within a few seconds, the kernel is killed and no further cell
   runs;
4. writes one JSON line per cell to the record (``record_fd``, a file the grader opened),
   ``{"kind": "cell", "index", "status", "detail", "seconds", "outputs"}``, and
   ``{"kind": "end", ...}`` at the end.

Nothing here is trusted by the grader: the student's code runs in the same sandbox, under
the same user id, and could rewrite the record. The grader only reads check cells'
answers out of it and scores them in its own process.
"""

from __future__ import annotations

import json
import math
import os
import resource
import signal
import sys
import threading
import time
from typing import Any

#: Status words of a code cell's run (the grader maps them to an exercise's status).
OK, ERROR, TIMEOUT, DIED, NOT_RUN = "ok", "error", "timeout", "kernel died", "not run"
_TIME_LIMIT = "TimeLimit"
_PROBE_SECONDS = 3
#: Signals that name the limit that ended the kernel.
_SIGNAL_LIMITS = {signal.SIGXCPU: "CPU limit", signal.SIGXFSZ: "file-size limit"}


def _drop_privileges(config: dict[str, Any]) -> None:
    uid, gid = config.get("uid"), config.get("gid")
    if uid is None:
        return
    os.setgroups([])
    os.setgid(int(gid if gid is not None else uid))
    os.setuid(int(uid))
    if os.getuid() != int(uid) or os.geteuid() != int(uid):
        raise SystemExit("sandbox runner: could not drop to the sandbox's user id")


def _set_limits(config: dict[str, Any]) -> None:
    for name, (soft, hard) in config.get("rlimits", {}).items():
        resource.setrlimit(getattr(resource, name), (int(soft), int(hard)))


def _sandbox_processes(keep: set[int]) -> list[int]:
    """Pids in this pid namespace but those in ``keep`` (and pid 1, bubblewrap's init)."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit() and int(entry) not in keep and int(entry) != 1:
            found.append(int(entry))
    return found


def _children(pid: int) -> list[int]:
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", encoding="utf-8", errors="replace") as handle:
                stat = handle.read()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[-1].split()
        if len(fields) > 1 and fields[1] == str(pid):
            out.append(int(entry))
    return out


def _kill_strays(own_pid_namespace: bool, rounds: int = 3) -> int:
    """Kill every process of the sandbox but this runner and its kernel; return how many."""
    if not own_pid_namespace:
        return 0
    me = os.getpid()
    keep = {me, *_children(me)}
    killed = 0
    for _ in range(rounds):  # a process forking while it is killed leaves children behind
        strays = _sandbox_processes(keep)
        if not strays:
            break
        for pid in strays:
            try:
                os.kill(pid, signal.SIGKILL)
                killed += 1
            except OSError:
                pass
        time.sleep(0.2)
    return killed


def _tasks_in_namespace() -> int:
    """Return the tasks (processes and threads) of this pid namespace."""
    count = 0
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                count += len(os.listdir(f"/proc/{entry}/task"))
            except OSError:
                continue
    return count


class TaskWatch:
    """Watch the tasks of this pid namespace while a cell runs; stop a cell at the limit.

    A thread samples the number of tasks every ``period`` seconds. When it comes within a
    few of ``budget`` (the process limit), every process but this runner and its kernel is
    killed and the kernel is interrupted once: a fork bomb stops within a sample or two
    instead of holding the machine's cores until the cell's time limit (and starving the
    sandboxes that run beside it). ``hit`` tells that it happened since :meth:`reset`. The
    thread is started before the kernel, so that it never needs a new task itself.
    """

    def __init__(self, budget: int, period: float = 0.02) -> None:
        self.budget, self.period = budget, period
        self.most, self.hit, self.killed = 0, False, 0
        self._interrupted = False
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._loop, daemon=True)
        self.thread.start()

    def near(self, tasks: int) -> bool:
        """Whether ``tasks`` is within reach of the limit."""
        return tasks >= self.budget - 8

    def _loop(self) -> None:
        while not self._stop.wait(self.period):
            tasks = _tasks_in_namespace()
            self.most = max(self.most, tasks)
            if self.near(tasks):
                self.hit = True
                self.killed += _kill_strays(True, rounds=1)
                if not self._interrupted:
                    self._interrupted = True
                    for pid in _children(os.getpid()):
                        try:
                            os.kill(pid, signal.SIGINT)
                        except OSError:
                            pass

    def reset(self) -> None:
        """Start watching a new cell."""
        self.most, self.hit, self.killed = _tasks_in_namespace(), False, 0
        self._interrupted = False

    def stop(self) -> None:
        """End the sampling."""
        self._stop.set()


def _kill_session_of(pid: int) -> None:
    """Kill every process in the session of ``pid`` (the kernel's, without a pid namespace)."""
    try:
        sid = os.getsid(pid)
    except OSError:
        return
    if sid in (0, 1, os.getsid(0)):
        return
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                if os.getsid(int(entry)) == sid:
                    os.kill(int(entry), signal.SIGKILL)
            except OSError:
                continue


def _limit_of_error(ename: str, evalue: str) -> str | None:
    if ename == "MemoryError":
        return "memory limit"
    if ename == "BlockingIOError" and ("Resource temporarily unavailable" in evalue
                                       or "Errno 11" in evalue):
        return "process limit"
    if ename == "RuntimeError" and "can't start new thread" in evalue:
        return "process limit"
    if ename == "OSError" and "File too large" in evalue:
        return "file-size limit"
    return None


def _fit(outputs: list[Any], cap: int) -> list[Any]:
    """Return the outputs, or a note in their place when their JSON exceeds ``cap`` bytes."""
    size = len(json.dumps(outputs, default=str))
    if size <= cap:
        return outputs
    return [{"output_type": "stream", "name": "stderr",
             "text": f"[the grader dropped this cell's outputs: {size} bytes, more than "
                     f"{cap}]\n"}]


class Record:
    """The record file: one JSON line per event, flushed at once."""

    def __init__(self, fd: int, cap: int) -> None:
        os.set_inheritable(fd, False)  # the kernel does not inherit it
        self.handle = os.fdopen(fd, "w", encoding="utf-8", buffering=1)
        self.cap = cap

    def write(self, **event: Any) -> None:
        """Write one event as a JSON line."""
        if "outputs" in event:
            event["outputs"] = _fit(event["outputs"], self.cap)
        try:
            self.handle.write(json.dumps(event, default=str) + "\n")
            self.handle.flush()
        except OSError as exc:  # e.g. the file-size limit: the grader sees a short record
            print(f"sandbox runner: the record could not be written: {exc}", file=sys.stderr)


def _kernel_exit(client: Any) -> int | None:
    """Return the kernel's exit code (negative: the signal) once it has ended, else None."""
    from jupyter_core.utils import run_sync

    provisioner = getattr(client.km, "provisioner", None)
    if provisioner is None:
        return None
    try:
        return run_sync(provisioner.poll)()
    except Exception:  # the kernel manager may be gone already
        return None


def run(config: dict[str, Any], source: str, record: Record) -> None:
    """Run the notebook ``source`` cell by cell, writing each cell's run to ``record``."""
    import nbformat
    from nbclient import NotebookClient
    from nbclient.exceptions import DeadKernelError

    nb = nbformat.reads(source, as_version=4)
    cell_timeout = float(config["cell_timeout"])
    notebook_timeout = float(config["notebook_timeout"])
    own_pid_namespace = bool(config.get("own_pid_namespace"))
    budget = int(config.get("process_budget") or 0)
    watch = TaskWatch(budget) if own_pid_namespace and budget else None
    timed_out: set[int] = set()

    def note_time_limit(cell: Any, cell_index: int, execute_reply: Any) -> None:
        if ((execute_reply or {}).get("content") or {}).get("ename") == _TIME_LIMIT:
            timed_out.add(cell_index)

    # On a time-out nbclient interrupts the kernel and hands back error_on_timeout as the
    # cell's reply (its own CellTimeoutError would leave a task reading the kernel's output
    # behind, which swallows the output of every later cell).
    client = NotebookClient(nb, kernel_name="python3", allow_errors=True,
                            interrupt_on_timeout=True, on_cell_executed=note_time_limit,
                            error_on_timeout={"ename": _TIME_LIMIT, "evalue": "",
                                              "traceback": []},
                            store_widget_state=False, record_timing=False,
                            shutdown_kernel="immediate",
                            startup_timeout=int(config.get("startup_timeout", 120)),
                            resources={"metadata": {"path": os.getcwd()}})
    code = [i for i, c in enumerate(nb.cells) if c.cell_type == "code" and c.source.strip()]
    stop, stop_limit = "", None
    client.reset_execution_trackers()  # as NotebookClient.execute does before its own loop
    started = time.monotonic()
    kernels: list[int] = []
    with client.setup_kernel(env=dict(os.environ)):
        client.wait_for_reply(client.kc.kernel_info())  # the kernel is up
        kernels += _children(os.getpid())
        record.write(kind="start", seconds=round(time.monotonic() - started, 2))
        start = time.monotonic()
        for index in code:
            cell = nb.cells[index]
            left = notebook_timeout - (time.monotonic() - start)
            if not stop and left <= 0:
                stop = f"the notebook's time limit ({notebook_timeout:g} s) was reached"
                stop_limit = "timed out"
            if stop:
                record.write(kind="cell", index=index, status=NOT_RUN, detail=stop,
                             limit=stop_limit, seconds=0.0, outputs=[])
                continue
            limit = max(1, math.ceil(min(cell_timeout, left)))
            client.timeout = limit
            began = time.monotonic()
            if watch:
                watch.reset()
            status, detail, named = OK, "", None
            try:
                client.execute_cell(cell, index)
            except DeadKernelError:
                exit_code = _kernel_exit(client)
                signum = -exit_code if exit_code is not None and exit_code < 0 else None
                named = _SIGNAL_LIMITS.get(signum) if signum else None
                status = DIED
                detail = "the kernel died in this cell" + (f" (signal {signum})" if signum else "")
                stop, stop_limit = "the kernel died in an earlier cell", None
            if status == OK and index in timed_out:
                status, named = TIMEOUT, "timed out"
                detail = (f"stopped after {limit} s (the limits are {cell_timeout:g} s a cell, "
                          f"{notebook_timeout:g} s the notebook)")
                killed = _kill_strays(own_pid_namespace)
                if killed:
                    detail += f"; {killed} process(es) it started were killed"
                # Does the interrupted kernel answer again? (nbclient stores each executed
                # cell at its index: the probe gets one past the end, then goes.) The pause
                # lets a cell that ended just as its time ran out take the interrupt while
                # idle, or the probe take it, not the next cell.
                time.sleep(1)
                client.timeout = _PROBE_SECONDS
                nb.cells.append(nbformat.v4.new_code_cell("pass"))
                probe = len(nb.cells) - 1
                try:
                    client.execute_cell(nb.cells[probe], probe, store_history=False)
                except DeadKernelError:
                    timed_out.add(probe)
                finally:
                    del nb.cells[probe]
                if probe in timed_out:
                    stop = ("the kernel did not answer after a cell ran out of time, and was "
                            "stopped")
                    stop_limit = None
            elif status == OK:
                errors = [o for o in cell.outputs if o.get("output_type") == "error"]
                if errors:
                    ename, evalue = str(errors[0].get("ename")), str(errors[0].get("evalue"))
                    status, detail = ERROR, f"{ename}: {evalue}"[:500]
                    named = _limit_of_error(ename, evalue)
            if watch and named in (None, "timed out") and (
                    watch.hit or (status != OK and watch.near(_tasks_in_namespace()))):
                named = "process limit"
                killed = watch.killed + _kill_strays(own_pid_namespace)
                detail = (f"{detail}; " if detail else "") + (
                    f"the cell reached the sandbox's limit of {budget} processes and "
                    f"threads: it was interrupted and {killed} process(es) killed")
            record.write(kind="cell", index=index, status=status, detail=detail, limit=named,
                         seconds=round(time.monotonic() - began, 2),
                         outputs=[dict(o) for o in cell.outputs])
    if watch:
        watch.stop()
    if not own_pid_namespace:  # what the kernel started and left behind
        for pid in kernels:
            _kill_session_of(pid)
    record.write(kind="end", reason=stop or "every cell ran",
                 seconds=round(time.monotonic() - started, 2))


def main(argv: list[str] | None = None) -> int:
    """Run the runner: see the module's docstring."""
    argv = sys.argv[1:] if argv is None else argv
    config = json.loads(argv[0])
    _drop_privileges(config)
    _set_limits(config)
    if config.get("probe"):  # the grader checks that this sandbox works at all
        import importlib.util

        # found, not imported: a quick probe
        found = {name: importlib.util.find_spec(name) for name in ("lessonlib", "nbclient",
                                                                    "ipykernel")}
        if all(found.values()):
            print(f"probe ok: uid {os.getuid()}, lessonlib from {found['lessonlib'].origin}")
        return 0
    home = config.get("home") or os.getcwd()
    os.makedirs(home, mode=0o700, exist_ok=True)
    os.chdir(home)
    record = Record(int(config["record_fd"]), int(config.get("max_cell_output_bytes", 8 << 20)))
    source = sys.stdin.buffer.read(int(config.get("max_notebook_bytes", 32 << 20)) + 1)
    # the kernel does not inherit the notebook on its standard input
    devnull = os.open(os.devnull, os.O_RDONLY)
    os.dup2(devnull, 0)
    if len(source) > int(config.get("max_notebook_bytes", 32 << 20)):
        record.write(kind="end", reason="the notebook is too large to run")
        return 0
    try:
        run(config, source.decode("utf-8", errors="replace"), record)
    except Exception as exc:  # reported to the grader; the sandbox ends
        record.write(kind="end", reason=f"the runner failed: {type(exc).__name__}: {exc}"[:500])
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
