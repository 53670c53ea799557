"""One verified LMI engine for every form: feasibility, largest certified delays, 2-D regions.

The forms (``variant``):

==============  ============================================================  ==============
variant         the LMI                                                        delays
==============  ============================================================  ==============
``"paper"``     Theorem 1 as printed, eq. (8) (:func:`lessonlib.theorem1.model`)  time-varying
``"sound"``     Theorem 1 with the V_4 step repaired (``docs/errata.md``)         time-varying
``"wirtinger"`` Jensen (``order=0``) or Wirtinger (``order=1``) with reciprocal  time-varying
                convexity (:mod:`lessonlib.hierarchy.wirtinger`)
``"legendre"``  the Bessel-Legendre hierarchy of order N                        constant
                (:mod:`lessonlib.hierarchy.legendre`, ``mu = 0``)
==============  ============================================================  ==============

each in the structure ``"kron"`` (every matrix ``I kron X``, as printed) or ``"full"``.
Each form is written once, in cvxpy, as a :class:`lessonlib._conic.LMIModel`; :class:`Engine`
compiles it once per (system, variant, structure, order) and each :meth:`Engine.check` sets
the parameters for the new ``taubar`` and ``mu`` and calls Clarabel directly
(:mod:`lessonlib._conic`). The problem maximises a margin ``t`` (every Lyapunov matrix
``>= t I``, every LMI ``<= -t I``, the traces summing to 1), because the LMIs are homogeneous
in their unknowns.

Feasibility is decided by two tests, both required:

1. the optimal margin exceeds :data:`MARGIN_TOL` (infeasible instances often have an
   optimum of exactly 0 -- e.g. when two taubar coincide, a point with only S_kj nonzero
   gives ``M <= 0`` -- and the solver then returns +-1e-10 at random);
2. an independent numpy verification of the returned matrices (the model's ``verify``:
   :func:`lessonlib.theorem1.verify` on the dense matrices of
   :func:`lessonlib.theorem1.blocks` for Theorem 1, the hierarchy's own numpy assembly of
   its LMIs for the others): every Lyapunov matrix positive definite, every LMI negative
   definite.

A solver stopped by its iteration or time limit, or failing numerically, decides nothing:
the result says "unknown", distinct from "not certified". Only the ``"paper"`` variant's yes
is unproven (its V_4 step has a gap); the other forms are sound.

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
from ._certify import MARGIN_TOL, VERIFY_RTOL, Verification, validate_mu, validate_taubar
from ._certify import validate_system as _validate_system
from ._conic import LMIModel
from ._cost import Cost, Progress
from ._format import num
from .hierarchy import STRUCTURES, legendre, wirtinger
from .hierarchy import Certificate as HierarchyCertificate
from .system import MultiAgentSystem
from .theorem1 import Blocks, Certificate, block_labels, blocks, pairs
from .verdict import Verdict

VARIANTS = ("paper", "sound", "wirtinger", "legendre")
"""Every form the engine checks (module docstring)."""
ORDERS = {"wirtinger": wirtinger.ORDERS, "legendre": legendre.ORDERS}
"""The orders each form of the hierarchy accepts (Theorem 1 has none)."""
DEFAULT_ORDER = {"wirtinger": 1, "legendre": 2}
"""The order used when ``order`` is not given."""


def check_form(variant: str, structure: str, order: int | None = None,
               certify: str = "segment") -> int | None:
    """Check the names of a form; return its order (``None`` for Theorem 1).

    Raises ``ValueError`` naming the argument: an unknown variant or structure, an order for
    Theorem 1 (it has none), an order outside the form's range, or ``certify`` other than
    ``"segment"`` for a form other than ``"legendre"``.

    Examples
    --------
    >>> check_form("legendre", "kron"), check_form("wirtinger", "full", 0)
    (2, 0)
    >>> check_form("paper", "kron") is None
    True
    """
    if not isinstance(variant, str) or variant not in VARIANTS:
        raise ValueError(f"variant must be one of {VARIANTS}; got {variant!r}")
    if not isinstance(structure, str) or structure not in STRUCTURES:
        raise ValueError(f"structure must be one of {STRUCTURES}; got {structure!r}")
    if not isinstance(certify, str):
        raise ValueError(f"certify must be a name ('segment', 'box', 'point'); got {certify!r}")
    if variant == "legendre":
        legendre.check_certify(certify)
    elif certify != "segment":
        raise ValueError(f"certify = {certify!r} applies to variant='legendre' only (the other "
                         "forms certify every delay below taubar)")
    if variant in theorem1.VARIANTS:
        if order is not None:
            raise ValueError(f"order = {order!r}: Theorem 1 (variant={variant!r}) has no order; "
                             "orders belong to variant='wirtinger' (0, 1) and 'legendre' (0..)")
        return None
    if order is None:
        return DEFAULT_ORDER[variant]
    low, high = ORDERS[variant]
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 0:
        raise ValueError(f"order must be a non-negative integer; got {order!r}")
    if not low <= order <= high:
        raise ValueError(f"the {variant} form has orders {low}..{high}; got order = {order}"
                         + (" (variant='legendre' has the higher orders)"
                            if variant == "wirtinger" else ""))
    return int(order)


def form_model(system: MultiAgentSystem, variant: str = "paper", structure: str = "kron",
               order: int | None = None, certify: str = "segment") -> LMIModel:
    """Return the cvxpy model of a form (not compiled): what :class:`Engine` solves.

    Examples
    --------
    Theorem 1 as printed solves one LMI of side ``(r + 2)(N-1)n = 20`` for the paper's
    example (the ``z(t - taubar_k)`` rows dropped by their exact Schur complement); the
    Wirtinger form of order 1 has one LMI per vertex of the delay box:

    >>> from lessonlib import examples
    >>> s = examples.repaired().system
    >>> form_model(s).lmi_sizes
    (20,)
    >>> m = form_model(s, "wirtinger", "kron", order=1)
    >>> len(m.lmi_sizes), sorted(m.matrices)[:3]
    (8, ['P', 'Q1', 'Q2'])
    """
    order = check_form(variant, structure, order, certify)
    if variant in theorem1.VARIANTS:
        return theorem1.model(system, variant, structure)
    if variant == "wirtinger":
        return wirtinger.model(system, structure, order)
    return legendre.model(system, structure, order, certify)


def form_name(variant: str, structure: str, order: int | None = None,
              certify: str = "segment") -> str:
    """Return a short label of a form: ``"sound/kron"``, ``"legendre N=2/full"``, ...

    Examples
    --------
    >>> form_name("legendre", "full", 2), form_name("paper", "kron")
    ('legendre N=2/full', 'paper/kron')
    """
    head = variant if order is None else f"{variant} N={order}"
    tail = "" if certify == "segment" else f" ({certify})"
    return f"{head}/{structure}{tail}"


@dataclass(frozen=True)
class LMIResult:
    """The answer to "is this taubar certified by this form?".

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
        The matrices when feasible: a :class:`lessonlib.theorem1.Certificate` (P, Q_k, R_k,
        S_kj) for Theorem 1, a :class:`lessonlib.hierarchy.Certificate` for the others.
    status : str
        What the solver said and what the verification found, in a sentence.
    taubar, mu : tuple of float
        The bounds checked.
    variant, structure : str
        The form used (:data:`VARIANTS`, ``"kron"`` or ``"full"``).
    solve_time, total_time : float
        Clarabel's own solve time and the total time of the check, in seconds.
    verification : Verification or None
        The eigenvalue evidence (None when the solver failed).
    order : int or None
        The order of the form (``None`` for Theorem 1).
    solver : str
        Clarabel's status word (``""`` when no solver ran).

    Examples
    --------
    >>> from lessonlib import examples
    >>> ex = examples.repaired()
    >>> yes, no = check(ex.system, 0.1, ex.mu, "sound"), check(ex.system, 0.5, ex.mu, "sound")
    >>> bool(yes), yes.answer, yes.form, yes.taubar
    (True, 'certified', 'sound/kron', (0.1, 0.1, 0.1))
    >>> yes.verification.passed, sorted(yes.certificate.matrices())[:3]
    (True, ['P', 'Q1', 'Q2'])
    >>> bool(no), no.decided, no.answer, no.certificate is None
    (False, True, 'not certified', True)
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
    order: int | None = None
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
    def form(self) -> str:
        """The form's label (:func:`form_name`)."""
        return form_name(self.variant, self.structure, self.order)

    @property
    def verdict(self) -> Verdict:
        """The answer as a :class:`lessonlib.verdict.Verdict`.

        A yes from the ``"paper"`` variant is marked unproven (its V_4 step has a gap); the
        other forms are sound, so their yes is proven.
        """
        evidence = {"margin": self.margin, "taubar": self.taubar, "mu": self.mu,
                    "form": self.form}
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


