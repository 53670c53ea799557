"""Exercises of lesson 02: write the relative states and Lemma 1's Lbar_k; modes and a gain."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ... import graphs, lemma1
from ...system import MultiAgentSystem
from ._template import Hint, Mark, call, exercise, function, matrix, number, on_cases, share


@exercise("02.1", "write the relative states z", max_score=2)
def check_relative_states(relative_states: Any) -> Mark:
    """Exercise 02.1: ``relative_states(x)``: ``z_i = x_1 - x_{i+1}`` from ``x`` (N x n).

    Examples
    --------
    >>> check_relative_states(lambda x: x[1:] - x[0]).sentence.split(":")[1]
    ' the sign is reversed'
    """
    rng = np.random.default_rng(21)
    cases = [(rng.standard_normal((int(rng.integers(2, 7)), int(rng.integers(1, 4)))),)
             for _ in range(6)]
    right, why = on_cases(relative_states, "relative_states(x)", cases, lemma1.to_relative, {
        "the sign is reversed: z_i = x_1 - x_(i+1)": lambda x: -lemma1.to_relative(x),
        "those are differences of neighbours in the list; every z_i is measured from agent 1":
            lambda x: x[:-1] - x[1:],
    }, replaces=[lemma1.to_relative])
    if right == len(cases):
        return Mark(2, "z = (U kron I_n) x, eq. (23), on random states.", relative_states)
    return Mark(share(2, right, len(cases)), f"wrong on {len(cases) - right} of {len(cases)} "
                "random states" + (f": {why}" if why else ""))


@exercise("02.2", "write Lemma 1's reduced Laplacians", max_score=2)
def check_reduced_laplacians(reduced_laplacians: Any) -> Mark:
    """Exercise 02.2: ``reduced_laplacians(Lk)``: ``Lbar_k = U L_k W`` for a stack ``(r, N, N)``.

    Examples
    --------
    >>> import lessonlib as ll
    >>> check_reduced_laplacians(ll.lemma1.reduced_laplacians).sentence.split(",")[0]
    'your function calls lessonlib.lemma1.reduced_laplacians'
    """
    cases = [(graphs.edge_laplacians(graphs.random_digraph(N, 0.4, seed=N + 20,
                                                           weights=(0.5, 2.0))),)
             for N in (2, 3, 4, 5, 6, 4)]
    U, W = lemma1.U, lemma1.W
    right, why = on_cases(reduced_laplacians, "reduced_laplacians(Lk)", cases,
                          lemma1.reduced_laplacians, {
        "every sign is reversed: check the sign of W = [0^T; -I]":
            lambda Lk: -lemma1.reduced_laplacians(Lk),
        "you have the transposes: the product is U L_k W, in that order":
            lambda Lk: np.swapaxes(lemma1.reduced_laplacians(Lk), 1, 2),
        "W is not U^T: look again at Lemma 1's W":
            lambda Lk: U(Lk.shape[-1]) @ Lk @ U(Lk.shape[-1]).T,
    }, replaces=[lemma1.reduced_laplacians, lemma1.U, lemma1.W])
    if right == len(cases):
        return Mark(2, "Lbar_k = U L_k W on random digraphs of 2 to 6 agents.",
                    reduced_laplacians)
    return Mark(share(2, right, len(cases)), f"wrong on {len(cases) - right} of {len(cases)} "
                "random digraphs" + (f": {why}" if why else ""))


@exercise("02.3", "trace and determinant of a mode", max_score=2)
def check_mode_trace_and_determinant(A: ArrayLike, B: ArrayLike, trace: Any, det: Any) -> Mark:
    """Exercise 02.3: ``trace(lam, k1, k2)`` and ``det(lam, k1, k2)`` of ``A - lam B [k1, k2]``.

    Evaluated at seeded random points, so any equivalent form counts; a point each.

    Examples
    --------
    >>> A, B = [[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]]
    >>> check_mode_trace_and_determinant(A, B, lambda *a: 0, lambda *a: 0).status
    'not yet'
    """
    Am, Bm = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    if Am.shape != (2, 2) or Bm.shape != (2, 1):
        raise ValueError(f"this exercise needs A (2, 2) and B (2, 1); got {Am.shape}, {Bm.shape}")
    funs = {"trace": function(trace, "trace(lam, k1, k2)"),
            "determinant": function(det, "det(lam, k1, k2)")}
    ok = dict.fromkeys(funs, True)
    for lam, k1, k2 in np.random.default_rng(23).uniform(-3, 3, (12, 3)):
        F = Am - lam * Bm @ np.array([[k1, k2]])
        for name, ref in (("trace", np.trace(F)), ("determinant", np.linalg.det(F))):
            got = number(call(funs[name], lam, k1, k2), f"{name}'s value")
            ok[name] &= abs(got - ref) <= 1e-9 * max(1.0, abs(ref))
    if all(ok.values()):
        return Mark(2, "both agree with numpy at 12 random (lambda, k1, k2).")
    wrong = " and ".join(name for name, good in ok.items() if not good)
    return Mark(sum(ok.values()), f"wrong: your {wrong} disagree(s) with numpy at random "
                "points; write A - lambda B K entry by entry first")


@exercise("02.4", "a gain that gives consensus", max_score=2)
def check_consensus_gain(A: ArrayLike, B: ArrayLike, adjacency: ArrayLike, K: Any) -> Mark:
    """Exercise 02.4: a gain ``K`` with every mode ``A - lambda_i BK`` Hurwitz.

    Points in proportion to the Hurwitz modes (rounded down).

    Examples
    --------
    >>> import lessonlib as ll
    >>> s = ll.examples.paper().system
    >>> check_consensus_gain(s.A, s.B, s.adjacency, s.K).evidence["score"]
    1
    """
    base = MultiAgentSystem(A, B, np.zeros((np.shape(B)[-1] if np.ndim(B) == 2 else 1,
                                            np.shape(A)[0])), adjacency)
    if not graphs.has_spanning_tree(base.adjacency):
        raise ValueError("no gain gives consensus on this graph: it has no spanning tree")
    Km = matrix(K, (base.m, base.n), f"gain K (shape ({base.m}, {base.n}))")
    absc = lemma1.modes(base.replace(K=Km)).abscissae
    stable = int((absc < -1e-9).sum())
    if stable == absc.size:
        return Mark(2, f"every mode A - lambda_i BK is Hurwitz (the slowest decays like "
                    f"exp({absc.max():.3g} t)).", Km)
    return Mark(2 * stable // absc.size, f"{absc.size - stable} of {absc.size} modes "
                "A - lambda_i BK are not Hurwitz: ask the trace and determinant of "
                "A - lambda BK for every lambda_i")


@exercise("02.5", "the scale of the LQR consensus gain", max_score=1)
def check_lqr_scale(adjacency: ArrayLike, scale: Any) -> Mark:
    """Exercise 02.5: the smallest ``c`` with ``c lambda_i >= 1/2`` for every ``lambda_i``.

    Examples
    --------
    >>> check_lqr_scale([[0, 0], [4, 0]], 1.0).status
    'not yet'
    """
    lam = graphs.laplacian_spectrum(adjacency)
    if np.iscomplexobj(lam) or len(lam) < 2 or np.sort(lam)[1] <= 1e-12:
        raise ValueError("this exercise needs a spanning tree and real Laplacian eigenvalues")
    nonzero = np.sort(lam)[1:]
    expected, c = 1 / (2 * nonzero[0]), number(scale, "scale c")
    if abs(c - expected) <= 1e-6 * expected:
        return Mark(1, "c lambda_min = 1/2: the slowest mode sits at the edge of LQR's gain "
                    "margin.", c)
    if abs(c - 1 / (2 * nonzero[-1])) <= 1e-6 * expected:
        return Mark(0, "wrong: that gives the fastest mode the gain 1/2; every mode needs "
                    "c lambda_i >= 1/2")
    if c <= 0:
        raise Hint("a scale c > 0 keeps the sign of the LQR gain")
    return Mark(0, "wrong: not the smallest c with c lambda_i >= 1/2 for every lambda_i "
                "(what are the lambda_i of a graph without cycles?)")
