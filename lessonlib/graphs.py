"""Communication graphs: adjacency, Laplacian, Procedure 1 and the per-edge Laplacians L_k.

Conventions (Section II.B of the paper): ``a_ij > 0`` means that agent ``i`` receives the
state of agent ``j`` ("i listens to j", j is a neighbour of i); the in-degree is
``d_i = sum_j a_ij`` and the Laplacian is ``L = D - adjacency``. Information flows from
``j`` to ``i``, so a *root* is an agent from which every agent can be reached along the
flow of information, and the graph has a directed spanning tree when a root exists.

Agents are 0-based in code (``0 .. N-1``) and 1-based in every message and drawing,
as in the paper. Functions that read edge lists accept the paper's 1-based labels
when called with ``one_based=True``.

Every builder returns a plain ``(N, N)`` float adjacency matrix, ready for
:class:`lessonlib.MultiAgentSystem`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike

from ._arrays import finite_scalar, index, integer, real_array

Edge = tuple[int, int]


# --------------------------------------------------------------------------- validation
def validate_adjacency(adjacency: ArrayLike) -> np.ndarray:
    """Return ``adjacency`` as a float matrix after checking it is a weighted digraph.

    Raises
    ------
    ValueError
        If it is not square, not finite, has a negative weight or a self-loop.
    """
    adj = real_array("adjacency", adjacency)
    if adj.ndim != 2 or adj.shape[0] != adj.shape[1]:
        raise ValueError(f"adjacency must be a square N x N matrix; got shape {adj.shape}")
    if adj.shape[0] < 1:
        raise ValueError("adjacency must describe at least one agent; got a 0 x 0 matrix")
    neg = np.argwhere(adj < 0)
    if neg.size:
        i, j = neg[0]
        raise ValueError(
            f"adjacency weights must be non-negative; a_{i + 1}{j + 1} = {adj[i, j]:g} "
            f"(agent {i + 1} listening to agent {j + 1})"
        )
    loops = np.flatnonzero(np.diag(adj))
    if loops.size:
        i = loops[0]
        raise ValueError(
            f"adjacency: self-loops are not allowed: a_{i + 1}{i + 1} = {adj[i, i]:g} at agent "
            f"{i + 1} "
            "(an agent does not listen to itself)"
        )
    return adj


# ------------------------------------------------------------------ Laplacian, Procedure 1
def laplacian(adjacency: ArrayLike) -> np.ndarray:
    """Return the graph Laplacian ``L = D - adjacency`` with ``D = diag(d_i)`` the in-degrees."""
    adj = validate_adjacency(adjacency)
    return np.diag(adj.sum(axis=1)) - adj


def procedure1_edges(adjacency: ArrayLike) -> list[Edge]:
    """Return the edges in the order of Procedure 1 (Appendix of the paper).

    For ``i = 1..N`` in order and for each neighbour ``j`` of ``i`` in increasing order,
    the counter ``k`` is incremented and ``tau_k = tau_ij``.

    Returns
    -------
    list of (int, int)
        0-based pairs ``(i, j)``, "agent i listens to agent j"; position ``k - 1`` of the
        list holds edge ``k`` of the paper.
    """
    adj = validate_adjacency(adjacency)
    rows, cols = np.nonzero(adj)  # row-major order is exactly Procedure 1's
    return [(int(i), int(j)) for i, j in zip(rows, cols, strict=True)]


def edge_laplacians(adjacency: ArrayLike) -> np.ndarray:
    """Return the per-edge Laplacians ``L_k``, shape ``(r, N, N)``, in Procedure 1 order.

    ``L_k`` is the Laplacian of the subgraph made of edge ``k = (i, j)`` alone: ``+a_ij``
    at ``(i, i)`` and ``-a_ij`` at ``(i, j)``, so that ``sum_k L_k = L`` (Section III).
    """
    adj = validate_adjacency(adjacency)
    edges = procedure1_edges(adj)
    out = np.zeros((len(edges), adj.shape[0], adj.shape[0]))
    for k, (i, j) in enumerate(edges):
        out[k, i, i] = adj[i, j]
        out[k, i, j] = -adj[i, j]
    return out


def laplacian_spectrum(adjacency: ArrayLike) -> np.ndarray:
    """Return the Laplacian eigenvalues sorted by real part, then imaginary part.

    On directed graphs they may be complex; a real spectrum is returned as real numbers.
    """
    vals = np.linalg.eigvals(laplacian(adjacency))
    vals = vals[np.lexsort((vals.imag, vals.real))]
    if np.all(np.abs(vals.imag) <= 1e-12 * max(1.0, np.abs(vals).max())):
        return np.real(vals)
    return vals


# ------------------------------------------------------------------- connectivity checks
def reachable_from(adjacency: ArrayLike, source: int) -> np.ndarray:
    """Return a mask of the agents that receive agent ``source``'s state, directly or not."""
    adj = validate_adjacency(adjacency)
    source = index("source", source, adj.shape[0], "agent (0-based)")
    seen = np.zeros(adj.shape[0], dtype=bool)
    seen[source] = True
    frontier = [source]
    while frontier:
        j = frontier.pop()
        for i in np.flatnonzero(adj[:, j] > 0):  # i listens to j: information j -> i
            if not seen[i]:
                seen[i] = True
                frontier.append(int(i))
    return seen


