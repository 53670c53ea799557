"""Exact delay margins (lessonlib.beyond.margins): closed forms, two routes, the margin rule."""

import math
import time

import beyond_oracles
import numpy as np
import pytest
from scipy.optimize import brentq

from lessonlib import MultiAgentSystem, examples, graphs
from lessonlib._guard import TooLarge
from lessonlib.beyond import margins, roots
from lessonlib.dde import LinearDDE


def scalar(b: float, a: float = 0.0) -> LinearDDE:
    """x' = a x - b x(t - tau)."""
    return LinearDDE([[a]], [[[-b]]])


def integrators(adjacency) -> MultiAgentSystem:
    """Single integrators x_i' = u_i: A = 0, B = K = 1 (Olfati-Saber & Murray 2004)."""
    return MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], adjacency)


def random_stable_system(seed: int) -> MultiAgentSystem:
    """A random 3-agent, 2-state system that reaches consensus without delay."""
    rng = np.random.default_rng(seed)
    adj = graphs.random_digraph(3, p=0.5, seed=seed)
    adj = adj * rng.uniform(0.5, 2.0, adj.shape)
    while True:
        system = MultiAgentSystem(rng.normal(size=(2, 2)), rng.normal(size=(2, 1)),
                                  rng.normal(size=(1, 2)) * 2, adj)
        if np.linalg.eigvals(system.relative_system.delay_free_matrix).real.max() < -0.05:
            return system


def slow_gain() -> MultiAgentSystem:
    """The repaired example with 1% of its gain: its crossings lie beyond 100 / rho."""
    fix = examples.repaired().system
    return MultiAgentSystem(fix.A, fix.B, 0.01 * fix.K, fix.adjacency)


def status(system, delays) -> str:
    return roots.characteristic_roots(system, delays, 2).verdict.status


# ------------------------------------------------------------------ closed forms
def test_margin_of_the_scalar_equation_is_pi_over_two():
    for m in (margins.delay_margin(scalar(1.0)), margins.uniform_delay_margin(scalar(1.0)),
              margins.delay_margin(scalar(1.0), method="sweep")):
        assert m == pytest.approx(math.pi / 2, rel=1e-12) and m.kind == "crosses"
        assert m.omega == pytest.approx(1.0, rel=1e-12) and m.rate > 0
    c = beyond_oracles.single_delay_crossings([[0.0]], [[-1.0]])
    assert len(c) == 1 and c[0].tau0 == pytest.approx(math.pi / 2, rel=1e-12)
    assert c[0].omega == pytest.approx(1.0, rel=1e-12) and c[0].kind == "crosses"


UNDIRECTED = {
    "path P4": graphs.path(4, directed=False),
    "ring C5 (double eigenvalues)": graphs.ring(5, directed=False),
    "complete K4 (triple eigenvalue)": graphs.complete(4),
    "star S5 (eigenvalue 1 three times)": graphs.star(5, directed=False),
    "weighted": np.array([[0, 2.0, 0.5], [2.0, 0, 1.0], [0.5, 1.0, 0]]),
}


@pytest.mark.parametrize("name", list(UNDIRECTED))
def test_olfati_saber_murray(name):
    # single integrators, undirected graph, one uniform delay: tau < pi / (2 lambda_max(L))
    adj = UNDIRECTED[name]
    want = math.pi / (2 * float(np.real(graphs.laplacian_spectrum(adj)).max()))
    system = integrators(adj)
    assert margins.delay_margin(system) == pytest.approx(want, rel=1e-10)
    assert margins.delay_margin(system, method="sweep") == pytest.approx(want, rel=1e-10)
    assert roots.spectral_abscissa(system, 0.99 * want) < 0 < roots.spectral_abscissa(
        system, 1.01 * want)


@pytest.mark.parametrize("N", [3, 4, 5])
def test_integrators_on_directed_rings_complex_eigenvalues(N):
    # s = -lambda e^{-s tau}, lambda = |lambda| e^{i theta}: i|lambda| is reached at
    # tau = (pi/2 - |theta|) / |lambda|; the margin is the smallest over the modes
    lam = graphs.laplacian_spectrum(graphs.ring(N))[1:]
    want = min((math.pi / 2 - abs(np.angle(li))) / abs(li) for li in lam)
    m = margins.delay_margin(integrators(graphs.ring(N)))
    assert m == pytest.approx(want, rel=1e-10) and m.kind == "crosses"


