"""The course website (``python3 tasks.py site``): built from the repository's files, checked.

The site is built ONCE per session (module fixture) from a copy of the files a clean clone
has (``git ls-files``: nothing from outside the repository, no .venv, no build/), with the
network unused: the lessons run in kernels that import the copy's lessonlib. Executed
lessons come from the cache ``build/site/executed/`` when nothing they depend on changed
(the notebook, every file of lessonlib, the installed packages: see tools/build_site.py),
so a warm build takes about half a minute and a cold one two or three minutes. Then:

* every internal link, image, script and style sheet of every page resolves (fragments
  too), and nothing is loaded from another host;
* every lesson has its figures (as many ``<img>`` as the executed notebook has image
  outputs), every image has an alt text, each demo shows its static snapshot and no widget
  view, and the Binder, Colab and download links are made from pyproject's repository URL;
* headless chromium (network cut off) renders the home page and a lesson with no console
  error, typesets the mathematics with the bundled MathJax, and finds a word with the
  offline search; screenshots go to ``artifacts/site/``;
* axe-core finds no violation of impact "serious" or "critical" on the home page and two
  lesson pages, in the theme's light and dark modes, on two lesson pages of the instructor
  edition (its solutions' toggles; built once more, with its own cache), and on both Voila
  dashboards (where the demos' slider handles must carry their labels and the picture its
  alt text, as lessonlib computes it).

Marker ``site``. Chromium, Playwright, Voila or npm missing: the browser tests skip and say
why. axe-core is installed into ``.venv/node`` by ``tasks.ensure_axe`` (also run by
``python3 tasks.py test``).
"""

from __future__ import annotations

import functools
import html
import http.server
import importlib.util
import json
import re
import subprocess
import sys
import threading
import time
from collections import Counter
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

pytestmark = pytest.mark.site

ROOT = Path(__file__).resolve().parents[1]
ARTIFACTS = ROOT / "artifacts" / "site"
CACHE = ROOT / "build" / "site" / "executed"
BUILD_TIMEOUT_S = 900


