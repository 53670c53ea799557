r"""Exact stability for constant delays: the characteristic roots of the relative-state system.

For constant delays ``tau_k`` the relative-state system of Lemma 1, eq. (7),

    z'(t) = (I_{N-1} kron A) z(t) - sum_k (Lbar_k kron BK) z(t - tau_k),

is exponentially stable exactly when every root of its characteristic equation

    det Delta(s) = 0,   Delta(s) = s I - A0 - sum_k A_k exp(-s tau_k),
    A0 = I_{N-1} kron A,  A_k = -(Lbar_k kron BK),

has a negative real part; this is consensus of the agents (Lemma 1). Theorem 1 only gives
sufficient delay bounds; this module gives the truth it can be measured against
(``docs/theory.md``, "What Theorem 1 can be compared with").

Every function accepts a :class:`~lessonlib.MultiAgentSystem` (its ``relative_system`` is
used) or a plain :class:`~lessonlib.dde.LinearDDE` such as ``x' = -x(t - 1)``.

========================================  ==================================================
paper / textbook                          here
========================================  ==================================================
roots of ``det Delta(s)``                 :func:`rightmost_roots`, :func:`characteristic_roots`
spectral abscissa ``max Re s``            :func:`spectral_abscissa`
delay margin along ``taubar = a d``       :func:`delay_margin` (see :mod:`.crossings`)
exact stable set in a 2-D slice           :func:`stable_region`
one uniform delay, mode by mode           :func:`.crossings.uniform_delay_margin`
Theorem 1's bound beside the exact limit  :func:`lessonlib.exact.conservatism.compare`
========================================  ==================================================

How the roots are computed and checked (``docs/methods.md``, section 3):

1. Spectral collocation of the infinitesimal generator (Breda, Maset & Vermiglio 2005) on
   ``M + 1`` Chebyshev nodes gives estimates (:mod:`lessonlib.exact._collocation`); for
   very short delays those near the origin are the delay-free eigenvalues instead
   (:data:`lessonlib.exact._rootfinding.SHORT_DELAY`).
2. Each estimate is polished by Newton's method on ``[Delta(s) v = 0, c^H v = 1]``.
   Estimates closer than ``1e-2 max(1, |s|)`` form a cluster; when Newton does not
   separate its members into distinct simple roots, it is a multiple root (repeated
   Laplacian eigenvalues make these: Newton is singular there and converges slowly on a
   defective one), reported at the cluster's centroid, which is far more accurate than
   its members, and repeated with its multiplicity.
3. Two counts by the argument principle, independent of the collocation, certify the
   answer: the number of roots to the right of a line ``Re s = sigma`` placed in the gap
   below the reported roots equals the number reported (none is missed, none is
   spurious), and each multiple root's disc holds exactly its multiplicity.
4. If a check fails, ``M`` grows by half and everything is redone; the number of nodes
   that passed is reported.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from .._arrays import as_system, index, integer, per_edge, real_array
from .._cost import BUDGET, FLOPS, Cost, Progress, eig_seconds
from .._format import cnum, html_table, num, text_table
from ..dde import LinearDDE
from ..system import MultiAgentSystem
from ..verdict import Verdict
from . import _collocation as col
from . import _rootfinding as rf
from . import crossings as cr
from .crossings import DelayMargin, as_dde

#: First number of Chebyshev intervals tried, and the largest before giving up.
NODES_START, NODES_MAX = 12, 400
#: Largest collocation matrix, ``(M + 1) d``, before giving up (its eigenvalues cost ~d^3).
MATRIX_MAX = 2400
#: When fewer than ``k`` roots can be certified, refinements of ``M`` tried before the
#: certified rightmost ones are returned with ``complete=False``.
PARTIAL_RETRIES = 3
#: Accuracy claimed for a Newton-polished simple root: ``ROOT_RTOL * scale(s)``, ``scale(s) =
#: |s| + ||A0|| + sum_k ||A_k|| exp(-Re s tau_k)`` the bound on ``||Delta(s)||``. Newton stops
#: once its step is below ``1e-13 scale(s)`` (the rounding level of ``Delta(s)``); the claim
#: is 1000 times that, for the conditioning of the root.
ROOT_RTOL = 1e-10
#: Without delays the roots are eigenvalues, accurate to about ``eps ||A|| cond_i`` (cond_i
#: the eigenvalue's condition number, from its left and right eigenvectors); claimed: this
#: factor times that, and at least ``ROOT_RTOL max(1, |s|)``.
EIG_FACTOR = 100.0
#: Delays with ``rho tau_max`` below this act as zero to working precision: the roots within
#: ``|s| <= 2 rho`` move by ``O(rho tau |s|)``, below the roots' accuracy, and every other
#: root lies beyond ``Re s < -log(1 / (rho tau)) / tau`` (Rouche's theorem), so the rightmost
#: roots are the eigenvalues of ``A0 + sum_k A_k``. (The collocation's scaling ``2 / tau``
#: breaks down long before ``tau`` underflows.)
TINY_DELAY = 1e-12
#: The three answers of :attr:`CharacteristicRoots.verdict`.
STABLE, UNSTABLE, MARGINAL = "stable", "unstable", "marginal (not decidable at this accuracy)"


# ------------------------------------------------------------------ input handling
def constant_delays(dde: LinearDDE, delays: ArrayLike, name: str = "delays") -> np.ndarray:
    """Return one constant delay ``tau_k >= 0`` per delayed term (a scalar means all equal)."""
    tau = per_edge(name, delays, dde.r)
    neg = np.flatnonzero(tau < 0)
    if neg.size:
        raise ValueError(
            f"{name} must be non-negative; tau_{neg[0] + 1} = {tau[neg[0]]:g} (1-based edge "
            "index)"
        )
    return tau


def _check_k(k: int) -> int:
    try:
        return integer("k", k, minimum=1)
    except ValueError:
        raise ValueError(f"k must be a positive integer (how many roots); got {k!r}") from None


def _slice_indices(k1: int, k2: int, r: int) -> tuple[int, int]:
    """Return two different 0-based delay (edge) indices of a 2-D slice, or raise naming them."""
    k1 = index("k1", k1, r, "delay index (0-based, Procedure 1 order)")
    k2 = index("k2", k2, r, "delay index (0-based, Procedure 1 order)")
    if k1 == k2:
        raise ValueError(f"k1 and k2 must be two different delay indices; got {k1} twice")
    return k1, k2


# ---------------------------------------------------------------------- the roots
@dataclass(frozen=True)
class CharacteristicRoots:
    """Rightmost characteristic roots for constant delays, with the checks they passed.

    Attributes
    ----------
    roots : numpy.ndarray
        Complex roots sorted by decreasing real part (then decreasing imaginary part), a
        root of multiplicity ``m`` repeated ``m`` times, both members of each conjugate
        pair present. At least ``k`` of them: a conjugate pair or a multiple root is never
        cut in two, and ties in the real part are all kept. Fewer when the equation has no
        delayed term (``d`` eigenvalues) or when ``complete`` is False.
    delays : numpy.ndarray
        The constant delays, one per delayed term.
    nodes : int
        Chebyshev intervals ``M`` of the collocation that passed every check (0 when the
        equation has no delayed term and the roots are matrix eigenvalues).
    residual : float
        Largest relative residual ``||Delta(s) v|| / (bound on ||Delta(s)|| * ||v||)`` of
        the Newton-polished simple roots.
    multiple : tuple of (complex, int, float)
        Each multiple root: its value, multiplicity and the radius of the disc in which the
        argument principle counted exactly that many roots (an error bound).
    sigma : float
        The line ``Re s = sigma`` of the count check (``-inf`` without delays).
    counted : int
        Roots with ``Re s > sigma`` according to the argument principle; equals the number
        of reported roots to the right of ``sigma``.
    complete : bool
        False when fewer than ``k`` roots could be polished and certified (typically very
        small delays, whose delay-induced roots lie far out at ``Re s ~ -log(1/tau)/tau``):
        the roots returned are still certified to be the rightmost ones, so the abscissa
        and the stability verdict are right.
    errors : numpy.ndarray
        The accuracy of each root (same order as ``roots``): for a multiple root the radius
        of its certified disc, for a simple one :data:`ROOT_RTOL` times the bound on
        ``||Delta(s)||`` (Newton's stopping level times 1000), for the eigenvalues of a
        system without delay :data:`EIG_FACTOR` ``eps ||A|| cond_i``.

    Stability is decided with those accuracies (:attr:`verdict`): stable when every root
    has ``Re s < -error``, unstable when one has ``Re s > error``, and otherwise marginal:
    a root lies on the imaginary axis to within the accuracy of the computation (an
    undamped oscillator, a delay exactly at the delay margin), and whether it is just left
    or just right of it cannot be decided.
    """

    roots: np.ndarray
    delays: np.ndarray
    nodes: int
    residual: float
    multiple: tuple[tuple[complex, int, float], ...] = field(default=())
    sigma: float = -math.inf
    counted: int = 0
    complete: bool = True
    errors: np.ndarray | None = None

    @property
    def abscissa(self) -> float:
        """Spectral abscissa ``max Re s`` (negative: exponentially stable)."""
        return float(self.roots.real.max())

    def _errors(self) -> np.ndarray:
        if self.errors is None:
            return ROOT_RTOL * np.maximum(1.0, np.abs(self.roots))
        return np.asarray(self.errors, dtype=float)

    @property
    def tolerance(self) -> float:
        """Accuracy of the abscissa: the error bound of the rightmost root."""
        return float(self._errors()[int(np.argmax(self.roots.real))])

    @property
    def stable(self) -> bool:
        """True only when certainly stable: every root has ``Re s`` below minus its accuracy.

        False for unstable *and* for marginal roots (see :attr:`verdict` for which).
        """
        return bool(np.all(self.roots.real < -self._errors()))

    @property
    def status(self) -> str:
        """:data:`STABLE`, :data:`UNSTABLE` or :data:`MARGINAL` (see :attr:`verdict`)."""
        err = self._errors()
        if np.any(self.roots.real > err):
            return UNSTABLE
        return STABLE if self.stable else MARGINAL

    @property
    def verdict(self) -> Verdict:
        """Exponential stability for these constant delays, as a :class:`.Verdict`.

        ``"stable"`` (holds True), ``"unstable"`` (False) or ``"marginal (not decidable at
        this accuracy)"`` (None), with the abscissa, its accuracy and the rightmost root.
        """
        status = self.status
        top = complex(self.roots[int(np.argmax(self.roots.real))])
        where = (f"spectral abscissa {num(self.abscissa, 6)} (rightmost root {cnum(top, 6)}), "
                 f"accuracy {num(self.tolerance, 2)}")
        sentence = {
            STABLE: f"every root has Re s < 0: {where}",
            UNSTABLE: f"a root has Re s > 0: {where}",
            MARGINAL: f"a root lies on the imaginary axis to within the accuracy of the "
                      f"roots ({where}): not exponentially stable as computed, and which "
                      "side it is on cannot be decided",
        }[status]
        holds = {STABLE: True, UNSTABLE: False, MARGINAL: None}[status]
        return Verdict(status, holds, sentence,
                       {"abscissa": self.abscissa, "tolerance": self.tolerance,
                        "rightmost_root": top, "delays": tuple(float(t) for t in self.delays)},
                       subject="constant delays")

    def _word(self) -> str:
        return {STABLE: "stable", UNSTABLE: "NOT stable",
                MARGINAL: "marginal: a root on the imaginary axis to within "
                          f"{num(self.tolerance, 2)}"}[self.status]

    def _rows(self) -> list[list[str]]:
        mult = {}
        for value, m, _ in self.multiple:
            mult[complex(value)] = m
        rows, seen = [], 0
        while seen < self.roots.size:
            z = self.roots[seen]
            m = next((mm for v, mm in mult.items() if abs(v - z) <= 1e-12 * max(1, abs(z))), 1)
            rows.append([cnum(z, 8), num(z.real, 6), str(m)])
            seen += m
        return rows

    def __str__(self) -> str:
        head = (f"{self.roots.size} rightmost roots, delays {np.round(self.delays, 6).tolist()}, "
                f"spectral abscissa {num(self.abscissa, 6)} "
                f"({self._word()}); M = {self.nodes}, "
                f"{self.counted} roots right of Re s = {num(self.sigma, 4)} (argument principle)")
        if not self.complete:
            head += "; fewer roots than asked could be certified (the rest lie far left)"
        return head + "\n" + text_table(["root", "Re", "multiplicity"], self._rows())

    def __repr__(self) -> str:
        return str(self)

    def _repr_html_(self) -> str:
        cap = (f"Rightmost characteristic roots; spectral abscissa {num(self.abscissa, 6)} "
               f"({self._word()})")
        return html_table(["root", "Re", "multiplicity"], self._rows(), cap)


def _node_limit(d: int) -> int:
    """Largest number of Chebyshev intervals tried by default for a state of size ``d``.

    At most :data:`NODES_MAX`, a matrix of :data:`MATRIX_MAX`, and a size whose eigenvalues
    (tried up to about three times, M growing by half) fit the default time limit of
    :mod:`lessonlib._cost`: so a call that is accepted also ends in about that time.
    """
    budget = (BUDGET * FLOPS / 30.0) ** (1.0 / 3.0)  # 3 * eig_seconds(m) <= BUDGET
    return max(NODES_START, min(NODES_MAX, MATRIX_MAX // d, int(budget // d) - 1))


def _roots_cost(p: col.Problem, dde: LinearDDE, M0: int, what: str,
                allow_large: bool, delays: str = "delays") -> tuple[Cost, int]:
    """Estimate one :func:`characteristic_roots` and the largest ``M`` it may try.

    Roots on or near the imaginary axis have frequencies up to ``rho = ||A0|| +
    min(sum_k ||A_k||, ||sum_k |A_k| ||)`` (take norms in ``i omega v = A0 v + sum_k A_k
    e^{-i omega tau_k} v``, entrywise for the second) and the collocation resolves
    ``|Im s| tau_max`` up to about ``M - 10``, so about ``rho tau_max + 10`` intervals may be
    needed. Refused, naming ``delays``, when that is beyond the default limit
    (:func:`_node_limit`). The time estimate is the first attempt's (``M0`` intervals) with
    its counts; the limit on ``M`` bounds the refinements.
    """
    d = p.d
    n0, nk = p.norms
    rho = n0 + min(float(nk.sum()), p.absolute_norm)
    span = rho * p.tau_max
    need = math.ceil(span) + 10 if span < 1e15 else 10**15
    top = _node_limit(d)
    if need > top and not allow_large:
        raise ValueError(
            f"{what}: {delays} up to tau_max = {p.tau_max:.4g} with rho = ||A0|| + sum ||A_k|| = "
            f"{rho:.4g}: roots near the imaginary axis may oscillate up to rho tau_max = "
            f"{rho * p.tau_max:.4g} times over the delay, so the collocation needs about "
            f"M = {need} Chebyshev intervals, a matrix of {(need + 1) * d} (the default limit "
            f"is {(top + 1) * d}, MATRIX_MAX = {MATRIX_MAX}; estimated "
            f"{eig_seconds((need + 1) * d):.3g} s per attempt). Pass allow_large=True to try "
            "anyway, or use smaller delays (for one uniform delay, spectrum.delay_margin "
            "needs no collocation)")
    if allow_large:
        top = max(top, need)
    M = min(M0, top)
    m = (M + 1) * d
    points = 3 * (16 + 2 * d) + 2 * (1.25 * rho + 1) * p.tau_max
    seconds = 1.5 * eig_seconds(m) + 8 * points * 3 * d ** 3 / FLOPS + 0.002
    nbytes = 8.0 * (2 * m * m + dde.r * d * d)
    detail = (f"{d} relative states x {M + 1} collocation nodes (a {m} x {m} eigenvalue "
              f"problem, up to {top + 1} nodes if needed), {p.tau.size} distinct {delays} up "
              f"to {p.tau_max:.4g}")
    return Cost(what, seconds, detail, nbytes), top


def _system_or_dde(system: object) -> MultiAgentSystem | LinearDDE:
    """Return the system meant (an Example stands for its .system), or refuse like as_dde."""
    if isinstance(system, LinearDDE):
        return system
    try:
        return as_system(system)
    except ValueError:
        return as_dde(system)  # raises the message that names every accepted type


def roots_cost(system: MultiAgentSystem | LinearDDE, delays: ArrayLike,
               nodes: int | None = None, name: str = "delays", *,
               allow_large: bool = False) -> Cost:
    """Return the estimated cost of :func:`characteristic_roots` (raises if out of reach).

    Examples
    --------
    >>> import lessonlib as ll
    >>> roots_cost(ll.examples.repaired(), 0.2).large
    False
    """
    dde = as_dde(system, allow_large=allow_large)
    tau = constant_delays(dde, delays, name)
    p = col.Problem.build(dde.A0, dde.Ak, tau)
    M0 = NODES_START if nodes is None else integer("nodes", nodes, minimum=2)
    if p.tau.size == 0:
        return Cost("characteristic_roots", eig_seconds(p.d), f"{p.d} states, no delay")
    return _roots_cost(p, dde, M0, "characteristic_roots", allow_large, name)[0]


def characteristic_roots(
    system: MultiAgentSystem | LinearDDE, delays: ArrayLike, k: int = 6, *,
    nodes: int | None = None, allow_large: bool = False,
) -> CharacteristicRoots:
    r"""Return the ``k`` rightmost roots of ``det(s I - A0 - sum_k A_k e^{-s tau_k})``, checked.

    Parameters
    ----------
    system : MultiAgentSystem or LinearDDE
        A multi-agent system (its relative-state system, Lemma 1, eq. (7)) or a
        delay equation ``x' = A0 x + sum_k A_k x(t - tau_k)``.
    delays : float or array_like, shape (r,)
        Constant delays ``tau_k >= 0`` in Procedure 1 order; a scalar is one uniform delay.
    k : int
        How many roots (see :class:`CharacteristicRoots` for ties and multiplicities).
    nodes : int, optional
        Use exactly this many Chebyshev intervals ``M`` instead of choosing them; the
        checks still run and a failure raises.
    allow_large : bool
        The size of the collocation is estimated first (:func:`roots_cost`): above the
        default limits (:mod:`lessonlib._cost`, :data:`MATRIX_MAX`) the call is refused with
        the estimate unless this is True (delays so large that roots may oscillate many
        hundred times over them, or a very large relative state).

    Returns
    -------
    CharacteristicRoots

    Raises
    ------
    ValueError
        For a wrong system type, a wrong number of delays, a negative delay or a bad ``k``.
    RuntimeError
        If not even the rightmost roots can be certified (argument-principle counts
        disagree) with :data:`NODES_MAX` intervals or a matrix of size :data:`MATRIX_MAX`.
    """
    dde = as_dde(system, allow_large=allow_large)
    tau = constant_delays(dde, delays)
    k = _check_k(k)
    p = col.Problem.build(dde.A0, dde.Ak, tau)
    if p.tau.size and p.rho * p.tau_max <= TINY_DELAY:
        p = col.Problem(p.A0 + p.Ak.sum(axis=0), np.zeros((0, p.d, p.d)), np.zeros(0))
    if p.tau.size == 0:  # no delayed term (or delays below TINY_DELAY): matrix eigenvalues
        Cost("characteristic_roots", eig_seconds(p.d) * 3, f"the eigenvalues and eigenvectors "
             f"of a {p.d} x {p.d} matrix").check(allow_large)
        ev, err = _eigenvalues_with_errors(p.A0)
        order = np.lexsort((-ev.imag, -ev.real))
        ev, err = ev[order], err[order]
        take = rf.take(ev, np.ones(ev.size, dtype=int), k)
        return CharacteristicRoots(ev[:take], tau, 0, 0.0, errors=err[:take])
    M = NODES_START if nodes is None else integer("nodes", nodes, minimum=2)
    cost, top = _roots_cost(p, dde, M, "characteristic_roots", allow_large)
    cost.check(allow_large)
    why, partial, retries = "", None, 0
    while True:
        out = rf.attempt(p, M, k)
        if not isinstance(out, str):
            found = CharacteristicRoots(out.roots, tau, M, out.residual, out.multiple,
                                        out.sigma, out.counted, out.complete,
                                        _root_errors(p, out.roots, out.multiple))
            if out.complete:
                return found
            if partial is None or found.roots.size > partial.roots.size:
                partial = found
            retries += 1
            if retries >= PARTIAL_RETRIES:
                return partial
        else:
            why = out
        if nodes is not None or M >= top:
            break
        M = min(top, math.ceil(1.5 * M))
    if partial is not None:
        return partial
    raise RuntimeError(
        f"could not certify the rightmost roots for delays {tau.tolist()} with M = {M} "
        f"Chebyshev intervals: {why}"
        + ("" if allow_large or nodes is not None else
           "; pass allow_large=True to let M grow beyond the default limit")
    )


def _eigenvalues_with_errors(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues of ``A`` and an accuracy for each, :data:`EIG_FACTOR` ``eps ||A|| cond_i``.

    ``cond_i = ||y_i|| ||x_i|| / |y_i^H x_i|`` with left and right eigenvectors ``y_i``,
    ``x_i``; a defective eigenvalue has a huge one (its computed copies spread like
    ``eps^(1/m)``), so it is never mistaken for a decided one.
    """
    ev, vl, vr = scipy.linalg.eig(A, left=True, right=True)
    ev = ev.astype(complex)
    dots = np.abs(np.einsum("ij,ij->j", vl.conj(), vr))
    norms = np.linalg.norm(vl, axis=0) * np.linalg.norm(vr, axis=0)
    with np.errstate(divide="ignore"):
        cond = np.where(dots > 0, norms / np.maximum(dots, 1e-300), np.inf)
    eps = np.finfo(float).eps
    scale = max(1.0, float(np.linalg.norm(A, 2))) if A.size else 1.0
    err = np.maximum(EIG_FACTOR * eps * scale * np.minimum(cond, 1e300),
                     ROOT_RTOL * np.maximum(1.0, np.abs(ev)))
    return ev, err


