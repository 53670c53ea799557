"""The grader's cost: per submission contained and not, a class of 30, the sandbox's overhead.

    nice python benchmarks/grading.py [--lesson 01] [--pairs 3] [--class-size 30] [--jobs 2]
                                      [--class-uncontained] [--out FILE]

Everything is measured in one run, on the same submission: the lesson's instructor edition
handed in (every answer right, so every check runs to the end), graded by
``tools/grader.py`` in-process as ``python3 tasks.py grade`` would.

1. The sandbox's start: ``bwrap ... python -c pass`` against ``python -c pass``.
2. ``--pairs`` batches of one submission each, alternately contained (bubblewrap) and not
   (``--no-sandbox``: the same runner, limits and clean environment, without bubblewrap),
   so that the machine's load falls on both alike; the median time per submission of each,
   and their ratio, the overhead of containment.
3. A class: ``--class-size`` copies of the submission in one contained batch with
   ``--jobs`` sandboxes at once (and, with ``--class-uncontained``, the same batch without
   bubblewrap): the wall time, per submission.

The times are wall-clock seconds and depend on the machine's load (the lessons' kernels are
most of it); the ratio is what to compare.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("grader", ROOT / "tools" / "grader.py")
grader = importlib.util.module_from_spec(_spec)
sys.modules["grader"] = grader
_spec.loader.exec_module(grader)


def instructor_submission(lesson: Path) -> nbformat.NotebookNode:
    """The lesson's instructor edition as a student would hand it in (solutions as answers)."""
    nb = nbformat.read(lesson, 4)
    nb.cells = [c for c in nb.cells if "slip" not in c.metadata.get("tags", [])]
    for cell in nb.cells:
        if cell.cell_type == "code" and "solution" in cell.metadata.get("tags", []):
            cell.metadata["tags"] = []
    nb.metadata["lessonlib"] = {"lesson": lesson.stem}
    return nb


def batch(folder: Path, lesson: Path, copies: int, contain: bool, jobs: int,
          limits: grader.Limits) -> tuple[float, list[float], dict]:
    """Grade ``copies`` copies of the submission; return the wall time, each run's, the report."""
    subs = folder / "submissions"
    shutil.rmtree(subs, ignore_errors=True)
    nb = instructor_submission(lesson)
    for k in range(copies):
        (subs / f"student{k:03d}").mkdir(parents=True)
        nbformat.write(nb, subs / f"student{k:03d}" / lesson.name)
    start = time.perf_counter()
    report = grader.grade(subs, folder / "out" / "scores.json", grader.LESSONS, limits,
                          jobs=jobs, contain=contain, quiet=True)
    wall = time.perf_counter() - start
    runs = [s["lessons"][lesson.stem]["seconds"] for s in report["students"].values()]
    scores = {s["lessons"][lesson.stem]["score"] for s in report["students"].values()}
    top = {s["lessons"][lesson.stem]["max_score"] for s in report["students"].values()}
    if scores != top:
        raise SystemExit(f"the instructor's edition did not earn full marks: {scores} of {top}"
                         f"; problems: {report['problems'][:3]}")
    return wall, runs, report


def sandbox_start(repeats: int = 5) -> tuple[float, float]:
    """Median seconds of ``python -c pass`` in a fresh sandbox and outside one."""
    limits = grader.Limits()
    with tempfile.TemporaryDirectory() as tmp:
        site = grader.Site(Path(tmp))
        hidden = grader.hidden_paths()
        containment = grader.detect_containment(True, site.path, hidden, limits)
        if not containment.contained:
            site.remove()
            raise SystemExit("bubblewrap does not work here: " + "; ".join(
                containment.warnings))
        argv = grader.bwrap_argv(containment, site.path, hidden, limits,
                                 [sys.executable, "-c", "pass"])
        inside, outside = [], []
        for _ in range(repeats):
            start = time.perf_counter()
            subprocess.run(argv, check=True, env={"PATH": "/usr/bin:/bin"})
            inside.append(time.perf_counter() - start)
            start = time.perf_counter()
            subprocess.run([sys.executable, "-c", "pass"], check=True, env={})
            outside.append(time.perf_counter() - start)
        site.remove()
    return statistics.median(inside), statistics.median(outside)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--lesson", default="01", help="the lesson's number (default 01)")
    parser.add_argument("--pairs", type=int, default=3)
    parser.add_argument("--class-size", type=int, default=30)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--class-uncontained", action="store_true",
                        help="also grade the class without bubblewrap")
    parser.add_argument("--out", default=None, help="also write the table to this file")
    args = parser.parse_args()
    lesson = next(p for p in grader.lessons_in(grader.LESSONS) if p.stem.startswith(args.lesson))
    limits = grader.Limits(cell_timeout=300, notebook_timeout=900)
    lines = [f"grading benchmark: lesson {lesson.stem}, {os.cpu_count()} cores, load "
             f"average {os.getloadavg()[0]:.1f} at the start"]

    inside, outside = sandbox_start()
    lines.append(f"sandbox start (python -c pass): {inside:.3f} s contained, {outside:.3f} s "
                 f"not ({inside - outside:+.3f} s)")

    per = {True: [], False: []}
    walls = {True: [], False: []}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.pairs):
            for contain in ((True, False) if k % 2 == 0 else (False, True)):
                wall, runs, _ = batch(Path(tmp) / f"pair{k}{contain}", lesson, 1, contain, 1,
                                      limits)
                per[contain] += runs
                walls[contain].append(wall)
                print(f"  pair {k + 1}: {'contained  ' if contain else 'uncontained'} "
                      f"{runs[0]:.1f} s a submission, {wall:.1f} s the batch", flush=True)
        med = {c: statistics.median(per[c]) for c in per}
        batch_med = {c: statistics.median(walls[c]) for c in walls}
        lines.append(f"one submission ({args.pairs} of each, alternated): {med[True]:.1f} s "
                     f"contained, {med[False]:.1f} s not: ratio {med[True] / med[False]:.2f}")
        lines.append(f"one-submission batch, grader start included: {batch_med[True]:.1f} s "
                     f"contained, {batch_med[False]:.1f} s not: ratio "
                     f"{batch_med[True] / batch_med[False]:.2f}")
        for contain in (True, False) if args.class_uncontained else (True,):
            wall, runs, report = batch(Path(tmp) / f"class{contain}", lesson, args.class_size,
                                       contain, args.jobs, limits)
            how = ("contained: " + report["containment"]["kind"]) if contain else "not contained"
            lines.append(f"class of {args.class_size} ({args.jobs} at once, {how}): "
                         f"{wall:.0f} s, {wall / args.class_size:.1f} s a submission "
                         f"(each run {statistics.median(runs):.1f} s median, "
                         f"{max(runs):.1f} s at most)")
    text = "\n".join(lines)
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")


if __name__ == "__main__":
    main()
