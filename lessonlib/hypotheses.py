"""The paper's hypotheses, each a :class:`~lessonlib.verdict.Verdict` with the numbers behind it.

:func:`report` maps these keys to verdicts:

``stabilizable``          Assumption 2, (A, B) stabilizable (PBH test).
``feedback_hurwitz``      Section III, "K such that A - BK is Hurwitz", as printed.
``spanning_tree``         a directed spanning tree: what Lemma 1 and consensus need.
``root_is_agent_1``       informational: Lemma 1 does not need it.
``strongly_connected``    Assumption 1 as printed; the paper's own example fails it.
``zero_delay_consensus``  every ``A - lambda_i BK`` Hurwitz: consensus without delay.
``common_lyapunov``       one ``P > 0`` with ``(A - lambda_i BK)^H P + P (A - lambda_i BK) < 0``
                          for every ``lambda_i``: what Theorem 1's ``I kron P`` needs.

The last two are necessary for Theorem 1 at every bound: the LMI forces ``Pbig F + F^T Pbig
< 0``, ``F = I kron A - Lbar kron BK`` (``Sigma = 1 kron v``; lesson 04 derives it).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator, Mapping
from typing import Any

import cvxpy as cp
import numpy as np
from numpy.typing import ArrayLike

from . import graphs
from ._format import agents, cnum, cnums, html_table, num, text_table
from ._validate import as_system, real_array
from .lemma1 import modes as delay_free_modes
from .system import MultiAgentSystem
from .verdict import Verdict

#: Real parts above ``-HURWITZ_TOL * max(1, ||M||)`` do not count as stable.
_HURWITZ_TOL = 1e-9
#: The common-Lyapunov margin (trace P = 1) must be beyond this, either way, to decide.
MARGIN_TOL = 1e-7


class _HypothesisReport(Mapping[str, Verdict]):
    """Hypothesis keys to verdicts; prints as a table.

    Examples
    --------
    >>> from lessonlib import examples
    >>> rep = report(examples.repaired())
    >>> rep.failed, rep.undecided
    (['strongly_connected'], [])
    >>> print(rep["spanning_tree"])
    directed spanning tree: ✔ holds: roots (agents reaching all others): 1
    """

    def __init__(self, checks: Mapping[str, Verdict]) -> None:
        self._checks = dict(checks)

    def __getitem__(self, key: str) -> Verdict:
        return self._checks[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._checks)

    def __len__(self) -> int:
        return len(self._checks)

    @property
    def failed(self) -> list[str]:
        """Keys of the hypotheses that fail (not those left undecided)."""
        return [k for k, v in self._checks.items() if v.holds is False]

    @property
    def undecided(self) -> list[str]:
        """Keys of the hypotheses that could not be decided."""
        return [k for k, v in self._checks.items() if v.holds is None]

    def _rows(self) -> list[list[str]]:
        word = {True: "yes", False: "NO", None: "undecided"}
        return [[k, word[v.holds], v.sentence] for k, v in self._checks.items()]

    def __repr__(self) -> str:
        return text_table(["hypothesis", "holds", "detail"], self._rows())

    def _repr_html_(self) -> str:
        return html_table(["hypothesis", "holds", "detail"], self._rows(),
                          "The paper's hypotheses, computed")


def is_hurwitz(M: ArrayLike) -> tuple[bool, np.ndarray]:
    """Return whether ``M`` is Hurwitz (with ``_HURWITZ_TOL``) and its eigenvalues.

    Examples
    --------
    >>> from lessonlib import examples
    >>> s = examples.paper().system
    >>> ok, ev = is_hurwitz(s.A - s.BK)  # Section III says it is; it is not
    >>> ok, cnums(ev)
    (False, '0.5 ± 1.5j')
    """
    M = np.asarray(M) if np.iscomplexobj(M) else real_array("M", M)
    if M.ndim != 2 or M.shape[0] != M.shape[1]:
        raise ValueError(f"M must be a square matrix; got shape {M.shape}")
    ev = np.linalg.eigvals(M)
    scale = max(1.0, float(np.linalg.norm(M, 2))) if M.size else 1.0
    return bool(ev.real.max(initial=-np.inf) < -_HURWITZ_TOL * scale), ev


def stabilizable(A: ArrayLike, B: ArrayLike) -> tuple[bool, list[complex]]:
    """PBH test: whether (A, B) is stabilizable, and the uncontrollable modes with Re >= 0.

    Examples
    --------
    >>> stabilizable([[1.0, 0.0], [0.0, -1.0]], [[0.0], [1.0]])
    (False, [(1+0j)])
    """
    A, B = real_array("A", A, ndim=2), real_array("B", B, ndim=2)
    n = A.shape[0]
    if A.shape != (n, n) or B.shape[0] != n:
        raise ValueError(f"A must be square and B have as many rows; got {A.shape}, {B.shape}")
    bad = []
    for lam in np.linalg.eigvals(A):
        if lam.real >= -_HURWITZ_TOL * max(1.0, abs(lam)):
            s = np.linalg.svd(np.hstack([A - lam * np.eye(n), B]), compute_uv=False)
            if s[-1] <= 1e-10 * max(1.0, s[0]):  # [A - lam I, B] loses rank
                bad.append(complex(lam))
    return not bad, bad


def common_lyapunov(A: ArrayLike, BK: ArrayLike, lambdas: ArrayLike) -> Verdict:
    """Look for ``P > 0`` with ``F_i^H P + P F_i < 0``, ``F_i = A - lambda_i BK``, for all i.

    A margin SDP (max ``t``: ``P >= t I``, each ``F_i^H P + P F_i <= -t I`` in real form,
    ``trace P = 1``), decided by numpy eigenvalues of ``P``; ``evidence``: ``margin``, ``P``.

    Examples
    --------
    >>> from lessonlib import examples
    >>> s = examples.paper().system  # an unstable mode: no common P (docs/errata.md E5)
    >>> v = common_lyapunov(s.A, s.BK, np.linalg.eigvals(s.reduced_laplacian))
    >>> v.holds, v.sentence.startswith("no common P exists")
    (False, True)
    """
    A, BK = real_array("A", A, ndim=2), real_array("BK", BK, ndim=2)
    n = A.shape[0]
    if A.shape != (n, n) or BK.shape != (n, n):
        raise ValueError(f"A and BK must be square of one size; got {A.shape} and {BK.shape}")
    lambdas = np.atleast_1d(np.asarray(lambdas))
    if not np.issubdtype(lambdas.dtype, np.number) or not np.all(np.isfinite(lambdas)):
        raise ValueError(f"lambdas must be finite (complex) numbers; got {lambdas.tolist()}")
    lams = [complex(v) for v in lambdas if np.imag(v) >= 0]  # one per conjugate pair
    subject = "common Lyapunov P for all modes (I kron P)"
    if not lams:
        return _verdict(subject, True, "no modes to stabilise (N = 1)")
    P, t = cp.Variable((n, n), symmetric=True), cp.Variable()
    constraints = [P >> t * np.eye(n), cp.trace(P) == 1]
    for lam in lams:
        F = A - lam * BK
        re_H = F.real.T @ P + P @ F.real
        im_H = P @ F.imag - F.imag.T @ P
        H = re_H if lam.imag == 0 else cp.bmat([[re_H, -im_H], [im_H, re_H]])
        constraints.append((H + H.T) / 2 << -t * np.eye(H.shape[0]))
    problem = cp.Problem(cp.Maximize(t), constraints)
    try:
        with warnings.catch_warnings():  # "inaccurate": numpy's check of P decides
            warnings.filterwarnings("ignore", "Solution may be inaccurate")
            problem.solve(solver=cp.CLARABEL)
    except cp.SolverError as exc:
        return _verdict(subject, None, f"the solver failed ({exc})")
    if t.value is None or P.value is None:
        return _verdict(subject, None, f"the solver stopped ({problem.status})")
    margin, Pm = float(t.value), (P.value + P.value.T) / 2
    worst = max(float(np.linalg.eigvalsh((H + H.conj().T) / 2).max()) for H in (
        F.conj().T @ Pm + Pm @ F for F in (A - lam * BK for lam in lams)))
    pmin = float(np.linalg.eigvalsh(Pm).min())
    tol = 1e-9 * max(1.0, float(np.abs(Pm).max()) * (1 + float(np.abs(A).max() + np.abs(BK).max())))
    if margin > MARGIN_TOL and pmin > tol and worst < -tol:
        return _verdict(subject, True, f"found P > 0 (min eig {num(pmin)}) with every "
                        f"F_i^H P + P F_i < 0 (largest eig {num(worst)}); LMI margin "
                        f"{num(margin)}", margin=margin, P=Pm)
    if margin < -MARGIN_TOL and problem.status == cp.OPTIMAL:  # not an inaccurate optimum
        return _verdict(subject, False, f"no common P exists: the best LMI margin is "
                        f"{num(margin)} < 0, so Theorem 1 with I kron P certifies no delay "
                        "bound", margin=margin, P=None)
    return _verdict(subject, None, f"the best LMI margin {num(margin)} ({problem.status}) "
                    "decides nothing", margin=margin, P=None)


def _verdict(subject: str, holds: bool | None, sentence: str, **evidence: Any) -> Verdict:
    status = {True: "holds", False: "fails", None: "undecided"}[holds]
    return Verdict(status, holds, sentence, evidence, subject=subject)


def report(system: MultiAgentSystem) -> _HypothesisReport:
    """Check the paper's hypotheses for ``system`` (the keys of the module docstring).

    Examples
    --------
    >>> import lessonlib as ll
    >>> rep = report(ll.examples.paper())
    >>> rep.failed
    ['feedback_hurwitz', 'strongly_connected', 'zero_delay_consensus', 'common_lyapunov']
    >>> print(rep["feedback_hurwitz"])
    A - BK Hurwitz (Section III): ✘ fails: eig(A - BK) = 0.5 ± 1.5j
    """
    system = as_system(system)
    A, BK = system.A, system.BK
    out: dict[str, Verdict] = {}
    ok, bad = stabilizable(A, system.B)
    out["stabilizable"] = _verdict(
        "(A, B) stabilizable (Assumption 2)", ok, f"eig(A) = {cnums(np.linalg.eigvals(A))}; "
        + ("every mode with Re >= 0 is controllable" if ok else
           f"uncontrollable modes with Re >= 0: {cnums(bad)}"))
    ok, ev = is_hurwitz(A - BK)
    out["feedback_hurwitz"] = _verdict("A - BK Hurwitz (Section III)", ok,
                                       f"eig(A - BK) = {cnums(ev)}", eigenvalues=tuple(ev),
                                       max_real_part=float(ev.real.max()))
    rts = graphs.roots(system.adjacency)
    out["spanning_tree"] = _verdict(
        "directed spanning tree", bool(rts), f"roots (agents reaching all others): "
        f"{agents(rts)}" if rts else "no agent reaches all others: L has a repeated zero")
    out["root_is_agent_1"] = _verdict(
        "agent 1 is a root", 0 in rts,
        ("agent 1 is the only root: it listens to nobody and leads" if rts == [0] else
         f"roots: {agents(rts)}") + ("" if 0 in rts else "; Lemma 1 still holds"))
    out["strongly_connected"] = _verdict(
        "strongly connected (Assumption 1 as printed)", len(rts) == system.N,
        "every agent reaches every other" if len(rts) == system.N else
        f"only {len(rts)} of {system.N} agents reach all others")
    m = delay_free_modes(system)
    out["zero_delay_consensus"] = _zero_delay(system, m, bool(rts))
    out["common_lyapunov"] = common_lyapunov(A, BK, m.laplacian_eigenvalues)
    return _HypothesisReport(out)


def _zero_delay(system: MultiAgentSystem, m: Any, tree: bool) -> Verdict:
    subject = "consensus without delay"
    if system.N == 1:
        return _verdict(subject, True, "a single agent is trivially in consensus")
    tol = _HURWITZ_TOL * max(1.0, float(np.abs(system.A).max() + np.abs(system.BK).max()))
    ok = bool(np.all(m.abscissae < -tol))
    lam = m.laplacian_eigenvalues
    text = "; ".join(f"lambda = {cnum(li)}: max Re eig(A - lambda BK) = {num(ai)}"
                     for li, ai in zip(lam, m.abscissae, strict=True) if np.imag(li) >= 0)
    if not tree:
        text += ("; no spanning tree, so Lbar has the eigenvalue 0, whose mode is A itself"
                 + ("; A is Hurwitz, so every agent decays to 0" if is_hurwitz(system.A)[0] else
                    ", not Hurwitz: consensus fails whatever K is"))
    if not ok:
        worst = int(np.argmax(m.abscissae))
        text += (f"; the mode lambda = {cnum(lam[worst])} has eigenvalues "
                 f"{cnums(m.mode_eigenvalues[worst])}")
    return _verdict(subject, ok, text, lambdas=tuple(lam),
                    mode_abscissae=tuple(float(a) for a in m.abscissae))
