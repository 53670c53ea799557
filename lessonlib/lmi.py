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
from ._arrays import as_system, index, integer, per_edge
from ._cost import Cost, Progress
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
    solver: str = ""

    def __bool__(self) -> bool:
        return self.feasible

    @property
    def answer(self) -> str:
        """``"certified"``, ``"not certified"`` or ``"unknown (solver stopped: <status>)"``."""
        if self.feasible:
            return "certified"
        if not self.decided:
            return f"unknown (solver stopped: {self.solver or 'no answer'})"
        return "not certified"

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
            return Verdict("unknown", None, f"solver stopped: {self.solver or 'no answer'}; "
                           + self.status, evidence)
        return Verdict("not certified", False, self.status, evidence)


# ------------------------------------------------------------------------ validation
def validate_mu(system: MultiAgentSystem, mu: ArrayLike) -> np.ndarray:
    """Return ``mu`` as one rate bound per edge in ``[0, 1)``, or raise ``ValueError``."""
    m = per_edge("mu", mu, as_system(system).r)
    bad = np.flatnonzero((m < 0) | (m >= 1))
    if bad.size:
        k = int(bad[0])
        why = ("Theorem 1 needs tau_k'(t) <= mu_k < 1" if m[k] >= 1 else
               "a delay whose rate stays below a negative bound would become negative")
        raise ValueError(f"mu_{k + 1} = {m[k]:g} must lie in [0, 1): {why}")
    return m


def validate_taubar(system: MultiAgentSystem, taubar: ArrayLike) -> np.ndarray:
    """Return ``taubar`` as one non-negative bound per edge, or raise ``ValueError``."""
    t = per_edge("taubar", taubar, as_system(system).r)
    bad = np.flatnonzero(t < 0)
    if bad.size:
        k = int(bad[0])
        raise ValueError(f"taubar_{k + 1} = {t[k]:g} is negative; delay bounds must be >= 0")
    return t


def _validate_system(system: MultiAgentSystem) -> MultiAgentSystem:
    system = as_system(system)
    if system.N < 2:
        raise ValueError("Theorem 1 needs at least two agents (there are no relative states "
                         f"z_i = x_1 - x_(i+1) with N = {system.N})")
    if system.r < 1:
        raise ValueError("the graph has no edges, so there is no delay to certify")
    return system


def _slice_edges(k1: int, k2: int, r: int) -> tuple[int, int]:
    """Return two different 0-based edge indices of a 2-D slice, or raise naming them."""
    k1 = index("k1", k1, r, "edge index (0-based, Procedure 1 order)")
    k2 = index("k2", k2, r, "edge index (0-based, Procedure 1 order)")
    if k1 == k2:
        raise ValueError(f"k1 and k2 must be two different edges; got {k1} twice")
    return k1, k2


# --------------------------------------------------------------------------- the cost
#: cvxpy's compiler aborts the process (std::bad_alloc in its C++ core) when the ``I kron X``
#: form gets too large; measured on rings, stars, paths and complete graphs (n = 1..3,
#: benchmarks/limits.py): compiled at ``tri(m) * p * tri(n) * (N - 1) <= 2.6e8``, aborted from
#: ``4.6e8`` (``m`` the LMI's side, ``p`` the parameter entries, ``tri(x) = x (x + 1) / 2``).
KRON_COMPILE_LIMIT = 2.7e8
#: Measured solve costs (benchmarks/limits.py): seconds per cone row for the kron structure;
#: for full matrices ``FULL_SECONDS * variables ** FULL_POWER + FULL_ROW_SECONDS * variables
#: * rows`` (rings of 4 to 8 agents), and about ``FULL_BYTES`` of memory per (row x variable).
KRON_ROW_SECONDS, FULL_SECONDS, FULL_POWER, FULL_BYTES = 6e-5, 3.8e-8, 2.3, 40.0
FULL_ROW_SECONDS = 2.6e-6


def _tri(x: int) -> int:
    return x * (x + 1) // 2


