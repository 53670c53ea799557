"""The Voila dashboards in a real browser: headless Debian chromium driven by Playwright.

What a lecturer does: ``python3 tasks.py dashboard`` (the same Voila command, from
``tasks.voila_command``, on a free port of 127.0.0.1), open a dashboard, move a delay slider
with the keyboard past the stability (certification) limit. The test asserts that the
verdict changes to the one lessonlib computes in Python at the slider's final value, that
the picture's PNG bytes change (the <img> is a blob: its bytes are fetched and hashed in the
page), that the page raised no error and logged no widget "model not found", and it saves
screenshots to ``artifacts/``. The server is stopped in the fixture's teardown whatever
happens. Without chromium, Playwright or Voila the test skips and says why.

Network: the page asks a CDN for Font Awesome's style sheets (Voila's template, for button
icons). The test answers every request that leaves 127.0.0.1 with an empty response, so it
runs offline and no "failed to load resource" error hides a real one; it checks that only
style sheets and fonts were asked for.
"""

from __future__ import annotations

import importlib.util
import os
import re
import socket
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

pytestmark = pytest.mark.browser

ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = ROOT / "artifacts"
CHROMIUM = Path(os.environ.get("LESSONLIB_CHROMIUM", "/usr/bin/chromium"))
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]
SERVER_START_S = 60
PAGE_READY_MS = 90_000
MOVE_WAIT_MS = 10_000

# Warnings the page logs by design: Voila 0.5 bundles JupyterLab 4.2's core while the
# installed ipywidgets front end (jupyterlab_widgets) was built against a newer JupyterLab;
# webpack's module federation reports the version mismatch of shared singletons and uses
# the bundled ones, which work (the widgets render and update, as this test checks).
KNOWN_WARNINGS = re.compile(r"^(Unsatisfied version \S+ from \S+ of shared singleton module"
                            r"|No satisfying version \(\S+\) of shared module) @jupyterlab/")

_spec = importlib.util.spec_from_file_location("tasks", ROOT / "tasks.py")
tasks = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tasks)


