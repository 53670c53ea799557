r"""A consensus gain designed for delay: the descriptor method (``docs/hierarchy.md`` §4).

The Bessel-Legendre LMIs (:class:`~lessonlib.beyond.hierarchy.Legendre`) are bilinear in the
gain ``K`` and the Lyapunov matrices (``P A_k``, ``A_k = -(Lbar_k kron BK)``). The descriptor
method of Fridman & Shaked (2002) removes the product:

1. add the zero term ``2 (z^T P2^T + z'^T P3^T)(-z' + A0 z + sum_k A_k z(t - h_k))`` to ``V'``
   and make ``z'`` a block of ``xi``: the system matrices appear in this term only;
2. take ``P3 = eps P2`` and ``P2^{-1} = Xbar = I_{N-1} kron X``; after the congruence
   ``diag(Xbar, .., Xbar)`` the LMIs are linear in ``Pbar, Sbar_k, Rbar_k``, ``X`` and
   ``W = K X`` (the descriptor term becomes
   ``He((e_z + eps e_z')^T (-Xbar e_z' + (I kron A X) e_z - sum_k (Lbar_k kron B W) e_h_k))``);
3. a line search on ``eps`` and a bisection on the delay scale; ``K = W X^{-1}``;
4. the gain is re-checked from scratch by :func:`lessonlib.lmi.max_delay`, same Legendre form
   (never below the design's bound: the descriptor term with ``P3 = eps P2`` restricts it).

``decay_rate = sigma`` adds ``Phi_N(0)`` of ``A0 -> A0 + sigma I``: the delay-free closed
loop then decays at least like ``exp(-sigma t)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import ClassVar

import cvxpy as cp
import numpy as np
from numpy.typing import ArrayLike

from .. import _guard, graphs, hypotheses, lmi, theorem1
from .._certificate import Verification, eigenvalue_check
from .._validate import finite_scalar, per_edge, real_array
from ..system import MultiAgentSystem
from .hierarchy import Legendre, _bessel_legendre, _he, _selector, _variable

#: The default line search on the descriptor scalar eps (``P3 = eps P2``).
_EPSILONS = (0.05, 0.1, 0.2, 0.4, 0.7, 1.0, 1.5, 2.5)


class _Descriptor:
    """The synthesis LMIs (module docstring) as a form of :class:`lessonlib.lmi.Engine`.

    ``eps``: a cvxpy Parameter (one compilation for the line search); ``X``, ``W``: the
    solver's last values. The gain's certificate comes from the re-check, not from here.
    """

    proven: ClassVar[bool] = True
    constant_delays: ClassVar[bool] = True

    def __init__(self, form: Legendre, decay_rate: float) -> None:
        self.form, self.decay_rate = form, decay_rate
        self.eps = cp.Parameter(nonneg=True, name="eps")
        self.X: cp.Variable | None = None
        self.W: cp.Variable | None = None

    @property
    def name(self) -> str:
        return f"descriptor design, {self.form.name}"

    def sizes(self, system: MultiAgentSystem, structure: str) -> tuple[list[int], int]:
        sides, unknowns = self.form.sizes(system, structure)
        side = (2 + system.r * (1 + self.form.order)) * (system.N - 1) * system.n
        return [side] * (len(sides) + 1), unknowns + system.n * (system.n + system.m)

    def model(self, system: MultiAgentSystem, structure: str) -> lmi.Model:
        r, N, n, d = system.r, self.form.order, system.n, (system.N - 1) * system.n
        P, Pe = _variable("Pbar", 1 + r * N, system, structure)
        variables, M = {"Pbar": P}, {"P": Pe}
        for k, L in ((k, L) for L in "SR" for k in range(r)):
            name = f"{L}bar{k + 1}"
            variables[name], M[f"{L}{k + 1}"] = _variable(name, 1, system, structure)
        self.X, self.W = cp.Variable((n, n), name="X"), cp.Variable((system.m, n), name="W")
        eye = np.eye(system.N - 1)
        e = _selector(2 + r + r * N, d)  # xi = (z, z', z(t - h_k), chi_{k,i})
        Phi0, lin, quad = _bessel_legendre(M, e(1), e, r, N, 2)
        Xbar = cp.kron(eye, self.X)
        right = -Xbar @ e(1) + cp.kron(eye, system.A @ self.X) @ e(0) - sum(
            cp.kron(system.reduced_laplacians[k], system.B @ self.W) @ e(2 + k) for k in range(r))

        def descriptor(rhs: cp.Expression) -> cp.Expression:
            return _he(e(0).T @ rhs + self.eps * (e(1).T @ rhs))

        base = Phi0 + descriptor(right)
        corners = self.form.corners(r)
        tau, tau_sq = (cp.Parameter(r, nonneg=True, name=v) for v in ("taubar", "taubar_sq"))
        lmis = [base + sum(tau[k] * lin[k] + tau_sq[k] * quad[k] for k in range(r) if v[k])
                for v in corners]
        if self.decay_rate or (0,) * r not in corners:  # Phi_N(0) with A0 + sigma I
            lmis.append(Phi0 + descriptor(right + self.decay_rate * (Xbar @ e(0))))

        def set_bounds(taubar: np.ndarray, mu: np.ndarray) -> None:
            tau.value, tau_sq.value = taubar, taubar ** 2

        def verify(found: dict[str, np.ndarray], taubar: np.ndarray, mu: np.ndarray
                   ) -> Verification:
            return eigenvalue_check(list(found.values()), [np.asarray(L.value) for L in lmis])

        return lmi.Model(variables, lmis, set_bounds, verify)


@dataclass(frozen=True)
class _DesignResult:
    """A gain ``K`` (``m x n``) designed for delay, its ``system`` and what it achieves.

    ``certified``: the largest ``alpha`` (``taubar = alpha d``) :func:`lessonlib.lmi.max_delay`
    certifies for ``system`` with ``form``, searched from scratch up to ``2 alpha_max``;
    ``design_bound``: what the design LMI itself certified (at most ``certified``, up to
    ``tol``); ``epsilon``: the best descriptor scalar; ``direction``: ``d`` (None: uniform).
    """

    K: np.ndarray
    system: MultiAgentSystem
    certified: lmi._CertifiedBound
    design_bound: float
    epsilon: float
    decay_rate: float
    form: Legendre
    structure: str
    direction: np.ndarray | None = None

    def exact(self) -> float:
        """Return the exact constant-delay limit along the ray (:mod:`lessonlib.beyond.margins`)."""
        from . import margins  # a ModuleNotFoundError names it where it is not installed

        return float(margins.uniform_delay_margin(self.system) if self.direction is None
                     else margins.delay_margin(self.system, self.direction))


def _largest(ok: Callable[[float], bool], lo: float, tol: float, alpha_max: float) -> float:
    """Double from ``lo`` (``ok(lo)``), then bisect: ``ok`` holds on an interval (§3.4)."""
    hi = max(2 * lo, alpha_max / 64)
    while hi < alpha_max and ok(hi):
        lo, hi = hi, 2 * hi
    if hi >= alpha_max:
        if ok(alpha_max):
            return alpha_max
        hi = alpha_max
    while hi - lo > tol:
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def _line_search(engine: lmi.Engine, design: _Descriptor, eps: np.ndarray, d: np.ndarray,
                 tol: float, alpha_max: float) -> tuple[float, float, np.ndarray]:
    """Return the best scale, its ``eps`` and ``K = W X^{-1}``; each ``eps`` starts at the best."""
    best = (-1.0, math.nan)

    def ok(alpha: float) -> bool:
        return engine.check(alpha * d, 0.0).feasible

    for value in eps.tolist():
        design.eps.value = value
        if ok(start := max(best[0], 0.0)):
            best = max(best, (_largest(ok, start, tol, alpha_max), value))
    if best[0] < 0:
        raise ValueError(f"no gain found: the design LMIs are infeasible at taubar = 0 for "
                         f"every eps in {tuple(eps.tolist())} (decay_rate = "
                         f"{design.decay_rate:g}): try other epsilons, a smaller decay_rate, "
                         "order=0 or structure='full'")
    design.eps.value = best[1]
    engine.check(best[0] * d, 0.0)  # the matrices of the best design
    return best[0], best[1], np.asarray(design.W.value) @ np.linalg.inv(design.X.value)


def _probe(A: ArrayLike, B: ArrayLike, adjacency: ArrayLike, structure: str
           ) -> MultiAgentSystem:
    """Return the agents and graph with ``K = 0``, after checking a gain can give consensus."""
    A_, B_ = real_array("A", A), real_array("B", B)
    B_ = B_[:, None] if B_.ndim == 1 else B_
    K0 = np.zeros((B_.shape[1], A_.shape[0])) if A_.ndim == B_.ndim == 2 else 0.0
    probe = theorem1.checked(MultiAgentSystem(A_, B_, K0, adjacency), "sound", structure)
    if not graphs.has_spanning_tree(probe.adjacency):
        raise ValueError("the graph has no directed spanning tree, so no gain gives consensus "
                         "(Lemma 1; Ren & Beard 2005): there is nothing to design")
    good, modes = hypotheses.stabilizable(probe.A, probe.B)
    if not good:
        raise ValueError(f"(A, B) is not stabilizable (uncontrollable modes {modes}), so no "
                         "gain gives consensus: there is nothing to design")
    return probe


def delay_gain(A: ArrayLike, B: ArrayLike, adjacency: ArrayLike, mu: ArrayLike = 0.0,
               direction: ArrayLike | None = None, structure: str = "kron", order: int = 1, *,
               certify: str = "segment", decay_rate: float = 0.0,
               epsilons: Sequence[float] = _EPSILONS, tol: float = 1e-3,
               alpha_max: float = 20.0) -> _DesignResult:
    """Design a consensus gain ``K`` that maximises the certified constant-delay bound.

    Parameters
    ----------
    A, B, adjacency : array_like
        Agent dynamics, input matrix and graph (as :class:`lessonlib.MultiAgentSystem`).
    mu : float or sequence of float
        Must be 0: the Bessel-Legendre form certifies constant delays.
    direction : sequence of float, optional
        The ray ``taubar = alpha d`` (default all ones: one uniform bound).
    structure : {"kron", "full"}
        Of the Lyapunov matrices (the descriptor slack is always ``I kron X``).
    order : int
        ``N`` of ``Legendre(N, certify)``, the form designed for and re-checked with.
    certify : {"segment", "point", "box"}
        As in :class:`~lessonlib.beyond.hierarchy.Legendre`.
    decay_rate : float
        ``sigma >= 0``: the delay-free closed loop must decay at least like
        ``exp(-sigma t)``. With 0 the delay bound alone is maximised, which for a marginally
        stable ``A`` drives ``K`` towards 0 (huge bounds, endless consensus).
    epsilons : sequence of float
        The line search on ``eps > 0``.
    tol, alpha_max : float
        Bisection tolerance and end of the design's search.

    Returns
    -------
    DesignResult

    Raises
    ------
    ValueError
        For bad arguments, a graph without spanning tree, ``(A, B)`` not stabilizable, or no
        feasible design. :class:`lessonlib._guard.TooLarge` above the cost limits.

    Examples
    --------
    >>> from lessonlib import examples, lmi
    >>> s = examples.repaired().system
    >>> res = delay_gain(s.A, s.B, s.adjacency, order=0, decay_rate=0.4, epsilons=(0.5,),
    ...                  tol=1e-2, alpha_max=1.0)
    >>> res.K.shape, res.form.name, bool(res.design_bound <= res.certified + 1e-2)
    ((1, 2), 'legendre N=0', True)
    >>> res.epsilon, res.decay_rate, res.structure, res.direction is None
    (0.5, 0.4, 'kron', True)
    >>> bool(res.certified > lmi.max_delay(s, 0.0, variant=res.form, tol=1e-2))
    True
    """
    probe = _probe(A, B, adjacency, structure)
    form, r = Legendre(order, certify), probe.r
    if np.any(per_edge("mu", mu, r, below=1.0) > 0):
        raise ValueError("mu must be 0: the Bessel-Legendre form designed for certifies "
                         "constant delays only")
    d = np.ones(r) if direction is None else per_edge("direction", direction, r)
    if not d.any():
        raise ValueError("direction must have a positive entry")
    sigma, eps = finite_scalar("decay_rate", decay_rate), real_array("epsilons", epsilons, ndim=1)
    if sigma < 0 or not eps.size or np.any(eps <= 0):
        raise ValueError(f"decay_rate must be >= 0 and epsilons a non-empty sequence of "
                         f"numbers > 0; got {decay_rate!r} and {epsilons!r}")
    alpha_max = finite_scalar("alpha_max", alpha_max, minimum=0.0)
    tol = finite_scalar("tol", tol, minimum=1e-12 * alpha_max)  # below: doubles cannot resolve
    design = _Descriptor(form, sigma)
    seconds, nbytes = lmi._check_seconds(probe, design, structure)
    checks = 20 + len(eps) * lmi._search_checks(alpha_max, tol)  # 20: compiling, the re-check
    _guard.check(f"the gain design ({design.name}/{structure}, {len(eps)} values of eps)",
                 checks * seconds, nbytes)
    alpha, epsilon, K = _line_search(lmi.Engine(probe, design, structure), design, eps, d, tol,
                                     alpha_max)
    system = probe.replace(K=K)
    certified = lmi.max_delay(system, 0.0, direction, form, structure, tol, 2 * alpha_max)
    return _DesignResult(K, system, certified, alpha, epsilon, sigma, form, structure,
                        None if direction is None else d)


__all__ = ["delay_gain"]