def lmi_sizes(system: MultiAgentSystem, variant: str = "paper",
              structure: str = "kron") -> dict[str, int]:
    """Return the sizes of Theorem 1's LMI as solved, from the formulas (nothing is built).

    ``side``: the LMI given to the solver (``(r + 2)(N-1)n`` for the paper variant,
    ``(2r + 2)(N-1)n`` for the sound one, Gamma's block included), ``matrices``:
    ``1 + 2r + r(r-1)/2`` unknowns P, Q_k, R_k, S_kj, ``variables``: their scalar entries
    (plus the margin), ``rows``: the cone coordinates, ``parameters``: the entries of the
    taubar and mu parameters.

    Examples
    --------
    >>> import lessonlib as ll
    >>> z = lmi_sizes(ll.examples.repaired(), "sound")
    >>> z["side"], z["matrices"], z["variables"]
    (32, 10, 31)
    """
    system = as_system(system)
    check_options(variant, structure)
    r, n, copies = system.r, system.n, system.N - 1
    d = copies * n
    size = n if structure == "kron" else d
    pairs_ = r * (r - 1) // 2
    matrices = 1 + 2 * r + pairs_
    side = (r + 2) * d if variant == "paper" else (2 * r + 2) * d
    return {"side": side, "matrices": matrices, "variables": matrices * _tri(size) + 1,
            "rows": matrices * _tri(size) + _tri(side) + 1,
            "parameters": 2 * (r + pairs_) + r, "copies": copies, "n": n}


def lmi_cost(system: MultiAgentSystem, variant: str = "paper", structure: str = "kron",
             checks: int = 1) -> Cost:
    """Return the estimated cost of compiling Theorem 1's LMI and solving it ``checks`` times.

    Raises ``ValueError`` when the ``I kron X`` form is beyond what cvxpy can compile (its
    compiler would abort the process): no option lifts that limit.

    Examples
    --------
    >>> import lessonlib as ll
    >>> cost = lmi_cost(ll.examples.repaired())
    >>> cost.seconds < 1
    True
    """
    z = lmi_sizes(system, variant, structure)
    rows, nvar = z["rows"], z["variables"]
    detail = (f"an LMI of side {z['side']} in {nvar} scalar variables ({z['matrices']} "
              f"matrices, {variant}/{structure}), {rows} cone rows")
    if structure == "kron":
        load = _tri(z["side"]) * z["parameters"] * _tri(z["n"]) * z["copies"]
        if load > KRON_COMPILE_LIMIT:
            raise ValueError(
                f"lmi.check: {detail}: beyond what cvxpy can compile in the I kron X form "
                f"(size measure {load:.3g} > {KRON_COMPILE_LIMIT:.3g}: its compiler aborts "
                "the whole process there, std::bad_alloc). No option lifts it: use fewer "
                "agents or edges (the structure 'full' compiles larger graphs, but solves "
                "slowly)")
        solve = 0.01 + KRON_ROW_SECONDS * rows
        nbytes = 1500.0 * rows
    else:
        solve = 0.01 + FULL_SECONDS * nvar ** FULL_POWER + FULL_ROW_SECONDS * nvar * rows
        nbytes = FULL_BYTES * rows * nvar
    compile_ = 0.3 + 2e-5 * rows
    if checks > 1:
        detail = f"about {checks} LMI checks, each {detail}"
    return Cost("lmi.check", compile_ + checks * solve, detail, nbytes)


