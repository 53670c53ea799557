"""JupyterLab 4 for a headless browser: on a free port of 127.0.0.1, always stopped.

Used by ``tools/browser_check.py``, ``tools/screenshots.py`` and ``benchmarks/sliders.py``
(each drives it with Debian's chromium through Playwright).
"""

from __future__ import annotations

import os
import socket
import subprocess
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


def free_port() -> int:
    """Return a TCP port of 127.0.0.1 that is free now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _settings(folder: Path, autosave: bool) -> None:
    # render every cell, not only those in view (JupyterLab 4 windows long notebooks)
    tracker = folder / "@jupyterlab" / "notebook-extension"
    tracker.mkdir(parents=True)
    (tracker / "tracker.jupyterlab-settings").write_text('{"windowingMode": "none"}')
    if not autosave:
        docs = folder / "@jupyterlab" / "docmanager-extension"
        docs.mkdir(parents=True)
        (docs / "plugin.jupyterlab-settings").write_text('{"autosave": false}')


@contextmanager
def headless_lab(python: os.PathLike | str, root: os.PathLike | str, token: str, *,
                 pythonpath: str | None = None, autosave: bool = True,
                 start_s: float = 120.0) -> Iterator[int]:
    """Serve ``root`` with JupyterLab run by ``python``; yield its port; stop it afterwards.

    Settings and workspaces are fresh (a temporary folder: JupyterLab would otherwise reopen
    the last server's notebook), every cell is rendered (no windowing), and ``autosave=False``
    keeps outputs out of the notebooks. ``pythonpath`` goes first on the kernel's path (which
    lessonlib it imports). Raises ``SystemExit`` when the server does not listen within
    ``start_s`` seconds.
    """
    port = free_port()
    with tempfile.TemporaryDirectory(prefix="headless-lab-") as tmp:
        _settings(Path(tmp, "settings"), autosave)
        env = dict(os.environ, JUPYTERLAB_SETTINGS_DIR=str(Path(tmp, "settings")),
                   JUPYTERLAB_WORKSPACES_DIR=str(Path(tmp, "workspaces")))
        if pythonpath is not None:
            env["PYTHONPATH"] = os.pathsep.join(
                [pythonpath, *filter(None, [os.environ.get("PYTHONPATH")])])
        # the server runs in root: a relative interpreter path is made absolute (not resolved:
        # a venv's python is a symlink that must stay one)
        exe = os.path.abspath(python) if os.sep in str(python) else str(python)
        cmd = [exe, "-m", "jupyterlab", "--no-browser", "--ip=127.0.0.1",
               f"--port={port}", f"--ServerApp.token={token}", f"--ServerApp.root_dir={root}"]
        if hasattr(os, "geteuid") and os.geteuid() == 0:
            cmd.append("--allow-root")
        server = subprocess.Popen(cmd, cwd=root, env=env, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL)
        try:
            deadline = time.monotonic() + start_s
            while True:
                try:
                    socket.create_connection(("127.0.0.1", port), timeout=1).close()
                    break
                except OSError:
                    if time.monotonic() > deadline:
                        raise SystemExit(f"JupyterLab did not listen on port {port} within "
                                         f"{start_s:.0f} s") from None
                    time.sleep(0.2)
            yield port
        finally:
            server.terminate()
            try:
                server.wait(timeout=30)
            except subprocess.TimeoutExpired:
                server.kill()
                server.wait(timeout=10)
