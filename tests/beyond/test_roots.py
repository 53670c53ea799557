"""The exact oracle (lessonlib.beyond.roots): closed forms, multiplicities, accuracy, cost."""

import math

import beyond_oracles
import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment
from scipy.special import lambertw

from lessonlib import MultiAgentSystem, examples, graphs
from lessonlib._guard import TooLarge
from lessonlib.beyond import margins, roots
from lessonlib.dde import LinearDDE

MARGINAL = "marginal (not decidable at this accuracy)"


def scalar(b: float) -> LinearDDE:
    """x' = -b x(t - tau)."""
    return LinearDDE([[0.0]], [[[-b]]])


def integrators(adjacency) -> MultiAgentSystem:
    """Single integrators x_i' = u_i: A = 0, B = K = 1 (Olfati-Saber & Murray 2004)."""
    return MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], adjacency)


def lambert_roots(b: float, tau: float, branches=range(-4, 4)) -> np.ndarray:
    """Roots of s + b exp(-s tau) = 0: s = W_j(-b tau) / tau, sorted by decreasing Re."""
    s = np.array([complex(lambertw(-b * tau, j)) / tau for j in branches])
    return s[np.lexsort((-s.imag, -s.real))]


def assert_roots(got: np.ndarray, want: np.ndarray, rtol: float = 1e-10) -> None:
    """Equal as multisets: best one-to-one matching, every pair within rtol * max(1, |s|)."""
    assert got.shape == want.shape
    cost = np.abs(got[:, None] - want[None, :])
    rows, cols = linear_sum_assignment(cost)
    assert np.all(cost[rows, cols] <= rtol * np.maximum(1.0, np.abs(want[cols])))


# ------------------------------------------------------------------------- the roots
def test_lambert_w_roots_of_unit_delay():
    assert_roots(roots.rightmost_roots(scalar(1.0), 1.0, k=6), lambert_roots(1.0, 1.0)[:6])


@pytest.mark.parametrize(
    ("b", "tau"), [(2.0, 0.3), (0.5, 4.0), (1.0, 0.05), (1.0, 100.0), (0.01, 3.0)])
def test_lambert_w_roots_scaled(b, tau):
    assert_roots(roots.rightmost_roots(scalar(b), tau, k=8), lambert_roots(b, tau)[:8])


def test_double_real_root_at_the_branch_point():
    # tau = 1/e: W_0(-1/e) = W_{-1}(-1/e) = -1, so s = -e is a double root
    res = roots.characteristic_roots(scalar(1.0), 1 / math.e, k=2)
    assert np.allclose(res.roots, [-math.e, -math.e], atol=1e-6)
    assert [m for _, m, _ in res.multiple] == [2]


def test_semisimple_triple_roots_complete_graph():
    # K4: Lbar has eigenvalue 4 three times (diagonalisable); uniform delay 0.3
    res = roots.characteristic_roots(integrators(graphs.complete(4)), 0.3, k=6)
    assert_roots(res.roots, np.repeat(lambert_roots(4.0, 0.3)[:2], 3), rtol=1e-8)
    assert sorted(m for _, m, _ in res.multiple) == [3, 3]


def test_defective_double_roots_directed_path():
    # 1 -> 2 -> 3: Lbar is a 2x2 Jordan block of eigenvalue 1; det Delta = (s + e^{-s tau})^2
    system = integrators(graphs.path(3))
    lam, vec = np.linalg.eig(system.reduced_laplacian)
    assert np.allclose(lam, 1.0) and abs(np.linalg.det(vec)) < 1e-8  # defective
    res = roots.characteristic_roots(system, 0.5, k=4)
    assert_roots(res.roots, np.repeat(lambert_roots(1.0, 0.5)[:2], 2), rtol=1e-7)


