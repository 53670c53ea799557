import os
import subprocess
from pathlib import Path

import matplotlib
import property_budget  # noqa: F401  (loads the Hypothesis profile before any test module)
import pytest

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(scope="session")
def copy_repository():
    """Return ``copy(dest)``: writes the files a clean clone has (tracked or new, not ignored).

    No .venv, build/, artifacts/ or anything outside the repository: what test_binder and
    test_site build from, so that they build from the repository's files alone.
    """
    root = Path(__file__).resolve().parents[1]

    def copy(dest: Path) -> Path:
        files = subprocess.run(["git", "-C", root, "ls-files", "--cached", "--others",
                                "--exclude-standard"], check=True, capture_output=True,
                               text=True).stdout.splitlines()
        for f in (f for f in files if (root / f).is_file()):
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            (dest / f).write_bytes((root / f).read_bytes())
        return dest

    return copy