def lmi_sizes(system: MultiAgentSystem, variant: str = "paper", structure: str = "kron",
              order: int | None = None) -> dict[str, int]:
    """Return the sizes of a form's LMIs as solved.

    ``side``: the largest LMI given to the solver (``(r + 2)(N-1)n`` for the paper variant,
    ``(2r + 2)(N-1)n`` for the sound one, Gamma's block included), ``lmis``: how many LMIs,
    ``matrices``: the unknown matrices (``1 + 2r + r(r-1)/2`` P, Q_k, R_k, S_kj for
    Theorem 1), ``variables``: their scalar entries (plus the margin), ``rows``: the cone
    coordinates, ``parameters``: the entries of the taubar and mu parameters.

    Theorem 1's sizes come from the formulas (nothing is built). A form of the hierarchy is
    counted on its cvxpy model, built but not compiled (cheap beside compiling), once its
    side, from the blocks of its ``xi``, is known to fit in memory.

    Examples
    --------
    >>> import lessonlib as ll
    >>> z = lmi_sizes(ll.examples.repaired(), "sound")
    >>> z["side"], z["matrices"], z["variables"]
    (32, 10, 31)
    >>> lmi_sizes(ll.examples.repaired(), "legendre", "full", order=1)["lmis"]
    2
    """
    system = as_system(system)
    order = check_form(variant, structure, order)
    r, n, copies = system.r, system.n, system.N - 1
    d = copies * n
    size = n if structure == "kron" else d
    pairs_ = r * (r - 1) // 2
    if variant in theorem1.VARIANTS:
        matrices = 1 + 2 * r + pairs_
        side = (r + 2) * d if variant == "paper" else (2 * r + 2) * d
        return {"side": side, "lmis": 1, "matrices": matrices,
                "variables": matrices * _tri(size) + 1,
                "rows": matrices * _tri(size) + _tri(side) + 1,
                "parameters": 2 * (r + pairs_) + r, "copies": copies, "n": n}
    return dict(_hierarchy_sizes(system, variant, structure, order))


#: The largest LMI side a form of the hierarchy is built for (its dense blocks, of side^2
#: doubles, for each vertex LMI, would not fit in the memory limit beyond it).
HIERARCHY_SIDE_LIMIT = 4000


