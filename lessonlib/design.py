r"""A consensus gain designed for delay: the largest certified bound over K (docs/hierarchy.md §4).

The analysis LMIs of :mod:`lessonlib.hierarchy.legendre` are bilinear in the gain ``K`` and the
Lyapunov matrices (``P A_k`` with ``A_k = -(Lbar_k kron BK)``). The descriptor method of
E. Fridman and U. Shaked, "An improved stabilization method for linear time-delay systems",
IEEE Trans. Autom. Control 47(11):1931-1937, 2002, removes the product:

1. Add to ``V'`` the zero term ``2 (z^T P2^T + z'^T P3^T)(-z' + A0 z + sum_k A_k z(t - h_k))``
   and keep ``z'`` as a block of the augmented vector, so that the system matrices appear only
   in this term and every other term of ``Phi_N`` involves identity blocks only.
2. Restrict ``P3 = eps P2`` (``eps > 0`` a scalar found by a line search) and
   ``P2^{-1} = Xbar = I_{N-1} kron X``; apply the congruence ``diag(Xbar, .., Xbar)``. The other
   matrices become ``Pbar = diag(Xbar)^T P diag(Xbar)``, ``Sbar_k``, ``Rbar_k`` (new variables,
   positive definite iff the old ones are), and the descriptor term becomes
   ``He((e_z + eps e_z')^T (-Xbar e_z' + (I kron A X) e_z - sum_k (Lbar_k kron B W) e_{h_k}))``
   with ``W = K X``: linear in ``(Pbar, Sbar, Rbar, X, W)``.
3. For each ``eps`` of a grid, bisect on the delay scale; keep the best; ``K = W X^{-1}``.

The designed gain is then re-checked from scratch by the ordinary analysis form
(:func:`lessonlib.lmi.max_delay` with ``variant="legendre"`` and ``K``), which is at least as
good as the design LMI (the descriptor term with ``P3 = eps P2`` is a restriction of the
analysis), and the exact constant-delay limit along the same ray comes from
:mod:`lessonlib.exact.spectrum`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
from numpy.typing import ArrayLike

from . import lmi
from ._certify import MARGIN_TOL
from ._conic import Compiled, margin_problem
from .exact import spectrum
from .exact.crossings import uniform_delay_margin
from .hierarchy import legendre
from .hierarchy._model import Layout, check_order, check_structure, symmetric
from .system import MultiAgentSystem

#: The default line search on the descriptor scalar eps (P3 = eps P2, as in Fridman & Shaked).
EPSILONS = (0.05, 0.1, 0.2, 0.4, 0.7, 1.0, 1.5, 2.5)


@dataclass(frozen=True)
class DesignResult:
    """A gain designed for delay and what it achieves.

    Attributes
    ----------
    K : numpy.ndarray
        The designed consensus gain (m x n), lessonlib's sign convention.
    system : MultiAgentSystem
        The agents and graph with this gain.
    certified : float
        The largest ``alpha`` with ``taubar = alpha d`` certified by the ordinary check of the
        chosen form for the new system (re-checked from scratch). The re-check searches up to
        ``2 alpha_max``; that value means "certified at least up to it".
    exact : float
        The exact constant-delay limit along the same ray
        (:func:`lessonlib.exact.spectrum.delay_margin`; for the uniform ray
        :func:`lessonlib.exact.crossings.uniform_delay_margin`).
    design_bound : float
        The bound the design LMI itself certified (at most ``certified``).
    decay_rate : float
        The delay-free decay rate imposed (``sigma``).
    epsilon : float
        The descriptor scalar of the best design.
    variant, structure : str
    order : int
    """

    K: np.ndarray
    system: MultiAgentSystem
    certified: float
    exact: float
    design_bound: float
    epsilon: float
    decay_rate: float
    variant: str
    structure: str
    order: int


def design_model(system: MultiAgentSystem, structure: str, order: int, certify: str
                 ) -> tuple[cp.Problem, cp.Variable, dict[str, cp.Parameter], cp.Variable,
                            cp.Variable]:
    """Build the descriptor synthesis LMIs (module docstring) as a DPP cvxpy problem.

    Returns ``(problem, margin, parameters, X, W)``; parameters ``taubar``, ``taubar_sq``,
    ``eps``, ``decay_rate`` and ``eps_decay_rate``. The gain of ``system`` is not used (only
    A, B and the graph). The Legendre signals ``E_{k,j}``, ``G0``, ``G_k`` are those of the
    analysis (:func:`lessonlib.hierarchy.legendre.moment_signals`) on a layout of ``xi``
    with the extra block ``z'(t)``.
    """
    r, N, n = system.r, order, system.n
    copies = system.N - 1
    d = copies * n
    Lbar = system.reduced_laplacians
    # xi = col(z, z', z(t - h_1), .., z(t - h_r), chi_{k,i}); zeta = col(z, h_k chi_{k,i})
    xi = Layout(["z", "zdot", *(f"z_h{k + 1}" for k in range(r)),
                 *legendre.moment_names(r, N)], d)
    E, G0, Gk = legendre.moment_signals(xi, r, N)
    e_z, e_dz = xi.signal({"z": 1.0}), xi.signal({"zdot": 1.0})
    e_h = [xi.signal({f"z_h{k + 1}": 1.0}) for k in range(r)]
    H = np.vstack([e_dz] + [E[k][i] for k in range(r) for i in range(N)])
    lyap, Pe, Se, Re = legendre.functional_matrices(system, structure, N, suffix="bar")
    X = cp.Variable((n, n), name="X")  # P2^{-1} = I kron X, not symmetric
    W = cp.Variable((system.m, n), name="W")  # W = K X
    Xbar = cp.kron(np.eye(copies), X) if copies > 1 else X
    AX = cp.kron(np.eye(copies), system.A @ X) if copies > 1 else system.A @ X
    BW = system.B @ W
    tau = cp.Parameter(r, nonneg=True, name="taubar")
    tau_sq = cp.Parameter(r, nonneg=True, name="taubar_sq")
    eps = cp.Parameter(nonneg=True, name="eps")
    # the descriptor term: He((e_z + eps e_z')^T (-Xbar e_z' + A0 Xbar e_z + sum_k A_k Xbar e_h))
    right = -Xbar @ e_dz + AX @ e_z
    for k in range(r):
        LBW = cp.kron(Lbar[k], BW) if copies > 1 else float(Lbar[k][0, 0]) * BW
        right = right - LBW @ e_h[k]
    sigma = cp.Parameter(nonneg=True, name="decay_rate")
    eps_sigma = cp.Parameter(nonneg=True, name="eps_decay_rate")  # eps * sigma, for DPP

    def without_h(shift: bool) -> cp.Expression:
        out = G0.T @ Pe @ H + e_z.T @ right + eps * (e_dz.T @ right)
        if shift:  # A0 -> A0 + sigma I in the descriptor term
            out = out + sigma * (e_z.T @ Xbar @ e_z) + eps_sigma * (e_dz.T @ Xbar @ e_z)
        out = out + out.T
        for k in range(r):
            out = out + e_z.T @ Se[k] @ e_z - e_h[k].T @ Se[k] @ e_h[k]
            for j in range(N + 1):
                out = out - (2 * j + 1) * (E[k][j].T @ Re[k] @ E[k][j])
        return out

    base = without_h(False)
    lmis = []
    for v in legendre.corners(r, certify, N):
        Phi = base
        for k in range(r):
            if v[k]:
                M = Gk[k].T @ Pe @ H
                Phi = Phi + tau[k] * (M + M.T) + tau_sq[k] * (e_dz.T @ Re[k] @ e_dz)
        lmis.append(symmetric(Phi))
    # the decay-rate LMI: Phi_N(0) of z' = (A0 + sigma I) z + sum_k A_k z, whose restriction to
    # constant histories is He(Xbar^T (A0 + sum_k A_k + sigma I)^T ...) < 0: the delay-free
    # closed loop decays at least like exp(-sigma t)
    lmis.append(symmetric(without_h(True)))
    problem, t = margin_problem(list(lyap.values()), lmis)
    return problem, t, {"taubar": tau, "taubar_sq": tau_sq, "eps": eps, "decay_rate": sigma,
                        "eps_decay_rate": eps_sigma}, X, W


def delay_gain(A: ArrayLike, B: ArrayLike, adjacency: ArrayLike, mu: ArrayLike = 0.0,
               direction: ArrayLike | None = None, variant: str = "legendre",
               structure: str = "kron", order: int = 1, *, certify: str = "segment",
               decay_rate: float = 0.0, epsilons: tuple[float, ...] = EPSILONS,
               tol: float = 1e-3, alpha_max: float = 20.0) -> DesignResult:
    """Design a consensus gain K that maximises the certified constant-delay bound.

    Parameters
    ----------
    A, B, adjacency : array_like
        Agent dynamics, input matrix and graph (as :class:`lessonlib.MultiAgentSystem`).
    mu : float or sequence of float
        Must be 0: the form designed for is the Bessel-Legendre one (constant delays).
    direction : sequence of float, optional
        The ray ``taubar = alpha d`` (default all ones: one uniform bound).
    variant : {"legendre"}
        The form whose bound is maximised (only the Bessel-Legendre form is implemented).
    structure : {"kron", "full"}
        Structure of the Lyapunov matrices (the descriptor slack is always ``I kron X``).
    order : int
        Order N of the form.
    certify : {"segment", "box", "point"}
        As in :func:`lessonlib.hierarchy.legendre.model`.
    decay_rate : float
        ``sigma >= 0``: the delay-free closed loop must also decay at least like
        ``exp(-sigma t)``. With ``sigma = 0`` the delay bound alone is maximised, which for
        agents with a marginally stable ``A`` drives the gain towards 0 (huge delay margins,
        very slow consensus): give the rate of a reference design to compare like with like.
    epsilons : tuple of float
        The line search on the descriptor scalar.
    tol, alpha_max : float
        Bisection tolerance and end of the search.

    Returns
    -------
    DesignResult

    Raises
    ------
    ValueError
        For an unknown variant, ``mu != 0``, no feasible design, or bad shapes.

    Examples
    --------
    >>> from lessonlib import examples
    >>> from lessonlib.design import delay_gain
    >>> s = examples.repaired().system
    >>> res = delay_gain(s.A, s.B, s.adjacency, 0.0, order=0, epsilons=(0.5,), tol=1e-2)
    >>> res.certified > 0.15 and res.certified <= res.exact
    True
    """
    if variant != "legendre":
        raise ValueError(f"variant must be 'legendre' (the only form with a gain design here); "
                         f"got {variant!r}")
    A_ = np.asarray(A, dtype=float)
    B_ = np.asarray(B, dtype=float)
    B_ = B_[:, None] if B_.ndim == 1 else B_
    probe = MultiAgentSystem(A_, B_, np.zeros((B_.shape[1], A_.shape[0])), adjacency)
    lmi._validate_system(probe)
    check_structure(structure)
    check_order(order, legendre.ORDERS, "legendre")
    legendre.check_certify(certify)
    legendre.constant_delays(probe, mu)
    d = lmi._direction(probe, direction)
    sigma = float(decay_rate)
    if not (math.isfinite(sigma) and sigma >= 0):
        raise ValueError(f"decay_rate must be a finite number >= 0; got {decay_rate!r}")
    problem, t, par, X, W = design_model(probe, structure, int(order), certify)
    engine = Compiled(problem, t, [X, W])  # compiled once, re-solved per (alpha, eps)
    found: dict[str, np.ndarray] = {}

    def solve(alpha: float, eps: float) -> bool:
        sol = engine.solve({par["taubar"]: alpha * d, par["taubar_sq"]: (alpha * d) ** 2,
                            par["eps"]: eps, par["decay_rate"]: sigma,
                            par["eps_decay_rate"]: eps * sigma})
        found.update(sol.matrices)
        return sol.solved and sol.margin > MARGIN_TOL

    best = (0.0, math.nan)
    for eps in epsilons:
        if not solve(0.0, eps):
            continue
        alpha = lmi.bisect(lambda a, e=eps: solve(a, e), tol, alpha_max,
                           start=best[0] or None).alpha
        if alpha > best[0]:
            best = (min(alpha, alpha_max), eps)
    if not best[0] > 0:
        raise ValueError("no gain found: the design LMIs are infeasible for every eps tried "
                         f"{epsilons} even at taubar = 0 (try structure='full' or order=0)")
    alpha, eps = best
    solve(alpha, eps)
    K = found["W"] @ np.linalg.inv(found["X"])
    system = probe.replace(K=K)
    top = 2 * alpha_max  # the re-check searches up to here: reaching it means "at least top"
    certified = min(lmi.max_delay(system, 0.0, d, "legendre", structure, tol, top,
                                  order=int(order), certify=certify), top)
    if direction is None:
        exact = float(uniform_delay_margin(system)[0])
    else:
        exact = float(spectrum.delay_margin(system, d))
    return DesignResult(K, system, certified, exact, alpha, eps, sigma, variant, structure,
                        int(order))


__all__ = ["EPSILONS", "DesignResult", "delay_gain", "design_model"]
