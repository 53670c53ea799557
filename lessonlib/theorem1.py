"""Theorem 1's matrices, assembled densely from the printed formulas (for display and checks).

Sigma(t) = col(z(t), z(t - tau_1(t)), z(t - taubar_1), ..., z(t - tau_r(t)), z(t - taubar_r)):
the paper's block 1 is z(t), block 2k is z(t - tau_k(t)) and block 2k+1 is z(t - taubar_k).
In 0-based Python indexing (edge k = 0..r-1) these are blocks 0, 2k+1 and 2k+2.

As printed (``variant="paper"``), eqs. (10), (11) and the block formulas below them:

    Pi_11       = I kron [A^T P + P A + sum_k (Q_k - R_k)]
    Pi_{1,2k}   = I kron R_k - Lbar_k kron P B K
    Pi_{2k,2k}  = I kron (-(1 - mu_k) Q_k - 2 R_k - sum_{j<k} S_jk - sum_{j>k} S_kj)
    Pi_{2k,2k+1} = I kron R_k,   Pi_{2k+1,2k+1} = -I kron R_k,   Pi_{2k,2j} = I kron S_kj (k < j)
    xi          = [I kron A, -Lbar_1 kron BK, 0, ..., -Lbar_r kron BK, 0]
    Gamma       = I kron (sum_k taubar_k^2 R_k + sum_{k<j} (taubar_k - taubar_j)^2 S_kj)
    LMI (8):  [[Pi, xi^T Gamma], [Gamma xi, -Gamma]] < 0.

``variant="sound"`` applies Lemma 2 (Jensen) to V_4 as it stands (``docs/errata.md``
E6): the S_kj terms then couple z(t - taubar_k) and z(t - taubar_j),

    Pi_{2k,2k}     = I kron (-(1 - mu_k) Q_k - 2 R_k)
    Pi_{2k+1,2k+1} = I kron (-R_k - sum_{j<k} S_jk - sum_{j>k} S_kj),
    Pi_{2k+1,2j+1} = I kron S_kj,

and xi, Gamma are unchanged. That bound holds for any ordering of the taubar's.

``structure="kron"`` is the printed form (every matrix is ``I_{N-1} kron X`` with X of size n);
``structure="full"`` replaces each ``I kron X`` by a full symmetric (N-1)n x (N-1)n matrix and
``Lbar_k kron PBK`` by ``P (Lbar_k kron BK)``, ``A^T P + P A`` by ``A0^T P + P A0`` with
``A0 = I kron A`` (``docs/theory.md``, "The kron and full structures"): every step of the
proof stays valid.

By the Schur complement, since Gamma > 0 as soon as one taubar_k > 0, the LMI is equivalent to
the compact form ``Pi + xi^T Gamma xi < 0`` (the inequality the proof derives before the Schur
step); :mod:`lessonlib.lmi` solves the compact form, which stays well scaled as taubar -> 0.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np
from numpy.typing import ArrayLike

from ._arrays import as_system, integer, per_edge
from ._certify import VERIFY_RTOL, Verification, validate_mu, validate_taubar
from ._conic import LMIModel, margin_problem
from .system import MultiAgentSystem

VARIANTS = ("paper", "sound")
STRUCTURES = ("kron", "full")
FORMS = tuple((v, s) for v in VARIANTS for s in STRUCTURES)
"""Every form of Theorem 1, ``(variant, structure)``."""


def check_options(variant: str, structure: str) -> None:
    """Raise ``ValueError`` unless ``variant`` and ``structure`` are known names.

    Examples
    --------
    >>> check_options("sound", "full")
    >>> check_options("paper", "dense")
    Traceback (most recent call last):
    ...
    ValueError: structure must be one of ('kron', 'full'); got 'dense'
    """
    if not isinstance(variant, str) or variant not in VARIANTS:
        raise ValueError(f"variant must be one of {VARIANTS}; got {variant!r}")
    if not isinstance(structure, str) or structure not in STRUCTURES:
        raise ValueError(f"structure must be one of {STRUCTURES}; got {structure!r}")


def pairs(r: int) -> list[tuple[int, int]]:
    """Return the 0-based pairs ``(k, j)``, ``k < j``, of the S_kj matrices in the paper's order.

    Examples
    --------
    The paper's example has ``r = 3`` edges, so ``S_12``, ``S_13`` and ``S_23``:

    >>> pairs(3)
    [(0, 1), (0, 2), (1, 2)]
    """
    r = integer("r (the number of edges)", r, minimum=0)
    return [(k, j) for k in range(r) for j in range(k + 1, r)]


def block_labels(r: int) -> list[str]:
    """Names of the blocks of Sigma, in order: z(t), z(t - tau_1(t)), z(t - taubar_1), ...

    Examples
    --------
    ``2r + 1`` blocks: the paper's block 1, then blocks ``2k`` and ``2k + 1`` for each edge:

    >>> block_labels(2)
    ['z(t)', 'z(t-τ1(t))', 'z(t-τ̄1)', 'z(t-τ2(t))', 'z(t-τ̄2)']
    """
    labels = ["z(t)"]
    for k in range(1, r + 1):
        labels += [f"z(t-τ{k}(t))", f"z(t-τ̄{k})"]
    return labels


@dataclass(frozen=True)
class Certificate:
    """The Lyapunov-Krasovskii matrices of Theorem 1.

    ``P``, ``Q[k]``, ``R[k]`` and ``S[(k, j)]`` (0-based ``k < j``) are n x n for the kron
    structure and (N-1)n x (N-1)n for the full structure.

    Examples
    --------
    Identity matrices for the paper's three edges (a candidate, not a certificate):

    >>> import numpy as np
    >>> eye = np.eye(2)
    >>> cert = Certificate(eye, (eye,) * 3, (eye,) * 3, {kj: eye for kj in pairs(3)})
    >>> list(cert.matrices())
    ['P', 'Q1', 'Q2', 'Q3', 'R1', 'R2', 'R3', 'S12', 'S13', 'S23']
    """

    P: np.ndarray
    Q: tuple[np.ndarray, ...]
    R: tuple[np.ndarray, ...]
    S: Mapping[tuple[int, int], np.ndarray] = field(default_factory=dict)
    structure: str = "kron"

    def matrices(self) -> dict[str, np.ndarray]:
        """All matrices by name: ``P``, ``Q1``.., ``R1``.., ``S12``.. (1-based, as in the paper)."""
        out = {"P": self.P}
        out |= {f"Q{k + 1}": Q for k, Q in enumerate(self.Q)}
        out |= {f"R{k + 1}": R for k, R in enumerate(self.R)}
        out |= {f"S{k + 1}{j + 1}": S for (k, j), S in self.S.items()}
        return out


@dataclass(frozen=True)
class Blocks:
    """The numeric matrices of Theorem 1 for given Lyapunov-Krasovskii matrices.

    Attributes
    ----------
    Pi, xi, Gamma : numpy.ndarray
        As in eqs. (11), (10) and Gamma's definition; shapes ``(2r+1)d``,
        ``d x (2r+1)d`` and ``d x d`` with ``d = (N-1)n``.
    M : numpy.ndarray
        The LMI of eq. (8), ``[[Pi, xi^T Gamma], [Gamma xi, -Gamma]]``.
    compact : numpy.ndarray
        ``Pi + xi^T Gamma xi``, negative definite exactly when ``M`` is (for Gamma > 0).
    labels : list of str
        Names of the blocks of Sigma (``block_labels``), then ``"Gamma"`` for M's last block.
    d : int
        Block size ``(N-1)n``.

    Examples
    --------
    The shapes for the paper's example (``N = 3``, ``n = 2``, ``r = 3``: ``d = 4``), with
    the certificate the sound LMI finds at ``taubar = 0.1``:

    >>> import numpy as np
    >>> from lessonlib import examples, lmi
    >>> ex = examples.repaired()
    >>> cert = lmi.check(ex.system, 0.1, ex.mu, "sound").certificate
    >>> b = blocks(ex.system, cert, 0.1, ex.mu, "sound")
    >>> b.d, b.Pi.shape, b.xi.shape, b.Gamma.shape, b.M.shape
    (4, (28, 28), (4, 28), (4, 4), (32, 32))
    >>> bool(np.linalg.eigvalsh(b.compact).max() < 0), bool(np.linalg.eigvalsh(b.M).max() < 0)
    (True, True)
    """

    Pi: np.ndarray
    xi: np.ndarray
    Gamma: np.ndarray
    M: np.ndarray
    compact: np.ndarray
    labels: list[str]
    d: int


#: A certificate matrix may differ from its transpose by this much, relative to its largest
#: entry (rounding in the solver's output), before it is refused as not symmetric.
SYMMETRY_RTOL = 1e-11


def check_certificate(system: MultiAgentSystem, certificate: Certificate) -> Certificate:
    """Return ``certificate`` after checking it fits ``system``, or raise ``ValueError``.

    Checked: it is a :class:`Certificate` of a known structure, with one ``Q_k`` and one
    ``R_k`` per edge and one ``S_kj`` per pair ``k < j``, every matrix of the structure's
    size (``n`` for kron, ``(N-1) n`` for full), finite and symmetric up to
    :data:`SYMMETRY_RTOL` of its largest entry.

    Examples
    --------
    >>> import numpy as np, lessonlib as ll
    >>> s = ll.examples.repaired().system
    >>> eye = np.eye(2)
    >>> cert = Certificate(eye, (eye,) * 3, (eye,) * 3, {kj: eye for kj in pairs(3)})
    >>> check_certificate(s, cert) is cert
    True
    """
    system = as_system(system)
    if not isinstance(certificate, Certificate):
        raise ValueError(f"certificate must be a lessonlib.theorem1.Certificate; got "
                         f"{type(certificate).__name__}")
    if certificate.structure not in STRUCTURES:
        raise ValueError(f"certificate structure must be one of {STRUCTURES}; got "
                         f"{certificate.structure!r}")
    r = system.r
    if len(certificate.Q) != r or len(certificate.R) != r:
        raise ValueError(f"certificate needs one Q_k and one R_k per edge (r = {r}); got "
                         f"{len(certificate.Q)} Q and {len(certificate.R)} R")
    if set(certificate.S) != set(pairs(r)):
        raise ValueError(f"certificate needs one S_kj per pair k < j (0-based keys "
                         f"{pairs(r)[:3]}...); got keys {sorted(certificate.S)[:3]}")
    size = system.n if certificate.structure == "kron" else (system.N - 1) * system.n
    for name, X in certificate.matrices().items():
        arr = np.asarray(X)
        if arr.shape != (size, size):
            raise ValueError(f"certificate matrix {name} must have shape ({size}, {size}) for the "
                             f"{certificate.structure} structure; got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"certificate matrix {name} must be finite; it contains NaN or inf")
        scale = max(1.0, float(np.abs(arr).max()))
        if np.abs(arr - arr.T).max() > SYMMETRY_RTOL * scale:
            raise ValueError(f"certificate matrix {name} is not symmetric (max |{name} - "
                             f"{name}^T| = {np.abs(arr - arr.T).max():.3g})")
    return certificate


def _embed(X: np.ndarray, copies: int, structure: str) -> np.ndarray:
    return np.kron(np.eye(copies), X) if structure == "kron" else np.asarray(X)


def xi_matrix(system: MultiAgentSystem) -> np.ndarray:
    """``xi = [I kron A, -Lbar_1 kron BK, 0, ..., -Lbar_r kron BK, 0]``, eq. (10).

    Examples
    --------
    ``xi Sigma`` is the right-hand side of eq. (7): the ``z(t - taubar_k)`` columns are zero.

    >>> import numpy as np
    >>> from lessonlib import examples
    >>> s = examples.repaired().system
    >>> xi = xi_matrix(s)
    >>> xi.shape
    (4, 28)
    >>> bool(np.array_equal(xi[:, 4:8], s.relative_system.Ak[0])), bool(np.all(xi[:, 8:12] == 0))
    (True, True)
    """
    rel = as_system(system).relative_system
    d = rel.d
    cols = [rel.A0]
    for Ak in rel.Ak:
        cols += [Ak, np.zeros((d, d))]
    return np.hstack(cols)


def blocks(
    system: MultiAgentSystem, certificate: Certificate, taubar: Sequence[float],
    mu: Sequence[float], variant: str = "paper",
) -> Blocks:
    """Assemble Pi, xi, Gamma and the LMI of Theorem 1 densely for given matrices.

    This is an independent numpy transcription of the printed formulas (module docstring);
    :mod:`lessonlib.lmi` uses it to verify every certificate the solver returns.
    ``taubar`` and ``mu`` are one bound per edge, or a scalar for every edge (as in
    ``lmi.check``); the certificate is checked first (:func:`check_certificate`).

    Examples
    --------
    Identity matrices do not certify the paper's bounds (``Pi + xi^T Gamma xi`` has a
    positive eigenvalue), but every block has the shape of eqs. (8) to (12):

    >>> import numpy as np
    >>> from lessonlib import examples
    >>> ex = examples.repaired()
    >>> eye = np.eye(2)
    >>> cert = Certificate(eye, (eye,) * 3, (eye,) * 3, {kj: eye for kj in pairs(3)})
    >>> b = blocks(ex.system, cert, ex.claimed_taubar, ex.mu)
    >>> b.Pi.shape, b.M.shape, b.labels[-1], bool(np.allclose(b.Pi, b.Pi.T))
    ((28, 28), (32, 32), 'Gamma', True)
    >>> bool(np.linalg.eigvalsh(b.compact).max() > 0)
    True
    """
    system = as_system(system)
    certificate = check_certificate(system, certificate)
    check_options(variant, certificate.structure)
    r, N = system.r, system.N
    taubar = per_edge("taubar", taubar, r)
    mu = per_edge("mu", mu, r)
    if np.any(taubar < 0):
        raise ValueError(f"taubar must be >= 0; got {taubar.tolist()}")
    if np.any((mu < 0) | (mu >= 1)):
        raise ValueError(f"mu must lie in [0, 1) (Theorem 1 needs mu_k < 1); got {mu.tolist()}")
    c = N - 1
    d = c * system.n
    st = certificate.structure
    P = _embed(certificate.P, c, st)
    Q = [_embed(X, c, st) for X in certificate.Q]
    R = [_embed(X, c, st) for X in certificate.R]
    S = {kj: _embed(X, c, st) for kj, X in certificate.S.items()}
    rel = system.relative_system
    A0 = rel.A0
    size = (2 * r + 1) * d
    Pi = np.zeros((size, size))

    def blk(p: int, q: int) -> tuple[slice, slice]:
        return slice(p * d, (p + 1) * d), slice(q * d, (q + 1) * d)

    def tau_blk(k: int) -> int:  # paper block 2k (1-based k)
        return 2 * k + 1

    def bar_blk(k: int) -> int:  # paper block 2k+1
        return 2 * k + 2

    Pi[blk(0, 0)] = A0.T @ P + P @ A0 + sum(Q[k] - R[k] for k in range(r))  # Pi_11
    for k in range(r):
        a, b = tau_blk(k), bar_blk(k)
        Pi[blk(0, a)] = R[k] + P @ rel.Ak[k]  # Pi_{1,2k} = I kron R_k - Lbar_k kron PBK
        Pi[blk(a, a)] = -(1 - mu[k]) * Q[k] - 2 * R[k]  # Pi_{2k,2k} before the S sums
        Pi[blk(a, b)] = R[k]  # Pi_{2k,2k+1}
        Pi[blk(b, b)] = -R[k]  # Pi_{2k+1,2k+1}
    for (k, j), Skj in S.items():
        if variant == "paper":  # Jensen on z(t - tau_j(t)), z(t - tau_k(t)): eq. (18)
            p, q = tau_blk(k), tau_blk(j)
        else:  # Jensen on z(t - taubar_j), z(t - taubar_k): V4 as it stands
            p, q = bar_blk(k), bar_blk(j)
        Pi[blk(p, p)] -= Skj
        Pi[blk(q, q)] -= Skj
        Pi[blk(p, q)] = Skj
    Pi = np.triu(Pi) + np.triu(Pi, 1).T  # the printed matrix lists the upper triangle; * = sym.
    xi = xi_matrix(system)
    with np.errstate(over="ignore", invalid="ignore"):
        Gamma = sum((taubar[k] ** 2) * R[k] for k in range(r))
        Gamma = Gamma + sum(((taubar[k] - taubar[j]) ** 2) * X for (k, j), X in S.items())
    Gamma = np.asarray(Gamma) if np.ndim(Gamma) else np.zeros((d, d))
    if not np.all(np.isfinite(Gamma)):
        raise ValueError(f"taubar = {taubar.tolist()} is too large: Gamma = sum_k taubar_k^2 R_k "
                         "+ ... (eq. (9)) overflows double precision")
    top = np.hstack([Pi, xi.T @ Gamma])
    bottom = np.hstack([Gamma @ xi, -Gamma])
    M = np.vstack([top, bottom])
    compact = Pi + xi.T @ Gamma @ xi
    return Blocks(Pi, xi, Gamma, M, compact, [*block_labels(r), "Gamma"], d)


def gamma_hat(system: MultiAgentSystem, certificate: Certificate,
              weights: np.ndarray) -> np.ndarray:
    """``I kron (sum_k w_k^2 R_k + sum_{k<j} (w_k - w_j)^2 S_kj)``: Gamma with ``taubar = w``.

    With ``w = taubar / max_k taubar_k`` this is ``Gamma / alpha^2``, ``alpha = max taubar``,
    the form whose entries stay of order 1 however small the bounds are.

    Examples
    --------
    >>> import numpy as np, lessonlib as ll
    >>> s = ll.examples.repaired().system
    >>> eye = np.eye(2)
    >>> cert = Certificate(eye, (eye,) * 3, (eye,) * 3, {kj: eye for kj in pairs(3)})
    >>> float(gamma_hat(s, cert, np.array([1.0, 0.5, 0.5]))[0, 0])  # 1 + 2 (1/4) + (1/2)^2 * 2
    2.0
    """
    c, st = system.N - 1, certificate.structure
    out = sum(w ** 2 * _embed(R, c, st) for w, R in zip(weights, certificate.R, strict=True))
    out = out + sum((weights[k] - weights[j]) ** 2 * _embed(S, c, st)
                    for (k, j), S in certificate.S.items())
    d = c * system.n
    return np.asarray(out) if np.ndim(out) else np.zeros((d, d))


def verify(system: MultiAgentSystem, certificate: Certificate, taubar: ArrayLike,
           mu: ArrayLike, variant: str = "paper") -> Verification:
    """Check a certificate with numpy eigenvalues of the dense matrices of :func:`blocks`.

    Passed when every matrix is positive definite, ``Pi + xi^T Gamma xi`` is negative
    definite and Gamma positive definite (when some ``taubar_k > 0``), each by the margin of
    :func:`lessonlib._certify.eigenvalue_check`. This is the independent check the engine
    (:mod:`lessonlib.lmi`) applies to every answer of :func:`model`.

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> result = ll.lmi.check(ex.system, 0.1, ex.mu)
    >>> verify(ex.system, result.certificate, 0.1, ex.mu).passed
    True
    """
    system = as_system(system)
    tb = validate_taubar(system, taubar)
    m = validate_mu(system, mu)
    certificate = check_certificate(system, certificate)
    mats = [(X + X.T) / 2 for X in certificate.matrices().values()]
    B = blocks(system, certificate, tb, m, variant)
    min_var = min(float(np.linalg.eigvalsh(X).min()) for X in mats)
    max_compact = float(np.linalg.eigvalsh(B.compact).max())
    max_lmi = float(np.linalg.eigvalsh(B.M).max())
    scale = max(1.0, float(np.abs(B.compact).max()), max(float(np.abs(X).max()) for X in mats))
    tol = VERIFY_RTOL * scale
    alpha = float(np.max(tb))
    if alpha > 0:
        # Gamma > 0 is checked on Gamma / alpha^2 (the weights (taubar_k / alpha)^2 stay of
        # order 1): taubar^2 underflows to 0 below about 1e-162, and Gamma itself with it
        hat = gamma_hat(system, certificate, tb / alpha)
        hat_min = float(np.linalg.eigvalsh(hat).min())
        gamma_ok = hat_min > tol
        min_gamma = hat_min * alpha ** 2
    else:
        gamma_ok, min_gamma = True, float(np.linalg.eigvalsh(B.Gamma).min())
    passed = min_var > tol and max_compact < -tol and gamma_ok
    return Verification(passed, min_var, max_compact, max_lmi, min_gamma, tol)


def certificate_from(matrices: Mapping[str, np.ndarray], r: int,
                     structure: str = "kron") -> Certificate:
    """Package matrices named ``P``, ``Q1``.., ``R1``.., ``S12``.. as a :class:`Certificate`.

    Examples
    --------
    The inverse of :meth:`Certificate.matrices`:

    >>> import numpy as np
    >>> eye = np.eye(2)
    >>> names = ["P", "Q1", "Q2", "R1", "R2", "S12"]
    >>> cert = certificate_from({name: eye for name in names}, r=2)
    >>> len(cert.Q), sorted(cert.S), list(cert.matrices()) == names
    (2, [(0, 1)], True)
    """
    return Certificate(matrices["P"], tuple(matrices[f"Q{k + 1}"] for k in range(r)),
                       tuple(matrices[f"R{k + 1}"] for k in range(r)),
                       {(k, j): matrices[f"S{k + 1}{j + 1}"] for k, j in pairs(r)}, structure)


# ----------------------------------------------------------------- the LMI in cvxpy
def model(system: MultiAgentSystem, variant: str = "paper", structure: str = "kron",
          reduce: bool = True) -> LMIModel:
    r"""Theorem 1's LMI, eq. (8), written in cvxpy in the paper's block notation.

    This is the one formulation :mod:`lessonlib.lmi` solves (compiled once, then re-solved
    for every ``taubar`` and ``mu``); :func:`blocks` is the independent numpy transcription
    that verifies what the solver returns.

    Two exact rewritings keep it well posed and small, neither changing which bounds are
    certified:

    * the congruence ``D = diag(I, I / alpha)``, ``alpha = max_k taubar_k``, gives
      ``D M D = [[Pi, alpha xi^T Gammahat], [alpha Gammahat xi, -Gammahat]]`` with
      ``Gammahat = Gamma / alpha^2``, whose last block does not vanish as taubar -> 0
      (at taubar = 0 it poses ``Pi < 0``, the condition the Schur complement stands for);
    * in the paper variant the ``z(t - taubar_k)`` block rows hold only ``-R_k`` on the
      diagonal and ``R_k`` against ``z(t - tau_k(t))``, so with ``R_k > 0`` their Schur
      complement adds ``R_k R_k^{-1} R_k = R_k`` to ``Pi_{2k,2k}``: those ``r`` block rows
      are dropped (about 3x faster; ``benchmarks/lmi.py``). In the sound variant the
      ``S_kj`` terms couple them, so they stay.

    Parameters
    ----------
    system : MultiAgentSystem
        The agents, gain and graph (``N >= 2``, at least one edge).
    variant : {"paper", "sound"}
        The LMI as printed, or with Lemma 2 applied to ``V_4`` as it stands.
    structure : {"kron", "full"}
        ``I kron X`` as printed, or full symmetric ``(N-1)n x (N-1)n`` matrices.
    reduce : bool
        Drop the ``z(t - taubar_k)`` rows of the paper variant by their exact Schur
        complement (default); ``False`` keeps every block of the printed LMI.

    Returns
    -------
    LMIModel
        The margin problem, its unknowns ``P, Q1.., R1.., S12..`` and its parameters:
        ``gamma`` (``(taubar_k / alpha)^2`` and ``((taubar_k - taubar_j) / alpha)^2``),
        ``gamma_xi`` (``alpha`` times those) and ``mu``.

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> m = model(ex.system)
    >>> sorted(m.matrices)[:4], m.problem.is_dpp()
    (['P', 'Q1', 'Q2', 'Q3'], True)
    """
    system = as_system(system)
    check_options(variant, structure)
    r, copies, n = system.r, system.N - 1, system.n
    d = copies * n
    size = n if structure == "kron" else d

    def unknown(name: str) -> cp.Variable:
        return cp.Variable((size, size), symmetric=True, name=name)

    def I_kron(X: cp.Variable) -> cp.Expression:  # I_{N-1} kron X, or X itself when full
        return cp.kron(np.eye(copies), X) if structure == "kron" else X

    P = unknown("P")
    Q = [unknown(f"Q{k + 1}") for k in range(r)]
    R = [unknown(f"R{k + 1}") for k in range(r)]
    S = {(k, j): unknown(f"S{k + 1}{j + 1}") for k, j in pairs(r)}
    gamma = cp.Parameter(r + len(S), nonneg=True, name="gamma")
    gamma_xi = cp.Parameter(r + len(S), nonneg=True, name="gamma_xi")
    mu = cp.Parameter(r, nonneg=True, name="mu")

    A0, Ak = system.relative_system.A0, system.relative_system.Ak  # eq. (7)
    IP, IQ, IR = I_kron(P), [I_kron(X) for X in Q], [I_kron(X) for X in R]
    IS = {kj: I_kron(X) for kj, X in S.items()}
    # The blocks of Sigma (eq. (20)): z(t), then z(t - tau_k(t)) and z(t - taubar_k) per edge.
    z, tau, bar = "z", [f"tau{k}" for k in range(r)], [f"bar{k}" for k in range(r)]
    Pi: dict[tuple[str, str], cp.Expression] = {}  # upper triangle of eq. (11), by block
    Pi[z, z] = A0.T @ IP + IP @ A0 + sum(IQ[k] - IR[k] for k in range(r))  # Pi_11, eq. (12)
    for k in range(r):
        Pi[z, tau[k]] = IR[k] + IP @ Ak[k]  # Pi_{1,2k} = I kron R_k - Lbar_k kron PBK
        Pi[tau[k], tau[k]] = -(1 - mu[k]) * IQ[k] - 2 * IR[k]  # Pi_{2k,2k}, before the S_kj
        Pi[tau[k], bar[k]] = IR[k]  # Pi_{2k,2k+1}
        Pi[bar[k], bar[k]] = -IR[k]  # Pi_{2k+1,2k+1}: Lemma 3 with -Y (eq. (19))
    for (k, j), X in IS.items():  # Jensen on the V_4 integrals: eq. (18), or V_4 as it stands
        p, q = (tau[k], tau[j]) if variant == "paper" else (bar[k], bar[j])
        Pi[p, p] = Pi[p, p] - X
        Pi[q, q] = Pi[q, q] - X
        Pi[p, q] = X
    order = [z, *(b for k in range(r) for b in (tau[k], bar[k]))]
    reduced = reduce and variant == "paper"
    if reduced:  # the exact Schur complement of the z(t - taubar_k) rows
        for k in range(r):
            Pi[tau[k], tau[k]] = Pi[tau[k], tau[k]] + IR[k]
        order = [z, *tau]
    rows = [[_block(Pi, a, b, d) for b in order] for a in order]
    # xi (eq. (10)) restricted to the kept blocks: the z(t - taubar_k) columns are zero
    xi = np.hstack([A0, *(Ak[k] for k in range(r))]) if reduced else xi_matrix(system)
    weighted = [*IR, *IS.values()]  # Gamma = I kron (sum taubar_k^2 R_k + ...), eq. (9)
    gamma_hat = sum(gamma[i] * X for i, X in enumerate(weighted))
    xi_gamma = sum(gamma_xi[i] * (xi.T @ X) for i, X in enumerate(weighted))
    M = cp.bmat([[cp.bmat(rows), xi_gamma], [xi_gamma.T, -gamma_hat]])  # D M D, eq. (8)
    matrices = {X.name(): X for X in (P, *Q, *R, *S.values())}
    problem, margin = margin_problem(list(matrices.values()), [M])
    parameters = {"gamma": gamma, "gamma_xi": gamma_xi, "mu": mu}

    def check(found: Mapping[str, np.ndarray], taubar: np.ndarray, mu_: np.ndarray
              ) -> Verification:  # the independent numpy transcription, blocks()
        return verify(system, certificate_from(found, r, structure), taubar, mu_, variant)

    return LMIModel(problem, margin, matrices, (M,), parameters,
                    lambda taubar, mu_: _parameter_values(taubar, mu_, r), check,
                    lambda found: certificate_from(found, r, structure), tuple(matrices))


def _block(Pi: Mapping[tuple[str, str], cp.Expression], a: str, b: str, d: int):
    """Block ``(a, b)`` of the symmetric Pi from its upper triangle (zero where not listed)."""
    if (a, b) in Pi:
        return Pi[a, b]
    if (b, a) in Pi:
        return Pi[b, a].T
    return np.zeros((d, d))


def _parameter_values(taubar: np.ndarray, mu: np.ndarray, r: int) -> dict[str, np.ndarray]:
    """``gamma``, ``gamma_xi`` and ``mu`` of :func:`model` for the bounds ``taubar``, ``mu``."""
    alpha = float(np.max(taubar))
    if alpha > 0:
        weights = np.array([(taubar[k] / alpha) ** 2 for k in range(r)]
                           + [((taubar[k] - taubar[j]) / alpha) ** 2 for k, j in pairs(r)])
    else:  # taubar = 0: D M D = diag(Pi, -sum_k R_k), i.e. Pi < 0
        weights = np.array([1.0] * r + [0.0] * len(pairs(r)))
    return {"gamma": weights, "gamma_xi": alpha * weights, "mu": np.asarray(mu, dtype=float)}