def _search_checks(alpha_max: float, tol: float) -> int:
    """About how many checks a bisection search makes: bracketing, then halving to ``tol``."""
    ratio = min(max(alpha_max / tol, 1.0), 2.0 ** 1000)  # at most ~1000 halvings of a double
    return 8 + max(0, math.ceil(math.log2(ratio)))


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
    allow_large : bool
        Compiling and one check are estimated first (:func:`lmi_cost`); above the default
        limits of :mod:`lessonlib._cost` the LMI is refused with the estimate unless this
        is True. Sizes cvxpy cannot compile are refused whatever it says.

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
                 time_limit: float = 60.0, allow_large: bool = False) -> None:
        system = _validate_system(system)
        check_options(variant, structure)
        lmi_cost(system, variant, structure).check(allow_large)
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
                             total_time=time.perf_counter() - t0, solver=sol.status)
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
                         **base, total_time=time.perf_counter() - t0, verification=ver,
                         solver=sol.status)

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
    system = as_system(system)
    tb = validate_taubar(system, taubar)
    m = validate_mu(system, mu)
    certificate = theorem1.check_certificate(system, certificate)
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
        hat = theorem1.gamma_hat(system, certificate, tb / alpha)
        hat_min = float(np.linalg.eigvalsh(hat).min())
        gamma_ok = hat_min > tol
        min_gamma = hat_min * alpha ** 2
    else:
        gamma_ok, min_gamma = True, float(np.linalg.eigvalsh(B.Gamma).min())
    passed = min_var > tol and max_compact < -tol and gamma_ok
    return Verification(passed, min_var, max_compact, max_lmi, min_gamma, tol)


def compiled(system: MultiAgentSystem, variant: str = "paper",
             structure: str = "kron", *, allow_large: bool = False) -> Theorem1:
    """Return the compiled :class:`Theorem1` for these options (cached by system identity).

    The LMI is estimated first (:func:`lmi_cost`; ``allow_large=True`` lifts the default
    limits).
    """
    system = _validate_system(system)
    check_options(variant, structure)
    lmi_cost(system, variant, structure).check(allow_large)
    return _compiled(system, variant, structure)


@lru_cache(maxsize=8)
def _compiled(system: MultiAgentSystem, variant: str, structure: str) -> Theorem1:
    return Theorem1(system, variant, structure, allow_large=True)  # estimated by compiled()


def check(system: MultiAgentSystem, taubar: ArrayLike, mu: ArrayLike, variant: str = "paper",
          structure: str = "kron", *, allow_large: bool = False) -> LMIResult:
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
    allow_large : bool
        The LMI is estimated first (:func:`lmi_cost`): above the default limits of
        :mod:`lessonlib._cost` it is refused with the estimate unless this is True.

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
    system = _validate_system(system)
    check_options(variant, structure)
    return compiled(system, variant, structure, allow_large=allow_large).check(taubar, mu)


# ---------------------------------------------------------------- largest delay bounds
@dataclass(frozen=True)
class Bisection:
    """Result of a search along ``taubar = base + alpha * direction``.

    ``alpha`` is the largest certified scale found (0.0 when none), within ``tol``;
    ``capped`` is true when ``alpha_max`` itself was certified (then ``alpha = alpha_max``:
    the LMI may certify more, the search did not look); ``checks`` counts the LMI solves;
    ``undecided`` lists the scales whose check decided nothing (a solver stopped by a
    limit) and ``stopped`` their solver statuses. The search treats such a scale as not
    certified, so ``alpha`` stays a certified bound, but a larger one may exist:
    ``decided`` is False when an undecided check lies below every scale shown not certified.
    """

    alpha: float
    tol: float
    checks: int
    capped: bool = False
    undecided: tuple[float, ...] = ()
    refuted: float = math.inf
    stopped: tuple[str, ...] = ()

    @property
    def decided(self) -> bool:
        """False when a check that decided nothing could have raised the bound."""
        return not any(u < self.refuted for u in self.undecided)


