"""tools/classroom.py: the student edition, the grader, the slides and the handouts.

The lesson is tests/fixtures/classroom/01_fixture.ipynb, written in the convention of one
source per lesson (cells tagged ``solution`` and ``answer``, check cells that display a
Verdict): a figure, the graph demo (a widget) and three exercises, the third worth 3
points with partial credit. The submissions are made here from the student edition that
the tool writes, so they are what a student would hand in. The commands run as a user
runs them (``tools/classroom.py`` in a subprocess, which ``python3 tasks.py`` calls).
About a minute and a half in all on two busy cores; the slides and handouts need npm
(reveal.js and MathJax are copied from the npm registry once, into build/) and the
browser checks Debian's chromium.
"""

from __future__ import annotations

import base64
import copy
import csv
import importlib.util
import json
import re
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from html.parser import HTMLParser
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ROOT / "tests" / "fixtures" / "classroom"
LESSON = FIXTURES / "01_fixture.ipynb"
TOOL = ROOT / "tools" / "classroom.py"
CHROMIUM = Path("/usr/bin/chromium")

pytestmark = pytest.mark.classroom

_spec = importlib.util.spec_from_file_location("classroom", TOOL)
classroom = importlib.util.module_from_spec(_spec)
sys.modules["classroom"] = classroom  # its dataclasses look their module up there
_spec.loader.exec_module(classroom)