def _load(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


tasks = _load("tasks", ROOT / "tasks.py")
site_ext = _load("lessonlib_site", ROOT / "docs" / "_ext" / "lessonlib_site.py")
build_site = _load("build_site", ROOT / "tools" / "build_site.py")
# the browser fixtures of the dashboard test: chromium with the network cut off, and Voila
browser = _load("lessonlib_browser_test", ROOT / "tests" / "browser" / "test_dashboard.py")
playwright_api, page, voila_url = browser.playwright_api, browser.page, browser.voila_url

LESSONS = sorted(p.stem for p in (ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))


def _say(capsys, text: str) -> None:
    """Print a measurement even when pytest captures output."""
    with capsys.disabled():
        print(f"\n[site] {text}", flush=True)


# ------------------------------------------------------------------------ the build
@pytest.fixture(scope="module")
def site(tmp_path_factory, copy_repository):
    """Build the site from a copy of the repository's files; return what was built."""
    base = tmp_path_factory.mktemp("site")
    copy, out, work = copy_repository(base / "repo"), base / "out", base / "work"
    assert not (copy / ".venv").exists() and not (copy / "build").exists()
    start = time.perf_counter()
    done = subprocess.run([sys.executable, copy / "tools" / "build_site.py", "--out", out,
                           "--work", work, "--cache", CACHE], cwd=copy, capture_output=True,
                          text=True, timeout=BUILD_TIMEOUT_S)
    seconds = time.perf_counter() - start
    return {"out": out, "work": work, "copy": copy, "done": done, "seconds": seconds}


@pytest.fixture(scope="module")
def pages(site):
    assert site["done"].returncode == 0, site["done"].stdout[-3000:] + site["done"].stderr[-5000:]
    # the pages; _static/ holds the theme's assets (its *.html there are Jinja macros)
    return {p.relative_to(site["out"]).as_posix(): _parse(p)
            for p in sorted(site["out"].rglob("*.html"))
            if p.relative_to(site["out"]).parts[0] != "_static"}


class _Page(HTMLParser):
    """The links, ids and images of one HTML page."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.refs: list[tuple[str, str, str]] = []  # (tag, attribute, url)
        self.ids: set[str] = set()
        self.images: list[dict[str, str]] = []
        self.depth_article = 0
        self.article_images: list[dict[str, str]] = []

    def handle_starttag(self, tag, attrs):
        a = {k: (v or "") for k, v in attrs}
        for key in ("id", "name") if tag == "a" else ("id",):
            if a.get(key):
                self.ids.add(a[key])
        for attr in ("href", "src"):
            if attr in a and tag in ("a", "link", "img", "script", "source", "iframe"):
                self.refs.append((tag, attr, a[attr]))
        if tag == "article":
            self.depth_article += 1
        if tag == "img":
            self.images.append(a)
            if self.depth_article:
                self.article_images.append(a)

    def handle_endtag(self, tag):
        if tag == "article":
            self.depth_article -= 1


def _parse(path: Path) -> _Page:
    parser = _Page()
    parser.feed(path.read_text(encoding="utf-8"))
    parser.text = path.read_text(encoding="utf-8")
    return parser


def test_the_site_builds_from_a_copy_of_the_repository(site, pages, capsys):
    log = site["done"].stdout + site["done"].stderr
    assert "0 broken references" in log
    executed = log.count("executed in")
    _say(capsys, f"built in {site['seconds']:.0f} s ({executed} of {len(LESSONS)} lessons "
                 f"executed, the others from the cache): {len(pages)} pages")
    for name in ("index.html", "search.html", "searchindex.js", "api/index.html",
                 "api/lessonlib.graphs.html", "docs/site.html",
                 *(f"notebooks/{lesson}.html" for lesson in LESSONS)):
        assert (site["out"] / name).is_file(), f"{name} is missing"
    assert 'id="lessonlib.graphs.laplacian"' in pages["api/lessonlib.graphs.html"].text
    api = pages["api/lessonlib.lmi.html"].text  # numpydoc's sections, rendered
    assert 'id="lessonlib.lmi.check"' in api
    assert '<dt class="field-odd">Parameters' in api and 'class="rubric">Examples' in api


def _internal(url: str) -> bool:
    scheme = urlsplit(url).scheme
    return not scheme and not url.startswith("//")


def test_every_internal_link_and_image_resolves(site, pages, capsys):
    out = site["out"]
    checked, fragments, external, broken = 0, 0, Counter(), []
    for name, parsed in pages.items():
        here = (out / name).parent
        for tag, attr, url in parsed.refs:
            parts = urlsplit(url)
            if url.startswith("data:") or parts.scheme in ("mailto", "javascript"):
                continue
            if not _internal(url):
                external[tag] += 1
                if tag != "a":  # a page that loads a script, style or image from the network
                    broken.append(f"{name}: <{tag} {attr}={url}> loads from another host")
                continue
            checked += 1
            target = (here / unquote(parts.path)).resolve() if parts.path else out / name
            if target.is_dir():
                target = target / "index.html"
            if not target.exists():
                broken.append(f"{name}: <{tag} {attr}={url}> -> {target} does not exist")
                continue
            if parts.fragment and target.suffix == ".html":
                fragments += 1
                rel = target.relative_to(out).as_posix()
                ids = pages[rel].ids if rel in pages else set()
                if unquote(parts.fragment) not in ids:
                    broken.append(f"{name}: <{tag} {attr}={url}>: no id "
                                  f"{parts.fragment!r} in {rel}")
    _say(capsys, f"link check: {len(pages)} pages, {checked} internal links, images, "
                 f"scripts and style sheets checked ({fragments} with a fragment); "
                 f"{sum(external.values())} links to other sites not followed")
    assert checked > 20 * len(pages)
    assert broken == [], "\n".join(broken[:40])


def _image_outputs(notebook: Path) -> int:
    """Number of figures in an executed notebook: image outputs and HTML <img> outputs."""
    count = 0
    for cell in json.loads(notebook.read_text(encoding="utf-8"))["cells"]:
        for output in cell.get("outputs", []):
            data = output.get("data", {})
            if "text/html" in data:
                count += len(re.findall(r"<img\b", "".join(data["text/html"])))
            elif any(k.startswith("image/") for k in data):
                count += 1
    return count


def _demos_displayed(notebook: dict) -> int:
    """Code cells that end by showing a demo: a ``*_demo(...)`` call or a name bound to one.

    A demo built and driven from code without being shown (a second copy for checks) has no
    snapshot on the page.
    """
    cells = ["".join(c["source"]) for c in notebook["cells"] if c["cell_type"] == "code"]
    names = set(re.findall(r"^(\w+)\s*=\s*[\w.]*_demo\(", "\n".join(cells), flags=re.M))
    shown = 0
    for source in cells:
        lines = [ln.strip() for ln in source.strip().splitlines() if ln.strip()]
        last = lines[-1] if lines else ""
        if last in names or re.fullmatch(r"[\w.]*_demo\(.*\)", last):
            shown += 1
    return shown


@pytest.mark.parametrize("lesson", LESSONS)
def test_a_lesson_page_has_its_figures_snapshots_and_launch_links(site, pages, lesson):
    parsed = pages[f"notebooks/{lesson}.html"]
    executed = site["work"] / "src" / "notebooks" / f"{lesson}.ipynb"
    figures = _image_outputs(executed)
    assert len(parsed.article_images) == figures, \
        f"{lesson}: {len(parsed.article_images)} images in the page, {figures} in the notebook"
    for img in parsed.images:
        assert img.get("alt", "").strip(), f"{lesson}: an image without alt text: {img}"
    source = json.loads((ROOT / "notebooks" / f"{lesson}.ipynb").read_text())
    demos = _demos_displayed(source)
    snapshots = len(re.findall(r"class=[\"']lessonlib-demo[\"']", parsed.text))
    assert snapshots == demos, f"{lesson}: {demos} demos built, {snapshots} snapshots shown"
    assert "widget-view+json" not in parsed.text and "widget-state+json" not in parsed.text
    assert "Error displaying widget" not in parsed.text
    # the launch links, made from pyproject's [project.urls] Repository
    url = site_ext.repository_url(ROOT / "pyproject.toml")
    path = f"notebooks/{lesson}.ipynb"
    links = {html.unescape(u) for tag, _, u in parsed.refs if tag == "a"}
    assert site_ext.binder_url(url, path) in links
    assert site_ext.colab_url(url, path) in links
    assert f"{lesson}.ipynb" in links
    download = json.loads((site["out"] / "notebooks" / f"{lesson}.ipynb").read_text())
    assert download == build_site.edition_notebook(source, lesson, "student"), \
        "the download is not the lesson's student edition"
    # the student edition's page holds no worked solution (a distinctive line of each)
    shown = html.unescape(re.sub(r"<[^>]+>", "", parsed.text))
    for cell in source["cells"]:
        if "solution" in cell["metadata"].get("tags", []):
            lines = [ln.strip() for ln in "".join(cell["source"]).splitlines()]
            for line in (ln for ln in lines if len(ln) > 40 and ln not in public(source)):
                assert line not in shown, f"{lesson}: a solution line is on the page: {line}"


def public(notebook: dict) -> str:
    """The text of a notebook's cells that are not solutions (a solution may repeat it)."""
    return "\n".join("".join(c["source"]) for c in notebook["cells"]
                     if "solution" not in c["metadata"].get("tags", []))


@pytest.mark.parametrize("lesson", LESSONS)
def test_the_editions_of_a_lesson_for_the_site(lesson):
    source = json.loads((ROOT / "notebooks" / f"{lesson}.ipynb").read_text())
    solutions = [c for c in source["cells"] if "solution" in c["metadata"].get("tags", [])]
    student = build_site.edition_notebook(source, lesson, "student")
    assert not [c for c in student["cells"] if "solution" in c["metadata"].get("tags", [])]
    assert len(student["cells"]) == len(source["cells"]) - len(solutions)
    teacher = build_site.edition_notebook(source, lesson, "instructor")
    folded = [c for c in teacher["cells"] if "solution" in c["metadata"].get("tags", [])]
    assert len(folded) == len(solutions) > 0
    for cell in folded:  # every worked solution in a collapsed dropdown
        assert ("hide-cell" in cell["metadata"]["tags"] if cell["cell_type"] == "code"
                else cell["source"].startswith('<details class="lessonlib-solution">'))
    setup = [c for c in teacher["cells"] if "setup" in c["metadata"].get("tags", [])]
    assert len(setup) == 1 and "remove-input" in setup[0]["metadata"]["tags"]


def test_the_lessons_show_the_figures_lessonlib_draws(site, pages):
    # lesson 05: two trajectory figures (figure1) and the demo; lesson 06: the regions
    assert len(pages["notebooks/05_numerical_example.html"].article_images) >= 3
    alts = [i["alt"] for i in pages["notebooks/05_numerical_example.html"].article_images]
    assert sum(a.startswith("repaired gain") and "trajectories of 3 agents" in a
               for a in alts) == 2
    alts = [i["alt"] for i in pages["notebooks/06_beyond_the_paper.html"].article_images]
    assert any("exact stable region" in a for a in alts)


# ------------------------------------------------------------ one repository setting
def test_install_cells_in_the_lessons_use_pyproject_s_repository_url():
    url = site_ext.repository_url(ROOT / "pyproject.toml")
    found = {p.name: site_ext.install_cell_urls(json.loads(p.read_text()))
             for p in sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))}
    if not any(found.values()):
        pytest.skip("no lesson has the Colab install cell yet (docs/site.md proposes it)")
    for name, urls in found.items():
        assert urls, f"{name} has no install cell while other lessons have one"
        assert set(urls) == {url}, f"{name} installs from {urls}, pyproject says {url}"


