"""Figures for the lessons: matplotlib outside pyplot, each with its alt text. No mathematics.

Every figure is an :class:`AltFigure` (from :func:`new_figure`), shown in Jupyter, Voila,
nbconvert and the course site as an ``<img>`` whose ``alt`` (made from the data) says what
it shows. Text is at least 8 pt, 10 px at :data:`DPI`; the demos of
:mod:`lessonlib.teach.demos` draw with the axes-level helpers below.
"""

from __future__ import annotations

import base64
import html
import io
import itertools
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch
from numpy.typing import ArrayLike

from .. import graphs
from .._format import cnums, num

_DPI = 90  # pixels per inch of the figures as displayed (CSS pixels)
_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2",
           "#7f7f7f", "#bcbd22", "#17becf")
ROOT, OTHER = "#1f4e79", "#9dc3e6"
_LABELLED_EDGES = 24


class AltFigure(Figure):
    r"""A matplotlib Figure with an alt text, shown in Jupyter as an ``<img alt=...>`` and a PNG.

    Examples
    --------
    >>> fig = _new_figure(2, 1)
    >>> fig.alt_text = "an empty figure"
    >>> data, meta = fig._repr_mimebundle_()
    >>> "alt='an empty figure'" in data["text/html"], meta["image/png"]["width"]
    (True, 180)
    """

    alt_text: str = ""

    def png(self, dpi: float | None = None) -> bytes:
        """Return the figure as PNG bytes (at ``dpi``, default the figure's own)."""
        buf = io.BytesIO()
        self.savefig(buf, format="png", dpi=dpi or self.dpi, facecolor="white",
                     pil_kwargs={"compress_level": 1})
        return buf.getvalue()

    def _repr_mimebundle_(self, include: Any = None, exclude: Any = None) -> tuple[dict, dict]:
        data = base64.b64encode(self.png(2 * self.dpi)).decode("ascii")  # sharp on HiDPI
        width, height = (round(v * self.dpi) for v in self.get_size_inches())
        alt = html.escape(self.alt_text or "a figure", quote=True)
        return ({"text/html": f"<img src='data:image/png;base64,{data}' alt='{alt}' width="
                 f"'{width}' style='max-width:100%;height:auto'>", "image/png": data,
                 "text/plain": f"<figure: {alt}>"},
                {"image/png": {"width": width, "height": height}})


