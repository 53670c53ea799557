"""Numerics behind :mod:`lessonlib.exact.spectrum`: characteristic roots of a linear DDE.

For constant delays the roots of ``x' = A0 x + sum_k A_k x(t - tau_k)`` are the zeros of
``det Delta(s)``, ``Delta(s) = s I - A0 - sum_k A_k exp(-s tau_k)``. Three tools:

* :func:`generator_eigenvalues`: spectral (Chebyshev) collocation of the infinitesimal
  generator of the solution semigroup (Breda, Maset & Vermiglio, SIAM J. Sci. Comput. 27,
  2005, section 2): on the nodes ``theta_j = (tau_max / 2)(cos(j pi / M) - 1)``,
  ``j = 0..M``, the derivative is the Chebyshev differentiation matrix scaled by
  ``2 / tau_max`` (block rows ``1..M``), and block row ``0`` is the splicing condition
  ``phi'(0) = A0 phi(0) + sum_k A_k phi(-tau_k)``, ``phi(-tau_k)`` interpolated by the
  barycentric formula. Its eigenvalues converge spectrally to the rightmost roots.
* :func:`newton`: Newton's method on ``[Delta(s) v = 0, c^H v = 1]`` with
  ``Delta'(s) = I + sum_k tau_k A_k exp(-s tau_k)``, vectorised over many starting points.
* :func:`count_right_of` and :func:`count_in_disc`: the argument principle,
  ``#zeros = (1 / 2 pi) * change of arg det Delta`` along a closed contour, tracked with
  adaptive refinement. Roots with ``Re s >= sigma`` satisfy
  ``|s| <= ||A0|| + sum_k ||A_k|| exp(-sigma tau_k)`` (take norms in
  ``s v = A0 v + sum_k A_k exp(-s tau_k) v``), so a finite rectangle holds all of them; the
  data are real, so ``det Delta(conj s) = conj det Delta(s)`` and the upper half of the
  rectangle suffices. These counts are independent of the collocation and certify that no
  root was missed and that multiplicities are right.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .._arrays import norm2

EPS = np.finfo(float).eps


@dataclass(frozen=True, eq=False)
class Problem:
    """The characteristic equation ``det(s I - A0 - sum_k A_k exp(-s tau_k)) = 0``.

    Only the delays whose matrix ``A_k`` is nonzero are kept (the others act like
    ``tau_k = 0``), and terms with the same delay are summed into one (a uniform delay on
    ``r`` edges is one term), so ``tau`` may be shorter than the original list.
    """

    A0: np.ndarray
    Ak: np.ndarray
    tau: np.ndarray

    @staticmethod
    def build(A0: np.ndarray, Ak: np.ndarray, tau: np.ndarray) -> Problem:
        """Fold the undelayed and zero terms into ``A0``; sum the terms of equal delays."""
        A0 = np.array(A0, dtype=float)
        merged: dict[float, np.ndarray] = {}
        for k in range(Ak.shape[0]):
            if not np.any(Ak[k]):
                continue
            if tau[k] == 0.0:
                A0 = A0 + Ak[k]
            elif float(tau[k]) in merged:
                merged[float(tau[k])] = merged[float(tau[k])] + Ak[k]
            else:
                merged[float(tau[k])] = np.array(Ak[k], dtype=float)
        keep = [t for t, M in merged.items() if np.any(M)]
        if not keep:
            return Problem(A0, np.zeros((0, *A0.shape)), np.zeros(0))
        return Problem(A0, np.array([merged[t] for t in keep]), np.array(keep, dtype=float))

    @property
    def d(self) -> int:
        """Dimension of the state."""
        return self.A0.shape[0]

    @property
    def tau_max(self) -> float:
        """Largest (effective) delay, 0 when the equation has no delayed term."""
        return float(self.tau.max()) if self.tau.size else 0.0

    @cached_property
    def norms(self) -> tuple[float, np.ndarray]:
        """``||A0||_2`` and ``||A_k||_2``."""
        n0 = float(np.linalg.norm(self.A0, 2)) if self.d else 0.0
        nk = np.array([norm2(a) for a in self.Ak])
        return n0, nk

    @property
    def rho(self) -> float:
        """``||A0|| + sum_k ||A_k||``: every root with ``Re s >= 0`` has ``|s| <= rho``.

        So ``rho tau_max`` bounds the phase ``|s| tau_max`` the delays give such roots: below
        about ``1e-12`` the delays act as zero.
        """
        n0, nk = self.norms
        return n0 + float(nk.sum())

    @cached_property
    def absolute_norm(self) -> float:
        """``|| sum_k |A_k| ||_2`` (entrywise absolute values): a bound on ``||sum_k A_k z_k||``.

        For any ``|z_k| <= 1``; smaller than ``sum_k ||A_k||`` when many terms touch
        different entries (one per edge of a graph).
        """
        if not self.tau.size:
            return 0.0
        return norm2(np.abs(self.Ak).sum(axis=0))

    def scale(self, s: np.ndarray) -> np.ndarray:
        """``|s| + ||A0|| + sum_k ||A_k|| |exp(-s tau_k)|``: a bound on ``||Delta(s)||``."""
        s = np.asarray(s, dtype=complex)
        n0, nk = self.norms
        return np.abs(s) + n0 + np.exp(-np.multiply.outer(s.real, self.tau)) @ nk

    def radius(self, sigma: float) -> float:
        """Every root with ``Re s >= sigma`` has ``|s| <=`` this bound (``inf`` on overflow)."""
        n0, nk = self.norms
        with np.errstate(over="ignore"):
            return n0 + float(np.exp(-sigma * self.tau) @ nk)

    def delta(self, s: np.ndarray) -> np.ndarray:
        """``Delta(s)`` for an array of ``s``: shape ``s.shape + (d, d)``."""
        s = np.asarray(s, dtype=complex)
        E = np.exp(-np.multiply.outer(s, self.tau))
        out = np.einsum("...k,kab->...ab", E, self.Ak) if self.tau.size else 0.0
        return s[..., None, None] * np.eye(self.d) - self.A0 - out

    def ddelta(self, s: np.ndarray) -> np.ndarray:
        """``Delta'(s) = I + sum_k tau_k A_k exp(-s tau_k)``."""
        s = np.asarray(s, dtype=complex)
        E = np.exp(-np.multiply.outer(s, self.tau)) * self.tau
        out = np.einsum("...k,kab->...ab", E, self.Ak) if self.tau.size else 0.0
        return np.eye(self.d) + out


