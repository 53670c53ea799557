#!/usr/bin/env python3
"""The contained grader: each submission runs in a sandbox, every score is computed outside.

    python tools/grader.py SUBMISSIONS [--roster roster.csv] [--out scores.json]
        [--deadline ISO-TIME --late-penalty FRACTION] [--cell-timeout S] [--notebook-timeout S]
        [--memory MIB] [--cpu S] [--processes N] [--file-size MIB] [--scratch MIB]
        [--jobs N] [--executed DIR] [--hide PATH ...] [--no-sandbox] [--lessons DIR]

``python3 tasks.py grade ...`` and ``python tools/classroom.py grade ...`` run this. For each
submitted notebook, the grader

1. assembles the notebook to run: the lesson's **student edition** (no ``solution`` cell)
   with the student's ``answer`` cells, and the cells the student added after them, put in
   (:func:`assemble`); every other cell, the check cells included, is the lesson's;
2. runs it in a fresh sandbox (bubblewrap: read-only file system, the course tree and the
   home folders hidden, a private ``/tmp``, no network, a clean environment, resource
   limits; :class:`Containment`) through ``tools/sandbox_runner.py``, with
   ``LESSONLIB_GRADING`` set, so that each check cell only *displays* the answer's data
   (:data:`ANSWER_MIME`, ``{"exercise", "data"}``) instead of scoring it;
3. reads, from what the sandbox recorded, the answer that each of the lesson's check cells
   displayed (one per cell, for that cell's exercise, at most ``--answer-size`` bytes) and
   scores it **in the grader's own process** with
   ``lessonlib.teach.exercises._template.REGISTRY[number].verdict(data)``. Whatever the
   student's code patched in its kernel, it can only change the data a check cell shows.

The exercises of a lesson are read from its check cells without running anything
(:func:`exercises_of`). Outputs, beside ``--out``: the JSON report, a CSV gradebook for an
LMS (one row per roster student), Gradescope's ``results.json`` per submission, and a
feedback page per student; ``docs/grading.md`` says how to import them into Canvas and
Moodle, what the sandbox limits, and the late policy.
"""

from __future__ import annotations

import argparse
import ast
import compileall
import csv
import hashlib
import html
import importlib
import importlib.util
import json
import math
import os
import pwd
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Iterable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from datetime import datetime, timedelta, timezone
from pathlib import Path
from typing import Any

import nbformat
from nbformat import NotebookNode

ROOT = Path(__file__).resolve().parents[1]
if (ROOT / "lessonlib").is_dir() and str(ROOT) not in sys.path:
    # grade with this checkout's lessonlib, the one its lessons were written against
    sys.path.insert(0, str(ROOT))


def _classroom() -> Any:
    """Return tools/classroom.py as a module (loaded once, under the name ``classroom``)."""
    if "classroom" in sys.modules:
        return sys.modules["classroom"]
    spec = importlib.util.spec_from_file_location("classroom", Path(__file__).with_name(
        "classroom.py"))
    module = importlib.util.module_from_spec(spec)
    sys.modules["classroom"] = module  # its dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


_room = _classroom()
LESSONS: Path = _room.LESSONS
tags = _room.tags
lessons_in = _room.lessons_in
student_notebook = _room.student_notebook
SOLUTION_TAG, ANSWER_TAG = _room.SOLUTION_TAG, _room.ANSWER_TAG

RUNNER = Path(__file__).with_name("sandbox_runner.py")
#: Where the sandbox sees the read-only copy of lessonlib and the runner.
SITE_MOUNT = "/tmp/.lessonlib-site"
#: The sandbox's home and working folder (inside its private /tmp).
SANDBOX_HOME = "/tmp/work"
#: First user id tried for the sandboxes when the grader runs as root (one id per job, each
#: without an entry in the password database, so that one sandbox's processes never count
#: against another's process limit).
SANDBOX_UID_BASE = int(os.environ.get("LESSONLIB_SANDBOX_UID", "64000"))
#: Folders hidden from every sandbox besides the course tree: homes, temporary folders,
#: sockets (a read-only mount does not stop a connect() to a Unix socket).
ALWAYS_HIDDEN = ("/home", "/root", "/tmp", "/var/tmp", "/run", "/var/run", "/dev/shm",
                 "/var/lib/docker", "/var/spool")
#: The top-level folders a sandbox sees (the operating system's); every other one, where
#: other copies of the course may lie (``/work``, ``/srv``, ``/mnt``, ``/data`` ...), is hidden,
#: the Python installation put back inside it.
SYSTEM_FOLDERS = frozenset({"bin", "boot", "dev", "etc", "lib", "lib32", "lib64", "libx32",
                            "nix", "opt", "proc", "sbin", "sys", "usr", "var"})
#: What a check cell's call looks like: ``ll.teach.exercises.lesson01.check_laplacian(...)``.
_CHECK_CALL = re.compile(r"(?:^|\.)exercises\.(lesson\d+)\.(\w+)$")
SUBMITTED_FILE = "submitted.txt"
GRADESCOPE_METADATA = "submission_metadata.json"


def _template() -> Any:
    from lessonlib.teach.exercises import _template as template

    return template


# ---------------------------------------------------------------------------- limits
@dataclass
class Limits:
    """What one submission may use; each limit is per notebook (its whole sandbox).

    Attributes
    ----------
    cell_timeout, notebook_timeout : float
        Wall-clock seconds for one cell and for the whole notebook (kernel start excluded).
    memory_mib : int
        Address space of each process (``RLIMIT_AS``), in MiB.
    cpu_seconds : int or None
        CPU seconds of each process (``RLIMIT_CPU``); ``None``: the notebook's time limit
        plus a minute.
    processes : int
        Processes and threads the sandbox may add to those its user id already runs
        (``RLIMIT_NPROC``).
    file_size_mib : int
        Largest file a process may write (``RLIMIT_FSIZE``), the record of the run included.
    scratch_mib : int
        Size of each memory-backed folder of the sandbox (its ``/tmp``, ``/dev/shm``).
    answer_bytes : int
        Largest answer (its JSON) that a check cell may display; a larger one scores 0.
    """

    cell_timeout: float = 120.0
    notebook_timeout: float = 600.0
    memory_mib: int = 4096
    cpu_seconds: int | None = None
    processes: int = 128
    file_size_mib: int = 64
    scratch_mib: int = 256
    answer_bytes: int = 1 << 20

    def __post_init__(self) -> None:
        for name in ("cell_timeout", "notebook_timeout", "memory_mib", "processes",
                     "file_size_mib", "scratch_mib", "answer_bytes"):
            if not (isinstance(getattr(self, name), (int, float)) and getattr(self, name) > 0):
                raise ValueError(f"limits: {name} must be a positive number; got "
                                 f"{getattr(self, name)!r}")
        if self.cpu_seconds is not None and self.cpu_seconds <= 0:
            raise ValueError(f"limits: cpu_seconds must be positive; got {self.cpu_seconds}")

    @property
    def cpu(self) -> int:
        """CPU seconds per process."""
        return int(self.cpu_seconds or math.ceil(self.notebook_timeout) + 60)

    def rlimits(self, processes_now: int) -> dict[str, list[int]]:
        """Return the resource limits (soft, hard) the runner sets, by ``resource`` name."""
        memory = int(self.memory_mib) << 20
        size = int(self.file_size_mib) << 20
        tasks = int(processes_now) + int(self.processes)
        return {"RLIMIT_AS": [memory, memory], "RLIMIT_CPU": [self.cpu, self.cpu + 5],
                "RLIMIT_NPROC": [tasks, tasks], "RLIMIT_FSIZE": [size, size],
                "RLIMIT_CORE": [0, 0]}


def tasks_of_uid(uid: int) -> int:
    """Return how many tasks (processes and threads) the real user id ``uid`` runs now."""
    count = 0
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/status", encoding="utf-8") as handle:
                status = handle.read()
        except OSError:
            continue
        uid_line = re.search(r"^Uid:\s+(\d+)", status, re.M)
        threads = re.search(r"^Threads:\s+(\d+)", status, re.M)
        if uid_line and int(uid_line.group(1)) == uid:
            count += int(threads.group(1)) if threads else 1
    return count