def test_the_proposed_install_cell_is_valid_ipython_and_names_the_repository(pages):
    from IPython.core.inputtransformer2 import TransformerManager

    url = site_ext.repository_url(ROOT / "pyproject.toml")
    cell = site_ext.install_cell(url)
    python = TransformerManager().transform_cell(cell)
    compile(python, "<install cell>", "exec")
    assert python == cell + "\n" or python == cell  # plain Python, no IPython magic
    assert site_ext.install_cell_urls({"cells": [{"cell_type": "code", "source": cell}]}) \
        == [url]
    text = html.unescape(re.sub(r"<[^>]+>", "", pages["docs/site.html"].text))
    assert f'lessonlib @ git+{url}' in text, "docs/site.md does not show the install cell"


def test_the_readme_binder_badge_is_pyproject_s_repository():
    url = site_ext.repository_url(ROOT / "pyproject.toml")
    readme = (ROOT / "README.md").read_text()
    badges = re.findall(r"\]\((https://mybinder\.org/v2/gh/[^)\s]+)\)", readme)
    assert badges, "the README has no Binder badge"
    assert set(badges) == {site_ext.binder_url(url, "notebooks/00_start_here.ipynb")}


def test_a_release_build_refuses_the_placeholder_url(tmp_path):
    url = site_ext.repository_url(ROOT / "pyproject.toml")
    assert not site_ext.is_placeholder("https://github.com/someone/lessonlib")
    assert site_ext.github_repo("https://github.com/someone/lessonlib.git") == \
        "someone/lessonlib"
    with pytest.raises(ValueError, match=r"github\.com/<owner>/<name>"):
        site_ext.github_repo("https://gitlab.com/someone/lessonlib")
    if not site_ext.is_placeholder(url):
        pytest.skip(f"the repository URL is set ({url}): nothing to refuse")
    done = subprocess.run([sys.executable, ROOT / "tools" / "build_site.py", "--release",
                           "--out", tmp_path / "out", "--work", tmp_path / "work"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "placeholder" in done.stderr
    assert not (tmp_path / "out").exists(), "a refused release build wrote a site"


# ---------------------------------------------------------------------- in a browser
def _serve(directory: Path):
    """Serve ``directory`` on 127.0.0.1 (a thread of this process); yield its URL, then stop."""

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(Quiet, directory=str(directory)))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


@pytest.fixture(scope="module")
def site_url(pages, site):
    """Serve the built site on 127.0.0.1 (a thread of this process); stop it afterwards."""
    yield from _serve(site["out"])


@pytest.fixture(scope="module")
def instructor_site(site, pages):
    """The instructor edition, built from the same copy (its own cache: other notebooks)."""
    out = site["out"].parent / "out-instructor"
    done = subprocess.run([sys.executable, site["copy"] / "tools" / "build_site.py", "--out", out,
                           "--work", site["work"].parent / "work-instructor", "--edition",
                           "instructor", "--cache", CACHE.parent / "executed-instructor"],
                          cwd=site["copy"], capture_output=True, text=True,
                          timeout=BUILD_TIMEOUT_S)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-5000:]
    return out


