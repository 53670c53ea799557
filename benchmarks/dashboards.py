"""What the projector layout costs, and how fast the Voila dashboards answer in a browser.

    python benchmarks/dashboards.py [--moves M] [--no-browser]

Part 1 (in this process): per-move time and PNG size of the two dashboard demos, plain and
with ``for_projector(1.5)`` (2.25x the pixels). Part 2 (needs Debian's chromium and
Playwright): Voila serving ``notebooks/dashboards/`` (``tasks.voila_command``), the time from
opening a dashboard to its first verdict, and the round trip of one keyboard move (PageUp on
a delay slider, until the new picture is in the page), median and worst over M moves.
"""

from __future__ import annotations

import argparse
import importlib.util
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import lessonlib as ll

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
from headless_browser import ARGS, CHROMIUM, local_only  # noqa: E402

DEMOS = {  # dashboard -> (factory, delay control pushed, its description)
    "theorem1": (ll.teach.demos.theorem1_demo, "taubar1", "τ̄1"),
    "numerical_example": (ll.teach.demos.example_demo, "tau2", "τ2"),
}


def in_process(moves: int) -> None:
    print(f"{'dashboard':<18} {'layout':<10} {'move median':>12} {'worst':>8} {'PNG':>9}")
    for name, (factory, control, _) in DEMOS.items():
        for layout in ("plain", "projector"):
            demo = factory()
            if layout == "projector":
                demo.for_projector(1.5)
            ctl, times = demo.controls[control], []
            for _ in range(moves):
                start = time.perf_counter()
                ctl.value = round(ctl.value + 5 * ctl.step, 6)
                times.append(time.perf_counter() - start)
            print(f"{name:<18} {layout:<10} {statistics.median(times) * 1e3:>9.0f} ms "
                  f"{max(times) * 1e3:>5.0f} ms {len(demo.png()) / 1e3:>6.0f} kB")


def in_browser(moves: int) -> None:
    from playwright.sync_api import sync_playwright

    spec = importlib.util.spec_from_file_location("tasks", ROOT / "tasks.py")
    tasks = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tasks)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = subprocess.Popen(tasks.voila_command(sys.executable, port), cwd=ROOT,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        for _ in range(300):
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                time.sleep(0.2)
        print(f"\n{'dashboard':<18} {'first verdict':>14} {'move median':>12} {'worst':>8}")
        with sync_playwright() as p, tempfile.TemporaryDirectory() as profile:
            ctx = local_only(p.chromium.launch_persistent_context(
                profile, executable_path=CHROMIUM, headless=True, args=ARGS,
                viewport={"width": 1600, "height": 1200}))
            for name, (_, _, label) in DEMOS.items():
                page = ctx.new_page()
                start = time.perf_counter()
                page.goto(f"http://127.0.0.1:{port}/voila/render/{name}.ipynb",
                          timeout=120_000)
                page.locator(".lessonlib-verdict").wait_for(timeout=120_000)
                first = time.perf_counter() - start
                img = page.locator(".lessonlib-projector img")
                slider = page.locator(".widget-slider").filter(has=page.locator(
                    ".widget-label", has_text=label))
                slider.locator(".noUi-handle").focus()
                times = []
                for _ in range(moves):
                    src = img.get_attribute("src")
                    t0 = time.perf_counter()
                    page.keyboard.press("PageUp")
                    page.wait_for_function(
                        "old => document.querySelector('.lessonlib-projector img').src !== old",
                        arg=src, timeout=30_000)
                    times.append(time.perf_counter() - t0)
                print(f"{name:<18} {first:>12.1f} s {statistics.median(times) * 1e3:>9.0f} ms "
                      f"{max(times) * 1e3:>5.0f} ms")
                page.close()
            ctx.close()
    finally:
        server.terminate()
        server.wait(timeout=20)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--moves", type=int, default=8)
    parser.add_argument("--no-browser", action="store_true")
    args = parser.parse_args()
    in_process(args.moves)
    if args.no_browser:
        return
    if not Path(CHROMIUM).exists():
        print(f"\n(no {CHROMIUM}: the browser part is skipped)")
        return
    in_browser(args.moves)


if __name__ == "__main__":
    main()
