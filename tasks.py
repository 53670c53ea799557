#!/usr/bin/env python3
"""One entry point for the project's commands; needs only Python >= 3.10 and pip.

    python3 tasks.py lab [--no-browser] [--port PORT]        open JupyterLab on notebooks/
    python3 tasks.py test [PYTEST ARGS...]                   run every check and test, and beside
                                                             them the floors job (--no-floors: not)
    python3 tasks.py test --floors [PYTEST ARGS...]          the floors job alone
    python3 tasks.py dashboard [--no-browser] [--port PORT]  serve the slider dashboards (Voila)
    python3 tasks.py html [--out DIR]                        render the executed lessons to HTML
    python3 tasks.py site [--out DIR] [--release] [--edition student|instructor]
                          [--launch-branch BRANCH]
                                                             build the course website (docs/site.md)
    python3 tasks.py repository URL                          set the repository's URL everywhere
    python3 tasks.py lock                                    regenerate binder/requirements.txt
    python3 tasks.py student [--out DIR] [--branch NAME]     the student edition (no solutions;
                                                             --branch: also commit it there)
    python3 tasks.py grade SUBMISSIONS [--roster CSV] [--out scores.json]
                                                             grade notebooks, each in a sandbox
                                                             (JSON, LMS CSV, Gradescope, feedback)
    python3 tasks.py slides [--out DIR] [--instructor]       reveal.js slides of each lesson
    python3 tasks.py handouts [--out DIR]                    a PDF of each executed lesson

(the last four are tools/classroom.py, grade is tools/grader.py: ``python3 tasks.py grade
--help`` lists its options: roster, deadline and late penalty, time and resource limits)

Each command creates the virtual environment ``.venv`` on first use (and refreshes it
when ``pyproject.toml`` changes), so both work on a machine that has never seen the
project. ``LESSONLIB_VENV`` chooses another folder for the environment.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import re
import shutil
import subprocess
import sys
import venv as venv_module
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = Path(os.environ.get("LESSONLIB_VENV", ROOT / ".venv"))
FLOORS_VENV = Path(os.environ.get("LESSONLIB_FLOORS_VENV", ROOT / ".venv-floors"))
EXTRAS = "lessons,test,site"  # the tests and the site; `lab` needs only "lessons"
#: The floors job runs on the oldest Python that pyproject's requires-python admits, when
#: this machine has it (else on this Python, and says so).
FLOORS_PYTHON = "python3.10"
#: What the floors job tests: everything but the site, Binder, the browser and the classroom
#: (those depend on the tools around the library, not on its dependencies' floors).
FLOORS_SELECTION = "not site and not binder and not browser and not classroom"
#: The library's doctests and the paper core's tests: what the dependencies' floors can
#: break (the lessons, the teaching layer and the hierarchy run on current versions in the
#: main job; at cvxpy 1.4 the hierarchy's large LMIs compile several times slower).
FLOORS_PATHS = ("lessonlib", *(f"tests/test_{name}.py" for name in (
    "graphs", "lemma1", "lmi", "exact", "simulation", "delays", "examples", "hypotheses",
    "inequalities", "system", "protocol", "format")))


def floors_python() -> str | None:
    """The oldest supported Python if it runs here (a pyenv shim may exist without it)."""
    candidates = [shutil.which(FLOORS_PYTHON)]
    pyenv_root = os.environ.get("PYENV_ROOT", str(Path.home() / ".pyenv"))
    versions = Path(pyenv_root).glob(f"versions/3.10*/bin/{FLOORS_PYTHON}")
    candidates += sorted(str(p) for p in versions)
    for python in filter(None, candidates):
        if subprocess.run([python, "-c", "import venv"], capture_output=True).returncode == 0:
            return python
    return None


def venv_python(venv: Path = VENV) -> Path:
    sub = "Scripts" if os.name == "nt" else "bin"
    return venv / sub / ("python.exe" if os.name == "nt" else "python")


def run(*cmd: str | os.PathLike, check: bool = True) -> int:
    print("+", " ".join(str(c) for c in cmd), flush=True)
    code = subprocess.call([str(c) for c in cmd], cwd=ROOT)
    if check and code != 0:
        sys.exit(code)
    return code


def floors() -> list[str]:
    """``name==version`` for every lower bound of pyproject's runtime dependencies.

    The floors job installs exactly these, so the bounds pyproject declares are versions a
    job runs (the test tools are left to resolve).
    """
    text = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    block = re.search(r"^dependencies = \[(.*?)^\]", text, flags=re.M | re.S).group(1)
    return [f"{name}=={version}" for name, version in
            re.findall(r'^\s*"([A-Za-z0-9_.-]+)>=([0-9][0-9.]*)', block, flags=re.M)]


def ensure_env(extras: str, venv: Path = VENV, python: str = sys.executable,
               pins: list[str] = ()) -> Path:
    """Create ``venv`` if needed and install the package with ``extras``; return its python."""
    py = venv_python(venv)
    if not py.exists():
        print(f"Creating the virtual environment {venv} ...", flush=True)
        if python == sys.executable:
            try:
                venv_module.EnvBuilder(with_pip=True).create(venv)
            except Exception as exc:  # e.g. Debian without python3-venv
                sys.exit(f"Could not create a virtual environment in {venv}: {exc}\n"
                         "On Debian/Ubuntu install the 'python3-venv' package and try again.")
        else:
            run(python, "-m", "venv", venv)
    digest = hashlib.sha256((ROOT / "pyproject.toml").read_bytes()
                            + extras.encode()).hexdigest()[:16]
    stamp = venv / f".lessonlib-installed-{digest}"
    if not stamp.exists():
        run(py, "-m", "pip", "install", "--upgrade", "pip")
        run(py, "-m", "pip", "install", "-e", f".[{extras}]", *pins)
        stamp.touch()
    return py


def cmd_lab(args: argparse.Namespace) -> None:
    py = ensure_env("lessons")
    # The server's root is the repository, so that jupytext can save each lesson's text
    # source in lessons/ beside its notebook (pyproject.toml, [tool.jupytext]).
    lab = [py, "-m", "jupyterlab", f"--ServerApp.root_dir={ROOT}",
           "--LabApp.default_url=/lab/tree/notebooks/00_start_here.ipynb", f"--port={args.port}"]
    if args.no_browser:
        lab.append("--no-browser")
    if hasattr(os, "geteuid") and os.geteuid() == 0:  # containers and CI machines run as root
        lab.append("--allow-root")
    print("\nJupyterLab is starting: point your browser at the http://127.0.0.1:... URL "
          "printed below (it carries the access token). Stop it with Ctrl-C.\n", flush=True)
    sys.exit(run(*lab, check=False))


CHROMIUM = Path(os.environ.get("LESSONLIB_CHROMIUM", "/usr/bin/chromium"))


DEBIAN_PACKAGES = {"chromium": (CHROMIUM, "the browser tests"),
                   "bubblewrap": (Path("/usr/bin/bwrap"), "the grader's sandbox tests"),
                   "poppler-utils": (Path("/usr/bin/pdftoppm"), "the handouts' margin test")}


def ensure_chromium() -> None:
    """Install Debian's chromium, bubblewrap and poppler-utils when missing (root, apt only).

    Chromium serves the browser tests (tests/browser) and the handouts, bubblewrap the
    grader's sandbox (tools/grader.py), poppler-utils' pdftoppm the test that renders every
    handout page (tests/test_classroom.py); where they cannot be installed those tests skip
    and say why.
    """
    missing = {name: why for name, (path, why) in DEBIAN_PACKAGES.items() if not path.exists()}
    if not missing or os.environ.get("LESSONLIB_NO_BROWSER_INSTALL"):
        return
    needs = ", ".join(f"{name} ({why})" for name, why in missing.items())
    if os.name != "posix" or os.geteuid() != 0 or not Path("/usr/bin/apt-get").exists():
        print(f"NOTE: missing and not installable here (needs root and apt-get): {needs}; "
              "those tests will be skipped.", flush=True)
        return
    print(f"Installing Debian's {', '.join(missing)} ...", flush=True)
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    ok = (subprocess.call(["apt-get", "update", "-qq"], env=env) == 0
          and subprocess.call(["apt-get", "install", "-y", "-qq", *missing], env=env) == 0)
    if not ok:
        print(f"WARNING: installing failed: {needs}; those tests will be skipped.", flush=True)


AXE_VERSION = "4.14.1"
AXE_DIR = VENV / "node"  # npm's prefix: node_modules/axe-core/axe.min.js


def axe_script() -> Path:
    """Where the accessibility tests find axe-core's script (tests/test_site.py)."""
    return AXE_DIR / "node_modules" / "axe-core" / "axe.min.js"