def test_stable_for_every_delay_when_no_root_can_reach_the_axis():
    # x' = -2x - x(t - tau): |i omega + 2| > 1 for every omega (Hayes 1950)
    for method in ("auto", "sweep"):
        m = margins.delay_margin(scalar(1.0, a=-2.0), method=method)
        assert math.isinf(m) and m.kind == "stable for every delay" and not m.capped


@pytest.mark.parametrize(("a", "margin", "kind"), [(-1.0, math.inf, "stable for every delay"),
                                                   (0.3, 0.0, "unstable without delay")])
def test_with_no_edge_there_is_no_delay_to_cross(a, margin, kind):  # "direction ... got []"
    system = MultiAgentSystem([[a]], [[1.0]], [[1.0]], np.zeros((3, 3)))
    for method in ("auto", "sweep"):
        m = margins.delay_margin(system, method=method)
        assert (float(m), m.kind) == (margin, kind)


def test_margin_is_zero_without_delay_free_consensus():
    m = margins.delay_margin(examples.paper())
    assert m == 0.0 and m.kind == "unstable without delay"


# ------------------------------------------------------------- the two routes agree
@pytest.mark.parametrize("seed", range(6))
def test_the_sweep_agrees_with_the_modes_on_random_systems(seed):
    system = random_stable_system(seed)
    sweep, modes = (margins.delay_margin(system, method=m) for m in ("sweep", "modes"))
    assert sweep.kind == modes.kind
    if math.isfinite(modes):
        assert float(sweep) == pytest.approx(float(modes), rel=1e-8)
        assert sweep.omega == pytest.approx(modes.omega, rel=1e-8)


def spectral_bisection(system, d, alpha_max, steps) -> float:
    """Independent route: scan the spectral abscissa along alpha d, then brentq."""
    grid = np.linspace(0, alpha_max, steps + 1)[1:]
    prev = 0.0
    for a in grid:
        if roots.spectral_abscissa(system, a * d) >= 0:
            return brentq(lambda x: roots.spectral_abscissa(system, x * d), prev, a, xtol=1e-13)
        prev = a
    return math.inf


@pytest.mark.parametrize("seed", range(3))
def test_margin_along_random_directions_agrees_with_spectral_bisection(seed):
    system = random_stable_system(10 + seed)
    d = np.random.default_rng(seed).uniform(0.2, 1.0, system.r)
    m = margins.delay_margin(system, d)
    if m.kind == "crosses":
        ref = spectral_bisection(system, d, min(float(m) * 1.3, 50.0), steps=60)
        assert float(m) == pytest.approx(ref, rel=1e-8)
    else:  # capped or proven: no sign change of the abscissa below it
        assert math.isinf(spectral_bisection(system, d, min(float(m), 5.0), steps=30))


def test_direction_is_used_as_given():
    system = examples.repaired()
    d = np.array([1.0, 0.64, 0.64])
    assert margins.delay_margin(system, 2 * d) == pytest.approx(
        margins.delay_margin(system, d) / 2, rel=1e-10)


@pytest.mark.parametrize("scale", [1e-200, 1e200, 1e303])
def test_a_direction_of_any_scale_gives_the_same_delays(scale):
    system = examples.repaired()
    for d in (np.array([1.0, 0.64, 0.64]), np.array([0.0, 0.0, 1.0])):
        m, want = margins.delay_margin(system, scale * d), margins.delay_margin(system, d)
        assert float(m) * scale == pytest.approx(float(want), rel=1e-10)
        assert m.omega == pytest.approx(want.omega, rel=1e-10) and m.kind == want.kind


def test_paper_simulation_delays_under_the_alternative_reading_are_unstable():
    ex = examples.paper_alternative()
    tau = np.array(ex.sim_delays)
    s = roots.characteristic_roots(ex, tau, k=2).roots[0]
    assert s.real > 0.05
    for dde in (ex.system.relative_system, ex.system.global_system):  # eq. (7) and eq. (6)
        sv = np.linalg.svd(dde.characteristic_matrix(s, tau), compute_uv=False)
        assert sv[-1] <= 1e-12 * sv[0]
    m = margins.delay_margin(ex, tau)
    assert 0 < m < 1 and m.kind == "crosses"
    assert roots.spectral_abscissa(ex, 0.99 * m * tau) < 0 < roots.spectral_abscissa(
        ex, 1.01 * m * tau)