@lru_cache(maxsize=32)
def _hierarchy_sizes(system: MultiAgentSystem, variant: str, structure: str,
                     order: int) -> tuple[tuple[str, int], ...]:
    r, d = system.r, (system.N - 1) * system.n
    if variant == "wirtinger":
        blocks, lmis = len(wirtinger.signal_names(r, order)), len(wirtinger.corners(r, order))
    else:
        blocks, lmis = 1 + r + r * order, len(legendre.corners(r, "segment", order))
    if blocks * d > HIERARCHY_SIDE_LIMIT:
        raise ValueError(f"lmi: the {form_name(variant, structure, order)} form of this "
                         f"system has LMIs of side {blocks * d} ({blocks} blocks of "
                         f"(N-1)n = {d}), beyond the {HIERARCHY_SIDE_LIMIT} this library "
                         "builds: use fewer agents or edges, or a lower order")
    problem = form_model(system, variant, structure, order).problem
    variables = sum(_tri(v.shape[0]) if v.ndim == 2 and v.is_symmetric() else int(v.size)
                    for v in problem.variables())
    sides = [int(c.shape[0]) for c in problem.constraints if len(c.shape) == 2]
    rows = sum(_tri(s) for s in sides) + sum(int(c.size) for c in problem.constraints
                                             if len(c.shape) != 2)
    params = sum(int(p.size) for p in problem.parameters())
    return (("side", max(sides)), ("lmis", lmis), ("matrices", len(problem.variables()) - 1),
            ("variables", variables), ("rows", rows), ("parameters", params),
            ("copies", system.N - 1), ("n", system.n))


def lmi_cost(system: MultiAgentSystem, variant: str = "paper", structure: str = "kron",
             checks: int = 1, order: int | None = None) -> Cost:
    """Return the estimated cost of compiling a form's LMIs and solving them ``checks`` times.

    From :func:`lmi_sizes` and Clarabel's measured cost per variable and cone row
    (benchmarks/limits.py, on Theorem 1; the hierarchy's LMIs are the same kind of cones).
    Raises ``ValueError`` when the ``I kron X`` form is beyond what cvxpy can compile (its
    compiler would abort the process): no option lifts that limit.

    Examples
    --------
    >>> import lessonlib as ll
    >>> cost = lmi_cost(ll.examples.repaired())
    >>> cost.seconds < 1
    True
    """
    z = lmi_sizes(system, variant, structure, order)
    rows, nvar = z["rows"], z["variables"]
    detail = (f"{'an LMI' if z['lmis'] == 1 else str(z['lmis']) + ' LMIs'} of side "
              f"{z['side']} in {nvar} scalar variables ({z['matrices']} matrices, "
              f"{form_name(variant, structure, order)}), {rows} cone rows")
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
    """About how many checks a bisection search makes: bracketing, then halving to ``tol``.

    :func:`bisect` starts at ``alpha_max / 64``, brackets the boundary in a few doublings or
    halvings and then halves a bracket of about that size down to ``tol``: about
    ``2 + log2(alpha_max / (64 tol))`` checks. Measured on the repaired example (every form
    of Theorem 1, defaults ``alpha_max = 100``, ``tol = 1e-3``): 13 checks for
    ``max_delay``, 10 to 12 per ray of a 32-ray ``region`` (this gives 13).
    """
    ratio = min(max(alpha_max / (64 * tol), 1.0), 2.0 ** 1000)  # at most ~1000 halvings
    return 2 + math.ceil(math.log2(ratio))


#: About how many checks a Bessel-Legendre order climbs from the order below (:func:`climb`).
CLIMB_CHECKS = 8


def search_cost(system: MultiAgentSystem, variant: str = "paper", structure: str = "kron",
                order: int | None = None, tol: float = 1e-3, alpha_max: float = 100.0,
                rays: int = 1, name: str = "max_delay") -> Cost:
    """Return the estimated cost of searching ``rays`` rays from the origin with one form.

    A bisection (:func:`_search_checks` checks of :func:`lmi_cost`) for every form but the
    Bessel-Legendre orders ``N >= 1``, which bisect at order 0 and climb one order at a time
    (about :data:`CLIMB_CHECKS` checks per order, :func:`climb`).

    Examples
    --------
    >>> import lessonlib as ll
    >>> search_cost(ll.examples.repaired(), "sound", rays=4, name="region").seconds < 60
    True
    """
    order = check_form(variant, structure, order)
    checks = _search_checks(alpha_max, tol)
    if variant == "legendre" and order:
        parts = [lmi_cost(system, variant, structure, checks, 0)]
        parts += [lmi_cost(system, variant, structure, CLIMB_CHECKS, k)
                  for k in range(1, order + 1)]
        seconds = sum(c.seconds for c in parts)
        nbytes, detail = parts[-1].nbytes, (f"order 0 bisected ({checks} checks), then "
                                            f"{order} orders climbed: " + parts[-1].detail)
    else:
        one = lmi_cost(system, variant, structure, checks, order)
        seconds, nbytes, detail = one.seconds, one.nbytes, one.detail
    if rays > 1:
        detail = f"{rays} rays of " + detail
    return Cost(name, rays * seconds, detail, nbytes)


