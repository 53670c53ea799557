"""The small library the course asked for: the budget of benchmarks/size.py, held."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("size", ROOT / "benchmarks" / "size.py")
size = importlib.util.module_from_spec(spec)
spec.loader.exec_module(size)


def test_lessonlib_stays_within_its_budget():
    now = size.measure(size.sources(None))
    assert now["total"] <= size.BUDGET["lines"], f"lessonlib/ has {now['total']} non-blank lines"
    assert now["core"] <= size.BUDGET["core"], f"the paper's core has {now['core']} lines"
    assert now["public"] <= size.BUDGET["public"], f"{now['public']} public names"
    assert not now["long"], f"functions or classes over the limit: {now['long']}"


def test_the_counter_counts():
    text = "def f():\n\n    return 1\n\nclass _C:\n    pass\nX = 1\n_y = 2\n"
    assert size.public_names(text) == ["f", "X"]
    assert size.measure({"lessonlib/a.py": text})["lines"]["lessonlib/a.py"] == 6
    long = "def g():\n" + "    x = 1\n" * 90
    assert size.long_definitions("lessonlib/b.py", long) == [("lessonlib/b.py:1 g", 91)]
