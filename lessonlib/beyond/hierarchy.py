r"""Sharper certificates than Theorem 1, as forms of the engine (``docs/hierarchy.md``).

==================  ======================================================================
form                what a yes certifies, and the LMIs
==================  ======================================================================
``Wirtinger(0)``    time-varying delays ``0 <= tau_k(t) <= taubar_k``, ``tau_k' <= mu_k``:
                    Jensen's inequality recombined by the reciprocally convex combination
                    (Park, Ko & Jeong 2011); one LMI of side ``(1 + 2r) d``
``Wirtinger(1)``    the same with the Wirtinger-based inequality (Seuret & Gouaisbaut 2013):
                    ``2^r`` corner LMIs of side ``(1 + 4r) d`` (section 2)
``Legendre(N)``     constant delays only (``mu = 0``): the Bessel-Legendre hierarchy of
                    order ``N`` (Seuret & Gouaisbaut 2015), side ``(1 + r + rN) d``
                    (section 3); ``certify="segment"``: every ``a taubar``, ``0 <= a <= 1``
                    (what a search along a ray needs), ``"point"``: ``taubar`` alone (as in
                    the papers), ``"box"``: every constant delay in ``[0, taubar]``
==================  ======================================================================

A form is what :mod:`lessonlib.lmi` solves (``lmi.check(system, taubar, 0.0, Legendre(2))``),
in Theorem 1's structures (section 1: ``"kron"``, blocks ``I_{N-1} kron X_ij``, or ``"full"``).
Each form writes its LMIs once, evaluated by cvxpy for the solver and by numpy for the check.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import partial
from typing import Any, ClassVar

import cvxpy as cp
import numpy as np
from numpy.polynomial import legendre as npleg
from numpy.typing import ArrayLike

from .. import _guard, lmi
from .._certificate import Verification, eigenvalue_check
from .._validate import as_system, finite_scalar, integer, per_edge
from ..lmi import Model, _CertifiedBound
from ..system import MultiAgentSystem

#: What a Bessel-Legendre certificate proves; its highest order (each adds ``r d`` to the
#: side); the most corner LMIs ``sizes`` lists; omega_0's and omega_1's weights (section 2.2).
_CERTIFY, _MAX_ORDER, _LISTED, _WEIGHTS = ("segment", "point", "box"), 12, 2 ** 20, (1.0, 3.0)


def _sym(m: int) -> int:
    return m * (m + 1) // 2


def _he(M: Any) -> Any:
    return M + M.T


def _selector(blocks: int, d: int) -> Callable[..., np.ndarray]:
    """``e(b, M)``: the ``d x blocks d`` matrix with ``e(b, M) xi = M xi_b`` (default ``M = I``)."""
    def e(b: int, M: np.ndarray | None = None) -> np.ndarray:
        out = np.zeros((d, blocks * d))
        out[:, b * d:(b + 1) * d] = np.eye(d) if M is None else M
        return out
    return e


def _variable(name: str, blocks: int, system: MultiAgentSystem, structure: str,
              symmetric: bool = True) -> tuple[cp.Variable, cp.Expression]:
    """Return a matrix on ``blocks`` signals and its embedding of side ``blocks d`` (section 1).

    Kron: ``T^T (I_{N-1} kron X) T``, ``T``: (signal, agent, state) to (agent, signal, state).
    """
    copies, n = system.N - 1, system.n
    side = blocks * (n if structure == "kron" else copies * n)
    X = cp.Variable((side, side), symmetric=symmetric, name=name)
    if structure != "kron" or copies == 1:
        return X, X
    order = np.arange(side * copies).reshape(blocks, copies, n).transpose(1, 0, 2).ravel()
    T = np.eye(side * copies)[order]
    return X, T.T @ cp.kron(np.eye(copies), X) @ T


def _embed(X: ArrayLike, blocks: int, system: MultiAgentSystem, structure: str) -> np.ndarray:
    """numpy: the matrix of side ``blocks d`` that ``X`` stands for, block by block."""
    X = np.asarray(X, dtype=float)
    if structure != "kron":
        return X
    copies, n, d = system.N - 1, system.n, (system.N - 1) * system.n
    out = np.zeros((blocks * d, blocks * d))
    for a, i, j in itertools.product(range(copies), range(blocks), range(blocks)):
        out[i * d + a * n:i * d + (a + 1) * n, j * d + a * n:j * d + (a + 1) * n] = \
            X[i * n:(i + 1) * n, j * n:(j + 1) * n]
    return out


# ------------------------------------------------------------------------ Wirtinger
@dataclass(frozen=True)
class Wirtinger:
    r"""Time-varying delays with reciprocal convexity, order 0 (Jensen) or 1 (Wirtinger).

    The functional of ``docs/hierarchy.md`` section 2.1 (Seuret & Gouaisbaut 2013), matrices per
    edge; each ``h_k int z'^T R_k z'`` is split at ``t - tau_k(t)``, bounded piece by piece and
    recombined (Park, Ko & Jeong 2011) with ``Y_k = [[Rt_k, X_k], [X_k^T, Rt_k]] > 0``, ``Rt_k
    = diag(R_k, 3 R_k)``. ``Phi(tau)`` (section 2.2) is affine in ``tau(t)``: imposed at the
    ``2^r`` corners (section 2.3; one LMI at order 0). A certificate: ``P, Q_k, S_k, R_k, Y_k``.

    Examples
    --------
    >>> from lessonlib import examples, lmi
    >>> s = examples.repaired().system
    >>> Wirtinger(1).sizes(s, "kron")[0]  # 8 corners of side 52, then the Y_k
    [52, 52, 52, 52, 52, 52, 52, 52, 8, 8, 8]
    >>> res = lmi.check(s, 0.1, 0.2, Wirtinger(0))
    >>> res.answer, res.form, sorted(res.certificate)[-3:]
    ('certified', 'wirtinger N=0/kron', ['Y1', 'Y2', 'Y3'])
    """

    order: int = 1
    proven: ClassVar[bool] = True
    constant_delays: ClassVar[bool] = False

    def __post_init__(self) -> None:
        order = integer("order", self.order, minimum=0)
        if order > 1:
            raise ValueError(f"Wirtinger has orders 0 (Jensen) and 1 (Wirtinger); got {order} "
                             "(Legendre(N) has every order, for constant delays)")
        object.__setattr__(self, "order", order)

    @property
    def name(self) -> str:
        """``"wirtinger N=0"`` or ``"wirtinger N=1"``."""
        return f"wirtinger N={self.order}"

    def sizes(self, system: MultiAgentSystem, structure: str) -> tuple[list[int], int]:
        """Sides of the LMIs (corners, then the ``Y_k``) and the scalar unknowns; builds nothing."""
        system = as_system(system)
        r, N, d = system.r, self.order, (system.N - 1) * system.n
        s = system.n if structure == "kron" else d
        corners = min(2 ** (r * N), _LISTED)
        unknowns = _sym((1 + r * N) * s) + 3 * r * _sym(s) + r * ((1 + N) * s) ** 2
        return [(1 + 2 * r + 2 * r * N) * d] * corners + [2 * (1 + N) * s] * r, unknowns

    def model(self, system: MultiAgentSystem, structure: str) -> Model:
        """Write the form's LMIs in cvxpy, for :class:`lessonlib.lmi.Engine`."""
        r, N = system.r, self.order
        P, Pe = _variable("P", 1 + r * N, system, structure)
        variables, M = {"P": P}, {"P": Pe}
        for name in [f"{L}{k + 1}" for L in "QSR" for k in range(r)]:
            variables[name], M[name] = _variable(name, 1, system, structure)
        for k in range(r):
            X, M[f"X{k + 1}"] = _variable(f"X{k + 1}", 1 + N, system, structure, False)
            Rt = cp.kron(np.diag(_WEIGHTS[:N + 1]), variables[f"R{k + 1}"])
            variables[f"Y{k + 1}"] = cp.bmat([[Rt, X], [X.T, Rt]])
        tau, tau_sq, mu = (cp.Parameter(r, nonneg=True, name=v)
                           for v in ("taubar", "taubar_sq", "mu"))

        def set_bounds(taubar: np.ndarray, mu_: np.ndarray) -> None:
            tau.value, tau_sq.value, mu.value = taubar, taubar ** 2, mu_

        return Model(variables, self._lmis(system, M, tau, tau_sq, mu), set_bounds,
                     partial(self.verify, system, structure=structure))

    def _lmis(self, system: MultiAgentSystem, M: Mapping[str, Any], tau: Any, tau_sq: Any,
              mu: Any) -> list[Any]:
        """``Phi(tau)`` at the corners (sections 2.2-2.3), from cvxpy or numpy matrices ``M``."""
        r, N, rel = system.r, self.order, system.relative_system
        d = rel.d
        e = _selector(1 + 2 * r + 2 * r * N, d)  # xi = (z, z_tau_k, z_h_k, nu_a_k, nu_b_k)
        z, zt, zh = e(0), [e(1 + k) for k in range(r)], [e(1 + r + k) for k in range(r)]
        nu = [(e(1 + 2 * r + 2 * k), e(2 + 2 * r + 2 * k)) for k in range(r)] if N else []
        F = e(0, rel.A0) + sum(e(1 + k, rel.Ak[k]) for k in range(r))  # F xi = z'(t)
        H = np.vstack([F, *(z - zh[k] for k in range(r))] if N else [F])  # H xi = zeta'
        G0 = np.zeros(((1 + r * N) * d, H.shape[1]))
        G0[:d] = z
        base = _he(G0.T @ M["P"] @ H)
        for k in range(r):
            Q, S, R, X = (M[f"{L}{k + 1}"] for L in "QSRX")
            a, b = [z - zt[k]], [zt[k] - zh[k]]  # omega_0 on [t - tau_k, t], [t - h_k, t - tau_k]
            if N:
                a.append(z + zt[k] - 2 * nu[k][0])
                b.append(zt[k] + zh[k] - 2 * nu[k][1])
            base = (base + z.T @ (Q + S) @ z - zh[k].T @ S @ zh[k] - zt[k].T @ Q @ zt[k]
                    + mu[k] * (zt[k].T @ Q @ zt[k]) + tau_sq[k] * (F.T @ R @ F)
                    - sum(w * (ai.T @ R @ ai + bi.T @ R @ bi)
                          for w, ai, bi in zip(_WEIGHTS[:N + 1], a, b, strict=True))
                    - _he(np.vstack(a).T @ X @ np.vstack(b)))
        if not N:
            return [base]
        lin = {}  # zeta_k = h_k nu_a at tau_k = h_k, h_k nu_b at tau_k = 0
        for k, top in itertools.product(range(r), (0, 1)):
            Gk = np.zeros_like(G0)
            Gk[(1 + k) * d:(2 + k) * d] = nu[k][1 - top]
            lin[k, top] = tau[k] * _he(Gk.T @ M["P"] @ H)
        return [base + sum(lin[k, v[k]] for k in range(r))
                for v in itertools.product((0, 1), repeat=r)]

    def verify(self, system: MultiAgentSystem, matrices: Mapping[str, ArrayLike],
               taubar: ArrayLike, mu: ArrayLike, structure: str = "kron") -> Verification:
        """Check a certificate with numpy: matrices, ``Y_k`` (of ``R_k``, ``X_k``) > 0, corners < 0.

        Examples
        --------
        >>> from lessonlib import examples, lmi
        >>> s = examples.repaired().system
        >>> found = lmi.check(s, 0.1, 0.0, Wirtinger(0)).certificate
        >>> [Wirtinger(0).verify(s, found, t, 0.0).passed for t in (0.1, 0.3)]
        [True, False]
        """
        system = as_system(system)
        r, N = system.r, self.order
        M = {"P": _embed(matrices["P"], 1 + r * N, system, structure)}
        positive = [np.asarray(matrices[name], dtype=float) for name in
                    ["P", *(f"{L}{k + 1}" for L in "QSR" for k in range(r))]]
        for k in range(r):
            M |= {f"{L}{k + 1}": _embed(matrices[f"{L}{k + 1}"], 1, system, structure)
                  for L in "QSR"}
            Y = np.asarray(matrices[f"Y{k + 1}"], dtype=float)
            X = Y[:len(Y) // 2, len(Y) // 2:]
            Rt = np.kron(np.diag(_WEIGHTS[:N + 1]), np.asarray(matrices[f"R{k + 1}"]))
            positive.append(np.block([[Rt, X], [X.T, Rt]]))
            M[f"X{k + 1}"] = _embed(X, 1 + N, system, structure)
        tb, m = per_edge("taubar", taubar, r), per_edge("mu", mu, r, below=1.0)
        return eigenvalue_check(positive, self._lmis(system, M, tb, tb ** 2, m))


# ------------------------------------------------------------------------ Bessel-Legendre
def _bessel_legendre(M: Mapping[str, Any], F: np.ndarray, e: Callable[..., np.ndarray],
                     r: int, N: int, first: int) -> tuple[Any, list[Any], list[Any]]:
    """``Phi_N(0)`` and the coefficients of ``h_k``, ``h_k^2`` in ``Phi_N(h)`` (section 3.3).

    Blocks of ``xi``: ``z(t)`` 0, ``z(t - h_k)`` ``first + k``, ``chi_{k,i}`` ``first + r + k N
    + i``; ``F xi = z'(t)``. Shared with :mod:`.design`.
    """
    d = F.shape[0]
    z, zh = e(0), [e(first + k) for k in range(r)]
    chi = [[e(first + r + k * N + i) for i in range(N)] for k in range(r)]
    # Omega_{k,j} = z - (-1)^j z(t - h_k) - sum_{i<j} (2i+1)(1 - (-1)^(i+j)) chi_{k,i} (3.1)
    E = [[z - (-1) ** j * zh[k] - sum((2 * i + 1) * (1 - (-1) ** (i + j)) * chi[k][i]
                                      for i in range(j)) for j in range(N + 1)] for k in range(r)]
    H = np.vstack([F, *(E[k][i] for k in range(r) for i in range(N))])  # H xi = zeta'
    G = np.zeros((1 + r, (1 + r * N) * d, F.shape[1]))  # zeta = (G_0 + sum_k h_k G_k) xi
    G[0, :d] = z
    for k, i in itertools.product(range(r), range(N)):
        G[1 + k, (1 + k * N + i) * d:(2 + k * N + i) * d] = chi[k][i]
    Phi0 = _he(G[0].T @ M["P"] @ H)
    for k in range(r):
        S, R = M[f"S{k + 1}"], M[f"R{k + 1}"]
        Phi0 = (Phi0 + z.T @ S @ z - zh[k].T @ S @ zh[k]
                - sum((2 * j + 1) * (E[k][j].T @ R @ E[k][j]) for j in range(N + 1)))
    lin = [_he(G[1 + k].T @ M["P"] @ H) if N else 0 for k in range(r)]
    return Phi0, lin, [F.T @ M[f"R{k + 1}"] @ F for k in range(r)]


@dataclass(frozen=True)
class Legendre:
    r"""The Bessel-Legendre hierarchy of order ``N`` for constant delays (Seuret & Gouaisbaut 2015).

    ``V_N`` of ``docs/hierarchy.md`` section 3.3 on the Legendre moments of ``z``;
    ``Phi_N(h) < 0`` is imposed at the delay vectors of :meth:`corners`: ``0`` and ``taubar``
    for ``certify="segment"`` (``Phi_N`` is matrix-convex in ``h``, so every ``a taubar``,
    ``0 <= a <= 1``, is certified, section 3.4), ``taubar`` alone for ``"point"``, the ``2^r``
    corners of the box for ``"box"``. Order 0 is Jensen, 1 Wirtinger; the bounds are
    non-decreasing in ``N`` (section 3.4). ``mu`` must be 0. A certificate holds ``P, S_k, R_k``.

    Examples
    --------
    >>> import numpy as np
    >>> from lessonlib import MultiAgentSystem, graphs, lmi
    >>> bench = MultiAgentSystem([[-2, 0], [0, -0.9]], np.eye(2), [[1, 0], [1, 1]],
    ...                          graphs.path(2))  # x' = A x + A_d x(t - h)
    >>> Legendre(1, "point").name, round(lmi.max_delay(bench, 0.0, variant=Legendre(1)), 2)
    ('legendre N=1 (point)', 6.06)
    """

    order: int = 2
    certify: str = "segment"
    proven: ClassVar[bool] = True
    constant_delays: ClassVar[bool] = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "order", integer("order", self.order, 0, _MAX_ORDER))
        if self.certify not in _CERTIFY:
            raise ValueError(f"certify must be one of {_CERTIFY}; got {self.certify!r}")

    @property
    def name(self) -> str:
        """``"legendre N=2"``, with the certify option when not ``"segment"``."""
        tail = "" if self.certify == "segment" else f" ({self.certify})"
        return f"legendre N={self.order}{tail}"

    def corners(self, r: int) -> list[tuple[int, ...]]:
        """Return where ``Phi_N < 0`` is imposed: delay vectors as 0/1 multiples of ``taubar``.

        Examples
        --------
        >>> Legendre(2).corners(2), Legendre(0).corners(2), len(Legendre(1, "box").corners(3))
        ([(0, 0), (1, 1)], [(1, 1)], 8)
        """
        if self.certify == "point" or self.order == 0:  # at N = 0, Phi_0(h) <= Phi_0(taubar)
            return [(1,) * r]
        if self.certify == "segment":
            return [(0,) * r, (1,) * r]
        return list(itertools.product((0, 1), repeat=r))

    def sizes(self, system: MultiAgentSystem, structure: str) -> tuple[list[int], int]:
        """Sides of the LMIs and the number of scalar unknowns; builds nothing.

        Examples
        --------
        >>> from lessonlib import examples
        >>> Legendre(2).sizes(examples.repaired().system, "full")
        ([40, 40], 466)
        """
        system = as_system(system)
        r, N, d = system.r, self.order, (system.N - 1) * system.n
        s = system.n if structure == "kron" else d
        count = (1 if self.certify == "point" or N == 0 else 2 if self.certify == "segment"
                 else min(2 ** r, _LISTED))
        return [(1 + r + r * N) * d] * count, _sym((1 + r * N) * s) + 2 * r * _sym(s)

    def model(self, system: MultiAgentSystem, structure: str) -> Model:
        """Write the form's LMIs in cvxpy, for :class:`lessonlib.lmi.Engine`."""
        r = system.r
        P, Pe = _variable("P", 1 + r * self.order, system, structure)
        variables, M = {"P": P}, {"P": Pe}
        for name in [f"{L}{k + 1}" for L in "SR" for k in range(r)]:
            variables[name], M[name] = _variable(name, 1, system, structure)
        tau, tau_sq = (cp.Parameter(r, nonneg=True, name=v) for v in ("taubar", "taubar_sq"))

        def set_bounds(taubar: np.ndarray, mu: np.ndarray) -> None:
            tau.value, tau_sq.value = taubar, taubar ** 2

        return Model(variables, self._lmis(system, M, tau, tau_sq), set_bounds,
                     partial(self.verify, system, structure=structure))

    def _lmis(self, system: MultiAgentSystem, M: Mapping[str, Any], tau: Any, tau_sq: Any
              ) -> list[Any]:
        r, N, rel = system.r, self.order, system.relative_system
        e = _selector(1 + r + r * N, rel.d)  # xi = (z, z(t - h_k), chi_{k,i})
        F = e(0, rel.A0) + sum(e(1 + k, rel.Ak[k]) for k in range(r))
        Phi0, lin, quad = _bessel_legendre(M, F, e, r, N, 1)
        return [Phi0 + sum(tau[k] * lin[k] + tau_sq[k] * quad[k] for k in range(r) if v[k])
                for v in self.corners(r)]

    def verify(self, system: MultiAgentSystem, matrices: Mapping[str, ArrayLike],
               taubar: ArrayLike, mu: ArrayLike = 0.0, structure: str = "kron"
               ) -> Verification:
        """Check a certificate with numpy: ``P, S_k, R_k > 0`` and ``Phi_N < 0`` at the corners.

        Examples
        --------
        >>> from lessonlib import examples, lmi
        >>> s = examples.repaired().system
        >>> found = lmi.check(s, 0.2, 0.0, Legendre(1), "full").certificate
        >>> tampered = found | {"S1": -found["S1"]}
        >>> [Legendre(1).verify(s, m, 0.2, 0.0, "full").passed for m in (found, tampered)]
        [True, False]
        """
        system = as_system(system)
        r, N = system.r, self.order
        tb, m = per_edge("taubar", taubar, r), per_edge("mu", mu, r, below=1.0)
        if np.any(m > 0):
            raise ValueError(f"the {self.name} form certifies constant delays only: mu must be "
                             f"0; got {m.tolist()}")
        M = {name: _embed(X, 1 + r * N if name == "P" else 1, system, structure)
             for name, X in matrices.items()}
        return eigenvalue_check([np.asarray(X, dtype=float) for X in matrices.values()],
                                self._lmis(system, M, tb, tb ** 2))


