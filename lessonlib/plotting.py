"""Figures for the lessons (matplotlib). No mathematics here: it only draws what others compute."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from . import graphs

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from .system import MultiAgentSystem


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
    import matplotlib.pyplot as plt
    import networkx as nx

    adj = graphs.validate_adjacency(getattr(graph, "adjacency", graph))
    N = adj.shape[0]
    if ax is None:
        _, ax = plt.subplots(figsize=(4, 4))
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
    return ax
