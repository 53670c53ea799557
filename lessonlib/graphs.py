"""Communication graphs: adjacency, Laplacian, Procedure 1 and the per-edge Laplacians L_k.

Conventions (Section II.B): ``a_ij > 0`` means that agent ``i`` receives the state of agent
``j`` ("i listens to j"); the in-degree is ``d_i = sum_j a_ij`` and ``L = D - adjacency``.
Information flows from ``j`` to ``i``: a *root* reaches every agent along that flow, and the
graph has a directed spanning tree when a root exists. Agents are 0-based in code and
1-based in every message, as in the paper.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
from numpy.typing import ArrayLike

from ._validate import finite_scalar, integer, real_array


def validate_adjacency(adjacency: ArrayLike) -> np.ndarray:
    """Return ``adjacency`` as a float matrix after checking it is a weighted digraph.

    Examples
    --------
    >>> validate_adjacency([[1, 0], [0, 0]])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: adjacency: a_11 = 1 is a self-loop (an agent does not listen to itself)
    """
    adj = real_array("adjacency", adjacency)
    if adj.ndim != 2 or adj.shape[0] != adj.shape[1] or adj.shape[0] < 1:
        raise ValueError(f"adjacency must be a square N x N matrix; got shape {adj.shape}")
    if np.any(adj < 0):
        i, j = np.argwhere(adj < 0)[0]
        raise ValueError(f"adjacency weights must be >= 0; a_{i + 1}{j + 1} = {adj[i, j]:g}")
    if np.any(np.diag(adj)):
        i = int(np.flatnonzero(np.diag(adj))[0])
        raise ValueError(f"adjacency: a_{i + 1}{i + 1} = {adj[i, i]:g} is a self-loop (an "
                         "agent does not listen to itself)")
    return adj


def laplacian(adjacency: ArrayLike) -> np.ndarray:
    """Return ``L = D - adjacency``, ``D = diag(d_i)`` the in-degrees (Section II.B).

    Examples
    --------
    The Laplacian of the paper's example, eq. (22):

    >>> laplacian(paper_graph()).tolist()
    [[0.0, 0.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]]
    """
    adj = validate_adjacency(adjacency)
    return np.diag(adj.sum(axis=1)) - adj


def procedure1_edges(adjacency: ArrayLike) -> list[tuple[int, int]]:
    """Return the edges ``(i, j)`` (0-based, i listens to j) in the order of Procedure 1.

    For ``i = 1..N`` and each neighbour ``j`` of ``i`` in increasing order, ``k`` is
    incremented and ``tau_k = tau_ij``: position ``k - 1`` holds the paper's edge ``k``.

    Examples
    --------
    >>> procedure1_edges(paper_graph())  # tau_1 = tau_21, tau_2 = tau_23, tau_3 = tau_32
    [(1, 0), (1, 2), (2, 1)]
    """
    rows, cols = np.nonzero(validate_adjacency(adjacency))  # row-major: Procedure 1's order
    return [(int(i), int(j)) for i, j in zip(rows, cols, strict=True)]


def edge_laplacians(adjacency: ArrayLike) -> np.ndarray:
    """Return ``L_k``, shape ``(r, N, N)``: ``+a_ij`` at ``(i, i)``, ``-a_ij`` at ``(i, j)``.

    ``L_k`` is the Laplacian of edge ``k = (i, j)`` alone, so ``sum_k L_k = L`` (Section III).

    Examples
    --------
    >>> edge_laplacians(paper_graph())[0].tolist()  # edge 1: agent 2 listens to agent 1
    [[0.0, 0.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, 0.0]]
    """
    adj = validate_adjacency(adjacency)
    edges = procedure1_edges(adj)
    out = np.zeros((len(edges), *adj.shape))
    for k, (i, j) in enumerate(edges):
        out[k, i, i], out[k, i, j] = adj[i, j], -adj[i, j]
    return out


def laplacian_spectrum(adjacency: ArrayLike) -> np.ndarray:
    """Return the eigenvalues of ``L`` by real, then imaginary part (real when they are).

    Examples
    --------
    >>> [round(float(v), 4) for v in laplacian_spectrum(paper_graph())]  # 0, (3 -+ sqrt 5)/2
    [0.0, 0.382, 2.618]
    """
    vals = np.linalg.eigvals(laplacian(adjacency))
    vals = vals[np.lexsort((vals.imag, vals.real))]
    if np.all(np.abs(vals.imag) <= 1e-12 * max(1.0, np.abs(vals).max())):
        return vals.real
    return vals


def roots(adjacency: ArrayLike) -> list[int]:
    """Return the 0-based agents whose state reaches every agent (spanning-tree roots).

    Examples
    --------
    >>> roots(paper_graph()), roots(ring(3)), roots(from_edges([], 2))
    ([0], [0, 1, 2], [])
    """
    adj = validate_adjacency(adjacency) > 0
    reach = np.eye(len(adj), dtype=bool) | adj.T  # reach[j, i]: j's state reaches i
    for _ in range(int(np.log2(len(adj))) + 1):  # paths of length 2, 4, 8, ...
        reach = reach | (reach.astype(int) @ reach.astype(int) > 0)
    return [int(j) for j in np.flatnonzero(reach.all(axis=1))]


def has_spanning_tree(adjacency: ArrayLike) -> bool:
    """Return whether the graph has a directed spanning tree (a root exists).

    Examples
    --------
    >>> has_spanning_tree(paper_graph()), has_spanning_tree(from_edges([(1, 0)], 3))
    (True, False)
    """
    return bool(roots(adjacency))


def is_strongly_connected(adjacency: ArrayLike) -> bool:
    """Return whether every agent is a root (Assumption 1 as printed).

    Examples
    --------
    >>> is_strongly_connected(paper_graph()), is_strongly_connected(ring(3))
    (False, True)
    """
    return len(roots(adjacency)) == np.shape(adjacency)[0]


def from_edges(edges: Iterable[Sequence[int]], N: int | None = None,
               weights: Iterable[float] | None = None, *, one_based: bool = False) -> np.ndarray:
    """Build an adjacency matrix from edges ``(i, j)``, "agent i listens to agent j".

    ``N`` defaults to the largest label, ``weights`` to 1; ``one_based``: labels ``1..N``.

    Examples
    --------
    >>> from_edges([(2, 1), (3, 2)], weights=[2.0, 1.0], one_based=True).tolist()
    [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    """
    shift = 1 if one_based else 0
    pairs = []
    if not np.iterable(edges) or isinstance(edges, (str, bytes)):
        raise ValueError(f"edges must be a list of pairs (i, j); got {edges!r}")
    for e in edges:
        if isinstance(e, (str, bytes)) or np.ndim(e) != 1 or len(e) != 2:
            raise ValueError(f"each edge is a pair (i, j), agent i listens to agent j; got {e!r}")
        pairs.append(tuple(integer("an agent label of an edge", v) - shift for v in e))
    w = [1.0] * len(pairs) if weights is None else [finite_scalar("weight", v, 0) for v in weights]
    if len(w) != len(pairs):
        raise ValueError(f"got {len(w)} weights for {len(pairs)} edges")
    top = max((max(p) for p in pairs), default=-1) + 1
    N = top if N is None else integer("N (the number of agents)", N, minimum=1)
    adj = np.zeros((max(N, 1), max(N, 1)))
    for (i, j), wij in zip(pairs, w, strict=True):
        if not (0 <= i < N and 0 <= j < N):
            raise ValueError(f"edge ({i + shift}, {j + shift}) names an agent outside "
                             f"{shift}..{N - 1 + shift}")
        if adj[i, j]:
            raise ValueError(f"edge ({i + shift}, {j + shift}) is listed twice")
        adj[i, j] = wij
    return validate_adjacency(adj)


def path(N: int, directed: bool = True) -> np.ndarray:
    """Return the path 1 -> 2 -> ... -> N (agent i+1 listens to i); both ways if undirected.

    Examples
    --------
    >>> path(3).tolist(), roots(path(3))
    ([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], [0])
    """
    N = integer("N (the number of agents)", N, minimum=1)
    adj = from_edges([(i + 1, i) for i in range(N - 1)], N)
    return adj if directed else adj + adj.T


def ring(N: int, directed: bool = True) -> np.ndarray:
    """Return the cycle 1 -> 2 -> ... -> N -> 1; both ways if undirected.

    Examples
    --------
    >>> procedure1_edges(ring(3))  # agent 1 listens to agent 3, 2 to 1, 3 to 2
    [(0, 2), (1, 0), (2, 1)]
    """
    N = integer("N (the number of agents)", N, minimum=2)
    adj = from_edges([((i + 1) % N, i) for i in range(N)], N)
    return adj if directed else np.minimum(adj + adj.T, 1.0)


def star(N: int, directed: bool = True) -> np.ndarray:
    """Return a star: every agent listens to agent 1 (and agent 1 to all if undirected).

    Examples
    --------
    >>> roots(star(3)), roots(star(3, directed=False))
    ([0], [0, 1, 2])
    """
    N = integer("N (the number of agents)", N, minimum=1)
    adj = from_edges([(i, 0) for i in range(1, N)], N)
    return adj if directed else adj + adj.T


def complete(N: int) -> np.ndarray:
    """Return the complete graph: every agent listens to every other.

    Examples
    --------
    >>> (laplacian_spectrum(complete(3)).round(6) + 0.0).tolist()  # 0 and N, N - 1 times
    [0.0, 3.0, 3.0]
    """
    N = integer("N (the number of agents)", N, minimum=1)
    return np.ones((N, N)) - np.eye(N)


def paper_graph() -> np.ndarray:
    """Return the graph of the numerical example, eq. (22): 2 listens to 1 and 3, 3 to 2.

    Examples
    --------
    >>> paper_graph().tolist()
    [[0.0, 0.0, 0.0], [1.0, 0.0, 1.0], [0.0, 1.0, 0.0]]
    """
    return from_edges([(2, 1), (2, 3), (3, 2)], 3, one_based=True)


def random_digraph(N: int, p: float = 0.3, seed: int | None = 0,
                   weights: tuple[float, float] = (1.0, 1.0)) -> np.ndarray:
    """Return a seeded random digraph with a spanning tree rooted at agent 1.

    A random tree is grown from agent 1, then every other ordered pair is added with
    probability ``p``; weights are uniform in ``weights``.

    Examples
    --------
    >>> A = random_digraph(6, p=0.2, seed=1)
    >>> 0 in roots(A), bool((A == random_digraph(6, p=0.2, seed=1)).all())
    (True, True)
    """
    N = integer("N (the number of agents)", N, minimum=1)
    p = finite_scalar("p (the edge probability)", p)
    if not 0 <= p <= 1:
        raise ValueError(f"p (the edge probability) must lie in [0, 1]; got {p:g}")
    rng = np.random.default_rng(seed)
    order = np.concatenate(([0], 1 + rng.permutation(N - 1)))
    mask = (rng.random((N, N)) < p) & ~np.eye(N, dtype=bool)
    for pos in range(1, N):
        mask[order[pos], order[rng.integers(pos)]] = True
    low, high = real_array("weights (low, high)", weights, ndim=1)
    return validate_adjacency(mask * rng.uniform(low, high, size=(N, N)))
