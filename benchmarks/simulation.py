"""Speed, accuracy and memory of lessonlib.simulation.simulate, before and after, in one run.

    python benchmarks/simulation.py [--quick] [--before COMMIT | --no-before]

Each measurement runs in a fresh interpreter, once with this tree's lessonlib ("after") and
once with the lessonlib of ``COMMIT`` ("before"; default ``1306bf0~1``, the last commit of
the previous simulation), extracted with ``git archive`` into a temporary directory, on the
same machine under the same load. It prints:

1. the repaired 3-agent example over 20 s, sinusoidal delays: time (best of 7), steps and
   max error against ``dt = 5e-4``, for the default step, fixed steps and DEMO_DT (targets:
   error <= 1e-6 at the default step, about 30 ms or less at DEMO_DT);
2. the three readings of the example with the delays of Figure 1, sinusoidal delays and none:
   error / max(1, max |x|) against ``dt = 1e-3`` and time, at the default step and DEMO_DT,
   and the verdict;
3. the observed order (log2 of successive error ratios, dt = 0.04, 0.02, 0.01; 0.02 ... 0.005
   for the sawtooth) for constant, sinusoidal, sawtooth and random piecewise-linear delays
   (target: >= 3.5);
4. undirected rings of N = 10, 30, 100, 300 agents, a different sinusoidal delay per edge,
   20 s at the default step: time, steps, breakpoints, peak memory of the call
   (tracemalloc) and the error against ``dt / 4`` (targets: N = 100 under 2 s, memory
   growing like steps x N x n);
5. jitcdde on the 3-agent problem (compiled C, adaptive), or why it was skipped.

``--quick`` (a smoke test): 5 s runs, rings of 10 and 30, no jitcdde.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve()
sys.path[:0] = [str(HERE.parent), str(HERE.parents[1] / "tests")]
import _reference  # noqa: E402

SINES = [(0.2, 0.05, 0.5), (0.12, 0.04, 0.7), (0.12, 0.04, 0.9)]
X0 = np.array([[1.0, 0.0], [-1.0, 2.0], [0.5, -1.0]])


def _best(fn, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _ring(N):
    from lessonlib import delays, examples, graphs

    ring = graphs.ring(N, directed=False) if hasattr(graphs, "ring") else graphs.undirected_ring(N)
    system = examples.repaired().system.replace(adjacency=ring)
    profiles = [delays.Sinusoidal(0.1, 0.03, 0.5, phase=k) for k in range(system.r)]
    return system, profiles, np.random.default_rng(0).normal(size=(N, system.n))


def measure(quick="", sizes="10,30,100,300"):
    """Every figure of the tables, for the lessonlib on sys.path (JSON-ready)."""
    from lessonlib import delays, examples
    from lessonlib.simulation import DEMO_DT, simulate
    delays_ = delays if hasattr(delays, "Sawtooth") else __import__("oracles")  # moved there

    t_end, out = (5.0 if quick else 20.0), {}
    system = examples.repaired().system
    sines = [delays.Sinusoidal(*p) for p in SINES]
    ref = simulate(system, sines, X0, t_end, dt=5e-4)
    for dt in (None, 0.04, 0.02, DEMO_DT, 0.01):
        secs, tr = _best(lambda dt=dt: simulate(system, sines, X0, t_end, dt=dt), 7)
        out[f"three {dt}"] = [1e3 * secs, tr.t.size - 1, float(np.abs(tr.x - ref.at(tr.t)).max())]
    kinds = {"Figure 1": list(examples.SIM_DELAYS), "sinusoidal": sines, "zero": [0.0] * 3}
    for ex in examples.all_examples():
        for kind, profiles in kinds.items():
            fine = simulate(ex.system, profiles, X0, t_end, dt=1e-3)
            scale = max(1.0, float(np.abs(fine.x).max()))
            row = []
            for dt in (None, DEMO_DT):
                secs, tr = _best(lambda dt=dt, p=profiles, s=ex.system: simulate(
                    s, p, X0, t_end, dt=dt), 3)
                common = tr.t <= fine.t[-1]  # an old run may stop at its size cap
                row += [float(np.abs(tr.x[common] - fine.at(tr.t[common])).max()) / scale,
                        1e3 * secs]
            out[f"reading {ex.name}/{kind}"] = [*row, tr.verdict().status]
    orders = {"constant": list(examples.SIM_DELAYS), "sinusoidal": sines,
              "sawtooth": [delays_.Sawtooth(0.1, 0.25, 0.7), delays_.Sawtooth(0.05, 0.16, 0.8,
                           offset=0.05), delays_.Sawtooth(0.08, 0.16, 0.5)],
              "random piecewise-linear": [delays_.RandomPiecewiseLinear(0.1, 0.3, 0.5, segment=0.7,
                                                                       seed=k) for k in range(3)]}
    for kind, profiles in orders.items():
        steps, fine = ((0.02, 0.01, 0.005), 0.001) if kind == "sawtooth" else ((0.04, 0.02, 0.01),
                                                                                0.0025)
        ref = simulate(system, profiles, X0, 4.0, dt=fine)
        errs = [float(np.abs((tr := simulate(system, profiles, X0, 4.0, dt=h)).x
                             - ref.at(tr.t)).max()) for h in steps]
        out[f"order {kind}"] = np.log2(np.array(errs[:-1]) / errs[1:]).tolist()
    for N in map(int, sizes.split(",")):
        system, profiles, x0 = _ring(N)
        simulate(system, profiles, x0, 1.0)  # warm up
        tracemalloc.start()
        t0 = time.perf_counter()
        tr = simulate(system, profiles, x0, t_end)
        secs = time.perf_counter() - t0
        peak = tracemalloc.get_traced_memory()[1] / 2**20
        tracemalloc.stop()
        secs = min(secs, _best(lambda s=system, p=profiles, x=x0: simulate(s, p, x, t_end), 1)[0])
        err = (float(np.abs(tr.x - simulate(system, profiles, x0, t_end, dt=tr.dt / 4)
                            .at(tr.t)).max()) if N <= 100 else float("nan"))
        out[f"ring {N}"] = [secs, tr.t.size - 1, int(np.size(tr.breakpoints)), peak, err,
                            tr.t.size * N * system.n * 8 / 2**20]
    return out


def jitcdde_figures(t_end):
    """jitcdde's times and its agreement with this tree's lessonlib (or why it is skipped)."""
    import jitcdde_oracle as J

    from lessonlib import delays, examples
    from lessonlib.simulation import DEMO_DT, simulate

    ok, why = J.available()
    if not ok:
        return why
    t_end = float(t_end)
    system, ts = examples.repaired().system, np.linspace(0.0, t_end, 201)
    try:
        xj, compile_s, integrate_s = J.simulate(system, [J.sinusoid(*p) for p in SINES], X0, ts,
                                                max_delay=0.26)
    except J.Unavailable as exc:
        return str(exc)
    sines = [delays.Sinusoidal(*p) for p in SINES]
    ours, tr = _best(lambda: simulate(system, sines, X0, t_end), 7)
    demo, _ = _best(lambda: simulate(system, sines, X0, t_end, dt=DEMO_DT), 7)
    return {"compile ms": 1e3 * compile_s, "integrate ms": 1e3 * integrate_s,
            "lessonlib ms": 1e3 * ours, "DEMO_DT ms": 1e3 * demo,
            "max |lessonlib - jitcdde|": float(np.abs(tr.at(ts) - xj).max())}


def table(title, header, rows):
    print(title)
    cells = [[str(c) for c in header]] + [[str(c) for c in row] for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    for r in cells:
        print("  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)))
    print()


def report(after, before):
    both = [("after", after)] + ([("before", before)] if before else [])
    g = f"{{:.{3}g}}".format
    rows = [[k.split()[1], name, g(v[0]), v[1], f"{v[2]:.2e}", "yes" if v[2] <= 1e-6 else "no"]
            for k in after if k.startswith("three") for name, res in both for v in [res[k]]]
    table("1. 3 agents (repaired), sinusoidal delays: the default step ('None'), fixed steps",
          ["dt", "tree", "ms", "steps", "max error", "<= 1e-6"], rows)
    rows = [[k.split(" ", 1)[1], name, *(f"{x:.1e}" if i % 2 == 0 else f"{x:.0f}" for i, x in
                                        enumerate(v[:4])), v[4]]
            for k in after if k.startswith("reading") for name, res in both for v in [res[k]]]
    table("2. the three readings: error / max(1, max |x|) against dt = 1e-3",
          ["example/delays", "tree", "default: error", "ms", "DEMO_DT: error", "ms", "verdict"],
          rows)
    rows = [[k.split(" ", 1)[1], name, " ".join(f"{o:.2f}" for o in res[k])]
            for k in after if k.startswith("order") for name, res in both]
    table("3. observed order (target >= 3.5)", ["delays", "tree", "orders"], rows)
    rows = [[k.split()[1], name, f"{v[0]:.3f}", v[1], v[2], f"{v[3]:.0f}", f"{v[4]:.1e}",
             f"{v[5]:.0f}"] for k in after if k.startswith("ring") for name, res in both
            for v in [res[k]]]
    table("4. undirected rings, tau_k = 0.1 + 0.03 sin(pi t + k), default step",
          ["N", "tree", "s", "steps", "breakpoints", "peak MB", "error vs dt/4",
           "MB of one steps x N x n array"], rows)


def main(argv):
    quick = "--quick" in argv
    commit = argv[argv.index("--before") + 1] if "--before" in argv else "1306bf0~1"
    sizes = "10,30" if quick else "10,30,100,300"
    after = _reference.run(None, HERE, "measure", "1" if quick else "", sizes)
    before = None
    if "--no-before" not in argv:
        with tempfile.TemporaryDirectory(prefix="lessonlib-before-") as tmp:
            tar = subprocess.run(["git", "-C", str(HERE.parents[1]), "archive", commit,
                                  "lessonlib"], check=True, capture_output=True).stdout
            subprocess.run(["tar", "-x", "-C", tmp], input=tar, check=True)
            before = _reference.run(Path(tmp), HERE, "measure", "1" if quick else "", sizes)
    print(f"after: this tree; before: {commit if before else '(not run)'}\n")
    report(after, before)
    if not quick:
        jit = _reference.run(None, HERE, "jitcdde_figures", "20")
        print("5. jitcdde on the 3-agent problem, 20 s:", jit if isinstance(jit, str) else
              ", ".join(f"{k} {v:.3g}" for k, v in jit.items()))


if __name__ == "__main__":
    main(sys.argv[1:])
