#!/usr/bin/env python3
"""Classroom tooling from one source per lesson: student edition, grading, slides, handouts.

    python tools/classroom.py student  [--out DIR] [--lessons DIR]
    python tools/classroom.py grade SUBMISSIONS [--out scores.json] [--cell-timeout S]
                                    [--notebook-timeout S] [--executed DIR] [--lessons DIR]
    python tools/classroom.py slides   [--out DIR] [--lessons DIR]
    python tools/classroom.py handouts [--out DIR] [--lessons DIR]

``python3 tasks.py student|grade|slides|handouts ...`` runs these with the project's
environment. The lessons are the notebooks ``NN_name.ipynb`` of ``notebooks/`` (or of
``--lessons``), written in one convention (docs/grading.md):

- a cell tagged ``solution`` (code or text) belongs to the worked solution: the student
  edition, the slides and the handouts leave it out;
- a cell tagged ``answer`` is the one the student edits (``None`` placeholders);
- a check cell after it displays a :class:`lessonlib.verdict.Verdict` (the checks of
  :mod:`lessonlib.teach.exercises`), whose machine-readable display
  (:data:`lessonlib.verdict.MIME`) carries the exercise id, the score and the maximum.

Grading runs, for each submission, the instructor's lesson with the student's ``answer``
cells (and the cells the student added after them) put in: the check cells are the
instructor's, whatever the submission holds. Each notebook runs headless in its own kernel
(widgets have no front end there and stay inert), under a time limit per cell and per
notebook; a cell that crashes, times out or never runs scores 0 for its exercise and the
batch goes on. Slides and handouts are rendered from the executed student edition with
reveal.js, MathJax, require.js and jQuery copied from the npm registry at build time into
the output (``_vendor/``), so they work offline.
"""

from __future__ import annotations

import argparse
import copy
import csv
import html
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import nbformat
from nbformat import NotebookNode

from lessonlib.verdict import MIME as FEEDBACK_MIME

ROOT = Path(__file__).resolve().parents[1]
LESSONS = ROOT / "notebooks"
LESSON_GLOB = "[0-9][0-9]_*.ipynb"
SOLUTION_TAG = "solution"
ANSWER_TAG = "answer"
#: What the student edition copies from the repository besides the lessons.
EDITION_FILES = ("lessonlib", "binder", "pyproject.toml", "README.md", "tasks.py", "LICENSE")
INLINE_BACKEND = "module://matplotlib_inline.backend_inline"
CHROMIUM = Path(os.environ.get("LESSONLIB_CHROMIUM", "/usr/bin/chromium"))
#: npm packages vendored into the slides and handouts (nbconvert's templates expect
#: reveal.js 4/5's dist/ layout and MathJax 2's API).
NPM_PACKAGES = {"reveal.js": "5.2.1", "mathjax": "2.7.9", "requirejs": "2.3.7",
                "jquery": "3.7.1"}
NPM_CACHE = ROOT / "build" / "npm-vendor"
VENDOR = "_vendor"
#: The parts of MathJax 2 that ``TeX-AMS_CHTML-full,Safe`` loads (73 MB whole, 9 MB this).
MATHJAX_PARTS = ("MathJax.js", "config/TeX-AMS_CHTML-full.js", "config/Safe.js", "extensions",
                 "jax/input/TeX", "jax/output/CommonHTML", "jax/element",
                 "fonts/HTML-CSS/TeX/woff", "localization/en")


# ------------------------------------------------------------------------ lessons and tags
def tags(cell: NotebookNode) -> set[str]:
    """Return the tags of a notebook cell.

    Examples
    --------
    >>> tags(nbformat.v4.new_code_cell("x = 1", metadata={"tags": ["answer"]}))
    {'answer'}
    """
    return set(cell.get("metadata", {}).get("tags", []))


def lessons_in(folder: Path) -> list[Path]:
    """Return the lesson notebooks ``NN_name.ipynb`` of ``folder``, sorted.

    Examples
    --------
    >>> [p.name for p in lessons_in(LESSONS)][:1]
    ['00_start_here.ipynb']
    """
    found = sorted(Path(folder).glob(LESSON_GLOB))
    if not found:
        raise ValueError(f"lessons: no notebooks named NN_name.ipynb in {folder}")
    return found


def student_notebook(nb: NotebookNode, lesson: str) -> NotebookNode:
    """Return the student's copy of a lesson: no ``solution`` cells, no outputs.

    Outputs and execution counts go too (an executed lesson's outputs may show solutions),
    and so do the widget state and the jupytext pairing (the copy stands alone). The cell
    ids stay, so that the grader can find the student's ``answer`` cells; the notebook's
    metadata records ``lesson`` for the grader.

    Examples
    --------
    >>> nb = nbformat.v4.new_notebook(cells=[
    ...     nbformat.v4.new_code_cell("my_x = None", metadata={"tags": ["answer"]}),
    ...     nbformat.v4.new_code_cell("my_x = 3", metadata={"tags": ["solution"]})])
    >>> [c.source for c in student_notebook(nb, "01_demo").cells]
    ['my_x = None']
    """
    out = copy.deepcopy(nb)
    out.cells = [c for c in out.cells if SOLUTION_TAG not in tags(c)]
    for cell in out.cells:
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
        cell.get("metadata", {}).pop("execution", None)
    for key in ("widgets", "jupytext"):
        out.metadata.pop(key, None)
    out.metadata["lessonlib"] = {"lesson": lesson}
    return out


