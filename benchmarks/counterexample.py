"""Search for a counterexample to the printed LMI with a margin well above rounding.

    nice python benchmarks/counterexample.py [--minutes 35] [--seed 1] [--climb 0.5]

For a system and a ray ``d``, ``alpha_u`` is the smallest exact delay margin along the rays
of the box's corners ``d * mask`` (a corner of ``[0, alpha d]`` is unstable for ``alpha >
alpha_u``); the score is the normalised margin (traces summing to 1, so every variable is
``<= I``: ``lessonlib.lmi.Engine``) with which the LMI as printed (``"paper"``, ``"full"``,
mu = 0) certifies the box ``alpha d`` at ``alpha = 1.01 alpha_u``: a box that holds an
unstable constant delay (a root with Re s of order 1e-3 or more). Random systems as in
``benchmarks/soundness.py`` (three agents, every hypothesis of the paper holding), then a
random climb on ``d`` and the system's data from the best found (and from
``examples.v4_counterexample``). Prints the best score and its data.
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from soundness import random_ray, random_system

from lessonlib import MultiAgentSystem, TooLarge, examples, hypotheses, lmi
from lessonlib.beyond import margins, roots

FACTOR = 1.01  # alpha = FACTOR alpha_u: the unstable corner's root clearly right of the axis


def corner_margin(s: MultiAgentSystem, d: np.ndarray) -> tuple[float, np.ndarray]:
    """The smallest exact margin along the corner rays ``d * mask`` and that corner."""
    best, where = np.inf, d
    for mask in itertools.product((0.0, 1.0), repeat=s.r):
        c = d * np.array(mask)
        if c.any():
            m = margins.delay_margin(s, c)
            if m.kind == "crosses" and m < best:  # not a lower bound at the sweep's end
                best, where = float(m), c
    return best, where


def score(s: MultiAgentSystem, d: np.ndarray) -> tuple[float, float, np.ndarray]:
    """(margin at FACTOR alpha_u, alpha_u, unstable corner); margin -inf when not certified.

    The corner must be unstable at FACTOR alpha_u (past a margin a root may cross back).
    """
    try:
        alpha, corner = corner_margin(s, d)
        if not np.isfinite(alpha) or alpha <= 0 or roots.spectral_abscissa(
                s, FACTOR * alpha * corner) <= 1e-6:
            return -np.inf, alpha, corner
        res = lmi.check(s, FACTOR * alpha * d, 0.0, "paper", "full")
    except (TooLarge, RuntimeError, ValueError):
        return -np.inf, np.nan, d
    return (res.margin if res.feasible else -np.inf), alpha, corner


def perturb(rng, s: MultiAgentSystem, d: np.ndarray, size: float):
    """A nearby system and ray (data scaled by 1 + size N(0, 1), the graph kept)."""
    def jig(M):
        M = np.asarray(M, dtype=float)
        return M * (1 + size * rng.normal(size=M.shape)) + size * 0.1 * rng.normal(size=M.shape)
    adj = s.adjacency * (1 + size * rng.normal(size=s.adjacency.shape))
    new = MultiAgentSystem(jig(s.A), jig(s.B), jig(s.K), np.abs(adj))
    return new, np.clip(d * (1 + size * rng.normal(size=d.shape)), 0.0, None)


def admissible(s: MultiAgentSystem) -> bool:
    return s.N == 3 and not hypotheses.report(s).failed


def describe(s, d, alpha, corner, m) -> str:
    return (f"margin {m:.4g} at alpha = {FACTOR} x {alpha:.6g}: A={s.A.tolist()} "
            f"B={s.B.tolist()} K={s.K.tolist()} adj={s.adjacency.tolist()} d={d.tolist()} "
            f"corner={corner.tolist()}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--minutes", type=float, default=35.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--climb", type=float, default=0.5, help="fraction of the time climbing")
    a = ap.parse_args()
    rng, start = np.random.default_rng(a.seed), time.perf_counter()
    budget = 60 * a.minutes

    def left() -> float:
        return budget - (time.perf_counter() - start)

    cx, d0, _ = examples.v4_counterexample()
    m0, alpha0, corner0 = score(cx, d0)
    print(f"v4_counterexample: {describe(cx, d0, alpha0, corner0, m0)}", flush=True)
    pool = [(m0, cx, d0, alpha0, corner0)]
    tried = 0
    while left() > a.climb * budget:  # random systems and rays
        s = random_system(rng, 3)
        if not admissible(s):
            continue
        d = random_ray(rng, s.r)
        tried += 1
        m, alpha, corner = score(s, d)
        if m > -np.inf:
            pool.append((m, s, d, alpha, corner))
            print(f"[{tried}] found: {describe(s, d, alpha, corner, m)}", flush=True)
    print(f"{tried} random (system, ray) pairs, {len(pool) - 1} counterexamples", flush=True)
    pool.sort(key=lambda e: -e[0])
    best = list(pool[0])
    for size in itertools.cycle((0.1, 0.03, 0.01)):  # climb from the best
        if left() <= 0:
            break
        s, d = perturb(rng, best[1], best[2], size)
        if not admissible(s):
            continue
        m, alpha, corner = score(s, d)
        if m > best[0]:
            best = [m, s, d, alpha, corner]
            print(f"climb ({size}): {describe(s, d, alpha, corner, m)}", flush=True)
    print(f"best: {describe(best[1], best[2], best[3], best[4], best[0])}", flush=True)


if __name__ == "__main__":
    main()