def test_uniform_delay_roots_are_the_union_of_laplacian_modes():
    # undirected ring C5: lambda = 2 - 2 cos(2 pi j / 5), each twice
    tau = 0.2
    lams = np.real(graphs.laplacian_spectrum(graphs.ring(5, directed=False)))[1:]
    want = np.concatenate([lambert_roots(lam, tau) for lam in lams])
    want = want[np.lexsort((-want.imag, -want.real))][:8]
    got = roots.rightmost_roots(integrators(graphs.ring(5, directed=False)), tau, k=8)
    assert_roots(got, want, rtol=1e-8)


def test_roots_have_tiny_residuals_for_the_paper_systems():
    for ex in examples.all_examples():
        res = roots.characteristic_roots(ex, ex.sim_delays, k=6)
        assert res.roots.size >= 6 and np.all(np.diff(res.roots.real) <= 1e-12)
        for s in res.roots:  # roots of eq. (7) as the system defines it
            sv = np.linalg.svd(ex.system.relative_system.characteristic_matrix(s, ex.sim_delays),
                               compute_uv=False)
            assert sv[-1] <= 1e-10 * sv[0]
        assert np.allclose(np.sort_complex(res.roots), np.sort_complex(res.roots.conj()))


def test_no_delay_gives_matrix_eigenvalues():
    system = examples.repaired().system
    ev = np.linalg.eigvals(system.relative_system.delay_free_matrix)
    got = roots.rightmost_roots(system, 0.0, k=4)
    assert np.allclose(np.sort_complex(got), np.sort_complex(ev))


def test_stiff_gain_roots_are_found_and_certified():
    # found by a soundness search: ||A_k|| ~ 400, delays 0.004..0.1; Newton's steps on the slow
    # real roots stall near eps * ||Delta||
    A = [[0.8138443415346547, -0.29045290397487783], [-1.396926006359772, 1.454390780319756]]
    B = [0.39296692180701387, 0.5553496940120718]
    K = [-205.0114724673504, 149.73909584641598]
    adj = [[0.0, 0.5973101456254241, 1.1874345263846027],
           [0.49209738686876425, 0.0, 1.448925584318431],
           [0.7640011377058171, 1.817402782566935, 0.0]]
    system = MultiAgentSystem(A, B, K, adj)
    tau = [0.0, 0.0, 0.024668013299530212, 0.10451498729416432, 0.0, 0.00416087541210581]
    res = roots.characteristic_roots(system, tau, k=6)
    assert res.counted == res.roots.size >= 6
    for s in res.roots:  # roots of the agents' own equation, eq. (6), too
        sv = np.linalg.svd(system.global_system.characteristic_matrix(s, tau), compute_uv=False)
        assert sv[-1] <= 1e-12 * sv[0]


@pytest.mark.parametrize("tau", [1e-3, 1e-6])
def test_tiny_delays_rightmost_roots_stay_certified(tau):
    # the other roots of x' = -x(t - tau) lie near Re s = -log(1/tau)/tau
    res = roots.characteristic_roots(scalar(1.0), tau, k=3)
    want = lambert_roots(1.0, tau)
    assert res.roots.size >= 1 and res.complete == (res.roots.size >= 3)
    assert_roots(res.roots, want[:res.roots.size], rtol=1e-9)
    assert roots.spectral_abscissa(scalar(1.0), tau) == pytest.approx(want[0].real, rel=1e-12)


# rho tau between "acts as zero" (TINY_DELAY) and 1e-6 (SHORT_DELAY): the estimates near the
# origin come from A0 + sum A_k. a = 0.1257, b = 0.1036, tau = 1e-11 failed a CI run ("no
# estimate could be polished") before that.
@pytest.mark.parametrize("tau", [4.4e-12, 1e-11, 3e-11, 1e-10, 1e-9, 1e-7])
@pytest.mark.parametrize(("a", "b"), [(0.12573022, 0.10363551), (0.0, -1.0), (-3.0, 2.5)])
def test_short_delays_have_the_lambert_w_rightmost_root(tau, a, b):
    # s = a + b exp(-s tau): s = a + W_0(b tau exp(-a tau)) / tau
    res = roots.characteristic_roots(LinearDDE([[a]], [[[b]]]), tau, k=1)
    want = a + complex(lambertw(b * tau * np.exp(-a * tau), 0)) / tau
    assert_roots(res.roots[:1], np.array([want]), rtol=1e-10)