# ------------------------------------------------------------------------ containment
@dataclass
class Containment:
    """How submissions run: in bubblewrap, or (where it is missing) as plain processes.

    Attributes
    ----------
    kind : str
        ``"bubblewrap"`` (the runner drops to a per-job user id: the grader runs as root),
        ``"bubblewrap-userns"`` (a user namespace as the grader's own user id) or
        ``"none"``.
    bwrap : str or None
        The bubblewrap executable.
    warnings : list of str
        What is *not* contained, said loudly in the report and on the terminal.
    hidden : list of str
        Paths the sandbox sees as empty (folders) or as /dev/null (files).
    """

    kind: str
    bwrap: str | None = None
    warnings: list[str] = field(default_factory=list)
    hidden: list[str] = field(default_factory=list)
    _uids: list[int] = field(default_factory=list, repr=False)
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    @property
    def contained(self) -> bool:
        """Whether submissions run in bubblewrap."""
        return self.kind != "none"

    def describe(self) -> dict[str, Any]:
        """Return what the report says of the containment."""
        return {"kind": self.kind, "bwrap": self.bwrap, "warnings": list(self.warnings),
                "hidden": list(self.hidden)}

    def uid_for(self, slot: int) -> int | None:
        """Return the user id of job ``slot`` (root only), or ``None`` (the grader's own)."""
        if self.kind != "bubblewrap":
            return None
        with self._lock:
            candidate = SANDBOX_UID_BASE + (self._uids[-1] + 1 - SANDBOX_UID_BASE
                                            if self._uids else 0)
            while len(self._uids) <= slot:
                try:
                    pwd.getpwuid(candidate)  # a real account: not this one
                except KeyError:
                    self._uids.append(candidate)
                candidate += 1
            return self._uids[slot]

    def namespace_flags(self) -> list[str]:
        """Return bubblewrap's namespace and capability options for this kind."""
        if self.kind == "bubblewrap":
            # as root, a user namespace would map the sandbox to uid 0, which RLIMIT_NPROC
            # exempts: no user namespace, every capability dropped but the two the runner
            # needs to become the job's user id (it then has none)
            return ["--unshare-ipc", "--unshare-pid", "--unshare-net", "--unshare-uts",
                    "--unshare-cgroup-try", "--cap-drop", "ALL", "--cap-add", "CAP_SETUID",
                    "--cap-add", "CAP_SETGID"]
        return ["--unshare-all", "--cap-drop", "ALL"]


def _prefixes() -> list[Path]:
    """Return the Python installation the sandbox needs to see (venv, base interpreter)."""
    paths = {Path(p).resolve() for p in (sys.prefix, sys.base_prefix, sys.exec_prefix,
                                         sys.base_exec_prefix)}
    paths.add(Path(sys.executable).parent)
    paths.add(Path(sys.executable).resolve().parent)
    ordered = sorted(paths, key=lambda p: len(p.parts))
    return [p for p in ordered if not any(p != q and p.is_relative_to(q) for q in ordered)]


def _worktrees(repo: Path) -> list[Path]:
    """Return the repository's folder, its git directory and its worktrees (if git knows)."""
    found = [repo]
    git = shutil.which("git")
    if git is None:
        return found
    try:
        done = subprocess.run([git, "-C", str(repo), "worktree", "list", "--porcelain"],
                              capture_output=True, text=True, timeout=20, check=False)
        common = subprocess.run([git, "-C", str(repo), "rev-parse", "--git-common-dir"],
                                capture_output=True, text=True, timeout=20, check=False)
    except (OSError, subprocess.SubprocessError):
        return found
    for line in done.stdout.splitlines():
        if line.startswith("worktree "):
            found.append(Path(line.split(" ", 1)[1]))
    if common.returncode == 0 and common.stdout.strip():
        found.append((repo / common.stdout.strip()).resolve())
    return found


def hidden_paths(extra: Iterable[Path | str] = ()) -> list[Path]:
    """Return the paths a sandbox must not see, outermost first.

    The course tree (this repository, every git worktree of it, the repository of the
    lessonlib that the grader imports), the grader's home, :data:`ALWAYS_HIDDEN`, every
    top-level folder outside :data:`SYSTEM_FOLDERS` (another copy of the course may lie
    anywhere there), and ``extra`` (the lessons, the submissions, the outputs, ``--hide``).
    A path inside another is left out (the outer one hides it); ``/`` never is hidden.
    """
    import lessonlib

    library_repo = Path(lessonlib.__file__).resolve().parents[1]
    candidates: list[Path] = [*_worktrees(ROOT), Path.home()]
    if (library_repo / "pyproject.toml").exists() or (library_repo / ".git").exists():
        candidates += _worktrees(library_repo)
    candidates += [Path(p) for p in ALWAYS_HIDDEN] + [Path(p) for p in extra]
    candidates += [top for top in Path("/").iterdir()
                   if top.name not in SYSTEM_FOLDERS and top.is_dir() and not top.is_symlink()]
    resolved = []
    for path in candidates:
        try:
            real = Path(path).resolve()
        except OSError:
            continue
        if real == Path("/") or not real.exists():
            continue
        resolved.append(real)
    unique = sorted(set(resolved), key=lambda p: (len(p.parts), str(p)))
    return [p for p in unique if not any(p != q and p.is_relative_to(q) for q in unique)]


def _sandbox_env() -> dict[str, str]:
    """Return the whole environment of a sandbox: nothing of the grader's."""
    bindir = str(Path(sys.executable).parent)
    return {"PATH": f"{bindir}:/usr/local/bin:/usr/bin:/bin", "HOME": SANDBOX_HOME,
            "USER": "student", "LANG": "C.UTF-8", "MPLBACKEND": "Agg",
            "LESSONLIB_GRADING": "1", "PYTHONPATH": SITE_MOUNT,
            "PYTHONDONTWRITEBYTECODE": "1", "OMP_NUM_THREADS": "1",
            "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
            "JUPYTER_PLATFORM_DIRS": "1", "PYDEVD_DISABLE_FILE_VALIDATION": "1"}


def bwrap_argv(containment: Containment, site: Path, hidden: Sequence[Path], limits: Limits,
               command: Sequence[str]) -> list[str]:
    """Return bubblewrap's command line that runs ``command`` in a fresh sandbox.

    The root file system read-only; ``hidden`` folders as empty memory-backed folders
    (files as /dev/null), then the Python installation put back read-only where they hid
    it; a private ``/tmp`` and ``/dev/shm`` of ``limits.scratch_mib`` each; lessonlib's
    copy ``site`` read-only at :data:`SITE_MOUNT`; new pid, network (loopback only), IPC,
    UTS and cgroup namespaces; a new session; the sandbox dies with the grader; the
    environment is :func:`_sandbox_env` and nothing else.
    """
    size = str(int(limits.scratch_mib) << 20)
    argv = [containment.bwrap or "bwrap", *containment.namespace_flags(),
            "--die-with-parent", "--new-session", "--ro-bind", "/", "/", "--dev", "/dev",
            "--proc", "/proc"]
    hidden = [p for p in hidden if p.exists()]  # a worktree removed since they were listed
    for path in hidden:
        if str(path) in ("/tmp", "/dev/shm"):
            argv += ["--perms", "1777", "--size", size, "--tmpfs", str(path)]
        elif path.is_dir():
            argv += ["--size", size, "--tmpfs", str(path)]
        else:
            argv += ["--ro-bind", "/dev/null", str(path)]
    if not any(str(p) == "/dev/shm" for p in hidden):
        argv += ["--perms", "1777", "--size", size, "--tmpfs", "/dev/shm"]
    made: set[Path] = set()
    for prefix in _prefixes():
        under = [h for h in hidden if prefix.is_relative_to(h) and h.is_dir()]
        if not under:
            continue
        top = under[0]
        for depth in range(len(top.parts) + 1, len(prefix.parts)):
            step = Path(*prefix.parts[:depth])
            if step not in made:
                argv += ["--perms", "0755", "--dir", str(step)]
                made.add(step)
        argv += ["--ro-bind", str(prefix), str(prefix)]
        made.add(prefix)
    argv += ["--ro-bind", str(site), SITE_MOUNT, "--clearenv"]
    for key, value in _sandbox_env().items():
        argv += ["--setenv", key, value]
    return [*argv, "--chdir", "/tmp", *command]


def detect_containment(want: bool, site: Path, hidden: Sequence[Path],
                       limits: Limits) -> Containment:
    """Return the strongest containment that works here, trying each with a probe run.

    As root: bubblewrap without a user namespace, the runner dropping to a per-job user
    id; else (or if that fails) bubblewrap with a user namespace; else plain processes,
    with warnings that say what is not contained.
    """
    shown = [str(p) for p in hidden]
    if not want:
        return Containment("none", None, [
            "NOT CONTAINED (--no-sandbox): " + UNCONTAINED], shown)
    bwrap = shutil.which("bwrap")
    if bwrap is None:
        return Containment("none", None, [
            "NOT CONTAINED: bubblewrap (bwrap) is not installed (Debian: apt-get install "
            "bubblewrap). " + UNCONTAINED], shown)
    kinds = ["bubblewrap", "bubblewrap-userns"] if os.geteuid() == 0 else ["bubblewrap-userns"]
    failures = []
    for kind in kinds:
        trial = Containment(kind, bwrap, [], shown)
        uid = trial.uid_for(0)
        config = {"probe": True, "uid": uid, "gid": uid, "rlimits": limits.rlimits(
            tasks_of_uid(uid if uid is not None else os.getuid()))}
        argv = bwrap_argv(trial, site, hidden, limits, [
            sys.executable, f"{SITE_MOUNT}/{RUNNER.name}", json.dumps(config)])
        try:
            done = subprocess.run(argv, capture_output=True, text=True, timeout=120,
                                  env={"PATH": "/usr/bin:/bin"}, stdin=subprocess.DEVNULL,
                                  check=False)
        except (OSError, subprocess.SubprocessError) as exc:
            failures.append(f"{kind}: {exc}")
            continue
        if done.returncode == 0 and f"lessonlib from {SITE_MOUNT}/" in done.stdout:
            if kind == "bubblewrap-userns" and os.geteuid() == 0:
                trial.warnings.append(
                    "the process limit is NOT enforced: the grader runs as root and the "
                    "sandbox in a user namespace maps to uid 0, which RLIMIT_NPROC exempts "
                    f"(the sandbox without one failed: {failures[-1] if failures else '?'})")
            return trial
        failures.append(f"{kind}: exit {done.returncode}: "
                        f"{(done.stderr or done.stdout).strip()[-300:]}")
    return Containment("none", None, [
        "NOT CONTAINED: bubblewrap did not start here (" + "; ".join(failures) + "). "
        + UNCONTAINED], shown)


