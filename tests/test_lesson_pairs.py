"""Each lesson is one jupytext source in lessons/ paired with its notebook in notebooks/.

The pairing (``[tool.jupytext]`` in pyproject.toml) lets an author edit either the text
source or the notebook (JupyterLab with jupytext saves both); these tests fail when the two
drift apart, e.g. after an edit to one of them without ``jupytext --sync``.
"""

from pathlib import Path

import pytest

# the lessons extra has jupytext; the floors job installs the test extra alone
jupytext = pytest.importorskip("jupytext")

ROOT = Path(__file__).parents[1]
SOURCES = sorted((ROOT / "lessons").rglob("*.py"))
NOTEBOOKS = sorted(p for p in (ROOT / "notebooks").rglob("*.ipynb")
                   if ".ipynb_checkpoints" not in p.parts)


def pair_of(source: Path) -> Path:
    return ROOT / "notebooks" / source.relative_to(ROOT / "lessons").with_suffix(".ipynb")


def cells(notebook) -> list[tuple[str, str, tuple[str, ...]]]:
    return [(c.cell_type, c.source.strip(), tuple(c.metadata.get("tags", ())))
            for c in notebook.cells]


def test_every_notebook_has_a_source_and_back():
    assert {pair_of(s) for s in SOURCES} == set(NOTEBOOKS)


@pytest.mark.parametrize("source", SOURCES, ids=lambda p: str(p.relative_to(ROOT / "lessons")))
def test_the_pair_is_in_sync(source):
    text = jupytext.read(source)
    notebook = jupytext.read(pair_of(source))
    assert cells(text) == cells(notebook), (
        f"{source.name} and its notebook differ: run `jupytext --sync {source}`")


def test_the_pairing_is_configured_in_pyproject():
    config = jupytext.config.find_jupytext_configuration_file(str(ROOT / "notebooks"))
    assert config and Path(config).name == "pyproject.toml"
    loaded = jupytext.config.load_jupytext_configuration_file(config)
    assert "notebooks///ipynb,lessons///py:percent" in str(loaded.formats)
