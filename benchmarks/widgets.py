"""Per-move time of every lesson demo: set each control to a series of values, time each update.

    python benchmarks/widgets.py [--repeat R]

Each move is one ``control.value = v`` (the observers run synchronously, exactly as when the
browser sends a slider move to the kernel), timed from the assignment to the new PNG. The
target is < 0.2 s per move on the paper's 3-agent example (``benchmarks/sliders.py`` compares
a move with the reference commit, in the kernel and in JupyterLab). Prints one row per control:
moves, median, 90th percentile and worst wall-clock time, the median CPU time of this
process (what an idle machine would take; the two differ when other jobs share the cores,
so the load average is printed too), and the share spent computing vs drawing.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import matplotlib

matplotlib.use("Agg")

from lessonlib.teach import widgets

TARGET = 0.2


def moves():
    """(demo factory, control, values) triples: what a lecturer would do on the 3-agent example."""
    ex = list(widgets._EXAMPLES)
    return [
        ("graph_demo", widgets.graph_demo, "edge", [True, False] * 4,
         {"listener": 0, "source": 2}),
        ("graph_demo", widgets.graph_demo, "family",
         ["directed path", "undirected ring", "star", widgets.PAPER_GRAPH], {}),
        ("graph_demo", widgets.graph_demo, "N", [3, 4, 5, 6], {"family": "undirected ring"}),
        ("modes_demo", lambda: widgets.modes_demo("repaired gain"), "K11",
         [1.0, 1.2, 1.4, 1.6, 1.8, 2.0, -0.5, 0.5], {}),
        ("modes_demo", lambda: widgets.modes_demo("repaired gain"), "K12",
         [-3.0, -2.5, -2.0, -1.5, 0.5, -4.0], {}),
        ("modes_demo", widgets.modes_demo, "example", ex[1:] + ex, {}),
        ("modes_demo", widgets.modes_demo, "graph",
         ["undirected ring", "star", widgets.PAPER_GRAPH], {}),
        ("inequality_demo", widgets.inequality_demo, "tau",
         [0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 1.0, 0.0], {}),
        ("inequality_demo", widgets.inequality_demo, "seed", list(range(1, 9)), {}),
        ("inequality_demo", widgets.inequality_demo, "family",
         ["polynomial", "damped oscillation", "affine", "constant", "trigonometric"], {}),
        ("inequality_demo", widgets.inequality_demo, "h2", [1.5, 2.0, 2.5, 3.0, 1.0], {}),
        ("theorem1_demo", widgets.theorem1_demo, "taubar1",
         [0.0, 0.05, 0.15, 0.25, 0.35, 0.6, widgets.TAUBAR_MAX, 0.1], {}),
        ("theorem1_demo", widgets.theorem1_demo, "mu1",
         [0.0, 0.3, 0.6, 0.9, widgets.MU_MAX, 0.7], {}),
        ("theorem1_demo", widgets.theorem1_demo, "variant", ["sound", "paper"], {}),
        ("theorem1_demo", widgets.theorem1_demo, "structure", ["full", "kron"], {}),
        ("theorem1_demo", widgets.theorem1_demo, "example",
         ["alternative reading", "paper (as printed)", "repaired gain"], {}),
        ("example_demo", widgets.example_demo, "tau1",
         [0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.6, 0.8, 0.25], {}),
        ("example_demo", widgets.example_demo, "tau3",
         [0.0, 0.1, 0.3, 0.5, 0.8, 0.16], {"kind": "time-varying", "rate": 0.5}),
        ("example_demo", widgets.example_demo, "rate", [0.0, 0.3, 0.6, 0.9, 0.95, 0.5],
         {"kind": "time-varying"}),
        ("example_demo", widgets.example_demo, "example",
         ["alternative reading", "paper (as printed)", "repaired gain"], {}),
        ("example_demo", widgets.example_demo, "structure", ["full", "kron"], {}),
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=2, help="passes over each value list")
    args = parser.parse_args()
    header = (f"{'demo':16} {'control':9} {'moves':>5} {'median':>8} {'p90':>8} {'worst':>8} "
              f"{'cpu':>8} {'compute':>8} {'draw':>8}  verdict of the last move")
    if hasattr(os, "getloadavg"):
        print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(header)
    print("-" * len(header))
    worst_all = 0.0
    cache: dict[str, object] = {}
    for label, factory, control, values, setup in moves():
        key = f"{label}:{id(factory)}"
        demo = cache.setdefault(key, factory())
        demo.set(**setup) if setup else None
        times, cpu, comp, draw = [], [], [], []
        for _ in range(args.repeat):
            for v in values:
                start, cpu0 = time.perf_counter(), time.process_time()
                demo.controls[control].value = v
                times.append(time.perf_counter() - start)
                cpu.append(time.process_time() - cpu0)
                comp.append(demo.timings.get("compute", float("nan")))
                draw.append(demo.timings.get("draw", float("nan")))
        q = statistics.quantiles(times, n=10)
        worst_all = max(worst_all, max(times))
        print(f"{label:16} {control:9} {len(times):5d} {statistics.median(times):8.3f} "
              f"{q[-1]:8.3f} {max(times):8.3f} {statistics.median(cpu):8.3f} "
              f"{statistics.median(comp):8.3f} "
              f"{statistics.median(draw):8.3f}  {demo.outcome}")
    print(f"\nseconds per move; worst over all moves {worst_all:.3f} s "
          f"({'within' if worst_all < TARGET else 'ABOVE'} the {TARGET} s target)")
    demo = cache.get(f"theorem1_demo:{id(widgets.theorem1_demo)}") or widgets.theorem1_demo()
    demo.set(example="repaired gain", variant="paper", structure="kron", taubar1=0.1,
             taubar2=0.1, taubar3=0.0, mu1=0.7)
    for rays in (8, 16):
        demo.n_rays = rays
        demo._regions.clear()
        start = time.perf_counter()
        demo.compute_region()
        print(f"theorem1_demo certified-region button, {rays} rays: "
              f"{time.perf_counter() - start:.2f} s (a button, not a slider: shows it is busy)")


if __name__ == "__main__":
    main()
