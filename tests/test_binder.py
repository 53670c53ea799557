"""Binder: a fresh environment from exactly binder/ runs every lesson.

Binder itself cannot be reached from here, so this test does what repo2docker does with
our files: a new virtual environment, ``pip install -r binder/requirements.txt``, then
``binder/postBuild`` (which installs lessonlib), then every lesson executed with nbconvert
in that environment. It takes a minute or two (marked ``binder``; ``-m "not binder"``
leaves it out of a quick local run; CI runs it).
"""

from __future__ import annotations

import os
import re
import subprocess
import venv
from pathlib import Path

import pytest
from packaging.requirements import Requirement

tomllib = pytest.importorskip("tomllib")  # Python >= 3.11

ROOT = Path(__file__).resolve().parents[1]
BINDER = ROOT / "binder"


def pins() -> dict[str, str]:
    out = {}
    for line in (BINDER / "requirements.txt").read_text().splitlines():
        line = line.split("#")[0].strip()
        if line:
            name, _, version = line.partition("==")
            assert version, f"binder/requirements.txt must pin exact versions: {line!r}"
            out[re.sub(r"[-_.]+", "-", name).lower()] = version
    return out


def test_binder_files_are_complete_and_consistent_with_pyproject():
    assert len(pins()) > 50, "binder/requirements.txt should lock every package, not a few"
    post = (BINDER / "postBuild").read_text()
    assert "set -e" in post and "pip install ." in post  # else repo2docker ignores errors
    assert os.access(BINDER / "postBuild", os.X_OK)
    assert re.fullmatch(r"python-3\.\d+\s*", (BINDER / "runtime.txt").read_text())
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    wanted = project["dependencies"] + project["optional-dependencies"]["lessons"]
    pinned = pins()
    for spec in map(Requirement, wanted):
        name = re.sub(r"[-_.]+", "-", spec.name).lower()
        assert name in pinned, f"{spec.name} is a dependency but not pinned for Binder"
        assert spec.specifier.contains(pinned[name]), f"Binder pins {name}=={pinned[name]}, " \
            f"outside pyproject's {spec}"


@pytest.mark.binder
def test_lessons_run_in_an_environment_built_from_the_binder_files(tmp_path,
                                                                   copy_repository):
    env_dir = tmp_path / "binder-env"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    bindir = env_dir / "bin"
    env = dict(os.environ, PATH=f"{bindir}{os.pathsep}{os.environ['PATH']}",
               VIRTUAL_ENV=str(env_dir), MPLBACKEND="Agg")
    env.pop("PYTHONPATH", None)

    def run(*cmd, cwd=ROOT):
        done = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
        assert done.returncode == 0, f"{' '.join(map(str, cmd))} failed:\n{done.stderr[-3000:]}"
        return done.stdout

    run(bindir / "python", "-m", "pip", "install", "-q", "-r", BINDER / "requirements.txt")
    # postBuild runs from the repository root with the environment's python first on PATH;
    # it installs from a copy so the test never writes build files into the checkout.
    src = copy_repository(tmp_path / "repo")
    os.chmod(src / "binder" / "postBuild", 0o755)
    run("bash", src / "binder" / "postBuild", cwd=src)
    frozen = run(bindir / "python", "-m", "pip", "freeze", "--exclude", "lessonlib",
                 "--exclude", "pip", cwd=tmp_path)
    installed = {re.sub(r"[-_.]+", "-", n).lower(): v for n, _, v in
                 (ln.partition("==") for ln in frozen.splitlines() if "==" in ln)}
    assert installed == pins(), "binder/requirements.txt is not the whole environment " \
        f"(python3 tasks.py lock): {sorted(set(installed.items()) ^ set(pins().items()))}"
    out = run(bindir / "python", "-c", "import lessonlib, sys; print(lessonlib.__file__)",
              cwd=tmp_path)
    assert str(env_dir) in out, f"lessonlib was not installed into the Binder env: {out}"
    notebooks = sorted((src / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    assert notebooks, "no lessons found"
    run(bindir / "jupyter", "nbconvert", "--to", "notebook", "--execute",
        f"--output-dir={tmp_path / 'executed'}", *notebooks, cwd=src / "notebooks")