def ensure_axe() -> Path | None:
    """Install axe-core (npm registry) for the accessibility tests, inside ``.venv``.

    Returns the script, or None (with a note) where npm is missing or the install fails:
    the accessibility tests then skip and say why.
    """
    script = axe_script()
    package = script.parent / "package.json"
    if script.exists() and f'"version": "{AXE_VERSION}"' in package.read_text():
        return script
    npm = shutil.which("npm")
    if npm is None:
        print("NOTE: npm is missing, so axe-core cannot be installed: the accessibility "
              "tests will be skipped.", flush=True)
        return None
    print(f"Installing axe-core {AXE_VERSION} (npm) into {AXE_DIR} ...", flush=True)
    code = subprocess.call([npm, "install", "--no-save", "--no-audit", "--no-fund",
                            "--prefix", str(AXE_DIR), f"axe-core@{AXE_VERSION}"])
    if code != 0 or not script.exists():
        print("WARNING: installing axe-core failed: the accessibility tests will be skipped.",
              flush=True)
        return None
    return script


#: What the side job runs after the floors job, on the main environment, when ``tasks.py
#: test`` is given no pytest arguments: the Binder environment and the course site (about
#: 9 of the main job's 29 minutes; the floors job alone took 10).
SIDE_SELECTION = "binder or site"