def solution_texts(nb: NotebookNode) -> list[str]:
    """Return the sources of the ``solution`` cells of a lesson."""
    return [c.source for c in nb.cells if SOLUTION_TAG in tags(c) and c.source.strip()]


def _distinctive_lines(solutions: Iterable[str], public: str) -> set[str]:
    """Lines of solution cells that the public text (lessons without solutions) lacks."""
    lines = {ln.strip() for text in solutions for ln in text.splitlines()}
    return {ln for ln in lines if len(ln) >= 12 and ln not in public}


def find_leaks(folder: Path, solutions: list[str], public: str) -> list[str]:
    """Return ``file: text`` for every solution cell, or distinctive line of one, in ``folder``.

    ``public`` is the text of the lessons without their solutions (and of the library):
    a line found there is not a leak.
    """
    whole = [s.strip() for s in solutions if len(s.strip()) >= 12 and s.strip() not in public]
    lines = _distinctive_lines(solutions, public)
    found = []
    for path in sorted(p for p in Path(folder).rglob("*") if p.is_file()):
        try:
            text = path.read_text(encoding="utf-8")
        except (UnicodeDecodeError, OSError):
            continue
        if path.suffix == ".ipynb":  # compare cell sources, not their JSON escapes
            try:
                text = "\n".join(c.source for c in nbformat.reads(text, 4).cells)
            except Exception:  # an unreadable notebook is scanned as text
                pass
        for item in dict.fromkeys([*whole, *sorted(lines)]):
            if item in text:
                found.append(f"{path.relative_to(folder)}: {item[:80]!r}")
    return found


