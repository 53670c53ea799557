#!/usr/bin/env python3
"""Classroom tooling from one source per lesson: student edition, grading, slides, handouts.

    python tools/classroom.py student  [--out DIR] [--lessons DIR] [--branch NAME]
    python tools/classroom.py grade SUBMISSIONS [--roster CSV] [--out scores.json] ...
    python tools/classroom.py slides   [--out DIR] [--lessons DIR]
    python tools/classroom.py handouts [--out DIR] [--lessons DIR]

``python3 tasks.py student|grade|slides|handouts ...`` runs these with the project's
environment. The lessons are the notebooks ``NN_name.ipynb`` of ``notebooks/`` (or of
``--lessons``), written in one convention (docs/grading.md):

- a cell tagged ``solution`` (code or text) belongs to the worked solution: the student
  edition, the slides and the handouts leave it out;
- a cell tagged ``answer`` is the one the student edits (``None`` placeholders);
- a check cell after it calls a check of :mod:`lessonlib.teach.exercises`.

``grade`` is ``tools/grader.py`` (``grade --help`` lists its options): each submission runs
in its own sandbox (bubblewrap), assembled from the lesson's student edition and the
student's ``answer`` cells; the check cells only display the answers' data, which the grader
scores in its own process. Slides and handouts are rendered from the executed student
edition with reveal.js, MathJax, require.js and jQuery copied from the npm registry at build
time into the output (``_vendor/``), so they work offline.
"""

from __future__ import annotations

import argparse
import copy
import html
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import nbformat
from nbformat import NotebookNode

ROOT = Path(__file__).resolve().parents[1]
LESSONS = ROOT / "notebooks"
LESSON_GLOB = "[0-9][0-9]_*.ipynb"
SOLUTION_TAG = "solution"
ANSWER_TAG = "answer"
#: What the student edition copies from the repository besides the lessons.
EDITION_FILES = ("lessonlib", "binder", "pyproject.toml", "tasks.py", "LICENSE")
#: The documents the lessons link to (``../docs/...``), in the student edition too; the
#: instructor's guide and the site's own sources stay out.
EDITION_DOCS = ("errata.md", "glossary.md", "grading.md", "hierarchy.md", "methods.md",
                "references.md", "theory.md")
#: The student edition's README (the course's README is the instructor's).
STUDENT_README = """\
# lessonlib: the student edition

Eight Jupyter lessons that take you through one control paper, Bhusal & Subbarao,
"Consensus Control of Linear Multi-Agent Systems with Non-uniform Time-varying
Communication Delays", with working numbers: what it proves, what it does not, computed in
front of you.

**Open the lessons** (Python >= 3.10 and pip; the first run installs everything into
`.venv/`), then start with `notebooks/00_start_here.ipynb`:

```bash
python3 tasks.py lab            # add --no-browser on a headless machine; open the printed URL
```

**Exercises.** Each lesson holds exercises: replace the `None` in a cell marked as your
answer, then run the check cell under it. A check gives a verdict and your points; when an
answer is wrong it says what kind of mistake it is, never the answer. How answers are scored
(tolerances, partial credit, what calling a library function that the exercise asks you to
write does) is in [docs/grading.md](docs/grading.md).

**Reading.** The lessons link to [docs/](docs/): the theory behind each result
([theory.md](docs/theory.md)), the numerical methods ([methods.md](docs/methods.md)), the
paper's errata ([errata.md](docs/errata.md)), a glossary ([glossary.md](docs/glossary.md))
and the references ([references.md](docs/references.md)).
"""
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
        (out / "docs").mkdir()
        for name in EDITION_DOCS:  # the instructor's guide is left out: no link to it
            text = re.sub(r"\[([^\]]*)\]\(instructor-guide\.md[^)]*\)",
                          r"\1 (the instructor's guide)",
                          (ROOT / "docs" / name).read_text(encoding="utf-8"))
            (out / "docs" / name).write_text(text, encoding="utf-8")
        (out / "README.md").write_text(STUDENT_README, encoding="utf-8")
    library = "\n".join(p.read_text() for p in (ROOT / "lessonlib").rglob("*.py"))
    leaks = find_leaks(out, solutions, "\n".join(public) + "\n" + library)
    if leaks:
        raise RuntimeError("solution text found in the student edition:\n  "
                           + "\n  ".join(leaks))
    return written