def test_paper_simulation_delays_are_stable_for_the_repaired_gain():
    ex = examples.repaired()
    assert roots.spectral_abscissa(ex, ex.sim_delays) < 0
    assert margins.delay_margin(ex, ex.sim_delays) > 1


# ----------------------------------------------------- the margin rule (reported bugs)
def test_an_unstable_ray_is_never_reported_stable():
    # old: delay_margin(S, method="sweep") and along [1, .5, .2] returned inf, "one full
    # period swept", dropping crossings beyond the default alpha_max = 100 / rho
    S = slow_gain()
    modes = margins.uniform_delay_margin(S)
    assert modes == pytest.approx(32.26811962429, rel=1e-10) and modes.kind == "crosses"
    sweep = margins.delay_margin(S, method="sweep")
    assert float(sweep) == pytest.approx(float(modes), rel=1e-10) and sweep.kind == "crosses"
    assert status(S, 1.05 * float(sweep)) == "unstable"
    d = np.array([1.0, 0.5, 0.2])
    ray = margins.delay_margin(S, d)
    assert math.isfinite(ray) and ray.kind == "crosses"
    assert status(S, 0.999 * float(ray) * d) == "stable"
    assert status(S, 1.001 * float(ray) * d) == "unstable"


def test_a_search_that_stops_at_alpha_max_says_so():
    # an incommensurate ray has no period: the sweep ends at alpha_max, and says it did
    S = slow_gain()
    d = np.array([1.0, math.sqrt(0.5), 0.2])
    m = margins.delay_margin(S, d)
    assert m.capped and m.kind == "no crossing below alpha_max" and math.isfinite(m)
    assert status(S, float(m) * d) == "stable"
    m = margins.delay_margin(S, method="sweep", alpha_max=1.0)  # rho alpha_max < 2 pi
    assert m.capped and float(m) == pytest.approx(1.0, rel=1e-12)
    m = margins.delay_margin(S, method="sweep", alpha_max=10.0)  # a whole period: exact
    assert m.kind == "crosses" and m == pytest.approx(32.26811962429, rel=1e-10)
    m = margins.delay_margin(S, d, alpha_max=500.0)
    assert m.kind == "crosses" and status(S, 1.01 * float(m) * d) == "unstable"


DELAY_INDEPENDENT = {
    # det = (s + 1)^2 - z (s - 1): |i w + 1|^2 = |i w - 1| only at w = 0, where z = -1 != 1
    "2x2, roots tend to 0": LinearDDE([[0.0, 1.0], [-1.0, -2.0]], [[[0.0, 0.0], [-1.0, 1.0]]]),
    # s + 1 + z = 0: |i w + 1| = 1 only at w = 0 (Hayes 1950, a = b = -1)
    "two copies of x' = -x - x(t - tau)": LinearDDE(-np.eye(2), [-np.eye(2)]),
}


@pytest.mark.parametrize("name", list(DELAY_INDEPENDENT))
def test_roots_that_approach_the_axis_as_the_delay_grows_are_no_crossing(name):
    # old: a "crossing" at omega ~ 7e-9 and margins 4.86e8 / 4.04e8 (modes, single delay);
    # the closed forms say stable for every constant delay
    dde = DELAY_INDEPENDENT[name]
    for method in ("auto", "modes", "sweep"):
        m = margins.delay_margin(dde, method=method)
        assert math.isinf(m) and m.kind == "stable for every delay", (method, m)
    assert "omega -> 0" in margins.delay_margin(dde).reason
    assert beyond_oracles.single_delay_crossings(dde.A0, dde.Ak[0]) == []
    abscissae = [roots.spectral_abscissa(dde, tau) for tau in (1.0, 10.0, 50.0)]
    assert abscissae == sorted(abscissae) and abscissae[-1] < 0  # towards Re s = 0, from left


