"""The demo pattern itself: errors are caught and shown, hold() batches, busy shows, snapshots."""

import io
import threading

import ipywidgets as w
import numpy as np
import pytest
from PIL import Image

from lessonlib.teach import plotting
from lessonlib.teach.demo import (
    PROBLEMS,
    Demo,
    float_slider,
    int_slider,
    problem,
    set_bounds,
    status_html,
    status_text,
)
from lessonlib.verdict import STYLES, Verdict


class Square(Demo):
    """A toy demo: x -> x^2, with a bar; x < 0 is refused, x = 13 is an internal bug."""

    def __init__(self):
        self.shown = 0
        self.busy_seen = []
        fig = plotting.new_figure(3, 2)
        bars = plotting.BarPanel(fig.subplots(), ["x^2"])
        super().__init__("square", {"x": float_slider("x", 2.0, -5, 15, 0.5),
                                    "k": int_slider("k", 1, 0, 3)}, fig, {"bars": bars})

    def compute(self, values):
        self.busy_seen.append(self.busy.value)
        x = values["x"]
        if x < 0:
            raise ValueError(f"x must be >= 0; got {x}")
        if x == 13:
            raise KeyError("a bug")
        if x == 14:
            return np.exp(np.float64(1000.0))  # numpy overflow, raised by the demo's errstate
        if x == 15:
            return 10.0 ** 400
        return x * x

    def show(self, state):
        self.shown += 1
        self.artists["bars"].update([state])
        return Verdict("squared", True, f"x^2 = {state:g}")


def test_initial_state_and_a_move():
    d = Square()
    assert d.verdict == Verdict("squared", True, "x^2 = 4") and d.shown == 1
    assert d.status_text == "✔ squared: x^2 = 4" and d.outcome == "yes"
    assert d.artists["bars"].data() == {"x^2": 4.0}
    png = bytes(d.image.value)
    assert png.startswith(b"\x89PNG")
    d.controls["x"].value = 3.0
    assert d.verdict.sentence == "x^2 = 9" and d.artists["bars"].data() == {"x^2": 9.0}
    assert bytes(d.image.value) != png
    assert set(d.timings) == {"compute", "draw", "picture", "finish", "total"}


def test_a_bad_value_shows_a_message_and_the_demo_stays_usable():
    d = Square()
    d.controls["x"].value = -1.0
    assert d.outcome == "warning" and "x must be >= 0" in d.status_text
    assert d.status_text.startswith("⚠ warning: ") and d.verdict.holds is None
    assert "last valid" in d.status.value
    assert d.artists["bars"].data() == {"x^2": 4.0}  # the picture still shows x = 2
    assert isinstance(d.last_error, ValueError)
    d.controls["x"].value = 5.0
    assert d.verdict.sentence == "x^2 = 25" and d.last_error is None and d.outcome == "yes"


def test_an_internal_error_is_caught_shown_and_kept():
    d = Square()
    d.controls["x"].value = 13.0
    assert d.outcome == "error" and "KeyError" in d.status_text
    assert d.status_text.startswith("⛔ internal error: ")
    assert "a bug" in d.last_traceback and "Traceback" in d.last_traceback
    d.controls["x"].value = 14.0
    assert d.outcome == "warning" and "numerical trouble" in d.status_text
    d.controls["x"].value = 15.0
    assert d.outcome == "warning" and "OverflowError" in d.status_text
    d.controls["x"].value = 1.0
    assert d.verdict == Verdict("squared", True, "x^2 = 1") and d.last_traceback == ""


def test_busy_is_shown_while_computing_and_cleared_after():
    d = Square()
    assert "computing" in d.busy_seen[-1]
    assert d.busy.value == ""


def test_set_and_hold_update_once():
    d = Square()
    before = d.shown
    d.set(x=6.0, k=2)
    assert d.shown == before + 1 and d.verdict.sentence == "x^2 = 36"
    with pytest.raises(ValueError, match="no control"):
        d.set(y=1)


def test_snapshot_and_mimebundle_render_without_a_kernel():
    d = Square()
    html = d.snapshot_html()
    assert "<img src='data:image/png;base64," in html and "x^2 = 4" in html and "x = 2" in html
    bundle = d._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in bundle
    assert bundle["text/html"] == html and "✔ squared: x^2 = 4" in bundle["text/plain"]
    assert isinstance(d.widget, w.VBox)


def test_set_bounds_in_either_direction():
    s = float_slider("s", 0.5, 0.0, 1.0, 0.1)
    set_bounds(s, 2.0, 3.0)  # entirely above the old range
    assert (s.min, s.max, s.value) == (2.0, 3.0, 2.0)
    set_bounds(s, -1.0, 0.0)  # entirely below
    assert (s.min, s.max, s.value) == (-1.0, 0.0, 0.0)


