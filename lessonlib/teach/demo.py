"""The pattern every lesson demo follows: controls -> compute -> show -> one picture.

A demo is a subclass of :class:`Demo` built by a factory in :mod:`lessonlib.teach.widgets`
(``ll.teach.widgets.graph_demo()``: one call, no arguments needed). It owns

* ``controls``: named ipywidgets (sliders, dropdowns, checkboxes); tests and benchmarks
  drive a demo by setting ``demo.controls[name].value`` (or several at once with
  :meth:`Demo.set`), exactly as a browser would;
* ``compute(values)``: all the work, done by lessonlib's mathematical modules, from the
  controls' values to a *state*. It raises ``ValueError`` for a choice that makes no sense
  (a ring of one agent, an empty interval); the demo shows that message and stays usable;
* ``show(state)``: moves the figure's artists (created once, in ``__init__``) and fills the
  details panel, and returns the :class:`Verdict`, the one-line answer of the demo;
* ``figure`` (a matplotlib Figure outside pyplot), ``artists`` (the plot helpers of
  :mod:`lessonlib.teach.plotting`, each with ``data()`` to read back what is drawn),
  ``status`` (the verdict line), ``busy`` (shows that a computation is running),
  ``details`` (HTML: matrices, reports) and ``widget`` (the box to display).

How the figure reaches the screen: after ``show``, the Figure is rendered to PNG (Agg)
and put into an ``ipywidgets.Image`` of fixed size. Swapping an image's bytes neither
flickers nor duplicates the plot in JupyterLab 4 (pyplot is never involved, so the inline
backend never shows the figure a second time), it needs no front-end extension beyond
ipywidgets itself (so it works the same under Voila, in VS Code and on Binder), and the
PNG is part of the widget state, so a notebook saved with widget state shows the last
picture without a kernel. A move redraws only the artists that moved over the background
saved at the last full draw (:class:`lessonlib.teach.plotting.Picture`, blitting); the
axis limits stay put while the data still suit them, so a full draw (ticks, labels,
legends) happens only when they must change. Displaying a demo also offers a ``text/html``
snapshot (:meth:`Demo.snapshot_html`: the controls' values, the verdict, the picture and
the details), which nbconvert uses when no widget state was saved: a static HTML export
shows the demo's initial state.

The status line shows the demo's answer, a :class:`lessonlib.verdict.Verdict` (the one
result type of lessonlib): a mark and words first, then the colour of its kind
(:data:`lessonlib.verdict.STYLES`: ✔ yes, ✔? a yes resting on an unproven criterion such as
the LMI as printed, ✘ no, ? undecided). A demo may answer in two steps: :meth:`Demo.show`
draws the picture and gives a first verdict, :meth:`Demo.finish` (slow parts, such as an
LMI) completes it; the picture reaches the page before the second step starts.

Accessibility: every control has a ``description`` that is its visible label, the verdict
starts with a mark and a word (never colour alone), and the picture has an alt text,
:meth:`Demo.describe`, generated from what it shows after every move (also the ``alt`` of
the snapshot's ``<img>``). ipywidgets 8 gives a slider's handle (``role="slider"``) no
accessible name and an ``Image`` no ``alt``; the invisible :class:`ScreenReaderLabels`
widget in each demo sets them in the page (the slider's description as its
``aria-label``, :attr:`Demo.alt_text` as the picture's ``alt``) and makes the verdict line
a polite live region, so a screen reader announces a new verdict.

Errors: an exception inside a callback never escapes (ipywidgets would only print it to a
log the student does not see). ``ValueError`` and ``ArithmeticError`` (overflow, division
by zero; numpy's are raised too, with ``numpy.errstate``) become a *warning* in the status
line (⚠); anything else becomes an *internal error* (⛔) with its type, and the traceback
is kept in ``demo.last_traceback``. Both are :func:`problem` verdicts, styled apart from
every answer. The figure keeps showing the last valid state.

Long work (a button's search of many LMIs) can run as a *job* (:meth:`Demo.run_job`): in
a background thread when asked from the page, so that the sliders keep answering, with
its progress ("ray 3 of 12") in the status line as it goes; from code it runs at once.
One lock serialises every update of a demo (its figure is drawn by one thread at a time).
"""

from __future__ import annotations

import base64
import html
import threading
import time
import traceback
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from typing import Any

import anywidget
import ipywidgets as w
import numpy as np
import traitlets