def test_a_near_miss_is_still_a_crossing():
    # x' = -x - b x(t - tau), b = 1 + 1e-6: omega = sqrt(b^2 - 1), cos(omega tau) = -1/b
    b = 1 + 1e-6
    want = math.acos(-1 / b) / math.sqrt(b * b - 1)
    m = margins.delay_margin(scalar(b, a=-1.0))
    assert m == pytest.approx(want, rel=1e-8) and m.kind == "crosses"


def touching() -> LinearDDE:
    """x'' + x' + 1.25 x + x(t - tau) = 0: |P(i w)|^2 - 1 = (w^2 - 3/4)^2 has a double zero.

    P(s) = s^2 + s + 1.25: the root i sqrt(3)/2 is reached at tau0 = (2 pi / 3) / (sqrt(3)/2)
    (mod 2 pi / w) with Re ds/dtau = 0, and turns back: no root ever crosses.
    """
    return LinearDDE([[0.0, 1.0], [-1.25, -1.0]], [[[0.0, 0.0], [-1.0, 0.0]]])


def test_a_root_that_touches_the_axis_and_turns_back_touches():
    dde = touching()
    tau0, omega = (2 * math.pi / 3) / (math.sqrt(3) / 2), math.sqrt(3) / 2
    for method in ("modes", "sweep"):
        m = margins.delay_margin(dde, method=method)
        assert m == pytest.approx(tau0, rel=1e-7) and m.kind == "touches", (method, m)
        assert m.omega == pytest.approx(omega, rel=1e-7) and abs(m.rate) < 1e-6
    for tau in (0.99 * tau0, 1.01 * tau0, tau0 + 0.5 * 2 * math.pi / omega):
        assert status(dde, tau) == "stable"
    assert status(dde, tau0) == "marginal (not decidable at this accuracy)"
    [c] = beyond_oracles.single_delay_crossings(dde.A0, dde.Ak[0])
    assert c.kind == "touches" and c.tau0 == pytest.approx(tau0, rel=1e-7)
    # with a slightly stronger delayed term the double zero splits and the root crosses
    m = margins.delay_margin(LinearDDE(dde.A0, 1.01 * dde.Ak))
    assert m.kind == "crosses" and m.rate > 0


def test_a_missed_crossing_is_not_hidden(monkeypatch):
    # pretend the sweep saw only the second crossing of x' = -x(t - tau), at 5 pi / 2
    monkeypatch.setattr(margins, "_sweep", lambda p, end: [(2.5 * math.pi, 1.0, 2.5 * math.pi)])
    with pytest.raises(RuntimeError, match="missed"):
        margins.delay_margin(scalar(1.0), method="sweep")


# ---------------------------------------------------------------------- the cost
def ring(N: int) -> MultiAgentSystem:
    A = np.array([[0.0, 1.0], [-1.0, -1.0]])
    return MultiAgentSystem(A, np.eye(2), 0.3 * np.eye(2), graphs.ring(N))


def test_a_long_sweep_is_refused_by_its_estimate_before_anything_is_built():
    # old: N = 50 along a non-uniform ray ran past 150 CPU-s (its estimate, 428 s, covered
    # only the sweep); the estimate covers the sweep and the counts, and builds nothing
    s = ring(50)
    d = np.linspace(1, 2, 50)
    seconds, _ = margins._margin_seconds(s, d)
    assert seconds > 60
    start = time.process_time()
    with pytest.raises(TooLarge, match=r"sweep of .* phases.*98 x 98.*no_limits"):
        margins.delay_margin(s, d)
    assert time.process_time() - start < 5
    assert "relative_system" not in s.__dict__


def test_the_uniform_margin_of_a_large_graph_is_cheap_and_exact():
    s = ring(200)  # 199 modes, one small problem each: no collocation of 398 states
    m = margins.delay_margin(s)
    assert math.isfinite(m) and m > 0 and m.kind == "crosses"
    assert "relative_system" not in s.__dict__


def test_a_large_grid_is_refused_by_its_estimate():
    with pytest.raises(TooLarge, match=r"stable_region on 250000 grid points"):
        beyond_oracles.stable_region(examples.repaired(), 0, 1, np.linspace(0, 0.5, 500),
                                     np.linspace(0, 0.5, 500))


