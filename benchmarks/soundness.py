"""Search for rays where Theorem 1's bound (mu = 0) exceeds the exact constant-delay limit.

    python benchmarks/soundness.py [--cases N] [--seed S] [--full-agents 3]

For random small systems that reach consensus without delay and random rays d, compares
``lmi.max_delay(system, 0, d, variant, structure)`` with ``spectrum.delay_margin(system, d)``
for every variant and structure. A bound beyond the exact limit is a counterexample to that
form of Theorem 1 (``docs/theory.md``, "What Theorem 1 can be compared with"); each is
re-checked directly: the LMI at the bound is feasible and the characteristic equation has a
root with Re s > 0 there. Theorem 1
certifies the whole box 0 <= tau <= taubar, so the 2^r corners of the certified box are
checked too (conservatism.worst_in_box). Prints every counterexample and the number of
(ray, form) cases tried.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from lessonlib.exact import conservatism, spectrum

from lessonlib import MultiAgentSystem, examples, graphs, lmi
from lessonlib.theorem1 import STRUCTURES, VARIANTS


def random_system(rng: np.random.Generator, N: int, lqr: bool = False) -> MultiAgentSystem:
    """Random 2-state agents on a random weighted graph, consensus without delay.

    With ``lqr`` the gain is the LQR consensus gain of examples.lqr_consensus_gain (a common
    Lyapunov matrix exists for real Laplacian spectra, so the kron structure is not vacuous).
    """
    while True:
        if rng.random() < 0.5:
            adj = graphs.random_digraph(N, p=0.5, seed=int(rng.integers(1 << 30)))
        else:
            adj = graphs.undirected_path(N) if rng.random() < 0.5 else graphs.complete(N)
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
        if np.linalg.eigvals(s.relative_system.delay_free_matrix).real.max() < -0.05:
            return s


def random_ray(rng: np.random.Generator, r: int) -> np.ndarray:
    """Uniform in [0, 1]^r, or one edge dominant (large differences taubar_k - taubar_j)."""
    if rng.random() < 0.5:
        return rng.uniform(0.0, 1.0, r)
    d = rng.uniform(0.0, 0.15, r)
    d[rng.integers(r)] = 1.0
    return d


def search(cases: int, seed: int, full_agents: int = 3, verbose: bool = True,
           lqr: bool = False, ordered: bool = False) -> dict:
    rng = np.random.default_rng(seed)
    tried, found, skipped, boxes = 0, [], 0, 0
    certified = dict.fromkeys([(v, st) for v in VARIANTS for st in STRUCTURES], 0)
    systems = [examples.repaired().system]
    while len(systems) < cases:
        systems.append(random_system(rng, int(rng.integers(2, 4)), lqr))
    t0 = time.perf_counter()
    for idx, s in enumerate(systems):
        d = np.ones(s.r) if idx == 0 else random_ray(rng, s.r)
        if ordered:  # the ordering taubar_1 >= taubar_2 >= ... the proof seems to assume
            d = np.sort(d)[::-1]
        exact = float(spectrum.delay_margin(s, d))
        if not (0 < exact < math.inf):
            skipped += 1
            continue
        for v in VARIANTS:
            for st in STRUCTURES:
                if st == "full" and s.N > full_agents:
                    continue
                tol = 1e-3 * exact
                b = lmi.max_delay(s, 0.0, d, v, st, tol=tol, alpha_max=max(10 * exact, 1.0))
                tried += 1
                certified[(v, st)] += b > 0
                box = conservatism.worst_in_box(s, b * d, 2) if math.isfinite(b) else None
                if box is not None and not box.stable:
                    boxes += 1
                    found.append(dict(system=s, d=d, variant=v, structure=st, bound=b,
                                      exact=exact, box=box))
                    if verbose:
                        print(f"BOX COUNTEREXAMPLE {v}/{st}: N={s.N} A={s.A.tolist()} "
                              f"B={s.B.ravel().tolist()} K={s.K.ravel().tolist()} "
                              f"adj={s.adjacency.tolist()} taubar={(b * d).tolist()} certified"
                              f", but constant tau={list(box.tau)} has abscissa "
                              f"{box.abscissa:.3g}", flush=True)
                if b > exact * (1 + 1e-6):
                    feas = lmi.check(s, b * d, 0.0, v, st).feasible
                    absc = spectrum.spectral_abscissa(s, b * d)
                    found.append(dict(system=s, d=d, variant=v, structure=st, bound=b,
                                      exact=exact, lmi_feasible=feas, abscissa=absc))
                    if verbose:
                        print(f"COUNTEREXAMPLE {v}/{st}: N={s.N} A={s.A.tolist()} "
                              f"B={s.B.ravel().tolist()} K={s.K.ravel().tolist()} "
                              f"adj={s.adjacency.tolist()} d={d.tolist()} bound={b:.6g} "
                              f"exact={exact:.6g} LMI feasible at bound: {feas}, "
                              f"abscissa there {absc:.3g}", flush=True)
    out = dict(tried=tried, skipped=skipped, found=found, seconds=time.perf_counter() - t0)
    if verbose:
        print(f"{tried} (ray, form) cases tried on {len(systems)} systems "
              f"({skipped} skipped: exact margin 0 or inf), {len(found)} counterexamples "
              f"({boxes} from box corners), {out['seconds']:.1f} s", flush=True)
        for v in VARIANTS:
            for st in STRUCTURES:
                n = sum(1 for f in found if f["variant"] == v and f["structure"] == st)
                print(f"  {v}/{st}: {n} counterexamples; {certified[(v, st)]} rays with a "
                      f"positive certified bound (the others are vacuous)")
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--cases", type=int, default=40)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--full-agents", type=int, default=3)
    ap.add_argument("--lqr", action="store_true", help="LQR consensus gains (kron feasible)")
    ap.add_argument("--ordered", action="store_true", help="rays with d_1 >= d_2 >= ...")
    a = ap.parse_args()
    search(a.cases, a.seed, a.full_agents, lqr=a.lqr, ordered=a.ordered)
