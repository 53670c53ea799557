"""Benchmark of the LMI engine (``lessonlib.lmi``), every form; prints tables of measured figures.

    python benchmarks/lmi.py            # everything but the slowest forms (about 15 minutes)
    python benchmarks/lmi.py --slow     # also Wirtinger order 1 / full (minutes per check)
    python benchmarks/lmi.py --quick    # the 3-agent figures, the forms' checks, N = 3, 5 only

First a table of Clarabel's threads (its own choice against ``_conic.SOLVER_THREADS``).

Targets, Theorem 1: one check on the 3-agent example within 1.5x Clarabel's own solve time
for the kron structure and 1.2x for the full one; ``max_delay`` and a 32-ray region no slower
than the reference commit (``--reference``, default the commit before the cvxpy formulation,
timed in the same run); the kron structure at N = 10 giving a ``max_delay`` in under 30 s and
1 GB. Scaling cases run one per subprocess (so peak memory is the case's own) with a time limit.

Targets, the forms beyond the paper (``variant="wirtinger"``, ``"legendre"``): one 3-agent check
at most 1.5x Clarabel's own solve time; ``max_delay`` of Bessel-Legendre order 2 (kron) on the
3-agent example within 10x of the paper/kron ``max_delay``, measured in the same run. Then the
table of certified bounds per form and order beside the published values and the exact limit:
the single-delay benchmark and ``examples.repaired()`` (mu = 0, uniform, both structures).
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import time
from inspect import signature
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
            big = {"allow_large": True} if "allow_large" in signature(lmi.region).parameters else {}
            lmi.region(ex.system, ex.mu, 0, 1, n_rays=32, variant=variant, structure=structure,
                       **big)  # timed on purpose (the reference commit has no cost limits)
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


# ------------------------------------------------------------ the forms beyond the paper
#: (variant, structure, order) of the hierarchy, timed one check each on the 3-agent example.
HIERARCHY = ([("wirtinger", st, N) for N in (0, 1) for st in ("kron", "full")]
             + [("legendre", st, N) for st in ("kron", "full") for N in (0, 1, 2, 3)])
#: Forms whose one check takes minutes (8 corner LMIs of side 52 with full matrices): --slow.
SLOW = {("wirtinger", "full", 1)}


def hierarchy_checks(repeats: int, slow: bool) -> None:
    """One 3-agent check per form: LMI sizes, Clarabel's time, the whole check, the ratio."""
    from lessonlib import examples, lmi

    s = examples.repaired().system
    print(f"Forms beyond the paper, 3-agent example (repaired gain), mu = 0, taubar = 0.1: "
          f"medians of {repeats} checks (fewer for the slowest forms); Theorem 1 paper/kron "
          "for scale")
    print(f"{'form':20} {'LMIs x side':>12} {'scalars':>8} {'compile':>8} {'Clarabel':>10} "
          f"{'total':>10} {'overhead':>9} {'ratio':>6}")
    jobs = [("paper", "kron", None), *HIERARCHY]
    for variant, structure, order in jobs:
        name = lmi.form_name(variant, structure, order)
        if (variant, structure, order) in SLOW and not slow:
            print(f"{name:20} skipped: about 100 s per check here (run with --slow)")
            continue
        t0 = time.perf_counter()
        engine = lmi.Engine(s, variant, structure, order)
        compile_time = time.perf_counter() - t0
        first = engine.check(0.1, 0.0)
        n = repeats if first.total_time < 1.0 else (min(repeats, 3) if first.total_time < 5.0
                                                     else 1)
        res = [first] if n == 1 else [engine.check(0.1, 0.0) for _ in range(n)]
        solve = statistics.median(r.solve_time for r in res)
        total = statistics.median(r.total_time for r in res)
        overhead = statistics.median(r.total_time - r.solve_time for r in res)
        ratio = statistics.median(r.total_time / r.solve_time for r in res)
        sizes = f"{len(engine.lmi_sizes)} x {engine.solved_size}"
        print(f"{name:20} {sizes:>12} {engine.model.n_scalars:8d} {compile_time:7.2f}s "
              f"{solve * 1e3:8.1f}ms {total * 1e3:8.1f}ms {overhead * 1e3:7.2f}ms {ratio:6.2f}",
              flush=True)
    print("ratio: the median over the checks of (whole check) / (Clarabel's solve_time); "
          "target <= 1.5 for every form\n")


