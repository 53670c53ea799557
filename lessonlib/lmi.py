"""Theorem 1 as a verified LMI engine: feasibility, largest certified delays, 2-D regions.

The LMI is written once, in cvxpy, by :func:`lessonlib.theorem1.model` (the paper's block
notation, eq. (8)); :class:`Theorem1` compiles it once per (system, variant, structure) and
each :meth:`Theorem1.check` sets the parameters for the new ``taubar`` and ``mu`` and calls
Clarabel directly (:mod:`lessonlib._conic`). The problem maximises a margin ``t`` (every
variable ``>= t I``, the LMI ``<= -t I``, the traces summing to 1), because the LMI is
homogeneous in its unknowns.

Feasibility is decided by two tests, both required:

1. the optimal margin exceeds :data:`MARGIN_TOL` (infeasible instances often have an
   optimum of exactly 0 -- e.g. when two taubar coincide, a point with only S_kj nonzero
   gives ``M <= 0`` -- and the solver then returns +-1e-10 at random);
2. an independent numpy verification of the returned matrices (:func:`verify`): every
   variable positive definite, ``Pi + xi^T Gamma xi`` negative definite and Gamma positive
   definite, with eigenvalues of the dense matrices of :func:`lessonlib.theorem1.blocks`.

A solver stopped by its iteration or time limit, or failing numerically, decides nothing:
the result says "unknown", distinct from "not certified".

The paper's ordering assumption (taubar_k >= taubar_j for k < j in V_4). Every S_kj term of
the printed LMI is symmetric in (k, j) -- the weight (taubar_k - taubar_j)^2 and the Jensen
block [[-S, S], [S, -S]] -- so the LMI itself does not depend on the ordering and is
evaluated as printed. The ordering only matters for the proof, whose V_4 step is not valid
in either ordering (``docs/errata.md``); the ``"paper"`` variant's status says when the
ordering is violated. The ``"sound"`` variant needs no ordering.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike

from . import theorem1
from ._arrays import per_edge
from ._format import num
from .system import MultiAgentSystem
from .theorem1 import Blocks, Certificate, block_labels, blocks, check_options, pairs
from .verdict import Verdict

#: The optimal margin (traces normalised to 1) must exceed this to count as feasible.
MARGIN_TOL = 1e-9
#: Verification tolerance, relative to the largest entry of the matrices checked.
VERIFY_RTOL = 1e-11


@dataclass(frozen=True)
class Verification:
    """Eigenvalue evidence for a certificate, computed with numpy from the dense matrices.

    Attributes
    ----------
    passed : bool
        All variables positive definite, ``Pi + xi^T Gamma xi`` and ``-Gamma`` negative definite.
    min_variable_eig : float
        Smallest eigenvalue over P, Q_k, R_k, S_kj.
    max_compact_eig : float
        Largest eigenvalue of ``Pi + xi^T Gamma xi``.
    max_lmi_eig : float
        Largest eigenvalue of the printed Schur-form matrix, eq. (8).
    min_gamma_eig : float
        Smallest eigenvalue of Gamma.
    tolerance : float
        The threshold used (relative to the size of the matrices).
    """

    passed: bool
    min_variable_eig: float
    max_compact_eig: float
    max_lmi_eig: float
    min_gamma_eig: float
    tolerance: float


@dataclass(frozen=True)
class LMIResult:
    """The answer to "is this taubar certified by Theorem 1?".

    Attributes
    ----------
    feasible : bool
        True only when the margin exceeds the threshold and the certificate passes the
        independent numpy verification.
    decided : bool
        False when the solver stopped (iteration or time limit) or failed: then nothing is
        known, which is not the same as "not certified".
    margin : float
        Optimal margin of the normalised formulation (positive when feasible).
    certificate : Certificate or None
        P, Q_k, R_k, S_kj when feasible.
    status : str
        What the solver said and what the verification found, in a sentence.
    taubar, mu : tuple of float
        The bounds checked.
    variant, structure : str
        The form of Theorem 1 used.
    solve_time, total_time : float
        Clarabel's own solve time and the total time of the check, in seconds.
    verification : Verification or None
        The eigenvalue evidence (None when the solver failed).
    """

    feasible: bool
    decided: bool
    margin: float
    certificate: Certificate | None
    status: str
    taubar: tuple[float, ...]
    mu: tuple[float, ...]
    variant: str
    structure: str
    solve_time: float
    total_time: float
    verification: Verification | None = field(default=None, repr=False)

    def __bool__(self) -> bool:
        return self.feasible

    @property
    def verdict(self) -> Verdict:
        """The answer as a :class:`lessonlib.verdict.Verdict`.

        A yes from the ``"paper"`` variant is marked unproven (its V_4 step has a gap).
        """
        evidence = {"margin": self.margin, "taubar": self.taubar, "mu": self.mu}
        if self.verification is not None:
            evidence["max_compact_eig"] = self.verification.max_compact_eig
        if self.feasible:
            proven = self.variant != "paper"
            word = "certified" if proven else "certified by the LMI as printed (proof has a gap)"
            return Verdict(word, True, self.status, evidence, proven=proven)
        if not self.decided:
            return Verdict("unknown", None, self.status, evidence)
        return Verdict("not certified", False, self.status, evidence)


# ------------------------------------------------------------------------ validation
def validate_mu(system: MultiAgentSystem, mu: ArrayLike) -> np.ndarray:
    """Return ``mu`` as one rate bound per edge in ``[0, 1)``, or raise ``ValueError``."""
    m = per_edge("mu", mu, system.r)
    bad = np.flatnonzero((m < 0) | (m >= 1))
    if bad.size:
        k = int(bad[0])
        why = ("Theorem 1 needs tau_k'(t) <= mu_k < 1" if m[k] >= 1 else
               "a delay whose rate stays below a negative bound would become negative")
        raise ValueError(f"mu_{k + 1} = {m[k]:g} must lie in [0, 1): {why}")
    return m


def validate_taubar(system: MultiAgentSystem, taubar: ArrayLike) -> np.ndarray:
    """Return ``taubar`` as one non-negative bound per edge, or raise ``ValueError``."""
    t = per_edge("taubar", taubar, system.r)
    bad = np.flatnonzero(t < 0)
    if bad.size:
        k = int(bad[0])
        raise ValueError(f"taubar_{k + 1} = {t[k]:g} is negative; delay bounds must be >= 0")
    return t


def _validate_system(system: MultiAgentSystem) -> None:
    if not isinstance(system, MultiAgentSystem):
        raise ValueError(f"expected a lessonlib.MultiAgentSystem; got {type(system).__name__}")
    if system.N < 2:
        raise ValueError("Theorem 1 needs at least two agents (there are no relative states "
                         f"z_i = x_1 - x_(i+1) with N = {system.N})")
    if system.r < 1:
        raise ValueError("the graph has no edges, so there is no delay to certify")


# ------------------------------------------------------------------------- the engine
class Theorem1:
    """Theorem 1 for one system, variant and structure, compiled once for every taubar and mu.

    Parameters
    ----------
    system : MultiAgentSystem
        The agents, gain and graph.
    variant : {"paper", "sound"}
        The LMI as printed, or with Lemma 2 applied to V_4 as it stands.
    structure : {"kron", "full"}
        ``I kron X`` matrices as printed, or full symmetric matrices.
    max_iter, time_limit : int, float
        Clarabel's iteration and time limits (seconds) for each check.

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> engine = Theorem1(ex.system, "sound")
    >>> engine.check(0.1, ex.mu).feasible, engine.check(0.5, ex.mu).feasible
    (True, False)
    """

    def __init__(self, system: MultiAgentSystem, variant: str = "paper",
                 structure: str = "kron", *, max_iter: int = 200,
                 time_limit: float = 60.0) -> None:
        _validate_system(system)
        check_options(variant, structure)
        self.system, self.variant, self.structure = system, variant, structure
        self.max_iter, self.time_limit = int(max_iter), float(time_limit)
        self.model = theorem1.model(system, variant, structure)
        self._compiled = self.model.compile()
        self._at_zero: dict[tuple[float, ...], LMIResult] = {}  # by mu: every search asks it

    @property
    def lmi_size(self) -> int:
        """Side of the printed LMI, eq. (8): ``(2r + 2)(N-1)n``."""
        return (2 * self.system.r + 2) * (self.system.N - 1) * self.system.n

    @property
    def solved_size(self) -> int:
        """Side of the LMI given to the solver (``(r + 2)(N-1)n`` for the paper variant)."""
        return max(c.shape[0] for c in self.model.problem.constraints[:-1])

    @property
    def n_variables(self) -> int:
        """Number of scalar decision variables (plus one for the margin)."""
        return self._compiled.shape[1] - 1

    def check(self, taubar: ArrayLike, mu: ArrayLike) -> LMIResult:
        """Decide whether Theorem 1 certifies the bounds ``taubar`` (and rate bounds ``mu``)."""
        t0 = time.perf_counter()
        tb = validate_taubar(self.system, taubar)
        m = validate_mu(self.system, mu)
        sol = self.model.solve(self._compiled, tb, m, max_iter=self.max_iter,
                               time_limit=self.time_limit)
        notes = self._notes(tb)
        base = dict(taubar=tuple(float(v) for v in tb), mu=tuple(float(v) for v in m),
                    variant=self.variant, structure=self.structure, solve_time=sol.solve_time)
        if not sol.solved or not np.isfinite(sol.margin):
            why = ("it hit its limit" if sol.stopped else "it failed")
            status = f"unknown: the solver stopped with status {sol.status} ({why})" + notes
            return LMIResult(False, False, sol.margin, None, status, **base,
                             total_time=time.perf_counter() - t0)
        cert = self._certificate(sol.matrices)
        ver = verify(self.system, cert, tb, m, self.variant)
        feasible = sol.margin > MARGIN_TOL and ver.passed
        if feasible:
            status = (f"certified: {sol.status}, margin {num(sol.margin)}; verified with numpy "
                      f"(largest eig of Pi + xi^T Gamma xi {num(ver.max_compact_eig)}, smallest "
                      f"eig of the variables {num(ver.min_variable_eig)})")
        elif sol.margin <= MARGIN_TOL:
            status = (f"not certified: the optimal margin {sol.margin:.3g} is not above "
                      f"{MARGIN_TOL:g} ({sol.status})")
        else:
            status = (f"not certified: the solver reported margin {num(sol.margin)} but the "
                      f"numpy check failed (largest eig of Pi + xi^T Gamma xi "
                      f"{num(ver.max_compact_eig)}, smallest eig of the variables "
                      f"{num(ver.min_variable_eig)}, tolerance {ver.tolerance:.2g})")
        return LMIResult(feasible, True, sol.margin, cert if feasible else None, status + notes,
                         **base, total_time=time.perf_counter() - t0, verification=ver)

    def check_at_zero(self, mu: ArrayLike) -> LMIResult:
        """Check ``taubar = 0`` (i.e. ``Pi < 0``), once per ``mu``: every search starts there."""
        m = validate_mu(self.system, mu)
        key = tuple(m.tolist())
        if key not in self._at_zero:
            self._at_zero[key] = self.check(np.zeros(self.system.r), m)
        return self._at_zero[key]

    def _certificate(self, mats: dict[str, np.ndarray]) -> Certificate:
        r = self.system.r
        return Certificate(mats["P"], tuple(mats[f"Q{k + 1}"] for k in range(r)),
                           tuple(mats[f"R{k + 1}"] for k in range(r)),
                           {(k, j): mats[f"S{k + 1}{j + 1}"] for k, j in pairs(r)},
                           self.structure)

    def _notes(self, taubar: np.ndarray) -> str:
        out = ""
        if not np.any(taubar > 0):
            out += ("; all taubar = 0: Gamma = 0 and the printed Schur form degenerates, so "
                    "this is the compact form Pi < 0")
        if self.variant == "paper" and self.system.r > 1:
            bad = [(k + 1, j + 1) for k, j in pairs(self.system.r) if taubar[k] < taubar[j]]
            if bad:
                out += (f"; the paper's ordering taubar_k >= taubar_j (k < j) fails for "
                        f"{bad[:3]}{'...' if len(bad) > 3 else ''}: the printed LMI is "
                        "symmetric in each pair so it is evaluated as printed, but its V4 "
                        "step is unproven in any ordering (use variant='sound')")
        return out


def verify(system: MultiAgentSystem, certificate: Certificate, taubar: ArrayLike,
           mu: ArrayLike, variant: str = "paper") -> Verification:
    """Check a certificate with numpy eigenvalues of the dense matrices of Theorem 1.

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> result = check(ex.system, 0.1, ex.mu)
    >>> verify(ex.system, result.certificate, 0.1, ex.mu).passed
    True
    """
    tb = validate_taubar(system, taubar)
    m = validate_mu(system, mu)
    mats = list(certificate.matrices().values())
    for name, X in certificate.matrices().items():
        if not np.allclose(X, X.T, rtol=0, atol=VERIFY_RTOL * max(1.0, float(np.abs(X).max()))):
            raise ValueError(f"certificate matrix {name} is not symmetric")
    B = blocks(system, certificate, tb, m, variant)
    min_var = min(float(np.linalg.eigvalsh(X).min()) for X in mats)
    max_compact = float(np.linalg.eigvalsh(B.compact).max())
    max_lmi = float(np.linalg.eigvalsh(B.M).max())
    min_gamma = float(np.linalg.eigvalsh(B.Gamma).min())
    scale = max(1.0, float(np.abs(B.compact).max()), max(float(np.abs(X).max()) for X in mats))
    tol = VERIFY_RTOL * scale
    gamma_ok = min_gamma > tol * float(np.max(tb) ** 2) if np.any(tb > 0) else True
    passed = min_var > tol and max_compact < -tol and gamma_ok
    return Verification(passed, min_var, max_compact, max_lmi, min_gamma, tol)


@lru_cache(maxsize=8)
def compiled(system: MultiAgentSystem, variant: str = "paper",
             structure: str = "kron") -> Theorem1:
    """Return the compiled :class:`Theorem1` for these options (cached by system identity)."""
    return Theorem1(system, variant, structure)


def check(system: MultiAgentSystem, taubar: ArrayLike, mu: ArrayLike, variant: str = "paper",
          structure: str = "kron") -> LMIResult:
    """Decide whether Theorem 1 certifies ``taubar`` with delay-rate bounds ``mu``.

    Parameters
    ----------
    system : MultiAgentSystem
        The agents, gain and graph (N >= 2, at least one edge).
    taubar : float or sequence of float
        Delay bounds, one per edge in Procedure 1 order (a scalar applies to every edge).
    mu : float or sequence of float
        Delay-rate bounds in ``[0, 1)``, one per edge.
    variant : {"paper", "sound"}
        As printed, or with the V_4 step repaired.
    structure : {"kron", "full"}
        ``I kron X`` as printed, or full matrices.

    Returns
    -------
    LMIResult
        ``.feasible`` is true only for a verified certificate; ``.verdict`` says it in words.

    Raises
    ------
    ValueError
        For mu outside [0, 1), negative taubar, lengths that do not match the number of
        edges, a single agent, no edges, or unknown variant/structure names.

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> check(ex.system, 0.1, ex.mu, variant="sound").verdict.status
    'certified'
    >>> check(ex.system, 0.1, ex.mu).verdict.status
    'certified by the LMI as printed (proof has a gap)'
    """
    _validate_system(system)
    check_options(variant, structure)
    return compiled(system, variant, structure).check(taubar, mu)


# ---------------------------------------------------------------- largest delay bounds
@dataclass(frozen=True)
class Bisection:
    """Result of a search along ``taubar = base + alpha * direction``.

    ``alpha`` is the largest certified scale found (0.0 when none), within ``tol``;
    ``unbounded`` is true when ``alpha_max`` itself was certified (then alpha = inf);
    ``checks`` counts the LMI solves.
    """

    alpha: float
    tol: float
    checks: int
    unbounded: bool = False


def _direction(system: MultiAgentSystem, direction: ArrayLike | None) -> np.ndarray:
    d = np.ones(system.r) if direction is None else per_edge("direction", direction, system.r)
    if np.any(d < 0) or not np.any(d > 0):
        raise ValueError(f"direction must be non-negative with a positive entry; got {d}")
    return d


def refine(feasible: Callable[[float], bool], lo: float, hi: float, tol: float) -> float:
    """Bisect between a certified ``lo`` and an uncertified ``hi`` until ``hi - lo <= tol``."""
    while hi - lo > tol:
        mid = (lo + hi) / 2
        if feasible(mid):
            lo = mid
        else:
            hi = mid
    return lo


def bisect(feasible: Callable[[float], bool], tol: float, alpha_max: float,
           start: float | None = None) -> Bisection:
    """Largest ``alpha`` in ``(0, alpha_max]`` with ``feasible(alpha)``, assuming an interval.

    Assumes the certified set is an interval ``(0, alpha*)``. Along rays through the origin
    this is exact for Theorem 1: if a certificate works at ``alpha`` it works at every smaller
    scale, because ``Gamma(alpha) = alpha^2 Gamma(1)`` and ``xi^T Gamma xi >= 0`` (tests check it
    on grids). Brackets by doubling or halving from ``start``, then bisects to ``tol``.
    """
    if not (tol > 0 and math.isfinite(tol)):
        raise ValueError(f"tol must be a positive number; got {tol}")
    count = 0

    def f(a: float) -> bool:
        nonlocal count
        count += 1
        return feasible(a)

    a = min(start or max(tol, alpha_max / 64), alpha_max)
    if f(a):  # certified at the first trial: double until not
        lo = a
        while True:
            if lo >= alpha_max:
                return Bisection(math.inf, tol, count, unbounded=True)
            hi = min(2 * lo, alpha_max)
            if not f(hi):
                break
            lo = hi
    else:  # halve until certified
        hi = a
        while not f(hi / 2):
            hi /= 2
            if hi <= tol:
                return Bisection(0.0, tol, count)
        lo = hi / 2
    return Bisection(refine(f, lo, hi, tol), tol, count)


def max_delay_search(
    system: MultiAgentSystem, mu: ArrayLike, direction: ArrayLike | None = None,
    variant: str = "paper", structure: str = "kron", tol: float = 1e-3,
    alpha_max: float = 100.0, base: ArrayLike | None = None,
) -> Bisection:
    """Search ``taubar = base + alpha * direction``; :func:`max_delay` with the details."""
    _validate_system(system)
    check_options(variant, structure)
    d = _direction(system, direction)
    b = np.zeros(system.r) if base is None else validate_taubar(system, base)
    m = validate_mu(system, mu)
    problem = compiled(system, variant, structure)
    if base is None and not problem.check_at_zero(m).feasible:
        # A certificate at any alpha > 0 satisfies Pi + alpha^2 xi^T Gamma(d) xi < 0, hence
        # Pi < 0, which is the check at taubar = 0: one solve settles "nothing certified".
        return Bisection(0.0, tol, 1)
    found = bisect(lambda a: problem.check(b + a * d, m).feasible, tol, alpha_max)
    return Bisection(found.alpha, found.tol, found.checks + (base is None), found.unbounded)


def max_delay(
    system: MultiAgentSystem, mu: ArrayLike, direction: ArrayLike | None = None,
    variant: str = "paper", structure: str = "kron", tol: float = 1e-3,
    alpha_max: float = 100.0,
) -> float:
    """Largest ``alpha`` such that ``taubar = alpha * direction`` is certified by Theorem 1.

    Parameters
    ----------
    system : MultiAgentSystem
    mu : float or sequence of float
        Delay-rate bounds in [0, 1).
    direction : sequence of float, optional
        Used as given (not normalised); default all ones, i.e. one uniform bound.
    variant, structure : str
        See :func:`check`.
    tol : float
        Absolute tolerance on alpha.
    alpha_max : float
        Upper end of the search; ``math.inf`` is returned if it is certified.

    Returns
    -------
    float
        ``alpha`` within ``tol`` below the boundary, 0.0 when no positive alpha >= tol is
        certified. Bisection assumes the certified set is an interval, which holds along rays
        through the origin (see :func:`bisect`).
    """
    return max_delay_search(system, mu, direction, variant, structure, tol, alpha_max).alpha


def max_delay_edge(
    system: MultiAgentSystem, mu: ArrayLike, k: int, taubar: ArrayLike | None = None,
    variant: str = "paper", structure: str = "kron", tol: float = 1e-3,
    alpha_max: float = 100.0, grid: int = 16,
) -> float:
    """Largest certified ``taubar_k`` (0-based ``k``) with the other bounds held at ``taubar``.

    This ray does not start at the origin and the S_kj weights (taubar_k - taubar_j)^2 are
    not monotone along it, so the certified set need not be an interval: the search first
    scans ``grid`` points of ``[0, alpha_max']`` (``alpha_max'`` found by doubling) and bisects
    the first change from certified to not certified.
    """
    _validate_system(system)
    if not 0 <= int(k) < system.r:
        raise ValueError(f"edge index k = {k} is outside 0..{system.r - 1} (0-based)")
    base = np.zeros(system.r) if taubar is None else validate_taubar(system, taubar).copy()
    base[int(k)] = 0.0
    m = validate_mu(system, mu)
    problem = compiled(system, variant, structure)
    e = np.zeros(system.r)
    e[int(k)] = 1.0

    def ok(a: float) -> bool:
        return problem.check(base + a * e, m).feasible

    if not ok(0.0):
        return 0.0
    top = min(1.0, alpha_max)
    while ok(top):
        if top >= alpha_max:
            return math.inf
        top = min(2 * top, alpha_max)
    lo = 0.0
    for a in np.linspace(0.0, top, grid + 1)[1:]:  # the first certified -> uncertified change
        if not ok(a):
            return refine(ok, lo, a, tol)
        lo = a
    raise AssertionError("unreachable: the last grid point is not certified")


@dataclass(frozen=True)
class Region:
    """Boundary of the certified region in the (taubar_k1, taubar_k2) plane, along rays.

    ``angles`` (radians, in [0, pi/2]) and ``radii`` give the boundary in polar form;
    ``x``, ``y`` the same points in the plane (taubar_k1, taubar_k2); ``k1, k2`` are 0-based
    edge indices; ``others`` holds the fixed bounds of the other edges.
    """

    angles: np.ndarray
    radii: np.ndarray
    x: np.ndarray
    y: np.ndarray
    k1: int
    k2: int
    others: np.ndarray
    variant: str
    structure: str


def region(
    system: MultiAgentSystem, mu: ArrayLike, k1: int = 0, k2: int = 1,
    taubar: ArrayLike | None = None, n_rays: int = 32, variant: str = "paper",
    structure: str = "kron", tol: float = 1e-3, alpha_max: float = 100.0,
    progress: Callable[[int, int], None] | None = None,
) -> Region:
    """Certified region in a 2-D slice: bisection along ``n_rays`` rays of the first quadrant.

    The other edges' bounds are held at ``taubar`` (default 0; entries k1, k2 are ignored).
    With them at 0 the rays go through the origin and bisection is exact (see :func:`bisect`);
    otherwise a ray whose start is not certified gets radius 0. ``progress(i, n_rays)``, if
    given, is called after the i-th ray (for a progress display; it must not raise).
    """
    _validate_system(system)
    check_options(variant, structure)
    k1, k2 = int(k1), int(k2)
    if k1 == k2 or not (0 <= k1 < system.r and 0 <= k2 < system.r):
        raise ValueError(f"k1 and k2 must be two different edges in 0..{system.r - 1}; "
                         f"got {k1}, {k2}")
    base = np.zeros(system.r) if taubar is None else validate_taubar(system, taubar).copy()
    base[[k1, k2]] = 0.0
    m = validate_mu(system, mu)
    problem = compiled(system, variant, structure)
    angles = np.linspace(0.0, np.pi / 2, int(n_rays))
    radii = np.zeros_like(angles)
    start = None
    for i, th in enumerate(angles):
        d = np.zeros(system.r)
        d[k1], d[k2] = np.cos(th), np.sin(th)
        res = bisect(lambda a, d=d: problem.check(base + a * d, m).feasible, tol, alpha_max,
                     start=start)
        radii[i] = res.alpha
        start = res.alpha if 0 < res.alpha < math.inf else None  # warm start the next ray
        if progress is not None:
            progress(i + 1, angles.size)
    return Region(angles, radii, radii * np.cos(angles), radii * np.sin(angles), k1, k2,
                  base, variant, structure)


__all__ = [
    "MARGIN_TOL", "Bisection", "Blocks", "Certificate", "LMIResult", "Region", "Theorem1",
    "Verification", "bisect", "block_labels", "blocks", "check", "compiled", "max_delay",
    "max_delay_edge", "max_delay_search", "refine", "region", "verify",
]