def commit_edition(folder: Path, branch: str, repo: Path = ROOT) -> str:
    """Commit the files of ``folder`` as the tip of the local ``branch``; return the commit.

    With git's plumbing and an index of its own: the checkout, its index and ``HEAD`` stay
    as they are. The branch is created, or gets a child commit when the edition changed; a
    branch checked out in a worktree is refused. ``git push origin BRANCH`` publishes it, and
    ``tasks.py site --launch-branch BRANCH`` points the site's Binder and Colab links at it.
    """
    def git(*args: str, env: dict | None = None, check: bool = True) -> str:
        done = subprocess.run(["git", *args], cwd=repo, env=env, capture_output=True,
                              text=True, check=False)
        if check and done.returncode != 0:
            raise RuntimeError(f"git {' '.join(args)}: {done.stderr.strip()}")
        return done.stdout.strip()

    ref = f"refs/heads/{branch}"
    git("check-ref-format", ref)
    if f"branch {ref}" in git("worktree", "list", "--porcelain").splitlines():
        raise ValueError(f"branch: {branch} is checked out in a worktree; choose another")
    gitdir = git("rev-parse", "--absolute-git-dir")
    parent = git("rev-parse", "--verify", "-q", ref, check=False)
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, GIT_INDEX_FILE=str(Path(tmp) / "index"))
        if not git("config", "user.email", check=False):
            env.update(GIT_AUTHOR_NAME="lessonlib", GIT_AUTHOR_EMAIL="lessonlib@localhost",
                       GIT_COMMITTER_NAME="lessonlib", GIT_COMMITTER_EMAIL="lessonlib@localhost")
        edition = str(Path(folder).resolve())
        where = ["-C", edition, "--git-dir", gitdir, "--work-tree", edition]
        git(*where, "add", "--all", "--force", ".", env=env)
        tree = git(*where, "write-tree", env=env)
        if parent and git("rev-parse", f"{parent}^{{tree}}") == tree:
            return parent
        source = git("rev-parse", "--short", "HEAD")
        commit = git("commit-tree", tree, *(["-p", parent] if parent else []), "-m",
                     f"student edition of {source} (tools/classroom.py student)", env=env)
    git("update-ref", ref, commit, *([parent] if parent else []))
    return commit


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


def executed_student_lesson(path: Path, timeout: float = 600.0,
                            instructor: bool = False) -> NotebookNode:
    """Return the student edition of a lesson, executed (figures drawn inline).

    With ``instructor`` the whole lesson, worked solutions included, is executed instead.
    """
    from nbclient import NotebookClient

    nb = nbformat.read(path, 4)
    nb = nb if instructor else student_notebook(nb, Path(path).stem)
    client = NotebookClient(nb, kernel_name="python3", timeout=int(timeout),
                            store_widget_state=False, record_timing=False,
                            resources={"metadata": {"path": str(Path(path).parent)}})
    # the kernel's own stderr (ipykernel's start-up warnings) is no lesson output: a file,
    # shown if the lesson fails to run (the cells' stderr reaches the notebook as before)
    with tempfile.TemporaryFile("w+") as kernel_log:
        try:
            client.execute(env=dict(os.environ, MPLBACKEND=INLINE_BACKEND), stderr=kernel_log)
        except Exception:
            kernel_log.seek(0)
            print(kernel_log.read()[-3000:], file=sys.stderr, flush=True)
            raise
    nb.metadata.pop("widgets", None)
    return nb


SETUP_TAG = "setup"


def _without_asserts(source: str) -> str:
    r"""Drop a cell's top-level ``assert`` statements: they check the lesson, not teach it.

    >>> _without_asserts("x = 1\nassert x == 1, (\n    'one')\nprint(x)")
    'x = 1\nprint(x)'
    """
    import ast

    try:
        body = ast.parse(source).body
    except SyntaxError:
        return source
    drop = {i for node in body if isinstance(node, ast.Assert)
            for i in range(node.lineno - 1, node.end_lineno)}
    kept = [line for i, line in enumerate(source.splitlines()) if i not in drop]
    return "\n".join(kept).strip("\n")