@pytest.fixture(scope="module")
def instructor_url(instructor_site):
    yield from _serve(instructor_site)


def _problems(pg) -> list:
    return pg.errors + [(kind, text) for kind, text in pg.console
                        if kind in ("error", "warning")]


@pytest.mark.parametrize("path", ["index.html", "notebooks/05_numerical_example.html"])
def test_a_page_renders_offline_without_console_errors(site_url, page, path):
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    page.goto(f"{site_url}/{path}")
    page.wait_for_load_state("networkidle")
    if path.startswith("notebooks/"):  # the bundled MathJax typesets the lesson's maths
        page.wait_for_selector("article mjx-container", state="attached", timeout=30_000)
        assert page.locator(".lessonlib-launch a").count() == 3
        assert page.locator("article img").count() >= 3
    page.screenshot(path=str(ARTIFACTS / f"{Path(path).stem}.png"), full_page=False)
    assert page.locator("h1").first.inner_text().strip()
    assert _problems(page) == [], f"errors: {_problems(page)}"
    assert page.external == [], f"the page asked the network for {page.external}"


def test_the_search_works_offline(site_url, page):
    page.goto(f"{site_url}/search.html?q=Laplacian")
    results = page.locator("#search-results ul.search li")
    results.first.wait_for(timeout=30_000)
    links = [results.nth(i).locator("a").first.get_attribute("href")
             for i in range(results.count())]
    assert any("notebooks/01_graphs_and_laplacians" in (h or "") for h in links), links
    page.screenshot(path=str(ARTIFACTS / "search.png"))
    assert _problems(page) == [] and page.external == []