from ..verdict import STYLES, Verdict
from .plotting import Picture

PROBLEMS = {
    "warning": ("#b35806", "⚠", "warning"),
    "error": ("#b2182b", "⛔", "internal error"),
}
"""Colour, mark and word of the two kinds of problem a status line can show."""


def problem(kind: str, sentence: str) -> Verdict:
    """Return the status line's verdict for a problem: ``"warning"`` or ``"error"``.

    A problem is not an answer: it says why there is none (a choice that makes no sense,
    numerical trouble, a bug). Its ``holds`` is ``None`` and its evidence names the kind,
    which the status line shows with its own mark (⚠ or ⛔), never as an answer.

    Examples
    --------
    >>> v = problem("warning", "h1 must be below h2")
    >>> status_text(v), v.holds
    ('⚠ warning: h1 must be below h2', None)
    """
    if kind not in PROBLEMS:
        raise ValueError(f"a problem is one of {list(PROBLEMS)}; got {kind!r}")
    return Verdict(PROBLEMS[kind][2], None, sentence, {"problem": kind})


def status_style(verdict: Verdict) -> tuple[str, str]:
    """Return the colour and mark of a verdict in a status line (a problem's, or its kind's)."""
    kind = verdict.evidence.get("problem") if isinstance(verdict.evidence, Mapping) else None
    if kind in PROBLEMS:
        return PROBLEMS[kind][0], PROBLEMS[kind][1]
    return STYLES[verdict.kind]


def _words(verdict: Verdict) -> str:
    head = f"{verdict.subject}: " if verdict.subject else ""
    sep = " · " if verdict.subject else ": "
    return head + verdict.status + (sep + verdict.sentence if verdict.sentence else "")


def status_text(verdict: Verdict) -> str:
    """Return a status line as plain text: the mark, then the words.

    ``"mark status: sentence"``, or with a subject ``"mark subject: status · sentence"``.

    Examples
    --------
    >>> status_text(Verdict("certified by the LMI as printed (proof has a gap)", True,
    ...                     proven=False))
    '✔? certified by the LMI as printed (proof has a gap)'
    >>> status_text(Verdict("converging", True, "Theorem 1: ✔ certified", subject="simulation"))
    '✔ simulation: converging · Theorem 1: ✔ certified'
    """
    return f"{status_style(verdict)[1]} {_words(verdict)}"


def status_html(verdict: Verdict) -> str:
    """Return a status line as HTML: the mark in bold, then the words, in the verdict's colour."""
    colour, mark = status_style(verdict)
    return (f"<span style='color:{colour};font-weight:bold'>{html.escape(mark)}</span> "
            f"<span style='color:{colour}'>{html.escape(_words(verdict))}</span>")


_ARIA_ESM = """
function label(root, model) {
  for (const slider of root.querySelectorAll('.widget-slider')) {
    const name = slider.querySelector('.widget-label')?.textContent.trim();
    for (const handle of slider.querySelectorAll('[role="slider"]')) {
      if (name && handle.getAttribute('aria-label') !== name) {
        handle.setAttribute('aria-label', name);
      }
    }
  }
  const alt = model.get('image_alt');
  for (const img of root.querySelectorAll('img.widget-image')) {
    if (img.getAttribute('alt') !== alt) img.setAttribute('alt', alt);
  }
  const status = root.querySelector('.lessonlib-status');
  if (status && status.getAttribute('aria-live') !== 'polite') {
    status.setAttribute('role', 'status');
    status.setAttribute('aria-live', 'polite');
  }
}

export default {
  render({ model, el }) {
    let observer = null;
    let tries = 0;
    const start = () => {
      const root = el.closest('.lessonlib-demo-widget');
      if (!root) {  // not in the page yet: ipywidgets attaches the box's children later
        if (++tries < 600) requestAnimationFrame(start);
        return;
      }
      label(root, model);
      // sliders are rebuilt when their range changes: label the new handles too
      observer = new MutationObserver(() => label(root, model));
      observer.observe(root, { childList: true, subtree: true });
      model.on('change:image_alt', () => label(root, model));
    };
    start();
    return () => observer?.disconnect();
  },
};
"""