def lecture_notebook(nb: NotebookNode) -> NotebookNode:
    """Return the notebook as a lecture shows it: no setup cells, no ``assert`` lines.

    A code cell tagged ``setup`` (the install cell) is dropped; every other code cell
    loses its top-level asserts, and a cell left with neither code nor output is dropped.
    """
    out = copy.deepcopy(nb)
    cells = []
    for cell in out.cells:
        if cell.cell_type == "code":
            if SETUP_TAG in tags(cell):
                continue
            cell.source = _without_asserts(cell.source)
            if not cell.source.strip() and not cell.get("outputs"):
                continue
            # warnings and progress lines on stderr are not lecture material
            cell.outputs = [o for o in cell.get("outputs", [])
                            if not (o.get("output_type") == "stream" and o.get("name") == "stderr")]
        cells.append(cell)
    out.cells = cells
    return out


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


# a long code or output line wraps on a slide and on paper instead of running off its edge
WRAP_CSS = "pre { white-space: pre-wrap !important; overflow-wrap: anywhere; }"
#: The handouts' page: A4 and its margins (top, right, bottom, left; mm), set by our print CSS
#: (nbconvert's template sets 0.5 in, which the margins given to chromium did not override).
PAGE_MM, MARGIN_MM = (210, 297), (15, 12, 15, 12)
PRINT_CSS = ("@page { size: A4; margin: " + " ".join(f"{m}mm" for m in MARGIN_MM) + "; } "
             + WRAP_CSS)
#: Scale every display equation wider than its line down to the line (CSS zoom), then list
#: what is still wider than its box: a display or a code block would be cut at the margin.
FIT_JS = """() => {
  for (const display of document.querySelectorAll('.MJXc-display')) {
    const math = display.firstElementChild, line = display.clientWidth;
    if (!math || math.scrollWidth <= line) continue;
    math.style.whiteSpace = 'nowrap';  // one line, scaled whole (rounded down: no re-wrap)
    math.style.zoom = Math.floor(100 * line / math.scrollWidth) / 100;
  }
  return [...document.querySelectorAll('.MJXc-display, pre')]
    .filter(e => e.scrollWidth > e.clientWidth + 1)
    .map(e => e.textContent.trim().slice(0, 60));
}"""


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


def build_slides(out: Path, lessons: Path = LESSONS, instructor: bool = False) -> list[Path]:
    """Write a reveal.js slide deck per lesson into ``out``; return their paths.

    Each deck is the executed student edition of its lesson (figures embedded as PNG
    data) as a lecture shows it (:func:`lecture_notebook`: no setup cells, no asserts, long
    lines wrapped), split into slides at its headings, and loads reveal.js, MathJax,
    require.js and jQuery from ``out/_vendor``: the folder works offline. With
    ``instructor`` the decks (``NN_name.instructor.slides.html``) carry the worked
    solutions. ``out/index.html`` lists the decks.
    """
    out = Path(out)
    sources = lessons_in(lessons)
    out.mkdir(parents=True, exist_ok=True)
    vendor(out, reveal=True)
    exporter = _offline_exporter("slides")
    suffix = ".instructor.slides.html" if instructor else ".slides.html"
    decks = []
    for src in sources:
        print(f"slides of {src.name} ...", flush=True)
        nb = lecture_notebook(executed_student_lesson(src, instructor=instructor))
        body, _ = exporter.from_notebook_node(mark_slides(nb),
                                              resources={"metadata": {"name": src.stem}})
        body = body.replace("</head>", f"<style>{WRAP_CSS}</style>\n</head>", 1)
        deck = out / f"{src.stem}{suffix}"
        deck.write_text(body, encoding="utf-8")
        decks.append(deck)
    listed = sorted(out.glob("*.slides.html"))
    items = "\n".join(f"<li><a href='{html.escape(d.name)}'>{html.escape(d.name)}</a></li>"
                      for d in listed)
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
                nb = lecture_notebook(executed_student_lesson(src))
                body, _ = exporter.from_notebook_node(
                    nb, resources={"metadata": {"name": src.stem}})
                page_file = Path(tmp) / f"{src.stem}.html"
                page_file.write_text(body, encoding="utf-8")
                pdfs.append(_print_pdf(browser, page_file, out / f"{src.stem}.pdf"))
        finally:
            browser.close()
    return pdfs


