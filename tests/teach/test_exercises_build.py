"""The checks of lessons 00-04: a right answer scores full, every wrong one 0 (or the stated part).

A battery of wrong answers for every exercise (zero, a constant, a sign flip, a factor 2, a
transpose, an answer that calls the library function it should replace), as a student who
guesses or copies would try them; docs/grading.md states the partial-credit policy.
"""

import numpy as np
import pytest
import scipy.linalg

import lessonlib as ll
from lessonlib import graphs, lemma1
from lessonlib.teach.exercises import lesson00, lesson01, lesson02, lesson03, lesson04

REPAIRED = ll.examples.repaired().system


def score(v):
    return v.evidence["score"]


def laplacian(A):
    return np.diag(A.sum(axis=1)) - A


def procedure1(A):
    return [(i + 1, j + 1) for i in range(len(A)) for j in range(len(A)) if A[i, j] > 0]


def edge_laplacians(A):
    out = []
    for i, j in procedure1(A):
        Lk = np.zeros_like(A)
        Lk[i - 1, i - 1], Lk[i - 1, j - 1] = A[i - 1, j - 1], -A[i - 1, j - 1]
        out.append(Lk)
    return np.array(out).reshape(len(out), len(A), len(A))


def roots(A):
    N, found = len(A), []
    for r in range(N):
        reach, todo = {r}, [r]
        while todo:
            j = todo.pop()
            for i in range(N):
                if A[i, j] > 0 and i not in reach:
                    reach.add(i)
                    todo.append(i)
        found += [r + 1] if len(reach) == N else []
    return found


def reduced(Lk):
    N = Lk.shape[-1]
    U = np.hstack([np.ones((N - 1, 1)), -np.eye(N - 1)])
    W = np.vstack([np.zeros((1, N - 1)), -np.eye(N - 1)])
    return np.array([U @ L @ W for L in Lk]).reshape(len(Lk), N - 1, N - 1)


RIGHT = {  # check -> a right function answer
    lesson01.check_laplacian: laplacian,
    lesson01.check_procedure1: procedure1,
    lesson01.check_edge_laplacians: edge_laplacians,
    lesson01.check_roots: roots,
    lesson02.check_relative_states: lambda x: x[0] - x[1:],
    lesson02.check_reduced_laplacians: reduced,
}
LIBRARY = {  # the library call each function exercise replaces
    lesson01.check_laplacian: graphs.laplacian,
    lesson01.check_procedure1: lambda A: [(i + 1, j + 1) for i, j in graphs.procedure1_edges(A)],
    lesson01.check_edge_laplacians: graphs.edge_laplacians,
    lesson01.check_roots: lambda A: [r + 1 for r in graphs.roots(A)],
    lesson02.check_relative_states: lemma1.to_relative,
    lesson02.check_reduced_laplacians: lemma1.reduced_laplacians,
}


@pytest.mark.parametrize("check", RIGHT, ids=lambda c: c.__name__)
def test_function_exercises_score_what_was_built(check):
    right = RIGHT[check]
    assert check(right).status == "correct"
    library = check(LIBRARY[check])
    assert score(library) == 0 and "which this exercise asks you to write" in library.sentence
    wrong = {
        "zero": lambda *a: 0,
        "None": lambda *a: None,
        "raises": lambda *a: 1 / 0,
        "sign flip": lambda *a: -np.asarray(right(*a), dtype=float),
        "factor 2": lambda *a: 2 * np.asarray(right(*a), dtype=float),
        "transpose": lambda *a: np.swapaxes(np.asarray(right(*a), dtype=float), -1, -2),
    }
    for name, answer in wrong.items():
        v = check(answer)
        assert score(v) == 0, (name, v.sentence)
        assert v.evidence["answer"] is None
    assert check(None).sentence.startswith("no answer yet")
    assert "function" in check(3.0).sentence


def test_a_function_right_on_half_the_cases_earns_half():
    def half(A):  # right on graphs of up to 3 agents only
        return laplacian(A) if len(A) <= 3 else np.zeros_like(A)

    cases = [c for (c,) in lesson01._graphs(101)]
    small = sum(len(A) <= 3 for A in cases)
    v = lesson01.check_laplacian(half)
    assert score(v) == (1 if 2 * small >= len(cases) else 0)


