"""The lesson demos' pattern: controls -> compute -> show -> one PNG in an Image widget.

A :class:`Demo` subclass writes ``compute(values) -> state`` (lessonlib does the work),
``show(state, figure) -> Verdict`` (on :meth:`Demo.panels`) and ``describe(state)`` (alt text).
Each move draws with Agg, outside pyplot, into the Image's PNG: nothing shows twice or
flickers (JupyterLab 4, Voila, nbconvert); while limits, ticks and titles stay, only the data
are redrawn over the saved background. Without a kernel a demo is a static HTML snapshot. An
exception in a callback becomes a warning (``ValueError``, ``ArithmeticError``) or an
internal error in the status line, and the next move works.
"""

from __future__ import annotations

import base64
import html
import io
import time
import traceback
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from typing import Any

import anywidget
import ipywidgets as w
import numpy as np
import traitlets
from PIL import Image

from .._validate import finite_scalar
from ..verdict import _STYLES, Verdict
from . import plotting

# colour, mark and word of the two problems a status line shows instead of an answer
_PROBLEMS = {"warning": ("#b35806", "⚠", "warning"), "error": ("#b2182b", "⛔", "internal error")}


def _style(verdict: Verdict) -> tuple[str, str, str]:
    """Return a status line's colour, its head (mark, subject, status) and the rest."""
    kind = verdict.evidence.get("problem") if isinstance(verdict.evidence, Mapping) else None
    colour, mark = _PROBLEMS[kind][:2] if kind in _PROBLEMS else _STYLES[verdict.kind]
    return (colour, f"{mark} " + f"{verdict.subject}: " * bool(verdict.subject) + verdict.status,
            f": {verdict.sentence}" * bool(verdict.sentence))


def status_text(verdict: Verdict) -> str:
    """Return a status line as text, mark first.

    Examples
    --------
    >>> status_text(Verdict("certified by the LMI as printed (unproven)", True, proven=False))
    '✔? certified by the LMI as printed (unproven)'
    """
    return "".join(_style(verdict)[1:])


def status_html(verdict: Verdict) -> str:
    """Return a status line as HTML: mark and word in bold, in the verdict's colour.

    Examples
    --------
    >>> status_html(Verdict("holds", True, "1 <= 2"))
    "<span style='color:#1b7837'><b>✔ holds</b>: 1 &lt;= 2</span>"
    """
    colour, head, tail = _style(verdict)
    return f"<span style='color:{colour}'><b>{html.escape(head)}</b>{html.escape(tail)}</span>"


class _Image(w.Image):
    """An Image whose ``tooltip`` (``title``) shows: ipywidgets 8's view reads a ``description``."""

    description = traitlets.Unicode("").tag(sync=True)


_NAMES_ESM = """export default { render({ model, el }) {
  const root = () => el.closest('.lessonlib-demo-widget');
  const name = () => {
    if (!root()) return false;
    for (const s of root().querySelectorAll('.widget-slider')) {
      const label = s.querySelector('.widget-label')?.textContent.trim();
      for (const h of s.querySelectorAll('[role="slider"]'))
        if (label && h.getAttribute('aria-label') !== label) h.setAttribute('aria-label', label);
    }
    for (const img of root().querySelectorAll('img.widget-image'))
      if (img.getAttribute('alt') !== model.get('alt')) img.setAttribute('alt', model.get('alt'));
    return true;
  };
  let tries = 0, watch = null;
  const start = () => {
    if (!name()) { if (++tries < 600) requestAnimationFrame(start); return; }
    watch = new MutationObserver(name);  // sliders are rebuilt when their range changes
    watch.observe(root(), { childList: true, subtree: true });
  };
  start();
  model.on('change:alt', name);
  return () => watch?.disconnect();
} };"""


class _Names(anywidget.AnyWidget):
    """Invisible: names the slider handles (``aria-label``) and picture (``alt``), ipywidgets 8."""

    _esm = _NAMES_ESM
    alt = traitlets.Unicode("").tag(sync=True)