# ------------------------------------------------------------------------ axe-core
@pytest.fixture(scope="module")
def axe():
    script = tasks.axe_script()
    if not script.exists():
        script = tasks.ensure_axe()
    if script is None or not script.exists():
        browser._skip_loudly("axe-core is not installed and npm could not install it")
    return script


def _run_axe(page, axe, name: str, capsys) -> dict[str, list[str]]:
    page.add_script_tag(path=str(axe))
    result = page.evaluate("async () => await axe.run(document, {resultTypes: ['violations']})")
    by_impact: dict[str, list[str]] = {}
    for v in result["violations"]:
        by_impact.setdefault(v["impact"] or "unknown", []).append(
            f"{v['id']} ({len(v['nodes'])}): {v['help']}; e.g. {v['nodes'][0]['html'][:160]}")
    counts = {impact: len(ids) for impact, ids in sorted(by_impact.items())}
    _say(capsys, f"axe-core {result.get('testEngine', {}).get('version')} on {name}: "
                 f"{counts or 'no violations'}"
                 + "".join(f"\n    {impact}: {'; '.join(v.split(';')[0] for v in ids)}"
                           for impact, ids in sorted(by_impact.items())))
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    (ARTIFACTS / f"axe-{name.replace('/', '_')}.json").write_text(
        json.dumps(result["violations"], indent=1))
    return by_impact


MODES = ("light", "dark")


