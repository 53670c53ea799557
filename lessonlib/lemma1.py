"""Lemma 1: the Kronecker reduction from agent states to relative states.

``z_i = x_1 - x_{i+1}`` (i = 1..N-1), i.e. ``z = (U kron I_n) x`` with
``U = [1_{N-1}, -I_{N-1}]`` (eq. (23)); ``W = [0^T_{N-1}; -I_{N-1}]`` satisfies
``U W = I_{N-1}``, and ``Lbar_k = U L_k W`` turns the global dynamics
eq. (6) into the relative-state system eq. (7):

    z'(t) = (I_{N-1} kron A) z(t) - sum_k (Lbar_k kron BK) z(t - tau_k(t)).

``x = (W kron I) z`` holds only when ``x_1 = 0``; in general ``x = 1 kron x_1 + (W kron I) z``
and the lemma still holds because every ``L_k`` has zero row sums (``L_k 1 = 0``).
The eigenvalues of ``Lbar = sum_k Lbar_k`` are those of ``L`` with one zero removed, for
every Laplacian: with ``V = [1_N, W]``, ``V^{-1} = [e_1^T; U]`` and ``V^{-1} L V`` is block
upper triangular with diagonal blocks ``0`` and ``Lbar``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ._arrays import as_system, integer, real_array
from ._cost import FLOPS, Cost, eig_seconds

if TYPE_CHECKING:
    from .system import MultiAgentSystem


def U(N: int) -> np.ndarray:
    """Return ``U = [1_{N-1}, -I_{N-1}]``, shape ``(N-1, N)`` (Lemma 1)."""
    N = integer("N (the number of agents)", N, minimum=1)
    return np.hstack([np.ones((N - 1, 1)), -np.eye(N - 1)])


def W(N: int) -> np.ndarray:
    """Return ``W = [0^T_{N-1}; -I_{N-1}]``, shape ``(N, N-1)``, with ``U W = I`` (Lemma 1)."""
    N = integer("N (the number of agents)", N, minimum=1)
    return np.vstack([np.zeros((1, N - 1)), -np.eye(N - 1)])


def reduced_laplacians(edge_laplacians: ArrayLike) -> np.ndarray:
    """Return ``Lbar_k = U L_k W`` for each ``L_k`` (Lemma 1); shape ``(r, N-1, N-1)``.

    Computed entrywise: ``(U L W)_{m,c} = L_{m+1,c+1} - L_{1,c+1}`` (1-based), since row
    ``m`` of ``U L`` is ``L_1 - L_{m+1}`` and ``W`` picks columns ``2..N`` with a minus sign.
    The same numbers as the two matrix products, without their ``O(r N^3)`` cost.
    """
    Lk = real_array("edge_laplacians", edge_laplacians)
    if Lk.ndim < 2 or Lk.shape[-1] != Lk.shape[-2] or Lk.shape[-1] < 1:
        raise ValueError(f"edge_laplacians must be N x N matrices, shape (r, N, N); got "
                         f"shape {Lk.shape}")
    return Lk[..., 1:, 1:] - Lk[..., :1, 1:]


def to_relative(x: ArrayLike) -> np.ndarray:
    """Return ``z = (U kron I_n) x``, i.e. ``z_i = x_1 - x_{i+1}`` (eq. (23)).

    ``x`` has shape ``(..., N, n)`` (agents on the second-last axis); ``z`` has ``(..., N-1, n)``.
    """
    x = real_array("x", x)
    if x.ndim < 2:
        raise ValueError(f"x must have shape (..., N, n); got {x.shape}")
    return x[..., :1, :] - x[..., 1:, :]


def from_relative(z: ArrayLike, x1: ArrayLike | None = None) -> np.ndarray:
    """Return the agent states from relative states: ``x = 1 kron x_1 + (W kron I_n) z``.

    ``x1`` (shape ``(..., n)``) is agent 1's state; without it agent 1 is put at the origin,
    which is the paper's ``x = (W kron I) z``.
    """
    z = real_array("z", z)
    if z.ndim < 2:
        raise ValueError(f"z must have shape (..., N-1, n); got {z.shape}")
    first = np.zeros(z.shape[-1]) if x1 is None else real_array("x1", x1)
    if first.shape[-1:] != z.shape[-1:]:
        raise ValueError(f"x1 must have n = {z.shape[-1]} entries (agent 1's state); got shape "
                         f"{first.shape}")
    first = np.broadcast_to(first[..., None, :], (*z.shape[:-2], 1, z.shape[-1]))
    return np.concatenate([first, first - z], axis=-2)


@dataclass(frozen=True)
class Lemma1Check:
    """Numerical check of Lemma 1: the z-system's right-hand side against ``(U kron I)`` x-system's.

    Attributes
    ----------
    residual : float
        Largest ``|z' - (U kron I) x'|`` over the trials, relative to ``max |z'|``.
    trials : int
        Number of random states tried.
    holds : bool
        ``residual <= 1e-12``.
    """

    residual: float
    trials: int
    holds: bool


def verify_lemma1(system: MultiAgentSystem, trials: int = 5, seed: int = 0, *,
                  allow_large: bool = False) -> Lemma1Check:
    """Verify Lemma 1 numerically for ``system``.

    For random ``x(t)`` and independent random delayed states ``x(t - tau_k)``, one per edge,
    compares ``(U kron I)`` applied to the global right-hand side with the relative-state
    right-hand side evaluated at ``z = (U kron I) x`` and
    ``z(t - tau_k) = (U kron I) x(t - tau_k)``.
    """
    system = as_system(system)
    trials = integer("trials", trials, minimum=1)  # no trial compares nothing: not "holds"
    Nn, d = system.N * system.n, (system.N - 1) * system.n
    Cost("verify_lemma1", 8.0 * system.r * (Nn * Nn + d * d) * (trials + 2) / FLOPS,
         f"{system.r} dense per-edge matrices of the global ({Nn}) and relative ({d}) systems",
         8.0 * system.r * (Nn * Nn + d * d)).check(allow_large)
    rng = np.random.default_rng(seed)
    g, rel = system.global_system, system.relative_system
    Ukron = np.kron(system.U, np.eye(system.n))
    worst, scale = 0.0, 0.0
    for _ in range(trials):
        x = rng.standard_normal(g.d)
        xd = rng.standard_normal((g.r, g.d))
        lhs = Ukron @ g.rhs(x, xd)
        rhs = rel.rhs(Ukron @ x, xd @ Ukron.T)
        worst = max(worst, float(np.abs(lhs - rhs).max(initial=0.0)))
        scale = max(scale, float(np.abs(rhs).max(initial=0.0)))
    residual = worst / scale if scale > 0 else worst
    return Lemma1Check(residual=residual, trials=trials, holds=residual <= 1e-12)


@dataclass(frozen=True)
class ModeDecomposition:
    """Zero-delay mode decomposition: ``eig(I kron A - Lbar kron BK) = U_i eig(A - lambda_i BK)``.

    Attributes
    ----------
    laplacian_eigenvalues : numpy.ndarray
        The eigenvalues ``lambda_i`` of ``Lbar`` (the nonzero Laplacian eigenvalues when the
        graph has a spanning tree), sorted by real part.
    mode_eigenvalues : list of numpy.ndarray
        ``eig(A - lambda_i BK)`` for each ``lambda_i``.
    global_eigenvalues : numpy.ndarray
        ``eig(I kron A - Lbar kron BK)``.
    mismatch : float
        Largest distance in the best one-to-one matching of the two sets of eigenvalues,
        relative to their size.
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
        """Whether every mode ``A - lambda_i BK`` is Hurwitz (zero-delay consensus)."""
        return bool(np.all(self.abscissae < 0))