@pytest.mark.parametrize("tau", [1e-11, 1e-9])
def test_short_uniform_delay_on_a_network_gives_one_lambert_root_per_mode(tau):
    adj = np.array([[0, 0, 1.0], [1.5, 0, 0], [0.5, 2.0, 0]])
    system = integrators(adj)
    lam = np.linalg.eigvals(system.reduced_laplacian)
    want = np.array([complex(lambertw(-x * tau, 0)) / tau for x in lam])
    res = roots.characteristic_roots(system, tau, k=lam.size)
    assert_roots(res.roots[:lam.size], want, rtol=1e-10)


@pytest.mark.parametrize("tau", [1e-14, 1e-160, 5e-324])
def test_delays_far_below_rounding_act_as_zero(tau):
    s = MultiAgentSystem([[0.5]], [[1.0]], [[2.0]], graphs.path(2))
    res = roots.characteristic_roots(s, tau, 1)
    np.testing.assert_allclose(res.roots, [-1.5], rtol=1e-12)
    assert res.verdict.status == "stable"


def test_large_but_reachable_delays_still_work():
    assert_roots(roots.rightmost_roots(scalar(1.0), 100.0, k=4), lambert_roots(1.0, 100.0)[:4])


def test_equal_delays_are_one_term_and_edges_are_never_built_one_by_one():
    s = examples.repaired().system
    p = roots._problem(s, np.full(3, 0.2))
    assert p.tau.size == 1
    np.testing.assert_allclose(p.Ak[0], s.relative_system.Ak.sum(axis=0))
    q = roots._problem(s, np.array([0.2, 0.0, 0.3]))  # a zero delay joins A0
    np.testing.assert_allclose(q.A0, s.relative_system.A0 + s.relative_system.Ak[1])


def test_the_cheap_norm_bound_is_an_upper_bound():
    # ||Lbar_k|| from the rank-one form of Lemma 1 against the matrices themselves
    for adj in (graphs.paper_graph(), graphs.random_digraph(6, p=0.4, seed=3, weights=(0.5, 2))):
        s = MultiAgentSystem([[0.0, 1.0], [-1.0, -1.0]], np.eye(2), 0.3 * np.eye(2), adj)
        tau = np.linspace(0.1, 1.0, s.r)
        exact = [np.linalg.norm(L, 2) for L in s.reduced_laplacians]
        u = [math.sqrt(s.N - 1) if i == 0 else 1 for i, _ in s.edges]
        w = [1 if 0 in e else math.sqrt(2) for e in s.edges]
        np.testing.assert_allclose(exact, s.edge_weights * np.array(u) * np.array(w))
        assert roots._rho_bound(s, tau) >= roots._problem(s, tau).rho * (1 - 1e-12)


# -------------------------------------------------------- the verdict and its accuracy
def test_a_root_on_the_imaginary_axis_is_marginal_not_stable():
    res = roots.characteristic_roots(scalar(1.0), math.pi / 2, k=2)  # roots +-i exactly
    assert abs(res.abscissa) < 1e-12 and res.tolerance > abs(res.abscissa)
    assert res.verdict.status == MARGINAL and res.verdict.holds is None
    assert res.stable is False and "marginal" in repr(res)
    assert roots.characteristic_roots(scalar(1.0), 0.999 * math.pi / 2).verdict.holds is True
    assert roots.characteristic_roots(scalar(1.0), 1.001 * math.pi / 2).verdict.holds is False


def test_an_undamped_oscillator_is_marginal():
    rng = np.random.default_rng(1)
    T = rng.standard_normal((2, 2))
    osc = T @ np.array([[0.0, 1.0], [-1.0, 0.0]]) @ np.linalg.inv(T)  # eigenvalues +-i, rounded
    for Ak in (np.zeros((1, 2, 2)), 1e-300 * np.ones((1, 2, 2))):
        res = roots.characteristic_roots(LinearDDE(osc, Ak), 0.3)
        assert res.verdict.status == MARGINAL and not res.stable, res


