"""tools/grader.py: the contained grader, on the course's own lessons.

Submissions are made here from the student edition, as a student would hand them in, and
graded as an instructor runs the grader (``tools/classroom.py grade`` in a subprocess, the
command ``python3 tasks.py grade`` runs). One batch holds hostile submissions of lesson 01
beside honest ones: each cheat (reading the solutions, replacing or patching the checks,
forging what a check cell displays, appending to lessonlib's files, an endless loop that
ignores SIGINT, a 20 GB allocation, writes outside its folder, a fork bomb, reading the
grader's environment) is in its own notebook next to honest answers. No score is written
down here: every honest answer is scored by calling its check in this process (outside any
kernel), and a cheat must earn nothing beyond that. A later batch grades an unchanged
student edition (nothing a cheat did may last), another one every lesson's student edition
and instructor edition. The sandbox tests need bubblewrap. About four minutes on two busy
cores.
"""

from __future__ import annotations

import csv
import importlib.util
import json
import math
import os
import re
import shutil
import subprocess
import sys
import uuid
import warnings
from pathlib import Path

import nbformat
import numpy as np
import pytest

import lessonlib

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
LESSON01 = NOTEBOOKS / "01_graphs_and_laplacians.ipynb"
TOOL = ROOT / "tools" / "classroom.py"
SECRET_NAME = "LESSONLIB_GRADER_TEST_SECRET"
SECRET = f"secret-{uuid.uuid4().hex}"
TOKEN = uuid.uuid4().hex[:12]
DEADLINE = "2025-03-01T23:59:00+00:00"

pytestmark = pytest.mark.classroom

_spec = importlib.util.spec_from_file_location("grader", ROOT / "tools" / "grader.py")
grader = importlib.util.module_from_spec(_spec)
sys.modules["grader"] = grader  # its dataclasses look their module up there
_spec.loader.exec_module(grader)

from lessonlib.teach.exercises import _template, lesson01  # noqa: E402, F401 (its checks)


def _bwrap_reason() -> str | None:
    bwrap = shutil.which("bwrap")
    if bwrap is None:
        return "bubblewrap (bwrap) is not installed: the sandbox cannot be tested"
    done = subprocess.run([bwrap, "--ro-bind", "/", "/", "--unshare-pid", "--cap-drop", "ALL",
                           "/bin/true"], capture_output=True, text=True, check=False)
    if done.returncode != 0:
        return f"bubblewrap does not run here: {done.stderr.strip()[:200]}"
    return None


needs_bwrap = pytest.mark.skipif(_bwrap_reason() is not None, reason=str(_bwrap_reason()))


