"""The numerical example of Section V, and two readings of it that can be computed with.

Each :class:`Example` carries the paper's published numbers (the delay bounds it reports, the
delays of its Figure 1), so every reading is judged against the same claims:

* :func:`paper`: the data exactly as printed. They violate the paper's own hypotheses
  (``A - BK`` is not Hurwitz; no consensus even without delay), so Theorem 1 can certify
  nothing (``docs/errata.md`` E2, E3).
* :func:`paper_alternative`: ``B = [0, 1]^T`` with the protocol's sign of eq. (4).
* :func:`repaired`: ``A, B, L, mu`` as printed with an LQR consensus gain (``docs/theory.md``
  section 5): not the paper's example.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from . import delays, graphs
from ._validate import per_edge, real_array
from .system import MultiAgentSystem

A_PAPER = np.array([[-2.0, 2.0], [-1.0, 1.0]])  #: ``A`` of eq. (21).
B_PAPER = np.array([[1.0], [0.0]])  #: ``B`` of eq. (21).
K_PAPER = np.array([[-2.0, -0.5]])  #: The gain printed in Section V.
MU_PAPER = (0.7, 0.8, 0.9)  #: Delay-rate bounds mu_1, mu_2, mu_3 of Section V.
CLAIMED_TAUBAR = (0.29, 0.18, 0.18)  #: Delay bounds the paper reports from its LMI (Section V).
SIM_DELAYS = (0.25, 0.16, 0.16)  #: Delays of the paper's simulation (Figure 1).
#: Initial states of the three agents (constant past), shape (N, n); not in the paper.
X0 = ((1.0, -1.0), (-2.0, 0.5), (0.5, 2.0))


@dataclass(frozen=True)
class Example:
    """A multi-agent system with its delay-rate bounds and where it comes from.

    Examples
    --------
    >>> ex = paper()
    >>> ex.name, ex.mu, ex.claimed_taubar, ex.sim_delays
    ('paper (as printed)', (0.7, 0.8, 0.9), (0.29, 0.18, 0.18), (0.25, 0.16, 0.16))
    """

    name: str
    system: MultiAgentSystem
    mu: tuple[float, ...]
    provenance: str
    claimed_taubar: tuple[float, ...] = CLAIMED_TAUBAR
    sim_delays: tuple[float, ...] = SIM_DELAYS

    def __str__(self) -> str:
        return f"{self.name}: {self.provenance}"


def paper() -> Example:
    """Return the example exactly as printed (Section V), in lessonlib's sign convention.

    The text asks for ``A - BK`` Hurwitz, lessonlib's convention: ``K`` is taken as printed.

    Examples
    --------
    >>> s = paper().system
    >>> s.A.tolist(), s.B.tolist(), s.K.tolist()
    ([[-2.0, 2.0], [-1.0, 1.0]], [[1.0], [0.0]], [[-2.0, -0.5]])
    >>> s.laplacian.tolist()  # eq. (22)
    [[0.0, 0.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]]
    """
    return Example("paper (as printed)",
                   MultiAgentSystem(A_PAPER, B_PAPER, K_PAPER, graphs.paper_graph()), MU_PAPER,
                   "A, B, K, L and mu exactly as printed in Section V of Bhusal & Subbarao.")


def paper_alternative() -> Example:
    """Return the reading ``B = [0, 1]^T`` with the protocol's sign of eq. (4) (``K -> -K``).

    Examples
    --------
    >>> s = paper_alternative().system
    >>> s.B.tolist(), s.K.tolist()
    ([[0.0], [1.0]], [[2.0, 0.5]])
    """
    return Example("alternative reading",
                   MultiAgentSystem(A_PAPER, [[0.0], [1.0]], -K_PAPER, graphs.paper_graph()),
                   MU_PAPER, "A, K, L and mu as printed, but B = [0, 1]^T and the protocol's "
                   "sign as in eq. (4), i.e. K -> -K in lessonlib's convention.")


def lqr_consensus_gain(A: np.ndarray, B: np.ndarray, lambda_min: float) -> np.ndarray:
    """Return ``K = K_lqr / (2 lambda_min)``, ``K_lqr = lqr(A, B, I, I)`` (python-control).

    LQR's gain margin ``[1/2, inf)`` makes every ``A - lambda B K``, real ``lambda >=
    lambda_min``, Hurwitz with the Riccati ``X`` a common Lyapunov matrix (``g >= 1/2``):
    ``(A - g B K_lqr)^T X + X (A - g B K_lqr) = -I - (2g - 1) X B B^T X``.

    Examples
    --------
    The gain of :func:`repaired` makes every mode ``A - lambda_i B K`` of the paper's graph
    Hurwitz:

    >>> lam = (3 - np.sqrt(5)) / 2  # the smallest nonzero eigenvalue of eq. (22)'s L
    >>> K = lqr_consensus_gain(A_PAPER, B_PAPER, lam)
    >>> np.round(K, 4).tolist()
    [[1.5674, -3.4186]]
    >>> [bool(np.linalg.eigvals(A_PAPER - li * B_PAPER @ K).real.max() < 0)
    ...  for li in (lam, (3 + np.sqrt(5)) / 2)]
    [True, True]
    """
    import control  # slow to import; only needed here

    K_lqr, _, _ = control.lqr(A, B, np.eye(A.shape[0]), np.eye(B.shape[1]))
    return np.asarray(K_lqr, dtype=float) / (2.0 * lambda_min)


def repaired() -> Example:
    """Return ``A, B, L, mu`` as printed with an LQR consensus gain (``docs/theory.md`` s. 5).

    Examples
    --------
    Unlike the printed gain, this one gives consensus without delay:

    >>> from lessonlib import hypotheses
    >>> ex = repaired()
    >>> ex.name, bool(hypotheses.report(ex.system)["zero_delay_consensus"])
    ('repaired gain', True)
    """
    adj = graphs.paper_graph()  # its smallest nonzero Laplacian eigenvalue: (3 - sqrt 5) / 2
    K = lqr_consensus_gain(A_PAPER, B_PAPER, float(np.real(graphs.laplacian_spectrum(adj)[1])))
    return Example("repaired gain", MultiAgentSystem(A_PAPER, B_PAPER, K, adj), MU_PAPER,
                   "A, B, L and mu as printed; K = lqr(A, B, I, 1) / (2 lambda_min), lambda_min "
                   "= (3 - sqrt 5)/2 the smallest nonzero Laplacian eigenvalue. Not the paper's "
                   "gain.")


def all_examples() -> list[Example]:
    """Return the three readings, in the order the lessons use them.

    Examples
    --------
    >>> [ex.name for ex in all_examples()]
    ['paper (as printed)', 'alternative reading', 'repaired gain']
    """
    return [paper(), paper_alternative(), repaired()]


def v4_counterexample() -> tuple[MultiAgentSystem, np.ndarray, np.ndarray]:
    """Return a system where the LMI *as printed* (full matrices) certifies an unstable delay.

    Returns ``(system, d, corner)`` (``benchmarks/soundness.py``, seed 0): with
    ``variant="paper"``, ``structure="full"``, ``mu = 0`` Theorem 1 certifies ``taubar = alpha
    d`` for an ``alpha`` slightly above the exact constant-delay limit along ``corner`` (``d``
    with its third entry 0, in the certified box); the sound variant does not (E6, lesson 06).

    Examples
    --------
    >>> system, d, corner = v4_counterexample()
    >>> system.N, system.r, corner.tolist()
    (3, 4, [0.01007793, 1.0, 0.0, 0.03450639])
    """
    A = [[1.2193545887326338, 0.5090590847395515], [-1.9174640434564942, -0.5968275940478756]]
    B = [[-0.670438599903074], [-0.6909441281685968]]
    K = [[-2.8937670251129677, 1.5087714427369103]]
    adj = [[0.0, 0.0, 1.7381274846844692], [0.5323084134073199, 0.0, 0.0],
           [0.8540017938165554, 1.5483148918331426, 0.0]]
    d = np.array([0.01007793, 1.0, 0.08017662, 0.03450639])
    corner = d * np.array([1.0, 1.0, 0.0, 1.0])
    return MultiAgentSystem(A, B, K, adj), d, corner


def v4_counterexample_robust() -> tuple[MultiAgentSystem, np.ndarray, np.ndarray]:
    """Return a counterexample to the LMI as printed with a margin far above rounding.

    Returns ``(system, taubar, tau)`` (``benchmarks/counterexample.py``, rounded to two
    digits): ``variant="paper"``, ``structure="full"``, ``mu = 0`` certifies the box
    ``taubar`` with a normalised margin of about 4e-4 (traces summing to 1), yet the constant
    delays ``tau`` (``taubar`` with its fifth entry 0, in the box) are unstable; the sound
    variant does not certify it (E6, lesson 06).

    Examples
    --------
    >>> system, taubar, tau = v4_counterexample_robust()
    >>> system.N, system.r, bool(tau[4] == 0 and all(tau <= taubar))
    (3, 5, True)
    """
    adj = [[0.0, 1.41, 1.52], [1.28, 0.0, 0.0], [1.15, 1.36, 0.0]]
    system = MultiAgentSystem([[-0.5, -1.44], [0.81, -1.96]], [[-0.45], [0.58]],
                              [[-0.77, 0.52]], adj)
    taubar = np.array([0.66, 0.98, 0.91, 0.1, 0.59])
    return system, taubar, taubar * np.array([1.0, 1.0, 1.0, 1.0, 0.0])


def _delay_profile(tau: float, kind: str, rate: float, phase: float = 0.0) -> delays.Profile:
    """Constant ``tau``, or ``3 tau/4 + (tau/4) sin(2 pi f t + phase)`` with largest rate ``rate``.

    Above ``tau / 2``: a delay shorter than the step would make every slider move iterate.
    """
    if kind not in ("constant", "time-varying"):
        raise ValueError(f"delay kind must be 'constant' or 'time-varying'; got {kind!r}")
    if kind == "constant" or tau == 0.0 or rate == 0.0:
        return delays.Constant(tau)
    quarter = tau / 4.0
    return delays.Sinusoidal(3.0 * quarter, quarter, rate / (2.0 * np.pi * quarter), phase)


def delay_profiles(taus: ArrayLike, kind: str, rates: ArrayLike) -> list[delays.Profile]:
    """Return one delay per edge, constant or in ``[tau/2, tau]``; phases ``2 k`` (out of step).

    ``taus`` and ``rates`` give one value per edge (a scalar applies to every edge).

    Examples
    --------
    Delays at the paper's claimed bounds, varying at its rate bounds ``mu``:

    >>> profiles = delay_profiles(CLAIMED_TAUBAR, "time-varying", MU_PAPER)
    >>> [(round(p.taubar, 4), round(p.rate_bound, 4)) for p in profiles]
    [(0.29, 0.7), (0.18, 0.8), (0.18, 0.9)]
    >>> delays.fits(profiles, CLAIMED_TAUBAR, MU_PAPER).holds
    True
    """
    t = real_array("taus", taus)
    t, rate = per_edge("taus", t, t.size), per_edge("rates", rates, t.size)
    return [_delay_profile(float(tk), kind, float(rk), phase=2.0 * k)
            for k, (tk, rk) in enumerate(zip(t, rate, strict=True))]