# ------------------------------------------------------------------------- the engine
class Engine:
    """One form for one system, compiled once, then checked for any ``taubar`` and ``mu``.

    Parameters
    ----------
    system : MultiAgentSystem
        The agents, gain and graph.
    variant : {"paper", "sound", "wirtinger", "legendre"}
        The form (module docstring).
    structure : {"kron", "full"}
        ``I kron X`` matrices as printed, or full symmetric matrices.
    order : int, optional
        The order of a form of the hierarchy (default :data:`DEFAULT_ORDER`); not accepted
        for Theorem 1.
    certify : {"segment", "box", "point"}
        For ``"legendre"`` only: which constant delays a yes proves
        (:mod:`lessonlib.hierarchy.legendre`); ``"segment"`` (every ``a taubar``,
        ``0 <= a <= 1``) is what the searches and the comparisons with exact limits need.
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
    >>> engine = Engine(ex.system, "sound")
    >>> engine.check(0.1, ex.mu).feasible, engine.check(0.5, ex.mu).feasible
    (True, False)
    >>> bessel = Engine(ex.system, "legendre", "full", order=1)
    >>> bessel.check(0.36, 0.0).verdict.status, bessel.lmi_sizes
    ('certified', (28, 28))
    """

    def __init__(self, system: MultiAgentSystem, variant: str = "paper",
                 structure: str = "kron", order: int | None = None, *,
                 certify: str = "segment", max_iter: int = 200,
                 time_limit: float = 60.0, allow_large: bool = False) -> None:
        system = _validate_system(system)
        self.order = check_form(variant, structure, order, certify)
        lmi_cost(system, variant, structure, order=self.order).check(allow_large)
        self.system, self.variant, self.structure = system, variant, structure
        self.certify = certify
        self.max_iter = integer("max_iter", max_iter, minimum=1)
        if (isinstance(time_limit, (bool, np.bool_))
                or not isinstance(time_limit, (int, float, np.integer, np.floating))
                or not time_limit > 0):  # inf is allowed: no limit
            raise ValueError(f"time_limit must be a number of seconds > 0; got {time_limit!r}")
        self.time_limit = float(time_limit)
        self.model = form_model(system, variant, structure, self.order, certify)
        self._compiled = self.model.compile()
        self._at_zero: dict[tuple[float, ...], LMIResult] = {}  # by mu: every search asks it
        self._searches: dict[tuple, Bisection] = {}  # rays through 0 already searched

    @property
    def form(self) -> str:
        """The form's label (:func:`form_name`)."""
        return form_name(self.variant, self.structure, self.order, self.certify)

    @property
    def lmi_size(self) -> int:
        """Side of the LMI as written (eq. (8): ``(2r + 2)(N-1)n`` for Theorem 1).

        For the hierarchy: the side of its largest LMI.
        """
        if self.variant in theorem1.VARIANTS:
            return (2 * self.system.r + 2) * (self.system.N - 1) * self.system.n
        return max(self.model.lmi_sizes)

    @property
    def solved_size(self) -> int:
        """Side of the largest LMI given to the solver (``(r + 2)(N-1)n`` for the paper)."""
        return max(self.model.lmi_sizes)

    @property
    def lmi_sizes(self) -> tuple[int, ...]:
        """Side of every LMI given to the solver (one per vertex of the form)."""
        return self.model.lmi_sizes

    @property
    def n_variables(self) -> int:
        """Number of scalar decision variables (plus one for the margin)."""
        return self._compiled.shape[1] - 1

    def check(self, taubar: ArrayLike, mu: ArrayLike) -> LMIResult:
        """Decide whether the form certifies the bounds ``taubar`` (and rate bounds ``mu``)."""
        t0 = time.perf_counter()
        tb = validate_taubar(self.system, taubar)
        m = validate_mu(self.system, mu)
        sol = self.model.solve(self._compiled, tb, m, max_iter=self.max_iter,
                               time_limit=self.time_limit)
        notes = self._notes(tb)
        base = dict(taubar=tuple(float(v) for v in tb), mu=tuple(float(v) for v in m),
                    variant=self.variant, structure=self.structure, solve_time=sol.solve_time,
                    order=self.order)
        if not sol.solved or not np.isfinite(sol.margin):
            why = ("it hit its limit" if sol.stopped else "it failed")
            status = f"unknown: the solver stopped with status {sol.status} ({why})" + notes
            return LMIResult(False, False, sol.margin, None, status, **base,
                             total_time=time.perf_counter() - t0, solver=sol.status)
        ver = self.model.verify(sol.matrices, tb, m)
        feasible = sol.margin > MARGIN_TOL and ver.passed
        what = ("Pi + xi^T Gamma xi" if self.variant in theorem1.VARIANTS else
                "the LMIs")
        if feasible:
            status = (f"certified: {sol.status}, margin {num(sol.margin)}; verified with numpy "
                      f"(largest eig of {what} {num(ver.max_compact_eig)}, smallest "
                      f"eig of the variables {num(ver.min_variable_eig)})")
        elif sol.margin <= MARGIN_TOL:
            status = (f"not certified: the optimal margin {sol.margin:.3g} is not above "
                      f"{MARGIN_TOL:g} ({sol.status})")
        else:
            status = (f"not certified: the solver reported margin {num(sol.margin)} but the "
                      f"numpy check failed (largest eig of {what} "
                      f"{num(ver.max_compact_eig)}, smallest eig of the variables "
                      f"{num(ver.min_variable_eig)}, tolerance {ver.tolerance:.2g})")
        cert = self.model.certificate(sol.matrices) if feasible else None
        return LMIResult(feasible, True, sol.margin, cert, status + notes,
                         **base, total_time=time.perf_counter() - t0, verification=ver,
                         solver=sol.status)

    def check_at_zero(self, mu: ArrayLike) -> LMIResult:
        """Check ``taubar = 0`` once per ``mu``: every search starts there."""
        m = validate_mu(self.system, mu)
        key = tuple(m.tolist())
        if key not in self._at_zero:
            self._at_zero[key] = self.check(np.zeros(self.system.r), m)
        return self._at_zero[key]

    def forget(self) -> None:
        """Forget the remembered ``taubar = 0`` checks and ray searches (to time a search)."""
        self._at_zero.clear()
        self._searches.clear()

    def _notes(self, taubar: np.ndarray) -> str:
        out = ""
        if self.variant not in theorem1.VARIANTS:
            return out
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


Theorem1 = Engine
"""The engine under the lessons' name: ``Theorem1(system, variant, structure)``."""


