"""One citation style: the paper's printed equation numbers, never its LaTeX labels.

docs/theory.md's appendix maps every LaTeX label of the paper to the number the compiled
paper prints (it was derived from the LaTeX source); these tests hold the library, the
lessons and the docs to it, and check that key objects cite the equation they implement.
"""

import re
import subprocess
from pathlib import Path

import oracles
import pytest

import lessonlib as ll

ROOT = Path(__file__).resolve().parents[1]
APPENDIX = (ROOT / "docs" / "theory.md").read_text().split("## Appendix", 1)[1]
LABELS = dict(re.findall(r"^\| `(\w+)` \| \((\d+)\) \|", APPENDIX, flags=re.M))
LAST = max(int(n) for n in re.findall(r"^\| [^|]+ \| \((\d+)\) \|", APPENDIX, flags=re.M))


def user_facing_files() -> list[Path]:
    listing = subprocess.run(["git", "ls-files", "lessonlib", "lessons", "docs", "README.md"],
                             cwd=ROOT, capture_output=True, text=True, check=True).stdout
    return [ROOT / f for f in listing.split() if f.endswith((".py", ".md"))]


def test_the_appendix_maps_the_labels():
    assert LABELS["lmi_delay"] == "8" and LABELS["z_dynamics"] == "7" and LAST == 24


@pytest.mark.parametrize("path", user_facing_files(), ids=lambda p: str(p.relative_to(ROOT)))
def test_no_latex_label_is_cited(path):
    text = path.read_text()
    if path.name == "theory.md":
        text = text.split("## Appendix", 1)[0]
    cited = [lab for lab in LABELS if re.search(rf"\(`{{0,2}}{lab}`{{0,2}}\)", text)]
    assert not cited, f"{path.name} cites LaTeX labels {cited}: use the printed numbers"


@pytest.mark.parametrize("path", user_facing_files(), ids=lambda p: str(p.relative_to(ROOT)))
def test_cited_equation_numbers_exist(path):
    numbers = [int(n) for n in re.findall(r"\beqs?\. \((\d+)\)", path.read_text(), flags=re.I)]
    assert all(1 <= n <= LAST for n in numbers), f"{path.name} cites {numbers}"


@pytest.mark.parametrize("obj, number", [
    (ll.MultiAgentSystem.global_system, 6),
    (ll.MultiAgentSystem.relative_system, 7),
    (oracles.agent_derivatives, 5),
    (ll.protocol, 4),
    (ll.lemma1.to_relative, 23),
    (ll.theorem1.model, 8),
    (ll.theorem1, 10),
    (ll.lmi, 20),
    (ll.graphs.paper_graph, 22),
])
def test_objects_cite_the_equation_they_implement(obj, number):
    doc = obj.__doc__ if not isinstance(obj, property) else obj.fget.__doc__
    doc = doc or (obj.func.__doc__ if hasattr(obj, "func") else "")
    assert f"({number})" in doc, f"{obj} should cite eq. ({number})"