def climb(system: MultiAgentSystem, form: Legendre, direction: ArrayLike | None = None,
          structure: str = "kron", tol: float = 1e-3, alpha_max: float = 100.0
          ) -> _CertifiedBound:
    """Return what ``lmi.max_delay(system, 0.0, direction, form, ...)`` bisects, faster.

    The certified sets are nested in the order (``docs/hierarchy.md`` §3.4): order 0 is bisected
    by :func:`lessonlib.lmi.max_delay`; each order above probes its predecessor's bound plus
    ``s, 3s, 7s, ...`` (``s``: a sixteenth of order 0's bound, then ``tol``) and bisects the
    step that failed. A bound no probe improved rests on the order below's certificate.

    Examples
    --------
    >>> from lessonlib import examples, lmi
    >>> s = examples.repaired().system
    >>> found = climb(s, Legendre(2), tol=1e-2)
    >>> round(found, 2), bool(lmi.check(s, found, 0.0, Legendre(2)))
    (0.21, True)
    """
    if not isinstance(form, Legendre):
        raise ValueError(f"climb needs a Legendre form (nested in its order); got {form!r}")
    bound = lmi.max_delay(system, 0.0, direction, Legendre(0, form.certify), structure, tol,
                          alpha_max)
    system = as_system(system)
    d = np.ones(system.r) if direction is None else per_edge("direction", direction, system.r)
    _guard.check(f"climbing to the {form.name}/{structure} LMI", sum(
        12 * lmi._check_seconds(system, Legendre(N, form.certify), structure)[0]
        for N in range(1, form.order + 1)))
    lo, step, checks, decided = float(bound), float(bound) / 16, bound.checks, bound.decided
    for N in range(1, form.order + 1):
        engine = lmi.compiled(system, Legendre(N, form.certify), structure)

        def ok(alpha: float, engine: lmi.Engine = engine) -> bool:
            nonlocal checks, decided
            res = engine.check(alpha * d, 0.0)
            checks, decided = checks + 1, decided and res.decided
            return res.feasible

        hi, step = lo + max(step, tol), max(step, tol)
        while ok(min(hi, alpha_max)):
            if hi >= alpha_max:
                return _CertifiedBound(alpha_max, decided, True, checks)
            lo, step = hi, 2 * step
            hi = lo + step
        hi = min(hi, alpha_max)
        while hi - lo > tol:
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if ok(mid) else (lo, mid)
        step = tol
    return _CertifiedBound(lo, decided, False, checks)


