"""Per-move time of every lesson demo, in the kernel: set a control, time until the new PNG.

    python benchmarks/widgets.py [--repeat R]

Each move is one ``control.value = v`` (the observers run synchronously, exactly as when the
browser sends a slider move to the kernel), timed from the assignment to the new PNG. Target:
well under 0.2 s per slider move on the paper's 3-agent example. Prints per control the
median, 90th percentile and worst wall-clock time, the median CPU time of this process, and
the share spent computing vs drawing (Agg draw + PNG); the load average says whether other
jobs shared the cores.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from lessonlib.teach import demos

TARGET = 0.2


def moves():
    """(demo, control, values, setup): what a lecturer does on the 3-agent example."""
    return [
        ("graph_demo", demos.graph_demo, "edge", [True, False] * 4, {"listener": 1, "source": 3}),
        ("graph_demo", demos.graph_demo, "N", [3, 4, 5, 6, 10, 2],
         {"family": "undirected ring"}),
        ("graph_demo", demos.graph_demo, "family", ["directed path", "complete",
                                                    "paper's graph"], {}),
        ("modes_demo", demos.modes_demo, "K11", [1.0, 1.2, 1.4, 1.6, -0.5, 0.5, -6.0, 6.0], {}),
        ("modes_demo", demos.modes_demo, "example", list(demos.EXAMPLES), {}),
        ("inequality_demo", demos.inequality_demo, "tau", [0.1, 0.3, 0.5, 0.7, 0.9, 1.0, 0.0],
         {}),
        ("inequality_demo", demos.inequality_demo, "seed", list(range(1, 8)), {}),
        ("inequality_demo", demos.inequality_demo, "h2", [1.5, 2.0, 3.0, 1.0], {}),
        ("theorem1_demo", demos.theorem1_demo, "taubar1",
         [0.0, 0.05, 0.15, 0.25, 0.35, 0.6, 1.0, 0.1], {}),
        ("theorem1_demo", demos.theorem1_demo, "mu1", [0.0, 0.3, 0.6, 0.9, 0.99, 0.7], {}),
        ("theorem1_demo", demos.theorem1_demo, "variant", ["paper", "sound"], {}),
        ("theorem1_demo", demos.theorem1_demo, "structure", ["full", "kron"], {}),
        ("theorem1_demo", demos.theorem1_demo, "example", list(demos.EXAMPLES)[::-1], {}),
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=2, help="passes over each value list")
    args = parser.parse_args()
    if hasattr(os, "getloadavg"):
        print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    header = (f"{'demo':16} {'control':9} {'moves':>5} {'median':>7} {'p90':>7} {'worst':>7} "
              f"{'cpu':>7} {'compute':>7} {'draw':>7}  status after the last move")
    print(header + "\n" + "-" * len(header))
    cache, worst_slider = {}, 0.0
    for label, factory, control, values, setup in moves():
        demo = cache.setdefault(label, factory())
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
        if isinstance(demo.controls[control].value, (int, float)) and control != "edge":
            worst_slider = max(worst_slider, statistics.median(times))
        q = statistics.quantiles(times, n=10)
        print(f"{label:16} {control:9} {len(times):5d} {statistics.median(times):7.3f} "
              f"{q[-1]:7.3f} {max(times):7.3f} {statistics.median(cpu):7.3f} "
              f"{statistics.median(comp):7.3f} {statistics.median(draw):7.3f}  "
              f"{demo.status_text[:60]}")
    print(f"\nseconds per move; the slowest slider's median {worst_slider:.3f} s "
          f"({'within' if worst_slider < TARGET else 'ABOVE'} the {TARGET} s target)")
    demo = cache["theorem1_demo"]
    start = time.perf_counter()
    demo.compute_region()
    print(f"theorem1_demo certified-region button, {demo.n_rays} rays: "
          f"{time.perf_counter() - start:.2f} s (a button: '⏳' in the status line meanwhile)")


if __name__ == "__main__":
    main()