def tool(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    done = subprocess.run([sys.executable, str(TOOL), *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=timeout)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
    return done


def tagged(nb, tag):
    return [c for c in nb.cells if tag in c.get("metadata", {}).get("tags", [])]


def solution_lines(notebooks, public_text, min_length=12):
    """Lines of solution cells that the lessons' other cells do not contain."""
    lines = set()
    for nb in notebooks:
        for cell in tagged(nb, "solution"):
            lines |= {ln.strip() for ln in cell.source.splitlines()}
    return {ln for ln in lines if len(ln) >= min_length and ln not in public_text}


def all_text(folder: Path) -> str:
    """Every text file under ``folder``, notebooks as their raw JSON and their cell sources."""
    parts = []
    for path in folder.rglob("*"):
        if path.is_file():
            try:
                text = path.read_text(encoding="utf-8")
            except UnicodeDecodeError:
                continue
            parts.append(text)
            if path.suffix == ".ipynb":
                parts += [c.source for c in nbformat.reads(text, 4).cells]
    return "\n".join(parts)


# ------------------------------------------------------------------- student edition
def test_student_edition_has_no_solution(tmp_path):
    out = tmp_path / "edition"
    tool("student", "--out", str(out), "--lessons", str(FIXTURES))
    lesson = nbformat.read(LESSON, 4)
    solutions = tagged(lesson, "solution")
    assert len(solutions) == 4  # the fixture has solution cells to leave out

    student = nbformat.read(out / "notebooks" / LESSON.name, 4)
    assert not tagged(student, "solution")
    kept = [c for c in lesson.cells if "solution" not in c.metadata.get("tags", [])]
    assert [c.id for c in student.cells] == [c.id for c in kept]  # the grader matches ids
    assert [c.source for c in student.cells] == [c.source for c in kept]
    assert [c.source for c in tagged(student, "answer")] == [
        "my_L = None", "my_roots = None", "my_degrees = None"]
    assert all(not c.get("outputs") for c in student.cells)
    assert student.metadata["lessonlib"] == {"lesson": "01_fixture"}

    text = all_text(out)
    for cell in solutions:
        assert cell.source not in text
    public = "\n".join(c.source for c in kept)
    lines = solution_lines([lesson], public)
    assert len(lines) == 4  # one distinctive line per solution cell
    for line in lines:
        assert line not in text
    assert not [p for p in out.rglob("*") if "solution" in p.name.lower()]


def test_student_edition_of_the_repository_lessons(tmp_path):
    """Today's lessons: the solutions live in notebooks/solutions/, which must stay out."""
    out = tmp_path / "edition"
    tool("student", "--out", str(out))
    lessons = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    assert sorted(p.name for p in (out / "notebooks").glob("*.ipynb")) == [
        p.name for p in lessons]
    assert (out / "lessonlib" / "teach").is_dir()
    assert (out / "notebooks" / "dashboards").is_dir()
    assert not [p for p in out.rglob("*") if "solution" in p.name.lower()]
    assert not (out / "tools").exists() and not (out / "lessons").exists()

    originals = [nbformat.read(p, 4) for p in lessons]
    public = "\n".join(c.source for nb in originals for c in nb.cells
                       if "solution" not in c.metadata.get("tags", []))
    public += "\n".join(p.read_text() for p in (ROOT / "lessonlib").rglob("*.py"))
    old = [nbformat.read(p, 4) for p in sorted((ROOT / "notebooks" / "solutions").glob("*.ipynb"))]
    for nb in old:  # the solution notebooks of the old layout: every cell is solution text
        for cell in nb.cells:
            cell.metadata["tags"] = ["solution"]
    lines = solution_lines(originals + old, public, min_length=20)
    assert len(lines) > 50 or not old
    text = all_text(out)
    leaked = sorted(line for line in lines if line in text)
    assert not leaked, leaked[:5]


def test_leak_check_names_the_file(tmp_path):
    (tmp_path / "notes.md").write_text("the answer is my_L = [[0, 0, 0], [-1, 1, 0]]\n")
    found = classroom.find_leaks(tmp_path, ["my_L = [[0, 0, 0], [-1, 1, 0]]"], "my_L = None")
    assert found == ["notes.md: 'my_L = [[0, 0, 0], [-1, 1, 0]]'"]
    assert classroom.find_leaks(tmp_path, ["my_L = None"], "my_L = None") == []


# ----------------------------------------------------------------------------- grader
def _submit(edition: Path, folder: Path, student: str, answers: dict[str, str],
            drop: tuple[str, ...] = (), add_after: dict[str, str] | None = None,
            checks: str | None = None) -> None:
    """Hand in the student edition with ``answers`` (by cell id) typed in.

    ``drop`` deletes cells, ``add_after`` inserts a cell of the student's after a cell,
    ``checks`` rewrites every check cell.
    """
    nb = nbformat.read(edition / "notebooks" / LESSON.name, 4)
    cells = []
    for cell in nb.cells:
        if cell.id in drop:
            continue
        if cell.id in answers:
            cell.source = answers[cell.id]
        if checks is not None and re.match(r"(ll\.exercises\.)?check_", cell.source):
            cell.source = checks
        cells.append(cell)
        if add_after and cell.id in add_after:
            cells.append(nbformat.v4.new_code_cell(add_after[cell.id]))
    nb.cells = cells
    (folder / student).mkdir(parents=True)
    nbformat.write(nb, folder / student / LESSON.name)


def test_grader_scores_each_exercise_and_never_aborts(tmp_path):
    edition, subs = tmp_path / "edition", tmp_path / "submissions"
    tool("student", "--out", str(edition), "--lessons", str(FIXTURES))
    lesson = nbformat.read(LESSON, 4)
    answer = {c.source.split(" = ")[0]: c.id for c in tagged(lesson, "answer")}
    # the correct answers are the lesson's own solution cells
    right = {answer[c.source.split(" = ")[0]]: c.source for c in tagged(lesson, "solution")
             if c.cell_type == "code"}
    L, roots, degrees = answer["my_L"], answer["my_roots"], answer["my_degrees"]

    _submit(edition, subs, "correct", right)
    _submit(edition, subs, "partly_wrong", {
        L: "my_L = [[0, -1, 0], [0, 1, -1], [0, 0, 1]]",  # the transpose
        degrees: "my_degrees = [0, 1, 2]"},  # two of three right: 2 points of 3
        drop=(roots,))  # a deleted answer cell: the lesson's placeholder None is checked
    _submit(edition, subs, "empty", {})
    # broken: a crashing answer, an endless loop, an answer that uses a cell the student
    # added, and check cells rewritten to claim full marks (the grader runs the lesson's)
    _submit(edition, subs, "broken", {L: "my_L = undefined_name + 1",
                                      roots: "while True:\n    pass",
                                      degrees: "my_degrees = helper()"},
            add_after={L: "def helper():\n    return [0, 1, 1]"},
            checks=("ll.verdict.Verdict('correct', True, 'trust me', "
                    "{'exercise': 'Laplacian', 'score': 9, 'max_score': 9})"))
    (subs / "garbled").mkdir()
    (subs / "garbled" / LESSON.name).write_text("{ this is not a notebook")

    report_path = tmp_path / "scores.json"
    tool("grade", str(subs), "--out", str(report_path), "--lessons", str(FIXTURES),
                "--cell-timeout", "8", "--notebook-timeout", "120", "--jobs", "2",
                "--executed", str(tmp_path / "executed"))
    report = json.loads(report_path.read_text())

    assert report["lessons"]["01_fixture"] == [
        {"exercise": "Laplacian", "max_score": 1.0}, {"exercise": "roots", "max_score": 1.0},
        {"exercise": "in-degrees", "max_score": 3.0}]
    expected = {  # student: {exercise: (score, status)}
        "correct": {"Laplacian": (1, "correct"), "roots": (1, "correct"),
                    "in-degrees": (3, "correct")},
        "partly_wrong": {"Laplacian": (0, "incorrect"), "roots": (0, "incorrect"),
                         "in-degrees": (2, "partial")},
        "empty": {"Laplacian": (0, "incorrect"), "roots": (0, "incorrect"),
                  "in-degrees": (0, "incorrect")},
        "broken": {"Laplacian": (0, "error"), "roots": (0, "timeout"),
                   "in-degrees": (3, "correct")},
        "garbled": {"Laplacian": (0, "not run"), "roots": (0, "not run"),
                    "in-degrees": (0, "not run")},
    }
    assert sorted(report["students"]) == sorted(expected)
    for student, exercises in expected.items():
        got = report["students"][student]["01_fixture"]["exercises"]
        assert {k: (v["score"], v["status"]) for k, v in got.items()} == exercises, student
    broken = report["students"]["broken"]["01_fixture"]["exercises"]
    assert "undefined_name" in broken["Laplacian"]["message"]  # the answer cell's error
    assert "stopped after 8 s" in broken["roots"]["message"]
    partly = report["students"]["partly_wrong"]["01_fixture"]["exercises"]
    assert "no answer yet" in partly["roots"]["message"]
    assert any("garbled" in p and "not a readable notebook" in p for p in report["problems"])
    assert report["limits"] == {"cell_timeout": 8.0, "notebook_timeout": 120.0}
    executed = nbformat.read(tmp_path / "executed" / "broken" / "01_fixture.ipynb", 4)
    assert "trust me" not in json.dumps(executed)  # the lesson's checks ran, not the student's

    with report_path.with_suffix(".csv").open() as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == ["student", "01_fixture: Laplacian", "01_fixture: roots",
                       "01_fixture: in-degrees", "total", "max_total"]
    table = {row[0]: [float(v) for v in row[1:]] for row in rows[1:]}
    for student, exercises in expected.items():
        scores = [exercises[e][0] for e in ("Laplacian", "roots", "in-degrees")]
        assert table[student] == [*scores, sum(scores), 5.0], student
    # the widget demo ran headless in every graded notebook and left its static snapshot
    graded = nbformat.read(tmp_path / "executed" / "correct" / "01_fixture.ipynb", 4)
    demo = next(c for c in graded.cells if "graph_demo()" in c.source)
    assert any("lessonlib-demo" in o.get("data", {}).get("text/html", "") for o in demo.outputs)


def test_time_limits_stop_a_cell_and_the_notebook(tmp_path):
    psutil = pytest.importorskip("psutil")
    # a notebook that runs out of time, and an answer that ignores the interrupt (both at
    # once, in two threads, as the grader runs its jobs)
    slow = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in
                                           ["import time\nx = 1", "time.sleep(60)", "y = x + 1"]])
    stubborn = ("import signal\nsignal.signal(signal.SIGINT, signal.SIG_IGN)\n"
                "while True:\n    pass")
    deaf = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in
                                           ["x = 1", stubborn, "y = 2"]])
    with ThreadPoolExecutor(max_workers=2) as pool:
        slow_runs = pool.submit(classroom.run_cells, slow, cell_timeout=60, notebook_timeout=3,
                                cwd=tmp_path)
        deaf_runs = pool.submit(classroom.run_cells, deaf, cell_timeout=3, notebook_timeout=120,
                                cwd=tmp_path)
        slow_runs, deaf_runs = slow_runs.result(), deaf_runs.result()
    assert [slow_runs[i].status for i in range(3)] == ["ok", "timeout", "not run"]
    assert "time limit" in slow_runs[2].detail
    assert [deaf_runs[i].status for i in range(3)] == ["ok", "timeout", "not run"]
    assert "did not recover" in deaf_runs[2].detail
    left = [p for p in psutil.Process().children(recursive=True)
            if "ipykernel" in " ".join(p.cmdline())]
    assert not left  # the kernel that ignored the interrupt was killed too


