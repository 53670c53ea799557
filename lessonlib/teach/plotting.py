"""Figures for the lessons (matplotlib). No mathematics here: it only draws what others compute.

No pyplot anywhere: every figure is made by :func:`new_figure`, outside pyplot's state, and
shows itself in any Jupyter front end (JupyterLab, Voila, nbconvert, Binder, Colab) without
``%matplotlib inline`` or ipympl. Every figure says in words what it shows (its *alt text*,
for a screen reader and for a page whose images are off): the static figures are
:class:`DescribedFigure` objects that carry it, and each plot helper below has
``describe()``, a sentence generated from the data it draws now, which the demos
(:mod:`lessonlib.teach.demo`) put on their picture after every move.
"""

from __future__ import annotations

import base64
import html
import io
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from .. import graphs, lmi
from .._format import cnums, num

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from ..system import MultiAgentSystem

_MAX_DESCRIBED_EDGES = 12
_MAX_LISTED_VALUES = 6


class DescribedFigure(Figure):
    """A matplotlib Figure that carries its alt text and shows it in Jupyter.

    Displayed in a notebook it offers ``text/html`` (the PNG in an ``<img>`` whose ``alt``
    is :attr:`alt_text`), ``image/png`` and ``text/plain``; a front end that shows HTML
    (JupyterLab, VS Code, nbconvert, the course site) so gives the picture a text a screen
    reader can announce. It also shows without pyplot: a Figure made outside pyplot has no
    ``image/png`` formatter until something imports pyplot in the kernel.

    Attributes
    ----------
    alt_text : str
        What the figure shows, in one or two sentences (empty: unknown).

    Examples
    --------
    >>> fig = new_figure(2, 1)
    >>> fig.alt_text = "an empty figure"
    >>> "alt='an empty figure'" in fig._repr_mimebundle_()["text/html"]
    True
    """

    alt_text: str = ""

    def _repr_mimebundle_(self, include: Any = None, exclude: Any = None) -> dict[str, str]:
        buf = io.BytesIO()
        self.savefig(buf, format="png", bbox_inches="tight")
        data = base64.b64encode(buf.getvalue()).decode("ascii")
        alt = html.escape(self.alt_text or "a figure")
        return {"text/html": f"<img src='data:image/png;base64,{data}' alt='{alt}' "
                             "style='max-width:100%'>",
                "image/png": data, "text/plain": f"<{type(self).__name__}: {alt}>"}


def describe_graph(graph: MultiAgentSystem | ArrayLike) -> str:
    """Return a sentence saying what :func:`draw_graph` shows: agents, edges, arrows, roots.

    Parameters
    ----------
    graph : MultiAgentSystem or array_like
        A system, or an adjacency matrix.

    Returns
    -------
    str
        The agents and edges in Procedure 1 order (the first 12), each edge as the arrow
        drawn (information flows from j to i for an edge (i, j)), and the roots.

    Examples
    --------
    >>> describe_graph(graphs.paper_graph())  # doctest: +NORMALIZE_WHITESPACE
    'directed graph of 3 agents and 3 edges, arrows in the direction information flows:
    edge 1: 1 → 2, edge 2: 3 → 2, edge 3: 2 → 3; roots (darker): 1'
    """
    adj = graphs.validate_adjacency(getattr(graph, "adjacency", graph))
    N = adj.shape[0]
    edges = graphs.procedure1_edges(adj)
    arrows = [f"edge {k + 1}: {j + 1} → {i + 1}" + ("" if adj[i, j] == 1 else
                                                    f" (weight {adj[i, j]:g})")
              for k, (i, j) in enumerate(edges[:_MAX_DESCRIBED_EDGES])]
    if len(edges) > _MAX_DESCRIBED_EDGES:
        arrows.append(f"and {len(edges) - _MAX_DESCRIBED_EDGES} more")
    roots = [str(v + 1) for v in graphs.roots(adj)]
    text = (f"directed graph of {N} agent{'s' if N != 1 else ''} and {len(edges)} "
            f"edge{'s' if len(edges) != 1 else ''}")
    if edges:
        text += ", arrows in the direction information flows: " + ", ".join(arrows)
    return text + (f"; roots (darker): {', '.join(roots)}" if roots else
                   "; no root: no agent reaches every other one")


def _values(values: np.ndarray) -> str:
    """Up to a few eigenvalues in full, more as a count and the rightmost real part."""
    if values.size <= _MAX_LISTED_VALUES:
        return cnums(values, 3)
    return f"{values.size} values, the rightmost at Re = {num(float(values.real.max()), 3)}"


def _layout(N: int, adjacency: np.ndarray) -> dict[int, np.ndarray]:
    """Agent 1 on top, the others on a circle: readable for the small graphs of the lessons."""
    import networkx as nx

    if N <= 8:
        angles = np.pi / 2 + 2 * np.pi * np.arange(N) / max(N, 1)
        return {i: np.array([np.cos(a), np.sin(a)]) for i, a in enumerate(angles)}
    G = nx.from_numpy_array(adjacency, create_using=nx.DiGraph)
    return {int(k): np.asarray(v) for k, v in nx.kamada_kawai_layout(G.to_undirected()).items()}


def draw_graph(
    graph: MultiAgentSystem | ArrayLike, ax: Axes | None = None, *, edge_labels: bool = True,
    title: str | None = None,
) -> Axes:
    """Draw the communication graph: agents labelled 1..N, each edge with its Procedure 1 index k.

    An arrow points from ``j`` to ``i`` for an edge ``(i, j)``: the direction in which
    information flows (agent i listens to agent j). Roots are drawn in a darker colour.

    Parameters
    ----------
    graph : MultiAgentSystem or array_like
        A system, or an adjacency matrix.
    ax : matplotlib.axes.Axes, optional
        Where to draw (a new figure by default).
    edge_labels : bool
        Label each edge with ``k`` (and its weight when it is not 1).
    title : str, optional
        Axes title.
    """
    import networkx as nx

    adj = graphs.validate_adjacency(getattr(graph, "adjacency", graph))
    N = adj.shape[0]
    if ax is None:
        ax = new_figure(4, 4).subplots()
    G = nx.DiGraph()
    G.add_nodes_from(range(N))
    edges = graphs.procedure1_edges(adj)
    G.add_edges_from((j, i) for i, j in edges)  # information flows j -> i
    pos = _layout(N, adj)
    rts = set(graphs.roots(adj))
    colours = ["#1f4e79" if v in rts else "#9dc3e6" for v in range(N)]
    nx.draw_networkx_nodes(G, pos, ax=ax, node_color=colours, node_size=600)
    nx.draw_networkx_labels(G, pos, ax=ax, labels={v: str(v + 1) for v in range(N)},
                            font_color="white", font_weight="bold")
    nx.draw_networkx_edges(G, pos, ax=ax, arrows=True, arrowsize=18, node_size=600,
                           connectionstyle="arc3,rad=0.15", edge_color="#404040")
    if edge_labels:
        labels = {}
        for k, (i, j) in enumerate(edges):
            w = adj[i, j]
            labels[(j, i)] = f"k={k + 1}" + ("" if w == 1 else f" ({w:g})")
        nx.draw_networkx_edge_labels(G, pos, edge_labels=labels, ax=ax, font_size=8,
                                     connectionstyle="arc3,rad=0.15", label_pos=0.5)
    ax.set_title(title if title is not None else f"{N} agents, {len(edges)} edges "
                 "(arrow: direction of information)", fontsize=9)
    ax.set_axis_off()
    ax.margins(0.15)
    if isinstance(ax.figure, DescribedFigure) and len(ax.figure.axes) == 1:
        ax.figure.alt_text = describe_graph(adj)
    return ax


