"""The paper's hypotheses, checked with the numbers behind each verdict.

:func:`report` returns a :class:`HypothesisReport`, a mapping from these keys to a
:class:`Check` (``.holds``, ``.detail``):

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
    A spanning tree and every ``A - lambda_i BK`` Hurwitz, lambda_i the eigenvalues of Lbar
    (the nonzero Laplacian eigenvalues; complex on some digraphs): consensus without delay.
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

import cvxpy as cp
import numpy as np

from . import graphs
from ._conic import Compiled, margin_problem
from ._format import agents, cnums, html_table, max_real, num, text_table
from .lemma1 import mode_decomposition
from .system import MultiAgentSystem

#: Real parts above ``-HURWITZ_TOL * max(1, ||M||)`` do not count as stable.
HURWITZ_TOL = 1e-9
#: A common-Lyapunov margin (with trace P = 1) must exceed this to count as feasible.
MARGIN_TOL = 1e-7


@dataclass(frozen=True)
class Check:
    """One hypothesis: whether it holds and a sentence with the numbers behind it."""

    key: str
    label: str
    holds: bool
    detail: str

    def __str__(self) -> str:
        return f"{'holds' if self.holds else 'FAILS'}: {self.label}: {self.detail}"


class HypothesisReport(Mapping[str, Check]):
    """Mapping of hypothesis keys to :class:`Check`; renders as a table (HTML or text)."""

    def __init__(self, checks: list[Check]) -> None:
        self._checks = {c.key: c for c in checks}

    def __getitem__(self, key: str) -> Check:
        return self._checks[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._checks)

    def __len__(self) -> int:
        return len(self._checks)

    @property
    def failed(self) -> list[str]:
        """Keys of the hypotheses that fail."""
        return [k for k, c in self._checks.items() if not c.holds]

    def _rows(self) -> list[list[str]]:
        return [[c.key, "yes" if c.holds else "NO", c.detail] for c in self._checks.values()]

    def __str__(self) -> str:
        return text_table(["hypothesis", "holds", "detail"], self._rows())

    def __repr__(self) -> str:
        return str(self)

    def _repr_html_(self) -> str:
        return html_table(["hypothesis", "holds", "detail"], self._rows(),
                          "The paper's hypotheses, computed")


def is_hurwitz(M: np.ndarray) -> tuple[bool, np.ndarray]:
    """Return whether ``M`` is Hurwitz (with :data:`HURWITZ_TOL`) and its eigenvalues."""
    ev = np.linalg.eigvals(M)
    scale = max(1.0, float(np.linalg.norm(M, 2))) if M.size else 1.0
    return bool(max_real(ev) < -HURWITZ_TOL * scale), ev


def stabilizable(A: np.ndarray, B: np.ndarray) -> tuple[bool, list[complex]]:
    """PBH test: return whether (A, B) is stabilizable and the uncontrollable modes with Re >= 0."""
    n = A.shape[0]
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
    """Result of the common-Lyapunov LMI: the margin, the verified ``P`` (or None), a sentence."""

    holds: bool
    margin: float
    P: np.ndarray | None
    detail: str


def common_lyapunov(A: np.ndarray, BK: np.ndarray, lambdas: np.ndarray) -> CommonLyapunov:
    """Look for ``P > 0`` with ``F_i^H P + P F_i < 0``, ``F_i = A - lambda_i BK``, for all i.

    A complex Hermitian condition ``H < 0`` is imposed through its real form
    ``[[Re H, -Im H], [Im H, Re H]] < 0``. Solved as a margin SDP (:mod:`lessonlib._conic`); the
    verdict comes from numpy eigenvalues of the returned ``P``, never from the status word.
    """
    n = A.shape[0]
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
        return CommonLyapunov(False, sol.margin, None,
                              f"the solver did not finish ({sol.status}); no P verified")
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
    return CommonLyapunov(verified, sol.margin, Pm if verified else None, detail)


def _hermitian_lyap(F: np.ndarray, P: np.ndarray) -> np.ndarray:
    H = F.conj().T @ P + P @ F
    return (H + H.conj().T) / 2


def report(system: MultiAgentSystem) -> HypothesisReport:
    """Check the paper's hypotheses for ``system``; see the module docstring for the keys."""
    A, B, BK = system.A, system.B, system.BK
    out = []

    ok, bad = stabilizable(A, B)
    out.append(Check("stabilizable", "(A, B) stabilizable (Assumption 2)", ok,
                     f"eig(A) = {cnums(np.linalg.eigvals(A))}; "
                     + ("every mode with Re >= 0 is controllable" if ok else
                        f"uncontrollable modes with Re >= 0: {cnums(bad)}")))

    ok, ev = is_hurwitz(A - BK)
    out.append(Check("feedback_hurwitz", "A - BK Hurwitz (Section III)", ok,
                     f"eig(A - BK) = {cnums(ev)}"))

    rts = graphs.roots(system.adjacency)
    out.append(Check("spanning_tree", "directed spanning tree", bool(rts),
                     f"roots (agents reaching all others): {agents(rts)}" if rts else
                     "no agent reaches all others, so the Laplacian has a repeated zero"))
    if 0 in rts:
        msg = ("agent 1 is the only root: it listens to nobody and leads"
               if rts == [0] else f"agent 1 is a root (roots: {agents(rts)})")
    else:
        msg = (f"agent 1 is not a root (roots: {agents(rts)}); Lemma 1 still holds: "
               "eig(Lbar) = eig(L) minus one zero for every Laplacian")
    out.append(Check("root_is_agent_1", "agent 1 is a root", 0 in rts, msg))

    strong = len(rts) == system.N
    out.append(Check("strongly_connected", "strongly connected (Assumption 1 as printed)", strong,
                     "every agent reaches every other" if strong else
                     f"only {len(rts)} of {system.N} agents reach all others"))

    modes = mode_decomposition(system)
    lam = modes.laplacian_eigenvalues
    if system.N == 1:
        out.append(Check("zero_delay_consensus", "consensus without delay", True,
                         "a single agent is trivially in consensus"))
    else:
        absc = modes.abscissae
        worst = int(np.argmax(absc))
        tol = HURWITZ_TOL * max(1.0, float(np.abs(A).max() + np.abs(BK).max()))
        ok = bool(rts) and bool(np.all(absc < -tol))
        detail = (f"lambda_i = {cnums(lam)}; max Re eig(A - lambda_i BK) per mode: "
                  f"{', '.join(num(a) for a in absc)}")
        if not rts:
            detail += "; no spanning tree, so consensus fails whatever K is"
        elif not ok:
            detail += (f"; the mode lambda = {cnums([lam[worst]])} has eigenvalues "
                       f"{cnums(modes.mode_eigenvalues[worst])}")
        out.append(Check("zero_delay_consensus", "consensus without delay", ok, detail))

    cl = common_lyapunov(A, BK, lam)
    out.append(Check("common_lyapunov", "common Lyapunov P for all modes (I kron P)",
                     cl.holds, cl.detail))
    return HypothesisReport(out)