# ---------------------------------------------------------------- collocation (BMV 2005)
def chebyshev(M: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev extreme points ``x_j = cos(j pi / M)`` and differentiation matrix (Trefethen)."""
    x = np.cos(np.pi * np.arange(M + 1) / M)
    c = np.ones(M + 1)
    c[0] = c[-1] = 2.0
    c *= (-1.0) ** np.arange(M + 1)
    X = x[:, None] - x[None, :]
    D = np.outer(c, 1.0 / c) / (X + np.eye(M + 1))
    D -= np.diag(D.sum(axis=1))
    return x, D


def lagrange_row(x: np.ndarray, xi: float) -> np.ndarray:
    """Values at ``xi`` of the Lagrange basis on the Chebyshev extreme points (barycentric)."""
    M = x.size - 1
    w = (-1.0) ** np.arange(M + 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    diff = xi - x
    hit = np.flatnonzero(np.abs(diff) <= 4 * EPS)
    if hit.size:
        row = np.zeros(M + 1)
        row[hit[0]] = 1.0
        return row
    t = w / diff
    return t / t.sum()


def generator_matrix(p: Problem, M: int) -> np.ndarray:
    """Collocation matrix of the infinitesimal generator, size ``(M + 1) d``."""
    d, T = p.d, p.tau_max
    x, D = chebyshev(M)
    G = np.zeros(((M + 1) * d, (M + 1) * d))
    G[d:] = np.kron(D[1:] * (2.0 / T), np.eye(d))
    rows = np.array([lagrange_row(x, 1.0 - 2.0 * t / T) for t in p.tau])  # phi(-tau_k)
    top = np.einsum("kl,kab->alb", rows, p.Ak).reshape(d, (M + 1) * d)
    top[:, :d] += p.A0
    G[:d] = top
    return G


def generator_eigenvalues(p: Problem, M: int) -> np.ndarray:
    """Eigenvalues of :func:`generator_matrix`, sorted by decreasing real part."""
    ev = np.linalg.eigvals(generator_matrix(p, M))
    return ev[np.lexsort((-ev.imag, -ev.real))]


# ------------------------------------------------------------------------- Newton
@dataclass(frozen=True)
class NewtonResult:
    """Polished roots, relative residuals ``||Delta(s) v|| / (scale(s) ||v||)``, convergence."""

    s: np.ndarray
    residual: np.ndarray
    converged: np.ndarray


def newton(p: Problem, s0: np.ndarray, maxit: int = 12) -> NewtonResult:
    """Newton's method on ``[Delta(s) v = 0, c^H v = 1]`` from each ``s0`` (vectorised).

    ``v`` starts as the right singular vector of the smallest singular value of
    ``Delta(s0)`` and ``c = v``. Converged means the last step was below ``1e-13`` times
    :meth:`Problem.scale` (rounding in ``Delta(s)`` is about ``eps`` times it, so a step
    cannot get smaller on stiff data with large ``||A_k||``) and the relative residual
    below ``1e-11``; quadratic convergence gets there in a few steps
    from a collocation estimate of a simple root.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        return _newton(p, np.array(s0, dtype=complex).ravel(), maxit)


def _newton(p: Problem, s: np.ndarray, maxit: int) -> NewtonResult:
    P, d = s.size, p.d
    if P == 0:
        return NewtonResult(s, np.zeros(0), np.zeros(0, dtype=bool))
    D0 = p.delta(s)
    broken = ~np.all(np.isfinite(D0), axis=(1, 2))  # exp(-s tau) overflowed: no root there
    if broken.any():
        D0[broken] = np.eye(d)
    _, _, Vh = np.linalg.svd(D0)
    v = Vh[:, -1, :].conj()
    c = v.copy()
    active = ~broken
    small = np.zeros(P, dtype=bool)
    J = np.zeros((P, d + 1, d + 1), dtype=complex)
    J[:, d, :d] = c.conj()
    for _ in range(maxit):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        Dl, Dp = p.delta(s[idx]), p.ddelta(s[idx])
        J[idx, :d, :d] = Dl
        J[idx, :d, d] = np.einsum("pab,pb->pa", Dp, v[idx])
        F = np.concatenate([np.einsum("pab,pb->pa", Dl, v[idx]),
                            (np.einsum("pa,pa->p", c[idx].conj(), v[idx]) - 1.0)[:, None]], axis=1)
        try:
            step = np.linalg.solve(J[idx], -F[..., None])[..., 0]
        except np.linalg.LinAlgError:  # an exactly singular Jacobian: try one at a time
            step = np.zeros_like(F)
            for a, q in enumerate(idx):
                try:
                    step[a] = np.linalg.solve(J[q], -F[a])
                except np.linalg.LinAlgError:
                    active[q] = False
        ok = np.all(np.isfinite(step), axis=1)
        step[~ok] = 0.0
        active[idx[~ok]] = False
        v[idx] += step[:, :d]
        s[idx] += step[:, d]
        # rounding in Delta(s) is about eps * scale(s), so s cannot be pinned down further
        tiny = np.abs(step[:, d]) <= 1e-13 * np.maximum(1.0, p.scale(s[idx]))
        small[idx] = tiny
        active[idx[tiny]] = False
    Dl = p.delta(s)
    res = np.linalg.norm(np.einsum("pab,pb->pa", Dl, v), axis=1)
    res = res / (p.scale(s) * np.maximum(np.linalg.norm(v, axis=1), 1e-300))
    converged = small & np.isfinite(s) & (res <= 1e-11)
    return NewtonResult(s, res, converged)


# ----------------------------------------------------------- argument principle
def _phase_and_speed(p: Problem, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """``det Delta / |det Delta|`` and ``|d arg det Delta / ds| <= |trace(Delta^-1 Delta')|``."""
    D = p.delta(pts)
    sign = np.linalg.slogdet(D)[0]
    if np.any(sign == 0):  # the contour hits a root
        return None
    try:
        speed = np.abs(np.trace(np.linalg.solve(D, p.ddelta(pts)), axis1=-2, axis2=-1))
    except np.linalg.LinAlgError:
        return None
    return sign, speed


def _phase_change(p: Problem, path: np.ndarray, max_points: int = 200_000) -> float | None:
    """Total change of ``arg det Delta`` along a polyline, or None if it cannot be followed.

    A segment is halved until the phase moves less than ``pi / 4`` along it and the local
    rate ``|(det Delta)' / det Delta| = |trace(Delta^{-1} Delta')|`` at its ends times its
    length stays below 1, so a root close to the contour (where the phase turns ``m`` times
    faster for a root of multiplicity ``m``) cannot hide a whole turn between two samples.
    """
    pts = np.asarray(path, dtype=complex)
    with np.errstate(over="ignore", invalid="ignore"):
        got = _phase_and_speed(p, pts)
        if got is None:
            return None
        sign, speed = got
        while True:
            dphi = np.angle(sign[1:] / sign[:-1])
            rate = np.maximum(speed[1:], speed[:-1]) * np.abs(np.diff(pts))
            bad = np.flatnonzero((np.abs(dphi) > np.pi / 4) | (rate > 1.0))
            if bad.size == 0:
                return float(dphi.sum())
            if pts.size + bad.size > max_points:
                return None
            mid = 0.5 * (pts[bad] + pts[bad + 1])
            got = _phase_and_speed(p, mid)
            if got is None:
                return None
            pts = np.insert(pts, bad + 1, mid)
            sign = np.insert(sign, bad + 1, got[0])
            speed = np.insert(speed, bad + 1, got[1])


def _segment(a: complex, b: complex, n: int) -> np.ndarray:
    return a + (b - a) * np.linspace(0.0, 1.0, max(int(n), 2))[:-1]


def count_right_of(p: Problem, sigma: float) -> int | None:
    """Count the roots with ``Re s > sigma`` (with multiplicity); None if not decidable.

    Contour: the rectangle ``[sigma, X] x [-Y, Y]`` with ``X, Y`` beyond :meth:`Problem.radius`,
    of which the upper half is traversed (real data). ``sigma`` must not be a root's real part.
    """
    R = p.radius(sigma)
    if not np.isfinite(R) or R * p.tau_max > 1e7:  # an overflowing or endless contour
        return None
    if sigma > R:
        return 0
    X = max(R, sigma) * 1.25 + 1.0
    Y = R * 1.25 + 1.0
    # starting points (refined adaptively): about 12 per turn of exp(-s tau_max) on the
    # left edge (one turn per 2 pi / tau_max); far from the roots s^d dominates elsewhere
    n_far = 16 + 2 * p.d
    n_left = n_far + int(2 * Y * p.tau_max)
    path = np.concatenate([
        _segment(complex(X, 0.0), complex(X, Y), n_far),
        _segment(complex(X, Y), complex(sigma, Y), n_far),
        _segment(complex(sigma, Y), complex(sigma, 0.0), n_left),
        [complex(sigma, 0.0)],
    ])
    change = _phase_change(p, path)
    if change is None:
        return None
    return round(change / np.pi)


def count_in_disc(p: Problem, centre: complex, radius: float) -> int | None:
    """Count the roots with ``|s - centre| < radius`` (with multiplicity); None if undecidable."""
    t = np.linspace(0.0, 2 * np.pi, 65)
    change = _phase_change(p, centre + radius * np.exp(1j * t))
    if change is None:
        return None
    return round(change / (2 * np.pi))