#: What a run without bubblewrap does not contain (said in the report and in the docs).
UNCONTAINED = (
    "Submissions run as plain processes under the grader's user id, with the resource "
    "limits, a clean environment and a fresh copy of lessonlib each, in a temporary "
    "folder; but they can read every file the grader can (the lessons' solutions, other "
    "submissions, the scores), write wherever the grader can, use the network, see and "
    "signal the grader's processes, and read their environments through /proc. Grade "
    "untrusted work with bubblewrap.")


# ------------------------------------------------------------------------------ the site
def tree_digest(folder: Path, compiled: bool = False) -> str:
    """Return the SHA-256 of every file under ``folder`` (relative paths and contents).

    ``__pycache__`` folders are left out unless ``compiled`` (a source tree gains them as it
    is imported; the grader's compiled copy must not change at all).
    """
    digest = hashlib.sha256()
    folder = Path(folder)
    for path in sorted(p for p in folder.rglob("*") if p.is_file()
                       and (compiled or "__pycache__" not in p.parts)):
        digest.update(str(path.relative_to(folder)).encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


class Site:
    """A read-only copy of lessonlib and of the sandbox runner, for the kernels to import.

    Parameters
    ----------
    parent : Path
        Folder to create the copy in.
    """

    def __init__(self, parent: Path) -> None:
        import lessonlib

        self.source = Path(lessonlib.__file__).resolve().parent
        self.path = Path(tempfile.mkdtemp(prefix="site-", dir=parent))
        shutil.copytree(self.source, self.path / "lessonlib",
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        shutil.copy2(RUNNER, self.path / RUNNER.name)
        compileall.compile_dir(str(self.path), quiet=2)  # the kernels import it faster
        for path in [self.path, *self.path.rglob("*")]:
            path.chmod(0o555 if path.is_dir() else 0o444)
        self.digest = tree_digest(self.path, compiled=True)

    def intact(self) -> bool:
        """Whether the copy is as it was made."""
        try:
            return tree_digest(self.path, compiled=True) == self.digest
        except OSError:
            return False

    def remove(self) -> None:
        """Delete the copy."""
        for path in [self.path, *self.path.rglob("*")]:
            if path.is_dir():
                path.chmod(0o755)
        shutil.rmtree(self.path, ignore_errors=True)


# ----------------------------------------------------------------------------- exercises
@dataclass(frozen=True)
class Exercise:
    """One exercise of a lesson: its number, title, points and the id of its check cell."""

    lesson: str
    number: str
    title: str
    max_score: float
    cell_id: str


class LessonError(ValueError):
    """A lesson whose exercises cannot be read (its checks do not import, say)."""


def _dotted(node: ast.AST) -> str | None:
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        base = _dotted(node.value)
        return f"{base}.{node.attr}" if base else None
    return None


def check_calls(source: str) -> list[tuple[str, str]]:
    """Return the ``(lessonNN, name)`` of every call into an exercise module in a cell's code.

    Examples
    --------
    >>> check_calls("ll.teach.exercises.lesson01.check_laplacian(my_laplacian)")
    [('lesson01', 'check_laplacian')]
    >>> check_calls("ll.lmi.check(system, taubar, mu)")
    []
    """
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return []
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            match = _CHECK_CALL.search(_dotted(node.func) or "")
            if match:
                found.append((match.group(1), match.group(2)))
    return found


def exercises_of(lesson: NotebookNode, name: str) -> list[Exercise]:
    """Return the exercises of a lesson, read from its check cells without running them.

    A check cell is a code cell of the student edition (no ``solution``, ``answer`` or
    ``slip`` tag) that calls one check (a ``Check``) of ``lessonlib.teach.exercises.lessonNN``;
    the check's number, title and points come from the grader's own lessonlib. Raises
    :class:`LessonError` if an exercise module does not import, if a cell calls two checks,
    or if two cells check the same exercise.
    """
    template = _template()
    found: list[Exercise] = []
    for cell in lesson.cells:
        if cell.cell_type != "code" or tags(cell) & {SOLUTION_TAG, ANSWER_TAG, "slip"}:
            continue
        checks = []
        for module_name, attr in check_calls(cell.source):
            try:
                module = importlib.import_module(f"lessonlib.teach.exercises.{module_name}")
            except Exception as exc:
                raise LessonError(f"lesson {name}: its exercises (lessonlib.teach.exercises."
                                  f"{module_name}) do not import: {type(exc).__name__}: "
                                  f"{exc}") from exc
            check = getattr(module, attr, None)
            if isinstance(check, template.Check):  # not a helper such as lesson06.box
                if template.REGISTRY.get(check.number) is not check:
                    raise LessonError(f"lesson {name}: {module_name}.{attr} is not the "
                                      f"registered check of exercise {check.number}")
                checks.append(check)
        if not checks:
            continue
        if len(checks) > 1:
            raise LessonError(f"lesson {name}: cell {cell.get('id')} calls {len(checks)} "
                              "checks; a check cell calls one")
        check = checks[0]
        if any(e.number == check.number for e in found):
            raise LessonError(f"lesson {name}: two check cells check exercise "
                              f"{check.number}")
        found.append(Exercise(name, check.number, check.title, float(check.max_score),
                              str(cell.get("id"))))
    if not found:
        raise LessonError(f"lesson {name}: no check cell calls an exercise's check")
    return found


def _tags_of(cell: Any) -> set[str]:
    """Return the tags of a submitted cell, whatever its metadata holds."""
    meta = cell.get("metadata") if isinstance(cell, dict) else None
    found = meta.get("tags") if isinstance(meta, dict) else None
    return {t for t in found if isinstance(t, str)} if isinstance(found, list) else set()


def assemble(lesson: NotebookNode, submission: NotebookNode) -> NotebookNode:
    """Return the notebook to grade: the lesson's student edition with the student's answers.

    Every cell but the ``answer`` ones comes from the lesson (``solution`` cells left out),
    so the check cells are the instructor's. Each ``answer`` cell is replaced by the
    submission's ``answer`` cell of the same id (or else, in order, by one whose id the
    lesson does not know: ids lost or renewed), followed by the cells the student added
    right after it (up to the next cell of the lesson). An answer cell the student deleted
    keeps the lesson's placeholder.

    Examples
    --------
    >>> lesson = nbformat.v4.new_notebook(cells=[
    ...     nbformat.v4.new_code_cell("x = None", id="a", metadata={"tags": ["answer"]}),
    ...     nbformat.v4.new_code_cell("x = 2", id="s", metadata={"tags": ["solution"]}),
    ...     nbformat.v4.new_code_cell("check(x)", id="c")])
    >>> mine = nbformat.v4.new_notebook(cells=[
    ...     nbformat.v4.new_code_cell("x = 3", id="a", metadata={"tags": ["answer"]}),
    ...     nbformat.v4.new_code_cell("fake_check()", id="c")])
    >>> [c.source for c in assemble(lesson, mine).cells]
    ['x = 3', 'check(x)']
    """
    lesson = student_notebook(lesson, str(lesson.metadata.get("lessonlib", {}).get("lesson",
                                                                                   "")))
    lesson_ids = {c.get("id") for c in lesson.cells}
    lesson_sources = {c.source for c in lesson.cells}
    answer_ids = {c.get("id") for c in lesson.cells if ANSWER_TAG in tags(c)}
    cells_of = [c for c in submission.get("cells", [])
                if isinstance(c, dict) and isinstance(c.get("source"), str)]
    by_id = {c.get("id"): i for i, c in enumerate(cells_of)
             if c.get("id") in answer_ids and ANSWER_TAG in _tags_of(c)}
    # answer cells whose ids the lesson does not know (ids lost or renewed), in order
    spare = [i for i, c in enumerate(cells_of)
             if ANSWER_TAG in _tags_of(c) and c.get("id") not in answer_ids]
    cells: list[NotebookNode] = []
    for cell in lesson.cells:
        mine = nbformat.from_dict(dict(cell))
        cells.append(mine)
        if ANSWER_TAG not in tags(cell):
            continue
        where = by_id.get(cell.get("id"))
        if where is None and spare:
            where = spare.pop(0)
        if where is None:
            continue
        mine.source = str(cells_of[where].source)
        for extra in cells_of[where + 1:]:  # the cells the student added after it
            if (extra.get("id") in lesson_ids or extra.source in lesson_sources
                    or ANSWER_TAG in _tags_of(extra)):
                break
            if SOLUTION_TAG not in _tags_of(extra) and extra.get("cell_type") in ("code",
                                                                              "markdown"):
                added = (nbformat.v4.new_code_cell(str(extra.source))
                         if extra.get("cell_type") == "code"
                         else nbformat.v4.new_markdown_cell(str(extra.source)))
                cells.append(added)
    out = nbformat.v4.new_notebook(cells=cells, metadata=dict(lesson.metadata))
    for cell in out.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    return out


# ------------------------------------------------------------------------------ running
@dataclass
class Run:
    """What came back from one sandbox: the runner's record and the grader's own facts.

    ``records`` holds the runner's line per code cell (by index; the record is written
    inside the sandbox and is only data to the grader), ``duplicates`` the indices seen
    more than once, ``end`` the runner's last line, ``killed`` why the grader stopped the
    sandbox (empty if it did not).
    """

    records: dict[int, dict[str, Any]] = field(default_factory=dict)
    duplicates: set[int] = field(default_factory=set)
    end: dict[str, Any] | None = None
    returncode: int | None = None
    killed: str = ""
    seconds: float = 0.0
    log: str = ""
    notes: list[str] = field(default_factory=list)


def _descendants(pid: int) -> list[int]:
    """Every process whose chain of parents leads to ``pid`` (read from /proc)."""
    parents: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat", encoding="utf-8", errors="replace") as f:
                    fields = f.read().rsplit(")", 1)[-1].split()
                parents[int(entry)] = int(fields[1])
            except (OSError, IndexError, ValueError):
                continue
    out, frontier = [], [pid]
    while frontier:
        current = frontier.pop()
        kids = [p for p, parent in parents.items() if parent == current]
        out += kids
        frontier += kids
    return out


def _kill_tree(proc: subprocess.Popen) -> None:
    """Kill a sandbox: its process group and every descendant still attached to it.

    With bubblewrap, killing it ends the sandbox's pid namespace and so every process in it.
    """
    victims = _descendants(proc.pid)
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except OSError:
        pass
    for pid in victims:
        try:
            os.kill(pid, signal.SIGKILL)
        except OSError:
            pass
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        pass


def read_record(path: Path, cells: int, cap: int) -> Run:
    """Parse a runner's record (JSON lines) defensively; return a :class:`Run`.

    At most ``cap`` bytes are read; lines that are not JSON objects of a known kind, or
    that name a cell index outside ``range(cells)``, are left out with a note.
    """
    run = Run()
    try:
        with open(path, "rb") as handle:
            raw = handle.read(cap + 1)
    except OSError as exc:
        run.notes.append(f"no record: {exc}")
        return run
    if len(raw) > cap:
        run.notes.append(f"the record exceeds {cap} bytes: read up to there")
        raw = raw[:cap]
    for number, line in enumerate(raw.split(b"\n")):
        if not line.strip():
            continue
        try:
            event = json.loads(line)
        except (ValueError, RecursionError):
            run.notes.append(f"record line {number + 1} is not JSON (left out)")
            continue
        if not isinstance(event, dict):
            continue
        if event.get("kind") == "end":
            run.end = event
        elif event.get("kind") == "cell":
            index = event.get("index")
            if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < cells:
                run.notes.append(f"record line {number + 1} names no cell of the notebook")
                continue
            if index in run.records:
                run.duplicates.add(index)
                continue
            run.records[index] = event
    return run


def run_notebook(nb: NotebookNode, limits: Limits, containment: Containment, site: Path,
                 hidden: Sequence[Path], workdir: Path, slot: int = 0) -> Run:
    """Run one assembled notebook in a fresh sandbox; return what it recorded.

    The notebook goes in on the runner's standard input; the runner writes its record to
    a file the grader opened for it (an inherited descriptor: nothing of the host is
    writable inside the sandbox); its output and errors go to ``workdir/log.txt``. The
    grader waits ``notebook_timeout`` plus the kernel's start and a margin, then kills the
    whole sandbox. A sandbox that fails before the runner records anything (bubblewrap
    refusing a mount, say) is started once more; then its log's end is in ``notes``.
    """
    run = _run_once(nb, limits, containment, site, hidden, workdir, slot)
    if containment.contained and not run.records and run.end is None and not run.killed:
        first = run.log.strip()[-300:]
        run = _run_once(nb, limits, containment, site, hidden, workdir, slot)
        if not run.records and run.end is None and not run.killed:
            run.notes.append(f"the sandbox did not start (exit code {run.returncode}): "
                             f"{run.log.strip()[-300:] or first}")
    return run


def _run_once(nb: NotebookNode, limits: Limits, containment: Containment, site: Path,
              hidden: Sequence[Path], workdir: Path, slot: int) -> Run:
    """Run the notebook once in a fresh sandbox (see :func:`run_notebook`)."""
    workdir.mkdir(parents=True, exist_ok=True)
    notebook = workdir / "input.ipynb"
    notebook.write_text(nbformat.writes(nb), encoding="utf-8")
    record_path, log_path = workdir / "record.jsonl", workdir / "log.txt"
    uid = containment.uid_for(slot)
    owner = uid if uid is not None else os.getuid()
    startup = 120
    with open(record_path, "wb") as record, open(log_path, "wb") as log, \
            open(notebook, "rb") as given:
        config = {"uid": uid, "gid": uid, "rlimits": limits.rlimits(tasks_of_uid(owner)),
                  "cell_timeout": limits.cell_timeout,
                  "notebook_timeout": limits.notebook_timeout,
                  "startup_timeout": startup, "record_fd": record.fileno(),
                  "own_pid_namespace": containment.contained,
                  "process_budget": int(limits.processes),
                  "max_cell_output_bytes": min(8 << 20, int(limits.file_size_mib) << 19)}
        if containment.contained:
            config["home"] = SANDBOX_HOME
            argv = bwrap_argv(containment, site, hidden, limits, [
                sys.executable, f"{SITE_MOUNT}/{RUNNER.name}", json.dumps(config)])
            env, cwd = {"PATH": "/usr/bin:/bin"}, str(workdir)
        else:
            scratch = workdir / "scratch"
            scratch.mkdir(exist_ok=True)
            config["home"] = str(scratch)
            env = dict(_sandbox_env(), HOME=str(scratch), PYTHONPATH=str(site))
            argv = [sys.executable, str(site / RUNNER.name), json.dumps(config)]
            cwd = str(scratch)
        start = time.monotonic()
        proc = subprocess.Popen(argv, stdin=given, stdout=log, stderr=subprocess.STDOUT,
                                pass_fds=(record.fileno(),), env=env, cwd=cwd,
                                start_new_session=True)
        killed = ""
        try:
            proc.wait(timeout=limits.notebook_timeout + startup + 30)
        except subprocess.TimeoutExpired:
            killed = (f"the sandbox was stopped at the notebook's time limit "
                      f"({limits.notebook_timeout:g} s)")
        finally:
            if killed or not containment.contained:
                _kill_tree(proc)  # without bubblewrap, what the kernel left behind
    run = read_record(record_path, len(nb.cells), (int(limits.file_size_mib) << 20) + 1)
    run.returncode, run.killed = proc.returncode, killed
    run.seconds = round(time.monotonic() - start, 2)
    with open(log_path, "rb") as handle:
        run.log = handle.read(1 << 16).decode("utf-8", errors="replace")
    return run


# ------------------------------------------------------------------------------- scoring
@dataclass
class Result:
    """The score of one exercise of one submission, its status and the sentence behind it."""

    score: float
    max_score: float
    status: str
    message: str = ""


#: Statuses that name a limit: the exercise scores 0 whatever its check cell showed.
LIMIT_STATUSES = ("timed out", "memory limit", "process limit", "CPU limit",
                  "file-size limit")


def _answers_of(outputs: Any, mime: str) -> list[Any]:
    found = []
    for output in outputs if isinstance(outputs, list) else []:
        if not isinstance(output, dict):
            continue
        data = output.get("data")
        if output.get("output_type") in ("display_data", "execute_result",
                                          "update_display_data") and isinstance(data, dict) \
                and mime in data:
            found.append(data[mime])
    return found


def _where(nb: NotebookNode, index: int) -> str:
    return "the answer cell" if ANSWER_TAG in tags(nb.cells[index]) else f"cell {index}"


def score_exercise(nb: NotebookNode, run: Run, exercise: Exercise, check: int,
                   span: Sequence[int], limits: Limits) -> Result:
    """Score one exercise from a run: the answer its check cell displayed, scored here.

    ``check`` is the index of the lesson's check cell in the assembled notebook ``nb`` and
    ``span`` the indices of the code cells from the previous check cell (exclusive) to it
    (inclusive). In order: a limit reached in the span (time, memory, processes, CPU, file
    size) scores 0 with that status; a check cell that did not run scores 0 ("not run",
    "kernel died", or "timed out" if the sandbox was stopped at the notebook's limit); a
    check cell that displayed no answer, several, one for another exercise, one not of the
    form ``{"exercise", "data"}`` or one larger than ``limits.answer_bytes`` scores 0;
    otherwise the answer's data is scored by ``REGISTRY[number].verdict``.
    """
    template = _template()
    top = exercise.max_score
    for i in span:
        rec = run.records.get(i) or {}
        limit = rec.get("limit")
        if limit in LIMIT_STATUSES and rec.get("status") != "not run":
            return Result(0.0, top, limit, f"in {_where(nb, i)}: {rec.get('detail', '')}")
    for i in span:
        rec = run.records.get(i) or {}
        if rec.get("status") == "kernel died":
            return Result(0.0, top, "kernel died", f"in {_where(nb, i)}: {rec.get('detail')}")
    rec = run.records.get(check)
    if rec is None:
        if run.killed:
            return Result(0.0, top, "timed out", run.killed)
        why = (run.end or {}).get("reason") or next(
            (n for n in run.notes if n.startswith("the sandbox did not start")), None) or (
            f"the sandbox ended before this cell ran (exit code {run.returncode})")
        return Result(0.0, top, "not run", str(why))
    if check in run.duplicates:
        return Result(0.0, top, "malformed answer",
                      "the record holds this check cell twice: its answer is void")
    if rec.get("status") == "not run":
        limit = rec.get("limit")
        return Result(0.0, top, limit if limit in LIMIT_STATUSES else "not run",
                      str(rec.get("detail", "")))
    answers = _answers_of(rec.get("outputs"), template.ANSWER_MIME)
    if not answers:
        earlier = next((i for i in span if i != check and (run.records.get(i) or {}).get(
            "status") == "error"), None)
        if rec.get("status") == "error":
            detail = f"the check cell raised {rec.get('detail', '')}"
            if earlier is not None:
                detail += (f" (after an error in {_where(nb, earlier)}: "
                           f"{run.records[earlier].get('detail', '')})")
            return Result(0.0, top, "error", detail)
        return Result(0.0, top, "no answer recorded",
                      "the check cell displayed no answer for the grader")
    if len(answers) > 1:
        return Result(0.0, top, "malformed answer",
                      f"the check cell displayed {len(answers)} answers; a check displays "
                      "one")
    answer = answers[0]
    if not isinstance(answer, dict) or set(answer) != {"exercise", "data"}:
        return Result(0.0, top, "malformed answer",
                      "the check cell's answer is not of the form {exercise, data}")
    if answer["exercise"] != exercise.number:
        return Result(0.0, top, "malformed answer",
                      f"the check cell displayed an answer to {str(answer['exercise'])[:20]!r}"
                      f"; this cell checks exercise {exercise.number}")
    try:
        size = len(json.dumps(answer["data"], allow_nan=False))
    except (TypeError, ValueError, RecursionError):
        return Result(0.0, top, "malformed answer", "the answer is not plain JSON data")
    if size > limits.answer_bytes:
        return Result(0.0, top, "malformed answer",
                      f"the answer's data has {size} bytes, more than {limits.answer_bytes}")
    check_object = template.REGISTRY.get(exercise.number)
    if check_object is None:
        return Result(0.0, top, "not run", f"exercise {exercise.number} is not registered")
    try:
        verdict = check_object.verdict(answer["data"])
        got = float(verdict.evidence["score"])
    except Exception as exc:  # a check that cannot score forged data scores 0
        return Result(0.0, top, "malformed answer",
                      f"the answer could not be scored ({type(exc).__name__})")
    got = min(max(got, 0.0), top) if math.isfinite(got) else 0.0
    status = "correct" if got == top else "partial" if got > 0 else "incorrect"
    sentence = str(verdict.sentence)  # a forged hint is shown as it is, but not at any length
    return Result(got, top, status, sentence if len(sentence) <= 1000 else
                  sentence[:1000] + " [...]")


def score_run(nb: NotebookNode, run: Run, exercises: Sequence[Exercise],
              limits: Limits) -> dict[str, Result]:
    """Score every exercise of an assembled notebook from its run (see :func:`score_exercise`)."""
    index = {c.get("id"): i for i, c in enumerate(nb.cells)}
    code = [i for i, c in enumerate(nb.cells) if c.cell_type == "code" and c.source.strip()]
    results: dict[str, Result] = {}
    previous = -1
    for exercise in exercises:
        check = index.get(exercise.cell_id)
        if check is None:
            results[exercise.number] = Result(0.0, exercise.max_score, "not run",
                                              "the lesson's check cell is missing")
            continue
        span = [i for i in code if previous < i <= check]
        results[exercise.number] = score_exercise(nb, run, exercise, check, span, limits)
        previous = check
    return results


# -------------------------------------------------------------------- roster and deadlines
@dataclass(frozen=True)
class Student:
    """A roster row: the LMS's identifier, the name and the e-mail address."""

    id: str
    name: str = ""
    email: str = ""
    extra: tuple[tuple[str, str], ...] = ()

    def keys(self) -> set[str]:
        """Return the folder names this student's submissions may have (lower case).

        The ID, the e-mail address and its local part, and the values of the roster's
        alias columns (:data:`_ALIAS_COLUMNS`, e.g. Canvas's SIS Login ID).
        """
        out = {self.id.strip().lower()}
        names = [self.email] + [v for k, v in self.extra if k.lower() in _ALIAS_COLUMNS]
        for name in names:
            if name and name.strip():
                out |= {name.strip().lower(), name.split("@")[0].strip().lower()}
        return {k for k in out if k}


_ID_COLUMNS = ("id", "student id", "sis user id", "student number", "id number", "username")
_NAME_COLUMNS = ("name", "student", "full name", "student name")
_EMAIL_COLUMNS = ("e-mail", "email", "email address", "e-mail address", "mail")
#: Further roster columns a submission folder may be named by.
_ALIAS_COLUMNS = ("sis user id", "sis login id", "login id", "username", "student id")


def read_roster(path: Path) -> list[Student]:
    """Read a roster CSV with columns ID, name, e-mail (header names matched loosely).

    Header names are matched without case: the ID from ``ID``, ``Student ID``, ``SIS User
    ID``, ``ID number`` or ``Username``; the name from ``name``, ``Student``, ``Full name``;
    the address from ``e-mail``, ``Email``, ``Email address``. A Canvas Gradebook export
    works as it is (its "Points Possible" row is skipped); the other columns are kept for
    the Canvas file. Raises ``ValueError`` on a missing ID column or a repeated ID.
    """
    with open(path, newline="", encoding="utf-8-sig") as handle:
        rows = list(csv.reader(handle))
    if not rows:
        raise ValueError(f"roster: {path} is empty")
    header = [h.strip() for h in rows[0]]
    lower = [h.lower() for h in header]

    def column(names: Sequence[str]) -> int | None:
        return next((lower.index(n) for n in names if n in lower), None)

    id_col, name_col, mail_col = column(_ID_COLUMNS), column(_NAME_COLUMNS), column(
        _EMAIL_COLUMNS)
    if id_col is None:
        raise ValueError(f"roster: {path} has no ID column (one of {list(_ID_COLUMNS)}); "
                         f"its columns are {header}")
    students, seen = [], set()
    for row in rows[1:]:
        cells = [c.strip() for c in row] + [""] * (len(header) - len(row))
        name = cells[name_col] if name_col is not None else ""
        if not cells[id_col]:
            if name.lower().strip() in ("points possible", "") or not any(cells):
                continue
            raise ValueError(f"roster: {path}: the row of {name!r} has no ID")
        if cells[id_col].lower() in seen:
            raise ValueError(f"roster: {path}: the ID {cells[id_col]!r} appears twice")
        seen.add(cells[id_col].lower())
        students.append(Student(cells[id_col], name,
                                cells[mail_col] if mail_col is not None else "",
                                tuple(zip(header, cells[:len(header)], strict=True))))
    return students


def parse_time(text: str) -> datetime:
    """Parse an ISO 8601 time; a time without a zone is the grader's local time.

    Examples
    --------
    >>> parse_time("2025-03-01T23:59:00+01:00").isoformat()
    '2025-03-01T23:59:00+01:00'
    >>> parse_time("2025-03-01T22:59:00Z") == parse_time("2025-03-01T23:59:00+01:00")
    True
    """
    text = text.strip()
    if text.endswith(("Z", "z")):
        text = text[:-1] + "+00:00"
    when = datetime.fromisoformat(text)
    return when if when.tzinfo else when.astimezone()


def submitted_at(path: Path) -> tuple[datetime, str]:
    """Return when a notebook was handed in, and where that time was read.

    In order: a file ``<notebook>.submitted.txt`` beside it, ``submitted.txt`` in its
    folder (an ISO 8601 time on its first line), Gradescope's ``submission_metadata.json``
    in its folder (``created_at``), else the notebook's modification time (which copying,
    unzipping or a download may change: prefer a written time).
    """
    path = Path(path)
    for candidate in (path.with_name(path.name + ".submitted.txt"),
                      path.with_name(path.stem + ".submitted.txt"),
                      path.parent / SUBMITTED_FILE):
        if candidate.is_file():
            first = candidate.read_text(encoding="utf-8", errors="replace").strip()
            first = first.splitlines()[0] if first else ""
            try:
                return parse_time(first), candidate.name
            except ValueError:
                pass
    meta = path.parent / GRADESCOPE_METADATA
    if meta.is_file():
        try:
            created = json.loads(meta.read_text(encoding="utf-8"))["created_at"]
            return parse_time(str(created)), GRADESCOPE_METADATA
        except (ValueError, KeyError, TypeError):
            pass
    return datetime.fromtimestamp(path.stat().st_mtime, tz=timezone.utc), "file mtime"


def late_days(when: datetime, deadline: datetime | None) -> int:
    """Return the started days after ``deadline`` (0 when on time or without a deadline).

    Examples
    --------
    >>> d = parse_time("2025-03-01T12:00:00+00:00")
    >>> late_days(parse_time("2025-03-01T12:00:00+00:00"), d), late_days(
    ...     parse_time("2025-03-01T12:00:01+00:00"), d), late_days(
    ...     parse_time("2025-03-03T11:00:00+00:00"), d)
    (0, 1, 2)
    """
    if deadline is None or when <= deadline:
        return 0
    return math.ceil((when - deadline) / timedelta(days=1))


# ------------------------------------------------------------------------------- batches
@dataclass
class Graded:
    """One graded notebook: whose it is, for which lesson, when, its results."""

    folder: str
    path: str
    lesson: str = ""
    seconds: float = 0.0
    scoring_seconds: float = 0.0
    results: dict[str, Result] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)
    submitted: str = ""
    submitted_from: str = ""
    days_late: int = 0
    penalty: float = 0.0

    @property
    def raw(self) -> float:
        """The points before the late penalty."""
        return sum(r.score for r in self.results.values())

    @property
    def top(self) -> float:
        """The most points."""
        return sum(r.max_score for r in self.results.values())

    @property
    def score(self) -> float:
        """The points after the late penalty."""
        return round(self.raw * (1.0 - self.penalty), 4)


def submissions_in(folder: Path) -> list[tuple[str, Path]]:
    """(folder name, notebook) pairs: ``SUBMISSIONS/name/*.ipynb`` or ``SUBMISSIONS/name.ipynb``."""
    pairs = []
    for path in sorted(Path(folder).rglob("*.ipynb")):
        rel = path.relative_to(folder)
        if ".ipynb_checkpoints" in rel.parts or path.is_symlink():
            continue
        pairs.append((rel.parts[0] if len(rel.parts) > 1 else path.stem, path))
    return pairs


def _lesson_of(nb: NotebookNode | None, path: Path, names: Iterable[str]) -> str:
    names = list(names)
    stamped = nb.metadata.get("lessonlib", {}).get("lesson") if nb is not None else None
    if stamped in names:
        return str(stamped)
    for name in names:  # e.g. 01_graphs_and_laplacians.ipynb, or 01_anything.ipynb
        if path.stem == name or (path.stem[:2].isdigit() and path.stem[:3] == name[:3]):
            return name
    return ""


def _read_notebook(path: Path, cap: int = 32 << 20) -> NotebookNode:
    if path.stat().st_size > cap:
        raise ValueError(f"the file has {path.stat().st_size} bytes, more than {cap}")
    return nbformat.reads(path.read_text(encoding="utf-8"), as_version=4)


def _executed(nb: NotebookNode, run: Run) -> NotebookNode:
    """Return the assembled notebook with the outputs the run recorded (``--executed``)."""
    out = nbformat.from_dict(json.loads(nbformat.writes(nb)))
    for index, rec in run.records.items():
        cell = out.cells[index]
        if cell.cell_type != "code":
            continue
        kept = []
        for output in rec.get("outputs") or []:
            try:
                node = nbformat.from_dict(output)
                nbformat.validate(nbformat.v4.new_notebook(cells=[
                    nbformat.v4.new_code_cell("", outputs=[node])]))
                kept.append(node)
            except Exception:  # an output the sandbox forged or mangled
                kept.append(nbformat.v4.new_output("stream", name="stderr",
                                                   text="[an unreadable output]\n"))
        cell.outputs = kept
        if rec.get("status") != "ok":
            cell.metadata["lessonlib_grading"] = {"status": str(rec.get("status")),
                                                  "detail": str(rec.get("detail"))[:500]}
    return out


def grade(submissions: Path, out: Path, lessons: Path = LESSONS, limits: Limits | None = None,
          *, roster: Path | None = None, deadline: str | datetime | None = None,
          late_penalty: float = 0.0, jobs: int = 2, executed: Path | None = None,
          contain: bool = True, hide: Sequence[Path | str] = (),
          quiet: bool = False) -> dict[str, Any]:
    """Grade every notebook under ``submissions``; write the report and return it.

    ``submissions`` holds ``NAME/NN_lesson.ipynb`` (NAME: a roster ID or the local part of
    an e-mail address) or ``NAME.ipynb`` (the lesson from the metadata the student edition
    stamps, or from an ``NN_`` name). Writes ``out`` (JSON), ``out``'s ``.csv`` (the
    gradebook), ``<stem>-canvas.csv``, ``<stem>-gradescope/NAME/LESSON/results.json`` and
    ``<stem>-feedback/ID.html``. ``late_penalty`` is the fraction of a lesson's points
    taken per started day after ``deadline`` (at most all of them). Never raises for a
    submission: what cannot be graded scores 0 and is listed under ``problems``.

    Examples
    --------
    >>> grade(Path("submissions"), Path("scores.json"), roster=Path("roster.csv"))  # doctest: +SKIP
    """
    limits = limits or Limits()
    if int(jobs) < 1:
        raise ValueError(f"jobs must be at least 1; got {jobs}")
    if not 0.0 <= float(late_penalty) <= 1.0:
        raise ValueError(f"late_penalty is a fraction per day, in [0, 1]; got {late_penalty}")
    if late_penalty and deadline is None:
        raise ValueError("a late penalty needs a deadline")
    due = parse_time(deadline) if isinstance(deadline, str) else (
        deadline if deadline is None or deadline.tzinfo else deadline.astimezone())
    submissions, out = Path(submissions).resolve(), Path(out).resolve()
    if not submissions.is_dir():
        raise ValueError(f"submissions: {submissions} is not a folder")
    say = (lambda *a: None) if quiet else (lambda *a: print(*a, flush=True))
    people = read_roster(Path(roster)) if roster else None
    available = {p.stem: p for p in lessons_in(lessons)}
    pairs = submissions_in(submissions)
    if not pairs and people is None:
        raise ValueError(f"submissions: no .ipynb files under {submissions}")

    work: list[tuple[Graded, NotebookNode | None]] = []
    for name, path in pairs:
        sub = Graded(name, str(path.relative_to(submissions)))
        try:
            nb = _read_notebook(path)
        except Exception as exc:  # any unreadable file is reported, not fatal
            nb = None
            sub.problems.append(f"not a readable notebook: {type(exc).__name__}: "
                                f"{str(exc)[:200]}")
        sub.lesson = _lesson_of(nb, path, available)
        if not sub.lesson:
            sub.problems.append("no lesson matches this notebook (its metadata or name)")
        when, source = submitted_at(path)
        sub.submitted, sub.submitted_from = when.isoformat(timespec="seconds"), source
        sub.days_late = late_days(when, due)
        sub.penalty = min(1.0, float(late_penalty) * sub.days_late)
        work.append((sub, nb))
    seen: dict[tuple[str, str], str] = {}
    for sub, _ in work:  # one notebook per student and lesson
        key = (sub.folder.lower(), sub.lesson)
        if sub.lesson and key in seen:
            sub.problems.append(f"not graded: {seen[key]} is this student's notebook for "
                                f"{sub.lesson} too (keep one)")
            sub.lesson = ""
        elif sub.lesson:
            seen[key] = sub.path

    needed = sorted({sub.lesson for sub, _ in work if sub.lesson})
    catalogue: dict[str, list[Exercise]] = {}
    problems: list[str] = []
    for name in needed:
        nb = nbformat.read(available[name], 4)
        try:
            catalogue[name] = exercises_of(student_notebook(nb, name), name)
        except LessonError as exc:
            problems.append(str(exc))
            say(f"  WARNING: {exc}")
            catalogue[name] = []

    scratch_root = Path(tempfile.mkdtemp(prefix="lessonlib-grading-"))
    import lessonlib

    library_dir = Path(lessonlib.__file__).resolve().parent
    library_before = tree_digest(library_dir)
    also_hidden = [*hide, submissions, Path(lessons).resolve(), out.parent,
                   *([Path(executed).resolve()] if executed else []),
                   *([Path(roster).resolve()] if roster else [])]
    hidden = hidden_paths(also_hidden)
    site = Site(scratch_root)
    containment = detect_containment(contain, site.path, hidden, limits)
    for line in containment.warnings:
        say(f"  WARNING: {line}")
    if containment.contained:
        say(f"containment: {containment.kind} ({len(hidden)} paths hidden, "
            f"{limits.memory_mib} MiB, {limits.processes} processes, {limits.cpu} CPU s, "
            f"{limits.file_size_mib} MiB files per sandbox)")
    slots = list(range(int(jobs)))
    slot_lock = threading.Lock()
    site_trouble: list[str] = []

    def one(sub: Graded, nb: NotebookNode, number: int) -> None:
        with slot_lock:
            slot = slots.pop(0)
        own_site = site if containment.contained else Site(scratch_root)
        try:
            assembled = assemble(nbformat.read(available[sub.lesson], 4), nb)
            # listed again for each sandbox: a worktree added during the batch is hidden too
            run = run_notebook(assembled, limits, containment, own_site.path,
                               hidden_paths(also_hidden), scratch_root / f"run-{number:04d}",
                               slot)
            sub.seconds = run.seconds
            if not own_site.intact():
                sub.problems.append("the read-only copy of lessonlib changed during this run: "
                                    "its scores are void")
                site_trouble.append(sub.path)
                run = Run(killed="", end={"reason": "the copy of lessonlib was modified"})
            scoring = time.monotonic()
            sub.results = score_run(assembled, run, catalogue[sub.lesson], limits)
            sub.scoring_seconds = round(time.monotonic() - scoring, 3)
            if run.duplicates or run.notes:
                sub.problems += run.notes[:5]
            if executed is not None:
                dest = Path(executed) / sub.folder / f"{sub.lesson}.ipynb"
                dest.parent.mkdir(parents=True, exist_ok=True)
                nbformat.write(_executed(assembled, run), dest)
        except Exception as exc:  # one bad submission never stops the batch
            sub.problems.append(f"grading failed: {type(exc).__name__}: {str(exc)[:300]}")
            sub.results = {e.number: Result(0.0, e.max_score, "not run", sub.problems[-1])
                           for e in catalogue[sub.lesson]}
        finally:
            if own_site is not site:
                own_site.remove()
            shutil.rmtree(scratch_root / f"run-{number:04d}", ignore_errors=True)
            with slot_lock:
                slots.append(slot)
        say(f"{sub.folder} / {sub.lesson}: {sub.raw:g}/{sub.top:g}"
            + (f" ({sub.days_late} day(s) late: {sub.score:g})" if sub.days_late else "")
            + f" in {sub.seconds:.1f} s")

    try:
        with ThreadPoolExecutor(max_workers=int(jobs)) as pool:
            futures = []
            for number, (sub, nb) in enumerate(work):
                if nb is None or not sub.lesson or not catalogue.get(sub.lesson):
                    reason = sub.problems[0] if sub.problems else (
                        f"lesson {sub.lesson} cannot be graded (see problems)")
                    sub.results = {e.number: Result(0.0, e.max_score, "not run", reason)
                                   for e in catalogue.get(sub.lesson, [])}
                    continue
                futures.append(pool.submit(one, sub, nb, number))
            for future in futures:
                future.result()
    finally:
        site_after = site.intact()
        site.remove()
        shutil.rmtree(scratch_root, ignore_errors=True)
    library_after = tree_digest(library_dir)
    if library_after != library_before:
        problems.append(f"lessonlib's files ({library_dir}) changed while grading: check "
                        "them before the next batch")
        say(f"  WARNING: {problems[-1]}")
    if not site_after or site_trouble:
        problems.append("the read-only copy of lessonlib changed during the batch "
                        f"({', '.join(site_trouble) or 'after the runs'})")
    for sub, _ in work:
        problems += [f"{sub.path}: {p}" for p in sub.problems]

    report = _report(work, catalogue, people, problems, limits, containment, {
        "path": str(library_dir), "sha256_before": library_before,
        "sha256_after": library_after, "copy_sha256": site.digest,
        "copy_intact": site_after and not site_trouble},
        {"deadline": due.isoformat() if due else None, "penalty_per_day": late_penalty,
         "time": "submitted.txt / NOTEBOOK.submitted.txt / submission_metadata.json, "
                 "else the file's mtime"})
    write_outputs(report, out)
    return report


def _report(work: list[tuple[Graded, NotebookNode | None]], catalogue: dict[str, list[Exercise]],
            people: list[Student] | None, problems: list[str], limits: Limits,
            containment: Containment, library: dict[str, Any],
            late: dict[str, Any]) -> dict[str, Any]:
    lessons = {name: [{"exercise": e.number, "title": e.title, "max_score": e.max_score}
                      for e in exercises] for name, exercises in catalogue.items()}
    roster = people if people is not None else [
        Student(name) for name in sorted({sub.folder for sub, _ in work})]
    by_key: dict[str, Student] = {}
    for person in roster:
        for key in person.keys():
            by_key.setdefault(key, person)
    students: dict[str, dict[str, Any]] = {
        p.id: {"name": p.name, "email": p.email, "folders": [], "lessons": {},
               "columns": dict(p.extra)} for p in roster}
    unmatched = []
    for sub, _ in work:
        person = by_key.get(sub.folder.strip().lower())
        if person is None:
            unmatched.append(sub.path)
            problems.append(f"{sub.path}: no roster student has the ID or e-mail "
                            f"{sub.folder!r}: not in the gradebook")
            continue
        entry = students[person.id]
        if sub.folder not in entry["folders"]:
            entry["folders"].append(sub.folder)
        if not sub.lesson:
            continue
        entry["lessons"][sub.lesson] = {
            "file": sub.path, "seconds": sub.seconds, "scoring_seconds": sub.scoring_seconds,
            "raw_score": sub.raw,
            "score": sub.score, "max_score": sub.top, "submitted": sub.submitted,
            "submitted_from": sub.submitted_from, "days_late": sub.days_late,
            "penalty": sub.penalty, "problems": sub.problems,
            "exercises": {k: asdict(r) for k, r in sub.results.items()}}
    for entry in students.values():
        for name, exercises in catalogue.items():
            if name not in entry["lessons"]:
                entry["lessons"][name] = {
                    "file": None, "seconds": 0.0, "raw_score": 0.0, "score": 0.0,
                    "max_score": sum(e.max_score for e in exercises), "submitted": None,
                    "submitted_from": None, "days_late": 0, "penalty": 0.0, "problems": [],
                    "exercises": {e.number: asdict(Result(0.0, e.max_score, "not submitted",
                                                          "no notebook for this lesson"))
                                  for e in exercises}}
        entry["lessons"] = dict(sorted(entry["lessons"].items()))
        entry["total"] = round(sum(v["score"] for v in entry["lessons"].values()), 4)
        entry["max_total"] = sum(v["max_score"] for v in entry["lessons"].values())
    return {"lessons": lessons, "limits": asdict(limits) | {"cpu_seconds": limits.cpu},
            "containment": containment.describe(), "library": library, "late": late,
            "students": students, "unmatched": unmatched, "problems": problems}


# ------------------------------------------------------------------------------- outputs
def _text(value: str) -> str:
    """Return a CSV text cell defused: a spreadsheet would run ``=...`` as a formula."""
    value = str(value)
    return "'" + value if value[:1] in ("=", "+", "-", "@", "\t", "\r") else value


def _num(value: float) -> str:
    return f"{value:g}"


def write_outputs(report: dict[str, Any], out: Path) -> dict[str, Path]:
    """Write the JSON report, the gradebook CSVs, Gradescope's files and the feedback pages."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    paths = {"json": out, "csv": out.with_suffix(".csv"),
             "canvas": out.with_name(out.stem + "-canvas.csv"),
             "gradescope": out.with_name(out.stem + "-gradescope"),
             "feedback": out.with_name(out.stem + "-feedback")}
    lessons = report["lessons"]
    with paths["csv"].open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        header = ["ID", "name", "e-mail"]
        for lesson, exercises in lessons.items():
            header += [lesson, *(e["exercise"] for e in exercises)]
        writer.writerow([*header, "total"])
        for sid, entry in report["students"].items():
            row = [_text(sid), _text(entry["name"]), _text(entry["email"])]
            for lesson, exercises in lessons.items():
                got = entry["lessons"][lesson]
                row += [_num(got["score"]), *(_num(got["exercises"][e["exercise"]]["score"])
                                              for e in exercises)]
            writer.writerow([*row, _num(entry["total"])])
    with paths["canvas"].open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        canvas = ["Student", "ID", "SIS User ID", "SIS Login ID", "Section"]
        writer.writerow([*canvas, *(f"{lesson} (lessonlib)" for lesson in lessons)])
        writer.writerow(["Points Possible", "", "", "", "",
                         *(_num(sum(e["max_score"] for e in exs)) for exs in lessons.values())])
        for sid, entry in report["students"].items():
            given = {k.lower(): v for k, v in entry.get("columns", {}).items()}
            if "sis user id" in given or "student" in given:  # a Canvas export as the roster
                first = [_text(entry["columns"].get(k, "")) for k in canvas]
            else:
                first = [_text(entry["name"]), "", _text(sid), _text(entry["email"]), ""]
            writer.writerow([*first, *(_num(entry["lessons"][lesson]["score"])
                                       for lesson in lessons)])
    for sid, entry in report["students"].items():
        for lesson, got in entry["lessons"].items():
            if got["file"] is None:
                continue
            dest = paths["gradescope"] / _safe(sid) / lesson / "results.json"
            dest.parent.mkdir(parents=True, exist_ok=True)
            dest.write_text(json.dumps(gradescope_results(got, lessons[lesson]), indent=1,
                                       ensure_ascii=False) + "\n", encoding="utf-8")
        page = paths["feedback"] / f"{_safe(sid)}.html"
        page.parent.mkdir(parents=True, exist_ok=True)
        page.write_text(feedback_page(sid, entry, lessons), encoding="utf-8")
    return paths


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9._@-]", "_", name)[:100] or "_"


def gradescope_results(got: dict[str, Any], exercises: list[dict[str, Any]]) -> dict[str, Any]:
    """Return Gradescope's ``results.json`` of one graded notebook.

    ``score`` (after the late penalty), ``execution_time``, ``output`` (the late penalty),
    and one test per exercise with ``name``, ``number``, ``score``, ``max_score``,
    ``status`` (passed, failed), ``output`` (the check's sentence and the status) and
    ``visibility``.
    """
    tests = []
    for e in exercises:
        r = got["exercises"][e["exercise"]]
        tests.append({"name": f"Exercise {e['exercise']}: {e['title']}",
                      "number": e["exercise"], "score": r["score"],
                      "max_score": r["max_score"],
                      "status": "passed" if r["score"] == r["max_score"] else "failed",
                      "output": f"{r['message']} [{r['status']}]".strip(),
                      "visibility": "visible"})
    note = (f"Handed in {got['days_late']} day(s) late: {got['penalty']:.0%} of "
            f"{_num(got['raw_score'])} points taken." if got["days_late"] else "On time.")
    return {"score": got["score"], "execution_time": round(got["seconds"]),
            "output": note, "visibility": "visible", "stdout_visibility": "hidden",
            "tests": tests}


def feedback_page(sid: str, entry: dict[str, Any], lessons: dict[str, Any]) -> str:
    """Return one student's feedback page (HTML): what each check said, lesson by lesson."""
    esc = html.escape
    parts = [f"<!DOCTYPE html><html lang='en'><meta charset='utf-8'><title>Feedback: "
             f"{esc(entry['name'] or sid)}</title><style>body{{font-family:sans-serif;"
             "max-width:60rem;margin:2rem auto}td,th{border-bottom:1px solid #ccc;"
             "padding:.3rem .6rem;text-align:left;vertical-align:top}</style>",
             f"<h1>Feedback for {esc(entry['name'] or sid)}</h1>",
             f"<p>Total: <strong>{_num(entry['total'])}</strong> of "
             f"{_num(entry['max_total'])} points.</p>"]
    for lesson, got in entry["lessons"].items():
        parts.append(f"<h2>{esc(lesson)}: {_num(got['score'])} of {_num(got['max_score'])}"
                     "</h2>")
        if got["file"] is None:
            parts.append("<p>No notebook was handed in for this lesson.</p>")
        elif got["days_late"]:
            parts.append(f"<p>Handed in {got['days_late']} day(s) late ({esc(got['submitted'])}"
                         f", from {esc(got['submitted_from'])}): {got['penalty']:.0%} of "
                         f"{_num(got['raw_score'])} points taken.</p>")
        parts.append("<table><tr><th>Exercise</th><th>Points</th><th>Status</th>"
                     "<th>What the check said</th></tr>")
        for e in lessons[lesson]:
            r = got["exercises"][e["exercise"]]
            parts.append(f"<tr><td>{esc(e['exercise'])}: {esc(e['title'])}</td><td>"
                         f"{_num(r['score'])}/{_num(r['max_score'])}</td><td>"
                         f"{esc(r['status'])}</td><td>{esc(r['message'])}</td></tr>")
        parts.append("</table>")
    return "\n".join(parts) + "\n</html>\n"


# ------------------------------------------------------------------------------------ CLI
def build_parser() -> argparse.ArgumentParser:
    """Return the command line's parser (``grade`` of tools/classroom.py and tasks.py)."""
    parser = argparse.ArgumentParser(prog="grade", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    d = Limits()
    parser.add_argument("submissions", help="SUBMISSIONS/NAME/NN_lesson.ipynb or "
                        "SUBMISSIONS/NAME.ipynb (NAME: a roster ID or e-mail local part)")
    parser.add_argument("--roster", default=None, help="CSV with columns ID, name, e-mail "
                        "(a Canvas Gradebook export works too)")
    parser.add_argument("--out", default="scores.json", help="the JSON report; beside it "
                        "STEM.csv, STEM-canvas.csv, STEM-gradescope/, STEM-feedback/")
    parser.add_argument("--deadline", default=None, help="ISO 8601 time, e.g. "
                        "2025-03-01T23:59+01:00 (no zone: local time)")
    parser.add_argument("--late-penalty", type=float, default=0.0, help="fraction of a "
                        "lesson's points taken per started day late (default 0)")
    parser.add_argument("--cell-timeout", type=float, default=d.cell_timeout,
                        help="seconds one cell may run (default %(default)s)")
    parser.add_argument("--notebook-timeout", type=float, default=d.notebook_timeout,
                        help="seconds one notebook may run (default %(default)s)")
    parser.add_argument("--memory", type=int, default=d.memory_mib,
                        help="MiB of address space per process (default %(default)s)")
    parser.add_argument("--cpu", type=int, default=None, help="CPU seconds per process "
                        "(default: the notebook's time limit plus 60)")
    parser.add_argument("--processes", type=int, default=d.processes, help="processes and "
                        "threads per sandbox (default %(default)s)")
    parser.add_argument("--file-size", type=int, default=d.file_size_mib,
                        help="MiB of the largest file a process may write (default "
                             "%(default)s)")
    parser.add_argument("--scratch", type=int, default=d.scratch_mib, help="MiB of the "
                        "sandbox's private /tmp (memory-backed; default %(default)s)")
    parser.add_argument("--answer-size", type=int, default=d.answer_bytes,
                        help="bytes of the largest answer a check may show (default "
                             "%(default)s)")
    parser.add_argument("--jobs", type=int, default=2,
                        help="notebooks run at once, a sandbox each (default %(default)s)")
    parser.add_argument("--executed", default=None,
                        help="also save each graded notebook, executed, into this folder")
    parser.add_argument("--hide", action="append", default=[], help="a further path the "
                        "sandboxes must not see (repeat the option for several)")
    parser.add_argument("--no-sandbox", action="store_true", help="run without bubblewrap "
                        "(NOT contained: for trusted notebooks only)")
    parser.add_argument("--lessons", default=str(LESSONS),
                        help="folder of the lesson notebooks NN_name.ipynb (default "
                             "notebooks/)")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line (see the module's docstring); return the exit code."""
    args = build_parser().parse_args(argv)
    limits = Limits(args.cell_timeout, args.notebook_timeout, args.memory, args.cpu,
                    args.processes, args.file_size, args.scratch, args.answer_size)
    report = grade(Path(args.submissions), Path(args.out), Path(args.lessons), limits,
                   roster=Path(args.roster) if args.roster else None, deadline=args.deadline,
                   late_penalty=args.late_penalty, jobs=args.jobs,
                   executed=Path(args.executed) if args.executed else None,
                   contain=not args.no_sandbox, hide=args.hide)
    out = Path(args.out).resolve()
    print(f"scores of {len(report['students'])} students: {out}, {out.with_suffix('.csv')}"
          f" (and -canvas.csv, -gradescope/, -feedback/)"
          + (f"; {len(report['problems'])} problem(s) listed there" if report["problems"]
             else ""))
    if report["containment"]["warnings"]:
        print("WARNING: " + " | ".join(report["containment"]["warnings"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