def _skip_loudly(reason: str) -> None:
    msg = f"BROWSER TEST NOT RUN: {reason}"
    print(f"\n*** {msg} ***", file=sys.stderr)
    pytest.skip(msg)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def playwright_api():
    if not CHROMIUM.exists():
        _skip_loudly(f"{CHROMIUM} is missing (python3 tasks.py test installs Debian's "
                     "chromium when it runs as root with apt-get)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError as exc:
        _skip_loudly(f"Python Playwright is not installed ({exc}); pip install playwright")
    if importlib.util.find_spec("voila") is None:
        _skip_loudly("Voila is not installed (the 'lessons' extra)")
    with sync_playwright() as p:
        yield p


@pytest.fixture(scope="module")
def voila_url(playwright_api, tmp_path_factory):  # no browser: skip before starting Voila
    """Serve notebooks/dashboards/ exactly as ``tasks.py dashboard`` does; always stop it."""
    port = _free_port()
    log_path = tmp_path_factory.mktemp("voila") / "voila.log"
    with open(log_path, "w") as log:
        server = subprocess.Popen(tasks.voila_command(sys.executable, port), cwd=ROOT,
                                  stdout=log, stderr=subprocess.STDOUT)
        try:
            deadline = time.monotonic() + SERVER_START_S
            while True:
                if server.poll() is not None:
                    pytest.fail(f"Voila exited with code {server.returncode}:\n"
                                f"{log_path.read_text()}")
                try:  # connect only: an HTTP request for a notebook would start a kernel
                    socket.create_connection(("127.0.0.1", port), timeout=1).close()
                    break
                except OSError:
                    if time.monotonic() > deadline:
                        pytest.fail(f"Voila did not listen on port {port} within "
                                    f"{SERVER_START_S} s:\n{log_path.read_text()}")
                    time.sleep(0.2)
            yield f"http://127.0.0.1:{port}"
        finally:
            server.terminate()
            try:
                server.wait(timeout=20)
            except subprocess.TimeoutExpired:
                server.kill()
                server.wait(timeout=10)


@pytest.fixture
def page(playwright_api, tmp_path):
    """A page of a fresh headless chromium profile; records errors, console and requests."""
    context = playwright_api.chromium.launch_persistent_context(
        str(tmp_path / "profile"), executable_path=str(CHROMIUM), headless=True,
        args=CHROMIUM_ARGS, viewport={"width": 1600, "height": 1200})
    try:
        pg = context.pages[0] if context.pages else context.new_page()
        pg.errors, pg.console, pg.external = [], [], []
        pg.on("pageerror", lambda exc: pg.errors.append(str(exc)))
        pg.on("console", lambda msg: pg.console.append((msg.type, msg.text)))

        def offline(route):
            url = route.request.url
            if url.startswith(("http://127.0.0.1", "ws://127.0.0.1")):
                route.continue_()
            else:
                pg.external.append((route.request.resource_type, url))
                route.fulfill(status=200, body="", content_type="text/css")

        pg.route("**/*", offline)
        yield pg
    finally:
        context.close()


def _png(page, img) -> tuple[str, int, int, int]:
    """Return the SHA-256, size, width and height (from the IHDR chunk) of an <img>'s PNG."""
    sha, size, head = page.evaluate(
        """async (img) => {
             const buf = await (await fetch(img.src)).arrayBuffer();
             const sha = await crypto.subtle.digest('SHA-256', buf);
             const hex = Array.from(new Uint8Array(sha), b => b.toString(16).padStart(2, '0'));
             return [hex.join(''), buf.byteLength, Array.from(new Uint8Array(buf, 0, 24))];
           }""", img.element_handle())
    head = bytes(head)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"the figure is not a PNG: {head[:8]!r}"
    return sha, size, int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


@dataclass(frozen=True)
class Dashboard:
    """One dashboard: what it shows first, which sliders to push, when the limit is passed."""

    name: str  # notebooks/dashboards/<name>.ipynb
    heading: str
    build: Callable[[], Any]  # the demo the notebook displays, built here in Python
    start: str  # the verdict's start
    sliders: tuple[str, ...]  # descriptions of the sliders pushed, in order, with PageUp
    passed: Callable[[str], bool]  # the verdict says the limit has been passed
    max_presses: int = 18  # per slider (PageUp: 5 steps of the slider)


def _theorem1_demo():
    import lessonlib as ll

    return ll.teach.demos.theorem1_demo()


def _example_demo():
    import lessonlib as ll

    return ll.teach.demos.example_demo()


DASHBOARDS = [
    # Theorem 1 (sound, I kron X, the demo's opening form) certifies tau1 up to about 0.3
    # with tau2 = tau3 = 0.1 (lmi.region's ray along tau1)
    Dashboard("theorem1", "Theorem 1, live", _theorem1_demo, "✔ certified",
              ("τ̄1",), lambda text: text.startswith("✘ not certified")),
    # the repaired example: with tau1 = 0.25 and tau2 pushed to 0.56 (8 presses of 0.05 from
    # 0.16; 17 would pin it at its maximum 1, where a press changes nothing), the exact
    # oracle finds the delays (held constant) unstable once tau3 passes about 0.33
    Dashboard("numerical_example", "The numerical example", _example_demo,
              "✔ simulation: converging", ("τ2", "τ3"),
              lambda text: "exact (constant τ): ✘ unstable" in text, max_presses=8),
]


def _slider(demo, label: str):
    exact = re.compile(f"^{re.escape(label)}$")
    return demo.locator(".widget-slider").filter(
        has=demo.page.locator(".widget-label", has_text=exact))


def _readouts(demo) -> dict[str, float]:
    """Return every slider's description and value as the page shows them."""
    out = {}
    for i in range(demo.locator(".widget-slider").count()):
        slider = demo.locator(".widget-slider").nth(i)
        out[slider.locator(".widget-label").inner_text().strip()] = float(
            slider.locator(".widget-readout").inner_text())
    return out


def _python_verdict(dash: Dashboard, readouts: dict[str, float]) -> str:
    """Return lessonlib's verdict, computed here, for the sliders' values seen in the page."""
    demo = dash.build()
    by_label = {ctl.description: name for name, ctl in demo.controls.items()}
    demo.set(**{by_label[label]: value for label, value in readouts.items()})
    return demo.status_text


@pytest.mark.parametrize("dash", DASHBOARDS, ids=lambda d: d.name)
def test_dashboard_slider_past_the_limit(voila_url, page, dash):
    shots = ARTIFACTS / "browser"
    shots.mkdir(parents=True, exist_ok=True)
    try:
        page.goto(f"{voila_url}/voila/render/{dash.name}.ipynb", timeout=PAGE_READY_MS)
        verdict = page.locator(".lessonlib-projector .lessonlib-verdict")
        verdict.wait_for(timeout=PAGE_READY_MS)
        demo = page.locator(".lessonlib-projector")
        img = demo.locator("img")
        img.wait_for(timeout=PAGE_READY_MS)
        page.screenshot(path=str(shots / f"{dash.name}-start.png"), full_page=True)
        assert dash.heading in page.locator("h1").first.inner_text()
        assert "import lessonlib" not in page.inner_text("body"), "a dashboard shows no code"

        start_text = verdict.inner_text()
        assert start_text.startswith(dash.start), start_text
        start_values = _readouts(demo)
        start_png = _png(page, img)
        width, height = int(img.get_attribute("width")), int(img.get_attribute("height"))
        assert start_png[2:] == (width, height), "the PNG is not the size the page shows"

        text = start_text
        for label in dash.sliders:
            slider = _slider(demo, label)
            assert slider.count() == 1, f"no single slider {label!r} in the page"
            slider.locator(".noUi-handle").focus()
            for _ in range(dash.max_presses):
                src = img.get_attribute("src")
                page.keyboard.press("PageUp")
                # the kernel answered when the picture is new (the verdict follows it in
                # the same update; a late one is read after the next press)
                page.wait_for_function(
                    "old => document.querySelector('.lessonlib-projector img')?.src !== old",
                    arg=src, timeout=MOVE_WAIT_MS)
                # the move is over when nothing is computing any more (a demo may send its
                # picture before the rest of its answer)
                page.wait_for_function(
                    "() => !document.querySelector('.lessonlib-projector').innerText"
                    ".includes('⏳')", timeout=MOVE_WAIT_MS)
                text = verdict.inner_text()
                if dash.passed(text):
                    break
            if dash.passed(text):
                break
        page.wait_for_timeout(500)  # let the picture follow the last move
        end_text = verdict.inner_text()
        page.screenshot(path=str(shots / f"{dash.name}-past-limit.png"), full_page=True)

        assert dash.passed(end_text), f"the limit was not passed: {end_text}"
        values = _readouts(demo)
        moved = {k for k in values if values[k] != start_values[k]}
        assert moved and moved <= set(dash.sliders), f"sliders moved: {moved}"
        assert end_text == _python_verdict(dash, values), \
            "the browser's verdict is not lessonlib's at the sliders' values"
        end_png = _png(page, img)
        assert end_png[0] != start_png[0], "the figure did not change"
        assert end_png[2:] == start_png[2:]

        content = page.content()
        assert "model not found" not in content.lower()
        assert "Error displaying widget" not in content
        assert "internal error" not in end_text
        assert page.errors == [], f"page errors: {page.errors}"
        bad = [(kind, msg) for kind, msg in page.console
               if "model not found" in msg.lower()
               or (kind in ("error", "warning") and not KNOWN_WARNINGS.search(msg))]
        assert bad == [], f"console messages: {bad}"
        assert all(kind in ("stylesheet", "font") for kind, _ in page.external), \
            f"the dashboard needs the network: {page.external}"
    except BaseException:
        try:
            page.screenshot(path=str(shots / f"{dash.name}-failed.png"), full_page=True)
        except Exception as exc:  # a dead page must not hide the failure itself
            print(f"no screenshot of the failure: {exc}", file=sys.stderr)
        raise