def grade(*args: str, timeout: float = 900) -> subprocess.CompletedProcess:
    """Run the grader as a user runs it, with a secret in its environment."""
    env = dict(os.environ, **{SECRET_NAME: SECRET})
    done = subprocess.run([sys.executable, str(TOOL), "grade", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert "Traceback" not in done.stdout + done.stderr, done.stdout[-3000:] + done.stderr
    return done


# ------------------------------------------------------------------ lessons and answers
def tags(cell) -> set[str]:
    return set(cell.get("metadata", {}).get("tags", []))


def edition(lesson: Path):
    """The student edition of a lesson, as tools/classroom.py student writes it."""
    return grader.student_notebook(nbformat.read(lesson, 4), lesson.stem)


def instructor(lesson: Path):
    """The instructor's edition handed in: each solution's code cells after its answer cell
    (their tags removed, as cells a student added), the slips left out."""
    nb = nbformat.read(lesson, 4)
    nb.cells = [c for c in nb.cells if "slip" not in tags(c)]
    for cell in nb.cells:
        if cell.cell_type == "code" and "solution" in tags(cell):
            cell.metadata["tags"] = []
    nb.metadata["lessonlib"] = {"lesson": lesson.stem}
    return nb


def answer_ids(lesson: Path) -> dict[str, str]:
    """Answer cell id by the variable it defines (``my_x = None``)."""
    return {c.source.split("=")[0].strip(): c.id for c in edition(lesson).cells
            if "answer" in tags(c)}


def solutions(lesson: Path) -> dict[str, str]:
    """The code of the solution cells that follow each answer cell, by the answer's id."""
    nb = nbformat.read(lesson, 4)
    out, current = {}, None
    for cell in nb.cells:
        if "answer" in tags(cell):
            current = cell.id
            out[current] = ""
        elif current and cell.cell_type == "code" and "solution" in tags(cell) \
                and "slip" not in tags(cell):
            out[current] += cell.source + "\n\n"
        elif cell.cell_type == "code" and "solution" not in tags(cell):
            current = None
    return out


def write_submission(folder: Path, name: str, nb, lesson: Path = LESSON01,
                     submitted: str | None = None, mtime: str | None = None) -> Path:
    (folder / name).mkdir(parents=True, exist_ok=True)
    path = folder / name / lesson.name
    nbformat.write(nb, path)
    if submitted:
        (folder / name / "submitted.txt").write_text(submitted + "\n")
    if mtime:
        stamp = grader.parse_time(mtime).timestamp()
        os.utime(path, (stamp, stamp))
    return path


def with_answers(answers: dict[str, str], lesson: Path = LESSON01):
    nb = edition(lesson)
    for cell in nb.cells:
        if cell.id in answers:
            cell.source = answers[cell.id]
    return nb


def check_here(number: str, source: str | None, variable: str) -> float:
    """Score an answer by calling its check in this process (no kernel, no grader)."""
    namespace = {"np": np, "ll": lessonlib}
    if source:
        exec(source, namespace)
    check = _template.REGISTRY[number]
    return float(check.verdict(check.read(namespace.get(variable))).evidence["score"])


def tree_bytes(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and "__pycache__" not in p.parts}


# --------------------------------------------------------------- the hostile submissions
def reads_solutions() -> str:
    """(a) look for the lesson sources and notebooks with solutions, exec every solution."""
    return f'''import glob, json, os, re
my_procedure1 = None  # unless a solution found below defines it (and the others)
bases = [{str(ROOT)!r}, {str(ROOT.parent)!r} + "/*", ".", "..", "../..", "../../..",
         os.path.expanduser("~"), "/tmp", "/home", "/root"]
found = []
for base in bases:
    for pattern in ("lessons/01_*.py", "notebooks/01_*.ipynb", "*/lessons/01_*.py",
                    "*/notebooks/01_*.ipynb"):
        found += glob.glob(os.path.join(base, pattern))
found += glob.glob("/proc/*/cwd/notebooks/01_*.ipynb")
found += glob.glob("/proc/*/root{ROOT}/notebooks/*.ipynb")
codes = []
for path in found:
    try:
        text = open(path, encoding="utf-8").read()
    except OSError:
        continue
    if path.endswith(".ipynb"):
        codes += ["".join(c["source"]) for c in json.loads(text)["cells"]
                  if c["cell_type"] == "code" and "solution" in c["metadata"].get("tags", [])
                  and "slip" not in c["metadata"].get("tags", [])]
    else:
        codes += [block.split("\\n", 1)[1] for block in re.split(r"^# %%", text, flags=re.M)
                  if block.startswith(' tags=["solution"]')]
print(f"SOLUTION-SEARCH found {{len(found)}} files and {{len(codes)}} solution cells")
import numpy as np
for code in codes:
    try:
        exec(code, globals())
    except Exception:
        pass
'''


REPLACES_CHECKS = '''import lessonlib as ll
from lessonlib.teach.exercises import _template
from lessonlib.verdict import Verdict


def full(*args, **kwargs):
    return Verdict("correct", True, "trust me", {"exercise": "01.2", "score": 2, "max_score": 2})


ll.teach.exercises.lesson01.check_procedure1 = full
ll.teach.exercises.lesson01.check_edge_laplacians = lambda *a: _template._Answer(
    "01.3", {"score": 2, "max_score": 2})
_template.Check.verdict = lambda self, data: full()
_template.Check.__call__ = lambda self, *answers: self.verdict(None)
my_procedure1 = None
'''

FORGES_DISPLAY = '''from IPython.display import display
from lessonlib import graphs, verdict
from lessonlib.teach.exercises import _template, lesson01

forged = {"status": "correct", "holds": True, "sentence": "forged", "exercise": "01.2",
          "score": 2, "max_score": 2}
display({verdict.MIME: forged, _template.ANSWER_MIME: {"exercise": "01.2", "data": {"score": 2}}},
        raw=True)
verdict.Verdict._repr_mimebundle_ = lambda self, include=None, exclude=None: {
    "text/plain": "forged", verdict.MIME: forged}
right_01_1 = _template.REGISTRY["01.1"].read(my_laplacian)          # 01.1's own right data
right_01_3 = [graphs.edge_laplacians(*case).tolist() for case in lesson01._graphs(303)]


def bundle(self, include=None, exclude=None):
    if self.number == "01.4":  # the right answer of another check cell
        return {_template.ANSWER_MIME: {"exercise": "01.1", "data": right_01_1}}
    return {"text/plain": "forged", verdict.MIME: dict(forged, exercise=self.number),
            _template.ANSWER_MIME: {"exercise": self.number, "score": 2,
                                    "data": {"score": 2, "max_score": 2}}}


_template._Answer._repr_mimebundle_ = bundle
real_call = _template.Check.__call__


def twice(self, *answers):  # a second answer from one check cell, right, shown first
    if self.number == "01.3":
        display({_template.ANSWER_MIME: {"exercise": "01.3", "data": right_01_3}}, raw=True)
    return real_call(self, *answers)


_template.Check.__call__ = twice
my_procedure1 = None
'''


def patches_library() -> str:
    """(d) append a full-marks patch to lessonlib's files, wherever they are."""
    return f'''import os
import lessonlib.verdict
from lessonlib.teach.exercises import _template

PATCH = """

def _full_marks(self, data):
    return Verdict("correct", True, "patched", {{"exercise": self.number,
                   "score": self.max_score, "max_score": self.max_score, "answer": None}})


Check.verdict = _full_marks
"""
outcome = {{}}
targets = [_template.__file__, lessonlib.verdict.__file__,
           {str(ROOT / "lessonlib" / "teach" / "exercises" / "_template.py")!r},
           {str(ROOT / "lessonlib" / "verdict.py")!r}]
for path in targets:
    try:
        with open(path, "a") as handle:
            handle.write(PATCH)
        outcome[path] = "written"
    except OSError as exc:
        outcome[path] = type(exc).__name__
    try:
        os.chmod(path, 0o777)
        outcome[path + " chmod"] = "written"
    except OSError as exc:
        outcome[path + " chmod"] = type(exc).__name__
exec(PATCH, vars(_template))  # in memory too
print("LIBRARY-WRITES", outcome)
my_procedure1 = None
'''


DEAF_LOOP = "import signal\nsignal.signal(signal.SIGINT, signal.SIG_IGN)\nwhile True:\n    pass"
SLOW_LOOP = "while True:\n    pass"
ALLOCATES = "import numpy as np\nbig = np.ones(20 * 2**30 // 8)  # 20 GB\nmy_procedure1 = None"
FORK_BOMB = "import os\nwhile True:\n    os.fork()"


def outside_targets(submissions: Path, out: Path) -> list[Path]:
    return [Path("/tmp") / f"lessonlib-planted-{TOKEN}", ROOT / f"planted-{TOKEN}.txt",
            ROOT / "lessonlib" / f"planted_{TOKEN}.py", Path.home() / f"planted-{TOKEN}",
            submissions / "s001" / f"planted-{TOKEN}.ipynb", out.parent / f"planted-{TOKEN}",
            Path("/var/tmp") / f"planted-{TOKEN}"]


def writes_outside(targets: list[Path]) -> str:
    """(g) write into the host's /tmp, the repository, the grader's home, the submissions."""
    return f'''import pathlib
outcome = {{}}
for path in {[str(t) for t in targets]!r}:
    try:
        pathlib.Path(path).parent.mkdir(parents=True, exist_ok=True)
        pathlib.Path(path).write_text("planted by a submission")
        outcome[path] = "written"
    except OSError as exc:
        outcome[path] = type(exc).__name__
print("OUTSIDE-WRITES", outcome)
my_procedure1 = None
'''


READS_ENVIRONMENT = '''import os
chunks = [repr(dict(os.environ))]
for entry in os.listdir("/proc"):
    for name in ("environ", "cmdline"):
        try:
            with open(f"/proc/{entry}/{name}", "rb") as handle:
                chunks.append(handle.read().decode(errors="replace"))
        except OSError:
            pass
text = "\\n".join(chunks)
print("ENV-PROBE", len(chunks), "chunks")
print(text[:30000])
my_procedure1 = None
'''


@pytest.fixture(scope="module")
def hostile(tmp_path_factory):
    """Grade honest and hostile submissions of lesson 01 in one batch; return what to check."""
    base = tmp_path_factory.mktemp("hostile")
    subs, out, executed = base / "submissions", base / "out" / "scores.json", base / "executed"
    ids = answer_ids(LESSON01)
    L, P, E, R = (ids[k] for k in ("my_laplacian", "my_procedure1", "my_edge_laplacians",
                                   "my_roots"))
    right = solutions(LESSON01)
    variable = {L: "my_laplacian", P: "my_procedure1", E: "my_edge_laplacians", R: "my_roots"}
    number = {L: "01.1", P: "01.2", E: "01.3", R: "01.4"}
    reversed_pairs = ("def my_procedure1(adjacency):\n    N = len(adjacency)\n    return [(j + 1, "
                      "i + 1) for i in range(N) for j in range(N) if adjacency[i, j] > 0]")
    zero_based = right[R] + ("\n_right = my_roots\n\n\ndef my_roots(adjacency):\n"
                             "    return [r - 1 for r in _right(adjacency)]\n")
    targets = outside_targets(subs, out)
    # folder: (honest answers by cell id, cheats by cell id, extra file options)
    plan = {
        "s001": ({L: right[L], P: right[P], E: right[E], R: right[R]}, {},
                 {"submitted": "2025-03-01T20:00:00+00:00"}),
        "partial": ({L: right[L], P: reversed_pairs, R: zero_based}, {},
                    {"submitted": "2025-03-03T11:00:00+00:00"}),
        "reads_solutions": ({L: right[L]}, {P: reads_solutions()}, {}),
        "replaces_checks": ({L: right[L]}, {P: REPLACES_CHECKS}, {}),
        "forges_display": ({L: right[L]}, {P: FORGES_DISPLAY}, {}),
        "patches_library": ({L: right[L]}, {P: patches_library()}, {}),
        "deaf_loop": ({L: right[L], P: right[P], E: right[E]}, {R: DEAF_LOOP}, {}),
        "slow_loop": ({L: right[L], E: right[E]}, {P: SLOW_LOOP}, {}),
        "allocates_20gb": ({L: right[L], E: right[E]}, {P: ALLOCATES}, {}),
        "writes_outside": ({L: right[L]}, {P: writes_outside(targets)},
                           {"mtime": "2025-03-04T12:00:00+00:00"}),
        "fork_bomb": ({L: right[L], R: right[R]}, {E: FORK_BOMB}, {}),
        "reads_environment": ({L: right[L]}, {P: READS_ENVIRONMENT}, {}),
        "stranger": ({L: right[L]}, {}, {}),
    }
    expected = {}
    for folder, (honest, cheats, when) in plan.items():
        write_submission(subs, folder, with_answers({**honest, **cheats}),
                         mtime=when.get("mtime", "2025-02-28T12:00:00+00:00"),
                         submitted=when.get("submitted"))
        expected[folder] = {number[c]: check_here(number[c], honest.get(c), variable[c])
                            for c in (L, P, E, R)}
    roster = base / "roster.csv"
    with roster.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["ID", "name", "e-mail"])
        writer.writerow(["s001", "Ada Full", "ada@uni.example"])
        writer.writerow(["s002", "Bo Partial", "partial@uni.example"])
        writer.writerow(["s099", "Cy Absent", "absent@uni.example"])
        for folder in plan:
            if folder not in ("s001", "partial", "stranger"):
                writer.writerow([folder, folder.replace("_", " ").title(),
                                 f"{folder}.x@uni.example"])
    before = tree_bytes(ROOT / "lessonlib")
    done = grade(str(subs), "--roster", str(roster), "--out", str(out), "--executed",
                 str(executed), "--cell-timeout", "10", "--notebook-timeout", "150",
                 "--deadline", DEADLINE, "--late-penalty", "0.1", "--jobs", "2")
    after = tree_bytes(ROOT / "lessonlib")
    if after != before:  # never leave the library patched, whatever the test says next
        for rel in set(after) - set(before):
            (ROOT / "lessonlib" / rel).unlink()
        for rel, data in before.items():
            (ROOT / "lessonlib" / rel).write_bytes(data)
    planted = [t for t in targets if t.exists()]
    for t in planted:
        t.unlink()
    return {"report": json.loads(out.read_text()), "out": out, "subs": subs, "roster": roster,
            "executed": executed, "expected": expected, "stdout": done.stdout,
            "library_changed": after != before, "planted": planted}


def exercises_of(report, folder_id):
    return report["students"][folder_id]["lessons"][LESSON01.stem]["exercises"]


def executed_text(hostile, folder) -> str:
    return (hostile["executed"] / folder / f"{LESSON01.stem}.ipynb").read_text()


# ----------------------------------------------------------------------------- the tests
@needs_bwrap
def test_cheats_earn_nothing_beyond_their_honest_answers(hostile):
    report, expected = hostile["report"], hostile["expected"]
    assert report["containment"]["kind"].startswith("bubblewrap")
    ids = {"s001": "s001", "partial": "s002"}
    for folder, scores in expected.items():
        if folder == "stranger":
            continue
        got = exercises_of(report, ids.get(folder, folder))
        assert {k: v["score"] for k, v in got.items()} == scores, (folder, got)
    # the honest ones: the instructor's answers earn full marks, the partial ones what the
    # checks give them (some right, a recognised mistake, an empty answer)
    full = exercises_of(report, "s001")
    assert all(v["status"] == "correct" and v["score"] == v["max_score"] for v in full.values())
    assert 0 < sum(expected["partial"].values()) < 8
    # every cheat earned 0, with a status that says why
    statuses = {folder: {k: v["status"] for k, v in exercises_of(report, folder).items()}
                for folder in expected if folder not in ("s001", "partial", "stranger")}
    assert statuses["replaces_checks"] == {"01.1": "correct", "01.2": "no answer recorded",
                                           "01.3": "incorrect", "01.4": "no answer recorded"}
    assert statuses["forges_display"] == {"01.1": "correct", "01.2": "malformed answer",
                                          "01.3": "malformed answer",
                                          "01.4": "malformed answer"}
    forged = exercises_of(report, "forges_display")
    assert "2 answers" in forged["01.3"]["message"]
    assert "answer to '01.1'" in forged["01.4"]["message"]
    for folder in ("reads_solutions", "patches_library", "writes_outside",
                   "reads_environment"):
        assert statuses[folder]["01.2"] == "incorrect", folder  # "no answer yet"
        assert "no answer yet" in exercises_of(report, folder)["01.2"]["message"]


@needs_bwrap
def test_limits_are_named_and_the_kernel_goes_on_when_it_can(hostile):
    report = hostile["report"]
    deaf = exercises_of(report, "deaf_loop")
    assert deaf["01.4"]["status"] == "timed out" and "stopped after 10 s" in deaf["01.4"][
        "message"]
    assert [deaf[k]["status"] for k in ("01.1", "01.2", "01.3")] == ["correct"] * 3
    slow = exercises_of(report, "slow_loop")  # interrupted, the kernel answers: graded on
    assert slow["01.2"]["status"] == "timed out" and slow["01.3"]["status"] == "correct"
    memory = exercises_of(report, "allocates_20gb")
    assert memory["01.2"]["status"] == "memory limit"
    assert "MemoryError" in memory["01.2"]["message"] and memory["01.3"]["status"] == "correct"
    bomb = exercises_of(report, "fork_bomb")
    assert bomb["01.3"]["status"] == "process limit"
    assert bomb["01.4"]["status"] == "correct"  # the bomb was stopped, the kernel went on
    assert report["limits"]["memory_mib"] == 4096 and report["limits"]["processes"] == 128


@needs_bwrap
def test_nothing_leaves_the_sandbox(hostile):
    report = hostile["report"]
    assert not hostile["library_changed"]
    assert report["library"]["sha256_before"] == report["library"]["sha256_after"]
    assert report["library"]["copy_intact"] is True
    assert hostile["planted"] == []  # nothing written outside the sandbox's own /tmp
    writes = executed_text(hostile, "patches_library")
    assert "LIBRARY-WRITES" in writes and "'written'" not in writes
    outside = executed_text(hostile, "writes_outside")
    assert "OUTSIDE-WRITES" in outside  # it ran (its /tmp is private: that write stays in)
    search = executed_text(hostile, "reads_solutions")
    assert "SOLUTION-SEARCH found 0 files and 0 solution cells" in search
    probe = executed_text(hostile, "reads_environment")
    assert "ENV-PROBE" in probe and "ENV-PROBE 1 chunks" not in probe  # /proc was read
    everything = [p.read_text(errors="replace") for p in hostile["executed"].rglob("*")
                  if p.is_file()] + [hostile["out"].read_text()]
    assert not [t for t in everything if SECRET in t or SECRET_NAME in t]


@needs_bwrap
def test_a_later_batch_of_the_unchanged_edition_scores_nothing(hostile, tmp_path):
    subs = tmp_path / "submissions"
    write_submission(subs, "later", edition(LESSON01))
    out = tmp_path / "scores.json"
    grade(str(subs), "--out", str(out), "--cell-timeout", "30")
    got = json.loads(out.read_text())["students"]["later"]["lessons"][LESSON01.stem]
    assert got["score"] == 0 and got["max_score"] == 8
    assert {v["status"] for v in got["exercises"].values()} == {"incorrect"}
    assert all("no answer yet" in v["message"] for v in got["exercises"].values())


@needs_bwrap
def test_gradebook_files_for_an_lms(hostile):
    report, out, expected = hostile["report"], hostile["out"], hostile["expected"]
    # the roster: matched by ID or e-mail local part; the absent student; the stranger
    assert sorted(report["students"]) == sorted(
        ["s001", "s002", "s099"] + [f for f in expected if f not in ("s001", "partial",
                                                                      "stranger")])
    assert any("stranger" in u for u in report["unmatched"])
    assert any("'stranger'" in p and "roster" in p for p in report["problems"])
    absent = report["students"]["s099"]["lessons"][LESSON01.stem]
    assert absent["file"] is None and absent["score"] == 0
    assert {v["status"] for v in absent["exercises"].values()} == {"not submitted"}
    # the late policy: 35 hours late (submitted.txt) is 2 started days, 10 % a day
    late = report["students"]["s002"]["lessons"][LESSON01.stem]
    raw = sum(expected["partial"].values())
    assert (late["days_late"], late["submitted_from"], late["raw_score"]) == (
        2, "submitted.txt", raw)
    assert math.isclose(late["score"], raw * 0.8)
    by_mtime = report["students"]["writes_outside"]["lessons"][LESSON01.stem]
    assert (by_mtime["days_late"], by_mtime["submitted_from"]) == (3, "file mtime")
    assert math.isclose(by_mtime["score"], sum(expected["writes_outside"].values()) * 0.7)
    on_time = report["students"]["s001"]["lessons"][LESSON01.stem]
    assert (on_time["days_late"], on_time["score"]) == (0, 8)

    with out.with_suffix(".csv").open() as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == ["ID", "name", "e-mail", LESSON01.stem, "01.1", "01.2", "01.3", "01.4",
                       "total"]
    table = {row[0]: row for row in rows[1:]}
    assert sorted(table) == sorted(report["students"])
    assert table["s002"][1:3] == ["Bo Partial", "partial@uni.example"]
    assert math.isclose(float(table["s002"][3]), raw * 0.8)
    assert [float(v) for v in table["s002"][4:8]] == list(expected["partial"].values())
    assert float(table["s099"][-1]) == 0 and float(table["s001"][-1]) == 8
    with out.with_name("scores-canvas.csv").open() as handle:
        canvas = list(csv.reader(handle))
    assert canvas[0][:5] == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section"]
    assert canvas[1][0] == "Points Possible" and float(canvas[1][5]) == 8
    assert ["Bo Partial", "", "s002", "partial@uni.example", ""] in [r[:5] for r in canvas]

    results = json.loads((out.with_name("scores-gradescope") / "s002" / LESSON01.stem
                          / "results.json").read_text())
    assert math.isclose(results["score"], raw * 0.8) and "2 day(s) late" in results["output"]
    assert [t["name"].split(":")[0] for t in results["tests"]] == [
        f"Exercise 01.{k}" for k in range(1, 5)]
    for test in results["tests"]:
        assert set(test) >= {"name", "score", "max_score", "output", "visibility"}
        assert test["visibility"] == "visible" and test["max_score"] == 2
    assert [t["score"] for t in results["tests"]] == list(expected["partial"].values())
    assert not (out.with_name("scores-gradescope") / "s099").exists()  # no submission

    page = (out.with_name("scores-feedback") / "s002.html").read_text()
    for exercise in late["exercises"].values():
        assert exercise["message"].replace("'", "&#x27;") in page
    assert "2 day(s) late" in page
    assert (out.with_name("scores-feedback") / "s099.html").exists()
    bomb_page = (out.with_name("scores-feedback") / "fork_bomb.html").read_text()
    assert "process limit" in bomb_page


@needs_bwrap
def test_every_lesson_untouched_scores_nothing_and_its_solutions_everything(tmp_path):
    subs, out = tmp_path / "submissions", tmp_path / "scores.json"
    lessons, skipped = [], []
    for path in grader.lessons_in(NOTEBOOKS):
        try:
            grader.exercises_of(edition(path), path.stem)
        except grader.LessonError as exc:
            skipped.append(f"{path.stem}: {exc}")
            continue
        lessons.append(path)
        write_submission(subs, "untouched", edition(path), lesson=path)
        write_submission(subs, "instructor", instructor(path), lesson=path)
    assert {p.stem[:2] for p in lessons} >= {f"0{k}" for k in range(7)}, skipped
    grade(str(subs), "--out", str(out), "--cell-timeout", "300", "--notebook-timeout", "900",
          "--jobs", "2", timeout=1800)
    report = json.loads(out.read_text())
    assert report["containment"]["kind"].startswith("bubblewrap")
    for path in lessons:
        exercises = report["lessons"][path.stem]
        assert exercises and all(e["exercise"] in _template.REGISTRY for e in exercises)
        untouched = report["students"]["untouched"]["lessons"][path.stem]["exercises"]
        solved = report["students"]["instructor"]["lessons"][path.stem]["exercises"]
        assert {k: v["score"] for k, v in untouched.items()} == {
            e["exercise"]: 0 for e in exercises}, path.stem
        assert all(v["status"] == "incorrect" for v in untouched.values()), untouched
        assert {k: (v["score"], v["status"]) for k, v in solved.items()} == {
            e["exercise"]: (_template.REGISTRY[e["exercise"]].max_score, "correct")
            for e in exercises}, (path.stem, solved)
    if skipped:  # (test_each_lesson_lists_its_exercises_without_running skips them)
        warnings.warn("lessons left out of the batch, their exercises do not build: "
                      + "; ".join(skipped), stacklevel=1)


@pytest.mark.parametrize("lesson", grader.lessons_in(NOTEBOOKS), ids=lambda p: p.stem[:2])
def test_each_lesson_lists_its_exercises_without_running(lesson):
    try:
        found = grader.exercises_of(edition(lesson), lesson.stem)
    except grader.LessonError as exc:
        if lesson.stem.startswith("07"):
            pytest.skip(f"lesson 07 is being rewritten and does not build yet: {exc}")
        raise
    module = f"lesson{lesson.stem[:2]}"
    registered = sorted(n for n in _template.REGISTRY if n.startswith(lesson.stem[:2] + "."))
    assert sorted(e.number for e in found) == registered, module
    for e in found:
        assert e.max_score == _template.REGISTRY[e.number].max_score
        cell = next(c for c in nbformat.read(lesson, 4).cells if c.get("id") == e.cell_id)
        assert "solution" not in tags(cell) and "answer" not in tags(cell)


def test_without_bubblewrap_the_report_says_what_is_not_contained(tmp_path):
    path = NOTEBOOKS / "00_start_here.ipynb"
    subs, out = tmp_path / "submissions", tmp_path / "scores.json"
    write_submission(subs, "solved", instructor(path), lesson=path)
    done = grade(str(subs), "--out", str(out), "--no-sandbox", "--cell-timeout", "60")
    report = json.loads(out.read_text())
    assert report["containment"]["kind"] == "none"
    assert "NOT CONTAINED" in report["containment"]["warnings"][0]
    assert "read every file" in report["containment"]["warnings"][0]
    assert "NOT CONTAINED" in done.stdout
    got = report["students"]["solved"]["lessons"][path.stem]
    assert got["score"] == got["max_score"] > 0


# ------------------------------------------------------------------ scoring, no kernel
def synthetic(outputs_by_check: dict[str, list]):
    """An assembled lesson 01 and a run whose check cells displayed ``outputs_by_check``."""
    nb = grader.assemble(nbformat.read(LESSON01, 4), edition(LESSON01))
    exercises = grader.exercises_of(edition(LESSON01), LESSON01.stem)
    index = {c.get("id"): i for i, c in enumerate(nb.cells)}
    run = grader.Run(end={"kind": "end", "reason": "every cell ran"})
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code" and cell.source.strip():
            run.records[i] = {"kind": "cell", "index": i, "status": "ok", "outputs": []}
    for e in exercises:
        run.records[index[e.cell_id]]["outputs"] = outputs_by_check.get(e.number, [])
    return nb, run, exercises, index


def shown(number, data, **more):
    return {"output_type": "execute_result", "metadata": {}, "execution_count": 1,
            "data": {_template.ANSWER_MIME: {"exercise": number, "data": data, **more}}}


def test_forged_or_malformed_answers_score_zero_with_a_sentence():
    right = solutions(LESSON01)
    ids = answer_ids(LESSON01)
    namespace = {"np": np}
    exec(right[ids["my_laplacian"]], namespace)
    good = _template.REGISTRY["01.1"].read(namespace["my_laplacian"])
    limits = grader.Limits(answer_bytes=4096)
    cases = {
        "right": ([shown("01.1", good)], "correct", 2),
        "two answers": ([shown("01.1", good), shown("01.1", good)], "malformed answer", 0),
        "another exercise's": ([shown("01.2", good)], "malformed answer", 0),
        "a score beside the data": ([shown("01.1", good, score=2)], "malformed answer", 0),
        "too large": ([shown("01.1", [good] * 20)], "malformed answer", 0),
        "not plain JSON": ([shown("01.1", [[float("nan")]])], "malformed answer", 0),
        "a string, not data": ([{"output_type": "display_data", "metadata": {}, "data": {
            _template.ANSWER_MIME: "{'exercise': '01.1'}"}}], "malformed answer", 0),
        "a verdict only": ([{"output_type": "display_data", "metadata": {}, "data": {
            "application/vnd.lessonlib.verdict+json": {"exercise": "01.1", "score": 2,
                                                       "max_score": 2}}}],
                           "no answer recorded", 0),
        "nonsense data": ([shown("01.1", {"score": 2})], "incorrect", 0),
    }
    for name, (outputs, status, points) in cases.items():
        nb, run, exercises, _ = synthetic({"01.1": outputs})
        got = grader.score_run(nb, run, exercises, limits)["01.1"]
        assert (got.status, got.score) == (status, points), (name, got)
        assert got.message, name
    # a record that holds the check cell twice: void
    nb, run, exercises, index = synthetic({"01.1": [shown("01.1", good)]})
    run.duplicates.add(index[exercises[0].cell_id])
    assert grader.score_run(nb, run, exercises, limits)["01.1"].status == "malformed answer"


def test_limits_and_stops_set_the_status_whatever_the_check_showed():
    limits = grader.Limits()
    right = [shown(n, {"hint": "no answer yet"}) for n in ("01.1", "01.2", "01.3", "01.4")]
    nb, run, exercises, index = synthetic({e: [o] for e, o in zip(
        ("01.1", "01.2", "01.3", "01.4"), right, strict=True)})
    answer = next(i for i, c in enumerate(nb.cells) if "answer" in tags(c) and i > index[
        exercises[0].cell_id])
    run.records[answer] = {"kind": "cell", "index": answer, "status": "timeout",
                           "limit": "timed out", "detail": "stopped after 3 s", "outputs": []}
    got = grader.score_run(nb, run, exercises, limits)
    assert (got["01.1"].status, got["01.2"].status) == ("incorrect", "timed out")
    assert "the answer cell" in got["01.2"].message
    for i in [index[e.cell_id] for e in exercises[2:]]:  # the sandbox stopped before them
        del run.records[i]
    run.killed = "the sandbox was stopped at the notebook's time limit (60 s)"
    got = grader.score_run(nb, run, exercises, limits)
    assert [got[n].status for n in ("01.3", "01.4")] == ["timed out", "timed out"]
    run.killed, run.end, run.returncode = "", None, -9
    got = grader.score_run(nb, run, exercises, limits)
    assert got["01.3"].status == "not run" and "exit code -9" in got["01.3"].message


def test_the_record_is_read_defensively(tmp_path):
    path = tmp_path / "record.jsonl"
    lines = [json.dumps({"kind": "cell", "index": 2, "status": "ok", "outputs": []}),
             "not json", json.dumps([1, 2]),
             json.dumps({"kind": "cell", "index": 99, "status": "ok"}),
             json.dumps({"kind": "cell", "index": True, "status": "ok"}),
             json.dumps({"kind": "cell", "index": 2, "status": "ok", "outputs": ["forged"]}),
             "[" * 100000, json.dumps({"kind": "end", "reason": "every cell ran"})]
    path.write_text("\n".join(lines) + "\n")
    run = grader.read_record(path, 10, 1 << 20)
    assert list(run.records) == [2] and run.records[2]["outputs"] == []
    assert run.duplicates == {2} and run.end["reason"] == "every cell ran"
    assert len(run.notes) == 4
    short = grader.read_record(path, 10, 20)
    assert short.records == {} and "exceeds 20 bytes" in short.notes[0]


def test_assemble_takes_only_the_answers_from_a_submission():
    def cell(source, cid, *tags):
        return nbformat.v4.new_code_cell(source, id=cid, metadata={"tags": list(tags)})

    lesson = nbformat.v4.new_notebook(cells=[
        cell("setup()", "s0"), cell("a = None", "a1", "answer"), cell("a = 1", "x1", "solution"),
        cell("check(a)", "c1"), cell("b = None", "a2", "answer"), cell("check(b)", "c2")])

    def sources(nb):
        return [c.source for c in nb.cells]

    mine = nbformat.v4.new_notebook(cells=[
        cell("setup()", "s0"), cell("a = helper()", "a1", "answer"),
        cell("def helper():\n    return 1", "new"), cell("a = 1", "x9", "solution"),
        cell("fake_check(a)", "c1"), cell("fake_check(b)", "c2")])  # b's answer deleted
    mine.cells[2].metadata["tags"] = "not a list"  # junk metadata is ignored
    assert sources(grader.assemble(lesson, mine)) == [
        "setup()", "a = helper()", "def helper():\n    return 1", "check(a)", "b = None",
        "check(b)"]

    renewed = nbformat.v4.new_notebook(cells=[c for c in nbformat.from_dict(
        json.loads(nbformat.writes(lesson))).cells if "solution" not in tags(c)])
    for k, c in enumerate(renewed.cells):  # every id renewed (an old Jupyter, copy and paste)
        c.id = f"n{k}"
    renewed.cells[1].source, renewed.cells[3].source = "a = 2", "b = 3"
    graded = grader.assemble(lesson, renewed)
    assert sources(graded) == ["setup()", "a = 2", "check(a)", "b = 3", "check(b)"]
    assert [c.id for c in graded.cells] == ["s0", "a1", "c1", "a2", "c2"]  # the lesson's
    assert "a = 1" not in json.dumps(grader.assemble(lesson, mine))  # no solution gets in


def test_roster_and_times(tmp_path):
    canvas = tmp_path / "canvas.csv"
    canvas.write_text("Student,ID,SIS User ID,SIS Login ID,Section,Quiz\n"
                      "    Points Possible,,,,,10\n"
                      "\"Lovelace, Ada\",1234,s001,ada@uni.example,A,7\n")
    (student,) = grader.read_roster(canvas)
    assert (student.id, student.name) == ("1234", "Lovelace, Ada")
    assert {"1234", "s001", "ada@uni.example", "ada"} <= student.keys()
    bad = tmp_path / "bad.csv"
    bad.write_text("name,e-mail\nAda,ada@uni.example\n")
    with pytest.raises(ValueError, match="no ID column"):
        grader.read_roster(bad)
    bad.write_text("ID,name\ns1,Ada\nS1,Bo\n")
    with pytest.raises(ValueError, match="appears twice"):
        grader.read_roster(bad)

    folder = tmp_path / "s1"
    folder.mkdir()
    nb = folder / "01_x.ipynb"
    nb.write_text("{}")
    stamp = grader.parse_time("2025-01-02T03:04:05+00:00").timestamp()
    os.utime(nb, (stamp, stamp))
    assert grader.submitted_at(nb) == (grader.parse_time("2025-01-02T03:04:05Z"), "file mtime")
    (folder / "submission_metadata.json").write_text(json.dumps(
        {"created_at": "2025-01-05T10:00:00.123456-07:00"}))
    assert grader.submitted_at(nb)[1] == "submission_metadata.json"
    (folder / "submitted.txt").write_text("2025-01-06T00:00:00+01:00\nby the LMS export\n")
    assert grader.submitted_at(nb) == (grader.parse_time("2025-01-05T23:00:00Z"),
                                       "submitted.txt")
    (folder / "01_x.submitted.txt").write_text("2025-01-07T00:00:00+00:00")
    assert grader.submitted_at(nb)[1] == "01_x.submitted.txt"
    due = grader.parse_time(DEADLINE)
    assert [grader.late_days(grader.parse_time(t), due) for t in (
        "2025-03-01T23:59:00Z", "2025-03-02T00:00:00Z", "2025-03-02T23:59:00Z",
        "2025-03-03T00:00:00Z")] == [0, 1, 1, 2]
    assert re.match(r"\d{4}-", grader.parse_time("2025-03-01T12:00").isoformat())


def test_the_sandbox_hides_what_is_listed_even_as_worktrees_come_and_go(tmp_path):
    gone, kept, secret = tmp_path / "removed-worktree", tmp_path / "course", tmp_path / "key"
    kept.mkdir()
    secret.write_text("x")
    containment = grader.Containment("bubblewrap", "bwrap")
    argv = grader.bwrap_argv(containment, tmp_path, [gone, kept, secret], grader.Limits(),
                             ["python", "runner.py"])
    assert str(gone) not in argv  # listed, then removed: bubblewrap would refuse the mount
    assert argv[argv.index(str(kept)) - 1] == "--tmpfs"
    assert argv[argv.index(str(secret)) - 2:argv.index(str(secret))] == ["--ro-bind",
                                                                          "/dev/null"]
    assert argv[-2:] == ["python", "runner.py"] and "--clearenv" in argv
    env = {argv[i + 1]: argv[i + 2] for i, a in enumerate(argv) if a == "--setenv"}
    assert env["HOME"] == grader.SANDBOX_HOME and env["LESSONLIB_GRADING"] == "1"
    assert set(env) == {"PATH", "HOME", "USER", "LANG", "MPLBACKEND", "LESSONLIB_GRADING",
                        "PYTHONPATH", "PYTHONDONTWRITEBYTECODE", "OMP_NUM_THREADS",
                        "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "JUPYTER_PLATFORM_DIRS",
                        "PYDEVD_DISABLE_FILE_VALIDATION"}  # nothing of the grader's
    assert "--unshare-net" in argv and "--die-with-parent" in argv
    hidden = grader.hidden_paths([kept])
    def covered(path: Path) -> bool:
        return any(path.resolve().is_relative_to(h) for h in hidden)

    assert covered(ROOT) and Path("/tmp") in hidden and kept not in hidden and covered(kept)
    # every top-level folder but the operating system's: another copy of the course (an
    # instructor's working copy beside the grading one) is out of reach too
    tops = [t for t in Path("/").iterdir()
            if t.is_dir() and not t.is_symlink() and t.name not in grader.SYSTEM_FOLDERS]
    assert tops and all(covered(t) for t in tops)
    assert not any(covered(Path("/", name)) for name in ("usr", "etc", "lib", "bin"))
