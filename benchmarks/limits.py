"""The cost guard measured: each guarded computation's estimate beside its measured time.

    nice python benchmarks/limits.py [--only TEXT] [--fraction 1.0]

Guarded computations estimate their cost first and raise ``lessonlib.TooLarge`` above the
limits of ``lessonlib._guard`` (60 s, 2 GB). For each, on a family of growing problems, the
largest size estimated within ``--fraction`` of the limit is found by bisection on the
estimate alone (the guard, wrapped, stops the call there); the computation then runs once at
that size. Each in a forked child. Printed: the run's estimate, wall and CPU seconds, CPU /
estimate (CPU time is the fairer measure on a shared machine), and what the estimate took.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))  # beyond_oracles

import beyond_oracles as box_oracles
import numpy as np
import oracles  # tests/oracles.py: the delay profiles only tests use
from _child import in_child  # benchmarks/ is on sys.path when run

import lessonlib as ll
from lessonlib import _guard, examples, graphs, lmi, simulation
from lessonlib._format import text_table
from lessonlib.beyond import compare, design, hierarchy, margins, roots


class Stop(Exception):
    """Raised by the wrapped guard at the estimate searched for: nothing more is computed."""


def ring(N: float) -> ll.MultiAgentSystem:
    A = np.array([[0.0, 1.0], [-1.0, -1.0]])
    return ll.MultiAgentSystem(A, np.eye(2), 0.3 * np.eye(2), graphs.ring(int(N)))


def watched(call, stop_at: str | None) -> dict:
    """Run ``call`` with the guard wrapped: every estimate recorded, maybe stop at one."""
    real, seen = _guard.check, []

    def check(what: str, seconds: float, nbytes: float = 0.0) -> None:
        seen.append((what, seconds, nbytes))
        if stop_at is not None and stop_at in what:
            raise Stop
        real(what, seconds, nbytes)

    _guard.check = check
    wall, cpu, end = time.perf_counter(), time.process_time(), "done"
    try:
        call()
    except Stop:
        end = "stopped"
    except Exception as exc:
        end = f"{type(exc).__name__}: {str(exc)[:50]}"
    finally:
        _guard.check = real
    return {"end": end, "seen": seen, "wall": time.perf_counter() - wall,
            "cpu": time.process_time() - cpu}


def accepted(make, size: float, target: str, fraction: float) -> dict | None:
    """The probe of ``make(size)`` if its estimate is accepted, else None."""
    out = in_child(lambda: watched(make(size), target), 600, 16 * 2**30)
    if not isinstance(out, dict) or out["end"] != "stopped":
        return None  # refused before the target estimate, or failed
    _, seconds, nbytes = out["seen"][-1]
    ok = seconds <= fraction * _guard.LIMIT_SECONDS and nbytes <= _guard.LIMIT_BYTES
    return out if ok else None


def largest(make, lo: float, hi: float, integer: bool, target: str, fraction: float):
    """``(size, probe)``: the largest size in ``[lo, hi]`` accepted (by bisection)."""
    best = (lo, accepted(make, lo, target, fraction))
    while best[1] is not None and ((hi - lo > 1) if integer else (hi / lo > 1.05)):
        mid = (lo + hi) // 2 if integer else (lo * hi) ** 0.5
        got = accepted(make, mid, target, fraction)
        lo, hi, best = (mid, hi, (mid, got)) if got else (lo, mid, best)
    return best


def families() -> list[tuple]:
    """(computation, size, make(size) -> call, low, high, integer, target, extra parts).

    A run's estimate is its ``target`` estimate plus those starting with an extra part (what
    the target does not cover: compiling an LMI, say).
    """
    s, x0, lg, c = examples.repaired().system, np.array(examples.X0), np.linspace, ("compiling",)
    return [
        ("lmi.check sound/kron", "ring N", lambda N: lambda: lmi.check(ring(N), 0.1, 0.5),
         3, 60, True, "compiling", ()),
        ("lmi.check sound/full", "ring N", lambda N: lambda: lmi.check(
            ring(N), 0.1, 0.5, "sound", "full"), 3, 30, True, "compiling", ()),
        ("lmi.max_delay sound/kron", "ring N", lambda N: lambda: lmi.max_delay(ring(N), 0.5),
         3, 40, True, "a search", c),
        ("lmi.region sound/kron", "repaired, rays", lambda k: lambda: lmi.region(
            s, 0.5, n_rays=int(k)), 2, 2000, True, "a search", c),
        ("hierarchy.climb Legendre(N)", "repaired, N", lambda N: lambda: hierarchy.climb(
            s, hierarchy.Legendre(int(N))), 1, 12, True, "climbing", ("compiling", "a search")),
        ("compare.compare every form", "ring N", lambda N: lambda: compare.compare(
            ring(N), mu=0.5), 3, 40, True, "comparing", c),
        ("compare.slice_regions sound/kron", "repaired, rays", lambda k: lambda:
         compare.slice_regions(s, 0.5, n_rays=int(k), forms=[("sound", "kron")]), 2, 2000,
         True, "a search", ("compiling", "the exact region")),
        ("box_oracles.worst_in_box", "repaired, points", lambda p: lambda: box_oracles.worst_in_box(
            s, [0.2] * 3, int(p)), 2, 200, True, "grid points", ()),
        ("roots.characteristic_roots", "ring N, tau 0.1", lambda N: lambda:
         roots.characteristic_roots(ring(N), 0.1, 1), 3, 2000, True, "characteristic roots",
         ("a collocation",)),
        ("margins.delay_margin uniform", "ring N", lambda N: lambda: margins.delay_margin(
            ring(N)), 3, 20000, True, "uniform delay margin", ()),
        ("margins.delay_margin ray", "ring N", lambda N: lambda: margins.delay_margin(
            ring(N), lg(1, 2, int(N))), 3, 2000, True, "delay_margin along", ()),
        ("box_oracles.stable_region", "repaired, n x n",
         lambda n: lambda: box_oracles.stable_region(
            s, 0, 1, lg(0, .5, int(n)), lg(0, .5, int(n))), 2, 400, True, "stable_region",
         ("a collocation",)),
        ("simulation.simulate", "repaired, t_end", lambda T: lambda: simulation.simulate(
            s, [0.1] * 3, x0, T), 10.0, 1e7, False, "simulate", ()),
        ("simulation.simulate", "ring N, t_end 20", lambda N: lambda: simulation.simulate(
            ring(N), [0.1] * int(N), np.ones((int(N), 2)), 20.0), 3, 20000, True, "simulate", ()),
        ("oracles.RandomPiecewiseLinear", "horizon, segment 0.01", lambda H: lambda:
         oracles.RandomPiecewiseLinear(0.1, 0.2, 0.5, 0.01, 0, H), 10.0, 1e8, False,
         "RandomPiecewiseLinear", ()),
        ("design.delay_gain", "ring N", lambda N: lambda: design.delay_gain(
            ring(N).A, ring(N).B, graphs.ring(int(N))), 3, 60, True, "the gain design", ()),
    ]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", default="", help="only computations containing this")
    parser.add_argument("--fraction", type=float, default=1.0,
                        help="measure at the largest size estimated within this share of 60 s")
    args, rows = parser.parse_args(), []
    for what, param, make, lo, hi, integer, target, extra in families():
        if args.only.lower() not in what.lower():
            continue
        size, probe = largest(make, lo, hi, integer, target, args.fraction)
        label = (f"{int(size)}" if integer else f"{size:.3g}") + " (end)" * (size >= 0.95 * hi)
        run = None if probe is None else in_child(lambda make=make, size=size: watched(
            make(size), None), 4 * _guard.LIMIT_SECONDS, 16 * 2**30)
        if not isinstance(run, dict):
            rows.append([what, param, "none accepted" if probe is None else label, "-",
                         str(run or "-"), "-", "-", "-"])
        else:
            est = next((sec for w, sec, _ in run["seen"] if target in w), 0.0) + sum(
                sec for w, sec, _ in run["seen"] if extra and w.startswith(extra))
            note = "" if run["end"] == "done" else f" ({run['end']})"
            rows.append([what, param, label, f"{est:.3g}", f"{run['wall']:.3g}{note}",
                         f"{run['cpu']:.3g}", f"{run['cpu'] / est:.2f}", f"{probe['wall']:.2g}"])
        print(rows[-1], flush=True)
    print(f"\nLimits: {_guard.LIMIT_SECONDS:g} s and {_guard.LIMIT_BYTES / 1e9:g} GB estimated; "
          f"each measured at the largest size estimated within {args.fraction:g} of 60 s.")
    print(text_table(["computation", "size", "largest accepted", "estimate s", "wall s",
                      "CPU s", "CPU/estimate", "estimate took s"], rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
