#!/usr/bin/env python3
"""Build the course website: executed lessons, the docs, the API reference, offline search.

    python tools/build_site.py --out DIR [--edition student|instructor] [--release]
                               [--cache DIR | --no-cache] [--jobs N]

(``python3 tasks.py site`` runs this with the project's virtual environment.) Steps:

1. lay out the site's sources in a staging folder as in the repository: the lessons
   ``notebooks/NN_*.ipynb`` *executed* (nbconvert, without widget state, exactly as
   ``tasks.py html``: each demo shows its static snapshot), ``docs/*.md``, ``docs/index.md``
   as the home page, and ``api/``: one page per public module of lessonlib (found on
   disk, so new and renamed modules appear by themselves);
2. run Sphinx (docs/conf.py) into ``--out``;
3. fail when Sphinx reports a broken reference in our own pages (a link, a toctree entry,
   an image, a page in no toctree); other warnings are printed and counted.

``--edition`` chooses what the lesson pages and their downloads hold: ``student`` (the
default, what a class is given: the student edition, no ``solution`` cell anywhere) or
``instructor`` (every worked solution, each folded in a collapsed dropdown: Markdown in a
``<details>`` block, code cells tagged ``hide-cell``). In both, the install cell (tagged
``setup``) is left off the page (``remove-input``; the downloaded notebook has it).

Executed lessons are cached under ``--cache`` (default ``build/site/executed``) by a hash of
the notebook, every file of lessonlib, the Python version and the installed distributions,
so a rebuild executes only what changed. ``--release`` refuses the placeholder repository
URL (OWNER) of pyproject.toml's ``[project.urls]``.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import hashlib
import importlib.metadata
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
sys.path.insert(0, str(DOCS / "_ext"))
sys.path.insert(0, str(ROOT))

import lessonlib_site  # noqa: E402

from lessonlib.teach._edition import SOLUTION_TAG, student_copy  # noqa: E402

EDITIONS = ("student", "instructor")

SITE_ONLY = {"conf.py", "index.md"}
"""Files of docs/ that are not pages under docs/ (index.md becomes the home page)."""
BROKEN_REFERENCE = re.compile(
    r"xref_missing|undefined label|unknown document|reference target not found|"
    r"nonexisting document|image file not readable|not included in any toctree|"
    r"failed to reach any of the inventories|Unknown target name|duplicate label|"
    r"Hyperlink target .* is not referenced|local id not found")
"""Sphinx warnings that mean a broken reference in our pages: these fail the build."""


def lessons(root: Path = ROOT) -> list[Path]:
    """Return the lesson notebooks, ``notebooks/NN_*.ipynb``, in order."""
    return sorted((root / "notebooks").glob("[0-9][0-9]_*.ipynb"))


def public_modules(root: Path = ROOT) -> list[str]:
    """Return the dotted names of lessonlib's public modules, found on disk (no import).

    A module or package is public when no part of its name starts with an underscore.
    """
    pkg = root / "lessonlib"
    names = ["lessonlib"]
    for path in sorted(pkg.rglob("*.py")):
        parts = path.relative_to(root).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if len(parts) > 1 and not any(p.startswith("_") for p in parts) \
                and "__pycache__" not in path.parts:
            names.append(".".join(parts))
    return sorted(set(names))


def api_pages(modules: list[str]) -> dict[str, str]:
    """Return the API reference's pages (path in the site -> MyST text), one per module."""
    pages = {"api/index.md": (
        "# API reference\n\n"
        "Every public module of lessonlib, generated at build time from its numpydoc "
        "docstrings. Start with `lessonlib.MultiAgentSystem`, the model every other module "
        "takes.\n\n```{toctree}\n:maxdepth: 1\n\n" + "\n".join(modules) + "\n```\n")}
    for name in modules:
        # the package's own names (lessonlib.MultiAgentSystem) are documented where they
        # are defined, once: two targets would make every cross-reference ambiguous
        options = ":no-members:" if name == "lessonlib" else ":members:\n   :show-inheritance:"
        pages[f"api/{name}.md"] = (
            f"# `{name}`\n\n```{{eval-rst}}\n.. automodule:: {name}\n   {options}\n```\n")
    return pages


