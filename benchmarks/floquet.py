"""What time-varying delays cost: one Floquet analysis, one falsifier search, one bracket.

    nice python benchmarks/floquet.py [--repeat 3] [--quick]

Prints, for ``x'(t) = -x(t - tau(t))`` and for the repaired numerical example (``examples.
repaired``), the wall seconds (best of ``--repeat``) of

* ``beyond.floquet.floquet`` on a constant delay (beside the exact roots: the multipliers'
  error against ``e^{s T}``), on a sawtooth and on sinusoidal delays, with the degree at which
  ``rho`` converged and its error estimate;
* ``destabilize`` once below and once above the limit it finds;
* ``falsified_delay`` along the uniform ray, without a rate bound and (network) with the
  paper's ``mu = (0.7, 0.8, 0.9)`` (once: each is a few searches); ``--quick`` skips them;
* the bracket on the single-delay benchmark ``x' = A x + A_d x(t - h)`` (``A = [[-2, 0],
  [0, -0.9]]``, ``A_d = [[-1, 0], [-1, -1]]``, as a two-agent network): the certified bounds
  of ``Wirtinger(0)`` and ``Wirtinger(1)`` (full), the falsified delay and the constant-delay
  margin, for ``mu = 0, 0.1, 0.5, 0.9`` (skipped by ``--quick``).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from exact import best_of  # best wall time of a few runs

from lessonlib import MultiAgentSystem, delays, examples, graphs, lmi
from lessonlib.beyond import floquet as fq
from lessonlib.beyond import hierarchy, margins, roots
from lessonlib.dde import LinearDDE


def floquet_row(name: str, system, profiles, period: float, repeat: int) -> None:
    f, seconds = best_of(repeat, lambda: fq.floquet(system, profiles, period))
    print(f"  floquet {name:34s} rho {f.rho:.9f}  error {f.error:.1e}  degree {f.degree:2d}  "
          f"{'converged' if f.converged else 'NOT converged'}  {seconds:7.3f} s")
    if all(isinstance(p, (int, float)) for p in profiles):
        s = roots.rightmost_roots(system, profiles, k=4)
        exact = np.sort(np.abs(np.exp(s * period)))[::-1]
        print(f"    against the exact roots e^(sT): largest |difference| "
              f"{np.abs(np.abs(f.values[:3]) - exact[:3]).max():.1e}")


def search_row(system, taubar, mu, repeat: int) -> None:
    out, seconds = best_of(repeat, lambda: fq.destabilize(system, taubar, mu))
    label = "none" if mu is None else np.round(mu, 2).tolist()
    print(f"  destabilize(taubar {np.round(taubar, 4).tolist()}, mu {label}): {out!r}  "
          f"{seconds:7.3f} s")


def bracket_row(system, mu, rtol: float) -> None:
    start = time.perf_counter()
    alpha = fq.falsified_delay(system, mu, rtol=rtol)
    seconds = time.perf_counter() - start
    label = "none" if mu is None else np.round(mu, 2).tolist()
    print(f"  falsified_delay(mu {label}, rtol {rtol:g}): {alpha:.5f}  {seconds:7.1f} s")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="leave out falsified_delay")
    a = ap.parse_args()
    scalar = LinearDDE([[0.0]], [[[-1.0]]])
    print("x'(t) = -x(t - tau(t))  (limit 3/2 for every admissible delay; pi/2 for constant)")
    floquet_row("constant tau = 1.5, T = 2", scalar, [1.5], 2.0, a.repeat)
    floquet_row("sawtooth 0 -> 1.52 at 0.999, T = 3.2", scalar,
                [fq.sawtooth(0.0, 1.52, 0.999, 3.2)], 3.2, a.repeat)
    search_row(scalar, [1.45], None, a.repeat)
    search_row(scalar, [1.52], None, a.repeat)
    if not a.quick:
        bracket_row(scalar, None, 0.002)
    ex = examples.repaired()
    print("repaired numerical example (3 edges, relative system of size 6)")
    floquet_row("constant (0.2, 0.3, 0.1), T = 1", ex.system, [0.2, 0.3, 0.1], 1.0, a.repeat)
    floquet_row("sinusoids and a constant, T = 2", ex.system,
                [delays.Sinusoidal(0.35, 0.05, 1.0), 0.1,
                 delays.Sinusoidal(0.3, 0.1, 0.5, 1.0)], 2.0, a.repeat)
    mu = np.array(ex.mu)
    search_row(ex.system, np.full(3, 0.30), mu, a.repeat)
    search_row(ex.system, np.full(3, 0.36), None, a.repeat)
    if not a.quick:
        bracket_row(ex.system, None, 0.01)
        bracket_row(ex.system, mu, 0.01)
        benchmark_bracket()


def benchmark_bracket() -> None:
    bench = MultiAgentSystem([[-2, 0], [0, -0.9]], np.eye(2), [[1, 0], [1, 1]], graphs.path(2))
    exact = float(margins.delay_margin(bench))
    print(f"single-delay benchmark (constant-delay margin {exact:.4f})")
    for mu in (0.0, 0.1, 0.5, 0.9):
        start = time.perf_counter()
        certified = {f"W({n})": float(lmi.max_delay(bench, mu, None, hierarchy.Wirtinger(n),
                                                    "full", 1e-3)) for n in (0, 1)}
        best = max(certified.values())
        falsified = fq.falsified_delay(bench, mu, rtol=0.01, lower=best)
        print(f"  mu {mu}: certified {certified} <= true <= falsified {falsified:.4f} <= "
              f"constant {exact:.4f}  (bracket {100 * (falsified - best) / falsified:.0f} % "
              f"wide; {time.perf_counter() - start:.1f} s)")


if __name__ == "__main__":
    main()
