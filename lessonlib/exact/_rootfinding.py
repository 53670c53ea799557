"""The root-finding algorithm behind :func:`lessonlib.exact.spectrum.characteristic_roots`.

One attempt with ``M`` Chebyshev intervals: collocation estimates, Newton polishing,
clusters of estimates resolved into multiple roots by the argument principle, and a final
count of the roots right of a line ``Re s = sigma`` that must equal the number reported
(see the module docstring of :mod:`lessonlib.exact.spectrum`). Numerics in
:mod:`lessonlib.exact._collocation`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._format import cnum
from . import _collocation as col

#: Collocation estimates closer than this (relative to ``max(1, |s|)``) form a cluster.
CLUSTER_TOL = 1e-2
#: Newton may move a simple root's estimate at most this far (relative) before M grows.
MOVE_TOL = 1e-4
#: Below this ``rho tau_max`` (``rho = ||A0|| + sum_k ||A_k||``) the roots in ``|s| <= 2 rho``
#: are seeded from the eigenvalues of ``A0 + sum_k A_k`` instead of the collocation. The
#: collocation matrix has norm about ``M^2 / tau_max``, so its eigenvalues of size ``rho``
#: carry errors of about ``eps M^2 / (rho tau_max)`` relative (measured: 3e-3 at ``rho tau_max
#: = 2.3e-12`` with ``M = 12``, far beyond :data:`MOVE_TOL`, and growing ``M`` makes it
#: worse), while ``Delta(s) = s I - (A0 + sum_k A_k) + sum_k A_k (1 - e^{-s tau_k})`` differs
#: from the delay-free matrix by at most ``rho |s| tau_max e^{|s| tau_max}``: the roots there
#: sit within about ``cond rho tau_max |s|`` of those eigenvalues.
SHORT_DELAY = 1e-6


class Found(NamedTuple):
    """Roots of one successful attempt (as in :class:`.spectrum.CharacteristicRoots`)."""

    roots: np.ndarray
    residual: float
    multiple: tuple[tuple[complex, int, float], ...]
    sigma: float
    counted: int
    complete: bool


def take(values: np.ndarray, mult: np.ndarray, k: int) -> int:
    """How many leading entries hold ``k`` roots without cutting a tie in the real part."""
    total, n = 0, 0
    while n < values.size and total < k:
        total += mult[n]
        n += 1
    while n < values.size and abs(values[n].real - values[n - 1].real) <= 1e-10 * max(
        1.0, abs(values[n - 1])
    ):
        n += 1
    return n


def _clusters(mu: np.ndarray) -> list[list[int]]:
    """Single-linkage groups of estimates closer than ``CLUSTER_TOL max(1, |s|)``."""
    n = mu.size
    parent = list(range(n))

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    dist = np.abs(mu[:, None] - mu[None, :])
    tol = CLUSTER_TOL * np.maximum(1.0, np.maximum(np.abs(mu)[:, None], np.abs(mu)[None, :]))
    for a, b in zip(*np.nonzero(np.triu(dist <= tol, 1)), strict=True):
        parent[find(a)] = find(b)
    groups: dict[int, list[int]] = {}
    for a in range(n):
        groups.setdefault(find(a), []).append(a)
    return sorted(groups.values(), key=lambda g: g[0])


def _multiple_root(
    p: col.Problem, mu: np.ndarray, g: np.ndarray, used: np.ndarray, good: np.ndarray,
    polished: np.ndarray,
) -> list[tuple[complex, int, float]] | str:
    """Sort out a cluster of estimates that Newton did not resolve into distinct simple roots.

    The argument principle counts the roots in a disc around the centroid. ``m`` roots for
    ``m`` estimates: one root of multiplicity ``m`` at the centroid (the mean of a cluster
    of eigenvalues is far better conditioned than its members). 0 roots: a spurious
    cluster. Fewer roots than estimates: as many Newton-polished members as roots, if that
    many polished (the others are spurious). More roots: the grouping split one defective
    root (its estimates spread like ``eps^(1/m)``), so the nearest estimates are merged in
    and the count repeated. Returns the roots found (``(value, multiplicity, radius)``) or
    a reason string.
    """
    for _ in range(4):
        centre = complex(mu[g].mean())
        scale = max(1.0, abs(centre))
        if abs(centre.imag) <= 1e-12 * scale:
            centre = complex(centre.real, 0.0)
        spread = float(np.abs(mu[g] - centre).max())
        others = np.abs(np.delete(mu, g) - centre)
        if centre.imag:
            others = np.append(others, 2 * abs(centre.imag))
        limit = 0.3 * float(others.min()) if others.size else scale
        radius = min(max(10.0 * spread, 1e-8 * scale), limit)
        c = col.count_in_disc(p, centre, radius)
        if c == len(g):
            used[g] = True
            return [(centre, len(g), radius)]
        if c == 0:
            used[g] = True
            return []
        if c is not None and c < len(g) and good[g].sum() == c:
            used[g] = True
            keep = g[good[g] & (mu[g].imag >= 0)]
            return [(complex(polished[a].real, 0.0) if mu[a].imag == 0 else complex(polished[a]),
                     1, 0.0) for a in keep]
        if c is None or c < len(g) or c > mu.size:
            break
        g = np.argsort(np.abs(mu - centre))[:c]
    return f"argument principle counts {c} roots near {cnum(centre)}, expected {len(g)}"


def estimates(p: col.Problem, M: int) -> np.ndarray:
    """Root estimates sorted by decreasing real part: the collocation's eigenvalues.

    For short delays (``rho tau_max`` below :data:`SHORT_DELAY`) those in ``|s| <= 2 rho``
    are replaced by the eigenvalues of ``A0 + sum_k A_k``, which are closer there.
    """
    mu = col.generator_eigenvalues(p, M)
    if p.rho * p.tau_max >= SHORT_DELAY:
        return mu
    near = np.linalg.eigvals(p.A0 + p.Ak.sum(axis=0))
    mu = np.concatenate([near, mu[np.abs(mu) > 2.0 * p.rho]])
    return mu[np.lexsort((-mu.imag, -mu.real))]


def attempt(p: col.Problem, M: int, k: int) -> Found | str:
    """One collocation with ``M`` intervals, polished and checked; a reason string on failure.

    Estimates that Newton cannot polish (it fails or moves them by more than
    :data:`MOVE_TOL`) and clusters whose disc holds no root are spurious eigenvalues of the
    discretisation and are dropped; a true root that is dropped or missed shows up in the
    count check, which then fails and makes the caller refine.
    """
    mu_all = estimates(p, M)
    n_pool = min(mu_all.size, 2 * k + 4)
    while n_pool < mu_all.size and (  # keep conjugate partners and clusters together
        mu_all[n_pool].real == mu_all[n_pool - 1].real
        or np.abs(mu_all[:n_pool] - mu_all[n_pool]).min()
        <= CLUSTER_TOL * max(1.0, abs(mu_all[n_pool]))
    ):
        n_pool += 1
    mu = mu_all[:n_pool]
    pol = col.newton(p, mu)
    moved = np.abs(pol.s - mu) <= MOVE_TOL * np.maximum(1.0, np.abs(mu))
    good = pol.converged & moved
    found: list[tuple[complex, int, float]] = []  # value, multiplicity, disc radius
    used = np.zeros(mu.size, dtype=bool)
    for g in _clusters(mu):
        if used[g].any():
            continue
        centre = complex(mu[g].mean())
        if centre.imag < -1e-12 * max(1.0, abs(centre)):
            continue  # the mirror image of an upper cluster, added below
        scale = max(1.0, abs(centre))
        if len(g) > 1 and good[g].all():
            s = pol.s[g]
            sep = np.abs(s[:, None] - s[None, :])
            np.fill_diagonal(sep, np.inf)
            distinct = bool(sep.min() > 1e-7 * scale)
        else:
            distinct = len(g) == 1
        if distinct:
            used[g] = True
            for a in g:
                if not good[a] or (mu[a].imag < 0 and len(g) > 1):
                    continue  # spurious, or mirrored below
                z = complex(pol.s[a])
                found.append((complex(z.real, 0.0) if mu[a].imag == 0 else z, 1, 0.0))
            continue
        multiple = _multiple_root(p, mu, np.array(g), used, good, pol.s)
        if isinstance(multiple, str):
            return multiple
        if isinstance(multiple, list):
            found.extend(multiple)
    full = []
    for z, m, rad in found:
        full.append((z, m, rad))
        if z.imag > 0:
            full.append((z.conjugate(), m, rad))
    full.sort(key=lambda e: (-e[0].real, -e[0].imag))
    values = np.array([e[0] for e in full], dtype=complex)
    mult = np.array([e[1] for e in full], dtype=int)
    n = take(values, mult, k)
    complete = int(mult[:n].sum()) >= k
    if n == 0:
        return "no estimate could be polished"
    # too few polished: certify the rightmost group (or all that polished) on its own
    tries = [n] if complete else sorted({n, take(values, mult, 1)}, reverse=True)
    for n in tries:
        last = float(values[n - 1].real)
        delta = 0.01 * max(1.0, abs(values[n - 1]))
        if n < values.size:
            delta = min(delta, 0.5 * (last - float(values[n].real)))
        sigma = last - delta
        counted = col.count_right_of(p, sigma)
        expected = int(mult[:n].sum())
        if counted == expected:
            break
    else:
        return (f"argument principle counts {counted} roots right of Re s = {sigma:.6g}, "
                f"collocation found {expected}"
                + ("" if complete else f" (only {int(mult.sum())} estimates polished)"))
    simple = values[:n][mult[:n] == 1]
    residual = float(col.newton(p, simple, maxit=0).residual.max()) if simple.size else 0.0
    multiple = tuple((z, m, rad) for z, m, rad in full[:n] if m > 1)
    roots = np.repeat(values[:n], mult[:n])
    return Found(roots, residual, multiple, float(sigma), counted, complete)
