"""Search for rays where a certified bound (mu = 0) exceeds the exact constant-delay limit.

    nice python benchmarks/soundness.py [--cases N] [--seed S] [--full-agents 3] [--no-hierarchy]

For random small systems that reach consensus without delay and random rays d, compares
``lmi.max_delay(system, 0, d, form, structure)`` with ``beyond.margins.delay_margin(system,
d)`` for every form: Theorem 1 (``"paper"``, ``"sound"``) and the hierarchy's
``Wirtinger(0)``, ``Wirtinger(1)``, ``Legendre(1)``, ``Legendre(2)``, each in the structures
``"kron"`` and ``"full"``. A bound beyond the exact limit is a counterexample to the form
that certified it (``docs/theory.md``, "What Theorem 1 can be compared with"); each is
re-checked directly: the LMI at the bound is feasible and the characteristic equation has a
root with Re s >= 0 there. The time-varying forms (Theorem 1, Wirtinger) certify the whole
box 0 <= tau <= taubar, so the 2^r corners of their certified box are checked too
(``worst_in_box`` of ``tests/beyond_oracles.py``); a Legendre form certifies the segment
only. The LMI as printed (``"paper"``) is known to be unsound (``docs/errata.md`` E6): its
counterexamples are counted apart. A form refused by size (``lessonlib.TooLarge``) is skipped
and counted.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import beyond_oracles as oracles

from lessonlib import MultiAgentSystem, TooLarge, examples, graphs, lmi
from lessonlib.beyond import compare, margins, roots
from lessonlib.beyond.hierarchy import Legendre, Wirtinger
from lessonlib.theorem1 import STRUCTURES, VARIANTS

#: The hierarchy's forms compared (constant delays: mu = 0 throughout).
HIERARCHY = (Wirtinger(0), Wirtinger(1), Legendre(1), Legendre(2))
#: ``Wirtinger(1)`` has 2^r corner LMIs: skipped above this many edges.
WIRTINGER_EDGES = 4


def random_system(rng: np.random.Generator, N: int, lqr: bool = False) -> MultiAgentSystem:
    """Random 2-state agents on a random weighted graph, consensus without delay.

    With ``lqr`` the gain is the LQR consensus gain of examples.lqr_consensus_gain (a common
    Lyapunov matrix exists for real Laplacian spectra, so the kron structure is not vacuous).
    """
    while True:
        if rng.random() < 0.5:
            adj = graphs.random_digraph(N, p=0.5, seed=int(rng.integers(1 << 30)))
        else:
            adj = graphs.path(N, directed=False) if rng.random() < 0.5 else graphs.complete(N)
        adj = adj * rng.uniform(0.3, 2.0, adj.shape)
        A = rng.normal(size=(2, 2))
        B = rng.normal(size=(2, 1))
        K = rng.normal(size=(1, 2)) * 2
        if lqr:
            lam = np.linalg.eigvals(graphs.laplacian(adj))
            lam_min = float(np.sort(lam.real)[1])
            if lam_min <= 1e-9:
                continue
            K = examples.lqr_consensus_gain(A, B, lam_min)
        s = MultiAgentSystem(A, B, K, adj)
        if np.linalg.eigvals(s.delay_free_matrix).real.max() < -0.05:
            return s


def random_ray(rng: np.random.Generator, r: int) -> np.ndarray:
    """Uniform in [0, 1]^r, or one edge dominant (large differences taubar_k - taubar_j)."""
    if rng.random() < 0.5:
        return rng.uniform(0.0, 1.0, r)
    d = rng.uniform(0.0, 0.15, r)
    d[rng.integers(r)] = 1.0
    return d


def forms(system: MultiAgentSystem, full_agents: int, hierarchy: bool) -> list[tuple]:
    """(form, structure, label) compared on ``system``."""
    out = [(v, st, f"{v}/{st}") for v in VARIANTS for st in STRUCTURES]
    if hierarchy:
        out += [(f, st, f"{f.name}/{st}") for f in HIERARCHY for st in STRUCTURES
                if not (isinstance(f, Wirtinger) and f.order == 1 and system.r > WIRTINGER_EDGES)]
    return [f for f in out if f[1] == "kron" or system.N <= full_agents]


def _describe(s: MultiAgentSystem) -> str:
    return (f"N={s.N} A={s.A.tolist()} B={s.B.ravel().tolist()} K={s.K.ravel().tolist()} "
            f"adj={s.adjacency.tolist()}")


def search(cases: int, seed: int, full_agents: int = 3, verbose: bool = True,
           lqr: bool = False, ordered: bool = False, hierarchy: bool = True) -> dict:
    rng = np.random.default_rng(seed)
    tried, found, skipped, refused, boxes = 0, [], 0, 0, 0
    certified: dict[str, int] = {}
    seconds: dict[str, float] = {}
    systems = [examples.repaired().system]
    while len(systems) < cases:
        systems.append(random_system(rng, int(rng.integers(2, 4)), lqr))
    t0 = time.perf_counter()
    for idx, s in enumerate(systems):
        d = np.ones(s.r) if idx == 0 else random_ray(rng, s.r)
        if ordered:  # the ordering taubar_1 >= taubar_2 >= ... the proof seems to assume
            d = np.sort(d)[::-1]
        exact = margins.delay_margin(s, d)
        if not (0 < float(exact) < math.inf):
            skipped += 1
            continue
        exact = float(exact)
        for form, st, label in forms(s, full_agents, hierarchy):
            tol, start = 1e-3 * exact, time.perf_counter()
            try:
                b = float(lmi.max_delay(s, 0.0, d, form, st, tol=tol,
                                        alpha_max=max(10 * exact, 1.0)))
            except TooLarge:
                refused += 1
                continue
            tried += 1
            certified[label] = certified.get(label, 0) + (b > 0)
            seconds[label] = seconds.get(label, 0.0) + time.perf_counter() - start
            boxed = isinstance(form, str) or isinstance(form, Wirtinger)
            box = oracles.worst_in_box(s, b * d, 2) if boxed and 0 < b < math.inf else None
            if box is not None and box.verdict.holds is False:
                boxes += 1
                found.append(dict(system=s, d=d, form=label, bound=b, exact=exact, box=box))
                if verbose:
                    print(f"BOX COUNTEREXAMPLE {label}: {_describe(s)} taubar={(b * d).tolist()}"
                          f" certified, but constant tau={list(box.tau)} has abscissa "
                          f"{box.abscissa:.3g}", flush=True)
            if b > exact * (1 + compare._EXCEED_RTOL):
                feas = lmi.check(s, b * d, 0.0, form, st).feasible
                absc = roots.spectral_abscissa(s, b * d)
                found.append(dict(system=s, d=d, form=label, bound=b, exact=exact,
                                  lmi_feasible=feas, abscissa=absc))
                if verbose:
                    print(f"COUNTEREXAMPLE {label}: {_describe(s)} d={d.tolist()} bound={b:.6g}"
                          f" exact={exact:.6g} LMI feasible at bound: {feas}, abscissa there "
                          f"{absc:.3g}", flush=True)
    out = dict(systems=len(systems), tried=tried, skipped=skipped, refused=refused, found=found,
               seconds=time.perf_counter() - t0)
    if verbose:
        paper = sum(1 for f in found if f["form"].startswith("paper/"))
        print(f"{tried} (ray, form) comparisons on {len(systems)} systems ({skipped} skipped: "
              f"exact margin 0 or inf; {refused} refused by size), {len(found)} counterexamples"
              f" ({boxes} from box corners): {paper} of the LMI as printed (known unsound), "
              f"{len(found) - paper} of the other forms; {out['seconds']:.1f} s", flush=True)
        for label in certified:
            n = sum(1 for f in found if f["form"] == label)
            print(f"  {label}: {n} counterexamples; {certified[label]} rays with a positive "
                  f"certified bound (the others are vacuous); {seconds[label]:.0f} s")
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--cases", type=int, default=40)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--full-agents", type=int, default=3)
    ap.add_argument("--lqr", action="store_true", help="LQR consensus gains (kron feasible)")
    ap.add_argument("--ordered", action="store_true", help="rays with d_1 >= d_2 >= ...")
    ap.add_argument("--no-hierarchy", action="store_true", help="Theorem 1's forms only")
    a = ap.parse_args()
    search(a.cases, a.seed, a.full_agents, lqr=a.lqr, ordered=a.ordered,
           hierarchy=not a.no_hierarchy)