def _root_errors(p: col.Problem, roots: np.ndarray,
                 multiple: tuple[tuple[complex, int, float], ...]) -> np.ndarray:
    """Accuracy of each root: a multiple root's disc radius, else ``ROOT_RTOL scale(s)``."""
    err = ROOT_RTOL * p.scale(roots)
    for value, _, radius in multiple:
        for z in (complex(value), complex(value).conjugate()):
            near = np.abs(roots - z) <= 1e-12 * max(1.0, abs(z))
            err[near] = np.maximum(err[near], radius)
    return err


def rightmost_roots(
    system: MultiAgentSystem | LinearDDE, delays: ArrayLike, k: int = 6, *,
    allow_large: bool = False,
) -> np.ndarray:
    """Return the ``k`` rightmost characteristic roots for constant delays (checked).

    The roots of ``det(s I - A0 - sum_k A_k e^{-s tau_k})`` sorted by decreasing real part,
    with multiplicity, both members of each conjugate pair listed; see
    :func:`characteristic_roots` for the method, the checks, the cost limits and the details
    returned.
    """
    return characteristic_roots(system, delays, k, allow_large=allow_large).roots


def spectral_abscissa(system: MultiAgentSystem | LinearDDE, delays: ArrayLike, *,
                      allow_large: bool = False) -> float:
    """Return ``max Re s`` over the characteristic roots for constant delays.

    Negative exactly when the relative-state system is exponentially stable, i.e. the agents
    reach consensus (Lemma 1), for these constant delays. Its sign is rounding when a root
    is on the imaginary axis: ``characteristic_roots(...).verdict`` decides with the roots'
    accuracy (stable, unstable or marginal).
    """
    return characteristic_roots(system, delays, 1, allow_large=allow_large).abscissa


