"""tools/classroom.py: the student edition, the slides and the handouts.

The lesson is tests/fixtures/classroom/01_fixture.ipynb, written in the convention of one
source per lesson (cells tagged ``solution`` and ``answer``, check cells after them): a
figure, the graph demo (a widget) and three exercises. The commands run as a user runs them
(``tools/classroom.py`` in a subprocess, which ``python3 tasks.py`` calls). The slides and
handouts need npm (reveal.js and MathJax are copied from the npm registry once, into build/)
and the browser checks Debian's chromium. The grader (``classroom.py grade``, which is
``tools/grader.py``) is tested in tests/test_grader.py, on the course's own lessons.
"""

from __future__ import annotations

import base64
import html
import importlib.util
import math
import re
import shutil
import subprocess
import sys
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
    done = tool("student", "--out", str(out))
    placeholder = "github.com/OWNER/" in (ROOT / "pyproject.toml").read_text()
    assert ("WARNING" in done.stdout and "tasks.py repository" in done.stdout) == placeholder
    lessons = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    assert sorted(p.name for p in (out / "notebooks").glob("*.ipynb")) == [
        p.name for p in lessons]
    assert (out / "lessonlib" / "teach").is_dir()
    assert (out / "notebooks" / "dashboards").is_dir()
    assert not [p for p in out.rglob("*") if "solution" in p.name.lower()]
    assert not (out / "tools").exists() and not (out / "lessons").exists()
    # the documents the lessons link to, without the instructor's guide, and a student README
    for lesson in lessons:
        source = "\n".join(c.source for c in nbformat.read(out / "notebooks" / lesson.name,
                                                             4).cells)
        for target in re.findall(r"\]\(\.\./(docs/[^)#]+)", source):
            assert (out / target).is_file(), (lesson.name, target)
    assert not (out / "docs" / "instructor-guide.md").exists()
    assert "](instructor-guide.md" not in all_text(out / "docs")  # no dead link to it
    readme = (out / "README.md").read_text()
    assert "student edition" in readme and "solution" not in readme.lower()
    for target in re.findall(r"\]\((docs/[^)#]+)\)", readme):
        assert (out / target).is_file(), target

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


# ------------------------------------------------------------- tasks.py forwards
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
    # a lecture shows neither the setup cell nor the lesson's own asserts; lines wrap
    shown = _text(page)
    assert "SETUP_RAN" not in shown and "assert len(eig)" not in shown
    assert "ax.legend()" in shown and "white-space: pre-wrap" in page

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


def _text(page: str) -> str:
    """The text a page shows (code is highlighted token by token in spans)."""
    return html.unescape(re.sub(r"<[^>]+>", "", page))


@needs_npm
def test_instructor_slides_carry_the_worked_solutions(tmp_path):
    out = tmp_path / "slides"
    tool("slides", "--out", str(out), "--lessons", str(FIXTURES), "--instructor")
    shown = _text((out / "01_fixture.instructor.slides.html").read_text())
    solutions = tagged(nbformat.read(LESSON, 4), "solution")
    assert solutions
    for cell in solutions:
        if cell.cell_type == "code":
            assert cell.source.splitlines()[0] in shown, cell.source
        else:  # rendered Markdown: the words without their emphasis
            assert re.sub(r"[*_`]", "", cell.source.splitlines()[0])[:40] in shown
    assert "SETUP_RAN" not in shown
    assert "01_fixture.instructor.slides.html" in (out / "index.html").read_text()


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
    assert "SETUP_RAN" not in text and "assert len(eig)" not in text
    for cell in tagged(nbformat.read(LESSON, 4), "solution"):
        for line in cell.source.splitlines():
            assert line.strip() not in text


# ------------------------------------------------------- handouts: nothing cut at the margin
needs_pdftoppm = pytest.mark.skipif(shutil.which("pdftoppm") is None,
                                    reason="pdftoppm (poppler-utils) is missing")
DPI = 50  # 0.5 mm a pixel: a display cut by a character's width shows


def ink_outside_printable_area(image, dpi=DPI, margins_mm=classroom.MARGIN_MM):
    """Pixels with ink (darker than near-white) lying wholly in the page's margins.

    A pixel that straddles the printable area's edge may hold ink from inside it, so only
    the rows and columns wholly outside count; returns ``(count, rows, columns)``.
    """
    import numpy as np

    ink = np.asarray(image.convert("L")) < 250
    (width, height), px = classroom.PAGE_MM, dpi / 25.4  # pixel k covers [k, k + 1)
    top, right, bottom, left = margins_mm
    inside = np.zeros_like(ink)
    inside[math.floor(top * px):math.ceil((height - bottom) * px),
           math.floor(left * px):math.ceil((width - right) * px)] = True
    outside = ink & ~inside
    rows, cols = outside.nonzero()
    return int(outside.sum()), sorted(set(rows.tolist()))[:5], sorted(set(cols.tolist()))[:5]


def test_the_ink_check_sees_a_mark_in_the_margin():
    from PIL import Image, ImageDraw

    w, h = math.ceil(210 / 25.4 * DPI), math.ceil(297 / 25.4 * DPI)
    page = Image.new("L", (w, h), 255)
    draw = ImageDraw.Draw(page)
    left = int(classroom.MARGIN_MM[3] * DPI / 25.4)
    draw.rectangle([left, 40, left + 50, 60], fill=0)  # inside: its left column straddles
    assert ink_outside_printable_area(page)[0] == 0
    draw.point((w - 3, 300), fill=0)  # in the right margin
    draw.point((100, 2), fill=120)  # in the top margin
    assert ink_outside_printable_area(page)[0] == 2


