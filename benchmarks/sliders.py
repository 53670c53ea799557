"""A slider move on the 3-agent example, now and at the reference commit, in one run.

    python benchmarks/sliders.py [--moves M] [--rounds R] [--no-browser] [--ref COMMIT]

Two demos on the paper's 3-agent example, as a lecturer drives them: lesson 04's Theorem 1
demo (PageUp on the delay bound τ̄1 from 0.1: the LMI is solved and verified at each
step) and lesson 05's numerical example (PageUp on the delay τ2 from 0.16: a simulation,
Theorem 1 and the exact roots at each step). Each move adds 0.025 (PageUp: five steps of
0.005), so no move repeats an earlier one (no cache answers it).

(a) In the kernel: each move is ``control.value = v`` (the observers run synchronously,
exactly as when the browser's message reaches the kernel), timed until the callback
returns, i.e. until the last widget update of the move has been sent. Where the demo sends
its picture before the rest of the answer, the time to the picture is shown too.

(b) In JupyterLab 4 with headless chromium (Debian's /usr/bin/chromium through Playwright):
JupyterLab serves the checkout's root (the flags of ``tasks.py lab``, on a free port), a
notebook displays the demo, and the page records with ``performance.now()`` the key press
(PageUp on the slider's handle), the moment the new picture is in the page (the <img> has
a new ``src``) and the moment the move is over (no "⏳" left in the demo's output).

Both commits run in the same run, alternately (``--rounds`` times each), each in a fresh
interpreter (``benchmarks/_reference.py`` makes a worktree of the reference commit), with
the kernel importing that commit's lessonlib. The figures are medians over every move of
every round; the ratio is reference / now (2.0: twice as fast now). The load average is
printed: the machine is shared, so only ratios measured side by side mean much.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _reference

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
from headless_browser import ARGS, CHROMIUM, local_only
from headless_lab import headless_lab

ROOT = Path(__file__).resolve().parents[1]
STEP = 0.025  # one PageUp: five slider steps of 0.005
SETTLE_S = 3.0  # after building a demo: background compiles (if any) finish meanwhile

#: demo -> (control moved, its label in the page, its starting value)
DEMOS = {"theorem1": ("taubar1", "τ̄1", 0.1), "example": ("tau2", "τ2", 0.16)}

# The layout is read from the files of the lessonlib imported (the editable install's
# import hook would find lessonlib.teach in this checkout even for the reference's package).
CELL = """\
import importlib, pathlib, time
import lessonlib
layer = "lessonlib.teach" if (pathlib.Path(lessonlib.__file__).parent / "teach").is_dir() \\
    else "lessonlib"
try:  # lessonlib.teach.demos, or the older layout's lessonlib.teach.widgets
    module = importlib.import_module(layer + ".demos")
except ImportError:
    module = importlib.import_module(layer + "{module}")
