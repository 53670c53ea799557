"""Sphinx extension of the course site: lesson launch links, the Colab install cell, downloads.

Every URL that names the repository is derived here from ONE setting, ``[project.urls]``
``Repository`` in pyproject.toml (:func:`repository_url`): the Binder and Colab links and
the download link at the top of each lesson page, the Colab install cell
(:func:`install_cell`, shown in the docs by the ``lessonlib-install-cell`` directive), and
the README's Binder badge, which tests/test_site.py compares with :func:`binder_url`.
Needs only the standard library (and Sphinx/docutils when used as an extension).
"""

from __future__ import annotations

import inspect
import re
import shutil
import types
from pathlib import Path
from urllib.parse import quote

ROOT = Path(__file__).resolve().parents[2]
BRANCH = "main"
"""The branch Colab opens (Colab needs a branch name; Binder uses HEAD, the default branch)."""
PLACEHOLDER = "OWNER"
"""The repository URL's owner until the project has a public home."""
LESSON = re.compile(r"^notebooks/\d\d_[^/]+$")
"""Docnames of the lessons (notebooks/NN_name.ipynb, as in the repository)."""


def project_urls(pyproject: Path | None = None) -> dict[str, str]:
    """Return pyproject.toml's ``[project.urls]`` table.

    Python 3.10 has no tomllib: there a small reader takes that one table of
    ``Name = "url"`` lines.
    """
    text = (pyproject or ROOT / "pyproject.toml").read_text(encoding="utf-8")
    try:
        import tomllib
    except ImportError:  # Python 3.10
        table = re.search(r"^\[project\.urls\]\s*$(.*?)(?=^\[|\Z)", text, re.M | re.S)
        if table is None:
            return {}
        return dict(re.findall(r'^\s*"?([\w .-]+?)"?\s*=\s*"([^"]*)"', table.group(1), re.M))
    return dict(tomllib.loads(text).get("project", {}).get("urls", {}))


def repository_url(pyproject: Path | None = None) -> str:
    """Return the repository's URL, ``https://github.com/<owner>/<name>`` (no ``.git``)."""
    urls = project_urls(pyproject)
    url = urls.get("Repository") or urls.get("Homepage")
    if not url:
        raise ValueError("pyproject.toml has no [project.urls] Repository: the site's launch "
                         "links and the Colab install cell are made from it")
    github_repo(url)  # checks the form
    return url.rstrip("/")


def github_repo(url: str) -> str:
    """Return ``owner/name`` of a GitHub repository URL (Binder and Colab need GitHub)."""
    match = re.fullmatch(r"https://github\.com/([\w.-]+)/([\w.-]+?)(?:\.git)?/?", url)
    if match is None:
        raise ValueError(f"the repository URL must be https://github.com/<owner>/<name> for "
                         f"the Binder and Colab links; got {url!r}")
    return f"{match.group(1)}/{match.group(2)}"


def is_placeholder(url: str) -> bool:
    """Return whether the repository URL still has the placeholder owner."""
    return github_repo(url).split("/")[0] == PLACEHOLDER


def binder_url(url: str, path: str, ref: str = "HEAD") -> str:
    """Return the Binder link that opens ``path`` (a notebook) of ``ref`` in JupyterLab."""
    return (f"https://mybinder.org/v2/gh/{github_repo(url)}/{quote(ref, safe='')}"
            f"?urlpath=lab/tree/{quote(path)}")


def colab_url(url: str, path: str, branch: str = BRANCH) -> str:
    """Return the Colab link that opens ``path`` (a notebook) from the repository."""
    return f"https://colab.research.google.com/github/{github_repo(url)}/blob/{branch}/{quote(path)}"


def install_cell(url: str) -> str:
    """Return the first code cell a lesson needs on Colab: installs lessonlib if missing.

    Where lessonlib is importable (``tasks.py lab``, Binder, the tests) it does nothing. It
    is plain Python (pip run by the kernel's own interpreter), so the lesson's text source
    stays valid Python and jupytext keeps it as it is.
    """
    return ("# On Colab (or wherever lessonlib is missing), install it from the repository.\n"
            "import importlib.util\nimport subprocess\nimport sys\n\n"
            'if importlib.util.find_spec("lessonlib") is None:\n'
            '    subprocess.run([sys.executable, "-m", "pip", "install", "-q",\n'
            f'                    "lessonlib @ git+{url}"], check=True)')


def install_cell_urls(notebook: dict) -> list[str]:
    """Return the repository URL of every install cell of a notebook, without the pinned tag.

    An install cell installs ``lessonlib @ git+URL@vX.Y.Z``.
    """
    found = []
    for cell in notebook.get("cells", []):
        source = "".join(cell.get("source", ""))
        if cell.get("cell_type") == "code" and '"pip", "install"' in source:
            found += re.findall(r"lessonlib\s*@\s*git\+([^\s\"'@]+)", source)
    return found


def install_cell_tags(notebook: dict) -> list[str]:
    """Return the version tag every install cell pins (``...@v0.2.0`` gives ``v0.2.0``)."""
    return [tag for cell in notebook.get("cells", []) if cell.get("cell_type") == "code"
            for tag in re.findall(r"lessonlib\s*@\s*git\+[^\s\"'@]+@([^\s\"']+)",
                                  "".join(cell.get("source", "")))]