# --------------------------------------------------------------- the delay margin
#: Points of the spectral check of a margin: the abscissa must be negative at these
#: fractions of the margin (a crossing the frequency sweep missed would show here).
MARGIN_CHECKS = (0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0 - 1e-6)


#: The ways :func:`delay_margin` can compute a margin.
MARGIN_METHODS = ("auto", "sweep", "modes")


def delay_margin(
    system: MultiAgentSystem | LinearDDE, direction: ArrayLike | None = None, *,
    alpha_max: float | None = None, method: str = "auto", allow_large: bool = False,
) -> DelayMargin:
    r"""Return the exact delay margin along ``tau = alpha d`` for constant delays.

    The margin is ``alpha* = inf {alpha >= 0 : some root of det Delta(s) has Re s >= 0 at
    tau = alpha d}`` for the relative-state system, eq. (7): every constant
    delay vector ``alpha d`` with ``0 <= alpha < alpha*`` gives consensus, and
    ``alpha* d`` does not. Compare ``lmi.max_delay``, whose bound along the same ray can
    never exceed it (``docs/theory.md``, "What Theorem 1 can be compared with").

    Parameters
    ----------
    system : MultiAgentSystem or LinearDDE
        The multi-agent system (its relative-state system is used) or a delay equation.
    direction : array_like, shape (r,), optional
        The ray ``d``, ``d_k >= 0`` in Procedure 1 order, in its own units as in
        ``lmi.max_delay`` (not normalised: ``2 d`` halves the margin); default all ones,
        i.e. one uniform delay ``alpha``.
    alpha_max : float, optional
        End of the search. Default :func:`lessonlib.exact.crossings.default_alpha_max`:
        ``100 / (rho max_k d_k)``, ``rho = ||A0|| + sum_k ||A_k||`` the bound on the
        frequency of any root on the imaginary axis. Not used by the per-mode route, which
        is exact for every delay.
    method : {"auto", "sweep", "modes"}
        ``"modes"``: one uniform delay (every ``d_k`` equal), mode by mode
        (:func:`lessonlib.exact.crossings.uniform_delay_margin`, Chen, Gu & Nett): no sweep
        and no collocation, the same margin to about 1e-15 at a small fraction of the cost,
        and exact for every delay. ``"sweep"``: the frequency sweep along the ray, checked
        by collocation (below). ``"auto"`` (default) takes ``"modes"`` for a uniform
        direction and ``"sweep"`` otherwise.
    allow_large : bool
        Each stage is estimated first (the sweep, then the collocation checks at the
        margin found); above the default limits of :mod:`lessonlib._cost` it is refused
        with the estimate unless this is True.

    Returns
    -------
    DelayMargin
        A float with ``.omega`` (the root ``i omega`` at the margin), ``.reason`` and
        ``.alpha_max``. It is ``0`` when the system is not stable without delay, and
        ``inf`` when no root reaches the imaginary axis for ``alpha <= alpha_max``
        (``.alpha_max`` says how far that was checked; ``inf`` there means for every
        ``alpha``, proved by sweeping one period of commensurate delays).

    Notes
    -----
    Two steps, so that each checks the other. (1) The frequency sweep of
    :func:`lessonlib.exact.crossings.ray_crossings` finds the first ``alpha`` at which
    ``i omega`` is a root (roots of a retarded equation move continuously with ``alpha``
    and ``s = 0`` does not depend on the delays, so stability is lost exactly there).
    (2) The spectral abscissa from collocation (:func:`spectral_abscissa`) must be
    negative at :data:`MARGIN_CHECKS` fractions of that ``alpha`` and close to zero at it;
    if one is not, the sweep missed a crossing (one where the number of roots in the
    right half-plane does not change), and the margin is instead the first zero of the
    abscissa, bracketed on a finer grid and found by ``brentq``; ``.reason`` says so.
    A root that touches the axis and returns between two checked points is not seen.
    """
    owner = system if isinstance(system, LinearDDE) else _system_or_dde(system)
    d = cr.ray_direction(owner, direction)
    # The margin along d is the margin along d / max_k d_k divided by max_k d_k: searching
    # the normalised ray keeps alpha of the order of the delays themselves, however d is
    # scaled (d = (0, 0, 1e303) once overflowed inside the sweep).
    unit = float(d.max())
    d = d / unit

    def margin(alpha: float, omega: float, reason: str, searched: float) -> DelayMargin:
        return DelayMargin(alpha / unit, omega, reason, searched / unit)

    if alpha_max is not None:
        alpha_max = cr._positive_alpha_max(alpha_max) * unit
        if not math.isfinite(alpha_max):
            raise ValueError(f"alpha_max times max(direction) overflows; scale the direction "
                             f"{(d * unit).tolist()} or alpha_max down")
    if method not in MARGIN_METHODS:
        raise ValueError(f"method must be one of {MARGIN_METHODS}; got {method!r}")
    uniform = bool(np.all(d == d[0]))
    if method == "modes" and not uniform:
        raise ValueError("method='modes' needs a uniform direction (every d_k equal); got "
                         f"{d.tolist()}")
    if method == "modes" or (method == "auto" and uniform):
        found, _ = cr.uniform_delay_margin(owner, allow_large=allow_large)
        exact_for_all = math.inf if found > 0 else 0.0
        # real data: the roots of the whole system come in pairs +-i omega (a complex mode's
        # crossing at -i omega has its conjugate mode's at +i omega)
        return margin(float(found), abs(found.omega), found.reason + " (per-mode route, exact "
                      "for every uniform delay)", exact_for_all)
    dde = as_dde(owner, allow_large=allow_large)
    H = dde.delay_free_matrix
    a0 = float(np.linalg.eigvals(H).real.max())
    scale = max(1.0, float(np.linalg.norm(H, 2)))
    if a0 >= -1e-12 * scale:
        return margin(0.0, math.nan, f"not stable without delay (spectral abscissa "
                      f"{num(a0)} >= 0)", 0.0)
    amax = cr.default_alpha_max(dde, d) if alpha_max is None else alpha_max
    found, searched, exhaustive = cr.ray_crossings(dde, d, amax, allow_large=allow_large)
    top = found[0].alpha if found else (amax if math.isinf(searched) else searched)
    checks = MARGIN_CHECKS if found else np.linspace(0.1, 1.0, 10)
    p_top = col.Problem.build(dde.A0, dde.Ak, top * d)
    if p_top.tau.size:
        each, _ = _roots_cost(p_top, dde, NODES_START, "delay_margin", allow_large)
        each.times(len(checks) + 1, f"{len(checks) + 1} collocations to check the sweep"
                   ).check(allow_large)
    prev = 0.0
    for f in checks:
        if spectral_abscissa(dde, f * top * d, allow_large=allow_large) >= 0:  # missed one
            alpha = _first_sign_change(dde, d, prev, f * top, allow_large)
            roots = characteristic_roots(dde, alpha * d, 1, allow_large=allow_large).roots
            return margin(alpha, float(abs(roots[0].imag)), "spectral abscissa reaches 0 "
                          "(found by collocation; the frequency sweep missed it)", amax)
        prev = f * top
    if not found:
        where = "any alpha (one full period of the commensurate delays swept)" if exhaustive \
            else f"alpha <= {num(top / unit, 6)}"
        return margin(math.inf, math.nan, f"no root reaches the imaginary axis for {where}",
                      math.inf if exhaustive else top)
    c = found[0]
    roots = characteristic_roots(dde, c.alpha * d, 2, allow_large=allow_large)
    near = np.abs(roots.roots - 1j * c.omega).min()
    if near > 1e-6 * max(1.0, c.omega):
        raise RuntimeError(
            f"the frequency sweep puts a root at {c.omega:.6g}j for alpha = {c.alpha:.6g}, "
            f"but the rightmost roots there are {roots.roots.tolist()}"
        )
    return margin(c.alpha, c.omega, f"roots {num(c.omega, 6)}j cross the imaginary axis", amax)


