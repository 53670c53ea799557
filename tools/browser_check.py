#!/usr/bin/env python3
"""Drive every lesson demo in a real browser (JupyterLab 4 + Chromium): a manual check.

    python tools/browser_check.py [--python .venv/bin/python]

Needs Python Playwright for the python that runs this script (``pip install playwright``;
the browser download ``playwright install`` is not needed), Debian's ``chromium`` at
``/usr/bin/chromium``, and the project's environment for JupyterLab and the kernel
(``--python``, default this interpreter; ``python3 tasks.py test`` creates ``.venv``).
Starts JupyterLab on a free port of 127.0.0.1 (tools/headless_lab.py) in a temporary folder
holding one notebook that displays the four demos, runs it, and for each demo checks what
a student would see: one picture per demo (no duplicated plot), a picture that changes in
place when a slider is moved with the keyboard, a status line, and no "Error displaying
widget". Then presses lesson 04's "certified region" button. Prints one line per check and
exits 1 if one fails; stops the server it started. Not part of the test suite (it needs a
browser).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

from headless_lab import headless_lab  # tools/ is on sys.path when run

SHOTS = ""
CELLS = [
    "import lessonlib as ll",
    "ll.teach.demos.graph_demo()",
    "ll.teach.demos.modes_demo()",
    "ll.teach.demos.inequality_demo()",
    "ll.teach.demos.theorem1_demo(n_rays=6)",
    "print('all cells ran')",
]


def notebook() -> str:
    """Return the check's notebook as JSON text."""
    cells = [{"cell_type": "code", "id": f"c{i}", "metadata": {}, "source": src,
              "execution_count": None, "outputs": []} for i, src in enumerate(CELLS)]
    return json.dumps({"cells": cells, "nbformat": 4, "nbformat_minor": 5, "metadata": {
        "kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}}})


def check(page, failures: list[str]) -> None:
    """Run the notebook in the open page and check every demo."""
    page.wait_for_selector(".jp-Notebook", timeout=60000)
    time.sleep(2)
    page.click("text=Run", timeout=10000)
    page.click("text=Run All Cells", timeout=10000)
    page.wait_for_selector(".jp-OutputArea-output:has-text('all cells ran')", timeout=180000)
    time.sleep(2)

    def report(ok: bool, what: str) -> None:
        print(("ok   " if ok else "FAIL ") + what)
        if not ok:
            failures.append(what)

    demos = page.locator(".jp-OutputArea-output:has(img)")
    report(demos.count() == 4, f"four demos shown with one picture each (found {demos.count()})")
    report("Error displaying widget" not in page.content(), "no 'Error displaying widget'")
    for d in range(demos.count()):
        out = demos.nth(d)
        imgs = out.locator("img")
        report(imgs.count() == 1, f"demo {d + 1}: one picture (found {imgs.count()})")
        report(len(imgs.first.get_attribute("alt") or "") > 40 and imgs.first.get_attribute(
            "alt") == imgs.first.get_attribute("title"), f"demo {d + 1}: the picture has alt text")
        names = out.locator("[role=slider]")
        report(all(names.nth(i).get_attribute("aria-label") for i in range(names.count())),
               f"demo {d + 1}: every slider handle is named ({names.count()})")
        if SHOTS:
            out.screenshot(path=str(Path(SHOTS, f"demo{d + 1}.png")))
        before = imgs.first.get_attribute("src")
        handles = out.locator(".noUi-target:not([disabled]) .noUi-handle")
        if handles.count():
            handles.nth(handles.count() - 1).focus()
            for _ in range(5):
                page.keyboard.press("ArrowLeft")
            what = "a slider move"
        else:  # lesson 01 on the paper's graph: N is fixed, so toggle an edge
            out.locator("input[type=checkbox]").first.click()
            what = "a checkbox"
        time.sleep(3)
        after = out.locator("img").first.get_attribute("src")
        report(after != before and out.locator("img").count() == 1,
               f"demo {d + 1}: {what} redraws the picture in place")
        img = out.locator("img").first
        report(img.get_attribute("alt") == img.get_attribute("title") != "",
               f"demo {d + 1}: the alt text follows the move")
        text = out.inner_text()
        report(any(mark in text for mark in "✔✘ℹ⚠"), f"demo {d + 1}: a verdict is shown")
        report(out.locator("[role=status]").count() == 1, f"demo {d + 1}: a live status line")
    last = demos.nth(demos.count() - 1)
    before = last.locator("img").first.get_attribute("src")
    last.locator("text=certified region").click()
    time.sleep(15)
    report(last.locator("img").first.get_attribute("src") != before,
           "lesson 04: the region button redraws the picture")


def main() -> int:
    """Start JupyterLab, run the check in Chromium, stop the server; return the exit code."""
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--python", default=sys.executable,
                        help="the project environment's python (runs JupyterLab and the kernel)")
    parser.add_argument("--shots", default="", help="a folder for a screenshot of each demo")
    args = parser.parse_args()
    global SHOTS
    SHOTS = args.shots
    from playwright.sync_api import sync_playwright

    failures: list[str] = []
    with tempfile.TemporaryDirectory() as tmp:
        Path(tmp, "check.ipynb").write_text(notebook())
        with headless_lab(args.python, tmp, "browsercheck") as port:
            with sync_playwright() as p:
                browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=[
                    "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                    "--disable-component-update", "--disable-sync"])
                page = browser.new_page(viewport={"width": 1400, "height": 1000})
                page.goto(f"http://127.0.0.1:{port}/lab/tree/check.ipynb?token=browsercheck")
                check(page, failures)
                browser.close()
    print(f"{len(failures)} check(s) failed" if failures else "every check passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