def launch_links_html(url: str, docname: str, branch: str = "") -> str:
    """Return the HTML bar of a lesson page: open in Binder, open in Colab, download.

    ``branch``: the branch Binder and Colab open (``tasks.py student --branch`` writes the
    student edition to one); by default the repository's default branch.
    """
    path = f"{docname}.ipynb"
    name = Path(path).name
    binder = binder_url(url, path, branch or "HEAD")
    colab = colab_url(url, path, branch or BRANCH)
    return (
        '<nav class="lessonlib-launch" aria-label="Run or download this lesson">'
        '<ul>'
        f'<li><a href="{binder}">Open in Binder</a> '
        '<span class="lessonlib-launch-note">(JupyterLab in the browser, nothing to '
        'install)</span></li>'
        f'<li><a href="{colab}">Open in Colab</a> '
        '<span class="lessonlib-launch-note">(run the install cell first)</span></li>'
        f'<li><a href="{quote(name)}" download="{name}">Download the notebook</a> '
        f'<span class="lessonlib-launch-note">({name})</span></li>'
        '</ul></nav>')


# ------------------------------------------------------------------ Sphinx extension
def _add_launch_links(app, doctree) -> None:
    from docutils import nodes

    docname = app.env.docname
    if not LESSON.match(docname):
        return
    html = launch_links_html(app.config.lessonlib_repository, docname,
                             app.config.lessonlib_launch_branch)
    raw = nodes.raw("", html, format="html")
    section = next(iter(doctree.findall(nodes.section)), None)
    if section is not None and section.children and isinstance(section[0], nodes.title):
        section.insert(1, raw)
    else:
        doctree.insert(0, raw)


def _copy_notebooks(app, exception) -> None:
    """Put each lesson's notebook, as committed in the repository, beside its page."""
    if exception is not None or app.builder.format != "html":
        return
    for docname in app.env.found_docs:
        if LESSON.match(docname):
            source = Path(app.config.lessonlib_root) / f"{docname}.ipynb"
            target = Path(app.outdir) / f"{docname}.ipynb"
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(source, target)


def _name_toctree_toggles(app, pagename, templatename, context, doctree) -> None:
    """Give the navigation's expand/collapse toggles a name a screen reader can announce.

    pydata-sphinx-theme draws each toggle as a ``<summary>`` holding only an icon (axe-core:
    summary-name, serious); this names it after the page whose subpages it shows.
    """
    generate = context.get("generate_toctree_html")
    if generate is None:
        return

    def named(*args, **kwargs):
        from bs4 import BeautifulSoup

        soup = BeautifulSoup(str(generate(*args, **kwargs)), "html.parser")
        for summary in soup.find_all("summary"):
            if summary.get_text(strip=True) or summary.get("aria-label"):
                continue
            item = summary.find_parent("li")
            link = item.find("a") if item is not None else None
            title = link.get_text(" ", strip=True) if link is not None else "this section"
            summary["aria-label"] = f"show or hide the pages under {title}"
        return str(soup)

    context["generate_toctree_html"] = named


#: MyST-NB's toggle of a ``hide-cell`` cell (the instructor edition's code solutions).
HIDDEN_CELL_SUMMARY = '<summary aria-label="Toggle hidden content">'


def _name_hidden_cell_toggles(app, pagename, templatename, context, doctree) -> None:
    """Let a hidden cell's toggle be named by the text it shows ("Show code cell content").

    MyST-NB labels the ``<summary>`` "Toggle hidden content", a name that does not contain
    its visible text (axe-core: label-content-name-mismatch, serious; speech users say what
    they see). Without the label its accessible name is that text.
    """
    if "body" in context:
        context["body"] = context["body"].replace(HIDDEN_CELL_SUMMARY, "<summary>")


def _skip_foreign_members(app, what, name, obj, skip, options):
    """Leave out what a lessonlib class inherits by magic and what autodoc cannot format.

    matplotlib gives every Artist subclass its own generated ``set`` method (so
    ``AltFigure.set`` would be documented with matplotlib's docstring), and autodoc
    fails on the signature of a type alias such as ``dict[str, float]``.
    """
    if isinstance(obj, types.GenericAlias):
        return True
    module = getattr(obj, "__module__", None) or ""
    if what == "class" and inspect.isroutine(obj) and not module.startswith("lessonlib"):
        return True
    return None


def setup(app):  # noqa: D103 (Sphinx's entry point)
    from docutils import nodes
    from sphinx.util.docutils import SphinxDirective

    class InstallCell(SphinxDirective):
        """``lessonlib-install-cell``: the Colab install cell for this repository, as code."""

        def run(self):
            code = install_cell(self.config.lessonlib_repository)
            block = nodes.literal_block(code, code, language="ipython3")
            return [block]

    app.add_config_value("lessonlib_repository", repository_url(), "env")
    app.add_config_value("lessonlib_root", str(ROOT), "env")
    app.add_config_value("lessonlib_launch_branch", "", "env")
    app.add_directive("lessonlib-install-cell", InstallCell)
    app.connect("doctree-read", _add_launch_links)
    app.connect("build-finished", _copy_notebooks)
    app.connect("autodoc-skip-member", _skip_foreign_members)
    app.connect("html-page-context", _name_toctree_toggles, priority=900)  # after the theme's
    app.connect("html-page-context", _name_hidden_cell_toggles)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
