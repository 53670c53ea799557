"""Benchmark of the LMI engine (``lessonlib.lmi``), every form; prints tables of measured figures.

    python benchmarks/lmi.py                    # checks, max_delay, bounds (about 10 minutes)
    python benchmarks/lmi.py --quick            # fewer repeats, no bounds tables
    python benchmarks/lmi.py --slow             # also Wirtinger N=1 / full (a minute per check)
    python benchmarks/lmi.py --old TREE         # max_delay beside a checkout of an older commit
    python benchmarks/lmi.py --scaling          # Theorem 1 on rings and stars of 3..12 agents

Forms are objects: Theorem 1's ``"paper"``/``"sound"``, ``Wirtinger(N)``, ``Legendre(N)``
(``lessonlib.beyond.hierarchy``). Tables:

1. one check per form on the 3-agent example: the LMIs, the engine's cost estimate
   (``lmi._check_seconds``), Clarabel's own ``solve_time``, the whole check and their ratio
   (target: whole / solve_time <= 1.5);
2. Clarabel's clique merge: the default ``clique_graph`` against ``parent_child`` and no
   decomposition, the same checks (``tests/fixtures/clarabel_chordal_panic.py``);
3. ``max_delay`` per form (engines compiled, median of repeats), with ``--old TREE`` the same
   searches by the lessonlib of ``TREE`` (its API: ``variant="legendre", order=N``) in a
   subprocess; Legendre N=2/kron against paper/kron (target <= 10x) and ``climb``;
4. certified bounds beside the published values and the exact limits.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import _reference

#: Exact limits (the characteristic roots; ``lessonlib.exact`` at ff19b15): the single-delay
#: benchmark's constant-delay margin and ``examples.repaired()``'s uniform limit.
BENCH_EXACT, REPAIRED_EXACT = 6.172581, 0.368868


def forms(slow: bool = False) -> list[tuple[object, str, bool]]:
    """``(variant, structure, time-varying)`` of the tables: Theorem 1, then the hierarchy."""
    from lessonlib.beyond.hierarchy import Legendre, Wirtinger

    out = [(v, st, True) for v in ("paper", "sound") for st in ("kron", "full")]
    out += [(Wirtinger(N), st, True) for N in (0, 1) for st in ("kron", "full")
            if slow or (N, st) != (1, "full")]
    return out + [(Legendre(N), st, False) for st in ("kron", "full") for N in (0, 1, 2, 3)]


def checks_table(repeats: int, slow: bool) -> None:
    from lessonlib import examples, lmi

    ex = examples.repaired()
    print(f"1. One check on the 3-agent example (repaired gain), taubar = 0.1, mu = {ex.mu} "
          f"(Theorem 1, Wirtinger) or 0 (Legendre): medians of {repeats} (fewer when slow)")
    print(f"{'form':22} {'LMIs x side':>12} {'unknowns':>8} {'estimate':>9} {'compile':>8} "
          f"{'Clarabel':>9} {'whole':>9} {'ratio':>6}")
    for variant, structure, varying in forms(slow):
        mu = ex.mu if varying else 0.0
        sides, unknowns = lmi.as_form(variant).sizes(ex.system, structure)
        t0 = time.perf_counter()
        engine = lmi.Engine(ex.system, variant, structure)
        first = engine.check(0.1, mu)  # cvxpy compiles the problem at its first solve
        compile_ = time.perf_counter() - t0 - first.solve_time
        n = repeats if first.total_time < 1 else 3 if first.total_time < 5 else 1
        res = [engine.check(0.1, mu) for _ in range(n)]
        solve = statistics.median(r.solve_time for r in res)
        whole = statistics.median(r.total_time for r in res)
        ratio = statistics.median(r.total_time / r.solve_time for r in res)
        n_lmi = sum(1 for m in sides if m == max(sides))
        print(f"{engine.name:22} {f'{n_lmi} x {max(sides)}':>12} {unknowns:8d} "
              f"{lmi._check_seconds(ex.system, engine.form, structure)[0]:8.3f}s "
              f"{compile_:7.2f}s {solve * 1e3:7.1f}ms {whole * 1e3:7.1f}ms {ratio:6.2f}",
              flush=True)
    print("estimate: lmi._check_seconds, what the guard uses; ratio: median of whole / "
          "solve_time (target <= 1.5)\n")


def merge_table(repeats: int) -> None:
    import cvxpy as cp

    from lessonlib import examples, lmi
    from lessonlib.beyond.hierarchy import Legendre, Wirtinger

    ex = examples.repaired()
    cases = [("paper", "kron", ex.mu), ("sound", "full", ex.mu), (Wirtinger(1), "kron", 0.0),
             (Legendre(2), "kron", 0.0), (Legendre(1), "full", 0.0)]
    merges = {"clique_graph": {}, "parent_child": {"chordal_decomposition_merge_method":
                                                   "parent_child"},
              "off": {"chordal_decomposition_enable": False}}
    print(f"2. Clarabel's chordal decomposition, the same checks: Clarabel's solve_time, median "
          f"of {repeats}")
    print(f"{'form':22} " + " ".join(f"{m:>13}" for m in merges))
    for variant, structure, mu in cases:
        engine = lmi.compiled(ex.system, variant, structure)
        engine.model.set_bounds(*engine.bounds(0.1, mu))
        cells = []
        for extra in merges.values():
            times = []
            for _ in range(repeats if engine.seconds < 0.1 else 1):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    engine.problem.solve(solver=cp.CLARABEL, **lmi._SOLVER_OPTIONS, **extra)
                times.append(engine.problem.solver_stats.solve_time)
            cells.append(f"{statistics.median(times) * 1e3:11.1f}ms")
        print(f"{engine.name:22} " + " ".join(cells), flush=True)
    print()


#: (label, new API variant, old API keywords) of the max_delay table.
SEARCHES = [("paper/kron", "paper", "kron", {"variant": "paper"}),
            ("sound/kron", "sound", "kron", {"variant": "sound"}),
            ("paper/full", "paper", "full", {"variant": "paper", "structure": "full"}),
            ("sound/full", "sound", "full", {"variant": "sound", "structure": "full"}),
            ("wirtinger N=0/kron", ("W", 0), "kron", {"variant": "wirtinger", "order": 0}),
            ("legendre N=1/kron", ("L", 1), "kron", {"variant": "legendre", "order": 1}),
            ("legendre N=2/kron", ("L", 2), "kron", {"variant": "legendre", "order": 2}),
            ("legendre N=1/full", ("L", 1), "full", {"variant": "legendre", "order": 1,
                                                     "structure": "full"})]


def new_max_delay(repeats: str) -> list[dict]:
    """Median ``max_delay`` per search of :data:`SEARCHES` (this lessonlib; mu = 0)."""
    from lessonlib import examples, lmi
    from lessonlib.beyond.hierarchy import Legendre, Wirtinger, climb

    s = examples.repaired().system
    rows = []
    for label, variant, structure, _ in SEARCHES:
        if isinstance(variant, tuple):
            variant = (Wirtinger if variant[0] == "W" else Legendre)(variant[1])
        runs = [("max_delay", lambda v=variant, st=structure: lmi.max_delay(s, 0.0, None, v, st))]
        if isinstance(variant, Legendre):
            runs.append(("climb", lambda v=variant, st=structure: climb(s, v, None, st)))
            for N in range(variant.order):  # compiled beforehand, as the main engine
                lmi.compiled(s, Legendre(N), structure).check(0.1, 0.0)
        lmi.compiled(s, variant, structure).check(0.1, 0.0)
        for how, run in runs:
            times = []
            for _ in range(int(repeats)):
                t0 = time.perf_counter()
                found = run()
                times.append(time.perf_counter() - t0)
            rows.append(dict(label=f"{label} ({how})", bound=float(found), checks=found.checks,
                             time=statistics.median(times)))
    return rows


def old_max_delay(repeats: str) -> list[dict]:
    """The same searches with an older lessonlib (``variant="legendre", order=N``; run in it)."""
    from lessonlib import examples, lmi

    s = examples.repaired().system
    rows = []
    for label, _, _, kw in SEARCHES:
        order = kw.get("order")
        structure = kw.get("structure", "kron")
        engines = [lmi.compiled(s, kw["variant"], structure, order=o) for o in
                   ([order] if kw["variant"] != "legendre" else range(order + 1))]
        for e in engines:
            e.check(0.1, 0.0)
        times = []
        for _ in range(int(repeats)):
            for e in engines:
                e.forget()  # its searches are remembered per engine
            t0 = time.perf_counter()
            found = lmi.max_delay(s, 0.0, **kw)
            times.append(time.perf_counter() - t0)
        rows.append(dict(label=label, bound=float(found), time=statistics.median(times)))
    return rows


def max_delay_table(repeats: int, old_tree: str | None) -> None:
    print(f"3. max_delay on the 3-agent example, mu = 0, uniform ray, tol 1e-3 (engines "
          f"compiled; median of {repeats})" + (f"; old: {old_tree}" if old_tree else ""))
    new = _reference.run(None, Path(__file__), "new_max_delay", str(repeats))
    old = ({r["label"]: r for r in _reference.run(Path(old_tree), Path(__file__),
                                                  "old_max_delay", str(repeats))}
           if old_tree else {})
    print(f"{'search':30} {'bound':>8} {'checks':>6} {'time':>8}" +
          (f" | {'old bound':>9} {'old time':>8} {'new/old':>7}" if old else ""))
    times = {}
    for row in new:
        times[row["label"]] = row["time"]
        line = f"{row['label']:30} {row['bound']:8.4f} {row['checks']:6d} {row['time']:7.3f}s"
        o = old.get(row["label"].removesuffix(" (max_delay)"))
        if o and row["label"].endswith("(max_delay)"):
            line += f" | {o['bound']:9.4f} {o['time']:7.3f}s {row['time'] / o['time']:7.2f}"
        print(line, flush=True)
    paper = times["paper/kron (max_delay)"]
    for how in ("max_delay", "climb"):
        print(f"legendre N=2/kron ({how}) / paper/kron: "
              f"{times[f'legendre N=2/kron ({how})'] / paper:.1f}x (target <= 10x)")
    print("(old: lessonlib.lmi.max_delay of that tree, whose Bessel-Legendre searches climb "
          "from the order below)\n")


def benchmark_system():
    """The single-delay benchmark x' = A x + A_d x(t - tau) as two agents (B = I, K = -A_d)."""
    from lessonlib import MultiAgentSystem, graphs

    A = np.array([[-2.0, 0.0], [0.0, -0.9]])
    Ad = np.array([[-1.0, 0.0], [-1.0, -1.0]])
    return MultiAgentSystem(A, np.eye(2), -Ad, graphs.path(2))


