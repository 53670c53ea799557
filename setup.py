"""Build hook: the wheel carries the student edition of the lessons (lessonlib/lessons/).

Everything else is in pyproject.toml. ``python -m lessonlib lessons DIR`` copies them out of
the installed package; the cells tagged ``solution`` are left out here, at build time, with
the same code (lessonlib/teach/_edition.py, loaded by path: nothing is imported from the package).
"""

import importlib.util
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent


class BuildWithLessons(build_py):
    """build_py, then the student edition of notebooks/ into the built package."""

    def run(self):
        """Build the package, then write the lessons into it."""
        super().run()
        source = ROOT / "lessonlib" / "teach" / "_edition.py"
        spec = importlib.util.spec_from_file_location("_edition", source)
        edition = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(edition)
        edition.write_edition(ROOT / "notebooks", Path(self.build_lib) / "lessonlib" / "lessons")


setup(cmdclass={"build_py": BuildWithLessons})
