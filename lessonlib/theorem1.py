r"""Theorem 1: the LMI of eqs. (8)-(12), written in cvxpy block by block, and checked in numpy.

``Sigma(t) = col(z(t), z(t - tau_1(t)), z(t - taubar_1), ..., z(t - tau_r(t)), z(t - taubar_r))``:
the paper's block 1 is ``z(t)``, block ``2k`` is ``z(t - tau_k(t))`` and block ``2k+1`` is
``z(t - taubar_k)``; 0-based, edge ``k = 0..r-1`` has blocks ``2k+1`` and ``2k+2``. As printed
(``variant="paper"``)::

    Pi_11        = I kron [A^T P + P A + sum_k (Q_k - R_k)]                    eq. (12)
    Pi_{1,2k}    = I kron R_k - Lbar_k kron PBK
    Pi_{2k,2k}   = I kron (-(1 - mu_k) Q_k - 2 R_k - sum_{j<k} S_jk - sum_{j>k} S_kj)
    Pi_{2k,2k+1} = I kron R_k,   Pi_{2k+1,2k+1} = -I kron R_k,   Pi_{2k,2j} = I kron S_kj
    xi    = [I kron A, -Lbar_1 kron BK, 0, ..., -Lbar_r kron BK, 0]             eq. (10)
    Gamma = I kron (sum_k taubar_k^2 R_k + sum_{k<j} (taubar_k - taubar_j)^2 S_kj)   eq. (9)
    LMI (8):  [[Pi, xi^T Gamma], [Gamma xi, -Gamma]] < 0.

``variant="sound"`` applies Lemma 2 to V_4 as it stands (``docs/errata.md`` E6): the S_kj
terms couple ``z(t - taubar_k)`` and ``z(t - taubar_j)`` (blocks 2k+1 and 2j+1) instead.
``structure="full"`` replaces every ``I kron X`` by a full symmetric ``(N-1)n x (N-1)n``
matrix (every step of the proof stays valid).

By the Schur complement (``Gamma > 0``) (8) is equivalent to ``Pi + xi^T Gamma xi < 0``, eq.
(20): an LMI too, one block row smaller and meaningful at ``taubar = 0`` (where (8)
degenerates); :mod:`lessonlib.lmi` solves it (lesson 04: both certify the same bounds).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
from numpy.typing import ArrayLike

from ._certificate import Verification, eigenvalue_check
from ._validate import as_system, integer, per_edge, real_array
from .system import MultiAgentSystem

VARIANTS = ("paper", "sound")
STRUCTURES = ("kron", "full")
FORMS = tuple((v, s) for v in VARIANTS for s in STRUCTURES)
"""Every form of Theorem 1, ``(variant, structure)``."""


def pairs(r: int) -> list[tuple[int, int]]:
    """Return the 0-based pairs ``(k, j)``, ``k < j``, of the matrices ``S_kj``.

    Examples
    --------
    >>> pairs(3)  # S_12, S_13, S_23
    [(0, 1), (0, 2), (1, 2)]
    """
    r = integer("r (the number of edges)", r, minimum=0)
    return [(k, j) for k in range(r) for j in range(k + 1, r)]


def checked(system: MultiAgentSystem, variant: str, structure: str) -> MultiAgentSystem:
    """Return the system after checking Theorem 1 can be posed for it with these names.

    Examples
    --------
    >>> from lessonlib import examples
    >>> checked(examples.paper(), "sound", "dense")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: structure must be one of ('kron', 'full'); got 'dense'
    """
    system = as_system(system)
    if not isinstance(variant, str) or variant not in VARIANTS:
        raise ValueError(f"variant must be one of {VARIANTS}; got {variant!r}")
    if not isinstance(structure, str) or structure not in STRUCTURES:
        raise ValueError(f"structure must be one of {STRUCTURES}; got {structure!r}")
    if system.N < 2 or system.r < 1:
        raise ValueError(f"Theorem 1 needs two agents and an edge; got N = {system.N}, "
                         f"r = {system.r}")
    return system


@dataclass
class Theorem1LMI:
    """Theorem 1's LMI for one system, in cvxpy: the unknowns, the blocks, the parameters.

    ``schur`` is LMI (8) and ``compact`` is ``Pi + xi^T Gamma xi`` (eq. (20)); both must be
    negative definite. The bounds enter through the parameters ``taubar_sq``
    (``taubar_k^2``) and ``gap_sq`` (the r x r matrix of ``(taubar_k - taubar_j)^2``) and
    ``mu`` (:meth:`set_bounds`): cvxpy re-solves without compiling only for affine
    parameters, hence the squares.

    Examples
    --------
    >>> from lessonlib import examples
    >>> lmi = model(examples.repaired())
    >>> lmi.set_bounds([0.2, 0.1, 0.1], [0.7, 0.8, 0.9])
    >>> lmi.gap_sq.value[0].round(3).tolist(), lmi.compact.shape, lmi.schur.shape
    ([0.0, 0.01, 0.01], (28, 28), (32, 32))
    """

    variables: dict[str, cp.Variable]
    Pi: cp.Expression
    xi: np.ndarray
    Gamma: cp.Expression
    schur: cp.Expression
    compact: cp.Expression
    taubar_sq: cp.Parameter
    gap_sq: cp.Parameter
    mu: cp.Parameter

    def set_bounds(self, taubar: np.ndarray, mu: np.ndarray) -> None:
        """Set the parameters for the delay bounds ``taubar`` and rate bounds ``mu``."""
        taubar = np.asarray(taubar, dtype=float)
        self.taubar_sq.value = taubar ** 2
        self.gap_sq.value = np.subtract.outer(taubar, taubar) ** 2
        self.mu.value = np.asarray(mu, dtype=float)


def model(system: MultiAgentSystem, variant: str = "sound", structure: str = "kron"
          ) -> Theorem1LMI:
    """Write Theorem 1's LMI, eqs. (8)-(12), in cvxpy in the paper's blocks (lesson 04).

    Examples
    --------
    >>> from lessonlib import examples
    >>> sorted(model(examples.repaired(), "sound", "full").variables)[:3]
    ['P', 'Q1', 'Q2']
    """
    system = checked(system, variant, structure)         # a clear error for a wrong name
    r, N, n = system.r, system.N, system.n
    d = (N - 1) * n                                      # the size of z(t)
    size = n if structure == "kron" else d               # each matrix is I kron X, or full

    def unknown(name):                                   # a symmetric matrix variable
        return cp.Variable((size, size), symmetric=True, name=name)

    def I(X):                                            # I_{N-1} kron X (X itself if full)
        return cp.kron(np.eye(N - 1), X) if structure == "kron" else X

    P = unknown("P")
    Q = [unknown(f"Q{k + 1}") for k in range(r)]
    R = [unknown(f"R{k + 1}") for k in range(r)]
    S = {(k, j): unknown(f"S{k + 1}{j + 1}") for k, j in pairs(r)}
    taubar_sq = cp.Parameter(r, nonneg=True, name="taubar_sq")    # taubar_k^2
    gap_sq = cp.Parameter((r, r), nonneg=True, name="gap_sq")     # (taubar_k - taubar_j)^2
    mu = cp.Parameter(r, nonneg=True, name="mu")

    A0, Ak = system.relative_system.A0, system.relative_system.Ak  # eq. (7)
    # the blocks of Sigma: 0 is z(t); 2k+1 is z(t - tau_k(t)); 2k+2 is z(t - taubar_k)
    Pi = [[np.zeros((d, d))] * (2 * r + 1) for _ in range(2 * r + 1)]

    def add(p, q, X):                                    # Pi is symmetric: X and X^T
        Pi[p][q] = Pi[p][q] + X
        if p != q:
            Pi[q][p] = Pi[q][p] + X.T

    add(0, 0, A0.T @ I(P) + I(P) @ A0 + sum(I(Q[k]) - I(R[k]) for k in range(r)))   # Pi_11
    for k in range(r):
        tau, bar = 2 * k + 1, 2 * k + 2
        add(0, tau, I(R[k]) + I(P) @ Ak[k])         # Pi_{1,2k} = I kron R_k - Lbar_k kron PBK
        add(tau, tau, -(1 - mu[k]) * I(Q[k]) - 2 * I(R[k]))                       # Pi_{2k,2k}
        add(tau, bar, I(R[k]))                                                  # Pi_{2k,2k+1}
        add(bar, bar, -I(R[k]))                                               # Pi_{2k+1,2k+1}
    for (k, j), X in S.items():           # Jensen on V_4: as printed (eq. (18)), or as it stands
        p, q = (2 * k + 1, 2 * j + 1) if variant == "paper" else (2 * k + 2, 2 * j + 2)
        add(p, p, -I(X))
        add(q, q, -I(X))
        add(p, q, I(X))
    Pi = cp.bmat(Pi)                                                          # eqs. (11)-(12)
    xi = np.hstack([A0, *(np.hstack([Ak[k], np.zeros((d, d))]) for k in range(r))])  # eq. (10)
    Gamma = (sum(taubar_sq[k] * I(R[k]) for k in range(r))
             + sum(gap_sq[k, j] * I(X) for (k, j), X in S.items()))                   # eq. (9)
    schur = cp.bmat([[Pi, xi.T @ Gamma], [Gamma @ xi, -Gamma]])                       # LMI (8)
    compact = Pi + xi.T @ Gamma @ xi                                                 # eq. (20)
    variables = {X.name(): X for X in (P, *Q, *R, *S.values())}
    return Theorem1LMI(variables, Pi, xi, Gamma, schur, compact, taubar_sq, gap_sq, mu)


# ------------------------------------------------------------------ the numpy transcription
@dataclass(frozen=True)
class Blocks:
    """Theorem 1's matrices for given Lyapunov-Krasovskii matrices, dense (numpy).

    ``Pi`` (eqs. (11)-(12)), ``xi`` (eq. (10)), ``Gamma`` (eq. (9)), ``schur`` (LMI (8)) and
    ``compact = Pi + xi^T Gamma xi`` (eq. (20)); ``d = (N-1)n`` is the block size.

    Examples
    --------
    >>> import numpy as np
    >>> from lessonlib import examples, lmi
    >>> ex = examples.repaired()
    >>> b = blocks(ex, lmi.check(ex, 0.1, ex.mu).certificate, 0.1, ex.mu)
    >>> b.xi.shape, bool(np.allclose(b.compact, b.Pi + b.xi.T @ b.Gamma @ b.xi))
    ((4, 28), True)
    """

    Pi: np.ndarray
    xi: np.ndarray
    Gamma: np.ndarray
    schur: np.ndarray
    compact: np.ndarray
    d: int


def block_labels(r: int) -> list[str]:
    """Names of the blocks of Sigma: ``z(t)``, ``z(t-τ1(t))``, ``z(t-τ̄1)``, ...

    Examples
    --------
    >>> block_labels(1)
    ['z(t)', 'z(t-τ1(t))', 'z(t-τ̄1)']
    """
    r = integer("r (the number of edges)", r, minimum=0)
    return ["z(t)", *(b for k in range(1, r + 1) for b in (f"z(t-τ{k}(t))", f"z(t-τ̄{k})"))]


def _certificate_matrices(system: MultiAgentSystem, matrices: Mapping[str, ArrayLike]
                         ) -> dict[str, np.ndarray]:
    """``P, Q1.., R1.., S12..`` checked (symmetric, all of side n or (N-1)n), as ``I kron X``."""
    r, n, copies = system.r, system.n, system.N - 1
    if not isinstance(matrices, Mapping):
        raise ValueError("the certificate must map names to matrices (as lmi.check(...)"
                         f".certificate); got {type(matrices).__name__}")
    names = ["P", *(f"{L}{k + 1}" for L in "QR" for k in range(r)),
             *(f"S{k + 1}{j + 1}" for k, j in pairs(r))]
    if set(matrices) != set(names):
        raise ValueError(f"a certificate of Theorem 1 for r = {r} edges holds {names}; got "
                         f"{sorted(matrices)}")
    out, sides = {}, set()
    for name in names:
        X = real_array(f"certificate matrix {name}", matrices[name])
        if X.shape not in ((n, n), (copies * n, copies * n)):
            raise ValueError(f"certificate matrix {name} must be {n} x {n} (I kron X) or "
                             f"{copies * n} x {copies * n} (full); got shape {X.shape}")
        if np.abs(X - X.T).max() > 1e-11 * max(1, np.abs(X).max()):
            raise ValueError(f"certificate matrix {name} must be symmetric")
        out[name] = np.kron(np.eye(copies), X) if X.shape == (n, n) else X
        sides.add(X.shape)
    if len(sides) > 1:
        raise ValueError("certificate matrices mix the kron and full structures")
    return out


def blocks(system: MultiAgentSystem, matrices: Mapping[str, ArrayLike], taubar: ArrayLike,
           mu: ArrayLike, variant: str = "sound") -> Blocks:
    """Assemble Theorem 1's matrices densely in numpy, independently of :func:`model`.

    ``matrices`` are ``P, Q1.., R1.., S12..`` (as returned by :func:`lessonlib.lmi.check`);
    ``taubar`` and ``mu`` one bound per edge (or one for all). This is what verifies every
    answer of the solver.

    Examples
    --------
    >>> import numpy as np
    >>> from lessonlib import examples, lmi
    >>> ex = examples.repaired()
    >>> found = lmi.check(ex, 0.1, ex.mu).certificate
    >>> b = blocks(ex.system, found, 0.1, ex.mu)
    >>> b.d, b.Pi.shape, b.schur.shape, bool(np.linalg.eigvalsh(b.compact).max() < 0)
    (4, (28, 28), (32, 32), True)
    """
    system = checked(system, variant, "full")   # the variant named, before any algebra
    X = _certificate_matrices(system, matrices)
    r, d = system.r, (system.N - 1) * system.n
    taubar = per_edge("taubar", taubar, r)
    mu = per_edge("mu", mu, r, below=1.0)
    A0, Ak = system.relative_system.A0, system.relative_system.Ak
    Pi = np.zeros(((2 * r + 1) * d,) * 2)

    def at(p: int, q: int) -> tuple[slice, slice]:
        return slice(p * d, (p + 1) * d), slice(q * d, (q + 1) * d)

    P, Q, R = X["P"], [X[f"Q{k + 1}"] for k in range(r)], [X[f"R{k + 1}"] for k in range(r)]
    Pi[at(0, 0)] = A0.T @ P + P @ A0 + sum(Q[k] - R[k] for k in range(r))
    for k in range(r):
        tau, bar = 2 * k + 1, 2 * k + 2
        Pi[at(0, tau)] = R[k] + P @ Ak[k]
        Pi[at(tau, tau)] = -(1 - mu[k]) * Q[k] - 2 * R[k]
        Pi[at(tau, bar)] = R[k]
        Pi[at(bar, bar)] = -R[k]
    for k, j in pairs(r):
        S = X[f"S{k + 1}{j + 1}"]
        p, q = (2 * k + 1, 2 * j + 1) if variant == "paper" else (2 * k + 2, 2 * j + 2)
        Pi[at(p, p)] -= S
        Pi[at(q, q)] -= S
        Pi[at(p, q)] = S
    Pi = np.triu(Pi) + np.triu(Pi, 1).T                   # the paper lists the upper triangle
    xi = np.hstack([A0, *(np.hstack([Ak[k], np.zeros((d, d))]) for k in range(r))])
    with np.errstate(over="ignore", invalid="ignore"):
        Gamma = (sum(taubar[k] ** 2 * R[k] for k in range(r)) + np.zeros((d, d))
                 + sum((taubar[k] - taubar[j]) ** 2 * X[f"S{k + 1}{j + 1}"] for k, j in pairs(r)))
    if not np.all(np.isfinite(Gamma)):
        raise ValueError(f"taubar = {taubar.tolist()} is too large: Gamma (eq. (9)) overflows")
    schur = np.block([[Pi, xi.T @ Gamma], [Gamma @ xi, -Gamma]])
    return Blocks(Pi, xi, Gamma, schur, Pi + xi.T @ Gamma @ xi, d)


def verify(system: MultiAgentSystem, matrices: Mapping[str, ArrayLike], taubar: ArrayLike,
           mu: ArrayLike, variant: str = "sound") -> Verification:
    """Check a certificate with numpy: every matrix > 0 and ``Pi + xi^T Gamma xi < 0``.

    Examples
    --------
    >>> from lessonlib import examples, lmi
    >>> ex = examples.repaired()
    >>> verify(ex.system, lmi.check(ex, 0.1, ex.mu).certificate, 0.1, ex.mu).passed
    True
    >>> verify(ex.system, lmi.check(ex, 0.1, ex.mu).certificate, 0.3, ex.mu).passed
    False
    """
    b = blocks(system, matrices, taubar, mu, variant)
    return eigenvalue_check(list(matrices.values()), [b.compact])