class ScreenReaderLabels(anywidget.AnyWidget):
    """Invisible helper of every demo: names its sliders and picture for screen readers.

    In the page it gives each slider handle of the demo (``role="slider"``, which
    ipywidgets 8 leaves unnamed) the slider's description as ``aria-label``, gives the
    picture (an ``ipywidgets.Image``, which has no ``alt`` of its own) :attr:`image_alt` as
    ``alt``, and makes the verdict line a polite ARIA live region. It draws nothing; where
    its front end does not run the demo works the same, only less accessible.

    Attributes
    ----------
    image_alt : str
        The picture's alt text (the demo updates it after every move).

    Examples
    --------
    >>> ScreenReaderLabels(image_alt="a picture").image_alt
    'a picture'
    """

    _esm = _ARIA_ESM
    image_alt = traitlets.Unicode("").tag(sync=True)

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(layout=w.Layout(display="none"), **kwargs)


# ----------------------------------------------------------------- control builders
def float_slider(description: str, value: float, lo: float, hi: float, step: float,
                 fmt: str = ".2f") -> w.FloatSlider:
    """Return a float slider that reports only when released (one update per move)."""
    return w.FloatSlider(value=value, min=lo, max=hi, step=step, description=description,
                         readout_format=fmt, continuous_update=False,
                         style={"description_width": "initial"},
                         layout=w.Layout(width="320px"))


def int_slider(description: str, value: int, lo: int, hi: int) -> w.IntSlider:
    """Return an integer slider that reports only when released."""
    return w.IntSlider(value=value, min=lo, max=hi, description=description,
                       continuous_update=False, style={"description_width": "initial"},
                       layout=w.Layout(width="320px"))


def dropdown(description: str, options: Any, value: Any) -> w.Dropdown:
    """Return a dropdown with a readable description."""
    return w.Dropdown(options=options, value=value, description=description,
                      style={"description_width": "initial"}, layout=w.Layout(width="320px"))


def set_bounds(slider: w.FloatSlider | w.IntSlider, lo: float, hi: float) -> None:
    """Change a slider's range in an order ipywidgets accepts (it refuses ``min > max``)."""
    if lo > slider.max:
        slider.max = hi
        slider.min = lo
    else:
        slider.min = lo
        slider.max = hi