class CertifiedBound(float):
    """A largest certified delay bound (a float) with how far the search could decide it.

    Attributes
    ----------
    decided : bool
        False when a solver stopped by a limit left a larger bound undecided: the value is
        then a certified lower bound of what Theorem 1 certifies, not its limit.
    capped : bool
        True when the search limit ``alpha_max`` itself is certified: the value is
        ``alpha_max`` and the LMI may certify larger bounds (raise ``alpha_max``).
    checks : int
        LMI solves used.
    reason : str
        One sentence saying which.

    Examples
    --------
    >>> bound = CertifiedBound(0.25, decided=False, reason="the solver stopped at 0.3")
    >>> float(bound), bound.decided
    (0.25, False)
    """

    decided: bool
    capped: bool
    checks: int
    reason: str

    def __new__(cls, value: float, decided: bool = True, capped: bool = False,
                checks: int = 0, reason: str = "") -> CertifiedBound:
        """Wrap ``value`` with what the search could decide."""
        obj = super().__new__(cls, value)
        obj.decided, obj.capped, obj.checks, obj.reason = bool(decided), bool(capped), \
            int(checks), reason
        return obj

    @classmethod
    def of(cls, found: Bisection, alpha_max: float) -> CertifiedBound:
        """Return the bound of a :class:`Bisection`, with a sentence."""
        if found.capped:
            reason = (f"alpha_max = {num(alpha_max)} itself is certified: Theorem 1 may certify "
                      "larger bounds too (raise alpha_max to search further)")
        elif not found.decided:
            where = ", ".join(num(u) for u in sorted(found.undecided)[:4])
            reason = (f"certified up to {num(found.alpha)}, but the solver stopped "
                      f"({', '.join(sorted(set(found.stopped))) or 'no answer'}) at alpha = "
                      f"{where}: larger bounds may be certified too (an undecided check is "
                      "not 'not certified')")
        elif found.alpha == 0:
            reason = "no positive bound is certified"
        else:
            reason = f"certified up to {num(found.alpha)} (within {num(found.tol)})"
        if found.capped and not found.decided:
            reason += "; some checks were undecided (solver stopped)"
        return cls(found.alpha, found.decided, found.capped, found.checks, reason)

    def __repr__(self) -> str:
        return f"CertifiedBound({float(self)!r}: {self.reason})"


def _direction(system: MultiAgentSystem, direction: ArrayLike | None) -> np.ndarray:
    d = np.ones(system.r) if direction is None else per_edge("direction", direction, system.r)
    if np.any(d < 0) or not np.any(d > 0):
        raise ValueError(f"direction must be non-negative with a positive entry; got {d}")
    return d


def _limits(tol: float, alpha_max: float) -> tuple[float, float]:
    """Check a search's ``tol`` and ``alpha_max``: positive finite numbers, named if not."""
    out = []
    for name, value in (("tol", tol), ("alpha_max", alpha_max)):
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a positive number; got {value!r}") from None
        if not (math.isfinite(x) and x > 0):
            raise ValueError(f"{name} must be a positive finite number; got {value!r}")
        out.append(x)
    return out[0], out[1]


class _Search:
    """The checks of one search: certified / not certified / undecided, recorded."""

    def __init__(self, problem: Theorem1, taubar: Callable[[float], np.ndarray],
                 mu: np.ndarray, progress: Progress | None = None, expected: int = 1) -> None:
        self.problem, self.taubar, self.mu = problem, taubar, mu
        self.undecided: list[float] = []
        self.stopped: list[str] = []
        self.refuted = math.inf
        self.progress, self.expected, self.done = progress, max(1, expected), 0

    def __call__(self, alpha: float) -> bool | None:
        return self._record(alpha, self.problem.check(self.taubar(alpha), self.mu))

    def at_zero(self) -> bool | None:
        """Check ``taubar = 0``, remembered by the problem (every search starts there)."""
        return self._record(0.0, self.problem.check_at_zero(self.mu))

    def _record(self, alpha: float, res: LMIResult) -> bool | None:
        self.done += 1
        if self.progress is not None:
            self.progress(min(0.99, self.done / self.expected),
                          f"check {self.done} at alpha = {alpha:.4g}")
        if not res.decided:
            self.undecided.append(float(alpha))
            self.stopped.append(res.solver)
            return None
        if not res.feasible:
            self.refuted = min(self.refuted, float(alpha))
        return res.feasible

    def result(self, found: Bisection) -> Bisection:
        return Bisection(found.alpha, found.tol, found.checks, found.capped,
                         tuple(self.undecided), self.refuted, tuple(self.stopped))


