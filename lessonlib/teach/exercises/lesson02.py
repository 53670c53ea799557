"""Exercises of lesson 02 (the protocol and Lemma 1): z, the Lbar_k, the modes, a gain."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ... import graphs, hypotheses, lemma1
from ...system import MultiAgentSystem
from ._template import (
    Hint,
    Mark,
    call,
    close,
    exercise,
    first_difference,
    function,
    matrix,
    number,
)


@exercise("02.1", "relative states", max_score=2)
def check_relative_states(x: ArrayLike, z: Any) -> Mark:
    """Exercise 02.1: Lemma 1's relative states ``z_i = x_1 - x_{i+1}`` from ``x`` (N x n).

    Full marks for ``z``; 1 point for ``-z`` (measured from agent 1, with the sign reversed).

    Examples
    --------
    >>> x = [[1.0, 2.0], [0.0, 5.0]]
    >>> check_relative_states(x, [[1.0, -3.0]]).status
    'correct'
    >>> check_relative_states(x, [[-1.0, 3.0]]).evidence["score"]
    1
    """
    xm = np.asarray(x, dtype=float)
    if xm.ndim != 2 or xm.shape[0] < 2:
        raise ValueError(f"x must hold N >= 2 agents' states, shape (N, n); got {xm.shape}")
    expected = lemma1.to_relative(xm)
    zm = matrix(z, expected.shape, "z (shape (N - 1, n), one row per z_i)")
    if close(zm, expected):
        return Mark(2, "z = (U kron I_n) x, eq. (23).", zm)
    if close(zm, -expected):
        return Mark(1, "measured from agent 1, but the sign is reversed: z_i = x_1 - x_{i+1}")
    if close(zm, xm[:-1] - xm[1:]):
        return Mark(0, "you compared neighbours in the list; every z_i is measured from "
                    "agent 1")
    return Mark(0, f"z differs at entry {first_difference(zm, expected)} (1-based)")


@exercise("02.2", "the reduced Laplacians of another graph", max_score=2)
def check_reduced_laplacians(adjacency: ArrayLike, Lbars: Any) -> Mark:
    """Exercise 02.2: ``Lbar_k = U L_k W`` of Lemma 1 for every edge (Procedure 1 order).

    Full marks for the stack; 1 point when exactly one ``Lbar_k`` is wrong.

    Examples
    --------
    >>> import lessonlib as ll
    >>> adj = ll.graphs.paper_graph()
    >>> right = ll.lemma1.reduced_laplacians(ll.graphs.edge_laplacians(adj))
    >>> check_reduced_laplacians(adj, right).status
    'correct'
    """
    Lk = graphs.edge_laplacians(graphs.validate_adjacency(adjacency))
    expected = lemma1.reduced_laplacians(Lk)
    N = Lk.shape[-1]
    got = matrix(Lbars, expected.shape, "stack of Lbar_k (shape (r, N - 1, N - 1))")
    if close(got, expected):
        return Mark(2, "and their sum U L W has the nonzero eigenvalues of L.", got)
    if close(got, -expected):
        return Mark(0, "every sign is reversed: check the sign of W = [0^T; -I]")
    if close(got, np.swapaxes(expected, 1, 2)):
        return Mark(0, "you have the transposes: the product is U L_k W, in that order")
    if close(got, lemma1.U(N) @ Lk @ lemma1.U(N).T):
        return Mark(0, "W is not U^T: look again at Lemma 1's W")
    wrong = [k for k in range(expected.shape[0]) if not close(got[k], expected[k])]
    k = wrong[0]
    return Mark(1 if len(wrong) == 1 else 0, f"Lbar_{k + 1} differs at entry "
                f"{first_difference(got[k], expected[k])} (1-based)"
                + (f", and {len(wrong) - 1} more Lbar_k differ" if len(wrong) > 1 else ""))


@exercise("02.3", "trace and determinant of a mode", max_score=2)
def check_mode_trace_and_determinant(A: ArrayLike, B: ArrayLike, trace: Any, det: Any,
                                     trials: int = 12, seed: int = 0) -> Mark:
    """Exercise 02.3: ``trace(lam, k1, k2)`` and ``det(lam, k1, k2)`` of ``A - lam B [k1, k2]``.

    Both functions are evaluated at seeded random points, so any equivalent form is
    accepted; one point for each.

    Examples
    --------
    >>> A, B = [[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]]
    >>> v = check_mode_trace_and_determinant(A, B, lambda l, a, b: -l * b,
    ...                                      lambda l, a, b: l * a)
    >>> v.status
    'correct'
    """
    Am, Bm = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    if Am.shape != (2, 2) or Bm.shape != (2, 1):
        raise ValueError(f"this exercise needs A of shape (2, 2) and B of shape (2, 1); got "
                         f"{Am.shape} and {Bm.shape}")
    tr, dt = function(trace, "trace(lam, k1, k2)"), function(det, "det(lam, k1, k2)")
    rng = np.random.default_rng(seed)
    ok = {"trace": True, "determinant": True}
    for _ in range(trials):
        lam, k1, k2 = rng.uniform(-3, 3, 3)
        F = Am - lam * Bm @ np.array([[k1, k2]])
        for name, fun, ref in (("trace", tr, np.trace(F)), ("determinant", dt,
                                                            np.linalg.det(F))):
            got = number(call(fun, lam, k1, k2), f"{name}'s value")
            if abs(got - ref) > 1e-9 * max(1.0, abs(ref)):
                ok[name] = False
    score = sum(ok.values())
    if score == 2:
        return Mark(2, f"both agree with numpy at {trials} random (lambda, k1, k2).")
    wrong = [name for name, good in ok.items() if not good]
    return Mark(score, f"your {' and '.join(wrong)} disagree(s) with numpy at random "
                "(lambda, k1, k2): write A - lambda B K entry by entry first")


@exercise("02.4", "a gain that gives consensus", max_score=2)
def check_consensus_gain(A: ArrayLike, B: ArrayLike, adjacency: ArrayLike, K: Any) -> Mark:
    """Exercise 02.4: a gain ``K`` with which the agents reach consensus without delay.

    One point for each Hurwitz mode ``A - lambda_i BK`` (out of the ``N - 1`` modes; the
    score is rescaled to 2 points).

    Examples
    --------
    >>> import lessonlib as ll
    >>> s = ll.examples.paper().system
    >>> check_consensus_gain(s.A, s.B, s.adjacency, s.K).evidence["score"]
    1
    """
    m = np.shape(B)[1] if np.ndim(B) == 2 else 1
    n = np.shape(A)[0] if np.ndim(A) else 1
    base = MultiAgentSystem(A, B, np.zeros((m, n)), adjacency)  # validates the data
    if not graphs.has_spanning_tree(base.adjacency) and not hypotheses.is_hurwitz(base.A)[0]:
        # Hurwitz agents all go to 0, so they agree on any graph whatever the gain
        raise ValueError("no gain works on this graph: it has no directed spanning tree "
                         "(and A is not Hurwitz)")
    Km = matrix(K, (base.m, base.n), f"gain K (shape (m, n) = ({base.m}, {base.n}))")
    absc = lemma1.mode_decomposition(base.replace(K=Km)).abscissae
    stable = absc < -hypotheses.HURWITZ_TOL
    if np.all(stable):
        return Mark(2, f"every mode A - lambda_i BK is Hurwitz; the slowest decays like "
                    f"exp({absc.max():.3g} t).", Km)
    score = 2 * int(stable.sum()) // absc.size
    return Mark(score, f"{absc.size - int(stable.sum())} of {absc.size} modes A - lambda_i BK "
                f"are not Hurwitz (largest real part {absc.max():.3g}); write the trace and "
                "determinant of A - lambda BK and ask both for every lambda_i")


@exercise("02.5", "the scale of the LQR consensus gain", max_score=1)
def check_lqr_scale(adjacency: ArrayLike, scale: Any) -> Mark:
    """Exercise 02.5: the smallest ``c`` for which LQR's gain margin guarantees ``c K_lqr`` works.

    With real Laplacian eigenvalues ``lambda_i > 0``, ``K = c K_lqr`` makes every mode
    ``A - c lambda_i B K_lqr`` Hurwitz as soon as ``c lambda_i >= 1/2`` for all i, i.e.
    ``c >= 1 / (2 lambda_min)``.

    Examples
    --------
    >>> check_lqr_scale([[0, 0], [4, 0]], 0.125).status
    'correct'
    """
    lam = graphs.laplacian_spectrum(graphs.validate_adjacency(adjacency))
    if np.abs(np.imag(lam)).max() > 1e-12:
        raise ValueError("this exercise needs a graph whose Laplacian eigenvalues are real")
    nonzero = np.sort(np.real(lam))[1:]
    if nonzero.size == 0 or nonzero[0] <= 1e-12:
        raise ValueError("the graph needs a directed spanning tree (one zero eigenvalue)")
    expected = 1.0 / (2.0 * nonzero[0])
    c = number(scale, "scale c")
    if c <= 0:
        raise Hint("a positive scale: c K_lqr must keep the sign of the LQR gain")
    if abs(c - expected) <= 1e-6 * expected:
        return Mark(1, "c lambda_min = 1/2: the slowest mode sits at the edge of LQR's gain "
                    "margin.", c)
    if abs(c - 1.0 / (2.0 * nonzero[-1])) <= 1e-6 * expected:
        return Mark(0, "that makes the fastest mode's gain 1/2; every mode needs c lambda_i "
                    ">= 1/2")
    return Mark(0, "too " + ("large: a smaller c still guarantees every mode"
                             if c > expected else "small: some c lambda_i < 1/2")
                + " (which lambda_i are these? look at the shape of L)")
