"""Lemma 1: the Kronecker reduction from agent states to relative states.

``z_i = x_1 - x_{i+1}``, i.e. ``z = (U kron I_n) x`` with ``U = [1_{N-1}, -I_{N-1}]``
(eq. (23)); ``W = [0^T; -I_{N-1}]`` has ``U W = I``, and ``Lbar_k = U L_k W`` turns eq. (6)
into eq. (7):

    z'(t) = (I_{N-1} kron A) z(t) - sum_k (Lbar_k kron BK) z(t - tau_k(t)).

``x = (W kron I) z`` holds only when ``x_1 = 0``; the lemma still holds because every
``L_k 1 = 0``. With ``V = [1_N, W]``, ``V^{-1} L V`` is block triangular with blocks ``0``
and ``Lbar``, so ``eig(Lbar)`` is ``eig(L)`` less one zero, for every Laplacian.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ._validate import as_system, integer, real_array

if TYPE_CHECKING:
    from .system import MultiAgentSystem


def U(N: int) -> np.ndarray:
    """Return ``U = [1_{N-1}, -I_{N-1}]``, shape ``(N-1, N)`` (eq. (23)).

    Examples
    --------
    >>> U(3).astype(int).tolist()  # U 1 = 0: a common motion leaves z unchanged
    [[1, -1, 0], [1, 0, -1]]
    """
    N = integer("N (the number of agents)", N, minimum=1)
    return np.hstack([np.ones((N - 1, 1)), -np.eye(N - 1)])


def W(N: int) -> np.ndarray:
    """Return ``W = [0^T; -I_{N-1}]``, shape ``(N, N-1)``, with ``U W = I``.

    Examples
    --------
    >>> W(3).astype(int).tolist(), (U(3) @ W(3)).tolist()
    ([[0, 0], [-1, 0], [0, -1]], [[1.0, 0.0], [0.0, 1.0]])
    """
    N = integer("N (the number of agents)", N, minimum=1)
    return np.vstack([np.zeros((1, N - 1)), -np.eye(N - 1)])


def reduced_laplacians(laplacians: ArrayLike) -> np.ndarray:
    """Return ``U L W`` for one ``(N, N)`` Laplacian or each of a stack ``(r, N, N)``.

    Entrywise ``(U L W)_{m,c} = L_{m+1,c+1} - L_{1,c+1}`` (1-based): row ``m`` of ``U L`` is
    ``L_1 - L_{m+1}`` and ``W`` takes columns ``2..N`` with a minus sign.

    Examples
    --------
    >>> from lessonlib import graphs
    >>> reduced_laplacians(graphs.edge_laplacians(graphs.paper_graph())).tolist()
    [[[1.0, 0.0], [0.0, 0.0]], [[1.0, -1.0], [0.0, 0.0]], [[0.0, 0.0], [-1.0, 1.0]]]
    """
    L = real_array("laplacians", laplacians)
    if L.ndim < 2 or L.shape[-1] != L.shape[-2]:
        raise ValueError(f"laplacians must be N x N matrices; got shape {L.shape}")
    return L[..., 1:, 1:] - L[..., :1, 1:]


def to_relative(x: ArrayLike) -> np.ndarray:
    """Return ``z = (U kron I_n) x``, ``z_i = x_1 - x_{i+1}`` (eq. (23)), from ``x`` (..., N, n).

    Examples
    --------
    >>> to_relative([[1.0, 2.0], [0.0, 1.0], [3.0, -1.0]]).tolist()
    [[1.0, 1.0], [-2.0, 3.0]]
    """
    x = real_array("x", x)
    if x.ndim < 2:
        raise ValueError(f"x must have shape (..., N, n), one row per agent; got {x.shape}")
    return x[..., :1, :] - x[..., 1:, :]


@dataclass(frozen=True)
class _Modes:
    """The delay-free modes: ``eig(I kron A - Lbar kron BK) = union_i eig(A - lambda_i BK)``.

    Attributes
    ----------
    laplacian_eigenvalues : numpy.ndarray
        ``lambda_i``, the eigenvalues of ``Lbar``, by real part.
    mode_eigenvalues : list of numpy.ndarray
        ``eig(A - lambda_i BK)`` for each ``lambda_i``.
    global_eigenvalues : numpy.ndarray
        ``eig(I kron A - Lbar kron BK)``.
    mismatch : float
        Largest distance in the best matching of the two sets, relative to their size.

    Examples
    --------
    >>> from lessonlib import examples
    >>> m = modes(examples.repaired())
    >>> [round(float(lam), 3) for lam in m.laplacian_eigenvalues], m.hurwitz
    ([0.382, 2.618], True)
    """

    laplacian_eigenvalues: np.ndarray
    mode_eigenvalues: list[np.ndarray]
    global_eigenvalues: np.ndarray
    mismatch: float

    @property
    def abscissae(self) -> np.ndarray:
        """Largest real part of ``eig(A - lambda_i BK)``, one per mode."""
        return np.array([ev.real.max() for ev in self.mode_eigenvalues])

    @property
    def hurwitz(self) -> bool:
        """Every mode ``A - lambda_i BK`` is Hurwitz: consensus without delay."""
        return bool(np.all(self.abscissae < 0))


def modes(system: MultiAgentSystem) -> _Modes:
    """Return the delay-free modes ``A - lambda_i BK`` and check them against the whole.

    ``Lbar = T J T^{-1}`` (Jordan form) makes ``I kron A - Lbar kron BK`` similar to a block
    triangular matrix with diagonal blocks ``A - lambda_i BK``.

    Examples
    --------
    The printed gain: the mode of ``lambda_2 = (3 + sqrt 5)/2`` is unstable, so there is no
    consensus even without delay (``docs/errata.md`` E2):

    >>> from lessonlib import examples
    >>> m = modes(examples.paper())
    >>> [round(float(a), 3) for a in m.abscissae], m.hurwitz, m.mismatch < 1e-12
    ([-0.118, 2.118], False, True)
    """
    from scipy.optimize import linear_sum_assignment

    system = as_system(system)
    lam = np.linalg.eigvals(system.reduced_laplacian)
    lam = lam[np.lexsort((lam.imag, lam.real))]
    per_mode = [np.linalg.eigvals(system.A - li * system.BK) for li in lam]
    whole = np.linalg.eigvals(system.delay_free_matrix)
    mismatch = 0.0
    if per_mode:
        cost = np.abs(np.concatenate(per_mode)[:, None] - whole[None, :])
        rows, cols = linear_sum_assignment(cost)
        mismatch = float(cost[rows, cols].max()) / max(1.0, float(np.abs(whole).max()))
    return _Modes(lam, per_mode, whole, mismatch)