def refine(feasible: Callable[[float], bool | None], lo: float, hi: float, tol: float) -> float:
    """Bisect between a certified ``lo`` and an uncertified ``hi`` until ``hi - lo <= tol``.

    ``feasible`` may return ``None`` (undecided); that counts as not certified here, so the
    result is always a certified value (the caller records the undecided ones).
    """
    while hi - lo > tol:
        mid = (lo + hi) / 2
        if feasible(mid) is True:
            lo = mid
        else:
            hi = mid
    return lo


def bisect(feasible: Callable[[float], bool | None], tol: float, alpha_max: float,
           start: float | None = None) -> Bisection:
    """Largest ``alpha`` in ``(0, alpha_max]`` with ``feasible(alpha)``, assuming an interval.

    Assumes the certified set is an interval ``(0, alpha*)``. Along rays through the origin
    this is exact for Theorem 1: if a certificate works at ``alpha`` it works at every smaller
    scale, because ``Gamma(alpha) = alpha^2 Gamma(1)`` and ``xi^T Gamma xi >= 0`` (tests check it
    on grids). Brackets by doubling or halving from ``start``, then bisects to ``tol``.

    ``feasible`` returns True, False, or None for a check that decided nothing (a stopped
    solver), which is treated as not certified so that ``alpha`` is always certified. When
    ``alpha_max`` itself is certified the result is ``alpha_max`` with ``capped=True``: a
    certificate there proves every smaller scale and nothing beyond it.
    """
    tol, alpha_max = _limits(tol, alpha_max)
    count = 0

    def f(a: float) -> bool:
        nonlocal count
        count += 1
        return feasible(a) is True

    a = min(start or max(tol, alpha_max / 64), alpha_max)
    if f(a):  # certified at the first trial: double until not
        lo = a
        while True:
            if lo >= alpha_max:
                return Bisection(alpha_max, tol, count, capped=True)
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
    alpha_max: float = 100.0, base: ArrayLike | None = None, *, allow_large: bool = False,
    progress: Progress | None = None,
) -> Bisection:
    """Search ``taubar = base + alpha * direction``; :func:`max_delay` with the details."""
    system = _validate_system(system)
    check_options(variant, structure)
    tol, alpha_max = _limits(tol, alpha_max)
    d = _direction(system, direction)
    b = np.zeros(system.r) if base is None else validate_taubar(system, base)
    m = validate_mu(system, mu)
    count = _search_checks(alpha_max, tol)
    cost = lmi_cost(system, variant, structure, count)
    cost = Cost("max_delay", cost.seconds, cost.detail, cost.nbytes)
    cost.check(allow_large)
    problem = compiled(system, variant, structure, allow_large=True)
    search = _Search(problem, lambda a: b + a * d, m, cost.reporter(progress), count)
    if base is None:
        at_zero = search.at_zero()
        if at_zero is not True:
            # A certificate at any alpha > 0 satisfies Pi + alpha^2 xi^T Gamma(d) xi < 0, hence
            # Pi < 0, which is the check at taubar = 0: one solve settles "nothing certified"
            # (or, when that solve is undecided, leaves everything undecided)
            return search.result(Bisection(0.0, tol, 1))
    found = bisect(search, tol, alpha_max)
    return search.result(Bisection(found.alpha, found.tol, found.checks + (base is None),
                                   found.capped))