def test_problems_are_checked_and_styled_apart_from_every_answer():
    with pytest.raises(ValueError, match="a problem is one of"):
        problem("great", "")
    answers = {style for style in STYLES.values()}
    for kind, (colour, mark, word) in PROBLEMS.items():
        v = problem(kind, "something")
        assert v.holds is None and status_text(v) == f"{mark} {word}: something"
        assert (colour, mark) not in answers and mark not in {m for _, m in answers}
        assert f">{mark}</span>" in status_html(v)


def test_act_runs_a_button_action_with_the_same_error_handling():
    d = Square()
    seen = []
    d.act(lambda: seen.append(d.busy.value))
    assert seen and "computing" in seen[0] and d.busy.value == ""
    assert d.verdict == Verdict("squared", True, "x^2 = 4") and d.shown == 2  # redrawn after

    def bad():
        raise ValueError("cannot do that here")

    d.act(bad)
    assert d.outcome == "warning" and "cannot do that here" in d.status_text
    d.act(lambda: {}["missing"])
    assert d.outcome == "error" and "KeyError" in d.status_text
    d.controls["x"].value = 3.0
    assert d.verdict.sentence == "x^2 = 9"


def _png_size(png: bytes) -> tuple[int, int]:
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and png[12:16] == b"IHDR"
    return int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")


def test_projector_layout_enlarges_the_picture_and_keeps_the_answer():
    plain, big = Square(), Square().for_projector(1.5)
    assert _png_size(bytes(plain.image.value)) == (270, 180)  # 3 x 2 inches at 90 dpi
    assert _png_size(bytes(big.image.value)) == (405, 270)  # the PNG really is 1.5 x larger
    assert (big.image.width, big.image.height) == ("405", "270")
    assert big.controls["x"].layout.width == "480px"  # 320 px x 1.5
    assert "lessonlib-projector" in big.widget._dom_classes
    assert "<style>" in big.widget.children[-1].value
    for d in (plain, big):
        d.controls["x"].value = 3.0
    assert big.verdict == plain.verdict == Verdict("squared", True, "x^2 = 9")
    assert "lessonlib-verdict" in big.status.value and plain.status.value in big.status.value
    assert big.artists["bars"].data() == plain.artists["bars"].data()
    big.controls["x"].value = -1.0  # a warning is shown large as well
    assert "lessonlib-verdict" in big.status.value and "x must be" in big.status.value


def test_projector_layout_can_be_rescaled_and_refuses_a_silly_scale():
    d = Square().for_projector(2.0).for_projector(1.5)
    assert _png_size(bytes(d.image.value)) == (405, 270)
    assert d.controls["x"].layout.width == "480px"
    assert sum("<style>" in getattr(c, "value", "") for c in d.widget.children) == 1
    for bad in (0.5, 4.0):
        with pytest.raises(ValueError, match="projector scale must be between 1 and 3"):
            d.for_projector(bad)


def test_a_move_redraws_only_what_moved_and_the_picture_is_a_full_draw(same_as_full_draw):
    d = Square()
    d.controls["x"].value = 3.0  # 9 is outside the limits of 4: a full redraw
    quick = d.picture.quick_draws
    for x in (2.9, 2.8, 2.7):  # the bar shrinks inside the axis limits: no relayout
        d.controls["x"].value = x
        same_as_full_draw(d)
    assert d.picture.quick_draws == quick + 3
    d.controls["x"].value = 15.0 - 1.0  # overflow: a warning, the picture is kept
    before = bytes(d.image.value)
    assert d.outcome == "warning" and bytes(d.image.value) == before
    full = d.picture.full_draws
    d.controls["x"].value = 12.0  # 144 is far outside the limits: a full redraw
    assert d.picture.full_draws == full + 1
    same_as_full_draw(d)


def test_a_background_job_reports_progress_and_the_demo_keeps_answering():
    d = Square()
    release = threading.Event()
    seen = []
    d.status.observe(lambda change: seen.append(change["new"]), names="value")

    def work(progress):
        for i in range(1, 4):
            progress(i, 3)
        assert release.wait(10), "the test did not release the job"
        return 7.0

    results = []
    assert d.run_job("slow thing", "step", work, results.append, wait=False)
    assert d.job_running
    assert not d.run_job("slow thing", "step", work, results.append)  # one at a time
    d.controls["x"].value = 3.0  # answered while the job waits
    assert d.verdict.sentence == "x^2 = 9" and "slow thing: step 3 of 3" in d.status_text
    release.set()
    assert d.wait(10) and results == [7.0]
    assert "⏳" not in d.status_text and d.verdict.sentence == "x^2 = 9"
    steps = [text for text in seen if "step" in text]
    assert [f"step {i} of 3" in " ".join(steps) for i in (1, 2, 3)] == [True] * 3

    def broken(progress):
        raise ValueError("no such thing")

    assert d.run_job("slow thing", "step", broken, results.append, wait=False)
    assert d.wait(10)
    assert d.outcome == "warning" and "slow thing: no such thing" in d.status_text


def test_the_png_is_a_png_of_the_figure():
    d = Square()
    image = Image.open(io.BytesIO(d.png()))
    assert image.format == "PNG" and image.size == (270, 180)
