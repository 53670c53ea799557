"""The measured limits: for each public computation, the largest problem it accepts by default.

    nice python benchmarks/limits.py [--no-run] [--only TEXT]

Every costly computation estimates its cost first and refuses above the default limits
(``lessonlib._cost``: 60 s, 2 GB; ``allow_large=True`` lifts them). This script finds, for
a family of growing problems per computation, the largest size accepted by default (by
bisection on the size, asking only the estimate: nothing is computed while searching),
then runs the computation there once (in a forked child, so that a crash cannot take the
script down) and prints the estimate beside the measured time, as a table. A measured time
far above the estimate, or a crash, means the documented limit is wrong.
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np
from _child import CRASHED, TIMEOUT, in_child  # benchmarks/ is on sys.path when run
from lessonlib.exact import conservatism, crossings, regions, spectrum

import lessonlib as ll
from lessonlib import _cost, examples, graphs, hypotheses, lmi, simulation
from lessonlib._format import text_table


class Accepted(Exception):
    """Raised instead of running when the estimate is within the default limits."""

    def __init__(self, cost: _cost.Cost) -> None:
        super().__init__(cost.detail)
        self.cost = cost


def probe(call: Callable[[], object], target: str) -> _cost.Cost | None:
    """Return the estimate named ``target`` of ``call`` if accepted by default, else None.

    Estimates made on the way (the memory of the relative-state system, say) are checked
    as usual; the call stops at its own estimate, before its work.
    """
    real = _cost.Cost.check

    def check(self: _cost.Cost, allow_large: bool) -> None:
        if not allow_large and self.large:
            raise ValueError("refused: allow_large")
        if self.what == target:
            raise Accepted(self)

    _cost.Cost.check = check
    try:
        call()
    except Accepted as ok:
        return ok.cost
    except ValueError as exc:
        if "allow_large" in str(exc) or "No option lifts it" in str(exc):
            return None
        raise
    finally:
        _cost.Cost.check = real
    raise RuntimeError("the call made no estimate")


def largest(make: Callable[[float], Callable[[], object]], lo: float, hi: float,
            integer: bool, target: str) -> tuple[float, _cost.Cost] | None:
    """Largest size in ``[lo, hi]`` accepted by default (bisection; acceptance is monotone)."""
    first = probe(make(lo), target)
    if first is None:
        return None
    best, cost = lo, first
    top = probe(make(hi), target)
    if top is not None:
        return hi, top
    a, b = lo, hi
    while (b - a > 1) if integer else (b / a > 1.02):
        mid = (a + b) // 2 if integer else (a * b) ** 0.5
        c = probe(make(mid), target)
        if c is None:
            b = mid
        else:
            a, best, cost = mid, mid, c
    return best, cost


def timed(call: Callable[[], object], timeout: float) -> str:
    """Run ``call`` in a forked child; return its time, or how it ended."""
    def work() -> str:
        start = time.perf_counter()
        try:
            call()
        except BaseException as exc:
            return f"{type(exc).__name__}: {str(exc)[:60]}"
        return f"{time.perf_counter() - start:.3g} s"

    out = in_child(work, timeout, 16 * 2**30)
    if out == TIMEOUT:
        return f"over {timeout:g} s"
    return "crashed (the process died)" if out == CRASHED else out


def ring(N: int, n: int = 2) -> ll.MultiAgentSystem:
    A = -np.eye(n) + np.diag(np.ones(n - 1), 1)
    return ll.MultiAgentSystem(A, np.eye(n), 0.3 * np.eye(n), graphs.ring(int(N)))


#: The estimate that decides each family, when it is not named like the computation.
TARGETS = {
    ("delay_margin", "directed ring, N agents, uniform ray (per mode)"): "uniform_delay_margin",
    ("delay_margin", "directed ring, N agents, non-uniform ray"): "ray_crossings",
    ("lmi.max_delay (sound/kron)", "directed ring, N agents"): "max_delay",
    ("lmi.max_delay (sound/full)", "directed ring, N agents"): "max_delay",
    ("lmi.region (sound/kron)", "repaired example, rays"): "region",
}


def families() -> list[tuple[str, str, Callable[[float], Callable[[], object]], float, float,
                             bool]]:
    """(computation, family and size, make(size) -> call, low, high, integer sizes)."""
    rep = examples.repaired()
    s, mu, x0 = rep.system, rep.mu, np.array(examples.X0)
    out = [
        ("simulate", "repaired example, t_end", lambda T: lambda: simulation.simulate(
            s, [0.1] * 3, x0, T), 10.0, 1e6, False),
        ("simulate", "directed ring, N agents (t_end 20)", lambda N: lambda: simulation.simulate(
            ring(N), [0.1] * int(N), np.ones((int(N), 2)), 20.0), 3, 20000, True),
        ("characteristic_roots", "directed ring, N agents (tau 0.1)",
         lambda N: lambda: spectrum.characteristic_roots(ring(N), 0.1, 1), 3, 400, True),
        ("characteristic_roots", "repaired example, uniform tau",
         lambda T: lambda: spectrum.characteristic_roots(s, T, 1), 0.1, 1e4, False),
        ("delay_margin", "directed ring, N agents, uniform ray (per mode)",
         lambda N: lambda: spectrum.delay_margin(ring(N)), 3, 5000, True),
        ("delay_margin", "directed ring, N agents, non-uniform ray",
         lambda N: lambda: spectrum.delay_margin(ring(N), np.linspace(1, 2, int(N))), 3, 400,
         True),
        ("stable_region", "repaired example, n x n grid",
         lambda n: lambda: spectrum.stable_region(s, np.linspace(0, 0.5, int(n)),
                                                  np.linspace(0, 0.5, int(n))), 2, 400, True),
        ("worst_in_box", "repaired example, points per delay",
         lambda p: lambda: conservatism.worst_in_box(s, [0.2] * 3, int(p)), 2, 100, True),
        ("hypotheses.report", "directed ring, N agents",
         lambda N: lambda: hypotheses.report(ring(N)), 3, 20000, True),
    ]
    for v, st in lmi.theorem1.FORMS:
        out.append((f"lmi.check ({v}/{st})", "directed ring, N agents",
                    lambda N, v=v, st=st: lambda: lmi.check(ring(N), 0.05, 0.5, v, st), 3, 200,
                    True))
    for v, st in (("sound", "kron"), ("sound", "full")):
        out.append((f"lmi.max_delay ({v}/{st})", "directed ring, N agents",
                    lambda N, v=v, st=st: lambda: lmi.max_delay(ring(N), 0.5, variant=v,
                                                                structure=st), 3, 200, True))
    out += [
        ("lmi.region (sound/kron)", "repaired example, rays",
         lambda k: lambda: lmi.region(s, mu, n_rays=int(k), variant="sound"), 2, 2000, True),
        ("compare (every form)", "directed ring, N agents, uniform ray",
         lambda N: lambda: conservatism.compare(ring(N), mu=0.5), 3, 200, True),
        ("slice_regions (every form)", "repaired example, rays",
         lambda k: lambda: regions.slice_regions(s, 0.5, n_rays=int(k)), 2, 2000, True),
        ("ray_crossings", "directed ring, N agents, non-uniform ray",
         lambda N: lambda: crossings.ray_crossings(ring(N), np.linspace(1, 2, int(N))), 3, 400,
         True),
    ]
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-run", action="store_true", help="only find the limits")
    parser.add_argument("--only", default="", help="only computations containing this")
    args = parser.parse_args()
    rows = []
    for what, family, make, lo, hi, integer in families():
        if args.only and args.only not in what:
            continue
        found = largest(make, lo, hi, integer, TARGETS.get((what, family), what.split(" ")[0]))
        if found is None:
            rows.append([what, family, "none", "-", "-"])
            print(rows[-1], flush=True)
            continue
        size, cost = found
        label = f"{int(size)}" if integer else f"{size:.3g}"
        if size >= hi:
            label += " (search end)"
        measured = "-" if args.no_run else timed(make(size), 4 * _cost.BUDGET)
        rows.append([what, family, label, _cost.duration(cost.seconds), measured])
        print(rows[-1], flush=True)
    print()
    print(f"Default limits: {_cost.duration(_cost.BUDGET)} and {_cost.size(_cost.MEMORY_BUDGET)} "
          "estimated (lessonlib._cost); allow_large=True lifts them.")
    print(text_table(["computation", "family, size", "largest accepted", "estimate",
                      "measured"], rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