def cmd_test(args: argparse.Namespace) -> None:
    if args.floors:
        code = floors_job(args.pytest_args)
        if args.side:
            print(f"\nThe side job: pytest -m '{SIDE_SELECTION}' on {VENV}", flush=True)
            side = run(venv_python(), "-m", "pytest", "-m", SIDE_SELECTION, "-p",
                       "no:cacheprovider", check=False)
            code = code or (0 if side == 5 else side)
        sys.exit(code)
    py = ensure_env(EXTRAS)
    ensure_chromium()
    ensure_axe()
    # The floors job runs beside the main one (the main job leaves about one core idle on
    # average: notebooks, browsers and sandboxes wait on each other), then, given no pytest
    # arguments, the side selection the main job leaves out; its log is printed at the end.
    log = ROOT / "build" / "floors.log"
    log.parent.mkdir(exist_ok=True)
    floors_run, side = None, not args.no_floors and not args.pytest_args
    if not args.no_floors:
        print(f"The floors job starts beside the main one (log: {log})"
              + (f", then the side job (pytest -m '{SIDE_SELECTION}')." if side else "."),
              flush=True)
        with log.open("w") as out:
            floors_run = subprocess.Popen(
                [sys.executable, __file__, "test", "--floors", *(["--side"] if side else []),
                 *args.pytest_args], cwd=ROOT, stdout=out, stderr=subprocess.STDOUT)
    lint = run(py, "-m", "ruff", "check", ".", check=False)
    # Unit tests, benchmarks' smoke checks and every notebook (nbval, see pyproject.toml).
    selection = ["-m", f"not ({SIDE_SELECTION})"] if side else []
    code = run(py, "-m", "pytest", *selection, *args.pytest_args, check=False)
    code = lint or (0 if code == 5 else code)  # 5: "no tests collected" alone is no failure
    if floors_run is not None:
        floors_code = floors_run.wait()
        print("\n---------------- the floors job" + (" and the side job" if side else "")
              + " ----------------\n" + log.read_text(errors="replace")[-9000:], flush=True)
        print(f"main job: exit code {code}; floors{' and side' if side else ''} job: exit "
              f"code {floors_code}", flush=True)
        code = code or floors_code
    sys.exit(code)