def _pages(pdf: Path, tmp: Path):
    from PIL import Image

    prefix = tmp / pdf.stem
    subprocess.run(["pdftoppm", "-r", str(DPI), "-gray", "-png", str(pdf), str(prefix)],
                   check=True, timeout=300)
    for png in sorted(tmp.glob(f"{pdf.stem}-*.png")):
        with Image.open(png) as image:
            yield png.name, image.copy()


@needs_npm
@needs_chromium
@needs_pdftoppm
def test_handouts_of_every_lesson_keep_their_ink_inside_the_margins(tmp_path):
    """Every lesson's handout: no display equation or code line cut at the page's edge.

    The print CSS sets the margins (classroom.MARGIN_MM); a display wider than its line is
    scaled to it, and the build warns about anything still wider than its box (it would be
    cut); every page is then rendered and no ink may lie in the margins. The build's own
    stderr stays empty (no kernel or progress lines).
    """
    out = tmp_path / "handouts"
    done = tool("handouts", "--out", str(out), timeout=1800)
    assert "WARNING" not in done.stdout, done.stdout
    assert done.stderr.strip() == "", done.stderr[-2000:]
    lessons = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    pdfs = sorted(out.glob("*.pdf"))
    assert [p.stem for p in pdfs] == [p.stem for p in lessons]
    found, pages = {}, 0
    for pdf in pdfs:
        for name, image in _pages(pdf, tmp_path):
            pages += 1
            assert abs(image.size[1] - 297 / 25.4 * DPI) < 2, (name, image.size)  # A4
            count, rows, cols = ink_outside_printable_area(image)
            if count:
                found[name] = (count, rows, cols)
    print(f"{len(pdfs)} handouts, {pages} pages: ink outside the printable area on {found}")
    assert found == {}


@needs_npm
@needs_chromium
def test_a_handout_shows_no_stderr_line(tmp_path):
    """A cell's stderr (progress bars, warnings) stays off the paper; its stdout is printed."""
    pypdf = pytest.importorskip("pypdf")
    lessons = tmp_path / "lessons"
    lessons.mkdir()
    nb = nbformat.read(LESSON, 4)
    nb.cells.append(nbformat.v4.new_code_cell(
        "import sys\nprint('PROG' + 'RESS 50% 1/2 it/s', file=sys.stderr)\n"
        "print('STD' + 'OUT-SHOWN')"))  # the markers are made when the cell runs
    nbformat.write(nb, lessons / LESSON.name)
    out = tmp_path / "handouts"
    done = tool("handouts", "--out", str(out), "--lessons", str(lessons))
    assert done.stderr.strip() == "", done.stderr[-2000:]
    text = " ".join(p.extract_text() for p in pypdf.PdfReader(out / LESSON.name.replace(
        ".ipynb", ".pdf")).pages)
    assert "STDOUT-SHOWN" in text and "PROGRESS" not in text


# ------------------------------------------------------ the student edition on a branch
def test_the_student_edition_is_committed_to_a_branch_for_binder_and_colab(tmp_path,
                                                                           copy_repository):
    """``student --branch``: the edition becomes a branch's tree; the checkout is untouched."""
    repo = tmp_path / "repo"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(repo)], check=True, timeout=120)
    copy_repository(repo)  # this checkout's files, committed or not

    def git(*args):
        return subprocess.run(["git", "-C", str(repo), *args], check=True, capture_output=True,
                              text=True).stdout.strip()

    head, status = git("rev-parse", "HEAD"), git("status", "--porcelain")
    out = tmp_path / "edition"
    cmd = [sys.executable, str(repo / "tools" / "classroom.py"), "student", "--out", str(out),
           "--branch", "student"]
    done = subprocess.run(cmd, cwd=repo, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "committed to branch student" in done.stdout
    assert (git("rev-parse", "HEAD"), git("status", "--porcelain")) == (head, status)
    files = set(git("ls-tree", "-r", "--name-only", "student").splitlines())
    on_disk = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert files == on_disk
    lessons = sorted(p.name for p in (ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    assert {f"notebooks/{name}" for name in lessons} <= files
    assert "binder/postBuild" in files and "pyproject.toml" in files  # Binder builds it
    assert not any(f.startswith(("lessons/", "tools/")) for f in files)
    for name in lessons:  # exactly the edition's notebooks: no solution cell
        nb = nbformat.reads(git("show", f"student:notebooks/{name}"), 4)
        assert not tagged(nb, "solution")
    first = git("rev-parse", "student")
    again = subprocess.run(cmd, cwd=repo, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0 and git("rev-parse", "student") == first  # nothing changed
    git("worktree", "add", "-q", str(tmp_path / "wt"), "student")  # checked out: refused
    refused = subprocess.run(cmd, cwd=repo, capture_output=True, text=True, timeout=300)
    assert refused.returncode != 0 and "checked out" in refused.stderr


def test_the_launch_links_name_the_branch_they_open():
    site_spec = importlib.util.spec_from_file_location(
        "lessonlib_site_links", ROOT / "docs" / "_ext" / "lessonlib_site.py")
    site = importlib.util.module_from_spec(site_spec)
    site_spec.loader.exec_module(site)
    url, lesson = "https://github.com/someone/lessonlib", "notebooks/01_graphs"
    default = site.launch_links_html(url, lesson)
    assert "/v2/gh/someone/lessonlib/HEAD?" in default and "/blob/main/notebooks/" in default
    student = site.launch_links_html(url, lesson, "student")
    assert "/v2/gh/someone/lessonlib/student?urlpath=lab/tree/notebooks/01_graphs.ipynb" \
        in student
    assert "colab.research.google.com/github/someone/lessonlib/blob/student/notebooks/" \
        "01_graphs.ipynb" in student