def margin_cost(system: MultiAgentSystem | LinearDDE, direction: ArrayLike | None = None,
                alpha_max: float | None = None) -> Cost:
    """Return the estimated cost of :func:`delay_margin` along ``direction`` (a rough one).

    A uniform direction costs the per-mode route; another one the frequency sweep plus the
    collocation checks at a delay of the order ``1 / rho`` (the margin itself is not known
    before the sweep, which :func:`delay_margin` re-estimates once it is).

    Examples
    --------
    >>> import lessonlib as ll
    >>> margin_cost(ll.examples.repaired()).detail
    '2 Laplacian modes (per-mode route)'
    """
    owner = system if isinstance(system, LinearDDE) else _system_or_dde(system)
    d = cr.ray_direction(owner, direction)
    if np.all(d == d[0]):
        count = 1 if isinstance(owner, LinearDDE) else owner.N - 1
        n = owner.d if isinstance(owner, LinearDDE) else owner.n
        return Cost("delay_margin", eig_seconds(count) + count * 30 * eig_seconds(2 * n * n),
                    f"{count} Laplacian modes (per-mode route)")
    dde = as_dde(owner, allow_large=True)  # its memory is part of the estimate below
    sweep = cr.sweep_cost(dde, d, alpha_max)
    p = col.Problem.build(dde.A0, dde.Ak, d * cr.default_alpha_max(dde, d) / 100)  # ~ 1 / rho
    each = _roots_cost(p, dde, NODES_START, "delay_margin", True)[0] if p.tau.size else sweep
    return Cost("delay_margin", sweep.seconds + 9 * each.seconds, f"{sweep.detail}, then 9 "
                "collocations", max(sweep.nbytes, each.nbytes))


