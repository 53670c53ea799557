"""Speed, accuracy and memory of lessonlib.simulation.simulate (issue 4).

    python benchmarks/simulation.py [--quick]

Prints four tables:

1. the repaired 3-agent example over 20 s with sinusoidal (time-varying) delays: time,
   steps and max error against a run at dt = 5e-4, for the default step and fixed steps
   (target: error <= 1e-6 in under 100 ms);
2. the three readings of the paper's example (as printed, alternative, repaired) with the
   delays of Figure 1, sinusoidal delays and none: relative error and time at the default
   step and at DEMO_DT (the documented claims of lessonlib.simulation);
3. undirected rings of N = 10, 30, 100, 300 agents with a different sinusoidal delay on
   every edge, at the default step: time, steps, breakpoints, peak memory of the call
   (tracemalloc) and the error against a run at dt / 4 (targets: N = 100 under 2 s,
   under 200 MB at N = 300);
4. jitcdde on the 3-agent problem (compilation and integration timed apart), with the
   ratio to lessonlib, or a message when jitcdde or a C compiler is missing.

``--quick`` runs a smaller version (for a smoke test): 5 s, rings of 10 and 30, no jitcdde.
"""

from __future__ import annotations

import resource
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

from lessonlib import delays, examples, graphs
from lessonlib.simulation import DEMO_DT, simulate

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import jitcdde_oracle

SINES = [(0.2, 0.05, 0.5), (0.12, 0.04, 0.7), (0.12, 0.04, 0.9)]
X0 = np.array([[1.0, 0.0], [-1.0, 2.0], [0.5, -1.0]])