def _shown(ctl: w.Widget) -> str:
    if hasattr(ctl, "options") and getattr(ctl, "label", None) is not None:
        return str(ctl.label)
    return format(ctl.value, ctl.readout_format) if isinstance(ctl.value, float) else str(ctl.value)


class Demo:
    r"""Base of the lesson demos (see the module docstring).

    ``controls`` (by name, in display order) are laid out in ``rows`` (default two per row),
    ``extra`` widgets (buttons) under them; ``size`` is the picture's, in inches.

    Examples
    --------
    >>> class Square(Demo):
    ...     def compute(self, values):
    ...         return values["x"] ** 2
    ...     def show(self, state, figure):
    ...         self.panels(1)[0].bar([0], [state])
    ...         return Verdict("squared", True, f"{state:g}")
    >>> import ipywidgets
    >>> d = Square("square", {"x": ipywidgets.FloatSlider(2.0, description="x")}, size=(2, 2))
    >>> d.set(x=3.0).status_text, d.png[:4], d.for_projector(2).image.width
    ('✔ squared: 9', b'\x89PNG', '360')
    """

    def __init__(self, title: str, controls: Mapping[str, w.Widget],
                 rows: list[list[str]] | None = None, size: tuple[float, float] = (8.4, 3.6),
                 extra: list[w.Widget] = ()) -> None:
        self.title, self.controls, self.figure = title, dict(controls), plotting._new_figure(*size)
        self.state, self.verdict = None, Verdict("starting", None)
        self.alt_text, self.last_traceback, self.last_error = title, "", None
        self.timings: dict[str, float] = {}
        self._hold, self._quiet, self._failed = 0, 0, False
        self._progress, self._scale, self._axes = "", 1.0, []
        self._background: tuple[Any, Any] | None = None
        self.image = _Image(format="png", layout=w.Layout(max_width="100%", height="auto"))
        self.status, self.details, self._css = w.HTML(), w.HTML(), w.HTML()
        self._names = _Names(layout=w.Layout(display="none"))
        names = list(self.controls)
        self.widget = w.VBox([w.HTML(f"<b>{html.escape(title)}</b>"),
                              *(w.HBox([self.controls[n] for n in row]) for row in
                                rows or [names[i:i + 2] for i in range(0, len(names), 2)]),
                              *extra, self.status, self.image, self.details, self._css,
                              self._names])
        self.widget.add_class("lessonlib-demo-widget")
        for name, ctl in self.controls.items():
            ctl.observe(lambda change, name=name: self._changed(name, change["new"]), "value")
        self._fit_image()
        self.refresh()

    def _fit_image(self) -> None:
        """Give the picture the PNG's size: the page keeps its place and its aspect ratio."""
        self.image.width, self.image.height = map(str, self.figure.canvas.get_width_height())

    def compute(self, values: Mapping[str, Any]) -> Any:  # pragma: no cover - abstract
        """Return the state for the controls' values (raise ValueError for a bad choice)."""

    def show(self, state: Any, figure: Any) -> Verdict:  # pragma: no cover - abstract
        """Draw ``state`` on :meth:`panels`, fill :attr:`details`; return the verdict."""

    def describe(self, state: Any) -> str:
        """Return the picture's alt text for ``state``: its ``"alt"`` if any, else the title."""
        return state.get("alt", self.title) if isinstance(state, Mapping) else self.title

    def on_control(self, name: str, value: Any) -> bool:
        """React to a change before computing (sync other controls); False: nothing to redraw."""
        return True

    def panels(self, *ratios: float, **adjust: float) -> list[Any]:
        """Return the picture's axes side by side (widths ``ratios``), made once, wiped per move."""
        if not self._axes:
            self._axes = list(np.atleast_1d(self.figure.subplots(
                1, len(ratios), gridspec_kw={"width_ratios": ratios})))
            self.figure.subplots_adjust(**adjust)
            for ax in self._axes:  # few tick labels: text is most of a full draw
                ax.locator_params(nbins=5)
        return self._axes

    # ------------------------------------------------------------------ driving
    def values(self) -> dict[str, Any]:
        """Every control's value (floats rounded to 10 digits: no 0.8000000000000002)."""
        return {n: round(c.value, 10) if isinstance(c.value, float) else c.value
                for n, c in self.controls.items()}

    def set(self, **values: Any) -> Demo:
        """Set controls in order, then update once; return the demo."""
        if unknown := set(values) - set(self.controls):
            raise ValueError(f"no control(s) {sorted(unknown)}; the controls are "
                             f"{list(self.controls)}")
        self._hold, self._failed = self._hold + 1, False
        try:
            for name, value in values.items():
                self.controls[name].value = value
        finally:
            self._hold -= 1
        if not self._failed:
            self.refresh()
        return self

    @contextmanager
    def quiet(self) -> Iterator[None]:
        """Inside this block control changes are ignored (a demo syncing its own controls)."""
        self._quiet += 1
        try:
            yield
        finally:
            self._quiet -= 1

    def _changed(self, name: str, value: Any) -> None:
        if self._quiet:
            return
        redraw = []
        if not self._safely(lambda: redraw.append(self.on_control(name, value))):
            self._failed = True
        elif redraw[0] is not False and not self._hold:
            self.refresh()

    def refresh(self) -> None:
        """Compute, draw and show the current controls (errors go to the status line)."""
        self._safely(self._update)

    def _update(self) -> None:
        start = time.perf_counter()
        with np.errstate(over="raise", invalid="raise", divide="raise"):
            state = self.compute(self.values())
        mid = time.perf_counter()
        for ax in self._axes:
            plotting._wipe(ax)
        verdict = self.show(state, self.figure)
        png, alt = self._render(), self.describe(state)
        self.state, self.verdict, self.alt_text, self.last_error = state, verdict, alt, None
        self.image.value, self.image.tooltip, self._names.alt = png, alt, alt
        self._show_status()
        end = time.perf_counter()
        self.timings.update(compute=mid - start, draw=end - mid, total=end - start)

    def _render(self) -> bytes:
        """Draw in full when limits, ticks or titles changed; else only the data, over the rest."""
        fig, canvas = self.figure, self.figure.canvas
        data = [a for ax in self._axes for a in (*ax.lines, *ax.collections, *ax.patches,
                                                 *ax.texts, *ax.images, ax.get_legend())
                if a is not None and not hasattr(a, "kept")]  # kept legends: background
        key = (fig.dpi, *((ax.get_xlim(), ax.get_ylim(), ax.get_title(), ax.get_xlabel(),
                           ax.get_ylabel(), str(getattr(ax.get_legend(), "kept", "")),
                           *(t.get_text() for t in ax.get_xticklabels() + ax.get_yticklabels()))
                          for ax in fig.axes))
        self.timings["full draw"] = full = self._background is None or self._background[0] != key
        if full:
            for a in data:
                a.set_visible(False)
            canvas.draw()
            self._background = (key, canvas.copy_from_bbox(fig.bbox))
            for a in data:
                a.set_visible(True)
        canvas.restore_region(self._background[1])
        for a in sorted(data, key=lambda a: a.get_zorder()):
            a.axes.draw_artist(a)
        buf = io.BytesIO()
        Image.frombuffer("RGBA", canvas.get_width_height(), canvas.buffer_rgba(), "raw",
                         "RGBA", 0, 1).save(buf, "png", compress_level=1)
        return buf.getvalue()

    def _safely(self, work: Callable[[], Any]) -> bool:
        try:
            work()
            return True
        except Exception as exc:  # a widget never dies: the message goes to the status line
            self.last_error, self.last_traceback = exc, traceback.format_exc()
            if isinstance(exc, (ValueError, ArithmeticError)):
                self.verdict = Verdict("warning", None, f"{exc} (the picture still shows the "
                                       "last valid choice)", {"problem": "warning"})
            else:
                self.verdict = Verdict("internal error", None, f"{type(exc).__name__}: {exc}; "
                                       "the demo stays usable (see demo.last_traceback)",
                                       {"problem": "error"})
            self._show_status()
            return False

    def run_job(self, label: str, work: Callable[[], Any], done: Callable[[Any], None]) -> bool:
        """Run long ``work()`` ("⏳ label…" shown), then ``done(result)``; return success."""
        self._progress = f"⏳ {label}…"
        self._show_status()
        try:
            ok = self._safely(lambda: done(work()))
        finally:
            self._progress = ""
        self.refresh() if ok else self._show_status()
        return ok

    # ------------------------------------------------------------------ output
    @property
    def status_text(self) -> str:
        """The status line as plain text, as a reader sees it."""
        return status_text(self.verdict) + f" {self._progress}" * bool(self._progress)

    @property
    def png(self) -> bytes:
        """The picture shown now, as PNG bytes."""
        return bytes(self.image.value)

    def _show_status(self) -> None:
        size = round(13 * 1.9 * self._scale) if self._scale > 1 else 14
        self.status.value = (f"<div class='lessonlib-status lessonlib-verdict' role='status' "
                             f"aria-live='polite' style='font-size:{size}px;border-left:0.3em "
                             f"solid {_style(self.verdict)[0]};padding-left:0.4em'>"
                             f"{status_html(self.verdict)} {html.escape(self._progress)}</div>")

    def for_projector(self, scale: float = 1.5) -> Demo:
        """Enlarge type, controls, verdict and picture by ``scale`` (1 to 3); return the demo."""
        if not 1.0 <= finite_scalar("the projector scale", scale) <= 3.0:
            raise ValueError(f"the projector scale must be between 1 and 3; got {scale}")
        self._scale = float(scale)
        self.figure.set_dpi(plotting._DPI * self._scale)
        self._fit_image()
        self.widget.add_class("lessonlib-projector")
        px = {k: round(v * self._scale) for k, v in (("font", 13), ("h", 28), ("w", 300))}
        self._css.value = (f"<style>.lessonlib-projector{{font-size:{px['font']}px;--jp-"
                           f"widgets-font-size:{px['font']}px;--jp-widgets-inline-height:"
                           f"{px['h']}px;--jp-widgets-inline-width:{px['w']}px}}</style>")
        self.refresh()
        return self

    def snapshot_html(self) -> str:
        """Return a static HTML picture of the demo now: controls, verdict, picture, details."""
        values = " · ".join(f"{html.escape(c.description or n)} = {html.escape(_shown(c))}"
                            for n, c in self.controls.items())
        data, im = base64.b64encode(self.png).decode("ascii"), self.image
        return (f"<div class='lessonlib-demo'><b>{html.escape(self.title)}</b><div style="
                f"'color:#555555'>{values}</div><div>{status_html(self.verdict)}</div><img "
                f"src='data:image/png;base64,{data}' width='{im.width}' height='{im.height}' "
                f"alt='{html.escape(self.alt_text, quote=True)}' style='max-width:100%;"
                "height:auto'>"
                f"<div>{self.details.value}</div><div style='color:#595959'><i>A static picture "
                "of this demo; run the notebook to move its controls.</i></div></div>")

    def _repr_mimebundle_(self, **kwargs: Any) -> dict[str, Any]:
        bundle = self.widget._repr_mimebundle_(**kwargs)
        data = dict(bundle[0] if isinstance(bundle, tuple) else bundle or {})
        return data | {"text/html": self.snapshot_html(),
                       "text/plain": f"{self.title}: {self.status_text}"}

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.title!r}: {self.status_text}>"