def edition_notebook(notebook: dict, lesson: str, edition: str) -> dict:
    """Return a lesson's notebook as the site's ``edition`` shows it (module docstring).

    >>> solution = {"tags": ["solution"]}
    >>> nb = {"cells": [
    ...     {"cell_type": "markdown", "source": "*Solution.* x", "metadata": solution},
    ...     {"cell_type": "code", "source": "x = 3", "outputs": [], "execution_count": None,
    ...      "metadata": solution}], "metadata": {}, "nbformat": 4}
    >>> [c["source"] for c in edition_notebook(nb, "01_x", "student")["cells"]]
    []
    >>> out = edition_notebook(nb, "01_x", "instructor")["cells"]
    >>> out[0]["source"].splitlines()[0]
    '<details class="lessonlib-solution"><summary>Worked solution</summary>'
    >>> out[1]["metadata"]["tags"]
    ['solution', 'hide-cell']
    """
    if edition not in EDITIONS:
        raise ValueError(f"edition must be one of {EDITIONS}; got {edition!r}")
    out = (student_copy(notebook, lesson) if edition == "student"
           else json.loads(json.dumps(notebook)))
    for cell in out["cells"]:
        tags = cell.setdefault("metadata", {}).setdefault("tags", [])
        source = "".join(cell.get("source", ""))
        if "setup" in tags:
            tags.append("remove-input")
        elif SOLUTION_TAG in tags and cell["cell_type"] == "code":
            tags.append("hide-cell")
        elif SOLUTION_TAG in tags:
            cell["source"] = ('<details class="lessonlib-solution"><summary>Worked solution'
                              f'</summary>\n\n{source}\n\n</details>')
        if not tags:
            del cell["metadata"]["tags"]
    return out


def environment_key(root: Path = ROOT) -> str:
    """Return a hash of what a lesson's outputs depend on besides the notebook itself."""
    h = hashlib.sha256(sys.version.encode())
    for path in sorted((root / "lessonlib").rglob("*")):
        if path.is_file() and "__pycache__" not in path.parts:
            h.update(str(path.relative_to(root)).encode())
            h.update(path.read_bytes())
    dists = sorted(f"{d.metadata['Name']}=={d.version}"
                   for d in importlib.metadata.distributions() if d.metadata["Name"])
    h.update("\n".join(dists).encode())
    return h.hexdigest()


def execute(notebook: Path, target: Path, root: Path, cache: Path | None, env_key: str,
            timeout: int = 600) -> tuple[str, float, bool]:
    """Execute ``notebook`` into ``target`` (or copy it from the cache); return what happened.

    Returns ``(name, seconds, from_cache)``. The kernel imports lessonlib from ``root``
    (PYTHONPATH), so a copy of the repository builds from its own files.
    """
    key = hashlib.sha256(notebook.read_bytes() + env_key.encode()).hexdigest()[:20]
    cached = cache / f"{notebook.stem}-{key}.ipynb" if cache is not None else None
    if cached is not None and cached.exists():
        shutil.copyfile(cached, target)
        return notebook.name, 0.0, True
    start = time.perf_counter()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(root), *filter(None, [os.environ.get("PYTHONPATH")])]),
        PYDEVD_DISABLE_FILE_VALIDATION="1")
    env.pop("MPLBACKEND", None)  # the kernel's inline backend, as in JupyterLab
    cmd = [sys.executable, "-m", "nbconvert", "--to", "notebook", "--execute",
           "--ExecutePreprocessor.store_widget_state=False",
           f"--ExecutePreprocessor.timeout={timeout}", f"--output-dir={target.parent}",
           f"--output={target.stem}", str(notebook)]
    done = subprocess.run(cmd, cwd=notebook.parent, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"executing {notebook.name} failed:\n{done.stderr[-4000:]}")
    nb = json.loads(target.read_text(encoding="utf-8"))
    nb["metadata"].pop("widgets", None)
    target.write_text(json.dumps(nb, ensure_ascii=False, indent=1), encoding="utf-8")
    if cached is not None:
        cache.mkdir(parents=True, exist_ok=True)
        for old in cache.glob(f"{notebook.stem}-*.ipynb"):
            old.unlink()
        shutil.copyfile(target, cached)
    return notebook.name, time.perf_counter() - start, False


