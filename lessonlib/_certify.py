"""What every LMI form shares on the numpy side: the bounds it is asked about and its evidence.

Every form (Theorem 1 in :mod:`lessonlib.theorem1`, the hierarchy in
:mod:`lessonlib.hierarchy`) is solved by one engine (:mod:`lessonlib.lmi`) and each answer it
gives is checked independently of the solver: the form assembles its LMIs densely with numpy
from the matrices the solver returned, and :func:`eigenvalue_check` applies one rule to them,

* every Lyapunov matrix positive definite,
* every LMI negative definite,
* every further matrix the form requires positive (semi)definite positive definite,

each by a margin :data:`VERIFY_RTOL` times the size of the data, so that rounding cannot pass
for a certificate. The validation of ``taubar`` and ``mu`` lives here too, so that the forms
and the engine refuse bad bounds with the same words.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ._arrays import as_system, per_edge
from .system import MultiAgentSystem

#: The optimal margin (traces normalised to 1) must exceed this to count as feasible.
MARGIN_TOL = 1e-9
#: Verification tolerance, relative to the largest entry of the matrices checked.
VERIFY_RTOL = 1e-11


@dataclass(frozen=True)
class Verification:
    """Eigenvalue evidence for a certificate, computed with numpy from the dense matrices.

    Attributes
    ----------
    passed : bool
        Every Lyapunov matrix positive definite, every LMI negative definite and every further
        matrix the form requires positive definite, by more than ``tolerance``.
    min_variable_eig : float
        Smallest eigenvalue over the Lyapunov matrices (P, Q_k, R_k, S_kj, ...).
    max_compact_eig : float
        Largest eigenvalue of the LMI checked: ``Pi + xi^T Gamma xi`` for Theorem 1, the
        largest over every LMI (every vertex) for the hierarchy.
    max_lmi_eig : float
        Largest eigenvalue of the printed Schur-form matrix, eq. (8), for Theorem 1; the same
        as ``max_compact_eig`` for the hierarchy.
    min_gamma_eig : float
        Smallest eigenvalue of Gamma (Theorem 1) or of the reciprocally convex matrices
        (:mod:`lessonlib.hierarchy.wirtinger`); ``inf`` when the form has none.
    tolerance : float
        The threshold used (relative to the size of the matrices).
    """

    passed: bool
    min_variable_eig: float
    max_compact_eig: float
    max_lmi_eig: float
    min_gamma_eig: float
    tolerance: float


def eigenvalue_check(lyapunov: Sequence[np.ndarray], lmis: Sequence[np.ndarray],
                     positive: Sequence[np.ndarray] = ()) -> Verification:
    """Apply the rule of the module docstring to dense numpy matrices.

    Parameters
    ----------
    lyapunov : sequence of numpy.ndarray
        Matrices that must be positive definite.
    lmis : sequence of numpy.ndarray
        Matrices that must be negative definite (their symmetric parts are used).
    positive : sequence of numpy.ndarray
        Further matrices that must be positive definite.

    Returns
    -------
    Verification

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

    min_var = min(float(np.linalg.eigvalsh(sym(X)).min()) for X in lyapunov)
    max_lmi = max(float(np.linalg.eigvalsh(sym(M)).max()) for M in lmis)
    min_pos = min((float(np.linalg.eigvalsh(sym(X)).min()) for X in positive), default=math.inf)
    scale = max(1.0, *(float(np.abs(M).max()) for M in [*lyapunov, *lmis, *positive]))
    tol = VERIFY_RTOL * scale
    passed = min_var > tol and max_lmi < -tol and min_pos > tol
    return Verification(passed, min_var, max_lmi, max_lmi, min_pos, tol)


# ------------------------------------------------------------------------ validation
def validate_mu(system: MultiAgentSystem, mu: ArrayLike) -> np.ndarray:
    """Return ``mu`` as one rate bound per edge in ``[0, 1)``, or raise ``ValueError``."""
    m = per_edge("mu", mu, as_system(system).r)
    bad = np.flatnonzero((m < 0) | (m >= 1))
    if bad.size:
        k = int(bad[0])
        why = ("Theorem 1 needs tau_k'(t) <= mu_k < 1" if m[k] >= 1 else
               "a delay whose rate stays below a negative bound would become negative")
        raise ValueError(f"mu_{k + 1} = {m[k]:g} must lie in [0, 1): {why}")
    return m


def validate_taubar(system: MultiAgentSystem, taubar: ArrayLike) -> np.ndarray:
    """Return ``taubar`` as one non-negative bound per edge, or raise ``ValueError``."""
    t = per_edge("taubar", taubar, as_system(system).r)
    bad = np.flatnonzero(t < 0)
    if bad.size:
        k = int(bad[0])
        raise ValueError(f"taubar_{k + 1} = {t[k]:g} is negative; delay bounds must be >= 0")
    return t


def validate_system(system: MultiAgentSystem) -> MultiAgentSystem:
    """Return the system meant if an LMI form can be posed for it, else raise ``ValueError``.

    An ``Example`` stands for its ``.system``; the form needs two agents and an edge.
    """
    system = as_system(system)
    if system.N < 2:
        raise ValueError("Theorem 1 needs at least two agents (there are no relative states "
                         f"z_i = x_1 - x_(i+1) with N = {system.N})")
    if system.r < 1:
        raise ValueError("the graph has no edges, so there is no delay to certify")
    return system


__all__ = ["MARGIN_TOL", "VERIFY_RTOL", "Verification", "eigenvalue_check", "validate_mu",
           "validate_system", "validate_taubar"]
