"""Exercises of lesson 02: write the relative states and Lemma 1's Lbar_k; modes and a gain."""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import examples, graphs, lemma1
from ._template import Mark, cases_mark, close, exercise, function, matrix, number, outputs, said

#: The tree of exercise 02.5: 2 listens to 1 (0.8), 3 to 1 and 2 (0.5, 0.7), 4 to 2 (2.5).
TREE = graphs.from_edges([(2, 1), (3, 1), (3, 2), (4, 2)], 4, weights=[0.8, 0.5, 0.7, 2.5],
                         one_based=True)


def _states() -> list[tuple[np.ndarray]]:
    rng = np.random.default_rng(21)
    return [(rng.standard_normal((int(rng.integers(2, 7)), int(rng.integers(1, 4)))),)
            for _ in range(6)]


def _stacks() -> list[tuple[np.ndarray]]:
    return [(graphs.edge_laplacians(graphs.random_digraph(N, 0.4, seed=N + k,
                                                          weights=(0.5, 2.0))),)
            for k, N in enumerate((2, 3, 4, 5, 6, 4))]


@exercise("02.1", "write the relative states z", max_score=2, value=False)
def check_relative_states(relative_states: Any) -> list:
    """``relative_states(x)``, ``z_i`` from ``x`` (N x n): run on six random states.

    Examples
    --------
    >>> check_relative_states(lambda x: x[1:] - x[0]).sentence.split(":")[1]
    ' the sign is reversed'
    """
    return outputs(relative_states, "relative_states(x)", _states(), [lemma1.to_relative])


check_relative_states.scores(lambda data: cases_mark(
    data, _states(), lemma1.to_relative, 2, "random states", {
        "the sign is reversed: z_i = x_1 - x_(i+1)": lambda x: -lemma1.to_relative(x),
        "those are differences of neighbours in the list; every z_i is measured from agent 1":
            lambda x: x[:-1] - x[1:]}))


@exercise("02.2", "write Lemma 1's reduced Laplacians", max_score=2, value=False)
def check_reduced_laplacians(reduced_laplacians: Any) -> list:
    """``reduced_laplacians(Lk)``, ``Lbar_k`` for a stack ``(r, N, N)``: six random digraphs.

    Examples
    --------
    >>> check_reduced_laplacians(lemma1.reduced_laplacians).sentence.split(",")[0]
    'your function calls lessonlib.lemma1.reduced_laplacians'
    """
    return outputs(reduced_laplacians, "reduced_laplacians(Lk)", _stacks(),
                   [lemma1.reduced_laplacians, lemma1.U, lemma1.W])


check_reduced_laplacians.scores(lambda data: cases_mark(
    data, _stacks(), lemma1.reduced_laplacians, 2, "random digraphs of 2 to 6 agents", {
        "every sign is reversed: check the sign of W = [0^T; -I]":
            lambda Lk: -lemma1.reduced_laplacians(Lk),
        "you have the transposes: the product is U L_k W, in that order":
            lambda Lk: np.swapaxes(lemma1.reduced_laplacians(Lk), 1, 2),
        "W is not U^T: look again at Lemma 1's W":
            lambda Lk: lemma1.U(Lk.shape[-1]) @ Lk @ lemma1.U(Lk.shape[-1]).T}))


def _points() -> np.ndarray:
    return np.random.default_rng(23).uniform(-3, 3, (12, 3))


def _call(fun: Any, point: np.ndarray) -> Any:
    try:
        return fun(*point)
    except Exception as exc:
        return {"error": said(exc)}


@exercise("02.3", "trace and determinant of a mode", max_score=2)
def check_mode_trace_and_determinant(trace: Any, det: Any) -> dict:
    """``trace`` and ``det`` of ``A - lam B [k1, k2]``, at 12 random points: a point each.

    Examples
    --------
    >>> check_mode_trace_and_determinant(lambda *a: 0, lambda *a: 0).status
    'not yet'
    """
    out = {}
    for name, answer in (("trace", trace), ("determinant", det)):
        fun = function(answer, f"{name}(lam, k1, k2)")
        out[name] = [number(_call(fun, p), f"{name}'s value") for p in _points()]
    return out


@check_mode_trace_and_determinant.scores
def _score_trace_det(data: dict) -> Mark:
    mats = [examples.A_PAPER - lam * examples.B_PAPER @ np.array([[k1, k2]])
            for lam, k1, k2 in _points()]
    ok = {name: close(data[name], [f(M) for M in mats], 1e-9)
          for name, f in (("trace", np.trace), ("determinant", np.linalg.det))}
    if all(ok.values()):
        return Mark(2, "both agree with numpy at 12 random (lambda, k1, k2).")
    wrong = " and ".join(name for name, good in ok.items() if not good)
    return Mark(sum(ok.values()), f"wrong: your {wrong} disagree(s) with numpy at random "
                "points; write A - lambda B K entry by entry first")


@exercise("02.4", "a gain that gives consensus", max_score=2)
def check_consensus_gain(K: Any) -> list:
    """Check a gain ``K`` (1 x 2) making every mode Hurwitz: points as Hurwitz modes.

    Examples
    --------
    >>> check_consensus_gain(examples.paper().system.K).evidence["score"]
    1
    """
    return matrix(K, (1, 2), "gain K (shape (1, 2))")


@check_consensus_gain.scores
def _score_gain(data: list) -> Mark:
    absc = lemma1.modes(examples.paper().system.replace(K=data)).abscissae
    stable = int((absc < -1e-9).sum())
    if stable == absc.size:
        return Mark(2, "every mode A - lambda_i BK is Hurwitz.")
    return Mark(2 * stable // absc.size, f"{absc.size - stable} of {absc.size} modes "
                "A - lambda_i BK are not Hurwitz: ask the trace and determinant of "
                "A - lambda BK for every lambda_i")


@exercise("02.5", "the scale of the LQR consensus gain", max_score=1)
def check_lqr_scale(scale: Any) -> float:
    """Check the smallest scale ``c`` asked for :data:`TREE`, to a relative 2e-6.

    Examples
    --------
    >>> check_lqr_scale(1.0).status
    'not yet'
    """
    return number(scale, "scale c")


@check_lqr_scale.scores
def _score_scale(c: float) -> Mark:
    nonzero = np.sort(graphs.laplacian_spectrum(TREE))[1:]
    if abs(c - 1 / (2 * nonzero[0])) <= 1e-6 / nonzero[0]:
        return Mark(1, "c lambda_min = 1/2: the slowest mode at the edge of LQR's gain margin.")
    if abs(c - 1 / (2 * nonzero[-1])) <= 1e-6 / nonzero[0]:
        return Mark(0, "wrong: that gives the fastest mode the gain 1/2; every mode needs "
                    "c lambda_i >= 1/2")
    return Mark(0, "wrong: not the smallest c with c lambda_i >= 1/2 for every lambda_i "
                "(what are the lambda_i of a graph without cycles?)")
