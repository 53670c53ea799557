"""The model of the paper: N identical linear agents, one gain, one communication graph."""

from __future__ import annotations

from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from . import graphs, lemma1
from ._arrays import as_system, frozen, real_array
from .dde import LinearDDE

__all__ = ["MultiAgentSystem", "as_system"]


class MultiAgentSystem:
    r"""N agents ``x_i' = A x_i + B u_i`` with the delayed relative-state protocol.

    Sign convention (used everywhere in lessonlib; it matches Theorem 1 as printed)::

        u_i(t) = K sum_j a_ij ( x_j(t - tau_ij(t)) - x_i(t - tau_ij(t)) )
        x'(t)  = (I_N kron A) x(t) - sum_k (L_k kron BK) x(t - tau_k(t))

    The protocol printed in eq. (4) is this one with ``K``
    replaced by ``-K``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        Agent dynamics.
    B : array_like, shape (n, m) or (n,)
        Input matrix; a 1-D array is read as one column (``m = 1``).
    K : array_like, shape (m, n) or (n,)
        Feedback gain; a 1-D array is read as one row (``m = 1``).
    adjacency : array_like, shape (N, N)
        ``a_ij >= 0`` is the weight with which agent ``i`` listens to agent ``j``; no
        self-loops. See :mod:`lessonlib.graphs` for builders.

    Raises
    ------
    ValueError
        For a non-square ``A``, shapes of ``B`` and ``K`` that do not chain, non-finite
        entries, negative weights, self-loops or a non-square adjacency. A graph without a
        directed spanning tree is accepted; :func:`lessonlib.hypotheses.report` flags it.

    Notes
    -----
    The object is immutable: its arrays are read-only and derived matrices are computed
    once. Use :meth:`replace` for a modified copy. Names of the paper's symbols:

    ================================  ==========================================
    paper                              attribute
    ================================  ==========================================
    A, B, K, mathcal A = [a_ij]        ``A``, ``B``, ``K``, ``adjacency``
    N, n, m, r                         ``N``, ``n``, ``m``, ``r``
    edge k = (i, j), Procedure 1       ``edges[k - 1]`` (0-based agents)
    L, L_k                             ``laplacian``, ``edge_laplacians[k - 1]``
    U, W, Lbar_k, Lbar = sum Lbar_k    ``U``, ``W``, ``reduced_laplacians[k - 1]``,
                                       ``reduced_laplacian``
    eq. (6), global dynamics           ``global_system`` (``A0``, ``Ak``)
    eq. (7), relative states           ``relative_system`` (``A0``, ``Ak``)
    ================================  ==========================================
    """

    #: Marks the class for :func:`lessonlib._arrays.as_system` (which cannot import it).
    _lessonlib_system = True

    def __init__(self, A: ArrayLike, B: ArrayLike, K: ArrayLike, adjacency: ArrayLike) -> None:
        A_ = real_array("A", A)
        if A_.ndim != 2 or A_.shape[0] != A_.shape[1]:
            raise ValueError(f"A must be a square n x n matrix; got shape {A_.shape}")
        n = A_.shape[0]
        if n < 1:
            raise ValueError("A must be at least 1 x 1")
        B_ = real_array("B", B)
        if B_.ndim == 1:
            B_ = B_[:, None]
        if B_.ndim != 2 or B_.shape[0] != n:
            raise ValueError(
                f"B must have n = {n} rows to match A ({n} x {n}); got shape {B_.shape}"
            )
        m = B_.shape[1]
        K_ = real_array("K", K)
        if K_.ndim == 1:
            K_ = K_[None, :]
        if K_.shape != (m, n):
            raise ValueError(
                f"K must be m x n = {m} x {n} so that BK is n x n (B is {B_.shape[0]} x {m}); "
                f"got shape {K_.shape}"
            )
        adj = graphs.validate_adjacency(adjacency)
        for name, value in (("A", A_), ("B", B_), ("K", K_), ("adjacency", adj)):
            object.__setattr__(self, "_" + name, frozen(value))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(
            f"MultiAgentSystem is immutable; use .replace({name}=...) for a modified copy"
        )

    def replace(self, **changes: ArrayLike) -> MultiAgentSystem:
        """Return a copy with some of ``A``, ``B``, ``K``, ``adjacency`` replaced."""
        unknown = set(changes) - {"A", "B", "K", "adjacency"}
        if unknown:
            raise ValueError(f"replace() takes A, B, K, adjacency; got {sorted(unknown)}")
        current = {"A": self.A, "B": self.B, "K": self.K, "adjacency": self.adjacency}
        return MultiAgentSystem(**{**current, **changes})

    def __repr__(self) -> str:
        return (
            f"MultiAgentSystem(N={self.N} agents, n={self.n} states, m={self.m} inputs, "
            f"r={self.r} edges {[(i + 1, j + 1) for i, j in self.edges]} (1-based))"
        )

    # ------------------------------------------------------------------ the data
    @property
    def A(self) -> np.ndarray:
        """Agent dynamics ``A`` (n x n)."""
        return self._A

    @property
    def B(self) -> np.ndarray:
        """Input matrix ``B`` (n x m)."""
        return self._B

    @property
    def K(self) -> np.ndarray:
        """Feedback gain ``K`` (m x n)."""
        return self._K

    @property
    def adjacency(self) -> np.ndarray:
        """Weighted adjacency ``[a_ij]`` (N x N); ``a_ij > 0``: agent i listens to agent j."""
        return self._adjacency

    @property
    def N(self) -> int:
        """Number of agents."""
        return self._adjacency.shape[0]

    @property
    def n(self) -> int:
        """Dimension of each agent's state."""
        return self._A.shape[0]

    @property
    def m(self) -> int:
        """Dimension of each agent's input."""
        return self._B.shape[1]

    @cached_property
    def BK(self) -> np.ndarray:
        """The product ``BK`` (n x n)."""
        return frozen(self._B @ self._K)

    # ----------------------------------------------------------------- the graph
    @cached_property
    def edges(self) -> list[tuple[int, int]]:
        """Edges in Procedure 1 order, 0-based ``(i, j)``: agent i listens to agent j."""
        return graphs.procedure1_edges(self._adjacency)

    @property
    def r(self) -> int:
        """Number of edges (one delay ``tau_k`` each)."""
        return len(self.edges)

    @cached_property
    def edge_weights(self) -> np.ndarray:
        """``a_ij`` of each edge, in Procedure 1 order."""
        return frozen(np.array([self._adjacency[i, j] for i, j in self.edges]))

    @cached_property
    def laplacian(self) -> np.ndarray:
        """Graph Laplacian ``L = D - adjacency`` (N x N)."""
        return frozen(graphs.laplacian(self._adjacency))

    @cached_property
    def edge_laplacians(self) -> np.ndarray:
        """Per-edge Laplacians ``L_k``, shape (r, N, N), summing to ``L``."""
        return frozen(graphs.edge_laplacians(self._adjacency))

    # ------------------------------------------------------------------ Lemma 1
    @cached_property
    def U(self) -> np.ndarray:
        """``U = [1_{N-1}, -I_{N-1}]`` of Lemma 1, shape (N-1, N)."""
        return frozen(lemma1.U(self.N))

    @cached_property
    def W(self) -> np.ndarray:
        """``W = [0^T; -I_{N-1}]`` of Lemma 1, shape (N, N-1)."""
        return frozen(lemma1.W(self.N))

    @cached_property
    def reduced_laplacians(self) -> np.ndarray:
        """``Lbar_k = U L_k W`` of Lemma 1, shape (r, N-1, N-1)."""
        return frozen(lemma1.reduced_laplacians(self.edge_laplacians).reshape(
            self.r, self.N - 1, self.N - 1))

    @cached_property
    def reduced_laplacian(self) -> np.ndarray:
        """``Lbar = U L W = sum_k Lbar_k``; its eigenvalues are those of ``L`` less one zero.

        Computed from ``L`` itself (``lemma1.reduced_laplacians`` of one matrix), without
        the stack of one ``Lbar_k`` per edge.
        """
        return frozen(lemma1.reduced_laplacians(self.laplacian[None])[0])

    # ------------------------------------------------------------ the dynamics
    @cached_property
    def delay_free_matrix(self) -> np.ndarray:
        """``I_{N-1} kron A - Lbar kron BK``: eq. (7) with every delay zero.

        The same matrix as ``relative_system.delay_free_matrix``, without building one dense
        ``(N-1)n x (N-1)n`` matrix per edge.
        """
        M = self.N - 1
        return frozen(np.kron(np.eye(M), self._A) - np.kron(self.reduced_laplacian, self.BK))

    @cached_property
    def global_system(self) -> LinearDDE:
        """Eq. (6): ``A0 = I_N kron A``, ``A_k = -(L_k kron BK)``."""
        return _delay_system(self._A, self.BK, self.edge_laplacians)

    @cached_property
    def relative_system(self) -> LinearDDE:
        """Eq. (7), Lemma 1: ``A0 = I_{N-1} kron A``, ``A_k = -(Lbar_k kron BK)``."""
        return _delay_system(self._A, self.BK, self.reduced_laplacians)


def _delay_system(A: np.ndarray, BK: np.ndarray, laplacians: np.ndarray) -> LinearDDE:
    """``x' = (I kron A) x - sum_k (L_k kron BK) x(t - tau_k)`` for the given ``L_k``."""
    r, M = laplacians.shape[0], laplacians.shape[-1]
    n = A.shape[0]
    d = M * n
    # -(L_k kron BK) for every k at once, in one array (no list of r dense products)
    Ak = np.einsum("kij,ab->kiajb", laplacians, BK).reshape(r, d, d)
    np.negative(Ak, out=Ak)
    return LinearDDE(np.kron(np.eye(M), A), Ak)
