"""What every LMI form shares on the numpy side: the eigenvalue evidence for a certificate.

Each answer the solver gives is checked independently of it: the form assembles its LMIs
densely with numpy from the returned matrices and :func:`eigenvalue_check` applies one rule,
every Lyapunov matrix positive definite and every LMI negative definite, each by a margin
:data:`VERIFY_RTOL` times the size of the data, so that rounding cannot pass for a certificate.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: Verification tolerance, relative to the largest entry of the matrices checked.
VERIFY_RTOL = 1e-11


@dataclass(frozen=True)
class Verification:
    """Eigenvalue evidence for a certificate, from numpy on the dense matrices.

    Attributes
    ----------
    passed : bool
        Every Lyapunov matrix positive definite and every LMI negative definite, by more
        than ``tolerance``.
    min_variable_eig : float
        Smallest eigenvalue of the Lyapunov matrices (and of any further matrix that must
        be positive definite).
    max_lmi_eig : float
        Largest eigenvalue of the LMIs (``Pi + xi^T Gamma xi`` for Theorem 1).
    tolerance : float
        The threshold used.
    """

    passed: bool
    min_variable_eig: float
    max_lmi_eig: float
    tolerance: float


def eigenvalue_check(positive: Sequence[np.ndarray], negative: Sequence[np.ndarray]
                     ) -> Verification:
    """Check that every matrix of ``positive`` is > 0 and every one of ``negative`` is < 0.

    Examples
    --------
    >>> eigenvalue_check([np.eye(2)], [-np.eye(2)]).passed
    True
    >>> eigenvalue_check([np.eye(2)], [np.diag([-1.0, 1e-3])]).passed
    False
    """
    def sym(M: np.ndarray) -> np.ndarray:
        M = np.asarray(M, dtype=float)
        return (M + M.T) / 2

    low = min(float(np.linalg.eigvalsh(sym(X)).min()) for X in positive)
    high = max(float(np.linalg.eigvalsh(sym(M)).max()) for M in negative)
    tol = VERIFY_RTOL * max(1.0, *(float(np.abs(M).max()) for M in [*positive, *negative]))
    return Verification(bool(low > tol and high < -tol), low, high, tol)