def stage(src: Path, root: Path, cache: Path | None, jobs: int, run: bool,
          edition: str = "student") -> Path:
    """Lay out the site's sources in ``src`` (see the module docstring).

    Returns the folder that holds ``notebooks/`` of the edition, unexecuted: the downloads.
    """
    if src.exists():
        shutil.rmtree(src)
    downloads = src.parent / f"edition-{edition}"
    shutil.rmtree(downloads, ignore_errors=True)
    (downloads / "notebooks").mkdir(parents=True)
    (src / "notebooks").mkdir(parents=True)
    docs = root / "docs"
    for path in sorted(docs.rglob("*")):
        rel = path.relative_to(docs)
        if path.is_dir() or rel.parts[0].startswith("_") or str(rel) in SITE_ONLY:
            continue
        (src / "docs" / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(path, src / "docs" / rel)
    shutil.copyfile(docs / "index.md", src / "index.md")
    for path, text in api_pages(public_modules(root)).items():
        (src / path).parent.mkdir(parents=True, exist_ok=True)
        (src / path).write_text(text, encoding="utf-8")
    notebooks = []
    for nb in lessons(root):
        target = downloads / "notebooks" / nb.name
        text = edition_notebook(json.loads(nb.read_text(encoding="utf-8")), nb.stem, edition)
        target.write_text(json.dumps(text, indent=1, ensure_ascii=False) + "\n",
                          encoding="utf-8")
        notebooks.append(target)
    if not run:
        for nb in notebooks:
            shutil.copyfile(nb, src / "notebooks" / nb.name)
        print(f"lessons: {len(notebooks)} copied without executing them (--no-execute)")
        return downloads
    key = environment_key(root)
    start = time.perf_counter()
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        futures = [pool.submit(execute, nb, src / "notebooks" / nb.name, root, cache, key)
                   for nb in notebooks]
        for fut in concurrent.futures.as_completed(futures):
            name, seconds, hit = fut.result()
            print(f"  {name}: " + ("from the cache" if hit else f"executed in {seconds:.1f} s"),
                  flush=True)
    print(f"lessons ({edition} edition): {len(notebooks)} ready in "
          f"{time.perf_counter() - start:.1f} s ({jobs} at a time)", flush=True)
    return downloads


def sphinx(src: Path, out: Path, work: Path, root: Path, downloads: Path,
           launch_branch: str = "") -> list[str]:
    """Run Sphinx on ``src`` into ``out``; return its warnings (one string each)."""
    warnings = work / "sphinx-warnings.txt"
    warnings.unlink(missing_ok=True)  # Sphinx writes it only when it has something to say
    cmd = [sys.executable, "-m", "sphinx", "-b", "html", "-q", "-c", str(root / "docs"),
           "-d", str(work / "doctrees"), "-w", str(warnings), "--keep-going",
           "-D", f"lessonlib_root={downloads}", "-D", f"lessonlib_launch_branch={launch_branch}",
           str(src), str(out)]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(root), *filter(None, [os.environ.get("PYTHONPATH")])]))
    done = subprocess.run(cmd, cwd=root, env=env, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        print(done.stderr[-4000:], file=sys.stderr)
    text = warnings.read_text(encoding="utf-8") if warnings.exists() else ""
    # one warning per line that names its level; the lines after it (a docstring's table)
    # belong to it
    found = [w for w in re.split(r"\n(?=[^\n]*\b(?:WARNING|ERROR|CRITICAL|SEVERE):)",
                                 text.strip()) if w]
    if done.returncode != 0 and not found:
        raise RuntimeError(f"Sphinx failed (exit code {done.returncode})")
    return found


def main(argv: list[str] | None = None) -> int:
    """Build the site; return the exit code."""
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=ROOT / "site", help="output folder")
    parser.add_argument("--work", type=Path, default=None,
                        help="staging folder (default: build/site beside docs/)")
    parser.add_argument("--cache", type=Path, default=None,
                        help="executed lessons' cache (default: build/site/executed)")
    parser.add_argument("--no-cache", action="store_true", help="execute every lesson")
    parser.add_argument("--no-execute", action="store_true",
                        help="render the lessons without outputs (quick look at the layout)")
    parser.add_argument("--jobs", type=int, default=2, help="lessons executed at once")
    parser.add_argument("--release", action="store_true",
                        help="refuse the placeholder repository URL (OWNER)")
    parser.add_argument("--edition", choices=EDITIONS, default="student",
                        help="student (no solutions; the default) or instructor (worked "
                        "solutions folded in dropdowns)")
    parser.add_argument("--launch-branch", default="",
                        help="the branch the Binder and Colab links open (default: the "
                        "repository's default branch); e.g. the one `tasks.py student "
                        "--branch student` writes, once it is pushed")
    parser.add_argument("--root", type=Path, default=ROOT, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    root = args.root.resolve()
    start = time.perf_counter()
    url = lessonlib_site.repository_url(root / "pyproject.toml")
    if lessonlib_site.is_placeholder(url):
        msg = (f"pyproject.toml's [project.urls] Repository is still the placeholder {url}: "
               "the site's Binder and Colab links and the Colab install cell point nowhere")
        if args.release:
            print(f"\nERROR: {msg}. Set the real repository URL before a release build.",
                  file=sys.stderr)
            return 2
        print(f"NOTE: {msg} (refused with --release).", flush=True)
    work = (args.work or root / "build" / "site").resolve()
    cache = None if args.no_cache else (args.cache or work / "executed").resolve()
    out = args.out.resolve()
    src = work / "src"
    downloads = stage(src, root, cache, args.jobs, run=not args.no_execute,
                      edition=args.edition)
    if out.exists():
        shutil.rmtree(out)
    warnings = sphinx(src, out, work, root, downloads, args.launch_branch)
    broken = [w for w in warnings if BROKEN_REFERENCE.search(w)]
    for w in warnings:
        print(("BROKEN REFERENCE: " if w in broken else "warning: ") + w, file=sys.stderr)
    pages = sum(1 for _ in out.rglob("*.html"))
    print(f"\nsite: {pages} pages in {out} in {time.perf_counter() - start:.1f} s; "
          f"{len(warnings)} Sphinx warnings, {len(broken)} broken references", flush=True)
    if broken:
        print("ERROR: broken references in the site's pages (listed above)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