def floors_job(pytest_args: list[str]) -> int:
    """Run the floors job: the library's tests at pyproject's lower bounds; its exit code."""
    python = floors_python()
    if python is None:
        print(f"NOTE: {FLOORS_PYTHON} is missing: the floors job runs on this Python.",
              flush=True)
    pins = floors()
    print("The floors job: exactly " + ", ".join(pins), flush=True)
    py = ensure_env("test", FLOORS_VENV, python or sys.executable, pins)
    named = any(not a.startswith("-") for a in pytest_args)
    code = run(py, "-m", "pytest", *(() if named else FLOORS_PATHS), *pytest_args,
               "-m", FLOORS_SELECTION, "-p", "no:cacheprovider", check=False)
    return 0 if code == 5 else code


DASHBOARDS = ROOT / "notebooks" / "dashboards"


def voila_command(py: os.PathLike | str, port: int, no_browser: bool = True) -> list[str]:
    """The Voila server of the dashboards on 127.0.0.1 (tests/browser runs exactly this)."""
    # jupytext's JupyterLab extension (for editing lessons) fails to load inside Voila's page
    # ("getter for the shared module is not a function"); a dashboard does not need it.
    cmd = [str(py), "-m", "voila", str(DASHBOARDS), f"--port={port}", "--Voila.ip=127.0.0.1",
           "--VoilaConfiguration.extension_denylist=['jupyterlab-jupytext']"]
    if no_browser:
        cmd.append("--no-browser")
    return cmd


def cmd_dashboard(args: argparse.Namespace) -> None:
    py = ensure_env(EXTRAS)
    urls = "\n".join(f"  http://127.0.0.1:{args.port}/voila/render/{p.name}"
                     for p in sorted(DASHBOARDS.glob("*.ipynb")))
    print(f"\nThe dashboards (no code, for a projector), once Voila says it is running:\n"
          f"{urls}\n(all of them: http://127.0.0.1:{args.port}/). Stop with Ctrl-C.\n",
          flush=True)
    sys.exit(run(*voila_command(py, args.port, args.no_browser), check=False))


def nbconvert_html_command(py: os.PathLike | str, notebooks: list[Path], out: Path) -> list[str]:
    """Execute ``notebooks`` and write them as HTML into ``out`` (tests/test_static_html.py).

    Without the widget state nbconvert shows each demo's ``text/html`` snapshot (its initial
    controls, verdict and picture, in the page itself) instead of widget views that a script
    from unpkg.com would have to rebuild from the state: the pages work offline. nbconvert
    runs as a module of ``py`` (not through the ``jupyter`` launcher, which runs the
    ``jupyter-nbconvert`` script with whatever interpreter its first line names: in a
    virtualenv copied from another checkout, that checkout's lessonlib).
    """
    return [str(py), "-m", "nbconvert", "--to", "html", "--execute",
            "--ExecutePreprocessor.store_widget_state=False", f"--output-dir={out}",
            *map(str, notebooks)]


def cmd_html(args: argparse.Namespace) -> None:
    py = ensure_env(EXTRAS)
    out = Path(args.out).resolve()
    notebooks = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    run(*nbconvert_html_command(py, notebooks, out))
    first = out / notebooks[0].with_suffix(".html").name
    print(f"\nStatic lessons written to {out} (start with {first}); widgets show their "
          "initial state.", flush=True)


def cmd_site(args: argparse.Namespace) -> None:
    py = ensure_env(EXTRAS)
    cmd = [py, ROOT / "tools" / "build_site.py", "--out", Path(args.out).resolve()]
    if args.release:
        cmd.append("--release")
    cmd += ["--edition", args.edition]
    if args.launch_branch:
        cmd += ["--launch-branch", args.launch_branch]
    if args.no_cache:
        cmd.append("--no-cache")
    code = run(*cmd, check=False)
    if code == 0:
        print(f"\nThe course website is in {Path(args.out).resolve()} (open index.html; "
              "search and mathematics work offline).", flush=True)
    sys.exit(code)


