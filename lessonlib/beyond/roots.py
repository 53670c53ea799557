r"""The exact oracle for constant delays: the rightmost characteristic roots of eq. (7), certified.

Eq. (7) is stable (consensus) exactly when every root of ``det(s I - A0 - sum_k A_k e^{-s
tau_k}) = 0`` has ``Re s < 0``: collocation (Breda, Maset & Vermiglio 2005) estimates the roots,
Newton polishes them, argument-principle counts certify that none is missed (docs/methods.md).
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Union

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike
from scipy.sparse.csgraph import connected_components

from .. import _guard, lemma1
from .._format import cnum, html_table, num, text_table
from .._validate import as_system, integer, per_edge
from ..dde import LinearDDE
from ..system import MultiAgentSystem
from ..verdict import Verdict

if TYPE_CHECKING:
    from ..examples import Example
_System = Union["MultiAgentSystem", "Example", "LinearDDE"]  # what every function takes
_Dde = MultiAgentSystem | LinearDDE  # ... once checked by _dde

_EPS = float(np.finfo(float).eps)
#: The first ``M`` and a floor on the last; a simple root's accuracy (times ``||Delta(s)||``'s
#: bound) and an eigenvalue's (times ``eps ||A|| cond_i``); the ``rho tau_max`` below which the
#: delays act as zero (Rouche: other roots have ``Re s < -log(1 / (rho tau)) / tau``) and below
#: which the seeds are the eigenvalues of ``A0 + sum_k A_k``; a cluster; how far Newton may move.
_NODES_START, _M_MIN_TOP, _ROOT_RTOL, _EIG_FACTOR = 12, 400, 1e-10, 100.0
_TINY_DELAY, _SHORT_DELAY, _CLUSTER_TOL, _MOVE_TOL = 1e-12, 1e-6, 1e-2, 1e-4
_STABLE, _UNSTABLE, _MARGINAL = "stable", "unstable", "marginal (not decidable at this accuracy)"


def _norm2(M: np.ndarray) -> float:
    """Return ``||M||_2`` from its nonzero rows and columns (edge terms touch few blocks)."""
    rows, cols = np.flatnonzero(np.any(M != 0, axis=1)), np.flatnonzero(np.any(M != 0, axis=0))
    return float(np.linalg.norm(M[np.ix_(rows, cols)], 2)) if rows.size else 0.0


def _combine(E: np.ndarray, Ak: np.ndarray) -> np.ndarray:
    """Return ``sum_k E[..., k] A_k`` by matrix products (numpy's complex-by-real is slow)."""
    A = Ak.reshape(Ak.shape[0], -1)
    split = np.iscomplexobj(E) and not np.iscomplexobj(A)
    return (E.real @ A + 1j * (E.imag @ A) if split else E @ A).reshape(E.shape[:-1] + Ak.shape[1:])


class _Problem:
    """``det Delta(s) = 0``, one term per distinct delay; ``Re s >= 0`` gives ``|s| <= rho``."""

    def __init__(self, A0: np.ndarray, Ak: np.ndarray, tau: np.ndarray) -> None:
        self.A0, self.Ak, self.tau, self.d = A0, Ak, tau, A0.shape[0]
        self.tau_max = float(tau.max()) if tau.size else 0.0
        self.norms = _norm2(A0), np.array([_norm2(A) for A in Ak])
        self.rho = self.norms[0] + float(self.norms[1].sum())

    @staticmethod
    def build(A0: np.ndarray, Ak: Any, tau: ArrayLike) -> _Problem:
        A0, merged = np.array(A0), {}
        for A, t in zip(Ak, np.asarray(tau, dtype=float), strict=True):
            if np.any(A) and t == 0:
                A0 = A0 + A
            elif np.any(A):
                merged[float(t)] = merged.get(float(t), 0) + A
        keep = [t for t, A in merged.items() if np.any(A)]
        Ak = np.array([merged[t] for t in keep]) if keep else np.zeros((0, *A0.shape), A0.dtype)
        return _Problem(A0, Ak, np.array(keep, dtype=float))

    def scale(self, s: ArrayLike) -> np.ndarray:  # a bound on ||Delta(s)||
        s = np.asarray(s, dtype=complex)
        return np.abs(s) + self.norms[0] + np.exp(-np.outer(s.real, self.tau)) @ self.norms[1]

    def delta(self, s: ArrayLike, derivative: bool = False) -> np.ndarray:  # or Delta'(s)
        s = np.asarray(s, dtype=complex)
        out = _combine(np.exp(-np.outer(s, self.tau)) * (self.tau if derivative else -1.0), self.Ak)
        return np.eye(self.d) + out if derivative else s[..., None, None] * np.eye(self.d) - \
            self.A0 + out


def _dde(system: _System) -> _Dde:
    if isinstance(system, LinearDDE):
        return system
    try:
        system = as_system(system)
    except ValueError:
        raise ValueError("system must be a lessonlib.MultiAgentSystem, an examples.Example (whose "
                         f".system is used) or a LinearDDE; got {type(system).__name__}") from None
    if system.N < 2:
        raise ValueError("a single agent has no relative state (N = 1): nothing to analyse")
    return system


def _groups(tau: np.ndarray) -> dict[float, list[int]]:  # the edges of each distinct delay
    return {t: [k for k, x in enumerate(tau) if x == t] for t in dict.fromkeys(tau.tolist())}


def _dim(system: _Dde) -> int:
    return system.d if isinstance(system, LinearDDE) else (system.N - 1) * system.n


def _rho_bound(system: _Dde, tau: np.ndarray) -> float:
    """Bound ``rho`` from ``||Lbar_k|| = a ||U e_i|| ||W^T (e_i - e_j)||`` (rank one, Lemma 1)."""
    if isinstance(system, LinearDDE):
        return _Problem.build(system.A0, system.Ak, tau).rho
    nA, nBK = float(np.linalg.norm(system.A, 2)), float(np.linalg.norm(system.BK, 2))
    if np.unique(tau).size <= 1:  # one delay (or no edge)
        return nA + nBK * float(np.linalg.norm(system.reduced_laplacian, 2))
    u = np.array([math.sqrt(system.N - 1) if i == 0 else 1.0 for i, _ in system.edges])
    w = np.array([1.0 if 0 in edge else math.sqrt(2.0) for edge in system.edges])
    return nA + nBK * float(np.sum(system.edge_weights * u * w))


def _problem(system: _Dde, tau: np.ndarray) -> _Problem:
    """Build eq. (7) for these delays, one term per distinct delay (never one per edge)."""
    if isinstance(system, LinearDDE):
        return _Problem.build(system.A0, system.Ak, tau)
    Ak = []
    for edges in _groups(tau).values():  # L of the edges that share a delay, then Lbar
        L = np.zeros((system.N, system.N))
        for k in edges:
            (i, j), a = system.edges[k], system.edge_weights[k]
            L[i, i], L[i, j] = L[i, i] + a, L[i, j] - a
        Ak.append(-np.kron(lemma1.reduced_laplacians(L), system.BK))
    return _Problem.build(np.kron(np.eye(system.N - 1), system.A), Ak, list(_groups(tau)))


def _by_real(ev: np.ndarray) -> np.ndarray:  # by decreasing real, then imaginary part
    return ev[np.lexsort((-ev.imag, -ev.real))]


def _generator_eigenvalues(p: _Problem, M: int) -> np.ndarray:
    """Return the generator's eigenvalues (Trefethen 2000; barycentric: Berrut & Trefethen 2004)."""
    d, T, j = p.d, p.tau_max, np.arange(M + 1)
    x, c = np.cos(np.pi * j / M), (-1.0) ** j * np.where((j == 0) | (j == M), 2.0, 1.0)
    D = np.outer(c, 1.0 / c) / (x[:, None] - x[None, :] + np.eye(M + 1))
    G = np.zeros(((M + 1) * d, (M + 1) * d))
    G[d:] = np.kron((D - np.diag(D.sum(axis=1)))[1:] * (2.0 / T), np.eye(d))
    xi = (1.0 - 2.0 * p.tau / T)[:, None]  # the nodes of phi(-tau_k)
    t = (-1.0) ** j * np.where((j == 0) | (j == M), 0.5, 1.0) / (xi - x + (xi == x))
    hit = np.abs(xi - x) <= 4 * _EPS
    rows = np.where(hit.any(axis=1, keepdims=True), hit * 1.0, t / t.sum(axis=1, keepdims=True))
    G[:d] = np.einsum("kl,kab->alb", rows, p.Ak).reshape(d, (M + 1) * d)
    G[:d, :d] += p.A0
    return _by_real(np.linalg.eigvals(G))


def _newton(p: _Problem, s0: np.ndarray, maxit: int = 12) -> tuple:
    """Run Newton on ``[Delta(s) v = 0, c^H v = 1]`` from ``s0``: roots, residuals, converged."""
    s, d = np.array(s0, dtype=complex).ravel(), p.d
    with np.errstate(over="ignore", invalid="ignore"):
        D0 = p.delta(s)
        broken = ~np.all(np.isfinite(D0), axis=(1, 2))  # exp(-s tau) overflowed: no root
        D0[broken] = np.eye(d)
        v = np.linalg.svd(D0)[2][:, -1, :].conj() if s.size else np.zeros((0, d))
        c, active, small = v.copy(), ~broken, np.zeros(s.size, dtype=bool)
        J = np.zeros((s.size, d + 1, d + 1), dtype=complex)
        J[:, d, :d] = c.conj()
        for _ in range(maxit):
            if (idx := np.flatnonzero(active)).size == 0:
                break
            J[idx, :d, :d] = Dl = p.delta(s[idx])
            J[idx, :d, d] = np.einsum("pab,pb->pa", p.delta(s[idx], True), v[idx])
            F = np.concatenate([np.einsum("pab,pb->pa", Dl, v[idx]), np.einsum(
                "pa,pa->p", c[idx].conj(), v[idx])[:, None] - 1], 1)
            try:
                step = np.linalg.solve(J[idx], -F[..., None])[..., 0]
            except np.linalg.LinAlgError:  # one at a time: a singular Jacobian stops only its s
                step = np.full_like(F, np.nan)
                for a, q in enumerate(idx):
                    with contextlib.suppress(np.linalg.LinAlgError):
                        step[a] = np.linalg.solve(J[q], -F[a])
            bad = ~np.all(np.isfinite(step), axis=1)
            step[bad], active[idx[bad]] = 0.0, False
            v[idx], s[idx] = v[idx] + step[:, :d], s[idx] + step[:, d]
            tiny = np.abs(step[:, d]) <= 1e-13 * np.maximum(1.0, p.scale(s[idx]))
            small[idx], active[idx[tiny]] = tiny, False
        res = np.linalg.norm(np.einsum("pab,pb->pa", p.delta(s), v), axis=1) / (
            p.scale(s) * np.maximum(np.linalg.norm(v, axis=1), 1e-300))
    return s, res, small & np.isfinite(s) & (res <= 1e-11)


def _phase_change(p: _Problem, path: np.ndarray) -> float | None:
    """Return the change of ``arg det Delta`` along a polyline, refined (None: undecidable)."""
    def look(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        D = p.delta(pts)
        sign = np.linalg.slogdet(D)[0]
        if np.any(sign == 0) or not np.all(np.isfinite(D)):
            return None
        with contextlib.suppress(np.linalg.LinAlgError):
            return sign, np.abs(np.trace(np.linalg.solve(D, p.delta(pts, True)), axis1=1, axis2=2))
        return None

    pts, top = np.asarray(path, dtype=complex), 20 * len(path) + 2000
    with np.errstate(over="ignore", invalid="ignore"):
        got = look(pts)
        while got is not None:
            sign, rate = got
            dphi = np.angle(sign[1:] / sign[:-1])
            bad = np.flatnonzero((np.abs(dphi) > np.pi / 4) | (
                np.maximum(rate[1:], rate[:-1]) * np.abs(np.diff(pts)) > 1.0))
            if bad.size == 0:
                return float(dphi.sum())
            mid = 0.5 * (pts[bad] + pts[bad + 1])
            if (new := look(mid) if pts.size + bad.size <= top else None) is None:
                return None
            pts = np.insert(pts, bad + 1, mid)
            got = np.insert(sign, bad + 1, new[0]), np.insert(rate, bad + 1, new[1])
    return None


def _count_right_of(p: _Problem, sigma: float) -> int | None:
    """Count the roots with ``Re s > sigma`` around a rectangle (real data: its upper half)."""
    with np.errstate(over="ignore"):  # roots with Re s >= sigma have |s| <= R
        R = p.norms[0] + float(np.exp(-sigma * p.tau) @ p.norms[1])
    if not np.isfinite(R) or R * p.tau_max > 1e7:
        return None
    if sigma > R:
        return 0
    X, Y, n = max(R, sigma) * 1.25 + 1.0, R * 1.25 + 1.0, 16 + 2 * p.d
    lo = 0.0 if (real := not (np.iscomplexobj(p.A0) or np.iscomplexobj(p.Ak))) else -Y
    corners = [complex(X, lo), complex(X, Y), complex(sigma, Y), complex(sigma, lo)]
    counts = [n, n, n + 2 * (Y - lo) * p.tau_max]  # ~12 points a turn of exp(-s tau_max)
    if not real:
        corners, counts = [*corners, complex(X, lo)], [*counts, n]
    path = [a + (b - a) * np.linspace(0.0, 1.0, max(int(m), 2))[:-1]
            for a, b, m in zip(corners[:-1], corners[1:], counts, strict=True)]
    change = _phase_change(p, np.concatenate([*path, corners[-1:]]))
    return None if change is None else round(change / (np.pi if real else 2 * np.pi))


def _take(values: np.ndarray, mult: np.ndarray, k: int) -> int:
    """Return how many leading entries hold ``k`` roots without cutting a tie in ``Re``."""
    n = min(int(np.searchsorted(np.cumsum(mult), k)) + 1, values.size)
    while n < values.size and abs(values[n].real - values[n - 1].real) <= 1e-10 * max(
            1.0, abs(values[n - 1])):
        n += 1
    return n


def _simple(s: np.ndarray, mu: np.ndarray, idx: Any) -> list[tuple]:
    return [(complex(s[a].real, 0.0) if mu[a].imag == 0 else complex(s[a]), 1, 0.0) for a in idx]


def _multiple_root(p: _Problem, mu: np.ndarray, g: np.ndarray, good: np.ndarray,
                   polished: np.ndarray, used: np.ndarray) -> list[tuple] | str:
    """Count the roots near a cluster: as many as estimates: multiple; 0: spurious; more: merge."""
    c = None
    for _ in range(4):
        centre = complex(mu[g].mean())
        scale = max(1.0, abs(centre))
        centre = complex(centre.real, 0.0) if abs(centre.imag) <= 1e-12 * scale else centre
        others = np.abs(np.delete(mu, g) - centre)
        others = np.append(others, 2 * abs(centre.imag)) if centre.imag else others
        limit = 0.3 * float(others.min()) if others.size else scale
        radius = min(max(10.0 * float(np.abs(mu[g] - centre).max()), 1e-8 * scale), limit)
        c = _phase_change(p, centre + radius * np.exp(1j * np.linspace(0, 2 * np.pi, 65)))
        c = None if c is None else round(c / (2 * np.pi))
        used[g] = c is not None and (c in (0, len(g)) or (c < len(g) and good[g].sum() == c))
        if c == len(g):
            return [(centre, len(g), radius)]
        if used[g].all():  # nothing, or the polished members
            return _simple(polished, mu, g[good[g] & (mu[g].imag >= 0)]) if c else []
        if c is None or c < len(g) or c > mu.size:
            break
        g = np.argsort(np.abs(mu - centre))[:c]
    return f"argument principle counts {c} roots near {cnum(complex(mu[g].mean()))}, " \
           f"expected {len(g)}"


def _polished(p: _Problem, M: int, k: int) -> list[tuple] | str:
    """Return ``(value, multiplicity, disc radius)`` of one collocation's roots Newton polished."""
    mu_all = _generator_eigenvalues(p, M)
    if p.rho * p.tau_max < _SHORT_DELAY:
        mu_all = _by_real(np.concatenate([np.linalg.eigvals(p.A0 + p.Ak.sum(axis=0)),
                                          mu_all[np.abs(mu_all) > 2 * p.rho]]))
    n = min(mu_all.size, 2 * k + 4)
    while n < mu_all.size and (mu_all[n].real == mu_all[n - 1].real or np.abs(
            mu_all[:n] - mu_all[n]).min() <= _CLUSTER_TOL * max(1.0, abs(mu_all[n]))):
        n += 1  # keep conjugate partners and clusters together
    mu = mu_all[:n]
    s, _, conv = _newton(p, mu)
    good = conv & (np.abs(s - mu) <= _MOVE_TOL * np.maximum(1.0, np.abs(mu)))
    found, used = [], np.zeros(mu.size, dtype=bool)
    big = np.maximum(1.0, np.maximum.outer(np.abs(mu), np.abs(mu)))  # single-linkage clusters
    label = connected_components(np.abs(np.subtract.outer(mu, mu)) <= _CLUSTER_TOL * big)[1]
    for g in sorted((np.flatnonzero(label == c).tolist() for c in set(label)), key=min):
        centre = complex(mu[g].mean())
        if used[g].any() or centre.imag < -1e-12 * max(1.0, abs(centre)):
            continue  # merged into a cluster before, or the mirror image of an upper one
        sep = np.abs(np.subtract.outer(s[g], s[g])) + np.diag(np.full(len(g), np.inf))
        if len(g) == 1 or (good[g].all() and sep.min() > 1e-7 * max(1.0, abs(centre))):
            found += _simple(s, mu, [a for a in g if good[a] and not (mu[a].imag < 0 and
                                                                     len(g) > 1)])
        elif isinstance(multiple := _multiple_root(p, mu, np.array(g), good, s, used), str):
            return multiple
        else:
            found += multiple
    return found


def _attempt(p: _Problem, M: int, k: int, tau: np.ndarray) -> _CharacteristicRoots | str:
    if isinstance(found := _polished(p, M, k), str):
        return found
    found = sorted(found + [(z.conjugate(), m, r) for z, m, r in found if z.imag > 0],
                   key=lambda e: (-e[0].real, -e[0].imag))
    values = np.array([e[0] for e in found], dtype=complex)
    mult = np.array([e[1] for e in found], dtype=int)
    if (first := _take(values, mult, k)) == 0:
        return "no estimate could be polished"
    complete = int(mult[:first].sum()) >= k
    for n in [first] if complete else sorted({first, _take(values, mult, 1)}, reverse=True):
        gap = 0.5 * float(values[n - 1].real - values[n].real) if n < values.size else math.inf
        sigma = float(values[n - 1].real) - min(0.01 * max(1.0, abs(values[n - 1])), gap)
        counted, expected = _count_right_of(p, sigma), int(mult[:n].sum())
        if counted == expected:
            roots, multiple = np.repeat(values[:n], mult[:n]), tuple(e for e in found[:n]
                                                                     if e[1] > 1)
            err = _ROOT_RTOL * p.scale(roots)
            for value, _, radius in multiple:
                for z in (complex(value), complex(value).conjugate()):
                    near = np.abs(roots - z) <= 1e-12 * max(1.0, abs(z))
                    err[near] = np.maximum(err[near], radius)
            residual = float(_newton(p, values[:n][mult[:n] == 1], 0)[1].max(initial=0.0))
            return _CharacteristicRoots(roots, tau, M, residual, multiple, sigma, counted,
                                       complete, err)
    return (f"argument principle counts {counted} roots right of Re s = {sigma:.6g}, the "
            f"collocation found {expected}")


@dataclass(frozen=True)
class _CharacteristicRoots:
    """Rightmost characteristic roots for constant delays, with the checks they passed.

    Attributes
    ----------
    roots, errors, delays, nodes, residual, multiple, sigma, counted, complete
        The roots by decreasing real part (``m``-fold: ``m`` times) and their accuracy; the
        delays; ``M`` (0: eigenvalues); the largest relative residual; each ``(value, m,
        radius)``; ``counted`` roots right of ``Re s = sigma``; whether ``k`` were found.

    Examples
    --------
    >>> from lessonlib.dde import LinearDDE
    >>> res = characteristic_roots(LinearDDE([[0.0]], [[[-1.0]]]), 1.0, k=2)  # W_j(-1)
    >>> res.verdict.status, round(res.abscissa, 4), res.counted
    ('stable', -0.3181, 2)
    """

    roots: np.ndarray
    delays: np.ndarray
    nodes: int
    residual: float
    multiple: tuple[tuple[complex, int, float], ...]
    sigma: float
    counted: int
    complete: bool
    errors: np.ndarray

    @property
    def abscissa(self) -> float:
        """Spectral abscissa ``max Re s`` (negative: exponentially stable)."""
        return float(self.roots.real.max())

    @property
    def tolerance(self) -> float:
        """Accuracy of the abscissa: the error bound of the rightmost root."""
        return float(self.errors[int(np.argmax(self.roots.real))])

    @property
    def stable(self) -> bool:
        """True only when certainly stable: every ``Re s`` below minus its accuracy."""
        return bool(np.all(self.roots.real < -self.errors))

    @property
    def status(self) -> str:
        """Return ``"stable"``, ``"unstable"`` or ``"marginal ..."`` (on the axis, to accuracy)."""
        return _UNSTABLE if np.any(self.roots.real > self.errors) else \
            _STABLE if self.stable else _MARGINAL

    @property
    def verdict(self) -> Verdict:
        """Exponential stability (consensus) for these delays: holds True, False or None."""
        status, top = self.status, complex(self.roots[int(np.argmax(self.roots.real))])
        where = (f"spectral abscissa {num(self.abscissa, 6)} (rightmost root {cnum(top, 6)}), "
                 f"accuracy {num(self.tolerance, 2)}")
        sentence = {_STABLE: f"every root has Re s < 0: {where}",
                    _UNSTABLE: f"a root has Re s > 0: {where}",
                    _MARGINAL: f"a root lies on the imaginary axis to within its accuracy "
                               f"({where}): which side cannot be decided"}[status]
        return Verdict(status, {_STABLE: True, _UNSTABLE: False}.get(status), sentence, {
            "abscissa": self.abscissa, "tolerance": self.tolerance, "rightmost_root": top,
            "delays": tuple(map(float, self.delays))}, subject="constant delays")

    def _table(self) -> tuple[str, list[list[str]]]:
        rows, i = [], 0
        while i < self.roots.size:
            z = self.roots[i]
            m = next((m for v, m, _ in self.multiple if abs(v - z) <= 1e-12 * max(1, abs(z))), 1)
            rows, i = [*rows, [cnum(z, 8), num(z.real, 6), str(m)]], i + m
        how = (f"certified with M = {self.nodes} Chebyshev intervals: {self.counted} roots "
               f"right of Re s = {num(self.sigma, 4)} by the argument principle"
               if self.nodes else "no delayed term: matrix eigenvalues")
        part = "" if self.complete else "; fewer than asked (the others lie far left)"
        return (f"{self.roots.size} rightmost roots for delays "
                f"{np.round(self.delays, 6).tolist()}: {self.status}, spectral abscissa "
                f"{num(self.abscissa, 6)} ± {num(self.tolerance, 2)}; {how}{part}"), rows

    def __repr__(self) -> str:
        head, rows = self._table()
        return head + "\n" + text_table(["root", "Re", "multiplicity"], rows)

    def _repr_html_(self) -> str:
        return html_table(["root", "Re", "multiplicity"], *self._table()[::-1])


def _eig_seconds(m: float) -> float:  # numpy's eigvals of a real m x m matrix: ~3 m^3 flops
    return 3.0 * m ** 3 / _guard.FLOPS + 1e-4


def _count_seconds(d: int, rho: float, tau_max: float) -> float:  # one argument-principle count
    return 4 * (3 * (16 + 2 * d) + 2.5 * (rho + 1) * tau_max) * (3 * d ** 3 / _guard.FLOPS + 2e-5)


def _plan(d: int, rho: float, tau_max: float, k: int) -> tuple[list[int], int, float, float]:
    """Return the ``M`` expected, the most tried, their seconds and bytes."""
    need = math.ceil(min(rho * tau_max, 10**9)) + 10  # a huge delay: refused by its cost
    plan = [_NODES_START]  # k roots rarely need beyond M = 2 pi k + 12 (measured)
    while plan[-1] < min(need, math.ceil(2 * math.pi * k) + 12):
        plan.append(math.ceil(1.5 * plan[-1]))
    seconds = sum(_eig_seconds((M + 1) * d) + 60 * d ** 3 / _guard.FLOPS for M in plan)
    return (plan, max(_M_MIN_TOP, 2 * need), seconds + 2 * _count_seconds(d, rho, tau_max),
            16.0 * ((plan[-1] + 1) * d) ** 2)


def _estimate(system: _Dde, tau: np.ndarray, k: int = 6) -> tuple[str, float, float]:
    d, rho, tau_max = _dim(system), _rho_bound(system, tau), float(tau.max(initial=0.0))
    if rho * tau_max <= _TINY_DELAY:
        return f"the eigenvalues of {d} relative states", 3 * _eig_seconds(d), 32.0 * d * d
    plan, _, seconds, nbytes = _plan(d, rho, tau_max, k)
    return (f"{k} characteristic roots of {d} relative states with delays up to {tau_max:.4g} "
            f"(collocations up to M = {plan[-1]}, a matrix of {(plan[-1] + 1) * d}, and two "
            "argument-principle counts)"), seconds, nbytes + 8.0 * (len(_groups(tau)) + 2) * d * d


def characteristic_roots(system: _System, delays: ArrayLike, k: int = 6) -> _CharacteristicRoots:
    r"""Return the ``k`` rightmost roots of eq. (7)'s ``det Delta(s) = 0``, certified.

    Raises ``ValueError`` naming a bad argument (``TooLarge``: over the cost limits), or
    ``RuntimeError`` if not even the rightmost roots can be certified.

    Parameters
    ----------
    system : MultiAgentSystem, examples.Example or LinearDDE
        The system (its relative-state system, Lemma 1) or a delay equation.
    delays : float or array_like, shape (r,)
        Constant delays ``tau_k >= 0`` in Procedure 1 order (a scalar: all equal).
    k : int
        How many roots (ties and multiple roots: :class:`CharacteristicRoots`).

    Examples
    --------
    >>> from lessonlib.dde import LinearDDE  # x' = -x(t - 1/e): the double root -e
    >>> res = characteristic_roots(LinearDDE([[0.0]], [[[-1.0]]]), 0.36787944117144233, k=2)
    >>> [(round(z.real, 6), m) for z, m, _ in res.multiple]
    [(-2.718282, 2)]
    """
    system = _dde(system)
    tau, k = per_edge("delays", delays, system.r), integer("k", k, minimum=1)
    _guard.check(*_estimate(system, tau, k))
    return _roots(system, tau, k)


def _roots(system: _Dde, tau: np.ndarray, k: int) -> _CharacteristicRoots:
    p = _problem(system, tau)
    if p.tau.size and p.rho * p.tau_max <= _TINY_DELAY:
        p = _Problem(p.A0 + p.Ak.sum(axis=0), p.Ak[:0], p.tau[:0])
    if not p.tau.size:  # matrix eigenvalues, accurate to _EIG_FACTOR eps ||A|| cond_i
        ev, vl, vr = scipy.linalg.eig(p.A0, left=True, right=True)
        cond = np.linalg.norm(vl, axis=0) * np.linalg.norm(vr, axis=0) / np.maximum(
            np.abs(np.einsum("ij,ij->j", vl.conj(), vr)), 1e-300)
        err = np.maximum(_EIG_FACTOR * _EPS * max(1.0, float(np.linalg.norm(p.A0, 2))) *
                         np.minimum(cond, 1e300), _ROOT_RTOL * np.maximum(1.0, np.abs(ev)))
        order = np.lexsort((-ev.imag, -ev.real))
        n = _take(ev[order], np.ones(ev.size, dtype=int), k)
        return _CharacteristicRoots(ev[order][:n].astype(complex), tau, 0, 0.0, (), -math.inf, n,
                                   True, err[order][:n])
    plan, top, _, _ = _plan(p.d, p.rho, p.tau_max, k)
    M, why, partial, retries = _NODES_START, "", None, 0
    while M <= top:
        if M > plan[-1]:
            _guard.check(f"a collocation with M = {M} for {p.d} relative states",
                         _eig_seconds((M + 1) * p.d), 16.0 * ((M + 1) * p.d) ** 2)
        if isinstance(res := _attempt(p, M, k, tau), str):
            why = res
        elif res.complete:
            return res
        else:
            partial = res if partial is None or res.roots.size > partial.roots.size else partial
            if (retries := retries + 1) >= 3:  # three refinements did not certify the far roots
                return partial
        M = math.ceil(1.5 * M)
    if partial is not None:
        return partial
    raise RuntimeError(f"could not certify the rightmost roots for delays {tau.tolist()} "
                       f"(up to M = {M} Chebyshev intervals): {why}")


def rightmost_roots(system: _System, delays: ArrayLike, k: int = 6) -> np.ndarray:
    """Return the ``k`` rightmost characteristic roots for constant delays, certified.

    Examples
    --------
    >>> import lessonlib as ll
    >>> rightmost_roots(ll.examples.repaired(), 0.2, k=2).shape
    (2,)
    """
    return characteristic_roots(system, delays, k).roots


def spectral_abscissa(system: _System, delays: ArrayLike) -> float:
    """Return ``max Re s``: negative exactly when eq. (7) is stable (consensus) for these delays.

    Examples
    --------
    >>> from lessonlib.dde import LinearDDE  # x' = -x(t - tau): stable for tau < pi / 2
    >>> spectral_abscissa(LinearDDE([[0.0]], [[[-1.0]]]), 1.6) > 0
    True
    """
    return characteristic_roots(system, delays, 1).abscissa