def verify(system: MultiAgentSystem, certificate: Certificate | HierarchyCertificate,
           taubar: ArrayLike, mu: ArrayLike, variant: str | None = None) -> Verification:
    """Check any form's certificate with numpy eigenvalues, independently of the solver.

    A :class:`lessonlib.theorem1.Certificate` is checked on the dense matrices of Theorem 1
    (:func:`lessonlib.theorem1.verify`, ``variant`` ``"paper"`` (default) or ``"sound"``); a
    :class:`lessonlib.hierarchy.Certificate` by its own form's numpy assembly (its form,
    structure and order are in the certificate; ``variant``, if given, must name that form).

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> result = check(ex.system, 0.1, ex.mu)
    >>> verify(ex.system, result.certificate, 0.1, ex.mu).passed
    True
    >>> bessel = check(ex.system, 0.2, 0.0, "legendre", "kron", order=1)
    >>> verify(ex.system, bessel.certificate, 0.2, 0.0).passed
    True
    """
    if isinstance(certificate, HierarchyCertificate):
        if variant not in (None, certificate.form):
            raise ValueError(f"the certificate belongs to variant {certificate.form!r}; "
                             f"got variant={variant!r}")
        mats = certificate.matrices()
        if certificate.form == "wirtinger":
            return wirtinger.verify(system, mats, taubar, mu, certificate.structure,
                                    certificate.order)
        return legendre.verify(system, mats, taubar, mu, certificate.structure,
                               certificate.order, certificate.certify or "segment")
    variant = "paper" if variant is None else variant
    if variant not in theorem1.VARIANTS:
        raise ValueError(f"a theorem1.Certificate is checked with variant 'paper' or 'sound'; "
                         f"got {variant!r}")
    return theorem1.verify(system, certificate, taubar, mu, variant)


@lru_cache(maxsize=32)  # a lesson uses about twenty forms and systems
def _compiled(system: MultiAgentSystem, variant: str, structure: str, order: int | None,
              certify: str) -> Engine:
    return Engine(system, variant, structure, order, certify=certify,
                  allow_large=True)  # estimated by compiled()


def compiled(system: MultiAgentSystem, variant: str = "paper", structure: str = "kron", *,
             order: int | None = None, certify: str = "segment",
             allow_large: bool = False) -> Engine:
    """Return the compiled :class:`Engine` for these options (cached by system identity).

    The LMI is estimated first (:func:`lmi_cost`; ``allow_large=True`` lifts the default
    limits).

    Examples
    --------
    One compilation per system and form, reused by every :func:`check` and search:

    >>> from lessonlib import examples
    >>> s = examples.repaired().system
    >>> engine = compiled(s, "sound")
    >>> engine is compiled(s, "sound"), engine.form, engine.lmi_size
    (True, 'sound/kron', 32)
    """
    system = _validate_system(system)
    order = check_form(variant, structure, order, certify)
    lmi_cost(system, variant, structure, order=order).check(allow_large)
    return _compiled(system, variant, structure, order, certify)


def check(system: MultiAgentSystem, taubar: ArrayLike, mu: ArrayLike, variant: str = "paper",
          structure: str = "kron", *, order: int | None = None,
          certify: str = "segment", allow_large: bool = False) -> LMIResult:
    """Decide whether a form certifies ``taubar`` with delay-rate bounds ``mu``.

    Parameters
    ----------
    system : MultiAgentSystem
        The agents, gain and graph (N >= 2, at least one edge).
    taubar : float or sequence of float
        Delay bounds, one per edge in Procedure 1 order (a scalar applies to every edge).
    mu : float or sequence of float
        Delay-rate bounds in ``[0, 1)``, one per edge (``0`` for ``"legendre"``: constant
        delays).
    variant : {"paper", "sound", "wirtinger", "legendre"}
        Theorem 1 as printed, with the V_4 step repaired, or a form of the hierarchy beyond
        the paper (module docstring).
    structure : {"kron", "full"}
        ``I kron X`` as printed, or full matrices.
    order : int, optional
        The order of ``"wirtinger"`` (0 or 1, default 1) or ``"legendre"`` (0, 1, 2, ...,
        default 2); Theorem 1 has none.
    certify : {"segment", "box", "point"}
        For ``"legendre"``: which constant delays a yes proves (default every ``a taubar``,
        ``0 <= a <= 1``).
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
        For mu outside [0, 1) (or ``mu != 0`` with ``"legendre"``), negative taubar, lengths
        that do not match the number of edges, a single agent, no edges, or unknown
        variant/structure/order names.

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> check(ex.system, 0.1, ex.mu, variant="sound").verdict.status
    'certified'
    >>> check(ex.system, 0.1, ex.mu).verdict.status
    'certified by the LMI as printed (proof has a gap)'
    >>> check(ex.system, 0.3, 0.0, "legendre", "full", order=1).verdict.status
    'certified'
    """
    return compiled(system, variant, structure, order=order, certify=certify,
                    allow_large=allow_large).check(taubar, mu)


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

    Examples
    --------
    >>> found = bisect(lambda a: a <= 0.3, tol=1e-3, alpha_max=10.0)
    >>> round(found.alpha, 3), found.checks, found.capped, found.decided
    (0.3, 10, False, True)
    >>> Bisection(0.2, 1e-3, 12, undecided=(0.25,), refuted=0.3).decided  # 0.25 < 0.3
    False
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
        then a certified lower bound of what the form certifies, not its limit.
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
    result is always a certified value (the caller records the undecided ones). (Up to
    rounding: a bracket of width ``tol`` made of sums of steps is not split again.)

    Examples
    --------
    >>> round(refine(lambda a: a * a <= 2.0, lo=1.0, hi=2.0, tol=1e-6), 5)  # sqrt 2
    1.41421
    """
    while hi - lo > tol * (1 + 1e-9):
        mid = (lo + hi) / 2
        if feasible(mid) is True:
            lo = mid
        else:
            hi = mid
    return lo


class _Counted:
    """A feasibility test that counts its calls; an undecided answer (None) is not certified."""

    def __init__(self, feasible: Callable[[float], bool | None]) -> None:
        self.feasible, self.count = feasible, 0

    def __call__(self, alpha: float) -> bool:
        self.count += 1
        return self.feasible(alpha) is True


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

    Examples
    --------
    >>> round(bisect(lambda a: a <= 0.3, tol=1e-3, alpha_max=10.0).alpha, 3)
    0.3
    >>> found = bisect(lambda a: True, tol=1e-3, alpha_max=10.0)
    >>> found.alpha, found.capped  # never claims infinity
    (10.0, True)
    """
    tol, alpha_max = _limits(tol, alpha_max)
    f = _Counted(feasible)

    a = min(start or max(tol, alpha_max / 64), alpha_max)
    if f(a):  # certified at the first trial: double until not
        lo = a
        while True:
            if lo >= alpha_max:
                return Bisection(alpha_max, tol, f.count, capped=True)
            hi = min(2 * lo, alpha_max)
            if not f(hi):
                break
            lo = hi
    else:  # halve until certified
        hi = a
        while not f(hi / 2):
            hi /= 2
            if hi <= tol:
                return Bisection(0.0, tol, f.count)
        lo = hi / 2
    return Bisection(refine(f, lo, hi, tol), tol, f.count)


