r"""Time-varying delays per edge: Jensen or Wirtinger, reciprocally convex (docs/hierarchy.md §2).

The relative-state system of Lemma 1, eq. (7), with one time-varying delay per edge,

    z'(t) = A0 z(t) + sum_k A_k z(t - tau_k(t)),  0 <= tau_k(t) <= h_k,  tau_k'(t) <= mu_k < 1,

and the functional (Seuret & Gouaisbaut, Automatica 49(9), 2013, Section 5, one delay per edge)

    V = zeta^T P zeta + sum_k int_{t-tau_k(t)}^t z^T Q_k z + sum_k int_{t-h_k}^t z^T S_k z
        + sum_k h_k int_{-h_k}^0 int_{t+s}^t z'^T R_k z',
    zeta = col(z(t), int_{t-h_1}^t z, .., int_{t-h_r}^t z)     (order 1; zeta = z(t) for order 0).

The integral ``h_k int_{t-h_k}^t z'^T R_k z'`` is split at ``t - tau_k(t)``; each piece is bounded
by the Wirtinger-based integral inequality (order 1; Seuret & Gouaisbaut 2013) or
Jensen's (order 0), and the two pieces are recombined without the factors
``h_k / tau_k`` and ``h_k / (h_k - tau_k)`` by the reciprocally convex combination of Park, Ko
& Jeong (Automatica 47(1), 2011): with ``[[Rt_k, X_k], [X_k^T, Rt_k]] >= 0``,
``Rt_k = diag(R_k, 3 R_k)``,

    -h_k int z'^T R_k z' <= -[eta_a; eta_b]^T [[Rt_k, X_k], [X_k^T, Rt_k]] [eta_a; eta_b],
    eta_a = [z - z_tau; z + z_tau - 2 nu_a],   eta_b = [z_tau - z_h; z_tau + z_h - 2 nu_b],

``z_tau = z(t - tau_k)``, ``z_h = z(t - h_k)``, ``nu_a``, ``nu_b`` the averages of z over
``[t - tau_k, t]`` and ``[t - h_k, t - tau_k]``. With

    xi = col(z, z_tau_1..z_tau_r, z_h_1..z_h_r, nu_a_1, nu_b_1, .., nu_a_r, nu_b_r)

the derivative is ``xi^T Phi(tau) xi`` with ``Phi`` affine in ``tau = (tau_1(t), .., tau_r(t))``
(only through ``zeta = G(tau) xi``, ``int_{t-h_k}^t z = tau_k nu_a + (h_k - tau_k) nu_b``).
Hence ``Phi < 0`` on the box follows from ``Phi < 0`` at its ``2^r`` corners: that is the
LMI set solved here (``2^r`` LMIs of side ``(1 + 4r) d``). At order 0 ``zeta = z`` does not
depend on tau: one LMI of side ``(1 + 2r) d`` (Jensen with reciprocal convexity, per edge).

A feasible LMI certifies every delay with ``0 <= tau_k(t) <= taubar_k`` and
``tau_k'(t) <= mu_k`` (no lower bound on the rate is used); with ``mu = 0`` that includes every
constant delay vector in the box.

This module writes the LMIs (:func:`model`) and checks a certificate with numpy
(:func:`verify`); :mod:`lessonlib.lmi` solves them: ``lmi.check(system, taubar, mu,
variant="wirtinger", order=N)``, ``lmi.max_delay``, ``lmi.region``.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping

import cvxpy as cp
import numpy as np
from numpy.typing import ArrayLike

from .._certify import Verification, eigenvalue_check, validate_mu, validate_taubar
from .._conic import LMIModel, margin_problem
from ..system import MultiAgentSystem
from ._model import (
    Certificate,
    Layout,
    check_arguments,
    embed,
    structured_matrix,
    symmetric,
)

FORM = "wirtinger"
ORDERS = (0, 1)


def corners(r: int, order: int) -> list[tuple[int, ...]]:
    """Return the corners ``tau_k in {0, taubar_k}`` (as 0/1) at which Phi is imposed."""
    if order == 0:  # Phi does not depend on tau
        return [(1,) * r]
    return list(itertools.product((0, 1), repeat=r))


def signal_names(r: int, order: int) -> list[str]:
    """Return the blocks of ``xi`` (module docstring): ``z``, ``z_tau1``, .., ``nu_b<r>``."""
    names = ["z", *(f"z_tau{k + 1}" for k in range(r)), *(f"z_h{k + 1}" for k in range(r))]
    if order == 1:
        names += [f"nu_{side}{k + 1}" for k in range(r) for side in "ab"]
    return names


# ------------------------------------------------------------------ the cvxpy model
def model(system: MultiAgentSystem, structure: str = "kron", order: int = 1) -> LMIModel:
    """Write the LMIs of the module docstring for ``system`` in cvxpy.

    Parameters
    ----------
    system : MultiAgentSystem
        Agents, gain and graph (N >= 2 agents, at least one edge).
    structure : {"kron", "full"}
        ``I_{N-1} kron X`` blocks (agent-major permutation of xi) or full matrices.
    order : {0, 1}
        0: Jensen with reciprocal convexity, 1: Wirtinger with reciprocal convexity.

    Returns
    -------
    LMIModel
        DPP problem with Parameters ``taubar``, ``taubar_sq`` and ``mu``; its ``verify`` is
        :func:`verify`.

    Examples
    --------
    >>> from lessonlib import examples
    >>> from lessonlib.hierarchy import wirtinger
    >>> m = wirtinger.model(examples.repaired().system, "kron", order=1)
    >>> m.problem.is_dpp(), m.lmi_sizes
    (True, (52, 52, 52, 52, 52, 52, 52, 52))
    """
    N = check_arguments(system, structure, order, ORDERS, FORM)
    r, rel = system.r, system.relative_system
    d = rel.d
    xi = Layout(signal_names(r, N), d)
    nzeta = 1 + r * N

    def sig(name: str) -> np.ndarray:
        return xi.signal({name: 1.0})

    z = sig("z")
    z_tau = [sig(f"z_tau{k + 1}") for k in range(r)]
    z_h = [sig(f"z_h{k + 1}") for k in range(r)]
    F = xi.signal({"z": rel.A0, **{f"z_tau{k + 1}": rel.Ak[k] for k in range(r)}})  # F xi = z'
    H = np.vstack([F] + [z - z_h[k] for k in range(r)] if N == 1 else [F])  # H xi = zeta'
    # Gamma_k xi = [eta_a; eta_b] (Wirtinger) or [z - z_tau; z_tau - z_h] (Jensen)
    Gamma = []
    for k in range(r):
        parts = [z - z_tau[k]]
        if N == 1:
            parts += [z + z_tau[k] - 2 * sig(f"nu_a{k + 1}")]
        parts += [z_tau[k] - z_h[k]]
        if N == 1:
            parts += [z_tau[k] + z_h[k] - 2 * sig(f"nu_b{k + 1}")]
        Gamma.append(np.vstack(parts))
    G0 = np.zeros((nzeta * d, xi.blocks * d))
    G0[:d] = z

    def G_k(k: int, at_top: int) -> np.ndarray:
        """zeta_{1+k} = h_k nu_a (tau_k = h_k) or h_k nu_b (tau_k = 0), per unit h_k."""
        out = np.zeros((nzeta * d, xi.blocks * d))
        out[(1 + k) * d:(2 + k) * d] = sig(f"nu_{'a' if at_top else 'b'}{k + 1}")
        return out

    matrices, lyapunov = {}, []
    P, Pe = structured_matrix("P", nzeta, system, structure)
    matrices["P"] = P
    Qe, Se, Re, rcc = [], [], [], []
    for k in range(r):
        for name, store in (("Q", Qe), ("S", Se), ("R", Re)):
            X, Xe = structured_matrix(f"{name}{k + 1}", 1, system, structure)
            matrices[f"{name}{k + 1}"] = X
            store.append(Xe)
    lyapunov = list(matrices)
    for k in range(r):
        X, Xe = structured_matrix(f"X{k + 1}", 1 + N, system, structure, symmetric=False)
        matrices[f"X{k + 1}"] = X
        Rt = Re[k] if N == 0 else cp.bmat([[Re[k], np.zeros((d, d))],
                                           [np.zeros((d, d)), 3 * Re[k]]])
        rcc.append(cp.bmat([[Rt, Xe], [Xe.T, Rt]]))
    tau = cp.Parameter(r, nonneg=True, name="taubar")
    tau_sq = cp.Parameter(r, nonneg=True, name="taubar_sq")
    mu = cp.Parameter(r, nonneg=True, name="mu")

    base = G0.T @ Pe @ H
    base = base + base.T
    for k in range(r):
        base = base + z.T @ (Qe[k] + Se[k]) @ z - z_h[k].T @ Se[k] @ z_h[k]
        base = base - z_tau[k].T @ Qe[k] @ z_tau[k] + mu[k] * (z_tau[k].T @ Qe[k] @ z_tau[k])
        base = base + tau_sq[k] * (F.T @ Re[k] @ F) - Gamma[k].T @ symmetric(rcc[k]) @ Gamma[k]
    lmis = []
    for v in corners(r, N):
        Phi = base
        if N == 1:
            for k in range(r):
                M = G_k(k, v[k]).T @ Pe @ H
                Phi = Phi + tau[k] * (M + M.T)
        lmis.append(symmetric(Phi))
    # the reciprocally convex matrices get the margin too (>= t I): a constraint left at >= 0
    # sits on its boundary and fails the numpy check by rounding
    problem, t = margin_problem([matrices[name] for name in lyapunov],
                                lmis + [-symmetric(M) for M in rcc])

    def values(taubar: np.ndarray, mu_: np.ndarray) -> dict[str, np.ndarray]:
        tb = validate_taubar(system, taubar)
        return {"taubar": tb, "taubar_sq": tb ** 2, "mu": validate_mu(system, mu_)}

    def check(found: Mapping[str, np.ndarray], taubar: np.ndarray, mu_: np.ndarray
              ) -> Verification:
        return verify(system, found, taubar, mu_, structure, N)

    return LMIModel(problem, t, matrices, tuple(lmis),
                    {"taubar": tau, "taubar_sq": tau_sq, "mu": mu}, values, check,
                    lambda found: Certificate(dict(found), FORM, structure, N), tuple(lyapunov))


# ------------------------------------------------------------------ numpy verification
def blocks_of_xi(r: int, order: int) -> dict[str, list[int]]:
    """Return the positions of the signals of ``xi`` by name, for the numpy side (0-based)."""
    out = {"z": [0], "z_tau": [1 + k for k in range(r)], "z_h": [1 + r + k for k in range(r)]}
    if order == 1:
        out["nu_a"] = [1 + 2 * r + 2 * k for k in range(r)]
        out["nu_b"] = [2 + 2 * r + 2 * k for k in range(r)]
    return out


def lmi_matrices(system: MultiAgentSystem, matrices: dict[str, np.ndarray], taubar: np.ndarray,
                 mu: np.ndarray, structure: str, order: int) -> list[np.ndarray]:
    """numpy: ``Phi`` at every corner of the box, assembled from the quadratic forms of V'.

    Independent of :func:`model`: the derivative of each term of V is written as the quadratic
    form of the signals it involves (dicts of named signals), the kron embedding comes from
    :func:`~lessonlib.hierarchy._model.embed`.
    """
    r, N = system.r, order
    rel = system.relative_system
    d = rel.d
    at = blocks_of_xi(r, N)
    nxi = 1 + 2 * r + 2 * r * N

    def sig(name: str, k: int = 0) -> np.ndarray:
        out = np.zeros((d, nxi * d))
        b = at[name][k] if name != "z" else 0
        out[:, b * d:(b + 1) * d] = np.eye(d)
        return out

    def quad(left: np.ndarray, X: np.ndarray, right: np.ndarray | None = None) -> np.ndarray:
        right = left if right is None else right
        return left.T @ X @ right

    P = embed(matrices["P"], 1 + r * N, system, structure)
    Q = [embed(matrices[f"Q{k + 1}"], 1, system, structure) for k in range(r)]
    S = [embed(matrices[f"S{k + 1}"], 1, system, structure) for k in range(r)]
    R = [embed(matrices[f"R{k + 1}"], 1, system, structure) for k in range(r)]
    X = [embed(matrices[f"X{k + 1}"], 1 + N, system, structure) for k in range(r)]
    zdot = rel.A0 @ sig("z") + sum(rel.Ak[k] @ sig("z_tau", k) for k in range(r))
    out = []
    for v in corners(r, N):
        tau = np.array(v, dtype=float) * taubar
        zeta = [sig("z")]
        zeta_dot = [zdot]
        if N == 1:
            for k in range(r):
                zeta.append(tau[k] * sig("nu_a", k) + (taubar[k] - tau[k]) * sig("nu_b", k))
                zeta_dot.append(sig("z") - sig("z_h", k))
        Phi = quad(np.vstack(zeta), P, np.vstack(zeta_dot))
        Phi = Phi + Phi.T
        for k in range(r):
            Phi += quad(sig("z"), Q[k] + S[k]) - (1 - mu[k]) * quad(sig("z_tau", k), Q[k])
            Phi -= quad(sig("z_h", k), S[k])
            Phi += taubar[k] ** 2 * quad(zdot, R[k])
            if N == 1:
                w0a = sig("z") - sig("z_tau", k)
                w1a = sig("z") + sig("z_tau", k) - 2 * sig("nu_a", k)
                w0b = sig("z_tau", k) - sig("z_h", k)
                w1b = sig("z_tau", k) + sig("z_h", k) - 2 * sig("nu_b", k)
                a, b = [w0a, w1a], [w0b, w1b]
                weights = [1.0, 3.0]
            else:
                a, b = [sig("z") - sig("z_tau", k)], [sig("z_tau", k) - sig("z_h", k)]
                weights = [1.0]
            for w, wa, wb in zip(weights, a, b, strict=True):
                Phi -= w * (quad(wa, R[k]) + quad(wb, R[k]))
            cross = quad(np.vstack(a), X[k], np.vstack(b))
            Phi -= cross + cross.T
        out.append((Phi + Phi.T) / 2)
    return out


def rcc_matrices(system: MultiAgentSystem, matrices: dict[str, np.ndarray], structure: str,
                 order: int) -> list[np.ndarray]:
    """numpy: ``[[Rt_k, X_k], [X_k^T, Rt_k]]`` for every edge (must be >= 0)."""
    out = []
    for k in range(system.r):
        R = embed(matrices[f"R{k + 1}"], 1, system, structure)
        Rt = np.kron(np.diag([1.0, 3.0][:order + 1]), R)
        X = embed(matrices[f"X{k + 1}"], 1 + order, system, structure)
        out.append(np.block([[Rt, X], [X.T, Rt]]))
    return out


def verify(system: MultiAgentSystem, matrices: dict[str, np.ndarray], taubar: ArrayLike,
           mu: ArrayLike, structure: str = "kron", order: int = 1) -> Verification:
    """Check a certificate with numpy eigenvalues: Lyapunov matrices, corner LMIs, RCC matrices.

    Examples
    --------
    >>> from lessonlib import examples, lmi
    >>> from lessonlib.hierarchy import wirtinger
    >>> s = examples.repaired().system
    >>> res = lmi.check(s, 0.1, 0.0, "wirtinger", "kron", order=0)
    >>> wirtinger.verify(s, res.certificate.matrices(), 0.1, 0.0, "kron", 0).passed
    True
    >>> wirtinger.verify(s, res.certificate.matrices(), 0.3, 0.0, "kron", 0).passed
    False
    """
    N = check_arguments(system, structure, order, ORDERS, FORM)
    tb, m = validate_taubar(system, taubar), validate_mu(system, mu)
    names = ["P"] + [f"{X}{k + 1}" for X in "QSR" for k in range(system.r)]
    lyap = [embed(matrices[name], 1 + system.r * N if name == "P" else 1, system, structure)
            for name in names]
    return eigenvalue_check(lyap, lmi_matrices(system, matrices, tb, m, structure, N),
                            rcc_matrices(system, matrices, structure, N))


__all__ = [
    "FORM",
    "ORDERS",
    "blocks_of_xi",
    "corners",
    "lmi_matrices",
    "model",
    "rcc_matrices",
    "signal_names",
    "verify",
]
