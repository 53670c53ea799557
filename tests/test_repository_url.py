"""`python3 tasks.py repository URL`: a fork changes its repository URL in one command."""

import importlib.util
import json
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("tasks", ROOT / "tasks.py")
tasks = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tasks)
sys.path.insert(0, str(ROOT / "docs" / "_ext"))
import lessonlib_site as site  # noqa: E402


def copy(tmp_path: Path) -> Path:
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, tmp_path / name)
    for folder, pattern in (("lessons", "*.py"), ("notebooks", "*.ipynb")):
        (tmp_path / folder).mkdir()
        for path in (ROOT / folder).glob(pattern):
            shutil.copy(path, tmp_path / folder / path.name)
    return tmp_path


def test_every_copy_of_the_url_follows_pyproject(tmp_path):
    root = copy(tmp_path)
    new = "https://github.com/someone/lessonlib"
    changed = tasks.set_repository(root, new)
    assert root / "pyproject.toml" in changed and root / "README.md" in changed
    assert site.repository_url(root / "pyproject.toml") == new
    version = tasks.re.search(r'^version = "([^"]+)"', (root / "pyproject.toml").read_text(),
                              flags=tasks.re.M).group(1)
    for path in sorted((root / "notebooks").glob("[0-9][0-9]_*.ipynb")):
        nb = json.loads(path.read_text())
        assert site.install_cell_urls(nb) == [new], path.name
        assert site.install_cell_tags(nb) == [f"v{version}"], path.name  # pinned, not HEAD
    readme = (root / "README.md").read_text()
    assert site.binder_url(new, "notebooks/00_start_here.ipynb") in readme
    assert "mybinder.org/v2/gh/OWNER/" not in readme
    for path in (root / "lessons").glob("*.py"):
        assert "github.com/OWNER" not in path.read_text(), path.name


def test_a_url_that_is_not_a_github_repository_is_refused(tmp_path):
    root = copy(tmp_path)
    try:
        tasks.set_repository(root, "https://gitlab.com/someone/lessonlib")
    except SystemExit as exc:
        assert "github.com/<owner>/<name>" in str(exc)
    else:
        raise AssertionError("a non-GitHub URL was accepted")