#: (name, system factory, form, taubar, mu) of the threads table: small to large checks.
THREAD_CASES = [
    ("paper/kron 3 agents", "repaired", {"variant": "paper"}, 0.1, (0.7, 0.8, 0.9)),
    ("paper/full 3 agents", "repaired", {"variant": "paper", "structure": "full"}, 0.1,
     (0.7, 0.8, 0.9)),
    ("sound/full 3 agents", "repaired", {"variant": "sound", "structure": "full"}, 0.1,
     (0.7, 0.8, 0.9)),
    ("legendre N=1/kron 3", "repaired", {"variant": "legendre", "order": 1}, 0.19, 0.0),
    ("legendre N=2/kron 3", "repaired", {"variant": "legendre", "order": 2}, 0.19, 0.0),
    ("legendre N=2/full 3", "repaired", {"variant": "legendre", "order": 2,
                                          "structure": "full"}, 0.19, 0.0),
    ("paper/kron ring 10", ("ring", 10), {"variant": "paper"}, 0.05, 0.0),
    ("paper/full ring 5", ("ring", 5), {"variant": "paper", "structure": "full"}, 0.05, 0.0),
]


def threads_table(rounds: int, quick: bool) -> None:
    """Clarabel with ``max_threads = 0`` (its choice) against ``_conic.SOLVER_THREADS``.

    The same engine solves the same checks alternately both ways, ``rounds`` times, so the
    ratio is measured side by side; medians per check.
    """
    from lessonlib import _conic, examples, lmi

    chosen = _conic.SOLVER_THREADS
    print(f"Clarabel threads: max_threads = 0 (Clarabel's choice) against {chosen} "
          f"(lessonlib._conic.SOLVER_THREADS), medians over {rounds} alternating rounds")
    cases = THREAD_CASES[:5] if quick else THREAD_CASES
    try:
        for name, which, form, taubar, mu in cases:
            system = (examples.repaired().system if which == "repaired"
                      else family_system(*which))
            engine = lmi.Engine(system, **form, allow_large=True)
            engine.check(taubar, mu)
            times: dict[int, list[float]] = {0: [], chosen: []}
            for _ in range(rounds):
                for threads in times:
                    _conic.SOLVER_THREADS = threads
                    t0 = time.perf_counter()
                    for i in range(3):
                        engine.check(taubar * (1 + 0.01 * i), mu)
                    times[threads].append((time.perf_counter() - t0) / 3)
            auto, own = (statistics.median(times[k]) for k in (0, chosen))
            print(f"  {name:22} {auto * 1e3:9.1f} ms  {own * 1e3:9.1f} ms  "
                  f"{auto / own:5.2f}x", flush=True)
    finally:
        _conic.SOLVER_THREADS = chosen
    print("  (ratio: time with Clarabel's choice / time with SOLVER_THREADS; > 1: ours is "
          "faster)\n")


def timed_max_delay(system, repeats: int, **form) -> tuple[float, float, int]:
    """Median wall time of ``lmi.max_delay`` (engines compiled, remembered searches forgotten)."""
    from lessonlib import lmi

    variant, order = form.get("variant", "paper"), form.get("order")
    engines = [lmi.compiled(system, variant, form.get("structure", "kron"), order=o)
               for o in ([order] if variant != "legendre" else range(order + 1))]
    for e in engines:
        e.check(0.1, 0.0)  # compiled: the search alone is timed
    times, alpha, checks = [], 0.0, 0
    for _ in range(repeats):
        for e in engines:
            e.forget()
        t0 = time.perf_counter()
        alpha = lmi.max_delay(system, 0.0, **form)
        times.append(time.perf_counter() - t0)
        checks = sum(e._searches[next(iter(e._searches))].checks for e in engines)
    return statistics.median(times), alpha, checks


def max_delay_ratio(repeats: int) -> None:
    """max_delay of Bessel-Legendre order 2 (kron) against paper/kron, same run, mu = 0."""
    from lessonlib import examples

    s = examples.repaired().system
    print(f"max_delay on the 3-agent example, mu = 0, uniform ray, tol 1e-3 (median of "
          f"{repeats}; engines compiled beforehand, searches not remembered between runs)")
    paper, a_paper, c_paper = timed_max_delay(s, repeats)
    bessel, a_bessel, c_bessel = timed_max_delay(s, repeats, variant="legendre", order=2)
    print(f"  paper/kron         {a_paper:.4f} in {paper:6.3f} s ({c_paper} checks)")
    print(f"  legendre N=2/kron  {a_bessel:.4f} in {bessel:6.3f} s ({c_bessel} checks over "
          f"orders 0, 1, 2: each order climbs from the one below)")
    print(f"  ratio {bessel / paper:.1f}x (target <= 10x)\n", flush=True)


def benchmark_system():
    """The single-delay benchmark x' = A x + A_d x(t - tau) as two agents (B = I, K = -A_d)."""
    from lessonlib import MultiAgentSystem, graphs

    A = np.array([[-2.0, 0.0], [0.0, -0.9]])
    Ad = np.array([[-1.0, 0.0], [-1.0, -1.0]])
    return MultiAgentSystem(A, np.eye(2), -Ad, graphs.directed_path(2))


