"""The paper's hypotheses, checked with the numbers behind each verdict.

:func:`report` returns a :class:`HypothesisReport`, a mapping from these keys to a
:class:`lessonlib.verdict.Verdict` (``.holds``: ``True``, ``False``, or ``None`` when it
could not be decided; ``.sentence`` with the numbers; ``.evidence`` the numbers by name;
``.subject`` the hypothesis in words):

``stabilizable``
    Assumption 2: (A, B) stabilizable (PBH test on the eigenvalues with Re >= 0).
``feedback_hurwitz``
    Section III: "K such that A - BK is Hurwitz", as the paper states it.
``spanning_tree``
    The graph has a directed spanning tree (what Lemma 1 and consensus need).
``root_is_agent_1``
    Agent 1 is a root. Informational: Lemma 1 does not need it (see :mod:`lessonlib.lemma1`),
    but when agent 1 is the only root it is the leader whose state everybody follows.
``strongly_connected``
    Assumption 1 as printed ("strongly connected"); the paper's own example is not.
``zero_delay_consensus``
    Every ``A - lambda_i BK`` Hurwitz, lambda_i the eigenvalues of Lbar (the nonzero
    Laplacian eigenvalues when the graph has a spanning tree; complex on some digraphs):
    consensus without delay. Without a spanning tree Lbar has the eigenvalue 0, whose mode
    is ``A`` itself: consensus then needs ``A`` Hurwitz (every agent decays to 0).
``common_lyapunov``
    One ``P > 0`` with ``(A - lambda_i BK)^H P + P (A - lambda_i BK) < 0`` for every
    lambda_i: the restriction that Theorem 1's ``I kron P`` imposes
    (``docs/errata.md`` E5). A small LMI (cvxpy, solved by
    Clarabel) verified with numpy eigenvalues.

Why the last two are necessary for Theorem 1 at *every* delay bound (with ``mu_k >= 0``):
put the same vector ``v`` in every block of Sigma (``Sigma = 1 kron v``). The R_k and S_kj
terms of Pi then cancel (in both variants), and ``Sigma^T Pi Sigma = v^T (Pbig F + F^T Pbig
+ sum_k mu_k Qbig_k) v`` with ``F = I kron A - Lbar kron BK``, while ``xi Sigma = F v`` makes
the Gamma term non-negative. So the LMI forces ``Pbig F + F^T Pbig < 0``: ``F`` must be
Hurwitz (``zero_delay_consensus``), and with ``Pbig = I kron P`` and ``v = w kron u``,
``Lbar w = lambda w``, ``P`` must be a common Lyapunov matrix of every ``A - lambda BK``
(``common_lyapunov``). When either fails, no taubar can be certified.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import cvxpy as cp
import numpy as np

from . import graphs
from ._arrays import as_system, real_array
from ._conic import Compiled, margin_problem
from ._cost import Cost, eig_seconds
from ._format import agents, cnum, cnums, html_table, max_real, num, text_table
from .lemma1 import mode_decomposition
from .system import MultiAgentSystem
from .verdict import Verdict

#: Real parts above ``-HURWITZ_TOL * max(1, ||M||)`` do not count as stable.
HURWITZ_TOL = 1e-9
#: A common-Lyapunov margin (with trace P = 1) must exceed this to count as feasible.
MARGIN_TOL = 1e-7


def _verdict(label: str, holds: bool | None, sentence: str, **evidence: Any) -> Verdict:
    """Return one hypothesis as a :class:`~lessonlib.verdict.Verdict` ("holds", "fails", ...).

    ``holds=None`` (a solver that did not finish, a margin within the tolerance of 0) is
    "undecided", never counted as a failure.
    """
    status = {True: "holds", False: "fails", None: "undecided"}[holds]
    return Verdict(status, holds, sentence, evidence, subject=label)


class HypothesisReport(Mapping[str, Verdict]):
    """Mapping of hypothesis keys to :class:`~lessonlib.verdict.Verdict`; renders as a table."""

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
        return [k for k, c in self._checks.items() if c.holds is False]

    @property
    def undecided(self) -> list[str]:
        """Keys of the hypotheses that could not be decided (``holds is None``)."""
        return [k for k, c in self._checks.items() if c.holds is None]

    def _rows(self) -> list[list[str]]:
        word = {True: "yes", False: "NO", None: "undecided"}
        return [[k, word[c.holds], c.sentence] for k, c in self._checks.items()]

    def __str__(self) -> str:
        return text_table(["hypothesis", "holds", "detail"], self._rows())

    def __repr__(self) -> str:
        return str(self)

    def _repr_html_(self) -> str:
        return html_table(["hypothesis", "holds", "detail"], self._rows(),
                          "The paper's hypotheses, computed")


def is_hurwitz(M: np.ndarray) -> tuple[bool, np.ndarray]:
    """Return whether ``M`` is Hurwitz (with :data:`HURWITZ_TOL`) and its eigenvalues."""
    M = np.asarray(M)
    if not np.iscomplexobj(M):
        M = real_array("M", M)
    if M.ndim != 2 or M.shape[0] != M.shape[1]:
        raise ValueError(f"M must be a square matrix; got shape {M.shape}")
    ev = np.linalg.eigvals(M)
    scale = max(1.0, float(np.linalg.norm(M, 2))) if M.size else 1.0
    return bool(max_real(ev) < -HURWITZ_TOL * scale), ev


def stabilizable(A: np.ndarray, B: np.ndarray) -> tuple[bool, list[complex]]:
    """PBH test: return whether (A, B) is stabilizable and the uncontrollable modes with Re >= 0."""
    A = real_array("A", A, ndim=2)
    B = real_array("B", B, ndim=2)
    n = A.shape[0]
    if A.shape != (n, n) or B.shape[0] != n:
        raise ValueError(f"A must be square and B have as many rows; got A {A.shape}, B "
                         f"{B.shape}")
    bad = []
    for lam in np.linalg.eigvals(A):
        if lam.real < -HURWITZ_TOL * max(1.0, abs(lam)):
            continue
        s = np.linalg.svd(np.hstack([A - lam * np.eye(n), B]), compute_uv=False)
        if s[-1] <= 1e-10 * max(1.0, s[0]):  # [A - lam I, B] loses rank: uncontrollable
            bad.append(complex(lam))
    return not bad, bad


@dataclass(frozen=True)
class CommonLyapunov:
    """Result of the common-Lyapunov LMI: the margin, the verified ``P`` (or None), a sentence.

    ``holds`` is ``None`` when nothing was decided (the solver stopped or failed, or the best
    margin is within :data:`MARGIN_TOL` of 0).
    """

    holds: bool | None
    margin: float
    P: np.ndarray | None
    detail: str


def common_lyapunov(A: np.ndarray, BK: np.ndarray, lambdas: np.ndarray) -> CommonLyapunov:
    """Look for ``P > 0`` with ``F_i^H P + P F_i < 0``, ``F_i = A - lambda_i BK``, for all i.

    A complex Hermitian condition ``H < 0`` is imposed through its real form
    ``[[Re H, -Im H], [Im H, Re H]] < 0``. Solved as a margin SDP (:mod:`lessonlib._conic`); the
    verdict comes from numpy eigenvalues of the returned ``P``, never from the status word.
    """
    A = real_array("A", A, ndim=2)
    BK = real_array("BK", BK, ndim=2)
    n = A.shape[0]
    if A.shape != (n, n) or BK.shape != (n, n):
        raise ValueError(f"A and BK must be square of one size; got A {A.shape} and BK "
                         f"{BK.shape}")
    lambdas = np.asarray(lambdas)
    # one condition per conjugate pair is enough: conjugate F gives the conjugate H
    lams = [lam for lam in lambdas if lam.imag >= 0] if np.iscomplexobj(lambdas) else list(lambdas)
    if not lams:
        return CommonLyapunov(True, np.inf, np.eye(n), "no modes to stabilise (N = 1)")
    P = cp.Variable((n, n), symmetric=True, name="P")
    negative = []
    for lam in lams:
        F = A - lam * BK
        Fr, Fi = np.real(F), np.imag(F)
        re_H = Fr.T @ P + P @ Fr
        if np.abs(Fi).max(initial=0.0) == 0:
            negative.append(re_H)
        else:  # H = F^H P + P F = Re H + i Im H, Im H = P Fi - Fi^T P
            im_H = P @ Fi - Fi.T @ P
            negative.append(cp.bmat([[re_H, -im_H], [im_H, re_H]]))
    problem, margin = margin_problem([P], negative)
    sol = Compiled(problem, margin, [P]).solve({})
    if not sol.solved or not np.isfinite(sol.margin):
        return CommonLyapunov(None, sol.margin, None,
                              f"undecided: the solver did not finish ({sol.status}); no P "
                              "verified")
    Pm = sol.matrices["P"]
    worst = max(
        float(np.linalg.eigvalsh(_hermitian_lyap(A - lam * BK, Pm)).max()) for lam in lams
    )
    pmin = float(np.linalg.eigvalsh(Pm).min())
    scale = max(1.0, float(np.abs(Pm).max()) * max(1.0, float(np.abs(A).max() + np.abs(BK).max())))
    tol = 1e-9 * scale
    verified = sol.margin > MARGIN_TOL and pmin > tol and worst < -tol
    if verified:
        detail = (f"found P > 0 (min eig {num(pmin)}) with every F_i^H P + P F_i < 0 "
                  f"(largest eig {num(worst)}); LMI margin {num(sol.margin)}")
    elif sol.margin < -MARGIN_TOL:
        detail = (f"no common P exists: the best LMI margin is {num(sol.margin)} < 0 "
                  f"(largest eig of F_i^H P + P F_i at the optimum {num(worst)}), so Theorem 1 "
                  "with I kron P certifies no delay bound at all")
    else:
        detail = (f"undecided: the best LMI margin {num(sol.margin)} is within {MARGIN_TOL:g} of 0 "
                  f"(min eig P {num(pmin)}, largest eig of F_i^H P + P F_i {num(worst)})")
        return CommonLyapunov(None, sol.margin, None, detail)
    return CommonLyapunov(verified, sol.margin, Pm if verified else None, detail)


def _hermitian_lyap(F: np.ndarray, P: np.ndarray) -> np.ndarray:
    H = F.conj().T @ P + P @ F
    return (H + H.conj().T) / 2


def report(system: MultiAgentSystem, *, allow_large: bool = False) -> HypothesisReport:
    """Check the paper's hypotheses for ``system``; see the module docstring for the keys.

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
    A, B, BK = system.A, system.B, system.BK
    d = (system.N - 1) * system.n
    Cost("hypotheses.report", 3 * eig_seconds(d) + 3e-6 * system.N ** 2
         + 2e-2 * system.N * system.n ** 2, f"the {d} x {d} relative-state matrix, its "
         f"{system.N - 1} modes and a common-Lyapunov LMI with as many blocks",
         8.0 * 3 * d * d).check(allow_large)
    out: dict[str, Verdict] = {}

    ok, bad = stabilizable(A, B)
    eig_A = np.linalg.eigvals(A)
    out["stabilizable"] = _verdict(
        "(A, B) stabilizable (Assumption 2)", ok,
        f"eig(A) = {cnums(eig_A)}; " + ("every mode with Re >= 0 is controllable" if ok else
                                       f"uncontrollable modes with Re >= 0: {cnums(bad)}"),
        eigenvalues=tuple(eig_A), uncontrollable=tuple(bad))

    ok, ev = is_hurwitz(A - BK)
    out["feedback_hurwitz"] = _verdict("A - BK Hurwitz (Section III)", ok,
                                       f"eig(A - BK) = {cnums(ev)}", eigenvalues=tuple(ev),
                                       max_real_part=max_real(ev))

    rts = graphs.roots(system.adjacency)
    out["spanning_tree"] = _verdict(
        "directed spanning tree", bool(rts),
        f"roots (agents reaching all others): {agents(rts)}" if rts else
        "no agent reaches all others, so the Laplacian has a repeated zero", roots=tuple(rts))
    if 0 in rts:
        msg = ("agent 1 is the only root: it listens to nobody and leads"
               if rts == [0] else f"agent 1 is a root (roots: {agents(rts)})")
    else:
        msg = (f"agent 1 is not a root (roots: {agents(rts)}); Lemma 1 still holds: "
               "eig(Lbar) = eig(L) minus one zero for every Laplacian")
    out["root_is_agent_1"] = _verdict("agent 1 is a root", 0 in rts, msg, roots=tuple(rts))

    strong = len(rts) == system.N
    out["strongly_connected"] = _verdict(
        "strongly connected (Assumption 1 as printed)", strong,
        "every agent reaches every other" if strong else
        f"only {len(rts)} of {system.N} agents reach all others", roots=tuple(rts))

    modes = mode_decomposition(system, allow_large=True)  # estimated above
    lam = modes.laplacian_eigenvalues
    if system.N == 1:
        out["zero_delay_consensus"] = _verdict("consensus without delay", True,
                                            "a single agent is trivially in consensus")
    else:
        out["zero_delay_consensus"] = _zero_delay_consensus(system, modes, bool(rts))

    cl = common_lyapunov(A, BK, lam)
    out["common_lyapunov"] = _verdict("common Lyapunov P for all modes (I kron P)", cl.holds,
                                   cl.detail, margin=cl.margin)
    return HypothesisReport(out)