# --------------------------------------------------------------- figures updated in place
# The demos of lessonlib.widgets keep one matplotlib Figure and change its artists' data on
# every slider move (never a new figure). Each helper below creates its artists once, has
# ``update(...)`` to change them, and ``data()`` to read back what is plotted (for tests).

def graph_figure(graph: MultiAgentSystem | ArrayLike, title: str | None = None) -> Figure:
    """Return a figure of the communication graph (:func:`draw_graph`), with its alt text.

    Examples
    --------
    >>> fig = graph_figure(graphs.paper_graph())
    >>> fig.alt_text.startswith("directed graph of 3 agents and 3 edges")
    True
    """
    return draw_graph(graph, title=title).figure


#: Legends of the demos' plots: opaque and square, so that a quick redraw pastes their pixels
#: back (:class:`Picture`) instead of laying out their text on every move.
_LEGEND = {"fontsize": 7, "framealpha": 1.0, "fancybox": False}

_SERIES_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
                   "#e377c2", "#17becf", "#bcbd22", "#7f7f7f")


def new_figure(width: float, height: float, dpi: float = 90) -> DescribedFigure:
    """Return a matplotlib Figure that is not managed by pyplot (so it is never shown twice).

    It is a :class:`DescribedFigure`: set its ``alt_text`` to say what it shows.
    """
    return DescribedFigure(figsize=(width, height), dpi=dpi)


# ------------------------------------------------------- a picture redrawn after every move
class Picture:
    """A figure rendered to PNG after every move, redrawing only the artists that moved.

    A full matplotlib draw lays out every tick, label and legend again: most of a slider
    move's time (measured in ``benchmarks/sliders.py``). The plot helpers below change only
    their data on a move (:meth:`moving` lists those artists) and keep their axis limits
    while the data still suit them (:func:`steady_limits`), so most moves change nothing
    else. Then :meth:`png` does what matplotlib calls *blitting*: it restores the background
    saved at the last full draw (``copy_from_bbox`` / ``restore_region`` on the Agg canvas),
    draws the moving artists over it, and encodes the pixels once.

    Whether anything else changed is matplotlib's own bookkeeping: changing a visible
    artist marks the figure *stale*; an *animated* artist does not (it is redrawn by hand).
    A stale figure gets a full draw: the moving artists and everything above them in their
    axes (legends, spines, titles, by ``zorder``) are set animated, the rest is drawn and
    saved as the background, and the animated ones are drawn on top in ``zorder`` order,
    as a full draw would. A PNG made by ``savefig`` draws the animated artists as usual.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
        The figure (an Agg canvas is attached to it).
    moving : callable, optional
        Returns the artists that change on a move (called at every full draw).

    Attributes
    ----------
    full_draws, quick_draws : int
        How many renders needed a full draw, and how many only redrew the moving artists.

    Examples
    --------
    >>> fig = new_figure(3, 2)
    >>> plot = BarPanel(fig.subplots(), ["x"])
    >>> picture = Picture(fig, plot.moving)
    >>> plot.update([1.0]); first = picture.png()
    >>> plot.update([0.9]); second = picture.png()
    >>> first[1:4], picture.full_draws, picture.quick_draws
    (b'PNG', 1, 1)
    """

    def __init__(self, figure: Figure, moving: Any = None) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        self.figure = figure
        self.canvas = FigureCanvasAgg(figure)
        self._moving = moving if moving is not None else (lambda: ())
        self._background: Any = None
        self._layers: list[Any] = []
        self._stamps: list[Any] = []
        self.full_draws = 0
        self.quick_draws = 0

    def invalidate(self) -> None:
        """Make the next :meth:`png` a full draw."""
        self._background = None

    def draw(self) -> None:
        """Bring the canvas up to date (a full draw only when something static changed)."""
        fig = self.figure
        if self._background is None or fig.stale:
            self._full_draw()
        else:
            self.canvas.restore_region(self._background)
            self.quick_draws += 1
        renderer = self.canvas.get_renderer()
        for artist in self._layers:
            if artist.get_visible():
                artist.draw(renderer)
        for stamp in self._stamps:  # each opaque legend on top, as in the full draw
            self.canvas.restore_region(stamp)
        # drawing a legend or a title moves its own parts, which marks the figure stale:
        # that is drawing, not a change, and what is drawn now is up to date
        self.figure.stale = False

    def _full_draw(self) -> None:
        from matplotlib.axis import Axis
        from matplotlib.legend import Legend
        from matplotlib.transforms import Bbox

        for artist in self._layers:
            artist.set_animated(False)
        renderer = self.canvas.get_renderer()  # extents below are laid out on the fly
        moving = {id(a): a for a in self._moving()}
        layers: list[Any] = []
        stamped: list[Any] = []
        for ax in self.figure.axes:
            children = ax.get_children()
            mine = [c for c in children if id(c) in moving]
            if not mine:
                continue
            lowest = min(c.get_zorder() for c in mine)
            # where the moving artists can draw: their clip box, else anywhere
            reach = [c.get_clip_box() if c.get_clip_on() and c.get_clip_box() is not None
                     else self.figure.bbox for c in mine]
            above = [c for c in children if id(c) in moving or (
                c is not ax.patch and not isinstance(c, Axis) and c.get_visible()
                and c.get_zorder() >= lowest and _overlaps(c, reach, renderer))]
            above.sort(key=lambda c: c.get_zorder())  # stable, as in Axes.draw
            # An opaque square legend on top hides what lies under it: it stays in the
            # background, and its pixels there (frame included) are pasted back after the
            # moving artists are drawn. Laying out its text on every move would cost more
            # than the rest of the move's drawing; only the antialiased pixels just outside
            # its frame line show the background there instead of a line passing under it.
            while above and isinstance(above[-1], Legend) and _opaque(above[-1]) and \
                    id(above[-1]) not in moving:
                stamped.append(above.pop())
            layers += above
            for c in above:
                moving.pop(id(c), None)
        layers += list(moving.values())  # not in an Axes: drawn last
        for artist in layers:
            artist.set_animated(True)
        self._layers = layers
        self.canvas.draw()  # everything that is not animated: the background
        self._background = self.canvas.copy_from_bbox(self.figure.bbox)
        self._stamps = []
        for legend in stamped:
            box = legend.get_window_extent(renderer)
            self._stamps.append(self.canvas.copy_from_bbox(Bbox.from_extents(
                math.floor(box.x0), math.floor(box.y0), math.ceil(box.x1), math.ceil(box.y1))))
        self.full_draws += 1

    def pixels(self) -> np.ndarray:
        """Return the canvas as an (height, width, 4) uint8 array, drawn up to date."""
        self.draw()
        return np.asarray(self.canvas.buffer_rgba()).copy()

    def png(self, compress_level: int = 1) -> bytes:
        """Draw (see :meth:`draw`) and return the canvas as PNG bytes.

        The default compression is zlib's fastest (level 1): on these line drawings it is
        about as small as the default level 6 and a few times faster. An opaque figure is
        encoded without its alpha channel.
        """
        from PIL import Image

        self.draw()
        width, height = self.canvas.get_width_height(physical=True)
        image = Image.frombuffer("RGBA", (width, height), self.canvas.buffer_rgba(), "raw",
                                 "RGBA", 0, 1)
        if self.figure.get_facecolor()[3] == 1.0:
            image = image.convert("RGB")
        buf = io.BytesIO()
        image.save(buf, format="png", compress_level=compress_level)
        return buf.getvalue()