def max_delay(
    system: MultiAgentSystem, mu: ArrayLike, direction: ArrayLike | None = None,
    variant: str = "paper", structure: str = "kron", tol: float = 1e-3,
    alpha_max: float = 100.0, *, allow_large: bool = False, progress: Progress | None = None,
) -> CertifiedBound:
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
        Upper end of the search, positive and finite. When it is certified itself the
        result is ``alpha_max`` with ``.capped`` True: a certificate there proves every
        smaller scale and nothing beyond it, so infinity is never claimed.
    allow_large, progress
        The search is estimated first (about ``8 + log2(alpha_max / tol)`` checks of
        :func:`lmi_cost`); above the default limits of :mod:`lessonlib._cost` it is refused
        with the estimate unless ``allow_large``; ``progress(fraction, text)`` after each
        check (a long allowed search prints its progress by default).

    Returns
    -------
    CertifiedBound
        A float: ``alpha`` within ``tol`` below the boundary, 0.0 when no positive alpha >= tol
        is certified; ``.decided`` is False when a solver stopped by its limit left larger
        bounds undecided (the value is then a certified lower bound), ``.reason`` says so.
        Bisection assumes the certified set is an interval, which holds along rays through
        the origin (see :func:`bisect`).

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> bound = max_delay(ex.system, ex.mu, variant="sound", tol=1e-2)
    >>> 0.1 < bound < 0.3, bound.decided
    (True, True)
    """
    _, alpha_max = _limits(tol, alpha_max)
    found = max_delay_search(system, mu, direction, variant, structure, tol, alpha_max,
                             allow_large=allow_large, progress=progress)
    return CertifiedBound.of(found, alpha_max)


def max_delay_edge(
    system: MultiAgentSystem, mu: ArrayLike, k: int, taubar: ArrayLike | None = None,
    variant: str = "paper", structure: str = "kron", tol: float = 1e-3,
    alpha_max: float = 100.0, grid: int = 16, *, allow_large: bool = False,
    progress: Progress | None = None,
) -> CertifiedBound:
    """Largest certified ``taubar_k`` (0-based ``k``) with the other bounds held at ``taubar``.

    This ray does not start at the origin and the S_kj weights (taubar_k - taubar_j)^2 are
    not monotone along it, so the certified set need not be an interval: the search first
    scans ``grid`` points of ``[0, alpha_max']`` (``alpha_max'`` found by doubling) and bisects
    the first change from certified to not certified. The result is a
    :class:`CertifiedBound` (``alpha_max`` with ``.capped`` when that is certified; not
    ``.decided`` when an undecided check could have changed it). Estimated first, like
    :func:`max_delay` (``allow_large``, ``progress``).
    """
    system = _validate_system(system)
    check_options(variant, structure)
    tol, alpha_max = _limits(tol, alpha_max)
    k = index("k", k, system.r, "edge index (0-based, Procedure 1 order)")
    grid = integer("grid", grid, minimum=1)
    base = np.zeros(system.r) if taubar is None else validate_taubar(system, taubar).copy()
    base[k] = 0.0
    m = validate_mu(system, mu)
    expected = grid + 2 * _search_checks(alpha_max, tol)
    cost = lmi_cost(system, variant, structure, expected)
    cost = Cost("max_delay_edge", cost.seconds, cost.detail, cost.nbytes)
    cost.check(allow_large)
    problem = compiled(system, variant, structure, allow_large=True)
    e = np.zeros(system.r)
    e[k] = 1.0
    search = _Search(problem, lambda a: base + a * e, m, cost.reporter(progress), expected)
    count = 0

    def ok(a: float) -> bool:
        nonlocal count
        count += 1
        return search(a) is True

    def done(alpha: float, capped: bool = False) -> CertifiedBound:
        # not interval-shaped: any undecided check leaves the answer undecided
        found = Bisection(alpha, tol, count, capped, tuple(search.undecided), math.inf,
                          tuple(search.stopped))
        return CertifiedBound.of(found, alpha_max)

    if not ok(0.0):
        return done(0.0)
    top = min(1.0, alpha_max)
    while ok(top):
        if top >= alpha_max:
            return done(alpha_max, capped=True)
        top = min(2 * top, alpha_max)
    lo = 0.0
    for a in np.linspace(0.0, top, grid + 1)[1:]:  # the first certified -> uncertified change
        if not ok(a):
            return done(refine(ok, lo, a, tol))
        lo = a
    return done(lo)  # the last grid point is top, not certified: unreachable in exact arithmetic


@dataclass(frozen=True)
class Region:
    """Boundary of the certified region in the (taubar_k1, taubar_k2) plane, along rays.

    ``angles`` (radians, in [0, pi/2]) and ``radii`` give the boundary in polar form;
    ``x``, ``y`` the same points in the plane (taubar_k1, taubar_k2); ``k1, k2`` are 0-based
    edge indices; ``others`` holds the fixed bounds of the other edges. ``decided`` is False
    on a ray where a stopped solver left a larger radius undecided, ``capped`` True where
    ``alpha_max`` itself was certified (the radius is then ``alpha_max``).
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
    decided: np.ndarray | None = None
    capped: np.ndarray | None = None