def _zero_delay_consensus(system: MultiAgentSystem, modes: Any, tree: bool) -> Verdict:
    """Consensus without delay: every mode ``A - lambda_i BK`` Hurwitz, each with its numbers."""
    A, BK = system.A, system.BK
    lam, absc = modes.laplacian_eigenvalues, modes.abscissae
    tol = HURWITZ_TOL * max(1.0, float(np.abs(A).max() + np.abs(BK).max()))
    ok = bool(np.all(absc < -tol))
    # one entry per mode, each lambda beside its own eigenvalues (a conjugate pair once)
    listed = [(li, ai) for li, ai in zip(lam, absc, strict=True)
              if not (np.iscomplexobj(lam) and li.imag < 0)]
    detail = "; ".join(f"lambda = {cnum(li)}: max Re eig(A - lambda BK) = {num(ai)}"
                       for li, ai in listed)
    if not tree:
        a_ok, _ = is_hurwitz(A)
        detail += ("; no spanning tree, so Lbar has the eigenvalue 0, whose mode is A itself: "
                   + ("A is Hurwitz, so every agent decays to 0 and they agree in the limit"
                      if a_ok else "A is not Hurwitz, so consensus fails whatever K is"))
    if not ok:
        worst = int(np.argmax(absc))
        detail += (f"; the mode lambda = {cnum(lam[worst])} has eigenvalues "
                   f"{cnums(modes.mode_eigenvalues[worst])}")
    return _verdict("consensus without delay", ok, detail, lambdas=tuple(lam),
                 mode_abscissae=tuple(float(a) for a in absc))