def _opaque(legend: Any) -> bool:
    """Whether a legend's frame is a fully opaque rectangle (so it hides what is under it)."""
    frame = legend.get_frame()
    alpha = frame.get_alpha()
    square = getattr(frame.get_boxstyle(), "pad", None) is not None and \
        type(frame.get_boxstyle()).__name__ == "Square"
    return (legend.get_frame_on() and square and (alpha is None or alpha >= 1)
            and frame.get_facecolor()[3] >= 1)


def _overlaps(artist: Any, regions: list[Any], renderer: Any) -> bool:
    """Whether an artist's extent meets one of ``regions`` (when unknown: yes)."""
    try:
        box = artist.get_window_extent(renderer)
    except Exception:  # an artist without an extent: assume the worst
        return True
    if not (np.all(np.isfinite(box.get_points())) and box.width >= 0 and box.height >= 0):
        return True
    return any(box.overlaps(region) for region in regions)


def nice_ceil(x: float) -> float:
    """Return the smallest of 1, 2, 5 times a power of ten that is >= ``x`` (> 0).

    Examples
    --------
    >>> nice_ceil(0.275), nice_ceil(0.16), nice_ceil(3.0), nice_ceil(0.5)
    (0.5, 0.2, 5.0, 0.5)
    """
    if not (x > 0 and math.isfinite(x)):
        raise ValueError(f"nice_ceil needs a positive finite number; got {x}")
    power = 10.0 ** math.floor(math.log10(x))
    for factor in (1.0, 2.0, 5.0, 10.0):
        if factor * power >= x * (1 - 1e-12):
            return float(f"{factor * power:.12g}")
    raise AssertionError("unreachable")


def steady_limits(current: tuple[float, float] | None, lo: float, hi: float, *,
                  pad: tuple[float, float] = (0.08, 0.08), margin: float = 0.0,
                  fill: float = 0.5, nice: bool = False) -> tuple[float, float]:
    """Return axis limits for data in ``[lo, hi]``: the current ones while they still suit.

    New limits are the data's range widened by ``pad`` (fractions of the data's span,
    below and above) and by ``margin`` (absolute); with ``nice``, rounded outwards to a
    multiple of 1, 2 or 5 times a power of ten (a fifth of their width or less), so that
    the next data, a little wider, still fit. The current limits are kept instead when the
    data lie inside them and the new limits would be at least ``fill`` of their width.
    Keeping them means no relayout of ticks on a move (see :class:`Picture`). Non-finite
    bounds keep the current limits.

    Examples
    --------
    >>> steady_limits(None, 0.0, 1.0)
    (-0.08, 1.08)
    >>> steady_limits((-0.08, 1.08), 0.1, 0.9)  # still inside and wide enough: kept
    (-0.08, 1.08)
    >>> steady_limits((-0.08, 1.08), 0.1, 0.3, pad=(0.0, 0.1))  # too narrow now: new limits
    (0.1, 0.32)
    >>> steady_limits(None, -3.2, 5.1, nice=True)
    (-4.0, 6.0)
    """
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return current if current is not None else (0.0, 1.0)
    lo, hi = min(lo, hi), max(lo, hi)
    span = max(hi - lo, 1e-9 * max(1.0, abs(lo), abs(hi)))
    new = (lo - pad[0] * span - margin, hi + pad[1] * span + margin)
    if nice:
        step = nice_ceil((new[1] - new[0]) / 5)
        new = (math.floor(new[0] / step + 1e-9) * step, math.ceil(new[1] / step - 1e-9) * step)
        new = (float(f"{new[0]:.12g}"), float(f"{new[1]:.12g}"))
    if current is not None:
        c_lo, c_hi = current
        if c_lo <= lo and hi <= c_hi and new[1] - new[0] >= fill * (c_hi - c_lo):
            return current
    return new


def set_limits(ax: Axes, x: tuple[float, float] | None = None,
               y: tuple[float, float] | None = None) -> None:
    """Set the axes' limits only where they change (a change means a full redraw)."""
    if x is not None and tuple(ax.get_xlim()) != tuple(x):
        ax.set_xlim(*x)
    if y is not None and tuple(ax.get_ylim()) != tuple(y):
        ax.set_ylim(*y)


def _set_text(text: Any, value: str) -> None:
    """Change a text only when it differs (a change makes the next picture a full draw)."""
    if text.get_text() != value:
        text.set_text(value)
        if text.stale_callback is None:  # an axis label tells no parent that it changed
            figure = text.get_figure()
            if figure is not None:
                figure.stale = True