demo = module.{factory}()
time.sleep({settle})
demo"""
FACTORIES = {"theorem1": (".widgets", "theorem1_demo"),  # older layouts; now teach.demos
             "example": (".example_demo", "example_demo")}


def _factory(name: str):
    import importlib

    import lessonlib

    layer = ("lessonlib.teach" if (Path(lessonlib.__file__).parent / "teach").is_dir() else
             "lessonlib")
    module, factory = FACTORIES[name]
    try:
        return getattr(importlib.import_module(layer + ".demos"), factory)
    except ImportError:
        return getattr(importlib.import_module(layer + module), factory)


def kernel_moves(name: str, moves: str) -> dict:
    """Time ``moves`` PageUp-sized moves of a demo in this interpreter (JSON-ready result)."""
    import matplotlib

    matplotlib.use("Agg")
    control, _, start = DEMOS[name]
    demo = _factory(name)()
    time.sleep(SETTLE_S)
    ctl = demo.controls[control]
    total, picture, cpu = [], [], []
    for k in range(1, int(moves) + 1):
        value = round(start + STEP * k, 6)
        t0, c0 = time.perf_counter(), time.process_time()
        ctl.value = value
        total.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        picture.append(demo.timings.get("picture", total[-1]))
    verdict = getattr(demo, "status_text", None) or str(getattr(demo.verdict, "text", ""))
    return {"total": total, "picture": picture, "cpu": cpu, "last": verdict}


# ------------------------------------------------------------------------- browser
def _notebook(name: str) -> str:
    module, factory = FACTORIES[name]
    source = CELL.format(module=module, factory=factory, settle=SETTLE_S)
    cells = [{"cell_type": "code", "id": "demo", "metadata": {}, "source": source,
              "execution_count": None, "outputs": []}]
    return json.dumps({"cells": cells, "nbformat": 4, "nbformat_minor": 5, "metadata": {
        "kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}}})


_RECORDER = """(label) => {
  const out = [...document.querySelectorAll('.jp-OutputArea-output')]
    .find(o => o.querySelector('img') && o.innerText.includes(label));
  window.__move = {key: 0, picture: 0, done: 0, src: ''};
  document.addEventListener('keydown', () => {
    window.__move = {key: performance.now(), picture: 0, done: 0,
                     src: out.querySelector('img').src};
  }, true);
  const check = () => {
    const m = window.__move;
    if (!m.key) return;
    const img = out.querySelector('img');
    if (!m.picture && img && img.src !== m.src) m.picture = performance.now();
    if (m.picture && !m.done && !out.innerText.includes('⏳')) m.done = performance.now();
  };
  new MutationObserver(check).observe(out, {subtree: true, childList: true, attributes: true,
                                            characterData: true});
  return !!out;
}"""


def browser_moves(context, tree: Path, name: str, moves: int, shots: Path, tag: str) -> dict:
    """JupyterLab on ``tree`` (its lessonlib in the kernel): time PageUp moves of a demo."""
    _, label, _ = DEMOS[name]
    bench = tree / "artifacts" / "bench"
    bench.mkdir(parents=True, exist_ok=True)
    (bench / f"sliders_{name}.ipynb").write_text(_notebook(name))
    with headless_lab(sys.executable, tree, "bench", pythonpath=str(tree)) as port:
        page = None
        try:
            page = context.new_page()
            page.goto(f"http://127.0.0.1:{port}/lab/tree/artifacts/bench/sliders_{name}.ipynb"
                      "?token=bench&reset", timeout=120_000)
            page.wait_for_selector(".jp-Notebook .jp-Cell", timeout=120_000)
            img = page.locator(".jp-OutputArea-output img").first
            for attempt in range(3):  # the first key press can reach a kernel still starting
                page.wait_for_function("() => document.body.innerText.includes('| Idle')",
                                       timeout=120_000)
                page.locator(".jp-Cell .jp-InputArea-editor").first.click()
                page.keyboard.press("Shift+Enter")
                try:
                    img.wait_for(timeout=90_000)
                    break
                except Exception:
                    page.screenshot(path=str(shots / f"sliders-{name}-{tag}-no-demo.png"))
                    if attempt == 2:
                        raise
            page.wait_for_timeout(SETTLE_S * 1000 + 1000)
            assert page.evaluate(_RECORDER, label), "the demo's output was not found"
            slider = page.locator(".widget-slider").filter(
                has=page.locator(".widget-label", has_text=label)).first
            slider.locator(".noUi-handle").focus()
            picture, done = [], []
            for _ in range(moves):
                page.keyboard.press("PageUp")
                page.wait_for_function("() => window.__move.done > 0", polling=10,
                                       timeout=60_000)
                m = page.evaluate("() => window.__move")
                picture.append((m["picture"] - m["key"]) / 1e3)
                done.append((m["done"] - m["key"]) / 1e3)
            page.screenshot(path=str(shots / f"sliders-{name}-{tag}.png"))
            return {"picture": picture, "done": done}
        finally:
            if page is not None:
                page.close()


# --------------------------------------------------------------------------- report
def _median_ms(values: list[float]) -> str:
    return f"{statistics.median(values) * 1e3:8.1f}"


def _table(title: str, rows: list[tuple[str, str, list[float], list[float]]]) -> None:
    print(f"\n{title}")
    print(f"{'demo':10} {'measure':22} {'reference':>10} {'now':>10} {'ratio':>7}   "
          f"(median ms; worst ref / now)")
    for demo, what, ref, new in rows:
        ratio = statistics.median(ref) / statistics.median(new)
        print(f"{demo:10} {what:22} {_median_ms(ref):>10} {_median_ms(new):>10} {ratio:7.2f}"
              f"   ({max(ref) * 1e3:.0f} / {max(new) * 1e3:.0f})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--moves", type=int, default=12, help="moves per demo and round")
    parser.add_argument("--rounds", type=int, default=2, help="alternating runs per commit")
    parser.add_argument("--no-browser", action="store_true")
    parser.add_argument("--ref", default=_reference.BASELINE, help="the reference commit")
    parser.add_argument("--demos", default=",".join(DEMOS), help="which demos, e.g. theorem1")
    args = parser.parse_args()
    for name in set(DEMOS) - set(args.demos.split(",")):
        del DEMOS[name]
    if args.moves > 15:  # 0.1 + 0.025 * 15 = 0.475: beyond it τ̄1 leaves the certified range
        raise SystemExit("--moves must be at most 15 (the moves stay in the demos' range)")
    script = Path(__file__).resolve()
    print(f"reference {args.ref} against the working tree {ROOT}")
    if hasattr(os, "getloadavg"):
        print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    results: dict[tuple[str, str, str], list[float]] = {}
    last: dict[tuple[str, str], str] = {}

    def add(key: tuple[str, str, str], values: list[float]) -> None:
        results.setdefault(key, []).extend(values)

    with _reference.checkout(args.ref) as ref_tree:
        trees = {"ref": ref_tree, "now": None}
        for _ in range(args.rounds):
            for which, tree in trees.items():
                for name in DEMOS:
                    got = _reference.run(tree, script, "kernel_moves", name, str(args.moves))
                    add((which, name, "kernel total"), got["total"])
                    add((which, name, "kernel picture"), got["picture"])
                    add((which, name, "kernel cpu"), got["cpu"])
                    last[(which, name)] = got["last"]
        rows = [(name, what, results[("ref", name, what)], results[("now", name, what)])
                for name in DEMOS for what in ("kernel total", "kernel picture", "kernel cpu")]
        _table("(a) in the kernel: a move until its last widget update", rows)
        print("\nthe same work in both (the status line after the last move):")
        for name in DEMOS:
            for which in trees:
                print(f"  {name:9} {which:4} {last[(which, name)][:150]}")
        if args.no_browser:
            return
        if not Path(CHROMIUM).exists():
            print(f"\n(no {CHROMIUM}: the JupyterLab part is skipped)")
            return
        from playwright.sync_api import sync_playwright

        shots = ROOT / "artifacts" / "browser"
        shots.mkdir(parents=True, exist_ok=True)
        with sync_playwright() as p, tempfile.TemporaryDirectory() as profile:
            context = local_only(p.chromium.launch_persistent_context(
                profile, executable_path=CHROMIUM, headless=True, args=ARGS,
                viewport={"width": 1500, "height": 1100}))
            try:
                for rnd in range(args.rounds):
                    for which, tree in trees.items():
                        for name in DEMOS:
                            got = browser_moves(context, tree or ROOT, name, args.moves,
                                                shots, f"{which}{rnd}")
                            add((which, name, "lab key->picture"), got["picture"])
                            add((which, name, "lab key->move done"), got["done"])
            finally:
                context.close()
        rows = [(name, what, results[("ref", name, what)], results[("now", name, what)])
                for name in DEMOS for what in ("lab key->picture", "lab key->move done")]
        _table("(b) JupyterLab 4 + headless chromium: from the key press", rows)
    if hasattr(os, "getloadavg"):
        print(f"\nload average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