def bounds_tables(slow: bool) -> None:
    from lessonlib import examples, lmi
    from lessonlib.beyond.hierarchy import Legendre, Wirtinger, climb

    s = benchmark_system()
    print(f"4. Single-delay benchmark: exact constant-delay margin {BENCH_EXACT}; tol 1e-4")
    jensen = "4.47 (Fridman & Shaked 2002)"
    rows = [("sound", mu, p) for mu, p in ((0.0, jensen), (0.1, "3.604 (Wu et al. 2004)"),
                                           (0.5, "2.008 (Wu et al. 2004)"),
                                           (0.9, "1.180 (Wu et al. 2004)"))]
    rows += [(Legendre(0, "point"), 0.0, jensen),
             (Legendre(1, "point"), 0.0, "6.059 (Seuret & Gouaisbaut 2013)")]
    rows += [(Legendre(N, c), 0.0, "-") for c in ("point", "segment") for N in (2, 3, 4)]
    rows += [(Wirtinger(N), mu, "at least Wu et al. 2004" if mu else jensen if N == 0 else "-")
             for N in (0, 1) for mu in (0.0, 0.1, 0.5, 0.9)]
    for variant, mu, published in rows:
        h = lmi.max_delay(s, mu, variant=variant, tol=1e-4, alpha_max=20.0)
        print(f"  {lmi.as_form(variant).name:22} mu {mu:3.1f} {h:8.4f} "
              f"{100 * h / BENCH_EXACT:7.2f}%  published {published}", flush=True)
    ex = examples.repaired().system
    print(f"\nexamples.repaired(), mu = 0, uniform ray, tol 1e-3: exact {REPAIRED_EXACT}")
    for variant in ("paper", "sound", Wirtinger(0), Wirtinger(1), *map(Legendre, range(4))):
        cells = []
        for structure in ("kron", "full"):
            if variant == Wirtinger(1) and structure == "full" and not slow:
                cells.append("(--slow)")
                continue
            t0 = time.perf_counter()
            h = (climb(ex, variant, None, structure) if isinstance(variant, Legendre)
                 else lmi.max_delay(ex, 0.0, None, variant, structure))
            wall = time.perf_counter() - t0
            cells.append(f"{h:7.4f} {100 * h / REPAIRED_EXACT:5.1f}% {wall:5.1f}s")
        print(f"  {lmi.as_form(variant).name:16} kron {cells[0]:22} full {cells[1]}", flush=True)
    print()