def _open_in_mode(page, url: str, mode: str) -> None:
    """Open ``url`` in the theme's light or dark mode (as a reader who chose it), and check."""
    if mode == "dark":  # pydata-sphinx-theme keeps the reader's choice in localStorage
        page.add_init_script("localStorage.setItem('mode', 'dark');"
                             "localStorage.setItem('theme', 'dark');")
        page.emulate_media(color_scheme="dark")
    page.goto(url)
    page.wait_for_load_state("networkidle")
    assert page.evaluate("document.documentElement.dataset.theme") == mode
    background = page.evaluate("getComputedStyle(document.body).backgroundColor")
    channels = [int(c) for c in re.findall(r"\d+", background)[:3]]
    assert (sum(channels) < 3 * 128) == (mode == "dark"), f"{mode} mode, background {background}"


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("path", ["index.html", "notebooks/01_graphs_and_laplacians.html",
                                  "notebooks/05_numerical_example.html"])
def test_axe_finds_nothing_serious_on_the_site(site_url, page, axe, path, mode, capsys):
    _open_in_mode(page, f"{site_url}/{path}", mode)
    found = _run_axe(page, axe, f"{path} ({mode})", capsys)
    serious = found.get("serious", []) + found.get("critical", [])
    assert serious == [], "\n".join(serious)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("lesson", ["01_graphs_and_laplacians", "05_numerical_example"])
def test_axe_finds_nothing_serious_on_the_instructor_edition(instructor_url, page, axe, lesson,
                                                             mode, capsys):
    """The worked solutions' toggles: MyST-NB's for code, ours for Markdown; both named."""
    source = json.loads((ROOT / "notebooks" / f"{lesson}.ipynb").read_text())
    solutions = [c["cell_type"] for c in source["cells"]
                 if "solution" in c["metadata"].get("tags", [])]
    _open_in_mode(page, f"{instructor_url}/notebooks/{lesson}.html", mode)
    code = page.locator("details.hide > summary")
    assert code.count() == solutions.count("code") > 0
    assert page.locator("details.lessonlib-solution > summary").count() == \
        solutions.count("markdown")
    for i in range(code.count()):  # named by the text it shows, not "Toggle hidden content"
        assert code.nth(i).get_attribute("aria-label") is None
        assert code.nth(i).inner_text().strip() == "Show code cell content"
    found = _run_axe(page, axe, f"instructor {lesson} ({mode})", capsys)
    serious = found.get("serious", []) + found.get("critical", [])
    assert serious == [], "\n".join(serious)


@pytest.mark.parametrize("dash", browser.DASHBOARDS, ids=lambda d: d.name)
def test_axe_finds_nothing_serious_on_the_dashboards(voila_url, page, axe, dash, capsys):
    page.goto(f"{voila_url}/voila/render/{dash.name}.ipynb", timeout=browser.PAGE_READY_MS)
    page.locator(".lessonlib-projector img").wait_for(timeout=browser.PAGE_READY_MS)
    # the demo's naming widget (teach.demo._Names) has named every slider handle and the picture
    page.wait_for_function(
        """() => { const h = [...document.querySelectorAll('.lessonlib-projector [role=slider]')];
                   const img = document.querySelector('.lessonlib-projector img.widget-image');
                   return h.length > 0 && h.every(e => e.getAttribute('aria-label'))
                          && img && img.getAttribute('alt'); }""",
        timeout=browser.PAGE_READY_MS)
    sliders = page.locator(".lessonlib-projector .widget-slider")
    for i in range(sliders.count()):
        label = sliders.nth(i).locator(".widget-label").inner_text().strip()
        assert sliders.nth(i).locator("[role=slider]").get_attribute("aria-label") == label
    alt = page.locator(".lessonlib-projector img.widget-image").get_attribute("alt")
    assert alt == dash.build().alt_text, "the picture's alt is not lessonlib's alt text"
    status = page.locator(".lessonlib-projector .lessonlib-status")
    assert status.get_attribute("aria-live") == "polite"
    page.screenshot(path=str(ARTIFACTS / f"dashboard-{dash.name}.png"))
    found = _run_axe(page, axe, f"dashboard {dash.name}", capsys)
    serious = found.get("serious", []) + found.get("critical", [])
    assert serious == [], "\n".join(serious)
