"""The demo pattern: a move redraws, errors are shown and the demo stays usable, snapshots."""

import base64
import html
import io
import re

import numpy as np
import pytest
from PIL import Image

from lessonlib.teach.demo import _PROBLEMS, Demo, status_html, status_text
from lessonlib.teach.demos import _slider
from lessonlib.verdict import _STYLES, Verdict


def pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


class Square(Demo):
    """x -> x^2 as a bar; x < 0 is refused, x = 13 is a bug, x = 14 overflows in numpy."""

    def compute(self, values):
        x = values["x"]
        if x < 0:
            raise ValueError(f"x must be >= 0; got {x}")
        if x == 13:
            raise KeyError("a bug")
        if x == 14:
            return float(np.exp(np.float64(1000.0)))
        return x * x

    def show(self, state, figure):
        ax = self.panels(1, left=0.2)[0]
        ax.bar([0], [state], color="#1f77b4")
        ax.set_ylim(0, 200)
        return Verdict("squared", True, f"x^2 = {state:g}")

    def describe(self, state):
        return f"one bar of height {state:g}"


def square():
    return Square("square", {"x": _slider("x", 2.0, -5, 15, 0.5)}, size=(3, 2))


def test_a_move_redraws_and_the_alt_text_follows():
    d = square()
    first = d.png
    assert d.status_text == "✔ squared: x^2 = 4" and d.alt_text == "one bar of height 4"
    d.controls["x"].value = 3.0
    assert d.status_text == "✔ squared: x^2 = 9" and d.image.tooltip == "one bar of height 9"
    assert d.png != first and d.png.startswith(b"\x89PNG")
    assert set(d.timings) >= {"compute", "draw", "total", "full draw"}


def test_a_quick_redraw_is_the_same_picture_as_a_full_draw():
    d = square()
    d.controls["x"].value = 5.0  # same limits: only the bar is redrawn over the background
    assert d.timings["full draw"] is False
    quick = pixels(d.png)
    d._background = None
    d.refresh()
    assert d.timings["full draw"] is True
    differ = np.abs(quick - pixels(d.png)).max(axis=2) > 0
    assert not differ.any(), f"{int(differ.sum())} pixels differ"


def test_a_bad_value_is_a_warning_and_the_next_move_works():
    d = square()
    before = d.png
    d.controls["x"].value = -1.0
    assert d.status_text.startswith("⚠ warning: x must be >= 0") and d.verdict.holds is None
    assert d.png == before and isinstance(d.last_error, ValueError)
    d.controls["x"].value = 14.0  # numpy's overflow is raised, not a silent inf
    assert d.status_text.startswith("⚠ warning: overflow")
    d.controls["x"].value = 5.0
    assert d.status_text == "✔ squared: x^2 = 25" and d.last_error is None


def test_an_internal_error_is_shown_with_its_traceback_kept():
    d = square()
    d.controls["x"].value = 13.0
    assert d.status_text.startswith("⛔ internal error: KeyError: 'a bug'")
    assert "KeyError" in d.last_traceback and "compute" in d.last_traceback
    d.set(x=1.0)
    assert d.verdict.holds is True


def test_set_updates_once_and_refuses_unknown_controls():
    d = square()
    calls = []
    d.compute = lambda values: calls.append(values["x"]) or values["x"] ** 2
    d.set(x=4.0)
    assert calls == [4.0]
    with pytest.raises(ValueError, match="no control"):
        d.set(y=1)


def test_slider_values_are_rounded_and_read_out_rounded():
    d = square()
    d.controls["x"].value = 0.1 + 0.7
    assert d.values()["x"] == 0.8 and "x = 0.80" in d.snapshot_html()


def test_snapshot_has_values_verdict_picture_and_alt_text():
    d = square()
    snap = d.snapshot_html()
    alt = re.search(r"<img [^>]*alt='([^']*)'", snap).group(1)
    assert html.unescape(alt) == d.alt_text
    src = re.search(r"base64,([^']+)'", snap).group(1)
    assert base64.b64decode(src) == d.png
    assert "✔ squared" in snap and "static picture" in snap
    bundle = d._repr_mimebundle_()
    assert bundle["text/html"] == snap and "✔ squared" in bundle["text/plain"]


def test_projector_layout_enlarges_picture_and_verdict():
    d = square()
    width = pixels(d.png).shape[1]
    d.for_projector(2.0)
    assert pixels(d.png).shape[1] == 2 * width and d.image.width == str(2 * width)
    assert "lessonlib-projector" in d.widget._dom_classes
    assert "font-size:49px" in d.status.value
    for bad in (5, "a"):  # "a": float()'s "could not convert string to float" before
        with pytest.raises(ValueError, match="the projector scale must be"):
            d.for_projector(bad)


def test_a_long_job_shows_progress_then_its_result_or_its_error():
    d = square()
    seen = []
    assert d.run_job("a job", lambda: seen.append(d.status_text) or 42, seen.append)
    assert seen == ["✔ squared: x^2 = 4 ⏳ a job…", 42] and "⏳" not in d.status_text
    assert not d.run_job("a failing job", lambda: 1 / 0, seen.append)
    assert d.status_text.startswith("⚠ warning: division by zero") and seen[-1] == 42


@pytest.mark.parametrize("kind", ["yes", "unproven", "no", "undecided", "warning", "error"])
def test_every_status_line_has_its_own_mark_and_words(kind):
    v = {"yes": Verdict("certified", True), "unproven": Verdict("certified", True, proven=False),
         "no": Verdict("certified", False), "undecided": Verdict("certified", None),
         "warning": Verdict("warning", None, "", {"problem": "warning"}),
         "error": Verdict("internal error", None, "", {"problem": "error"})}[kind]
    mark = {**{k: m for k, (_, m) in _STYLES.items()}, **{k: p[1] for k, p in _PROBLEMS.items()}}
    assert status_text(v).startswith(mark[kind] + " ")
    assert html.unescape(re.sub("<[^>]+>", "", status_html(v))) == status_text(v)