def roots(adjacency: ArrayLike) -> list[int]:
    """Return the 0-based agents from which every agent can be reached (spanning-tree roots)."""
    adj = validate_adjacency(adjacency)
    return [s for s in range(adj.shape[0]) if reachable_from(adj, s).all()]


def has_spanning_tree(adjacency: ArrayLike) -> bool:
    """Return whether the graph contains a directed spanning tree (some root exists)."""
    return bool(roots(adjacency))


def is_strongly_connected(adjacency: ArrayLike) -> bool:
    """Return whether every agent reaches every other (every agent is a root)."""
    adj = validate_adjacency(adjacency)
    return len(roots(adj)) == adj.shape[0]


# -------------------------------------------------------------------------- builders
def _check_agent(label: int, N: int, one_based: bool) -> int:
    idx = label - (1 if one_based else 0)
    if not 0 <= idx < N:
        lo, hi = (1, N) if one_based else (0, N - 1)
        raise ValueError(f"agent label {label} is outside {lo}..{hi} for N = {N} agents")
    return idx


def from_edges(
    edges: Iterable[Sequence[int]],
    N: int | None = None,
    weights: Iterable[float] | None = None,
    *,
    one_based: bool = False,
) -> np.ndarray:
    """Build an adjacency matrix from edges ``(i, j)``, "agent i listens to agent j".

    Parameters
    ----------
    edges : iterable of (int, int)
        Listener first, then the agent it listens to.
    N : int, optional
        Number of agents; by default the largest label seen.
    weights : iterable of float, optional
        ``a_ij`` for each edge (default 1).
    one_based : bool
        Read labels as the paper's ``1..N`` instead of ``0..N-1``.
    """
    pairs = []
    for e in edges:
        try:
            items = list(e)
        except TypeError:
            raise ValueError(f"each edge must be a pair (i, j): agent i listens to agent j; "
                             f"got {e!r}") from None
        if len(items) != 2:
            raise ValueError(f"each edge must be a pair (i, j): agent i listens to agent j; "
                             f"got {e!r}")
        pairs.append(tuple(integer(f"edge {tuple(items)!r}: agent label", v) for v in items))
    w = [1.0] * len(pairs) if weights is None else [float(v) for v in weights]
    if len(w) != len(pairs):
        raise ValueError(f"got {len(w)} weights for {len(pairs)} edges")
    bad = [k for k, v in enumerate(w) if not (np.isfinite(v) and v >= 0)]
    if bad:
        raise ValueError(f"weights must be finite and >= 0; the weight of edge {pairs[bad[0]]} "
                         f"is {w[bad[0]]}")
    if N is None:
        top = max((max(p) for p in pairs), default=0 if one_based else -1)
        N = top if one_based else top + 1
    N = integer("N (the number of agents)", N)
    if N < 1:
        raise ValueError(f"a graph needs at least one agent; got N = {N}")
    adj = np.zeros((N, N))
    for (i, j), wij in zip(pairs, w, strict=True):
        a, b = _check_agent(i, N, one_based), _check_agent(j, N, one_based)
        if adj[a, b]:
            raise ValueError(f"edge ({i}, {j}) is listed twice")
        adj[a, b] = wij
    return validate_adjacency(adj)