def test_a_defective_root_at_zero_is_marginal():
    dde = LinearDDE([[0.0, 1.0], [0.0, 0.0]], np.zeros((1, 2, 2)))  # a Jordan block at 0
    res = roots.characteristic_roots(dde, 0.1)
    assert res.verdict.status == MARGINAL and not res.stable, res


def test_the_repaired_example_at_its_exact_margin_is_marginal():
    s = examples.repaired()
    m = float(margins.uniform_delay_margin(s))
    assert roots.characteristic_roots(s, m, k=2).verdict.status == MARGINAL
    assert roots.characteristic_roots(s, m * (1 - 1e-6)).verdict.status == "stable"
    assert roots.characteristic_roots(s, m * (1 + 1e-6)).verdict.status == "unstable"


def test_the_verdict_and_the_repr_carry_the_numbers():
    res = roots.characteristic_roots(examples.repaired(), 0.1)
    v = res.verdict
    assert v.status == "stable" and v.holds is True and res.stable
    assert v.evidence["abscissa"] == res.abscissa and v.evidence["tolerance"] == res.tolerance
    assert 0 < res.tolerance < 1e-8
    text = repr(res)
    assert f"M = {res.nodes} Chebyshev intervals" in text and f"{res.counted} roots right" in text
    assert "<table>" in res._repr_html_()


# ------------------------------------------------------------------- cost and bad input
def ring(N: int, directed: bool = True) -> MultiAgentSystem:
    A = np.array([[0.0, 1.0], [-1.0, -1.0]])
    return MultiAgentSystem(A, np.eye(2), 0.3 * np.eye(2), graphs.ring(N, directed))


def test_the_roots_of_a_large_network_are_refused_by_size_before_anything_is_built():
    s = ring(200)
    with pytest.raises(TooLarge, match=r"398 relative states.*no_limits"):
        roots.characteristic_roots(s, 0.1, 1)
    assert "relative_system" not in s.__dict__ and "reduced_laplacians" not in s.__dict__
    assert beyond_oracles.roots_seconds(s, 0.1)[0] > 60


def test_very_large_delays_are_refused_by_their_estimate():
    # the argument-principle contour grows with rho tau: 1e5 is far beyond the time limit
    with pytest.raises(TooLarge, match=r"delays up to 1e\+05"):
        roots.characteristic_roots(examples.repaired(), 1e5)
    with pytest.raises(TooLarge):
        roots.spectral_abscissa(examples.repaired(), 1e5)
    with pytest.raises(TooLarge, match=r"delays up to 1e\+308"):  # rho tau overflowed
        roots.characteristic_roots(examples.repaired(), 1e308)


def test_no_edge_gives_the_eigenvalues_of_a():  # an IndexError before
    system = MultiAgentSystem([[-1.0]], [[1.0]], [[1.0]], np.zeros((3, 3)))
    assert roots.characteristic_roots(system, []).abscissa == pytest.approx(-1.0, abs=1e-12)


def test_bad_input_raises_value_errors_naming_the_argument():
    system = examples.repaired().system
    with pytest.raises(ValueError, match="delays needs one value per edge"):
        roots.rightmost_roots(system, [0.1, 0.2])
    with pytest.raises(ValueError, match=r"delays_2 = -0\.2 must be >= 0"):
        roots.rightmost_roots(system, [0.1, -0.2, 0.1])
    with pytest.raises(ValueError, match="k must be >= 1"):
        roots.rightmost_roots(system, 0.1, k=0)
    with pytest.raises(ValueError, match="k must be an integer"):
        roots.rightmost_roots(system, 0.1, k=2.5)
    with pytest.raises(ValueError, match=r"system must be a lessonlib\.MultiAgentSystem"):
        roots.spectral_abscissa(np.eye(2), 0.1)
    with pytest.raises(ValueError, match="delays must be finite"):
        roots.spectral_abscissa(system, np.nan)
    with pytest.raises(ValueError, match="single agent"):
        roots.spectral_abscissa(MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], [[0.0]]), [])
