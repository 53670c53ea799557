r"""The Bessel-Legendre hierarchy for constant delays, one per edge (``docs/hierarchy.md`` §3).

Seuret & Gouaisbaut, "Hierarchy of LMI conditions for the stability analysis of time-delay
systems", Systems & Control Letters 81 (2015) 1-7, generalised to the relative-state system
of Lemma 1, eq. (7), with one constant delay ``h_k`` per edge::

    z'(t) = A0 z(t) + sum_k A_k z(t - h_k),   A0 = I kron A,  A_k = -(Lbar_k kron BK).

Order ``N`` (``order``): ``N = 0`` is Jensen's inequality, ``N = 1`` Wirtinger's, and the
hierarchy is non-decreasing in ``N`` (proof in docs/hierarchy.md §3.4). The functional is

    V_N = zeta^T P zeta + sum_k int_{t-h_k}^t z^T S_k z
          + sum_k h_k int_{-h_k}^0 int_{t+s}^t z'^T R_k z',
    zeta = col(z(t), h_1 chi_{1,0}, .., h_1 chi_{1,N-1}, .., h_r chi_{r,N-1}),

with the Legendre moments ``chi_{k,i} = (1/h_k) int_{-h_k}^0 L_i(u) z(t+u) du`` (``L_i`` the
Legendre polynomial shifted to ``[-h_k, 0]``). With
``xi = col(z(t), z(t-h_1), .., z(t-h_r), chi_{1,0}, .., chi_{r,N-1})`` its derivative is bounded by
``xi^T Phi_N(h) xi`` (by the Bessel-Legendre inequality of the 2015 paper):

    Phi_N(h) = He(G(h)^T P H) + diag(sum_k S_k, -S_1, .., -S_r, 0) + sum_k h_k^2 F^T R_k F
               - sum_k sum_{j=0}^N (2j+1) E_{k,j}^T R_k E_{k,j},
    F xi = z'(t),  G(h) xi = zeta,  H xi = zeta',
    E_{k,j} xi = z(t) - (-1)^j z(t-h_k) - sum_{i<j} (2i+1)(1 - (-1)^{i+j}) chi_{k,i}.

What a feasible LMI certifies (``certify``):

``"segment"`` (default): ``P > 0, S_k > 0, R_k > 0, Phi_N(0) < 0`` and ``Phi_N(taubar) < 0``.
    ``Phi_N(h)`` is affine in ``h`` plus ``sum_k h_k^2 F^T R_k F >= 0``, hence matrix-convex, so
    the same matrices give ``Phi_N(a taubar) < 0`` for every ``0 <= a <= 1``: every *constant*
    delay vector on the segment from 0 to taubar is stable (``a = 0`` because ``Phi_N(0) < 0``
    makes ``A0 + sum_k A_k`` Hurwitz). Bisection along a ray through 0 is then exact.
``"box"``: the same with the ``2^r`` corners of the box ``0 <= h_k <= taubar_k``: every constant
    delay vector in the box.
``"point"``: ``Phi_N(taubar) < 0`` only, the condition of the 2015 paper's main theorem: the
    constant delay vector ``taubar`` itself, nothing about smaller delays.

Time-varying delays are not covered (the augmented state holds integrals over the fixed
windows ``[t - h_k, t]``; the delayed states at ``t - tau_k(t)`` never appear): ``mu != 0`` is
refused with a ``ValueError``. Use :mod:`lessonlib.hierarchy.wirtinger` for those.

This module writes the LMIs (:func:`model`) and checks a certificate with numpy
(:func:`verify`); :mod:`lessonlib.lmi` solves them: ``lmi.check(system, taubar, 0.0,
variant="legendre", order=N)``, ``lmi.max_delay``, ``lmi.region``.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import cvxpy as cp
import numpy as np
from numpy.polynomial import legendre as npleg
from numpy.typing import ArrayLike

from .._arrays import per_edge
from .._certify import Verification, eigenvalue_check, validate_taubar
from .._conic import LMIModel, margin_problem
from ..system import MultiAgentSystem
from ._model import (
    Certificate,
    Layout,
    check_arguments,
    check_order,
    embed,
    structured_matrix,
    symmetric,
)

FORM = "legendre"
CERTIFY = ("segment", "box", "point")
#: Highest order accepted (the LMI grows like (1 + r + r N) d; beyond this it is pointless).
MAX_ORDER = 12
ORDERS = (0, MAX_ORDER)


def check_certify(certify: str) -> None:
    """Raise ``ValueError`` unless ``certify`` is one of :data:`CERTIFY`."""
    if certify not in CERTIFY:
        raise ValueError(f"certify must be one of {CERTIFY}; got {certify!r}")


def constant_delays(system: MultiAgentSystem, mu: ArrayLike) -> np.ndarray:
    """Return ``mu`` (all zeros), or raise ``ValueError``: this form is for constant delays."""
    m = per_edge("mu", mu, system.r)
    if np.any(m != 0):
        raise ValueError(
            f"mu = {m.tolist()}: the Bessel-Legendre form of lessonlib certifies constant delays "
            "only (mu = 0 is how the API says so); time-varying delays are not supported by "
            "this form: use variant='wirtinger' (orders 0 and 1)")
    return m


def corners(r: int, certify: str, order: int = 1) -> list[tuple[int, ...]]:
    """Return the delay vectors at which Phi_N is imposed, as 0/1 multipliers of taubar.

    At order 0, ``Phi_0(h) = Phi_0(0) + sum_k h_k^2 F^T R_k F``, so ``Phi_0(taubar) < 0`` implies
    ``Phi_0(a taubar) < 0`` for every ``0 <= a <= 1`` (and every corner of the box): one LMI.
    """
    if certify == "point" or order == 0:
        return [(1,) * r]
    if certify == "segment":
        return [(0,) * r, (1,) * r]
    return list(itertools.product((0, 1), repeat=r))


def bessel_legendre_bounds(derivative: Callable[[np.ndarray], ArrayLike], h: float,
                           order: int, nodes: int = 64) -> tuple[float, np.ndarray]:
    r"""Return ``int_{-h}^0 |x'(u)|^2 du`` and its Bessel-Legendre lower bounds of order 0..N.

    The inequality of Seuret & Gouaisbaut (2015) (docs/hierarchy.md §3.2), with ``R = I``:

    .. math:: \int_{-h}^0 |\dot x(u)|^2\,du \ge \frac1h \sum_{j=0}^{N} (2j+1)\,|\Omega_j|^2,
              \qquad \Omega_j = \int_{-h}^0 L_j(u)\,\dot x(u)\,du,

    ``L_j(u) = P_j(1 + 2u/h)`` the Legendre polynomials on ``[-h, 0]``. Order 0 is Jensen's
    inequality (the paper's Lemma 2, eq. (1)), order 1 the Wirtinger-based one. The bounds
    increase with ``N`` (each adds a square) towards the integral (Parseval), and order ``N``
    is an equality when ``x'`` is a polynomial of degree at most ``N``. Integrals by
    Gauss-Legendre quadrature with ``nodes`` points (exact for polynomials of degree
    ``< 2 nodes``).

    Parameters
    ----------
    derivative : callable
        ``derivative(u)`` for an array ``u`` of times in ``[-h, 0]``: ``x'(u)``, one value per
        time (a scalar function) or shape ``(len(u), m)``.
    h : float
        The window length, ``> 0``.
    order : int
        The highest order ``N >= 0``.
    nodes : int
        Quadrature points.

    Returns
    -------
    integral, bounds : float, numpy.ndarray
        The integral and the ``N + 1`` bounds (order 0 first).

    Examples
    --------
    >>> integral, bounds = bessel_legendre_bounds(lambda u: 1 + 2 * u, 1.0, 2)
    >>> round(integral, 12), [round(float(b), 12) for b in bounds]
    (0.333333333333, [0.0, 0.333333333333, 0.333333333333])
    """
    N = check_order(order, ORDERS, FORM)
    if not (np.isfinite(h) and h > 0):
        raise ValueError(f"h must be a positive number; got {h!r}")
    s, weights = npleg.leggauss(int(nodes))
    u = (s - 1.0) * h / 2.0  # [-1, 1] -> [-h, 0]
    values = np.asarray(derivative(u), dtype=float)
    values = values.reshape(len(u), -1)
    w = weights * h / 2.0
    integral = float(np.sum(w[:, None] * values ** 2))
    terms = []
    for j in range(N + 1):
        Lj = npleg.legval(s, np.eye(N + 1)[j])  # P_j(1 + 2u/h) = P_j(s)
        omega = (w * Lj) @ values
        terms.append((2 * j + 1) * float(omega @ omega) / h)
    return integral, np.cumsum(terms)


def omega_coefficients(j: int) -> list[tuple[int, float]]:
    """Return ``(i, c)``, i < j: ``E_{k,j}`` holds ``-c chi_{k,i}``, c = (2i+1)(1-(-1)^(i+j))."""
    return [(i, float((2 * i + 1) * (1 - (-1) ** (i + j)))) for i in range(j)]


def moment_names(r: int, order: int) -> list[str]:
    """Return the names of the moments ``chi_{k,i}`` in ``xi``: ``chi1_0, .., chi2_0, ..``."""
    return [f"chi{k + 1}_{i}" for k in range(r) for i in range(order)]


def moment_signals(xi: Layout, r: int, order: int
                   ) -> tuple[list[list[np.ndarray]], np.ndarray, list[np.ndarray]]:
    """Return the selection matrices of the Bessel-Legendre functional on a layout of ``xi``.

    ``xi`` must hold the blocks ``z``, ``z_h1..z_hr`` and :func:`moment_names`. Returns

    * ``E[k][j]`` with ``E[k][j] xi = Omega_{k,j}``, ``j = 0..N``, where
      ``Omega_{k,j} = z - (-1)^j z(t - h_k) - sum_{i<j} c_ij chi_{k,i}`` (docs/hierarchy.md §3.1);
    * ``G0`` and ``G[k]``: ``zeta = (G0 + sum_k h_k G[k]) xi`` with
      ``zeta = col(z, h_1 chi_{1,0}, .., h_r chi_{r,N-1})``.

    Used by :func:`model` and by the synthesis LMIs of :mod:`lessonlib.design`.
    """
    d, N = xi.d, order
    E = [[xi.signal({"z": 1.0, f"z_h{k + 1}": -((-1) ** j),
                     **{f"chi{k + 1}_{i}": -c for i, c in omega_coefficients(j)}})
          for j in range(N + 1)] for k in range(r)]
    nzeta = 1 + r * N
    G0 = np.zeros((nzeta * d, xi.blocks * d))
    G0[:d] = xi.signal({"z": 1.0})
    G = []
    for k in range(r):
        Gk = np.zeros_like(G0)
        for i in range(N):
            a = (1 + k * N + i) * d
            Gk[a:a + d] = xi.signal({f"chi{k + 1}_{i}": 1.0})
        G.append(Gk)
    return E, G0, G


def functional_matrices(system: MultiAgentSystem, structure: str, order: int,
                        suffix: str = "") -> tuple[dict[str, cp.Variable], cp.Expression,
                                                   list[cp.Expression], list[cp.Expression]]:
    """Return the unknowns ``P, S_k, R_k`` of ``V_N`` by name, and their embeddings.

    ``P`` acts on ``zeta`` (``1 + r N`` blocks), ``S_k`` and ``R_k`` on ``z``; the names are
    ``P``, ``S1``, ``R1``, ... with ``suffix`` after the letter (``"bar"`` for the
    congruence-transformed unknowns of :mod:`lessonlib.design`).
    """
    r = system.r
    matrices = {}
    P, Pe = structured_matrix(f"P{suffix}", 1 + r * order, system, structure)
    matrices[P.name()] = P
    Se, Re = [], []
    for k in range(r):
        S, S_ = structured_matrix(f"S{suffix}{k + 1}", 1, system, structure)
        R, R_ = structured_matrix(f"R{suffix}{k + 1}", 1, system, structure)
        matrices[S.name()], matrices[R.name()] = S, R
        Se.append(S_)
        Re.append(R_)
    return matrices, Pe, Se, Re


# ------------------------------------------------------------------ the cvxpy model
def model(system: MultiAgentSystem, structure: str = "kron", order: int = 2,
          certify: str = "segment") -> LMIModel:
    """Write the order-``N`` Bessel-Legendre LMIs for ``system`` (module docstring) in cvxpy.

    Parameters
    ----------
    system : MultiAgentSystem
        Agents, gain and graph (N >= 2 agents, at least one edge).
    structure : {"kron", "full"}
        Every Lyapunov matrix block ``I_{N-1} kron X`` (with the agent-major permutation of the
        augmented state), or full symmetric matrices.
    order : int
        ``N >= 0`` (0 = Jensen, 1 = Wirtinger).
    certify : {"segment", "box", "point"}
        Which constant delays a feasible LMI certifies (module docstring).

    Returns
    -------
    LMIModel
        DPP problem with Parameters ``taubar`` and ``taubar_sq`` (its squares); its ``verify``
        is :func:`verify`.

    Examples
    --------
    >>> from lessonlib import examples
    >>> from lessonlib.hierarchy import legendre
    >>> m = legendre.model(examples.repaired().system, "kron", order=1)
    >>> m.problem.is_dpp(), m.lmi_sizes
    (True, (28, 28))
    """
    N = check_arguments(system, structure, order, ORDERS, FORM)
    check_certify(certify)
    r, rel = system.r, system.relative_system
    xi = Layout(["z", *(f"z_h{k + 1}" for k in range(r)), *moment_names(r, N)], rel.d)
    E, G0, G = moment_signals(xi, r, N)
    F = xi.signal({"z": rel.A0, **{f"z_h{k + 1}": rel.Ak[k] for k in range(r)}})  # F xi = z'
    H = np.vstack([F] + [E[k][i] for k in range(r) for i in range(N)])  # H xi = zeta'
    z = xi.signal({"z": 1.0})
    z_h = [xi.signal({f"z_h{k + 1}": 1.0}) for k in range(r)]

    matrices, Pe, Se, Re = functional_matrices(system, structure, N)
    tau = cp.Parameter(r, nonneg=True, name="taubar")
    tau_sq = cp.Parameter(r, nonneg=True, name="taubar_sq")

    # Phi_N(0): the part without h
    Phi0 = G0.T @ Pe @ H
    Phi0 = Phi0 + Phi0.T
    for k in range(r):
        Phi0 = Phi0 + z.T @ Se[k] @ z - z_h[k].T @ Se[k] @ z_h[k]
        for j in range(N + 1):
            Phi0 = Phi0 - (2 * j + 1) * (E[k][j].T @ Re[k] @ E[k][j])
    linear = []  # He(G_k^T P H), multiplied by h_k
    quadratic = []  # F^T R_k F, multiplied by h_k^2
    for k in range(r):
        M = G[k].T @ Pe @ H
        linear.append(M + M.T)
        quadratic.append(F.T @ Re[k] @ F)
    lmis = []
    for v in corners(r, certify, N):
        Phi = Phi0
        for k in range(r):
            if v[k]:
                Phi = Phi + tau[k] * linear[k] + tau_sq[k] * quadratic[k]
        lmis.append(symmetric(Phi))
    problem, t = margin_problem(list(matrices.values()), lmis)

    def values(taubar: np.ndarray, mu: np.ndarray) -> dict[str, np.ndarray]:
        constant_delays(system, mu)
        tb = validate_taubar(system, taubar)
        return {"taubar": tb, "taubar_sq": tb ** 2}

    def check(found, taubar: np.ndarray, mu: np.ndarray) -> Verification:
        return verify(system, found, taubar, mu, structure, N, certify)

    return LMIModel(problem, t, matrices, tuple(lmis), {"taubar": tau, "taubar_sq": tau_sq},
                    values, check, lambda found: Certificate(dict(found), FORM, structure, N,
                                                              certify), tuple(matrices))


# ------------------------------------------------------------------ numpy verification
def lmi_matrices(system: MultiAgentSystem, matrices: dict[str, np.ndarray], h: np.ndarray,
                 structure: str, order: int) -> np.ndarray:
    """numpy: ``Phi_N(h)`` for given matrices, assembled signal by signal.

    Independent of :func:`model`: the integration-by-parts coefficients of ``E_{k,j}`` come
    from numpy's Legendre-series derivative (``L_j' = (2/h) P_j'(s)``), the kron embedding from
    :func:`~lessonlib.hierarchy._model.embed`, and each term of ``Phi_N`` is the quadratic form
    of the signals it involves.
    """
    r, N = system.r, order
    rel = system.relative_system
    d = rel.d
    nxi = 1 + r + r * N
    z, zh = 0, [1 + k for k in range(r)]
    chi = [[1 + r + k * N + i for i in range(N)] for k in range(r)]

    def signal(*terms: tuple[int, np.ndarray | float]) -> np.ndarray:
        """Return the d x (nxi d) matrix of sum_b M_b xi_b."""
        out = np.zeros((d, nxi * d))
        for b, M in terms:
            out[:, b * d:(b + 1) * d] += M * np.eye(d) if np.isscalar(M) else M
        return out

    def moment_derivative(k: int, j: int) -> np.ndarray:
        """E_{k,j} xi = int L_j z' = z(t) - L_j(-h) z(t-h) - int L_j' z."""
        coef = np.zeros(j + 1)
        coef[j] = 1.0
        dcoef = 2.0 * npleg.legder(coef) if j > 0 else np.zeros(1)  # h L_j' in the L_i basis
        end = npleg.legval(-1.0, coef)  # L_j(-h) = P_j(-1)
        terms = [(z, 1.0), (zh[k], -end)]
        terms += [(chi[k][i], -float(dcoef[i])) for i in range(min(j, len(dcoef)))]
        return signal(*terms)

    P = embed(matrices["P"], 1 + r * N, system, structure)
    S = [embed(matrices[f"S{k + 1}"], 1, system, structure) for k in range(r)]
    R = [embed(matrices[f"R{k + 1}"], 1, system, structure) for k in range(r)]
    zdot = signal((z, rel.A0), *[(zh[k], rel.Ak[k]) for k in range(r)])
    zeta = np.vstack([signal((z, 1.0))] + [signal((chi[k][i], float(h[k])))
                                           for k in range(r) for i in range(N)])
    zeta_dot = np.vstack([zdot] + [moment_derivative(k, i) for k in range(r) for i in range(N)])
    M = zeta.T @ P @ zeta_dot
    Phi = M + M.T
    for k in range(r):
        Phi += signal((z, 1.0)).T @ S[k] @ signal((z, 1.0))
        Phi -= signal((zh[k], 1.0)).T @ S[k] @ signal((zh[k], 1.0))
        Phi += h[k] ** 2 * zdot.T @ R[k] @ zdot
        for j in range(N + 1):
            Ej = moment_derivative(k, j)
            Phi -= (2 * j + 1) * Ej.T @ R[k] @ Ej
    return (Phi + Phi.T) / 2


def verify(system: MultiAgentSystem, matrices: dict[str, np.ndarray], taubar: ArrayLike,
           mu: ArrayLike = 0.0, structure: str = "kron", order: int = 2,
           certify: str = "segment") -> Verification:
    """Check a certificate with numpy eigenvalues of ``Phi_N`` at every corner (module docstring).

    Examples
    --------
    A certificate the engine found passes; the same matrices with ``S_1`` negated do not:

    >>> from lessonlib import examples, lmi
    >>> from lessonlib.hierarchy import legendre
    >>> s = examples.repaired().system
    >>> found = lmi.check(s, 0.2, 0.0, "legendre", "full", order=1).certificate.matrices()
    >>> tampered = found | {"S1": -found["S1"]}
    >>> [legendre.verify(s, m, 0.2, 0.0, "full", 1).passed for m in (found, tampered)]
    [True, False]
    """
    N = check_arguments(system, structure, order, ORDERS, FORM)
    check_certify(certify)
    constant_delays(system, mu)
    tb = validate_taubar(system, taubar)
    r = system.r
    lyap = [embed(matrices["P"], 1 + r * N, system, structure)]
    lyap += [embed(matrices[f"{X}{k + 1}"], 1, system, structure) for X in "SR" for k in range(r)]
    lmis = [lmi_matrices(system, matrices, np.array(v) * tb, structure, N)
            for v in corners(r, certify, N)]
    return eigenvalue_check(lyap, lmis)


__all__ = ["CERTIFY", "FORM", "MAX_ORDER", "ORDERS", "bessel_legendre_bounds", "check_certify",
           "constant_delays",
           "corners", "functional_matrices", "lmi_matrices", "model", "moment_names",
           "moment_signals", "omega_coefficients", "verify"]