def climb(feasible: Callable[[float], bool | None], known: float, tol: float,
          alpha_max: float, step: float | None = None) -> Bisection:
    """Largest ``alpha`` with ``feasible(alpha)``, given a scale ``known`` certified already.

    For a hierarchy whose certified sets are nested (Bessel-Legendre: order ``N + 1``
    certifies every delay order ``N`` does, ``docs/hierarchy.md`` §3.4), the bound of the
    order below is a certified start. The search probes ``known + s``, ``known + 3 s``,
    ``known + 7 s``, ... (``s = step``, default ``tol``; the steps double) until a probe is not
    certified, then bisects the last step: when the orders agree within ``tol`` that is two
    solves. If no probe is certified, ``known`` itself is checked (the answer must be verified
    by this form); if even that fails numerically, the search falls back to :func:`bisect`
    below ``known``. An undecided check (``None``) counts as not certified, as in
    :func:`bisect`; ``alpha_max`` certified gives ``alpha_max`` with ``capped=True``.

    Examples
    --------
    >>> found = climb(lambda a: a <= 0.5, known=0.4, tol=0.01, alpha_max=10.0)
    >>> round(found.alpha, 2), found.checks
    (0.5, 7)
    """
    tol, alpha_max = _limits(tol, alpha_max)
    f = _Counted(feasible)

    lo, verified = float(known), False
    step = tol if step is None else max(float(step), tol)
    while True:
        probe = min(lo + step, alpha_max)
        if not f(probe):
            hi = probe
            break
        lo, verified = probe, True
        if probe >= alpha_max:
            return Bisection(alpha_max, tol, f.count, capped=True)
        step *= 2
    if not verified and not f(lo):
        below = bisect(f, tol, lo) if lo > tol else Bisection(0.0, tol, 0)
        return Bisection(below.alpha, tol, f.count)
    return Bisection(refine(f, lo, hi, tol), tol, f.count)


def _search_ray(engine: Engine, mu: np.ndarray, d: np.ndarray, tol: float, alpha_max: float,
                start: float | None = None, progress: Progress | None = None,
                expected: int = 1) -> Bisection:
    """Search ``taubar = alpha d`` from 0 with ``engine``, once per ray (remembered).

    A Bessel-Legendre form of order ``N >= 1`` starts from the bound of order ``N - 1`` along
    the same ray (:func:`climb`), computed the same way, so the cheap low orders carry the
    search: from Jensen (order 0), which the next orders improve by 10 to 40 % on the
    examples, the first step is a sixteenth of its bound; above, where the orders agree within
    a few ``tol``, it is ``tol``. Every other form starts with the check at ``taubar = 0`` and
    bisects (:func:`bisect`, from ``start`` when given). Undecided checks are recorded in the
    result (:class:`Bisection`), so a stopped solver never reads as "not certified".
    """
    key = (tuple(d.tolist()), tuple(mu.tolist()), float(tol), float(alpha_max))
    if key in engine._searches:
        return engine._searches[key]
    search = _Search(engine, lambda a: a * d, mu, progress, expected)
    found = None
    if engine.variant == "legendre" and engine.order:
        lower = compiled(engine.system, "legendre", engine.structure, order=engine.order - 1,
                         certify=engine.certify, allow_large=True)
        below = _search_ray(lower, mu, d, tol, alpha_max, start)
        if below.capped:
            found = (Bisection(alpha_max, tol, 1, capped=True) if search(alpha_max) is True
                     else None)
        elif below.alpha > 0:
            step = below.alpha / 16 if engine.order == 1 else tol
            found = climb(search, below.alpha, tol, alpha_max, step)
    if found is None:
        if search.at_zero() is not True:
            # A certificate at any alpha > 0 certifies taubar = 0 too (Theorem 1: Pi +
            # alpha^2 xi^T Gamma(d) xi < 0 gives Pi < 0; the segment forms: by definition; the
            # Wirtinger forms: Phi(0) is Phi at the corner 0), so one solve settles "nothing"
            # (or, when that solve is undecided, leaves everything undecided).
            found = Bisection(0.0, tol, 1)
        else:
            found = bisect(search, tol, alpha_max, start=start)
            found = Bisection(found.alpha, found.tol, found.checks + 1, found.capped)
    found = search.result(found)
    engine._searches[key] = found
    return found