# ------------------------------------------------------------------------- the demo
class Demo:
    """Base class of the lesson demos; see the module docstring for the pattern.

    Subclasses build their controls and artists, then call ``super().__init__`` last and
    implement :meth:`compute` and :meth:`show` (and :meth:`on_control` when a control
    changes the demo's own state, or other controls, before computing; :meth:`finish` when
    part of the answer is slow and may follow the picture).

    Parameters
    ----------
    title : str
        Shown above the controls.
    controls : mapping of str to ipywidgets.ValueWidget
        In display order.
    figure : matplotlib.figure.Figure, optional
        The picture; ``None`` for a demo without one.
    artists : mapping, optional
        Handles to what is drawn (plot helpers, axes), for tests and subclasses. Those with
        a ``moving()`` method (:mod:`lessonlib.teach.plotting`) are redrawn alone on a move.
    layout : list of list of str, optional
        Rows of control names (default: two controls per row).

    Attributes
    ----------
    verdict : lessonlib.verdict.Verdict
        The answer shown in the status line (a :func:`problem` when there is none).
    timings : dict
        Seconds of the last update: ``compute``, ``draw`` (picture, PNG included),
        ``picture`` (from the start until the picture was sent), ``finish`` and ``total``.
    """

    busy_text = "computing…"
    """What the busy indicator says while a move is computed."""
    idle_seconds = 1.0
    """After a move made in the page, the pause before :meth:`idle_work` starts (seconds)."""

    def __init__(self, title: str, controls: Mapping[str, w.Widget], figure: Any = None,
                 artists: Mapping[str, Any] | None = None,
                 layout: list[list[str]] | None = None) -> None:
        self.title = title
        self.controls = dict(controls)
        self.figure = figure
        self.artists = dict(artists or {})
        self.state: Any = None
        self.verdict = Verdict("starting", None)
        self.last_error: BaseException | None = None
        self.last_traceback = ""
        self.timings: dict[str, float] = {}
        self._hold_depth = 0
        self._pending = False
        self._held_error = False
        self._quiet_depth = 0
        self._lock = threading.RLock()
        self._job: threading.Thread | None = None
        self._progress = ""
        self._page_moves = 0
        self._idle_timer: threading.Timer | None = None
        self.projector_scale: float | None = None
        self._projector_style: w.HTML | None = None
        self.alt_text = title
        self.screen_reader = ScreenReaderLabels(image_alt=title)

        self.status = w.HTML(layout=w.Layout(min_height="1.6em"))
        self.status.add_class("lessonlib-status")
        self.busy = w.HTML(layout=w.Layout(width="11em"))
        self.details = w.HTML()
        if figure is not None:
            self.png_dpi = float(figure.dpi)
            self.picture: Picture | None = Picture(figure, self._moving_artists)
            wpx, hpx = (round(float(v) * self.png_dpi) for v in figure.get_size_inches())
            self.image = w.Image(format="png", width=str(wpx), height=str(hpx),
                                 layout=w.Layout(max_width="100%", height="auto"))
            picture: list[w.Widget] = [self.image]
        else:
            self.image = None
            self.picture = None
            self.png_dpi = 0.0
            picture = []
        rows = layout or [list(self.controls)[i:i + 2] for i in range(0, len(self.controls), 2)]
        control_box = w.VBox([w.HBox([self.controls[n] for n in row]) for row in rows])
        header = w.HTML(f"<b>{html.escape(title)}</b>")
        self.widget = w.VBox([header, control_box, w.HBox([self.status, self.busy]),
                              *picture, self.details, self.screen_reader])
        self.widget.add_class("lessonlib-demo-widget")
        for name, ctl in self.controls.items():
            ctl.observe(lambda change, name=name: self._on_change(name, change["new"]),
                        names="value")
        self._update()

    # ------------------------------------------------------------ for subclasses
    def compute(self, values: Mapping[str, Any]) -> Any:
        """Return the demo's state for the controls' ``values`` (raise ValueError for bad ones)."""
        raise NotImplementedError

    def show(self, state: Any) -> Verdict:
        """Move the artists and the details to ``state``; return the verdict."""
        raise NotImplementedError

    def finish(self, state: Any) -> Verdict | None:
        """Complete the answer after the picture is out (slow parts); None: nothing to add.

        Called after :meth:`show` and the picture; may add to ``state`` and the details and
        return the final verdict. By default there is nothing to complete.
        """
        return None

    def on_control(self, name: str, value: Any) -> bool:
        """React to control ``name`` taking ``value`` before computing; False skips the update."""
        return True

    def idle_work(self) -> bool:
        """Do one piece of optional work ahead of need (say, compile an LMI); False: none left.

        Called in a timer thread :attr:`idle_seconds` after a move made in the page (never
        after moves made from code, so a notebook run or a grader does not pay for it), and
        again while it returns True and no control has moved meanwhile. Its errors are
        ignored: the work is redone, and the error shown, when it is needed.
        """
        return False

    def describe(self, state: Any) -> str:
        """Return the picture's alt text for ``state``, once :meth:`show` has drawn it.

        By default the sentences of the plot helpers in :attr:`artists` that have a
        ``describe()`` (:mod:`lessonlib.plotting`), panel by panel, else the title.
        Subclasses whose picture holds more (a graph drawing) override it.
        """
        parts = [a.describe() for a in self.artists.values() if callable(getattr(a, "describe",
                                                                                  None))]
        return panels(parts) if parts else self.title

    def _moving_artists(self) -> list[Any]:
        moving: list[Any] = []
        for helper in self.artists.values():
            if callable(getattr(helper, "moving", None)):
                moving += helper.moving()
        return moving

    # ------------------------------------------------------------------ driving
    def values(self) -> dict[str, Any]:
        """Return the current value of every control."""
        return {name: ctl.value for name, ctl in self.controls.items()}

    def set(self, **values: Any) -> Demo:
        """Set several controls at once, with one update at the end; return the demo."""
        unknown = set(values) - set(self.controls)
        if unknown:
            raise ValueError(f"{type(self).__name__} has no control(s) {sorted(unknown)}; "
                             f"its controls are {list(self.controls)}")
        with self.hold():
            for name, value in values.items():
                self.controls[name].value = value
        return self

    @contextmanager
    def hold(self) -> Iterator[Demo]:
        """Within this block control changes are recorded; the demo updates once at the end."""
        self._hold_depth += 1
        try:
            yield self
        finally:
            self._hold_depth -= 1
            if self._hold_depth == 0:
                pending, failed = self._pending, self._held_error
                self._pending = self._held_error = False
                if pending and not failed:  # a failed control change keeps its message
                    self._update()

    @contextmanager
    def quiet(self) -> Iterator[None]:
        """Within this block control changes are ignored (for syncing controls from code)."""
        self._quiet_depth += 1
        try:
            yield
        finally:
            self._quiet_depth -= 1

    def refresh(self) -> None:
        """Recompute and redraw from the current controls."""
        self._update()

    def act(self, action: Callable[[], Any]) -> None:
        """Run ``action`` (a button's work) with the busy indicator and error handling, then redraw.

        An error in ``action`` is shown in the status line like an error in :meth:`compute`.
        """
        self._update(action=action)

    @property
    def status_text(self) -> str:
        """The status line as plain text (mark and words), as a reader sees it."""
        return status_text(self.verdict) + (f" {self._progress}" if self._progress else "")

    @property
    def problem(self) -> str | None:
        """``"warning"`` or ``"error"`` when the status line shows a problem, else None."""
        kind = self.verdict.evidence.get("problem")
        return kind if kind in PROBLEMS else None

    @property
    def outcome(self) -> str:
        """The status line in one word: a verdict's kind, or the problem shown.

        ``"yes"``, ``"unproven"`` (a yes from an unproven criterion), ``"no"``,
        ``"undecided"`` (:attr:`lessonlib.verdict.Verdict.kind`), ``"warning"`` or ``"error"``.
        """
        return self.problem or self.verdict.kind

    # ------------------------------------------------------------------ jobs
    @property
    def job_running(self) -> bool:
        """Whether a background job (:meth:`run_job`) is running."""
        job = self._job
        return job is not None and job.is_alive()

    def run_job(self, label: str, unit: str, work: Callable[[Callable[[int, int], None]], Any],
                done: Callable[[Any], None], *, wait: bool = True) -> bool:
        """Run ``work(progress)``, then ``done(result)`` and a redraw; show progress as it goes.

        ``work`` calls ``progress(i, n)`` after each of its ``n`` steps; the status line then
        reads "⏳ label: unit i of n". With ``wait=False`` the job runs in a background thread
        (what a button asks for: the demo's controls keep answering meanwhile; :meth:`wait`
        joins it); otherwise it runs now. Errors are shown as in :meth:`act`. Returns False
        (and does nothing) while another job runs.
        """
        if self.job_running:
            return False

        def progress(i: int, n: int) -> None:
            with self._lock:
                self._progress = f"⏳ {label}: {unit} {i} of {n}"
                self._show_status()

        def run() -> None:
            try:
                with np.errstate(over="raise", invalid="raise", divide="raise"):
                    result = work(progress)
            except Exception as exc:
                with self._lock:
                    self._progress = ""
                    self.on_job(False)
                    self._fail(exc, f"{label}: ")
            else:
                with self._lock:
                    self._progress = ""
                    self.on_job(False)
                    done(result)
                    self._update_locked()

        with self._lock:
            self._progress = f"⏳ {label}: starting"
            self.on_job(True)
            self._show_status()
        if wait:
            run()
            return True
        self._job = threading.Thread(target=run, name=f"lessonlib {label}", daemon=True)
        self._job.start()
        return True

    def on_job(self, running: bool) -> None:
        """React to a job starting or ending (say, disable its button); called under the lock."""

    def wait(self, timeout: float | None = None) -> bool:
        """Wait for a background job to end; return True when none is running any more."""
        job = self._job
        if job is not None:
            job.join(timeout)
        return not self.job_running

    # ------------------------------------------------------------------ idle work
    def _on_change(self, name: str, value: Any) -> None:
        # ipywidgets locks a property while it applies a change sent by the page
        from_page = bool(getattr(self.controls[name], "_property_lock", None))
        self._update(name, value)
        if from_page and not self._quiet_depth:
            with self._lock:
                self._page_moves += 1
                self._arm_idle(self._page_moves)

    def _arm_idle(self, moves: int) -> None:
        if self._idle_timer is not None:
            self._idle_timer.cancel()
        self._idle_timer = threading.Timer(self.idle_seconds, self._on_idle, args=(moves,))
        self._idle_timer.daemon = True
        self._idle_timer.start()

    def _on_idle(self, moves: int) -> None:
        if moves != self._page_moves:  # moved again meanwhile: that move re-armed the timer
            return
        try:
            more = self.idle_work()
        except Exception:  # optional work: redone (and its error shown) when it is needed
            return
        with self._lock:
            if more and moves == self._page_moves:
                self._arm_idle(moves)

    # ------------------------------------------------------------------ pipeline
    def _update(self, name: str | None = None, value: Any = None,
                action: Callable[[], Any] | None = None) -> None:
        if self._quiet_depth:
            return
        with self._lock:
            self._update_locked(name, value, action)

    def _update_locked(self, name: str | None = None, value: Any = None,
                       action: Callable[[], Any] | None = None) -> None:
        self._set_busy(self.busy_text)
        start = time.perf_counter()
        drawn = False
        try:
            with np.errstate(over="raise", invalid="raise", divide="raise"):
                if action is not None:
                    action()
                if name is not None and self.on_control(name, value) is False:
                    return
                if self._hold_depth:
                    self._pending = True
                    return
                state = self.compute(self.values())
                mid = time.perf_counter()
                verdict = self.show(state)
                self._render()
                drawn = True
                self.alt_text = self.describe(state) if self.figure is not None else self.title
                self.screen_reader.image_alt = self.alt_text
                pictured = time.perf_counter()
                self.verdict = verdict
                self._show_status()
                final = self.finish(state)
                if final is not None:
                    verdict = final
            end = time.perf_counter()
            self.timings = {"compute": mid - start, "draw": pictured - mid,
                            "picture": pictured - start, "finish": end - pictured,
                            "total": end - start}
        except Exception as exc:
            self._held_error = self._hold_depth > 0
            self._fail(exc, "", drawn)
            return
        else:
            self.state = state
            self.last_error = None
            self.last_traceback = ""
        finally:
            self._set_busy("")
        self.verdict = verdict
        self._show_status()

    def _fail(self, exc: Exception, prefix: str = "", drawn: bool = False) -> None:
        """Show ``exc`` as a problem in the status line and keep its traceback."""
        self.last_error = exc
        self.last_traceback = traceback.format_exc()
        where = ("the picture shows this choice, its answer could not be completed" if drawn
                 else "the picture still shows the last valid choice")
        if isinstance(exc, (ValueError, ArithmeticError)):
            what = (f"numerical trouble at these values ({type(exc).__name__}: {exc})"
                    if isinstance(exc, ArithmeticError) else str(exc))
            self.verdict = problem("warning", f"{prefix}{what} ({where})")
        else:
            self.verdict = problem("error", f"{prefix}{type(exc).__name__}: {exc}. The demo "
                                   "stays usable; please report this with demo.last_traceback")
        self._show_status()

    def _set_busy(self, text: str) -> None:
        self.busy.value = (f"<span style='color:#595959'>⏳ {html.escape(text)}</span>" if text
                           else "")

    def _show_status(self) -> None:
        self.status.value = self._verdict_html(self.verdict)

    def _verdict_html(self, verdict: Verdict) -> str:
        line = status_html(verdict)
        if self._progress:
            line += (f" <span class='lessonlib-progress' style='color:#595959'>"
                     f"{html.escape(self._progress)}</span>")
        if self.projector_scale is None:
            return line
        colour = status_style(verdict)[0]
        size = round(_BASE_FONT_PX * self.projector_scale * _VERDICT_FONT_RATIO)
        return (f"<div class='lessonlib-verdict' style='font-size:{size}px;line-height:1.3;"
                f"border-left:0.35em solid {colour};padding:0.15em 0 0.15em 0.5em'>"
                f"{line}</div>")

    # ------------------------------------------------------------------ layout
    def for_projector(self, scale: float = 1.5) -> Demo:
        """Enlarge the demo for a projector (fonts, sliders, picture, verdict); return it.

        Parameters
        ----------
        scale : float
            Magnification of the controls' fonts and sizes, the slider widths and the
            picture's resolution, between 1 and 3 (1.5 suits a hall with a 1080p projector).
            The verdict is set in type about twice the controls' size. Calling it again
            changes the scale; the demo's computation is not touched.
        """
        scale = float(scale)
        if not 1.0 <= scale <= 3.0:
            raise ValueError(f"the projector scale must be between 1 and 3; got {scale}")
        with self._lock:
            old = self.projector_scale or 1.0
            self.projector_scale = scale
            ratio = scale / old
            for ctl in self.controls.values():
                width = ctl.layout.width
                if isinstance(width, str) and width.endswith("px"):
                    ctl.layout.width = f"{round(float(width[:-2]) * ratio)}px"
            if self.figure is not None and self.image is not None:
                self.png_dpi *= ratio
                self.figure.set_dpi(self.png_dpi)  # the canvas is drawn at the figure's dpi
                wpx, hpx = (round(float(v) * self.png_dpi)
                            for v in self.figure.get_size_inches())
                self.image.width, self.image.height = str(wpx), str(hpx)
                self._render()
            self.widget.add_class("lessonlib-projector")
            css = _projector_css(scale)
            if self._projector_style is None:
                self._projector_style = w.HTML(css)
                self.widget.children = (*self.widget.children, self._projector_style)
            else:
                self._projector_style.value = css
            self._show_status()
        return self

    def _render(self) -> None:
        if self.picture is None or self.image is None:
            return
        self.image.value = self.picture.png()

    # ------------------------------------------------------------------ output
    def png(self) -> bytes:
        """Return the current picture as PNG bytes (empty without a figure)."""
        if self.picture is None:
            return b""
        with self._lock:
            return self.picture.png()

    def snapshot_html(self) -> str:
        """Return a static HTML picture of the demo as it is now (no kernel needed to view it)."""
        vals = " · ".join(f"{html.escape(ctl.description or n)} = "
                          f"{html.escape(_show_value(ctl))}" for n, ctl in self.controls.items())
        img = ""
        if self.image is not None and self.image.value:
            data = base64.b64encode(bytes(self.image.value)).decode()
            img = (f"<img src='data:image/png;base64,{data}' width='{self.image.width}' "
                   f"style='max-width:100%;height:auto' alt='{html.escape(self.alt_text)}'>")
        return (f"<div class='lessonlib-demo'><b>{html.escape(self.title)}</b>"
                f"<div style='color:#555;font-size:90%'>{vals}</div>"
                f"<div>{status_html(self.verdict)}</div>{img}<div>{self.details.value}</div>"
                "<div style='color:#595959;font-size:85%'><i>A static picture of this demo; "
                "run the notebook to move its controls.</i></div></div>")

    def _repr_mimebundle_(self, **kwargs: Any) -> dict[str, Any]:
        bundle = self.widget._repr_mimebundle_(**kwargs)
        data = bundle[0] if isinstance(bundle, tuple) else bundle
        data = dict(data)
        data["text/html"] = self.snapshot_html()
        data["text/plain"] = f"{self.title}: {status_text(self.verdict)}"
        return data

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.title!r}: {status_text(self.verdict)}>"