def mode_decomposition(system: MultiAgentSystem, *, allow_large: bool = False
                       ) -> ModeDecomposition:
    """Return the zero-delay modes of the relative-state system and check the decomposition.

    ``Lbar = T J T^{-1}`` (Jordan form) makes ``I kron A - Lbar kron BK`` similar to a block
    triangular matrix with diagonal blocks ``A - lambda_i BK``, so the spectra agree.
    Estimated first (the eigenvalues of the ``(N-1)n`` matrix and the matching):
    ``allow_large=True`` lifts the default limits of :mod:`lessonlib._cost`.
    """
    system = as_system(system)
    d = (system.N - 1) * system.n
    Cost("mode_decomposition", eig_seconds(d) * 2 + eig_seconds(system.N) + 3 * d ** 3 / FLOPS,
         f"the eigenvalues of the {d} x {d} relative-state matrix and their matching to "
         f"{system.N - 1} modes", 8.0 * 3 * d * d).check(allow_large)
    lam = np.linalg.eigvals(system.reduced_laplacian)
    lam = lam[np.lexsort((lam.imag, lam.real))]
    modes = [np.linalg.eigvals(system.A - li * system.BK) for li in lam]
    glob = np.linalg.eigvals(system.delay_free_matrix)
    ours = np.concatenate(modes) if modes else np.zeros(0)
    if ours.size:
        cost = np.abs(ours[:, None] - glob[None, :])
        from scipy.optimize import linear_sum_assignment  # only here: a slow import

        rows, cols = linear_sum_assignment(cost)
        scale = max(1.0, float(np.abs(glob).max()))
        mismatch = float(cost[rows, cols].max()) / scale
    else:
        mismatch = 0.0
    return ModeDecomposition(lam, modes, glob, mismatch)
