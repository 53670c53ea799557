"""Benchmark of the Theorem 1 engine (``lessonlib.lmi``); prints tables of measured figures.

    python benchmarks/lmi.py            # everything (several minutes on two cores)
    python benchmarks/lmi.py --quick    # the 3-agent figures and N = 3, 5 only

Targets: one check on the 3-agent example within 1.5x Clarabel's own solve time for the kron
structure and 1.2x for the full one; ``max_delay`` and a 32-ray region no slower than the
reference commit (``--reference``, default the commit before the cvxpy formulation, timed in
the same run); the kron structure at N = 10 giving a ``max_delay`` in under 30 s and 1 GB. Scaling
cases run one per subprocess (so peak memory is the case's own) with a time limit.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import _reference

FAMILIES = ("ring", "ring+chords", "star")
"""Graphs of the scaling table: directed ring (agent i listens to i+1), the ring with chords
i -> i + N//2 for even i, and the leader star (every agent listens to agent 1)."""


def family_system(family: str, N: int):
    """Return the benchmark system on ``N`` agents of a graph family (:data:`FAMILIES`).

    The gain is ``lqr_consensus_gain`` with the smallest real part of the nonzero Laplacian
    eigenvalues, which makes every mode ``A - lambda_i BK`` Hurwitz (LQR gain margin).
    """
    from lessonlib import MultiAgentSystem, examples, graphs

    if family == "star":
        adj = graphs.star(N)
    else:
        adj = graphs.directed_ring(N)
        if family == "ring+chords":
            for i in range(0, N, 2):
                j = (i + N // 2) % N
                if j != i:
                    adj[i, j] = 1.0
    lam = graphs.laplacian_spectrum(adj)[1:]
    K = examples.lqr_consensus_gain(examples.A_PAPER, examples.B_PAPER, float(np.min(lam.real)))
    return MultiAgentSystem(examples.A_PAPER, examples.B_PAPER, K, adj)


def case(N: int, family: str, structure: str, variant: str, search: bool) -> dict:
    """Run one scaling case in this process and return its figures."""
    from lessonlib import lmi

    s = family_system(family, N)
    t0 = time.perf_counter()
    problem = lmi.Theorem1(s, variant, structure)
    compile_time = time.perf_counter() - t0
    times, solves, feas = [], [], []
    for scale in (1e-3, 2e-3, 4e-3):
        res = problem.check(np.full(s.r, scale), 0.1)
        times.append(res.total_time)
        solves.append(res.solve_time)
        feas.append(res.feasible)
    out = dict(N=N, r=s.r, size=problem.lmi_size, solved=problem.solved_size,
               vars=problem.n_variables,
               compile=compile_time, check=statistics.median(times),
               solve=statistics.median(solves), feasible=feas[0])
    if search:
        lmi._compiled.cache_clear()
        t0 = time.perf_counter()
        found = lmi.max_delay_search(s, 0.1, variant=variant, structure=structure, tol=1e-3)
        out |= dict(max_delay=found.alpha, search_time=time.perf_counter() - t0,
                    search_checks=found.checks)
    out["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return out


def run_case(args: list[str], timeout: float) -> dict | None:
    cmd = [sys.executable, __file__, "--case", *args]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=True)
    except subprocess.TimeoutExpired:
        return None
    except subprocess.CalledProcessError as exc:
        raise SystemExit(f"case {args} failed:\n{exc.stderr}") from exc
    return json.loads(done.stdout.strip().splitlines()[-1])


def three_agent(repeats: str) -> list[dict]:
    """Figures of the 3-agent example per form (runs in either commit: the API is the same)."""
    from lessonlib import examples, lmi

    ex = examples.repaired()
    rows = []
    for variant in ("paper", "sound"):
        for structure in ("kron", "full"):
            problem = lmi.compiled(ex.system, variant, structure)
            res = [problem.check(0.1, ex.mu) for _ in range(int(repeats))]
            t0 = time.perf_counter()
            alpha = lmi.max_delay(ex.system, ex.mu, variant=variant, structure=structure)
            t_search = time.perf_counter() - t0
            t0 = time.perf_counter()
            lmi.region(ex.system, ex.mu, 0, 1, n_rays=32, variant=variant, structure=structure)
            rows.append(dict(variant=variant, structure=structure,
                             solve=statistics.median(r.solve_time for r in res),
                             total=statistics.median(r.total_time for r in res),
                             max_delay=alpha, search=t_search,
                             region=time.perf_counter() - t0))
    return rows


def three_agent_figures(repeats: int, reference: str | None) -> None:
    """Print the 3-agent table; with ``reference``, that commit's times beside ours."""
    from lessonlib import examples

    print(f"3-agent example (repaired gain, mu = {examples.repaired().mu}); medians of "
          f"{repeats} checks at taubar = 0.1 (uniform)")
    new = _reference.run(None, Path(__file__), "three_agent", str(repeats))
    old = None
    if reference:
        with _reference.checkout(reference) as tree:
            old = _reference.run(tree, Path(__file__), "three_agent", str(repeats))
    head = (f"{'variant':8} {'structure':9} {'Clarabel':>9} {'total':>9} {'ratio':>6} "
            f"{'max_delay':>10} {'time':>7} {'region32':>9}")
    if old:
        head += f" | {reference}: {'total':>8} {'max_delay':>9} {'region32':>9}  time ratios"
    print(head)
    for i, row in enumerate(new):
        line = (f"{row['variant']:8} {row['structure']:9} {row['solve'] * 1e3:7.1f}ms "
                f"{row['total'] * 1e3:7.1f}ms {row['total'] / row['solve']:6.2f} "
                f"{row['max_delay']:10.4f} {row['search']:6.2f}s {row['region']:8.2f}s")
        if old:
            o = old[i]
            line += (f" | {'':>{len(reference) + 1}} {o['total'] * 1e3:6.1f}ms {o['search']:8.2f}s "
                     f"{o['region']:8.2f}s  max_delay {row['search'] / o['search']:.2f}x, "
                     f"region {row['region'] / o['region']:.2f}x")
        print(line)
    print("targets: total <= 1.5 x Clarabel (kron), 1.2 x (full); max_delay and region no "
          f"slower than {reference or 'the reference'} (ratios <= 1)\n")


def scaling(sizes: list[int], timeout: float, search_at: set[int]) -> None:
    print(f"Scaling (paper variant, mu = 0.1): {', '.join(FAMILIES)} (see FAMILIES); one "
          f"subprocess per case, limit {timeout:.0f} s; max_delay 0 means nothing certified")
    print(f"{'graph':12} {'N':>3} {'r':>3} {'structure':9} {'LMI/solved':>10} {'vars':>6} "
          f"{'check':>9} {'Clarabel':>9} {'peak MB':>8} {'max_delay':>10} {'search':>8}")
    for name in FAMILIES:
        for structure in ("kron", "full"):
            for N in sizes:
                search = structure == "kron" and N in search_at
                args = [str(N), name, structure, "paper", str(int(search))]
                out = run_case(args, timeout)
                if out is None:
                    print(f"{name:12} {N:3d} {'':>3} {structure:9} over the {timeout:.0f} s "
                          "limit: skipped larger N for this structure")
                    break
                extra = (f"{out['max_delay']:10.4f} {out['search_time']:7.1f}s"
                         if search else f"{'':>10} {'':>8}")
                size = f"{out['size']}/{out['solved']}"
                print(f"{name:12} {N:3d} {out['r']:3d} {structure:9} {size:>10} "
                      f"{out['vars']:6d} {out['check']:8.3f}s {out['solve']:8.3f}s "
                      f"{out['peak_mb']:8.0f} {extra}", flush=True)
    print("target: kron structure at N = 10 gives max_delay in < 30 s and < 1 GB (the rings: "
          "I kron X certifies nothing there, so the search stops after one solve; the star "
          "is a real search)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="small cases only")
    parser.add_argument("--timeout", type=float, default=120.0, help="seconds per case")
    parser.add_argument("--reference", default=_reference.BASELINE,
                        help="commit to time side by side (default %(default)s; '' for none)")
    parser.add_argument("--case", nargs=5, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case:
        N, family, structure, variant, search = args.case
        print(json.dumps(case(int(N), family, structure, variant, bool(int(search)))))
        return
    three_agent_figures(5 if args.quick else 20, args.reference or None)
    if args.quick:
        scaling([3, 5], args.timeout, {5})
    else:
        scaling([3, 5, 8, 10, 12], args.timeout, {10})


if __name__ == "__main__":
    main()