REPOSITORY = re.compile(r"https://github\.com/[\w.-]+/[\w.-]+")
LITERAL_URL_FILES = ("pyproject.toml", "README.md", "lessons/*.py", "notebooks/*.ipynb")
"""Where the repository URL is written out (all derived from, and tested against, pyproject)."""


def set_repository(root: Path, url: str) -> list[Path]:
    """Replace pyproject's repository URL by ``url`` in every file that writes it out.

    pyproject.toml's ``[project.urls]`` is the one setting; the README's Binder badge and the
    lessons' Colab install cells hold copies (a notebook opened in Colab cannot read
    pyproject), which tests/test_site.py checks against it. Returns the files changed.
    """
    url = url.rstrip("/").removesuffix(".git")
    if not REPOSITORY.fullmatch(url):
        raise SystemExit(f"expected https://github.com/<owner>/<name>; got {url!r}")
    text = (root / "pyproject.toml").read_text(encoding="utf-8")
    old = re.search(r'^(?:Repository|Homepage)\s*=\s*"([^"]+)"', text, flags=re.M)
    if old is None:
        raise SystemExit("pyproject.toml has no [project.urls] Repository to replace")
    old_url = old.group(1).rstrip("/")
    owner_name = old_url.removeprefix("https://github.com/")
    new_owner_name = url.removeprefix("https://github.com/")
    changed = []
    for pattern in LITERAL_URL_FILES:
        for path in sorted(root.glob(pattern)):
            before = path.read_text(encoding="utf-8")
            after = before.replace(old_url, url)  # the Binder badge names owner/name alone:
            after = after.replace(f"gh/{owner_name}/", f"gh/{new_owner_name}/")
            if after != before:
                path.write_text(after, encoding="utf-8")
                changed.append(path)
    return changed


def cmd_repository(args: argparse.Namespace) -> None:
    for path in set_repository(ROOT, args.url):
        print(f"updated {path.relative_to(ROOT)}")


BINDER_HEADER = """\
# Binder's environment, fully locked: every package that `pip install .[lessons]` brings,
# at one exact version. Regenerate with `python3 tasks.py lock` (a fresh virtual environment,
# then `pip freeze`); tests/test_binder.py builds an environment from exactly this file and
# binder/postBuild (which installs lessonlib itself, keeping this layer cached between
# commits) and checks that nothing else was installed, then runs every lesson in it.
"""


def cmd_lock(args: argparse.Namespace) -> None:
    """Write binder/requirements.txt: ``pip freeze`` of a fresh ``.[lessons]`` install."""
    import tempfile

    runtime = (ROOT / "binder" / "runtime.txt").read_text().strip()  # e.g. python-3.11
    wanted = runtime.removeprefix("python-")
    if f"{sys.version_info.major}.{sys.version_info.minor}" != wanted:
        sys.exit(f"binder/runtime.txt asks for Python {wanted}; run this with that Python")
    with tempfile.TemporaryDirectory() as tmp:
        env = Path(tmp) / "env"
        venv_module.EnvBuilder(with_pip=True).create(env)
        py = venv_python(env)
        run(py, "-m", "pip", "install", "-q", "--upgrade", "pip")
        run(py, "-m", "pip", "install", "-q", f"{ROOT}[lessons]")
        frozen = subprocess.run([str(py), "-m", "pip", "freeze", "--exclude", "lessonlib",
                                 "--exclude", "pip"], capture_output=True, text=True,
                                check=True).stdout
    lines = sorted((ln for ln in frozen.splitlines() if "==" in ln), key=str.lower)
    (ROOT / "binder" / "requirements.txt").write_text(BINDER_HEADER + "\n".join(lines) + "\n")
    print(f"binder/requirements.txt: {len(lines)} packages pinned", flush=True)


