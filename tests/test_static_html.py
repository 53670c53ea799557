"""``python3 tasks.py html``: an executed lesson as a static page shows its demo's initial state.

The test runs the command's own nbconvert call (``tasks.nbconvert_html_command``) on lesson
01 (about 7 s) and reads the page: the graph demo appears as its snapshot (controls,
verdict, picture) exactly as lessonlib draws ``graph_demo()`` in this process, not as a widget
view that would need a kernel or a script from the network.
"""

from __future__ import annotations

import base64
import html
import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import lessonlib as ll

ROOT = Path(__file__).resolve().parents[1]
LESSON = ROOT / "notebooks" / "01_graphs_and_laplacians.ipynb"

_spec = importlib.util.spec_from_file_location("tasks", ROOT / "tasks.py")
tasks = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tasks)


def _png_size(png: bytes) -> tuple[int, int]:
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and png[12:16] == b"IHDR", png[:16]
    return int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")


def test_html_command_renders_the_lesson_with_the_demo_snapshot(tmp_path):
    cmd = tasks.nbconvert_html_command(sys.executable, [LESSON], tmp_path)
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-3000:]
    page = (tmp_path / LESSON.with_suffix(".html").name).read_text()

    # nbconvert re-serialises the HTML (double quotes): match either quote, compare text
    snapshots = re.findall(r"<div class=[\"']lessonlib-demo[\"']>.*?static picture of this "
                           r"demo", page, flags=re.S)
    assert len(snapshots) == 1, f"expected the graph demo's snapshot once, found {len(snapshots)}"
    snap = snapshots[0]
    inline = re.sub(r"</?(?:b|i|span)\b[^>]*>", "", snap)  # inline tags join their words
    text = html.unescape(re.sub(r"<[^>]+>", " ", inline))
    text = re.sub(r"\s+", " ", text)
    demo = ll.teach.demos.graph_demo()  # what the lesson's cell displays, computed here
    assert demo.title in text
    assert demo.status_text in text  # the initial verdict, word for word
    # the controls as the student sees them: a dropdown shows its label (agent "2", not 1)
    assert "agent i = 2 · listens to agent j = 1" in text
    assert f"agents N = {demo.controls['N'].value}" in text
    images = re.findall(r"src=[\"']data:image/png;base64,([A-Za-z0-9+/=]+)[\"']", snap)
    assert len(images) == 1
    assert _png_size(base64.b64decode(images[0])) == _png_size(demo.png)
    # no widget views: they would need the saved state and unpkg.com's renderer to show
    assert "application/vnd.jupyter.widget-view+json" not in page
    assert "Error displaying widget" not in page