def panels(descriptions: list[str]) -> str:
    """Join the sentences of a picture's panels: "left: ...; right: ..." (or "panel k").

    Examples
    --------
    >>> panels(["a graph", "its spectrum"])
    'Left: a graph. Right: its spectrum.'
    >>> panels(["one plot"])
    'One plot.'
    """
    if len(descriptions) == 1:
        text = descriptions[0]
        return text[:1].upper() + text[1:] + "."
    names = (["Left", "Right"] if len(descriptions) == 2 else
             [f"Panel {k + 1}" for k in range(len(descriptions))])
    return " ".join(f"{name}: {text}." for name, text in zip(names, descriptions, strict=True))


_BASE_FONT_PX = 13  # ipywidgets 8's --jp-widgets-font-size
_VERDICT_FONT_RATIO = 1.9


def _projector_css(scale: float) -> str:
    """Return the style sheet of the projector layout (ipywidgets 8's CSS variables, scaled)."""
    def px(v: float) -> str:
        return f"{round(v * scale)}px"

    return ("<style>.lessonlib-projector{"
            f"--jp-widgets-font-size:{px(_BASE_FONT_PX)};"
            f"--jp-widgets-inline-height:{px(28)};"
            f"--jp-widgets-inline-label-width:{px(80)};"
            f"--jp-widgets-inline-width:{px(300)};"
            f"--jp-widgets-inline-width-short:{px(148)};"
            f"--jp-widgets-slider-handle-size:{px(16)};"
            f"--jp-widgets-slider-track-thickness:{px(4)};"
            f"font-size:{px(_BASE_FONT_PX)}}}"
            ".lessonlib-projector .widget-readout{"
            "overflow:visible}</style>")


def _show_value(ctl: w.Widget) -> str:
    """Return a control's value as the student sees it (a dropdown's label, not its value)."""
    label = getattr(ctl, "label", None)
    if hasattr(ctl, "options") and label is not None:  # Dropdown, RadioButtons, ...
        return str(label)
    v = ctl.value
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)