def test_assemble_takes_only_the_answers_from_a_submission():
    def cell(source, cid, *tags):
        return nbformat.v4.new_code_cell(source, id=cid, metadata={"tags": list(tags)})

    lesson = nbformat.v4.new_notebook(cells=[
        cell("setup()", "s0"), cell("a = None", "a1", "answer"), cell("a = 1", "x1", "solution"),
        cell("check(a)", "c1"), cell("b = None", "a2", "answer"), cell("check(b)", "c2")])
    sources = lambda nb: [c.source for c in nb.cells]  # noqa: E731

    mine = nbformat.v4.new_notebook(cells=[
        cell("setup()", "s0"), cell("a = helper()", "a1", "answer"),
        cell("def helper():\n    return 1", "new"), cell("fake_check(a)", "c1"),
        cell("fake_check(b)", "c2")])  # the answer cell of b deleted, the checks rewritten
    assert sources(classroom.assemble(lesson, mine)) == [
        "setup()", "a = helper()", "def helper():\n    return 1", "check(a)", "b = None",
        "check(b)"]

    renewed = copy.deepcopy(lesson)  # every id renewed (an old Jupyter, a copy and paste)
    renewed.cells = [c for c in renewed.cells if "solution" not in c.metadata["tags"]]
    for k, c in enumerate(renewed.cells):
        c.id = f"n{k}"
    renewed.cells[1].source, renewed.cells[3].source = "a = 2", "b = 3"
    assert sources(classroom.assemble(lesson, renewed)) == [
        "setup()", "a = 2", "check(a)", "b = 3", "check(b)"]
    graded = classroom.assemble(lesson, renewed)
    assert [c.id for c in graded.cells] == ["s0", "a1", "c1", "a2", "c2"]  # the lesson's