def max_delay_search(
    system: MultiAgentSystem, mu: ArrayLike, direction: ArrayLike | None = None,
    variant: str = "paper", structure: str = "kron", tol: float = 1e-3,
    alpha_max: float = 100.0, base: ArrayLike | None = None, *, order: int | None = None,
    certify: str = "segment", allow_large: bool = False, progress: Progress | None = None,
) -> Bisection:
    """Search ``taubar = base + alpha * direction``; :func:`max_delay` with the details.

    Examples
    --------
    The search behind :func:`max_delay` (each ray from the origin is searched once per
    engine and remembered), and a ray that starts at ``taubar_1 = 0.05``:

    >>> from lessonlib import examples
    >>> ex = examples.repaired()
    >>> found = max_delay_search(ex.system, ex.mu, variant="sound", tol=1e-2)
    >>> 0.1 < found.alpha < 0.3, found.decided, found.alpha < found.refuted
    (True, True, True)
    >>> found.alpha == max_delay(ex.system, ex.mu, variant="sound", tol=1e-2)
    True
    >>> shifted = max_delay_search(ex.system, ex.mu, [0, 1, 1], "sound", tol=1e-2,
    ...                            base=[0.05, 0, 0])
    >>> bool(shifted.alpha > found.alpha)
    True
    """
    system = _validate_system(system)
    order = check_form(variant, structure, order, certify)
    tol, alpha_max = _limits(tol, alpha_max)
    d = _direction(system, direction)
    b = np.zeros(system.r) if base is None else validate_taubar(system, base)
    m = validate_mu(system, mu)
    count = _search_checks(alpha_max, tol)
    cost = search_cost(system, variant, structure, order, tol, alpha_max)
    cost.check(allow_large)
    problem = compiled(system, variant, structure, order=order, certify=certify,
                       allow_large=True)
    if base is None:
        return _search_ray(problem, m, d, tol, alpha_max, progress=cost.reporter(progress),
                           expected=count)
    search = _Search(problem, lambda a: b + a * d, m, cost.reporter(progress), count)
    return search.result(bisect(search, tol, alpha_max))


def max_delay(
    system: MultiAgentSystem, mu: ArrayLike, direction: ArrayLike | None = None,
    variant: str = "paper", structure: str = "kron", tol: float = 1e-3,
    alpha_max: float = 100.0, *, order: int | None = None, certify: str = "segment",
    allow_large: bool = False, progress: Progress | None = None,
) -> CertifiedBound:
    """Largest ``alpha`` such that ``taubar = alpha * direction`` is certified by a form.

    Parameters
    ----------
    system : MultiAgentSystem
    mu : float or sequence of float
        Delay-rate bounds in [0, 1) (0 for ``"legendre"``).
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
    order, certify : optional
        See :func:`check`.
    allow_large, progress
        The search is estimated first (about ``2 + log2(alpha_max / (64 tol))`` checks of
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
        the origin (see :func:`bisect`; for ``"legendre"`` with ``certify="segment"`` by
        convexity in the delays, docs/hierarchy.md §3.4). A Bessel-Legendre search of order
        N starts from the bound of order N - 1 (:func:`climb`). Each ray is searched once
        per engine and remembered.

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> bound = max_delay(ex.system, ex.mu, variant="sound", tol=1e-2)
    >>> 0.1 < bound < 0.3, bound.decided
    (True, True)
    >>> round(max_delay(ex.system, 0.0, variant="legendre", structure="full", order=1), 3)
    0.368
    """
    _, alpha_max = _limits(tol, alpha_max)
    found = max_delay_search(system, mu, direction, variant, structure, tol, alpha_max,
                             order=order, certify=certify, allow_large=allow_large,
                             progress=progress)
    return CertifiedBound.of(found, alpha_max)


