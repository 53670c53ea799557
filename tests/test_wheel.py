"""The wheel carries the student edition: ``pip install lessonlib`` then ``lessons DIR``.

The wheel is built as a user's pip builds it (setup.py's build hook writes the lessons
without their ``solution`` cells into the package), installed into a folder of its own, and
``python -m lessonlib lessons DIR`` is run from there, away from this checkout.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LESSONS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))


def tagged(nb: dict, tag: str) -> list[dict]:
    return [c for c in nb["cells"] if tag in c.get("metadata", {}).get("tags", [])]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps", "-q",
                    "-w", str(tmp / "dist")], check=True, capture_output=True, timeout=600)
    wheel = next((tmp / "dist").glob("lessonlib-*.whl"))
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target",
                    str(tmp / "site"), str(wheel)], check=True, capture_output=True, timeout=300)
    return wheel, tmp


def lessons_command(tmp: Path, *args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(tmp / "site"))
    return subprocess.run([sys.executable, "-m", "lessonlib", "lessons", *args], cwd=tmp,
                          env=env, capture_output=True, text=True, timeout=120)


def test_the_wheel_holds_every_lesson_without_its_solutions(installed):
    wheel, _ = installed
    with zipfile.ZipFile(wheel) as z:
        shipped = {n: json.loads(z.read(n)) for n in z.namelist()
                   if n.startswith("lessonlib/lessons/") and n.endswith(".ipynb")}
    assert {Path(n).name for n in shipped} >= {p.name for p in LESSONS}
    assert any("/dashboards/" in n for n in shipped)
    for path in LESSONS:
        original = json.loads(path.read_text())
        copy = shipped[f"lessonlib/lessons/{path.name}"]
        assert tagged(original, "solution") and not tagged(copy, "solution"), path.name
        assert len(tagged(copy, "answer")) == len(tagged(original, "answer"))
        assert copy["metadata"]["lessonlib"] == {"lesson": path.stem}


def test_lessons_command_writes_them_and_says_how_to_open_them(installed):
    _, tmp = installed
    done = lessons_command(tmp, "course")
    assert done.returncode == 0, done.stderr
    written = sorted((tmp / "course").rglob("*.ipynb"))
    assert {p.name for p in written} >= {p.name for p in LESSONS}
    assert "jupyter lab" in done.stdout and "no solutions" in done.stdout
    # the package it ran from is the wheel's, not this checkout
    where = subprocess.run([sys.executable, "-c", "import lessonlib; print(lessonlib.__file__)"],
                           cwd=tmp, env=dict(os.environ, PYTHONPATH=str(tmp / "site")),
                           capture_output=True, text=True, check=True).stdout
    assert str(tmp / "site") in where


def test_lessons_command_never_overwrites_a_folder_in_use(installed):
    _, tmp = installed
    (tmp / "mine").mkdir()
    (tmp / "mine" / "work.ipynb").write_text("{}")
    done = lessons_command(tmp, "mine")
    assert done.returncode == 2 and "not an empty folder" in done.stderr
    assert (tmp / "mine" / "work.ipynb").read_text() == "{}"