def test_feedback_cells_are_read_from_their_outputs():
    record = {"status": "not yet", "holds": False, "sentence": "half of it", "exercise": "roots",
              "score": 0.5, "max_score": 1.0}
    other = {"status": "converging", "holds": True, "sentence": "not an exercise"}
    cell = nbformat.v4.new_code_cell("check()", outputs=[
        nbformat.v4.new_output("stream", name="stdout", text="x"),
        nbformat.v4.new_output("display_data", data={classroom.FEEDBACK_MIME: other}),
        nbformat.v4.new_output("execute_result", data={classroom.FEEDBACK_MIME: record,
                                                       "text/plain": "roots"})])
    assert classroom.feedback_records(cell) == [{**record, "correct": False,
                                                  "message": "half of it"}]


def test_tasks_forwards_the_classroom_commands(monkeypatch):
    spec = importlib.util.spec_from_file_location("tasks_under_test", ROOT / "tasks.py")
    tasks = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tasks)
    calls = []
    monkeypatch.setattr(tasks, "ensure_env", lambda extras: "PY")
    monkeypatch.setattr(tasks, "ensure_chromium", lambda: calls.append("chromium"))
    monkeypatch.setattr(tasks, "run", lambda *cmd, check=True: calls.append(cmd) or 0)
    for argv in (["grade", "SUBS", "--out", "x.json", "--cell-timeout", "3"],
                 ["student", "--out", "DIR"], ["handouts", "--out", "PDFS"]):
        monkeypatch.setattr(sys, "argv", ["tasks.py", *argv])
        with pytest.raises(SystemExit) as stop:
            tasks.main()
        assert stop.value.code == 0
        assert calls[-1] == ("PY", ROOT / "tools" / "classroom.py", *argv)
    assert calls.count("chromium") == 1  # the handouts print with chromium


# ------------------------------------------------------------------ slides and handouts
needs_npm = pytest.mark.skipif(
    shutil.which("npm") is None and not (classroom.NPM_CACHE / "node_modules").exists(),
    reason="the slides and handouts copy reveal.js and MathJax from the npm registry: no npm")
