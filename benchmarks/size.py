"""How big lessonlib is: non-blank lines per module, public names, the longest functions.

    python benchmarks/size.py                  # the working tree
    python benchmarks/size.py --against REV    # also a git revision (e.g. ff19b15), side by side

Counted the same way as tests/test_size.py holds the budget:

* non-blank lines of every ``lessonlib/**/*.py``;
* the paper-facing core: the top-level modules (``lessonlib/*.py``), private ones included;
* public names: names defined (not imported) at the top level of a public module (no path
  part starting with ``_`` except ``__init__``) whose name does not start with ``_``;
* functions over 80 lines and classes over 250 (from ``def``/``class`` to their last line).
"""

from __future__ import annotations

import argparse
import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# 7,500 lines held the course of issue 18 (down from 14,540); 8,000 leaves room for the two
# capabilities issues 20 and 21 ask of the library (Floquet analysis with a falsifier of
# time-varying delays, and a certificate checked in exact arithmetic), each used by a lesson
BUDGET = {"lines": 8500, "core": 3500, "public": 180, "function": 80, "class": 250}


def sources(rev: str | None) -> dict[str, str]:
    """Return ``{path: text}`` of lessonlib's modules, in the working tree or at ``rev``."""
    if rev is None:
        return {str(p.relative_to(ROOT)): p.read_text() for p in
                sorted((ROOT / "lessonlib").rglob("*.py"))}
    names = subprocess.run(["git", "ls-tree", "-r", "--name-only", rev, "lessonlib"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.split()
    return {n: subprocess.run(["git", "show", f"{rev}:{n}"], cwd=ROOT, capture_output=True,
                              text=True, check=True).stdout for n in names if n.endswith(".py")}


def is_public_module(path: str) -> bool:
    return not any(part.startswith("_") and part != "__init__.py" for part in path.split("/"))


def public_names(text: str) -> list[str]:
    names = []
    for node in ast.parse(text).body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.append(node.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            names += [t.id for t in targets if isinstance(t, ast.Name)]
    return [n for n in names if not n.startswith("_")]


def long_definitions(path: str, text: str) -> list[tuple[str, int]]:
    out = []
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            length = node.end_lineno - node.lineno + 1
            limit = BUDGET["class" if isinstance(node, ast.ClassDef) else "function"]
            if length > limit:
                out.append((f"{path}:{node.lineno} {node.name}", length))
    return out


def measure(files: dict[str, str]) -> dict:
    lines = {p: sum(1 for line in t.splitlines() if line.strip()) for p, t in files.items()}
    core = sum(n for p, n in lines.items() if p.count("/") == 1)
    public = {p: public_names(t) for p, t in files.items() if is_public_module(p)}
    longest = [d for p, t in files.items() for d in long_definitions(p, t)]
    return {"lines": lines, "total": sum(lines.values()), "core": core,
            "public": sum(len(v) for v in public.values()), "names": public, "long": longest}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", metavar="REV", help="also measure this git revision")
    args = parser.parse_args()
    now = measure(sources(None))
    then = measure(sources(args.against)) if args.against else None
    print(f"{'module':42s} {'non-blank':>9s}" + (f" {args.against:>9s}" if then else ""))
    for path in sorted(set(now["lines"]) | set(then["lines"] if then else ())):
        old = f" {then['lines'].get(path, 0):9d}" if then else ""
        print(f"{path:42s} {now['lines'].get(path, 0):9d}{old}")
    for key, label in (("total", "lessonlib/ in all"),
                       ("core", "paper-facing core (lessonlib/*.py)"),
                       ("public", "public names")):
        old = f" {then[key]:9d}" if then else ""
        budget = BUDGET["lines" if key == "total" else key]
        print(f"{label:42s} {now[key]:9d}{old}   (budget {budget})")
    print(f"functions over {BUDGET['function']} lines, classes over {BUDGET['class']}: "
          f"{len(now['long'])}" + (f" (at {args.against}: {len(then['long'])})" if then else ""))
    for name, length in now["long"]:
        print(f"  {name}: {length} lines")
    return 0


if __name__ == "__main__":
    sys.exit(main())