def build_student_edition(out: Path, lessons: Path = LESSONS) -> list[Path]:
    """Write the student edition into ``out`` and return the lesson notebooks written.

    ``out/notebooks/`` holds every lesson without its ``solution`` cells (and the
    dashboards); the package, binder/ and the top-level files are copied beside it. No
    solutions folder and no lesson source with solutions (``lessons/*.py``,
    ``tools/``) is copied. The result is then searched for the text of every solution cell
    (and of ``notebooks/solutions/`` where it still exists); a hit is an error.

    Examples
    --------
    >>> build_student_edition(Path("build/student"))  # doctest: +SKIP
    """
    out = Path(out)
    sources = lessons_in(lessons)
    if out.exists():
        if any(out.iterdir()) and not (out / ".lessonlib-student-edition").exists():
            raise ValueError(f"out: {out} is not empty and is not a student edition; "
                             "choose an empty or new folder")
        shutil.rmtree(out)
    (out / "notebooks").mkdir(parents=True)
    (out / ".lessonlib-student-edition").write_text("written by tools/classroom.py student\n")
    solutions: list[str] = []
    public: list[str] = []
    written = []
    for src in sources:
        nb = nbformat.read(src, 4)
        solutions += solution_texts(nb)
        student = student_notebook(nb, src.stem)
        public += [c.source for c in student.cells]
        dest = out / "notebooks" / src.name
        nbformat.write(student, dest)
        written.append(dest)
    old_solutions = Path(lessons) / "solutions"  # the layout before one source per lesson
    for src in sorted(old_solutions.glob("*.ipynb")):
        solutions += [c.source for c in nbformat.read(src, 4).cells]
    dashboards = Path(lessons) / "dashboards"
    if dashboards.is_dir():
        (out / "notebooks" / "dashboards").mkdir()
        for src in sorted(dashboards.glob("*.ipynb")):
            board = student_notebook(nbformat.read(src, 4), src.stem)
            public += [c.source for c in board.cells]
            nbformat.write(board, out / "notebooks" / "dashboards" / src.name)
    if Path(lessons).resolve() == LESSONS.resolve():
        for name in EDITION_FILES:
            src = ROOT / name
            if src.is_dir():
                shutil.copytree(src, out / name,
                                ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
            elif src.exists():
                shutil.copy2(src, out / name)
    library = "\n".join(p.read_text() for p in (ROOT / "lessonlib").rglob("*.py"))
    leaks = find_leaks(out, solutions, "\n".join(public) + "\n" + library)
    if leaks:
        raise RuntimeError("solution text found in the student edition:\n  "
                           + "\n  ".join(leaks))
    return written


# ----------------------------------------------------------------------------- execution
@dataclass
class CellRun:
    """How one code cell ran: ``status`` is ok, error, timeout, not run or kernel died."""

    status: str
    detail: str = ""


_TIME_LIMIT = "TimeLimit"
_PROBE_SECONDS = 3


def _error_output(name: str, value: str) -> NotebookNode:
    return nbformat.v4.new_output("error", ename=name, evalue=value, traceback=[])


def run_cells(nb: NotebookNode, *, cell_timeout: float, notebook_timeout: float,
              cwd: Path, env: dict[str, str] | None = None) -> dict[int, CellRun]:
    """Execute ``nb`` in place in a fresh kernel; return how each code cell ran, by index.

    Errors do not stop the run. A cell that exceeds ``cell_timeout`` seconds (or what is
    left of ``notebook_timeout``) is interrupted; if the kernel then answers within a few
    seconds the run goes on, otherwise the remaining cells are not run. Once
    ``notebook_timeout`` has passed no further cell starts. The kernel is killed at the end.

    Examples
    --------
    >>> nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("1 / 0")])
    >>> run_cells(nb, cell_timeout=10, notebook_timeout=30, cwd=Path("."))[0].status
    'error'
    """
    from nbclient import NotebookClient
    from nbclient.exceptions import DeadKernelError

    if cell_timeout <= 0 or notebook_timeout <= 0:
        raise ValueError(f"time limits must be positive; got cell_timeout={cell_timeout}, "
                         f"notebook_timeout={notebook_timeout}")
    timed_out: set[int] = set()

    def note_time_limit(cell: NotebookNode, cell_index: int, execute_reply: Any) -> None:
        if ((execute_reply or {}).get("content") or {}).get("ename") == _TIME_LIMIT:
            timed_out.add(cell_index)

    # On a time-out nbclient interrupts the kernel and hands back error_on_timeout as the
    # cell's reply (its own CellTimeoutError would leave a task reading the kernel's output
    # behind, which swallows the output of every later cell).
    client = NotebookClient(nb, kernel_name="python3", allow_errors=True,
                            interrupt_on_timeout=True, on_cell_executed=note_time_limit,
                            error_on_timeout={"ename": _TIME_LIMIT, "evalue": "", "traceback": []},
                            store_widget_state=False, record_timing=False,
                            shutdown_kernel="immediate", startup_timeout=120,
                            resources={"metadata": {"path": str(cwd)}})
    runs: dict[int, CellRun] = {}
    code = [i for i, c in enumerate(nb.cells) if c.cell_type == "code" and c.source.strip()]
    start = time.monotonic()
    stop_reason = ""
    client.reset_execution_trackers()  # as NotebookClient.execute does before its own loop
    with client.setup_kernel(env=env or dict(os.environ)):
        client.wait_for_reply(client.kc.kernel_info())  # the kernel is up
        for index in code:
            cell = nb.cells[index]
            left = notebook_timeout - (time.monotonic() - start)
            if stop_reason or left <= 0:
                runs[index] = CellRun("not run", stop_reason or
                                      f"the notebook's time limit ({notebook_timeout:g} s) "
                                      "was reached")
                continue
            limit = max(1, math.ceil(min(cell_timeout, left)))
            client.timeout = limit
            try:
                client.execute_cell(cell, index)
            except DeadKernelError:
                runs[index] = CellRun("kernel died", "the kernel died in this cell")
                stop_reason = "the kernel died in an earlier cell"
                continue
            if index in timed_out:
                runs[index] = CellRun("timeout", f"stopped after {limit} s")
                cell.outputs.append(_error_output(_TIME_LIMIT, f"stopped after {limit} s"))
                # Does the interrupted kernel answer again? (nbclient stores each executed cell
                # at its index in the notebook: the probe gets one past the end, then goes.)
                # The pause lets a cell that ended just as its time ran out take the
                # interrupt while idle, or the probe take it, not the next cell.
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
                    stop_reason = "the kernel did not recover from an interrupted cell"
                continue
            errors = [o for o in cell.outputs if o.output_type == "error"]
            runs[index] = (CellRun("error", f"{errors[0].ename}: {errors[0].evalue}")
                           if errors else CellRun("ok"))
    return runs


# ------------------------------------------------------------------------------- grading
@dataclass(frozen=True)
class Exercise:
    """One exercise of a lesson: its id (the verdict's exercise), points and check cell."""

    lesson: str
    name: str
    max_score: float
    cell_id: str


@dataclass
class Result:
    """The score of one exercise of one submission, with its status and the message."""

    score: float
    max_score: float
    status: str
    message: str = ""


@dataclass
class Limits:
    """Time limits of grading, in seconds."""

    cell_timeout: float = 120.0
    notebook_timeout: float = 600.0


@dataclass
class Submission:
    """One submitted notebook: whose it is, for which lesson, its results."""

    student: str
    path: str
    lesson: str = ""
    seconds: float = 0.0
    results: dict[str, Result] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)


def feedback_records(cell: NotebookNode) -> list[dict[str, Any]]:
    """Return the exercise verdicts a cell displayed (its :data:`FEEDBACK_MIME` outputs).

    Each record has the verdict's fields, with ``correct`` (the verdict holds) and
    ``message`` (its sentence) for the grader; verdicts that are not an exercise's are left out.

    Examples
    --------
    >>> cell = nbformat.v4.new_code_cell("check()", outputs=[nbformat.v4.new_output(
    ...     "display_data", data={FEEDBACK_MIME: {"exercise": "e", "score": 1, "holds": True,
    ...                                          "sentence": "well done"}})])
    >>> feedback_records(cell)[0]["correct"], feedback_records(cell)[0]["message"]
    (True, 'well done')
    """
    out = []
    for o in cell.get("outputs", []):
        if o.output_type in ("display_data", "execute_result") and FEEDBACK_MIME in o.get(
                "data", {}):
            record = dict(o.data[FEEDBACK_MIME])
            if "exercise" in record:
                out.append({**record, "correct": record.get("holds") is True,
                            "message": record.get("sentence", "")})
    return out


