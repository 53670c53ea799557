"""The hierarchy beyond Theorem 1: certified bounds, exact limits, sizes and solve times.

Run with ``nice .venv/bin/python benchmarks/hierarchy.py`` (several minutes: the full-structure
orders >= 2 are slow). Prints

1. the single-delay benchmark (x' = A x + A_d x(t - tau)): each form's bound beside the
   published value and the exact margin;
2. ``examples.repaired()``, mu = 0, uniform direction: the certified bound of every form, order
   and structure beside the exact limit;
3. one 3-agent check per form: Clarabel's solve time (``solver_stats.solve_time``), the LMI
   sizes and the number of scalar variables;
4. ``max_delay`` wall time of legendre order 2 against ``lmi.max_delay`` (paper, kron);
5. the gain designed for delay against the repaired example's LQR gain.
"""

from __future__ import annotations

import sys
import time
import warnings

import numpy as np

from lessonlib import MultiAgentSystem, examples, graphs, lmi
from lessonlib.design import delay_gain
from lessonlib.exact import spectrum
from lessonlib.exact.crossings import uniform_delay_margin

warnings.filterwarnings("ignore", message="Solution may be inaccurate")
QUICK = "--quick" in sys.argv


def timed(f, *args, **kw):
    t0 = time.perf_counter()
    out = f(*args, **kw)
    return out, time.perf_counter() - t0


def benchmark_table() -> None:
    A = np.array([[-2.0, 0.0], [0.0, -0.9]])
    Ad = np.array([[-1.0, 0.0], [-1.0, -1.0]])
    s = MultiAgentSystem(A, np.eye(2), -Ad, graphs.directed_path(2))
    exact = float(spectrum.delay_margin(s))
    print(f"\n1. single-delay benchmark, exact constant-delay margin {exact:.4f}")
    print("   form                               mu    bound    published (source)")
    rows = [("legendre N=0 point (Jensen)", "legendre", 0, 0.0, "point",
             "4.47 (Fridman-Shaked 2002)"),
            ("legendre N=1 point (Wirtinger)", "legendre", 1, 0.0, "point",
             "6.059 (Seuret-Gouaisbaut 2013, as quoted)")]
    rows += [(f"legendre N={N} point", "legendre", N, 0.0, "point", "table not retrieved")
             for N in (2, 3, 4)]
    rows += [(f"legendre N={N} segment", "legendre", N, 0.0, "segment", "-") for N in range(5)]
    rows += [("theorem 1 (paper, kron)", "paper", None, mu, "segment",
              {0.0: "4.47", 0.1: "3.604", 0.5: "2.008", 0.9: "1.180"}[mu] + " (Wu et al. 2004)")
             for mu in (0.0, 0.1, 0.5, 0.9)]
    rows += [(f"wirtinger order {N}", "wirtinger", N, mu, "segment", "table not retrieved")
             for N in (0, 1) for mu in (0.0, 0.1, 0.5, 0.8, 0.9)]
    for name, form, N, mu, certify, published in rows:
        h = lmi.max_delay(s, mu, variant=form, tol=1e-4, alpha_max=20.0, order=N,
                          certify=certify)
        print(f"   {name:34s} {mu:4.1f}  {h:7.4f}   {published}", flush=True)


def repaired_table() -> None:
    s = examples.repaired().system
    exact = float(uniform_delay_margin(s)[0])
    print(f"\n2. repaired(), mu = 0, uniform: exact limit {exact:.4f}")
    print("   form            order structure  bound   % of exact   max_delay wall (s)")
    jobs = [("wirtinger", N, st) for N in (0, 1) for st in ("kron", "full")]
    jobs += [("legendre", N, st) for st in ("kron", "full") for N in range(4)]
    for form, N, st in jobs:
        if QUICK and st == "full" and N >= (1 if form == "wirtinger" else 2):
            continue
        h, wall = timed(lmi.max_delay, s, 0.0, variant=form, structure=st, order=N, tol=1e-3)
        print(f"   {form:14s} {N:5d}  {st:8s} {h:7.4f}   {100 * h / exact:6.1f} %     "
              f"{wall:8.1f}", flush=True)
    for v, st in (("paper", "kron"), ("sound", "kron"), ("paper", "full"), ("sound", "full")):
        h, wall = timed(lmi.max_delay, s, 0.0, variant=v, structure=st, tol=1e-3)
        print(f"   theorem1 {v:5s}      -  {st:8s} {h:7.4f}   {100 * h / exact:6.1f} %     "
              f"{wall:8.1f}", flush=True)


