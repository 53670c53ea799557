"""The package's layers point down: maths never imports the teaching layer, nothing computes
at import time, and no two modules import each other (directly or around a cycle)."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "lessonlib"


def modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        name = ".".join(rel.parts)
        out[name.removesuffix(".__init__")] = path
    return out


def layer(module: str) -> str:
    """``teach`` (widgets, plots, exercises), ``beyond`` (past the paper and reporting exact
    limits: the gain design), ``exact``, ``engine`` (private) or ``paper`` (the paper-facing
    modules, with the LMI forms beyond Theorem 1 in ``hierarchy``: lmi checks every form)."""
    parts = module.split(".")
    if module == "lessonlib.__main__":  # the command line sits on top of everything
        return "teach"
    if module == "lessonlib.design":
        return "beyond"
    if len(parts) > 2 and parts[1] in ("teach", "exact", "_steps"):
        return {"_steps": "engine"}.get(parts[1], parts[1])
    return "paper"


def imported(module: str, path: Path) -> set[str]:
    """Every lessonlib module that ``module`` imports, at any depth of its code."""
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    tree = ast.parse(path.read_text())
    typing_only = {id(n) for node in ast.walk(tree) if isinstance(node, ast.If)
                   and ast.unparse(node.test).endswith("TYPE_CHECKING")
                   for n in ast.walk(node)}  # annotations only: not a dependency at run time
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not target.startswith("lessonlib"):
                continue
            found.add(target)
            found |= {f"{target}.{alias.name}" for alias in node.names}
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("lessonlib")}
    return found & set(modules()) - {module}


def graph() -> dict[str, set[str]]:
    mods = modules()
    return {m: {t for t in imported(m, p) if t != "lessonlib"} for m, p in mods.items()}


ALLOWED = {  # which layers each layer may import
    "paper": {"paper", "engine"},
    "engine": {"paper", "engine"},
    "exact": {"paper", "exact"},
    "beyond": {"paper", "exact", "beyond"},
    "teach": {"paper", "exact", "beyond", "teach", "engine"},
}


def test_layers_point_down():
    wrong = [(m, t) for m, targets in graph().items() for t in targets
             if layer(t) not in ALLOWED[layer(m)]]
    assert not wrong, f"imports against the layers (module -> imported): {wrong}"


def test_no_import_cycles():
    g = graph()
    state: dict[str, int] = {}
    cycle: list[str] = []

    def visit(m: str, stack: list[str]) -> bool:
        state[m] = 1
        for t in sorted(g.get(m, ())):
            if state.get(t) == 1:
                cycle.extend([*stack[stack.index(t):], t] if t in stack else [m, t])
                return True
            if t not in state and visit(t, [*stack, t]):
                return True
        state[m] = 2
        return False

    for m in sorted(g):
        if m not in state and visit(m, [m]):
            break
    assert not cycle, f"import cycle: {' -> '.join(cycle)}"


MATHS = sorted(m for m in modules() if layer(m) != "teach" and m != "lessonlib.__main__")


def test_maths_imports_neither_widgets_nor_plotting():
    code = ("import importlib, sys\n"
            f"for m in {MATHS!r}:\n"
            "    importlib.import_module(m)\n"
            "bad = sorted(n for n in ('ipywidgets', 'matplotlib', 'IPython') if n in sys.modules)\n"
            "print(','.join(bad))\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    assert done.stdout.strip() == "", f"maths modules pulled in {done.stdout.strip()}"


def test_nothing_computes_at_import_time():
    """Import every module (teaching layer included) with the expensive calls booby-trapped."""
    code = """
import importlib, sys
import numpy.linalg, scipy.linalg, clarabel
def trap(*args, **kwargs):
    raise RuntimeError("computed at import time")
for mod, names in ((numpy.linalg, ("eig", "eigvals", "eigh", "eigvalsh", "solve", "svd",
                                   "inv", "lstsq")),
                   (scipy.linalg, ("solve_continuous_are", "expm", "eig", "schur")),
                   (clarabel, ("DefaultSolver",))):
    for n in names:
        setattr(mod, n, trap)
import numpy
numpy.linalg.eig = trap
for m in MODULES:
    importlib.import_module(m)
print("ok")
""".replace("MODULES", repr(sorted(m for m in modules() if m != "lessonlib.__main__")))
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr[-2000:]


@pytest.mark.parametrize("module", ["lessonlib", "lessonlib.lmi", "lessonlib.simulation"])
def test_importing_a_paper_module_does_not_import_the_teaching_layer(module):
    code = f"import sys, {module}; print(any(m.startswith('lessonlib.teach') for m in sys.modules))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    assert done.stdout.strip() == "False"
