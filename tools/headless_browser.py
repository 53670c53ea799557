"""Headless chromium as our tools drive it: one path, one set of flags, no network but ours.

Used by ``tools/screenshots.py``, ``benchmarks/sliders.py`` and ``benchmarks/dashboards.py``
(Playwright with Debian's chromium, as the machine's notes say: a browser download fails).
"""

from __future__ import annotations

import os
from typing import Any

#: Debian's chromium (``apt-get install chromium``); ``LESSONLIB_CHROMIUM`` for another one.
CHROMIUM = os.environ.get("LESSONLIB_CHROMIUM", "/usr/bin/chromium")
#: Without the background-networking flags chromium keeps trying hosts a closed network
#: refuses; root needs --no-sandbox.
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync"]


def local_only(context: Any) -> Any:
    """Answer every request of a Playwright ``context`` not for 127.0.0.1 with an empty 200.

    JupyterLab and Voila pages ask for fonts and extensions' assets from the internet; on a
    machine without it each request would wait for its timeout.
    """
    context.route("**/*", lambda r: r.continue_() if r.request.url.startswith(
        ("http://127.0.0.1", "ws://127.0.0.1")) else r.fulfill(status=200, body=""))
    return context