def test_recognised_mistakes_are_named():
    assert "signs are reversed" in lesson01.check_laplacian(lambda A: -laplacian(A)).sentence
    assert "out-degrees" in lesson01.check_laplacian(
        lambda A: np.diag(A.sum(axis=0)) - A).sentence
    reversed_edges = lesson01.check_procedure1(lambda A: [(j, i) for i, j in procedure1(A)])
    assert "arrow" in reversed_edges.sentence
    assert "0-based" in lesson01.check_roots(lambda A: [r - 1 for r in roots(A)]).sentence
    assert "neighbours" in lesson02.check_relative_states(lambda x: x[:-1] - x[1:]).sentence


def test_the_library_is_restored_after_a_check():
    code = graphs.laplacian.__code__
    lesson01.check_laplacian(lambda A: graphs.laplacian(A))
    assert graphs.laplacian.__code__ is code
    expected = [[0, 0, 0], [-1, 2, -1], [0, -1, 1]]
    assert np.array_equal(graphs.laplacian(graphs.paper_graph()), expected)


def test_lesson00():
    L = lesson00.GIVEN_LAPLACIAN
    A = np.diag(np.diag(L)) - L
    assert lesson00.check_adjacency_from_laplacian(A).status == "correct"
    for wrong in (A.T, -A, L, np.zeros((3, 3)), 2 * A, A + 1e-3):
        assert score(lesson00.check_adjacency_from_laplacian(wrong)) == 0
    failed = ll.hypotheses.report(ll.examples.paper_alternative()).failed
    assert lesson00.check_failed_hypotheses(failed).status == "correct"
    assert score(lesson00.check_failed_hypotheses(failed[:-1])) == 1
    assert score(lesson00.check_failed_hypotheses([])) == max(0, 2 - len(failed))


def test_lesson02_derivation_gain_and_scale():
    s = ll.examples.paper().system
    tr, det = (lambda lam, k1, k2: -1 - lam * k1), (lambda lam, k1, k2: -lam * (k1 + k2))
    assert lesson02.check_mode_trace_and_determinant(tr, det).status == "correct"
    assert score(lesson02.check_mode_trace_and_determinant(tr, lambda *a: 0)) == 1
    for wrong in ((lambda *a: 0), (lambda lam, k1, k2: 1 + lam * k1)):
        assert score(lesson02.check_mode_trace_and_determinant(wrong, wrong)) == 0
    assert lesson02.check_consensus_gain([[1.0, -2.0]]).status == "correct"
    assert score(lesson02.check_consensus_gain(s.K)) == 1
    assert score(lesson02.check_consensus_gain([[0.0, 0.0]])) == 0
    assert lesson02.check_lqr_scale(1 / 1.6).status == "correct"
    for wrong in (0.0, 1.0, 1 / 5, 1 / 1.6 * 1.001, 1 / 1.6 * 0.999, 2 / 1.6):
        v = lesson02.check_lqr_scale(wrong)
        assert score(v) == 0
        assert not any(word in v.sentence for word in ("higher", "lower", "larger", "smaller"))


def test_lesson03():
    ref = ll.inequalities.jensen(lesson03.W, lesson03.GAMMA, lesson03.X)
    assert lesson03.check_jensen_sides(ref.lhs, ref.rhs).status == "correct"
    assert score(lesson03.check_jensen_sides(ref.lhs, -ref.rhs)) == 1
    assert score(lesson03.check_jensen_sides(0, 0)) == 0
    gap = lambda h1, h2, tau, v, Y: 2 * (tau - h1) * (h2 - tau) * (v @ Y @ v)  # noqa: E731
    assert lesson03.check_split_gap_formula(gap).status == "correct"
    assert score(lesson03.check_split_gap_formula(lambda *a: 2 * gap(*a))) == 1
    for wrong in ((lambda *a: 0), (lambda *a: 1.0), (lambda *a: -gap(*a))):
        assert score(lesson03.check_split_gap_formula(wrong)) == 0
    linear = lesson03.check_jensen_equality(lambda s: [1 + 3 * s], lambda s: [3.0])
    assert linear.status == "correct"
    for z, dz in (((lambda s: [2.0]), (lambda s: [0.0])),
                  ((lambda s: [s * s]), (lambda s: [2 * s])),
                  ((lambda s: [s]), (lambda s: [2.0]))):
        assert score(lesson03.check_jensen_equality(z, dz)) == 0
    assert lesson03.check_widest_gap_delay(0.7).status == "correct"
    for wrong in (0.3, 1.1, 0.7 + 1e-3, 0.5):
        v = lesson03.check_widest_gap_delay(wrong)
        assert score(v) == 0 and "2 (tau" not in v.sentence