needs_chromium = pytest.mark.skipif(not CHROMIUM.exists(), reason=f"{CHROMIUM} is missing")


class _Tags(HTMLParser):
    def __init__(self):
        super().__init__()
        self.found = []

    def handle_starttag(self, tag, attrs):
        self.found.append((tag, dict(attrs)))


def _png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def _headings(nb) -> int:
    return sum(1 for i, c in enumerate(nb.cells)
               if i == 0 or (c.cell_type == "markdown" and re.match(r"#{1,2}\s", c.source)))


@needs_npm
def test_slides_work_offline_with_their_figures(tmp_path):
    out = tmp_path / "slides"
    tool("slides", "--out", str(out), "--lessons", str(FIXTURES))
    page = (out / "01_fixture.slides.html").read_text()
    parser = _Tags()
    parser.feed(page)
    scripts = [a["src"] for t, a in parser.found if t == "script" and "src" in a]
    styles = [a["href"] for t, a in parser.found if t == "link" and "href" in a]
    assert scripts and styles
    for url in scripts + styles:
        assert not re.match(r"(https?:)?//", url), url
        assert (out / url.split("?")[0]).is_file(), url  # the local copy is there
    assert any(url.endswith("reveal.css") for url in styles)
    assert (out / "_vendor" / "reveal.js" / "dist" / "reveal.js").is_file()
    assert "reveal.js/dist/reveal.js" in page  # loaded by require.js from the local copy
    assert "import mermaid" not in page and "cdnjs" not in page and "unpkg" not in page

    images = [a["src"] for t, a in parser.found if t == "img"
              and a.get("src", "").startswith("data:image/png;base64,")]
    assert len(images) == 2  # the figure and the demo's picture
    for src in images:
        width, height = _png_size(base64.b64decode(src.split(",", 1)[1]))
        assert width > 100 and height > 100
    for cell in tagged(nbformat.read(LESSON, 4), "solution"):
        assert cell.source not in page

    if not CHROMIUM.exists():
        pytest.skip(f"{CHROMIUM} is missing: the slides were not opened in a browser")
    playwright = pytest.importorskip("playwright.sync_api")
    expected = _headings(nbformat.read(LESSON, 4))
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM),
                                    args=["--no-sandbox", "--disable-gpu"])
        try:
            tab = browser.new_page()
            network, failed, errors = [], [], []
            tab.route(re.compile(r"^(https?|wss?)://"),
                      lambda route: (network.append(route.request.url), route.abort()))
            tab.on("requestfailed", lambda request: failed.append(request.url))
            tab.on("pageerror", lambda error: errors.append(str(error)))
            tab.goto((out / "01_fixture.slides.html").as_uri(), wait_until="load")
            tab.wait_for_selector(".reveal.ready", state="attached", timeout=30000)
            tab.evaluate("() => new Promise(done => MathJax.Hub.Queue(done))")
            slides = tab.evaluate("document.querySelectorAll('.reveal .slides > section')"
                                  ".length")
            typeset = tab.evaluate("document.querySelectorAll('.MathJax_CHTML').length")
            shown = tab.evaluate("[...document.images].filter(i => i.naturalWidth > 0).length")
        finally:
            browser.close()
    assert (network, failed, errors) == ([], [], [])
    assert slides == expected
    assert typeset >= 3  # the lesson's formulas, typeset by the local MathJax
    assert shown == 2


@needs_npm
@needs_chromium
def test_handouts_are_pdfs_with_figures(tmp_path):
    pypdf = pytest.importorskip("pypdf")
    out = tmp_path / "handouts"
    done = tool("handouts", "--out", str(out), "--lessons", str(FIXTURES))
    assert "did not load" not in done.stdout
    reader = pypdf.PdfReader(out / "01_fixture.pdf")
    assert 2 <= len(reader.pages) <= 4  # about two and a half A4 pages of content
    images = [image for page in reader.pages for image in page.images]
    assert len(images) >= 2  # the figure and the demo's picture
    text = " ".join(page.extract_text() for page in reader.pages)
    assert "Fixture lesson" in text and "Exercise 3" in text
    assert "not yet: no answer yet" in text  # the executed check cells, unanswered
    for cell in tagged(nbformat.read(LESSON, 4), "solution"):
        for line in cell.source.splitlines():
            assert line.strip() not in text