def _new_figure(width: float, height: float, dpi: float = _DPI) -> AltFigure:
    """Return an :class:`AltFigure` of ``width x height`` inches on an Agg canvas (no pyplot)."""
    fig = AltFigure(figsize=(width, height), dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def _nice(x: float) -> float:
    """Return the least of 1, 1.5, 2, 3, 4, 5, 6, 8 times a power of ten at or above ``x > 0``."""
    p = 10.0 ** np.floor(np.log10(x))
    return float(next(round(m * p, 12) for m in (1, 1.5, 2, 3, 4, 5, 6, 8, 10)
                      if m * p >= x * (1 - 1e-12)))


def _steady(ax: Any, name: str, need: float) -> float:
    """Return a limit at or above ``need``, the last one while it is at most 3 ``need``."""
    old = getattr(ax, name, 0.0)
    setattr(ax, name, old if need <= old <= 3 * need else _nice(need))
    return getattr(ax, name)


def _adjacency(graph: Any) -> np.ndarray:
    graph = getattr(graph, "system", graph)  # an examples.Example: its system's graph
    return graphs.validate_adjacency(getattr(graph, "adjacency", graph))


# ------------------------------------------------------------------------------ graphs
def describe_graph(graph: Any) -> str:
    """Say what :func:`draw_graph` shows: agents, each edge as its arrow ``j -> i``, the roots.

    Examples
    --------
    >>> describe_graph(graphs.paper_graph())  # doctest: +NORMALIZE_WHITESPACE
    'directed graph of 3 agents and 3 edges, arrows in the direction information flows:
    edge 1: 1 → 2, edge 2: 3 → 2, edge 3: 2 → 3; roots (darker): 1'
    """
    adj = _adjacency(graph)
    edges = graphs.procedure1_edges(adj)
    arrows = [f"edge {k + 1}: {j + 1} → {i + 1}" + ("" if adj[i, j] == 1 else
                                                    f" (weight {adj[i, j]:g})")
              for k, (i, j) in enumerate(edges[:12])]
    arrows += [f"and {len(edges) - 12} more"] if len(edges) > 12 else []
    text = f"directed graph of {len(adj)} agents and {len(edges)} edges"
    text += ", arrows in the direction information flows: " + ", ".join(arrows) if edges else ""
    roots = ", ".join(str(v + 1) for v in graphs.roots(adj))
    return text + (f"; roots (darker): {roots}" if roots else "; no root: no agent reaches all")


def draw_graph(graph: Any, ax: Any = None, title: str | None = None) -> Any:
    """Draw agents 1..N on a circle (1 on top), arrows ``j -> i`` labelled with Procedure 1's k.

    Roots (agents whose state reaches every agent) are dark. Returns the axes.

    Examples
    --------
    >>> ax = draw_graph(graphs.paper_graph())
    >>> sorted(t.get_text() for t in ax.texts)
    ['1', '2', '3', 'k=1', 'k=2', 'k=3']
    """
    adj = _adjacency(graph)
    N, edges = len(adj), graphs.procedure1_edges(adj)
    ax = _new_figure(4.2, 4.0).subplots() if ax is None else ax
    angle = np.pi / 2 - 2 * np.pi * np.arange(N) / N
    pos = np.c_[np.cos(angle), np.sin(angle)]
    size = min(0.16, 0.75 * np.sin(np.pi / N)) if N > 1 else 0.16
    roots = set(graphs.roots(adj))
    for k, (i, j) in enumerate(edges):
        a, b = pos[j], pos[i]
        u = (b - a) / np.linalg.norm(b - a)
        ax.add_patch(FancyArrowPatch(a + size * u, b - size * u, arrowstyle="-|>",
                                     mutation_scale=14, lw=1.2, color="#404040",
                                     connectionstyle="arc3,rad=0.15"))
        if len(edges) <= _LABELLED_EDGES:
            d = b - a
            mid = (a + b) / 2 + 0.075 * np.array([d[1], -d[0]])
            label = f"k={k + 1}" + ("" if adj[i, j] == 1 else f" ({adj[i, j]:g})")
            ax.text(*mid, label, fontsize=9, ha="center", va="center",
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none"})
    for v in range(N):
        ax.add_patch(Circle(pos[v], size, color=ROOT if v in roots else OTHER, zorder=3))
        ax.text(*pos[v], str(v + 1), ha="center", va="center", zorder=4, fontsize=10,
                fontweight="bold", color="white" if v in roots else "black")
    ax.set(xlim=(pos[:, 0].min() - 0.35, pos[:, 0].max() + 0.35),
           ylim=(pos[:, 1].min() - 0.3, pos[:, 1].max() + 0.3), aspect="equal")
    ax.set_axis_off()
    ax.set_title(title or f"{N} agents, arrows j → i labelled k; dark: roots", fontsize=10)
    if isinstance(ax.figure, AltFigure) and len(ax.figure.axes) == 1:
        ax.figure.alt_text = describe_graph(adj)
    return ax


def graph_figure(adjacency_or_system: Any, title: str | None = None) -> AltFigure:
    """Return the communication graph as a figure (:func:`draw_graph`) with its alt text.

    Examples
    --------
    >>> graph_figure(graphs.paper_graph()).alt_text.startswith("directed graph of 3 agents")
    True
    """
    return draw_graph(adjacency_or_system, title=title).figure


# ------------------------------------------------------------------- what the demos draw
def _wipe(ax: Any) -> None:
    """Remove what was drawn on ``ax``, keeping the axes, its ticks and colour bar (fast redraw)."""
    for artist in [*ax.lines, *ax.collections, *ax.patches, *ax.texts, *ax.images]:
        artist.remove()
    if ax.get_legend() is not None and not hasattr(ax.get_legend(), "kept"):
        ax.get_legend().remove()
    ax.ignore_existing_data_limits = True
    ax.set_autoscale_on(True)


def _eigenvalues(ax: Any, groups: Sequence[tuple[str, ArrayLike, str]], title: str,
                shade: bool = True) -> str:
    """Plot groups ``(label, values, marker)`` in the complex plane (``shade``: Re > 0); say so."""
    groups = [(label, np.atleast_1d(np.asarray(v, dtype=complex)), m) for label, v, m in groups]
    pts = np.concatenate([v for _, v, _ in groups])
    span = _steady(ax, "_span", max(1.0, float(np.abs(pts).max(initial=0.0))) * 1.15)
    if shade:
        ax.axvspan(0, 2 * span, color="#f4cccc", lw=0, label="Re > 0: unstable")
    ax.axhline(0, color="#999999", lw=0.8)
    ax.axvline(0, color="#999999", lw=0.8)
    for n, (label, v, marker) in enumerate(groups):
        ax.scatter(v.real, v.imag, marker=marker, s=70 if marker == "x" else 46,
                   label=label, color=_COLOURS[n % 10], facecolors="none" if marker == "o"
                   else None, linewidths=1.6, zorder=3)
    ax.set(xlim=(-span, span), ylim=(-span, span), xlabel="Re", ylabel="Im")
    ax.set_title(title, fontsize=10)
    if len(groups) > 1 or shade:
        _kept_legend(ax, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return f"{title}: " + "; ".join(f"{label}: {cnums(v, 3)}" for label, v, _ in groups)


def _kept_legend(ax: Any, **where: Any) -> None:
    """Make a legend (outside the data) kept while its labels stay: ``_wipe`` keeps it."""
    handles, labels = ax.get_legend_handles_labels()
    old = ax.get_legend()
    if old is None or getattr(old, "kept", None) != labels:
        if old is not None:
            old.remove()
        ax.legend(handles, labels, fontsize=8, **where).kept = labels


def _block_matrix(ax: Any, M: ArrayLike, labels: Sequence[str], block: int, title: str) -> str:
    """Show a symmetric matrix as a heat map, blocks outlined and labelled, with a colour bar."""
    M = np.asarray(M, dtype=float)
    top = _steady(ax, "_top", float(np.abs(M).max()) or 1.0)
    ax.imshow(M, cmap="RdBu_r", vmin=-top, vmax=top, interpolation="nearest")
    for edge in np.arange(block, M.shape[0], block) - 0.5:
        ax.axhline(edge, color="black", lw=0.6)
        ax.axvline(edge, color="black", lw=0.6)
    ticks = np.arange(len(labels)) * block + (block - 1) / 2
    ax.set_xticks(ticks, labels, rotation=60, ha="right", fontsize=8)
    ax.set_yticks(ticks, labels, fontsize=8)
    ax.set_title(title, fontsize=10)
    if getattr(ax, "_colour_bar", None) is None:  # once per axes; a redraw moves its limits
        ax._colour_bar = ax.figure.colorbar(ScalarMappable(cmap="RdBu_r"), ax=ax, shrink=0.85)
        ax._colour_bar.ax.tick_params(labelsize=8)
    ax._colour_bar.mappable.set_clim(-top, top)
    top_eig = float(np.linalg.eigvalsh((M + M.T) / 2).max())
    return (f"{title}: a {M.shape[0]} x {M.shape[1]} matrix in {len(labels)} x {len(labels)} "
            f"blocks ({', '.join(labels)}), entries from {num(M.min(), 3)} to "
            f"{num(M.max(), 3)}, largest eigenvalue {num(top_eig, 3)}")


def _bars(ax: Any, values: Mapping[str, float], title: str) -> str:
    """Horizontal bars with their values written beside them; return the description."""
    labels, v = list(values), np.array(list(values.values()), dtype=float)
    y = np.arange(len(v))[::-1]
    ax.barh(y, v, color=[_COLOURS[k % 10] for k in range(len(v))], height=0.6)
    ax.set_yticks(y, labels, fontsize=9)
    ax.axvline(0, color="black", lw=0.8)
    lo, hi = min(0.0, float(v.min())), max(0.0, float(v.max()))
    pad = 0.4 * (hi - lo or 1.0)
    ax.set_xlim(-_steady(ax, "_low", pad - lo) if lo < 0 else 0,
                _steady(ax, "_high", hi + pad) if hi > 0 or lo == 0 else 0)
    ax.set_ylim(-0.6, len(v) - 0.4)
    for yk, vk in zip(y, v, strict=True):
        ax.text(vk, yk, f" {num(vk, 4)} ", va="center", ha="left" if vk >= 0 else "right",
                fontsize=9)
    ax.set_title(title, fontsize=10)
    return f"{title}: " + ", ".join(f"{k} {num(x, 4)}" for k, x in zip(labels, v, strict=True))


# ------------------------------------------------------------------------ trajectories
def _delay_window(t: np.ndarray, tau: np.ndarray) -> float:
    """Return a window from 0 showing about one and a half periods of every varying delay."""
    end, periods = float(t[-1]), [0.0]
    for col in tau.T:
        mid = (col.max() + col.min()) / 2
        flips = np.count_nonzero(np.diff(np.sign(col - mid)) != 0)
        if np.ptp(col) > 1e-9 * max(1.0, col.max()) and flips >= 2:
            periods.append(2 * end / flips)
    return end if max(periods) == 0 else min(end, max(1.5 * max(periods), 0.5))


_ROW = {"left": 0.06, "right": 0.83, "bottom": 0.17, "top": 0.8, "wspace": 0.3}  # figure1's


def _trajectory_panels(axes: Sequence[Any], traj: Any) -> str:
    """Draw a simulation on ``n + 1`` axes (states, then delays); return the description."""
    t, x, tau = np.asarray(traj.t), np.asarray(traj.x), np.asarray(traj.delays)
    N, n, r = x.shape[1], x.shape[2], tau.shape[1]
    big = np.abs(x).max() > 1e3 * max(1.0, np.abs(x[0]).max())
    for c, ax in enumerate(axes[:n]):
        for i in range(N):
            ax.plot(t, x[:, i, c], lw=1.6, color=_COLOURS[i % 10], label=f"agent {i + 1}")
        span = _steady(ax, "_span", 1.05 * float(np.abs(x[..., c]).max(initial=1e-3)))
        if big:  # a diverging run: symlog keeps its start visible, about 3 ticks a side
            lin = 10.0 ** np.ceil(np.log10(max(1.0, float(np.abs(x[0]).max()))))
            ax.set_yscale("symlog", linthresh=lin)
            step = max(1, int(np.ceil(np.log10(span / lin) / 3)))
            up = lin * 10.0 ** np.arange(step, np.log10(span / lin) + 1e-9, step)
            ax.set_yticks(np.r_[-up[::-1], 0.0, up])
        else:
            ax.set_yscale("linear")
        ax.set(ylim=(-span, span), xlabel="t (s)")  # steady: a small move redraws the data
        ax.set_title(f"state {c + 1}: $x_{{i,{c + 1}}}(t)$" + (" (symlog)" if big else ""),
                     fontsize=10)
    _kept_legend(axes[0], loc="upper right")  # a demo's move redraws it only if it changes
    window = _steady(axes[n], "_window", _delay_window(t, tau))
    ax, profiles = axes[n], getattr(traj, "profiles", None)
    fine = np.linspace(0.0, window, 400)
    keep = t <= window
    for k in range(r):
        p = profiles[k] if profiles is not None and len(profiles) == r else None
        values = np.broadcast_to(p(fine), fine.shape) if callable(p) else None
        bound = getattr(p, "taubar", float(tau[:, k].max()))
        rate = getattr(p, "rate_bound", float(np.abs(np.gradient(tau[:, k], t)).max()))
        label = (f"τ{k + 1} = {num(bound, 3)}, constant" if np.ptp(tau[:, k]) <= 1e-12 else
                 f"τ{k + 1} ≤ {num(bound, 3)} (bound)\n|rate| ≤ {num(rate, 2)}")
        colour = _COLOURS[(k + 4) % 10]
        ax.plot(*((fine, values) if values is not None else (t[keep], tau[keep, k])),
                lw=1.5, color=colour, label=label)
        ax.axhline(bound, color=colour, ls="--", lw=1.0)
    ax.set(xlim=(0, window), ylim=(0, _steady(ax, "_top", 1.15 * max(float(tau.max()), 1e-3))),
           xlabel="t (s)")
    ax.set_title(f"delays τ_k(t), first {num(window, 2)} s", fontsize=10)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.03, 1.0), title="dashed: bounds",
              title_fontsize=8)
    spread = (x.max(axis=1) - x.min(axis=1)).max(axis=1)
    const = bool(np.all(np.ptp(tau, axis=0) <= 1e-12))
    delays = ("constant at " + ", ".join(num(v, 3) for v in tau[0]) if const else
              f"varying between {num(tau.min(), 3)} and {num(tau.max(), 3)}")
    verdict = getattr(traj, "verdict", None)
    status = f": the simulation's verdict is {verdict().status}" if callable(verdict) else ""
    return (f"trajectories of {N} agents for t from {num(t[0], 3)} to {num(t[-1], 3)}, one "
            f"panel per state ({n} states), and the {r} delays τ_k(t), {delays}, over the "
            f"first {num(window, 2)} s with their bounds dashed; the largest difference "
            f"between two agents goes from {spread[0]:.3g} at the start to {spread[-1]:.3g} at "
            f"the end{status}")


def trajectories_figure(runs: Sequence[Any], titles: Sequence[str]) -> AltFigure:
    """Return simulations one row each, laid out like the paper's Figure 1 (see :func:`figure1`).

    ``runs`` are trajectories (``.t``, ``.x`` of shape (len(t), N, n), ``.delays`` of shape
    (len(t), r); ``.profiles`` and ``.verdict()`` are used when present).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> t = np.linspace(0, 4, 81)
    >>> run = SimpleNamespace(t=t, x=np.exp(-t)[:, None, None] * np.ones((1, 2, 1)),
    ...                       delays=0.2 + 0.05 * np.sin(6 * t)[:, None])
    >>> trajectories_figure([run], ["a run"]).alt_text[:35]
    'a run: trajectories of 2 agents for'
    """
    if len(runs) != len(titles) or not runs:
        raise ValueError(f"give one title per run (and at least one run); got {len(runs)} "
                         f"runs and {len(titles)} titles")
    if wrong := [type(run).__name__ for run in runs if not hasattr(run, "x")]:
        raise ValueError(f"each run must be a trajectory (as simulation.simulate returns, with "
                         f".t, .x, .delays); got {', '.join(wrong)}")
    fig = _new_figure(10.5, 3.6 * len(runs))
    rows = fig.subfigures(len(runs), 1) if len(runs) > 1 else [fig]
    texts = []
    for row, run, title in zip(rows, runs, titles, strict=True):
        n = np.shape(run.x)[2]
        axes = row.subplots(1, n + 1, gridspec_kw={"width_ratios": [1] * n + [0.8]})
        row.subplots_adjust(**_ROW)
        text = _trajectory_panels(axes, run)
        texts.append(f"{title}: {text}" if title else text)
        row.suptitle(title, fontsize=11)
    fig.alt_text = texts[0] if len(texts) == 1 else " ".join(
        f"Row {i + 1}: {text}." for i, text in enumerate(texts))
    return fig


def figure1(trajectory: Any, title: str = "") -> AltFigure:
    """Return the paper's Figure 1 recomputed: every agent's states, and the delays zoomed in.

    The delays panel shows the first seconds, enough for about one and a half periods of
    each time-varying delay, with each bound ``taubar_k`` dashed and the rate bound in the
    legend (the profile's own bounds when the trajectory has ``.profiles``).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> t = np.linspace(0, 4, 81)
    >>> run = SimpleNamespace(t=t, x=np.exp(-t)[:, None, None] * np.ones((1, 3, 2)),
    ...                       delays=np.full((81, 1), 0.25))
    >>> figure1(run, "constant").alt_text[:45]
    'constant: trajectories of 3 agents for t from'
    """
    return trajectories_figure([trajectory], [title])


# ----------------------------------------------------------------------------- regions
def _polyline(item: Any, angles: Any = None) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(x, y)`` of a boundary: a pair, ``.points()``, ``.angles``/``.radii``, radii."""
    points = getattr(item, "points", None)
    if callable(points) or (isinstance(item, tuple) and len(item) == 2):
        x, y = points() if callable(points) else item
        return np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if hasattr(item, "radii"):
        item, angles = item.radii, item.angles
    r = np.asarray(item, dtype=float)
    return r * np.cos(angles), r * np.sin(angles)


def _form_label(form: Any) -> str:
    """Return a form's label: ``("sound", "kron")`` -> ``"sound/kron"``; a name stays itself."""
    return "/".join(str(getattr(p, "name", p)) for p in form) if isinstance(form, tuple) \
        else str(form)


def regions_figure(regions: Any, title: str = "", forms: Sequence[Any] | None = None
                   ) -> AltFigure:
    """Return each form's certified region inside the exact stable region, in one 2-D slice.

    ``regions`` needs (attributes or keys): ``exact``, the exact region's boundary from the
    ``taubar_k1`` axis to the ``taubar_k2`` axis, and ``certified``, a mapping form ->
    boundary. A boundary is a pair ``(x, y)`` of arrays, an object with ``points()`` or with
    ``angles`` and ``radii`` (:class:`lessonlib.lmi._Region`), or radii along the shared
    ``regions.angles``. Optional: ``k1``, ``k2`` (0-based edges, default 0 and 1) and
    ``method``, a sentence on how the exact boundary was found, written under the plot.
    ``forms`` chooses and orders the forms drawn; a form whose name holds "paper" (the LMI as
    printed, unproven) is dashed.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> q = np.linspace(0, np.pi / 2, 50)
    >>> reg = SimpleNamespace(angles=q, exact=np.full(50, 0.5), method="200 rays",
    ...                       certified={"sound/kron": (0.2 * np.cos(q), 0.2 * np.sin(q))})
    >>> regions_figure(reg).alt_text  # doctest: +NORMALIZE_WHITESPACE
    'in the plane of the delay bounds τ̄1 and τ̄2: the exact stable region (grey; 200 rays)
    reaches 0.5 on the τ̄1 axis and 0.5 on the τ̄2 axis; certified by sound/kron (solid
    line): 0.2 and 0.2'
    """
    if _get(regions, "exact") is None or _get(regions, "certified") is None:
        raise ValueError("regions needs 'exact' (the exact region's boundary) and 'certified' "
                         "(form -> boundary), as compare.slice_regions returns; got "
                         f"{type(regions).__name__} (a lone region: certified={{name: it}})")
    method = _get(regions, "method", "")
    fig = _new_figure(5.6, 4.8)
    ax = fig.subplots()
    fig.subplots_adjust(bottom=0.17 if method else 0.12)
    text, points = _regions(ax, regions, forms)
    ax.set_title(title or "certified (lines) inside exact (grey)", fontsize=10)
    if method:
        fig.text(0.02, 0.02, ("" if "exact boundary" in method else "exact boundary: ")
                 + f"{method} ({points} points)", fontsize=8, color="#404040")
    fig.alt_text = (f"{title}: " if title else "") + text
    return fig


def _get(regions: Any, key: str, default: Any = None) -> Any:
    return regions.get(key, default) if isinstance(regions, Mapping) else getattr(
        regions, key, default)


def _regions(ax: Any, regions: Any, forms: Sequence[Any] | None = None) -> tuple[str, int]:
    """Draw :func:`regions_figure`'s regions on ``ax``; return its text and exact points drawn."""
    angles, method = _get(regions, "angles"), _get(regions, "method", "")
    a, b = (f"τ̄{int(_get(regions, k, d)) + 1}" for k, d in (("k1", 0), ("k2", 1)))
    ex, ey = _polyline(_get(regions, "exact"), angles)
    fin = np.isfinite(ex) & np.isfinite(ey)
    ax.fill(np.r_[0.0, ex[fin], 0.0], np.r_[0.0, ey[fin], 0.0], color="#d9d9d9",
            label="exact (constant delays)")
    ax.plot(ex[fin], ey[fin], color="#737373", lw=1.0)
    certified = _get(regions, "certified", {})
    parts = []
    for n, form in enumerate(list(certified) if forms is None else list(forms)):
        x, y = _polyline(certified[form], angles)
        label = _form_label(form)
        dashed = "paper" in label
        ax.plot(x, y, "--" if dashed else "-", color=_COLOURS[n % 10], lw=1.8, label=label,
                marker="." if len(x) < 40 else None, ms=6)  # few rays: show the samples
        parts.append(f"{label} ({'dashed' if dashed else 'solid'} line): {num(x[0], 3)} and "
                     f"{num(y[-1], 3)}")
    ax.set(xlim=(0, 1.08 * ax.get_xlim()[1]), ylim=(0, 1.08 * ax.get_ylim()[1]), xlabel=a,
           ylabel=b)
    ax.legend(fontsize=8, loc="upper right")

    def reach(v: np.ndarray) -> str:
        return num(v, 3) if np.isfinite(v) else "beyond the search"

    return (f"in the plane of the delay bounds {a} and {b}: the exact stable region (grey"
            f"{'; ' + method if method else ''}) reaches {reach(ex[0])} on the {a} axis and "
            f"{reach(ey[-1])} on the {b} axis" + ("; certified by " + "; ".join(parts)
                                                  if parts else ""), int(fin.sum()))


def bracket_figure(rows: Sequence[tuple[str, Mapping[str, float], float, float]],
                   profiles: Sequence[Any], period: float, run: Any) -> AltFigure:
    """Return the bracket along a ray (left) and a destabilising delay with its growth (right).

    ``rows``: per rate bound, ``(label, {form: certified bound}, falsified, exact constant)``;
    the true time-varying limit lies between the best certified bound and the falsified one.
    ``profiles``: the destabilising delays (``beyond.floquet.destabilize``), of ``period``;
    ``run``: a simulation under them (``.t`` and ``.z`` or ``.x``).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from lessonlib import delays
    >>> t = np.linspace(0, 6, 61)
    >>> fig = bracket_figure([("mu = 0", {"sound": 0.2}, 0.35, 0.37)],
    ...                      [delays.Constant(0.3)], 2.0, SimpleNamespace(t=t, x=np.exp(t)))
    >>> fig.alt_text[:48]
    'the bracket along the ray: mu = 0: certified 0.2'
    """
    fig = _new_figure(10.5, 2.6 + 0.6 * len(rows))
    left, mid, right = fig.subplots(1, 3, gridspec_kw={"width_ratios": [1.6, 1, 1]})
    fig.subplots_adjust(left=0.15, right=0.98, bottom=0.36, top=0.9, wspace=0.35)
    texts = []
    for y, (label, certified, falsified, exact) in enumerate(rows):
        best = max(certified.values())
        left.plot([best, falsified], [y, y], color="#bbbbbb", lw=9, solid_capstyle="butt")
        for i, (form, bound) in enumerate(certified.items()):
            left.plot(bound, y, "o", color=_COLOURS[i], label=f"certified: {form}" if y == 0
                      else None)
        left.plot(falsified, y, "x", color="k", ms=10, mew=2,
                  label="falsified: a delay destabilises" if y == 0 else None)
        left.plot(exact, y, "|", color="k", ms=18, mew=2,
                  label="exact for constant delays" if y == 0 else None)
        texts.append(f"{label}: certified {num(best, 3)}, falsified {num(falsified, 3)}, "
                     f"exact constant {num(exact, 3)}")
    left.set(yticks=range(len(rows)), yticklabels=[r[0] for r in rows],
             ylim=(-0.5, len(rows) - 0.5), xlabel="α in τ̄ = α (1, ..., 1)")
    left.set_title("the true limit lies in the grey bar", fontsize=10)
    left.legend(fontsize=8, loc="upper left", bbox_to_anchor=(-0.1, -0.22), ncol=2,
                frameon=False)
    t = np.linspace(0, 2 * period, 801)
    for k, p in enumerate(profiles):
        mid.plot(t, p(t), color=_COLOURS[k], label=f"τ{k + 1}(t)")
    mid.set(xlabel="t")
    mid.set_title(f"destabilising delays, period {num(period, 3)}", fontsize=10)
    mid.legend(fontsize=8, frameon=False, loc="lower right")
    size = np.linalg.norm(np.reshape(getattr(run, "z", getattr(run, "x", None)),
                                     (len(run.t), -1)), axis=1)
    right.semilogy(run.t, size, color="#999999", lw=0.6)
    edges = np.arange(0, run.t[-1] + period / 2, period)
    peaks = np.array([(run.t[m][np.argmax(size[m])], size[m].max())
                      for a, b in itertools.pairwise(edges)
                      if (m := (run.t >= a) & (run.t < b)).any()])
    right.semilogy(peaks[:, 0], peaks[:, 1], ".", color="k", ms=4,
                   label="largest in each period")
    right.set(xlabel="t")
    right.set_title("‖state‖ under them", fontsize=10)
    right.legend(fontsize=8, frameon=False, loc="lower right")
    fig.alt_text = ("the bracket along the ray: " + "; ".join(texts) + f". Delays of period "
                    f"{num(period, 3)} under which the state grows from {num(size[0], 3)} to "
                    f"{num(size[-1], 3)} by t = {num(run.t[-1], 3)}.")
    return fig