def _first_sign_change(dde: LinearDDE, d: np.ndarray, lo: float, hi: float,
                       allow_large: bool = False) -> float:
    """First ``alpha`` in ``(lo, hi]`` with spectral abscissa 0 (abscissa < 0 at ``lo``)."""
    f = lambda a: spectral_abscissa(dde, a * d, allow_large=allow_large)  # noqa: E731
    grid = np.linspace(lo, hi, 17)
    for a, b in itertools.pairwise(grid):
        if f(b) >= 0:
            return float(brentq(f, a, b, xtol=1e-14 * max(1.0, b)))
    return float(hi)  # unreachable: f(hi) >= 0


# ------------------------------------------------------------- the 2-D stable region
@dataclass(frozen=True)
class StableRegion:
    """Exact stability of constant delays on a grid of a 2-D slice ``(tau_k1, tau_k2)``.

    Attributes
    ----------
    k1, k2 : int
        The two 0-based delay indices (Procedure 1 order) that vary, as in ``lmi.region``.
    tau1, tau2 : numpy.ndarray
        Grid values of ``tau_k1`` (x axis) and ``tau_k2`` (y axis).
    base : numpy.ndarray
        The delays of the other edges (entries ``k1`` and ``k2`` are ignored).
    abscissa : numpy.ndarray, shape (len(tau2), len(tau1))
        Spectral abscissa at each grid point, ``abscissa[j, i]`` at ``(tau1[i], tau2[j])``
        (the layout of ``matplotlib``'s ``contour(tau1, tau2, abscissa, levels=[0])``,
        whose zero level is the exact boundary).
    tolerance : numpy.ndarray, same shape
        The accuracy of each abscissa (:attr:`CharacteristicRoots.tolerance`).
    """

    k1: int
    k2: int
    tau1: np.ndarray
    tau2: np.ndarray
    base: np.ndarray
    abscissa: np.ndarray
    tolerance: np.ndarray | None = None

    def _tolerance(self) -> np.ndarray:
        return np.zeros_like(self.abscissa) if self.tolerance is None else self.tolerance

    @property
    def stable(self) -> np.ndarray:
        """Boolean grid: certainly stable, ``abscissa < -tolerance`` (consensus)."""
        return self.abscissa < -self._tolerance()

    @property
    def marginal(self) -> np.ndarray:
        """Boolean grid: a root on the imaginary axis to within the accuracy (undecidable)."""
        return np.abs(self.abscissa) <= self._tolerance()

    @property
    def fraction(self) -> float:
        """Share of grid points that are stable."""
        return float(self.stable.mean())

    def __str__(self) -> str:
        k1, k2 = self.k1, self.k2
        return (f"exact stable region in (tau_{k1 + 1}, tau_{k2 + 1}) on a "
                f"{self.tau1.size} x {self.tau2.size} grid over [0, {num(self.tau1[-1])}] x "
                f"[0, {num(self.tau2[-1])}]: {100 * self.fraction:.1f}% of points stable")