def max_delay_edge(
    system: MultiAgentSystem, mu: ArrayLike, k: int, taubar: ArrayLike | None = None,
    variant: str = "paper", structure: str = "kron", tol: float = 1e-3,
    alpha_max: float = 100.0, grid: int = 16, *, order: int | None = None,
    allow_large: bool = False, progress: Progress | None = None,
) -> CertifiedBound:
    """Largest certified ``taubar_k`` (0-based ``k``) with the other bounds held at ``taubar``.

    This ray does not start at the origin and the S_kj weights (taubar_k - taubar_j)^2 are
    not monotone along it, so the certified set need not be an interval: the search first
    scans ``grid`` points of ``[0, alpha_max']`` (``alpha_max'`` found by doubling) and bisects
    the first change from certified to not certified. The result is a
    :class:`CertifiedBound` (``alpha_max`` with ``.capped`` when that is certified; not
    ``.decided`` when an undecided check could have changed it). Estimated first, like
    :func:`max_delay` (``allow_large``, ``progress``).

    Examples
    --------
    With ``taubar_2 = taubar_3 = 0.05`` held, edge 1 (agent 2 listening to agent 1) is
    certified for a longer delay than the uniform bound:

    >>> from lessonlib import examples
    >>> ex = examples.repaired()
    >>> edge = max_delay_edge(ex.system, ex.mu, 0, [0, 0.05, 0.05], "sound", tol=1e-2, grid=4)
    >>> 0.3 < edge < 0.45, edge.decided, edge.capped
    (True, True, False)
    """
    system = _validate_system(system)
    order = check_form(variant, structure, order)
    tol, alpha_max = _limits(tol, alpha_max)
    k = index("k", k, system.r, "edge index (0-based, Procedure 1 order)")
    grid = integer("grid", grid, minimum=1)
    base = np.zeros(system.r) if taubar is None else validate_taubar(system, taubar).copy()
    base[k] = 0.0
    m = validate_mu(system, mu)
    expected = grid + 2 * _search_checks(alpha_max, tol)
    cost = lmi_cost(system, variant, structure, expected, order)
    cost = Cost("max_delay_edge", cost.seconds, cost.detail, cost.nbytes)
    cost.check(allow_large)
    problem = compiled(system, variant, structure, order=order, allow_large=True)
    e = np.zeros(system.r)
    e[k] = 1.0
    search = _Search(problem, lambda a: base + a * e, m, cost.reporter(progress), expected)
    ok = _Counted(search)

    def done(alpha: float, capped: bool = False) -> CertifiedBound:
        # not interval-shaped: any undecided check leaves the answer undecided
        found = Bisection(alpha, tol, ok.count, capped, tuple(search.undecided), math.inf,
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
    ``alpha_max`` itself was certified (the radius is then ``alpha_max``); ``variant``,
    ``structure`` and ``order`` name the form.

    The one type of a form's certified region: :func:`region` returns it, and
    :class:`lessonlib.exact.regions.SliceRegions` holds one per form beside the exact
    radii on the same rays (lmi knows no exact limits: :mod:`lessonlib.exact` imports
    lmi, never the reverse).

    Examples
    --------
    Two rays in the (taubar_1, taubar_2) plane, ``taubar_3 = 0``: along the taubar_1 axis
    and along the taubar_2 axis:

    >>> import numpy as np
    >>> from lessonlib import examples
    >>> ex = examples.repaired()
    >>> reg = region(ex.system, ex.mu, 0, 1, n_rays=2, variant="sound", tol=1e-2)
    >>> (reg.k1, reg.k2), reg.variant, [round(float(a), 4) for a in reg.angles]
    ((0, 1), 'sound', [0.0, 1.5708])
    >>> bool(np.allclose(reg.x[0], reg.radii[0])), bool(np.allclose(reg.y[1], reg.radii[1]))
    (True, True)
    >>> bool(reg.decided.all()), bool(reg.capped.any())
    (True, False)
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
    order: int | None = None


def region(
    system: MultiAgentSystem, mu: ArrayLike, k1: int = 0, k2: int = 1,
    taubar: ArrayLike | None = None, n_rays: int = 32, variant: str = "paper",
    structure: str = "kron", tol: float = 1e-3, alpha_max: float = 100.0, *,
    order: int | None = None, allow_large: bool = False, progress: Progress | None = None,
) -> Region:
    """Certified region in a 2-D slice: bisection along ``n_rays`` rays of the first quadrant.

    The other edges' bounds are held at ``taubar`` (default 0; entries k1, k2 are ignored).
    With them at 0 the rays go through the origin and bisection is exact (see :func:`bisect`;
    each ray is searched once per engine and remembered, and a Bessel-Legendre ray of order
    N starts from order N - 1's, :func:`climb`); otherwise a ray whose start is not certified
    gets radius 0. Estimated first (rays times the checks of a search, :func:`lmi_cost`):
    ``allow_large`` lifts the default limits, ``progress(fraction, text)`` is called after
    each ray.

    Examples
    --------
    >>> import lessonlib as ll
    >>> s = ll.examples.repaired().system
    >>> reg = region(s, 0.0, n_rays=3, variant="legendre", structure="kron", order=1, tol=1e-2)
    >>> reg.order, bool(np.all((0.25 < reg.radii) & (reg.radii < 0.5)))
    (1, True)
    """
    system = _validate_system(system)
    order = check_form(variant, structure, order)
    k1, k2 = _slice_edges(k1, k2, system.r)
    n_rays = integer("n_rays", n_rays, minimum=2)
    tol, alpha_max = _limits(tol, alpha_max)
    base = np.zeros(system.r) if taubar is None else validate_taubar(system, taubar).copy()
    base[[k1, k2]] = 0.0
    m = validate_mu(system, mu)
    cost = search_cost(system, variant, structure, order, tol, alpha_max, n_rays, "region")
    cost.check(allow_large)
    tell = cost.reporter(progress)
    problem = compiled(system, variant, structure, order=order, allow_large=True)
    angles = np.linspace(0.0, np.pi / 2, int(n_rays))
    radii = np.zeros_like(angles)
    decided = np.ones(angles.size, dtype=bool)
    capped = np.zeros(angles.size, dtype=bool)
    start = None
    for i, th in enumerate(angles):
        d = np.zeros(system.r)
        d[k1], d[k2] = np.cos(th), np.sin(th)
        if np.any(base > 0):
            search = _Search(problem, lambda a, d=d: base + a * d, m)
            res = search.result(bisect(search, tol, alpha_max, start=start))
        else:
            res = _search_ray(problem, m, d, tol, alpha_max, start)
        radii[i], decided[i], capped[i] = res.alpha, res.decided, res.capped
        start = res.alpha if 0 < res.alpha < alpha_max else None  # warm start the next ray
        if tell is not None:
            tell((i + 1) / angles.size, f"ray {i + 1} of {angles.size}")
    return Region(angles, radii, radii * np.cos(angles), radii * np.sin(angles), k1, k2,
                  base, variant, structure, decided, capped, order)


__all__ = [
    "DEFAULT_ORDER",
    "HIERARCHY_SIDE_LIMIT",
    "MARGIN_TOL",
    "ORDERS",
    "VARIANTS",
    "VERIFY_RTOL",
    "Bisection",
    "Blocks",
    "Certificate",
    "CertifiedBound",
    "Engine",
    "LMIResult",
    "Region",
    "Theorem1",
    "Verification",
    "bisect",
    "block_labels",
    "blocks",
    "check",
    "check_form",
    "climb",
    "compiled",
    "form_model",
    "form_name",
    "lmi_cost",
    "lmi_sizes",
    "max_delay",
    "max_delay_edge",
    "max_delay_search",
    "refine",
    "region",
    "search_cost",
    "validate_mu",
    "validate_taubar",
    "verify",
]
