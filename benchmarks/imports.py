"""Import times and the headless report, each beside its reference, measured in one run.

    python benchmarks/imports.py [--repeats 5] [--reference b41156a]

Prints, as medians over fresh interpreters:
- ``import lessonlib`` beside ``import numpy, scipy.sparse`` (target: at most 1.2x);
- ``import lessonlib.lmi`` beside the import of its own dependencies, numpy, scipy.sparse,
  cvxpy and clarabel (target: at most 1.2x);
- ``python -m lessonlib reproduce`` here and at the reference commit (target: at least 3x
  faster), in the same run, so the machine's speed cancels out.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import _reference


def user_env(**extra: str) -> dict[str, str]:
    """This environment as a user's: bytecode caching on (``PYTHONDONTWRITEBYTECODE`` unset).

    With it set (as on some build machines) every run compiles lessonlib from source while
    the dependencies' ``.pyc`` files were written when pip installed them: measured here,
    ``import lessonlib.lmi`` 0.93-1.18 s with it against its dependencies' 0.84-0.88 s.
    """
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    return {**env, **extra}


def seconds(cmd: list[str], cwd: Path, repeats: int, env: dict | None = None) -> float:
    """Median wall time of ``cmd`` over ``repeats`` runs (each a fresh interpreter).

    One untimed run first writes the bytecode caches, as a user's first import does.
    """
    env = user_env() if env is None else env
    subprocess.run(cmd, cwd=cwd, check=True, capture_output=True, env=env)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(cmd, cwd=cwd, check=True, capture_output=True, env=env)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def python(statement: str) -> list[str]:
    return [sys.executable, "-c", statement]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--reference", default=_reference.BASELINE)
    args = parser.parse_args()
    root, n = _reference.ROOT, args.repeats
    rows = []
    base = seconds(python("import numpy, scipy.sparse"), root, n)
    ours = seconds(python("import lessonlib"), root, n)
    rows.append(("import lessonlib", ours, "numpy, scipy.sparse", base, 1.2))
    base = seconds(python("import numpy, scipy.sparse, cvxpy, clarabel"), root, n)
    ours = seconds(python("import lessonlib.lmi"), root, n)
    rows.append(("import lessonlib.lmi", ours, "its dependencies", base, 1.2))
    print(f"{'measured':26} {'time':>8}   {'reference':28} {'time':>8} {'ratio':>6} target")
    for name, t, ref, t_ref, target in rows:
        print(f"{name:26} {t:7.3f}s   {ref:28} {t_ref:7.3f}s {t / t_ref:6.2f} <= {target}")
    report = [sys.executable, "-m", "lessonlib", "reproduce"]
    ours = seconds(report, root, max(1, n // 2))
    with _reference.checkout(args.reference) as tree:
        env = user_env(PYTHONPATH=str(tree))
        old = seconds(report, tree, max(1, n // 2), env)
    label = f"{args.reference} (same run)"
    print(f"{'python -m lessonlib reproduce':26} {ours:7.3f}s   {label:28} "
          f"{old:7.3f}s {old / ours:6.2f}x faster, target >= 3")


if __name__ == "__main__":
    main()