def bessel_legendre_bounds(derivative: Callable[[np.ndarray], ArrayLike], h: float, N: int,
                           nodes: int = 64) -> tuple[float, np.ndarray]:
    r"""Return ``int_{-h}^0 |x'(u)|^2 du`` and its Bessel-Legendre lower bounds of orders 0..N.

    Bessel's inequality in ``L^2(-h, 0)`` (``docs/hierarchy.md`` section 3.2; Seuret &
    Gouaisbaut 2015), with ``R = I``:
    ``int |x'|^2 >= (1/h) sum_{j<=N} (2j+1) |Omega_j|^2``, ``Omega_j = int L_j(u) x'(u) du``,
    ``L_j(u) = P_j(1 + 2u/h)``. Order 0 is Jensen's inequality (the paper's Lemma 2, eq. (1)),
    order 1 the Wirtinger-based one; the bounds increase with ``N`` towards the integral, and
    order ``N`` is exact for a polynomial ``x'`` of degree ``<= N``. Gauss-Legendre quadrature
    with ``nodes`` points.

    Parameters
    ----------
    derivative : callable
        ``x'(u)`` for an array of ``u`` in ``[-h, 0]``: one value per ``u``, or ``(len(u), m)``.
    h, N, nodes : float, int, int
        The window ``> 0``, the highest order ``>= 0`` and the quadrature points.

    Returns
    -------
    integral, bounds : float, numpy.ndarray
        The integral and the ``N + 1`` bounds, order 0 first.

    Examples
    --------
    >>> integral, bounds = bessel_legendre_bounds(lambda u: 1 + 2 * u, 1.0, 2)
    >>> round(integral, 12), [round(float(b), 12) for b in bounds]
    (0.333333333333, [0.0, 0.333333333333, 0.333333333333])
    """
    N, h = integer("N", N, minimum=0), finite_scalar("h", h, minimum=0.0)
    s, weights = npleg.leggauss(integer("nodes", nodes, minimum=1))
    values = np.asarray(derivative((s - 1.0) * h / 2.0), dtype=float)
    if values.shape[:1] != s.shape or not np.all(np.isfinite(values)):
        raise ValueError(f"derivative must return finite numbers on [-h, 0], one value or row "
                         f"per u; got shape {values.shape} for {len(s)} u, h = {h:g}")
    values = values.reshape(len(s), -1)
    w = weights * h / 2.0
    omegas = [(w * npleg.legval(s, np.eye(N + 1)[j])) @ values for j in range(N + 1)]
    terms = [(2 * j + 1) * float(omega @ omega) / h for j, omega in enumerate(omegas)]
    return float(np.sum(w[:, None] * values ** 2)), np.cumsum(terms)


__all__ = ["Legendre", "Wirtinger", "bessel_legendre_bounds", "climb"]