def case(N: int, family: str, structure: str) -> dict:
    """One Theorem 1 scaling case (paper variant, mu = 0.1) in this process."""
    from lessonlib import MultiAgentSystem, examples, graphs, lmi

    adj = graphs.star(N) if family == "star" else graphs.ring(N)
    lam = graphs.laplacian_spectrum(adj)[1:]
    K = examples.lqr_consensus_gain(examples.A_PAPER, examples.B_PAPER, float(lam.real.min()))
    s = MultiAgentSystem(examples.A_PAPER, examples.B_PAPER, K, adj)
    t0 = time.perf_counter()
    engine = lmi.Engine(s, "paper", structure)
    res = [engine.check(np.full(s.r, 1e-3 * 2 ** i), 0.1) for i in range(3)]
    out = dict(N=N, r=s.r, compile=time.perf_counter() - t0 - sum(r.total_time for r in res),
               check=statistics.median(r.total_time for r in res),
               solve=statistics.median(r.solve_time for r in res))
    if structure == "kron":
        t0 = time.perf_counter()
        out["max_delay"] = float(lmi.max_delay(s, 0.1, variant="paper"))
        out["search"] = time.perf_counter() - t0
    out["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return out


def scaling(timeout: float) -> None:
    print("5. Scaling, Theorem 1 paper (mu = 0.1), one subprocess per case; target: kron at "
          "N = 10 gives max_delay in < 30 s and < 1 GB")
    for family in ("ring", "star"):
        for structure in ("kron", "full"):
            for N in (3, 5, 8, 10, 12):
                cmd = [sys.executable, __file__, "--case", str(N), family, structure]
                try:
                    done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                                          check=True)
                except subprocess.TimeoutExpired:
                    print(f"  {family} N={N} {structure}: over {timeout:.0f} s, larger N skipped")
                    break
                o = json.loads(done.stdout.strip().splitlines()[-1])
                extra = (f" max_delay {o['max_delay']:.4f} in {o['search']:.1f} s"
                         if "max_delay" in o else "")
                print(f"  {family:5} N={N:2d} r={o['r']:2d} {structure}: check {o['check']:.3f} s "
                      f"(Clarabel {o['solve']:.3f} s), peak {o['peak_mb']:.0f} MB{extra}",
                      flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="fewer repeats, no bounds")
    parser.add_argument("--slow", action="store_true", help="also Wirtinger N=1 / full")
    parser.add_argument("--old", metavar="TREE", help="a checkout of an older lessonlib")
    parser.add_argument("--scaling", action="store_true", help="Theorem 1 scaling cases")
    parser.add_argument("--timeout", type=float, default=120.0, help="seconds per case")
    parser.add_argument("--case", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case:
        print(json.dumps(case(int(args.case[0]), args.case[1], args.case[2])))
        return
    checks_table(3 if args.quick else 10, args.slow)
    merge_table(3 if args.quick else 5)
    max_delay_table(1 if args.quick else 3, args.old)
    if not args.quick:
        bounds_tables(args.slow)
    if args.scaling:
        scaling(args.timeout)


if __name__ == "__main__":
    main()
