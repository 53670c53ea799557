"""Exact constant-delay stability (lessonlib.exact.spectrum): closed forms, other methods."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq, linear_sum_assignment
from scipy.special import lambertw

from lessonlib import MultiAgentSystem, examples, graphs
from lessonlib.dde import LinearDDE
from lessonlib.exact import crossings, spectrum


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
    got = spectrum.rightmost_roots(scalar(1.0), 1.0, k=6)
    assert_roots(got, lambert_roots(1.0, 1.0)[:6])


@pytest.mark.parametrize(
    ("b", "tau"), [(2.0, 0.3), (0.5, 4.0), (1.0, 0.05), (1.0, 100.0), (0.01, 3.0)])
def test_lambert_w_roots_scaled(b, tau):
    got = spectrum.rightmost_roots(scalar(b), tau, k=8)
    assert_roots(got, lambert_roots(b, tau)[:8])


def test_double_real_root_at_the_branch_point():
    # tau = 1/e: W_0(-1/e) = W_{-1}(-1/e) = -1, so s = -e is a double root
    res = spectrum.characteristic_roots(scalar(1.0), 1 / math.e, k=2)
    assert np.allclose(res.roots, [-math.e, -math.e], atol=1e-6)
    assert [m for _, m, _ in res.multiple] == [2]


def test_semisimple_multiple_roots_complete_graph():
    # K4: Lbar has eigenvalue 4 three times (diagonalisable); uniform delay 0.3
    res = spectrum.characteristic_roots(integrators(graphs.complete(4)), 0.3, k=6)
    want = np.repeat(lambert_roots(4.0, 0.3)[:2], 3)
    assert_roots(res.roots, want, rtol=1e-8)
    assert sorted(m for _, m, _ in res.multiple) == [3, 3]


def test_defective_multiple_roots_directed_path():
    # 1 -> 2 -> 3: Lbar is a 2x2 Jordan block of eigenvalue 1; det Delta = (s + e^{-s tau})^2
    system = integrators(graphs.directed_path(3))
    lam, vec = np.linalg.eig(system.reduced_laplacian)
    assert np.allclose(lam, 1.0) and abs(np.linalg.det(vec)) < 1e-8  # defective
    res = spectrum.characteristic_roots(system, 0.5, k=4)
    want = np.repeat(lambert_roots(1.0, 0.5)[:2], 2)
    assert_roots(res.roots, want, rtol=1e-7)


def test_uniform_delay_roots_are_the_union_of_laplacian_modes():
    # undirected ring C5: lambda = 2 - 2 cos(2 pi j / 5), each twice
    system = integrators(graphs.undirected_ring(5))
    tau = 0.2
    lams = np.real(graphs.laplacian_spectrum(graphs.undirected_ring(5)))[1:]
    want = np.concatenate([lambert_roots(lam, tau) for lam in lams])
    want = want[np.lexsort((-want.imag, -want.real))][:8]
    got = spectrum.rightmost_roots(system, tau, k=8)
    assert_roots(got, want, rtol=1e-8)


def test_roots_have_tiny_residuals_for_the_paper_systems():
    for ex in examples.all_examples():
        dde = ex.system.relative_system
        res = spectrum.characteristic_roots(ex.system, ex.sim_delays, k=6)
        assert res.roots.size >= 6
        assert np.all(np.diff(res.roots.real) <= 1e-12)  # sorted by decreasing Re
        for s in res.roots:
            D = dde.characteristic_matrix(s, ex.sim_delays)
            sv = np.linalg.svd(D, compute_uv=False)
            assert sv[-1] <= 1e-10 * sv[0]
        # conjugate pairs both present
        assert np.allclose(np.sort_complex(res.roots), np.sort_complex(res.roots.conj()))


def test_no_delay_gives_matrix_eigenvalues():
    system = examples.repaired().system
    got = spectrum.rightmost_roots(system, 0.0, k=4)
    ev = np.linalg.eigvals(system.relative_system.delay_free_matrix)
    assert np.allclose(np.sort_complex(got), np.sort_complex(ev))


# -------------------------------------------------------------------- the margins
def test_margin_of_scalar_equation_is_pi_over_two():
    m = spectrum.delay_margin(scalar(1.0))
    assert m == pytest.approx(math.pi / 2, rel=1e-12)
    assert m.omega == pytest.approx(1.0, rel=1e-12)
    cgn, _ = crossings.uniform_delay_margin(scalar(1.0))
    assert cgn == pytest.approx(math.pi / 2, rel=1e-12)


UNDIRECTED = {
    "path P4": graphs.undirected_path(4),
    "ring C5 (double eigenvalues)": graphs.undirected_ring(5),
    "complete K4 (triple eigenvalue)": graphs.complete(4),
    "star S5 (eigenvalue 1 three times)": graphs.star(5, directed=False),
    "weighted": np.array([[0, 2.0, 0.5], [2.0, 0, 1.0], [0.5, 1.0, 0]]),
}


@pytest.mark.parametrize("name", list(UNDIRECTED))
def test_olfati_saber_murray(name):
    adj = UNDIRECTED[name]
    lam_max = float(np.real(graphs.laplacian_spectrum(adj)).max())
    want = math.pi / (2 * lam_max)
    system = integrators(adj)
    assert spectrum.delay_margin(system) == pytest.approx(want, rel=1e-10)
    cgn, _ = crossings.uniform_delay_margin(system)
    assert cgn == pytest.approx(want, rel=1e-10)
    assert spectrum.spectral_abscissa(system, 0.99 * want) < 0
    assert spectrum.spectral_abscissa(system, 1.01 * want) > 0


@pytest.mark.parametrize("N", [3, 4, 5])
def test_integrators_on_directed_rings_complex_eigenvalues(N):
    # s = -lambda e^{-s tau}, lambda = |lambda| e^{i theta}: the root i|lambda| is reached at
    # tau = (pi/2 - |theta|) / |lambda|; the margin is the smallest over the modes
    adj = graphs.directed_ring(N)
    lam = graphs.laplacian_spectrum(adj)[1:]
    want = min((math.pi / 2 - abs(np.angle(li))) / abs(li) for li in lam)
    system = integrators(adj)
    assert spectrum.delay_margin(system) == pytest.approx(want, rel=1e-10)
    cgn, _ = crossings.uniform_delay_margin(system)
    assert cgn == pytest.approx(want, rel=1e-10)


def random_stable_system(seed: int) -> MultiAgentSystem:
    """A random 3-agent, 2-state system that reaches consensus without delay."""
    rng = np.random.default_rng(seed)
    adj = graphs.random_digraph(3, p=0.5, seed=seed)
    adj = adj * rng.uniform(0.5, 2.0, adj.shape)
    while True:
        A = rng.normal(size=(2, 2))
        B = rng.normal(size=(2, 1))
        K = rng.normal(size=(1, 2)) * 2
        system = MultiAgentSystem(A, B, K, adj)
        if np.linalg.eigvals(system.relative_system.delay_free_matrix).real.max() < -0.05:
            return system


def spectral_bisection(system, d, alpha_max, steps=400) -> float:
    """Independent route: scan the spectral abscissa along alpha d, then brentq."""
    d = np.asarray(d, dtype=float)
    grid = np.linspace(0, alpha_max, steps + 1)[1:]
    prev = 0.0
    for a in grid:
        if spectrum.spectral_abscissa(system, a * d) >= 0:
            return brentq(lambda x: spectrum.spectral_abscissa(system, x * d), prev, a,
                          xtol=1e-13)
        prev = a
    return math.inf


@pytest.mark.parametrize("seed", range(6))
def test_margin_agrees_with_frequency_domain_per_mode(seed):
    system = random_stable_system(seed)
    m = spectrum.delay_margin(system, method="sweep")
    cgn, _ = crossings.uniform_delay_margin(system)
    if math.isinf(cgn):
        assert math.isinf(m)
    else:
        assert float(m) == pytest.approx(float(cgn), rel=1e-8)


@pytest.mark.parametrize("seed", range(3))
def test_margin_along_random_directions_agrees_with_spectral_bisection(seed):
    system = random_stable_system(10 + seed)
    rng = np.random.default_rng(seed)
    d = rng.uniform(0.2, 1.0, system.r)
    m = spectrum.delay_margin(system, d)
    alpha_max = min(float(m) * 1.3, 50.0) if math.isfinite(m) else 5.0
    ref = spectral_bisection(system, d, alpha_max, steps=60)
    if math.isinf(m):
        assert math.isinf(ref)
    else:
        assert float(m) == pytest.approx(ref, rel=1e-8)


def test_direction_is_used_as_given():
    system = examples.repaired().system
    d = np.array([1.0, 0.64, 0.64])
    assert spectrum.delay_margin(system, 2 * d) == pytest.approx(
        spectrum.delay_margin(system, d) / 2, rel=1e-10)


@pytest.mark.parametrize("scale", [1e-200, 1e200, 1e303])
def test_a_direction_of_any_scale_gives_the_same_delays(scale):
    # found by an exploring Hypothesis run: d = (0, 0, 2.4e303) put the sweep's root at
    # alpha = 8e-304 where collocation could not confirm it, and (0, 1.2e148, 6.9e-161)
    # overflowed a ratio; the ray is searched normalised and the margin given in d's units
    system = examples.repaired().system
    for d in (np.array([1.0, 0.64, 0.64]), np.array([0.0, 0.0, 1.0])):
        m = spectrum.delay_margin(system, scale * d)
        want = spectrum.delay_margin(system, d)
        assert float(m) * scale == pytest.approx(float(want), rel=1e-10)
        assert m.alpha_max * scale == pytest.approx(want.alpha_max, rel=1e-10)
        assert m.omega == pytest.approx(want.omega, rel=1e-10)
    far = spectrum.delay_margin(system, [0.0, 1.25e148, 6.9e-161])
    ref = spectrum.delay_margin(system, [0.0, 1.0, 0.0])
    assert float(far) == float(ref) == math.inf


def test_margin_is_infinite_when_no_root_reaches_the_axis():
    # x' = -2x - x(t - tau): |i omega + 2| > 1 for all omega, stable for every delay
    m = spectrum.delay_margin(LinearDDE([[-2.0]], [[[-1.0]]]))
    assert math.isinf(m) and math.isinf(m.alpha_max)


def test_margin_is_zero_without_delay_free_consensus():
    m = spectrum.delay_margin(examples.paper().system)
    assert m == 0.0 and "not stable without delay" in m.reason


# -------------------------------------------------- the paper's simulation delays
def test_paper_simulation_delays_under_alternative_reading_are_unstable():
    """(0.25, 0.16, 0.16) held constant under paper_alternative(): no consensus.

    Evidence independent of the collocation: a root with Re s > 0 at which Delta(s) is
    singular (smallest singular value ~ 0), and the delay margin along that ray is below 1.
    """
    ex = examples.paper_alternative()
    tau = np.array(ex.sim_delays)
    res = spectrum.characteristic_roots(ex.system, tau, k=2)
    s = res.roots[0]
    assert s.real > 0.05
    sv = np.linalg.svd(ex.system.relative_system.characteristic_matrix(s, tau),
                       compute_uv=False)
    assert sv[-1] <= 1e-12 * sv[0]
    # the same root of the agents' own equation (eq. (6)), not Lemma 1's
    sv = np.linalg.svd(ex.system.global_system.characteristic_matrix(s, tau), compute_uv=False)
    assert sv[-1] <= 1e-12 * sv[0]
    m = spectrum.delay_margin(ex.system, tau)
    assert 0 < m < 1
    assert spectrum.spectral_abscissa(ex.system, 0.99 * m * tau) < 0


def test_paper_simulation_delays_are_stable_for_the_repaired_gain():
    ex = examples.repaired()
    assert spectrum.spectral_abscissa(ex.system, ex.sim_delays) < 0
    assert spectrum.delay_margin(ex.system, ex.sim_delays) > 1


# -------------------------------------------------------------- the stable region
def test_stable_region_two_agents():
    # 1 <-> 2: z = x1 - x2 obeys z' = -z(t - tau_1) - z(t - tau_2)
    system = integrators(graphs.undirected_path(2))
    t = np.linspace(0.0, 1.2, 13)
    R = spectrum.stable_region(system, t, t)
    assert R.abscissa.shape == (13, 13)
    diag = np.diag(R.stable)  # z' = -2 z(t - tau): stable iff tau < pi/4
    assert np.array_equal(diag, t < math.pi / 4)
    assert R.stable[0].all() and R.stable[:, 0].all()  # z' = -z - z(t - tau): always stable
    assert np.allclose(R.abscissa, R.abscissa.T, atol=1e-9)  # symmetric in the two delays


# -------------------------------------------------------------------- bad input
def test_bad_input_raises_value_errors():
    system = examples.repaired().system
    with pytest.raises(ValueError, match="one value per edge"):
        spectrum.rightmost_roots(system, [0.1, 0.2])
    with pytest.raises(ValueError, match="non-negative"):
        spectrum.rightmost_roots(system, [0.1, -0.2, 0.1])
    with pytest.raises(ValueError, match="positive integer"):
        spectrum.rightmost_roots(system, 0.1, k=0)
    with pytest.raises(ValueError, match="MultiAgentSystem"):
        spectrum.spectral_abscissa(np.eye(2), 0.1)
    with pytest.raises(ValueError, match="non-negative"):
        spectrum.delay_margin(system, [1, -1, 1])
    with pytest.raises(ValueError, match="positive entry"):
        spectrum.delay_margin(system, [0, 0, 0])
    with pytest.raises(ValueError, match="different"):
        spectrum.stable_region(system, [0.1], [0.2], k1=1, k2=1)
    with pytest.raises(ValueError, match="k1 must be an integer"):
        spectrum.stable_region(system, [0.1], [0.2], k1="a", k2=1)
    with pytest.raises(ValueError, match="tau1"):
        spectrum.stable_region(system, [-0.1], [0.2])


def test_margin_falls_back_to_the_spectral_abscissa_when_the_sweep_misses(monkeypatch):
    # pretend the frequency sweep saw the second crossing of x' = -x(t - tau) only
    # (tau = 5 pi / 2); the spectral check must find the true margin pi / 2
    fake = crossings.RayCrossing(2.5 * math.pi, 1.0, 2.5 * math.pi)
    monkeypatch.setattr(crossings, "ray_crossings", lambda *a, **k: ([fake], math.inf, True))
    m = spectrum.delay_margin(scalar(1.0), method="sweep")
    assert m == pytest.approx(math.pi / 2, rel=1e-10)
    assert "missed" in m.reason


def test_stiff_gain_roots_are_found_and_certified():
    # found by a soundness search: ||A_k|| ~ 400, delays 0.004..0.1. Newton's steps on the
    # slow real roots stall near eps * ||Delta||; once they were rejected as unconverged and
    # the argument-principle count (5 roots, 2 found) refused the answer
    A = [[0.8138443415346547, -0.29045290397487783], [-1.396926006359772, 1.454390780319756]]
    B = [0.39296692180701387, 0.5553496940120718]
    K = [-205.0114724673504, 149.73909584641598]
    adj = [[0.0, 0.5973101456254241, 1.1874345263846027],
           [0.49209738686876425, 0.0, 1.448925584318431],
           [0.7640011377058171, 1.817402782566935, 0.0]]
    system = MultiAgentSystem(A, B, K, adj)
    tau = [0.0, 0.0, 0.024668013299530212, 0.10451498729416432, 0.0, 0.00416087541210581]
    res = spectrum.characteristic_roots(system, tau, k=6)
    assert res.counted == res.roots.size >= 6
    for s in res.roots:
        sv = np.linalg.svd(system.global_system.characteristic_matrix(s, tau), compute_uv=False)
        assert sv[-1] <= 1e-12 * sv[0]


@pytest.mark.parametrize("tau", [1e-3, 1e-6])
def test_tiny_delays_rightmost_roots_stay_certified(tau):
    # x' = -x(t - tau): W_0(-tau)/tau ~ -1, the other roots near Re s = -log(1/tau)/tau.
    # Whatever is returned (all k, or with complete=False only those that can be certified)
    # must be the rightmost Lambert-W roots.
    res = spectrum.characteristic_roots(scalar(1.0), tau, k=3)
    want = lambert_roots(1.0, tau)
    assert res.roots.size >= 1
    assert_roots(res.roots, want[:res.roots.size], rtol=1e-9)
    assert res.complete == (res.roots.size >= 3)
    assert spectrum.spectral_abscissa(scalar(1.0), tau) == pytest.approx(want[0].real, rel=1e-12)


# Delays with rho tau between the "acts as zero" limit (spectrum.TINY_DELAY) and about 1e-9:
# the collocation's estimates near the origin are off by ~eps M^2 / (rho tau) there, so the
# rightmost roots are seeded from the delay-free matrix (_rootfinding.SHORT_DELAY). The case
# a = 0.1257, b = 0.1036, tau = 1e-11 was found by the property test of the simulation
# verdict (a CI run failed with "no estimate could be polished"); before the fix 112 of 900
# random calls with delays in [1e-14, 1] failed this way.
@pytest.mark.parametrize("tau", [4.4e-12, 1e-11, 3e-11, 1e-10, 1e-9, 1e-7])
@pytest.mark.parametrize("a, b", [(0.12573022, 0.10363551), (0.0, -1.0), (-3.0, 2.5)])
def test_short_delays_have_the_lambert_w_rightmost_root(tau, a, b):
    # s = a + b exp(-s tau): (s - a) tau exp((s - a) tau) = b tau exp(-a tau), so
    # s = a + W_0(b tau exp(-a tau)) / tau is the rightmost root (Lambert W, principal branch)
    res = spectrum.characteristic_roots(LinearDDE([[a]], [[[b]]]), tau, k=1)
    want = a + complex(lambertw(b * tau * np.exp(-a * tau), 0)) / tau
    assert_roots(res.roots[:1], np.array([want]), rtol=1e-10)


@pytest.mark.parametrize("tau", [1e-11, 1e-9])
def test_short_uniform_delay_on_a_network_gives_one_lambert_root_per_mode(tau):
    # integrators on a directed cycle with a chord: each mode of Lbar is s + lambda e^{-s tau}
    adj = np.array([[0, 0, 1.0], [1.5, 0, 0], [0.5, 2.0, 0]])
    system = integrators(adj)
    lam = np.linalg.eigvals(system.reduced_laplacian)
    want = np.array([complex(lambertw(-x * tau, 0)) / tau for x in lam])
    res = spectrum.characteristic_roots(system, tau, k=lam.size)
    assert_roots(res.roots[:lam.size], want, rtol=1e-10)


# -------------------------------------------- stability with a tolerance (issue 12)
MARGINAL = "marginal (not decidable at this accuracy)"


def test_a_root_on_the_imaginary_axis_is_marginal_not_stable():
    # x' = -x(t - pi/2) has the roots +-i exactly; the computed real part is rounding noise
    res = spectrum.characteristic_roots(scalar(1.0), math.pi / 2, k=2)
    assert abs(res.abscissa) < 1e-12 and res.tolerance > abs(res.abscissa)
    assert res.verdict.status == MARGINAL and res.verdict.holds is None
    assert res.stable is False and "marginal" in str(res)
    assert spectrum.characteristic_roots(scalar(1.0), 0.999 * math.pi / 2).verdict.holds is True
    assert spectrum.characteristic_roots(scalar(1.0), 1.001 * math.pi / 2).verdict.holds is False


def test_an_undamped_oscillator_is_marginal():
    rng = np.random.default_rng(1)
    T = rng.standard_normal((2, 2))
    osc = T @ np.array([[0.0, 1.0], [-1.0, 0.0]]) @ np.linalg.inv(T)  # eigenvalues +-i, rounded
    for Ak in (np.zeros((1, 2, 2)), 1e-300 * np.ones((1, 2, 2))):
        res = spectrum.characteristic_roots(LinearDDE(osc, Ak), 0.3)
        assert res.verdict.status == MARGINAL and not res.stable, res


def test_a_defective_root_at_zero_is_marginal():
    # the double integrator: a Jordan block at 0, whose computed eigenvalues spread by sqrt(eps)
    res = spectrum.characteristic_roots(LinearDDE([[0.0, 1.0], [0.0, 0.0]], np.zeros((1, 2, 2))),
                                        0.1)
    assert res.verdict.status == MARGINAL and not res.stable, res


def test_the_repaired_example_at_its_exact_margin_is_marginal():
    s = examples.repaired().system
    margin = float(crossings.uniform_delay_margin(s)[0])
    at = spectrum.characteristic_roots(s, margin, k=2)
    assert at.verdict.status == MARGINAL, at
    assert spectrum.characteristic_roots(s, margin * (1 - 1e-6)).verdict.status == "stable"
    assert spectrum.characteristic_roots(s, margin * (1 + 1e-6)).verdict.status == "unstable"


def test_the_verdict_carries_the_numbers():
    res = spectrum.characteristic_roots(examples.repaired().system, 0.1)
    v = res.verdict
    assert v.status == "stable" and v.holds is True and res.stable
    assert v.evidence["abscissa"] == res.abscissa and v.evidence["tolerance"] == res.tolerance
    assert 0 < res.tolerance < 1e-8


def test_the_stable_region_marks_marginal_points():
    # z' = -2 z(t - tau): stable iff tau < pi / 4; the grid point pi / 4 is on the boundary
    R = spectrum.stable_region(LinearDDE([[0.0]], [[[-1.0]], [[-1.0]]]), [math.pi / 4],
                               [math.pi / 4, 0.3])
    assert R.marginal[0, 0] and not R.stable[0, 0]
    assert not R.marginal[1, 0]


# ------------------------------------- one uniform delay: the per-mode route (issue 12)
UNIFORM_SYSTEMS = {
    "repaired": lambda: examples.repaired().system,
    "alternative": lambda: examples.paper_alternative().system,
    "directed ring 6": lambda: integrators(graphs.directed_ring(6)),
    "random 3": lambda: random_stable_system(3),
    "random 5": lambda: random_stable_system(5),
    "scalar": lambda: scalar(1.0),
}


@pytest.mark.parametrize("name", sorted(UNIFORM_SYSTEMS))
@pytest.mark.parametrize("c", [1.0, 2.5])
def test_uniform_directions_take_the_per_mode_route_and_agree_with_the_sweep(name, c):
    system = UNIFORM_SYSTEMS[name]()
    r = crossings.as_dde(system).r
    d = np.full(r, c)
    fast = spectrum.delay_margin(system, d)
    slow = spectrum.delay_margin(system, d, method="sweep")
    assert "mode" in fast.reason or "every uniform delay" in fast.reason, fast.reason
    if math.isinf(slow):
        assert math.isinf(fast)
    else:
        assert float(fast) == pytest.approx(float(slow), rel=1e-12)
        assert fast.omega == pytest.approx(slow.omega, rel=1e-9)


def test_the_per_mode_route_is_refused_for_a_non_uniform_direction():
    with pytest.raises(ValueError, match="uniform"):
        spectrum.delay_margin(examples.repaired().system, [1.0, 2.0, 1.0], method="modes")
    with pytest.raises(ValueError, match="method"):
        spectrum.delay_margin(examples.repaired().system, method="fast")


# ----------------------------------------------------- size and cost limits (issue 12)
def ring(N: int) -> MultiAgentSystem:
    A = np.array([[0.0, 1.0], [-1.0, -1.0]])
    return MultiAgentSystem(A, np.eye(2), 0.3 * np.eye(2), graphs.directed_ring(N))


def test_a_large_collocation_is_refused_with_its_estimate():
    with pytest.raises(ValueError, match=r"characteristic_roots: .*398 relative states.*"
                                         r"allow_large=True"):
        spectrum.characteristic_roots(ring(200), 0.1, 1)


@pytest.mark.parametrize("tau", [1e3, 1e5])
def test_very_large_delays_are_refused_by_name_not_crashed(tau):
    s = examples.repaired().system
    with pytest.raises(ValueError, match=r"delays.*Chebyshev intervals.*allow_large=True"):
        spectrum.characteristic_roots(s, tau)
    with pytest.raises(ValueError, match="delays"):
        spectrum.spectral_abscissa(s, tau)


def test_large_but_reachable_delays_still_work():
    # x' = -x(t - 100): rho tau = 100, within reach; roots at the Lambert W values
    got = spectrum.rightmost_roots(scalar(1.0), 100.0, k=4)
    assert_roots(got, lambert_roots(1.0, 100.0)[:4])


def test_equal_delays_are_merged_into_one_term():
    # a uniform delay on r edges is one delayed term: same roots, fewer terms
    s = examples.repaired().system
    from lessonlib.exact import _collocation as col

    p = col.Problem.build(s.relative_system.A0, s.relative_system.Ak, np.full(3, 0.2))
    assert p.tau.size == 1
    np.testing.assert_allclose(p.Ak[0], s.relative_system.Ak.sum(axis=0))


def test_ray_crossings_with_an_endless_search_is_refused():
    # delay-independent stability along an incommensurate ray: no crossing, no period
    dde = LinearDDE([[-2.0]], [[[0.5]], [[0.5]]])
    with pytest.raises(ValueError, match="alpha_max"):
        crossings.ray_crossings(dde, [1.0, math.sqrt(2)], math.inf)
    # a commensurate ray has a period: one period settles it for every alpha
    found, searched, exhaustive = crossings.ray_crossings(dde, [1.0, 2.0], math.inf)
    assert not found and exhaustive and math.isinf(searched)


def test_a_long_frequency_sweep_is_refused_with_its_estimate():
    with pytest.raises(ValueError, match=r"ray_crossings: .*allow_large=True"):
        crossings.ray_crossings(ring(200), np.linspace(1, 2, 200))
    with pytest.raises(ValueError, match=r"allow_large=True"):
        spectrum.delay_margin(ring(200), np.linspace(1, 2, 200))


def test_the_uniform_margin_of_a_large_graph_is_cheap_and_exact():
    # 199 modes, one small problem each: no collocation of the 398-state system
    import time

    start = time.perf_counter()
    m = spectrum.delay_margin(ring(200))
    assert time.perf_counter() - start < 20
    assert math.isfinite(m) and m > 0


def test_grids_of_roots_estimate_their_cost():
    s = examples.repaired().system
    with pytest.raises(ValueError, match=r"stable_region: .*40000 grid points.*allow_large"):
        spectrum.stable_region(s, np.linspace(0, 0.5, 200), np.linspace(0, 0.5, 200))


@pytest.mark.parametrize("tau", [1e-14, 1e-160, 5e-324])
def test_delays_far_below_rounding_act_as_zero(tau):
    # found by tests/test_properties.py: tau = 1e-160 made the collocation fail
    s = MultiAgentSystem([[0.5]], [[1.0]], [[2.0]], graphs.directed_path(2))
    res = spectrum.characteristic_roots(s, tau, 1)
    np.testing.assert_allclose(res.roots, [-1.5], rtol=1e-12)
    assert res.verdict.status == "stable"