def from_neighbours(
    neighbours: Mapping[int, Iterable[int]], N: int | None = None, *, one_based: bool = False
) -> np.ndarray:
    """Build an adjacency matrix from ``{i: neighbours of i}`` (the agents ``i`` listens to)."""
    edges = [(integer("neighbours: agent label", i), integer(
        f"neighbours of {i}: agent label (edge)", j)) for i, js in neighbours.items() for j in js]
    if N is None:
        labels = [integer("neighbours: agent label", i) for i in neighbours]
        labels += [j for _, j in edges]
        top = max(labels, default=0 if one_based else -1)
        N = top if one_based else top + 1
    return from_edges(edges, N, one_based=one_based)


def _need(N: int, least: int, family: str) -> int:
    """Return ``N`` as an int (``4.0`` is accepted), or raise naming ``N``."""
    try:
        return integer("N", N, minimum=least)
    except ValueError:
        raise ValueError(f"a {family} needs an integer number of agents N >= {least}; "
                         f"got {N!r}") from None


def directed_path(N: int) -> np.ndarray:
    """Return the path 1 -> 2 -> ... -> N (agent i+1 listens to agent i); agent 1 is the root."""
    N = _need(N, 1, "path")
    return from_edges([(i + 1, i) for i in range(N - 1)], N)


def undirected_path(N: int) -> np.ndarray:
    """Return the path 1 - 2 - ... - N with both directions of every link."""
    N = _need(N, 1, "path")
    adj = directed_path(N)
    return adj + adj.T


def directed_ring(N: int) -> np.ndarray:
    """Return the cycle 1 -> 2 -> ... -> N -> 1 (agent i+1 listens to agent i, 1 listens to N)."""
    N = _need(N, 2, "ring")
    return from_edges([((i + 1) % N, i) for i in range(N)], N)


def undirected_ring(N: int) -> np.ndarray:
    """Return the cycle on N agents with both directions of every link."""
    N = _need(N, 2, "ring")
    adj = directed_ring(N)
    return np.minimum(adj + adj.T, 1.0)


def star(N: int, directed: bool = True) -> np.ndarray:
    """Return a star centred on agent 1: every other agent listens to agent 1.

    With ``directed=False`` agent 1 also listens to every other agent.
    """
    N = _need(N, 1, "star")
    adj = from_edges([(i, 0) for i in range(1, N)], N)
    return adj if directed else adj + adj.T


def complete(N: int) -> np.ndarray:
    """Return the complete graph: every agent listens to every other agent."""
    N = _need(N, 1, "complete graph")
    return np.ones((N, N)) - np.eye(N)


def paper_graph() -> np.ndarray:
    """Return the 3-agent graph of the numerical example, eq. (22).

    ``L = [[0, 0, 0], [-1, 2, -1], [0, -1, 1]]``: agent 2 listens to agents 1 and 3,
    agent 3 listens to agent 2. Agent 1 is the only root; the graph is not strongly connected.
    """
    return from_edges([(2, 1), (2, 3), (3, 2)], 3, one_based=True)


def random_digraph(N: int, p: float = 0.3, seed: int | None = 0) -> np.ndarray:
    """Return a seeded random digraph that has a directed spanning tree rooted at agent 1.

    A random tree is grown from agent 1 (each new agent listens to an earlier one, after a
    random relabelling of agents 2..N), then every other ordered pair is added with
    probability ``p``.
    """
    N = _need(N, 1, "random digraph")
    p = finite_scalar("p (the edge probability)", p)
    if not 0.0 <= p <= 1.0:
        raise ValueError(f"edge probability p must lie in [0, 1]; got {p}")
    rng = np.random.default_rng(seed)
    order = np.concatenate(([0], 1 + rng.permutation(N - 1)))
    adj = np.zeros((N, N))
    for pos in range(1, N):
        adj[order[pos], order[rng.integers(pos)]] = 1.0
    extra = (rng.random((N, N)) < p) & ~np.eye(N, dtype=bool)
    adj[extra] = 1.0
    return validate_adjacency(adj)


FAMILIES = {
    "directed path": directed_path,
    "undirected path": undirected_path,
    "directed ring": directed_ring,
    "undirected ring": undirected_ring,
    "star": star,
    "complete": complete,
    "random": random_digraph,
}
"""Named graph families by their display name, each a function of N (for the widgets)."""