def _print_pdf(browser: Any, page_file: Path, pdf: Path) -> Path:
    # laid out at the printed line's width (CSS px), so that FIT_JS measures the paper's lines
    width = round((PAGE_MM[0] - MARGIN_MM[1] - MARGIN_MM[3]) / 25.4 * 96)
    page = browser.new_page(viewport={"width": width, "height": 1000})
    failed: list[str] = []
    page.route(re.compile(r"^(https?|wss?)://"), lambda route: route.abort())
    page.on("requestfailed", lambda request: failed.append(request.url))
    page.goto(page_file.as_uri(), wait_until="load")
    page.evaluate("() => new Promise(done => (window.MathJax && MathJax.Hub) ? "
                  "MathJax.Hub.Queue(done) : done())")
    page.emulate_media(media="print")
    page.add_style_tag(content=PRINT_CSS)
    wide = page.evaluate(FIT_JS)
    page.pdf(path=str(pdf), print_background=True, prefer_css_page_size=True)
    page.close()
    if failed:
        print(f"  WARNING: {pdf.name}: these resources did not load: {failed}", flush=True)
    if wide:
        print(f"  WARNING: {pdf.name}: wider than the page, cut at its margin: {wide}",
              flush=True)
    return pdf


# ------------------------------------------------------------------------------------ CLI
def _grader() -> Any:
    """Return tools/grader.py as a module (the ``grade`` command)."""
    if "grader" in sys.modules:
        return sys.modules["grader"]
    spec = importlib.util.spec_from_file_location("grader", Path(__file__).with_name(
        "grader.py"))
    module = importlib.util.module_from_spec(spec)
    sys.modules["grader"] = module  # its dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


def main(argv: list[str] | None = None) -> int:
    """Run the command line (see the module's docstring); return the exit code."""
    parser = argparse.ArgumentParser(prog="classroom", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    lessons_help = "folder of the lesson notebooks NN_name.ipynb (default notebooks/)"
    student = sub.add_parser("student", help="write the student edition (no solutions)")
    student.add_argument("--out", default=str(ROOT / "build" / "student"))
    student.add_argument("--branch", default="", help="also commit the edition as the tip "
                         "of this local branch (e.g. student), for Binder and Colab")
    sub.add_parser("grade", help="grade a folder of completed notebooks in sandboxes "
                   "(tools/grader.py; grade --help lists its options)", add_help=False)
    slides = sub.add_parser("slides", help="reveal.js slides of each lesson (offline)")
    slides.add_argument("--out", default=str(ROOT / "build" / "slides"))
    slides.add_argument("--instructor", action="store_true",
                        help="decks with the worked solutions, for the lecturer")
    handouts = sub.add_parser("handouts", help="a PDF of each executed lesson (chromium)")
    handouts.add_argument("--out", default=str(ROOT / "build" / "handouts"))
    for each in (student, slides, handouts):
        each.add_argument("--lessons", default=str(LESSONS), help=lessons_help)
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["grade"]:  # the grader parses its own options
        return _grader().main(argv[1:])
    args = parser.parse_args(argv)
    lessons = Path(args.lessons)
    if args.command == "student":
        written = build_student_edition(Path(args.out), lessons)
        print(f"student edition: {len(written)} lessons in {Path(args.out).resolve()} "
              "(no solution cells, no solutions folder)")
        if args.branch:
            commit = commit_edition(Path(args.out), args.branch)
            print(f"committed to branch {args.branch} ({commit[:12]}): `git push origin "
                  f"{args.branch}` publishes it; `tasks.py site --launch-branch "
                  f"{args.branch}` opens it from the site")
        placeholder = [p.name for p in written if p.suffix == ".ipynb"
                       and "github.com/OWNER/" in p.read_text(encoding="utf-8")]
        if placeholder:
            print(f"WARNING: {len(placeholder)} lessons still install lessonlib from the "
                  "placeholder https://github.com/OWNER/lessonlib (their install cell fails "
                  "on Colab): run `python3 tasks.py repository https://github.com/<owner>/"
                  "<name>` first, then write the edition again.")
    elif args.command == "slides":
        decks = build_slides(Path(args.out), lessons, instructor=args.instructor)
        print(f"{len(decks)} slide decks in {Path(args.out).resolve()} (open index.html; "
              "they work offline)")
    else:
        pdfs = build_handouts(Path(args.out), lessons)
        print(f"{len(pdfs)} handouts in {Path(args.out).resolve()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
