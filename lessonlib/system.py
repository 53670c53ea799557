"""The model of the paper: N identical linear agents, one gain, one communication graph."""

from __future__ import annotations

from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from . import graphs, lemma1
from ._validate import frozen, real_array
from .dde import LinearDDE


class MultiAgentSystem:
    r"""N agents ``x_i' = A x_i + B u_i`` (eq. (3)) with the delayed relative-state protocol.

    Sign convention (everywhere in lessonlib; the form of Theorem 1)::

        u_i(t) = K sum_j a_ij ( x_j(t - tau_ij(t)) - x_i(t - tau_ij(t)) )
        x'(t)  = (I_N kron A) x(t) - sum_k (L_k kron BK) x(t - tau_k(t))     (eq. (6))

    The protocol printed in eq. (4) is this one with ``K`` replaced by ``-K``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        Agent dynamics.
    B : array_like, shape (n, m) or (n,)
        Input matrix; a 1-D array is one column.
    K : array_like, shape (m, n) or (n,)
        Feedback gain; a 1-D array is one row.
    adjacency : array_like, shape (N, N)
        ``a_ij >= 0``: the weight with which agent ``i`` listens to agent ``j``.

    Notes
    -----
    Immutable: arrays are read-only and derived matrices computed once; :meth:`replace`
    gives a modified copy. ``edges[k - 1]``, ``edge_laplacians[k - 1]`` and
    ``reduced_laplacians[k - 1]`` belong to the paper's edge ``k`` (Procedure 1).

    Examples
    --------
    The paper's example, eqs. (21)-(22), with the gain printed in Section V:

    >>> from lessonlib import graphs
    >>> s = MultiAgentSystem([[-2, 2], [-1, 1]], [[1], [0]], [[-2, -0.5]], graphs.paper_graph())
    >>> s.N, s.n, s.m, s.r, s.edges
    (3, 2, 1, 3, [(1, 0), (1, 2), (2, 1)])
    >>> s.reduced_laplacian.tolist(), s.relative_system.Ak.shape
    ([[2.0, -1.0], [-1.0, 1.0]], (3, 4, 4))
    """

    _lessonlib_system = True  # recognised by _validate.as_system (which cannot import this)

    def __init__(self, A: ArrayLike, B: ArrayLike, K: ArrayLike, adjacency: ArrayLike) -> None:
        A_ = real_array("A", A)
        if A_.ndim != 2 or A_.shape[0] != A_.shape[1] or A_.shape[0] < 1:
            raise ValueError(f"A must be a square n x n matrix; got shape {A_.shape}")
        n = A_.shape[0]
        B_ = real_array("B", B)
        B_ = B_[:, None] if B_.ndim == 1 else B_
        if B_.ndim != 2 or B_.shape[0] != n:
            raise ValueError(f"B must have n = {n} rows to match A; got shape {B_.shape}")
        K_ = real_array("K", K)
        K_ = K_[None, :] if K_.ndim == 1 else K_
        if K_.shape != (B_.shape[1], n):
            raise ValueError(f"K must be m x n = {B_.shape[1]} x {n} so that BK is n x n; got "
                             f"shape {K_.shape}")
        adj = graphs.validate_adjacency(adjacency)
        for name, value in (("A", A_), ("B", B_), ("K", K_), ("adjacency", adj)):
            object.__setattr__(self, name, frozen(value))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"MultiAgentSystem is immutable; use .replace({name}=...)")

    def replace(self, **changes: ArrayLike) -> MultiAgentSystem:
        """Return a copy with some of ``A``, ``B``, ``K``, ``adjacency`` replaced."""
        unknown = set(changes) - {"A", "B", "K", "adjacency"}
        if unknown:
            raise ValueError(f"replace() takes A, B, K, adjacency; got {sorted(unknown)}")
        now = {"A": self.A, "B": self.B, "K": self.K, "adjacency": self.adjacency}
        return MultiAgentSystem(**(now | changes))

    def __repr__(self) -> str:
        return (f"MultiAgentSystem(N={self.N} agents, n={self.n} states, m={self.m} inputs, "
                f"r={self.r} edges {[(i + 1, j + 1) for i, j in self.edges]} (1-based))")

    @property
    def N(self) -> int:
        """Number of agents."""
        return self.adjacency.shape[0]

    @property
    def n(self) -> int:
        """Dimension of each agent's state."""
        return self.A.shape[0]

    @property
    def m(self) -> int:
        """Dimension of each agent's input."""
        return self.B.shape[1]

    @property
    def r(self) -> int:
        """Number of edges, one delay ``tau_k`` each."""
        return len(self.edges)

    @cached_property
    def BK(self) -> np.ndarray:
        """The product ``BK`` (n x n)."""
        return frozen(self.B @ self.K)

    @cached_property
    def edges(self) -> list[tuple[int, int]]:
        """Edges in Procedure 1 order, 0-based ``(i, j)``: agent i listens to agent j."""
        return graphs.procedure1_edges(self.adjacency)

    @cached_property
    def edge_weights(self) -> np.ndarray:
        """``a_ij`` of each edge, in Procedure 1 order."""
        return frozen([self.adjacency[i, j] for i, j in self.edges])

    @cached_property
    def laplacian(self) -> np.ndarray:
        """``L = D - adjacency`` (N x N)."""
        return frozen(graphs.laplacian(self.adjacency))

    @cached_property
    def edge_laplacians(self) -> np.ndarray:
        """``L_k``, shape (r, N, N), summing to ``L``."""
        return frozen(graphs.edge_laplacians(self.adjacency))

    @cached_property
    def U(self) -> np.ndarray:
        """``U = [1_{N-1}, -I_{N-1}]`` of Lemma 1."""
        return frozen(lemma1.U(self.N))

    @cached_property
    def W(self) -> np.ndarray:
        """``W = [0^T; -I_{N-1}]`` of Lemma 1."""
        return frozen(lemma1.W(self.N))

    @cached_property
    def reduced_laplacians(self) -> np.ndarray:
        """``Lbar_k = U L_k W`` (Lemma 1), shape (r, N-1, N-1)."""
        return frozen(lemma1.reduced_laplacians(self.edge_laplacians))

    @cached_property
    def reduced_laplacian(self) -> np.ndarray:
        """``Lbar = U L W``: the eigenvalues of ``L`` less one zero."""
        return frozen(lemma1.reduced_laplacians(self.laplacian))

    @cached_property
    def delay_free_matrix(self) -> np.ndarray:
        """``I_{N-1} kron A - Lbar kron BK``: eq. (7) with every delay zero."""
        Lbar, eye = self.reduced_laplacian, np.eye(self.N - 1)
        return frozen(np.kron(eye, self.A) - np.kron(Lbar, self.BK))

    @cached_property
    def global_system(self) -> LinearDDE:
        """Eq. (6): ``A0 = I_N kron A``, ``A_k = -(L_k kron BK)``."""
        return _kronecker_dde(self.A, self.BK, self.edge_laplacians)

    @cached_property
    def relative_system(self) -> LinearDDE:
        """Eq. (7) of Lemma 1: ``A0 = I_{N-1} kron A``, ``A_k = -(Lbar_k kron BK)``."""
        return _kronecker_dde(self.A, self.BK, self.reduced_laplacians)


def _kronecker_dde(A: np.ndarray, BK: np.ndarray, laplacians: np.ndarray) -> LinearDDE:
    M = laplacians.shape[-1]
    return LinearDDE(np.kron(np.eye(M), A), np.array([-np.kron(L, BK) for L in laplacians])
                     .reshape(len(laplacians), M * A.shape[0], M * A.shape[0]))
