"""Per-move time of every lesson demo, in the kernel: set a control, time until the new PNG.

    python benchmarks/widgets.py [--repeat R]

Each move is one ``control.value = v`` (the observers run synchronously, exactly as when the
browser sends a slider move to the kernel), timed from the assignment to the new PNG. Target:
well under 0.2 s per slider move on the paper's 3-agent example. Prints per control the
median, 90th percentile and worst wall-clock time, the median CPU time of this process, and
the share spent computing vs drawing (Agg draw + PNG) and how many moves drew in full (limits
or ticks changed); the load average says whether other jobs shared the cores.
``--only example_demo`` times one demo.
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
        ("modes_demo", demos.modes_demo, "example", list(demos._EXAMPLES), {}),
        ("inequality_demo", demos.inequality_demo, "tau", [0.1, 0.3, 0.5, 0.7, 0.9, 1.0, 0.0],
         {}),
        ("inequality_demo", demos.inequality_demo, "seed", list(range(1, 8)), {}),
        ("inequality_demo", demos.inequality_demo, "h2", [1.5, 2.0, 3.0, 1.0], {}),
        ("theorem1_demo", demos.theorem1_demo, "taubar1",
         [0.0, 0.05, 0.15, 0.25, 0.35, 0.6, 1.0, 0.1], {}),
        ("theorem1_demo", demos.theorem1_demo, "mu1", [0.0, 0.3, 0.6, 0.9, 0.99, 0.7], {}),
        ("theorem1_demo", demos.theorem1_demo, "variant", ["paper", "sound"], {}),
        ("theorem1_demo", demos.theorem1_demo, "structure", ["full", "kron"], {}),
        ("theorem1_demo", demos.theorem1_demo, "example", list(demos._EXAMPLES)[::-1], {}),
        # the example demo: small slider steps, then jumps and the smallest delays (slower)
        ("example_demo", demos.example_demo, "tau1", [0.26, 0.27, 0.28, 0.29, 0.3, 0.29, 0.28,
                                                      0.27], {"kind": "constant"}),
        ("example_demo", demos.example_demo, "tau2", [0.17, 0.18, 0.19, 0.2, 0.19, 0.18], {}),
        ("example_demo", demos.example_demo, "rate", [0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9],
         {"kind": "time-varying"}),
        ("example_demo", demos.example_demo, "tau1", [0.26, 0.27, 0.28, 0.29, 0.3, 0.29],
         {"rate": 0.5}),
        ("example_demo", demos.example_demo, "tau1", [0.0, 1.0, 0.5, 0.1, 0.05, 0.25],
         {"kind": "constant"}),
        ("example_demo", demos.example_demo, "tau1", [0.0, 1.0, 0.5, 0.1, 0.05, 0.25],
         {"kind": "time-varying"}),
        ("example_demo", demos.example_demo, "tau1", [0.04, 0.03, 0.02, 0.01, 0.0],
         {"kind": "constant"}),
        ("example_demo", demos.example_demo, "tau1", [0.04, 0.03, 0.02, 0.01, 0.0],
         {"kind": "time-varying"}),
        ("example_demo", demos.example_demo, "kind", ["time-varying", "constant"],
         {"tau1": 0.25}),
        ("example_demo", demos.example_demo, "structure", ["full", "kron"], {}),
        ("example_demo", demos.example_demo, "variant", ["paper", "sound"], {}),
        ("example_demo", demos.example_demo, "example", list(demos._EXAMPLES), {}),
        # the hierarchy demo (lesson 07): a lookup and the roots at the point per move
        ("hierarchy_demo", demos.hierarchy_demo, "scale",
         [0.3, 0.6, 0.9, 1.2, 1.5, 1.8, 2.1, 2.4], {}),
        ("hierarchy_demo", demos.hierarchy_demo, "ray", [1, 2, 3, 4, 0], {}),
        ("hierarchy_demo", demos.hierarchy_demo, "order", [0, 1], {}),
        ("hierarchy_demo", demos.hierarchy_demo, "structure", ["kron", "full"], {}),
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=2, help="passes over each value list")
    parser.add_argument("--only", nargs="*", help="only these demos (e.g. example_demo)")
    args = parser.parse_args()
    if hasattr(os, "getloadavg"):
        print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    header = (f"{'demo':16} {'control':9} {'values':11} {'moves':>5} {'median':>7} {'p90':>7} "
              f"{'worst':>7} {'cpu':>7} {'compute':>7} {'draw':>7} {'full':>4}  status after "
              "the last move")
    print(header + "\n" + "-" * len(header))
    cache, worst_slider = {}, 0.0
    for label, factory, control, values, setup in moves():
        if args.only and label not in args.only:
            continue
        if label not in cache:  # built once per demo (hierarchy_demo computes its regions)
            start = time.perf_counter()
            cache[label] = factory()
            print(f"{label}: built in {time.perf_counter() - start:.2f} s")
        demo = cache[label]
        demo.set(**setup) if setup else None
        times, cpu, comp, draw, full = [], [], [], [], 0
        for _ in range(args.repeat):
            for v in values:
                start, cpu0 = time.perf_counter(), time.process_time()
                demo.controls[control].value = v
                times.append(time.perf_counter() - start)
                cpu.append(time.process_time() - cpu0)
                comp.append(demo.timings.get("compute", float("nan")))
                draw.append(demo.timings.get("draw", float("nan")))
                full += bool(demo.timings.get("full draw"))
        if isinstance(demo.controls[control].value, (int, float)) and control != "edge":
            worst_slider = max(worst_slider, statistics.median(times))
        q = statistics.quantiles(times, n=10)
        shown = (f"{min(values):g}..{max(values):g}" if all(
            isinstance(v, float) for v in values) else f"{len(values)} choices")
        print(f"{label:16} {control:9} {shown:11} {len(times):5d} "
              f"{statistics.median(times):7.3f} {q[-1]:7.3f} {max(times):7.3f} "
              f"{statistics.median(cpu):7.3f} {statistics.median(comp):7.3f} "
              f"{statistics.median(draw):7.3f} {full:4d}  {demo.status_text[:60]}")
    print(f"\nseconds per move; the slowest slider's median {worst_slider:.3f} s "
          f"({'within' if worst_slider < TARGET else 'ABOVE'} the {TARGET} s target)")
    if "theorem1_demo" not in cache:
        return
    demo = cache["theorem1_demo"]
    start = time.perf_counter()
    demo.compute_region()
    print(f"theorem1_demo certified-region button, {demo.n_rays} rays: "
          f"{time.perf_counter() - start:.2f} s (a button: '⏳' in the status line meanwhile)")


if __name__ == "__main__":
    main()
