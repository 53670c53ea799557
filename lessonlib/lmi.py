"""One verified LMI engine: is a bound certified, the largest certified bounds, 2-D regions.

A *form*: Theorem 1 as printed (``variant="paper"``, its yes unproven, lesson 06) or with
its V_4 step repaired (``"sound"``), in the structure ``"kron"`` (``I kron X``) or ``"full"``;
or a form of :mod:`lessonlib.beyond.hierarchy`. :class:`Engine` compiles its LMI (Theorem 1's
as ``Pi + xi^T Gamma xi < 0``, eq. (20), equivalent to (8)) once as a margin problem: maximise
``t`` with every Lyapunov matrix ``>= t I``, every LMI ``<= -t I``, the traces summing to 1;
each check re-solves with Clarabel. A bound is *certified* only when the margin exceeds
:data:`MARGIN_TOL` and numpy finds the returned matrices definite
(:func:`lessonlib.theorem1.verify`); a solver stopped or failing gives "unknown".
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache, partial
from typing import Any, Protocol, runtime_checkable

import clarabel
import cvxpy as cp
import numpy as np
from numpy.typing import ArrayLike

from . import _guard, theorem1
from ._certificate import Verification
from ._format import num
from ._validate import as_system, finite_scalar, integer, per_edge, real_array, slice_edges
from .system import MultiAgentSystem
from .verdict import Verdict

#: The optimal margin (traces normalised to 1) must exceed this to count as feasible.
MARGIN_TOL = 1e-9
#: Clarabel's options: one thread where the version has it (faster on 2 cores, benchmarks/lmi.py).
_SETTINGS = clarabel.DefaultSettings()
_SOLVER_OPTIONS = {"max_iter": 200, "time_limit": 60.0, **(
    {"max_threads": 1} if hasattr(_SETTINGS, "max_threads") else {})}
#: On a solver error or panic the check is tried once more with the parent-child clique merge:
#: Clarabel 0.11.1's default clique-graph merge panics on some Bessel-Legendre LMIs
#: (``tests/fixtures/clarabel_chordal_panic.py``), and without chordal decomposition the same
#: LMIs take 10 to 100 times longer (past the time limit on the 4-agent one of tests/beyond).
_RETRY = [{"chordal_decomposition_merge_method": "parent_child"}] if hasattr(
    _SETTINGS, "chordal_decomposition_merge_method") else []


@dataclass(frozen=True)
class Model:
    """A form's LMIs for one system: what the engine solves and how it checks the answer.

    Attributes
    ----------
    variables : dict of str to cvxpy.Variable
        The Lyapunov matrices by name; each must be positive definite.
    negative : list of cvxpy.Expression
        The LMIs; each must be negative definite.
    set_bounds : callable
        ``set_bounds(taubar, mu)`` sets the form's parameters.
    verify : callable
        ``verify(matrices, taubar, mu)`` -> :class:`~lessonlib._certificate.Verification`,
        from the returned matrices by numpy alone.
    positive : list of cvxpy.Expression
        Further expressions that must be positive definite.

    Examples
    --------
    >>> from lessonlib import examples
    >>> m = Theorem1("sound").model(examples.repaired().system, "kron")
    >>> len(m.variables), [M.shape for M in m.negative]
    (10, [(28, 28)])
    """

    variables: dict[str, cp.Variable]
    negative: list[cp.Expression]
    set_bounds: Callable[[np.ndarray, np.ndarray], None]
    verify: Callable[[dict[str, np.ndarray], np.ndarray, np.ndarray], Verification]
    positive: list[cp.Expression] = field(default_factory=list)


@runtime_checkable
class _Form(Protocol):
    """What a form of LMI provides: a name, whether its yes is proven, and its model."""

    name: str
    proven: bool
    constant_delays: bool  # certifies constant delays only (mu must be 0)

    def model(self, system: MultiAgentSystem, structure: str) -> Model: ...

    def sizes(self, system: MultiAgentSystem, structure: str) -> tuple[list[int], int]: ...


@dataclass(frozen=True)
class Theorem1:
    """Theorem 1 as a form: ``Theorem1("sound")`` or ``Theorem1("paper")``.

    Examples
    --------
    >>> Theorem1("paper").name, Theorem1("paper").proven
    ('paper', False)
    """

    variant: str = "sound"
    constant_delays = False

    @property
    def name(self) -> str:
        """``"paper"`` or ``"sound"``."""
        return self.variant

    @property
    def proven(self) -> bool:
        """Whether a yes is a proof (not for the LMI as printed)."""
        return self.variant != "paper"

    def model(self, system: MultiAgentSystem, structure: str) -> Model:
        """Theorem 1's LMI (:func:`lessonlib.theorem1.model`) for the engine."""
        lmi = theorem1.model(system, self.variant, structure)
        return Model(lmi.variables, [lmi.compact], lmi.set_bounds,
                     partial(theorem1.verify, system, variant=self.variant))

    def sizes(self, system: MultiAgentSystem, structure: str) -> tuple[list[int], int]:
        """Sides of the LMIs and the number of scalar unknowns (nothing is built)."""
        r, d = system.r, (system.N - 1) * system.n
        size = system.n if structure == "kron" else d
        return [(2 * r + 1) * d], (1 + 2 * r + r * (r - 1) // 2) * size * (size + 1) // 2


def as_form(variant: Any) -> _Form:
    """Return the form meant: ``"paper"``/``"sound"`` (Theorem 1) or a form object.

    Examples
    --------
    >>> as_form("sound")
    Theorem1(variant='sound')
    """
    if isinstance(variant, str):
        if variant not in theorem1.VARIANTS:
            raise ValueError(f"variant must be one of {theorem1.VARIANTS} or a form of "
                             f"lessonlib.beyond.hierarchy; got {variant!r}")
        return Theorem1(variant)
    if not callable(getattr(variant, "model", None)):
        raise ValueError(f"variant must be a name or a form object; got {variant!r}")
    return variant


def _check_seconds(system: MultiAgentSystem, form: _Form, structure: str) -> tuple[float, float]:
    """One check's seconds and bytes from the cone rows (fitted: ``benchmarks/lmi.py``)."""
    sides, unknowns = form.sizes(system, structure)
    rows = sum(m * (m + 1) // 2 for m in sides) + unknowns
    if structure == "kron":
        return 0.01 + 2e-5 * rows * (1 + rows / 3e5), 2e3 * rows
    return 0.01 + 2.5e-6 * rows * unknowns, 150.0 * rows * unknowns


# ------------------------------------------------------------------------- the engine
@dataclass(frozen=True)
class _LMIResult:
    """The answer to "does this form certify these bounds?".

    Attributes
    ----------
    feasible : bool
        A margin above :data:`MARGIN_TOL` and a certificate that passed numpy's check.
    decided : bool
        False when the solver stopped or failed: then nothing is known.
    margin : float
        The optimal margin of the normalised problem (NaN when the solver gave none).
    certificate : dict of str to numpy.ndarray, or None
        The matrices (``P, Q1.., R1.., S12..`` for Theorem 1) when feasible.
    status : str
        What the solver said and what numpy found, in a sentence.
    taubar, mu : tuple of float
        The bounds checked.
    form : str
        The form's name with its structure, e.g. ``"sound/kron"``.
    proven : bool
        Whether the form's yes is a proof (not for the LMI as printed).
    solve_time, total_time : float
        Clarabel's own time and the whole check's, in seconds.
    verification : Verification or None
        The eigenvalue evidence (None when the solver gave no answer).
    system : MultiAgentSystem
        The system checked (:func:`lessonlib.exact.verify_exactly` re-checks a certificate).

    Examples
    --------
    >>> from lessonlib import examples
    >>> ex = examples.repaired()
    >>> yes, no = check(ex, 0.1, ex.mu), check(ex, 0.5, ex.mu)
    >>> bool(yes), yes.answer, yes.form, no.answer, no.certificate is None
    (True, 'certified', 'sound/kron', 'not certified', True)
    """

    feasible: bool
    decided: bool
    margin: float
    certificate: dict[str, np.ndarray] | None = field(repr=False)
    status: str
    taubar: tuple[float, ...]
    mu: tuple[float, ...]
    form: str
    proven: bool
    solve_time: float
    total_time: float
    verification: Verification | None = field(default=None, repr=False)
    system: MultiAgentSystem | None = field(default=None, repr=False, compare=False)

    def __bool__(self) -> bool:
        return self.feasible

    @property
    def answer(self) -> str:
        """``"certified"``, ``"not certified"`` or ``"unknown"``."""
        return "certified" if self.feasible else "not certified" if self.decided else "unknown"

    @property
    def verdict(self) -> Verdict:
        """The answer in words; the LMI as printed says "certified by the LMI as printed"."""
        evidence = {"margin": self.margin, "taubar": self.taubar, "mu": self.mu,
                    "form": self.form}
        if self.feasible:
            word = "certified" if self.proven else "certified by the LMI as printed (unproven)"
            return Verdict(word, True, self.status, evidence, proven=self.proven)
        return Verdict(self.answer, False if self.decided else None, self.status, evidence)


class Engine:
    """One form for one system, compiled once and checked for any ``taubar`` and ``mu``.

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> engine = Engine(ex.system)
    >>> engine.check(0.1, ex.mu).feasible, engine.check(0.5, ex.mu).feasible
    (True, False)
    """

    def __init__(self, system: MultiAgentSystem, variant: Any = "sound",
                 structure: str = "kron") -> None:
        self.system = theorem1.checked(system, "sound", structure)
        self.form, self.structure = as_form(variant), structure
        seconds, nbytes = _check_seconds(self.system, self.form, structure)
        _guard.check(f"compiling the {self.name} LMI", 0.3 + 2 * seconds, nbytes)
        self.model = self.form.model(self.system, structure)
        self.margin = t = cp.Variable(name="margin")
        constraints = [X >> t * np.eye(X.shape[0]) for X in
                       (*self.model.variables.values(), *self.model.positive)]
        constraints += [(M + M.T) / 2 << -t * np.eye(M.shape[0]) for M in self.model.negative]
        constraints.append(sum(cp.trace(X) for X in self.model.variables.values()) == 1)
        self.problem = cp.Problem(cp.Maximize(t), constraints)
        self.seconds = seconds
        self._at_zero: dict[tuple[float, ...], _LMIResult] = {}

    @property
    def name(self) -> str:
        """The form's name with its structure, e.g. ``"sound/kron"``."""
        return f"{self.form.name}/{self.structure}"

    def bounds(self, taubar: ArrayLike, mu: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Return ``taubar`` and ``mu`` checked, one per edge."""
        tb = per_edge("taubar", taubar, self.system.r)
        m = per_edge("mu", mu, self.system.r, below=1.0)
        if self.form.constant_delays and np.any(m > 0):
            raise ValueError(f"the {self.form.name} form certifies constant delays only: mu "
                             f"must be 0; got {m.tolist()}")
        return tb, m

    def check(self, taubar: ArrayLike, mu: ArrayLike) -> _LMIResult:
        """Decide whether the form certifies ``taubar`` with rate bounds ``mu``."""
        start = time.perf_counter()
        tb, m = self.bounds(taubar, mu)
        base = {"taubar": tuple(tb.tolist()), "mu": tuple(m.tolist()), "form": self.name,
                "proven": self.form.proven, "solve_time": 0.0, "system": self.system}
        if tb.max() > 1e150:  # Gamma (eq. (9)) holds taubar^2: beyond double precision
            return _LMIResult(False, True, math.nan, None, "not certified: taubar is too large "
                             "to pose (its square overflows)", **base, total_time=0.0)
        self.model.set_bounds(tb, m)
        status, base["solve_time"] = self._solve()
        margin = self.margin.value
        if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or margin is None:
            return _LMIResult(False, False, math.nan, None, f"unknown: the solver stopped "
                             f"({status})", **base, total_time=time.perf_counter() - start)
        found = {name: np.array(X.value) for name, X in self.model.variables.items()}
        ver = self.model.verify(found, tb, m)
        margin = float(margin)
        if margin > MARGIN_TOL and ver.passed:
            text = (f"margin {num(margin)} ({status}); numpy: largest eigenvalue of the LMI "
                    f"{num(ver.max_lmi_eig)}, smallest of the Lyapunov matrices "
                    f"{num(ver.min_variable_eig)}")
        elif margin <= MARGIN_TOL:
            text, found = f"the optimal margin {margin:.3g} is not above {MARGIN_TOL:g}", None
        else:
            text, found = (f"the solver's margin {num(margin)} failed numpy's check (largest "
                           f"eigenvalue of the LMI {num(ver.max_lmi_eig)})"), None
        return _LMIResult(found is not None, True, margin, found, text, **base,
                         total_time=time.perf_counter() - start, verification=ver)

    def _solve(self) -> tuple[str, float]:
        """Solve; on a solver error or panic, once more as ``_RETRY`` says."""
        for extra in ({}, *_RETRY):
            try:
                with warnings.catch_warnings():  # "inaccurate": the numpy check decides
                    warnings.filterwarnings("ignore", "Solution may be inaccurate")
                    warnings.filterwarnings("ignore", ".*too many subexpressions")
                    self.problem.solve(solver=cp.CLARABEL, **_SOLVER_OPTIONS, **extra)
                return self.problem.status, float(self.problem.solver_stats.solve_time or 0)
            except (KeyboardInterrupt, SystemExit):
                raise
            except BaseException as exc:  # cvxpy's SolverError, or a Rust panic of Clarabel
                status = f"solver error: {type(exc).__name__}: {str(exc)[:120]}"
        return status, 0.0

    def check_at_zero(self, mu: np.ndarray) -> _LMIResult:
        """``taubar = 0`` (``Pi < 0``), remembered per ``mu``: every search starts there."""
        key = tuple(np.asarray(mu, dtype=float).tolist())
        if key not in self._at_zero:
            self._at_zero[key] = self.check(np.zeros(self.system.r), mu)
        return self._at_zero[key]


@lru_cache(maxsize=32)  # a lesson uses about twenty systems and forms
def _engine(system: MultiAgentSystem, form: Any, structure: str) -> Engine:
    return Engine(system, form, structure)


def compiled(system: MultiAgentSystem, variant: Any = "sound", structure: str = "kron"
             ) -> Engine:
    """Return the :class:`Engine` of these options, compiled once per system and form.

    Examples
    --------
    >>> from lessonlib import examples
    >>> s = examples.repaired().system
    >>> compiled(s) is compiled(s, "sound", "kron"), compiled(s).name
    (True, 'sound/kron')
    """
    system = theorem1.checked(system, "sound", structure)
    return _engine(system, as_form(variant), structure)


def check(system: MultiAgentSystem, taubar: ArrayLike, mu: ArrayLike, variant: Any = "sound",
          structure: str = "kron") -> _LMIResult:
    """Decide whether a form certifies the delay bounds ``taubar`` with rate bounds ``mu``.

    Parameters
    ----------
    system : MultiAgentSystem or examples.Example
        The agents, gain and graph (N >= 2, at least one edge).
    taubar, mu : float or sequence of float
        One bound per edge in Procedure 1 order (a scalar for every edge); ``mu`` in [0, 1).
    variant : {"sound", "paper"} or a form of :mod:`lessonlib.beyond.hierarchy`
        Theorem 1 with its V_4 step repaired (default), or as printed.
    structure : {"kron", "full"}
        ``I kron X`` as printed, or full symmetric matrices.

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> check(ex, 0.1, ex.mu).verdict.status
    'certified'
    >>> check(ex, 0.1, ex.mu, "paper").verdict.status
    'certified by the LMI as printed (unproven)'
    """
    return compiled(system, variant, structure).check(taubar, mu)


# ---------------------------------------------------------------- largest delay bounds
class _CertifiedBound(float):
    """The largest scale ``alpha`` certified along a ray, with how it was found.

    Attributes
    ----------
    decided : bool
        False when some check inside the final bracket was "unknown" (solver stopped).
    capped : bool
        True when ``alpha_max`` itself is certified: the true bound may be larger.
    checks : int
        How many LMI checks the search made.

    Examples
    --------
    >>> b = _CertifiedBound(0.25, capped=True, checks=7)
    >>> float(b), b, b.decided
    (0.25, 0.25 (capped), True)
    """

    decided: bool
    capped: bool
    checks: int

    def __new__(cls, value: float, decided: bool = True, capped: bool = False,
                checks: int = 0) -> _CertifiedBound:
        out = super().__new__(cls, value)
        out.decided, out.capped, out.checks = decided, capped, checks
        return out

    def __repr__(self) -> str:
        notes = [n for n, on in (("undecided", not self.decided), ("capped", self.capped)) if on]
        return float.__repr__(self) + (f" ({', '.join(notes)})" if notes else "")


def _search_checks(alpha_max: float, tol: float) -> int:
    """About how many checks a bisection from ``alpha_max / 64`` to ``tol`` makes."""
    return 2 + math.ceil(math.log2(max(alpha_max / (64 * tol), 1.0)))


def _search(engine: Engine, mu: np.ndarray, d: np.ndarray, tol: float, alpha_max: float
            ) -> _CertifiedBound:
    """Bisect the largest certified ``alpha`` with ``alpha d``; the certified set is an interval."""
    checks, undecided = 0, False

    def certified(alpha: float) -> bool:
        nonlocal checks, undecided
        checks += 1
        res = engine.check(alpha * d, mu)
        undecided |= not res.decided
        return res.feasible

    zero = engine.check_at_zero(mu)
    if not zero.feasible:  # Pi < 0 fails: nothing is certified on any ray
        return _CertifiedBound(0.0, zero.decided, False, 1)
    lo, hi = 0.0, alpha_max / 64
    while certified(hi):  # bracket: double until a check fails
        lo = hi
        if hi >= alpha_max:
            return _CertifiedBound(alpha_max, not undecided, True, checks + 1)
        hi = min(2 * hi, alpha_max)
    while hi - lo > tol:
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if certified(mid) else (lo, mid)
    return _CertifiedBound(lo, not undecided, False, checks + 1)


def _search_arguments(system: MultiAgentSystem, variant: Any, structure: str, tol: float,
                      alpha_max: float, rays: int) -> tuple[Engine, float, float]:
    tol = finite_scalar("tol", tol, minimum=0.0)
    alpha_max = finite_scalar("alpha_max", alpha_max, minimum=0.0)
    if tol < 1e-12 * alpha_max:
        raise ValueError(f"tol = {tol:g} is below what double precision resolves at "
                         f"alpha_max = {alpha_max:g} (tol >= 1e-12 alpha_max)")
    engine = compiled(system, variant, structure)
    _guard.check(f"a search with the {engine.name} LMI along {rays} ray(s)",
                 rays * _search_checks(alpha_max, tol) * engine.seconds)
    return engine, tol, alpha_max


def max_delay(system: MultiAgentSystem, mu: ArrayLike, direction: ArrayLike | None = None,
              variant: Any = "sound", structure: str = "kron", tol: float = 1e-3,
              alpha_max: float = 100.0) -> _CertifiedBound:
    """Return the largest ``alpha`` (to ``tol``) with ``taubar = alpha * direction`` certified.

    ``direction`` is one non-negative number per edge (default all ones: one uniform bound);
    0 means that nothing is certified, not even ``taubar = 0``.

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> round(max_delay(ex, ex.mu), 2), round(max_delay(ex, ex.mu, structure="full"), 2)
    (0.18, 0.27)
    >>> max_delay(ll.examples.paper(), ex.mu)  # no consensus without delay: nothing
    0.0
    """
    system = as_system(system)
    engine, tol, alpha_max = _search_arguments(system, variant, structure, tol, alpha_max, 1)
    _, m = engine.bounds(0.0, mu)
    d = np.ones(system.r) if direction is None else per_edge("direction", direction, system.r)
    if not d.any():
        raise ValueError("direction must have a positive entry")
    return _search(engine, m, d, tol, alpha_max)


@dataclass(frozen=True)
class _Region:
    """A certified region in the slice ``(taubar_k1, taubar_k2)``, other bounds held fixed.

    ``angles`` of the rays (radians, from the ``k1`` axis) and ``radii``: the largest
    certified distance along each (a :class:`CertifiedBound`).

    Examples
    --------
    >>> import numpy as np
    >>> reg = _Region(0, 1, np.array([0.0, np.pi / 2]), [0.5, 0.25], "sound/kron")
    >>> [np.round(v, 12).tolist() for v in reg.points()]
    [[0.5, 0.0], [0.0, 0.25]]
    """

    k1: int
    k2: int
    angles: np.ndarray
    radii: list[_CertifiedBound]
    form: str

    def points(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the region's boundary points ``(taubar_k1, taubar_k2)`` along the rays."""
        r = np.array(self.radii, dtype=float)
        return r * np.cos(self.angles), r * np.sin(self.angles)


def region(system: MultiAgentSystem, mu: ArrayLike, k1: int = 0, k2: int = 1,
           n_rays: int = 16, variant: Any = "sound", structure: str = "kron",
           tol: float = 1e-2, others: ArrayLike | None = None, alpha_max: float = 100.0
           ) -> _Region:
    """Return the certified region in the slice of edges ``k1``, ``k2`` (0-based) by rays.

    Along the ray at angle ``theta`` in ``[0, pi/2]`` the bounds are
    ``taubar_k1 = a cos(theta)``, ``taubar_k2 = a sin(theta)`` and ``others`` (default 0)
    for the other edges; the largest certified ``a`` is bisected on each ray.

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> reg = region(ex, ex.mu, 0, 2, n_rays=3)
    >>> [round(float(a), 2) for a in reg.radii]
    [0.46, 0.36, 0.27]
    """
    system = as_system(system)
    r = system.r
    k1, k2 = slice_edges(k1, k2, r)
    n_rays = integer("n_rays", n_rays, minimum=2)
    engine, tol, alpha_max = _search_arguments(system, variant, structure, tol, alpha_max,
                                               n_rays)
    _, m = engine.bounds(0.0, mu)
    base = np.zeros(r) if others is None else real_array("others", others)
    if base.shape != (r,) or np.any(base < 0):
        raise ValueError(f"others must be {r} non-negative bounds; got {base.tolist()}")
    angles = np.linspace(0.0, np.pi / 2, n_rays)
    radii = []
    for theta in angles:
        d = np.zeros(r)
        d[k1], d[k2] = np.cos(theta), np.sin(theta)  # with others, the ray starts at them
        eng = engine if others is None else _ShiftedEngine(engine, base * (d == 0))
        radii.append(_search(eng, m, d, tol, alpha_max))  # type: ignore[arg-type]
    return _Region(k1, k2, angles, radii, engine.name)


class _ShiftedEngine:
    """An engine whose every check adds fixed bounds: the rays of a slice through ``others``."""

    def __init__(self, engine: Engine, offset: np.ndarray) -> None:
        self.engine, self.offset = engine, offset

    def check(self, taubar: np.ndarray, mu: np.ndarray) -> _LMIResult:
        return self.engine.check(taubar + self.offset, mu)

    def check_at_zero(self, mu: np.ndarray) -> _LMIResult:
        return self.engine.check(self.offset, mu)
