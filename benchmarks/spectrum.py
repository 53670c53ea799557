"""Speed and answers of the exact oracle (lessonlib.beyond.roots, .margins), old beside new.

    python benchmarks/spectrum.py [--quick] [--old PATH]

Targets: rightmost roots of the 3-agent system < 10 ms, a delay margin < 100 ms, a 40 x 40
exact stable region < 20 s. ``--old PATH`` runs the same cases, in a fresh interpreter, with
the lessonlib of another checkout (one before ``lessonlib.beyond``: ``lessonlib.exact``'s
``spectrum`` and ``crossings``), so both are timed on the same machine under the same load.
``--quick`` runs each once on a small grid (a smoke test).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np


def best_of(fn, repeat: int) -> tuple[float, object]:
    """Best wall-clock time of ``repeat`` calls, and the last answer."""
    best, out = math.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def api():
    """The functions of whichever lessonlib is imported, under the new names."""
    try:
        from lessonlib.beyond import margins, roots

        region = getattr(margins, "stable_region", None)  # since moved to tests/beyond_oracles
        if region is None:
            sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
            import beyond_oracles

            region = beyond_oracles.stable_region
        return {"roots": roots.rightmost_roots, "abscissa": roots.spectral_abscissa,
                "margin": margins.delay_margin, "modes": margins.uniform_delay_margin,
                "region": lambda s, g, base: region(s, 0, 1, g, g, base),
                "kind": lambda m: m.kind}
    except ImportError:  # the layout before lessonlib.beyond
        from lessonlib.exact import crossings, spectrum

        return {"roots": spectrum.rightmost_roots, "abscissa": spectrum.spectral_abscissa,
                "margin": spectrum.delay_margin,
                "modes": lambda s: crossings.uniform_delay_margin(s)[0],
                "region": lambda s, g, base: spectrum.stable_region(s, g, g, 0, 1, base),
                "kind": lambda m: m.reason}


def cases():
    """The systems and the reported cases (the margin rule), by name."""
    from lessonlib import MultiAgentSystem, examples
    from lessonlib.dde import LinearDDE

    fix = examples.repaired().system
    slow = MultiAgentSystem(fix.A, fix.B, 0.01 * fix.K, fix.adjacency)
    return {
        "slow gain, uniform (sweep)": (slow, None, {"method": "sweep"}),
        "slow gain, ray [1, .5, .2]": (slow, [1.0, 0.5, 0.2], {}),
        "delay-independent 2x2 (modes)": (
            LinearDDE([[0.0, 1.0], [-1.0, -2.0]], [[[0.0, 0.0], [-1.0, 1.0]]]), None, {}),
        "two copies of x' = -x - x(t - tau)": (LinearDDE(-np.eye(2), [-np.eye(2)]), None, {}),
        "touching root (modes)": (
            LinearDDE([[0.0, 1.0], [-1.25, -1.0]], [[[0.0, 0.0], [-1.0, 0.0]]]), None, {}),
    }


def measure(quick: str = "") -> list[list]:
    """Return ``[name, seconds, answer]`` rows for the lessonlib imported."""
    from lessonlib import examples

    f, rep, rows = api(), 1 if quick else 20, []
    for ex in (examples.repaired(), examples.paper_alternative()):
        s, tau = ex.system, np.array(ex.sim_delays)
        sec, out = best_of(lambda s=s, tau=tau: f["roots"](s, tau, 6), rep)
        rows.append([f"rightmost_roots k=6, {ex.name}", sec, f"abscissa {out.real.max():.6f}"])
        sec, out = best_of(lambda s=s, tau=tau: f["abscissa"](s, tau), rep)
        rows.append([f"spectral_abscissa, {ex.name}", sec, f"{out:.6f}"])
        for label, d in (("uniform", None), ("sim-delay ray", tau)):
            sec, out = best_of(lambda s=s, d=d: f["margin"](s, d), max(1, rep // 4))
            rows.append([f"delay_margin {label}, {ex.name}", sec, f"{float(out):.10g}"])
        sec, out = best_of(lambda s=s: f["modes"](s), rep)
        rows.append([f"uniform_delay_margin (per mode), {ex.name}", sec, f"{float(out):.10g}"])
    n = 6 if quick else 40
    sec, out = best_of(lambda: f["region"](examples.repaired().system, np.linspace(0, 1, n),
                                           0.16), 1)
    rows.append([f"stable_region {n} x {n}, repaired", sec,
                 f"{100 * float(out.stable.mean()):.2f}% stable"])
    rows += estimates(quick)
    for name, (system, d, kw) in cases().items():
        try:
            sec, out = best_of(lambda system=system, d=d, kw=kw: f["margin"](system, d, **kw), 1)
            rows.append([f"margin: {name}", sec, f"{float(out):.6g} ({f['kind'](out)[:60]})"])
        except Exception as exc:  # the old code may refuse or fail
            rows.append([f"margin: {name}", math.nan, f"{type(exc).__name__}: {exc}"[:80]])
    return rows


def estimates(quick: str) -> list[list]:
    """The cost estimate of ``delay_margin`` on a ring, non-uniform ray, beside the time taken."""
    try:
        from lessonlib import _guard
        from lessonlib.beyond import margins
    except ImportError:  # the old layout: its estimates covered the sweep only
        return []
    from lessonlib import MultiAgentSystem, graphs

    rows = []
    for N in (8,) if quick else (12, 30):
        s = MultiAgentSystem([[0.0, 1.0], [-1.0, -1.0]], np.eye(2), 0.3 * np.eye(2), graphs.ring(N))
        d = np.linspace(1, 2, N)
        with _guard.no_limits():
            sec, out = best_of(lambda s=s, d=d: margins.delay_margin(s, d), 1)
        est = margins._margin_seconds(s, d)[0]
        rows.append([f"delay_margin ring N={N}, ray linspace(1, 2)", sec,
                     f"{float(out):.8g}, estimated {est:.3g} s (ratio {sec / est:.2f})"])
    return rows


def in_other(tree: Path, quick: bool) -> list[list]:
    """Run :func:`measure` in a new interpreter whose lessonlib is ``tree``'s."""
    code = (f"import json, runpy; ns = runpy.run_path({str(Path(__file__).resolve())!r}); "
            f"print('@@' + json.dumps(ns['measure']({'q' if quick else ''!r})))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=dict(os.environ, PYTHONPATH=str(tree)), cwd=str(tree), timeout=3600)
    if done.returncode:
        raise SystemExit(f"the run with {tree} failed:\n{done.stderr}")
    return json.loads([ln for ln in done.stdout.splitlines() if ln.startswith("@@")][-1][2:])


def main(quick: bool = False, old: Path | None = None) -> list[list]:
    """Print old and new times and answers side by side; return the new rows."""
    new = measure("q" if quick else "")
    before = {r[0]: r for r in in_other(old, quick)} if old else {}
    width = max(len(r[0]) for r in new)
    print(f"{'task'.ljust(width)}  {'new':>9}  {'old':>9}  answer (new | old)")
    for name, sec, answer in new:
        o = before.get(name, [name, math.nan, "-"])
        print(f"{name.ljust(width)}  {sec * 1e3:7.1f}ms  {o[1] * 1e3:7.1f}ms  {answer} | {o[2]}")
    return new


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--old", type=Path, help="a checkout with the old lessonlib.exact layout")
    args = ap.parse_args()
    main(args.quick, args.old)