def best_time(fn, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def table(header, rows):
    widths = [max(len(str(x)) for x in col) for col in zip(header, *rows, strict=True)]
    print("  ".join(str(h).rjust(w) for h, w in zip(header, widths, strict=True)))
    for row in rows:
        print("  ".join(str(x).rjust(w) for x, w in zip(row, widths, strict=True)))
    print()


def three_agents(t_end, repeat):
    system = examples.repaired().system
    profiles = [delays.Sinusoidal(*p) for p in SINES]
    ref = simulate(system, profiles, X0, t_end, dt=5e-4)
    rows, result = [], {}
    for dt in (None, 0.05, 0.04, 0.03, 0.02, DEMO_DT, 0.01):
        secs, tr = best_time(lambda dt=dt: simulate(system, profiles, X0, t_end, dt=dt), repeat)
        err = float(np.abs(tr.x - ref.at(tr.t)).max())
        rows.append(["default" if dt is None else dt, f"{tr.dt:.4f}", tr.t.size - 1,
                     f"{1e3 * secs:.1f}", f"{err:.2e}", "yes" if err <= 1e-6 else "no"])
        result[dt] = (secs, err)
    print(f"3 agents (repaired example), {t_end:g} s, sinusoidal delays {SINES}")
    table(["dt asked", "dt used", "steps", "ms", "max error", "<= 1e-6"], rows)
    return result


def readings(t_end):
    """Default step and DEMO_DT on the three readings of the example, three kinds of delay."""
    kinds = {"Figure 1 (constant)": list(examples.SIM_DELAYS),
             "sinusoidal": [delays.Sinusoidal(*p) for p in SINES], "zero": [0.0, 0.0, 0.0]}
    rows = []
    for ex in examples.all_examples():
        for kind, profiles in kinds.items():
            fine = simulate(ex.system, profiles, X0, t_end, dt=1e-3)
            scale = max(1.0, float(np.abs(fine.x).max()))
            row = [ex.name, kind]
            for dt in (None, DEMO_DT):
                secs, tr = best_time(
                    lambda dt=dt, p=profiles, s=ex.system: simulate(s, p, X0, t_end, dt=dt), 3)
                common = tr.t <= fine.t[-1]  # diverging runs stop at the size cap
                err = float(np.abs(tr.x[common] - fine.at(tr.t[common])).max()) / scale
                row += [f"{tr.dt:.4f}", f"{err:.1e}", f"{1e3 * secs:.0f}"]
            row.append(tr.verdict().status)
            rows.append(row)
    print(f"the three readings, {t_end:g} s: error / max(1, max|x|) against dt = 1e-3")
    table(["example", "delays", "default dt", "error", "ms", "DEMO_DT", "error", "ms",
           "verdict"], rows)


def ring_problem(N):
    base = examples.repaired().system
    system = base.replace(adjacency=graphs.undirected_ring(N))
    profiles = [delays.Sinusoidal(0.1, 0.03, 0.5, phase=k) for k in range(system.r)]
    x0 = np.random.default_rng(0).normal(size=(N, system.n))
    return system, profiles, x0


def peak_rss_mb():
    """High-water resident memory of this process (VmHWM; ru_maxrss where /proc is missing).

    ru_maxrss of a child process starts from its parent's value on Linux, VmHWM does not.
    """
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # kB on Linux


def rss_child(N, t_end):
    """In a fresh process: peak RSS after the imports and after one run (MB)."""
    system, profiles, x0 = ring_problem(N)
    before = peak_rss_mb()
    simulate(system, profiles, x0, t_end)
    after = peak_rss_mb()
    print(f"{before:.0f} {after:.0f}")


def rings(sizes, t_end):
    rows = []
    for N in sizes:
        system, profiles, x0 = ring_problem(N)
        simulate(system, profiles, x0, min(t_end, 1.0))  # warm up
        tracemalloc.start()
        t0 = time.perf_counter()
        tr = simulate(system, profiles, x0, t_end)
        secs = time.perf_counter() - t0
        peak = tracemalloc.get_traced_memory()[1] / 2**20
        tracemalloc.stop()
        t0 = time.perf_counter()
        tr = simulate(system, profiles, x0, t_end)
        secs = min(secs, time.perf_counter() - t0)
        child = subprocess.run([sys.executable, __file__, "--rss", str(N), str(t_end)],
                               capture_output=True, text=True, check=True)
        before, after = child.stdout.split()
        if N <= 100:
            fine = simulate(system, profiles, x0, t_end, dt=tr.dt / 4)
            err = f"{float(np.abs(tr.x - fine.at(tr.t)).max()):.2e}"
        else:
            err = "-"
        rows.append([N, system.r, f"{tr.dt:.4f}", tr.t.size - 1, tr.breakpoints.size,
                     f"{secs:.3f}", f"{peak:.0f}", f"{before} -> {after}", err])
    print(f"undirected rings, {t_end:g} s, tau_k = 0.1 + 0.03 sin(pi t + k), default dt")
    table(["N", "edges", "dt", "steps", "breakpoints", "s", "peak MB (tracemalloc)",
           "RSS MB (fresh process: imports -> run)", "error vs dt/4"], rows)


def jitcdde_comparison(t_end, ours, demo):
    ok, why = jitcdde_oracle.available()
    if not ok:
        print(f"jitcdde comparison skipped: {why}\n")
        return
    system = examples.repaired().system
    ts = np.linspace(0.0, t_end, 201)
    try:
        xj, compile_s, integrate_s = jitcdde_oracle.simulate(
            system, [jitcdde_oracle.sinusoid(*p) for p in SINES], X0, ts, max_delay=0.26)
    except jitcdde_oracle.Unavailable as exc:
        print(f"jitcdde comparison skipped: {exc}\n")
        return
    ref = simulate(system, [delays.Sinusoidal(*p) for p in SINES], X0, t_end, dt=5e-4)
    agree = float(np.abs(ref.at(ts) - xj).max())
    xl, _, loose_s = jitcdde_oracle.simulate(
        system, [jitcdde_oracle.sinusoid(*p) for p in SINES], X0, ts, max_delay=0.26, tol=1e-7)
    loose_err = float(np.abs(ref.at(ts) - xl).max())
    rows = [["jitcdde integration (atol = rtol = 1e-11)", f"{1e3 * integrate_s:.1f}",
             f"{integrate_s / ours:.2f}"],
            [f"jitcdde integration (1e-7: error {loose_err:.1e})", f"{1e3 * loose_s:.1f}",
             f"{loose_s / ours:.2f}"],
            ["jitcdde compile + integration", f"{1e3 * (compile_s + integrate_s):.1f}",
             f"{(compile_s + integrate_s) / ours:.2f}"],
            ["lessonlib simulate, default dt", f"{1e3 * ours:.1f}", "1.00"],
            [f"lessonlib simulate, DEMO_DT = {DEMO_DT}", f"{1e3 * demo:.1f}",
             f"{demo / ours:.2f}"]]
    print(f"jitcdde on the 3-agent problem ({t_end:g} s); max |lessonlib - jitcdde| = "
          f"{agree:.1e}")
    table(["run", "ms", "ratio to lessonlib"], rows)


def main(argv):
    if argv[:1] == ["--rss"]:
        rss_child(int(argv[1]), float(argv[2]))
        return
    quick = "--quick" in argv
    t_end = 5.0 if quick else 20.0
    res = three_agents(t_end, 2 if quick else 7)
    readings(t_end)
    rings((10, 30) if quick else (10, 30, 100, 300), t_end)
    if not quick:
        jitcdde_comparison(t_end, res[None][0], res[DEMO_DT][0])


if __name__ == "__main__":
    main(sys.argv[1:])