def timing_table() -> None:
    s = examples.repaired().system
    print("\n3. one 3-agent check at taubar = 0.1 (Clarabel's own solve time)")
    print("   form        order structure  LMIs x side        scalar vars  solve (ms)  "
          "check (ms)")
    jobs = [("wirtinger", N, st) for N in (0, 1) for st in ("kron", "full")]
    jobs += [("legendre", N, st) for st in ("kron", "full") for N in range(4)]
    for form, N, st in jobs:
        if QUICK and st == "full" and N >= 2:
            continue
        engine = lmi.compiled(s, form, st, order=N)
        engine.check(0.1, 0.0)
        res = engine.check(0.1, 0.0)
        nvar = engine.model.n_scalars
        sizes = f"{len(engine.lmi_sizes)} x {engine.lmi_sizes[0]}"
        print(f"   {form:10s} {N:5d}  {st:8s} {sizes:18s} {nvar:8d}   "
              f"{1e3 * res.solve_time:9.1f}  {1e3 * res.total_time:9.1f}", flush=True)
    res = lmi.check(s, 0.1, 0.0, "paper", "kron")
    print(f"   theorem1 paper  -  kron     1 x {lmi.compiled(s).solved_size:<14d} "
          f"{'':8s}   {1e3 * res.solve_time:9.1f}  {1e3 * res.total_time:9.1f}")


def max_delay_times() -> None:
    s = examples.repaired().system
    print("\n4. max_delay wall time, repaired(), mu = 0, tol = 1e-3")
    lmi.check(s, 0.1, 0.0, "legendre", "kron", order=2)
    h, wall = timed(lmi.max_delay, s, 0.0, variant="legendre", structure="kron", order=2,
                    tol=1e-3)
    print(f"   legendre order 2 kron: {h:.4f} in {wall:.2f} s")
    lmi.check(s, 0.1, 0.7, "paper", "kron")
    h, wall = timed(lmi.max_delay, s, 0.0, variant="paper", structure="kron", tol=1e-3)
    print(f"   lmi.max_delay paper/kron: {h:.4f} in {wall:.2f} s")


def design_table() -> None:
    print("\n5. gain designed for delay (legendre order 1, kron), uniform direction, mu = 0")
    rel = examples.repaired().system.relative_system
    lqr_rate = -float(np.linalg.eigvals(rel.A0 + rel.Ak.sum(axis=0)).real.max())
    print(f"   repaired()'s LQR gain: delay-free decay rate {lqr_rate:.3f}")
    for ex in (examples.repaired(), examples.paper_alternative()):
        s = ex.system
        given = lmi.max_delay(s, 0.0, variant="legendre", structure="kron", order=1, tol=1e-3)
        given_exact = float(uniform_delay_margin(s)[0])
        print(f"   {ex.name}: given K {np.round(s.K, 4).tolist()} certified {given:.4f}, "
              f"exact {given_exact:.4f}")
        for sigma in (0.0, 0.5 * lqr_rate, lqr_rate):
            res, wall = timed(delay_gain, s.A, s.B, s.adjacency, 0.0, structure="kron", order=1,
                              decay_rate=sigma, tol=1e-3)
            r2 = res.system.relative_system
            rate = -float(np.linalg.eigvals(r2.A0 + r2.Ak.sum(axis=0)).real.max())
            print(f"     decay_rate {sigma:.3f}: K {np.round(res.K, 4).tolist()} design "
                  f"{res.design_bound:.4f} certified {res.certified:.4f} exact {res.exact:.4f} "
                  f"rate {rate:.3f} eps {res.epsilon} ({wall:.0f} s)", flush=True)


if __name__ == "__main__":
    benchmark_table()
    repaired_table()
    timing_table()
    max_delay_times()
    design_table()
