"""The hypothesis report of each example, and each check against independent reasoning."""

import numpy as np
import pytest

from lessonlib import MultiAgentSystem, examples, graphs, hypotheses, lemma1
from lessonlib._format import num
from lessonlib.verdict import Verdict

KEYS = ["stabilizable", "feedback_hurwitz", "spanning_tree", "root_is_agent_1",
        "strongly_connected", "zero_delay_consensus", "common_lyapunov"]


def test_report_of_the_printed_example():
    rep = hypotheses.report(examples.paper().system)
    assert list(rep) == KEYS
    assert rep.failed == ["feedback_hurwitz", "strongly_connected", "zero_delay_consensus",
                          "common_lyapunov"]
    assert "0.5 ± 1.5j" in rep["feedback_hurwitz"].sentence  # eig(A - BK) = 0.5 +/- 1.5j
    assert "hypothesis" in str(rep) and "<table>" in rep._repr_html_()


def test_report_of_the_alternative_reading():
    rep = hypotheses.report(examples.paper_alternative().system)
    assert rep["zero_delay_consensus"].holds and rep["feedback_hurwitz"].holds
    assert not rep["common_lyapunov"].holds  # docs/errata.md E5
    assert "no common P exists" in rep["common_lyapunov"].sentence


def test_report_of_the_repaired_example():
    rep = hypotheses.report(examples.repaired().system)
    assert rep.failed == ["strongly_connected"]  # the paper's graph is not strongly connected


def test_printed_example_modes_against_hand_computation():
    s = examples.paper().system
    for lam in ((3 - np.sqrt(5)) / 2, (3 + np.sqrt(5)) / 2):
        M = s.A - lam * s.BK
        # 2 x 2: unstable iff trace > 0 or det < 0
        unstable = np.trace(M) > 0 or np.linalg.det(M) < 0
        if lam > 1:
            assert unstable  # trace(A - lam BK) = -1 + 2 lam > 0 for lam = 2.618
    A_sign_flipped = s.A + s.BK  # the paper's "+" convention: also not Hurwitz
    assert np.linalg.eigvals(A_sign_flipped).real.max() > 0


def test_repaired_common_lyapunov_matches_the_riccati_argument():
    """The Riccati solution X is a common Lyapunov matrix (docs/theory.md section 5)."""
    import control

    ex = examples.repaired()
    A, B = ex.system.A, ex.system.B
    _, X, _ = control.lqr(A, B, np.eye(2), np.eye(1))
    for lam in np.linalg.eigvals(ex.system.reduced_laplacian).real:
        F = A - lam * ex.system.BK
        assert np.linalg.eigvalsh(F.T @ X + X @ F).max() < 0
    cl = hypotheses.common_lyapunov(A, ex.system.BK, np.linalg.eigvals(ex.system.reduced_laplacian))
    assert cl.holds and cl.evidence["margin"] > 0
    assert np.linalg.eigvalsh(cl.evidence["P"]).min() > 0


@pytest.mark.parametrize("lambdas", ["a", [np.nan], [1.0, np.inf]])
def test_common_lyapunov_names_bad_modes(lambdas):  # a TypeError, a cvxpy NaN error before
    with pytest.raises(ValueError, match="lambdas must be finite"):
        hypotheses.common_lyapunov(-np.eye(2), np.eye(2), lambdas)


def test_common_lyapunov_with_complex_modes():
    # single integrators on a directed ring: lambda = 1 - exp(2 pi i k / N); P = 1 works
    s = MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], graphs.ring(5))
    lam = np.linalg.eigvals(s.reduced_laplacian)
    assert np.iscomplexobj(lam)
    assert hypotheses.common_lyapunov(s.A, s.BK, lam).holds
    # a double integrator with a rotation-sensitive gain: mode lambda must have Re > 0 only
    rep = hypotheses.report(s)
    assert rep["zero_delay_consensus"].holds and rep["common_lyapunov"].holds


def shorten_narendra(F1, F2, grid=2001):
    """Largest real part on the pencils g F1 + (1-g) F2 and g F1 + (1-g) F2^{-1}, g in [0, 1].

    For two Hurwitz 2 x 2 matrices a common quadratic Lyapunov function exists iff both
    pencils are Hurwitz (Shorten & Narendra, Int. J. Adapt. Control Signal Process. 16 (2002)
    709-728): an independent test of the LMI.
    """
    F2i = np.linalg.inv(F2)
    g = np.linspace(0, 1, grid)
    return max(
        max(np.linalg.eigvals(a * F1 + (1 - a) * F2).real.max(),
            np.linalg.eigvals(a * F1 + (1 - a) * F2i).real.max())
        for a in g
    )


def test_alternative_reading_has_no_common_P_by_shorten_narendra():
    s = examples.paper_alternative().system
    lam = np.linalg.eigvals(s.reduced_laplacian).real
    F1, F2 = (s.A - li * s.BK for li in lam)
    assert shorten_narendra(F1, F2) > 0  # no CQLF, independently of any solver
    assert not hypotheses.common_lyapunov(s.A, s.BK, lam).holds


def test_common_lyapunov_agrees_with_shorten_narendra():
    outcomes = []
    for seed in range(250):
        rng = np.random.default_rng(seed)
        A = rng.standard_normal((2, 2))
        BK = np.outer(rng.standard_normal(2), rng.standard_normal(2))
        lams = np.array([rng.uniform(0.05, 0.5), rng.uniform(2.0, 20.0)])
        F1, F2 = (A - li * BK for li in lams)
        if max(np.linalg.eigvals(F).real.max() for F in (F1, F2)) >= -1e-2:
            continue
        sn = shorten_narendra(F1, F2, grid=801)
        if abs(sn) < 1e-3:  # too near the boundary for a grid and a solver to agree
            continue
        holds = hypotheses.common_lyapunov(A, BK, lams).holds
        assert holds == (sn < 0), (seed, sn)
        outcomes.append(holds)
    assert outcomes.count(True) >= 10 and outcomes.count(False) >= 3