def stable_region(
    system: MultiAgentSystem | LinearDDE, tau1: ArrayLike, tau2: ArrayLike,
    k1: int = 0, k2: int = 1, base: ArrayLike = 0.0, *, allow_large: bool = False,
    progress: Progress | None = None,
) -> StableRegion:
    """Return the spectral abscissa on the grid ``tau1 x tau2`` of delays ``(k1, k2)``.

    Parameters
    ----------
    system : MultiAgentSystem or LinearDDE
        As in :func:`characteristic_roots`.
    tau1, tau2 : array_like, 1-D
        Non-negative grid values of ``tau_k1`` and ``tau_k2``.
    k1, k2 : int
        The two delays that vary, 0-based in Procedure 1 order (``k1 != k2``), as in
        ``lmi.region``, whose certified boundary ``(x, y)`` can be drawn on the same axes.
    base : float or array_like, shape (r,)
        The other delays, held fixed (a scalar: all equal).
    allow_large, progress
        The grid is estimated first (points times the cost of one root computation at the
        largest delays); above the default limits of :mod:`lessonlib._cost` it is refused
        with the estimate unless ``allow_large``; ``progress(fraction, text)`` after each
        row (a long allowed run prints its progress by default).

    Returns
    -------
    StableRegion
        With the abscissa grid; ``.stable`` is the exact stable set on the grid, ready to
        overlay on the LMI's certified region.
    """
    dde = as_dde(system, allow_large=allow_large)
    t1 = np.atleast_1d(real_array("tau1", tau1))
    t2 = np.atleast_1d(real_array("tau2", tau2))
    for name, t in (("tau1", t1), ("tau2", t2)):
        if t.ndim != 1 or t.size == 0 or np.any(t < 0):
            raise ValueError(f"{name} must be a non-empty 1-D array of delays >= 0; got "
                             f"shape {t.shape}, min {t.min() if t.size else 'n/a'}")
    k1, k2 = _slice_indices(k1, k2, dde.r)
    tau = constant_delays(dde, base, "base").copy()
    corner = tau.copy()
    corner[k1], corner[k2] = t1.max(), t2.max()
    p = col.Problem.build(dde.A0, dde.Ak, corner)
    each = (_roots_cost(p, dde, NODES_START, "stable_region", allow_large,
                        "delays (tau1, tau2, base)")[0] if p.tau.size
            else Cost("stable_region", eig_seconds(p.d) * 3, f"{p.d} states"))
    cost = each.times(t1.size * t2.size, f"{t1.size * t2.size} grid points")
    cost.check(allow_large)
    tell = cost.reporter(progress)
    out = np.empty((t2.size, t1.size))
    tol = np.empty_like(out)
    for j, b in enumerate(t2):
        for i, a in enumerate(t1):
            tau[k1], tau[k2] = a, b
            roots = characteristic_roots(dde, tau, 1, allow_large=allow_large)
            out[j, i], tol[j, i] = roots.abscissa, roots.tolerance
        if tell is not None:
            tell((j + 1) / t2.size, f"row {j + 1} of {t2.size}")
    return StableRegion(k1, k2, t1, t2, tau, out, tol)