def region(
    system: MultiAgentSystem, mu: ArrayLike, k1: int = 0, k2: int = 1,
    taubar: ArrayLike | None = None, n_rays: int = 32, variant: str = "paper",
    structure: str = "kron", tol: float = 1e-3, alpha_max: float = 100.0, *,
    allow_large: bool = False, progress: Progress | None = None,
) -> Region:
    """Certified region in a 2-D slice: bisection along ``n_rays`` rays of the first quadrant.

    The other edges' bounds are held at ``taubar`` (default 0; entries k1, k2 are ignored).
    With them at 0 the rays go through the origin and bisection is exact (see :func:`bisect`);
    otherwise a ray whose start is not certified gets radius 0. Estimated first (rays times
    the checks of a search, :func:`lmi_cost`): ``allow_large`` lifts the default limits,
    ``progress(fraction, text)`` is called after each ray.
    """
    system = _validate_system(system)
    check_options(variant, structure)
    k1, k2 = _slice_edges(k1, k2, system.r)
    n_rays = integer("n_rays", n_rays, minimum=2)
    tol, alpha_max = _limits(tol, alpha_max)
    base = np.zeros(system.r) if taubar is None else validate_taubar(system, taubar).copy()
    base[[k1, k2]] = 0.0
    m = validate_mu(system, mu)
    per_ray = _search_checks(alpha_max, tol)
    cost = lmi_cost(system, variant, structure, n_rays * per_ray)
    cost = Cost("region", cost.seconds, f"{n_rays} rays of about {per_ray} checks: "
                + cost.detail, cost.nbytes)
    cost.check(allow_large)
    tell = cost.reporter(progress)
    problem = compiled(system, variant, structure, allow_large=True)
    angles = np.linspace(0.0, np.pi / 2, int(n_rays))
    radii = np.zeros_like(angles)
    decided = np.ones(angles.size, dtype=bool)
    capped = np.zeros(angles.size, dtype=bool)
    start = None
    for i, th in enumerate(angles):
        d = np.zeros(system.r)
        d[k1], d[k2] = np.cos(th), np.sin(th)
        search = _Search(problem, lambda a, d=d: base + a * d, m)
        res = search.result(bisect(search, tol, alpha_max, start=start))
        radii[i], decided[i], capped[i] = res.alpha, res.decided, res.capped
        start = res.alpha if 0 < res.alpha < alpha_max else None  # warm start the next ray
        if tell is not None:
            tell((i + 1) / angles.size, f"ray {i + 1} of {angles.size}")
    return Region(angles, radii, radii * np.cos(angles), radii * np.sin(angles), k1, k2,
                  base, variant, structure, decided, capped)


__all__ = [
    "MARGIN_TOL",
    "Bisection",
    "Blocks",
    "Certificate",
    "CertifiedBound",
    "LMIResult",
    "Region",
    "Theorem1",
    "Verification",
    "bisect",
    "block_labels",
    "blocks",
    "check",
    "compiled",
    "lmi_cost",
    "lmi_sizes",
    "max_delay",
    "max_delay_edge",
    "max_delay_search",
    "refine",
    "region",
    "verify",
]