def test_stabilizability_pbh():
    A = np.diag([1.0, -1.0])
    assert hypotheses.stabilizable(A, np.array([[1.0], [0.0]]))[0]
    ok, bad = hypotheses.stabilizable(A, np.array([[0.0], [1.0]]))
    assert not ok and bad == [1.0]


def test_no_spanning_tree_flagged():
    adj = graphs.from_edges([(1, 0)], 3)
    s = MultiAgentSystem(examples.A_PAPER, examples.B_PAPER, examples.repaired().system.K, adj)
    rep = hypotheses.report(s)
    assert not rep["spanning_tree"].holds
    assert not rep["zero_delay_consensus"].holds
    assert "no spanning tree" in rep["zero_delay_consensus"].sentence


def test_root_other_than_agent_1_flagged_but_explained():
    adj = graphs.from_edges([(0, 1), (2, 1)], 3)  # agent 2 leads
    s = MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], adj)
    rep = hypotheses.report(s)
    assert rep["spanning_tree"].holds and not rep["root_is_agent_1"].holds
    assert "Lemma 1 still holds" in rep["root_is_agent_1"].sentence
    assert rep["zero_delay_consensus"].holds


@pytest.mark.parametrize("ex", examples.all_examples(), ids=lambda e: e.name)
def test_zero_delay_consensus_agrees_with_the_global_matrix(ex):
    rep = hypotheses.report(ex.system)
    M = ex.system.relative_system.delay_free_matrix
    assert rep["zero_delay_consensus"].holds == (np.linalg.eigvals(M).real.max() < 0)


# -------------------------------------------------------------- verdicts (issue 12)
def test_every_hypothesis_is_a_verdict_with_its_label_and_numbers():
    rep = hypotheses.report(examples.paper().system)
    for key, v in rep.items():
        assert isinstance(v, Verdict)
        assert v.subject and v.sentence and v.status in ("holds", "fails", "undecided")
        assert (v.status == "holds") == (v.holds is True)
        assert (key in rep.failed) == (v.holds is False)
    assert rep["feedback_hurwitz"].evidence["max_real_part"] == pytest.approx(0.5)
    z = rep["zero_delay_consensus"].evidence
    assert len(z["lambdas"]) == len(z["mode_abscissae"]) == 2


def test_each_lambda_is_printed_with_its_own_eigenvalues():
    # the printed example: lambda = 0.382 is the stable mode (max Re -0.118), lambda = 2.618
    # the unstable one (max Re 2.118); listing both sets in different orders read as if the
    # 2.618 mode were stable
    s = examples.paper().system
    text = hypotheses.report(s)["zero_delay_consensus"].sentence
    modes = lemma1.modes(s)
    for lam, absc in zip(modes.laplacian_eigenvalues, modes.abscissae, strict=True):
        assert f"lambda = {num(lam.real)}: max Re eig(A - lambda BK) = {num(absc)}" in text
    assert "lambda = 0.382: max Re eig(A - lambda BK) = -0.118" in text


def test_no_spanning_tree_with_hurwitz_agents_is_consensus():
    # A Hurwitz: every x_i -> 0 whatever the graph, so z -> 0 (Lemma 1's consensus)
    s = MultiAgentSystem([[-1.0]], [[1.0]], [[1.0]], np.zeros((3, 3)))
    rep = hypotheses.report(s)
    assert not rep["spanning_tree"].holds
    v = rep["zero_delay_consensus"]
    assert v.holds is True
    assert "whatever K" not in v.sentence and "A is Hurwitz" in v.sentence
    np.testing.assert_array_less(np.linalg.eigvals(s.relative_system.delay_free_matrix).real, 0)


def test_no_spanning_tree_with_non_hurwitz_agents_says_why_precisely():
    adj = graphs.from_edges([(1, 0)], 3)
    s = MultiAgentSystem(examples.A_PAPER, examples.B_PAPER, examples.repaired().system.K, adj)
    v = hypotheses.report(s)["zero_delay_consensus"]
    assert v.holds is False
    assert "eigenvalue 0" in v.sentence and "A itself" in v.sentence
    assert "whatever K is" in v.sentence  # true here: A is not Hurwitz


def test_an_undecided_common_lyapunov_check_is_undecided(monkeypatch):
    import cvxpy as cp

    real = cp.Problem.solve

    def stopped(self, *args, **kwargs):
        return real(self, *args, **(kwargs | {"max_iter": 1}))

    monkeypatch.setattr(cp.Problem, "solve", stopped)
    rep = hypotheses.report(examples.repaired().system)
    v = rep["common_lyapunov"]
    assert v.holds is None and v.status == "undecided"
    assert "common_lyapunov" not in rep.failed and "common_lyapunov" in rep.undecided


def test_the_report_of_a_ring_of_200_needs_no_dense_per_edge_matrices():
    s = MultiAgentSystem([[0.0, 1.0], [-1.0, -1.0]], np.eye(2), 0.3 * np.eye(2),
                         graphs.ring(200))
    rep = hypotheses.report(s)
    assert rep["zero_delay_consensus"].holds is True
    assert "relative_system" not in s.__dict__  # the per-edge dense matrices were not built
    np.testing.assert_allclose(s.delay_free_matrix, s.relative_system.delay_free_matrix)
