"""Linear delay-differential equations with discrete delays.

``x'(t) = A0 x(t) + sum_k A_k x(t - tau_k(t))``: eq. (6) with ``A0 = I_N kron A``, ``A_k =
-(L_k kron BK)``, and Lemma 1's eq. (7) with ``A0 = I_{N-1} kron A``, ``A_k = -(Lbar_k kron
BK)``. The spectrum and simulation modules take it, so also test equations like ``x' = -x(t - 1)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ._validate import frozen, real_array


@dataclass(frozen=True, eq=False)
class LinearDDE:
    """``x'(t) = A0 x(t) + sum_k Ak[k] x(t - tau_k(t))``.

    Parameters
    ----------
    A0 : array_like, shape (d, d)
        The undelayed part.
    Ak : array_like, shape (r, d, d)
        One matrix per delay, in Procedure 1 order when the equation comes from a graph.

    Examples
    --------
    The test equation ``x'(t) = -x(t - tau)``: stable without delay, and ``s = i`` is a
    characteristic root when ``tau = pi / 2`` (its stability limit):

    >>> import numpy as np
    >>> dde = LinearDDE([[0.0]], [[[-1.0]]])
    >>> dde.d, dde.r, dde.delay_free_matrix.tolist(), dde.rhs([1.0], [[2.0]]).tolist()
    (1, 1, [[-1.0]], [-2.0])
    >>> bool(abs(dde.characteristic_matrix(1j, [np.pi / 2])[0, 0]) < 1e-12)
    True

    Eq. (7) of the paper's example is one of these, with ``d = (N-1) n = 4``:

    >>> from lessonlib import examples
    >>> rel = examples.paper().system.relative_system
    >>> rel.d, rel.r
    (4, 3)
    """

    A0: np.ndarray
    Ak: np.ndarray

    def __post_init__(self) -> None:
        A0 = real_array("A0", self.A0, ndim=2)
        if A0.shape[0] != A0.shape[1]:
            raise ValueError(f"A0 must be square; got shape {A0.shape}")
        Ak = real_array("Ak", self.Ak)
        if Ak.ndim == 2:
            Ak = Ak[None]
        if Ak.ndim != 3 or Ak.shape[1:] != A0.shape:
            raise ValueError(f"Ak must hold r matrices of the shape of A0 {A0.shape}; got "
                             f"shape {Ak.shape}")
        object.__setattr__(self, "A0", frozen(A0))
        object.__setattr__(self, "Ak", frozen(Ak))

    @property
    def d(self) -> int:
        """Dimension of the state."""
        return self.A0.shape[0]

    @property
    def r(self) -> int:
        """Number of delays."""
        return self.Ak.shape[0]

    @property
    def delay_free_matrix(self) -> np.ndarray:
        """``A0 + sum_k A_k``: the system matrix when every delay is zero."""
        return self.A0 + self.Ak.sum(axis=0)

    def rhs(self, x: ArrayLike, x_delayed: ArrayLike) -> np.ndarray:
        """Return ``A0 x + sum_k A_k x_delayed[k]`` for a state and one delayed state per delay."""
        x = np.asarray(x, dtype=float)
        xd = np.asarray(x_delayed, dtype=float)
        if x.shape != (self.d,) or xd.shape != (self.r, self.d):
            raise ValueError(
                f"expected x of shape ({self.d},) and x_delayed of shape ({self.r}, {self.d}); "
                f"got {x.shape} and {xd.shape}"
            )
        return self.A0 @ x + np.einsum("kab,kb->a", self.Ak, xd)

    def characteristic_matrix(self, s: complex, tau: ArrayLike) -> np.ndarray:
        """Return ``Delta(s) = s I - A0 - sum_k A_k exp(-s tau_k)`` for constant delays ``tau``."""
        tau = np.asarray(tau, dtype=float)
        return s * np.eye(self.d) - self.A0 - np.einsum("k,kab->ab", np.exp(-s * tau), self.Ak)