def assemble(lesson: NotebookNode, submission: NotebookNode) -> NotebookNode:
    """Return the notebook to grade: the lesson with the student's answers put in.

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
    lesson_ids = {c.get("id") for c in lesson.cells}
    lesson_sources = {c.source for c in lesson.cells}
    answer_ids = {c.get("id") for c in lesson.cells if ANSWER_TAG in tags(c)}
    by_id = {c.get("id"): i for i, c in enumerate(submission.cells)
             if c.get("id") in answer_ids and ANSWER_TAG in tags(c)}
    # answer cells whose ids the lesson does not know (ids lost or renewed), in order
    spare = [i for i, c in enumerate(submission.cells)
             if ANSWER_TAG in tags(c) and c.get("id") not in answer_ids]
    cells: list[NotebookNode] = []
    for cell in lesson.cells:
        if SOLUTION_TAG in tags(cell):
            continue
        mine = copy.deepcopy(cell)
        cells.append(mine)
        if ANSWER_TAG not in tags(cell):
            continue
        where = by_id.get(cell.get("id"))
        if where is None and spare:
            where = spare.pop(0)
        if where is None:
            continue
        mine.source = submission.cells[where].source
        for extra in submission.cells[where + 1:]:  # the cells the student added after it
            if (extra.get("id") in lesson_ids or extra.source in lesson_sources
                    or ANSWER_TAG in tags(extra)):
                break
            if SOLUTION_TAG not in tags(extra):
                cells.append(copy.deepcopy(extra))
    out = copy.deepcopy(lesson)
    out.cells = cells
    for cell in out.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    return out


def _grading_env() -> dict[str, str]:
    # no figures to draw for a grader; widgets have no front end and stay inert
    return dict(os.environ, MPLBACKEND="Agg")


def exercises_of(lesson_path: Path, limits: Limits) -> tuple[list[Exercise], list[str]]:
    """Run a lesson with its solutions; return its exercises and what went wrong.

    The exercises are the verdicts that the lesson's check cells (not its ``solution``
    cells) display, in order; their names must be unique in the lesson. The solutions are
    expected to earn every point: anything less is reported.
    """
    nb = nbformat.read(lesson_path, 4)
    lesson = lesson_path.stem
    with tempfile.TemporaryDirectory() as cwd:
        runs = run_cells(nb, cell_timeout=limits.cell_timeout,
                         notebook_timeout=limits.notebook_timeout, cwd=Path(cwd),
                         env=_grading_env())
    found: list[Exercise] = []
    problems = [f"{lesson}: cell {i} ({nb.cells[i].get('id')}) of the solution run: "
                f"{run.status} {run.detail}".rstrip() for i, run in runs.items()
                if run.status != "ok"]
    for cell in nb.cells:
        if SOLUTION_TAG in tags(cell):
            continue
        for record in feedback_records(cell):
            name = str(record["exercise"])
            if any(e.name == name for e in found):
                raise ValueError(f"lesson {lesson}: two check cells display the exercise "
                                 f"{name!r}; exercise names must be unique in a lesson")
            found.append(Exercise(lesson, name, float(record["max_score"]), cell.get("id")))
            if not record.get("correct") or record.get("score") != record.get("max_score"):
                problems.append(f"{lesson}: the solution does not earn every point of "
                                f"{name!r} ({record.get('message', '')})")
    if not found:
        problems.append(f"{lesson}: no check cell displayed an exercise's verdict: "
                        "nothing to grade")
    return found, problems


def score(executed: NotebookNode, runs: dict[int, CellRun],
          exercises: list[Exercise]) -> dict[str, Result]:
    """Return the result of every exercise of the lesson from the executed notebook."""
    index = {c.get("id"): i for i, c in enumerate(executed.cells)}
    checks = {index.get(ex.cell_id) for ex in exercises}
    results = {}
    for ex in exercises:
        i = index.get(ex.cell_id)
        run = runs.get(i) if i is not None else None
        if i is not None and run is not None and run.status != "ok":
            run = _answer_trouble(executed, runs, checks, i) or run
        records = [r for r in feedback_records(executed.cells[i])
                   if str(r.get("exercise")) == ex.name] if i is not None else []
        if records:
            rec = records[-1]
            try:
                points = min(max(float(rec.get("score", 0.0)), 0.0), ex.max_score)
            except (TypeError, ValueError):
                points = 0.0
            status = ("correct" if rec.get("correct") and points == ex.max_score else
                      "partial" if points > 0 else "incorrect")
            results[ex.name] = Result(points, ex.max_score, status, str(rec.get("message", "")))
        elif run is not None and run.status != "ok":
            results[ex.name] = Result(0.0, ex.max_score, run.status, run.detail)
        else:
            results[ex.name] = Result(0.0, ex.max_score, "no feedback",
                                      "the check cell displayed no verdict")
    return results


def _answer_trouble(nb: NotebookNode, runs: dict[int, CellRun], checks: set[int | None],
                    check: int) -> CellRun | None:
    """Return the first cell that failed between the previous check cell and this one."""
    earlier = range(max([c for c in checks if c is not None and c < check], default=-1) + 1,
                    check)
    for j in earlier:
        run = runs.get(j)
        if run is not None and run.status != "ok":
            where = "the answer cell" if ANSWER_TAG in tags(nb.cells[j]) else f"cell {j}"
            return CellRun(run.status, f"in {where}: {run.detail}")
    return None


def _student_and_files(submissions: Path) -> list[tuple[str, Path]]:
    """(student, notebook) pairs: SUBMISSIONS/student/*.ipynb or SUBMISSIONS/student.ipynb."""
    pairs = []
    for path in sorted(submissions.rglob("*.ipynb")):
        rel = path.relative_to(submissions)
        if ".ipynb_checkpoints" in rel.parts:
            continue
        pairs.append((rel.parts[0] if len(rel.parts) > 1 else path.stem, path))
    return pairs


def _lesson_of(nb: NotebookNode | None, path: Path, lessons: dict[str, Path]) -> str:
    stamped = (nb.metadata.get("lessonlib", {}).get("lesson") if nb is not None else None)
    if stamped in lessons:
        return stamped
    for name in lessons:  # e.g. 01_graphs_and_laplacians.ipynb, or 01_anything.ipynb
        if path.stem == name or (path.stem.startswith(name[:3]) and path.stem[:2].isdigit()):
            return name
    return ""


def _run_submission(lesson: Path, submission: NotebookNode,
                    limits: Limits) -> tuple[NotebookNode, dict[int, CellRun], float]:
    """Run the lesson with the submission's answers; return it, its cell runs, the time."""
    start = time.monotonic()
    graded = assemble(nbformat.read(lesson, 4), submission)
    with tempfile.TemporaryDirectory() as cwd:
        runs = run_cells(graded, cell_timeout=limits.cell_timeout,
                         notebook_timeout=limits.notebook_timeout, cwd=Path(cwd),
                         env=_grading_env())
    return graded, runs, round(time.monotonic() - start, 2)


def grade(submissions: Path, out: Path, lessons: Path = LESSONS, limits: Limits | None = None,
          executed: Path | None = None, jobs: int = 2) -> dict[str, Any]:
    """Grade every notebook under ``submissions``; write ``out`` (JSON) and its CSV twin.

    ``submissions`` holds ``student/lesson.ipynb`` files (the student is the folder's
    name) or ``student.ipynb`` files (the lesson is read from the notebook's metadata,
    which the student edition sets, or from an ``NN_`` file name). Returns the JSON
    report: per student, per lesson, per exercise the score, the maximum, a status
    (correct, partial, incorrect, error, timeout, not run, kernel died, no feedback, not
    submitted) and the check's message; ``problems`` lists what could not be graded.
    ``jobs`` notebooks run at once, each in its own kernel (the lessons' reference runs
    with their solutions among them).

    Examples
    --------
    >>> grade(Path("submissions"), Path("scores.json"))  # doctest: +SKIP
    """
    limits = limits or Limits()
    if int(jobs) < 1:
        raise ValueError(f"jobs must be at least 1; got {jobs}")
    jobs = int(jobs)
    submissions, out = Path(submissions), Path(out)
    if not submissions.is_dir():
        raise ValueError(f"submissions: {submissions} is not a folder")
    available = {p.stem: p for p in lessons_in(lessons)}
    pairs = _student_and_files(submissions)
    if not pairs:
        raise ValueError(f"submissions: no .ipynb files under {submissions}")
    work: list[tuple[Submission, NotebookNode | None]] = []
    for student, path in pairs:
        sub = Submission(student, str(path.relative_to(submissions)))
        try:
            nb = nbformat.read(path, 4)
        except Exception as exc:  # any unreadable file is reported, not fatal
            nb = None
            sub.problems.append(f"not a readable notebook: {type(exc).__name__}: {exc}")
        sub.lesson = _lesson_of(nb, path, available)
        if not sub.lesson:
            sub.problems.append("no lesson matches this notebook (its metadata or name)")
        work.append((sub, nb))

    needed = sorted({sub.lesson for sub, _ in work if sub.lesson})
    roster: dict[str, list[Exercise]] = {}
    problems: list[str] = []
    with ThreadPoolExecutor(max_workers=jobs) as pool:  # each notebook has its own kernel
        references = {name: pool.submit(exercises_of, available[name], limits)
                      for name in needed}
        running = {id(sub): pool.submit(_run_submission, available[sub.lesson], nb, limits)
                   for sub, nb in work if nb is not None and sub.lesson}
        for name, reference in references.items():
            roster[name], trouble = reference.result()
            print(f"reference run of {name} (its solutions): {len(roster[name])} exercises",
                  flush=True)
            problems += trouble
            for line in trouble:
                print(f"  WARNING: {line}", flush=True)
        for sub, _ in work:
            exercises = roster.get(sub.lesson, [])
            if id(sub) not in running:
                sub.results = {e.name: Result(0.0, e.max_score, "not run", sub.problems[0])
                               for e in exercises}
                problems += [f"{sub.path}: {p}" for p in sub.problems]
                continue
            try:
                graded, runs, sub.seconds = running[id(sub)].result()
                sub.results = score(graded, runs, exercises)
                if executed is not None:
                    dest = Path(executed) / sub.student / f"{sub.lesson}.ipynb"
                    dest.parent.mkdir(parents=True, exist_ok=True)
                    nbformat.write(graded, dest)
            except Exception as exc:  # one bad submission never stops the batch
                sub.problems.append(f"grading failed: {type(exc).__name__}: {exc}")
                problems.append(f"{sub.path}: {sub.problems[-1]}")
                sub.results = {e.name: Result(0.0, e.max_score, "not run", sub.problems[-1])
                               for e in exercises}
            got = sum(r.score for r in sub.results.values())
            top = sum(r.max_score for r in sub.results.values())
            print(f"{sub.student} / {sub.lesson}: {got:g}/{top:g} in {sub.seconds:.1f} s",
                  flush=True)

    report = _report(work, roster, problems, limits)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=1, ensure_ascii=False) + "\n")
    _write_csv(report, roster, out.with_suffix(".csv"))
    return report


def _report(work: list[tuple[Submission, NotebookNode | None]],
            roster: dict[str, list[Exercise]], problems: list[str],
            limits: Limits) -> dict[str, Any]:
    students: dict[str, dict[str, Any]] = {}
    for sub, _ in work:
        if not sub.lesson:
            students.setdefault(sub.student, {})
            continue
        got = sum(r.score for r in sub.results.values())
        top = sum(r.max_score for r in sub.results.values())
        students.setdefault(sub.student, {})[sub.lesson] = {
            "file": sub.path, "seconds": sub.seconds, "score": got, "max_score": top,
            "exercises": {k: asdict(r) for k, r in sub.results.items()},
            "problems": sub.problems}
    for lessons in students.values():  # a lesson someone handed in and this student did not
        for name, exercises in roster.items():
            if name not in lessons:
                lessons[name] = {
                    "file": None, "seconds": 0.0, "score": 0.0,
                    "max_score": sum(e.max_score for e in exercises), "problems": [],
                    "exercises": {e.name: asdict(Result(0.0, e.max_score, "not submitted"))
                                  for e in exercises}}
    return {
        "lessons": {name: [{"exercise": e.name, "max_score": e.max_score} for e in exs]
                    for name, exs in roster.items()},
        "limits": asdict(limits),
        "students": dict(sorted(students.items())),
        "problems": problems,
    }


def _write_csv(report: dict[str, Any], roster: dict[str, list[Exercise]], path: Path) -> None:
    columns = [(name, e.name) for name, exs in roster.items() for e in exs]
    top = sum(e.max_score for exs in roster.values() for e in exs)
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(["student", *[f"{lesson}: {ex}" for lesson, ex in columns], "total",
                         "max_total"])
        for student, lessons in report["students"].items():
            row = [lessons.get(lesson, {}).get("exercises", {}).get(ex, {}).get("score", 0.0)
                   for lesson, ex in columns]
            writer.writerow([student, *(f"{v:g}" for v in row), f"{sum(row):g}", f"{top:g}"])


# ---------------------------------------------------------------- slides and handouts
def npm_modules() -> Path:
    """Return the node_modules folder with :data:`NPM_PACKAGES`, installing them if needed."""
    modules = NPM_CACHE / "node_modules"

    def ready() -> bool:
        for name, version in NPM_PACKAGES.items():
            meta = modules / name / "package.json"
            if not meta.exists() or json.loads(meta.read_text()).get("version") != version:
                return False
        return True

    if ready():
        return modules
    npm = shutil.which("npm")
    if npm is None:
        raise RuntimeError("the slides and handouts copy reveal.js and MathJax from the npm "
                           "registry: install Node.js with npm (Debian: apt-get install npm)")
    NPM_CACHE.mkdir(parents=True, exist_ok=True)
    specs = [f"{name}@{version}" for name, version in NPM_PACKAGES.items()]
    print(f"vendoring {' '.join(specs)} into {NPM_CACHE} ...", flush=True)
    subprocess.run([npm, "install", "--no-save", "--no-audit", "--no-fund", "--ignore-scripts",
                    "--prefix", str(NPM_CACHE), *specs], check=True)
    if not ready():
        raise RuntimeError(f"npm did not install {specs} into {modules}")
    return modules


def vendor(out: Path, reveal: bool) -> Path:
    """Copy MathJax, require.js, jQuery (and reveal.js) into ``out/_vendor``; return it."""
    modules = npm_modules()
    dest = Path(out) / VENDOR
    if dest.exists():
        shutil.rmtree(dest)
    dest.mkdir(parents=True)
    for part in MATHJAX_PARTS:
        src = modules / "mathjax" / part
        target = dest / "mathjax" / part
        target.parent.mkdir(parents=True, exist_ok=True)
        (shutil.copytree if src.is_dir() else shutil.copy2)(src, target)
    shutil.copy2(modules / "requirejs" / "require.js", dest / "require.js")
    shutil.copy2(modules / "jquery" / "dist" / "jquery.min.js", dest / "jquery.min.js")
    if reveal:
        for part in ("dist", "plugin/notes", "LICENSE"):
            src, target = modules / "reveal.js" / part, dest / "reveal.js" / part
            target.parent.mkdir(parents=True, exist_ok=True)
            (shutil.copytree if src.is_dir() else shutil.copy2)(src, target)
    return dest


def executed_student_lesson(path: Path, timeout: float = 600.0) -> NotebookNode:
    """Return the student edition of a lesson, executed (figures drawn inline)."""
    from nbclient import NotebookClient

    nb = student_notebook(nbformat.read(path, 4), Path(path).stem)
    client = NotebookClient(nb, kernel_name="python3", timeout=int(timeout),
                            store_widget_state=False, record_timing=False,
                            resources={"metadata": {"path": str(Path(path).parent)}})
    client.execute(env=dict(os.environ, MPLBACKEND=INLINE_BACKEND))
    nb.metadata.pop("widgets", None)
    return nb


def mark_slides(nb: NotebookNode) -> NotebookNode:
    """Give every cell a reveal.js slide type unless it has one: a heading starts a slide.

    A Markdown cell that starts with ``#`` or ``##`` opens a new slide, one that starts
    with ``###`` or ``**Exercise`` a sub-slide below it; every other cell continues the
    current slide (the slides scroll when a cell is long).
    """
    for i, cell in enumerate(nb.cells):
        show = cell.metadata.setdefault("slideshow", {})
        if "slide_type" in show:
            continue
        text = cell.source.lstrip() if cell.cell_type == "markdown" else ""
        if i == 0 or re.match(r"#{1,2}\s", text):
            show["slide_type"] = "slide"
        elif re.match(r"###\s|\*\*Exercise", text):
            show["slide_type"] = "subslide"
        else:
            show["slide_type"] = "-"
    return nb


_OFFLINE_TEMPLATE = ("{%- extends 'index.html.j2' -%}\n"
                     "{% block html_head_js_mermaidjs %}{% endblock html_head_js_mermaidjs %}\n")


def _offline_exporter(kind: str) -> Any:
    """Return nbconvert's HTML or reveal.js exporter, loading its scripts from _vendor/."""
    from jinja2 import DictLoader
    from nbconvert import HTMLExporter, SlidesExporter
    from traitlets.config import Config

    config = Config()
    name = "SlidesExporter" if kind == "slides" else "HTMLExporter"
    config[name].mathjax_url = f"{VENDOR}/mathjax/MathJax.js?config=TeX-AMS_CHTML-full,Safe"
    config[name].require_js_url = f"{VENDOR}/require.js"
    config[name].jquery_url = f"{VENDOR}/jquery.min.js"
    config[name].embed_images = True
    if kind == "slides":
        config.SlidesExporter.reveal_url_prefix = f"{VENDOR}/reveal.js"
        config.SlidesExporter.reveal_theme = "white"  # its fonts ship with reveal.js
        config.SlidesExporter.reveal_scroll = True
        config.SlidesExporter.reveal_number = "c/t"
        # 16:10 at 1280 px (nbconvert's default is 960 x 700): the lessons' two-column
        # equations fit on a slide
        config.SlidesExporter.reveal_width = "1280"
        config.SlidesExporter.reveal_height = "800"
    cls = SlidesExporter if kind == "slides" else HTMLExporter
    loader = DictLoader({"classroom_offline.html.j2": _OFFLINE_TEMPLATE})
    # nbconvert has no setting for mermaid.js's URL (a module imported from cdnjs): the
    # template drops that block; the lessons draw no mermaid diagrams
    return cls(config=config, extra_loaders=[loader], template_file="classroom_offline.html.j2")


def build_slides(out: Path, lessons: Path = LESSONS) -> list[Path]:
    """Write a reveal.js slide deck per lesson into ``out``; return their paths.

    Each deck is the executed student edition of its lesson (figures embedded as PNG
    data), split into slides at its headings, and loads reveal.js, MathJax, require.js
    and jQuery from ``out/_vendor``: the folder works offline. ``out/index.html`` lists
    the decks.
    """
    out = Path(out)
    sources = lessons_in(lessons)
    out.mkdir(parents=True, exist_ok=True)
    vendor(out, reveal=True)
    exporter = _offline_exporter("slides")
    decks = []
    for src in sources:
        print(f"slides of {src.name} ...", flush=True)
        body, _ = exporter.from_notebook_node(mark_slides(executed_student_lesson(src)),
                                              resources={"metadata": {"name": src.stem}})
        deck = out / f"{src.stem}.slides.html"
        deck.write_text(body, encoding="utf-8")
        decks.append(deck)
    items = "\n".join(f"<li><a href='{html.escape(d.name)}'>{html.escape(d.stem)}</a></li>"
                      for d in decks)
    (out / "index.html").write_text(f"<!DOCTYPE html><meta charset='utf-8'><title>Slides"
                                    f"</title><h1>Slides</h1><ul>{items}</ul>\n")
    return decks


def build_handouts(out: Path, lessons: Path = LESSONS) -> list[Path]:
    """Write a PDF per lesson into ``out`` (the executed student edition, figures included).

    nbconvert renders the HTML (its ``lab`` template, scripts from a local copy) and
    Debian's chromium (:data:`CHROMIUM`, through Playwright: nbconvert's own ``webpdf``
    exporter cannot be pointed at a system browser) prints it to A4 with every request
    to the network refused.
    """
    from playwright.sync_api import sync_playwright

    out = Path(out)
    sources = lessons_in(lessons)
    if not CHROMIUM.exists():
        raise RuntimeError(f"the handouts are printed by chromium, and {CHROMIUM} is missing "
                           "(Debian: apt-get install chromium; or set LESSONLIB_CHROMIUM)")
    out.mkdir(parents=True, exist_ok=True)
    pdfs = []
    with tempfile.TemporaryDirectory() as tmp, sync_playwright() as playwright:
        vendor(Path(tmp), reveal=False)
        exporter = _offline_exporter("html")
        browser = playwright.chromium.launch(executable_path=str(CHROMIUM), args=[
            "--no-sandbox", "--disable-gpu", "--disable-background-networking"])
        try:
            for src in sources:
                print(f"handout of {src.name} ...", flush=True)
                body, _ = exporter.from_notebook_node(executed_student_lesson(src),
                                                      resources={"metadata": {"name": src.stem}})
                page_file = Path(tmp) / f"{src.stem}.html"
                page_file.write_text(body, encoding="utf-8")
                pdfs.append(_print_pdf(browser, page_file, out / f"{src.stem}.pdf"))
        finally:
            browser.close()
    return pdfs


def _print_pdf(browser: Any, page_file: Path, pdf: Path) -> Path:
    page = browser.new_page()
    failed: list[str] = []
    page.route(re.compile(r"^(https?|wss?)://"), lambda route: route.abort())
    page.on("requestfailed", lambda request: failed.append(request.url))
    page.goto(page_file.as_uri(), wait_until="load")
    page.evaluate("() => new Promise(done => (window.MathJax && MathJax.Hub) ? "
                  "MathJax.Hub.Queue(done) : done())")
    page.emulate_media(media="print")
    # on paper a long code line wraps instead of running off the page's edge
    page.add_style_tag(content="pre { white-space: pre-wrap !important; "
                               "overflow-wrap: anywhere; }")
    page.pdf(path=str(pdf), format="A4", print_background=True,
             margin={"top": "15mm", "bottom": "15mm", "left": "12mm", "right": "12mm"})
    page.close()
    if failed:
        print(f"  WARNING: {pdf.name}: these resources did not load: {failed}", flush=True)
    return pdf


# ------------------------------------------------------------------------------------ CLI
def main(argv: list[str] | None = None) -> int:
    """Run the command line (see the module's docstring); return the exit code."""
    parser = argparse.ArgumentParser(prog="classroom", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    lessons_help = "folder of the lesson notebooks NN_name.ipynb (default notebooks/)"
    student = sub.add_parser("student", help="write the student edition (no solutions)")
    student.add_argument("--out", default=str(ROOT / "build" / "student"))
    grader = sub.add_parser("grade", help="grade a folder of completed notebooks")
    grader.add_argument("submissions", help="SUBMISSIONS/student/lesson.ipynb or "
                        "SUBMISSIONS/student.ipynb")
    grader.add_argument("--out", default="scores.json",
                        help="the JSON report; the CSV is written beside it (scores.csv)")
    grader.add_argument("--cell-timeout", type=float, default=Limits.cell_timeout,
                        help="seconds one cell may run (default %(default)s)")
    grader.add_argument("--notebook-timeout", type=float, default=Limits.notebook_timeout,
                        help="seconds one notebook may run (default %(default)s)")
    grader.add_argument("--jobs", type=int, default=2,
                        help="notebooks run at once, a kernel each (default %(default)s)")
    grader.add_argument("--executed", default=None,
                        help="also save each graded notebook, executed, into this folder")
    slides = sub.add_parser("slides", help="reveal.js slides of each lesson (offline)")
    slides.add_argument("--out", default=str(ROOT / "build" / "slides"))
    handouts = sub.add_parser("handouts", help="a PDF of each executed lesson (chromium)")
    handouts.add_argument("--out", default=str(ROOT / "build" / "handouts"))
    for each in (student, grader, slides, handouts):
        each.add_argument("--lessons", default=str(LESSONS), help=lessons_help)
    args = parser.parse_args(argv)
    lessons = Path(args.lessons)
    if args.command == "student":
        written = build_student_edition(Path(args.out), lessons)
        print(f"student edition: {len(written)} lessons in {Path(args.out).resolve()} "
              "(no solution cells, no solutions folder)")
    elif args.command == "grade":
        report = grade(Path(args.submissions), Path(args.out), lessons,
                       Limits(args.cell_timeout, args.notebook_timeout),
                       Path(args.executed) if args.executed else None, args.jobs)
        print(f"scores of {len(report['students'])} students: {Path(args.out).resolve()} and "
              f"{Path(args.out).with_suffix('.csv').resolve()}"
              + (f"; {len(report['problems'])} problem(s) listed there"
                 if report["problems"] else ""))
    elif args.command == "slides":
        decks = build_slides(Path(args.out), lessons)
        print(f"{len(decks)} slide decks in {Path(args.out).resolve()} (open index.html; "
              "they work offline)")
    else:
        pdfs = build_handouts(Path(args.out), lessons)
        print(f"{len(pdfs)} handouts in {Path(args.out).resolve()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