def bounds_tables(slow: bool) -> None:
    """Certified bounds per form and order beside the published values and the exact limit."""
    from lessonlib.exact import spectrum
    from lessonlib.exact.crossings import uniform_delay_margin

    from lessonlib import examples, lmi

    s = benchmark_system()
    exact = float(spectrum.delay_margin(s))
    print("Single-delay benchmark x' = A x + A_d x(t - tau), A = [[-2, 0], [0, -0.9]], "
          f"A_d = [[-1, 0], [-1, -1]]: exact constant-delay margin {exact:.4f}; tol 1e-4")
    print(f"  {'form':28} {'mu':>4} {'bound':>8} {'% exact':>8}  published")
    jensen = "4.47 (Fridman & Shaked 2002; Wu, He, She & Liu 2004)"
    rows = [("paper", None, "segment", mu, p) for mu, p in
            ((0.0, jensen), (0.1, "3.604 (Wu et al. 2004)"), (0.5, "2.008 (Wu et al. 2004)"),
             (0.9, "1.180 (Wu et al. 2004)"))]
    rows += [("legendre", 0, "point", 0.0, jensen),
             ("legendre", 1, "point", 0.0, "6.059 (Seuret & Gouaisbaut 2013, as quoted)")]
    rows += [("legendre", N, "point", 0.0, "table of the 2015 paper not retrieved")
             for N in (2, 3, 4)]
    rows += [("legendre", N, "segment", 0.0, "-") for N in range(5)]
    rows += [("wirtinger", N, "segment", mu, "not retrieved" if N else
              ("4.47 (= Jensen)" if mu == 0 else "-"))
             for N in (0, 1) for mu in (0.0, 0.1, 0.5, 0.9)]
    for variant, order, certify, mu, published in rows:
        h = lmi.max_delay(s, mu, variant=variant, tol=1e-4, alpha_max=20.0, order=order,
                          certify=certify, allow_large=True, progress=_quiet)
        name = lmi.form_name(variant, "kron", order, certify).replace("/kron", "")
        print(f"  {name:28} {mu:4.1f} {h:8.4f} {100 * h / exact:7.2f}%  {published}",
              flush=True)
    ex = examples.repaired().system
    exact = float(uniform_delay_margin(ex)[0])
    print(f"\nexamples.repaired(), mu = 0, uniform ray, tol 1e-3: exact limit {exact:.4f} "
          "(per-mode crossings)")
    print(f"  {'form':14} {'order':>5} | {'kron':>7} {'%':>6} {'time':>7} | "
          f"{'full':>7} {'%':>6} {'time':>7}")
    jobs = [("paper", None), ("sound", None), ("wirtinger", 0), ("wirtinger", 1),
            *(("legendre", N) for N in range(4))]
    for variant, order in jobs:
        cells = []
        for structure in ("kron", "full"):
            if (variant, structure, order) in SLOW and not slow:
                cells.append(f"{'(--slow)':>7} {'':>6} {'':>7}")
                continue
            t0 = time.perf_counter()
            h = lmi.max_delay(ex, 0.0, variant=variant, structure=structure, order=order,
                              allow_large=True, progress=_quiet)
            wall = time.perf_counter() - t0
            cells.append(f"{h:7.4f} {100 * h / exact:5.1f}% {wall:6.1f}s")
        print(f"  {variant:14} {'-' if order is None else order:>5} | {cells[0]} | {cells[1]}",
              flush=True)
    print("  (time: the search of that order alone; a Bessel-Legendre order climbs from the "
          "order below, searched on the line above)\n")


def _quiet(fraction: float, text: str) -> None:
    """No progress lines inside a table (the table prints a row at a time)."""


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
    parser.add_argument("--slow", action="store_true",
                        help="also the forms that take minutes per check")
    parser.add_argument("--timeout", type=float, default=120.0, help="seconds per case")
    parser.add_argument("--reference", default=_reference.BASELINE,
                        help="commit to time side by side (default %(default)s; '' for none)")
    parser.add_argument("--case", nargs=5, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case:
        N, family, structure, variant, search = args.case
        print(json.dumps(case(int(N), family, structure, variant, bool(int(search)))))
        return
    threads_table(2 if args.quick else 3, args.quick)
    three_agent_figures(5 if args.quick else 20, args.reference or None)
    hierarchy_checks(5 if args.quick else 10, args.slow)
    max_delay_ratio(3 if args.quick else 5)
    if not args.quick:
        bounds_tables(args.slow)
    if args.quick:
        scaling([3, 5], args.timeout, {5})
    else:
        scaling([3, 5, 8, 10, 12], args.timeout, {10})


if __name__ == "__main__":
    main()