CLASSROOM = {
    "student": "write the student edition: lessons and exercises, no solutions",
    "grade": "grade completed notebooks, each in a sandbox (bubblewrap), scored outside it: "
             "JSON, an LMS gradebook CSV, Gradescope results.json, feedback pages",
    "slides": "reveal.js slides of each lesson, working offline",
    "handouts": "a PDF of each executed lesson (Debian's chromium)",
}


def cmd_classroom(args: argparse.Namespace) -> None:
    """Run tools/classroom.py's sub-command with the project's environment."""
    py = ensure_env(EXTRAS)
    if args.command == "handouts":
        ensure_chromium()
    sys.exit(run(py, ROOT / "tools" / "classroom.py", args.command, *args.classroom_args,
                 check=False))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    lab = sub.add_parser("lab", help="set up and open JupyterLab on notebooks/")
    lab.add_argument("--no-browser", action="store_true", help="do not open a browser (headless)")
    lab.add_argument("--port", type=int, default=8888)
    lab.set_defaults(func=cmd_lab)
    test = sub.add_parser("test", help="set up and run ruff, the unit tests and the notebooks")
    test.add_argument("--floors", action="store_true",
                      help="only the floors job: pyproject's lower bounds, installed exactly")
    test.add_argument("--no-floors", action="store_true", help="skip the floors job")
    test.add_argument("--side", action="store_true", help=argparse.SUPPRESS)  # with --floors
    test.add_argument("pytest_args", nargs=argparse.REMAINDER, help="passed on to pytest")
    test.set_defaults(func=cmd_test)
    dash = sub.add_parser("dashboard", help="set up and serve the slider dashboards with Voila")
    dash.add_argument("--no-browser", action="store_true", help="do not open a browser")
    dash.add_argument("--port", type=int, default=8866)
    dash.set_defaults(func=cmd_dashboard)
    html = sub.add_parser("html", help="render the executed lessons to static HTML")
    html.add_argument("--out", default=str(ROOT / "site"), help="output folder (default site/)")
    html.set_defaults(func=cmd_html)
    site = sub.add_parser("site", help="build the course website: lessons, docs, API, search")
    site.add_argument("--out", default=str(ROOT / "site"), help="output folder (default site/)")
    site.add_argument("--release", action="store_true",
                      help="fail while pyproject's repository URL is the OWNER placeholder")
    site.add_argument("--edition", choices=("student", "instructor"), default="student",
                      help="student: no solutions (default); instructor: worked solutions "
                      "folded in dropdowns")
    site.add_argument("--launch-branch", default="",
                      help="the branch the Binder and Colab links open (default: the "
                      "repository's default branch), e.g. the pushed `student --branch`")
    site.add_argument("--no-cache", action="store_true",
                      help="execute every lesson again (default: reuse unchanged ones)")
    site.set_defaults(func=cmd_site)
    repo = sub.add_parser("repository", help="set the repository's URL everywhere (a fork)")
    repo.add_argument("url", help="https://github.com/<owner>/<name>")
    repo.set_defaults(func=cmd_repository)
    lock = sub.add_parser("lock", help="lock Binder's environment (binder/requirements.txt)")
    lock.set_defaults(func=cmd_lock)
    for name, text in CLASSROOM.items():  # options are tools/classroom.py's (and its --help)
        room = sub.add_parser(name, help=text, add_help=False)
        room.add_argument("classroom_args", nargs=argparse.REMAINDER)
        room.set_defaults(func=cmd_classroom)
    args, extra = parser.parse_known_args()
    if extra and args.command != "test" and args.command not in CLASSROOM:
        parser.error(f"unrecognized arguments: {' '.join(extra)}")
    if args.command == "test":  # options such as -k or -x go to pytest as they are
        args.pytest_args = extra + list(args.pytest_args)
    if args.command in CLASSROOM:
        args.classroom_args = extra + list(args.classroom_args)
    args.func(args)


if __name__ == "__main__":
    main()