# -------------------------------------------------------------- the stable region
def test_stable_region_two_agents():
    # 1 <-> 2: z = x1 - x2 obeys z' = -z(t - tau_1) - z(t - tau_2)
    t = np.linspace(0.0, 1.2, 13)
    R = beyond_oracles.stable_region(integrators(graphs.path(2, directed=False)), 0, 1, t, t)
    assert R.abscissa.shape == (13, 13)
    assert np.array_equal(np.diag(R.stable), t < math.pi / 4)  # z' = -2 z(t - tau)
    assert R.stable[0].all() and R.stable[:, 0].all()  # z' = -z - z(t - tau): always stable
    assert np.allclose(R.abscissa, R.abscissa.T, atol=1e-9)
    assert "13 x 13 grid" in str(R)


def test_the_stable_region_marks_marginal_points():
    two = LinearDDE([[0.0]], [[[-1.0]], [[-1.0]]])  # z' = -z(t - tau_1) - z(t - tau_2)
    R = beyond_oracles.stable_region(two, 0, 1, [math.pi / 4], [math.pi / 4, 0.3])
    assert R.marginal[0, 0] and not R.stable[0, 0] and not R.marginal[1, 0]
    R = beyond_oracles.stable_region(two, 0, 1, [0.5, 1], [0.5, 1])
    assert R.stable.tolist() == [[True, True], [True, False]] and R.fraction == 0.75


# ---------------------------------------------------------------------- bad input
def test_bad_input_raises_value_errors_naming_the_argument():
    system = examples.repaired()
    for bad, match in (([1, -1, 1], "direction_2 = -1 must be >= 0"),
                       ([0, 0, 0], "direction must have a positive entry"),
                       ([1, 1], "direction needs one value per edge")):
        with pytest.raises(ValueError, match=match):
            margins.delay_margin(system, bad)
    for bad in (0.0, -1.0, math.inf, math.nan, "10"):
        with pytest.raises(ValueError, match="alpha_max"):
            margins.delay_margin(system, [1, 2, 3], alpha_max=bad)
    with pytest.raises(ValueError, match="uniform"):
        margins.delay_margin(system, [1.0, 2.0, 1.0], method="modes")
    with pytest.raises(ValueError, match="method"):
        margins.delay_margin(system, method="fast")
    with pytest.raises(ValueError, match="system must be"):
        margins.uniform_delay_margin(np.eye(2))
    with pytest.raises(ValueError, match="k1 and k2 must be two different edges"):
        beyond_oracles.stable_region(system, 1, 1, [0.1], [0.2])
    with pytest.raises(ValueError, match="k1 must be an integer"):
        beyond_oracles.stable_region(system, "a", 1, [0.1], [0.2])
    with pytest.raises(ValueError, match="k2 must be <= 2"):
        beyond_oracles.stable_region(system, 0, 3, [0.1], [0.2])
    with pytest.raises(ValueError, match="tau1"):
        beyond_oracles.stable_region(system, 0, 1, [-0.1], [0.2])
    with pytest.raises(ValueError, match="others needs one value per edge"):
        beyond_oracles.stable_region(system, 0, 1, [0.1], [0.2], others=[0.1, 0.1])
    with pytest.raises(ValueError, match="A0 and A1 must be square of one size"):
        beyond_oracles.single_delay_crossings(np.eye(2), np.eye(3))
    with pytest.raises(ValueError, match="A0 must be a finite"):
        beyond_oracles.single_delay_crossings([[np.nan]], [[1.0]])


def test_roots_that_only_approach_the_axis_give_no_invented_crossing():
    """Issue 20, item 4: s = 0 is a root of A0 + z A1 only in the limit omega -> 0.

    x' = A x + A_d x(t - tau) with these matrices is stable for every constant delay (its
    roots approach the imaginary axis as tau grows); a crossing near omega = 7e-9 and a
    finite margin were once reported.
    """
    dde = LinearDDE([[0.0, 1.0], [-1.0, -2.0]], [[[0.0, 0.0], [-1.0, 1.0]]])
    m = margins.delay_margin(dde)
    assert m == math.inf and m.kind == "stable for every delay"
    for tau in (1.0, 10.0, 50.0):
        assert roots.spectral_abscissa(dde, [tau]) < 0