def test_lesson04_derivations():
    dV2 = lambda z, zd, rate, Q: z @ Q @ z - (1 - rate) * zd @ Q @ zd  # noqa: E731
    assert lesson04.check_derivative_of_V2(dV2).status == "correct"
    for wrong in ((lambda z, zd, rate, Q: z @ Q @ z - zd @ Q @ zd), (lambda *a: 0),
                  (lambda z, zd, rate, Q: -dV2(z, zd, rate, Q))):
        assert score(lesson04.check_derivative_of_V2(wrong)) == 0
    jensen = lambda zf, zn, S: -(zn - zf) @ S @ (zn - zf)  # noqa: E731
    assert lesson04.check_jensen_on_V4(jensen).status == "correct"
    for wrong in ((lambda *a: 0.0), (lambda *a: 1e9), (lambda zf, zn, S: -jensen(zf, zn, S)),
                  (lambda zf, zn, S: 2 * jensen(zf, zn, S))):
        assert score(lesson04.check_jensen_on_V4(wrong)) == 0
    schur = lambda Pi, xi, G: Pi + xi.T @ G @ xi  # noqa: E731
    assert lesson04.check_schur_complement(schur).status == "correct"
    for wrong in ((lambda Pi, xi, G: Pi - xi.T @ G @ xi), (lambda Pi, xi, G: Pi),
                  (lambda Pi, xi, G: Pi + xi.T @ np.linalg.solve(G, xi))):
        assert score(lesson04.check_schur_complement(wrong)) == 0


def test_lesson04_common_lyapunov_and_xi_gamma():
    X = scipy.linalg.solve_continuous_are(REPAIRED.A, REPAIRED.B, np.eye(2), np.eye(1))
    assert lesson04.check_common_lyapunov(X).status == "correct"
    assert score(lesson04.check_common_lyapunov(-X)) == 0
    assert score(lesson04.check_common_lyapunov(np.eye(2) * 1e-3 + np.diag([1, 0]))) < 2

    def xi(A0, Ak):
        d = A0.shape[0]
        return np.hstack([A0, *(np.hstack([A, np.zeros((d, d))]) for A in Ak)])

    def gamma(R, S, tb):
        return sum(t * t * Rk for t, Rk in zip(tb, R, strict=True)) + sum(
            (tb[k] - tb[j]) ** 2 * X for (k, j), X in S.items())

    assert lesson04.check_xi_and_gamma(xi, gamma).status == "correct"
    assert score(lesson04.check_xi_and_gamma(xi, lambda R, S, tb: sum(R))) == 1
    assert score(lesson04.check_xi_and_gamma(lambda A0, Ak: np.hstack([A0, *Ak]), gamma)) == 1
    assert score(lesson04.check_xi_and_gamma(lambda *a: 0, lambda *a: 0)) == 0


def test_grading_mode_records_data_that_the_grader_scores_alike(monkeypatch):
    from lessonlib.teach.exercises import _template

    monkeypatch.setenv("LESSONLIB_GRADING", "1")
    shown = lesson01.check_laplacian(laplacian)._repr_mimebundle_()[_template.ANSWER_MIME]
    monkeypatch.delenv("LESSONLIB_GRADING")
    assert shown["exercise"] == "01.1"
    assert _template.REGISTRY["01.1"].verdict(shown["data"]).status == "correct"
    forged = {"hint": "ok"} | {"x": 1}
    assert _template.REGISTRY["01.1"].verdict(forged).evidence["score"] == 0
    assert _template.REGISTRY["01.1"].verdict([[1.0]] * 6).evidence["score"] == 0
    assert _template.REGISTRY["01.1"].verdict("nonsense").evidence["score"] == 0
