#!/usr/bin/env python3
"""Each lesson's first figure as JupyterLab renders it: run every lesson, save a screenshot.

    python tools/screenshots.py [--out /tmp/lesson-screenshots] [--lessons 01 04]
                                [--python .venv/bin/python] [--timeout 900]

Copies the lesson notebooks (``notebooks/NN_*.ipynb``) into a temporary folder, starts
JupyterLab 4 there on 127.0.0.1 (run by ``--python``, whose kernel imports this checkout's
lessonlib), and for each lesson opens it in headless Chromium (Debian's
``/usr/bin/chromium`` through Playwright), runs all cells, waits until none is queued or
running, and saves a PNG of the first figure output: the first ``<img>`` inside an output
area (a static figure or a demo's picture), to ``--out/NN_name.png``. Prints one line per
lesson (the screenshot's path, or why there is none, with the count of error outputs) and
exits 1 if a lesson failed to run or showed an error (a lesson without any figure, such as
00, is reported as such). The notebooks under ``notebooks/`` are never
opened (JupyterLab would autosave outputs into them); the server is stopped whatever
happens. Requests that leave 127.0.0.1 are answered with an empty response (offline).
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

from headless_browser import ARGS, CHROMIUM, local_only  # tools/ is on sys.path when run
from headless_lab import headless_lab

ROOT = Path(__file__).resolve().parents[1]
TOKEN = "screenshots"

#: every code cell has run: none queued ([*]) and the kernel idle
_DONE = """() => {
  const prompts = [...document.querySelectorAll('.jp-CodeCell .jp-InputPrompt')];
  const busy = prompts.some(p => p.innerText.includes('*'));
  const idle = document.body.innerText.includes('| Idle');
  return prompts.length > 0 && !busy && idle;
}"""


def _api(port: int, path: str, method: str = "GET") -> object:
    req = urllib.request.Request(f"http://127.0.0.1:{port}{path}", method=method,
                                 headers={"Authorization": f"token {TOKEN}"})
    with urllib.request.urlopen(req, timeout=30) as resp:
        body = resp.read()
    return json.loads(body) if body else None


def _stop_kernels(port: int) -> None:
    """Shut every kernel down (each lesson runs in a fresh one; memory stays bounded)."""
    for session in _api(port, "/api/sessions") or []:
        _api(port, f"/api/sessions/{session['id']}", "DELETE")


def shoot(page, port: int, name: str, out: Path, timeout_s: float) -> tuple[Path | None, str]:
    """Open, run and screenshot one lesson; return the PNG's path (or None) and a note."""
    page.goto(f"http://127.0.0.1:{port}/lab/tree/{name}?token={TOKEN}&reset",
              timeout=120_000)
    page.wait_for_selector(".jp-Notebook .jp-Cell", timeout=120_000)
    page.wait_for_function("() => document.body.innerText.includes('| Idle')",
                           timeout=120_000)
    page.locator(".jp-Notebook").first.click()  # focus the notebook for its menu commands
    # the menu bar's Run menu, then its command (a lesson's own text may say "Run All Cells")
    page.locator(".lm-MenuBar-itemLabel", has_text="Run").first.click(timeout=10_000)
    page.locator("li.lm-Menu-item[data-command='runmenu:run-all']").first.click(
        timeout=10_000)
    start = time.monotonic()
    page.wait_for_timeout(2000)  # the first cells are queued
    page.wait_for_function(_DONE, polling=500, timeout=timeout_s * 1000)
    page.wait_for_timeout(1500)  # the last widget views and images settle
    seconds = time.monotonic() - start
    errors = page.locator(".jp-OutputArea-output[data-mime-type="
                          "'application/vnd.jupyter.stderr']:has-text('Error')").count()
    errors += page.locator(".jp-OutputArea-output:has-text('Traceback')").count()
    note = f"ran in {seconds:.0f} s" + (f", {errors} error output(s)" if errors else "")
    img = page.locator(".jp-OutputArea-output img").first
    if page.locator(".jp-OutputArea-output img").count() == 0:
        return None, note + ", no figure output"
    img.scroll_into_view_if_needed()
    png = out / (Path(name).stem + ".png")
    img.screenshot(path=str(png))
    return png, note


def main() -> int:
    """Start JupyterLab on copies of the lessons, screenshot each one; return the exit code."""
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("/tmp/lesson-screenshots"))
    parser.add_argument("--lessons", nargs="*", default=None,
                        help="lesson numbers to take (default: every notebooks/NN_*.ipynb)")
    parser.add_argument("--python", default=sys.executable,
                        help="the project environment's python (JupyterLab and the kernel)")
    parser.add_argument("--timeout", type=float, default=900.0,
                        help="seconds allowed for one lesson's cells")
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    notebooks = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    if args.lessons:
        notebooks = [nb for nb in notebooks if nb.name[:2] in args.lessons]
    if not notebooks:
        raise SystemExit("no lesson notebooks selected")
    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    failed = 0
    with tempfile.TemporaryDirectory(prefix="lesson-screenshots-") as tmp:
        for nb in notebooks:
            shutil.copy(nb, Path(tmp, nb.name))
        with headless_lab(args.python, tmp, TOKEN, pythonpath=str(ROOT), autosave=False) as port:
            with sync_playwright() as p:
                browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
                context = local_only(browser.new_context(viewport={"width": 1400,
                                                                   "height": 1000}))
                for nb in notebooks:
                    page = context.new_page()
                    try:
                        png, note = shoot(page, port, nb.name, out, args.timeout)
                    except Exception as exc:  # one lesson's trouble: report it, go on
                        png, note = None, f"failed: {type(exc).__name__}: {exc}"
                    finally:
                        page.close()
                        _stop_kernels(port)
                    bad = "error" in note or note.startswith("failed")
                    failed += bad
                    print(f"{nb.stem}: {png if png else '(no screenshot)'}  ({note})",
                          flush=True)
                browser.close()
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