class EigenvaluePlot:
    """Eigenvalues in the complex plane, in named groups, with the unstable half-plane shaded.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    title : str
        Axes title.
    shade_unstable : bool
        Shade ``Re s >= 0`` (for eigenvalues of a dynamics matrix; not for Laplacians).
    """

    def __init__(self, ax: Axes, title: str = "", *, shade_unstable: bool = True) -> None:
        from matplotlib.patches import Rectangle

        self.ax = ax
        self._series: list = []
        self._labels: list[str] = []
        self._legend: tuple = ()
        self._scaled = False
        ax.axhline(0, color="#999999", lw=0.8, zorder=0)
        ax.axvline(0, color="#999999", lw=0.8, zorder=0)
        self._shade = Rectangle((0, 0), 1, 1, transform=ax.get_xaxis_transform(),
                                color="#f4cccc", zorder=-1, visible=shade_unstable)
        ax.add_patch(self._shade)
        ax.set_xlabel("Re", fontsize=8)
        ax.set_ylabel("Im", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_title(title, fontsize=9)

    def update(self, groups: Sequence[tuple[str, ArrayLike]], markers: Sequence[str] = ()) -> None:
        """Plot each ``(label, eigenvalues)`` group (marker ``markers[g]``, default dots)."""
        while len(self._series) < len(groups):
            g = len(self._series)
            self._series.append(self.ax.scatter([], [], s=36, zorder=3,
                                                color=_SERIES_COLOURS[g % len(_SERIES_COLOURS)]))
        pts = []
        self._labels = []
        for g, coll in enumerate(self._series):
            if g < len(groups):
                label, vals = groups[g]
                z = np.atleast_1d(np.asarray(vals, dtype=complex))
                coll.set_offsets(np.column_stack([z.real, z.imag]) if z.size else np.zeros((0, 2)))
                coll.set_paths([_marker_path(markers[g] if g < len(markers) else "o")])
                coll.set_label(label)
                coll.set_visible(True)
                self._labels.append(label)
                pts.append(z)
            else:
                coll.set_offsets(np.zeros((0, 2)))
                coll.set_visible(False)
                coll.set_label("_hidden")
        allpts = np.concatenate(pts) if pts else np.zeros(0, complex)
        self._autoscale(allpts)
        width = max(self.ax.get_xlim()[1], 0.0)
        if self._shade.get_width() != width:
            self._shade.set_x(0.0)
            self._shade.set_width(width)
        legend = (tuple(self._labels), tuple(markers[:len(groups)]))
        if self._labels and legend != self._legend:
            self.ax.legend(loc="upper left", **_LEGEND)
        self._legend = legend

    def moving(self) -> list[Any]:
        """Return the artists a move changes (for :class:`Picture`): the points."""
        return list(self._series)

    def _autoscale(self, z: np.ndarray) -> None:
        re = np.append(z.real, 0.0)
        im = np.append(z.imag, 0.0)
        span = max(float(np.ptp(re)), float(np.ptp(im)), 1e-3)
        pad = 0.15 * span + 0.1
        x = steady_limits(self.ax.get_xlim() if self._scaled else None, float(re.min()),
                          float(re.max()), pad=(0.0, 0.0), margin=pad)
        half = max(float(np.abs(im).max()) + pad, 0.5 * (x[1] - x[0]) * 0.4)
        y = steady_limits(self.ax.get_ylim() if self._scaled else None, -half, half,
                          pad=(0.0, 0.0))
        set_limits(self.ax, x, y)
        self._scaled = True

    def data(self) -> dict[str, np.ndarray]:
        """Return the plotted eigenvalues by group label (complex arrays)."""
        out = {}
        for label, coll in zip(self._labels, self._series, strict=False):
            off = np.asarray(coll.get_offsets())
            out[label] = off[:, 0] + 1j * off[:, 1] if off.size else np.zeros(0, complex)
        return out

    def describe(self) -> str:
        """Return what the plot shows now: each group's eigenvalues, and the unstable ones."""
        groups = self.data()
        text = f"{self.ax.get_title()}, in the complex plane: " + "; ".join(
            f"{label}: {_values(vals)}" for label, vals in groups.items())
        if self._shade.get_visible() and groups:
            allv = np.concatenate(list(groups.values()))
            unstable = int(np.count_nonzero(allv.real >= 0))
            text += (f"; {unstable} of {allv.size} in the shaded half-plane Re ≥ 0" if unstable
                     else "; all in the open left half-plane (none in the shaded Re ≥ 0)")
        return text


def _marker_path(marker: str):
    from matplotlib.markers import MarkerStyle

    m = MarkerStyle(marker)
    return m.get_path().transformed(m.get_transform())


class SampledFunctionPlot:
    """The components of ``z(s)`` with an interval shaded and a few sample points marked.

    Used for Lemmas 2 and 3: the integration interval ``[t - h2, t - h1]`` and the samples
    ``z(t - h1)``, ``z(t - tau)``, ``z(t - h2)`` that the quadratic form uses.
    """

    def __init__(self, ax: Axes, n: int, sample_names: Sequence[str], title: str = "") -> None:
        from matplotlib.patches import Rectangle

        self.ax = ax
        self.lines = [ax.plot([], [], lw=1.6, color=_SERIES_COLOURS[c], label=f"z_{c + 1}(s)")[0]
                      for c in range(n)]
        self.span = Rectangle((0, 0), 0, 1, transform=ax.get_xaxis_transform(),
                              color="#dde7f3", zorder=0)
        ax.add_patch(self.span)
        self.markers = {name: ax.axvline(0, color="#555555", lw=0.9, ls="--")
                        for name in sample_names}
        self.labels = {name: ax.text(0, 1.01, name, transform=ax.get_xaxis_transform(),
                                     ha="center", va="bottom", fontsize=7)
                       for name in sample_names}
        self.dots = ax.scatter([], [], s=25, color="black", zorder=4)
        ax.legend(loc="lower left", **_LEGEND)
        ax.tick_params(labelsize=7)
        ax.set_xlabel("s", fontsize=8)
        ax.set_title(title, fontsize=9, pad=14)
        self._scaled = False

    def update(self, s: np.ndarray, values: np.ndarray, interval: tuple[float, float],
               samples: dict[str, float], sample_values: np.ndarray) -> None:
        """Redraw the curves ``values`` (shape (len(s), n)) and move the interval and samples."""
        for c, line in enumerate(self.lines):
            line.set_data(s, values[:, c])
        self.span.set_x(interval[0])
        self.span.set_width(interval[1] - interval[0])
        for name, x in samples.items():
            self.markers[name].set_xdata([x, x])
            self.labels[name].set_x(x)
        xs = np.repeat(list(samples.values()), values.shape[1])
        self.dots.set_offsets(np.column_stack([xs, np.ravel(sample_values)]))
        lo, hi = float(values.min()), float(values.max())
        y = steady_limits(self.ax.get_ylim() if self._scaled else None, lo, hi,
                          pad=(0.1, 0.1), margin=1e-7)
        set_limits(self.ax, (float(s.min()), float(s.max())), y)
        self._scaled = True

    def moving(self) -> list[Any]:
        """Return the artists a move changes (for :class:`Picture`)."""
        return [*self.lines, self.span, *self.markers.values(), *self.labels.values(),
                self.dots]

    def data(self) -> dict[str, np.ndarray]:
        """Return the plotted curves (``s`` and one array per component) and sample positions."""
        out = {"s": np.asarray(self.lines[0].get_xdata())}
        for c, line in enumerate(self.lines):
            out[f"z_{c + 1}"] = np.asarray(line.get_ydata())
        for name, m in self.markers.items():
            out[name] = np.asarray(m.get_xdata())[0]
        return out

    def describe(self) -> str:
        """Return what the plot shows now: the curves' range, the shaded interval, the samples."""
        s = np.asarray(self.lines[0].get_xdata(), dtype=float)
        lo, width = float(self.span.get_x()), float(self.span.get_width())
        marks = ", ".join(f"{name} = {num(float(np.asarray(m.get_xdata())[0]), 3)}"
                          for name, m in self.markers.items())
        return (f"{self.ax.get_title()}: {len(self.lines)} components of z(s) for s from "
                f"{num(float(s.min()), 3)} to {num(float(s.max()), 3)}, the interval "
                f"[{num(lo, 3)}, {num(lo + width, 3)}] shaded, dashed lines and dots at "
                f"{marks}")


class BarPanel:
    """Horizontal bars with their values written beside them, updated in place."""

    def __init__(self, ax: Axes, labels: Sequence[str], title: str = "",
                 colours: Sequence[str] | None = None) -> None:
        self.ax = ax
        self.names = list(labels)
        y = np.arange(len(labels))[::-1]
        cols = list(colours) if colours is not None else ["#4c72b0"] * len(labels)
        self.bars = ax.barh(y, np.zeros(len(labels)), color=cols, height=0.6)
        self.texts = [ax.text(0, yi, "", va="center", fontsize=7) for yi in y]
        ax.set_yticks(y, self.names, fontsize=7)
        ax.axvline(0, color="#555555", lw=0.8)
        ax.tick_params(axis="x", labelsize=7)
        ax.set_title(title, fontsize=9)
        self._scaled = False

    def update(self, values: Sequence[float], texts: Sequence[str] | None = None) -> None:
        """Set each bar's length (its sign is its direction) and its label."""
        vals = np.asarray(values, dtype=float)
        for bar, txt, v, s in zip(self.bars, self.texts, vals,
                                  texts if texts is not None else [f"{v:.4g}" for v in vals],
                                  strict=True):
            bar.set_width(v)
            txt.set_text(f" {s} ")
            txt.set_x(v)
            txt.set_ha("left" if v >= 0 else "right")
        lo, hi = min(0.0, float(vals.min())), max(0.0, float(vals.max()))
        pad = 0.35 * max(hi - lo, 1e-12)
        x = (lo - (pad if lo < 0 else 0.05 * pad), hi + (pad if hi > 0 else 0.05 * pad))
        # the padded range (room for the numbers) must fit in limits that are kept
        set_limits(self.ax, steady_limits(self.ax.get_xlim() if self._scaled else None, *x,
                                          pad=(0.0, 0.0)))
        self._scaled = True

    def moving(self) -> list[Any]:
        """Return the artists a move changes (for :class:`Picture`): the bars and their numbers."""
        return [*self.bars, *self.texts]

    def data(self) -> dict[str, float]:
        """Return each bar's plotted value by label."""
        return {n: float(b.get_width()) for n, b in zip(self.names, self.bars, strict=True)}

    def describe(self) -> str:
        """Return what the bars show now: each label with its value."""
        return f"{self.ax.get_title()}: " + ", ".join(
            f"{name} = {num(value, 4)}" for name, value in self.data().items())


class BlockMatrixPlot:
    """A symmetric block matrix as a colour map, with its block grid and block labels.

    Used for Theorem 1's LMI ``M`` (eq. (8)): each block row/column is one entry of
    ``Sigma(t)`` (``z(t)``, ``z(t - tau_k(t))``, ``z(t - taubar_k)``) or the Gamma block.
    Colours are ``sign(m) |m|^(1/3)`` scaled to the largest entry, so that small blocks stay
    visible beside large ones; zero entries are white.
    """

    def __init__(self, ax: Axes, title: str = "") -> None:
        self.ax = ax
        self.image = ax.imshow(np.zeros((1, 1)), cmap="RdBu_r", vmin=-1, vmax=1,
                               interpolation="nearest")
        self._grid: list = []
        self._matrix = np.zeros((0, 0))
        self._labels: list[str] = []
        ax.set_title(title, fontsize=9)

    def update(self, M: ArrayLike, labels: Sequence[str], block: int, title: str | None = None,
               ) -> None:
        """Show ``M`` (blocks of size ``block``, one label per block row)."""
        Mm = np.asarray(M, dtype=float)
        size = Mm.shape[0]
        if Mm.shape != (size, size) or size != block * len(labels):
            raise ValueError(f"M of shape {Mm.shape} does not have {len(labels)} blocks of size "
                             f"{block}")
        scale = float(np.abs(Mm).max(initial=0.0))
        shown = np.sign(Mm) * np.cbrt(np.abs(Mm) / scale) if scale > 0 else Mm
        self.image.set_data(shown)
        if list(labels) != self._labels or size != self._matrix.shape[0]:
            self.image.set_extent((-0.5, size - 0.5, size - 0.5, -0.5))
            for line in self._grid:
                line.remove()
            edges = np.arange(1, len(labels)) * block - 0.5
            self._grid = [self.ax.axhline(e, color="#555555", lw=0.6) for e in edges]
            self._grid += [self.ax.axvline(e, color="#555555", lw=0.6) for e in edges]
            centres = np.arange(len(labels)) * block + (block - 1) / 2
            self.ax.set_xticks(centres, labels, rotation=90, fontsize=6)
            self.ax.set_yticks(centres, labels, fontsize=6)
            self.ax.set_xlim(-0.5, size - 0.5)
            self.ax.set_ylim(size - 0.5, -0.5)
        if title is not None:
            _set_text(self.ax.title, title)
        self._matrix, self._labels = Mm, list(labels)

    def moving(self) -> list[Any]:
        """Return the artists a move changes (for :class:`Picture`): the matrix's image."""
        return [self.image]

    def data(self) -> dict[str, Any]:
        """Return the matrix shown (unscaled) and the block labels."""
        return {"M": self._matrix, "labels": list(self._labels)}

    def describe(self) -> str:
        """Return what the picture shows now: the matrix's size, its blocks and its scale."""
        size = self._matrix.shape[0]
        labels = self._labels
        names = ", ".join(labels) if len(labels) <= 8 else f"{labels[0]}, …, {labels[-1]}"
        biggest = float(np.abs(self._matrix).max(initial=0.0))
        return (f"{self.ax.get_title()}: a {size} × {size} matrix in {len(labels)} block rows "
                f"and columns ({names}), each entry coloured by its sign (red positive, blue "
                f"negative, white zero) and size; largest |entry| {num(biggest, 3)}")


class RegionPlot:
    """A certified region in a plane of two delay bounds, and the current point.

    The region is the polygon through the origin and the boundary points found along rays
    (:func:`lessonlib.lmi.region`). The point shows the answer at the sliders' bounds by
    shape and colour (never colour alone), as the kinds of :class:`lessonlib.verdict.Verdict`:
    a green dot when certified, a purple diamond when certified only by the LMI as printed
    (whose proof has a gap), a red cross when not certified, a brown square when the
    solver could not decide. The axes show at least ``[0, extent]`` (the sliders' range),
    so that they stay put while the point moves.
    """

    STYLE: ClassVar[dict[str, tuple[str, str, str]]] = {
        "yes": ("#1b7837", "o", "certified (green dot)"),
        "unproven": ("#6a3d9a", "D", "certified only by the LMI as printed, whose proof has a "
                                     "gap (purple diamond)"),
        "no": ("#b2182b", "X", "not certified (red cross)"),
        "undecided": ("#8c510a", "s", "undecided: the solver stopped (brown square)")}
    """Colour, marker and words of the point for each kind of verdict."""

    def __init__(self, ax: Axes, title: str = "", extent: float = 0.05) -> None:
        from matplotlib.patches import Polygon

        self.ax = ax
        self.extent = float(extent)
        self.patch = Polygon(np.zeros((1, 2)), closed=True, color="#b8e0b8", zorder=1)
        ax.add_patch(self.patch)
        (self.boundary,) = ax.plot([], [], color="#1b7837", lw=1.5, zorder=2,
                                   label="certified region (Theorem 1)")
        (self.point,) = ax.plot([], [], "o", ms=8, zorder=3, color="#777777",
                                label="the sliders' bounds: ● certified,\n◆ by the LMI "
                                      "as printed only, ✕ not")
        # below the region and the point, so a move need not draw its text again
        self.note = ax.text(0.5, 0.5, "", transform=ax.transAxes, ha="center", va="center",
                            fontsize=8, color="#555555", wrap=True, zorder=0.5)
        ax.tick_params(labelsize=7)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("", fontsize=8)
        ax.set_ylabel("", fontsize=8)
        ax.legend(loc="upper right", **_LEGEND)
        self._region = (np.zeros(0), np.zeros(0))
        self._kind = "no"
        self._scaled = False

    def update(self, point: tuple[float, float], certified: bool | str,
               region: tuple[ArrayLike, ArrayLike] | None, axis_labels: tuple[str, str],
               note: str = "") -> None:
        """Draw the region's boundary (``None``: none computed) and the current point.

        ``certified`` is a bool, or the kind of the verdict at the point: ``"yes"``,
        ``"unproven"``, ``"no"`` or ``"undecided"`` (:attr:`STYLE`).
        """
        kind = ({True: "yes", False: "no"}[certified] if isinstance(certified, bool)
                else str(certified))
        if kind not in self.STYLE:
            raise ValueError(f"certified must be a bool or one of {list(self.STYLE)}; "
                             f"got {certified!r}")
        x0, y0 = float(point[0]), float(point[1])
        if region is None:
            xs, ys = np.zeros(0), np.zeros(0)
        else:
            xs = np.asarray(region[0], dtype=float)
            ys = np.asarray(region[1], dtype=float)
        finite = np.isfinite(xs) & np.isfinite(ys)
        xs, ys = xs[finite], ys[finite]
        self.boundary.set_data(xs, ys)
        self.patch.set_xy(np.column_stack([np.append(xs, 0.0), np.append(ys, 0.0)])
                          if xs.size else np.zeros((1, 2)))
        colour, marker, _ = self.STYLE[kind]
        self.point.set_data([x0], [y0])
        self.point.set_color(colour)
        self.point.set_marker(marker)  # not by colour alone
        _set_text(self.note, note)
        top = max([x0, y0, *(xs if xs.size else [0.0]), *(ys if ys.size else [0.0]),
                   self.extent / 1.15, 0.05])
        lims = steady_limits(self.ax.get_xlim() if self._scaled else None, 0.0, top,
                             pad=(0.0, 0.15))
        set_limits(self.ax, lims, lims)
        self._scaled = True
        _set_text(self.ax.xaxis.label, axis_labels[0])
        _set_text(self.ax.yaxis.label, axis_labels[1])
        self._region, self._kind = (xs, ys), kind

    def moving(self) -> list[Any]:
        """Return the artists a move changes (for :class:`Picture`): region and point."""
        return [self.patch, self.boundary, self.point]

    def data(self) -> dict[str, Any]:
        """Return the boundary points, the point, its kind and whether it is drawn certified."""
        px, py = self.point.get_data()
        return {"x": self._region[0], "y": self._region[1],
                "point": (float(px[0]), float(py[0])), "kind": self._kind,
                "certified": self._kind in ("yes", "unproven")}

    def describe(self) -> str:
        """Return what the plot shows now: the point, its verdict, and the region if any."""
        d = self.data()
        xl, yl = self.ax.get_xlabel(), self.ax.get_ylabel()
        x0, y0 = d["point"]
        text = (f"{self.ax.get_title()}: in the plane of {xl} and {yl}, the sliders' point "
                f"({num(x0, 3)}, {num(y0, 3)}) is " + self.STYLE[d["kind"]][2])
        if d["x"].size:
            text += (f"; the certified region (shaded green) has {d['x'].size} boundary points "
                     f"and reaches {xl} = {num(float(d['x'].max()), 3)} and {yl} = "
                     f"{num(float(d['y'].max()), 3)}")
        else:
            text += "; no certified region computed yet"
        return text


class TrajectoryPlot:
    """Every agent's states over time, one panel per state component, and the delays.

    The layout of the paper's Figure 1 (the states of every agent), with a last panel for
    the delays ``tau_k(t)`` that produced them. Built on ``fig`` (one row of ``n + 1``
    axes); :meth:`update` moves the lines in place.
    """

    def __init__(self, fig: Figure, N: int, n: int, r: int | None = None) -> None:
        axes = fig.subplots(1, n + 1)
        fig.subplots_adjust(left=0.06, right=0.975, bottom=0.16, top=0.88, wspace=0.3)
        self.fig, self.axes, self.N, self.n = fig, list(axes), N, n
        self.lines = [[ax.plot([], [], lw=1.4, color=_SERIES_COLOURS[i % 10],
                               label=f"agent {i + 1}")[0] for i in range(N)]
                      for ax in self.axes[:n]]
        from matplotlib.ticker import MaxNLocator

        # A full redraw (when the limits change) is mostly text layout: few ticks, no
        # mathtext, and titles at a fixed height (no automatic title placement).
        titles = [f"state {c + 1}: x_i,{c + 1}(t)" for c in range(n)] + ["delays τ_k(t)"]
        for ax, title in zip(self.axes, titles, strict=True):
            ax.set_title(title, fontsize=9, y=1.01)
            ax.set_xlabel("t", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.xaxis.set_major_locator(MaxNLocator(5))
            ax.yaxis.set_major_locator(MaxNLocator(5))
        self.axes[0].legend(loc="upper right", **_LEGEND)
        self.delay_ax = self.axes[n]
        self.delay_lines: list[Any] = []
        self._scaled = False
        if r is not None:
            self._delay_lines(r)

    def _delay_lines(self, r: int) -> None:
        while len(self.delay_lines) < r:
            k = len(self.delay_lines)
            self.delay_lines.append(self.delay_ax.plot([], [], lw=1.2,
                                                       color=_SERIES_COLOURS[(k + 5) % 10],
                                                       label=f"τ{k + 1}")[0])
            self.delay_ax.legend(loc="upper right", **_LEGEND)

    def update(self, t: ArrayLike, x: ArrayLike, delays: ArrayLike) -> None:
        """Draw ``x`` (shape (len(t), N, n)) and ``delays`` (shape (len(t), r)) against ``t``."""
        t = np.asarray(t, dtype=float)
        x = np.asarray(x, dtype=float)
        tau = np.asarray(delays, dtype=float)
        self._delay_lines(tau.shape[1])
        end = float(t[-1]) if t[-1] > 0 else 1.0
        for c, ax in enumerate(self.axes[:self.n]):
            for i, line in enumerate(self.lines[c]):
                line.set_data(t, x[:, i, c])
            values = x[:, :, c][np.isfinite(x[:, :, c])]
            lo, hi = ((float(values.min()), float(values.max())) if values.size else
                      (math.nan, math.nan))
            set_limits(ax, (0.0, end), steady_limits(ax.get_ylim() if self._scaled else None,
                                                     lo, hi, pad=(0.05, 0.05), nice=True))
        for k, line in enumerate(self.delay_lines):
            line.set_data(t, tau[:, k]) if k < tau.shape[1] else line.set_data([], [])
        top = nice_ceil(1.1 * max(float(tau.max()) if tau.size else 0.0, 0.05))
        set_limits(self.delay_ax, (0.0, end),
                   steady_limits(self.delay_ax.get_ylim() if self._scaled else None, 0.0, top,
                                 pad=(0.0, 0.0)))
        self._scaled = True

    def moving(self) -> list[Any]:
        """Return the artists a move changes (for :class:`Picture`): every line."""
        return [line for lines in self.lines for line in lines] + list(self.delay_lines)

    def data(self) -> dict[str, np.ndarray]:
        """Return the plotted time grid, states (len(t), N, n) and delays (len(t), r)."""
        t = np.asarray(self.lines[0][0].get_xdata())
        x = np.stack([np.column_stack([np.asarray(line.get_ydata()) for line in lines])
                      for lines in self.lines], axis=-1)
        tau = np.column_stack([np.asarray(line.get_ydata()) for line in self.delay_lines])
        return {"t": t, "x": x, "delays": tau}

    def describe(self, status: str | None = None) -> str:
        """Return what the plot shows now: agents, horizon, delays, how far apart the agents are.

        The distance between the agents is the largest difference between two agents' values
        of one state component, at the first and the last time drawn; ``status`` (say the
        simulation's verdict, ``"converging"``) is added at the end.
        """
        d = self.data()
        t, x, tau = d["t"], d["x"], d["delays"]
        spread = (x.max(axis=1) - x.min(axis=1)).max(axis=1)  # over agents, then components
        r = tau.shape[1] if tau.ndim == 2 else 0
        if r and np.all(np.ptp(tau, axis=0) <= 1e-12 * max(1.0, float(np.abs(tau).max()))):
            delays = "constant at " + ", ".join(num(float(v), 3) for v in tau[0])
        elif r:
            delays = (f"varying between {num(float(tau.min()), 3)} and "
                      f"{num(float(tau.max()), 3)}")
        else:
            delays = "none"
        text = (f"trajectories of {self.N} agents for t from {num(float(t[0]), 3)} to "
                f"{num(float(t[-1]), 3)}, one panel per state ({self.n} states), and in the "
                f"last panel the {r} delays τ_k(t), {delays}; the largest difference between "
                f"two agents goes from {float(spread[0]):.3g} at the start to "
                f"{float(spread[-1]):.3g} at the end")
        return text + (f": {status}" if status else "")


def figure1(trajectory: Any, title: str = "") -> Figure:
    """Return a static figure of a simulation laid out like the paper's Figure 1.

    ``trajectory`` is a :class:`lessonlib.simulation.Trajectory` (``.t``, ``.x``,
    ``.delays``).
    """
    fig = new_figure(9.6, 3.2)
    N, n = trajectory.x.shape[1:]
    plot = TrajectoryPlot(fig, N, n)
    plot.update(trajectory.t, trajectory.x, trajectory.delays)
    if title:
        fig.suptitle(title, fontsize=10)
        fig.subplots_adjust(top=0.8)
    verdict = getattr(trajectory, "verdict", None)
    status = verdict().status if callable(verdict) else None
    fig.alt_text = (f"{title}: " if title else "") + plot.describe(
        f"the simulation's verdict is {status}" if status else None)
    return fig


_FORM_STYLE = {("paper", "kron"): ("#d62728", "--"), ("paper", "full"): ("#ff7f0e", "--"),
               ("sound", "kron"): ("#1f77b4", "-"), ("sound", "full"): ("#2ca02c", "-")}
#: One colour per order of the hierarchy (dark to light as the order grows: nested regions).
_ORDER_COLOURS = ("#08306b", "#2171b5", "#238b45", "#d94801", "#a63603", "#7f2704")


def form_style(form: tuple) -> tuple[str, str]:
    """Return the colour and line style of a form ``(variant, structure[, order])``.

    Theorem 1: one colour per form, dashed for the LMI as printed (unproven). The hierarchy:
    one colour per order, solid with full matrices and dash-dotted with ``I kron X``.
    """
    if len(form) == 2:
        return _FORM_STYLE.get(tuple(form), ("#555555", "-"))
    order = int(form[2] or 0)
    return _ORDER_COLOURS[min(order, len(_ORDER_COLOURS) - 1)], ("-" if form[1] == "full"
                                                                  else "-.")


def form_label(form: tuple) -> str:
    """Return a form's label: ``"sound/kron"``, ``"legendre N=2/full"``, ..."""
    return lmi.form_name(form[0], form[1], form[2] if len(form) == 3 else None)


def trajectories_figure(trajectories: Sequence[Any], titles: Sequence[str]) -> Figure:
    """Return simulations one above the other, each laid out like the paper's Figure 1.

    ``trajectories`` are :class:`lessonlib.simulation.Trajectory` objects (for instance the
    same network with two gains), ``titles`` one per row; the alt text describes each row.
    """
    if len(trajectories) != len(titles) or not trajectories:
        raise ValueError("give one title per trajectory (and at least one trajectory)")
    fig = new_figure(9.6, 3.0 * len(trajectories))
    rows = fig.subfigures(len(trajectories), 1) if len(trajectories) > 1 else [fig]
    texts = []
    for row, traj, title in zip(rows, trajectories, titles, strict=True):
        N, n = traj.x.shape[1:]
        plot = TrajectoryPlot(row, N, n)
        plot.update(traj.t, traj.x, traj.delays)
        row.suptitle(title, fontsize=10)
        row.subplots_adjust(top=0.78, bottom=0.18)
        verdict = getattr(traj, "verdict", None)
        status = verdict().status if callable(verdict) else None
        texts.append(f"{title}: " + plot.describe(
            f"the simulation's verdict is {status}" if status else None))
    fig.alt_text = " ".join(f"Row {i + 1}: {t}." for i, t in enumerate(texts))
    return fig


def regions_figure(regions: Any, title: str = "", forms: Sequence[tuple] | None = None
                   ) -> Figure:
    """Return the exact stable region and each form's certified region in one slice.

    ``regions`` is a :class:`lessonlib.exact.regions.SliceRegions`: the exact boundary is shaded
    grey, each form is a line (:func:`form_style`; dashed: the LMI as printed, unproven).
    ``forms`` draws only those (default every form of ``regions``), in that order.
    """
    fig = new_figure(5.2, 4.4)
    ax = fig.subplots()
    ex_x, ex_y = regions.points(np.where(np.isfinite(regions.exact), regions.exact, np.nan))
    ax.fill(np.append(ex_x, 0.0), np.append(ex_y, 0.0), color="#dddddd",
            label="exact (constant delays)")
    shown = list(regions.certified) if forms is None else [tuple(f) for f in forms]
    for form in shown:
        colour, ls = form_style(form)
        x, y = regions.points(regions.certified[form])
        ax.plot(x, y, ls, color=colour, lw=1.6, marker=".", label=form_label(form))
    ax.set_xlabel(f"$\\bar\\tau_{regions.k1 + 1}$")
    ax.set_ylabel(f"$\\bar\\tau_{regions.k2 + 1}$")
    ax.set_xlim(0, None)
    ax.set_ylim(0, None)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(title or "certified (lines) and exact (grey) regions", fontsize=9)
    fig.alt_text = describe_regions(regions, ax.get_title(), shown)
    return fig


def describe_regions(regions: Any, title: str = "", forms: Sequence[tuple] | None = None
                     ) -> str:
    """Return what :func:`regions_figure` shows: each region's reach along the two axes.

    ``regions`` is a :class:`lessonlib.exact.regions.SliceRegions`. The reach of a region along an
    axis is its radius on the ray at angle 0 (the ``taubar_k1`` axis) or pi/2 (``taubar_k2``),
    when the slice has such rays.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> regions = SimpleNamespace(k1=0, k2=2, angles=np.array([0, np.pi / 2]),
    ...                           exact=np.array([0.5, 0.4]),
    ...                           certified={("sound", "kron"): np.array([0.2, 0.1])})
    >>> describe_regions(regions)  # doctest: +NORMALIZE_WHITESPACE
    'in the plane of the delay bounds τ̄1 and τ̄3: the exact stable region for constant
    delays (shaded grey) reaches 0.5 on the τ̄1 axis and 0.4 on the τ̄3 axis; certified by
    sound/kron (solid line): 0.2 and 0.1'
    """
    a, b = f"τ̄{regions.k1 + 1}", f"τ̄{regions.k2 + 1}"
    angles = np.asarray(regions.angles, dtype=float)
    ends = [int(np.argmin(np.abs(angles - target))) for target in (0.0, np.pi / 2)]
    if not np.allclose(angles[ends], [0.0, np.pi / 2]):
        raise ValueError("describe_regions needs rays along both axes (angles 0 and pi/2)")

    def reach(radii: ArrayLike) -> tuple[str, str]:
        r = np.asarray(radii, dtype=float)
        return tuple("beyond the search" if not np.isfinite(r[i]) else num(float(r[i]), 3)
                     for i in ends)

    ex = reach(regions.exact)
    text = ((f"{title}: " if title else "") + f"in the plane of the delay bounds {a} and {b}: "
            f"the exact stable region for constant delays (shaded grey) reaches {ex[0]} on "
            f"the {a} axis and {ex[1]} on the {b} axis")
    line = {"--": "dashed", "-": "solid", "-.": "dash-dotted"}
    shown = list(regions.certified) if forms is None else [tuple(f) for f in forms]
    parts = [f"{form_label(form)} ({line[form_style(form)[1]]} line): "
             + " and ".join(reach(regions.certified[form])) for form in shown]
    return text + ("; certified by " + "; ".join(parts) if parts else "")
